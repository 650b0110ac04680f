//! Where a point (delta, epsilon) of a chart gets its Hill equation from: directly
//! (nondimensional "hill" mode) or through the physical sleigh and the inverse map
//! ("sleigh" mode).

use super::hill::HillEquation;

/// The Hill equation at one chart point, and (sleigh mode) the physical point behind it.
#[derive(Debug, Clone, PartialEq)]
pub struct PointEquation {
    /// The linearised roll equation `eq:non_hom_lin` at this point.
    pub equation: HillEquation,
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
                if let Err(e) = equation.validate() {
                    return Err(Unreachable {
                        delta,
                        epsilon,
                        reason: e.to_string(),
                    });
                }
                Ok(PointEquation { equation })
            }
        }
    }

    /// True in sleigh mode (the inverse map runs per point).
    pub fn is_sleigh(&self) -> bool {
        false
    }
}
