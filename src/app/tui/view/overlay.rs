//! Modal overlays: the `?` help listing every key, the preset picker, the save prompt and the
//! overwrite confirmation.

use super::Theme;
use crate::app::tui::keymap::{Action, BINDINGS, MU_NOTE, SECTIONS};
use crate::app::tui::layout::inner;
use crate::app::tui::state::{Overlay, Picker, State};
use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use ratatui::style::{Color, Modifier, Style};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Clear, Paragraph, Widget, Wrap};

/// The help's lines: per section a heading, then "keys  what they do" from the key map
/// ([`BINDINGS`]), and the definition of mu. Where saving is refused (a server without
/// --allow-save) the save and export keys say so instead of what they would do.
pub fn help_lines(state: &State) -> Vec<(String, String)> {
    let mut out = Vec::new();
    for sec in SECTIONS {
        out.push((format!("{}:", sec.title()), String::new()));
        for b in BINDINGS.iter().filter(|b| b.section == *sec) {
            let saves = b
                .chords
                .iter()
                .any(|(_, a)| matches!(a, Action::Save | Action::Export));
            let help = if saves && state.save_refusal.is_some() {
                SAVE_DISABLED
            } else {
                b.help
            };
            out.push((format!("  {}", b.label), help.to_string()));
        }
    }
    out.push((String::new(), String::new()));
    out.push((MU_NOTE.to_string(), String::new()));
    out
}

/// The help's text for the save and export keys where saving is refused.
pub const SAVE_DISABLED: &str = "disabled on this server (it was started without --allow-save)";

fn centered(area: Rect, w: u16, h: u16) -> Rect {
    let w = w.min(area.width);
    let h = h.min(area.height);
    Rect::new(
        area.x + (area.width - w) / 2,
        area.y + (area.height - h) / 2,
        w,
        h,
    )
}

/// Draw the open overlay, if any.
pub fn draw(state: &State, area: Rect, buf: &mut Buffer, th: &Theme) {
    match &state.overlay {
        Overlay::None if state.pending == Some(crate::app::tui::state::Pending::Jump) => {
            marks(state, area, buf, th)
        }
        Overlay::None => {}
        Overlay::Help { first } => help(state, *first, area, buf, th),
        Overlay::Messages { first } => messages(state, *first, area, buf, th),
        Overlay::Picker(p) => picker(p, area, buf, th),
        Overlay::SavePrompt { text } => {
            let r = centered(area, 64, 4);
            Clear.render(r, buf);
            th.block(" Save scenario (Enter save, Esc cancel) ", true)
                .render(r, buf);
            Paragraph::new(vec![Line::from("file:"), Line::from(format!("{text}_"))])
                .render(inner(r), buf);
        }
        Overlay::ConfirmOverwrite { path } => {
            let r = centered(area, 64, 4);
            Clear.render(r, buf);
            th.block(" File exists ", true).render(r, buf);
            Paragraph::new(format!("{path} exists. Overwrite? (y/N)"))
                .wrap(Wrap { trim: true })
                .render(inner(r), buf);
        }
        Overlay::ConfirmQuit => {
            let r = centered(area, 64, 4);
            Clear.render(r, buf);
            th.block(" Unsaved edits ", true).render(r, buf);
            Paragraph::new(
                "The scenario has unsaved edits [+]. Quit anyway? (y/N; q again quits, s saves first)",
            )
            .wrap(Wrap { trim: true })
            .render(inner(r), buf);
        }
        Overlay::ConfirmLoad { name } => {
            let r = centered(area, 64, 5);
            Clear.render(r, buf);
            th.block(" Unsaved edits ", true).render(r, buf);
            Paragraph::new(format!(
                "The scenario has unsaved edits [+]. Load {name} anyway? (y/N; s saves first; u undoes a load)"
            ))
            .wrap(Wrap { trim: true })
            .render(inner(r), buf);
        }
        Overlay::ConfirmExport { paths } => {
            let r = centered(area, 72, paths.len() as u16 + 4);
            Clear.render(r, buf);
            th.block(" Export: files exist ", true).render(r, buf);
            let mut lines: Vec<Line> = paths.iter().map(|p| Line::from(p.as_str())).collect();
            lines.push(Line::from("exist. Overwrite? (y/N)"));
            Paragraph::new(lines)
                .wrap(Wrap { trim: true })
                .render(inner(r), buf);
        }
    }
}

