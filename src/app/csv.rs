//! The CSV formats of `sleigh-roll chart` and `sleigh-roll simulate`, shared by the CLI and
//! the explorer's export (`e`), so both write the same columns.

use crate::analysis::chart::ChartPoint;
use crate::analysis::response::Trajectory;
use crate::app::scenario::LayerName;
use rayon::prelude::*;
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

/// Append `,FIELD` for each of [`layer_columns`] at one point (empty where undefined).
fn write_layer_fields(out: &mut Vec<u8>, p: &ChartPoint, l: LayerName) -> io::Result<()> {
    let full = p.full.as_ref();
    match l {
        LayerName::Stability | LayerName::MaxAbs => Ok(()),
        LayerName::XiBar => num_field(out, p.xi_bar),
        LayerName::Forcing => num_field(out, p.forcing),
        LayerName::Amplitude => {
            num_field(out, p.amplitude)?;
            text(
                out,
                p.amplitude_attracting
                    .map(|b| if b { "true" } else { "false" }),
            )
        }
        LayerName::Full => {
            text(out, full.map(|f| f.class_str()))?;
            num_field(out, full.and_then(|f| f.max_abs))?;
            match full {
                Some(f) => write!(out, ",{}", f.orbits),
                None => out.write_all(b","),
            }
        }
        LayerName::Roll => {
            num_field(out, full.and_then(|f| f.roll_max_abs_psi))?;
            text(out, full.map(|f| f.settled.as_str()))
        }
        LayerName::Agreement => text(out, full.and_then(|f| f.agreement).map(|a| a.as_str())),
    }
}

/// `,x` (plain decimal) or `,` where undefined.
fn num_field(out: &mut Vec<u8>, v: Option<f64>) -> io::Result<()> {
    match v {
        Some(x) => write!(out, ",{x}"),
        None => out.write_all(b","),
    }
}

/// `,s` or `,` where undefined.
fn text(out: &mut Vec<u8>, v: Option<&str>) -> io::Result<()> {
    out.write_all(b",")?;
    out.write_all(v.unwrap_or("").as_bytes())
}

/// Rows formatted per parallel task (the formatting of 80,000 rows took about as long as
/// their computation on one thread).
const ROWS_PER_TASK: usize = 2048;

/// Rows formatted before they are written (bounds the memory of the formatted text).
const ROWS_PER_WINDOW: usize = 16 * ROWS_PER_TASK;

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
    for window in points.chunks(ROWS_PER_WINDOW) {
        let parts: Vec<io::Result<Vec<u8>>> = window
            .par_chunks(ROWS_PER_TASK)
            .map(|rows| {
                let mut buf = Vec::with_capacity(rows.len() * 48);
                for p in rows {
                    write!(buf, "{},{},", p.delta, p.epsilon)?;
                    if let Some(m) = p.max_abs {
                        write!(buf, "{m}")?;
                    }
                    buf.write_all(b",")?;
                    buf.write_all(p.class.as_str().as_bytes())?;
                    for l in layers {
                        write_layer_fields(&mut buf, p, *l)?;
                    }
                    buf.write_all(b"\n")?;
                }
                Ok(buf)
            })
            .collect();
        for part in parts {
            out.write_all(&part?)?;
        }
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
