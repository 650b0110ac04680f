//! Chart axes: any two parameters of a scenario (`[chart] x`, `y`; `--x FIELD:MIN:MAX`).
//!
//! An axis is delta or epsilon (the chart coordinates of `eq:non_hom_lin`), the gait's torque
//! amplitude A or frequency Omega (sleigh mode, through the forward map `eq:lc` ->
//! `eq:delta`, `eq:epsilon`; no inverse map needed), or a numeric scenario field by its TOML
//! path (`body.c_psi`, `damping.xi_bar`, `hill.xi0`, ...). A [`Plane`] is the scenario with its
//! two axes: [`Plane::equation_at`] is the one map from a grid point to its Hill equation.
//! Coordinates that are not axes come from the scenario: the cursor's (delta, epsilon), or
//! the cursor's gait (its inverse map) when an axis is A or Omega.

use crate::analysis::source::{EquationSource, GridSource, PointEquation};
use crate::app::scenario::{DampingTarget, Mode, Scenario, ScenarioError};
use crate::model::ModelError;
use crate::model::limit_cycle::Gait;
use std::fmt;
use std::str::FromStr;

/// A numeric scenario field that can be an axis.
#[derive(Debug)]
pub struct FieldInfo {
    /// TOML key path, e.g. `body.c_psi`.
    pub path: &'static str,
    /// Axis label symbol (Unicode), e.g. `C_ψ`.
    pub symbol: &'static str,
    /// Unit ("" when nondimensional).
    pub unit: &'static str,
    /// The mode in which the field changes the equation.
    pub mode: Mode,
    get: fn(&Scenario) -> f64,
    set: fn(&mut Scenario, f64),
}

macro_rules! fields {
    ($($path:literal, $sym:literal, $unit:literal, $mode:ident, |$s:ident| $field:expr;)*) => {
        /// Every scenario field accepted as an axis.
        pub const FIELDS: &[FieldInfo] = &[$(FieldInfo {
            path: $path,
            symbol: $sym,
            unit: $unit,
            mode: Mode::$mode,
            get: |$s| $field,
            set: |$s, v| $field = v,
        }),*];
    };
}

fields!(
    "body.density", "ρ", "kg/m³", Sleigh, |s| s.body.density;
    "body.water_density", "ρ_w", "kg/m³", Sleigh, |s| s.body.water_density;
    "body.semi_major", "a", "m", Sleigh, |s| s.body.semi_major;
    "body.semi_minor", "c", "m", Sleigh, |s| s.body.semi_minor;
    "body.b", "b", "m", Sleigh, |s| s.body.b;
    "body.h", "h", "m", Sleigh, |s| s.body.h;
    "body.c_u", "C_u", "kg/s", Sleigh, |s| s.body.c_u;
    "body.c_theta", "C_θ", "kg m²/s", Sleigh, |s| s.body.c_theta;
    "body.c_psi", "C_ψ", "kg m²/s", Sleigh, |s| s.body.c_psi;
    "body.gravity", "g", "m/s²", Sleigh, |s| s.body.gravity;
    "hill.gamma", "γ", "rad", Hill, |s| s.hill.gamma;
    "hill.xi0", "ξ₀", "", Hill, |s| s.hill.xi0;
    "hill.xi_cos", "ξ_c", "", Hill, |s| s.hill.xi_cos;
    "hill.xi_sin", "ξ_s", "", Hill, |s| s.hill.xi_sin;
    "hill.forcing.c1", "c₁", "", Hill, |s| s.hill.forcing.c1;
    "hill.forcing.s1", "s₁", "", Hill, |s| s.hill.forcing.s1;
    "hill.forcing.c3", "c₃", "", Hill, |s| s.hill.forcing.c3;
    "hill.forcing.s3", "s₃", "", Hill, |s| s.hill.forcing.s3;
);

/// `damping.xi_bar`: the held mean damping (the `[damping]` table appears when it is an axis).
const XI_BAR_TARGET: &str = "damping.xi_bar";

/// One chart axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Axis {
    /// delta of `eq:non_hom_lin`.
    Delta,
    /// epsilon of `eq:non_hom_lin`.
    Epsilon,
    /// Torque amplitude A, N m (sleigh mode).
    Amplitude,
    /// Torque frequency Omega, rad/s (sleigh mode).
    Omega,
    /// `damping.xi_bar`: the held mean damping xi_bar (sleigh mode).
    XiBarTarget,
    /// A scenario field of [`FIELDS`].
    Field(&'static FieldInfo),
}

