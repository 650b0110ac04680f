//! Stability charts: a sweep over a (delta, epsilon) grid (Figs. 3, 4, 5, 7, 9), in parallel with
//! rayon, cancellable, with progress and progressive refinement (coarse grid first).
//!
//! The grid is over two axes x and y: (delta, epsilon) by default, anything else through a
//! [`GridSource`] (the gait plane (A, Omega), a body parameter against epsilon, ...). The
//! field names `delta` / `epsilon` of [`ChartSpec`] and [`ChartPoint`] are the x / y grid
//! coordinates; they are delta and epsilon on the default axes.

use super::floquet::{self, ChartStability, Class};
use super::full_floquet::{self, Agreement, FullOptions};
use super::hill::HillEquation;
use super::response;
use super::settle::SettledClass;
use super::source::{GridSource, PointEquation};
use rayon::prelude::*;
use std::ops::Range;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::{Duration, Instant};

/// One grid point of a chart. Layer values are `None` where they are undefined
/// (e.g. an unreachable point in sleigh mode); never NaN.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChartPoint {
    /// delta of this point (the x coordinate on other axes).
    pub delta: f64,
    /// epsilon of this point (the y coordinate on other axes).
    pub epsilon: f64,
    /// max |lambda| of the monodromy (None if unreachable, and None with class `Overflow` beyond
    /// the f64 range, which takes mean damping below about -225). Never NaN or infinite.
    pub max_abs: Option<f64>,
    /// Stability class (`Unreachable` outside the reachable region in sleigh mode).
    pub class: Class,
    /// Mean damping xi_bar (Fig. 4's black curve is its zero locus).
    pub xi_bar: Option<f64>,
    /// Forcing coefficient |C1 / (4 delta - 1)| (Fig. 7).
    pub forcing: Option<f64>,
    /// Amplitude of the 4 pi-periodic forced response of psi, rad (Fig. 9), wherever it exists
    /// (M(4 pi) - I invertible), attracting or not.
    pub amplitude: Option<f64>,
    /// Whether that response attracts (asymptotically stable homogeneous equation); None where
    /// `amplitude` is None.
    pub amplitude_attracting: Option<bool>,
    /// The full model `eq:full` at this point ([`Layers::full`], sleigh mode, reachable points).
    pub full: Option<FullPoint>,
}

/// The full model at one chart point (beyond the paper, [`full_floquet::analyse`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FullPoint {
    /// Class of the upright branch of `eq:full` over T (None: no branch).
    pub class: Option<Class>,
    /// max |multiplier| of that orbit over T (None: no orbit found).
    pub max_abs: Option<f64>,
    /// How the motion from the upright gait settled.
    pub settled: SettledClass,
    /// max |psi| of the settled motion over its last periods, rad (capsized: the |psi| at which
    /// it passed pi/2).
    pub roll_max_abs_psi: Option<f64>,
    /// The reduced and the full verdicts compared (`capsizes` where the upright branch rolls
    /// past pi/2 or there is none).
    pub agreement: Option<Agreement>,
    /// How many distinct periodic orbits were found ([`super::orbit_set`]).
    pub orbits: usize,
}

impl FullPoint {
    /// The CSV / readout spelling of [`FullPoint::class`] (`no-orbit` where none was found).
    pub fn class_str(&self) -> &'static str {
        self.class.map(Class::as_str).unwrap_or("no-orbit")
    }
}

/// Which optional values each point carries (max |lambda| and the class always).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Layers {
    /// Mean damping xi_bar.
    pub xi_bar: bool,
    /// Forcing coefficient |C1 / (4 delta - 1)|.
    pub forcing: bool,
    /// Forced-response amplitude (costs a harmonic balance per point).
    pub amplitude: bool,
    /// The full model: periodic orbit of `eq:full`, settled motion, agreement (costs a Newton
    /// shooting and up to [`super::settle::MAX_PERIODS`] periods per point; sleigh mode).
    pub full: bool,
}

/// The grid: `n_delta` x `n_epsilon` points, endpoints included.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChartSpec {
    /// (min, max) of delta (of x on other axes).
    pub delta: (f64, f64),
    /// (min, max) of epsilon (of y on other axes).
    pub epsilon: (f64, f64),
    /// Points along delta (x) (>= 1).
    pub n_delta: usize,
    /// Points along epsilon (y) (>= 1).
    pub n_epsilon: usize,
    /// Optional layers.
    pub layers: Layers,
}

