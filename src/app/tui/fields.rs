//! The editable fields of the Parameters pane: grouping, display, nudging and typed entry.
//! Every change goes through [`check`] (the app layer's `Scenario::validate`) before it is kept.

use crate::app::axes::{self, Axis};
use crate::app::scenario::{DampingTarget, LayerName, Mode, Overlay, Scenario};
use crate::model::body::AddedMass;

/// One editable field.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum FieldId {
    /// Mode: sleigh / hill.
    Mode,
    /// body.density, kg/m^3.
    Density,
    /// body.water_density, kg/m^3.
    WaterDensity,
    /// body.semi_major, m.
    SemiMajor,
    /// body.semi_minor, m.
    SemiMinor,
    /// body.b, m.
    B,
    /// body.h, m.
    H,
    /// body.c_u, kg/s.
    CU,
    /// body.c_theta, kg m^2/s.
    CTheta,
    /// body.c_psi, kg m^2/s.
    CPsi,
    /// body.added_mass: lamb / none.
    AddedMass,
    /// body.gravity, m/s^2.
    Gravity,
    /// damping.xi_bar (off = use c_psi).
    XiBarTarget,
    /// hill.gamma, rad.
    Gamma,
    /// hill.xi0.
    Xi0,
    /// hill.xi_cos.
    XiCos,
    /// hill.xi_sin.
    XiSin,
    /// hill.forcing.c1.
    C1,
    /// hill.forcing.s1.
    S1,
    /// hill.forcing.c3.
    C3,
    /// hill.forcing.s3.
    S3,
    /// `chart.x`: the x axis (delta by default).
    XAxis,
    /// `chart.y`: the y axis (epsilon by default).
    YAxis,
    /// The x window's min: `chart.delta[0]` on the default axes, else `chart.x_range[0]`
    /// (or `chart.epsilon[0]` when x is epsilon).
    DeltaMin,
    /// The x window's max.
    DeltaMax,
    /// The y window's min: `chart.epsilon[0]` on the default axes, else `chart.y_range[0]`.
    EpsMin,
    /// The y window's max.
    EpsMax,
    /// `chart.grid[0]`.
    NDelta,
    /// `chart.grid[1]`.
    NEps,
    /// chart.layer.
    Layer,
    /// chart.overlays contains "curves".
    OverlayCurves,
    /// chart.overlays contains "xi_bar_zero".
    OverlayXiZero,
    /// trajectory.periods.
    Periods,
    /// trajectory.psi0, rad.
    Psi0,
    /// trajectory.psidot0.
    Psidot0,
}

/// Static description of a field.
#[derive(Debug, Clone, Copy)]
pub struct FieldSpec {
    /// The field.
    pub id: FieldId,
    /// Group heading.
    pub group: &'static str,
    /// Short label (the preset key).
    pub label: &'static str,
    /// Unit ("" when nondimensional).
    pub unit: &'static str,
    /// Fine nudge step (Left/Right); Shift multiplies by 10.
    pub step: f64,
}

const fn f(
    id: FieldId,
    group: &'static str,
    label: &'static str,
    unit: &'static str,
    step: f64,
) -> FieldSpec {
    FieldSpec {
        id,
        group,
        label,
        unit,
        step,
    }
}

use FieldId::*;

