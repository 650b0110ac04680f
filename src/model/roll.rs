//! The roll coefficients of the linearised roll equation `eq:non_hom_lin`: `eq:delta`,
//! `eq:epsilon`, `eq:damping` (`eq:compact_damping`), `eq:nonhom`, with ERRATA 2-6 applied.

use serde::{Deserialize, Serialize};

/// psi'' + xi(tau) psi' + (delta + epsilon cos(tau - gamma)) psi = C(tau), tau = 2 Omega t.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct RollCoefficients {
    /// `eq:delta`.
    pub delta: f64,
    /// `eq:epsilon`.
    pub epsilon: f64,
    /// atan2(gamma_s, gamma_c), rad (ERRATA 2).
    pub gamma: f64,
    /// Constant part of xi(tau) (= xi_bar, `eq:avg_damping`).
    pub xi0: f64,
    /// cos(tau) coefficient of xi(tau).
    pub xi_cos: f64,
    /// sin(tau) coefficient of xi(tau).
    pub xi_sin: f64,
    /// C(tau) coefficient of cos(tau/2).
    pub c1: f64,
    /// C(tau) coefficient of sin(tau/2).
    pub s1: f64,
    /// C(tau) coefficient of cos(3 tau/2).
    pub c3: f64,
    /// C(tau) coefficient of sin(3 tau/2).
    pub s3: f64,
}
