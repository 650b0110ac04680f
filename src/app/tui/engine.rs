//! The computations the TUI asks for, behind a small trait so tests can inject a synthetic
//! engine. The real one, [`AnalysisEngine`], calls the analysis layer (one source of truth:
//! no numerics here).

use crate::analysis::chart::{ChartPoint, FullPoint, Layers};
use crate::analysis::floquet::{Class, FloquetResult};
use crate::analysis::full_floquet::FullAnalysis;
use crate::analysis::hill::HillEquation;
use crate::analysis::response::Trajectory;
use crate::app::axes::Plane;
use crate::app::scenario::{LayerName, Scenario};
use std::sync::atomic::AtomicBool;

/// A computed chart over the scenario's window (row-major, index = j_epsilon * n_delta + i_delta,
/// endpoints included). On other chart axes than (delta, epsilon) (`[chart] x`, `y`) the
/// `delta` fields are the x axis and the `epsilon` fields the y axis, as in
/// `analysis::chart::ChartSpec`.
#[derive(Debug, Clone, PartialEq)]
pub struct ChartData {
    /// (min, max) of delta (the x axis).
    pub delta: (f64, f64),
    /// (min, max) of epsilon (the y axis).
    pub epsilon: (f64, f64),
    /// Grid points along delta (x).
    pub n_delta: usize,
    /// Grid points along epsilon (y).
    pub n_epsilon: usize,
    /// The points.
    pub points: Vec<ChartPoint>,
}

impl ChartData {
    /// The grid point nearest to (delta, epsilon), or None for an empty chart.
    pub fn nearest(&self, delta: f64, epsilon: f64) -> Option<&ChartPoint> {
        if self.n_delta == 0 || self.n_epsilon == 0 || self.points.is_empty() {
            return None;
        }
        let i = grid_index(delta, self.delta, self.n_delta);
        let j = grid_index(epsilon, self.epsilon, self.n_epsilon);
        self.points.get(j * self.n_delta + i)
    }

    /// The point at grid index (i_delta, j_epsilon).
    pub fn at(&self, i: usize, j: usize) -> Option<&ChartPoint> {
        if i >= self.n_delta || j >= self.n_epsilon {
            return None;
        }
        self.points.get(j * self.n_delta + i)
    }
}

fn grid_index(v: f64, (lo, hi): (f64, f64), n: usize) -> usize {
    if n <= 1 || hi <= lo || !v.is_finite() {
        return 0;
    }
    let t = ((v - lo) / (hi - lo) * (n - 1) as f64).round();
    t.clamp(0.0, (n - 1) as f64) as usize
}

/// One sample of a transition curve (where a multiplier crosses +1 or -1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CurveSample {
    /// Tongue index n (emanating from delta = n^2 / 4).
    pub n: u32,
    /// True for the boundary with the larger delta of the tongue.
    pub hi: bool,
    /// epsilon of the sample.
    pub epsilon: f64,
    /// delta of the sample.
    pub delta: f64,
    /// Where the sample lies on the chart's axes: (delta, epsilon) itself by default, its gait
    /// (A, Omega) on the gait plane.
    pub at: (f64, f64),
}

/// The physical point behind a sleigh-mode chart point (inverse map).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PhysicalInfo {
    /// Torque amplitude A, N m.
    pub amplitude: f64,
    /// Torque angular frequency Omega, rad/s.
    pub omega: f64,
    /// Mean forward speed u_c, m/s.
    pub u_c: f64,
    /// sin / cos (2 Omega t) coefficients of u, m/s.
    pub alpha: (f64, f64),
    /// sin / cos (Omega t) coefficients of the yaw rate, rad/s.
    pub beta: (f64, f64),
    /// Roll damping C_psi, kg m^2/s (solved per point when xi_bar is held; may be negative).
    pub c_psi: f64,
    /// Mean damping xi_bar (nondimensional).
    pub xi_bar: f64,
}

