//! The full model side by side with the reduced one (beyond the paper): at a physical point
//! (A, Omega, C_psi) the upright branch of periodic orbits of `eq:full` and its 4 multipliers
//! over T ([`super::branch`], [`super::orbit`]), where the motion from the upright gait settles
//! ([`super::settle`]), every coexisting orbit found ([`super::orbit_set`]), and the reduced
//! Hill verdict of `eq:hom_lin` at the same gait (the precise path, [`floquet::floquet`]).
//!
//! The agreement is a stability comparison only where the upright branch exists and stays
//! upright (max |psi| < pi/2); elsewhere it is [`Agreement::Capsizes`].
//!
//! The Hill equation's period is 2 pi in tau = T/2, so |lambda_reduced|^2 is what compares with
//! the full orbit's roll multipliers; as A -> 0 the two tend to each other.

use super::branch;
use super::floquet::{self, Class};
use super::orbit::{self, OrbitError, OrbitOptions, PeriodicOrbit};
use super::orbit_set::{self, OrbitSet};
use super::settle::{self, Settled};
use super::source::{FullSetup, PointEquation};
use crate::model::body::Body;
use crate::numerics::count;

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
    /// No stability verdict: the upright branch rolls past pi/2, or there is none.
    Capsizes,
}

impl Agreement {
    /// From the reduced class and the upright branch (see the module doc).
    pub fn verdict(reduced: Class, branch: Option<&PeriodicOrbit>) -> Agreement {
        match branch {
            Some(o) if o.max_abs_psi < std::f64::consts::FRAC_PI_2 => {
                Agreement::of(reduced, o.class)
            }
            _ => Agreement::Capsizes,
        }
    }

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
            Agreement::Capsizes => "capsizes",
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
    /// The upright branch of `eq:full` ([`super::branch`]), or why there is none.
    pub orbit: Result<PeriodicOrbit, OrbitError>,
    /// Where the motion from the upright gait settles (when asked for).
    pub settled: Option<Settled>,
    /// The reduced Hill verdict.
    pub reduced: Reduced,
    /// The two verdicts compared ([`Agreement::verdict`]; always set).
    pub agreement: Option<Agreement>,
    /// Every orbit found (when asked for; the branch first).
    pub orbits: Option<OrbitSet>,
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
    /// Also collect every coexisting orbit ([`super::orbit_set`]; needs `settle` for its
    /// settled start and `reached`).
    pub orbits: bool,
}

impl Default for FullOptions {
    fn default() -> Self {
        Self {
            orbit: OrbitOptions::default(),
            settle: true,
            psi0: FullSetup::PSI0,
            psidot0: FullSetup::PSIDOT0,
            orbits: true,
        }
    }
}

/// Analyse a physical point (its `physical` part must be set: sleigh mode): the upright
/// branch, the settling run from the upright gait (psi0, psidot0), the orbit set and the
/// reduced verdict. Depends on (body, point, opts) only.
pub fn analyse(body: &Body, point: &PointEquation, opts: &FullOptions) -> Option<FullAnalysis> {
    let ph = point.physical.as_ref()?;
    let body = body.with_c_psi(ph.c_psi);
    let gait = ph.gait;
    // The precise Floquet path (not the chart's budgeted one, which may say unresolved).
    let fl = floquet::floquet(&point.equation);
    let (max_abs, class) = (fl.max_abs, fl.class);
    let reduced = Reduced { max_abs, class };
    let hb = orbit::harmonic_start(gait, &ph.limit_cycle, &point.equation);
    let steps = orbit::steps_for(&body, gait, &[hb], opts.orbit.steps_per_period);
    let orbit_opts = OrbitOptions {
        steps_per_period: steps,
        ..opts.orbit
    };
    let continued = branch::continue_branch(&body, gait, &orbit_opts);
    let coarse = continued.as_ref().ok().map(|b| b.continuation_steps);
    let found = continued.map(|b| b.orbit);
    let steps = found.as_ref().map_or(steps, |o| o.steps_per_period);
    let settled = opts.settle.then(|| {
        let start = [hb[0], hb[1], 2.0 * gait.omega * opts.psidot0, opts.psi0];
        let _phase = count::phase(count::Phase::Settle);
        settle::settle(&body, gait, start, found.as_ref().ok(), steps)
    });
    let orbits = opts.orbits.then(|| {
        orbit_set::collect(
            &body,
            gait,
            found.as_ref().ok(),
            coarse,
            settled.as_ref(),
            hb,
            &OrbitOptions {
                steps_per_period: steps,
                ..opts.orbit
            },
        )
    });
    let agreement = Some(Agreement::verdict(class, found.as_ref().ok()));
    Some(FullAnalysis {
        orbit: found,
        settled,
        reduced,
        agreement,
        orbits,
    })
}
