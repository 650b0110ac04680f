//! Every coexisting T-periodic orbit of `eq:full` found at one gait (beyond the paper): where
//! several coexist the motion depends on its history (hysteresis), and the upright branch
//! ([`super::branch`]) is only one of them.
//!
//! Starts, in this order (each by Newton shooting, at most [`SET_NEWTON`] iterations, except
//! the branch; the settled and harmonic starts are located at the branch's continuation step
//! count and refined by [`orbit::solve`] only where they land on another orbit than the branch):
//!
//! 1. the upright branch (continuation from the small-forcing limit);
//! 2. the motion settled from the upright gait ([`super::settle`]): its last Poincare iterate
//!    where it settled (`periodic`) or did not settle (`not-settled`); where it capsized,
//!    where the motion followed on past pi/2 settled ([`super::settle::after_capsize`]; its
//!    orbit is not `reached`: the body lay on its side on the way), else the iterate y(kT)
//!    that began the period in which it passed pi/2;
//! 3. the harmonic-balance gait with the linear forced roll ([`orbit::harmonic_start`]);
//! 4. the mirror image ([`orbit::mirror`]: psi -> -psi with half a period's shift, a symmetry of
//!    `eq:full`) of every orbit found by 1-3.
//!
//! Two orbits are the same when their y(0) are within [`SAME`] (nondimensional max norm,
//! [`super::orbit::distance`]). `reached`: the motion from the upright start settled on it.

use super::orbit::{self, OrbitOptions, PeriodicOrbit};
use super::settle::{Settled, SettledClass, distance};
use crate::model::body::Body;
use crate::model::full::State;
use crate::model::limit_cycle::Gait;
use crate::numerics::count;
use std::f64::consts::FRAC_PI_2;

/// Newton iterations from each start but the branch.
pub const SET_NEWTON: usize = 12;
/// Nondimensional distance of y(0) below which two orbits are one.
pub const SAME: f64 = 1e-6;

/// The start an orbit was first found from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Start {
    /// The upright branch.
    Branch,
    /// The motion settled from the upright gait.
    Settled,
    /// The harmonic-balance start.
    Harmonic,
    /// The mirror image of another orbit of the set.
    Mirror,
}

impl Start {
    /// The JSON / readout spelling.
    pub fn as_str(self) -> &'static str {
        match self {
            Start::Branch => "branch",
            Start::Settled => "settled",
            Start::Harmonic => "harmonic",
            Start::Mirror => "mirror",
        }
    }
}

/// One orbit of an [`OrbitSet`].
#[derive(Debug, Clone, PartialEq)]
pub struct FoundOrbit {
    /// The orbit and its multipliers.
    pub orbit: PeriodicOrbit,
    /// max |psi| < pi/2 along it (the body never lies on its side).
    pub upright: bool,
    /// It is the upright branch.
    pub branch: bool,
    /// The motion from the upright start settles on it.
    pub reached: bool,
    /// Where it was first found.
    pub start: Start,
}

/// The distinct orbits found at one gait (see the module doc), the branch first when there is
/// one, then in the order of their starts.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct OrbitSet {
    /// The orbits.
    pub orbits: Vec<FoundOrbit>,
}

impl OrbitSet {
    /// The upright branch, if it was found.
    pub fn branch(&self) -> Option<&FoundOrbit> {
        self.orbits.iter().find(|o| o.branch)
    }

    /// The orbit the upright start settles on, if any.
    pub fn reached(&self) -> Option<&FoundOrbit> {
        self.orbits.iter().find(|o| o.reached)
    }

    /// How many distinct orbits.
    pub fn len(&self) -> usize {
        self.orbits.len()
    }

    /// No orbit found.
    pub fn is_empty(&self) -> bool {
        self.orbits.is_empty()
    }

    /// More than one orbit: the motion depends on its history.
    pub fn coexist(&self) -> bool {
        self.orbits.len() > 1
    }

