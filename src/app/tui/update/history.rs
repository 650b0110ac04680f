//! Undo and redo: parameter steps, and preset loads that restore the whole scenario.

use super::*;

/// The scenario `prev` with the display state of `cur` (cursor, roll view, models, marks):
/// undo and redo restore parameters only.
pub(super) fn with_display_of(mut prev: Scenario, cur: &Scenario) -> Scenario {
    prev.cursor = cur.cursor;
    prev.trajectory.view = cur.trajectory.view;
    prev.trajectory.models = cur.trajectory.models.clone();
    prev.bookmarks = cur.bookmarks.clone();
    prev
}

/// Go to `step` (undo or redo); returns the step that leaves (for the other stack). A load
/// step restores the whole scenario (cursor and marks too) and where it came from.
pub(super) fn go_to(s: &mut State, step: Step, cmds: &mut Vec<Command>) -> Step {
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
            s.cursor = crate::app::tui::state::plane_cursor(&step.scenario);
            keep(s, FieldId::DeltaMin, step.scenario, cmds);
            leaving
        }
    }
}

pub(super) fn undo(s: &mut State, cmds: &mut Vec<Command>) {
    let Some(prev) = s.history.undo.pop() else {
        return info(s, "nothing to undo");
    };
    let load = prev.origin.is_some();
    let leaving = go_to(s, prev, cmds);
    s.history.redo.push(leaving);
    let what = if load { "preset load undone" } else { "undone" };
    info(s, format!("{what} ({} more)", s.history.undo.len()));
}

pub(super) fn redo(s: &mut State, cmds: &mut Vec<Command>) {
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
pub(super) fn push_undo(s: &mut State, step: Step) {
    s.history.undo.push(step);
    if s.history.undo.len() > MAX_UNDO {
        s.history.undo.remove(0);
    }
}
