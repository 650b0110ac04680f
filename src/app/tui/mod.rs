//! The interactive explorer: state / update / view, background workers.
//!
//! - [`state`]: everything the screen shows, as plain data ([`state::State`]).
//! - [`update`]: the pure transition `update(state, event) -> (state', commands)`.
//! - [`view`]: the deterministic drawing of a state into a ratatui frame, one module per pane.
//! - [`engine`]: the computations behind a small trait ([`engine::Engine`]) so tests can inject a
//!   synthetic one; [`engine::AnalysisEngine`] calls the analysis layer.
//! - [`jobs`]: what each command does (chart, curves, readout, trajectory, files), and the
//!   synchronous runner behind headless rendering (`app::render`).
//! - [`worker`]: background jobs with generations and coalescing (newest wins).
//! - [`terminal`]: the interactive event loop, generic over a [`terminal::Frontend`] (the local
//!   terminal, or an SSH channel for `serve`); restores the terminal on every exit path.
//! - [`screen`]: the escape sequences that enter and leave the explorer's screen.
//! - [`signals`]: SIGHUP, SIGINT, SIGQUIT, SIGTERM end the local explorer with the terminal
//!   restored and exit code 128 + signal.
//! - [`backend`]: the ratatui backend that writes each frame's changed cells in few bytes.
//! - [`detect`]: colour depth, locale and terminal checks from the flags and the environment.

pub mod backend;
pub mod config;
pub mod detect;
pub mod engine;
pub mod field_help;
pub mod fields;
pub mod jobs;
pub mod keymap;
pub mod layout;
pub mod screen;
pub mod signals;
pub mod state;
pub mod terminal;
pub mod update;
pub mod view;
pub mod worker;

pub use worker::WorkerOptions;

use crate::app::scenario::Scenario;
use std::str::FromStr;

/// How plots are drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Marker {
    /// Unicode braille patterns: 2 x 4 dots per cell (default).
    #[default]
    Braille,
    /// Unicode half blocks: 1 x 2 pixels per cell.
    HalfBlock,
    /// Printable ASCII only (one point per cell); borders are ASCII too.
    Ascii,
}

impl Marker {
    /// The command-line spelling: `braille`, `halfblock`, `ascii`.
    pub fn as_str(self) -> &'static str {
        match self {
            Marker::Braille => "braille",
            Marker::HalfBlock => "halfblock",
            Marker::Ascii => "ascii",
        }
    }
}

impl FromStr for Marker {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.to_ascii_lowercase().as_str() {
            "braille" => Ok(Marker::Braille),
            "halfblock" | "half-block" | "half_block" => Ok(Marker::HalfBlock),
            "ascii" => Ok(Marker::Ascii),
            other => Err(format!(
                "marker must be one of braille, halfblock, ascii (got {other:?})"
            )),
        }
    }
}

/// The colour theme: which colours the stability classes and the heat maps take.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ThemeName {
    /// Red / green classes and the viridis heat-map ramp.
    #[default]
    Default,
    /// Okabe and Ito's colour-blind-safe set for the classes (no red / green pair,
    /// [`crate::app::colormap::class_palette`]) and the cividis ramp for heat maps.
    OkabeIto,
}

impl ThemeName {
    /// The spellings a config file takes: `default`, `okabe-ito`.
    pub const NAMES: [&'static str; 2] = ["default", "okabe-ito"];

    /// The config-file spelling.
    pub fn as_str(self) -> &'static str {
        match self {
            ThemeName::Default => "default",
            ThemeName::OkabeIto => "okabe-ito",
        }
    }
}

impl FromStr for ThemeName {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.to_ascii_lowercase().as_str() {
            "default" => Ok(ThemeName::Default),
            "okabe-ito" | "okabe_ito" | "okabeito" => Ok(ThemeName::OkabeIto),
            other => Err(format!(
                "theme must be one of {} (got {other:?})",
                Self::NAMES.join(", ")
            )),
        }
    }
}

/// How many colours the terminal shows (what `--color` and the environment select).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, PartialOrd, Ord)]
pub enum ColorDepth {
    /// No colour: regions by shading density, layers by an ordered-dither ramp.
    None,
    /// The 16 ANSI colours (layers on a coarse 8-step map).
    Ansi16,
    /// The xterm 256-colour palette.
    Ansi256,
    /// 24-bit RGB.
    #[default]
    TrueColor,
}

impl ColorDepth {
    /// True when any colour is drawn.
    pub fn on(self) -> bool {
        self != ColorDepth::None
    }
}

/// Display options of the TUI (and of `render`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TuiOptions {
    /// Plot marker.
    pub marker: Marker,
    /// Colour depth (`ColorDepth::None` for `--color never`, `--no-color` or `NO_COLOR`).
    pub color: ColorDepth,
    /// Capture the mouse (click on the chart places the cursor).
    pub mouse: bool,
}

impl Default for TuiOptions {
    fn default() -> Self {
        Self {
            marker: Marker::Braille,
            color: ColorDepth::TrueColor,
            mouse: true,
        }
    }
}

impl TuiOptions {
    /// Plain options: no colour, no mouse (snapshots, `render`).
    pub fn plain(marker: Marker) -> Self {
        Self {
            marker,
            color: ColorDepth::None,
            mouse: false,
        }
    }
}

/// Run the interactive explorer on `scenario` until the user quits.
/// The terminal is restored on every exit path, including a panic.
pub fn run(scenario: Scenario, preset_name: String, opts: TuiOptions) -> anyhow::Result<()> {
    terminal::run(scenario, preset_name, opts)
}

/// [`run`] with the configuration file's theme and step sizes, its problems (located one-line
/// messages) shown in the status line and kept in the message log.
pub fn run_configured(
    scenario: Scenario,
    preset_name: String,
    opts: TuiOptions,
    settings: config::Settings,
    problems: Vec<String>,
) -> anyhow::Result<()> {
    terminal::run_with(
        std::sync::Arc::new(engine::AnalysisEngine),
        scenario,
        preset_name,
        opts,
        vec![update::Event::Configure { settings, problems }],
    )
}