/// The Floquet readout at the cursor.
#[derive(Debug, Clone, PartialEq)]
pub struct Readout {
    /// The Hill equation at the cursor.
    pub equation: HillEquation,
    /// Its Floquet analysis.
    pub floquet: FloquetResult,
    /// Sleigh mode: the physical point.
    pub physical: Option<PhysicalInfo>,
    /// Sleigh mode with a full-model layer shown (full, roll, agreement): the full model
    /// `eq:full` at the cursor beside the reduced verdict, exactly what
    /// `floquet --model full` computes there (no neighbour's orbit as a start).
    pub full: Option<Box<FullAnalysis>>,
    /// The full model's periodic orbits at the cursor (with a full-model layer; from `full`,
    /// [`orbit_summaries`]).
    pub orbits: Vec<OrbitSummary>,
}

/// One T-periodic orbit of the full model `eq:full` at a point, as the readout lists it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OrbitSummary {
    /// Class over T (None: a motion the settling run reached whose multipliers are not
    /// computed; it attracts the upright start).
    pub class: Option<Class>,
    /// max |multiplier| over T (None where `class` is None).
    pub max_abs: Option<f64>,
    /// max |psi| over a period, degrees.
    pub max_abs_psi_deg: f64,
    /// The orbit the `full` and `agreement` verdicts judge (`floquet --model full`'s `orbit`).
    pub branch: bool,
    /// The motion from the upright start settles on it.
    pub reached: bool,
}

impl OrbitSummary {
    /// True when |psi| stays below 90 degrees on it.
    pub fn upright(&self) -> bool {
        self.max_abs_psi_deg < 90.0
    }
}

/// The orbits known at a point from its full analysis: every distinct T-periodic orbit of
/// its orbit set ([`crate::analysis::orbit_set`]), the upright branch first.
pub fn orbit_summaries(fa: &FullAnalysis) -> Vec<OrbitSummary> {
    let Some(set) = &fa.orbits else {
        return Vec::new();
    };
    set.orbits
        .iter()
        .map(|f| OrbitSummary {
            class: Some(f.orbit.class),
            max_abs: Some(f.orbit.max_abs),
            max_abs_psi_deg: f.orbit.max_abs_psi.to_degrees(),
            branch: f.branch,
            reached: f.reached,
        })
        .collect()
}

/// How many distinct T-periodic orbits a chart point has (the chart's `orbits` column).
pub fn orbit_count(p: &FullPoint) -> usize {
    p.orbits
}

/// The full nonlinear sleigh at the cursor's physical point (sleigh mode).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct NonlinearData {
    /// Roll: tau, psi, dpsi/dtau.
    pub roll: Trajectory,
    /// Time t, s, at the same samples.
    pub t: Vec<f64>,
    /// Forward speed u, m/s, at the same samples.
    pub u: Vec<f64>,
    /// Yaw rate thetadot, rad/s, at the same samples.
    pub theta_dot: Vec<f64>,
}

/// Roll trajectories at the cursor.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TrajectoryData {
    /// Homogeneous linear roll `eq:hom_lin`.
    pub homogeneous: Option<Trajectory>,
    /// Forced linear roll `eq:non_hom_lin`.
    pub forced: Option<Trajectory>,
    /// Full nonlinear sleigh `eq:full` (sleigh mode); Err names why it is missing.
    pub nonlinear: Option<Result<NonlinearData, String>>,
}

/// A chart request: the scenario's window at a given grid.
#[derive(Debug, Clone, PartialEq)]
pub struct ChartRequest {
    /// The scenario (window, layers, body ...).
    pub scenario: Scenario,
    /// Grid points along delta.
    pub n_delta: usize,
    /// Grid points along epsilon.
    pub n_epsilon: usize,
}

/// Why a job produced no result.
#[derive(Debug, Clone, PartialEq)]
pub enum JobError {
    /// Cancelled because a newer job superseded it.
    Cancelled,
    /// Failed with a message for the user.
    Failed(String),
}

/// Progress callback: (points done, points total).
pub type Progress<'a> = &'a (dyn Fn(usize, usize) + Sync);

