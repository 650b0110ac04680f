//! A-priori cost of a `render` frame and of `floquet --model full` (before any work): the
//! explorer's jobs for the scenario, each estimated from the quantities that drive it (chart
//! grid x the Magnus steps a point takes, the transition curves' estimate, the trajectory's
//! RK4 and Dopri5 steps; for the full model, points x RK8 steps a period x periods a point)
//! and turned into seconds with costs per step measured on the 2-core development machine
//! (release build). `render` refuses a frame whose estimate exceeds [`RENDER_SECONDS`], and
//! `floquet --model full` a point over [`FULL_POINT_SECONDS`], `chart` over [`CHART_SECONDS`] and a chart
//! `figure` over [`FIGURE_SECONDS`], naming the field to lower, instead of working for seconds.

use crate::analysis::chart::Layers;
use crate::analysis::cost::chart_point_steps;
use crate::analysis::curves::{CURVES_MAX_STEPS, curves_cost};
use crate::analysis::integrate::Coefficients;
use crate::analysis::orbit::{self, OrbitOptions};
use crate::analysis::response::{
    NONLINEAR_MAX_STEPS, SIMULATE_MAX_STEPS, nonlinear_steps, simulate_steps,
};
use crate::analysis::source::PointEquation;
use crate::app::axes::Plane;
use crate::app::scenario::{Overlay, Scenario};
use crate::app::tui::engine::{SAMPLES_PER_PERIOD, chart_layers, coarse_grid, curves_n_max};

/// The budget of one `render` frame's reduced-model work, in estimated seconds of wall time on
/// 2 cores (the chart and the curves in parallel, the trajectory on one core): the target of
/// 1 s with a margin. The estimate was 0.5 to 0.7 times the CPU time measured; frames
/// estimated at 0.79 s took 1.2 to 1.3 s of CPU and as much wall time at load 2.7 (the curves'
/// tongues do not share 2 cores evenly), so the budget stops below them. The built-in presets'
/// frames are estimated at 0.07 to 0.57 s, except `full-vs-reduced`'s (its full-model layer
/// on 100 x 50 points: 25 s, refused, naming `chart.grid`).
pub const RENDER_SECONDS: f64 = 0.65;

/// The budget of one `floquet --model full` point, in estimated seconds of CPU on one core
/// ([`full_point_seconds`] with [`FULL_PERIODS_MAX`], an upper bound: the strong roll damping
/// point `--set body.c_psi=3 --delta 1.583 --epsilon 1.55`, 5624 steps a period, is estimated
/// at 6.7 s and took 1.2 s of CPU). One point asked for is worth seconds (the 1 s target is
/// for `render` and `curves`, which an explorer redraws); what would take longer (stiffer
/// bodies, thousands of steps a period more) is refused before any work.
pub const FULL_POINT_SECONDS: f64 = 10.0;

/// CPU time of one RK8 step of the full model's state over a period (`orbit::period_map`,
/// the unit of the full model's work), ns: 450 to 680 measured at load 13 (the
/// `full-vs-reduced` window on 10 x 5 points, 64 to 104 steps a period; `fig3a-mathieu` with
/// `body.c_theta=100`, `body.h=100`, `body.c_psi=100`, `body.density=0.01`, 920 to 16384).
/// A faster period of the full model only needs this constant updated.
pub const FULL_STEP_NS: f64 = 600.0;

/// Mean work of a full-model chart point (`analysis::full_floquet::analyse`: continuation in
/// A, Newton with the variational equations, the settling run, the orbit set), in periods of
/// the state alone at the point's steps per period: the `full-vs-reduced` window on 10 x 5
/// points took 129 on average (24 to 35 on epsilon = 0, 85 to 130 above it, 480 to 740 at
/// delta = -0.25 where the upright motion capsizes). Fewer periods per point only need this
/// constant updated.
pub const FULL_PERIODS_PER_POINT: f64 = 200.0;