fn grid_value((lo, hi): (f64, f64), n: usize, i: usize) -> f64 {
    if n <= 1 {
        lo
    } else if i + 1 == n {
        hi
    } else {
        lo + (hi - lo) * (i as f64 / (n - 1) as f64)
    }
}

impl ChartSpec {
    /// Number of grid points.
    pub fn len(&self) -> usize {
        self.n_delta * self.n_epsilon
    }

    /// True when the grid has no points.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// delta of column `i`.
    pub fn delta_at(&self, i: usize) -> f64 {
        grid_value(self.delta, self.n_delta, i)
    }

    /// epsilon of row `j`.
    pub fn epsilon_at(&self, j: usize) -> f64 {
        grid_value(self.epsilon, self.n_epsilon, j)
    }

    /// The same window with about `factor` times fewer points along each axis (at least 2 per
    /// axis when the original has 2 or more): the coarse pass of progressive refinement.
    pub fn coarsened(&self, factor: usize) -> ChartSpec {
        let f = factor.max(1);
        let shrink = |n: usize| if n <= 2 { n } else { ((n - 1) / f + 1).max(2) };
        ChartSpec {
            n_delta: shrink(self.n_delta),
            n_epsilon: shrink(self.n_epsilon),
            ..*self
        }
    }
}

/// A computed chart: `points` row-major, index = j_epsilon * n_delta + i_delta.
#[derive(Debug, Clone, PartialEq)]
pub struct Chart {
    /// The grid.
    pub spec: ChartSpec,
    /// One point per grid node.
    pub points: Vec<ChartPoint>,
    /// Wall time of the sweep.
    pub elapsed: Duration,
    /// Rayon threads available to the sweep.
    pub threads: usize,
}

impl Chart {
    /// The point at column `i_delta`, row `j_epsilon` (panics when out of the grid).
    pub fn point(&self, i_delta: usize, j_epsilon: usize) -> &ChartPoint {
        &self.points[j_epsilon * self.spec.n_delta + i_delta]
    }

    /// The grid point nearest to (delta, epsilon) (clamped to the window); None if empty.
    pub fn nearest(&self, delta: f64, epsilon: f64) -> Option<&ChartPoint> {
        if self.points.is_empty() {
            return None;
        }
        let idx = |(lo, hi): (f64, f64), n: usize, v: f64| -> usize {
            if n <= 1 || hi == lo || !v.is_finite() {
                return 0;
            }
            let t = ((v - lo) / (hi - lo) * (n - 1) as f64).round();
            t.clamp(0.0, (n - 1) as f64) as usize
        };
        let i = idx(self.spec.delta, self.spec.n_delta, delta);
        let j = idx(self.spec.epsilon, self.spec.n_epsilon, epsilon);
        Some(self.point(i, j))
    }

    /// Number of points per class, in the order of `classes`.
    pub fn count(&self, class: Class) -> usize {
        self.points.iter().filter(|p| p.class == class).count()
    }
}

pub use super::cancel::Cancelled;

/// Points per parallel task (and per progress report): their verdicts are integrated together,
/// grouped by step count, several at a time (256 rather than 64: the refinement passes' step
/// counts spread over the ladder, and fewer groups are then padded).
const CHUNK: usize = 256;

/// Points per parallel work item with the full model.
const FULL_CHUNK: usize = 4;

/// Number of rayon threads a sweep uses (for the `--stats` line).
pub fn threads() -> usize {
    rayon::current_num_threads()
}

/// Evaluate one point of a chart: the grid point (delta, epsilon) = (x, y) of `source`.
pub fn evaluate(source: &dyn GridSource, delta: f64, epsilon: f64, layers: Layers) -> ChartPoint {
    let eq = source.equation_at(delta, epsilon);
    let verdict = eq.as_ref().map(|e| (e, floquet::chart_stability(e)));
    finish(source, delta, epsilon, layers, verdict)
}