/// What the TUI needs computed. Implementations must not panic on user input.
pub trait Engine: Send + Sync {
    /// A stability chart over the scenario's window at the requested grid.
    fn chart(
        &self,
        req: &ChartRequest,
        cancel: &AtomicBool,
        progress: Option<Progress<'_>>,
    ) -> Result<ChartData, JobError>;
    /// Transition curves of the tongues n = 0 ..= `n_max` (see [`curves_n_max`]).
    fn curves(&self, scenario: &Scenario, n_max: u32) -> Result<Vec<CurveSample>, String>;
    /// Floquet readout at the chart point (x, y) (delta and epsilon on the default axes).
    fn readout(&self, scenario: &Scenario, delta: f64, epsilon: f64) -> Result<Readout, String>;
    /// Roll trajectories at the chart point (x, y).
    fn trajectory(
        &self,
        scenario: &Scenario,
        delta: f64,
        epsilon: f64,
    ) -> Result<TrajectoryData, String>;
    /// [`Engine::trajectory`] that ends with `Err(JobError::Cancelled)` soon after `cancel` is
    /// set (a newer trajectory job superseded it, or the session ended). The default does not
    /// look at the flag.
    fn trajectory_cancellable(
        &self,
        scenario: &Scenario,
        delta: f64,
        epsilon: f64,
        cancel: &AtomicBool,
    ) -> Result<TrajectoryData, JobError> {
        let _ = cancel;
        self.trajectory(scenario, delta, epsilon)
            .map_err(JobError::Failed)
    }
}

/// Every optional column a chart of `scenario` needs: those of [`Scenario::chart_spec`]
/// (the full model's for any of `full`, `roll`, `agreement`) and [`wanted_layers`].
pub fn chart_layers(scenario: &Scenario) -> Layers {
    let mut l = scenario.chart_spec().layers;
    let (xi_bar, forcing, amplitude) = wanted_layers(scenario);
    l.xi_bar |= xi_bar;
    l.forcing |= forcing;
    l.amplitude |= amplitude;
    l
}

/// `a` has every column of `b`.
pub fn has_all(a: Layers, b: Layers) -> bool {
    (a.xi_bar || !b.xi_bar)
        && (a.forcing || !b.forcing)
        && (a.amplitude || !b.amplitude)
        && (a.full || !b.full)
}

/// What one chart sweep depends on: the scenario with what the sweep does not read cleared
/// (the layer shown, the overlays, the trajectory pane's view, models and length, the
/// bookmarks, the description, and the cursor where it is not a coordinate of the plane:
/// on the (delta, epsilon) axes; the settling run's psi0, psidot0 unless the full model is
/// swept), and the optional columns swept. Two requests with equal keys get the same chart,
/// so the explorer draws `full`, `roll` and `agreement` (and any layer whose columns a sweep
/// has) from one sweep, and sweeps again exactly when something in the key changes (body,
/// damping, window, grid, axes, mode, psi0 with the full model ...).
#[derive(Debug, Clone, PartialEq)]
pub struct SweepKey {
    /// The scenario as the sweep reads it.
    pub scenario: Scenario,
    /// The columns swept.
    pub layers: Layers,
}

impl SweepKey {
    /// The sweep a chart of `s` needs.
    pub fn of(s: &Scenario) -> SweepKey {
        SweepKey::with_layers(s, chart_layers(s))
    }

    /// The sweep of `s` with the columns `layers`.
    pub fn with_layers(s: &Scenario, layers: Layers) -> SweepKey {
        let mut k = s.clone();
        k.description.clear();
        k.chart.layer = LayerName::Stability;
        k.chart.overlays.clear();
        k.bookmarks.clear();
        let t = &mut k.trajectory;
        t.models.clear();
        t.view = Default::default();
        t.periods = Default::default();
        if !layers.full {
            t.psi0 = 0.0;
            t.psidot0 = 0.0;
        }
        if s.axes()
            == (
                crate::app::axes::Axis::Delta,
                crate::app::axes::Axis::Epsilon,
            )
        {
            k.cursor = Default::default();
        }
        SweepKey {
            scenario: k,
            layers,
        }
    }

