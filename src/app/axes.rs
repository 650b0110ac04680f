//! Chart axes: any two parameters of a scenario (`[chart] x`, `y`; `--x FIELD:MIN:MAX`).
//!
//! An axis is delta or epsilon (the chart coordinates of `eq:non_hom_lin`), the gait's torque
//! amplitude A or frequency Omega (sleigh mode, through the forward map `eq:lc` ->
//! `eq:delta`, `eq:epsilon`; no inverse map needed), or a numeric scenario field by its TOML
//! path (`body.c_psi`, `damping.xi_bar`, `hill.xi0`, ...). A [`Plane`] is the scenario with its
//! two axes: [`Plane::equation_at`] is the one map from a grid point to its Hill equation.
//! Coordinates that are not axes come from the scenario: the cursor's (delta, epsilon), or
//! the cursor's gait (its inverse map) when an axis is A or Omega.

use crate::analysis::hill::HillEquation;
use crate::analysis::source::{EquationSource, FullSetup, GridSource, PointEquation};
pub use crate::app::scenario::axis::{Axis, FIELDS, FieldInfo, axis_names, check_axes};
use crate::app::scenario::{DampingTarget, Mode, Scenario, ScenarioError};
use crate::model::ModelError;
use crate::model::limit_cycle::Gait;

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

impl Plane {
    /// The scenario at the grid point (x, y) as far as the full model needs it: the scenario
    /// itself, or a copy with the field axes (and a held xi_bar) set.
    fn scenario_at(&self, x: f64, y: f64) -> std::borrow::Cow<'_, Scenario> {
        let mut changed: Option<Scenario> = None;
        for (axis, v) in [(self.x, x), (self.y, y)] {
            match axis {
                Axis::XiBarTarget => {
                    changed.get_or_insert_with(|| self.scenario.clone()).damping =
                        Some(DampingTarget { xi_bar: v });
                }
                Axis::Field(f) => (f.set)(changed.get_or_insert_with(|| self.scenario.clone()), v),
                _ => {}
            }
        }
        match changed {
            Some(s) => std::borrow::Cow::Owned(s),
            None => std::borrow::Cow::Borrowed(&self.scenario),
        }
    }
}

impl GridSource for Plane {
    fn point_at(&self, x: f64, y: f64) -> Option<PointEquation> {
        self.equation_at(x, y).ok()
    }

    /// On the (delta, epsilon) axes (either order) the scenario's own source directly, without
    /// building the point (a chart sweep's hot path); elsewhere `point_at`'s equation.
    fn equation_at(&self, x: f64, y: f64) -> Option<HillEquation> {
        if self.x.is_chart() && self.y.is_chart() {
            let mut chart = (self.scenario.cursor.delta, self.scenario.cursor.epsilon);
            for (axis, v) in [(self.x, x), (self.y, y)] {
                if axis == Axis::Delta {
                    chart.0 = v;
                } else {
                    chart.1 = v;
                }
            }
            return self.source.equation_at(chart.0, chart.1);
        }
        self.point_at(x, y).map(|p| p.equation)
    }

    /// Sleigh mode: the body at (x, y) (a body field axis changes it) and the scenario's
    /// `[trajectory]` psi0, psidot0 (the settling run starts there, as `floquet --model full`).
    fn full_setup(&self, x: f64, y: f64) -> Option<FullSetup> {
        if self.scenario.mode != Mode::Sleigh {
            return None;
        }
        let s = self.scenario_at(x, y);
        Some(FullSetup {
            body: s.body().ok()?,
            psi0: s.trajectory.psi0,
            psidot0: s.trajectory.psidot0,
        })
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
