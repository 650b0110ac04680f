//! Transition curves: where a Floquet multiplier crosses +1 or -1.
//!
//! A multiplier equals s = +-1 exactly where tr M = s (1 + det M) (the characteristic polynomial
//! lambda^2 - tr lambda + det vanishes at s). With
//! f(delta) = s tr M - (1 + det M), f > 0 inside tongue n (the region of unstable-T for s = +1,
//! unstable-2T for s = -1) and f < 0 just outside it. Tongue n starts at delta = n^2/4
//! (s = (-1)^n) on the undamped epsilon axis; with damping it lifts off and exists only above a
//! tip epsilon.
//!
//! Method: for each tongue, continuation in epsilon on an internal grid that refines the requested
//! samples; at each epsilon a golden-section search for the peak of f near the extrapolated
//! centre (a point inside the tongue; none with f >= 0 means the tongue does not reach down to
//! this epsilon), then a bracketed root on each side of the peak. n = 0 has only its upper (`hi`)
//! boundary: the region below it is unstable-T, so it is tracked by bracketing alone.

use super::integrate::{self, Coefficients, ScaledMonodromy};
use super::source::EquationSource;
use crate::numerics::roots::brent;
use rayon::prelude::*;

/// Which boundary of a tongue.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Side {
    /// The boundary with the smaller delta.
    Lo,
    /// The boundary with the larger delta.
    Hi,
}

impl Side {
    /// "lo" or "hi" (CSV spelling).
    pub fn as_str(self) -> &'static str {
        match self {
            Side::Lo => "lo",
            Side::Hi => "hi",
        }
    }
}

impl std::fmt::Display for Side {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// One point of a transition curve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CurvePoint {
    /// Tongue index: the curve starts at delta = n^2/4 (multiplier (-1)^n on it).
    pub n: u32,
    /// Lower or upper boundary of the tongue.
    pub side: Side,
    /// epsilon of the point.
    pub epsilon: f64,
    /// delta on the boundary (accurate to about 1e-10).
    pub delta: f64,
}

/// Tolerance of the root in delta.
const DELTA_TOL: f64 = 1e-12;

/// How far (in delta) a boundary may lie from a point inside its tongue. Stepping out with
/// doubling steps stops at the first point outside, long before the next tongue of the same
/// multiplier sign (a tongue of the other sign, where f << 0, lies between).
const MAX_REACH: f64 = 16.0;

/// |delta| + |epsilon| + xi^2 beyond which no curve point is computed.
const MAX_SCALE: f64 = 1e8;

/// Most internal continuation values of one [`transition_curves`] call.
const MAX_GRID: usize = 2_000;

/// Highest tongue index traced (delta = n^2/4 = 2500 at the top): larger `n_max` are clamped.
pub const MAX_TONGUE: u32 = 100;

/// Largest epsilon step of the internal continuation grid.
const MAX_EPS_STEP: f64 = 0.02;

/// Work budget of one [`transition_curves`] call, in Magnus steps (counted as taken, every
/// pass): about half a second on 2 cores, so that the explorer's and `render`'s curves stay
/// within their second. Each tongue gets an equal share; a tongue whose share runs out is traced
/// only up to the epsilon reached (its higher rows are absent), and [`Curves::complete`] is
/// false. The default preset's curves (48 samples, tongues 0..=5) take about 1.1e7.
pub const CURVES_MAX_STEPS: f64 = 2.5e7;

/// The largest step count of the integrator's shared node tables (`integrate`'s ladder): a
/// monodromy of more steps builds its own table (three sin/cos per step).
const SHARED_TABLE_STEPS: usize = super::integrate::LARGEST_SHARED_TABLE;

/// What a monodromy of `steps` Magnus steps (every pass) is charged to a curves budget: the
/// steps, times `OWN_TABLE_COST` beyond [`SHARED_TABLE_STEPS`] (measured with the release
/// build: about 25 ns of CPU a step within the shared tables, 60 to 90 ns beyond, where the
/// default preset at C_psi = 0.3 and 2 spends its steps), so that a budget is a CPU time.
fn charged_steps(steps: usize) -> f64 {
    if steps > SHARED_TABLE_STEPS {
        steps as f64 * OWN_TABLE_COST
    } else {
        steps as f64
    }
}