/// Most work of one full-model point, in the same periods: 740 measured at the capsizing
/// edge of `full-vs-reduced` (delta = -0.25, epsilon = 0.25), 321 at `fig3a-mathieu --set
/// body.c_theta=100`, 1200 to 1700 at the few reachable points of `full-vs-reduced --set
/// body.gravity=1e300`; the settling run alone may take 300 (`settle::MAX_PERIODS`).
pub const FULL_PERIODS_MAX: f64 = 2000.0;

/// Cores the estimate assumes (the target machine's; fixed, so a refusal does not depend on
/// the machine it runs on).
const CORES: f64 = 2.0;

/// CPU time of a chart point besides its Magnus steps (the inverse map in sleigh mode, the
/// verdict): measured 0.5 to 2 us a point (hill, default 200 x 100 charts).
const CHART_POINT_NS: f64 = 2000.0;

/// CPU time of one Magnus step of a chart point: 45 to 48 ns measured over the full period
/// (`default --set body.c_psi=1`, `fig4a-periodic-damping --set body.c_psi=1`, 1024 steps a
/// point), 7 ns on the half period.
const CHART_STEP_NS: f64 = 48.0;

/// CPU time of the amplitude layer per unit of |delta| + epsilon + |xi| + 8 (its harmonics,
/// at most 127): `fig9-response-amplitude --set chart.epsilon=[0,100]` took 37 us a point.
const AMPLITUDE_NS: f64 = 300.0;

/// CPU time of one Magnus step of the curves, as `curves::charged_steps` counts them: 14 to
/// 25 ns measured by `transition_curves_within`, 31 ns in `render` (the whole 2.5e7 at
/// `fig4b-periodic-damping --set body.density=100`: 0.78 s).
const CURVES_STEP_NS: f64 = 31.0;

/// CPU time of one RK4 step of a linear trajectory (measured: the two runs of 2e6 steps each
/// at `fig3a-mathieu --set body.c_psi=100` took 0.7 s of CPU).
const RK4_STEP_NS: f64 = 180.0;

/// CPU time of one Dopri5 step of the full nonlinear sleigh: 1e6 steps took 0.84 s.
const DOPRI5_STEP_NS: f64 = 850.0;

/// One job of a frame and its estimate.
#[derive(Debug, Clone, PartialEq)]
pub struct Part {
    /// What it computes, e.g. `chart 200x100`.
    pub what: String,
    /// Estimated wall time on 2 cores, s.
    pub seconds: f64,
    /// The fields that lower it.
    pub knob: &'static str,
    /// A full-model part (named in the refusal where it is the largest).
    pub full: bool,
}

