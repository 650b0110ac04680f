//! A scenario: everything a preset file holds (see `presets/README.md` for the schema).
//! Loading, validation with file:line:col messages, `--set` overrides and atomic saving live in
//! `app::preset`.

use crate::analysis::chart::{self, Cancelled, Chart, ChartPoint, ChartSpec, Layers};
use crate::analysis::floquet::{self, Class};
use crate::analysis::hill::Forcing;
use crate::analysis::hill::HillEquation;
use crate::analysis::response;
use crate::analysis::source::{EquationSource, Unreachable};
use crate::model::body::{Body, BodyError, BodyParams};
use crate::model::inverse::{self, InverseError, PhysicalPoint};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

/// The current preset format version.
pub const VERSION: u32 = 1;

/// Largest grid size accepted per chart axis.
pub const MAX_GRID: usize = 2000;

/// Largest number of trajectory periods accepted.
pub const MAX_PERIODS: u32 = 10_000;

/// An invalid scenario. Every message names the field by its TOML key path (e.g. `body.density`)
/// and the valid range; [`ScenarioError::field`] returns that key path so a caller can point at
/// the offending line of a preset file.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ScenarioError {
    /// The format version is not [`VERSION`].
    #[error("version must be {VERSION} (got {0})")]
    Version(u32),
    /// A number outside its valid range (or NaN / infinite).
    #[error("{field} must be {expected} (got {got})")]
    OutOfRange {
        /// TOML key path of the field, e.g. `body.density`.
        field: String,
        /// The valid range in words, e.g. "> 0" or "a finite number".
        expected: String,
        /// The offending value as written.
        got: String,
    },
    /// A [min, max] window that is empty or reversed.
    #[error("{field} must be a window [min, max] with min < max (got [{min}, {max}])")]
    EmptyWindow {
        /// TOML key path of the window, e.g. `chart.delta`.
        field: String,
        /// Lower end.
        min: f64,
        /// Upper end.
        max: f64,
    },
    /// An invalid `[body]` (checked by [`BodyParams::validate`]).
    #[error(transparent)]
    Body(#[from] BodyError),
    /// The analysis layer cannot yet represent this scenario as an [`EquationSource`]
    /// (sleigh mode until `EquationSource::Sleigh` lands; use [`Scenario::points`]).
    #[error("{field}: {reason}")]
    Unsupported {
        /// TOML key path, e.g. `mode`.
        field: String,
        /// What is missing.
        reason: String,
    },
}

impl ScenarioError {
    /// The TOML key path of the offending field (`version`, `body.density`, `chart.grid`, ...).
    pub fn field(&self) -> String {
        match self {
            ScenarioError::Version(_) => "version".into(),
            ScenarioError::OutOfRange { field, .. }
            | ScenarioError::EmptyWindow { field, .. }
            | ScenarioError::Unsupported { field, .. } => field.clone(),
            ScenarioError::Body(BodyError::NotPositive { field, .. })
            | ScenarioError::Body(BodyError::Negative { field, .. })
            | ScenarioError::Body(BodyError::NotFinite { field, .. }) => format!("body.{field}"),
            ScenarioError::Body(BodyError::NotProlate { .. }) => "body.semi_major".into(),
        }
    }

    fn range(field: &str, expected: &str, got: impl std::fmt::Display) -> Self {
        ScenarioError::OutOfRange {
            field: field.to_string(),
            expected: expected.to_string(),
            got: got.to_string(),
        }
    }
}

/// `value` must be finite.
fn finite(field: &str, value: f64) -> Result<(), ScenarioError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(ScenarioError::range(field, "a finite number", value))
    }
}

/// A window [min, max]: both finite, min < max.
fn window(field: &str, w: [f64; 2]) -> Result<(), ScenarioError> {
    finite(field, w[0])?;
    finite(field, w[1])?;
    if w[0] < w[1] {
        Ok(())
    } else {
        Err(ScenarioError::EmptyWindow {
            field: field.to_string(),
            min: w[0],
            max: w[1],
        })
    }
}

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

