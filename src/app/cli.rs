//! The command line: `sleigh-roll [--preset NAME|PATH] [--set FIELD=VALUE ...] [SUBCOMMAND]`.
//! No subcommand opens the explorer (TUI). Subcommands are thin: parse, build the scenario or
//! Hill equation, call the library, format JSON (serde_json) or CSV on stdout. Errors go to
//! stderr as one friendly line, with a non-zero exit code: 2 for a usage error (anything typed
//! wrong on the command line: unparsable, out of range, a reversed window, a bad `--set`, an
//! unknown preset name), 1 for a valid request that fails (an unreachable point, an I/O error,
//! a bad preset file).

mod args;
mod commands;
mod full;
mod json;

pub use args::{
    AxisWindow, Grid, MAX_HEIGHT, MAX_N_MAX, MAX_SAMPLES, MAX_SAMPLES_PER_PERIOD,
    MAX_SIMULATE_BYTES, MAX_SIMULATE_ROWS, MAX_WIDTH, Point, PxSize, Shard, Size, Window,
};

use crate::app::preset;
use crate::app::scenario::{DampingTarget, Mode, Scenario};
use crate::app::tui::signals::Interrupted;
use clap::{Args, Parser, Subcommand, ValueEnum};
use std::ffi::OsString;
use std::io::Write as _;
use std::process::ExitCode;

/// Exit code of a usage error (anything typed wrong on the command line).
pub const EXIT_USAGE: u8 = 2;
/// Exit code of a valid request that fails.
pub const EXIT_FAILURE: u8 = 1;

/// A mistake on the command line found after parsing (a flag value out of range for this
/// scenario, flags that contradict each other): exit code [`EXIT_USAGE`].
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct UsageError(pub String);

/// Wrap any displayable error as a [`UsageError`].
pub fn usage(e: impl std::fmt::Display) -> anyhow::Error {
    UsageError(e.to_string()).into()
}

/// The exit code for an error of [`commands::dispatch`]: [`EXIT_USAGE`] when the command line
/// is at fault (a [`UsageError`], a bad `--set`, a preset name that is neither built in nor a
/// file), [`EXIT_FAILURE`] otherwise.
pub fn exit_code(e: &anyhow::Error) -> u8 {
    let usage = e.chain().any(|c| {
        c.is::<UsageError>()
            || matches!(
                c.downcast_ref::<preset::PresetError>(),
                Some(preset::PresetError::Set { .. } | preset::PresetError::NotFound { .. })
            )
    });
    if usage { EXIT_USAGE } else { EXIT_FAILURE }
}

/// Explore the parametric roll stability of a hydrodynamic Chaplygin sleigh.
#[derive(Debug, Parser)]
#[command(name = "sleigh-roll", version, about, long_about = None)]
pub struct Cli {
    #[command(flatten)]
    pub global: Global,
    /// Explorer display options (no subcommand).
    #[command(flatten)]
    pub display: Display,
    /// The explorer's configuration file [default: $XDG_CONFIG_HOME/sleigh-roll/config.toml,
    /// ~/.config/sleigh-roll/config.toml]. Flags win over it.
    #[arg(long, value_name = "PATH")]
    pub config: Option<std::path::PathBuf>,
    #[command(subcommand)]
    pub command: Option<Command>,
}

/// Options every subcommand accepts.
#[derive(Debug, Clone, Default, Args)]
pub struct Global {
    /// Preset: a built-in name (see `sleigh-roll presets`) or a TOML file path.
    #[arg(long, global = true, value_name = "NAME|PATH")]
    pub preset: Option<String>,
    /// Override a preset field by its TOML path, e.g. --set body.c_psi=0.02 (repeatable).
    #[arg(
        long = "set",
        global = true,
        value_name = "FIELD=VALUE",
        allow_hyphen_values = true
    )]
    pub set: Vec<String>,
}

/// Chart marker style.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, ValueEnum)]
pub enum MarkerArg {
    /// Braille dots (2x4 per cell).
    #[default]
    Braille,
    /// Half blocks (1x2 per cell).
    Halfblock,
    /// Printable ASCII only.
    Ascii,
}

/// `--color`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ColorArg {
    /// Follow NO_COLOR, FORCE_COLOR / CLICOLOR_FORCE, COLORTERM, TERM and the terminal.
    Auto,
    /// Always colour.
    Always,
    /// Never colour (the same as --no-color and NO_COLOR).
    Never,
}

