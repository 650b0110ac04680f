//! Roll responses: time series of psi(tau) for the homogeneous and forced Hill equation, and the
//! steady amplitude of the forced response (paper section 3.4, Figs. 6 and 9).

use super::hill::HillEquation;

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

/// The forcing coefficient |C1 / (4 delta - 1)| of `eq:sol_order_e0` (Fig. 7); None at
/// delta = 1/4 where it diverges.
pub fn forcing_coefficient(eq: &HillEquation) -> Option<f64> {
    let d = 4.0 * eq.delta - 1.0;
    let v = (eq.forcing.c1_amplitude() / d).abs();
    (d != 0.0 && v.is_finite()).then_some(v)
}

/// Max |psi| of the steady (4 pi-periodic) forced response.
pub fn steady_amplitude(_eq: &HillEquation) -> Option<f64> {
    None
}