/// The message log: each message wrapped to the popup's width ([`log_lines`]), newest at the
/// bottom, scrolled by lines (a message taller than the popup is read in full by scrolling).
fn messages(state: &State, first: usize, area: Rect, buf: &mut Buffer, th: &Theme) {
    use crate::app::tui::state::{log_lines, log_width};
    let pw = area.width.saturating_sub(4).min(100);
    let all = log_lines(&state.log, log_width(area.width));
    let n = all.len();
    let r = centered(
        area,
        pw,
        (n.max(1) as u16 + 2).min(area.height.saturating_sub(4)),
    );
    Clear.render(r, buf);
    let ir = inner(r);
    let visible = (ir.height as usize).max(1);
    let start = first.min(n.saturating_sub(visible));
    let end = (start + visible).min(n);
    let title = if state.log.is_empty() {
        " Messages (none yet; any key closes) ".to_string()
    } else if n <= visible {
        format!(" Messages ({}; other keys close) ", state.log.len())
    } else {
        format!(
            " Messages, lines {}-{} of {} (j/k PgUp/PgDn scroll, other keys close) ",
            start + 1,
            end,
            n
        )
    };
    th.block(title, true).render(r, buf);
    let shown: Vec<Line> = all[start..end]
        .iter()
        .map(|l| {
            let m = &state.log[l.message];
            let style = th.style(if m.error { Color::Red } else { Color::Green });
            let mark = if l.first && m.error { "! " } else { "  " };
            Line::from(Span::styled(format!("{mark}{}", l.text), style))
        })
        .collect();
    Paragraph::new(shown).render(ir, buf);
}

/// The help's rows that match `filter` (any case; a section heading stays when one of its rows
/// matches); every row for an empty filter.
pub fn filtered_help(state: &State, filter: &str) -> Vec<(String, String)> {
    let rows = help_lines(state);
    let needle = filter.to_lowercase();
    if needle.is_empty() {
        return rows;
    }
    let mut out = Vec::new();
    let mut heading = None;
    for (k, d) in rows {
        if d.is_empty() {
            heading = Some((k, d));
            continue;
        }
        if format!("{k} {d}").to_lowercase().contains(&needle) {
            if let Some(h) = heading.take() {
                out.push(h);
            }
            out.push((k, d));
        }
    }
    out
}

/// The help as drawn in a frame of `area`: its box and its rows, each a key (empty on a
/// description's continuation) and a text; `None` marks a section heading (the key column
/// holds the heading). Descriptions wider than the screen wrap under themselves (never cut).
fn help_rows(state: &State, area: Rect) -> (Rect, usize, Vec<(String, Option<String>)>) {
    let f = &state.help_filter;
    let all = help_lines(state);
    let rows = filtered_help(state, &f.text);
    let kw = rows
        .iter()
        .filter(|(_, d)| !d.is_empty())
        .map(|k| k.0.chars().count())
        .max()
        .unwrap_or(0);
    let dw = rows.iter().map(|k| k.1.chars().count()).max().unwrap_or(0);
    // The box keeps the whole help's width, so filtering does not make it jump.
    let kw = kw.max(
        all.iter()
            .filter(|(_, d)| !d.is_empty())
            .map(|k| k.0.chars().count())
            .max()
            .unwrap_or(0),
    );
    let dw = dw.max(all.iter().map(|k| k.1.chars().count()).max().unwrap_or(0));
    let w = ((kw + 2 + dw + 2) as u16).max(MU_NOTE.len() as u16 + 2);
    // Descriptions wider than the screen wrap under themselves (never cut).
    let w = w.min(area.width);
    let dwrap = (w as usize).saturating_sub(kw + 4).max(10);
    let mut display = Vec::new();
    for (k, d) in &rows {
        if d.is_empty() {
            display.push((k.clone(), None));
            continue;
        }
        for (i, part) in crate::app::tui::state::wrap_words(d, dwrap)
            .into_iter()
            .enumerate()
        {
            let key = if i == 0 { k.as_str() } else { "" };
            display.push((key.to_string(), Some(part)));
        }
    }
    let r = centered(area, w, display.len().max(1) as u16 + 2);
    (r, kw, display)
}

/// The last first row the help can scroll to in a frame of `area` (its last row then at the
/// bottom of the box); 0 when it fits.
pub fn help_last_first(state: &State, area: Rect) -> usize {
    let (r, _, display) = help_rows(state, area);
    display
        .len()
        .saturating_sub(r.height.saturating_sub(2) as usize)
}

fn help(state: &State, first: usize, area: Rect, buf: &mut Buffer, th: &Theme) {
    let f = &state.help_filter;
    let rows = filtered_help(state, &f.text);
    let (r, kw, display) = help_rows(state, area);
    let visible = r.height.saturating_sub(2) as usize;
    let total = display.len();
    let first = first.min(total.saturating_sub(visible));
    let lines: Vec<Line> = display
        .into_iter()
        .skip(first)
        .take(visible)
        .map(|(k, part)| match part {
            None => Line::from(Span::styled(k, th.bold())),
            Some(part) => Line::from(vec![
                Span::styled(format!("{k:<kw$}  "), th.style(Color::Yellow)),
                Span::raw(part),
            ]),
        })
        .collect();
    let title = if f.typing || !f.text.is_empty() {
        let (cursor, keys) = if f.typing {
            ("_", "Enter keeps, Esc clears")
        } else {
            ("", "/ edits, other keys close")
        };
        let n = rows.iter().filter(|(_, d)| !d.is_empty()).count();
        format!(" Keys matching /{}{cursor}: {n} ({keys}) ", f.text)
    } else if visible < total {
        format!(
            " Keys, lines {}-{} of {} (j/k scroll, other keys close) ",
            first + 1,
            (first + visible).min(total),
            total
        )
    } else {
        " Keys (/ filters, other keys close) ".to_string()
    };
    Clear.render(r, buf);
    th.block(title, true).render(r, buf);
    Paragraph::new(lines).render(inner(r), buf);
}

