//! The pure transition function: `update(state, event) -> (state', commands)`.
//! No I/O, no clocks, no threads: commands ask the runtime ([`super::worker`]) to do work, and
//! its results come back as events carrying the generation they were made for; a result with a
//! stale generation is dropped.

use super::engine::{ChartData, CurveSample, Readout, SweepKey, TrajectoryData, curves_key};
use super::fields::{self, FieldId};
use super::keymap::{Action, Section, lookup};
use super::layout;
use super::state::{
    AfterSave, Focus, MAX_UNDO, Message, Overlay, Pending, Picker, PresetEntry, State, Step,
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

/// Show the chart the scenario needs: from a finished sweep that has its columns (switching
/// among `full`, `roll` and `agreement`, or to a layer whose columns a sweep has, computes
/// nothing), else from the running sweep when it has them, else from a new sweep (a new chart
/// generation: older results are dropped). The curves likewise, when what they depend on
/// changed.
fn recompute_chart(s: &mut State, cmds: &mut Vec<Command>) {
    use super::engine::SweepKey;
    let sc = &s.scenario;
    s.sweeps.retain(|c| c.key.still_valid(sc));
    if let Some(i) = s.sweeps.iter().position(|c| c.key.serves(sc)) {
        let c = s.sweeps.remove(i);
        let n = c.chart.points.len();
        s.chart.value = Some(Ok(c.chart.clone()));
        s.chart.pending = false;
        s.progress = super::state::ChartProgress {
            done: n,
            total: n,
            coarse: false,
        };
        s.sweeps.insert(0, c);
    } else if s.chart_job.as_ref().is_some_and(|k| k.serves(sc)) {
        s.chart.pending = true;
    } else {
        let key = SweepKey::of(sc);
        s.chart_gen += 1;
        s.chart.pending = true;
        let grid = s.scenario.chart.grid;
        let coarse = s
            .progressive
            .then(|| super::engine::coarse_grid(grid))
            .flatten();
        s.progress = super::state::ChartProgress {
            done: 0,
            total: coarse.unwrap_or(grid).iter().product(),
            coarse: coarse.is_some(),
        };
        cmds.push(Command::Chart {
            generation: s.chart_gen,
            scenario: s.scenario.clone(),
            progressive: s.progressive,
        });
        s.chart_job = Some(key);
    }
    if s.scenario
        .chart
        .overlays
        .contains(&crate::app::scenario::Overlay::Curves)
    {
        let key = super::engine::curves_key(&s.scenario);
        if s.curves_for.as_ref() != Some(&key) {
            s.curves_gen += 1;
            s.curves.pending = true;
            s.curves_for = Some(key);
            cmds.push(Command::Curves {
                generation: s.curves_gen,
                scenario: s.scenario.clone(),
            });
        }
    } else {
        s.curves = Default::default();
        s.curves_for = None;
    }
}

/// The status message of a full-model sweep just started: what it computes (the chart status
/// beside it says how long it is expected to take, [`State::full_sweep_left`]).
fn announce_full_sweep(s: &mut State) {
    if s.full_sweep_left().is_none() {
        return;
    }
    let [nd, ne] = s.scenario.chart.grid;
    info(
        s,
        format!("full-model sweep at {nd}x{ne}: orbit, roll and agreement"),
    );
}

fn recompute_point(s: &mut State, cmds: &mut Vec<Command>) {
    s.point_gen += 1;
    s.readout.pending = true;
    s.trajectory.pending = true;
    let (delta, epsilon) = s.cursor;
    cmds.push(Command::Readout {
        generation: s.point_gen,
        scenario: s.scenario.clone(),
        delta,
        epsilon,
    });
    cmds.push(Command::Trajectory {
        generation: s.point_gen,
        scenario: s.scenario.clone(),
        delta,
        epsilon,
    });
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
        Event::ChartDone {
            generation,
            coarse,
            result,
            ms,
        } => {
            if generation == s.chart_gen {
                let full = s.chart_job.as_ref().is_some_and(|k| k.layers.full);
                if let Ok(c) = &result
                    && full
                    && ms > 0.0
                    && !c.points.is_empty()
                {
                    s.full_point_ms = Some(ms / c.points.len() as f64);
                }
                if !coarse && let Some(key) = s.chart_job.take() {
                    // A finished sweep is kept while the scenario still matches it.
                    if let Ok(c) = &result
                        && key.still_valid(&s.scenario)
                    {
                        let layers = key.layers;
                        s.sweeps
                            .retain(|e| !super::engine::has_all(layers, e.key.layers));
                        s.sweeps.insert(
                            0,
                            super::state::CachedSweep {
                                key,
                                chart: c.clone(),
                            },
                        );
                        s.sweeps.truncate(super::state::MAX_SWEEPS);
                    }
                }
                // Drawn when the chart on screen waits for this sweep.
                if s.chart.pending {
                    s.chart.value = Some(result);
                    s.chart.pending = coarse;
                    s.progress.coarse = coarse;
                    if coarse {
                        s.progress.done = 0;
                        let [nd, ne] = s.scenario.chart.grid;
                        s.progress.total = nd * ne;
                    } else {
                        s.progress.done = s.progress.total;
                        s.timings.chart_ms = Some(ms);
                    }
                }
            }
        }
        Event::ChartProgress {
            generation,
            done,
            total,
            coarse,
        } => {
            if generation == s.chart_gen && s.chart_job.is_some() {
                s.progress.done = done;
                s.progress.total = total;
                s.progress.coarse = coarse;
            }
        }
        Event::CurvesDone {
            generation,
            result,
            partial,
        } => {
            if generation == s.curves_gen {
                s.curves.value = Some(result);
                s.curves.pending = partial;
            }
        }
        Event::ReadoutDone {
            generation,
            result,
            ms,
        } => {
            if generation == s.point_gen {
                s.readout.value = Some(result);
                s.readout.pending = false;
                s.timings.readout_ms = Some(ms);
            }
        }
        Event::TrajectoryDone {
            generation,
            result,
            ms,
        } => {
            if generation == s.point_gen {
                s.trajectory.value = Some(result);
                s.trajectory.pending = false;
                s.timings.trajectory_ms = Some(ms);
            }
        }
        Event::PresetList(entries) => {
            if let Overlay::Picker(p) = &mut s.overlay {
                let keep = p.selected_entry().map(|e| e.name.clone());
                p.entries = entries;
                if !keep.is_some_and(|n| p.select_name(&n)) {
                    p.selected = 0;
                }
            }
        }
        Event::PresetLoaded(Ok((name, scenario))) => {
            let size = s.size;
            let (interactive, progressive) = (s.interactive, s.progressive);
            let (cg, pg, timings, seq) = (s.chart_gen, s.point_gen, s.timings, s.message_seq);
            let mut n = State::new(scenario, &name, size);
            n.preset_source = s.loading.take().unwrap_or(name.clone());
            // A load is an undoable step: undo returns to the scenario as it was.
            n.history = std::mem::take(&mut s.history);
            n.history.redo.clear();
            push_undo(
                &mut n,
                Step {
                    scenario: s.scenario.clone(),
                    origin: Some(Box::new(s.origin())),
                },
            );
            n.interactive = interactive;
            n.progressive = progressive;
            n.chart_gen = cg;
            n.curves_gen = s.curves_gen;
            n.full_point_ms = s.full_point_ms;
            n.point_gen = pg;
            n.timings = timings;
            n.message_seq = seq;
            n.log = std::mem::take(&mut s.log);
            // Keep the old pictures visible (marked stale) until the new ones arrive.
            n.chart.value = s.chart.value.take();
            n.curves.value = s.curves.value.take();
            n.readout.value = s.readout.value.take();
            n.trajectory.value = s.trajectory.value.take();
            info(&mut n, format!("loaded preset {name}"));
            let (n, c) = start(n);
            return (n, c);
        }
        Event::PresetLoaded(Err(e)) => {
            s.loading = None;
            // A load error too long for the status line (a preset parse error) opens the log
            // at its end; any key closes it.
            let room = (s.size.0 as usize).saturating_sub(STATUS_HEAD);
            if e.chars().count() + 2 > room && s.overlay == Overlay::None {
                s.overlay = Overlay::Messages { first: usize::MAX };
            }
            error(&mut s, e)
        }
        Event::Saved(Ok(path)) => {
            s.overlay = Overlay::None;
            if let Some(saved) = s.saving.take() {
                s.saved = saved;
            }
            info(&mut s, format!("saved {path}"));
            match s.after_save.take() {
                Some(AfterSave::Quit) => quit(&mut s, &mut cmds),
                Some(AfterSave::Load(name)) => load(&mut s, name, &mut cmds),
                None => {}
            }
        }
        Event::Saved(Err(e)) => {
            s.overlay = Overlay::None;
            s.saving = None;
            let then = match s.after_save.take() {
                Some(AfterSave::Quit) => " (not quitting)",
                Some(AfterSave::Load(_)) => " (preset not loaded)",
                None => "",
            };
            error(&mut s, format!("{e}{then}"));
        }
        Event::SaveExists(path) => s.overlay = Overlay::ConfirmOverwrite { path },
        Event::MessageExpired(id) => {
            if s.message.as_ref().is_some_and(|m| m.id == id) {
                s.message = None;
            }
        }
        Event::Exported(Ok(paths)) => {
            s.overlay = Overlay::None;
            info(&mut s, format!("exported {}", paths.join(", ")));
        }
        Event::Exported(Err(e)) => {
            s.overlay = Overlay::None;
            error(&mut s, format!("export failed: {e}"));
        }
        Event::ExportExists(paths) => s.overlay = Overlay::ConfirmExport { paths },
        Event::Resumed => info(&mut s, "resumed"),
        Event::SuspendRefused => error(&mut s, "Ctrl-Z: this terminal cannot suspend"),
        Event::Notice(text) => info(&mut s, text),
        Event::Hangup => {
            s.quit = true;
            cmds.push(Command::Quit);
        }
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

/// Keys for an open overlay; false when none is open.
fn overlay_key(s: &mut State, k: &KeyEvent, cmds: &mut Vec<Command>) -> bool {
    match &mut s.overlay {
        Overlay::None => return false,
        Overlay::Messages { first } => match lookup(Section::Help, k) {
            Some(Action::Scroll(n)) => {
                let last = s.log.len().saturating_sub(1);
                *first = (*first)
                    .min(last)
                    .saturating_add_signed(n as isize)
                    .min(last)
            }
            _ => s.overlay = Overlay::None,
        },
        Overlay::Help { first } => match lookup(Section::Help, k) {
            Some(Action::Scroll(n)) => *first = first.saturating_add_signed(n as isize),
            _ => {
                s.overlay = Overlay::None;
                if lookup(Section::Main, k) == Some(Action::Quit) {
                    request_quit(s, cmds);
                }
            }
        },
        Overlay::Picker(p) => match picker_key(p, k) {
            PickerOutcome::Stay => {}
            PickerOutcome::Close => s.overlay = Overlay::None,
            PickerOutcome::Load(name) => {
                if s.modified() {
                    s.overlay = Overlay::ConfirmLoad { name };
                } else {
                    s.overlay = Overlay::None;
                    load(s, name, cmds);
                }
            }
        },
        Overlay::SavePrompt { text } => match type_into(text, k, Section::Typing) {
            Some(Action::Cancel) => {
                s.overlay = Overlay::None;
                if s.after_save.take().is_some() {
                    info(s, "save cancelled: edits kept");
                }
            }
            Some(Action::Accept) => {
                let path = text.trim().to_string();
                if path.is_empty() {
                    s.overlay = Overlay::None;
                    s.after_save = None;
                    error(s, "save cancelled: empty file name");
                } else {
                    s.saving = Some(s.scenario.clone());
                    cmds.push(Command::Save {
                        scenario: s.scenario.clone(),
                        path,
                        force: false,
                    });
                }
            }
            _ => {}
        },
        Overlay::ConfirmOverwrite { path } => {
            if matches!(k.code, KeyCode::Char('y' | 'Y')) {
                let path = path.clone();
                s.saving = Some(s.scenario.clone());
                cmds.push(Command::Save {
                    scenario: s.scenario.clone(),
                    path,
                    force: true,
                });
            } else {
                s.saving = None;
                s.after_save = None;
                info(s, "not overwritten");
            }
            s.overlay = Overlay::None;
        }
        Overlay::ConfirmQuit => {
            s.overlay = Overlay::None;
            match k.code {
                KeyCode::Char('y' | 'Y' | 'q' | 'Q') => quit(s, cmds),
                KeyCode::Char('s') => save_then(s, AfterSave::Quit),
                _ => info(s, "not quitting (Q quits at once)"),
            }
        }
        Overlay::ConfirmLoad { name } => {
            let name = name.clone();
            s.overlay = Overlay::None;
            match k.code {
                KeyCode::Char('y' | 'Y') => load(s, name, cmds),
                KeyCode::Char('s') => save_then(s, AfterSave::Load(name)),
                _ => info(s, format!("{name} not loaded: edits kept")),
            }
        }
        Overlay::ConfirmExport { .. } => {
            s.overlay = Overlay::None;
            if matches!(k.code, KeyCode::Char('y' | 'Y')) {
                export(s, true, cmds);
            } else {
                info(s, "export: nothing overwritten");
            }
        }
    }
    true
}

/// What a key in the picker leads to.
enum PickerOutcome {
    /// The picker stays open.
    Stay,
    /// The picker closes.
    Close,
    /// Load this preset (the caller asks first when there are unsaved edits).
    Load(String),
}

/// Ask the runtime to load preset `name` (replacing the scenario; an undoable step).
fn load(s: &mut State, name: String, cmds: &mut Vec<Command>) {
    s.loading = Some(name.clone());
    cmds.push(Command::LoadPreset(name));
}

/// Open the save prompt; `then` follows a successful save.
fn save_then(s: &mut State, then: AfterSave) {
    s.after_save = Some(then);
    s.overlay = Overlay::SavePrompt {
        text: format!("{}-copy.toml", file_stem(&s.preset_name)),
    };
}

/// A key in the picker.
fn picker_key(p: &mut Picker, k: &KeyEvent) -> PickerOutcome {
    let listed = if p.list_keys {
        lookup(Section::PickerList, k)
    } else {
        None
    };
    let action = match listed.or_else(|| lookup(Section::Picker, k)) {
        Some(a) => Some(a),
        None if p.list_keys => None,
        None => {
            let before = p.filter.clone();
            type_into(&mut p.filter, k, Section::Picker);
            if p.filter != before {
                p.selected = 0;
            }
            None
        }
    };
    let n = p.matches().len();
    match action {
        Some(Action::Scroll(d)) => {
            let last = n.saturating_sub(1);
            p.selected = match d {
                i16::MIN => 0,
                i16::MAX => last,
                d => p.selected.saturating_add_signed(d as isize).min(last),
            };
        }
        Some(Action::DeleteChar) => {
            p.filter.pop();
            p.selected = 0;
        }
        Some(Action::ClearText) => {
            p.filter.clear();
            p.selected = 0;
        }
        Some(Action::ListKeys) => p.list_keys = !p.list_keys,
        Some(Action::Load) => {
            if let Some(e) = p.selected_entry() {
                return PickerOutcome::Load(e.name.clone());
            }
        }
        Some(Action::Close) => return PickerOutcome::Close,
        _ => {}
    }
    PickerOutcome::Stay
}

/// The letter after `m` (set a mark at the cursor) or `'` (jump to it).
fn mark_key(s: &mut State, p: Pending, k: &KeyEvent, cmds: &mut Vec<Command>) {
    let KeyCode::Char(c) = k.code else {
        return info(s, "mark cancelled");
    };
    if !c.is_ascii_alphabetic() || k.modifiers.contains(KeyModifiers::CONTROL) {
        return info(s, "mark cancelled (marks are letters)");
    }
    let name = c.to_string();
    if !s.default_axes() {
        return error(
            s,
            "marks are (delta, epsilon) points: use them on the delta and epsilon axes",
        );
    }
    match p {
        Pending::Mark => {
            let (delta, epsilon) = s.cursor;
            let mark = Bookmark {
                name: name.clone(),
                delta,
                epsilon,
            };
            let marks = &mut s.scenario.bookmarks;
            match marks.iter_mut().find(|b| b.name == name) {
                Some(b) => *b = mark,
                None => marks.push(mark),
            }
            info(
                s,
                format!(
                    "mark {name} at ({}, {})",
                    fields::num(delta),
                    fields::num(epsilon)
                ),
            );
        }
        Pending::Jump => {
            let marks = &s.scenario.bookmarks;
            let Some(b) = marks.iter().find(|b| b.name == name).cloned() else {
                let have: Vec<&str> = marks.iter().map(|b| b.name.as_str()).collect();
                let msg = if have.is_empty() {
                    format!("no mark {name} (m + letter sets one)")
                } else {
                    format!("no mark {name} (marks: {})", have.join(" "))
                };
                return error(s, msg);
            };
            // Bring the window to the mark when it lies outside.
            let [d0, d1] = s.scenario.chart.delta;
            let [e0, e1] = s.scenario.chart.epsilon;
            if !(d0..=d1).contains(&b.delta) || !(e0..=e1).contains(&b.epsilon) {
                let mut next = s.scenario.clone();
                let (wd, we) = (d1 - d0, e1 - e0);
                next.chart.delta = [b.delta - wd / 2.0, b.delta + wd / 2.0];
                next.chart.epsilon = [b.epsilon - we / 2.0, b.epsilon + we / 2.0];
                clamp_window(&mut next);
                apply(s, FieldId::DeltaMin, next, cmds);
            }
            move_cursor(s, (b.delta, b.epsilon), cmds);
            info(s, format!("at mark {name}"));
        }
    }
}

fn request_quit(s: &mut State, cmds: &mut Vec<Command>) {
    if s.modified() {
        s.overlay = Overlay::ConfirmQuit;
    } else {
        quit(s, cmds);
    }
}

/// The built-in presets (known without I/O), for the picker to open at once.
pub fn builtin_entries() -> Vec<PresetEntry> {
    static LIST: std::sync::OnceLock<Vec<PresetEntry>> = std::sync::OnceLock::new();
    LIST.get_or_init(|| {
        crate::app::preset::builtin()
            .into_iter()
            .map(|p| PresetEntry {
                name: p.name,
                description: p.description,
            })
            .collect()
    })
    .clone()
}

fn main_action(s: &mut State, action: Action, cmds: &mut Vec<Command>) {
    match action {
        Action::Help => s.overlay = Overlay::Help { first: 0 },
        Action::Messages => s.overlay = Overlay::Messages { first: usize::MAX },
        Action::Quit => request_quit(s, cmds),
        Action::QuitNow => quit(s, cmds),
        Action::Focus => {
            s.focus = match s.focus {
                Focus::Chart => Focus::Params,
                Focus::Params => Focus::Chart,
            }
        }
        Action::Move(dx, dy) | Action::Fine(dx, dy) => {
            let fine = matches!(action, Action::Fine(..));
            match s.focus {
                Focus::Chart => chart_step(s, dx, dy, fine, cmds),
                Focus::Params => params_step(s, dx, dy, fine, cmds),
            }
        }
        Action::Edit if s.focus == Focus::Params => {
            s.edit = Some(fields::display(&s.scenario, s.selected_field()));
        }
        Action::Zoom(zoom_in) => {
            let c = s.cursor;
            zoom(s, if zoom_in { 0.5 } else { 2.0 }, c, cmds)
        }
        Action::Pan(dx, dy) => pan(s, 0.25 * dx as f64, 0.25 * dy as f64, cmds),
        Action::Reset => {
            let next = s.base_window.apply(&s.scenario);
            if next != s.scenario {
                apply(s, FieldId::DeltaMin, next, cmds);
            }
        }
        Action::CycleLayer(dir) => {
            // Cycle the chart layer without going through Parameters.
            let mut next = s.scenario.clone();
            next.chart.layer = fields::cycle_layer(next.chart.layer, dir as i32);
            apply(s, FieldId::Layer, next, cmds);
        }
        Action::Toggle(n) => {
            let m = match n {
                1 => TrajectoryModel::Homogeneous,
                2 => TrajectoryModel::Forced,
                _ => TrajectoryModel::Nonlinear,
            };
            let models = &mut s.scenario.trajectory.models;
            if let Some(i) = models.iter().position(|x| *x == m) {
                models.remove(i);
            } else {
                models.push(m);
            }
        }
        Action::PhaseView => {
            s.traj_view = match s.traj_view {
                TrajView::Time => TrajView::Phase,
                _ => TrajView::Time,
            };
            s.scenario.trajectory.view = s.traj_view;
        }
        Action::Figure8 => {
            if s.scenario.mode == Mode::Sleigh {
                s.traj_view = match s.traj_view {
                    TrajView::Figure8 => TrajView::Time,
                    _ => TrajView::Figure8,
                };
                s.scenario.trajectory.view = s.traj_view;
            } else {
                error(s, "the (u, thetadot) figure-8 needs sleigh mode");
            }
        }
        Action::Picker => {
            let mut p = Picker {
                entries: builtin_entries(),
                ..Picker::default()
            };
            p.select_name(&s.preset_source);
            s.overlay = Overlay::Picker(p);
            cmds.push(Command::ListPresets);
        }
        Action::Save | Action::Export if s.save_refusal.is_some() => {
            let why = s.save_refusal.clone().unwrap_or_default();
            error(s, why);
        }
        Action::Save => {
            s.after_save = None;
            s.overlay = Overlay::SavePrompt {
                text: format!("{}-copy.toml", file_stem(&s.preset_name)),
            };
        }
        Action::Export => export(s, false, cmds),
        Action::Undo => undo(s, cmds),
        Action::Redo => redo(s, cmds),
        Action::Mark => {
            s.pending = Some(Pending::Mark);
            info(s, "mark: press a letter");
        }
        Action::Jump => {
            s.pending = Some(Pending::Jump);
            let have: Vec<&str> = s
                .scenario
                .bookmarks
                .iter()
                .map(|b| b.name.as_str())
                .collect();
            let msg = if have.is_empty() {
                "jump to mark: press a letter (none set yet: m + letter)".to_string()
            } else {
                format!("jump to mark: press a letter ({})", have.join(" "))
            };
            info(s, msg);
        }
        Action::Suspend => cmds.push(Command::Suspend),
        Action::Dismiss => s.message = None,
        _ => {}
    }
}

/// A preset name as a file name stem.
fn file_stem(name: &str) -> String {
    name.replace(['/', '\\'], "_")
}

fn export(s: &mut State, force: bool, cmds: &mut Vec<Command>) {
    let (Some(chart), Some(trajectory)) = (s.chart.ok(), s.trajectory.ok()) else {
        return error(s, "export: nothing computed here yet");
    };
    if s.chart.pending || s.trajectory.pending {
        return error(s, "export: wait until the chart and trajectory are done");
    }
    cmds.push(Command::Export(Box::new(ExportRequest {
        stem: file_stem(&s.preset_name),
        scenario: s.scenario.clone(),
        chart: chart.clone(),
        trajectory: trajectory.clone(),
        curves: s
            .scenario
            .chart
            .overlays
            .contains(&crate::app::scenario::Overlay::Curves)
            .then(|| s.curves.ok().cloned())
            .flatten(),
        cursor: s.cursor,
        force,
    })));
}

/// The scenario `prev` with the display state of `cur` (cursor, roll view, models, marks):
/// undo and redo restore parameters only.
fn with_display_of(mut prev: Scenario, cur: &Scenario) -> Scenario {
    prev.cursor = cur.cursor;
    prev.trajectory.view = cur.trajectory.view;
    prev.trajectory.models = cur.trajectory.models.clone();
    prev.bookmarks = cur.bookmarks.clone();
    prev
}

/// Go to `step` (undo or redo); returns the step that leaves (for the other stack). A load
/// step restores the whole scenario (cursor and marks too) and where it came from.
fn go_to(s: &mut State, step: Step, cmds: &mut Vec<Command>) -> Step {
    let cur = s.scenario.clone();
    match step.origin {
        None => {
            keep(
                s,
                FieldId::DeltaMin,
                with_display_of(step.scenario, &cur),
                cmds,
            );
            Step {
                scenario: cur,
                origin: None,
            }
        }
        Some(o) => {
            let leaving = Step {
                scenario: cur,
                origin: Some(Box::new(s.origin())),
            };
            s.preset_name = o.preset_name;
            s.preset_source = o.preset_source;
            s.saved = o.saved;
            s.base_window = o.base_window;
            s.traj_view = step.scenario.trajectory.view;
            // The restored scenario's own cursor (keep() writes s.cursor into it).
            s.cursor = super::state::plane_cursor(&step.scenario);
            keep(s, FieldId::DeltaMin, step.scenario, cmds);
            leaving
        }
    }
}

fn undo(s: &mut State, cmds: &mut Vec<Command>) {
    let Some(prev) = s.history.undo.pop() else {
        return info(s, "nothing to undo");
    };
    let load = prev.origin.is_some();
    let leaving = go_to(s, prev, cmds);
    s.history.redo.push(leaving);
    let what = if load { "preset load undone" } else { "undone" };
    info(s, format!("{what} ({} more)", s.history.undo.len()));
}

fn redo(s: &mut State, cmds: &mut Vec<Command>) {
    let Some(next) = s.history.redo.pop() else {
        return info(s, "nothing to redo");
    };
    let load = next.origin.is_some();
    let leaving = go_to(s, next, cmds);
    s.history.undo.push(leaving);
    let what = if load { "preset load redone" } else { "redone" };
    info(s, format!("{what} ({} more)", s.history.redo.len()));
}

/// Push an undo step (the oldest goes beyond [`MAX_UNDO`]).
fn push_undo(s: &mut State, step: Step) {
    s.history.undo.push(step);
    if s.history.undo.len() > MAX_UNDO {
        s.history.undo.remove(0);
    }
}

fn params_step(s: &mut State, dx: i8, dy: i8, coarse: bool, cmds: &mut Vec<Command>) {
    let n = s.fields().len();
    if dy > 0 {
        s.selected = s.selected.saturating_sub(1);
    } else if dy < 0 {
        s.selected = (s.selected + 1).min(n - 1);
    } else {
        let id = s.selected_field();
        let next = fields::nudge(&s.scenario, id, dx as i32, coarse);
        if next == s.scenario {
            if id == FieldId::XiBarTarget {
                return info(s, "xi_bar is off (C_psi holds); Right holds xi_bar = 0");
            }
            return info(
                s,
                format!("{} is at its limit", fields::label(&s.scenario, id)),
            );
        }
        // xi_bar between off and a target: say what changed and the way back.
        let xi_note = match (id, s.scenario.damping.is_some(), next.damping.is_some()) {
            (FieldId::XiBarTarget, false, true) => {
                Some("xi_bar held (C_psi solved per point); Left from 0 or typing off goes back")
            }
            (FieldId::XiBarTarget, true, false) => Some("xi_bar off: C_psi holds again"),
            _ => None,
        };
        if apply(s, id, next, cmds)
            && let Some(n) = xi_note
            && s.message.is_none()
        {
            info(s, n);
        }
    }
}

/// One cursor step: 1/50 of the window in x (delta), 1/25 in y (epsilon); a tenth when `fine`.
fn chart_step(s: &mut State, dx: i8, dy: i8, fine: bool, cmds: &mut Vec<Command>) {
    let f = if fine { 0.1 } else { 1.0 };
    let [d0, d1] = s.scenario.axis_window(0);
    let [e0, e1] = s.scenario.axis_window(1);
    let step_d = (d1 - d0) / 50.0 * f;
    let step_e = (e1 - e0) / 25.0 * f;
    move_cursor(
        s,
        (
            tidy(s.cursor.0 + dx as f64 * step_d),
            tidy(s.cursor.1 + dy as f64 * step_e),
        ),
        cmds,
    );
}

/// Rounds away floating-point noise (12 significant digits) so positions read as typed.
fn tidy(v: f64) -> f64 {
    if v == 0.0 || !v.is_finite() {
        return v;
    }
    let digits = (11 - v.abs().log10().floor() as i32).clamp(0, 300) as usize;
    format!("{v:.digits$}").parse().unwrap_or(v)
}

fn move_cursor(s: &mut State, to: (f64, f64), cmds: &mut Vec<Command>) {
    let before = s.cursor;
    s.cursor = to;
    s.clamp_cursor();
    if s.cursor != before {
        recompute_point(s, cmds);
    }
}

/// The largest 1, 2 or 5 times a power of ten not above `cell` (a click's rounding step).
pub fn nice_step(cell: f64) -> f64 {
    if !(cell.is_finite() && cell > 0.0) {
        return 0.0;
    }
    let p = 10f64.powf(cell.log10().floor());
    [5.0, 2.0, 1.0]
        .into_iter()
        .map(|m| m * p)
        .find(|s| *s <= cell * (1.0 + 1e-12))
        .unwrap_or(p)
}

/// `v` rounded to a multiple of `step`, printed digits only (no 0.30000000000000004).
fn snap(v: f64, step: f64) -> f64 {
    if step <= 0.0 {
        return v;
    }
    let digits = (-step.log10().floor()).max(0.0) as usize;
    let r = (v / step).round() * step;
    format!("{r:.digits$}").parse().unwrap_or(r)
}

fn mouse(s: &mut State, m: MouseEvent, cmds: &mut Vec<Command>) {
    if s.overlay != Overlay::None || s.edit.is_some() {
        return;
    }
    let wheel = match m.kind {
        MouseEventKind::ScrollUp => Some(0.8),
        MouseEventKind::ScrollDown => Some(1.25),
        MouseEventKind::Down(MouseButton::Left) | MouseEventKind::Drag(MouseButton::Left) => None,
        _ => return,
    };
    let params_focused = s.focus == Focus::Params;
    // A click on a Parameters row selects that field (and gives the pane the focus).
    if let Some(p) = layout::panes(s.size.0, s.size.1, params_focused)
        && m.kind == MouseEventKind::Down(MouseButton::Left)
        && p.params.width > 0
        && (p.params.x..p.params.x + p.params.width).contains(&m.column)
    {
        if let Some(i) = super::view::params::field_at_row(s, p.params, m.row) {
            s.selected = i;
            s.focus = Focus::Params;
            s.message = None;
        }
        return;
    }
    let Some(r) = layout::chart_plot(s.size.0, s.size.1, params_focused) else {
        return;
    };
    if m.column < r.x || m.column >= r.x + r.width || m.row < r.y || m.row >= r.y + r.height {
        return;
    }
    let [d0, d1] = s.scenario.axis_window(0);
    let [e0, e1] = s.scenario.axis_window(1);
    let fx = (m.column - r.x) as f64 + 0.5;
    let fy = (m.row - r.y) as f64 + 0.5;
    let d = d0 + fx / r.width as f64 * (d1 - d0);
    let e = e1 - fy / r.height as f64 * (e1 - e0);
    if let Some(factor) = wheel {
        return zoom(s, factor, (d, e), cmds);
    }
    // Snap to a round step no larger than a cell, so the point stays in the clicked cell.
    let d = snap(d, nice_step((d1 - d0) / r.width as f64));
    let e = snap(e, nice_step((e1 - e0) / r.height as f64));
    s.focus = Focus::Chart;
    move_cursor(s, (d, e), cmds);
}

/// Zoom by `factor` about `about` (which keeps its place on screen).
fn zoom(s: &mut State, factor: f64, about: (f64, f64), cmds: &mut Vec<Command>) {
    let mut next = s.scenario.clone();
    let (cd, ce) = about;
    let [d0, d1] = next.axis_window(0);
    let [e0, e1] = next.axis_window(1);
    let (wd, we) = ((d1 - d0) * factor, (e1 - e0) * factor);
    if wd < 1e-6 || we < 1e-6 || wd > 1e4 || we > 1e4 {
        error(s, "zoom limit reached");
        return;
    }
    // Keep the point at the same relative position.
    let td = if d1 > d0 { (cd - d0) / (d1 - d0) } else { 0.5 };
    let te = if e1 > e0 { (ce - e0) / (e1 - e0) } else { 0.5 };
    let nd0 = tidy(cd - td * wd);
    let ne0 = tidy(ce - te * we);
    next.set_window(0, [nd0, tidy(nd0 + wd)]);
    next.set_window(1, [ne0, tidy(ne0 + we)]);
    let note = clamp_window(&mut next);
    apply(s, FieldId::DeltaMin, next, cmds);
    if let Some(n) = note {
        info(s, n);
    }
}

fn pan(s: &mut State, fd: f64, fe: f64, cmds: &mut Vec<Command>) {
    let mut next = s.scenario.clone();
    let [d0, d1] = next.axis_window(0);
    let [e0, e1] = next.axis_window(1);
    let (sd, se) = ((d1 - d0) * fd, (e1 - e0) * fe);
    next.set_window(0, [tidy(d0 + sd), tidy(d1 + sd)]);
    next.set_window(1, [tidy(e0 + se), tidy(e1 + se)]);
    let note = clamp_window(&mut next);
    if next == s.scenario {
        return info(s, note.unwrap_or_else(|| "window unchanged".into()));
    }
    apply(s, FieldId::DeltaMin, next, cmds);
    if let Some(n) = note {
        info(s, n);
    }
}

/// Keep a moved window within epsilon >= 0 (epsilon is an amplitude), and A, Omega > 0 on
/// gait axes, shifting it with its size kept; returns a short note when it had to.
fn clamp_window(next: &mut Scenario) -> Option<String> {
    let (x, y) = next.axes();
    let mut note = None;
    for (which, axis) in [(0, x), (1, y)] {
        let floor = match axis {
            Axis::Epsilon => 0.0,
            // A zero torque or frequency has no limit cycle: keep a sliver above 0.
            Axis::Amplitude | Axis::Omega => {
                1e-3 * {
                    let [a, b] = next.axis_window(which);
                    b - a
                }
            }
            _ => continue,
        };
        let [a, b] = next.axis_window(which);
        if a >= floor {
            continue;
        }
        next.set_window(which, [floor, tidy(floor + b - a)]);
        note = Some(format!(
            "{axis} window kept at {axis} >= {}",
            fields::num(floor)
        ));
    }
    note
}

/// Keep `next` if it validates, recomputing what depends on the changed field; otherwise
/// refuse it with an inline message naming the limit. A kept change can be undone.
fn apply(s: &mut State, id: FieldId, mut next: Scenario, cmds: &mut Vec<Command>) -> bool {
    if next == s.scenario {
        return true;
    }
    // A typed or nudged epsilon.min below 0 is clamped to the limit.
    let mut note = None;
    let min_of = |id| match id {
        FieldId::DeltaMin => Some(0),
        FieldId::EpsMin => Some(1),
        _ => None,
    };
    let axes = next.axes();
    if let Some(which) = min_of(id)
        && (if which == 0 { axes.0 } else { axes.1 }) == Axis::Epsilon
        && next.axis_window(which)[0] < 0.0
    {
        let [_, hi] = next.axis_window(which);
        next.set_window(which, [0.0, hi]);
        note = Some("epsilon.min clamped to 0 (epsilon >= 0)".to_string());
        if next == s.scenario {
            info(s, "epsilon.min is at its limit 0");
            return true;
        }
    }
    if let Err(e) = fields::check(&next) {
        error(s, format!("refused: {e}"));
        return false;
    }
    let step = Step {
        scenario: s.scenario.clone(),
        origin: None,
    };
    push_undo(s, step);
    s.history.redo.clear();
    keep(s, id, next, cmds);
    if let Some(n) = note {
        info(s, n);
    }
    true
}

/// Make a valid `next` the scenario and recompute what depends on field `id`.
fn keep(s: &mut State, _id: FieldId, next: Scenario, cmds: &mut Vec<Command>) {
    let mode_changed = next.mode != s.scenario.mode;
    let axes_changed = next.axes() != s.scenario.axes();
    let (before, cursor_before) = (std::mem::replace(&mut s.scenario, next), s.cursor);
    if axes_changed {
        s.cursor = super::state::plane_cursor(&s.scenario);
    }
    s.message = None;
    if mode_changed {
        s.selected = s
            .fields()
            .iter()
            .position(|f| *f == FieldId::Mode)
            .unwrap_or(0);
        if s.traj_view == TrajView::Figure8 {
            s.traj_view = TrajView::Time;
        }
    }
    s.clamp_cursor();
    // Sweeps that the edit invalidates are dropped, whether or not this layer needs them.
    let sc = &s.scenario;
    s.sweeps.retain(|c| c.key.still_valid(sc));
    let chart_same = SweepKey::of(&before) == SweepKey::of(&s.scenario)
        && before.chart == s.scenario.chart
        && curves_key(&before) == curves_key(&s.scenario);
    if !chart_same {
        let gen_before = s.chart_gen;
        recompute_chart(s, cmds);
        if s.chart_gen != gen_before && s.scenario.chart.layer.is_full() {
            announce_full_sweep(s);
        }
    }
    // The readout and trajectories depend on whether a full-model layer is shown, not on
    // which layer, nor on the grid or the overlays.
    if point_key(&before) != point_key(&s.scenario) || cursor_before != s.cursor {
        recompute_point(s, cmds);
    }
}

/// What the readout and trajectory jobs read of a scenario.
fn point_key(s: &Scenario) -> Scenario {
    let mut k = s.clone();
    k.chart.layer = if k.chart.layer.is_full() {
        crate::app::scenario::LayerName::Full
    } else {
        crate::app::scenario::LayerName::Stability
    };
    k.chart.grid = Default::default();
    k.chart.overlays.clear();
    k.trajectory.models.clear();
    k.trajectory.view = Default::default();
    k.bookmarks.clear();
    k.description.clear();
    k
}
