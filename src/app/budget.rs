//! A-priori cost of a `render` frame (before any work): the explorer's jobs for the scenario,
//! each estimated from the quantities that drive it (chart grid x the Magnus steps a point
//! takes, the transition curves' estimate, the trajectory's RK4 and Dopri5 steps) and turned
//! into seconds with costs per step measured on the 2-core development machine (release
//! build). `render` refuses a frame whose estimate exceeds [`RENDER_SECONDS`], naming the
//! field to lower, instead of working for seconds.

use crate::analysis::cost::chart_point_steps;
use crate::analysis::curves::{CURVES_MAX_STEPS, curves_cost};
use crate::analysis::integrate::Coefficients;
use crate::analysis::response::{
    NONLINEAR_MAX_STEPS, SIMULATE_MAX_STEPS, nonlinear_steps, simulate_steps,
};
use crate::app::axes::Plane;
use crate::app::scenario::{Overlay, Scenario};
use crate::app::tui::engine::{
    FULL_POINT_MS, SAMPLES_PER_PERIOD, chart_layers, coarse_grid, curves_n_max,
};

/// The budget of one `render` frame's reduced-model work, in estimated seconds of wall time on
/// 2 cores (the chart and the curves in parallel, the trajectory on one core): the target of
/// 1 s with a margin. The estimate was 0.5 to 0.7 times the CPU time measured; frames
/// estimated at 0.79 s took 1.2 to 1.3 s of CPU and as much wall time at load 2.7 (the curves'
/// tongues do not share 2 cores evenly), so the budget stops below them. The built-in presets'
/// frames are estimated at 0.07 to 0.57 s.
pub const RENDER_SECONDS: f64 = 0.65;

/// The budget of a frame's full-model chart layers (`full`, `roll`, `agreement`), estimated
/// from [`FULL_POINT_MS`]: they have their own, larger one (the `full-vs-reduced` preset's
/// 100 x 50 chart is estimated at 32 s).
pub const FULL_RENDER_SECONDS: f64 = 120.0;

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
    /// A full-model part (its own budget, [`FULL_RENDER_SECONDS`]).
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
        parts.push(Part {
            what: format!("full-model chart {nd}x{ne}"),
            seconds: points * FULL_POINT_MS * 1e-3,
            knob: "chart.grid",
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

/// Why a `render` of `scenario` is refused before any work, if it is: the reduced-model jobs'
/// estimate over [`RENDER_SECONDS`], or the full-model layers' over [`FULL_RENDER_SECONDS`],
/// naming the largest part and the fields that lower it.
pub fn render_refusal(scenario: &Scenario, cursor: Option<(f64, f64)>) -> Option<String> {
    let parts = render_parts(scenario, cursor);
    for full in [false, true] {
        let mine: Vec<&Part> = parts.iter().filter(|p| p.full == full).collect();
        let total: f64 = mine.iter().map(|p| p.seconds).sum();
        let budget = if full {
            FULL_RENDER_SECONDS
        } else {
            RENDER_SECONDS
        };
        if total > budget {
            let worst = mine
                .iter()
                .max_by(|a, b| a.seconds.total_cmp(&b.seconds))
                .expect("a part over the budget");
            let list: Vec<String> = mine
                .iter()
                .map(|p| format!("{} {:.2} s", p.what, p.seconds))
                .collect();
            return Some(format!(
                "this frame needs about {total:.2} s of work ({}), more than the budget of \
                 {budget} s{}: lower {}",
                list.join(", "),
                if full { " for the full model" } else { "" },
                worst.knob
            ));
        }
    }
    None
}