/// Every field, in display order.
pub const ALL: &[FieldSpec] = &[
    f(Mode, "mode", "mode", "", 1.0),
    f(Density, "body", "density", "kg/m3", 10.0),
    f(WaterDensity, "body", "water_density", "kg/m3", 10.0),
    f(SemiMajor, "body", "semi_major", "m", 0.005),
    f(SemiMinor, "body", "semi_minor", "m", 0.005),
    f(B, "body", "b", "m", 0.005),
    f(H, "body", "h", "m", 0.005),
    f(CU, "body", "c_u", "kg/s", 0.05),
    f(CTheta, "body", "c_theta", "kg m2/s", 0.05),
    f(AddedMass, "body", "added_mass", "", 1.0),
    f(Gravity, "body", "gravity", "m/s2", 0.1),
    f(CPsi, "damping", "c_psi", "kg m2/s", 0.001),
    f(XiBarTarget, "damping", "xi_bar", "", 0.05),
    f(Gamma, "hill", "gamma", "rad", 0.1),
    f(Xi0, "hill", "xi0", "", 0.01),
    f(XiCos, "hill", "xi_cos", "", 0.01),
    f(XiSin, "hill", "xi_sin", "", 0.01),
    f(C1, "hill", "forcing.c1", "", 0.01),
    f(S1, "hill", "forcing.s1", "", 0.01),
    f(C3, "hill", "forcing.c3", "", 0.01),
    f(S3, "hill", "forcing.s3", "", 0.01),
    f(XAxis, "chart", "x", "", 1.0),
    f(DeltaMin, "chart", "x.min", "", 0.05),
    f(DeltaMax, "chart", "x.max", "", 0.05),
    f(YAxis, "chart", "y", "", 1.0),
    f(EpsMin, "chart", "y.min", "", 0.02),
    f(EpsMax, "chart", "y.max", "", 0.02),
    f(NDelta, "chart", "grid.delta", "", 10.0),
    f(NEps, "chart", "grid.epsilon", "", 10.0),
    f(Layer, "chart", "layer", "", 1.0),
    f(OverlayCurves, "chart", "curves", "", 1.0),
    f(OverlayXiZero, "chart", "xi_bar_zero", "", 1.0),
    f(Periods, "trajectory", "periods", "", 1.0),
    f(Psi0, "trajectory", "psi0", "rad", 0.005),
    f(Psidot0, "trajectory", "psidot0", "", 0.005),
];

/// The spec of a field.
pub fn spec(id: FieldId) -> &'static FieldSpec {
    ALL.iter()
        .find(|s| s.id == id)
        .expect("every FieldId is in ALL")
}

/// The fields shown for a mode (body and damping in sleigh mode, the hill coefficients in hill mode).
pub fn visible(mode: Mode) -> Vec<FieldId> {
    ALL.iter()
        .filter(|s| match mode {
            Mode::Sleigh => s.group != "hill",
            Mode::Hill => s.group != "body" && s.group != "damping" && s.id != OverlayXiZero,
        })
        .map(|s| s.id)
        .collect()
}

/// The field's label as shown: the window fields are `x.min`, `x.max`, `y.min`, `y.max`,
/// listed under their axis row (`x`, `y`), which names the axis in full.
pub fn label(_s: &Scenario, id: FieldId) -> String {
    spec(id).label.to_string()
}

/// The nudge step of a field: a window field steps by 1/50 of its axis's window (the fixed
/// steps of delta and epsilon on the default axes).
pub fn step(s: &Scenario, id: FieldId) -> f64 {
    let which = match id {
        DeltaMin | DeltaMax => 0,
        EpsMin | EpsMax => 1,
        _ => return spec(id).step,
    };
    let (x, y) = s.axes();
    let axis = if which == 0 { x } else { y };
    match axis {
        Axis::Delta => spec(DeltaMin).step,
        Axis::Epsilon => spec(EpsMin).step,
        _ => {
            let [a, b] = s.axis_window(which);
            let w = (b - a).abs();
            if w > 0.0 && w.is_finite() {
                let p = 10f64.powf((w / 50.0).log10().floor());
                p.max(1e-12)
            } else {
                0.01
            }
        }
    }
}

fn window_mut(s: &mut Scenario, which: usize) -> &mut [f64; 2] {
    let (x, y) = s.axes();
    let axis = if which == 0 { x } else { y };
    let c = &mut s.chart;
    match axis {
        Axis::Delta => &mut c.delta,
        Axis::Epsilon => &mut c.epsilon,
        _ if which == 0 => c.x_range.get_or_insert([0.0, 1.0]),
        _ => c.y_range.get_or_insert([0.0, 1.0]),
    }
}

/// `s` with axis `which` moved `dir` places along [`axes::choices`] of its mode (wrapping).
fn cycle_axis(s: &Scenario, which: usize, dir: i32) -> Scenario {
    let list = axes::choices(s.mode);
    let (x, y) = s.axes();
    let cur = if which == 0 { x } else { y };
    let i = list.iter().position(|a| *a == cur).unwrap_or(0) as i32;
    let next = list[(i + dir).rem_euclid(list.len() as i32) as usize];
    axes::with_axis(s, which, next)
}

/// After a mode change: axes of the old mode go back to (delta, epsilon).
fn axes_for_mode(s: &mut Scenario) {
    let (x, y) = s.axes();
    if axes::check_axes(s, x, y).is_err() {
        let (d, e) = (s.chart.delta, s.chart.epsilon);
        s.set_axis(0, Axis::Delta, d);
        s.set_axis(1, Axis::Epsilon, e);
        s.chart.x_range = None;
        s.chart.y_range = None;
    }
}