impl PartialEq for FieldInfo {
    fn eq(&self, other: &Self) -> bool {
        self.path == other.path
    }
}

impl Eq for FieldInfo {}

/// The names accepted for an axis, for messages.
pub fn axis_names() -> String {
    let mut names = vec!["delta", "epsilon", "amplitude", "omega", XI_BAR_TARGET];
    names.extend(FIELDS.iter().map(|f| f.path));
    names.join(", ")
}

impl FromStr for Axis {
    type Err = String;
    fn from_str(s: &str) -> Result<Axis, String> {
        Ok(match s.trim() {
            "delta" => Axis::Delta,
            "epsilon" => Axis::Epsilon,
            "amplitude" => Axis::Amplitude,
            "omega" => Axis::Omega,
            XI_BAR_TARGET => Axis::XiBarTarget,
            other => Axis::Field(
                FIELDS
                    .iter()
                    .find(|f| f.path == other)
                    .ok_or_else(|| format!("`{other}` is not an axis; axes: {}", axis_names()))?,
            ),
        })
    }
}

impl Axis {
    /// The name as written in presets, flags and CSV headers.
    pub fn name(self) -> &'static str {
        match self {
            Axis::Delta => "delta",
            Axis::Epsilon => "epsilon",
            Axis::Amplitude => "amplitude",
            Axis::Omega => "omega",
            Axis::XiBarTarget => XI_BAR_TARGET,
            Axis::Field(f) => f.path,
        }
    }

    /// A figure label: symbol and unit, e.g. `δ`, `A (N m)`, `C_ψ (kg m²/s)`.
    pub fn label(self) -> String {
        let (sym, unit) = match self {
            Axis::Delta => ("δ", ""),
            Axis::Epsilon => ("ε", ""),
            Axis::Amplitude => ("A", "N m"),
            Axis::Omega => ("Ω", "rad/s"),
            Axis::XiBarTarget => ("ξ̄", ""),
            Axis::Field(f) => (f.symbol, f.unit),
        };
        if unit.is_empty() {
            sym.to_string()
        } else {
            format!("{sym} ({unit})")
        }
    }

    /// True for the gait coordinates A and Omega.
    pub fn is_gait(self) -> bool {
        matches!(self, Axis::Amplitude | Axis::Omega)
    }

    /// True for the chart coordinates delta and epsilon.
    pub fn is_chart(self) -> bool {
        matches!(self, Axis::Delta | Axis::Epsilon)
    }
}

impl fmt::Display for Axis {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl serde::Serialize for Axis {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.name())
    }
}

impl<'de> serde::Deserialize<'de> for Axis {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Axis, D::Error> {
        let s = String::deserialize(d)?;
        s.parse().map_err(serde::de::Error::custom)
    }
}

/// Check a pair of axes against the scenario's mode; `field` is `chart.x` / `chart.y` of the
/// offending axis.
pub fn check_axes(s: &Scenario, x: Axis, y: Axis) -> Result<(), ScenarioError> {
    let bad = |field: &str, expected: String, got: Axis| ScenarioError::OutOfRange {
        field: field.to_string(),
        expected,
        got: got.name().to_string(),
    };
    if x == y {
        return Err(bad("chart.y", "an axis other than chart.x".into(), y));
    }
    if (x.is_chart() && y.is_gait()) || (x.is_gait() && y.is_chart()) {
        return Err(bad(
            "chart.y",
            format!(
                "{} when chart.x is {x} (a point is either (delta, epsilon) or a gait \
                 (amplitude, omega))",
                if x.is_gait() {
                    "the other gait axis or a scenario field"
                } else {
                    "delta, epsilon or a scenario field"
                }
            ),
            y,
        ));
    }
    for (field, a) in [("chart.x", x), ("chart.y", y)] {
        let needs = match a {
            Axis::Amplitude | Axis::Omega | Axis::XiBarTarget => Some(Mode::Sleigh),
            Axis::Field(f) => Some(f.mode),
            Axis::Delta | Axis::Epsilon => None,
        };
        if let Some(m) = needs
            && m != s.mode
        {
            let mode = if m == Mode::Sleigh { "sleigh" } else { "hill" };
            return Err(bad(
                field,
                format!("an axis of this mode ({a} is a {mode}-mode axis)"),
                a,
            ));
        }
        if matches!(a, Axis::Field(f) if f.path == "body.c_psi")
            && (s.damping.is_some() || x == Axis::XiBarTarget || y == Axis::XiBarTarget)
        {
            return Err(bad(
                field,
                "not body.c_psi while the mean damping is held ([damping] or a damping.xi_bar axis)"
                    .into(),
                a,
            ));
        }
    }
    Ok(())
}

