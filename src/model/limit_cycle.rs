//! The planar limit cycle by harmonic balance: `eq:lc` and `eq:parameter_eqn` (a-e), with
//! ERRATA 1 (`2 Omega beta_s sigma_4` on the left of (e)).

use serde::{Deserialize, Serialize};

/// The periodic yaw torque A sin(Omega t) (`eq:full`, Gamma).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Gait {
    /// Torque amplitude A, N m.
    pub amplitude: f64,
    /// Torque angular frequency Omega, rad/s.
    pub omega: f64,
}

/// u(t) = u_c + alpha_s sin(2 Omega t) + alpha_c cos(2 Omega t),
/// thetadot(t) = beta_s sin(Omega t) + beta_c cos(Omega t)  (`eq:lc`).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct LimitCycle {
    /// Mean forward speed u_c, m/s.
    pub u_c: f64,
    /// sin(2 Omega t) coefficient of u, m/s.
    pub alpha_s: f64,
    /// cos(2 Omega t) coefficient of u, m/s.
    pub alpha_c: f64,
    /// sin(Omega t) coefficient of the yaw rate, rad/s.
    pub beta_s: f64,
    /// cos(Omega t) coefficient of the yaw rate, rad/s.
    pub beta_c: f64,
}
