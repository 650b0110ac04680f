//! The Hill equation of the roll angle, `eq:non_hom_lin` (with ERRATA 4 applied):
//!
//! psi'' + xi(tau) psi' + (delta + epsilon cos(tau - gamma)) psi = C(tau),
//!
//! with period 2 pi in tau = 2 Omega t, damping xi(tau) = xi0 + xi_cos cos tau + xi_sin sin tau
//! (`eq:compact_damping`) and forcing C(tau) as harmonics at tau/2 and 3 tau/2 (`eq:nonhom`).
//! Every analysis (Floquet, charts, curves, responses) consumes this one type.

use crate::model::roll::RollCoefficients;
use serde::{Deserialize, Serialize};

/// A Hill equation coefficient that is not a finite number.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("hill.{field} must be finite (got {value})")]
pub struct HillError {
    /// The offending field (e.g. `delta`, `forcing.c1`).
    pub field: &'static str,
    /// Its value.
    pub value: f64,
}

/// The nonhomogeneous term C(tau) of `eq:nonhom`:
/// C(tau) = c1 cos(tau/2) + s1 sin(tau/2) + c3 cos(3 tau/2) + s3 sin(3 tau/2).
/// Units: rad (nondimensional time), like psi''.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Forcing {
    /// Coefficient of cos(tau/2) (nu_{c,1} in the paper).
    pub c1: f64,
    /// Coefficient of sin(tau/2) (nu_{s,1}).
    pub s1: f64,
    /// Coefficient of cos(3 tau/2) (nu_{c,3}).
    pub c3: f64,
    /// Coefficient of sin(3 tau/2) (nu_{s,3}).
    pub s3: f64,
}

impl Forcing {
    /// C(tau).
    #[inline]
    pub fn at(&self, tau: f64) -> f64 {
        let (s, c) = (0.5 * tau).sin_cos();
        let (s3, c3) = (1.5 * tau).sin_cos();
        self.c1 * c + self.s1 * s + self.c3 * c3 + self.s3 * s3
    }

    /// Amplitude C1 = sqrt(c1^2 + s1^2) of the tau/2 harmonic.
    pub fn c1_amplitude(&self) -> f64 {
        self.c1.hypot(self.s1)
    }

    /// Amplitude C3 = sqrt(c3^2 + s3^2) of the 3 tau/2 harmonic.
    pub fn c3_amplitude(&self) -> f64 {
        self.c3.hypot(self.s3)
    }

    /// True when every harmonic is zero (the homogeneous equation).
    pub fn is_zero(&self) -> bool {
        self.c1 == 0.0 && self.s1 == 0.0 && self.c3 == 0.0 && self.s3 == 0.0
    }
}

/// psi'' + xi(tau) psi' + (delta + epsilon cos(tau - gamma)) psi = C(tau), period 2 pi.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct HillEquation {
    /// delta: squared natural frequency of the roll in units of 2 Omega (`eq:delta`).
    pub delta: f64,
    /// epsilon: amplitude of the parametric excitation (`eq:epsilon`).
    pub epsilon: f64,
    /// gamma: phase of the parametric excitation, rad (`eq:epsilon`, atan2 per ERRATA 2).
    pub gamma: f64,
    /// xi0: mean damping, equal to xi_bar of `eq:avg_damping`.
    pub xi0: f64,
    /// Coefficient of cos(tau) in xi(tau).
    pub xi_cos: f64,
    /// Coefficient of sin(tau) in xi(tau).
    pub xi_sin: f64,
    /// The nonhomogeneous term C(tau).
    pub forcing: Forcing,
}

impl HillEquation {
    /// The undamped, unforced Mathieu equation psi'' + (delta + epsilon cos tau) psi = 0.
    pub fn mathieu(delta: f64, epsilon: f64) -> Self {
        Self {
            delta,
            epsilon,
            ..Self::default()
        }
    }

    /// The equation of the physical sleigh at one point: `eq:non_hom_lin` with the closed forms
    /// `eq:delta`, `eq:epsilon`, `eq:compact_damping` and `eq:nonhom` already evaluated.
    pub fn from_roll(roll: &RollCoefficients) -> Self {
        Self {
            delta: roll.delta,
            epsilon: roll.epsilon,
            gamma: roll.gamma,
            xi0: roll.xi0,
            xi_cos: roll.xi_cos,
            xi_sin: roll.xi_sin,
            forcing: Forcing {
                c1: roll.c1,
                s1: roll.s1,
                c3: roll.c3,
                s3: roll.s3,
            },
        }
    }

    /// Ok when every coefficient is finite; otherwise the first non-finite field.
    pub fn validate(&self) -> Result<(), HillError> {
        let f = &self.forcing;
        let values = [
            self.delta,
            self.epsilon,
            self.gamma,
            self.xi0,
            self.xi_cos,
            self.xi_sin,
            f.c1,
            f.s1,
            f.c3,
            f.s3,
        ];
        // The common case without naming a field (the chart asks once per point), without a
        // branch per value.
        if values.iter().fold(true, |ok, x| ok & x.is_finite()) {
            return Ok(());
        }
        let fields = [
            ("delta", self.delta),
            ("epsilon", self.epsilon),
            ("gamma", self.gamma),
            ("xi0", self.xi0),
            ("xi_cos", self.xi_cos),
            ("xi_sin", self.xi_sin),
            ("forcing.c1", self.forcing.c1),
            ("forcing.s1", self.forcing.s1),
            ("forcing.c3", self.forcing.c3),
            ("forcing.s3", self.forcing.s3),
        ];
        match fields.iter().find(|(_, v)| !v.is_finite()) {
            Some(&(field, value)) => Err(HillError { field, value }),
            None => Ok(()),
        }
    }

    /// The period of the coefficients in tau.
    pub const PERIOD: f64 = std::f64::consts::TAU;

    /// Stiffness k(tau) = delta + epsilon cos(tau - gamma).
    #[inline]
    pub fn stiffness(&self, tau: f64) -> f64 {
        self.delta + self.epsilon * (tau - self.gamma).cos()
    }

    /// Damping xi(tau) = xi0 + xi_cos cos tau + xi_sin sin tau.
    #[inline]
    pub fn damping(&self, tau: f64) -> f64 {
        let (s, c) = tau.sin_cos();
        self.xi0 + self.xi_cos * c + self.xi_sin * s
    }

    /// Mean damping over one period (= xi0): `eq:avg_damping`.
    pub fn xi_bar(&self) -> f64 {
        self.xi0
    }

    /// The same equation without the nonhomogeneous term.
    pub fn homogeneous(&self) -> Self {
        Self {
            forcing: Forcing::default(),
            ..*self
        }
    }

    /// True when every coefficient is finite.
    pub fn is_finite(&self) -> bool {
        self.validate().is_ok()
    }
}
