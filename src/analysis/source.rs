//! Where a point (delta, epsilon) of a chart gets its Hill equation from: directly
//! (nondimensional "hill" mode) or through the physical sleigh and the inverse map
//! ("sleigh" mode).

use super::hill::HillEquation;
use crate::model::body::Body;
use crate::model::inverse::{InverseError, PhysicalPoint, inverse, inverse_with_xi_bar};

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