/// Terminal display options (the explorer and `render`).
#[derive(Debug, Clone, Default, Args)]
pub struct Display {
    /// Chart marker style [default: braille; ascii in a non-UTF-8 locale].
    #[arg(long, value_enum)]
    pub marker: Option<MarkerArg>,
    /// Colour: auto (explorer default), always, never (`render` default).
    #[arg(long, value_enum, value_name = "WHEN")]
    pub color: Option<ColorArg>,
    /// No colours: the same as --color never and as the NO_COLOR environment variable.
    #[arg(long)]
    pub no_color: bool,
    /// Do not capture the mouse.
    #[arg(long)]
    pub no_mouse: bool,
}

/// How a point becomes a Hill equation, overriding the preset.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ModeArg {
    /// Physical sleigh: (delta, epsilon) through the inverse map.
    Sleigh,
    /// Nondimensional Hill equation from --gamma, --xi0, --xi-cos, --xi-sin and forcing.
    Hill,
}

/// The equation flags shared by `floquet`, `chart`, `curves` and `simulate`.
/// Hill mode: they set the nondimensional coefficients (default: the preset's `[hill]`).
/// Sleigh mode: only `--xi-bar` applies.
#[derive(Debug, Clone, Default, Args)]
pub struct EquationFlags {
    /// Override the preset's mode.
    #[arg(long, value_enum)]
    pub mode: Option<ModeArg>,
    /// Hill mode: phase gamma of the excitation, rad.
    #[arg(long, allow_hyphen_values = true, value_parser = args::finite)]
    pub gamma: Option<f64>,
    /// Hill mode: mean damping xi0.
    #[arg(long, allow_hyphen_values = true, value_parser = args::finite)]
    pub xi0: Option<f64>,
    /// Hill mode: cos(tau) coefficient of xi(tau).
    #[arg(long, allow_hyphen_values = true, value_parser = args::finite)]
    pub xi_cos: Option<f64>,
    /// Hill mode: sin(tau) coefficient of xi(tau).
    #[arg(long, allow_hyphen_values = true, value_parser = args::finite)]
    pub xi_sin: Option<f64>,
    /// Hill mode: forcing coefficient of cos(tau/2).
    #[arg(long, allow_hyphen_values = true, value_parser = args::finite)]
    pub c1: Option<f64>,
    /// Hill mode: forcing coefficient of sin(tau/2).
    #[arg(long, allow_hyphen_values = true, value_parser = args::finite)]
    pub s1: Option<f64>,
    /// Hill mode: forcing coefficient of cos(3 tau/2).
    #[arg(long, allow_hyphen_values = true, value_parser = args::finite)]
    pub c3: Option<f64>,
    /// Hill mode: forcing coefficient of sin(3 tau/2).
    #[arg(long, allow_hyphen_values = true, value_parser = args::finite)]
    pub s3: Option<f64>,
    /// Sleigh mode: hold the mean damping xi_bar (C_psi is solved per point).
    #[arg(long, allow_hyphen_values = true, value_parser = args::finite)]
    pub xi_bar: Option<f64>,
}

/// Chart axes other than (delta, epsilon), shared by `chart`, `figure` and `render`.
#[derive(Debug, Clone, Copy, Default, Args)]
pub struct AxesFlags {
    /// The x axis and its window FIELD:MIN:MAX: delta, epsilon, amplitude, omega (sleigh
    /// mode, the forward map) or a scenario field by TOML path (body.c_psi, damping.xi_bar,
    /// hill.xi0, ...). Default: the preset's `[chart] x` (delta).
    #[arg(long, value_name = "FIELD:MIN:MAX", allow_hyphen_values = true)]
    pub x: Option<AxisWindow>,
    /// The y axis and its window FIELD:MIN:MAX (default: the preset's, epsilon).
    #[arg(long, value_name = "FIELD:MIN:MAX", allow_hyphen_values = true)]
    pub y: Option<AxisWindow>,
}

impl AxesFlags {
    /// Set the scenario's axes and windows (validated later with the rest).
    pub fn apply(&self, s: &mut Scenario) {
        for (which, a) in [(0, self.x), (1, self.y)] {
            if let Some(AxisWindow(axis, w)) = a {
                s.set_axis(which, axis, [w.0, w.1]);
            }
        }
    }
}

