//! Where the full sleigh `eq:full` settles (beyond the paper): from the upright gait (the
//! harmonic-balance state at t = 0 with a small roll psi0) integrate whole periods T and
//! classify the Poincare map y_k = y(kT):
//!
//! - `capsized`: |psi| passed pi/2 (the body would lie on its side);
//! - `periodic`: the map converged (scaled step below [`CONVERGED`]), or it came within
//!   [`SAME_ORBIT`] of the stable periodic orbit already found (then `same_orbit`);
//! - `not-settled`: neither within [`MAX_PERIODS`] periods (quasi-periodic, period-2T or
//!   chaotic motion, or a convergence slower than that).
//!
//! A capsized motion is followed on past pi/2 ([`after_capsize`], `Settled::after_capsize`):
//! where it settles is a start for the orbit set ([`super::orbit_set`]), not a verdict.
//!
//! Distances use the nondimensional state (u / (2 Omega b), thetadot / (2 Omega),
//! psidot / (2 Omega), psi), max norm.

pub use super::orbit::distance;
use super::orbit::{PeriodicOrbit, period_while};
use crate::analysis::floquet::Class;
use crate::model::body::Body;
use crate::model::full::{PSI, State};
use crate::model::limit_cycle::Gait;
use std::f64::consts::FRAC_PI_2;

/// Periods integrated before a motion counts as not settled.
pub const MAX_PERIODS: usize = 300;
/// Scaled |y_k - y_{k-1}| below which the Poincare map has converged.
pub const CONVERGED: f64 = 1e-9;
/// Scaled distance below which the motion is on the orbit of the upright branch ([`super::branch`]).
pub const SAME_ORBIT: f64 = 1e-6;
/// Periods whose max |psi| is reported when the motion did not settle.
pub const LAST_PERIODS: usize = 4;

/// How the motion ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum SettledClass {
    /// The Poincare map converged to a fixed point (a T-periodic motion).
    Periodic,
    /// |psi| passed pi/2.
    Capsized,
    /// No convergence within [`MAX_PERIODS`] periods.
    NotSettled,
}

impl SettledClass {
    /// The contract spelling (`periodic`, `capsized`, `not-settled`).
    pub fn as_str(self) -> &'static str {
        match self {
            SettledClass::Periodic => "periodic",
            SettledClass::Capsized => "capsized",
            SettledClass::NotSettled => "not-settled",
        }
    }
}

impl std::fmt::Display for SettledClass {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// The outcome of [`settle`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Settled {
    /// How the motion ended.
    pub class: SettledClass,
    /// max |psi|, rad: periodic, the orbit's [`PeriodicOrbit::max_abs_psi`] where the motion
    /// reached the stable orbit found (`same_orbit`), else over one more period from the
    /// converged state (the periodic motion itself, without the transient); not settled, over the last [`LAST_PERIODS`]
    /// periods integrated; capsized, the |psi| at which it passed pi/2 (at the step where it
    /// did).
    pub max_abs_psi: f64,
    /// Periodic and within [`SAME_ORBIT`] of the orbit of the upright branch ([`super::branch`]).
    pub same_orbit: bool,
    /// Periods integrated.
    pub periods: usize,
    /// The last Poincare iterate y(kT) (periodic: on the periodic motion; not settled: where
    /// the motion was after [`MAX_PERIODS`]; capsized: where the motion followed on settled
    /// (`after_capsize`), else at the start of the period in which it passed pi/2).
    pub last: State,
    /// Capsized, and the motion followed on past pi/2 ([`after_capsize`]) settled: `last` is
    /// on where it went.
    pub after_capsize: bool,
}

/// Periods a capsized motion is followed on, while |psi| < pi ([`after_capsize`]).
pub const AFTER_CAPSIZE_PERIODS: usize = 40;
/// Scaled |y_k - y_{k-1}| below which the motion followed after a capsize counts as settled
/// (a start for Newton, which refines it).
pub const AFTER_CAPSIZE_CONVERGED: f64 = 1e-4;