impl Scenario {
    /// Check every field; the error names the field (TOML key path) and its valid range.
    /// Unknown modes, layers, overlays and models are already rejected when deserialising.
    pub fn validate(&self) -> Result<(), ScenarioError> {
        if self.version != VERSION {
            return Err(ScenarioError::Version(self.version));
        }
        self.body.validate()?;
        if let Some(d) = &self.damping {
            finite("damping.xi_bar", d.xi_bar)?;
        }
        let h = &self.hill;
        finite("hill.gamma", h.gamma)?;
        finite("hill.xi0", h.xi0)?;
        finite("hill.xi_cos", h.xi_cos)?;
        finite("hill.xi_sin", h.xi_sin)?;
        let f = &h.forcing;
        finite("hill.forcing.c1", f.c1)?;
        finite("hill.forcing.s1", f.s1)?;
        finite("hill.forcing.c3", f.c3)?;
        finite("hill.forcing.s3", f.s3)?;
        let c = &self.chart;
        window("chart.delta", c.delta)?;
        window("chart.epsilon", c.epsilon)?;
        if c.epsilon[0] < 0.0 {
            return Err(ScenarioError::range(
                "chart.epsilon",
                "a window within epsilon >= 0 (epsilon is an amplitude)",
                format!("[{}, {}]", c.epsilon[0], c.epsilon[1]),
            ));
        }
        for (axis, &n) in ["delta", "epsilon"].iter().zip(&c.grid) {
            if !(2..=MAX_GRID).contains(&n) {
                return Err(ScenarioError::range(
                    "chart.grid",
                    &format!("[N_delta, N_epsilon] with each in 2..={MAX_GRID} (N_{axis})"),
                    format!("[{}, {}]", c.grid[0], c.grid[1]),
                ));
            }
        }
        finite("cursor.delta", self.cursor.delta)?;
        finite("cursor.epsilon", self.cursor.epsilon)?;
        let t = &self.trajectory;
        if !(1..=MAX_PERIODS).contains(&t.periods) {
            return Err(ScenarioError::range(
                "trajectory.periods",
                &format!("in 1..={MAX_PERIODS}"),
                t.periods,
            ));
        }
        finite("trajectory.psi0", t.psi0)?;
        finite("trajectory.psidot0", t.psidot0)?;
        Ok(())
    }
}

impl Scenario {
    /// The nondimensional Hill equation of `[hill]` at the point (delta, epsilon) (hill mode).
    pub fn hill_equation(&self, delta: f64, epsilon: f64) -> HillEquation {
        let h = &self.hill;
        HillEquation {
            delta,
            epsilon,
            gamma: h.gamma,
            xi0: h.xi0,
            xi_cos: h.xi_cos,
            xi_sin: h.xi_sin,
            forcing: h.forcing,
        }
    }
}

impl Scenario {
    /// The chart grid of `[chart]`. Layers: the one shown by `chart.layer`, plus xi_bar when the
    /// `xi_bar_zero` overlay is drawn in sleigh mode.
    pub fn chart_spec(&self) -> ChartSpec {
        let c = &self.chart;
        ChartSpec {
            delta: (c.delta[0], c.delta[1]),
            epsilon: (c.epsilon[0], c.epsilon[1]),
            n_delta: c.grid[0],
            n_epsilon: c.grid[1],
            layers: Layers {
                xi_bar: c.layer == LayerName::XiBar
                    || (self.mode == Mode::Sleigh && c.overlays.contains(&Overlay::XiBarZero)),
                forcing: c.layer == LayerName::Forcing,
                amplitude: c.layer == LayerName::Amplitude,
            },
        }
    }

    /// The validated body of `[body]` (sleigh mode).
    pub fn body(&self) -> Result<Body, ScenarioError> {
        Ok(Body::new(self.body)?)
    }