/// True when changing this field only affects the trajectory pane.
pub fn trajectory_only(id: FieldId) -> bool {
    matches!(id, Periods | Psi0 | Psidot0)
}

/// The current value as text.
pub fn display(s: &Scenario, id: FieldId) -> String {
    let b = &s.body;
    let h = &s.hill;
    match id {
        Mode => match s.mode {
            Mode::Sleigh => "sleigh".into(),
            Mode::Hill => "hill".into(),
        },
        Density => num(b.density),
        WaterDensity => num(b.water_density),
        SemiMajor => num(b.semi_major),
        SemiMinor => num(b.semi_minor),
        B => num(b.b),
        H => num(b.h),
        CU => num(b.c_u),
        CTheta => num(b.c_theta),
        CPsi => num(b.c_psi),
        AddedMass => match b.added_mass {
            AddedMass::Lamb => "lamb".into(),
            AddedMass::None => "none".into(),
            AddedMass::Explicit { .. } => "explicit".into(),
        },
        Gravity => num(b.gravity),
        XiBarTarget => match s.damping {
            Some(d) => num(d.xi_bar),
            None => "off".into(),
        },
        Gamma => num(h.gamma),
        Xi0 => num(h.xi0),
        XiCos => num(h.xi_cos),
        XiSin => num(h.xi_sin),
        C1 => num(h.forcing.c1),
        S1 => num(h.forcing.s1),
        C3 => num(h.forcing.c3),
        S3 => num(h.forcing.s3),
        XAxis => s.axes().0.name().into(),
        YAxis => s.axes().1.name().into(),
        DeltaMin => num(s.axis_window(0)[0]),
        DeltaMax => num(s.axis_window(0)[1]),
        EpsMin => num(s.axis_window(1)[0]),
        EpsMax => num(s.axis_window(1)[1]),
        NDelta => s.chart.grid[0].to_string(),
        NEps => s.chart.grid[1].to_string(),
        Layer => layer_name(s.chart.layer).into(),
        OverlayCurves => on_off(s.chart.overlays.contains(&Overlay::Curves)),
        OverlayXiZero => on_off(s.chart.overlays.contains(&Overlay::XiBarZero)),
        Periods => s.trajectory.periods.to_string(),
        Psi0 => num(s.trajectory.psi0),
        Psidot0 => num(s.trajectory.psidot0),
    }
}

/// The preset spelling of a layer.
pub fn layer_name(l: LayerName) -> &'static str {
    match l {
        LayerName::Stability => "stability",
        LayerName::MaxAbs => "max_abs",
        LayerName::XiBar => "xi_bar",
        LayerName::Forcing => "forcing",
        LayerName::Amplitude => "amplitude",
        LayerName::Full => "full",
        LayerName::Roll => "roll",
        LayerName::Agreement => "agreement",
    }
}

fn on_off(b: bool) -> String {
    if b { "on".into() } else { "off".into() }
}