/// The jobs a `render` of `scenario` runs and their estimates, with the cursor at `cursor`
/// (None: the scenario's), clamped into the window as the frame does. Empty where the
/// scenario has no chart plane (the frame shows that error at once).
pub fn render_parts(scenario: &Scenario, cursor: Option<(f64, f64)>) -> Vec<Part> {
    let Ok(plane) = Plane::new(scenario) else {
        return Vec::new();
    };
    let mut parts = Vec::new();
    let [nd, ne] = scenario.chart.grid;
    // The coarse pass first (the frame is drawn progressively, as in the explorer).
    let coarse = coarse_grid([nd, ne]).map_or(0, |[a, b]| a * b);
    let points = (nd * ne + coarse) as f64;
    let layers = chart_layers(scenario);
    let per_point = chart_point_ns(scenario, &plane, layers.amplitude);
    parts.push(Part {
        what: format!("chart {nd}x{ne}"),
        seconds: points * per_point * 1e-9 / CORES,
        knob: "chart.grid (a point costs more with strong damping, body.c_psi, damping.xi_bar \
               or hill.xi0, and with large |delta|, epsilon)",
        full: false,
    });
    if layers.full {
        let steps = full_chart_steps(scenario, &plane);
        parts.push(Part {
            what: format!("full-model chart {nd}x{ne}"),
            seconds: points * steps * FULL_PERIODS_PER_POINT * FULL_STEP_NS * 1e-9 / CORES,
            knob: "chart.grid (a full-model point costs more with stiff bodies: body.c_psi, \
                   body.c_theta, body.h)",
            full: true,
        });
    }
    if scenario.chart.overlays.contains(&Overlay::Curves) && plane.has_curves() {
        let e_max = scenario.chart.epsilon[1];
        let steps = curves_cost(plane.source(), e_max, 48, curves_n_max(scenario));
        // Traced within their budget whatever the estimate (the rest is not drawn).
        parts.push(Part {
            what: "transition curves".into(),
            seconds: steps.min(CURVES_MAX_STEPS) * CURVES_STEP_NS * 1e-9 / CORES,
            knob: "chart.epsilon",
            full: false,
        });
    }
    let mut state = crate::app::tui::state::State::new(scenario.clone(), "", (80, 24));
    if let Some(c) = cursor {
        state.cursor = c;
    }
    state.clamp_cursor();
    let (x, y) = state.cursor;
    if let Ok(pe) = plane.equation_at(x, y) {
        // The readout analyses the cursor's point with the full model where a full-model
        // layer is shown.
        if layers.full
            && let Some(steps) = full_point_steps(scenario, &pe)
        {
            parts.push(Part {
                what: "full-model readout".into(),
                seconds: full_point_seconds(steps),
                knob: "body.c_psi, body.c_theta or body.h (a stiff body needs many steps a \
                       period), or a reduced chart.layer",
                full: true,
            });
        }
        let t = &scenario.trajectory;
        // Homogeneous and forced, each ending at its work budget.
        let linear = 2.0
            * simulate_steps(&pe.equation, t.periods, SAMPLES_PER_PERIOD).min(SIMULATE_MAX_STEPS);
        let mut seconds = linear * RK4_STEP_NS * 1e-9;
        if let (Some(p), Ok(body)) = (&pe.physical, scenario.body()) {
            let steps = nonlinear_steps(&body, p, t.psi0, t.periods);
            // Beyond its budget the nonlinear run is refused before any work.
            if steps <= NONLINEAR_MAX_STEPS as f64 {
                seconds += steps * DOPRI5_STEP_NS * 1e-9;
            }
        }
        parts.push(Part {
            what: format!("trajectory of {} periods", t.periods),
            seconds,
            knob: "trajectory.periods (or body.c_psi)",
            full: false,
        });
    }
    parts
}

/// The budget of one `chart` command (or one shard of it), in estimated seconds of wall time
/// on 2 cores: a batch job, so far more than a frame's, but a preset's grid of up to
/// 2000 x 2000 points (4e6 full-model points: hours) is refused at once, naming `--grid` and
/// `--shard`.
pub const CHART_SECONDS: f64 = 60.0;

/// Estimated seconds (2 cores) of `points` chart points of `scenario` with these layers: the
/// reduced model's as `render`'s chart part, the full model's as its full-model part.
pub fn chart_seconds(scenario: &Scenario, layers: Layers, points: usize) -> f64 {
    let Ok(plane) = Plane::new(scenario) else {
        return 0.0;
    };
    let n = points as f64;
    let mut seconds = n * chart_point_ns(scenario, &plane, layers.amplitude) * 1e-9 / CORES;
    if layers.full {
        let steps = full_chart_steps(scenario, &plane);
        seconds += n * steps * FULL_PERIODS_PER_POINT * FULL_STEP_NS * 1e-9 / CORES;
    }
    seconds
}

/// Why a `chart` of `points` points (a shard's) of `scenario` is refused before any work, if
/// it is: [`chart_seconds`] over [`CHART_SECONDS`].
pub fn chart_refusal(scenario: &Scenario, layers: Layers, points: usize) -> Option<String> {
    let seconds = chart_seconds(scenario, layers, points);
    (seconds.is_nan() || seconds > CHART_SECONDS).then(|| {
        format!(
            "this chart needs about {seconds:.0} s of work ({points} points{}), more than the \
             budget of {CHART_SECONDS} s: lower --grid, or compute it in parts with --shard K/N",
            if layers.full {
                " with the full model"
            } else {
                ""
            }
        )
    })
}

