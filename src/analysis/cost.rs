//! A-priori work of one chart point (before any work): the Magnus steps
//! [`integrate::spectrum_within`] takes at most within the chart's per-point budget
//! [`integrate::CHART_MAX_STEPS`], from the same quantities that drive it (the frequency scale
//! of the equation, the interval integrated). Callers turn counts into time with a measured
//! cost per step (`app::budget`).

use super::integrate::{self, Coefficients};

/// The Magnus steps a chart point of these coefficients takes at most: its calibrated first
/// pass and a refinement (twice the first pass, at most the budget) where few steps suffice;
/// else the doubling passes, the whole budget (0 when even the first two passes do not fit: the
/// point is `unresolved` at once).
pub fn chart_point_steps(c: &Coefficients) -> f64 {
    let (_, _, w, length) = integrate::spectrum_setup(c);
    let budget = integrate::CHART_MAX_STEPS as f64;
    let first = integrate::steps_for(w, length, integrate::BASE_DENSITY);
    if first <= integrate::A_PRIORI_MAX {
        return (2.0 * integrate::table_steps(first) as f64).min(budget);
    }
    // The doubling passes start at DOUBLING_START steps, at most h sqrt(w + 1) =
    // MAX_STEP_SCALE a step, and need two passes within the budget.
    let least = length * (w + 1.0).sqrt() / integrate::MAX_STEP_SCALE;
    if !least.is_finite() || 3.0 * least.max(integrate::DOUBLING_START as f64) > budget {
        return 0.0;
    }
    budget
}