    /// The analysis layer's equation source of this scenario. Hill mode: the `[hill]` template.
    /// Sleigh mode is not representable until `analysis::source::EquationSource::Sleigh` lands
    /// (an [`ScenarioError::Unsupported`] naming `mode`); [`Scenario::points`] covers both modes.
    pub fn source(&self) -> Result<EquationSource, ScenarioError> {
        self.validate()?;
        match self.mode {
            Mode::Hill => Ok(EquationSource::Hill(self.hill_equation(0.0, 0.0))),
            Mode::Sleigh => Err(ScenarioError::Unsupported {
                field: "mode".into(),
                reason:
                    "sleigh-mode transition curves need analysis::source::EquationSource::Sleigh, \
                         which has not landed yet; use mode = \"hill\""
                        .into(),
            }),
        }
    }

    /// How this scenario turns a point (delta, epsilon) into a Hill equation, in either mode.
    pub fn points(&self) -> Result<PointSource, ScenarioError> {
        self.validate()?;
        Ok(match self.mode {
            Mode::Hill => PointSource::Hill(self.hill_equation(0.0, 0.0)),
            Mode::Sleigh => PointSource::Sleigh {
                body: self.body()?,
                xi_bar: self.damping.map(|d| d.xi_bar),
            },
        })
    }

    /// The chart of `spec` for this scenario (rayon-parallel, cancellable through `cancel`).
    pub fn chart(&self, spec: &ChartSpec, cancel: &AtomicBool) -> Result<Chart, ChartError> {
        Ok(self.points()?.sweep(spec, cancel)?)
    }
}

/// [`Scenario::chart`] failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ChartError {
    /// The scenario is invalid.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// The sweep was cancelled.
    #[error(transparent)]
    Cancelled(#[from] Cancelled),
}

/// The Hill equation at one point and (sleigh mode) the physical point behind it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScenarioPoint {
    /// The linearised roll equation `eq:non_hom_lin` at this point.
    pub equation: HillEquation,
    /// Sleigh mode: the gait, C_psi, limit cycle and roll coefficients.
    pub physical: Option<PhysicalPoint>,
}

/// Where a point's Hill equation comes from: the `[hill]` template (delta, epsilon replaced) or
/// the physical sleigh through the inverse map (`model::inverse`), holding C_psi (`xi_bar` None)
/// or the mean damping xi_bar (C_psi solved per point).
#[derive(Debug, Clone, PartialEq)]
pub enum PointSource {
    /// Nondimensional mode.
    Hill(HillEquation),
    /// The physical sleigh.
    Sleigh {
        /// The validated body.
        body: Body,
        /// Held mean damping, if any.
        xi_bar: Option<f64>,
    },
}

impl PointSource {
    /// The equation at (delta, epsilon); Err (with `unreachable` in its message) where no gait
    /// maps to the point or a coefficient is not finite.
    pub fn at(&self, delta: f64, epsilon: f64) -> Result<ScenarioPoint, Unreachable> {
        let unreachable = |reason: String| Unreachable {
            delta,
            epsilon,
            reason,
        };
        match self {
            PointSource::Hill(template) => {
                let p = EquationSource::Hill(*template).at(delta, epsilon)?;
                Ok(ScenarioPoint {
                    equation: p.equation,
                    physical: None,
                })
            }
            PointSource::Sleigh { body, xi_bar } => {
                let p = match xi_bar {
                    None => inverse::inverse(body, delta, epsilon),
                    Some(x) => inverse::inverse_with_xi_bar(body, delta, epsilon, *x),
                }
                .map_err(|e| match e {
                    InverseError::Unreachable { reason, .. } => unreachable(reason),
                    InverseError::Model(m) => unreachable(m.to_string()),
                })?;
                let mut equation = HillEquation::from_roll(&p.roll);
                if let Some(x) = xi_bar {
                    // Held exactly (the inverse map reproduces it only to rounding), so that
                    // xi_bar = 0 is recognised as zero mean damping by the classification.
                    equation.xi0 = *x;
                }
                equation
                    .validate()
                    .map_err(|e| unreachable(e.to_string()))?;
                Ok(ScenarioPoint {
                    equation,
                    physical: Some(p),
                })
            }
        }
    }

