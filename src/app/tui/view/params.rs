//! The Parameters pane: grouped editable fields, the selection, typed entry and refusals.

use super::Theme;
use crate::app::tui::fields;
use crate::app::tui::layout::inner;
use crate::app::tui::state::{Focus, State};
use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use ratatui::style::{Color, Modifier, Style};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Paragraph, Widget, Wrap};

/// Draw the pane.
pub fn draw(state: &State, area: Rect, buf: &mut Buffer, th: &Theme) {
    let focused = state.focus == Focus::Params;
    // Focused, the title says how to go back (the hint bar shows the selected field).
    let title = if focused && area.width >= 26 {
        " Parameters (Tab chart) "
    } else {
        " Parameters "
    };
    th.block(title, focused).render(area, buf);
    let r = inner(area);
    if r.width == 0 || r.height == 0 {
        return;
    }
    let fields = state.fields();
    let sel = state.selected.min(fields.len() - 1);
    let mut lines: Vec<Line> = Vec::new();
    let mut sel_line = 0;
    let mut group = "";
    let w = r.width as usize;
    for (i, id) in fields.iter().enumerate() {
        let spec = fields::spec(*id);
        if spec.group != group {
            group = spec.group;
            lines.push(Line::from(Span::styled(
                format!("[{group}]"),
                th.style(Color::Yellow),
            )));
        }
        let value = if i == sel
            && let Some(t) = &state.edit
        {
            format!("{t}_")
        } else {
            fields::display(&state.scenario, *id)
        };
        let unit = if spec.unit.is_empty() || state.edit.is_some() && i == sel {
            String::new()
        } else {
            format!(" {}", spec.unit)
        };
        let mark = if i == sel { '>' } else { ' ' };
        let label_w = 13.min(w.saturating_sub(4));
        let mut text = format!(
            "{mark}{:<label_w$} {value}{unit}",
            truncate(&fields::label(&state.scenario, *id), label_w)
        );
        text = truncate(&text, w);
        let style = if i == sel && focused && th.color {
            Style::default().add_modifier(Modifier::REVERSED)
        } else if i == sel && th.color {
            Style::default().add_modifier(Modifier::BOLD)
        } else {
            Style::default()
        };
        if i == sel {
            sel_line = lines.len();
        }
        lines.push(Line::from(Span::styled(text, style)));
    }
    let msg_lines: Vec<Line> = message_lines(state, w)
        .into_iter()
        .map(|l| Line::from(Span::styled(l, th.style(Color::Red))))
        .collect();
    let (avail, first) = scroll(
        r.height as usize,
        msg_lines.len(),
        sel_line,
        state.params_first,
    );
    let shown: Vec<Line> = lines.into_iter().skip(first).take(avail).collect();
    let list_area = Rect::new(r.x, r.y, r.width, avail.min(r.height as usize) as u16);
    Paragraph::new(shown).render(list_area, buf);
    if !msg_lines.is_empty() && r.height as usize > avail {
        let mh = r.height - avail as u16;
        let ma = Rect::new(r.x, r.y + avail as u16, r.width, mh);
        Paragraph::new(msg_lines)
            .wrap(Wrap { trim: false })
            .render(ma, buf);
    }
}

/// The inline message (a refused value names the limit) shown at the bottom of the pane.
fn message_lines(state: &State, w: usize) -> Vec<String> {
    let focused = state.focus == Focus::Params;
    match (&state.message, focused || state.edit.is_some()) {
        (Some(m), true) if m.error => wrap(&m.text, w),
        _ => Vec::new(),
    }
}

/// Rows of the field list and the first list line shown: `prev` moved as little as needed to
/// keep the selection visible.
fn scroll(height: usize, msg: usize, sel_line: usize, prev: usize) -> (usize, usize) {
    let avail = height.saturating_sub(msg).max(1);
    let first = if sel_line < prev {
        sel_line
    } else if sel_line >= prev + avail {
        sel_line + 1 - avail
    } else {
        prev
    };
    (avail, first)
}

/// The list lines (None: a group header, Some(i): field i) and the selection's line.
fn list_lines(state: &State) -> (Vec<Option<usize>>, usize) {
    let fields = state.fields();
    let sel = state.selected.min(fields.len() - 1);
    let mut lines: Vec<Option<usize>> = Vec::new();
    let mut group = "";
    for (i, id) in fields.iter().enumerate() {
        let g = fields::spec(*id).group;
        if g != group {
            group = g;
            lines.push(None);
        }
        lines.push(Some(i));
    }
    let sel_line = lines.iter().position(|l| *l == Some(sel)).unwrap_or(0);
    (lines, sel_line)
}

/// The first list line the Parameters pane at `area` shows for `state` (what `update` stores
/// in `State::params_first`).
pub fn first_line(state: &State, area: Rect) -> usize {
    let r = inner(area);
    let (_, sel_line) = list_lines(state);
    let msg = message_lines(state, r.width as usize).len();
    scroll(r.height as usize, msg, sel_line, state.params_first).1
}

/// The field index drawn at terminal row `row` of a Parameters pane at `area` (None for a
/// group header, the message or the border): a mouse click there selects that field.
pub fn field_at_row(state: &State, area: Rect, row: u16) -> Option<usize> {
    let r = inner(area);
    if r.width == 0 || row < r.y || row >= r.y + r.height {
        return None;
    }
    let (lines, sel_line) = list_lines(state);
    let msg = message_lines(state, r.width as usize).len();
    let (avail, first) = scroll(r.height as usize, msg, sel_line, state.params_first);
    let k = (row - r.y) as usize;
    if k >= avail {
        return None;
    }
    lines.get(first + k).copied().flatten()
}

fn truncate(s: &str, w: usize) -> String {
    s.chars().take(w).collect()
}

/// Greedy word wrap to width `w` (at most 4 lines).
fn wrap(s: &str, w: usize) -> Vec<String> {
    let mut out = Vec::new();
    let mut cur = String::new();
    for word in s.split_whitespace() {
        if !cur.is_empty() && cur.len() + 1 + word.len() > w {
            out.push(std::mem::take(&mut cur));
        }
        if !cur.is_empty() {
            cur.push(' ');
        }
        cur.push_str(word);
    }
    if !cur.is_empty() {
        out.push(cur);
    }
    out.truncate(4);
    out.into_iter().map(|l| truncate(&l, w)).collect()
}
