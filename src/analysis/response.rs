//! Roll responses: time series of psi(tau) for the homogeneous and forced Hill equation, and the
//! steady amplitude of the forced response (paper section 3.4, Figs. 6 and 9).

/// A sampled roll trajectory. All three vectors have the same length.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Trajectory {
    /// Nondimensional time tau = 2 Omega t.
    pub tau: Vec<f64>,
    /// Roll angle psi, rad.
    pub psi: Vec<f64>,
    /// d psi / d tau.
    pub psi_dot: Vec<f64>,
}
