//! A ratatui backend that writes fewer bytes per frame than `CrosstermBackend` for the same
//! cells (bytes per cursor move matter over SSH).
//!
//! ratatui's diffing already sends only the cells that changed; how they are written is up to
//! the backend. `CrosstermBackend` positions every run of changed cells with an absolute
//! `CSI row;col H` (8 bytes) and sets foreground *and* background (`CSI 38;5;6;49m`, 12 bytes)
//! whenever either changes. [`LeanBackend`] writes the same cells, and the screen looks the
//! same, but:
//!
//! - on the same row it moves forward with `CSI n C` (3-4 bytes), or reprints the few unchanged
//!   cells in between when that is shorter (it keeps a copy of what the screen shows);
//! - it sets only the attributes that change, in one `CSI ... m`, with the short codes of the
//!   16 named colours (`CSI 36m`, also for `Indexed(0..16)`, which 16-colour terminals that lack
//!   `38;5` understand too);
//! - a blank keeps the foreground, bold and dim of the cell before it (a space shows none of
//!   them), so the gaps of a coloured curve need no codes;
//! - it resets the attributes once at the end of a frame, and only when they are not the
//!   defaults already.
//!
//! Everything else (cursor, clearing, size) is `CrosstermBackend`'s.

use ratatui::backend::{Backend, ClearType, CrosstermBackend, WindowSize};
use ratatui::buffer::{Cell, CellDiffOption};
use ratatui::layout::{Position, Size};
use ratatui::style::{Color, Modifier};
use ratatui::text::Span;
use std::io::{self, Write};

/// The attributes a cell is written with.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Pen {
    fg: Color,
    bg: Color,
    modifier: Modifier,
}

impl Pen {
    const DEFAULT: Pen = Pen {
        fg: Color::Reset,
        bg: Color::Reset,
        modifier: Modifier::empty(),
    };

    fn of(cell: &Cell) -> Pen {
        Pen {
            fg: cell.fg,
            bg: cell.bg,
            modifier: cell.modifier,
        }
    }

    /// The attributes to write `cell` with when the terminal has `self`: the cell's, except that
    /// a blank shows no foreground colour, bold or dim, so those stay as they are (no codes to
    /// switch them off and on again around the gaps of a curve).
    fn for_cell(self, cell: &Cell) -> Pen {
        let want = Pen::of(cell);
        let shows_on_blank = Modifier::UNDERLINED | Modifier::REVERSED | Modifier::CROSSED_OUT;
        if cell.symbol() == " "
            && !want.modifier.intersects(shows_on_blank)
            && !self.modifier.intersects(shows_on_blank)
        {
            Pen {
                fg: self.fg,
                bg: want.bg,
                modifier: self.modifier,
            }
        } else {
            want
        }
    }
}

/// SGR parameters of a colour: foreground when `fg`, else background.
fn color_params(c: Color, fg: bool, out: &mut Vec<String>) {
    let base = |n: u8| {
        // 30-37 / 40-47 for the first eight, 90-97 / 100-107 for the bright eight.
        let (normal, bright) = if fg { (30, 90) } else { (40, 100) };
        if n < 8 {
            (normal + n as u16).to_string()
        } else {
            (bright + (n - 8) as u16).to_string()
        }
    };
    let p = match c {
        Color::Reset => (if fg { "39" } else { "49" }).to_string(),
        Color::Black => base(0),
        Color::Red => base(1),
        Color::Green => base(2),
        Color::Yellow => base(3),
        Color::Blue => base(4),
        Color::Magenta => base(5),
        Color::Cyan => base(6),
        Color::Gray => base(7),
        Color::DarkGray => base(8),
        Color::LightRed => base(9),
        Color::LightGreen => base(10),
        Color::LightYellow => base(11),
        Color::LightBlue => base(12),
        Color::LightMagenta => base(13),
        Color::LightCyan => base(14),
        Color::White => base(15),
        Color::Indexed(n) if n < 16 => base(n),
        Color::Indexed(n) => format!("{};5;{n}", if fg { 38 } else { 48 }),
        Color::Rgb(r, g, b) => format!("{};2;{r};{g};{b}", if fg { 38 } else { 48 }),
    };
    out.push(p);
}

