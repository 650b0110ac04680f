//! The pure transition function: `update(state, event) -> (state', commands)`.
//! No I/O, no clocks, no threads: commands ask the runtime ([`super::worker`]) to do work, and
//! its results come back as events carrying the generation they were made for; a result with a
//! stale generation is dropped.
//!
//! - this module: the events and commands, the dispatch of a key, the status messages;
//! - [`results`]: what finished background work (and the runtime's notes) does to the state;
//! - [`main_keys`]: the main screen's actions (Parameters and chart keys, marks, export);
//! - [`chart`]: the cursor and the window on the chart (steps, mouse, zoom, pan);
//! - [`prompts`]: keys for an open overlay (help, message log, save and confirm prompts);
//! - [`picker`]: the preset picker's keys and its built-in entries;
//! - [`edit`]: applying a change to the scenario and recomputing what depends on it;
//! - [`history`]: undo and redo.

mod chart;
mod edit;
mod history;
mod main_keys;
mod picker;
mod prompts;
mod results;

pub use chart::nice_step;
pub use picker::builtin_entries;

use chart::*;
use edit::*;
use history::*;
use main_keys::*;
use picker::*;
use prompts::*;

use super::engine::{ChartData, CurveSample, Readout, SweepKey, TrajectoryData, curves_key};
use super::fields::{self, FieldId};
use super::keymap::{Action, Section, lookup};
use super::layout;
use super::state::{
    AfterSave, Find, Focus, MAX_UNDO, Message, Overlay, Pending, Picker, PresetEntry, State, Step,
    TrajView,
};
use crate::app::axes::Axis;
use crate::app::scenario::{Bookmark, Mode, Scenario, TrajectoryModel};
use crossterm::event::{
    KeyCode, KeyEvent, KeyEventKind, KeyModifiers, MouseButton, MouseEvent, MouseEventKind,
};

/// An input to [`update`].
// A loaded scenario (with its print title and caption) makes the largest variant ~550 bytes;
// events are moved a few times per key press or finished job, so boxing would buy nothing.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, PartialEq)]
pub enum Event {
    /// A key press.
    Key(KeyEvent),
    /// A mouse event.
    Mouse(MouseEvent),
    /// The terminal was resized to (columns, rows).
    Resize(u16, u16),
    /// A chart pass finished (`coarse` for the first, reduced pass).
    ChartDone {
        /// Generation the job was made for.
        generation: u64,
        /// True for the coarse pass.
        coarse: bool,
        /// The chart or an error message.
        result: Result<ChartData, String>,
        /// Compute time, ms (shown only interactively).
        ms: f64,
    },
    /// Chart progress.
    ChartProgress {
        /// Generation.
        generation: u64,
        /// Points done.
        done: usize,
        /// Points total.
        total: usize,
        /// True during the coarse pass.
        coarse: bool,
    },
    /// Transition curves finished (`partial`: the low tongues only, more to come).
    CurvesDone {
        /// Generation.
        generation: u64,
        /// The curves or an error.
        result: Result<Vec<CurveSample>, String>,
        /// True for the first stage (tongues n <= 2) of a staged computation.
        partial: bool,
    },
    /// The readout at the cursor finished.
    ReadoutDone {
        /// Generation.
        generation: u64,
        /// The readout or an error.
        result: Result<Readout, String>,
        /// Compute time, ms.
        ms: f64,
    },
    /// The trajectories at the cursor finished.
    TrajectoryDone {
        /// Generation.
        generation: u64,
        /// The trajectories or an error.
        result: Result<TrajectoryData, String>,
        /// Compute time, ms.
        ms: f64,
    },
    /// The full list of presets (built-ins and user files with their descriptions) for an
    /// open picker; ignored when the picker is closed.
    PresetList(Vec<PresetEntry>),
    /// The status message with this id has been shown long enough.
    MessageExpired(u64),
    /// Export finished: the paths written, or an error.
    Exported(Result<Vec<String>, String>),
    /// Export refused: these targets exist (ask before overwriting).
    ExportExists(Vec<String>),
    /// The terminal came back from a suspend (Ctrl-Z, then `fg`): redraw everything.
    Resumed,
    /// This terminal cannot suspend (a remote session).
    SuspendRefused,
    /// The terminal went away or the session is being closed (SSH disconnect, idle timeout,
    /// server shutdown): quit.
    Hangup,
    /// A preset was loaded (name, scenario) or failed (message naming file, line, field).
    PresetLoaded(Result<(String, Scenario), String>),
    /// Save finished: Ok(path) or an error.
    Saved(Result<String, String>),
    /// Save refused: the file exists (ask before overwriting).
    SaveExists(String),
    /// A note from the frontend for the status line (a served session's terminal is larger
    /// than the server draws).
    Notice(String),
    /// The configuration file's theme and step sizes, and its problems (located one-line
    /// messages, shown as errors and kept in the message log).
    Configure {
        /// Theme and step sizes.
        settings: super::config::Settings,
        /// What was wrong with the file (the keys involved kept their defaults).
        problems: Vec<String>,
    },
}

