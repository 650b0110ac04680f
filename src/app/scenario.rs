//! A scenario: everything a preset file holds (see `presets/README.md` for the schema).
//! Loading, validation with file:line:col messages, `--set` overrides and atomic saving live in
//! `app::preset`.

use crate::analysis::hill::Forcing;
use crate::model::body::BodyParams;
use serde::{Deserialize, Serialize};

/// The current preset format version.
pub const VERSION: u32 = 1;

/// How the point (delta, epsilon) becomes a Hill equation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Mode {
    /// Physical model: (delta, epsilon) -> inverse map -> (A, Omega) -> gamma, xi(tau), C(tau).
    #[default]
    Sleigh,
    /// Nondimensional: the user sets gamma, the xi harmonics and the forcing.
    Hill,
}

/// Which value the chart shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LayerName {
    /// Stable / unstable regions from max |lambda|.
    #[default]
    Stability,
    /// Mean damping xi_bar.
    XiBar,
    /// Forcing coefficient |C1 / (4 delta - 1)|.
    Forcing,
    /// Steady forced-response amplitude.
    Amplitude,
}

/// Drawn on top of the chart.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Overlay {
    /// Transition curves (multiplier +1 / -1).
    Curves,
    /// The xi_bar = 0 locus (sleigh mode).
    XiBarZero,
}

/// A trajectory model shown in the roll pane.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TrajectoryModel {
    /// Homogeneous linear roll equation `eq:hom_lin`.
    Homogeneous,
    /// Forced linear roll equation `eq:non_hom_lin`.
    Forced,
    /// The full nonlinear sleigh `eq:full` (sleigh mode).
    Nonlinear,
}

/// `[damping]`: hold the averaged damping instead of C_psi (sleigh mode).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DampingTarget {
    /// Target mean damping xi_bar (nondimensional); C_psi is solved per point.
    pub xi_bar: f64,
}

/// `[hill]`: the nondimensional equation's coefficients (hill mode).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct HillParams {
    /// Phase gamma of the parametric excitation, rad.
    pub gamma: f64,
    /// Mean damping xi0.
    pub xi0: f64,
    /// cos(tau) coefficient of xi(tau).
    pub xi_cos: f64,
    /// sin(tau) coefficient of xi(tau).
    pub xi_sin: f64,
    /// Forcing harmonics of C(tau).
    pub forcing: Forcing,
}

/// `[chart]`: window, grid, layer and overlays.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ChartParams {
    /// [min, max] of delta.
    pub delta: [f64; 2],
    /// [min, max] of epsilon.
    pub epsilon: [f64; 2],
    /// [N_delta, N_epsilon] grid points (endpoints included).
    pub grid: [usize; 2],
    /// The layer shown.
    pub layer: LayerName,
    /// Overlays drawn on top.
    pub overlays: Vec<Overlay>,
}

impl Default for ChartParams {
    fn default() -> Self {
        Self {
            delta: [-0.25, 2.5],
            epsilon: [0.0, 1.0],
            grid: [200, 100],
            layer: LayerName::Stability,
            overlays: vec![Overlay::Curves, Overlay::XiBarZero],
        }
    }
}

/// `[cursor]`: the initial cursor position.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CursorParams {
    /// delta of the cursor.
    pub delta: f64,
    /// epsilon of the cursor.
    pub epsilon: f64,
}

impl Default for CursorParams {
    fn default() -> Self {
        Self {
            delta: 0.7,
            epsilon: 0.02,
        }
    }
}

/// `[trajectory]`: what the roll pane shows.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TrajectoryParams {
    /// Number of periods (of 2 pi in tau) simulated.
    pub periods: u32,
    /// Models drawn.
    pub models: Vec<TrajectoryModel>,
    /// Initial roll angle psi(0), rad.
    pub psi0: f64,
    /// Initial roll rate psi'(0) (per unit tau).
    pub psidot0: f64,
}

impl Default for TrajectoryParams {
    fn default() -> Self {
        Self {
            periods: 20,
            models: vec![
                TrajectoryModel::Homogeneous,
                TrajectoryModel::Forced,
                TrajectoryModel::Nonlinear,
            ],
            psi0: 0.01,
            psidot0: 0.0,
        }
    }
}

/// A complete scenario (one preset file).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Scenario {
    /// Format version, must be 1.
    pub version: u32,
    /// One line shown by `sleigh-roll presets`.
    pub description: String,
    /// "sleigh" or "hill".
    pub mode: Mode,
    /// Body, damping and environment (sleigh mode).
    pub body: BodyParams,
    /// Optional target mean damping (sleigh mode).
    pub damping: Option<DampingTarget>,
    /// Nondimensional coefficients (hill mode).
    pub hill: HillParams,
    /// Chart window and grid.
    pub chart: ChartParams,
    /// Initial cursor.
    pub cursor: CursorParams,
    /// Trajectory pane.
    pub trajectory: TrajectoryParams,
}

impl Default for Scenario {
    fn default() -> Self {
        Self {
            version: VERSION,
            description: String::new(),
            mode: Mode::Sleigh,
            body: BodyParams::default(),
            damping: None,
            hill: HillParams::default(),
            chart: ChartParams::default(),
            cursor: CursorParams::default(),
            trajectory: TrajectoryParams::default(),
        }
    }
}