/// A chart layer column.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
#[value(rename_all = "snake_case")]
pub enum LayerArg {
    /// Mean damping xi_bar.
    XiBar,
    /// Forcing coefficient |C1 / (4 delta - 1)|.
    Forcing,
    /// Steady forced-response amplitude of psi, rad.
    Amplitude,
    /// Beyond the paper (sleigh mode): `full_class,full_max_abs` of the periodic orbit of
    /// `eq:full` (`no-orbit` where Newton shooting found none).
    Full,
    /// Beyond the paper (sleigh mode): `roll_max_abs_psi,settled_class`, max |psi| (rad) of the
    /// motion of `eq:full` from the upright gait and how it settled.
    Roll,
    /// Beyond the paper (sleigh mode): `agreement` of the reduced and the full verdicts.
    Agreement,
}

/// What a figure shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, ValueEnum)]
pub enum FigureKindArg {
    /// The stability chart (or --layer) over the scenario's axes.
    #[default]
    Chart,
    /// psi(tau) of the scenario's trajectory models at the cursor.
    Trajectory,
    /// The (u, thetadot) limit cycle, planar and rolling (sleigh mode).
    Figure8,
}

/// The layer a chart figure shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
#[value(rename_all = "snake_case")]
pub enum FigureLayerArg {
    /// Stability classes from max |lambda|.
    Stability,
    /// max |lambda| as a heat map (log scale).
    MaxAbs,
    /// Mean damping xi_bar.
    XiBar,
    /// Forcing coefficient |C1 / (4 delta - 1)|.
    Forcing,
    /// Steady forced-response amplitude of psi, rad.
    Amplitude,
}

/// A roll-response model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ModelArg {
    /// Homogeneous linear roll (`eq:hom_lin`).
    Homogeneous,
    /// Forced linear roll (`eq:non_hom_lin`).
    Forced,
    /// The full nonlinear sleigh (`eq:full`), sleigh mode.
    Nonlinear,
}

