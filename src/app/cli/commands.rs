//! The subcommands' bodies: build the scenario or equation, call the library, format.
//! [`dispatch`] matches the command line; each larger subcommand has its room below
//! (`limit_cycle`, `floquet`, `inverse_command`, `chart_command`, `curves_command`, `simulate`,
//! `figure_command`, `serve`, `render`; the `_command` suffix where the plain name is the
//! library module the body uses); the helpers they share stay here.

mod chart_command;
mod curves_command;
mod figure_command;
mod floquet;
mod inverse_command;
mod limit_cycle;
mod render;
mod serve;
mod simulate;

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
use std::time::{Duration, Instant};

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
        config,
    } = cli;
    match command {
        None => explorer(&global, &display, config.as_deref()),
        Some(Command::Presets) => presets(),
        Some(Command::Save { out, force }) => {
            crate::app::atomic::remove_temporaries_on_signals()?;
            let (s, _) = super::scenario(&global)?;
            preset::save(&s, &out, force)?;
            eprintln!("saved {}", out.display());
            Ok(())
        }
        Some(Command::LimitCycle { amplitude, omega }) => {
            limit_cycle::run(&global, amplitude, omega)
        }
        Some(Command::Floquet {
            model,
            delta,
            epsilon,
            amplitude,
            omega,
            equation,
        }) => floquet::run(&global, model, delta, epsilon, amplitude, omega, equation),
        Some(Command::Inverse {
            delta,
            epsilon,
            xi_bar,
        }) => inverse_command::run(&global, delta, epsilon, xi_bar),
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
        }) => chart_command::run(
            &global, delta, epsilon, grid, layer, stats, shard, no_header, axes, equation,
        ),
        Some(Command::Curves {
            epsilon_max,
            samples,
            n_max,
            equation,
        }) => curves_command::run(&global, epsilon_max, samples, n_max, equation),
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
        }) => simulate::run(
            &global,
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
        ),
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
        }) => figure_command::run(
            &global, kind, layer, px, grid, title, log_y, layout, axes, out,
        ),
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
        }) => serve::run(
            &global,
            listen,
            authorized_keys,
            open,
            host_key,
            max_sessions,
            idle_timeout,
            preset_dir,
            allow_save,
            display,
        ),
        Some(Command::Render {
            size,
            cursor,
            axes,
            display,
        }) => render::run(&global, size, cursor, axes, display),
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
    // Bounded a priori: a chart (or shard) whose estimated work is over the budget is
    // refused at once.
    if let Some(why) = crate::app::budget::chart_refusal(s, spec.layers, rows.len()) {
        anyhow::bail!(why);
    }
    let plane = Plane::new(s)?;
    // The thread pool is started before the sweep's clock (`--stats` times the sweep).
    let threads_start = Instant::now();
    let threads = chart::threads();
    let threads_start = threads_start.elapsed();
    let mut out = std::io::BufWriter::new(std::io::stdout().lock());
    let names: Vec<LayerName> = layers.iter().map(|l| layer_name(*l)).collect();
    let axes = (plane.x.name(), plane.y.name());
    // Block by block: each block's CSV is written before the next is computed, so one block's
    // points are in memory, not the grid's (11 MB at 400 x 200, most of the process's pages).
    let (mut sweep_time, mut csv_time) = (Duration::ZERO, Duration::ZERO);
    let mut points = Vec::new();
    let mut at = rows.start;
    let mut first = true;
    while first || at < rows.end {
        let end = rows.end.min(at + CHART_BLOCK);
        let t = Instant::now();
        chart::sweep_range_into(&spec, &plane, at..end, &cancel, None, &mut points)?;
        sweep_time += t.elapsed();
        let t = Instant::now();
        crate::app::csv::write_chart_axes(&mut out, axes, &points, &names, header && first)?;
        csv_time += t.elapsed();
        at = end;
        first = false;
    }
    let t = Instant::now();
    out.flush()?;
    drop(out);
    csv_time += t.elapsed();
    if stats {
        eprintln!(
            "computed {} points in {:.1} ms on {threads} threads (the sweep; thread start {:.1} ms, CSV {:.1} ms)",
            rows.len(),
            sweep_time.as_secs_f64() * 1e3,
            threads_start.as_secs_f64() * 1e3,
            csv_time.as_secs_f64() * 1e3,
        );
    }
    Ok(())
}

/// Points per block of `chart`'s sweep (each block's CSV is written before the next block).
const CHART_BLOCK: usize = 8192;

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
fn explorer(global: &Global, display: &Display, config: Option<&std::path::Path>) -> Result<()> {
    use tui::config::{self, ColorSetting};
    let env = Env::from_process();
    if let Some(why) = env.refusal() {
        anyhow::bail!(why);
    }
    // The configuration file: flags win over it; its problems are shown, never fatal.
    let (cfg, problems) = match config {
        Some(p) => config::load(p, true),
        None => match config::default_path() {
            Some(p) => config::load(&p, false),
            None => (config::Config::default(), Vec::new()),
        },
    };
    let mut problems: Vec<String> = problems.iter().map(|e| e.to_string()).collect();
    let from_config = global.preset.is_none() && cfg.preset.is_some();
    let mut g = global.clone();
    if from_config {
        g.preset = cfg.preset.clone();
    }
    let (s, name) = match super::scenario(&g) {
        Ok(v) => v,
        Err(e) if from_config => {
            problems.push(format!("config preset: {e}; the default preset is used"));
            super::scenario(global)?
        }
        Err(e) => return Err(e.into()),
    };
    let mut opts = tui_options(display, &env, ColorChoice::Auto);
    if display.marker.is_none()
        && let Some(m) = cfg.marker
    {
        opts.marker = m;
    }
    if display.color.is_none()
        && !display.no_color
        && let Some(ColorSetting::Depth(d)) = cfg.color
    {
        opts.color = d;
    }
    tui::run_configured(s, name, opts, cfg.settings, problems)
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