    /// The index of the orbit through `y0`, if it is in the set.
    fn index_of(&self, y0: &State, omega: f64, b: f64) -> Option<usize> {
        self.orbits
            .iter()
            .position(|o| distance(&o.orbit.y0, y0, omega, b) < SAME)
    }

    /// Add `orbit` unless it is in the set already; its index.
    fn insert(&mut self, orbit: PeriodicOrbit, start: Start, omega: f64, b: f64) -> usize {
        if let Some(i) = self.index_of(&orbit.y0, omega, b) {
            return i;
        }
        self.orbits.push(FoundOrbit {
            upright: orbit.max_abs_psi < FRAC_PI_2,
            branch: start == Start::Branch,
            reached: false,
            start,
            orbit,
        });
        self.orbits.len() - 1
    }
}

/// Newton from `start` at the continuation's step count `coarse` (fewer steps than the
/// orbit's where the step check raised them): None where it does not converge; Some(None) where
/// it lands within [`SAME`] of the branch (that orbit, not solved again); else the orbit refined
/// by [`orbit::solve`] from where it landed.
fn locate(
    body: &Body,
    gait: Gait,
    start: State,
    branch: Option<&PeriodicOrbit>,
    coarse: usize,
    newton: &OrbitOptions,
) -> Option<Option<PeriodicOrbit>> {
    let at = OrbitOptions {
        steps_per_period: coarse,
        ..*newton
    };
    let mut budget = orbit::MAX_PERIODS_INTEGRATED;
    let run = orbit::newton(body, gait, start, &at, &mut budget);
    if !run.ok {
        return None;
    }
    let (omega, b) = (gait.omega, body.params.b);
    if branch.is_some_and(|o| distance(&run.at.y, &o.y0, omega, b) < SAME) {
        return Some(None);
    }
    orbit::solve_seeded(body, gait, run.at.y, Some(run.at.v), &at)
        .ok()
        .map(Some)
}

/// The orbit set at `gait` (body with the point's C_psi) from the starts of the module doc.
/// `steps`: the least steps per period of the Newton runs (e.g. the branch's). `coarse`: the
/// branch's continuation step count, at which the settled and harmonic starts are located
/// first ([`locate`]; None: at `steps`).
pub fn collect(
    body: &Body,
    gait: Gait,
    branch: Option<&PeriodicOrbit>,
    coarse: Option<usize>,
    settled: Option<&Settled>,
    harmonic: State,
    opts: &OrbitOptions,
) -> OrbitSet {
    let (omega, b) = (gait.omega, body.params.b);
    let newton = OrbitOptions {
        max_newton: SET_NEWTON,
        ..*opts
    };
    let find = |start: State| {
        let _phase = count::phase(count::Phase::SetStarts);
        match coarse {
            Some(c) => locate(body, gait, start, branch, c, &newton)
                .and_then(|o| o.or_else(|| branch.cloned())),
            None => orbit::solve(body, gait, start, &newton).ok(),
        }
    };
    let mut set = OrbitSet::default();
    if let Some(o) = branch {
        set.insert(o.clone(), Start::Branch, omega, b);
    }
    if let Some(s) = settled {
        let found = if s.same_orbit {
            branch.cloned()
        } else {
            find(s.last)
        };
        if let Some(o) = found {
            let i = set.insert(o, Start::Settled, omega, b);
            if s.class == SettledClass::Periodic {
                set.orbits[i].reached = true;
            }
        }
    }
    if let Some(o) = find(harmonic) {
        set.insert(o, Start::Harmonic, omega, b);
    }
    let found = set.orbits.len();
    let _phase = count::phase(count::Phase::Mirror);
    for k in 0..found {
        let o = &set.orbits[k].orbit;
        let m = o.mirror_start();
        if set.index_of(&m, omega, b).is_some() {
            continue;
        }
        let start = OrbitOptions {
            steps_per_period: o.steps_per_period,
            ..newton
        };
        if let Ok(mo) = orbit::solve(body, gait, m, &start) {
            set.insert(mo, Start::Mirror, omega, b);
        }
    }
    set
}
