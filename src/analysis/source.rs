//! Where a point of a chart gets its Hill equation from: a point (delta, epsilon) directly
//! (nondimensional "hill" mode) or through the physical sleigh and the inverse map
//! ("sleigh" mode), or a gait (A, Omega) through the forward map. [`GridSource`] is what a
//! chart sweep asks: the equation at a grid point (x, y), whatever the axes mean.

use super::hill::HillEquation;
use crate::model::ModelError;
use crate::model::body::Body;
use crate::model::inverse::{InverseError, PhysicalPoint, forward, inverse, inverse_with_xi_bar};
use crate::model::limit_cycle::Gait;

/// A chart's map from a grid point (x, y) to its Hill equation (None where the point has
/// none: unreachable, or not finite). The default axes are (delta, epsilon)
/// ([`EquationSource`]); the app layer's axes (the gait plane, any scenario field) implement it
/// too.
pub trait GridSource: Sync {
    /// The equation at the grid point (x, y).
    fn point_at(&self, x: f64, y: f64) -> Option<PointEquation>;

    /// Only the equation at (x, y): `point_at(x, y)`'s equation (what a chart's verdict and
    /// every layer but the full model need). Sources whose points carry more override it with
    /// a cheaper path.
    fn equation_at(&self, x: f64, y: f64) -> Option<HillEquation> {
        self.point_at(x, y).map(|p| p.equation)
    }

    /// What the full model `eq:full` needs at (x, y) besides the point: the body (an axis may
    /// vary it) and the settling run's initial roll. None outside sleigh mode.
    fn full_setup(&self, _x: f64, _y: f64) -> Option<FullSetup> {
        None
    }
}

/// The body and initial roll of a full-model analysis at one grid point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FullSetup {
    /// The validated body.
    pub body: Body,
    /// psi(0) of the settling run, rad.
    pub psi0: f64,
    /// dpsi/dtau(0) of the settling run.
    pub psidot0: f64,
}

impl FullSetup {
    /// The default psi(0) of the settling run, rad (a small roll off upright).
    pub const PSI0: f64 = 0.01;
    /// The default dpsi/dtau(0) of the settling run.
    pub const PSIDOT0: f64 = 0.0;
}

impl GridSource for EquationSource {
    /// x = delta, y = epsilon.
    fn point_at(&self, x: f64, y: f64) -> Option<PointEquation> {
        self.at(x, y).ok()
    }

    /// Hill mode without building the point (as [`EquationSource::at`] checks it).
    fn equation_at(&self, x: f64, y: f64) -> Option<HillEquation> {
        match self {
            EquationSource::Hill(template) => {
                let equation = HillEquation {
                    delta: x,
                    epsilon: y,
                    ..*template
                };
                (x.is_finite() && y.is_finite() && equation.validate().is_ok()).then_some(equation)
            }
            EquationSource::Sleigh(_) => self.point_at(x, y).map(|p| p.equation),
        }
    }

    /// Sleigh mode: the source's body, the default initial roll ([`FullSetup::PSI0`],
    /// [`FullSetup::PSIDOT0`]).
    fn full_setup(&self, _x: f64, _y: f64) -> Option<FullSetup> {
        match self {
            EquationSource::Sleigh(s) => Some(FullSetup {
                body: s.body,
                psi0: FullSetup::PSI0,
                psidot0: FullSetup::PSIDOT0,
            }),
            EquationSource::Hill(_) => None,
        }
    }
}

/// The Hill equation at one chart point, and (sleigh mode) the physical point behind it.
#[derive(Debug, Clone, PartialEq)]
pub struct PointEquation {
    /// The linearised roll equation `eq:non_hom_lin` at this point.
    pub equation: HillEquation,
    /// Sleigh mode: the gait (A, Omega), C_psi, limit cycle and roll coefficients of the point.
    pub physical: Option<PhysicalPoint>,
}

impl PointEquation {
    /// The point, or `Unreachable` naming the first non-finite coefficient.
    fn checked(
        equation: HillEquation,
        physical: Option<PhysicalPoint>,
        delta: f64,
        epsilon: f64,
    ) -> Result<PointEquation, Unreachable> {
        match equation.validate() {
            Ok(()) => Ok(PointEquation { equation, physical }),
            Err(e) => Err(Unreachable {
                delta,
                epsilon,
                reason: e.to_string(),
            }),
        }
    }
}