/// See [`charged_steps`].
const OWN_TABLE_COST: f64 = 3.5;

/// The Magnus steps left to a tongue's trace (see [`CURVES_MAX_STEPS`]).
struct Budget {
    left: std::cell::Cell<f64>,
    spent: std::cell::Cell<f64>,
    exhausted: std::cell::Cell<bool>,
}

impl Budget {
    fn new(steps: f64) -> Self {
        Self {
            left: std::cell::Cell::new(steps),
            spent: std::cell::Cell::new(0.0),
            exhausted: std::cell::Cell::new(false),
        }
    }

    /// Whether `steps` (a-priori) are left; marks the budget exhausted when not.
    fn allows(&self, steps: usize) -> bool {
        if self.exhausted.get() || charged_steps(steps) > self.left.get() {
            self.exhausted.set(true);
            return false;
        }
        true
    }

    /// Charge the steps a monodromy took.
    fn charge(&self, steps: f64) {
        self.left.set(self.left.get() - steps);
        self.spent.set(self.spent.get() + steps);
    }
}

/// f(delta) = s tr M - (1 + det M) at (delta, epsilon); None where the source has no equation
/// or the budget is spent.
fn indicator(
    source: &EquationSource,
    budget: &Budget,
    s: f64,
    delta: f64,
    epsilon: f64,
) -> Option<f64> {
    let p = source.at(delta, epsilon).ok()?;
    let e = &p.equation;
    let xi = e.xi0.abs() + e.xi_cos.abs() + e.xi_sin.abs();
    let w = e.delta.abs() + e.epsilon.abs() + xi * xi;
    if w > MAX_SCALE {
        // Beyond what the fixed-step integrator resolves (h sqrt(w) > 1 at its step cap).
        return None;
    }
    let c = Coefficients::of(e);
    if !budget.allows(integrate::precise_steps(&c)) {
        return None;
    }
    let (m, steps) = integrate::monodromy_counted(&c);
    budget.charge(charged_steps(steps));
    let v = normalised_indicator(&m, e.xi0, s);
    v.is_finite().then_some(v)
}

/// f / (1 + det M) for M = e^L p (`m`): the sign and roots of f, in whichever of two exact forms
/// rounds less.
///
/// - From the entries, f = m12 m21 - (m11 - s)(m22 - s): products of the small entries of
///   M - s I near a tongue vertex (M close to s I), so it keeps the digits inside narrow
///   tongues (width eps^3/16 for n = 3), but it is a difference of products ~|M_ij|^2 that
///   cancels once |M_ij|^2 >> |det M| (strong negative mean damping: at xi0 = -6 the n = 0 curve
///   came out 0.0072 instead of 0 at epsilon = 0).
/// - From the trace and Abel's det M = exp(-2 pi xi0) (`eq:hom_lin`), f = s tr M - 1 - det M:
///   rounding relative to |tr M| + 1 + det M only.
///
/// The integrator keeps det p = e^(-2 log p) by construction (unimodular steps), so the two forms
/// differ only by rounding; the one with the smaller rounding bound is returned.
fn normalised_indicator(m: &ScaledMonodromy, xi0: f64, s: f64) -> f64 {
    let log_det = -std::f64::consts::TAU * xi0;
    // ln(1 + e^x) without overflow.
    let log_1p_det = if log_det > 0.0 {
        log_det + (-log_det).exp().ln_1p()
    } else {
        log_det.exp().ln_1p()
    };
    let p = &m.p;
    // Trace form, divided by 1 + det M: rounding ~ |tr M| / (1 + det M) + 1.
    let k = (m.log_scale - log_1p_det).exp();
    let trace_form = s * (p[0] + p[3]) * k - 1.0;
    let trace_err = (p[0].abs() + p[3].abs()) * k + 1.0;
    // Entries form (only where M itself is far from overflow).
    if m.log_scale < 300.0 {
        let mm = m.matrix();
        let off = mm[1] * mm[2];
        let diag = (mm[0] - s) * (mm[3] - s);
        let norm = log_1p_det.exp();
        let entries_err = (off.abs() + diag.abs()) / norm;
        if entries_err < trace_err {
            return (off - diag) / norm;
        }
    }
    trace_form
}