/// Where a capsized motion goes: whole periods from the Poincare iterate `start` (at t = 0),
/// at most [`AFTER_CAPSIZE_PERIODS`], while |psi| < pi at every step (the body on its side, not
/// upside down); the iterate where the map converged to [`AFTER_CAPSIZE_CONVERGED`], if it did.
/// Past pi/2 `eq:full` still holds (the hull model does not, which is why the motion counts as
/// capsized), so this only finds a start for the orbit set: an orbit that rolls past pi/2 and
/// that the motion from the upright gait ends on.
pub fn after_capsize(body: &Body, gait: Gait, start: State, steps: usize) -> Option<State> {
    let steps = steps.max(8);
    let mut y = start;
    for _ in 0..AFTER_CAPSIZE_PERIODS {
        let prev = y;
        y = period_while(body, gait, &y, steps, |z| {
            z[PSI].abs() < std::f64::consts::PI
        })
        .ok()?;
        if distance(&y, &prev, gait.omega, body.params.b) < AFTER_CAPSIZE_CONVERGED {
            return Some(y);
        }
    }
    None
}

/// Integrate whole periods from `start` (at t = 0) with `steps` steps per period (the order-8
/// method of [`super::orbit`]) and
/// classify (see the module doc). `orbit`: the periodic orbit found for this gait, if any.
pub fn settle(
    body: &Body,
    gait: Gait,
    start: State,
    orbit: Option<&PeriodicOrbit>,
    steps: usize,
) -> Settled {
    let steps = steps.max(8);
    let b = body.params.b;
    let mut y = start;
    let mut maxima = [0.0f64; LAST_PERIODS];
    let recent = |maxima: &[f64; LAST_PERIODS], k: usize| {
        maxima[..k.min(LAST_PERIODS)]
            .iter()
            .fold(0.0f64, |m, v| m.max(*v))
    };
    let stable_orbit = orbit.filter(|o| o.class == Class::Stable);
    for k in 1..=MAX_PERIODS {
        let prev = y;
        let mut peak = y[PSI].abs();
        let end = period_while(body, gait, &y, steps, |z| {
            let a = z[PSI].abs();
            peak = peak.max(a);
            a <= FRAC_PI_2
        });
        y = match end {
            Ok(z) => z,
            Err(z) => {
                // Passed pi/2 (or the motion blew up to non-finite values).
                let a = z[PSI].abs();
                let on = a
                    .is_finite()
                    .then(|| after_capsize(body, gait, prev, steps));
                let on = on.flatten();
                return Settled {
                    class: SettledClass::Capsized,
                    max_abs_psi: if a.is_finite() { a } else { FRAC_PI_2 },
                    same_orbit: false,
                    periods: k,
                    last: on.unwrap_or(prev),
                    after_capsize: on.is_some(),
                };
            }
        };
        maxima[(k - 1) % LAST_PERIODS] = peak;
        let on_orbit =
            |y: &State, o: &PeriodicOrbit| distance(y, &o.y0, gait.omega, b) < SAME_ORBIT;
        let same = stable_orbit.filter(|o| on_orbit(&y, o));
        if let Some(o) = same {
            // On the stable orbit: the periodic motion is that orbit, whose max |psi| over a
            // period is known (no further period integrated).
            return Settled {
                class: SettledClass::Periodic,
                max_abs_psi: o.max_abs_psi,
                same_orbit: true,
                periods: k,
                last: y,
                after_capsize: false,
            };
        }
        if distance(&y, &prev, gait.omega, b) < CONVERGED {
            // The periodic motion's own max |psi| over one period from the converged state.
            let peak = super::orbit::max_abs_psi(body, gait, &y, steps);
            return Settled {
                class: SettledClass::Periodic,
                max_abs_psi: peak,
                same_orbit: orbit.is_some_and(|o| on_orbit(&y, o)),
                periods: k,
                last: y,
                after_capsize: false,
            };
        }
    }
    Settled {
        class: SettledClass::NotSettled,
        max_abs_psi: recent(&maxima, MAX_PERIODS),
        same_orbit: false,
        periods: MAX_PERIODS,
        last: y,
        after_capsize: false,
    }
}