/// A chart point's equation could not be formed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlaneError {
    /// The scenario with the axis values set is invalid (e.g. a negative density).
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// (delta, epsilon) is unreachable or not finite.
    #[error(transparent)]
    Unreachable(#[from] crate::analysis::source::Unreachable),
    /// The gait has no limit cycle (or an unbounded one).
    #[error(transparent)]
    Gait(#[from] ModelError),
    /// The cursor's (delta, epsilon) has no gait, so A or Omega has no default.
    #[error(
        "the cursor ({0}) is unreachable, so the other gait coordinate has no value; chart amplitude and omega together"
    )]
    NoCursorGait(String),
}

/// A scenario with its two chart axes: the map from a grid point (x, y) to a Hill equation.
#[derive(Debug, Clone)]
pub struct Plane {
    /// The x axis.
    pub x: Axis,
    /// The y axis.
    pub y: Axis,
    scenario: Scenario,
    /// The scenario's own source (used as is when no axis is a field).
    source: EquationSource,
    /// The cursor's gait (sleigh mode, when it is reachable).
    cursor_gait: Option<Gait>,
}

impl Plane {
    /// The plane of `scenario` over its `[chart]` axes (validated).
    pub fn new(scenario: &Scenario) -> Result<Plane, ScenarioError> {
        let source = scenario.source()?;
        let (x, y) = scenario.axes();
        let cursor_gait = match &source {
            EquationSource::Sleigh(_) if x.is_gait() || y.is_gait() => source
                .at(scenario.cursor.delta, scenario.cursor.epsilon)
                .ok()
                .and_then(|p| p.physical.map(|ph| ph.gait)),
            _ => None,
        };
        Ok(Plane {
            x,
            y,
            scenario: scenario.clone(),
            source,
            cursor_gait,
        })
    }

    /// True on the default axes (x = delta, y = epsilon).
    pub fn is_default(&self) -> bool {
        self.x == Axis::Delta && self.y == Axis::Epsilon
    }

    /// The Hill equation at the grid point (x, y): delta and epsilon directly (hill mode) or
    /// through the inverse map (sleigh mode), or a gait (A, Omega) through the forward map;
    /// a field axis sets that field of the scenario first.
    pub fn equation_at(&self, x: f64, y: f64) -> Result<PointEquation, PlaneError> {
        let mut chart = (self.scenario.cursor.delta, self.scenario.cursor.epsilon);
        let mut gait = self.cursor_gait;
        let mut changed: Option<Scenario> = None;
        for (axis, v) in [(self.x, x), (self.y, y)] {
            match axis {
                Axis::Delta => chart.0 = v,
                Axis::Epsilon => chart.1 = v,
                Axis::Amplitude | Axis::Omega => {
                    let cursor = format!(
                        "delta = {}, epsilon = {}",
                        self.scenario.cursor.delta, self.scenario.cursor.epsilon
                    );
                    let g = gait
                        .get_or_insert(self.cursor_gait.ok_or(PlaneError::NoCursorGait(cursor))?);
                    if axis == Axis::Amplitude {
                        g.amplitude = v;
                    } else {
                        g.omega = v;
                    }
                }
                Axis::XiBarTarget => {
                    changed.get_or_insert_with(|| self.scenario.clone()).damping =
                        Some(DampingTarget { xi_bar: v });
                }
                Axis::Field(f) => (f.set)(changed.get_or_insert_with(|| self.scenario.clone()), v),
            }
        }
        let own;
        let source = match &changed {
            Some(s) => {
                own = s.source()?;
                &own
            }
            None => &self.source,
        };
        if self.x.is_gait() || self.y.is_gait() {
            match (source, gait) {
                (EquationSource::Sleigh(sleigh), Some(g)) => Ok(sleigh.at_gait(g)?),
                // check_axes admits gait axes in sleigh mode only.
                _ => Err(ModelError::NoLimitCycle("a gait axis needs sleigh mode").into()),
            }
        } else {
            Ok(source.at(chart.0, chart.1)?)
        }
    }