/// Which model `floquet` analyses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, ValueEnum)]
pub enum FloquetModel {
    /// The reduced 1-DOF Hill equation (`eq:hom_lin`).
    #[default]
    Reduced,
    /// The full nonlinear sleigh (`eq:full`): periodic orbit and 4x4 monodromy.
    Full,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// The planar limit cycle and roll coefficients of a gait (A, Omega), as JSON.
    LimitCycle {
        /// Torque amplitude A, N m.
        #[arg(long, allow_hyphen_values = true, value_parser = args::finite)]
        amplitude: f64,
        /// Torque frequency Omega, rad/s.
        #[arg(long, allow_hyphen_values = true, value_parser = args::finite)]
        omega: f64,
    },
    /// The gait (A, Omega) [and C_psi] that gives a point (delta, epsilon), as JSON.
    Inverse {
        /// delta of the point.
        #[arg(long, allow_hyphen_values = true, value_parser = args::finite)]
        delta: f64,
        /// epsilon of the point.
        #[arg(long, allow_hyphen_values = true, value_parser = args::finite)]
        epsilon: f64,
        /// Hold the mean damping xi_bar and solve for C_psi.
        #[arg(long, allow_hyphen_values = true, value_parser = args::finite)]
        xi_bar: Option<f64>,
    },
    /// A roll trajectory as CSV `tau,psi,psi_dot[,t,u,theta_dot]`.
    Simulate {
        /// Which model.
        #[arg(long, value_enum, default_value_t = ModelArg::Forced)]
        model: ModelArg,
        /// delta of the point (default: the preset's cursor).
        #[arg(long, allow_hyphen_values = true, value_parser = args::finite)]
        delta: Option<f64>,
        /// epsilon of the point (default: the preset's cursor).
        #[arg(long, allow_hyphen_values = true, value_parser = args::finite)]
        epsilon: Option<f64>,
        /// Sleigh mode: torque amplitude A, N m (with --omega, instead of --delta/--epsilon).
        #[arg(long, allow_hyphen_values = true, value_parser = args::finite, requires = "omega", conflicts_with_all = ["delta", "epsilon"])]
        amplitude: Option<f64>,
        /// Sleigh mode: torque frequency Omega, rad/s.
        #[arg(long, allow_hyphen_values = true, value_parser = args::finite, requires = "amplitude")]
        omega: Option<f64>,
        /// Number of periods (2 pi in tau), 1..=10000 (default: the preset's); periods x
        /// samples-per-period is at most 1000000.
        #[arg(long, value_parser = args::periods)]
        periods: Option<u32>,
        /// Initial roll angle psi(0), rad (default: the preset's).
        #[arg(long, allow_hyphen_values = true, value_parser = args::finite)]
        psi0: Option<f64>,
        /// Initial roll rate dpsi/dtau(0) (default: the preset's).
        #[arg(long, allow_hyphen_values = true, value_parser = args::finite)]
        psidot0: Option<f64>,
        /// Output samples per period, 1..=10000.
        #[arg(long, default_value_t = 64, value_parser = args::samples_per_period)]
        samples_per_period: usize,
        #[command(flatten)]
        equation: EquationFlags,
    },
    /// Floquet analysis of one point, as JSON.
    Floquet {
        /// `reduced`: the Hill equation (`eq:hom_lin`); `full`: the periodic orbit of
        /// `eq:full` with its 4 multipliers, the settled motion and the reduced verdict (sleigh
        /// mode).
        #[arg(long, value_enum, default_value_t = FloquetModel::Reduced)]
        model: FloquetModel,
        /// delta of the point (default: the preset's cursor).
        #[arg(long, allow_hyphen_values = true, value_parser = args::finite)]
        delta: Option<f64>,
        /// epsilon of the point (default: the preset's cursor).
        #[arg(long, allow_hyphen_values = true, value_parser = args::finite)]
        epsilon: Option<f64>,
        /// Sleigh mode: torque amplitude A, N m (with --omega, instead of --delta/--epsilon;
        /// the forward map).
        #[arg(long, allow_hyphen_values = true, value_parser = args::finite, requires = "omega", conflicts_with_all = ["delta", "epsilon"])]
        amplitude: Option<f64>,
        /// Sleigh mode: torque frequency Omega, rad/s.
        #[arg(long, allow_hyphen_values = true, value_parser = args::finite, requires = "amplitude")]
        omega: Option<f64>,
        #[command(flatten)]
        equation: EquationFlags,
    },
    /// A stability chart as CSV `X,Y,max_abs,class[,LAYER...]` (X,Y = delta,epsilon by default).
    Chart {
        /// delta window MIN:MAX (default: the preset's).
        #[arg(long, allow_hyphen_values = true)]
        delta: Option<Window>,
        /// epsilon window MIN:MAX (default: the preset's).
        #[arg(long, allow_hyphen_values = true)]
        epsilon: Option<Window>,
        /// Grid NDxNE, endpoints included, each in 2..=2000 (default: the preset's).
        #[arg(long)]
        grid: Option<Grid>,
        /// Extra layer columns (repeatable or comma separated).
        #[arg(long, value_enum, value_delimiter = ',')]
        layer: Vec<LayerArg>,
        /// Print `computed N points in X ms on T threads` to stderr.
        #[arg(long)]
        stats: bool,
        /// Compute only shard K of N (K from 0): a contiguous block of about 1/N of the rows.
        /// Shard 0 (with its header) and shards 1..N-1 (with --no-header), concatenated in
        /// order, are byte for byte the unsharded CSV.
        #[arg(long, value_name = "K/N")]
        shard: Option<Shard>,
        /// Omit the CSV header line.
        #[arg(long)]
        no_header: bool,
        #[command(flatten)]
        axes: AxesFlags,
        #[command(flatten)]
        equation: EquationFlags,
    },
    /// Transition curves as CSV `n,side,epsilon,delta`.
    Curves {
        /// Largest epsilon, 0..=1000 (default: the top of the preset's window).
        #[arg(long, allow_hyphen_values = true, value_parser = args::non_negative)]
        epsilon_max: Option<f64>,
        /// Number of epsilon values from 0 to epsilon-max inclusive, 1..=10000.
        #[arg(long, default_value_t = 11, value_parser = args::samples)]
        samples: usize,
        /// Highest tongue n (tongues 0..=n-max), 0..=50.
        #[arg(long, default_value_t = 4, value_parser = args::n_max)]
        n_max: u32,
        #[command(flatten)]
        equation: EquationFlags,
    },
    /// List the built-in presets.
    Presets,
    /// Save the scenario (preset + --set overrides) to a TOML file.
    Save {
        /// Target file.
        #[arg(long, value_name = "FILE")]
        out: std::path::PathBuf,
        /// Overwrite an existing file.
        #[arg(long)]
        force: bool,
    },
    /// Write a figure (SVG or PNG, by the extension of --out) of the scenario; with
    /// `--preset A,B,C` one figure of panels (a), (b), (c), one colour bar for one layer.
    Figure {
        /// What the figure shows.
        #[arg(long, value_enum, default_value_t = FigureKindArg::Chart)]
        kind: FigureKindArg,
        /// The chart layer (default: the preset's `chart.layer`).
        #[arg(long, value_enum)]
        layer: Option<FigureLayerArg>,
        /// Figure size WxH in px (the SVG's nominal size).
        #[arg(long, default_value = "1200x800")]
        px: PxSize,
        /// Grid NXxNY of the chart, endpoints included (default: the preset's).
        #[arg(long)]
        grid: Option<Grid>,
        /// Title (default: the preset's `title`, else its name; for several presets, their
        /// titles are the panel titles and the figure has none unless given).
        #[arg(long)]
        title: Option<String>,
        /// Trajectories: log |psi| on the y axis (decay and growth are straight lines).
        #[arg(long)]
        log_y: bool,
        /// Panels of a multi-preset figure, ROWSxCOLS (default: side by side up to three,
        /// else two columns).
        #[arg(long, value_name = "ROWSxCOLS")]
        layout: Option<args::PanelLayout>,
        #[command(flatten)]
        axes: AxesFlags,
        /// Output file, ending in .svg or .png (written atomically).
        #[arg(long, value_name = "FILE", value_parser = args::figure_path)]
        out: std::path::PathBuf,
    },
    /// Serve the explorer over SSH: one explorer per connection, nothing else (README:
    /// "Serving the explorer over SSH").
    Serve {
        /// Address to listen on.
        #[arg(long, value_name = "ADDR:PORT", default_value = "127.0.0.1:2222")]
        listen: std::net::SocketAddr,
        /// OpenSSH authorized_keys file of the users [default: ~/.ssh/authorized_keys].
        #[arg(long, value_name = "FILE", conflicts_with = "open")]
        authorized_keys: Option<std::path::PathBuf>,
        /// Accept any public key (a public demo; prints a warning).
        #[arg(long)]
        open: bool,
        /// Host key, generated on first start (mode 0600) [default:
        /// $XDG_STATE_HOME/sleigh-roll/ssh_host_ed25519_key, else
        /// ~/.local/state/sleigh-roll/ssh_host_ed25519_key].
        #[arg(long, value_name = "FILE")]
        host_key: Option<std::path::PathBuf>,
        /// At most this many sessions at once; further connections are refused with a message.
        #[arg(long, value_name = "N", default_value_t = 16, value_parser = clap::value_parser!(u32).range(1..=4096))]
        max_sessions: u32,
        /// Close a session after this many seconds without input.
        #[arg(long, value_name = "SECONDS", default_value_t = 1800, value_parser = clap::value_parser!(u64).range(1..=31_536_000))]
        idle_timeout: u64,
        /// Directory whose *.toml presets the picker offers, read-only [default: the working
        /// directory].
        #[arg(long, value_name = "DIR")]
        preset_dir: Option<std::path::PathBuf>,
        /// Let sessions save scenarios (`s`) into DIR, by plain file name; without it saving
        /// is disabled.
        #[arg(long, value_name = "DIR")]
        allow_save: Option<std::path::PathBuf>,
        #[command(flatten)]
        display: Display,
    },
    /// Print one explorer frame as plain text, after all background work.
    Render {
        /// Terminal size WxH, at most 1000x500.
        #[arg(long, default_value = "120x40")]
        size: Size,
        /// Cursor X,Y on the chart's axes, DELTA,EPSILON by default (default: the preset's).
        #[arg(long, allow_hyphen_values = true)]
        cursor: Option<Point>,
        #[command(flatten)]
        axes: AxesFlags,
        #[command(flatten)]
        display: Display,
    },
}