    /// One chart point (the same values as `analysis::chart::evaluate`).
    pub fn evaluate(&self, delta: f64, epsilon: f64, layers: Layers) -> ChartPoint {
        if let PointSource::Hill(t) = self {
            return chart::evaluate(&EquationSource::Hill(*t), delta, epsilon, layers);
        }
        let unreachable = ChartPoint {
            delta,
            epsilon,
            max_abs: None,
            class: Class::Unreachable,
            xi_bar: None,
            forcing: None,
            amplitude: None,
        };
        let Ok(p) = self.at(delta, epsilon) else {
            return unreachable;
        };
        let eq = &p.equation;
        let (max_abs, class) = floquet::stability(eq);
        if !max_abs.is_finite() {
            return unreachable;
        }
        ChartPoint {
            delta,
            epsilon,
            max_abs: Some(max_abs),
            class,
            xi_bar: layers.xi_bar.then_some(eq.xi_bar()),
            forcing: if layers.forcing {
                response::forcing_coefficient(eq)
            } else {
                None
            },
            amplitude: if layers.amplitude && class == Class::Stable {
                response::steady_amplitude(eq)
            } else {
                None
            },
        }
    }

    /// The chart of `spec`: hill mode through `analysis::chart::sweep`; sleigh mode by the same
    /// row-major parallel sweep with the inverse map per point (until the analysis layer's
    /// `EquationSource::Sleigh` lands).
    pub fn sweep(&self, spec: &ChartSpec, cancel: &AtomicBool) -> Result<Chart, Cancelled> {
        if let PointSource::Hill(t) = self {
            return chart::sweep(spec, &EquationSource::Hill(*t), cancel, None);
        }
        let start = Instant::now();
        let points = (0..spec.len())
            .into_par_iter()
            .map(|idx| {
                if cancel.load(Ordering::Relaxed) {
                    return Err(Cancelled);
                }
                let (i, j) = (idx % spec.n_delta, idx / spec.n_delta);
                Ok(self.evaluate(spec.delta_at(i), spec.epsilon_at(j), spec.layers))
            })
            .collect::<Result<Vec<_>, Cancelled>>()?;
        Ok(Chart {
            spec: *spec,
            points,
            elapsed: start.elapsed(),
            threads: chart::threads(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_is_valid() {
        assert_eq!(Scenario::default().validate(), Ok(()));
    }

    #[test]
    fn errors_name_the_field_and_range() {
        let mut s = Scenario::default();
        s.body.density = -3.0;
        let e = s.validate().unwrap_err();
        assert_eq!(e.field(), "body.density");
        assert_eq!(e.to_string(), "body.density must be > 0 (got -3)");

        let mut s = Scenario::default();
        s.body.semi_major = 0.04;
        assert_eq!(s.validate().unwrap_err().field(), "body.semi_major");

        let mut s = Scenario::default();
        s.chart.delta = [1.0, 1.0];
        let e = s.validate().unwrap_err();
        assert_eq!(e.field(), "chart.delta");
        assert!(e.to_string().contains("min < max"), "{e}");

        let mut s = Scenario::default();
        s.chart.grid = [0, 10];
        assert_eq!(s.validate().unwrap_err().field(), "chart.grid");
        s.chart.grid = [10, MAX_GRID + 1];
        assert_eq!(s.validate().unwrap_err().field(), "chart.grid");

        let mut s = Scenario::default();
        s.hill.xi0 = f64::NAN;
        let e = s.validate().unwrap_err();
        assert_eq!(e.field(), "hill.xi0");
        assert!(e.to_string().contains("finite"), "{e}");

        let mut s = Scenario::default();
        s.trajectory.periods = 0;
        assert_eq!(s.validate().unwrap_err().field(), "trajectory.periods");

        let s = Scenario {
            version: 2,
            ..Scenario::default()
        };
        assert_eq!(
            s.validate().unwrap_err().to_string(),
            "version must be 1 (got 2)"
        );
    }
}
