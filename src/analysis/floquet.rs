//! Floquet analysis of the homogeneous Hill equation `eq:hom_lin` (with the `-xi` of ERRATA 4):
//! the monodromy matrix over one period 2 pi, its multipliers and the stability class.

pub use nalgebra::Complex;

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
