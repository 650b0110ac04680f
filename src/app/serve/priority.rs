//! The served sessions' computations run at a lower CPU priority than their input handling and
//! drawing. A cursor move asks for ~10 ms of point jobs in sleigh mode, so 16 sessions moving
//! 10 times a second want more than 2 cores: without this, every session's next frame would
//! wait in the same run queue as everybody's Floquet computations. With it, frames (and the
//! SSH I/O) go first and the results follow as the cores allow; each session still keeps at
//! most one job per kind (newest wins), so the backlog never grows.

use crate::app::scenario::Scenario;
use crate::app::tui::engine::{
    ChartData, ChartRequest, CurveSample, Engine, JobError, Progress, Readout, TrajectoryData,
};
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

/// How much nicer the computing threads are than the server's own (session, drawing and SSH)
/// threads; on Linux's scheduler a thread 10 steps nicer gets about a tenth of the share.
pub const BACKGROUND_NICE: i32 = 10;

/// Make the calling thread [`BACKGROUND_NICE`] steps nicer (at most 19; once per thread;
/// Linux only, where the priority of a thread id is the thread's own; elsewhere a no-op).
pub fn lower_this_thread() {
    #[cfg(target_os = "linux")]
    {
        use std::cell::Cell;
        thread_local!(static LOWERED: Cell<bool> = const { Cell::new(false) });
        if !LOWERED.get() {
            LOWERED.set(true);
            // SAFETY: plain syscalls on the calling thread's own id; a failure (a sandbox that
            // forbids it) only leaves the priority as it was.
            unsafe {
                let tid = libc::gettid() as libc::id_t;
                let nice = libc::getpriority(libc::PRIO_PROCESS, tid);
                libc::setpriority(libc::PRIO_PROCESS, tid, (nice + BACKGROUND_NICE).min(19));
            }
        }
    }
}

/// An [`Engine`] whose calls run at background priority (the explorer's worker threads call
/// it, so those threads are lowered on their first job).
pub struct Background(pub Arc<dyn Engine>);

impl Engine for Background {
    fn chart(
        &self,
        req: &ChartRequest,
        cancel: &AtomicBool,
        progress: Option<Progress<'_>>,
    ) -> Result<ChartData, JobError> {
        lower_this_thread();
        self.0.chart(req, cancel, progress)
    }

    fn curves(&self, scenario: &Scenario, n_max: u32) -> Result<Vec<CurveSample>, String> {
        lower_this_thread();
        self.0.curves(scenario, n_max)
    }

    fn readout(&self, scenario: &Scenario, delta: f64, epsilon: f64) -> Result<Readout, String> {
        lower_this_thread();
        self.0.readout(scenario, delta, epsilon)
    }

    fn trajectory(
        &self,
        scenario: &Scenario,
        delta: f64,
        epsilon: f64,
    ) -> Result<TrajectoryData, String> {
        lower_this_thread();
        self.0.trajectory(scenario, delta, epsilon)
    }
}

#[cfg(all(test, target_os = "linux"))]
mod tests {
    use super::*;

    fn nice_of_this_thread() -> i32 {
        unsafe { libc::getpriority(libc::PRIO_PROCESS, libc::gettid() as libc::id_t) }
    }

    #[test]
    fn lowers_only_the_calling_thread() {
        let before = nice_of_this_thread();
        let lowered = std::thread::spawn(|| {
            lower_this_thread();
            lower_this_thread();
            nice_of_this_thread()
        })
        .join()
        .unwrap();
        assert_eq!(lowered, (before + BACKGROUND_NICE).min(19));
        assert_eq!(
            nice_of_this_thread(),
            before,
            "the caller's thread is unchanged"
        );
    }
}