    /// True when this sweep's chart is the one `s` needs, or has more columns (a sweep with
    /// the full model draws the stability and max |lambda| layers too).
    pub fn serves(&self, s: &Scenario) -> bool {
        has_all(self.layers, chart_layers(s)) && self.still_valid(s)
    }

    /// True when nothing this sweep depends on differs in `s` (its columns may not be the
    /// ones `s` shows).
    pub fn still_valid(&self, s: &Scenario) -> bool {
        SweepKey::with_layers(s, self.layers).scenario == self.scenario
    }
}

/// What the transition curves depend on ([`Engine::curves`]: the plane and the window, not the
/// grid, the layer or the trajectory pane): the scenario with the rest cleared, as
/// [`SweepKey`]. Equal keys, equal curves.
pub fn curves_key(s: &Scenario) -> Scenario {
    let mut k = SweepKey::with_layers(s, Layers::default()).scenario;
    k.chart.grid = Default::default();
    k.trajectory = Default::default();
    k
}

/// Wall time per full-model chart point on this 2-core machine, ms, before a sweep has been
/// timed in the session: the 100 x 50 `full-vs-reduced` chart took 62.7 s of CPU at
/// C_psi = 0.01 (README "Beyond the paper: the full model"), about 12 ms a point, over 2
/// cores. The explorer's status line estimates a full-model sweep from it and the grid, then
/// from the coarse pass's own rate.
pub const FULL_POINT_MS: f64 = 6.0;

/// Which optional layers a chart needs for the scenario's chosen layer and overlays.
pub fn wanted_layers(scenario: &Scenario) -> (bool, bool, bool) {
    use crate::app::scenario::{Mode, Overlay};
    let xi_bar = scenario.chart.layer == LayerName::XiBar
        || (scenario.mode == Mode::Sleigh && scenario.chart.overlays.contains(&Overlay::XiBarZero));
    let forcing = scenario.chart.layer == LayerName::Forcing;
    let amplitude = scenario.chart.layer == LayerName::Amplitude;
    (xi_bar, forcing, amplitude)
}

/// The engine backed by the analysis layer.
#[derive(Debug, Clone, Copy, Default)]
pub struct AnalysisEngine;

/// Epsilon values (from 0 to the window's top) at which the explorer traces the transition
/// curves.
pub const CURVE_SAMPLES: usize = 48;

/// Samples per period of 2 pi in the trajectory pane.
pub const SAMPLES_PER_PERIOD: usize = 48;

/// The scenario over its chart axes (`app::axes::Plane`, the map the CLI's chart uses: hill
/// template, or the sleigh body through the inverse map with C_psi or held xi_bar, or a gait
/// through the forward map).
fn plane_of(scenario: &Scenario) -> Result<Plane, String> {
    Plane::new(scenario).map_err(|e| e.to_string())
}

/// The equation at the chart point (x, y) of the scenario's axes.
fn point_of(
    scenario: &Scenario,
    x: f64,
    y: f64,
) -> Result<crate::analysis::source::PointEquation, String> {
    plane_of(scenario)?
        .equation_at(x, y)
        .map_err(|e| e.to_string())
}

fn physical_info(p: &crate::model::inverse::PhysicalPoint, xi_bar: f64) -> PhysicalInfo {
    PhysicalInfo {
        amplitude: p.gait.amplitude,
        omega: p.gait.omega,
        u_c: p.limit_cycle.u_c,
        alpha: (p.limit_cycle.alpha_s, p.limit_cycle.alpha_c),
        beta: (p.limit_cycle.beta_s, p.limit_cycle.beta_c),
        c_psi: p.c_psi,
        xi_bar,
    }
}

/// The full model at the cursor when a full-model layer is shown in sleigh mode: the body and
/// the settling run's start at the point (as the chart and `floquet --model full` take them),
/// no seed, so the verdicts are those of `floquet --model full` at the same point. About a
/// millisecond where the orbit is found from the harmonic-balance start, tens of milliseconds
/// where the continuation in A runs; in the readout's worker, never in the UI thread.
fn full_readout(
    scenario: &Scenario,
    plane: &Plane,
    pe: &crate::analysis::source::PointEquation,
    x: f64,
    y: f64,
) -> Option<FullAnalysis> {
    use crate::analysis::full_floquet::{FullOptions, analyse};
    use crate::analysis::source::GridSource;
    if !scenario.chart.layer.is_full() {
        return None;
    }
    let setup = plane.full_setup(x, y)?;
    let opts = FullOptions {
        psi0: setup.psi0,
        psidot0: setup.psidot0,
        ..FullOptions::default()
    };
    analyse(&setup.body, pe, &opts)
}

