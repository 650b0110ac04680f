//! Class boundaries located on the edges of the drawn lattice (the chart's grid, or the
//! sub-grids of its refined squares). Where a categorical layer's category changes between two
//! neighbouring nodes, the boundary's crossing of the edge is the zero of the verdict's
//! continuous indicator (log10 max |λ|, [`indicator_crossing`]) where one changes sign there;
//! elsewhere (a boundary of `unreachable`, `no-orbit`, `capsizes`, between two unstable classes,
//! or the bounded edge of an undamped chart) the model is evaluated again along the edge and
//! the change of category bisected to a fraction of a pixel ([`locate`]). The chart's marching
//! squares draw the contour through these crossings, not through the edges' midpoints.
//!
//! The reduced model is cheap: its crossings are located to [`TOLERANCE_PX`]. A full-model
//! point costs an orbit search (milliseconds): its crossings are located to
//! [`FULL_TOLERANCE_PX`] within at most [`full_cap`] extra points (a crossing beyond the cap is
//! drawn at the edge's midpoint, and the figure's notes say how many).

use super::RefinedSquare;
use super::palette;
use crate::analysis::chart::{self, Chart, ChartPoint, Layers};
use crate::analysis::floquet::Class;
use crate::analysis::source::GridSource;
use crate::app::scenario::LayerName;
use std::collections::HashMap;

/// A node of the lattice in sub-grid units: grid node (i, j) is (i n, j n), the sub-node
/// (a, b) of the refined square at (i, j) is (i n + a, j n + b), n the sub-squares per side.
pub type Node = (usize, usize);

/// Where a reduced-model crossing is located to, at most, px from the true one.
pub const TOLERANCE_PX: f64 = 0.25;

/// Where a full-model crossing is located to, at most, px from the true one.
pub const FULL_TOLERANCE_PX: f64 = 0.5;

/// Most reduced-model points the bisection evaluates (a few microseconds each).
pub const MAX_REDUCED_POINTS: usize = 400_000;

/// Most full-model points the bisection evaluates for a chart of `n_points` grid points, and
/// most new points the refined squares' sub-grids evaluate on a full-model layer
/// ([`super::refine`]): as many as the chart itself (at least [`MIN_FULL_CAP`]), so a
/// full-model figure evaluates at most three times the points of its chart (the a-priori
/// estimate of `render`'s full-model chart, three times) or 2 x [`MIN_FULL_CAP`] more.
pub fn full_cap(n_points: usize) -> usize {
    n_points.max(MIN_FULL_CAP)
}

/// The full-model cap of a small chart: 1000 points, about 5 s of CPU.
pub const MIN_FULL_CAP: usize = 1000;

/// The located crossings of a chart figure.
#[derive(Debug, Clone, Default)]
pub struct Crossings {
    /// Sub-grid units per grid cell (the refined squares' sub-squares per side; 1 without).
    pub n: usize,
    /// The crossing on the edge between two neighbouring nodes, as the fraction of the edge
    /// from its first node (the two nodes in increasing order).
    pub at: HashMap<(Node, Node), f64>,
    /// Reduced-model points evaluated.
    pub reduced_points: usize,
    /// Full-model points evaluated.
    pub full_points: usize,
    /// Edges left at their midpoint (the full-model cap reached).
    pub unlocated: usize,
}

impl Crossings {
    /// The located crossing on the edge from `p` to `q`, as the fraction of the way from `p`.
    pub fn get(&self, p: Node, q: Node) -> Option<f64> {
        if p <= q {
            self.at.get(&(p, q)).copied()
        } else {
            self.at.get(&(q, p)).map(|t| 1.0 - t)
        }
    }
}

/// Where a class boundary crosses the edge from point `p` to point `q`, as a fraction of the
/// edge from `p`, from the verdict's continuous indicator: log10 max |λ| (of the reduced
/// equation, or of the full orbit where that verdict differs), interpolated linearly between
/// the two points. None where no indicator changes sign (a boundary of `unreachable`,
/// `no-orbit`, `capsizes`, between two unstable classes, or between bounded and unstable,
/// whose indicator is 0 on the bounded side).
pub fn indicator_crossing(p: &ChartPoint, q: &ChartPoint, layer: LayerName) -> Option<f64> {
    use crate::analysis::full_floquet::Agreement as A;
    let lg = |m: Option<f64>| m.filter(|v| *v > 0.0 && v.is_finite()).map(f64::log10);
    let reduced = (lg(p.max_abs), lg(q.max_abs));
    let full = (
        lg(p.full.and_then(|f| f.max_abs)),
        lg(q.full.and_then(|f| f.max_abs)),
    );
    let zero = |(a, b): (Option<f64>, Option<f64>)| match (a, b) {
        (Some(a), Some(b)) if a.abs() > 1e-7 && b.abs() > 1e-7 && (a > 0.0) != (b > 0.0) => {
            Some((a / (a - b)).clamp(0.0, 1.0))
        }
        _ => None,
    };
    match layer {
        LayerName::Stability => zero(reduced),
        LayerName::Full => zero(full),
        LayerName::Agreement => {
            let verdicts = |x: &ChartPoint| match x.full.and_then(|f| f.agreement) {
                Some(A::BothStable) => Some((false, false)),
                Some(A::BothUnstable) => Some((true, true)),
                Some(A::ReducedOnlyUnstable) => Some((true, false)),
                Some(A::FullOnlyUnstable) => Some((false, true)),
                Some(A::Capsizes) | None => None,
            };
            match (verdicts(p), verdicts(q)) {
                (Some(a), Some(b)) if a.0 != b.0 && a.1 == b.1 => zero(reduced),
                (Some(a), Some(b)) if a.0 == b.0 && a.1 != b.1 => zero(full),
                _ => None,
            }
        }
        _ => None,
    }
}

