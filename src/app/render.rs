//! Headless rendering: the frame the explorer shows for a scenario once all its background work
//! has finished (what `sleigh-roll render` prints and the snapshot tests check), as plain or
//! ANSI-coloured text. Deterministic: compute times are zeroed and nothing time-dependent is drawn.

use crate::app::scenario::Scenario;
use crate::app::tui::TuiOptions;
use crate::app::tui::engine::{AnalysisEngine, Engine};
use crate::app::tui::jobs::run_sync;
use crate::app::tui::state::State;
use crate::app::tui::update::start;

/// Draw the frame the TUI would show for this state once all background work has finished:
/// `height` lines of exactly `width` columns, `\n`-separated (no trailing newline): plain text, or
/// ANSI-coloured (SGR codes, each line ending with a reset) when `opts.color` is on.
/// `cursor` is (delta, epsilon); `None` keeps the scenario's cursor. Nothing time-dependent is drawn.
pub fn render_frame(
    scenario: &Scenario,
    preset_name: &str,
    width: u16,
    height: u16,
    cursor: Option<(f64, f64)>,
    opts: &TuiOptions,
) -> anyhow::Result<String> {
    render_report(scenario, preset_name, width, height, cursor, opts).map(|r| r.0)
}

/// [`render_frame`], and the analysis errors the frame shows (a failed chart, curves, readout or
/// trajectory job, as `"chart: message"`; empty when every job succeeded).
pub fn render_report(
    scenario: &Scenario,
    preset_name: &str,
    width: u16,
    height: u16,
    cursor: Option<(f64, f64)>,
    opts: &TuiOptions,
) -> anyhow::Result<(String, Vec<String>)> {
    let engine = AnalysisEngine;
    let s = settled_state(&engine, scenario, preset_name, width, height, cursor)?;
    let mut errors = Vec::new();
    let mut note = |what: &str, e: Option<&String>| {
        if let Some(e) = e {
            errors.push(format!("{what}: {e}"));
        }
    };
    note(
        "chart",
        s.chart.value.as_ref().and_then(|r| r.as_ref().err()),
    );
    note(
        "curves",
        s.curves.value.as_ref().and_then(|r| r.as_ref().err()),
    );
    note(
        "readout",
        s.readout.value.as_ref().and_then(|r| r.as_ref().err()),
    );
    note(
        "trajectory",
        s.trajectory.value.as_ref().and_then(|r| r.as_ref().err()),
    );
    let frame = if opts.color.on() {
        frame_ansi(&s, width, height, opts)
    } else {
        frame_text(&s, width, height, opts)
    };
    Ok((frame, errors))
}

/// Render a buffer as plain text: `height` lines of `width` columns joined by `\n`.
pub fn buffer_text(buf: &ratatui::buffer::Buffer) -> String {
    let a = buf.area;
    let mut out = String::with_capacity((a.width as usize + 1) * a.height as usize);
    for y in a.y..a.y + a.height {
        if y > a.y {
            out.push('\n');
        }
        for x in a.x..a.x + a.width {
            let s = buf[(x, y)].symbol();
            out.push_str(if s.is_empty() { " " } else { s });
        }
    }
    out
}

/// The buffer as ANSI-coloured text (SGR codes; lines `\n`-separated, each ending with a
/// reset): what `render --color always` prints, for colour snapshots.
pub fn buffer_ansi(buf: &ratatui::buffer::Buffer) -> String {
    use ratatui::style::{Color, Modifier};
    fn code(c: Color, fg: bool) -> String {
        let base = if fg { 30 } else { 40 };
        match c {
            Color::Reset => format!("{}", base + 9),
            Color::Rgb(r, g, b) => format!("{};2;{r};{g};{b}", base + 8),
            Color::Indexed(i) => format!("{};5;{i}", base + 8),
            named => {
                let i = match named {
                    Color::Black => 0,
                    Color::Red => 1,
                    Color::Green => 2,
                    Color::Yellow => 3,
                    Color::Blue => 4,
                    Color::Magenta => 5,
                    Color::Cyan => 6,
                    Color::Gray => 7,
                    Color::DarkGray => 8,
                    Color::LightRed => 9,
                    Color::LightGreen => 10,
                    Color::LightYellow => 11,
                    Color::LightBlue => 12,
                    Color::LightMagenta => 13,
                    Color::LightCyan => 14,
                    _ => 15,
                };
                if i < 8 {
                    format!("{}", base + i)
                } else {
                    format!("{}", base + 60 + i - 8)
                }
            }
        }
    }
    let a = buf.area;
    let mut out = String::new();
    for y in a.y..a.y + a.height {
        if y > a.y {
            out.push('\n');
        }
        let mut cur = None;
        for x in a.x..a.x + a.width {
            let cell = &buf[(x, y)];
            let bold = cell.modifier.contains(Modifier::BOLD);
            let style = (cell.fg, cell.bg, bold);
            if cur != Some(style) {
                let b = if bold { "1;" } else { "" };
                out.push_str(&format!(
                    "\x1b[0;{b}{};{}m",
                    code(cell.fg, true),
                    code(cell.bg, false)
                ));
                cur = Some(style);
            }
            let s = cell.symbol();
            out.push_str(if s.is_empty() { " " } else { s });
        }
        out.push_str("\x1b[0m");
    }
    out
}

/// The settled state for a scenario: all background work run to completion.
pub fn settled_state(
    engine: &dyn Engine,
    scenario: &Scenario,
    preset_name: &str,
    width: u16,
    height: u16,
    cursor: Option<(f64, f64)>,
) -> anyhow::Result<State> {
    scenario
        .validate()
        .map_err(|e| anyhow::anyhow!(e.to_string()))?;
    let mut s = State::new(scenario.clone(), preset_name, (width, height));
    if let Some(c) = cursor {
        s.cursor = c;
        s.clamp_cursor();
    }
    let (s, cmds) = start(s);
    Ok(run_sync(engine, s, cmds))
}

/// Draw a state into a `width` x `height` buffer.
pub fn frame_buffer(
    state: &State,
    width: u16,
    height: u16,
    opts: &TuiOptions,
) -> ratatui::buffer::Buffer {
    let area = ratatui::layout::Rect::new(0, 0, width, height);
    let mut buf = ratatui::buffer::Buffer::empty(area);
    crate::app::tui::view::draw(state, area, &mut buf, opts);
    buf
}

/// Draw a state into a `width` x `height` plain-text frame (colours dropped).
pub fn frame_text(state: &State, width: u16, height: u16, opts: &TuiOptions) -> String {
    buffer_text(&frame_buffer(state, width, height, opts))
}

/// Draw a state into a `width` x `height` ANSI-coloured frame ([`buffer_ansi`]).
pub fn frame_ansi(state: &State, width: u16, height: u16, opts: &TuiOptions) -> String {
    buffer_ansi(&frame_buffer(state, width, height, opts))
}