/// Highest tongue index whose transition curves can enter the window.
pub fn curves_n_max(scenario: &Scenario) -> u32 {
    let top = scenario.chart.delta[1] + scenario.chart.epsilon[1];
    ((2.0 * top.max(0.0).sqrt()).ceil() as u32 + 1).min(10)
}

/// Why the full nonlinear sleigh's trajectory at `p` over `periods` is not run, if it is not:
/// its a-priori Dopri5 steps ([`crate::analysis::response::nonlinear_steps`]) exceed the run's
/// work budget. Checked before any work, by the explorer's trajectory job and `render`.
pub fn nonlinear_refusal(
    body: &crate::model::body::Body,
    p: &crate::model::inverse::PhysicalPoint,
    psi0: f64,
    periods: u32,
) -> Option<String> {
    use crate::analysis::response::{NONLINEAR_MAX_STEPS, nonlinear_steps};
    let steps = nonlinear_steps(body, p, psi0, periods);
    (steps > NONLINEAR_MAX_STEPS as f64).then(|| {
        format!(
            "the nonlinear run needs about {steps:.1e} steps, more than its budget of \
             {:.0e}: lower trajectory.periods or body.c_psi",
            NONLINEAR_MAX_STEPS as f64
        )
    })
}

impl Engine for AnalysisEngine {
    fn chart(
        &self,
        req: &ChartRequest,
        cancel: &AtomicBool,
        progress: Option<Progress<'_>>,
    ) -> Result<ChartData, JobError> {
        use crate::analysis::chart::sweep;
        let plane = plane_of(&req.scenario).map_err(JobError::Failed)?;
        let mut spec = req.scenario.chart_spec();
        spec.n_delta = req.n_delta;
        spec.n_epsilon = req.n_epsilon;
        spec.layers = chart_layers(&req.scenario);
        let chart = sweep(&spec, &plane, cancel, progress).map_err(|_| JobError::Cancelled)?;
        Ok(ChartData {
            delta: spec.delta,
            epsilon: spec.epsilon,
            n_delta: spec.n_delta,
            n_epsilon: spec.n_epsilon,
            points: chart.points,
        })
    }

    fn curves(&self, scenario: &Scenario, n_max: u32) -> Result<Vec<CurveSample>, String> {
        use crate::analysis::curves::{Side, transition_curves};
        let plane = plane_of(scenario)?;
        let eps_max = scenario.chart.epsilon[1];
        // Traced in (delta, epsilon), drawn where they lie on the chart's axes (none on axes
        // where they are not defined; the legend says so).
        if eps_max <= 0.0 || !plane.has_curves() {
            return Ok(Vec::new());
        }
        let points = transition_curves(plane.source(), eps_max, CURVE_SAMPLES, n_max);
        Ok(points
            .into_iter()
            .filter_map(|c| {
                let at = plane.from_chart_point(c.delta, c.epsilon)?;
                (at.0.is_finite() && at.1.is_finite()).then_some(CurveSample {
                    n: c.n,
                    hi: c.side == Side::Hi,
                    epsilon: c.epsilon,
                    delta: c.delta,
                    at,
                })
            })
            .collect())
    }

    fn readout(&self, scenario: &Scenario, delta: f64, epsilon: f64) -> Result<Readout, String> {
        let plane = plane_of(scenario)?;
        let pe = plane
            .equation_at(delta, epsilon)
            .map_err(|e| e.to_string())?;
        let floquet = crate::analysis::floquet::floquet(&pe.equation);
        let physical = pe
            .physical
            .as_ref()
            .map(|p| physical_info(p, pe.equation.xi_bar()));
        let full = full_readout(scenario, &plane, &pe, delta, epsilon).map(Box::new);
        Ok(Readout {
            equation: pe.equation,
            floquet,
            physical,
            orbits: full.as_deref().map(orbit_summaries).unwrap_or_default(),
            full,
        })
    }