    /// The cursor's position on this plane (None when a gait axis has no cursor gait).
    pub fn cursor(&self) -> Option<(f64, f64)> {
        let c = &self.scenario.cursor;
        let at = |a: Axis| -> Option<f64> {
            match a {
                Axis::Delta => Some(c.delta),
                Axis::Epsilon => Some(c.epsilon),
                Axis::Amplitude => self.cursor_gait.map(|g| g.amplitude),
                Axis::Omega => self.cursor_gait.map(|g| g.omega),
                Axis::XiBarTarget => self.scenario.damping.map(|d| d.xi_bar).or_else(|| {
                    self.source
                        .at(c.delta, c.epsilon)
                        .ok()
                        .map(|p| p.equation.xi_bar())
                }),
                Axis::Field(f) => Some((f.get)(&self.scenario)),
            }
        };
        Some((at(self.x)?, at(self.y)?))
    }

    /// Where the chart point (delta, epsilon) of a transition curve lies on this plane: itself
    /// on the (delta, epsilon) axes (either order), its gait (inverse map) on the gait plane;
    /// None on other axes (the curves are not defined there) or where unreachable.
    pub fn from_chart_point(&self, delta: f64, epsilon: f64) -> Option<(f64, f64)> {
        let pick = |a: Axis, g: Option<Gait>| -> Option<f64> {
            match a {
                Axis::Delta => Some(delta),
                Axis::Epsilon => Some(epsilon),
                Axis::Amplitude => g.map(|g| g.amplitude),
                Axis::Omega => g.map(|g| g.omega),
                _ => None,
            }
        };
        if self.x.is_chart() && self.y.is_chart() {
            Some((pick(self.x, None)?, pick(self.y, None)?))
        } else if self.x.is_gait() && self.y.is_gait() {
            let g = self.source.at(delta, epsilon).ok()?.physical?.gait;
            Some((pick(self.x, Some(g))?, pick(self.y, Some(g))?))
        } else {
            None
        }
    }

    /// True where the transition curves can be drawn on this plane.
    pub fn has_curves(&self) -> bool {
        (self.x.is_chart() && self.y.is_chart()) || (self.x.is_gait() && self.y.is_gait())
    }

    /// The scenario's own equation source (the (delta, epsilon) map of its mode).
    pub fn source(&self) -> &EquationSource {
        &self.source
    }
}

impl GridSource for Plane {
    fn point_at(&self, x: f64, y: f64) -> Option<PointEquation> {
        self.equation_at(x, y).ok()
    }
}

/// The axes a scenario of `mode` can chart, in the order the explorer cycles through them:
/// delta, epsilon, then (sleigh) the gait A, Omega, the held xi_bar and the body fields, or
/// (hill) the `[hill]` coefficients.
pub fn choices(mode: Mode) -> Vec<Axis> {
    let mut out = vec![Axis::Delta, Axis::Epsilon];
    if mode == Mode::Sleigh {
        out.extend([Axis::Amplitude, Axis::Omega, Axis::XiBarTarget]);
    }
    out.extend(FIELDS.iter().filter(|f| f.mode == mode).map(Axis::Field));
    out
}

/// The window an axis gets when it is chosen interactively: the scenario's own for delta and
/// epsilon, the `gait-plane` preset's for A and Omega, and around the scenario's value for a
/// field (half to one and a half times it; [0, 1] when it is 0).
pub fn default_window(s: &Scenario, axis: Axis) -> [f64; 2] {
    let around = |v: f64| {
        if v == 0.0 || !v.is_finite() {
            [0.0, 1.0]
        } else {
            let (a, b) = (0.5 * v, 1.5 * v);
            [a.min(b), a.max(b)]
        }
    };
    match axis {
        Axis::Delta => s.chart.delta,
        Axis::Epsilon => s.chart.epsilon,
        Axis::Amplitude => [0.02, 1.0],
        Axis::Omega => [0.3, 2.0],
        Axis::XiBarTarget => match s.damping {
            Some(d) if d.xi_bar != 0.0 => around(d.xi_bar),
            _ => [-0.5, 0.5],
        },
        Axis::Field(f) => around((f.get)(s)),
    }
}

