//! The subcommands' bodies: build the scenario or equation, call the library, format.

use super::{Cli, Command, Display, Global, MarkerArg};
use crate::analysis::floquet::{Complex, FloquetResult, floquet};
use crate::analysis::hill::HillEquation;
use crate::app::preset;
use crate::app::scenario::Mode;
use crate::app::tui::{self, Marker, TuiOptions};
use crate::model::body::Body;
use crate::model::limit_cycle::{Gait, LimitCycle};
use crate::model::roll::RollCoefficients;
use anyhow::{Context, Result};
use serde::Serialize;
use std::io::Write;

/// Run the parsed command line.
pub fn dispatch(cli: Cli) -> Result<()> {
    let Cli {
        global,
        display,
        command,
    } = cli;
    match command {
        None => explorer(&global, &display),
        Some(Command::Presets) => presets(),
        Some(Command::Save { out, force }) => {
            let (s, _) = super::scenario(&global)?;
            preset::save(&s, &out, force)?;
            eprintln!("saved {}", out.display());
            Ok(())
        }
        Some(Command::LimitCycle { amplitude, omega }) => {
            let (s, _) = super::scenario(&global)?;
            let body = Body::new(s.body)?;
            let gait = Gait { amplitude, omega };
            let lc = LimitCycle::solve(&body, gait)?;
            let roll = RollCoefficients::compute(&body, gait, &lc);
            print_json(&PhysicalJson::new(gait, body.params.c_psi, &lc, &roll))
        }
        Some(Command::Floquet {
            delta,
            epsilon,
            equation,
        }) => {
            let (mut s, _) = super::scenario(&global)?;
            equation.apply(&mut s)?;
            let (d, e) = (
                delta.unwrap_or(s.cursor.delta),
                epsilon.unwrap_or(s.cursor.epsilon),
            );
            let eq = match s.mode {
                Mode::Hill => s.hill_equation(d, e),
                Mode::Sleigh => anyhow::bail!(
                    "sleigh-mode floquet needs the inverse map (model::inverse), which has not landed yet; use --mode hill"
                ),
            };
            eq.validate()?;
            print_json(&FloquetJson::new(s.mode, &eq, &floquet(&eq), None))
        }
        Some(Command::Render {
            size,
            cursor,
            display,
        }) => {
            let (s, name) = super::scenario(&global)?;
            let opts = tui_options(&display);
            let frame =
                tui::render_frame(&s, &name, size.0, size.1, cursor.map(|p| (p.0, p.1)), &opts)?;
            let mut out = std::io::stdout().lock();
            out.write_all(frame.as_bytes())?;
            if !frame.ends_with('\n') {
                out.write_all(b"\n")?;
            }
            Ok(())
        }
        Some(_) => {
            let _ = super::scenario(&global)?;
            anyhow::bail!(
                "this subcommand needs the analysis layer's charts/curves/responses, which have not landed yet"
            )
        }
    }
}

/// No subcommand: the interactive explorer.
fn explorer(global: &Global, display: &Display) -> Result<()> {
    let (s, name) = super::scenario(global)?;
    tui::run(s, name, tui_options(display))
}

fn tui_options(d: &Display) -> TuiOptions {
    let marker = match d.marker {
        MarkerArg::Braille => Marker::Braille,
        MarkerArg::Halfblock => Marker::HalfBlock,
        MarkerArg::Ascii => Marker::Ascii,
    };
    TuiOptions::from_flags(marker, d.no_color, !d.no_mouse)
}

fn mode_str(m: Mode) -> &'static str {
    match m {
        Mode::Sleigh => "sleigh",
        Mode::Hill => "hill",
    }
}

/// One JSON object, pretty-printed, on stdout.
fn print_json<T: Serialize>(v: &T) -> Result<()> {
    let mut out = std::io::stdout().lock();
    serde_json::to_writer_pretty(&mut out, v)?;
    writeln!(out).context("writing to stdout")?;
    Ok(())
}