/// Work for the runtime.
#[derive(Debug, Clone, PartialEq)]
pub enum Command {
    /// Compute the chart for `scenario` (coarse pass first when `progressive`).
    Chart {
        /// Generation.
        generation: u64,
        /// Scenario.
        scenario: Scenario,
        /// Coarse pass first.
        progressive: bool,
    },
    /// Compute the transition curves.
    Curves {
        /// Generation.
        generation: u64,
        /// Scenario.
        scenario: Scenario,
    },
    /// Compute the readout at the point.
    Readout {
        /// Generation.
        generation: u64,
        /// Scenario.
        scenario: Scenario,
        /// delta.
        delta: f64,
        /// epsilon.
        epsilon: f64,
    },
    /// Compute the trajectories at the point.
    Trajectory {
        /// Generation.
        generation: u64,
        /// Scenario.
        scenario: Scenario,
        /// delta.
        delta: f64,
        /// epsilon.
        epsilon: f64,
    },
    /// List presets (built-ins and user files) for the open picker.
    ListPresets,
    /// Load a preset by name or path.
    LoadPreset(String),
    /// Save the scenario to a path (atomic; `force` overwrites).
    Save {
        /// Scenario.
        scenario: Scenario,
        /// Path typed by the user.
        path: String,
        /// Overwrite an existing file.
        force: bool,
    },
    /// Write the chart and the trajectories as CSV (atomic; `force` overwrites).
    Export(Box<ExportRequest>),
    /// Clear message `id` after [`super::state::MESSAGE_SECONDS`] (ignored by `run_sync`).
    ExpireMessage(u64),
    /// Suspend the process (terminal restored; `Event::Resumed` after `fg`).
    Suspend,
    /// Leave the TUI.
    Quit,
}

/// What `e` exports: the chart on screen (CSV, and its figure as SVG) and the trajectories at
/// the cursor, to files named after the preset in the working directory.
#[derive(Debug, Clone, PartialEq)]
pub struct ExportRequest {
    /// File name stem (the preset name, path separators replaced).
    pub stem: String,
    /// The scenario (which layer the chart CSV adds).
    pub scenario: Scenario,
    /// The chart shown.
    pub chart: ChartData,
    /// The trajectories shown, with their models.
    pub trajectory: TrajectoryData,
    /// The transition curves shown (None when not drawn or not computed).
    pub curves: Option<Vec<CurveSample>>,
    /// The cursor on the chart's axes.
    pub cursor: (f64, f64),
    /// Overwrite existing files.
    pub force: bool,
}

/// Commands that (re)compute everything for the current state; bumps both generations.
pub fn start(mut s: State) -> (State, Vec<Command>) {
    let mut cmds = Vec::new();
    recompute_chart(&mut s, &mut cmds);
    recompute_point(&mut s, &mut cmds);
    (s, cmds)
}

fn say(s: &mut State, text: String, error: bool) {
    s.message_seq += 1;
    let m = Message {
        text,
        error,
        id: s.message_seq,
    };
    s.log.push(m.clone());
    if s.log.len() > super::state::MAX_LOG {
        s.log.remove(0);
    }
    s.message = Some(m);
}