    fn trajectory(
        &self,
        scenario: &Scenario,
        delta: f64,
        epsilon: f64,
    ) -> Result<TrajectoryData, String> {
        let never = AtomicBool::new(false);
        self.trajectory_cancellable(scenario, delta, epsilon, &never)
            .map_err(|e| match e {
                JobError::Failed(m) => m,
                JobError::Cancelled => "cancelled".into(),
            })
    }

    fn trajectory_cancellable(
        &self,
        scenario: &Scenario,
        delta: f64,
        epsilon: f64,
        cancel: &AtomicBool,
    ) -> Result<TrajectoryData, JobError> {
        use crate::analysis::response::{
            ResponseModel, nonlinear_cancellable, simulate_cancellable,
        };
        use crate::model::ModelError;
        use crate::numerics::ode::OdeError;
        let pe = point_of(scenario, delta, epsilon).map_err(JobError::Failed)?;
        let t = &scenario.trajectory;
        let run = |m| {
            simulate_cancellable(
                &pe.equation,
                m,
                (t.psi0, t.psidot0),
                t.periods,
                SAMPLES_PER_PERIOD,
                cancel,
            )
            .map_err(|_| JobError::Cancelled)
        };
        let homogeneous = run(ResponseModel::Homogeneous)?;
        let forced = run(ResponseModel::Forced)?;
        // The full nonlinear sleigh at the same physical point (sleigh mode).
        let nonlinear = match &pe.physical {
            None => None,
            Some(p) => {
                let run = scenario.body().map_err(|e| e.to_string()).and_then(|body| {
                    nonlinear_refusal(&body, p, t.psi0, t.periods).map_or(Ok(body), Err)
                });
                let run = run.map(|body| {
                    nonlinear_cancellable(
                        &body,
                        p,
                        (t.psi0, t.psidot0),
                        t.periods,
                        SAMPLES_PER_PERIOD,
                        cancel,
                    )
                });
                Some(match run {
                    Ok(Err(ModelError::Ode(OdeError::Cancelled { .. }))) => {
                        return Err(JobError::Cancelled);
                    }
                    Err(e) => Err(e),
                    Ok(Err(e)) => Err(e.to_string()),
                    Ok(Ok(n)) => Ok(NonlinearData {
                        roll: n.roll,
                        t: n.t,
                        u: n.u,
                        theta_dot: n.theta_dot,
                    }),
                })
            }
        };
        Ok(TrajectoryData {
            homogeneous: Some(homogeneous),
            forced: Some(forced),
            nonlinear,
        })
    }
}

/// A deterministic stand-in engine for tests of the TUI machinery (not physics): tongues of
/// half-width epsilon / 2 around delta = n^2 / 4, a cosine trajectory, a readout derived from it.
#[derive(Debug, Clone, Copy, Default)]
pub struct SyntheticEngine;

impl SyntheticEngine {
    fn point(scenario: &Scenario, delta: f64, epsilon: f64) -> ChartPoint {
        use crate::app::scenario::Mode;
        let n = (4.0 * delta.max(0.0)).sqrt().round();
        let centre = n * n / 4.0;
        let unstable = n >= 1.0 && (delta - centre).abs() < 0.5 * epsilon / n || delta < 0.0;
        let unreachable = scenario.mode == Mode::Sleigh && epsilon > 0.5 + delta;
        ChartPoint {
            delta,
            epsilon,
            max_abs: (!unreachable).then_some(if unstable { 1.5 } else { 1.0 }),
            class: if unreachable {
                Class::Unreachable
            } else if unstable {
                Class::UnstableT
            } else {
                Class::Bounded
            },
            xi_bar: (!unreachable).then_some(delta - 1.0),
            forcing: Some((1.0 / (4.0 * delta - 1.0)).abs().min(1e6)),
            amplitude: Some(epsilon + 0.01),
            amplitude_attracting: Some(!unstable),
            full: (chart_layers(scenario).full && scenario.mode == Mode::Sleigh && !unreachable)
                .then(|| Self::full_point(unstable, delta, epsilon)),
        }
    }