/// Bracketed root of g on [lo, hi] (g(lo), g(hi) of opposite signs): Brent's method.
fn root(g: &mut dyn FnMut(f64) -> Option<f64>, lo: f64, hi: f64) -> Option<f64> {
    let mut nan = false;
    let mut h = |x: f64| match g(x) {
        Some(v) => v,
        None => {
            nan = true;
            f64::NAN
        }
    };
    let r = brent(&mut h, lo, hi, DELTA_TOL).ok();
    if nan { None } else { r }
}

/// Golden-section search for the maximum of g on [a, b]; stops early once g >= 0 (a point
/// inside the tongue is all that is needed). Returns (argmax, max).
fn golden_peak(g: &mut dyn FnMut(f64) -> Option<f64>, a: f64, b: f64) -> Option<(f64, f64)> {
    const R: f64 = 0.618_033_988_749_894_8;
    let (mut a, mut b) = (a, b);
    let mut x1 = b - R * (b - a);
    let mut x2 = a + R * (b - a);
    let mut f1 = g(x1)?;
    let mut f2 = g(x2)?;
    for _ in 0..80 {
        if f1 >= 0.0 {
            return Some((x1, f1));
        }
        if f2 >= 0.0 {
            return Some((x2, f2));
        }
        if (b - a).abs() < 1e-13 * (1.0 + a.abs()) {
            break;
        }
        if f1 > f2 {
            b = x2;
            x2 = x1;
            f2 = f1;
            x1 = b - R * (b - a);
            f1 = g(x1)?;
        } else {
            a = x1;
            x1 = x2;
            f1 = f2;
            x2 = a + R * (b - a);
            f2 = g(x2)?;
        }
    }
    Some(if f1 > f2 { (x1, f1) } else { (x2, f2) })
}

/// From `inside` (g > 0) step in direction `dir` (+-1) with growing steps until g < 0; returns
/// the last inside point and the first outside point.
fn bracket_out(
    g: &mut dyn FnMut(f64) -> Option<f64>,
    inside: f64,
    dir: f64,
    first_step: f64,
    max_dist: f64,
) -> Option<(f64, f64)> {
    let mut last_in = inside;
    let mut step = first_step.max(1e-9);
    let mut dist = 0.0;
    while dist < max_dist {
        dist = (dist + step).min(max_dist);
        let x = inside + dir * dist;
        if g(x)? < 0.0 {
            return Some((last_in, x));
        }
        last_in = x;
        step *= 2.0;
    }
    None
}

/// One traced row of a tongue: (epsilon, lo boundary delta if any, hi boundary delta).
type TongueRow = (f64, Option<f64>, f64);

