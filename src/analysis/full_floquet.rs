//! The full model side by side with the reduced one (beyond the paper): at a physical point
//! (A, Omega, C_psi) the periodic orbit of `eq:full` and its 4 multipliers over T
//! ([`super::orbit`]), where the motion from the upright gait settles ([`super::settle`]), and
//! the reduced Hill verdict of `eq:hom_lin` at the same gait.
//!
//! The Hill equation's period is 2 pi in tau = T/2, so |lambda_reduced|^2 is what compares with
//! the full orbit's roll multipliers; as A -> 0 the two tend to each other.

use super::floquet::{self, Class};
use super::orbit::{self, OrbitError, OrbitOptions, PeriodicOrbit};
use super::settle::{self, Settled};
use super::source::PointEquation;
use crate::model::body::Body;
use crate::model::full::State;

/// The verdict of the two models on the stability of the roll at one gait.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Agreement {
    /// Both stable.
    BothStable,
    /// Both unstable.
    BothUnstable,
    /// The reduced Hill equation is unstable, the full orbit stable.
    ReducedOnlyUnstable,
    /// The full orbit is unstable, the reduced Hill equation stable.
    FullOnlyUnstable,
}

impl Agreement {
    /// From the two classes.
    pub fn of(reduced: Class, full: Class) -> Agreement {
        match (reduced.is_unstable(), full.is_unstable()) {
            (false, false) => Agreement::BothStable,
            (true, true) => Agreement::BothUnstable,
            (true, false) => Agreement::ReducedOnlyUnstable,
            (false, true) => Agreement::FullOnlyUnstable,
        }
    }

    /// The contract spelling.
    pub fn as_str(self) -> &'static str {
        match self {
            Agreement::BothStable => "both-stable",
            Agreement::BothUnstable => "both-unstable",
            Agreement::ReducedOnlyUnstable => "reduced-only-unstable",
            Agreement::FullOnlyUnstable => "full-only-unstable",
        }
    }

    /// True when the two models agree.
    pub fn agrees(self) -> bool {
        matches!(self, Agreement::BothStable | Agreement::BothUnstable)
    }
}

impl std::fmt::Display for Agreement {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// The reduced verdict: max |lambda| and class of the Hill equation over 2 pi in tau.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reduced {
    /// max |lambda| over tau in [0, 2 pi] (T/2).
    pub max_abs: f64,
    /// Its class.
    pub class: Class,
}

/// Both models at one physical point.
#[derive(Debug, Clone, PartialEq)]
pub struct FullAnalysis {
    /// The periodic orbit of `eq:full`, or why none was found.
    pub orbit: Result<PeriodicOrbit, OrbitError>,
    /// Where the motion from the upright gait settles (when asked for).
    pub settled: Option<Settled>,
    /// The reduced Hill verdict.
    pub reduced: Reduced,
    /// The two verdicts compared (None without an orbit).
    pub agreement: Option<Agreement>,
}

/// What to compute besides the orbit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FullOptions {
    /// The orbit search.
    pub orbit: OrbitOptions,
    /// Also classify the settled motion (costs up to [`settle::MAX_PERIODS`] periods).
    pub settle: bool,
    /// Initial roll angle psi(0) of the settling run, rad.
    pub psi0: f64,
    /// Initial roll rate dpsi/dtau(0) of the settling run (per unit tau).
    pub psidot0: f64,
}

impl Default for FullOptions {
    fn default() -> Self {
        Self {
            orbit: OrbitOptions::default(),
            settle: true,
            psi0: 0.01,
            psidot0: 0.0,
        }
    }
}

/// Newton iterations per start when a seed is given (see [`analyse`]).
pub const SEEDED_NEWTON: usize = 8;

/// Analyse a physical point (its `physical` part must be set: sleigh mode). `seed`: a Newton
/// start (a neighbour's orbit) tried after the harmonic-balance start (each capped at
/// [`SEEDED_NEWTON`] iterations; then the harmonic-balance run resumed to its full
/// iteration count, [`orbit::find_from`]) and before the continuation in A. The integration steps are
/// chosen from rho(J) at the starts and refined along the orbit found
/// ([`orbit::steps_along`]).
pub fn analyse(
    body: &Body,
    point: &PointEquation,
    seed: Option<State>,
    opts: &FullOptions,
) -> Option<FullAnalysis> {
    let ph = point.physical.as_ref()?;
    let body = body.with_c_psi(ph.c_psi);
    let gait = ph.gait;
    let (max_abs, class) = floquet::stability(&point.equation);
    let reduced = Reduced { max_abs, class };
    let hb = orbit::harmonic_start(gait, &ph.limit_cycle, &point.equation);
    let refs: Vec<State> = [Some(hb), seed].into_iter().flatten().collect();
    let mut steps = orbit::steps_for(&body, gait, &refs, opts.orbit.steps_per_period);
    // Newton from the harmonic-balance start (capped at SEEDED_NEWTON iterations when there
    // is a second start: where it converges within the cap the orbit is exactly the one found
    // without a seed), then from the seed, then continuation in A.
    let search = |steps: usize, first: State, seed: Option<State>| {
        let orbit_opts = OrbitOptions {
            steps_per_period: steps,
            ..opts.orbit
        };
        let starts: Vec<(State, usize)> = match seed {
            Some(s) => vec![(first, SEEDED_NEWTON), (s, SEEDED_NEWTON)],
            None => vec![(first, orbit_opts.max_newton)],
        };
        orbit::find_from(&body, gait, &starts, &orbit_opts)
    };
    let mut found = search(steps, hb, seed);
    // The step count was chosen at the start states; the orbit itself may be stiffer (large
    // roll rates): refine from the orbit found until the step count suffices along it.
    for _ in 0..2 {
        let Ok(o) = &found else { break };
        let need = orbit::steps_along(&body, gait, &o.y0, steps);
        if need <= steps {
            break;
        }
        steps = need;
        found = search(steps, o.y0, Some(hb));
    }
    let settled = opts.settle.then(|| {
        let start = [hb[0], hb[1], 2.0 * gait.omega * opts.psidot0, opts.psi0];
        settle::settle(&body, gait, start, found.as_ref().ok(), steps)
    });
    let agreement = found.as_ref().ok().map(|o| Agreement::of(class, o.class));
    Some(FullAnalysis {
        orbit: found,
        settled,
        reduced,
        agreement,
    })
}