/// The SGR sequence that changes the terminal's attributes from `from` to `to` ("" when equal).
/// Modifiers are switched off and on as crossterm does (22 ends both bold and dim).
fn sgr(from: Pen, to: Pen) -> String {
    if from == to {
        return String::new();
    }
    let mut p: Vec<String> = Vec::new();
    if from.modifier != to.modifier {
        let removed = from.modifier - to.modifier;
        let added = to.modifier - from.modifier;
        let mut readd = Modifier::empty();
        if removed.intersects(Modifier::BOLD | Modifier::DIM) {
            p.push("22".into());
            // 22 also ends the one of bold / dim that stays.
            readd |= to.modifier & (Modifier::BOLD | Modifier::DIM);
        }
        for (m, code) in [
            (Modifier::ITALIC, "23"),
            (Modifier::UNDERLINED, "24"),
            (Modifier::REVERSED, "27"),
            (Modifier::HIDDEN, "28"),
            (Modifier::CROSSED_OUT, "29"),
        ] {
            if removed.contains(m) {
                p.push(code.into());
            }
        }
        if removed.intersects(Modifier::SLOW_BLINK | Modifier::RAPID_BLINK) {
            p.push("25".into());
            readd |= to.modifier & (Modifier::SLOW_BLINK | Modifier::RAPID_BLINK);
        }
        for (m, code) in [
            (Modifier::BOLD, "1"),
            (Modifier::DIM, "2"),
            (Modifier::ITALIC, "3"),
            (Modifier::UNDERLINED, "4"),
            (Modifier::SLOW_BLINK, "5"),
            (Modifier::RAPID_BLINK, "6"),
            (Modifier::REVERSED, "7"),
            (Modifier::HIDDEN, "8"),
            (Modifier::CROSSED_OUT, "9"),
        ] {
            if (added | readd).contains(m) {
                p.push(code.into());
            }
        }
    }
    if from.fg != to.fg {
        color_params(to.fg, true, &mut p);
    }
    if from.bg != to.bg {
        color_params(to.bg, false, &mut p);
    }
    format!("\x1b[{}m", p.join(";"))
}

/// Columns a symbol occupies when the terminal and ratatui surely agree on it: 1 for a single
/// printable narrow character, None otherwise (wide, zero-width, control).
fn narrow(sym: &str) -> bool {
    let mut chars = sym.chars();
    matches!((chars.next(), chars.next()), (Some(c), None) if !c.is_control())
        && Span::raw(sym).width() == 1
}

/// What the screen shows, as far as the frames written say (None: unknown, e.g. after a partial
/// clear): row-major, grown on demand, blank beyond what was written.
#[derive(Debug, Default)]
struct Screen {
    width: usize,
    cells: Vec<Cell>,
}

impl Screen {
    fn get(&self, x: u16, y: u16) -> Option<&Cell> {
        let (x, y) = (x as usize, y as usize);
        (x < self.width)
            .then(|| self.cells.get(y * self.width + x))
            .flatten()
    }

    fn set(&mut self, x: u16, y: u16, cell: &Cell) {
        let (x, y) = (x as usize, y as usize);
        if x >= self.width {
            // Widen: re-lay the rows out at the new width.
            let w = (x + 1).max(2 * self.width).max(128);
            let rows = self.cells.len().checked_div(self.width).unwrap_or(0);
            let mut cells = vec![Cell::default(); w * rows];
            for r in 0..rows {
                for c in 0..self.width {
                    cells[r * w + c] = self.cells[r * self.width + c].clone();
                }
            }
            self.width = w;
            self.cells = cells;
        }
        let i = y * self.width + x;
        if i >= self.cells.len() {
            self.cells.resize((y + 1) * self.width, Cell::default());
        }
        self.cells[i] = cell.clone();
    }
}

/// A ratatui backend over crossterm that writes the changed cells with fewer bytes (see the
/// module documentation). The screen it ends up showing is the same as `CrosstermBackend`'s.
pub struct LeanBackend<W: Write> {
    inner: CrosstermBackend<W>,
    /// What the screen shows (None once unknown, until a full clear).
    screen: Option<Screen>,
}

impl<W: Write> LeanBackend<W> {
    /// A backend writing to `writer`, on a screen assumed blank (as ratatui assumes).
    pub fn new(writer: W) -> Self {
        Self {
            inner: CrosstermBackend::new(writer),
            screen: Some(Screen::default()),
        }
    }
}

impl<W: Write> Write for LeanBackend<W> {
    /// Bytes written here bypass the record of the screen: only mode switches and a full clear
    /// followed by a redraw (as after Ctrl-Z) belong here.
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        self.inner.write(buf)
    }

    fn flush(&mut self) -> io::Result<()> {
        Write::flush(&mut self.inner)
    }
}

