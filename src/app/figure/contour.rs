//! The zero contour of a chart layer by marching squares (the xi_bar = 0 locus of Fig. 4):
//! straight segments between the zero crossings on the edges of each grid cell, linearly
//! interpolated, on whatever axes the chart has.

use crate::analysis::chart::{Chart, ChartPoint};

/// Segments of { value = 0 } over the cells whose four corners all have a value.
pub fn zero_segments(
    chart: &Chart,
    value: impl Fn(&ChartPoint) -> Option<f64>,
) -> Vec<[(f64, f64); 2]> {
    let spec = &chart.spec;
    let (nx, ny) = (spec.n_delta, spec.n_epsilon);
    let mut out = Vec::new();
    if nx < 2 || ny < 2 || chart.points.len() != nx * ny {
        return out;
    }
    let at = |i: usize, j: usize| value(chart.point(i, j)).filter(|v| v.is_finite());
    for j in 0..ny - 1 {
        for i in 0..nx - 1 {
            // Corners counter-clockwise from (i, j).
            let idx = [(i, j), (i + 1, j), (i + 1, j + 1), (i, j + 1)];
            let Some(v) = idx
                .iter()
                .map(|&(a, b)| at(a, b))
                .collect::<Option<Vec<f64>>>()
            else {
                continue;
            };
            let pos = |k: usize| (spec.delta_at(idx[k].0), spec.epsilon_at(idx[k].1));
            let mut crossings = Vec::with_capacity(4);
            for k in 0..4 {
                let (a, b) = (v[k], v[(k + 1) % 4]);
                if (a < 0.0) != (b < 0.0) {
                    let t = a / (a - b);
                    let (p, q) = (pos(k), pos((k + 1) % 4));
                    crossings.push((p.0 + t * (q.0 - p.0), p.1 + t * (q.1 - p.1)));
                }
            }
            for pair in crossings.chunks_exact(2) {
                out.push([pair[0], pair[1]]);
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::chart::{ChartSpec, Layers};
    use crate::analysis::floquet::Class;
    use std::time::Duration;

    #[test]
    fn the_zero_line_of_a_linear_field_is_found_exactly() {
        // value = x - 0.3 on [0, 1]^2: the segments lie on x = 0.3 and cover y in [0, 1].
        let spec = ChartSpec {
            delta: (0.0, 1.0),
            epsilon: (0.0, 1.0),
            n_delta: 6,
            n_epsilon: 5,
            layers: Layers::default(),
        };
        let mut points = Vec::new();
        for j in 0..5 {
            for i in 0..6 {
                let (x, y) = (spec.delta_at(i), spec.epsilon_at(j));
                points.push(ChartPoint {
                    delta: x,
                    epsilon: y,
                    max_abs: Some(1.0),
                    class: Class::Bounded,
                    xi_bar: Some(x - 0.3),
                    forcing: None,
                    amplitude: None,
                    amplitude_attracting: None,
                    full: None,
                });
            }
        }
        let chart = Chart {
            spec,
            points,
            elapsed: Duration::ZERO,
            threads: 1,
        };
        let segs = zero_segments(&chart, |p| p.xi_bar);
        assert_eq!(segs.len(), 4);
        let mut ys = Vec::new();
        for s in &segs {
            for p in s {
                assert!((p.0 - 0.3).abs() < 1e-12, "{s:?}");
                ys.push(p.1);
            }
        }
        let (lo, hi) = ys
            .iter()
            .fold((1.0f64, 0.0f64), |(l, h), &y| (l.min(y), h.max(y)));
        assert_eq!((lo, hi), (0.0, 1.0));
        assert!(zero_segments(&chart, |p| p.forcing).is_empty());
    }
}
