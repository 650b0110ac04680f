//! Work counters for profiling the full model (feature `counters`, off by default; without it
//! every function here is empty and inlined away): order-8 steps of the variational equations
//! and of the state alone, and Jacobian spectral radii, per phase of the analysis of a point,
//! and a few event counts. `SR_COUNT=1 cargo run --release --features counters -- chart ...`
//! prints them to stderr at exit.

/// What the work counted at the moment belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Phase {
    /// Anything not below.
    Other = 0,
    /// The continuation of the upright branch in s.
    Continuation,
    /// The refinement of the branch's orbit at s = 1.
    Refinement,
    /// The settling run.
    Settle,
    /// The orbit set's settled and harmonic starts.
    SetStarts,
    /// The orbit set's mirror images.
    Mirror,
}

/// Counted events.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Event {
    /// A corrector of the continuation run.
    Corrector = 0,
    /// A corrector accepted.
    Accepted,
    /// A corrector rejected: it jumped.
    Jumped,
    /// A corrector rejected: it did not converge.
    NotConverged,
    /// A continuation step halved before its corrector (the prediction moved too far).
    PredictionHalved,
    /// A Newton iteration of a corrector.
    CorrectorIteration,
    /// The refinement's step check at the start failed.
    StartCheckFailed,
    /// The refinement raised the steps after a Newton solve.
    StepsRaised,
}

#[cfg(feature = "counters")]
mod imp {
    use super::Phase;
    use std::cell::Cell;
    use std::sync::atomic::{AtomicU64, Ordering::Relaxed};
    pub const PHASES: [&str; 6] = [
        "other",
        "continuation",
        "refinement",
        "settle",
        "set-starts",
        "mirror",
    ];
    pub static VAR: [AtomicU64; 6] = [const { AtomicU64::new(0) }; 6];
    pub static PLAIN: [AtomicU64; 6] = [const { AtomicU64::new(0) }; 6];
    pub static JAC: [AtomicU64; 6] = [const { AtomicU64::new(0) }; 6];
    pub static EV: [AtomicU64; 8] = [const { AtomicU64::new(0) }; 8];
    thread_local! { pub static PHASE: Cell<usize> = const { Cell::new(0) }; }
    pub fn add(c: &[AtomicU64], n: usize) {
        c[PHASE.get()].fetch_add(n as u64, Relaxed);
    }
    pub fn swap(p: Phase) -> usize {
        PHASE.replace(p as usize)
    }
    pub fn restore(p: usize) {
        PHASE.set(p);
    }
}

/// `n` steps of the variational equations.
#[inline(always)]
pub fn variational(_n: usize) {
    #[cfg(feature = "counters")]
    imp::add(&imp::VAR, _n);
}

/// `n` steps of the state alone.
#[inline(always)]
pub fn plain(_n: usize) {
    #[cfg(feature = "counters")]
    imp::add(&imp::PLAIN, _n);
}

/// One Jacobian spectral radius.
#[inline(always)]
pub fn jacobian() {
    #[cfg(feature = "counters")]
    imp::add(&imp::JAC, 1);
}

/// One event.
#[inline(always)]
pub fn event(_e: Event) {
    #[cfg(feature = "counters")]
    imp::EV[_e as usize].fetch_add(1, std::sync::atomic::Ordering::Relaxed);
}

/// Counts the work of this thread in `phase` until dropped (then the phase before). Not
/// `Send`: the phase is the thread's, so the guard is dropped where it was made.
pub struct PhaseGuard {
    #[cfg(feature = "counters")]
    before: usize,
    _thread: std::marker::PhantomData<*const ()>,
}

/// Enter `phase` (see [`PhaseGuard`]).
#[inline(always)]
#[must_use]
pub fn phase(_phase: Phase) -> PhaseGuard {
    PhaseGuard {
        #[cfg(feature = "counters")]
        before: imp::swap(_phase),
        _thread: std::marker::PhantomData,
    }
}

#[cfg(feature = "counters")]
impl Drop for PhaseGuard {
    fn drop(&mut self) {
        imp::restore(self.before);
    }
}

/// The counts so far, in words (empty without the feature).
pub fn report() -> String {
    #[cfg(feature = "counters")]
    {
        use std::sync::atomic::Ordering::Relaxed;
        let mut s = String::new();
        for (i, name) in imp::PHASES.iter().enumerate() {
            s += &format!(
                "{name:12} variational steps {:9}  state steps {:9}  radii {:7}\n",
                imp::VAR[i].load(Relaxed),
                imp::PLAIN[i].load(Relaxed),
                imp::JAC[i].load(Relaxed)
            );
        }
        let ev: Vec<u64> = imp::EV.iter().map(|e| e.load(Relaxed)).collect();
        s += &format!(
            "correctors {} (accepted {}, jumped {}, not converged {}), predictions halved {}, corrector iterations {}, start checks failed {}, steps raised {}\n",
            ev[0], ev[1], ev[2], ev[3], ev[4], ev[5], ev[6], ev[7]
        );
        s
    }
    #[cfg(not(feature = "counters"))]
    String::new()
}