/// The bytes of one frame's changed cells, given what the screen shows (`screen`, updated).
fn encode<'a>(
    content: impl Iterator<Item = (u16, u16, &'a Cell)>,
    screen: &mut Option<Screen>,
) -> Vec<u8> {
    let mut out: Vec<u8> = Vec::new();
    let mut pen = Pen::DEFAULT;
    // Where the terminal's cursor is, when known.
    let mut at: Option<(u16, u16)> = None;
    for (x, y, cell) in content {
        match at {
            Some((cx, cy)) if cy == y && cx == x => {}
            Some((cx, cy)) if cy == y && cx < x => {
                // Forward on the same row: `CSI n C`, or reprint the cells in between when
                // the screen record has them and that is shorter.
                let n = x - cx;
                let forward = if n == 1 {
                    "\x1b[C".to_string()
                } else {
                    format!("\x1b[{n}C")
                };
                let cost_forward = forward.len() + sgr(pen, pen.for_cell(cell)).len();
                let reprint = screen.as_ref().and_then(|s| {
                    let mut bytes = String::new();
                    let mut p = pen;
                    for gx in cx..x {
                        let g = s.get(gx, y).cloned().unwrap_or_default();
                        if g.diff_option != CellDiffOption::None || !narrow(g.symbol()) {
                            return None;
                        }
                        let gp = p.for_cell(&g);
                        bytes.push_str(&sgr(p, gp));
                        bytes.push_str(g.symbol());
                        p = gp;
                        if bytes.len() >= cost_forward {
                            return None;
                        }
                    }
                    (bytes.len() + sgr(p, p.for_cell(cell)).len() < cost_forward)
                        .then_some((bytes, p))
                });
                match reprint {
                    Some((bytes, p)) => {
                        out.extend_from_slice(bytes.as_bytes());
                        pen = p;
                    }
                    None => out.extend_from_slice(forward.as_bytes()),
                }
            }
            _ => out.extend_from_slice(format!("\x1b[{};{}H", y + 1, x + 1).as_bytes()),
        }
        let target = pen.for_cell(cell);
        out.extend_from_slice(sgr(pen, target).as_bytes());
        pen = target;
        let sym = cell.symbol();
        out.extend_from_slice(sym.as_bytes());
        // After a symbol whose width might be in doubt, the next cell is placed absolutely.
        at = narrow(sym).then_some((x + 1, y));
        if let Some(s) = screen.as_mut() {
            s.set(x, y, cell);
        }
    }
    if pen != Pen::DEFAULT {
        out.extend_from_slice(b"\x1b[0m");
    }
    out
}

impl<W: Write> Backend for LeanBackend<W> {
    type Error = io::Error;

    fn draw<'a, I>(&mut self, content: I) -> io::Result<()>
    where
        I: Iterator<Item = (u16, u16, &'a Cell)>,
    {
        let bytes = encode(content, &mut self.screen);
        self.inner.write_all(&bytes)
    }

    fn append_lines(&mut self, n: u16) -> io::Result<()> {
        // Scrolls: the record no longer says where things are.
        self.screen = None;
        self.inner.append_lines(n)
    }

    fn hide_cursor(&mut self) -> io::Result<()> {
        self.inner.hide_cursor()
    }

    fn show_cursor(&mut self) -> io::Result<()> {
        self.inner.show_cursor()
    }

    fn get_cursor_position(&mut self) -> io::Result<Position> {
        self.inner.get_cursor_position()
    }

    fn set_cursor_position<P: Into<Position>>(&mut self, position: P) -> io::Result<()> {
        self.inner.set_cursor_position(position)
    }

    fn clear(&mut self) -> io::Result<()> {
        self.screen = Some(Screen::default());
        self.inner.clear()
    }

    fn clear_region(&mut self, clear_type: ClearType) -> io::Result<()> {
        self.screen = if clear_type == ClearType::All {
            Some(Screen::default())
        } else {
            None
        };
        self.inner.clear_region(clear_type)
    }

    fn size(&self) -> io::Result<Size> {
        self.inner.size()
    }

    fn window_size(&mut self) -> io::Result<WindowSize> {
        self.inner.window_size()
    }

    fn flush(&mut self) -> io::Result<()> {
        Backend::flush(&mut self.inner)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pen(fg: Color, bg: Color, modifier: Modifier) -> Pen {
        Pen { fg, bg, modifier }
    }

    #[test]
    fn sgr_sets_only_what_changes() {
        let d = Pen::DEFAULT;
        assert_eq!(sgr(d, d), "");
        assert_eq!(
            sgr(d, pen(Color::Cyan, Color::Reset, Modifier::empty())),
            "\x1b[36m"
        );
        assert_eq!(
            sgr(d, pen(Color::DarkGray, Color::Reset, Modifier::empty())),
            "\x1b[90m"
        );
        assert_eq!(
            sgr(d, pen(Color::Indexed(6), Color::Reset, Modifier::empty())),
            "\x1b[36m"
        );
        assert_eq!(
            sgr(
                d,
                pen(Color::Indexed(200), Color::Rgb(1, 2, 3), Modifier::empty())
            ),
            "\x1b[38;5;200;48;2;1;2;3m"
        );
        // Bold off while dim stays: 22 ends both, dim comes back.
        let bd = pen(Color::Reset, Color::Reset, Modifier::BOLD | Modifier::DIM);
        assert_eq!(
            sgr(bd, pen(Color::Reset, Color::Reset, Modifier::DIM)),
            "\x1b[22;2m"
        );
        assert_eq!(
            sgr(d, pen(Color::Red, Color::Reset, Modifier::BOLD)),
            "\x1b[1;31m"
        );
    }
}
