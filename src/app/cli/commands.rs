//! The subcommands' bodies: build the scenario or equation, call the library, format.

use super::json::{FloquetJson, PhysicalJson, print_json};
use super::{
    Cli, ColorArg, Command, Display, FigureKindArg, FigureLayerArg, Global, LayerArg, MarkerArg,
    ModelArg, Shard,
};
use super::{MAX_SIMULATE_BYTES, MAX_SIMULATE_ROWS, usage};
use crate::analysis::chart::{self, Layers};
use crate::analysis::curves;
use crate::analysis::floquet::{Class, floquet};
use crate::analysis::response::{self, ResponseModel};
use crate::analysis::source::{EquationSource, PointEquation, SleighSource};
use crate::app::axes::Plane;
use crate::app::figure::{self, FigureOptions, Kind};
use crate::app::preset;
use crate::app::scenario::{self, LayerName, MAX_EPSILON, Mode, Scenario};
use crate::app::tui::detect::{ColorChoice, Env};
use crate::app::tui::{self, ColorDepth, Marker, TuiOptions};
use crate::model::ModelError;
use crate::model::inverse;
use crate::model::limit_cycle::Gait;
use anyhow::{Context, Result};
use std::io::Write;
use std::sync::atomic::AtomicBool;

/// Work budget of the `curves` subcommand, in Magnus steps (see
/// [`curves::CURVES_MAX_STEPS`], the explorer's): about a second on 2 cores. A request whose
/// a-priori estimate ([`curves::curves_cost`]) exceeds it is refused before any work; one that
/// runs out anyway fails (exit 1) with the same advice.
const CURVES_COMMAND_STEPS: f64 = 3e7;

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
            crate::app::atomic::remove_temporaries_on_signals()?;
            let (s, _) = super::scenario(&global)?;
            preset::save(&s, &out, force)?;
            eprintln!("saved {}", out.display());
            Ok(())
        }
        Some(Command::LimitCycle { amplitude, omega }) => {
            let (s, _) = super::scenario(&global)?;
            // The preset's body in any mode, with its C_psi or held mean damping.
            let sleigh = SleighSource {
                body: s.body()?,
                xi_bar: s.damping.map(|d| d.xi_bar),
            };
            let Some(ph) = sleigh
                .at_gait(Gait { amplitude, omega })
                .map_err(gait_error)?
                .physical
            else {
                anyhow::bail!("the forward map gave no physical point");
            };
            print_json(&PhysicalJson::new(
                ph.gait,
                ph.c_psi,
                &ph.limit_cycle,
                &ph.roll,
            ))
        }
        Some(Command::Floquet {
            model,
            delta,
            epsilon,
            amplitude,
            omega,
            equation,
        }) => {
            let (mut s, _) = super::scenario(&global)?;
            equation.apply(&mut s)?;
            let p = resolve_point(&s, delta, epsilon, amplitude, omega)?;
            if model == super::FloquetModel::Full {
                return super::full::floquet(&s, &p);
            }
            let eq = p.equation;
            let gait = p.physical.map(|ph| (ph.gait, ph.c_psi, ph.limit_cycle.u_c));
            let fl = floquet(&eq);
            let finite = fl.max_abs.is_finite() && fl.trace.is_finite() && fl.det.is_finite();
            if fl.class != Class::Overflow && !finite {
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
            scenario::check_point(delta, epsilon).map_err(usage)?;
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
            shard,
            no_header,
            axes,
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
            // The window flags are checked like the preset's window (span, bounds).
            axes.apply(&mut s);
            equation.apply(&mut s)?;
            chart(&s, &layer, stats, shard, !no_header)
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
            if e_max > MAX_EPSILON {
                return Err(usage(format!(
                    "--epsilon-max must be in 0..={MAX_EPSILON} (got {e_max})"
                )));
            }
            let source = s.source()?;
            let advice = "higher epsilon, tongues and damping cost more: ask for fewer --samples, \
                          a lower --n-max or --epsilon-max";
            let cost = curves::curves_cost(&source, e_max, samples, n_max);
            if cost > CURVES_COMMAND_STEPS {
                anyhow::bail!(
                    "the curves for --samples {samples} --n-max {n_max} --epsilon-max {e_max} would \
                     take about {cost:.2e} Magnus steps, more than the work budget of \
                     {CURVES_COMMAND_STEPS:e} ({advice})"
                );
            }
            let found = curves::transition_curves_within(
                &source,
                e_max,
                samples,
                n_max,
                CURVES_COMMAND_STEPS,
            );
            if !found.complete {
                anyhow::bail!(
                    "the curves for --samples {samples} --n-max {n_max} --epsilon-max {e_max} need \
                     more than the work budget of {CURVES_COMMAND_STEPS:e} Magnus steps \
                     ({advice})"
                );
            }
            let rows = found.points;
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
            let rows = u64::from(periods) * samples_per_period as u64;
            if rows > MAX_SIMULATE_ROWS {
                return Err(usage(format!(
                    "--periods x --samples-per-period must be at most {MAX_SIMULATE_ROWS} \
                     (got {periods} x {samples_per_period} = {rows})"
                )));
            }
            let columns: u64 = if model == ModelArg::Nonlinear { 6 } else { 3 };
            let bytes = (rows + 2) * columns * (crate::app::csv::NUMBER_BYTES as u64 + 1);
            if bytes > MAX_SIMULATE_BYTES {
                return Err(usage(format!(
                    "the output of --periods {periods} x --samples-per-period {samples_per_period} \
                     could reach {bytes} bytes, more than the cap of {MAX_SIMULATE_BYTES}: ask for \
                     fewer --periods or --samples-per-period"
                )));
            }
            let psi0 = psi0.unwrap_or(s.trajectory.psi0);
            let psidot0 = psidot0.unwrap_or(s.trajectory.psidot0);
            let point = resolve_point(&s, delta, epsilon, amplitude, omega)?;
            if model != ModelArg::Nonlinear {
                let steps = response::simulate_steps(&point.equation, periods, samples_per_period);
                if steps > response::SIMULATE_MAX_STEPS {
                    anyhow::bail!(
                        "this run needs {steps:.3e} RK4 steps, more than the work budget of \
                         {:e} (the point's roll is fast: strong damping or stiffness needs small \
                         steps): ask for fewer --periods or --samples-per-period",
                        response::SIMULATE_MAX_STEPS
                    );
                }
            }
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
                        let tau = tr.tau.last().copied().unwrap_or(0.0);
                        if tr.tau.len() <= 1 {
                            anyhow::bail!(
                                "the roll left the floating point range in the first step: the \
                                 initial state (psi0 = {psi0:e}, psidot0 = {psidot0:e}) is too large"
                            );
                        }
                        anyhow::bail!(
                            "the roll grew beyond floating point range at tau = {tau} (the point is strongly unstable)"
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
                    let tr =
                        response::nonlinear(&body, &ph, psi0, psidot0, periods, samples_per_period)
                            .with_context(|| {
                                format!(
                                    "the nonlinear run failed (its work budget is {} steps per 100 \
                             periods: a stiff roll needs fewer --periods)",
                                    response::NONLINEAR_MAX_STEPS
                                )
                            })?;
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
        Some(Command::Figure {
            kind,
            layer,
            px,
            grid,
            title,
            log_y,
            layout,
            axes,
            out,
        }) => {
            crate::app::atomic::remove_temporaries_on_signals()?;
            // `--preset A,B,C`: one panel per preset (a name that is itself a file stays whole).
            let names: Vec<String> = match &global.preset {
                Some(p) if p.contains(',') && !std::path::Path::new(p).exists() => {
                    p.split(',').map(|n| n.trim().to_string()).collect()
                }
                _ => vec![global.preset.clone().unwrap_or_else(|| "default".into())],
            };
            if names.len() > figure::MAX_PANELS || names.iter().any(|n| n.is_empty()) {
                return Err(usage(format!(
                    "--preset A,B,...: 1 to {} preset names, none empty",
                    figure::MAX_PANELS
                )));
            }
            let mut scenarios = Vec::new();
            for name in &names {
                let g = Global {
                    preset: Some(name.clone()),
                    ..global.clone()
                };
                let (mut s, name) = super::scenario(&g)?;
                axes.apply(&mut s);
                if let Some(g) = grid {
                    s.chart.grid = [g.0, g.1];
                }
                if let Some(l) = layer {
                    s.chart.layer = match l {
                        FigureLayerArg::Stability => LayerName::Stability,
                        FigureLayerArg::MaxAbs => LayerName::MaxAbs,
                        FigureLayerArg::XiBar => LayerName::XiBar,
                        FigureLayerArg::Forcing => LayerName::Forcing,
                        FigureLayerArg::Amplitude => LayerName::Amplitude,
                    };
                }
                // Everything here comes from the command line: an invalid scenario is a usage
                // error.
                s.validate().map_err(usage)?;
                let t = s.title_or(&name);
                scenarios.push((s, t));
            }
            if let Some(l) = layout
                && l.0 * l.1 < scenarios.len()
            {
                return Err(usage(format!(
                    "--layout {}x{} has room for {} panels, not {}",
                    l.0,
                    l.1,
                    l.0 * l.1,
                    scenarios.len()
                )));
            }
            let kind = match kind {
                FigureKindArg::Chart => Kind::Chart,
                FigureKindArg::Trajectory => Kind::Trajectory,
                FigureKindArg::Figure8 => Kind::Figure8,
            };
            let one = scenarios.len() == 1;
            let opts = FigureOptions {
                kind,
                size: (px.0, px.1),
                title: match (&title, one) {
                    (Some(t), _) => t.clone(),
                    (None, true) => scenarios[0].1.clone(),
                    (None, false) => String::new(),
                },
                subtitle: if one {
                    scenarios[0].0.caption.clone()
                } else {
                    String::new()
                },
                log_y,
                layout: layout.map(|l| (l.0, l.1)),
            };
            if one {
                figure::write(&scenarios[0].0, &opts, &out)?;
            } else {
                figure::write_panels(&scenarios, &opts, &out)?;
            }
            eprintln!("wrote {}", out.display());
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
            s.validate().map_err(|e| anyhow::anyhow!(e.to_string()))?;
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
                    storage: crate::app::storage::Storage::Served { presets, save },
                    // `serve::run` sets the served sessions' own.
                    workers: Default::default(),
                },
            })
        }
        Some(Command::Render {
            size,
            cursor,
            axes,
            display,
        }) => {
            let (mut s, name) = super::scenario(&global)?;
            // Axes typed on the command line: a bad pair is a usage error.
            axes.apply(&mut s);
            s.validate().map_err(usage)?;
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
            if let Some(p) = cursor {
                scenario::check_point(p.0, p.1).map_err(usage)?;
            }
            let (frame, errors) = crate::app::render::render_report(
                &s,
                &name,
                size.0,
                size.1,
                cursor.map(|p| (p.0, p.1)),
                &opts,
            )?;
            let mut out = std::io::stdout().lock();
            out.write_all(frame.as_bytes())?;
            if !frame.ends_with('\n') {
                out.write_all(b"\n")?;
            }
            out.flush()?;
            // The frame is printed either way; an analysis error in it fails the command.
            if !errors.is_empty() {
                anyhow::bail!("the frame shows an analysis error: {}", errors.join("; "));
            }
            Ok(())
        }
    }
}

