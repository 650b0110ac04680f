//! The CSV formats of `sleigh-roll chart` and `sleigh-roll simulate`, shared by the CLI and
//! the explorer's export (`e`), so both write the same columns.

use crate::analysis::chart::ChartPoint;
use crate::analysis::response::Trajectory;
use crate::app::scenario::LayerName;
use std::io::{self, Write};

/// The column names of an optional chart layer (none for the stability and max |lambda|
/// layers, which the fixed columns already hold).
pub fn layer_columns(l: LayerName) -> &'static [&'static str] {
    match l {
        LayerName::Stability | LayerName::MaxAbs => &[],
        LayerName::XiBar => &["xi_bar"],
        LayerName::Forcing => &["forcing"],
        LayerName::Amplitude => &["amplitude", "amplitude_attracting"],
        LayerName::Full => &["full_class", "full_max_abs", "orbits"],
        LayerName::Roll => &["roll_max_abs_psi", "settled_class"],
        LayerName::Agreement => &["agreement"],
    }
}

/// The fields of [`layer_columns`] at one point (empty where undefined).
fn layer_fields(p: &ChartPoint, l: LayerName) -> Vec<String> {
    let opt = |v: Option<f64>| v.map(|x| x.to_string()).unwrap_or_default();
    let full = p.full.as_ref();
    match l {
        LayerName::Stability | LayerName::MaxAbs => vec![],
        LayerName::XiBar => vec![opt(p.xi_bar)],
        LayerName::Forcing => vec![opt(p.forcing)],
        LayerName::Amplitude => vec![
            opt(p.amplitude),
            p.amplitude_attracting
                .map(|b| b.to_string())
                .unwrap_or_default(),
        ],
        LayerName::Full => vec![
            full.map(|f| f.class_str().to_string()).unwrap_or_default(),
            opt(full.and_then(|f| f.max_abs)),
            full.map(|f| f.orbits.to_string()).unwrap_or_default(),
        ],
        LayerName::Roll => vec![
            opt(full.and_then(|f| f.roll_max_abs_psi)),
            full.map(|f| f.settled.as_str().to_string())
                .unwrap_or_default(),
        ],
        LayerName::Agreement => vec![
            full.and_then(|f| f.agreement)
                .map(|a| a.as_str().to_string())
                .unwrap_or_default(),
        ],
    }
}

/// `delta,epsilon,max_abs,class[,LAYER...]`, one row per point in the given order; the
/// amplitude layer adds `amplitude_attracting` after `amplitude`, the full-model layers
/// `full_class,full_max_abs,orbits` (full; `orbits`: how many distinct periodic orbits were
/// found), `roll_max_abs_psi,settled_class` (roll) and `agreement`;
/// a missing value is an empty field.
pub fn write_chart<W: Write>(
    out: &mut W,
    points: &[ChartPoint],
    layers: &[LayerName],
    header: bool,
) -> io::Result<()> {
    write_chart_axes(out, ("delta", "epsilon"), points, layers, header)
}

/// [`write_chart`] over other chart axes: the header starts with the two axis names
/// (`amplitude,omega,max_abs,class`, ...), the rows with each point's x and y.
pub fn write_chart_axes<W: Write>(
    out: &mut W,
    (x, y): (&str, &str),
    points: &[ChartPoint],
    layers: &[LayerName],
    header: bool,
) -> io::Result<()> {
    if header {
        write!(out, "{x},{y},max_abs,class")?;
        for l in layers {
            for c in layer_columns(*l) {
                write!(out, ",{c}")?;
            }
        }
        writeln!(out)?;
    }
    let opt = |v: Option<f64>| v.map(|x| x.to_string()).unwrap_or_default();
    for p in points {
        write!(
            out,
            "{},{},{},{}",
            p.delta,
            p.epsilon,
            opt(p.max_abs),
            p.class.as_str()
        )?;
        for l in layers {
            for f in layer_fields(p, *l) {
                write!(out, ",{f}")?;
            }
        }
        writeln!(out)?;
    }
    Ok(())
}

/// A number of a time series in shortest round-trip form: `{}` (plain decimal) where that is
/// short, `{:e}` (exponent) for |x| below 1e-5 or from 1e16 on, where the plain decimal would
/// spell out hundreds of zeros (1e-300). At most [`NUMBER_BYTES`] bytes.
pub struct Short(pub f64);

/// The longest [`Short`]: sign, 17 significant digits, point and exponent `e-308`, or
/// `-0.0000` and 17 digits.
pub const NUMBER_BYTES: usize = 25;

impl std::fmt::Display for Short {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let a = self.0.abs();
        if a == 0.0 || (1e-5..1e16).contains(&a) || !a.is_finite() {
            write!(f, "{}", self.0)
        } else {
            write!(f, "{:e}", self.0)
        }
    }
}

/// `tau,psi,psi_dot` of a linear roll trajectory (`simulate --model homogeneous|forced`),
/// numbers as [`Short`].
pub fn write_roll<W: Write>(out: &mut W, tr: &Trajectory) -> io::Result<()> {
    writeln!(out, "tau,psi,psi_dot")?;
    for k in 0..tr.tau.len() {
        writeln!(
            out,
            "{},{},{}",
            Short(tr.tau[k]),
            Short(tr.psi[k]),
            Short(tr.psi_dot[k])
        )?;
    }
    Ok(())
}

/// `tau,psi,psi_dot,t,u,theta_dot` of the full nonlinear sleigh (`simulate --model
/// nonlinear`): the roll at the samples, time t (s), forward speed u (m/s), yaw rate (rad/s);
/// numbers as [`Short`].
pub fn write_nonlinear<W: Write>(
    out: &mut W,
    roll: &Trajectory,
    t: &[f64],
    u: &[f64],
    theta_dot: &[f64],
) -> io::Result<()> {
    writeln!(out, "tau,psi,psi_dot,t,u,theta_dot")?;
    let n = t
        .len()
        .min(u.len())
        .min(theta_dot.len())
        .min(roll.tau.len());
    for k in 0..n {
        writeln!(
            out,
            "{},{},{},{},{},{}",
            Short(roll.tau[k]),
            Short(roll.psi[k]),
            Short(roll.psi_dot[k]),
            Short(t[k]),
            Short(u[k]),
            Short(theta_dot[k])
        )?;
    }
    Ok(())
}