/// The boundaries of tongue `n` at epsilon values `eps` (ascending, starting anywhere >= 0):
/// (epsilon, lo, hi), absent where the tongue does not reach.
fn trace_tongue(source: &EquationSource, budget: &Budget, n: u32, eps: &[f64]) -> Vec<TongueRow> {
    let s = if n.is_multiple_of(2) { 1.0 } else { -1.0 };
    let nn = n as f64;
    let start = nn * nn / 4.0;
    // Half the distance to the neighbouring tongue starts bounds every search window.
    let reach = if n == 0 {
        0.4
    } else {
        0.5 * (2.0 * nn - 1.0) / 4.0
    }
    .min(1.0);
    let mut out = Vec::new();
    // Continuation state: previous (epsilon, centre, lo, hi).
    let mut prev: Vec<(f64, f64, f64, f64)> = Vec::new();
    for &e in eps {
        if budget.exhausted.get() {
            break;
        }
        let mut g = |d: f64| indicator(source, budget, s, d, e);
        if n == 0 {
            // Track the hi boundary: unstable-T below it.
            let guess = match prev.as_slice() {
                [.., (e1, _, _, h1), (e2, _, _, h2)] => h2 + (h2 - h1) * (e - e2) / (e2 - e1),
                [.., (_, _, _, h)] => *h,
                [] => 0.0,
            };
            let found = find_hi0(&mut g, guess, reach);
            if let Some(hi) = found {
                out.push((e, None, hi));
                prev.push((e, hi, hi, hi));
            }
            continue;
        }
        // Predicted centre and half-width of the search window.
        let (centre, window) = match prev.as_slice() {
            [.., (e1, c1, _, _), (e2, c2, l2, h2)] => {
                let c = c2 + (c2 - c1) * (e - e2) / (e2 - e1);
                (c, (2.0 * (h2 - l2)).max(0.02 * reach).min(reach))
            }
            [.., (_, c, l, h)] => (*c, (2.0 * (h - l)).max(0.05 * reach).min(reach)),
            [] => (start, reach),
        };
        let Some((peak, fmax)) = golden_peak(&mut g, centre - window, centre + window) else {
            continue;
        };
        if e == 0.0 && fmax.abs() < 1e-9 && (peak - start).abs() < 1e-4 {
            // The undamped tongue's vertex (f <= 0 touches 0 at n^2/4): both boundaries there.
            out.push((e, Some(start), start));
            prev.push((e, start, start, start));
            continue;
        }
        if fmax < 0.0 {
            continue;
        }
        let step = match prev.last() {
            Some((_, _, l, h)) => (0.25 * (h - l)).max(1e-7),
            None => 1e-4 * reach,
        };
        let lo = bracket_out(&mut g, peak, -1.0, step, MAX_REACH)
            .and_then(|(inside, outside)| root(&mut g, outside, inside));
        let hi = bracket_out(&mut g, peak, 1.0, step, MAX_REACH)
            .and_then(|(inside, outside)| root(&mut g, inside, outside));
        if let (Some(lo), Some(hi)) = (lo, hi) {
            out.push((e, Some(lo), hi));
            prev.push((e, 0.5 * (lo + hi), lo, hi));
        }
    }
    out
}

/// The n = 0 boundary near `guess`: g > 0 below, g < 0 above.
fn find_hi0(g: &mut dyn FnMut(f64) -> Option<f64>, guess: f64, reach: f64) -> Option<f64> {
    let at = g(guess)?;
    if at == 0.0 {
        return Some(guess);
    }
    let dir = if at > 0.0 { 1.0 } else { -1.0 };
    let mut step = 1e-3;
    let mut x = guess;
    while (x - guess).abs() < 4.0 * reach {
        let y = x + dir * step;
        let gy = g(y)?;
        if (gy > 0.0) != (at > 0.0) || gy == 0.0 {
            let (lo, hi) = if dir > 0.0 { (x, y) } else { (y, x) };
            return root(g, lo, hi);
        }
        x = y;
        step *= 2.0;
    }
    None
}

/// The transition curves of tongues n = 0..=n_max at `samples` equally spaced epsilon values
/// from 0 to `epsilon_max` inclusive (n_max is clamped to [`MAX_TONGUE`]). Ordered by n, then side (lo before hi), then epsilon.
/// Rows are absent where a damped tongue does not reach down to that epsilon, or where the
/// source has no equation (unreachable points in sleigh mode).
pub fn transition_curves(
    source: &EquationSource,
    epsilon_max: f64,
    samples: usize,
    n_max: u32,
) -> Vec<CurvePoint> {
    transition_curves_within(source, epsilon_max, samples, n_max, CURVES_MAX_STEPS).points
}