/// What the bisection along one edge evaluates.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Probe {
    /// Whether the point is reachable (the inverse map; the reduced model's cost).
    Reach,
    /// The layer's category, from the reduced model.
    Reduced,
    /// The layer's category, from the full model.
    Full,
}

/// An edge to bisect: its nodes, end points, the probe and the steps.
struct Edge {
    nodes: (Node, Node),
    p: ChartPoint,
    q: ChartPoint,
    probe: Probe,
    steps: u32,
    /// The steps the edge needs for the tolerance (before the caps): 0 where its midpoint is
    /// within the tolerance already.
    wanted: u32,
}

/// Bisection steps that bring an edge of `len_px` px to `tol` px (the midpoint of the last
/// interval is within half its length of the crossing).
fn steps_for(len_px: f64, tol: f64) -> u32 {
    if len_px.is_nan() || len_px <= 2.0 * tol {
        return 0;
    }
    ((len_px / (2.0 * tol)).log2().ceil() as u32).min(30)
}

/// Bisection steps of edges capped to `max` points in all: where they would take more, every
/// edge gets at most `max / edges` (none when that is 0: those crossings stay midpoints).
fn capped(steps: &mut [&mut u32], max: usize) {
    let want: usize = steps.iter().map(|s| **s as usize).sum();
    if want > max {
        let per = (max / steps.len().max(1)) as u32;
        for s in steps.iter_mut() {
            **s = (**s).min(per);
        }
    }
}

