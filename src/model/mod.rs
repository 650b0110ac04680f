//! The physical model (paper section 2 and 3.1): body and added mass, the planar limit cycle
//! (harmonic balance, `eq:lc`, `eq:parameter_eqn`), the roll coefficients (`eq:delta`,
//! `eq:epsilon`, `eq:damping`, `eq:nonhom`), the inverse map (delta, epsilon) -> (A, Omega),
//! and the full nonlinear reduced equations (`eq:full`) with the Jacobian of their vector field.
//!
//! Pure code: no I/O, no terminal, no threads.

pub mod body;
pub mod full;
pub mod inverse;
pub mod limit_cycle;
pub mod roll;
pub mod sleigh;

use crate::numerics::ode::OdeError;

/// A model computation that cannot proceed; the message names the offending input and range.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ModelError {
    /// The body parameters are invalid.
    #[error(transparent)]
    Body(#[from] body::BodyError),
    /// A gait or simulation input is outside its valid range.
    #[error("{field} must be {range} (got {value})")]
    Input {
        /// Name of the input, e.g. `gait.omega`.
        field: &'static str,
        /// The valid range in words, e.g. "> 0".
        range: &'static str,
        /// The offending value.
        value: f64,
    },
    /// The harmonic balance has no finite solution for this body (e.g. C_u = 0).
    #[error("no planar limit cycle: {0}")]
    NoLimitCycle(&'static str),
    /// The ODE integrator failed. (Not a `#[source]`: the message already includes it, and a
    /// chained report would repeat it.)
    #[error("integration failed: {0}")]
    Ode(OdeError),
}

impl From<OdeError> for ModelError {
    fn from(e: OdeError) -> Self {
        ModelError::Ode(e)
    }
}

/// Check a finite value against a predicate, naming the field.
pub(crate) fn check(
    field: &'static str,
    value: f64,
    range: &'static str,
    ok: impl Fn(f64) -> bool,
) -> Result<(), ModelError> {
    if value.is_finite() && ok(value) {
        Ok(())
    } else {
        Err(ModelError::Input {
            field,
            range,
            value,
        })
    }
}