/// The result of [`transition_curves_within`].
#[derive(Debug, Clone, PartialEq)]
pub struct Curves {
    /// The curve points, as [`transition_curves`] orders them.
    pub points: Vec<CurvePoint>,
    /// False when some tongue's share of the budget ran out before its last epsilon (its
    /// rows above the epsilon reached are absent).
    pub complete: bool,
    /// Magnus steps spent (all tongues), as charged to the budget (see `charged_steps`).
    pub steps: f64,
}

/// [`transition_curves`] within a budget of `max_steps` Magnus steps in all (an equal share per
/// tongue), saying whether every tongue was traced to the end.
pub fn transition_curves_within(
    source: &EquationSource,
    epsilon_max: f64,
    samples: usize,
    n_max: u32,
    max_steps: f64,
) -> Curves {
    if samples == 0 || !epsilon_max.is_finite() || epsilon_max < 0.0 {
        return Curves {
            points: Vec::new(),
            complete: true,
            steps: 0.0,
        };
    }
    let (grid, is_sample) = continuation_grid(epsilon_max, samples);
    // The tongues are traced independently, in parallel (rayon); the rows keep tongue order.
    // Each tongue has its own equal share of the budget, so the result does not depend on
    // the order the threads run in.
    let n_max = n_max.min(MAX_TONGUE);
    let share = max_steps / f64::from(n_max + 1);
    let traced: Vec<(u32, Vec<TongueRow>, bool, f64)> = (0..=n_max)
        .into_par_iter()
        .map(|n| {
            let budget = Budget::new(share);
            let rows = trace_tongue(source, &budget, n, &grid);
            (n, rows, budget.exhausted.get(), budget.spent.get())
        })
        .collect();
    let mut out = Vec::new();
    let mut complete = true;
    let mut steps = 0.0;
    for (n, traced_rows, exhausted, spent) in traced {
        steps += spent;
        let rows: Vec<_> = traced_rows
            .into_iter()
            .filter(|(e, _, _)| {
                grid.iter()
                    .position(|g| g == e)
                    .is_some_and(|i| is_sample[i])
            })
            .collect();
        if n > 0 {
            for &(e, lo, _) in &rows {
                if let Some(lo) = lo {
                    out.push(CurvePoint {
                        n,
                        side: Side::Lo,
                        epsilon: e,
                        delta: lo,
                    });
                }
            }
        }
        for &(e, _, hi) in &rows {
            out.push(CurvePoint {
                n,
                side: Side::Hi,
                epsilon: e,
                delta: hi,
            });
        }
        complete &= !exhausted;
    }
    Curves {
        points: out,
        complete,
        steps,
    }
}

/// The internal continuation grid of [`transition_curves_within`] (ascending epsilon, each
/// sample interval subdivided evenly) and which of its values are samples.
fn continuation_grid(epsilon_max: f64, samples: usize) -> (Vec<f64>, Vec<bool>) {
    let sample_eps: Vec<f64> = (0..samples)
        .map(|k| {
            if samples == 1 {
                0.0
            } else if k + 1 == samples {
                epsilon_max
            } else {
                epsilon_max * k as f64 / (samples - 1) as f64
            }
        })
        .collect();
    // Internal continuation grid: each sample interval subdivided evenly.
    let gap = if samples > 1 {
        epsilon_max / (samples - 1) as f64
    } else {
        0.0
    };
    // At most MAX_GRID continuation values in all (a huge epsilon_max must not hang: the
    // continuation then takes coarser epsilon steps).
    let sub = ((gap / MAX_EPS_STEP).ceil().min(MAX_GRID as f64) as usize)
        .min(MAX_GRID / samples)
        .max(1);
    let mut grid = Vec::new();
    let mut is_sample = Vec::new();
    for (k, &e) in sample_eps.iter().enumerate() {
        if k > 0 {
            let e0 = sample_eps[k - 1];
            for m in 1..sub {
                grid.push(e0 + (e - e0) * m as f64 / sub as f64);
                is_sample.push(false);
            }
        }
        grid.push(e);
        is_sample.push(true);
    }
    (grid, is_sample)
}