/// A point whose stability verdict is known (None: no equation there, unreachable): the
/// layers and the point as [`evaluate`] gives it.
fn finish(
    source: &dyn GridSource,
    delta: f64,
    epsilon: f64,
    layers: Layers,
    verdict: Option<(&HillEquation, ChartStability)>,
) -> ChartPoint {
    let unreachable = ChartPoint {
        delta,
        epsilon,
        max_abs: None,
        class: Class::Unreachable,
        xi_bar: None,
        forcing: None,
        amplitude: None,
        amplitude_attracting: None,
        full: None,
    };
    let Some((eq, verdict)) = verdict else {
        return unreachable;
    };
    let (max_abs, class) = (verdict.max_abs, verdict.class);
    if class == Class::Unresolved {
        return ChartPoint {
            class,
            xi_bar: layers.xi_bar.then_some(eq.xi_bar()),
            ..unreachable
        };
    }
    if max_abs.is_nan() {
        return unreachable;
    }
    let finite = |v: Option<f64>| v.filter(|x| x.is_finite());
    let response = match verdict.multipliers {
        Some(lambda) if layers.amplitude => response::forced_response_with(eq, &lambda, class),
        _ => None,
    };
    ChartPoint {
        delta,
        epsilon,
        max_abs: finite(Some(max_abs)),
        class,
        xi_bar: finite(layers.xi_bar.then_some(eq.xi_bar())),
        forcing: if layers.forcing {
            finite(response::forcing_coefficient(eq))
        } else {
            None
        },
        amplitude: finite(response.map(|r| r.amplitude)),
        amplitude_attracting: response.map(|r| r.attracting),
        // The full model needs the point behind the equation (sleigh mode: the body and
        // gait); it costs milliseconds, beside which asking the source again is nothing.
        full: if layers.full {
            source
                .point_at(delta, epsilon)
                .and_then(|point| full_point(source, delta, epsilon, &point))
        } else {
            None
        },
    }
}

/// The full model at one point of `source` (None outside sleigh mode, or where a value is
/// not finite): exactly what [`full_floquet::analyse`] gives there.
pub fn full_point(
    source: &dyn GridSource,
    x: f64,
    y: f64,
    point: &PointEquation,
) -> Option<FullPoint> {
    let setup = source.full_setup(x, y)?;
    let opts = FullOptions {
        psi0: setup.psi0,
        psidot0: setup.psidot0,
        ..FullOptions::default()
    };
    let a = full_floquet::analyse(&setup.body, point, &opts)?;
    let settled = a.settled?;
    let orbit = a.orbit.ok().filter(|o| o.max_abs.is_finite());
    let finite = |v: f64| Some(v).filter(|v| v.is_finite());
    Some(FullPoint {
        class: orbit.as_ref().map(|o| o.class),
        max_abs: orbit.as_ref().map(|o| o.max_abs),
        settled: settled.class,
        roll_max_abs_psi: finite(settled.max_abs_psi),
        agreement: a.agreement,
        orbits: a.orbits.as_ref().map_or(0, |s| s.len()),
    })
}

/// Sweep the grid of `spec` in parallel. The flag `cancel` is read before every point's
/// equation and before every point's layers; once it is set the sweep returns `Err(Cancelled)`
/// within about one chunk's stability verdicts ([`CHUNK`] points, integrated together) or one
/// point's layers per thread. `progress(done, total)` is called from the
/// worker threads after each chunk.
pub fn sweep(
    spec: &ChartSpec,
    source: &dyn GridSource,
    cancel: &AtomicBool,
    progress: Option<&(dyn Fn(usize, usize) + Sync)>,
) -> Result<Chart, Cancelled> {
    let start = Instant::now();
    let points = sweep_range(spec, source, 0..spec.len(), cancel, progress)?;
    Ok(Chart {
        spec: *spec,
        points,
        elapsed: start.elapsed(),
        threads: threads(),
    })
}

/// The points of `spec` with row-major indices in `range` (index = j * n_delta + i, clamped
/// to the grid), in index order, computed in parallel like [`sweep`]; `progress(done, total)`
/// counts within the range. Each point depends only on its own (delta, epsilon), so a range
/// gives exactly the same points as the same slice of a full sweep.
pub fn sweep_range(
    spec: &ChartSpec,
    source: &dyn GridSource,
    range: Range<usize>,
    cancel: &AtomicBool,
    progress: Option<&(dyn Fn(usize, usize) + Sync)>,
) -> Result<Vec<ChartPoint>, Cancelled> {
    let mut points = Vec::new();
    sweep_range_into(spec, source, range, cancel, progress, &mut points)?;
    Ok(points)
}

