//! The pure transition function: `update(state, event) -> (state', commands)`.
//! No I/O, no clocks, no threads: commands ask the runtime ([`super::worker`]) to do work, and
//! its results come back as events carrying the generation they were made for; a result with a
//! stale generation is dropped.

use super::engine::{ChartData, CurveSample, Readout, TrajectoryData};
use super::fields::{self, FieldId};
use super::layout;
use super::state::{Focus, Message, Overlay, PresetEntry, State, TrajView};
use crate::app::scenario::{Mode, Scenario, TrajectoryModel};
use crossterm::event::{
    KeyCode, KeyEvent, KeyEventKind, KeyModifiers, MouseButton, MouseEvent, MouseEventKind,
};

/// An input to [`update`].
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
    /// The list of presets for the picker.
    PresetList(Vec<PresetEntry>),
    /// A preset was loaded (name, scenario) or failed (message naming file, line, field).
    PresetLoaded(Result<(String, Scenario), String>),
    /// Save finished: Ok(path) or an error.
    Saved(Result<String, String>),
    /// Save refused: the file exists (ask before overwriting).
    SaveExists(String),
    /// The terminal went away or the session is being closed (SSH disconnect, idle timeout,
    /// server shutdown): quit.
    Hangup,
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
    /// List presets (built-ins and user files) for the picker.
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
    /// Leave the TUI.
    Quit,
}

/// Commands that (re)compute everything for the current state; bumps both generations.
pub fn start(mut s: State) -> (State, Vec<Command>) {
    let mut cmds = Vec::new();
    recompute_chart(&mut s, &mut cmds);
    recompute_point(&mut s, &mut cmds);
    (s, cmds)
}

