//! The CSV formats of `sleigh-roll chart` and `sleigh-roll simulate`, shared by the CLI and
//! the explorer's export (`e`), so both write the same columns.

use crate::analysis::chart::ChartPoint;
use crate::analysis::response::Trajectory;
use crate::app::scenario::LayerName;
use std::io::{self, Write};

/// The column name of an optional chart layer (`None` for the stability and max |lambda|
/// layers, which the fixed columns already hold).
pub fn layer_column(l: LayerName) -> Option<&'static str> {
    match l {
        LayerName::Stability | LayerName::MaxAbs => None,
        LayerName::XiBar => Some("xi_bar"),
        LayerName::Forcing => Some("forcing"),
        LayerName::Amplitude => Some("amplitude"),
    }
}

/// `delta,epsilon,max_abs,class[,LAYER...]`, one row per point in the given order; the
/// amplitude layer adds `amplitude_attracting` after `amplitude`; a missing value is an empty
/// field.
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
    let layers: Vec<LayerName> = layers
        .iter()
        .copied()
        .filter(|l| layer_column(*l).is_some())
        .collect();
    if header {
        write!(out, "{x},{y},max_abs,class")?;
        for l in &layers {
            write!(out, ",{}", layer_column(*l).unwrap_or_default())?;
            if *l == LayerName::Amplitude {
                write!(out, ",amplitude_attracting")?;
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
        for l in &layers {
            let v = match l {
                LayerName::XiBar => p.xi_bar,
                LayerName::Forcing => p.forcing,
                LayerName::Amplitude => p.amplitude,
                LayerName::Stability | LayerName::MaxAbs => None,
            };
            write!(out, ",{}", opt(v))?;
            if *l == LayerName::Amplitude {
                let a = p.amplitude_attracting.map(|b| b.to_string());
                write!(out, ",{}", a.unwrap_or_default())?;
            }
        }
        writeln!(out)?;
    }
    Ok(())
}

/// `tau,psi,psi_dot` of a linear roll trajectory (`simulate --model homogeneous|forced`).
pub fn write_roll<W: Write>(out: &mut W, tr: &Trajectory) -> io::Result<()> {
    writeln!(out, "tau,psi,psi_dot")?;
    for k in 0..tr.tau.len() {
        writeln!(out, "{},{},{}", tr.tau[k], tr.psi[k], tr.psi_dot[k])?;
    }
    Ok(())
}

/// `tau,psi,psi_dot,t,u,theta_dot` of the full nonlinear sleigh (`simulate --model
/// nonlinear`): the roll at the samples, time t (s), forward speed u (m/s), yaw rate (rad/s).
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
            roll.tau[k], roll.psi[k], roll.psi_dot[k], t[k], u[k], theta_dot[k]
        )?;
    }
    Ok(())
}