/// A compact, deterministic number format (up to 6 significant digits, no trailing zeros).
pub fn num(v: f64) -> String {
    if let Some(w) = non_finite(v) {
        return w.to_string();
    }
    if v == 0.0 {
        return "0".into();
    }
    let a = v.abs();
    if !(1e-4..1e6).contains(&a) {
        return format!("{v:.3e}");
    }
    let digits = (6 - 1 - a.log10().floor() as i32).clamp(0, 8) as usize;
    let s = format!("{v:.digits$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// A non-finite number in words ("overflow" for +-inf, i.e. beyond the f64 range, "n/a" for
/// NaN), or None for a finite one: no frame ever shows "NaN" or "inf".
pub fn non_finite(v: f64) -> Option<&'static str> {
    if v.is_nan() {
        Some("n/a")
    } else if v == f64::INFINITY {
        Some("overflow")
    } else if v == f64::NEG_INFINITY {
        Some("-overflow")
    } else {
        None
    }
}

fn num_mut(s: &mut Scenario, id: FieldId) -> Option<&mut f64> {
    Some(match id {
        Density => &mut s.body.density,
        WaterDensity => &mut s.body.water_density,
        SemiMajor => &mut s.body.semi_major,
        SemiMinor => &mut s.body.semi_minor,
        B => &mut s.body.b,
        H => &mut s.body.h,
        CU => &mut s.body.c_u,
        CTheta => &mut s.body.c_theta,
        CPsi => &mut s.body.c_psi,
        Gravity => &mut s.body.gravity,
        Gamma => &mut s.hill.gamma,
        Xi0 => &mut s.hill.xi0,
        XiCos => &mut s.hill.xi_cos,
        XiSin => &mut s.hill.xi_sin,
        C1 => &mut s.hill.forcing.c1,
        S1 => &mut s.hill.forcing.s1,
        C3 => &mut s.hill.forcing.c3,
        S3 => &mut s.hill.forcing.s3,
        DeltaMin => &mut window_mut(s, 0)[0],
        DeltaMax => &mut window_mut(s, 0)[1],
        EpsMin => &mut window_mut(s, 1)[0],
        EpsMax => &mut window_mut(s, 1)[1],
        Psi0 => &mut s.trajectory.psi0,
        Psidot0 => &mut s.trajectory.psidot0,
        _ => return None,
    })
}

fn toggle_overlay(s: &mut Scenario, o: Overlay) {
    if let Some(i) = s.chart.overlays.iter().position(|x| *x == o) {
        s.chart.overlays.remove(i);
    } else {
        s.chart.overlays.push(o);
    }
}

/// The next (`dir` = 1) or previous (-1) chart layer, wrapping around.
pub fn cycle_layer(l: LayerName, dir: i32) -> LayerName {
    const ORDER: [LayerName; 8] = [
        LayerName::Stability,
        LayerName::MaxAbs,
        LayerName::XiBar,
        LayerName::Forcing,
        LayerName::Amplitude,
        LayerName::Full,
        LayerName::Roll,
        LayerName::Agreement,
    ];
    let i = ORDER.iter().position(|x| *x == l).unwrap_or(0) as i32;
    ORDER[(i + dir).rem_euclid(ORDER.len() as i32) as usize]
}

/// Rounds away floating-point noise from repeated nudges (12 significant digits).
fn tidy(v: f64) -> f64 {
    if v == 0.0 || !v.is_finite() {
        return v;
    }
    let scale = 10f64.powi(11 - v.abs().log10().floor() as i32);
    if !scale.is_finite() || scale == 0.0 {
        return v;
    }
    (v * scale).round() / scale
}

/// The scenario with field `id` nudged by one step in direction `dir` (+1 / -1), ten steps
/// when `coarse`. Not yet validated.
pub fn nudge(s: &Scenario, id: FieldId, dir: i32, coarse: bool) -> Scenario {
    let mut out = s.clone();
    let k = if coarse { 10.0 } else { 1.0 };
    let step = self::step(s, id) * k * dir as f64;
    match id {
        Mode => {
            out.mode = match s.mode {
                Mode::Sleigh => Mode::Hill,
                Mode::Hill => Mode::Sleigh,
            };
            axes_for_mode(&mut out);
        }
        XAxis => out = cycle_axis(s, 0, dir),
        YAxis => out = cycle_axis(s, 1, dir),
        AddedMass => {
            out.body.added_mass = match s.body.added_mass {
                AddedMass::Lamb => AddedMass::None,
                _ => AddedMass::Lamb,
            }
        }
        XiBarTarget => {
            // `off` sits below 0: right from off holds xi_bar = 0, left from 0 goes back to
            // off, left from off stays (a negative target can still be typed).
            out.damping = match s.damping {
                None if dir > 0 => Some(DampingTarget { xi_bar: 0.0 }),
                None => None,
                Some(d) if dir < 0 && d.xi_bar >= 0.0 && d.xi_bar + step < 0.0 => {
                    if d.xi_bar > 0.0 {
                        Some(DampingTarget { xi_bar: 0.0 })
                    } else {
                        None
                    }
                }
                Some(d) => Some(DampingTarget {
                    xi_bar: tidy(d.xi_bar + step),
                }),
            }
        }
        NDelta | NEps => {
            let i = if id == NDelta { 0 } else { 1 };
            let v = s.chart.grid[i] as i64 + (step as i64);
            out.chart.grid[i] = v.max(0) as usize;
        }
        Periods => {
            let v = s.trajectory.periods as i64 + (k as i64) * dir as i64;
            out.trajectory.periods = v.clamp(0, u32::MAX as i64) as u32;
        }
        Layer => out.chart.layer = cycle_layer(s.chart.layer, dir),
        OverlayCurves => toggle_overlay(&mut out, Overlay::Curves),
        OverlayXiZero => toggle_overlay(&mut out, Overlay::XiBarZero),
        _ => {
            if let Some(v) = num_mut(&mut out, id) {
                *v = tidy(*v + step);
            }
        }
    }
    out
}

/// The scenario with field `id` set from typed text. Not yet validated.
pub fn set_text(s: &Scenario, id: FieldId, text: &str) -> Result<Scenario, String> {
    let t = text.trim();
    let label = self::label(s, id);
    let mut out = s.clone();
    let parse_f = |t: &str| -> Result<f64, String> {
        t.parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| format!("{label}: {t:?} is not a finite number"))
    };
    match id {
        Mode => {
            out.mode = match t {
                "sleigh" => Mode::Sleigh,
                "hill" => Mode::Hill,
                _ => return Err(format!("mode must be sleigh or hill (got {t:?})")),
            };
            axes_for_mode(&mut out);
        }
        XAxis | YAxis => {
            let axis: Axis = t.parse()?;
            out = axes::with_axis(s, if id == XAxis { 0 } else { 1 }, axis);
        }
        AddedMass => {
            out.body.added_mass = match t {
                "lamb" => AddedMass::Lamb,
                "none" => AddedMass::None,
                _ => return Err(format!("added_mass must be lamb or none (got {t:?})")),
            }
        }
        XiBarTarget => {
            out.damping = match t {
                "" | "off" | "none" => None,
                _ => Some(DampingTarget {
                    xi_bar: parse_f(t)?,
                }),
            }
        }
        NDelta | NEps | Periods => {
            let v: u64 = t
                .parse()
                .map_err(|_| format!("{label}: {t:?} is not a whole number >= 0"))?;
            match id {
                NDelta => out.chart.grid[0] = v as usize,
                NEps => out.chart.grid[1] = v as usize,
                _ => out.trajectory.periods = v.min(u32::MAX as u64) as u32,
            }
        }
        Layer => {
            out.chart.layer = match t {
                "stability" => LayerName::Stability,
                "max_abs" => LayerName::MaxAbs,
                "xi_bar" => LayerName::XiBar,
                "forcing" => LayerName::Forcing,
                "amplitude" => LayerName::Amplitude,
                "full" => LayerName::Full,
                "roll" => LayerName::Roll,
                "agreement" => LayerName::Agreement,
                _ => {
                    return Err(format!(
                        "layer must be stability, max_abs, xi_bar, forcing, amplitude, full, roll or agreement (got {t:?})"
                    ));
                }
            }
        }
        OverlayCurves | OverlayXiZero => {
            let want = match t {
                "on" | "true" | "1" => true,
                "off" | "false" | "0" => false,
                _ => return Err(format!("{label} must be on or off (got {t:?})")),
            };
            let o = if id == OverlayCurves {
                Overlay::Curves
            } else {
                Overlay::XiBarZero
            };
            if out.chart.overlays.contains(&o) != want {
                toggle_overlay(&mut out, o);
            }
        }
        _ => {
            let v = parse_f(t)?;
            if let Some(slot) = num_mut(&mut out, id) {
                *slot = v;
            }
        }
    }
    Ok(out)
}

