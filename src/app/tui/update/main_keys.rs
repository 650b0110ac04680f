//! The main screen's actions: focus, steps in Parameters, editing, layers, views, marks,
//! save and export.

use super::*;

pub(super) fn main_action(s: &mut State, action: Action, cmds: &mut Vec<Command>) {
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
        Action::Move(dx, dy) | Action::Large(dx, dy) => {
            let large = matches!(action, Action::Large(..));
            match s.focus {
                Focus::Chart => chart_step(s, dx, dy, large, cmds),
                Focus::Params => params_step(s, dx, dy, large, cmds),
            }
        }
        Action::Select(n) if s.focus == Focus::Params => {
            let last = s.fields().len().saturating_sub(1);
            s.selected = match n {
                i16::MIN => 0,
                i16::MAX => last,
                n => s.selected.saturating_add_signed(n as isize).min(last),
            };
        }
        Action::Find => {
            s.focus = Focus::Params;
            s.find = Some(Find {
                text: String::new(),
                from: s.selected,
            });
        }
        Action::Edit if s.focus == Focus::Params => {
            s.edit = Some(fields::display(&s.scenario, s.selected_field()));
        }
        Action::Zoom(zoom_in) => {
            let c = s.cursor;
            let z = s.settings.steps.zoom;
            zoom(s, if zoom_in { 1.0 / z } else { z }, c, cmds)
        }
        Action::Pan(dx, dy) => {
            let f = s.settings.steps.pan;
            pan(s, f * dx as f64, f * dy as f64, cmds)
        }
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

/// The letter after `m` (set a mark at the cursor) or `'` (jump to it).
pub(super) fn mark_key(s: &mut State, p: Pending, k: &KeyEvent, cmds: &mut Vec<Command>) {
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

/// A preset name as a file name stem.
pub(super) fn file_stem(name: &str) -> String {
    name.replace(['/', '\\'], "_")
}

pub(super) fn export(s: &mut State, force: bool, cmds: &mut Vec<Command>) {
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

pub(super) fn params_step(s: &mut State, dx: i8, dy: i8, coarse: bool, cmds: &mut Vec<Command>) {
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

/// A key while a Parameters search is typed: each edit selects the first field whose name or
/// description contains the text (any case); Enter keeps the selection, Esc returns to where
/// the search began.
pub(super) fn find_key(s: &mut State, k: &KeyEvent) {
    let Some(mut f) = s.find.take() else { return };
    match type_into(&mut f.text, k, Section::Typing) {
        Some(Action::Accept) => {}
        Some(Action::Cancel) => s.selected = f.from,
        _ => {
            let needle = f.text.to_lowercase();
            let hit = s.fields().iter().position(|id| {
                fields::label(&s.scenario, *id)
                    .to_lowercase()
                    .contains(&needle)
                    || crate::app::tui::field_help::describe(*id)
                        .to_lowercase()
                        .contains(&needle)
            });
            match hit {
                _ if needle.is_empty() => s.selected = f.from,
                Some(i) => s.selected = i,
                None => error(s, format!("no field matches {:?} (Esc returns)", f.text)),
            }
            s.find = Some(f);
        }
    }
}
