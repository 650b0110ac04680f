//! Floquet analysis of the homogeneous Hill equation `eq:hom_lin` (with the `-xi` of ERRATA 4):
//! the monodromy matrix over one period 2 pi, its multipliers and the stability class.

pub use nalgebra::Complex;

use super::hill::HillEquation;
use super::integrate::{self, Coefficients};

/// Stability class of the upright roll at one point.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Class {
    /// Both |lambda| < 1: asymptotically stable.
    Stable,
    /// Undamped, |lambda| = 1 and semisimple: bounded (Lyapunov stable).
    Bounded,
    /// A real multiplier > 1: grows with a T-periodic pattern.
    UnstableT,
    /// A real multiplier < -1: grows with a 2T-periodic pattern.
    UnstableTwoT,
    /// A complex pair outside the unit circle (only with negative mean damping).
    UnstableComplex,
    /// Sleigh mode only: no physical (A, Omega) maps to this (delta, epsilon).
    Unreachable,
}

impl Class {
    /// The contract spelling used in CSV and JSON output.
    pub fn as_str(self) -> &'static str {
        match self {
            Class::Stable => "stable",
            Class::Bounded => "bounded",
            Class::UnstableT => "unstable-T",
            Class::UnstableTwoT => "unstable-2T",
            Class::UnstableComplex => "unstable-complex",
            Class::Unreachable => "unreachable",
        }
    }

    /// True for the three unstable classes.
    pub fn is_unstable(self) -> bool {
        matches!(
            self,
            Class::UnstableT | Class::UnstableTwoT | Class::UnstableComplex
        )
    }
}

impl std::fmt::Display for Class {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// Everything Floquet theory says about one Hill equation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FloquetResult {
    /// Monodromy matrix M = Phi(2 pi); columns are the solutions from (1, 0) and (0, 1):
    /// `monodromy[row][col]`.
    pub monodromy: [[f64; 2]; 2],
    /// The two Floquet multipliers (eigenvalues of M), larger modulus first.
    pub multipliers: [Complex<f64>; 2],
    /// Floquet exponents mu = ln(lambda) / (2 pi) (principal branch), same order.
    pub exponents: [Complex<f64>; 2],
    /// max |lambda|.
    pub max_abs: f64,
    /// tr M.
    pub trace: f64,
    /// det M (Abel: exp(-2 pi xi0)).
    pub det: f64,
    /// Stability class.
    pub class: Class,
}

/// | |lambda| - 1 | below which an equation with zero mean damping (det M = 1 by Abel's
/// identity) is classified `Bounded`: the integrator's accuracy, with margin.
pub const BOUNDED_TOLERANCE: f64 = 1e-9;

/// The Floquet analysis of `eq` (the forcing is ignored: stability is a property of the
/// homogeneous equation `eq:hom_lin`). Accurate to about 1e-10 relative in max |lambda| over
/// delta in [-0.5, 6.5], epsilon in [0, 2], |xi0|, |xi_cos|, |xi_sin| <= 1.
///
/// Coefficients must be finite (see [`HillEquation::validate`]); otherwise the result holds NaN.
pub fn floquet(eq: &HillEquation) -> FloquetResult {
    let m = integrate::monodromy_of(&Coefficients::of(eq));
    from_monodromy([[m[0], m[1]], [m[2], m[3]]], eq.xi0 == 0.0)
}

/// Multipliers, exponents and class of a monodromy matrix. `zero_mean_damping`: the equation has
/// xi0 = 0 exactly, so det M = 1 and multipliers on the unit circle (within
/// [`BOUNDED_TOLERANCE`]) mean `Bounded`.
pub fn from_monodromy(monodromy: [[f64; 2]; 2], zero_mean_damping: bool) -> FloquetResult {
    let [[a, b], [c, d]] = monodromy;
    let trace = a + d;
    let det = a * d - b * c;
    let (multipliers, max_abs) = multipliers(trace, det);
    let exponents =
        multipliers.map(|l| Complex::new(l.norm().ln(), l.im.atan2(l.re)) / std::f64::consts::TAU);
    let class = classify(trace, det, zero_mean_damping);
    FloquetResult {
        monodromy,
        multipliers,
        exponents,
        max_abs,
        trace,
        det,
        class,
    }
}

/// The roots of lambda^2 - trace lambda + det = 0, larger modulus first, and max |lambda|.
/// Real roots use the cancellation-free pair lambda1 = tr/2 + sign(tr) sqrt(disc),
/// lambda2 = det / lambda1; a complex pair has modulus sqrt(det).
pub fn multipliers(trace: f64, det: f64) -> ([Complex<f64>; 2], f64) {
    let half = 0.5 * trace;
    let disc = half * half - det;
    if disc >= 0.0 {
        let l1 = half + half.signum() * disc.sqrt();
        let l2 = if l1 != 0.0 { det / l1 } else { 0.0 };
        ([Complex::new(l1, 0.0), Complex::new(l2, 0.0)], l1.abs())
    } else {
        let im = (-disc).sqrt();
        (
            [Complex::new(half, im), Complex::new(half, -im)],
            det.max(0.0).sqrt(),
        )
    }
}

/// The stability class from tr M and det M (see [`Class`]).
pub fn classify(trace: f64, det: f64, zero_mean_damping: bool) -> Class {
    let (lambda, max_abs) = multipliers(trace, det);
    if zero_mean_damping && (max_abs - 1.0).abs() < BOUNDED_TOLERANCE {
        return Class::Bounded;
    }
    if max_abs < 1.0 {
        return Class::Stable;
    }
    if lambda[0].im != 0.0 {
        Class::UnstableComplex
    } else if lambda[0].re > 0.0 {
        Class::UnstableT
    } else {
        Class::UnstableTwoT
    }
}

/// max |lambda| and class only (the chart's hot path): the phase gamma is dropped when there is
/// no periodic damping, since it only shifts time.
pub fn stability(eq: &HillEquation) -> (f64, Class) {
    let (trace, det) = integrate::trace_det(&Coefficients::of(eq));
    let (_, max_abs) = multipliers(trace, det);
    (max_abs, classify(trace, det, eq.xi0 == 0.0))
}