fn recompute_chart(s: &mut State, cmds: &mut Vec<Command>) {
    s.chart_gen += 1;
    s.chart.pending = true;
    s.progress = super::state::ChartProgress {
        done: 0,
        total: s.scenario.chart.grid[0] * s.scenario.chart.grid[1],
        coarse: s.progressive,
    };
    cmds.push(Command::Chart {
        generation: s.chart_gen,
        scenario: s.scenario.clone(),
        progressive: s.progressive,
    });
    if s.scenario
        .chart
        .overlays
        .contains(&crate::app::scenario::Overlay::Curves)
    {
        s.curves.pending = true;
        cmds.push(Command::Curves {
            generation: s.chart_gen,
            scenario: s.scenario.clone(),
        });
    } else {
        s.curves = Default::default();
    }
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

fn info(s: &mut State, text: impl Into<String>) {
    s.message = Some(Message {
        text: text.into(),
        error: false,
    });
}

fn error(s: &mut State, text: impl Into<String>) {
    s.message = Some(Message {
        text: text.into(),
        error: true,
    });
}

/// The pure transition.
pub fn update(s: State, ev: Event) -> (State, Vec<Command>) {
    let (mut s, cmds) = transition(s, ev);
    // Keep the Parameters list scrolled minimally around the selection for this layout.
    if let Some(p) = layout::panes(s.size.0, s.size.1, s.focus == Focus::Params)
        && p.params.width > 0
    {
        s.params_first = super::view::params::first_line(&s, p.params);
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
                s.chart.value = Some(result);
                s.chart.pending = coarse;
                s.progress.coarse = coarse;
                if coarse {
                    s.progress.done = 0;
                } else {
                    s.progress.done = s.progress.total;
                    s.timings.chart_ms = Some(ms);
                }
            }
        }
        Event::ChartProgress {
            generation,
            done,
            total,
            coarse,
        } => {
            if generation == s.chart_gen && s.chart.pending {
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
            if generation == s.chart_gen {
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
            if entries.is_empty() {
                error(&mut s, "no presets found");
            } else {
                s.overlay = Overlay::Picker {
                    entries,
                    selected: 0,
                };
            }
        }
        Event::PresetLoaded(Ok((name, scenario))) => {
            let size = s.size;
            let (interactive, progressive, traj_view) = (s.interactive, s.progressive, s.traj_view);
            let (cg, pg, timings) = (s.chart_gen, s.point_gen, s.timings);
            let mut n = State::new(scenario, &name, size);
            n.interactive = interactive;
            n.progressive = progressive;
            n.traj_view = traj_view;
            n.chart_gen = cg;
            n.point_gen = pg;
            n.timings = timings;
            // Keep the old pictures visible (marked stale) until the new ones arrive.
            n.chart.value = s.chart.value.take();
            n.curves.value = s.curves.value.take();
            n.readout.value = s.readout.value.take();
            n.trajectory.value = s.trajectory.value.take();
            if n.traj_view == TrajView::Figure8 && n.scenario.mode != Mode::Sleigh {
                n.traj_view = TrajView::Time;
            }
            info(&mut n, format!("loaded preset {name}"));
            let (n, c) = start(n);
            return (n, c);
        }
        Event::PresetLoaded(Err(e)) => error(&mut s, e),
        Event::Saved(Ok(path)) => {
            s.overlay = Overlay::None;
            info(&mut s, format!("saved {path}"));
        }
        Event::Saved(Err(e)) => {
            s.overlay = Overlay::None;
            error(&mut s, e);
        }
        Event::SaveExists(path) => s.overlay = Overlay::ConfirmOverwrite { path },
        Event::Hangup => {
            s.quit = true;
            cmds.push(Command::Quit);
        }
    }
    (s, cmds)
}

/// Apply a key to a text being typed: printable characters append, Backspace deletes,
/// Ctrl-U clears; other control combinations are ignored.
fn type_into(text: &mut String, k: &KeyEvent) {
    let ctrl =
        k.modifiers.contains(KeyModifiers::CONTROL) || k.modifiers.contains(KeyModifiers::ALT);
    match k.code {
        KeyCode::Backspace => {
            text.pop();
        }
        KeyCode::Char('u') if ctrl => text.clear(),
        KeyCode::Char(c) if !ctrl && !c.is_control() => text.push(c),
        _ => {}
    }
}

fn is_ctrl_c(k: &KeyEvent) -> bool {
    k.modifiers.contains(KeyModifiers::CONTROL) && matches!(k.code, KeyCode::Char('c' | 'C'))
}

fn key(s: &mut State, k: KeyEvent, cmds: &mut Vec<Command>) {
    if is_ctrl_c(&k) {
        s.quit = true;
        cmds.push(Command::Quit);
        return;
    }
    // Modal overlays first.
    match &mut s.overlay {
        Overlay::Help => {
            s.overlay = Overlay::None;
            if matches!(k.code, KeyCode::Char('q')) {
                s.quit = true;
                cmds.push(Command::Quit);
            }
            return;
        }
        Overlay::Picker { entries, selected } => {
            match k.code {
                KeyCode::Esc => s.overlay = Overlay::None,
                KeyCode::Up | KeyCode::Char('k') => *selected = selected.saturating_sub(1),
                KeyCode::Down | KeyCode::Char('j') => {
                    *selected = (*selected + 1).min(entries.len().saturating_sub(1))
                }
                KeyCode::Enter => {
                    if let Some(e) = entries.get(*selected) {
                        cmds.push(Command::LoadPreset(e.name.clone()));
                    }
                    s.overlay = Overlay::None;
                }
                _ => {}
            }
            return;
        }
        Overlay::SavePrompt { text } => {
            match k.code {
                KeyCode::Esc => s.overlay = Overlay::None,
                KeyCode::Enter => {
                    let path = text.trim().to_string();
                    if path.is_empty() {
                        s.overlay = Overlay::None;
                        error(s, "save cancelled: empty file name");
                    } else {
                        cmds.push(Command::Save {
                            scenario: s.scenario.clone(),
                            path,
                            force: false,
                        });
                    }
                }
                _ => type_into(text, &k),
            }
            return;
        }
        Overlay::ConfirmOverwrite { path } => {
            if matches!(k.code, KeyCode::Char('y' | 'Y')) {
                cmds.push(Command::Save {
                    scenario: s.scenario.clone(),
                    path: path.clone(),
                    force: true,
                });
            } else {
                info(s, "not overwritten");
            }
            s.overlay = Overlay::None;
            return;
        }
        Overlay::None => {}
    }
    // Typing a value.
    if let Some(text) = &mut s.edit {
        match k.code {
            KeyCode::Esc => {
                s.edit = None;
                info(s, "edit cancelled");
            }
            KeyCode::Enter => {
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
            _ => type_into(text, &k),
        }
        return;
    }
    // Alt chords are unbound: a fast Esc followed by a key sequence (Esc then an arrow, over a
    // slow link or from tmux) reaches us as Alt+'[' etc., which must not pan or quit.
    if k.modifiers.contains(KeyModifiers::ALT) {
        return;
    }
    let shift = k.modifiers.contains(KeyModifiers::SHIFT);
    let ctrl = k.modifiers.contains(KeyModifiers::CONTROL);
    match k.code {
        KeyCode::Char('q') => {
            s.quit = true;
            cmds.push(Command::Quit);
            return;
        }
        KeyCode::Esc => {
            s.message = None;
            return;
        }
        KeyCode::Char('?') => {
            s.overlay = Overlay::Help;
            return;
        }
        KeyCode::Tab | KeyCode::BackTab => {
            s.focus = match s.focus {
                Focus::Chart => Focus::Params,
                Focus::Params => Focus::Chart,
            };
            return;
        }
        KeyCode::Char('p') => {
            cmds.push(Command::ListPresets);
            return;
        }
        KeyCode::Char('s') => {
            s.overlay = Overlay::SavePrompt {
                text: format!("{}-copy.toml", s.preset_name.replace(['/', '\\'], "_")),
            };
            return;
        }
        KeyCode::Char('+') | KeyCode::Char('=') => {
            zoom(s, 0.5, cmds);
            return;
        }
        KeyCode::Char('-') | KeyCode::Char('_') => {
            zoom(s, 2.0, cmds);
            return;
        }
        KeyCode::Char('0') => {
            let mut next = s.scenario.clone();
            next.chart.delta = s.base_window.0;
            next.chart.epsilon = s.base_window.1;
            if next != s.scenario {
                apply(s, FieldId::DeltaMin, next, cmds);
            }
            return;
        }
        KeyCode::Char('[') => return pan(s, -0.25, 0.0, cmds),
        KeyCode::Char(']') => return pan(s, 0.25, 0.0, cmds),
        KeyCode::Char('{') => return pan(s, 0.0, -0.25, cmds),
        KeyCode::Char('}') => return pan(s, 0.0, 0.25, cmds),
        KeyCode::Char('c') | KeyCode::Char('C') => {
            // Cycle the chart layer (Shift: backwards) without going through Parameters.
            let dir = if k.code == KeyCode::Char('C') { -1 } else { 1 };
            let mut next = s.scenario.clone();
            next.chart.layer = fields::cycle_layer(next.chart.layer, dir);
            apply(s, FieldId::Layer, next, cmds);
            return;
        }
        KeyCode::Char('v') => {
            s.traj_view = match s.traj_view {
                TrajView::Time => TrajView::Phase,
                _ => TrajView::Time,
            };
            return;
        }
        KeyCode::Char('8') => {
            if s.scenario.mode == Mode::Sleigh {
                s.traj_view = match s.traj_view {
                    TrajView::Figure8 => TrajView::Time,
                    _ => TrajView::Figure8,
                };
            } else {
                error(s, "the (u, thetadot) figure-8 needs sleigh mode");
            }
            return;
        }
        KeyCode::Char(c @ ('1' | '2' | '3')) => {
            let m = match c {
                '1' => TrajectoryModel::Homogeneous,
                '2' => TrajectoryModel::Forced,
                _ => TrajectoryModel::Nonlinear,
            };
            let models = &mut s.scenario.trajectory.models;
            if let Some(i) = models.iter().position(|x| *x == m) {
                models.remove(i);
            } else {
                models.push(m);
            }
            return;
        }
        _ => {}
    }
    // Ctrl+arrows pan in either focus.
    if ctrl {
        match k.code {
            KeyCode::Left => return pan(s, -0.25, 0.0, cmds),
            KeyCode::Right => return pan(s, 0.25, 0.0, cmds),
            KeyCode::Down => return pan(s, 0.0, -0.25, cmds),
            KeyCode::Up => return pan(s, 0.0, 0.25, cmds),
            _ => {}
        }
    }
    match s.focus {
        Focus::Params => params_key(s, k, shift, cmds),
        Focus::Chart => chart_key(s, k, shift, cmds),
    }
}

fn params_key(s: &mut State, k: KeyEvent, shift: bool, cmds: &mut Vec<Command>) {
    let n = s.fields().len();
    match k.code {
        KeyCode::Up | KeyCode::Char('k') => s.selected = s.selected.saturating_sub(1),
        KeyCode::Down | KeyCode::Char('j') => s.selected = (s.selected + 1).min(n - 1),
        KeyCode::Left | KeyCode::Right | KeyCode::Char('h') | KeyCode::Char('l') => {
            let dir = if matches!(k.code, KeyCode::Left | KeyCode::Char('h')) {
                -1
            } else {
                1
            };
            let id = s.selected_field();
            let next = fields::nudge(&s.scenario, id, dir, shift);
            apply(s, id, next, cmds);
        }
        KeyCode::Char('H') | KeyCode::Char('L') => {
            let dir = if k.code == KeyCode::Char('H') { -1 } else { 1 };
            let id = s.selected_field();
            let next = fields::nudge(&s.scenario, id, dir, true);
            apply(s, id, next, cmds);
        }
        KeyCode::Enter => {
            s.edit = Some(fields::display(&s.scenario, s.selected_field()));
            s.message = None;
        }
        _ => {}
    }
}

fn chart_key(s: &mut State, k: KeyEvent, shift: bool, cmds: &mut Vec<Command>) {
    let (dd, de) = match k.code {
        KeyCode::Left | KeyCode::Char('h') => (-1.0, 0.0),
        KeyCode::Right | KeyCode::Char('l') => (1.0, 0.0),
        KeyCode::Down | KeyCode::Char('j') => (0.0, -1.0),
        KeyCode::Up | KeyCode::Char('k') => (0.0, 1.0),
        KeyCode::Char('H') => (-0.1, 0.0),
        KeyCode::Char('L') => (0.1, 0.0),
        KeyCode::Char('J') => (0.0, -0.1),
        KeyCode::Char('K') => (0.0, 0.1),
        _ => return,
    };
    let fine = if shift { 0.1 } else { 1.0 };
    let [d0, d1] = s.scenario.chart.delta;
    let [e0, e1] = s.scenario.chart.epsilon;
    let step_d = (d1 - d0) / 50.0 * fine;
    let step_e = (e1 - e0) / 25.0 * fine;
    move_cursor(
        s,
        (s.cursor.0 + dd * step_d, s.cursor.1 + de * step_e),
        cmds,
    );
}

fn move_cursor(s: &mut State, to: (f64, f64), cmds: &mut Vec<Command>) {
    let before = s.cursor;
    s.cursor = to;
    s.clamp_cursor();
    if s.cursor != before {
        recompute_point(s, cmds);
    }
}

fn mouse(s: &mut State, m: MouseEvent, cmds: &mut Vec<Command>) {
    if s.overlay != Overlay::None || s.edit.is_some() {
        return;
    }
    if !matches!(
        m.kind,
        MouseEventKind::Down(MouseButton::Left) | MouseEventKind::Drag(MouseButton::Left)
    ) {
        return;
    }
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
    let [d0, d1] = s.scenario.chart.delta;
    let [e0, e1] = s.scenario.chart.epsilon;
    let fx = (m.column - r.x) as f64 + 0.5;
    let fy = (m.row - r.y) as f64 + 0.5;
    let d = d0 + fx / r.width as f64 * (d1 - d0);
    let e = e1 - fy / r.height as f64 * (e1 - e0);
    s.focus = Focus::Chart;
    move_cursor(s, (d, e), cmds);
}

fn zoom(s: &mut State, factor: f64, cmds: &mut Vec<Command>) {
    let mut next = s.scenario.clone();
    let (cd, ce) = s.cursor;
    let [d0, d1] = next.chart.delta;
    let [e0, e1] = next.chart.epsilon;
    let (wd, we) = ((d1 - d0) * factor, (e1 - e0) * factor);
    if wd < 1e-6 || we < 1e-6 || wd > 1e4 || we > 1e4 {
        error(s, "zoom limit reached");
        return;
    }
    // Keep the cursor at the same relative position.
    let td = if d1 > d0 { (cd - d0) / (d1 - d0) } else { 0.5 };
    let te = if e1 > e0 { (ce - e0) / (e1 - e0) } else { 0.5 };
    let nd0 = cd - td * wd;
    let ne0 = ce - te * we;
    next.chart.delta = [nd0, nd0 + wd];
    next.chart.epsilon = [ne0, ne0 + we];
    apply(s, FieldId::DeltaMin, next, cmds);
}

fn pan(s: &mut State, fd: f64, fe: f64, cmds: &mut Vec<Command>) {
    let mut next = s.scenario.clone();
    let [d0, d1] = next.chart.delta;
    let [e0, e1] = next.chart.epsilon;
    let (sd, se) = ((d1 - d0) * fd, (e1 - e0) * fe);
    next.chart.delta = [d0 + sd, d1 + sd];
    next.chart.epsilon = [e0 + se, e1 + se];
    apply(s, FieldId::DeltaMin, next, cmds);
}

/// Keep `next` if it validates, recomputing what depends on the changed field; otherwise
/// refuse it with an inline message naming the limit.
fn apply(s: &mut State, id: FieldId, next: Scenario, cmds: &mut Vec<Command>) -> bool {
    if next == s.scenario {
        return true;
    }
    if let Err(e) = fields::check(&next) {
        error(s, format!("refused: {e}"));
        return false;
    }
    let mode_changed = next.mode != s.scenario.mode;
    s.scenario = next;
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
    if fields::trajectory_only(id) {
        recompute_point(s, cmds);
        return true;
    }
    recompute_chart(s, cmds);
    recompute_point(s, cmds);
    true
}