/// [`sweep_range`] into `points` (cleared first, its allocation reused): a caller that sweeps
/// a large grid block by block (the CLI writes each block's CSV before the next) keeps one
/// block's points in memory, not the grid's (about 11 MB at 400 x 200).
pub fn sweep_range_into(
    spec: &ChartSpec,
    source: &dyn GridSource,
    range: Range<usize>,
    cancel: &AtomicBool,
    progress: Option<&(dyn Fn(usize, usize) + Sync)>,
    points: &mut Vec<ChartPoint>,
) -> Result<(), Cancelled> {
    let end = range.end.min(spec.len());
    let first = range.start.min(end);
    let total = end - first;
    let done = AtomicUsize::new(0);
    // A full-model point costs milliseconds: smaller chunks balance the threads.
    let chunk = if spec.layers.full { FULL_CHUNK } else { CHUNK };
    // Every slot is written exactly once by its chunk (no initial fill).
    points.clear();
    points.reserve(total);
    points.spare_capacity_mut()[..total]
        .par_chunks_mut(chunk)
        .enumerate()
        .try_for_each(|(c, out)| {
            let start = first + c * chunk;
            // The equations of the chunk's reachable points, then their verdicts together (the
            // kernel integrates several points at once), then each point's layers.
            let mut found = Vec::with_capacity(out.len());
            let mut eqs = Vec::with_capacity(out.len());
            for (k, slot) in out.iter_mut().enumerate() {
                if cancel.load(Ordering::Relaxed) {
                    return Err(Cancelled);
                }
                let idx = start + k;
                let (i, j) = (idx % spec.n_delta, idx / spec.n_delta);
                let (x, y) = (spec.delta_at(i), spec.epsilon_at(j));
                match source.equation_at(x, y) {
                    Some(e) => {
                        found.push(k);
                        eqs.push(e);
                    }
                    None => {
                        slot.write(finish(source, x, y, spec.layers, None));
                    }
                }
            }
            let mut verdicts = vec![
                ChartStability {
                    max_abs: f64::NAN,
                    class: Class::Unresolved,
                    multipliers: None,
                };
                eqs.len()
            ];
            floquet::chart_stability_batch(&eqs, &mut verdicts);
            for ((k, e), v) in found.iter().zip(&eqs).zip(verdicts) {
                if cancel.load(Ordering::Relaxed) {
                    return Err(Cancelled);
                }
                let idx = start + k;
                let (i, j) = (idx % spec.n_delta, idx / spec.n_delta);
                out[*k].write(finish(
                    source,
                    spec.delta_at(i),
                    spec.epsilon_at(j),
                    spec.layers,
                    Some((e, v)),
                ));
            }
            let d = done.fetch_add(out.len(), Ordering::Relaxed) + out.len();
            if let Some(f) = progress {
                f(d, total);
            }
            Ok(())
        })?;
    // SAFETY: the length is 0 and the capacity at least `total`, and every chunk wrote each of
    // its slots (the reachable ones in the second loop, the others in the first) before
    // returning Ok; ChartPoint is Copy, so nothing is dropped twice.
    unsafe { points.set_len(total) };
    Ok(())
}

/// Shard `k` of `n` (k from 0) of `total` points: the contiguous index range
/// [floor(k total / n), floor((k + 1) total / n)). The shards 0..n in order tile 0..total
/// exactly, each of size floor(total / n) or one more. None unless k < n.
pub fn shard(total: usize, k: usize, n: usize) -> Option<Range<usize>> {
    if k >= n {
        return None;
    }
    let at = |k: usize| ((k as u128 * total as u128) / n as u128) as usize;
    Some(at(k)..at(k + 1))
}

/// Progressive refinement: a sweep of `spec.coarsened(factor)` handed to `on_coarse`, then the
/// full sweep (both cancellable through the same flag).
pub fn sweep_coarse_then_fine(
    spec: &ChartSpec,
    source: &dyn GridSource,
    factor: usize,
    cancel: &AtomicBool,
    on_coarse: &mut dyn FnMut(&Chart),
) -> Result<Chart, Cancelled> {
    let coarse = sweep(&spec.coarsened(factor), source, cancel, None)?;
    on_coarse(&coarse);
    sweep(spec, source, cancel, None)
}
