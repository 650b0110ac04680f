//! The escape sequences that switch a terminal to the explorer's screen and back: the
//! alternate screen, mouse reporting, the end of a synchronized update a frame may have left
//! open and the cursor shown. Used by the event loop and by the signal watcher that restores
//! the terminal itself when the loop cannot.

use super::TuiOptions;
use crossterm::queue;
use crossterm::terminal::{EndSynchronizedUpdate, EnterAlternateScreen, LeaveAlternateScreen};
use std::io::{self, Write};

/// Mouse reporting of presses, releases and drags only (1000 + 1002, SGR encoding 1006): no
/// reports while the pointer merely moves (crossterm's `EnableMouseCapture` also enables 1003,
/// all-motion tracking, which makes every hover a report and a redraw).
pub const MOUSE_ON: &str = "\x1b[?1000h\x1b[?1002h\x1b[?1006h";
/// Undoes [`MOUSE_ON`].
pub const MOUSE_OFF: &str = "\x1b[?1006l\x1b[?1002l\x1b[?1000l";

/// The escape sequences that switch a terminal to the explorer: the alternate screen, and
/// mouse reporting ([`MOUSE_ON`]) when `opts.mouse`.
pub fn enter(w: &mut impl Write, opts: &TuiOptions) -> io::Result<()> {
    queue!(w, EnterAlternateScreen)?;
    if opts.mouse {
        w.write_all(MOUSE_ON.as_bytes())?;
    }
    w.flush()
}

/// The escape sequences that undo [`enter`] (and show the cursor), after ending a synchronized
/// update a frame may have left open: see [`leave_bytes`].
pub fn leave(w: &mut impl Write, opts: &TuiOptions) -> io::Result<()> {
    w.write_all(&leave_bytes(opts))?;
    w.flush()
}

/// The bytes of [`leave`]: end of synchronized update (CSI ? 2026 l), [`MOUSE_OFF`] when
/// `opts.mouse`, the main screen (CSI ? 1049 l) and the cursor shown (CSI ? 25 h).
pub fn leave_bytes(opts: &TuiOptions) -> Vec<u8> {
    let mut b = Vec::new();
    // Writing into a Vec cannot fail.
    let _ = queue!(b, EndSynchronizedUpdate);
    if opts.mouse {
        b.extend_from_slice(MOUSE_OFF.as_bytes());
    }
    let _ = queue!(b, LeaveAlternateScreen, crossterm::cursor::Show);
    b
}
