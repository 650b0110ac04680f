//! The interactive explorer: state / update / view, background workers.
//!
//! - [`state`]: everything the screen shows, as plain data ([`state::State`]).
//! - [`update`]: the pure transition `update(state, event) -> (state', commands)`.
//! - [`view`]: the deterministic drawing of a state into a ratatui frame, one module per pane.
//! - [`engine`]: the computations behind a small trait ([`engine::Engine`]) so tests can inject a
//!   synthetic one; [`engine::AnalysisEngine`] calls the analysis layer.
//! - [`worker`]: background jobs with generations and coalescing (newest wins), and the
//!   synchronous runner used by [`render_frame`].
//! - [`terminal`]: the interactive event loop, generic over a [`terminal::Frontend`] (the local
//!   terminal, or an SSH channel for `serve`); restores the terminal on every exit path.
//! - [`signals`]: SIGHUP, SIGINT, SIGQUIT, SIGTERM end the local explorer with the terminal
//!   restored and exit code 128 + signal.
//! - [`storage`]: where presets are listed and loaded from and saves go (local or served).
//! - [`backend`]: the ratatui backend that writes each frame's changed cells in few bytes.
//! - [`detect`]: colour depth, locale and terminal checks from the flags and the environment.

pub mod backend;
pub mod config;
pub mod detect;
pub mod engine;
pub mod field_help;
pub mod fields;
pub mod keymap;
pub mod layout;
pub mod signals;
pub mod state;
pub mod storage;
pub mod terminal;
pub mod update;
pub mod view;
pub mod worker;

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

/// Draw the frame the TUI would show for this state once all background work has finished:
/// `height` lines of exactly `width` columns, `\n`-separated (no trailing newline): plain text, or
/// ANSI-coloured (SGR codes, each line ending with a reset) when `opts.color` is on.
/// `cursor` is (delta, epsilon); `None` keeps the scenario's cursor. Nothing time-dependent is drawn.
pub fn render_frame(
    scenario: &Scenario,
    preset_name: &str,
    width: u16,
    height: u16,
    cursor: Option<(f64, f64)>,
    opts: &TuiOptions,
) -> anyhow::Result<String> {
    render_report(scenario, preset_name, width, height, cursor, opts).map(|r| r.0)
}

/// [`render_frame`], and the analysis errors the frame shows (a failed chart, curves, readout or
/// trajectory job, as `"chart: message"`; empty when every job succeeded).
pub fn render_report(
    scenario: &Scenario,
    preset_name: &str,
    width: u16,
    height: u16,
    cursor: Option<(f64, f64)>,
    opts: &TuiOptions,
) -> anyhow::Result<(String, Vec<String>)> {
    let engine = engine::AnalysisEngine;
    let s = worker::settled_state(&engine, scenario, preset_name, width, height, cursor)?;
    let mut errors = Vec::new();
    let mut note = |what: &str, e: Option<&String>| {
        if let Some(e) = e {
            errors.push(format!("{what}: {e}"));
        }
    };
    note(
        "chart",
        s.chart.value.as_ref().and_then(|r| r.as_ref().err()),
    );
    note(
        "curves",
        s.curves.value.as_ref().and_then(|r| r.as_ref().err()),
    );
    note(
        "readout",
        s.readout.value.as_ref().and_then(|r| r.as_ref().err()),
    );
    note(
        "trajectory",
        s.trajectory.value.as_ref().and_then(|r| r.as_ref().err()),
    );
    let frame = if opts.color.on() {
        worker::frame_ansi(&s, width, height, opts)
    } else {
        worker::frame_text(&s, width, height, opts)
    };
    Ok((frame, errors))
}
