//! What a chart axis is (`[chart] x`, `y`; `--x FIELD:MIN:MAX`): delta, epsilon, the gait's
//! A or Omega, the held mean damping, or a numeric scenario field by its TOML path (the
//! [`FIELDS`] table), and the check of a pair of axes against the scenario's mode. The map from
//! a grid point on two axes to its Hill equation is `app::axes::Plane`.

use super::{Mode, Scenario, ScenarioError};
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
    pub(crate) get: fn(&Scenario) -> f64,
    pub(crate) set: fn(&mut Scenario, f64),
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
