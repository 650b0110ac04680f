//! The subcommands' bodies: build the scenario or equation, call the library, format.

use super::{Cli, ColorArg, Command, Display, Global, LayerArg, MarkerArg, ModelArg};
use crate::analysis::chart::Layers;
use crate::analysis::curves;
use crate::analysis::floquet::{Complex, FloquetResult, floquet};
use crate::analysis::hill::HillEquation;
use crate::analysis::response::{self, ResponseModel};
use crate::analysis::source::PointEquation;
use crate::app::preset;
use crate::app::scenario::{LayerName, MAX_PERIODS, Mode, Scenario};
use crate::app::tui::detect::{ColorChoice, Env};
use crate::app::tui::{self, ColorDepth, Marker, TuiOptions};
use crate::model::body::Body;
use crate::model::inverse;
use crate::model::limit_cycle::{Gait, LimitCycle};
use crate::model::roll::RollCoefficients;
use anyhow::{Context, Result};
use serde::Serialize;
use std::io::Write;
use std::sync::atomic::AtomicBool;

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
            let p = s.source()?.at(d, e).map_err(|u| anyhow::anyhow!("{u}"))?;
            let eq = p.equation;
            let gait = p.physical.map(|ph| (ph.gait, ph.c_psi, ph.limit_cycle.u_c));
            let fl = floquet(&eq);
            if !(fl.max_abs.is_finite() && fl.trace.is_finite() && fl.det.is_finite()) {
                anyhow::bail!(
                    "the Floquet analysis at (delta = {}, epsilon = {}) gave a non-finite monodromy \
                     (mean damping xi_bar = {}); not reporting it as a number",
                    eq.delta,
                    eq.epsilon,
                    eq.xi_bar()
                );
            }
            print_json(&FloquetJson::new(s.mode, &eq, &fl, gait))
        }
        Some(Command::Inverse {
            delta,
            epsilon,
            xi_bar,
        }) => {
            let (s, _) = super::scenario(&global)?;
            let body = s.body()?;
            let target = xi_bar.or(s.damping.map(|d| d.xi_bar));
            let p = match target {
                None => inverse::inverse(&body, delta, epsilon),
                Some(x) => inverse::inverse_with_xi_bar(&body, delta, epsilon, x),
            }?;
            print_json(&PhysicalJson::new(p.gait, p.c_psi, &p.limit_cycle, &p.roll))
        }
        Some(Command::Chart {
            delta,
            epsilon,
            grid,
            layer,
            stats,
            equation,
        }) => {
            let (mut s, _) = super::scenario(&global)?;
            if let Some(w) = delta {
                s.chart.delta = [w.0, w.1];
            }
            if let Some(w) = epsilon {
                s.chart.epsilon = [w.0, w.1];
            }
            if let Some(g) = grid {
                s.chart.grid = [g.0, g.1];
            }
            equation.apply(&mut s)?;
            chart(&s, &layer, stats)
        }
        Some(Command::Curves {
            epsilon_max,
            samples,
            n_max,
            equation,
        }) => {
            let (mut s, _) = super::scenario(&global)?;
            equation.apply(&mut s)?;
            let e_max = epsilon_max.unwrap_or(s.chart.epsilon[1]);
            if !e_max.is_finite() || e_max < 0.0 {
                anyhow::bail!("--epsilon-max must be a finite number >= 0 (got {e_max})");
            }
            if !(1..=100_000).contains(&samples) {
                anyhow::bail!("--samples must be in 1..=100000 (got {samples})");
            }
            if n_max > 50 {
                anyhow::bail!("--n-max must be in 0..=50 (got {n_max})");
            }
            let source = s.source()?;
            let rows = curves::transition_curves(&source, e_max, samples, n_max);
            let mut out = std::io::BufWriter::new(std::io::stdout().lock());
            writeln!(out, "n,side,epsilon,delta")?;
            for r in rows {
                writeln!(out, "{},{},{},{}", r.n, r.side.as_str(), r.epsilon, r.delta)?;
            }
            out.flush()?;
            Ok(())
        }
        Some(Command::Simulate {
            model,
            delta,
            epsilon,
            amplitude,
            omega,
            periods,
            psi0,
            psidot0,
            samples_per_period,
            equation,
        }) => {
            let (mut s, _) = super::scenario(&global)?;
            equation.apply(&mut s)?;
            let periods = periods.unwrap_or(s.trajectory.periods);
            if !(1..=MAX_PERIODS).contains(&periods) {
                anyhow::bail!("--periods must be in 1..={MAX_PERIODS} (got {periods})");
            }
            if !(1..=10_000).contains(&samples_per_period) {
                anyhow::bail!(
                    "--samples-per-period must be in 1..=10000 (got {samples_per_period})"
                );
            }
            let psi0 = psi0.unwrap_or(s.trajectory.psi0);
            let psidot0 = psidot0.unwrap_or(s.trajectory.psidot0);
            let point = match (amplitude, omega) {
                (Some(a), Some(w)) => {
                    if s.mode == Mode::Hill {
                        anyhow::bail!(
                            "--amplitude/--omega give a physical gait: sleigh mode only (drop --mode hill)"
                        );
                    }
                    let body = s.body()?;
                    let mut p = inverse::forward(
                        &body,
                        Gait {
                            amplitude: a,
                            omega: w,
                        },
                    )?;
                    if let Some(d) = s.damping {
                        // Hold the mean damping as the inverse map does (`eq:avg_damping`).
                        p.c_psi = (d.xi_bar * w - body.xi2 * p.limit_cycle.u_c) / body.xi1;
                        p.roll.xi0 = d.xi_bar;
                    }
                    PointEquation {
                        equation: HillEquation::from_roll(&p.roll),
                        physical: Some(p),
                    }
                }
                _ => s
                    .source()?
                    .at(
                        delta.unwrap_or(s.cursor.delta),
                        epsilon.unwrap_or(s.cursor.epsilon),
                    )
                    .map_err(|u| anyhow::anyhow!("{u}"))?,
            };
            let mut out = std::io::BufWriter::new(std::io::stdout().lock());
            match model {
                ModelArg::Homogeneous | ModelArg::Forced => {
                    let m = if model == ModelArg::Forced {
                        ResponseModel::Forced
                    } else {
                        ResponseModel::Homogeneous
                    };
                    let tr = response::simulate(
                        &point.equation,
                        m,
                        psi0,
                        psidot0,
                        periods,
                        samples_per_period,
                    );
                    crate::app::csv::write_roll(&mut out, &tr)?;
                    if tr.tau.len() < periods as usize * samples_per_period + 1 {
                        out.flush()?;
                        anyhow::bail!(
                            "the roll grew beyond floating point range at tau = {} (the point is strongly unstable)",
                            tr.tau.last().copied().unwrap_or(0.0)
                        );
                    }
                }
                ModelArg::Nonlinear => {
                    let Some(ph) = point.physical else {
                        anyhow::bail!(
                            "--model nonlinear simulates the physical sleigh: sleigh mode only"
                        );
                    };
                    let body = s.body()?;
                    let tr = response::nonlinear(
                        &body,
                        &ph,
                        psi0,
                        psidot0,
                        periods,
                        samples_per_period,
                    )?;
                    crate::app::csv::write_nonlinear(
                        &mut out,
                        &tr.roll,
                        &tr.t,
                        &tr.u,
                        &tr.theta_dot,
                    )?;
                }
            }
            out.flush()?;
            Ok(())
        }
        Some(Command::Serve {
            listen,
            authorized_keys,
            open,
            host_key,
            max_sessions,
            idle_timeout,
            preset_dir,
            allow_save,
            display,
        }) => {
            let (s, name) = super::scenario(&global)?;
            tui::fields::check(&s).map_err(|e| anyhow::anyhow!(e))?;
            let (marker, color) = display_choice(&display, ColorChoice::Auto);
            let dir = |flag: &str, p: std::path::PathBuf| -> Result<std::path::PathBuf> {
                anyhow::ensure!(p.is_dir(), "{flag} {}: not a directory", p.display());
                Ok(p)
            };
            let presets = dir("--preset-dir", preset_dir.unwrap_or_else(|| ".".into()))?;
            let save = allow_save.map(|p| dir("--allow-save", p)).transpose()?;
            crate::app::serve::run(crate::app::serve::ServeOptions {
                listen,
                authorized_keys,
                open,
                host_key,
                max_sessions: max_sessions as usize,
                idle_timeout: std::time::Duration::from_secs(idle_timeout),
                display: crate::app::serve::session::RemoteDisplay {
                    marker,
                    color,
                    mouse: !display.no_mouse,
                },
                explorer: tui::terminal::Explorer {
                    engine: std::sync::Arc::new(tui::engine::AnalysisEngine),
                    scenario: s,
                    preset_name: name,
                    opts: TuiOptions::default(),
                    storage: tui::storage::Storage::Served { presets, save },
                },
            })
        }
        Some(Command::Render {
            size,
            cursor,
            display,
        }) => {
            let (s, name) = super::scenario(&global)?;
            // Deterministic output: braille unless --marker is given (whatever the locale), no
            // colour unless asked for, and then 24-bit (`auto`: when stdout supports colour).
            let env = Env::from_process();
            let env = Env {
                detected: env.detected.map(|_| ColorDepth::TrueColor),
                ..env
            };
            let mut opts = tui_options(&display, &env, ColorChoice::Never);
            if display.marker.is_none() {
                opts.marker = Marker::Braille;
            }
            if display.color == Some(ColorArg::Always) && !display.no_color {
                opts.color = ColorDepth::TrueColor;
            }
            opts.mouse = false;
            let frame =
                tui::render_frame(&s, &name, size.0, size.1, cursor.map(|p| (p.0, p.1)), &opts)?;
            let mut out = std::io::stdout().lock();
            out.write_all(frame.as_bytes())?;
            if !frame.ends_with('\n') {
                out.write_all(b"\n")?;
            }
            Ok(())
        }
    }
}