/// Columns the status line gives the preset name, mode and chart status before a message
/// (an estimate for deciding when an error needs the log popup).
const STATUS_HEAD: usize = 40;

fn info(s: &mut State, text: impl Into<String>) {
    say(s, text.into(), false);
}

fn error(s: &mut State, text: impl Into<String>) {
    say(s, text.into(), true);
}

/// The pure transition.
pub fn update(s: State, ev: Event) -> (State, Vec<Command>) {
    let shown = s.message.as_ref().map(|m| m.id);
    let (mut s, mut cmds) = transition(s, ev);
    // Keep the Parameters list scrolled minimally around the selection for this layout.
    if let Some(p) = layout::panes(s.size.0, s.size.1, s.focus == Focus::Params)
        && p.params.width > 0
    {
        s.params_first = super::view::params::first_line(&s, p.params);
    }
    // A new message clears itself after a while.
    if let Some(m) = &s.message
        && Some(m.id) != shown
    {
        cmds.push(Command::ExpireMessage(m.id));
    }
    (s, cmds)
}

fn transition(mut s: State, ev: Event) -> (State, Vec<Command>) {
    let mut cmds = Vec::new();
    match ev {
        Event::Key(k) => {
            if k.kind != KeyEventKind::Release {
                key(&mut s, k, &mut cmds);
            }
        }
        Event::Mouse(m) => mouse(&mut s, m, &mut cmds),
        Event::Resize(w, h) => s.size = (w, h),
        result => return results::finished(s, result),
    }
    (s, cmds)
}

/// Apply a typing key to a text: printable characters append; Backspace and Ctrl-U edit
/// (through the key map); other control combinations are ignored. Returns the action taken
/// by the key map, if any (Enter / Esc are the caller's).
fn type_into(text: &mut String, k: &KeyEvent, section: Section) -> Option<Action> {
    match lookup(section, k) {
        Some(Action::DeleteChar) => {
            text.pop();
            None
        }
        Some(Action::ClearText) => {
            text.clear();
            None
        }
        Some(a) => Some(a),
        None => {
            let chord = k.modifiers.contains(KeyModifiers::CONTROL)
                || k.modifiers.contains(KeyModifiers::ALT);
            if let KeyCode::Char(c) = k.code
                && !chord
                && !c.is_control()
            {
                text.push(c);
            }
            None
        }
    }
}

fn quit(s: &mut State, cmds: &mut Vec<Command>) {
    s.quit = true;
    cmds.push(Command::Quit);
}

fn key(s: &mut State, k: KeyEvent, cmds: &mut Vec<Command>) {
    if lookup(Section::Main, &k) == Some(Action::QuitNow)
        && k.modifiers.contains(KeyModifiers::CONTROL)
    {
        return quit(s, cmds); // Ctrl-C, everywhere
    }
    // Any key clears the status message; the key may set a new one.
    s.message = None;
    if overlay_key(s, &k, cmds) {
        return;
    }
    if s.find.is_some() {
        return find_key(s, &k);
    }
    // Typing a value.
    if let Some(text) = &mut s.edit {
        match type_into(text, &k, Section::Typing) {
            Some(Action::Cancel) => {
                s.edit = None;
                info(s, "edit cancelled");
            }
            Some(Action::Accept) => {
                let text = s.edit.take().unwrap_or_default();
                let id = s.selected_field();
                match fields::set_text(&s.scenario, id, &text) {
                    Ok(next) => {
                        if !apply(s, id, next, cmds) {
                            s.edit = Some(text);
                        }
                    }
                    Err(e) => {
                        error(s, e);
                        s.edit = Some(text);
                    }
                }
            }
            _ => {}
        }
        return;
    }
    // Alt chords are unbound: a fast Esc followed by a key sequence (Esc then an arrow, over a
    // slow link or from tmux) reaches us as Alt+'[' etc., which must not pan or quit.
    if k.modifiers.contains(KeyModifiers::ALT) {
        s.pending = None;
        return;
    }
    if let Some(p) = s.pending.take() {
        return mark_key(s, p, &k, cmds);
    }
    let Some(action) = lookup(Section::Main, &k) else {
        return;
    };
    main_action(s, action, cmds);
}