/// `chart`: CSV `X,Y,max_abs,class[,LAYER...]` over the scenario's axes (X,Y = delta,epsilon
/// by default), row-major (Y outer); with a shard K/N only the rows of `chart::shard`, with
/// `header` false no header line.
fn chart(
    s: &Scenario,
    layers: &[LayerArg],
    stats: bool,
    shard: Option<Shard>,
    header: bool,
) -> Result<()> {
    let full = layers
        .iter()
        .any(|l| matches!(l, LayerArg::Full | LayerArg::Roll | LayerArg::Agreement));
    if full && s.mode != Mode::Sleigh {
        anyhow::bail!(
            "--layer full, roll and agreement analyse the physical sleigh: sleigh mode only (drop --mode hill)"
        );
    }
    let mut spec = s.chart_spec();
    spec.layers = Layers {
        xi_bar: layers.contains(&LayerArg::XiBar),
        forcing: layers.contains(&LayerArg::Forcing),
        amplitude: layers.contains(&LayerArg::Amplitude),
        full,
    };
    let cancel = AtomicBool::new(false);
    let Shard(k, n) = shard.unwrap_or(Shard(0, 1));
    let rows = chart::shard(spec.len(), k, n)
        .ok_or_else(|| anyhow::anyhow!("--shard {k}/{n}: K must be < N"))?;
    let start = std::time::Instant::now();
    let plane = Plane::new(s)?;
    let points = chart::sweep_range(&spec, &plane, rows, &cancel, None)?;
    if stats {
        eprintln!(
            "computed {} points in {:.1} ms on {} threads",
            points.len(),
            start.elapsed().as_secs_f64() * 1e3,
            chart::threads()
        );
    }
    let mut out = std::io::BufWriter::new(std::io::stdout().lock());
    let names: Vec<LayerName> = layers.iter().map(|l| layer_name(*l)).collect();
    let axes = (plane.x.name(), plane.y.name());
    crate::app::csv::write_chart_axes(&mut out, axes, &points, &names, header)?;
    out.flush()?;
    Ok(())
}