/// `chart`: CSV `delta,epsilon,max_abs,class[,LAYER...]`, row-major (epsilon outer).
fn chart(s: &Scenario, layers: &[LayerArg], stats: bool) -> Result<()> {
    let mut spec = s.chart_spec();
    spec.layers = Layers {
        xi_bar: layers.contains(&LayerArg::XiBar),
        forcing: layers.contains(&LayerArg::Forcing),
        amplitude: layers.contains(&LayerArg::Amplitude),
    };
    let cancel = AtomicBool::new(false);
    let chart = crate::analysis::chart::sweep(&spec, &s.source()?, &cancel, None)?;
    if stats {
        eprintln!(
            "computed {} points in {:.1} ms on {} threads",
            chart.points.len(),
            chart.elapsed.as_secs_f64() * 1e3,
            chart.threads
        );
    }
    let mut out = std::io::BufWriter::new(std::io::stdout().lock());
    let names: Vec<LayerName> = layers.iter().map(|l| layer_name(*l)).collect();
    crate::app::csv::write_chart(&mut out, &chart.points, &names, true)?;
    out.flush()?;
    Ok(())
}

fn layer_name(l: LayerArg) -> LayerName {
    match l {
        LayerArg::XiBar => LayerName::XiBar,
        LayerArg::Forcing => LayerName::Forcing,
        LayerArg::Amplitude => LayerName::Amplitude,
    }
}

