//! Drawing: `view(state, frame, opts)` is a deterministic function of the state, the frame size
//! and the options. Nothing time-dependent is drawn unless `state.interactive`.

pub mod chart;
pub mod heatmap;
pub mod overlay;
pub mod params;
pub mod plot;
pub mod readout;
pub mod trajectory;

use super::layout::{self, MIN_HEIGHT, MIN_WIDTH};
use super::state::State;
use super::{ColorDepth, Marker, ThemeName, TuiOptions};
use crate::app::colormap::{self, ColorMap, Palette, Rgb};
use ratatui::Frame;
use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use ratatui::style::{Color, Modifier, Style};
use ratatui::symbols::border;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Paragraph, Widget, Wrap};

/// ASCII-only borders for `--marker ascii`.
pub const ASCII_BORDER: border::Set = border::Set {
    top_left: "+",
    top_right: "+",
    bottom_left: "+",
    bottom_right: "+",
    vertical_left: "|",
    vertical_right: "|",
    horizontal_top: "-",
    horizontal_bottom: "-",
};

/// Colours and glyph choices derived from the options.
#[derive(Debug, Clone, Copy)]
pub struct Theme {
    /// Colours on.
    pub color: bool,
    /// How many colours.
    pub depth: ColorDepth,
    /// Plot marker.
    pub marker: Marker,
    /// Which colours (the configuration's theme).
    pub theme: ThemeName,
}

impl Theme {
    /// From the options.
    pub fn new(opts: &TuiOptions) -> Self {
        Self {
            color: opts.color.on(),
            depth: opts.color,
            marker: opts.marker,
            theme: ThemeName::Default,
        }
    }

    /// The heat maps' ramp: viridis, or cividis in the Okabe-Ito theme.
    pub fn heat_palette(&self) -> Palette {
        match self.theme {
            ThemeName::Default => Palette::Viridis,
            ThemeName::OkabeIto => Palette::Cividis,
        }
    }

    /// An RGB colour at this depth: itself, the nearest xterm-256 colour, or `ansi16`
    /// (Reset without colour).
    pub fn rgb(&self, c: Rgb, ansi16: Color) -> Color {
        match self.depth {
            ColorDepth::None => Color::Reset,
            ColorDepth::TrueColor => Color::Rgb(c.r, c.g, c.b),
            ColorDepth::Ansi256 => Color::Indexed(colormap::xterm256(c)),
            ColorDepth::Ansi16 => ansi16,
        }
    }

    /// The terminal colour of a colour-map position: 24-bit, the nearest xterm-256 colour, or
    /// the 16-colour ramp ordered by lightness (Reset without colour).
    pub fn heat(&self, map: &ColorMap, t: f64) -> Color {
        match self.depth {
            ColorDepth::None => Color::Reset,
            ColorDepth::TrueColor => {
                let c = map.rgb_at(t);
                Color::Rgb(c.r, c.g, c.b)
            }
            ColorDepth::Ansi256 => Color::Indexed(colormap::xterm256(map.rgb_at(t))),
            ColorDepth::Ansi16 => Color::Indexed(colormap::ansi16_by_lightness(t)),
        }
    }

    /// The colour, or the terminal default without colours.
    pub fn fg(&self, c: Color) -> Color {
        if self.color { c } else { Color::Reset }
    }

    /// Foreground style.
    pub fn style(&self, c: Color) -> Style {
        if self.color {
            Style::default().fg(c)
        } else {
            Style::default()
        }
    }

    /// Style for dimmed (stale) content.
    pub fn dim(&self) -> Style {
        if self.color {
            Style::default().fg(Color::DarkGray)
        } else {
            Style::default()
        }
    }

    /// A bordered pane; `focused` highlights the border.
    pub fn block<'a>(&self, title: impl Into<Line<'a>>, focused: bool) -> Block<'a> {
        let b = Block::bordered().title(title);
        let b = if self.marker == Marker::Ascii {
            b.border_set(ASCII_BORDER)
        } else if focused {
            b.border_set(border::THICK)
        } else {
            b
        };
        if focused && self.color {
            b.border_style(Style::default().fg(Color::Cyan))
        } else {
            b
        }
    }

    /// Bold when colours are on (no visible attribute otherwise).
    pub fn bold(&self) -> Style {
        if self.color {
            Style::default().add_modifier(Modifier::BOLD)
        } else {
            Style::default()
        }
    }
}

/// Draw the whole screen.
pub fn view(state: &State, frame: &mut Frame, opts: &TuiOptions) {
    let area = frame.area();
    draw(state, area, frame.buffer_mut(), opts);
}

/// Draw the whole screen into a buffer (the frame's area is `area`).
pub fn draw(state: &State, area: Rect, buf: &mut Buffer, opts: &TuiOptions) {
    let th = Theme {
        theme: state.settings.theme,
        ..Theme::new(opts)
    };
    let params_focused = state.focus == super::state::Focus::Params;
    let Some(p) = layout::panes(area.width, area.height, params_focused) else {
        too_small(area, buf);
        return;
    };
    let p = offset(p, area);
    if p.params.width > 0 {
        params::draw(state, p.params, buf, &th);
    }
    chart::draw(state, p.chart, buf, &th);
    if p.trajectory.width > 0 {
        trajectory::draw(state, p.trajectory, buf, &th);
    }
    readout::draw(state, p.readout, buf, &th);
    status(state, p.status, buf, &th);
    overlay::draw(state, area, buf, &th);
}