/// Estimated seconds (2 cores) of a chart figure of `scenario` (`figure`, kind chart): its
/// chart, then the sharp boundaries' extra points (`figure::refine`, `figure::boundary`): on a
/// full-model layer at most as many again for the sub-grids and as many for the bisection
/// (`boundary::full_cap`, at least 1000 each), on the reduced model's layers the sub-grids'
/// at most `figure::MAX_REFINE_POINTS` (or 16 a grid point) and about one a grid point for the
/// bisection (an estimate; its cap is far larger, and its reduced points cost under a second).
pub fn figure_seconds(scenario: &Scenario) -> f64 {
    use crate::app::figure::{MAX_REFINE_POINTS, boundary};
    let [nd, ne] = scenario.chart.grid;
    let points = nd * ne;
    let layers = chart_layers(scenario);
    let extra = if layers.full {
        2 * boundary::full_cap(points)
    } else {
        MAX_REFINE_POINTS.min(16 * points) + points
    };
    chart_seconds(scenario, layers, points + extra)
}

/// The budget of one chart `figure`, in estimated seconds of wall time on 2 cores: three times
/// a `chart` command's, as the figure's boundaries may cost twice its chart again (the estimate
/// counts them at their cap; the `full-vs-reduced` figure at its 100 x 50 grid is estimated at
/// about 70 s, its chart alone at 23 s, and took 56 s of CPU at load 13).
pub const FIGURE_SECONDS: f64 = 3.0 * CHART_SECONDS;

/// Why a chart figure of `scenarios` (one a panel) is refused before any work, if it is: the
/// panels' [`figure_seconds`] together over [`FIGURE_SECONDS`].
pub fn figure_refusal<'a>(scenarios: impl IntoIterator<Item = &'a Scenario>) -> Option<String> {
    let seconds: f64 = scenarios.into_iter().map(figure_seconds).sum();
    (seconds.is_nan() || seconds > FIGURE_SECONDS).then(|| {
        format!(
            "this figure needs about {seconds:.0} s of work (its charts and their sharp \
             boundaries), more than the budget of {FIGURE_SECONDS} s: lower --grid"
        )
    })
}

/// RK8 steps per period the full model takes at the point `pe` of `scenario`
/// (`orbit::steps_for` at the harmonic-balance start, as `full_floquet::analyse` chooses them;
/// its Newton may double them where they do not suffice). None outside sleigh mode.
pub fn full_point_steps(scenario: &Scenario, pe: &PointEquation) -> Option<f64> {
    let ph = pe.physical.as_ref()?;
    let body = scenario.body().ok()?.with_c_psi(ph.c_psi);
    let hb = orbit::harmonic_start(ph.gait, &ph.limit_cycle, &pe.equation);
    let min = OrbitOptions::default().steps_per_period;
    Some(orbit::steps_for(&body, ph.gait, &[hb], min) as f64)
}

/// Estimated CPU seconds (one core) of the full model at one point that takes `steps` steps a
/// period, at its most periods ([`FULL_PERIODS_MAX`]).
pub fn full_point_seconds(steps: f64) -> f64 {
    steps * FULL_PERIODS_MAX * FULL_STEP_NS * 1e-9
}

/// Why `floquet --model full` at the point `pe` of `scenario` is refused before any work, if
/// it is: its estimate ([`full_point_seconds`]) over [`FULL_POINT_SECONDS`].
pub fn full_point_refusal(scenario: &Scenario, pe: &PointEquation) -> Option<String> {
    let steps = full_point_steps(scenario, pe)?;
    let seconds = full_point_seconds(steps);
    (seconds > FULL_POINT_SECONDS).then(|| {
        format!(
            "the full model at this point needs about {seconds:.2} s of work ({steps:.0} RK8 \
             steps a period, up to {FULL_PERIODS_MAX} periods), more than the budget of \
             {FULL_POINT_SECONDS} s: lower body.c_psi, body.c_theta or body.h (a stiff body \
             needs many steps a period), or use --model reduced"
        )
    })
}