/// Parse `args` (including the program name) and run; the process exit code.
pub fn run<I, T>(args: I) -> ExitCode
where
    I: IntoIterator<Item = T>,
    T: Into<OsString> + Clone,
{
    let args: Vec<OsString> = args.into_iter().map(Into::into).collect();
    let cli = match parse_args(&args) {
        Ok(c) => c,
        Err(e) => {
            let _ = e.print();
            return if e.use_stderr() {
                ExitCode::from(2)
            } else {
                ExitCode::SUCCESS
            };
        }
    };
    // A write past a file-size limit fails with EFBIG (the temporary file removed).
    crate::app::atomic::ignore_file_size_signal();
    let result = commands::dispatch(cli);
    // A write still running in another thread (the explorer or the server ended by a signal)
    // leaves no temporary file behind.
    crate::app::atomic::remove_unfinished();
    match result {
        Ok(()) => ExitCode::SUCCESS,
        // A closed stdout (`sleigh-roll chart | head`) ends the output quietly.
        Err(e) if is_broken_pipe(&e) => ExitCode::SUCCESS,
        // The explorer ended by a signal, terminal restored: 128 + signal, quietly (after
        // SIGHUP stderr may be a dead terminal).
        Err(e) if e.is::<Interrupted>() => {
            ExitCode::from(e.downcast_ref::<Interrupted>().map_or(1, |i| i.exit_code()))
        }
        Err(e) => {
            // Not eprintln!, which panics when stderr is a hung-up terminal.
            let _ = writeln!(std::io::stderr(), "sleigh-roll: error: {e:#}");
            ExitCode::from(exit_code(&e))
        }
    }
}