/// No subcommand: the interactive explorer; refused (one line, nothing on stdout) where it
/// cannot run: TERM=dumb or no terminal.
fn explorer(global: &Global, display: &Display) -> Result<()> {
    let env = Env::from_process();
    if let Some(why) = env.refusal() {
        anyhow::bail!(why);
    }
    let (s, name) = super::scenario(global)?;
    tui::run(s, name, tui_options(display, &env, ColorChoice::Auto))
}

/// The display flags as choices: the marker given (if any) and the `--color` choice
/// (`default` when none is given).
fn display_choice(d: &Display, default: ColorChoice) -> (Option<Marker>, ColorChoice) {
    let marker = d.marker.map(|m| match m {
        MarkerArg::Braille => Marker::Braille,
        MarkerArg::Halfblock => Marker::HalfBlock,
        MarkerArg::Ascii => Marker::Ascii,
    });
    let choice = match (d.no_color, d.color) {
        (true, _) => ColorChoice::Never,
        (false, Some(ColorArg::Auto)) => ColorChoice::Auto,
        (false, Some(ColorArg::Always)) => ColorChoice::Always,
        (false, Some(ColorArg::Never)) => ColorChoice::Never,
        (false, None) => default,
    };
    (marker, choice)
}

/// Options from the flags and the environment; `default` is the `--color` of the command.
fn tui_options(d: &Display, env: &Env, default: ColorChoice) -> TuiOptions {
    let (marker, choice) = display_choice(d, default);
    TuiOptions {
        marker: env.marker(marker),
        color: env.color_depth(choice),
        mouse: !d.no_mouse,
    }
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
    #[serde(flatten)]
    coefficients: CoefficientsJson,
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
            coefficients: CoefficientsJson::new(&HillEquation::from_roll(r)),
        }
    }
}

/// The Hill equation's coefficients after delta and epsilon, shared by the `limit-cycle`,
/// `inverse` and `floquet` output.
#[derive(Serialize)]
struct CoefficientsJson {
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

impl CoefficientsJson {
    fn new(eq: &HillEquation) -> Self {
        Self {
            gamma: eq.gamma,
            xi0: eq.xi0,
            xi_cos: eq.xi_cos,
            xi_sin: eq.xi_sin,
            xi_bar: eq.xi_bar(),
            c1: eq.forcing.c1,
            s1: eq.forcing.s1,
            c3: eq.forcing.c3,
            s3: eq.forcing.s3,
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
    #[serde(flatten)]
    coefficients: CoefficientsJson,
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
            coefficients: CoefficientsJson::new(eq),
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