fn offset(mut p: layout::Panes, area: Rect) -> layout::Panes {
    for r in [
        &mut p.params,
        &mut p.chart,
        &mut p.trajectory,
        &mut p.readout,
        &mut p.status,
    ] {
        r.x += area.x;
        r.y += area.y;
    }
    p
}

fn too_small(area: Rect, buf: &mut Buffer) {
    let msg = format!(
        "terminal too small (need {MIN_WIDTH}x{MIN_HEIGHT}, have {}x{})",
        area.width, area.height
    );
    Paragraph::new(msg)
        .wrap(Wrap { trim: true })
        .render(area, buf);
}

/// Chart status text: "done", "coarse", "computing 45%", "error".
pub fn chart_status(state: &State) -> String {
    match (&state.chart.value, state.chart.pending) {
        (Some(Err(_)), false) => "chart failed".into(),
        (Some(Ok(_)) | None, false) => "chart done".into(),
        (_, true) => {
            let pct = (100 * state.progress.done)
                .checked_div(state.progress.total)
                .unwrap_or(0);
            let what = if state.chart_job.as_ref().is_some_and(|k| k.layers.full) {
                "full model"
            } else {
                "chart"
            };
            let pass = if state.progress.coarse {
                format!("{what} coarse {pct}%")
            } else {
                format!("{what} {pct}%")
            };
            // A full-model sweep: the time left, estimated from the grid and the per-point
            // cost (interactive only: a rendered frame shows nothing time-dependent).
            match state.full_sweep_left().filter(|_| state.interactive) {
                Some(left) => format!("{pass}, {} left", super::state::duration_text(left)),
                None => pass,
            }
        }
    }
}

/// `text` cut to `width` characters, ending in an ellipsis when cut (`...` in ascii mode).
pub fn ellipsize(text: &str, width: usize, ascii: bool) -> String {
    if text.chars().count() <= width {
        return text.to_string();
    }
    let dots = if ascii { "..." } else { "\u{2026}" };
    let keep = width.saturating_sub(dots.chars().count());
    let mut out: String = text.chars().take(keep).collect();
    out.push_str(dots);
    out
}

/// The key hints for what has the keys now (longest first; the status line shows the longest
/// that fits): the open overlay or prompt, a value or search being typed, or the focused pane
/// (the chart's keys; or the selected field's description and unit and what its keys do).
fn hints(state: &State) -> Vec<String> {
    use super::fields::FieldId;
    use super::state::{Focus, Overlay, Pending};
    let v = |xs: &[&str]| xs.iter().map(|x| x.to_string()).collect::<Vec<_>>();
    match &state.overlay {
        Overlay::None => {}
        Overlay::Help { .. } if state.help_filter.typing => {
            return v(&[
                "| type to filter  Enter keep  Esc clear ",
                "| Enter keep  Esc clear ",
            ]);
        }
        Overlay::Help { .. } => {
            return v(&[
                "| / filter  j k PageUp PageDown scroll  other keys close ",
                "| / filter  j k scroll ",
            ]);
        }
        Overlay::Messages { .. } => {
            return v(&[
                "| j k PageUp PageDown scroll  other keys close ",
                "| j k scroll ",
            ]);
        }
        Overlay::Picker(p) if p.list_keys => {
            return v(&[
                "| j k move  g G first/last  / type  Enter load  Esc close ",
                "| j k move  Enter load  Esc close ",
            ]);
        }
        Overlay::Picker(_) => {
            return v(&[
                "| type to filter  arrows move  Enter load  Esc close  Tab list keys ",
                "| type to filter  Enter load  Esc close ",
            ]);
        }
        Overlay::SavePrompt { .. } => {
            return v(&[
                "| Enter save  Esc cancel  Ctrl-U clear ",
                "| Enter save  Esc cancel ",
            ]);
        }
        Overlay::ConfirmQuit => return v(&["| y quit  n stay  s save first ", "| y/N "]),
        Overlay::ConfirmLoad { .. } => {
            return v(&["| y load  n keep the edits  s save first ", "| y/N "]);
        }
        Overlay::ConfirmOverwrite { .. } | Overlay::ConfirmExport { .. } => {
            return v(&["| y overwrite  n keep the files ", "| y/N "]);
        }
    }
    let field = || super::field_help::hint(&state.scenario, state.selected_field());
    if state.edit.is_some() {
        let id = state.selected_field();
        let label = super::fields::label(&state.scenario, id);
        let range = super::fields::valid_range(id);
        return vec![
            format!("| Enter accept  Esc cancel  Ctrl-U clear | {label}: {range} "),
            format!("| Enter accept  Esc cancel | {range} "),
            "| Enter accept  Esc cancel ".into(),
        ];
    }
    if let Some(f) = &state.find {
        return vec![
            format!("| find: {}_  Enter keep  Esc return | {} ", f.text, field()),
            format!("| find: {}_  Enter keep  Esc return ", f.text),
            format!("| find: {}_ ", f.text),
        ];
    }
    match state.pending {
        Some(Pending::Mark) => {
            return v(&["| a-z: the mark's letter  other keys cancel ", "| a-z "]);
        }
        Some(Pending::Jump) => {
            return v(&["| a-z: jump to that mark  other keys cancel ", "| a-z "]);
        }
        None => {}
    }
    let files = if state.save_refusal.is_some() {
        // No `s` and `e` where they cannot work (a server without --allow-save).
        ""
    } else {
        "  s save  e export"
    };
    match state.focus {
        Focus::Chart => {
            let layer = super::fields::layer_name(state.scenario.chart.layer);
            vec![
                format!(
                    "| ? help  hjkl move  HJKL x10  +- zoom  [] pan  c layer ({layer})  m/' marks  Tab params  p presets{files}  u undo  q quit "
                ),
                format!(
                    "| ? help  hjkl move  +- zoom  c layer ({layer})  Tab params  p presets  u undo  q quit "
                ),
                format!("| ? help  c layer ({layer})  Tab params  p presets  q quit "),
                "| ? help  c layer  Tab params  p presets  q quit ".to_string(),
                "| ? help  Tab params  p presets  q quit ".to_string(),
                "| ? help  q quit ".to_string(),
                "| ? help ".to_string(),
            ]
        }
        Focus::Params => {
            let id = state.selected_field();
            let keys = match id {
                FieldId::XAxis | FieldId::YAxis => "h l next/prev axis",
                FieldId::Layer => "h l or c: layer",
                FieldId::Mode | FieldId::AddedMass => "h l switch",
                FieldId::OverlayCurves | FieldId::OverlayXiZero => "h l on/off",
                _ => "h l nudge  H L x10  Enter type",
            };
            vec![
                format!("| {}  | {keys}  j k g G / select  Tab chart ", field()),
                format!("| {}  | {keys}  Tab chart ", field()),
                format!("| {} ", field()),
            ]
        }
    }
}