fn is_broken_pipe(e: &anyhow::Error) -> bool {
    let pipe = Some(std::io::ErrorKind::BrokenPipe);
    e.chain().any(|c| {
        c.downcast_ref::<std::io::Error>().map(|io| io.kind()) == pipe
            // The JSON writer wraps the write's error in its own.
            || c.downcast_ref::<serde_json::Error>()
                .and_then(|j| j.io_error_kind())
                == pipe
    })
}

/// Parse a command line (including the program name).
///
/// clap keeps only the deepest level's values of a global option, so `--set` given both
/// before and after the subcommand would lose the first ones: the `--set` values are
/// collected here in command-line order instead.
pub fn parse_args(args: &[OsString]) -> Result<Cli, clap::Error> {
    let mut cli = Cli::try_parse_from(args)?;
    let mut sets = Vec::new();
    let mut it = args.iter().skip(1).map(|a| a.to_string_lossy());
    while let Some(a) = it.next() {
        if a == "--" {
            break;
        } else if a == "--set" {
            if let Some(v) = it.next() {
                sets.push(v.into_owned());
            }
        } else if let Some(v) = a.strip_prefix("--set=") {
            sets.push(v.to_string());
        } else if a == "--preset" {
            it.next();
        }
    }
    cli.global.set = sets;
    Ok(cli)
}

/// The preset (default `default`) with the `--set` overrides applied.
pub fn scenario(global: &Global) -> Result<(Scenario, String), preset::PresetError> {
    let name = global.preset.clone().unwrap_or_else(|| "default".into());
    let base = preset::load(&name)?;
    let s = if global.set.is_empty() {
        base
    } else {
        preset::apply_set(&base, &global.set)?
    };
    Ok((s, name))
}