/// Mean RK8 steps per period of the full model over the window of `scenario`
/// ([`full_point_steps`] at 9 x 5 points of the window, its edges included as the chart's
/// grid includes them; unreachable ones cost nothing). The edges matter: at
/// `full-vs-reduced --set body.gravity=1e300` only 90 of the 100 x 50 points are reachable,
/// all at epsilon = 0, and they took 3 s of CPU (35 ms, 1200 to 1700 periods a point).
fn full_chart_steps(scenario: &Scenario, plane: &Plane) -> f64 {
    let spec = scenario.chart_spec();
    let (nd, ne) = (9, 5);
    let mut total = 0.0;
    for j in 0..ne {
        for i in 0..nd {
            let x = spec.delta.0 + (spec.delta.1 - spec.delta.0) * i as f64 / (nd - 1) as f64;
            let y = spec.epsilon.0 + (spec.epsilon.1 - spec.epsilon.0) * j as f64 / (ne - 1) as f64;
            if let Ok(pe) = plane.equation_at(x, y) {
                total += full_point_steps(scenario, &pe).unwrap_or(0.0);
            }
        }
    }
    total / (nd * ne) as f64
}

/// Mean CPU time of a chart point of `scenario`, ns: the a-priori Magnus steps
/// ([`chart_point_steps`]) at 16 x 8 cell centres of the window (unreachable ones cost the
/// base time only).
fn chart_point_ns(scenario: &Scenario, plane: &Plane, amplitude: bool) -> f64 {
    let spec = scenario.chart_spec();
    let (nd, ne) = (16, 8);
    let mut total = 0.0;
    for j in 0..ne {
        for i in 0..nd {
            let x = spec.delta.0 + (spec.delta.1 - spec.delta.0) * (i as f64 + 0.5) / nd as f64;
            let y =
                spec.epsilon.0 + (spec.epsilon.1 - spec.epsilon.0) * (j as f64 + 0.5) / ne as f64;
            total += CHART_POINT_NS;
            if let Ok(p) = plane.equation_at(x, y) {
                let e = &p.equation;
                total += chart_point_steps(&Coefficients::of(e)) * CHART_STEP_NS;
                if amplitude {
                    let scale = e.delta.abs()
                        + e.epsilon.abs()
                        + e.xi0.abs()
                        + e.xi_cos.abs()
                        + e.xi_sin.abs();
                    total += (scale + 8.0).min(127.0) * AMPLITUDE_NS;
                }
            }
        }
    }
    let mean = total / (nd * ne) as f64;
    if mean.is_finite() {
        mean
    } else {
        f64::INFINITY
    }
}

/// Why a `render` of `scenario` is refused before any work, if it is: the jobs' estimate (the
/// reduced model's and the full model's parts together) over [`RENDER_SECONDS`], naming the
/// largest part and the fields that lower it.
pub fn render_refusal(scenario: &Scenario, cursor: Option<(f64, f64)>) -> Option<String> {
    let parts = render_parts(scenario, cursor);
    let total: f64 = parts.iter().map(|p| p.seconds).sum();
    if total.is_nan() || total > RENDER_SECONDS {
        let worst = parts
            .iter()
            .max_by(|a, b| a.seconds.total_cmp(&b.seconds))
            .expect("a part over the budget");
        let list: Vec<String> = parts
            .iter()
            .map(|p| format!("{} {:.2} s", p.what, p.seconds))
            .collect();
        return Some(format!(
            "this frame needs about {total:.2} s of work ({}), more than the budget of \
             {RENDER_SECONDS} s{}: lower {}",
            list.join(", "),
            if worst.full {
                " (the full model's part is the largest)"
            } else {
                ""
            },
            worst.knob
        ));
    }
    None
}