    /// The orbits at a point with a full-model layer shown (sleigh mode): the branch, and
    /// where it is unstable but the upright start settles, the stable orbit it reaches.
    fn orbits(scenario: &Scenario, p: &ChartPoint) -> Vec<OrbitSummary> {
        if !scenario.chart.layer.is_full() || scenario.mode != crate::app::scenario::Mode::Sleigh {
            return Vec::new();
        }
        let f = Self::full_point(p.class.is_unstable(), p.delta, p.epsilon);
        let two = orbit_count(&f) == 2;
        let deg = f.roll_max_abs_psi.unwrap_or(0.0).to_degrees();
        let mut out = vec![OrbitSummary {
            class: f.class,
            max_abs: f.max_abs,
            max_abs_psi_deg: if two { 3.0 * deg } else { deg },
            branch: true,
            reached: !two && f.settled == crate::analysis::settle::SettledClass::Periodic,
        }];
        if two {
            out.push(OrbitSummary {
                class: Some(Class::Stable),
                max_abs: Some(0.315),
                max_abs_psi_deg: deg,
                branch: false,
                reached: true,
            });
        }
        out
    }

    /// The full model at a point: the orbit unstable in the tongues right of delta = 0.3,
    /// where below epsilon = 0.2 the upright start settles on another, stable orbit (two
    /// orbits coexist) and above it capsizes; elsewhere the orbit is stable and reached.
    fn full_point(reduced_unstable: bool, delta: f64, epsilon: f64) -> FullPoint {
        use crate::analysis::full_floquet::Agreement;
        use crate::analysis::settle::SettledClass;
        let unstable = reduced_unstable && delta > 0.3;
        let class = if unstable {
            Class::UnstableT
        } else {
            Class::Stable
        };
        let reduced = if reduced_unstable {
            Class::UnstableT
        } else {
            Class::Bounded
        };
        let settled = match (unstable, epsilon < 0.2) {
            (false, _) | (true, true) => SettledClass::Periodic,
            (true, false) => SettledClass::Capsized,
        };
        FullPoint {
            class: Some(class),
            max_abs: Some(if unstable { 1.2 } else { 0.5 }),
            settled,
            roll_max_abs_psi: Some(0.1 + epsilon),
            agreement: Some(Agreement::of(reduced, class)),
            // An unstable orbit beside the periodic motion the upright start settles on.
            orbits: 1 + usize::from(unstable && settled == SettledClass::Periodic),
        }
    }
}

impl Engine for SyntheticEngine {
    fn chart(
        &self,
        req: &ChartRequest,
        cancel: &AtomicBool,
        progress: Option<Progress<'_>>,
    ) -> Result<ChartData, JobError> {
        let c = &req.scenario.chart;
        let (nd, ne) = (req.n_delta.max(2), req.n_epsilon.max(2));
        let mut points = Vec::with_capacity(nd * ne);
        for j in 0..ne {
            if cancel.load(std::sync::atomic::Ordering::Relaxed) {
                return Err(JobError::Cancelled);
            }
            let e = c.epsilon[0] + (c.epsilon[1] - c.epsilon[0]) * j as f64 / (ne - 1) as f64;
            for i in 0..nd {
                let d = c.delta[0] + (c.delta[1] - c.delta[0]) * i as f64 / (nd - 1) as f64;
                points.push(Self::point(&req.scenario, d, e));
            }
            if let Some(p) = progress {
                p((j + 1) * nd, nd * ne);
            }
        }
        Ok(ChartData {
            delta: (c.delta[0], c.delta[1]),
            epsilon: (c.epsilon[0], c.epsilon[1]),
            n_delta: nd,
            n_epsilon: ne,
            points,
        })
    }