fn picker(p: &Picker, area: Rect, buf: &mut Buffer, th: &Theme) {
    let matches = p.matches();
    // The list, a filter line and the selected entry's full description (wrapped) below.
    let r = centered(
        area,
        area.width.saturating_sub(4).min(110),
        (matches.len().max(1) as u16 + 7)
            .min(area.height.saturating_sub(2))
            .max(8),
    );
    Clear.render(r, buf);
    let mode = if p.list_keys {
        "j k g G move, / types"
    } else {
        "type to filter, Tab list keys"
    };
    th.block(format!(" Presets (Enter load, Esc close; {mode}) "), true)
        .render(r, buf);
    let ir = inner(r);
    if ir.height < 4 {
        return;
    }
    let desc_h = 3u16;
    let list_h = ir.height - 1 - desc_h - 1;
    let cursor = if p.list_keys { "" } else { "_" };
    Paragraph::new(Line::from(vec![
        Span::styled("filter: ", th.bold()),
        Span::raw(format!("{}{cursor}", p.filter)),
        Span::styled(
            format!("  ({} of {})", matches.len(), p.entries.len()),
            th.dim(),
        ),
    ]))
    .render(Rect::new(ir.x, ir.y, ir.width, 1), buf);
    let nw = matches
        .iter()
        .map(|&i| p.entries[i].name.chars().count())
        .max()
        .unwrap_or(0)
        .min(40);
    let visible = list_h as usize;
    let broken = if th.marker == crate::app::tui::Marker::Ascii {
        "x"
    } else {
        "\u{2717}"
    };
    let selected = p.selected.min(matches.len().saturating_sub(1));
    let first = if selected >= visible {
        selected + 1 - visible
    } else {
        0
    };
    let lines: Vec<Line> = matches
        .iter()
        .enumerate()
        .skip(first)
        .take(visible)
        .map(|(k, &i)| {
            let e = &p.entries[i];
            let mark = if k == selected { '>' } else { ' ' };
            // A file that does not load: marked, dimmed, its reason as the description.
            let text = match e.problem {
                Some(_) => format!("{mark}{:<nw$} {broken} {}", e.name, e.description),
                None => format!("{mark}{:<nw$}  {}", e.name, e.description),
            };
            let style = match (k == selected && th.color, e.problem.is_some()) {
                (true, _) => Style::default().add_modifier(Modifier::REVERSED),
                (false, true) => th.dim(),
                (false, false) => Style::default(),
            };
            Line::from(Span::styled(text, style))
        })
        .collect();
    if lines.is_empty() {
        Paragraph::new(Span::styled("no preset matches the filter", th.dim()))
            .render(Rect::new(ir.x, ir.y + 1, ir.width, 1), buf);
    }
    Paragraph::new(lines).render(Rect::new(ir.x, ir.y + 1, ir.width, list_h), buf);
    let sep_y = ir.y + 1 + list_h;
    let rule = if th.marker == crate::app::tui::Marker::Ascii {
        "-"
    } else {
        "\u{2500}"
    };
    Paragraph::new(rule.repeat(ir.width as usize))
        .style(th.dim())
        .render(Rect::new(ir.x, sep_y, ir.width, 1), buf);
    if let Some(e) = p.selected_entry() {
        Paragraph::new(format!("{}: {}", e.name, e.description))
            .wrap(Wrap { trim: true })
            .render(Rect::new(ir.x, sep_y + 1, ir.width, desc_h), buf);
    }
}

/// The bookmarks while `'` waits for a letter: each letter with its (delta, epsilon).
fn marks(state: &State, area: Rect, buf: &mut Buffer, th: &Theme) {
    let marks = &state.scenario.bookmarks;
    if marks.is_empty() {
        return;
    }
    let num = crate::app::tui::fields::num;
    let rows: Vec<(String, String)> = marks
        .iter()
        .map(|b| {
            let at = format!("  delta {}, epsilon {}", num(b.delta), num(b.epsilon));
            (b.name.clone(), at)
        })
        .collect();
    let title = " Marks (letter jumps, other keys cancel) ";
    let w = rows
        .iter()
        .map(|(k, at)| k.chars().count() + at.chars().count())
        .max()
        .unwrap_or(0)
        .max(title.len()) as u16
        + 2;
    let r = centered(area, w, rows.len() as u16 + 2);
    Clear.render(r, buf);
    th.block(title, true).render(r, buf);
    let lines: Vec<Line> = rows
        .into_iter()
        .map(|(k, at)| {
            Line::from(vec![
                Span::styled(k, th.style(Color::LightYellow).patch(th.bold())),
                Span::raw(at),
            ])
        })
        .collect();
    Paragraph::new(lines).render(inner(r), buf);
}