/// Sleigh mode: the physical body; each (delta, epsilon) goes through the inverse map.
#[derive(Debug, Clone, PartialEq)]
pub struct SleighSource {
    /// The validated body (its `params.c_psi` is the roll damping unless `xi_bar` is set).
    pub body: Body,
    /// None: use body.params.c_psi. Some(target): hold the mean damping xi_bar
    /// (`eq:avg_damping`), C_psi solved per point (it may come out negative).
    pub xi_bar: Option<f64>,
}

impl SleighSource {
    /// The forward map at a gait (A, Omega) (`eq:lc`, `eq:delta`, `eq:epsilon`): the limit
    /// cycle and roll coefficients with C_psi, or, when the mean damping is held, C_psi =
    /// (xi_bar Omega - xi_2 u_c) / xi_1 solved from `eq:avg_damping` as the inverse map does.
    pub fn at_gait(&self, gait: Gait) -> Result<PointEquation, ModelError> {
        let mut p = forward(&self.body, gait)?;
        if let Some(x) = self.xi_bar {
            p.c_psi = (x * gait.omega - self.body.xi2 * p.limit_cycle.u_c) / self.body.xi1;
            p.roll.xi0 = x;
        }
        let equation = HillEquation::from_roll(&p.roll);
        equation.validate().map_err(|_| {
            ModelError::NoLimitCycle("the roll equation is not finite at this gait")
        })?;
        Ok(PointEquation {
            equation,
            physical: Some(p),
        })
    }
}

/// No physical gait maps to (delta, epsilon) (sleigh mode), or the point is not a finite number.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("point (delta = {delta}, epsilon = {epsilon}) is unreachable: {reason}")]
pub struct Unreachable {
    /// delta of the point.
    pub delta: f64,
    /// epsilon of the point.
    pub epsilon: f64,
    /// Why (from the inverse map).
    pub reason: String,
}

/// How a chart point becomes a Hill equation.
#[derive(Debug, Clone, PartialEq)]
pub enum EquationSource {
    /// Nondimensional mode: the template's gamma, damping and forcing, with the point's delta and
    /// epsilon replacing the template's.
    Hill(HillEquation),
    /// Physical mode: (delta, epsilon) -> inverse map -> (A, Omega) -> gamma, xi(tau), C(tau).
    Sleigh(SleighSource),
}

impl EquationSource {
    /// The Hill equation at (delta, epsilon).
    pub fn at(&self, delta: f64, epsilon: f64) -> Result<PointEquation, Unreachable> {
        if !delta.is_finite() || !epsilon.is_finite() {
            return Err(Unreachable {
                delta,
                epsilon,
                reason: "delta and epsilon must be finite".into(),
            });
        }
        match self {
            EquationSource::Hill(template) => {
                let equation = HillEquation {
                    delta,
                    epsilon,
                    ..*template
                };
                PointEquation::checked(equation, None, delta, epsilon)
            }
            EquationSource::Sleigh(sleigh) => {
                let result = match sleigh.xi_bar {
                    None => inverse(&sleigh.body, delta, epsilon),
                    Some(x) => inverse_with_xi_bar(&sleigh.body, delta, epsilon, x),
                };
                let physical = result.map_err(|e| Unreachable {
                    delta,
                    epsilon,
                    reason: match e {
                        InverseError::Unreachable { reason, .. } => reason,
                        other => other.to_string(),
                    },
                })?;
                let mut equation = HillEquation::from_roll(&physical.roll);
                if let Some(x) = sleigh.xi_bar {
                    // Held exactly (the inverse map reproduces it to rounding).
                    equation.xi0 = x;
                }
                PointEquation::checked(equation, Some(physical), delta, epsilon)
            }
        }
    }

    /// True in sleigh mode (the inverse map runs per point).
    pub fn is_sleigh(&self) -> bool {
        matches!(self, EquationSource::Sleigh(_))
    }
}