fn layer_name(l: LayerArg) -> LayerName {
    match l {
        LayerArg::XiBar => LayerName::XiBar,
        LayerArg::Forcing => LayerName::Forcing,
        LayerArg::Amplitude => LayerName::Amplitude,
        LayerArg::Full => LayerName::Full,
        LayerArg::Roll => LayerName::Roll,
        LayerArg::Agreement => LayerName::Agreement,
    }
}

/// The point of a gait (A, Omega) through the forward map (sleigh mode), with the scenario's
/// C_psi or held mean damping.
/// The point a single-point subcommand (`floquet`, `simulate`) asks for: the gait
/// `--amplitude A --omega W` (sleigh mode) when both are given, else (`--delta`, `--epsilon`),
/// each defaulting to the scenario's cursor (a point outside the chart's domain is a usage error).
fn resolve_point(
    s: &Scenario,
    delta: Option<f64>,
    epsilon: Option<f64>,
    amplitude: Option<f64>,
    omega: Option<f64>,
) -> Result<PointEquation> {
    if let (Some(a), Some(w)) = (amplitude, omega) {
        return gait_point(s, a, w);
    }
    let (d, e) = (
        delta.unwrap_or(s.cursor.delta),
        epsilon.unwrap_or(s.cursor.epsilon),
    );
    scenario::check_point(d, e).map_err(usage)?;
    s.source()?.at(d, e).map_err(|u| anyhow::anyhow!("{u}"))
}

fn gait_point(s: &Scenario, amplitude: f64, omega: f64) -> Result<PointEquation> {
    match s.source()? {
        EquationSource::Sleigh(sleigh) => Ok(sleigh
            .at_gait(Gait { amplitude, omega })
            .map_err(gait_error)?),
        EquationSource::Hill(_) => anyhow::bail!(
            "--amplitude/--omega give a physical gait: sleigh mode only (drop --mode hill)"
        ),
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

/// A gait given on the command line (--amplitude, --omega) out of its range is a usage error;
/// any other model failure is not.
fn gait_error(e: ModelError) -> anyhow::Error {
    match e {
        ModelError::Input { .. } => usage(e),
        other => other.into(),
    }
}

/// `sleigh-roll presets`: one line per built-in preset: name, title and description.
fn presets() -> Result<()> {
    let list = preset::builtin();
    let width = list.iter().map(|p| p.name.len()).max().unwrap_or(0);
    let mut out = std::io::stdout().lock();
    for p in list {
        writeln!(out, "{:width$}  {} — {}", p.name, p.title, p.description)
            .context("writing to stdout")?;
    }
    Ok(())
}
