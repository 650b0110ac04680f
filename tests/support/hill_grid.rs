//! Hill equations on a grid of (delta, epsilon), shared by the chart-kernel tests.

use sleigh_roll::analysis::hill::HillEquation;

/// Equations on an nd x ne grid of (delta, epsilon) (rows of epsilon, delta varying fastest)
/// with the damping and forcing of `base`.
pub fn grid(
    base: HillEquation,
    d: (f64, f64),
    e: (f64, f64),
    nd: usize,
    ne: usize,
) -> Vec<HillEquation> {
    let mut v = Vec::with_capacity(nd * ne);
    for j in 0..ne {
        for i in 0..nd {
            v.push(HillEquation {
                delta: d.0 + (d.1 - d.0) * i as f64 / (nd - 1) as f64,
                epsilon: e.0 + (e.1 - e.0) * j as f64 / (ne - 1) as f64,
                ..base
            });
        }
    }
    v
}
