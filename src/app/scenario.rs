//! A scenario: everything a preset file holds (see `presets/README.md` for the schema).
//! Loading, validation with file:line:col messages, `--set` overrides and atomic saving live in
//! `app::preset`.

use crate::analysis::chart::{self, Cancelled, Chart, ChartSpec, Layers};
use crate::analysis::hill::Forcing;
use crate::analysis::hill::HillEquation;
use crate::analysis::settle::SettledClass;
use crate::analysis::source::{EquationSource, SleighSource};
pub mod axis;

use crate::model::body::{Body, BodyError, BodyParams};
use axis::Axis;
use serde::{Deserialize, Serialize};
use std::sync::atomic::AtomicBool;

/// The current preset format version.
pub const VERSION: u32 = 1;

/// Largest grid size accepted per chart axis.
pub const MAX_GRID: usize = 2000;

/// Largest |delta| accepted in a chart window, the cursor or a point given on the command line
/// (the Hill equation's integrator is built for |delta| of order 1; beyond this its step count
/// and accuracy degrade).
pub const MAX_DELTA: f64 = 1000.0;

/// Largest epsilon accepted in a chart window, the cursor or a point (see [`MAX_DELTA`]).
pub const MAX_EPSILON: f64 = 1000.0;

/// A point (delta, epsilon) within |delta| <= [`MAX_DELTA`], |epsilon| <= [`MAX_EPSILON`].
pub fn check_point(delta: f64, epsilon: f64) -> Result<(), ScenarioError> {
    bounded("delta", delta, MAX_DELTA)?;
    bounded("epsilon", epsilon, MAX_EPSILON)
}

/// `value` finite with |value| <= max.
fn bounded(field: &str, value: f64, max: f64) -> Result<(), ScenarioError> {
    if value.is_finite() && value.abs() <= max {
        Ok(())
    } else {
        Err(ScenarioError::range(
            field,
            &format!("in [-{max}, {max}]"),
            value,
        ))
    }
}

/// Longest `title` accepted, characters (a figure wraps it to at most three lines).
pub const MAX_TITLE_CHARS: usize = 160;
/// Longest `caption` accepted, characters.
pub const MAX_CAPTION_CHARS: usize = 400;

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
}