/// Locate the crossings of the boundaries without a continuous indicator on the drawn
/// lattice of a chart figure drawn at `size` px (the canvas: an upper bound of the plot), in
/// parallel. Continuous layers get none (their heat-map cells have no contour).
pub fn locate(
    chart: &Chart,
    refined: &[RefinedSquare],
    source: &dyn GridSource,
    layer: LayerName,
    size: (u32, u32),
) -> Crossings {
    use rayon::prelude::*;
    let spec = &chart.spec;
    let (nx, ny) = (spec.n_delta, spec.n_epsilon);
    let n = refined.first().map_or(1, |r| r.n);
    let mut out = Crossings {
        n,
        ..Crossings::default()
    };
    if palette::layer_scale(layer).is_some()
        || nx < 2
        || ny < 2
        || chart.points.len() != nx * ny
        || refined.iter().any(|r| r.n != n)
    {
        return out;
    }
    let key = |p: &ChartPoint| palette::category(p, layer).map(|(l, _)| l);
    // Edge length in px along x and y (the canvas over the grid: at least the plot's).
    let cell = (
        size.0 as f64 / (nx - 1) as f64 / n as f64,
        size.1 as f64 / (ny - 1) as f64 / n as f64,
    );
    let mut edges: HashMap<(Node, Node), Edge> = HashMap::new();
    let mut consider = |a: Node, b: Node, p: &ChartPoint, q: &ChartPoint| {
        if key(p) == key(q) || indicator_crossing(p, q, layer).is_some() {
            return;
        }
        let probe = if (p.class == Class::Unreachable) != (q.class == Class::Unreachable) {
            Probe::Reach
        } else if layer.is_full() {
            Probe::Full
        } else {
            Probe::Reduced
        };
        let tol = if probe == Probe::Full {
            FULL_TOLERANCE_PX
        } else {
            TOLERANCE_PX
        };
        let len = if a.1 == b.1 { cell.0 } else { cell.1 }
            * (a.0.abs_diff(b.0) + a.1.abs_diff(b.1)) as f64;
        let (nodes, p, q) = if a <= b {
            ((a, b), *p, *q)
        } else {
            ((b, a), *q, *p)
        };
        edges.entry(nodes).or_insert(Edge {
            nodes,
            p,
            q,
            probe,
            steps: steps_for(len, tol),
            wanted: steps_for(len, tol),
        });
    };
    if refined.is_empty() {
        for j in 0..ny {
            for i in 0..nx {
                let p = chart.point(i, j);
                if i + 1 < nx {
                    consider((i, j), (i + 1, j), p, chart.point(i + 1, j));
                }
                if j + 1 < ny {
                    consider((i, j), (i, j + 1), p, chart.point(i, j + 1));
                }
            }
        }
    } else {
        let m = n + 1;
        for r in refined.iter().filter(|r| r.points.len() == m * m) {
            let node = |a: usize, b: usize| (r.at.0 * n + a, r.at.1 * n + b);
            let pt = |a: usize, b: usize| &r.points[b * m + a];
            for b in 0..m {
                for a in 0..m {
                    if a + 1 < m {
                        consider(node(a, b), node(a + 1, b), pt(a, b), pt(a + 1, b));
                    }
                    if b + 1 < m {
                        consider(node(a, b), node(a, b + 1), pt(a, b), pt(a, b + 1));
                    }
                }
            }
        }
    }
    let mut edges: Vec<Edge> = edges.into_values().collect();
    edges.sort_by_key(|e| e.nodes);
    // The caps: fewer steps on every edge of a kind when its points would exceed them.
    let cap = |probe: Probe, max: usize, edges: &mut Vec<Edge>| {
        let mut mine: Vec<&mut u32> = edges
            .iter_mut()
            .filter(|e| e.probe == probe)
            .map(|e| &mut e.steps)
            .collect();
        capped(&mut mine, max);
    };
    cap(Probe::Full, full_cap(nx * ny), &mut edges);
    for probe in [Probe::Reach, Probe::Reduced] {
        cap(probe, MAX_REDUCED_POINTS, &mut edges);
    }
    let full_layers = Layers {
        full: true,
        ..Layers::default()
    };
    let located: Vec<Option<f64>> = edges
        .par_iter()
        .map(|e| {
            if e.steps == 0 {
                return None;
            }
            let same = |x: f64, y: f64| match e.probe {
                Probe::Reach => {
                    let v = chart::evaluate(source, x, y, Layers::default());
                    (v.class == Class::Unreachable) == (e.p.class == Class::Unreachable)
                }
                Probe::Reduced => {
                    key(&chart::evaluate(source, x, y, Layers::default())) == key(&e.p)
                }
                Probe::Full => key(&chart::evaluate(source, x, y, full_layers)) == key(&e.p),
            };
            let (mut lo, mut hi) = (0.0f64, 1.0f64);
            for _ in 0..e.steps {
                let t = 0.5 * (lo + hi);
                let x = e.p.delta + t * (e.q.delta - e.p.delta);
                let y = e.p.epsilon + t * (e.q.epsilon - e.p.epsilon);
                if same(x, y) {
                    lo = t;
                } else {
                    hi = t;
                }
            }
            Some(0.5 * (lo + hi))
        })
        .collect();
    for (e, t) in edges.iter().zip(located) {
        match (t, e.probe) {
            (Some(t), probe) => {
                out.at.insert(e.nodes, t);
                if probe == Probe::Full {
                    out.full_points += e.steps as usize;
                } else {
                    out.reduced_points += e.steps as usize;
                }
            }
            // Unlocated: left at the midpoint by the cap (not an edge short enough for it).
            (None, Probe::Full) if e.wanted > 0 => out.unlocated += 1,
            (None, _) => {}
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::{capped, steps_for};

    #[test]
    fn the_cap_bounds_the_points_evaluated() {
        let total = |v: &[u32]| v.iter().map(|s| *s as usize).sum::<usize>();
        for (steps, max) in [
            (vec![5u32; 100], 1000),
            (vec![5; 100], 250),
            (vec![5; 100], 99),
        ] {
            let mut v = steps.clone();
            let mut refs: Vec<&mut u32> = v.iter_mut().collect();
            capped(&mut refs, max);
            assert!(total(&v) <= max, "{} > {max}", total(&v));
            // Under the cap nothing changes; over it every edge gets the same share.
            if total(&steps) <= max {
                assert_eq!(v, steps);
            } else {
                assert!(v.iter().all(|s| *s as usize == max / steps.len()));
            }
        }
    }

    #[test]
    fn bisection_steps_reach_the_tolerance() {
        // 6 px to within 0.25 px: 6 / 2^4 / 2 = 0.19 px after 4 steps, 0.375 after 3.
        assert_eq!(steps_for(6.0, 0.25), 4);
        assert_eq!(steps_for(0.4, 0.25), 0);
        assert_eq!(steps_for(1.0, 0.25), 1);
    }
}
