//! Modal overlays: the `?` help listing every key, the preset picker, the save prompt and the
//! overwrite confirmation.

use super::Theme;
use crate::app::tui::layout::inner;
use crate::app::tui::state::{Overlay, State};
use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use ratatui::style::{Color, Modifier, Style};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Clear, Paragraph, Widget, Wrap};

/// Every key of the TUI: (keys, what they do). The help overlay and the README show this.
pub const KEYS: &[(&str, &str)] = &[
    ("?", "toggle this help"),
    ("q / Ctrl-C", "quit"),
    ("Tab", "focus chart <-> params (shown below 100 cols)"),
    (
        "arrows / h j k l",
        "chart: move cursor; params: select, nudge",
    ),
    (
        "Shift+arrows / H J K L",
        "chart: fine cursor step; params: coarse nudge",
    ),
    ("Enter", "params: type a value (Enter accept, Esc cancel)"),
    ("mouse click", "place the chart cursor; select a parameter"),
    ("+ / -", "zoom in / out around the cursor"),
    ("Ctrl+arrows, [ ] { }", "pan the chart window"),
    ("0", "reset the window to the preset's"),
    ("c / C", "chart layer: next / previous (heat maps)"),
    ("1 / 2 / 3", "toggle homogeneous / forced / nonlinear"),
    ("v", "trajectory: psi(tau) <-> phase portrait"),
    ("8", "sleigh mode: (u, thetadot) figure-8"),
    ("p", "preset picker (built-ins and user files)"),
    ("s", "save the scenario to a TOML file"),
    ("Esc", "clear the status message"),
];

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
        Overlay::None => {}
        Overlay::Help => {
            let kw = KEYS.iter().map(|k| k.0.len()).max().unwrap_or(0);
            let lines: Vec<Line> = KEYS
                .iter()
                .map(|(k, d)| {
                    Line::from(vec![
                        Span::styled(format!("{k:<kw$}  "), th.style(Color::Yellow)),
                        Span::raw(*d),
                    ])
                })
                .collect();
            let w = (kw + 52) as u16;
            let r = centered(area, w, KEYS.len() as u16 + 2);
            Clear.render(r, buf);
            th.block(" Keys (any key closes) ", true).render(r, buf);
            Paragraph::new(lines).render(inner(r), buf);
        }
        Overlay::Picker { entries, selected } => {
            let h = (entries.len() as u16 + 2)
                .min(area.height.saturating_sub(2))
                .max(3);
            let r = centered(area, area.width.saturating_sub(4).min(110), h);
            let nw = entries
                .iter()
                .map(|e| e.name.len())
                .max()
                .unwrap_or(0)
                .min(40);
            Clear.render(r, buf);
            th.block(" Presets (Enter load, Esc close) ", true)
                .render(r, buf);
            let ir = inner(r);
            let visible = ir.height as usize;
            let first = if *selected >= visible {
                selected + 1 - visible
            } else {
                0
            };
            let lines: Vec<Line> = entries
                .iter()
                .enumerate()
                .skip(first)
                .take(visible)
                .map(|(i, e)| {
                    let mark = if i == *selected { '>' } else { ' ' };
                    let text = format!("{mark}{:<nw$}  {}", e.name, e.description);
                    let style = if i == *selected && th.color {
                        Style::default().add_modifier(Modifier::REVERSED)
                    } else {
                        Style::default()
                    };
                    Line::from(Span::styled(text, style))
                })
                .collect();
            Paragraph::new(lines).render(ir, buf);
        }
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
    }
}
