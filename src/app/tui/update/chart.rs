//! The cursor and the window on the chart: cursor steps, mouse clicks and wheel, zoom, pan,
//! and the limits a moved window keeps.

use super::*;

/// One cursor step: 1/50 of the window in x, 1/25 in y (`[steps] cursor_x`, `cursor_y`); ten
/// steps (`[steps] large`) when `large`.
pub(super) fn chart_step(s: &mut State, dx: i8, dy: i8, large: bool, cmds: &mut Vec<Command>) {
    let st = s.settings.steps;
    let f = if large { st.large as f64 } else { 1.0 };
    let [d0, d1] = s.scenario.axis_window(0);
    let [e0, e1] = s.scenario.axis_window(1);
    let step_d = (d1 - d0) / st.cursor_x.max(1) as f64 * f;
    let step_e = (e1 - e0) / st.cursor_y.max(1) as f64 * f;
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
pub(super) fn tidy(v: f64) -> f64 {
    if v == 0.0 || !v.is_finite() {
        return v;
    }
    let digits = (11 - v.abs().log10().floor() as i32).clamp(0, 300) as usize;
    format!("{v:.digits$}").parse().unwrap_or(v)
}

pub(super) fn move_cursor(s: &mut State, to: (f64, f64), cmds: &mut Vec<Command>) {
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
pub(super) fn snap(v: f64, step: f64) -> f64 {
    if step <= 0.0 {
        return v;
    }
    let digits = (-step.log10().floor()).max(0.0) as usize;
    let r = (v / step).round() * step;
    format!("{r:.digits$}").parse().unwrap_or(r)
}

pub(super) fn mouse(s: &mut State, m: MouseEvent, cmds: &mut Vec<Command>) {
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
        if let Some(i) = crate::app::tui::view::params::field_at_row(s, p.params, m.row) {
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
pub(super) fn zoom(s: &mut State, factor: f64, about: (f64, f64), cmds: &mut Vec<Command>) {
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

pub(super) fn pan(s: &mut State, fd: f64, fe: f64, cmds: &mut Vec<Command>) {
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
    let before = s.cursor;
    if apply(s, FieldId::DeltaMin, next, cmds) {
        // A cursor the window left behind is kept inside on a round value (a multiple of a
        // round step no larger than a cursor step), not on the window's unround edge.
        let st = s.settings.steps;
        let inward = |v: f64, [a, b]: [f64; 2], n: u32| {
            if (a..=b).contains(&v) {
                return v;
            }
            let step = nice_step((b - a) / n.max(1) as f64);
            if step <= 0.0 {
                return v.clamp(a, b);
            }
            let k = if v < a {
                (a / step - 1e-9).ceil()
            } else {
                (b / step + 1e-9).floor()
            };
            snap((k * step).clamp(a, b), step)
        };
        let to = (
            inward(before.0, s.scenario.axis_window(0), st.cursor_x),
            inward(before.1, s.scenario.axis_window(1), st.cursor_y),
        );
        move_cursor(s, to, cmds);
    }
    if let Some(n) = note {
        info(s, n);
    }
}

/// Keep a moved window within epsilon >= 0 (epsilon is an amplitude), and A, Omega > 0 on
/// gait axes, shifting it with its size kept; returns a short note when it had to.
pub(super) fn clamp_window(next: &mut Scenario) -> Option<String> {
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