    fn curves(&self, scenario: &Scenario, n_max: u32) -> Result<Vec<CurveSample>, String> {
        let mut out = Vec::new();
        for n in (1..4u32).filter(|n| *n <= n_max) {
            for k in 0..=20 {
                let e = scenario.chart.epsilon[1] * k as f64 / 20.0;
                let c = (n * n) as f64 / 4.0;
                for hi in [false, true] {
                    let s = if hi { 1.0 } else { -1.0 };
                    let d = c + s * 0.5 * e / n as f64;
                    out.push(CurveSample {
                        n,
                        hi,
                        epsilon: e,
                        delta: d,
                        at: (d, e),
                    });
                }
            }
        }
        Ok(out)
    }

    fn readout(&self, scenario: &Scenario, delta: f64, epsilon: f64) -> Result<Readout, String> {
        use crate::analysis::floquet::Complex;
        let p = Self::point(scenario, delta, epsilon);
        if p.class == Class::Unreachable {
            return Err(format!("({delta}, {epsilon}) is unreachable"));
        }
        let m = p.max_abs.unwrap_or(1.0);
        let (l1, l2) = if p.class.is_unstable() {
            (Complex::new(m, 0.0), Complex::new(1.0 / m, 0.0))
        } else {
            let th = std::f64::consts::TAU * delta.max(0.0).sqrt();
            (
                Complex::new(th.cos(), th.sin()),
                Complex::new(th.cos(), -th.sin()),
            )
        };
        let ln = |z: Complex<f64>| z.ln() / std::f64::consts::TAU;
        Ok(Readout {
            equation: HillEquation::mathieu(delta, epsilon),
            floquet: FloquetResult {
                // The companion matrix of lambda^2 - tr lambda + det: the same multipliers.
                monodromy: [[0.0, -(l1 * l2).re], [1.0, (l1 + l2).re]],
                multipliers: [l1, l2],
                exponents: [ln(l1), ln(l2)],
                max_abs: m,
                trace: (l1 + l2).re,
                det: (l1 * l2).re,
                class: p.class,
            },
            physical: (scenario.mode == crate::app::scenario::Mode::Sleigh).then_some(
                PhysicalInfo {
                    amplitude: 0.1,
                    omega: 0.77,
                    u_c: 0.2,
                    alpha: (0.01, 0.02),
                    beta: (0.5, 0.1),
                    c_psi: scenario.body.c_psi,
                    xi_bar: delta - 1.0,
                },
            ),
            full: None,
            orbits: Self::orbits(scenario, &p),
        })
    }

    fn trajectory(
        &self,
        scenario: &Scenario,
        delta: f64,
        _epsilon: f64,
    ) -> Result<TrajectoryData, String> {
        let t = &scenario.trajectory;
        let n = (t.periods as usize * 32).max(2);
        let w = delta.abs().sqrt().max(0.1);
        let tau: Vec<f64> = (0..=n)
            .map(|k| k as f64 / n as f64 * t.periods as f64 * std::f64::consts::TAU)
            .collect();
        let mk = |a: f64| Trajectory {
            psi: tau.iter().map(|x| a * (w * x).cos()).collect(),
            psi_dot: tau.iter().map(|x| -a * w * (w * x).sin()).collect(),
            tau: tau.clone(),
        };
        let sleigh = scenario.mode == crate::app::scenario::Mode::Sleigh;
        Ok(TrajectoryData {
            homogeneous: Some(mk(t.psi0)),
            forced: Some(mk(2.0 * t.psi0)),
            nonlinear: sleigh.then(|| {
                Ok(NonlinearData {
                    roll: mk(1.5 * t.psi0),
                    t: tau.iter().map(|x| x / 0.77).collect(),
                    u: tau.iter().map(|x| 0.2 + 0.01 * (2.0 * x).sin()).collect(),
                    theta_dot: tau.iter().map(|x| 0.5 * x.sin()).collect(),
                })
            }),
        })
    }
}

/// The coarse grid of the first, progressive chart pass (None when the grid is small enough).
pub fn coarse_grid(grid: [usize; 2]) -> Option<[usize; 2]> {
    let [nd, ne] = grid;
    if nd * ne <= 2500 {
        return None;
    }
    Some([(nd / 4).max(8), (ne / 4).max(6)])
}