/// Indicator evaluations per tongue and continuation value assumed by [`curves_cost`]
/// (the built-in presets' defaults spend 0.9 to 2.8 times the estimate at 40, measured in
/// tests/analysis_budget.rs; at 120 fig9's small-epsilon window, [0, 0.02], spent 1.02 times
/// it, the rest 0.29 to 0.79).
const EVALS_PER_VALUE: f64 = 132.0;

/// Indicator evaluations per tongue independent of the continuation grid (the tip's
/// bisection in epsilon and its peak searches), assumed by [`curves_cost`]: they dominate a
/// small-epsilon window such as fig9's [0, 0.02], where the grid-proportional term alone was
/// 0.85 times what the defaults spent (tests/analysis_budget.rs).
const EVALS_PER_TONGUE: f64 = 300.0;

/// A-priori estimate of the Magnus steps of [`transition_curves_within`] (before any work): per
/// tongue, the continuation values times [`EVALS_PER_VALUE`] times the a-priori steps of one
/// monodromy at the most expensive of a few probe points (the tongue's start delta = n^2/4 at
/// five epsilon values). Cheap (a few hundred source evaluations at most).
pub fn curves_cost(source: &EquationSource, epsilon_max: f64, samples: usize, n_max: u32) -> f64 {
    if samples == 0 || !epsilon_max.is_finite() || epsilon_max < 0.0 {
        return 0.0;
    }
    let (grid, _) = continuation_grid(epsilon_max, samples);
    let n_max = n_max.min(MAX_TONGUE);
    let mut total = 0.0;
    for n in 0..=n_max {
        let d = f64::from(n * n) / 4.0;
        let worst = (0..5)
            .filter_map(|k| {
                let e = epsilon_max * f64::from(k) / 4.0;
                let p = source.at(d, e).ok()?;
                Some(charged_steps(integrate::precise_steps(&Coefficients::of(
                    &p.equation,
                ))))
            })
            .fold(4.0f64, f64::max);
        total += (grid.len() as f64 * EVALS_PER_VALUE + EVALS_PER_TONGUE) * worst;
    }
    total
}

/// The lowest epsilon at which tongue `n >= 1` exists, and the delta of its tip, found by
/// bisection in epsilon on "max over delta of f >= 0" (to about 1e-9 in epsilon); searches
/// epsilon in [0, epsilon_max]. None if the tongue is absent up to epsilon_max.
pub fn tongue_tip(source: &EquationSource, n: u32, epsilon_max: f64) -> Option<(f64, f64)> {
    if n == 0 {
        return None;
    }
    let s = if n.is_multiple_of(2) { 1.0 } else { -1.0 };
    let nn = n as f64;
    let reach = (0.5 * (2.0 * nn - 1.0) / 4.0).min(1.0);
    // Locate the tongue at epsilon_max by continuation, then bisect downwards, each time
    // searching the peak around the last centre.
    let coarse: Vec<f64> = (0..=((epsilon_max / MAX_EPS_STEP).ceil() as usize).max(1))
        .map(|k| (k as f64 * MAX_EPS_STEP).min(epsilon_max))
        .collect();
    let unlimited = Budget::new(f64::INFINITY);
    let rows = trace_tongue(source, &unlimited, n, &coarse);
    let &(e_top, lo, hi) = rows.first()?;
    let lo = lo?;
    let mut centre = 0.5 * (lo + hi);
    let (mut below, mut above) = (0.0f64, e_top);
    if let Some(i) = coarse.iter().position(|&e| e == e_top)
        && i > 0
    {
        below = coarse[i - 1];
    }
    let mut width = (hi - lo).max(1e-3);
    while above - below > 1e-10 {
        let mid = 0.5 * (below + above);
        let mut g = |d: f64| indicator(source, &unlimited, s, d, mid);
        let w = width.max(1e-4).min(reach);
        match golden_peak(&mut g, centre - w, centre + w) {
            Some((peak, f)) if f >= 0.0 => {
                above = mid;
                centre = peak;
                width = w;
            }
            Some(_) => below = mid,
            None => below = mid,
        }
    }
    Some((above, centre))
}
