//! Stability charts: a sweep over a (delta, epsilon) grid (Figs. 3, 4, 5, 7, 9).

use super::floquet::Class;

/// One grid point of a chart. Layer values are `None` where they are undefined
/// (e.g. an unreachable point in sleigh mode); never NaN.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChartPoint {
    /// delta of this point.
    pub delta: f64,
    /// epsilon of this point.
    pub epsilon: f64,
    /// max |lambda| of the monodromy (None if unreachable).
    pub max_abs: Option<f64>,
    /// Stability class (`Unreachable` outside the reachable region in sleigh mode).
    pub class: Class,
    /// Mean damping xi_bar (Fig. 4's black curve is its zero locus).
    pub xi_bar: Option<f64>,
    /// Forcing coefficient |C1 / (4 delta - 1)| (Fig. 7).
    pub forcing: Option<f64>,
    /// Steady forced-response amplitude of psi, rad (Fig. 9).
    pub amplitude: Option<f64>,
}
