//! Applying a change to the scenario (validated, undoable) and recomputing what depends on it:
//! the chart from a cached or new sweep, the readout and trajectories at the cursor.

use super::*;

/// Keep `next` if it validates, recomputing what depends on the changed field; otherwise
/// refuse it with an inline message naming the limit. A kept change can be undone.
pub(super) fn apply(
    s: &mut State,
    id: FieldId,
    mut next: Scenario,
    cmds: &mut Vec<Command>,
) -> bool {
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
pub(super) fn keep(s: &mut State, _id: FieldId, next: Scenario, cmds: &mut Vec<Command>) {
    let mode_changed = next.mode != s.scenario.mode;
    let axes_changed = next.axes() != s.scenario.axes();
    let (before, cursor_before) = (std::mem::replace(&mut s.scenario, next), s.cursor);
    if axes_changed {
        s.cursor = crate::app::tui::state::plane_cursor(&s.scenario);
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
pub(super) fn point_key(s: &Scenario) -> Scenario {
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

/// Show the chart the scenario needs: from a finished sweep that has its columns (switching
/// among `full`, `roll` and `agreement`, or to a layer whose columns a sweep has, computes
/// nothing), else from the running sweep when it has them, else from a new sweep (a new chart
/// generation: older results are dropped). The curves likewise, when what they depend on
/// changed.
pub(super) fn recompute_chart(s: &mut State, cmds: &mut Vec<Command>) {
    use crate::app::tui::engine::SweepKey;
    let sc = &s.scenario;
    s.sweeps.retain(|c| c.key.still_valid(sc));
    if let Some(i) = s.sweeps.iter().position(|c| c.key.serves(sc)) {
        let c = s.sweeps.remove(i);
        let n = c.chart.points.len();
        s.chart.value = Some(Ok(c.chart.clone()));
        s.chart.pending = false;
        s.progress = crate::app::tui::state::ChartProgress {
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
            .then(|| crate::app::tui::engine::coarse_grid(grid))
            .flatten();
        s.progress = crate::app::tui::state::ChartProgress {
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
        let key = crate::app::tui::engine::curves_key(&s.scenario);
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
pub(super) fn announce_full_sweep(s: &mut State) {
    if s.full_sweep_left().is_none() {
        return;
    }
    let [nd, ne] = s.scenario.chart.grid;
    info(
        s,
        format!("full-model sweep at {nd}x{ne}: orbit, roll and agreement"),
    );
}

pub(super) fn recompute_point(s: &mut State, cmds: &mut Vec<Command>) {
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