impl ScenarioError {
    /// The TOML key path of the offending field (`version`, `body.density`, `chart.grid`, ...).
    pub fn field(&self) -> String {
        match self {
            ScenarioError::Version(_) => "version".into(),
            ScenarioError::OutOfRange { field, .. } | ScenarioError::EmptyWindow { field, .. } => {
                field.clone()
            }
            ScenarioError::Body(BodyError::NotPositive { field, .. })
            | ScenarioError::Body(BodyError::Negative { field, .. })
            | ScenarioError::Body(BodyError::NotFinite { field, .. }) => format!("body.{field}"),
            ScenarioError::Body(BodyError::Derived(d)) => format!("body.{}", d.field),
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

/// A window [min, max]: both finite, min < max, and a finite width max - min (a chart's grid
/// steps through it).
fn window(field: &str, w: [f64; 2]) -> Result<(), ScenarioError> {
    finite(field, w[0])?;
    finite(field, w[1])?;
    if w[0] >= w[1] {
        return Err(ScenarioError::EmptyWindow {
            field: field.to_string(),
            min: w[0],
            max: w[1],
        });
    }
    if !(w[1] - w[0]).is_finite() {
        return Err(ScenarioError::range(
            field,
            "a window [min, max] whose width max - min is finite",
            format!("[{:e}, {:e}]", w[0], w[1]),
        ));
    }
    Ok(())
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
    /// max |lambda| itself as a heat map (log scale).
    MaxAbs,
    /// Mean damping xi_bar.
    XiBar,
    /// Forcing coefficient |C1 / (4 delta - 1)|.
    Forcing,
    /// Steady forced-response amplitude.
    Amplitude,
    /// Beyond the paper: the class of the periodic orbit of the full model `eq:full`.
    Full,
    /// Beyond the paper: max |psi| of the motion of `eq:full` from the upright gait once it
    /// settled (capsized marked).
    Roll,
    /// Beyond the paper: the reduced and the full verdicts compared.
    Agreement,
}

impl LayerName {
    /// The layer's value at a chart point (None where undefined; never NaN, may be infinite).
    /// The roll layer is in degrees, and None where the motion capsized. One definition for
    /// the explorer's heat map and the figures.
    pub fn value_at(self, p: &chart::ChartPoint) -> Option<f64> {
        let v = match self {
            Self::Stability | Self::MaxAbs => p.max_abs,
            Self::XiBar => p.xi_bar,
            Self::Forcing => p.forcing,
            Self::Amplitude => p.amplitude,
            Self::Full => p.full.and_then(|f| f.max_abs),
            Self::Roll => p
                .full
                .filter(|f| f.settled != SettledClass::Capsized)
                .and_then(|f| f.roll_max_abs_psi)
                .map(f64::to_degrees),
            Self::Agreement => None,
        };
        v.filter(|x| !x.is_nan())
    }

    /// True for the layers computed from the full model `eq:full` (sleigh mode).
    pub fn is_full(self) -> bool {
        matches!(
            self,
            LayerName::Full | LayerName::Roll | LayerName::Agreement
        )
    }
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
    /// The x axis (default delta; see `app::axes`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub x: Option<Axis>,
    /// The y axis (default epsilon).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub y: Option<Axis>,
    /// [min, max] of an x axis other than delta and epsilon (whose windows are `delta` and
    /// `epsilon`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub x_range: Option<[f64; 2]>,
    /// [min, max] of a y axis other than delta and epsilon.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub y_range: Option<[f64; 2]>,
}

impl Default for ChartParams {
    fn default() -> Self {
        Self {
            delta: [-0.25, 2.5],
            epsilon: [0.0, 1.0],
            grid: [200, 100],
            layer: LayerName::Stability,
            overlays: vec![Overlay::Curves, Overlay::XiBarZero],
            x: None,
            y: None,
            x_range: None,
            y_range: None,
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

/// What the explorer's roll pane shows first (`[trajectory] view`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum TrajectoryView {
    /// psi(tau).
    #[default]
    Time,
    /// Phase portrait (psi, psi').
    Phase,
    /// The (u, thetadot) figure-8 of the limit cycle (sleigh mode; psi(tau) in hill mode).
    Figure8,
}

impl TrajectoryView {
    /// True for the default view (not written to a saved file).
    pub fn is_time(&self) -> bool {
        *self == TrajectoryView::Time
    }
}

/// `[[bookmarks]]`: a named chart point (the explorer's `m` / `'` marks).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Bookmark {
    /// Name (the explorer uses one letter).
    pub name: String,
    /// delta of the point.
    pub delta: f64,
    /// epsilon of the point.
    pub epsilon: f64,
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
    /// The view the explorer opens on (optional; default psi(tau)).
    #[serde(skip_serializing_if = "TrajectoryView::is_time")]
    pub view: TrajectoryView,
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
            view: TrajectoryView::Time,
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
    /// The title written for print (figures, `presets`, the explorer's title), symbols typeset
    /// (ψ, δ, ε, ξ̄, C_ψ) with units; empty: the preset's name stands in ([`Scenario::title_or`]).
    #[serde(skip_serializing_if = "String::is_empty")]
    pub title: String,
    /// An optional sentence under a figure's title (what the figure shows), for print.
    #[serde(skip_serializing_if = "String::is_empty")]
    pub caption: String,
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
    /// Named chart points (optional; written last, as `[[bookmarks]]`).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub bookmarks: Vec<Bookmark>,
}

impl Default for Scenario {
    fn default() -> Self {
        Self {
            version: VERSION,
            description: String::new(),
            title: String::new(),
            caption: String::new(),
            mode: Mode::Sleigh,
            body: BodyParams::default(),
            damping: None,
            hill: HillParams::default(),
            chart: ChartParams::default(),
            cursor: CursorParams::default(),
            trajectory: TrajectoryParams::default(),
            bookmarks: Vec::new(),
        }
    }
}

impl Scenario {
    /// The title for print, or `name` (the preset's slug) when the file has none.
    pub fn title_or(&self, name: &str) -> String {
        if self.title.trim().is_empty() {
            name.to_string()
        } else {
            self.title.clone()
        }
    }

    /// Check every field; the error names the field (TOML key path) and its valid range.
    /// Unknown modes, layers, overlays and models are already rejected when deserialising.
    pub fn validate(&self) -> Result<(), ScenarioError> {
        if self.version != VERSION {
            return Err(ScenarioError::Version(self.version));
        }
        for (field, text, max) in [
            ("title", &self.title, MAX_TITLE_CHARS),
            ("caption", &self.caption, MAX_CAPTION_CHARS),
        ] {
            let n = text.chars().count();
            if n > max || text.chars().any(char::is_control) {
                return Err(ScenarioError::range(
                    field,
                    &format!("one line of at most {max} characters"),
                    format!("{n} characters"),
                ));
            }
        }
        // Body::new also checks the derived quantities (volume, mass, sigma_1 ...).
        Body::new(self.body)?;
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
        for (field, w, max) in [
            ("chart.delta", c.delta, MAX_DELTA),
            ("chart.epsilon", c.epsilon, MAX_EPSILON),
        ] {
            if w[0].abs().max(w[1].abs()) > max {
                return Err(ScenarioError::range(
                    field,
                    &format!("a window within [-{max}, {max}]"),
                    format!("[{:e}, {:e}]", w[0], w[1]),
                ));
            }
        }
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
        let (x, y) = self.axes();
        axis::check_axes(self, x, y)?;
        for (i, (name, range)) in [("chart.x_range", c.x_range), ("chart.y_range", c.y_range)]
            .into_iter()
            .enumerate()
        {
            let axis = if i == 0 { x } else { y };
            match (axis.is_chart(), range) {
                (_, Some(w)) => window(name, w)?,
                (false, None) => {
                    return Err(ScenarioError::range(
                        name,
                        &format!("a window [min, max] of the {axis} axis"),
                        "none",
                    ));
                }
                (true, None) => {}
            }
        }
        bounded("cursor.delta", self.cursor.delta, MAX_DELTA)?;
        bounded("cursor.epsilon", self.cursor.epsilon, MAX_EPSILON)?;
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
        for b in &self.bookmarks {
            if b.name.trim().is_empty() {
                return Err(ScenarioError::range(
                    "bookmarks.name",
                    "a non-empty name",
                    format!("{:?}", b.name),
                ));
            }
            finite("bookmarks.delta", b.delta)?;
            finite("bookmarks.epsilon", b.epsilon)?;
        }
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
        let (x, y) = (self.axis_window(0), self.axis_window(1));
        ChartSpec {
            delta: (x[0], x[1]),
            epsilon: (y[0], y[1]),
            n_delta: c.grid[0],
            n_epsilon: c.grid[1],
            layers: Layers {
                xi_bar: c.layer == LayerName::XiBar
                    || (self.mode == Mode::Sleigh && c.overlays.contains(&Overlay::XiBarZero)),
                forcing: c.layer == LayerName::Forcing,
                amplitude: c.layer == LayerName::Amplitude,
                full: c.layer.is_full(),
            },
        }
    }

    /// The chart axes (x, y): `chart.x` / `chart.y`, default (delta, epsilon).
    pub fn axes(&self) -> (Axis, Axis) {
        (
            self.chart.x.unwrap_or(Axis::Delta),
            self.chart.y.unwrap_or(Axis::Epsilon),
        )
    }

    /// The window of axis 0 (x) or 1 (y): `chart.delta` for delta, `chart.epsilon` for
    /// epsilon, else `chart.x_range` / `chart.y_range` (a unit window if missing, which
    /// `validate` refuses).
    pub fn axis_window(&self, which: usize) -> [f64; 2] {
        let c = &self.chart;
        let (axis, range) = if which == 0 {
            (self.axes().0, c.x_range)
        } else {
            (self.axes().1, c.y_range)
        };
        match axis {
            Axis::Delta => c.delta,
            Axis::Epsilon => c.epsilon,
            _ => range.unwrap_or([0.0, 1.0]),
        }
    }

    /// Set axis 0 (x) or 1 (y) and its window (stored where [`Scenario::axis_window`] reads
    /// it). The other axis's window is left as it is.
    pub fn set_axis(&mut self, which: usize, axis: Axis, window: [f64; 2]) {
        let c = &mut self.chart;
        let (slot, range) = if which == 0 {
            (&mut c.x, &mut c.x_range)
        } else {
            (&mut c.y, &mut c.y_range)
        };
        let default = if which == 0 {
            Axis::Delta
        } else {
            Axis::Epsilon
        };
        *slot = (axis != default).then_some(axis);
        match axis {
            Axis::Delta => c.delta = window,
            Axis::Epsilon => c.epsilon = window,
            _ => *range = Some(window),
        }
    }

    /// Set the window of axis 0 (x) or 1 (y), whichever axis it is.
    pub fn set_window(&mut self, which: usize, window: [f64; 2]) {
        let (x, y) = self.axes();
        self.set_axis(which, if which == 0 { x } else { y }, window);
    }

    /// The validated body of `[body]` (sleigh mode).
    pub fn body(&self) -> Result<Body, ScenarioError> {
        Ok(Body::new(self.body)?)
    }

    /// The analysis layer's equation source of this scenario: hill mode, the `[hill]` template
    /// (each point's delta and epsilon replace its own); sleigh mode, the validated body through
    /// the inverse map, holding C_psi or (with `[damping]`) the mean damping xi_bar.
    pub fn source(&self) -> Result<EquationSource, ScenarioError> {
        self.validate()?;
        Ok(match self.mode {
            Mode::Hill => EquationSource::Hill(self.hill_equation(0.0, 0.0)),
            Mode::Sleigh => EquationSource::Sleigh(SleighSource {
                body: self.body()?,
                xi_bar: self.damping.map(|d| d.xi_bar),
            }),
        })
    }

    /// The chart of `spec` for this scenario (`analysis::chart::sweep`, rayon-parallel,
    /// cancellable through `cancel`).
    pub fn chart(&self, spec: &ChartSpec, cancel: &AtomicBool) -> Result<Chart, ChartError> {
        Ok(chart::sweep(spec, &self.source()?, cancel, None)?)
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