/// The partner of `axis` when the other axis has to change with it: the other chart
/// coordinate, the other gait coordinate, or epsilon for a field.
fn partner(axis: Axis) -> Axis {
    match axis {
        Axis::Delta => Axis::Epsilon,
        Axis::Epsilon => Axis::Delta,
        Axis::Amplitude => Axis::Omega,
        Axis::Omega => Axis::Amplitude,
        _ => Axis::Epsilon,
    }
}

/// `s` with axis `which` (0 = x, 1 = y) set to `axis` and its [`default_window`]. The other
/// axis follows when the pair would be invalid: a gait axis pairs with the other gait axis
/// (or a field), delta and epsilon with each other (or a field), and an axis never with
/// itself. Not validated (a field axis may still be refused, e.g. c_psi with [damping]).
pub fn with_axis(s: &Scenario, which: usize, axis: Axis) -> Scenario {
    let mut out = s.clone();
    let (x, y) = s.axes();
    let (cur, other) = if which == 0 { (x, y) } else { (y, x) };
    if cur == axis {
        return out;
    }
    out.set_axis(which, axis, default_window(s, axis));
    let clash = other == axis
        || (axis.is_gait() && other.is_chart())
        || (axis.is_chart() && other.is_gait())
        || (axis == Axis::XiBarTarget && matches!(other, Axis::Field(f) if f.path == "body.c_psi"))
        || (other == Axis::XiBarTarget && matches!(axis, Axis::Field(f) if f.path == "body.c_psi"));
    if clash {
        // The partner of the new axis, unless that is the new axis's old place.
        let mut p = partner(axis);
        if p == axis {
            p = Axis::Delta;
        }
        out.set_axis(1 - which, p, default_window(s, p));
    }
    out
}

/// True when the transition curves (traced in (delta, epsilon)) can be drawn on these axes.
pub fn curves_defined(x: Axis, y: Axis) -> bool {
    (x.is_chart() && y.is_chart()) || (x.is_gait() && y.is_gait())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sleigh() -> Scenario {
        crate::app::preset::load("default").unwrap()
    }

    #[test]
    fn choosing_a_gait_axis_brings_the_other_gait_axis() {
        let s = with_axis(&sleigh(), 0, Axis::Amplitude);
        assert_eq!(s.axes(), (Axis::Amplitude, Axis::Omega));
        assert_eq!(s.axis_window(0), [0.02, 1.0]);
        assert_eq!(s.axis_window(1), [0.3, 2.0]);
        assert!(s.validate().is_ok());
        // Back to delta: y becomes epsilon again, with the scenario's windows.
        let b = with_axis(&s, 0, Axis::Delta);
        assert_eq!(b.axes(), (Axis::Delta, Axis::Epsilon));
        assert_eq!(b.axis_window(0), sleigh().chart.delta);
        assert!(b.validate().is_ok());
    }

    #[test]
    fn a_field_axis_gets_a_window_around_its_value_and_keeps_the_other_axis() {
        let c_psi: Axis = "body.c_psi".parse().unwrap();
        let s = with_axis(&sleigh(), 1, c_psi);
        assert_eq!(s.axes(), (Axis::Delta, c_psi));
        let w = s.axis_window(1);
        assert!(
            (w[0] - 0.005).abs() < 1e-15 && (w[1] - 0.015).abs() < 1e-15,
            "{w:?}"
        );
        assert!(s.validate().is_ok());
        // The same axis on both sides is never produced.
        let t = with_axis(&s, 0, c_psi);
        assert_eq!(t.axes(), (c_psi, Axis::Epsilon));
        assert!(t.validate().is_ok());
    }

    #[test]
    fn every_choice_of_a_mode_gives_a_valid_pair_from_the_default_axes() {
        for name in ["default", "hill"] {
            let s = crate::app::preset::load(name).unwrap();
            for a in choices(s.mode) {
                for which in [0, 1] {
                    let t = with_axis(&s, which, a);
                    assert!(
                        t.validate().is_ok(),
                        "{name} {which} {a}: {:?}",
                        t.validate()
                    );
                    let (x, y) = t.axes();
                    assert_eq!(if which == 0 { x } else { y }, a);
                }
            }
        }
    }
}