impl EquationFlags {
    /// Apply these flags to a scenario; hill-only flags in sleigh mode are an error.
    pub fn apply(&self, s: &mut Scenario) -> anyhow::Result<()> {
        if let Some(m) = self.mode {
            s.mode = match m {
                ModeArg::Sleigh => Mode::Sleigh,
                ModeArg::Hill => Mode::Hill,
            };
        }
        let hill_flags = [
            ("--gamma", self.gamma, &mut s.hill.gamma),
            ("--xi0", self.xi0, &mut s.hill.xi0),
            ("--xi-cos", self.xi_cos, &mut s.hill.xi_cos),
            ("--xi-sin", self.xi_sin, &mut s.hill.xi_sin),
            ("--c1", self.c1, &mut s.hill.forcing.c1),
            ("--s1", self.s1, &mut s.hill.forcing.s1),
            ("--c3", self.c3, &mut s.hill.forcing.c3),
            ("--s3", self.s3, &mut s.hill.forcing.s3),
        ];
        let mut given = Vec::new();
        for (flag, value, field) in hill_flags {
            if let Some(v) = value {
                *field = v;
                given.push(flag);
            }
        }
        if s.mode == Mode::Sleigh && !given.is_empty() {
            // The Hill-equation flags imply hill mode unless sleigh mode was asked for.
            if self.mode == Some(ModeArg::Sleigh) {
                return Err(usage(format!(
                    "{} set(s) the nondimensional Hill equation, but --mode sleigh takes its \
                     coefficients from the physical model; use --mode hill",
                    given.join(", ")
                )));
            }
            s.mode = Mode::Hill;
        }
        if let Some(x) = self.xi_bar {
            if s.mode == Mode::Hill {
                return Err(usage(
                    "--xi-bar applies to sleigh mode; in hill mode set the mean damping with --xi0",
                ));
            }
            s.damping = Some(DampingTarget { xi_bar: x });
        }
        s.validate().map_err(usage)?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(a: &[&str]) -> Cli {
        let args: Vec<OsString> = std::iter::once("sleigh-roll")
            .chain(a.iter().copied())
            .map(OsString::from)
            .collect();
        parse_args(&args).unwrap_or_else(|e| panic!("{a:?}: {e}"))
    }

    #[test]
    fn negative_numbers_in_both_spellings() {
        for a in [
            &["floquet", "--delta", "-0.25", "--epsilon", "0.1"][..],
            &["floquet", "--delta=-0.25", "--epsilon=0.1"][..],
        ] {
            match parse(a).command {
                Some(Command::Floquet { delta, epsilon, .. }) => {
                    assert_eq!((delta, epsilon), (Some(-0.25), Some(0.1)))
                }
                other => panic!("{other:?}"),
            }
        }
        for a in [
            &["chart", "--delta", "-0.25:2.5", "--epsilon", "0:1"][..],
            &["chart", "--delta=-0.25:2.5", "--epsilon=0:1"][..],
        ] {
            match parse(a).command {
                Some(Command::Chart { delta, epsilon, .. }) => {
                    assert_eq!(delta, Some(Window(-0.25, 2.5)));
                    assert_eq!(epsilon, Some(Window(0.0, 1.0)));
                }
                other => panic!("{other:?}"),
            }
        }
        let c = parse(&["floquet", "--mode", "hill", "--xi0", "-0.1", "--gamma=-1"]);
        match c.command {
            Some(Command::Floquet { equation, .. }) => {
                assert_eq!((equation.xi0, equation.gamma), (Some(-0.1), Some(-1.0)))
            }
            other => panic!("{other:?}"),
        }
        // --set before or after the subcommand, values starting with '-'.
        let c = parse(&[
            "--set",
            "hill.xi0=-0.1",
            "chart",
            "--set=mode=hill",
            "--set",
            "chart.grid=[10,10]",
        ]);
        assert_eq!(
            c.global.set,
            vec!["hill.xi0=-0.1", "mode=hill", "chart.grid=[10,10]"]
        );
    }

    #[test]
    fn layers_repeat_or_comma() {
        match parse(&["chart", "--layer", "xi_bar,forcing", "--layer", "amplitude"]).command {
            Some(Command::Chart { layer, .. }) => assert_eq!(
                layer,
                vec![LayerArg::XiBar, LayerArg::Forcing, LayerArg::Amplitude]
            ),
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn hill_flags_imply_hill_mode_unless_sleigh_is_explicit() {
        let mut s = Scenario::default();
        assert_eq!(s.mode, Mode::Sleigh);
        let f = EquationFlags {
            xi0: Some(0.1),
            ..EquationFlags::default()
        };
        f.apply(&mut s).unwrap();
        assert_eq!((s.mode, s.hill.xi0), (Mode::Hill, 0.1));
        let mut s = Scenario::default();
        let f = EquationFlags {
            mode: Some(ModeArg::Sleigh),
            xi0: Some(0.1),
            ..EquationFlags::default()
        };
        let e = f.apply(&mut s).unwrap_err().to_string();
        assert!(e.contains("--xi0") && e.contains("--mode hill"), "{e}");
        let mut s = Scenario::default();
        let f = EquationFlags {
            mode: Some(ModeArg::Hill),
            xi0: Some(0.1),
            ..EquationFlags::default()
        };
        f.apply(&mut s).unwrap();
        assert_eq!((s.mode, s.hill.xi0), (Mode::Hill, 0.1));
    }
}