/// Validation of an edited scenario: the app layer's `Scenario::validate`, whose message names
/// the field (TOML key path) and its valid range.
pub fn check(s: &Scenario) -> Result<(), String> {
    s.validate().map_err(|e| e.to_string())
}

/// The field's valid values in words (the editing hint), as `Scenario::validate` checks them.
pub fn valid_range(id: FieldId) -> &'static str {
    match id {
        Mode => "sleigh or hill",
        Density | WaterDensity | B | H | Gravity => "> 0",
        SemiMajor => "> 0, >= semi_minor (prolate)",
        SemiMinor => "> 0, <= semi_major (prolate)",
        CU | CTheta | CPsi => ">= 0",
        AddedMass => "lamb or none",
        XiBarTarget => "a number, or off (hold c_psi instead)",
        Gamma | Xi0 | XiCos | XiSin | C1 | S1 | C3 | S3 | Psi0 | Psidot0 => "a finite number",
        XAxis | YAxis => {
            "delta, epsilon, amplitude, omega (sleigh), or a field path such as body.c_psi"
        }
        DeltaMin => "< the x window's max",
        DeltaMax => "> the x window's min",
        EpsMin => "< the y window's max (epsilon: >= 0, below 0 clamps to 0)",
        EpsMax => "> the y window's min",
        NDelta | NEps => "2..=2000",
        Layer => "stability, max_abs, xi_bar, forcing or amplitude",
        OverlayCurves | OverlayXiZero => "on or off",
        Periods => "1..=10000",
    }
}