fn status(state: &State, area: Rect, buf: &mut Buffer, th: &Theme) {
    let mode = match state.scenario.mode {
        crate::app::scenario::Mode::Sleigh => "sleigh",
        crate::app::scenario::Mode::Hill => "hill",
    };
    let modified = if state.modified() { " [+]" } else { "" };
    let head = format!(" {}{modified} ", state.preset_name);
    let mid = format!("| {mode} | {} ", chart_status(state));
    let timing = if state.interactive {
        // Last compute times: interactive only, never in a rendered frame.
        let t = &state.timings;
        let ms = |v: Option<f64>| v.map(|x| format!("{x:.0}")).unwrap_or("-".into());
        let point = match (t.readout_ms, t.trajectory_ms) {
            (Some(a), Some(b)) => Some(a + b),
            (a, b) => a.or(b),
        };
        format!("| chart {} ms, point {} ms", ms(t.chart_ms), ms(point))
    } else {
        String::new()
    };
    let width = area.width as usize;
    let room = width.saturating_sub(head.chars().count() + mid.chars().count());
    let mut spans = vec![Span::styled(head, th.bold()), Span::raw(mid)];
    let ascii = th.marker == super::Marker::Ascii;
    match &state.message {
        Some(m) => {
            // A message cut to fit says where the rest is.
            let full = format!("| {} ", m.text);
            let text = if full.chars().count() > room && room > 20 {
                format!("{}(! log)", ellipsize(&full, room - 7, ascii))
            } else {
                ellipsize(&full, room, ascii)
            };
            spans.push(Span::styled(
                text,
                th.style(if m.error { Color::Red } else { Color::Green }),
            ))
        }
        None => {
            // The longest key hint that fits beside the timings; while typing, the longest
            // that fits at all (the timings go first, never the field's valid range).
            let hs = hints(state);
            let n = hs.len();
            let room_h = if state.edit.is_some() {
                room
            } else {
                room.saturating_sub(timing.chars().count())
            };
            let fits = |w: usize| {
                hs.iter()
                    .take(n.saturating_sub(1))
                    .find(|h| h.chars().count() <= w)
            };
            // Beside the timings when a hint with keys fits there; else without them.
            let h = fits(room_h)
                .or_else(|| fits(room))
                .or(hs.last())
                .map(|h| ellipsize(h, room, ascii))
                .unwrap_or_default();
            let room_left = room.saturating_sub(h.chars().count());
            spans.push(Span::styled(h, th.dim()));
            if room_left >= timing.chars().count() {
                spans.push(Span::styled(timing, th.dim()));
            }
            Paragraph::new(Line::from(spans)).render(area, buf);
            return;
        }
    }
    Paragraph::new(Line::from(spans)).render(area, buf);
}