/// The gait, limit cycle and roll coefficients of a physical point (keys of the model issue).
#[derive(Serialize)]
struct PhysicalJson {
    /// Torque amplitude A, N m.
    amplitude: f64,
    /// Torque frequency Omega, rad/s.
    omega: f64,
    /// Roll damping C_psi, kg m^2/s (solved when the mean damping is held).
    c_psi: f64,
    u_c: f64,
    alpha_s: f64,
    alpha_c: f64,
    beta_s: f64,
    beta_c: f64,
    delta: f64,
    epsilon: f64,
    gamma: f64,
    xi0: f64,
    xi_cos: f64,
    xi_sin: f64,
    xi_bar: f64,
    c1: f64,
    s1: f64,
    c3: f64,
    s3: f64,
}

impl PhysicalJson {
    fn new(gait: Gait, c_psi: f64, lc: &LimitCycle, r: &RollCoefficients) -> Self {
        Self {
            amplitude: gait.amplitude,
            omega: gait.omega,
            c_psi,
            u_c: lc.u_c,
            alpha_s: lc.alpha_s,
            alpha_c: lc.alpha_c,
            beta_s: lc.beta_s,
            beta_c: lc.beta_c,
            delta: r.delta,
            epsilon: r.epsilon,
            gamma: r.gamma,
            xi0: r.xi0,
            xi_cos: r.xi_cos,
            xi_sin: r.xi_sin,
            xi_bar: r.xi_bar(),
            c1: r.c1,
            s1: r.s1,
            c3: r.c3,
            s3: r.s3,
        }
    }
}

/// A complex number as `{"re": .., "im": ..}`.
#[derive(Serialize)]
struct ComplexJson {
    re: f64,
    im: f64,
}

impl From<Complex<f64>> for ComplexJson {
    fn from(z: Complex<f64>) -> Self {
        Self { re: z.re, im: z.im }
    }
}

/// `floquet` output: the point, the Floquet keys of the analysis issue, the equation's
/// coefficients and, in sleigh mode, the physical point.
#[derive(Serialize)]
struct FloquetJson {
    mode: &'static str,
    delta: f64,
    epsilon: f64,
    monodromy: [[f64; 2]; 2],
    multipliers: [ComplexJson; 2],
    exponents: [ComplexJson; 2],
    max_abs: f64,
    trace: f64,
    det: f64,
    class: &'static str,
    gamma: f64,
    xi0: f64,
    xi_cos: f64,
    xi_sin: f64,
    xi_bar: f64,
    c1: f64,
    s1: f64,
    c3: f64,
    s3: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    amplitude: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    omega: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    c_psi: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    u_c: Option<f64>,
}

impl FloquetJson {
    fn new(
        mode: Mode,
        eq: &HillEquation,
        f: &FloquetResult,
        gait: Option<(Gait, f64, f64)>,
    ) -> Self {
        Self {
            mode: mode_str(mode),
            delta: eq.delta,
            epsilon: eq.epsilon,
            monodromy: f.monodromy,
            multipliers: f.multipliers.map(ComplexJson::from),
            exponents: f.exponents.map(ComplexJson::from),
            max_abs: f.max_abs,
            trace: f.trace,
            det: f.det,
            class: f.class.as_str(),
            gamma: eq.gamma,
            xi0: eq.xi0,
            xi_cos: eq.xi_cos,
            xi_sin: eq.xi_sin,
            xi_bar: eq.xi_bar(),
            c1: eq.forcing.c1,
            s1: eq.forcing.s1,
            c3: eq.forcing.c3,
            s3: eq.forcing.s3,
            amplitude: gait.map(|g| g.0.amplitude),
            omega: gait.map(|g| g.0.omega),
            c_psi: gait.map(|g| g.1),
            u_c: gait.map(|g| g.2),
        }
    }
}

/// `sleigh-roll presets`: one line per built-in preset, name and description.
fn presets() -> Result<()> {
    let list = preset::builtin();
    let width = list.iter().map(|p| p.name.len()).max().unwrap_or(0);
    let mut out = std::io::stdout().lock();
    for p in list {
        writeln!(out, "{:width$}  {}", p.name, p.description).context("writing to stdout")?;
    }
    Ok(())
}
