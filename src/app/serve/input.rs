//! A session's input bytes (what the client's terminal sends over the SSH channel) as the
//! explorer's [`Event`]s, through `terminput`'s ANSI parser (crossterm's own parser, so a
//! served session reads keys, SGR mouse reports and bracketed sequences exactly as the local
//! explorer does). Bounded whatever the client sends: an unfinished sequence is kept up to
//! [`INPUT_PENDING_BYTES`], a bracketed paste is skipped as it streams (never collected), and
//! a run of more than [`MAX_REPEATED_MOVES`] identical cursor moves in one read is cut there.

use super::limits::{INPUT_PENDING_BYTES, MAX_REPEATED_MOVES};
use crate::app::tui::update::Event;
use crossterm::event::KeyCode;

/// Start and end of a bracketed paste.
const PASTE_START: &[u8] = b"\x1b[200~";
const PASTE_END: &[u8] = b"\x1b[201~";

/// An incremental parser: bytes may arrive in any chunks; an escape sequence split across
/// chunks is completed by the next one.
#[derive(Debug, Default)]
pub struct InputParser {
    pending: Vec<u8>,
    /// Inside a bracketed paste: the last bytes seen (to find its end).
    paste: Option<Vec<u8>>,
}

impl InputParser {
    /// The events completed by `bytes` (runs of identical moves cut: [`coalesce_moves`]).
    pub fn feed(&mut self, bytes: &[u8]) -> Vec<Event> {
        let mut out = self.parse(bytes);
        coalesce_moves(&mut out);
        out
    }

    fn parse(&mut self, bytes: &[u8]) -> Vec<Event> {
        let mut out = Vec::new();
        for (i, &b) in bytes.iter().enumerate() {
            if let Some(tail) = &mut self.paste {
                tail.push(b);
                if tail.ends_with(PASTE_END) {
                    self.paste = None;
                } else if tail.len() > PASTE_END.len() {
                    tail.drain(..tail.len() - PASTE_END.len());
                }
                continue;
            }
            self.pending.push(b);
            if self.pending == PASTE_START {
                self.pending.clear();
                self.paste = Some(Vec::with_capacity(2 * PASTE_END.len()));
                continue;
            }
            if self.pending.len() > INPUT_PENDING_BYTES {
                self.pending.clear();
                continue;
            }
            // A lone Esc followed by more bytes of the same chunk starts a sequence (an arrow,
            // a mouse report); at the end of a chunk it is the Esc key (as crossterm decides).
            let more = i + 1 < bytes.len();
            if more && self.pending == [0x1b] {
                continue;
            }
            match terminput::Event::parse_from(&self.pending) {
                Ok(Some(ev)) => {
                    self.pending.clear();
                    out.extend(convert(ev));
                }
                Ok(None) => {}
                Err(_) => self.pending.clear(),
            }
        }
        out
    }
}

/// A cursor move: an arrow or h/j/k/l, with any modifiers.
fn is_move(ev: &Event) -> bool {
    matches!(ev, Event::Key(k) if matches!(
        k.code,
        KeyCode::Left | KeyCode::Right | KeyCode::Up | KeyCode::Down
            | KeyCode::Char('h' | 'j' | 'k' | 'l' | 'H' | 'J' | 'K' | 'L')
    ))
}

/// Cut every run of more than [`MAX_REPEATED_MOVES`] identical cursor moves to that many (a
/// paste of moves: the cursor has reached the window's edge long before).
pub fn coalesce_moves(events: &mut Vec<Event>) {
    let mut run = 0usize;
    let mut prev: Option<Event> = None;
    events.retain(|ev| {
        if is_move(ev) && prev.as_ref() == Some(ev) {
            run += 1;
        } else {
            run = 1;
            prev = Some(ev.clone());
        }
        run <= MAX_REPEATED_MOVES
    });
}

/// Keys and mouse events; the rest (paste, focus) is not used by the explorer.
fn convert(ev: terminput::Event) -> Option<Event> {
    match terminput_crossterm::to_crossterm(ev).ok()? {
        crossterm::event::Event::Key(k) => Some(Event::Key(k)),
        crossterm::event::Event::Mouse(m) => Some(Event::Mouse(m)),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crossterm::event::{
        KeyCode, KeyEvent, KeyModifiers, MouseButton, MouseEvent, MouseEventKind,
    };

    fn key(c: KeyCode) -> Event {
        Event::Key(KeyEvent::new(c, KeyModifiers::NONE))
    }

    #[test]
    fn keys_arrows_and_esc() {
        let mut p = InputParser::default();
        assert_eq!(p.feed(b"l"), vec![key(KeyCode::Char('l'))]);
        assert_eq!(
            p.feed(b"\x1b[C\x1b[Dq"),
            vec![
                key(KeyCode::Right),
                key(KeyCode::Left),
                key(KeyCode::Char('q'))
            ]
        );
        assert_eq!(p.feed(b"\x1b"), vec![key(KeyCode::Esc)]);
        assert_eq!(
            p.feed(b"\r\x7f"),
            vec![key(KeyCode::Enter), key(KeyCode::Backspace)]
        );
        let ctrl_c = Event::Key(KeyEvent::new(KeyCode::Char('c'), KeyModifiers::CONTROL));
        assert_eq!(p.feed(b"\x03"), vec![ctrl_c]);
        let shift_right = Event::Key(KeyEvent::new(KeyCode::Right, KeyModifiers::SHIFT));
        assert_eq!(p.feed(b"\x1b[1;2C"), vec![shift_right]);
    }

    #[test]
    fn sequences_split_across_chunks() {
        let mut p = InputParser::default();
        assert_eq!(p.feed(b"\x1b["), vec![]);
        assert_eq!(p.feed(b"A"), vec![key(KeyCode::Up)]);
        // A UTF-8 character split in two.
        assert_eq!(p.feed(&"é".as_bytes()[..1]), vec![]);
        assert_eq!(p.feed(&"é".as_bytes()[1..]), vec![key(KeyCode::Char('é'))]);
    }

    #[test]
    fn sgr_mouse_reports_are_zero_based_cells() {
        let mut p = InputParser::default();
        let evs = p.feed(b"\x1b[<0;11;5M\x1b[<0;11;5m");
        assert_eq!(
            evs[0],
            Event::Mouse(MouseEvent {
                kind: MouseEventKind::Down(MouseButton::Left),
                column: 10,
                row: 4,
                modifiers: KeyModifiers::NONE,
            })
        );
        assert!(matches!(
            evs[1],
            Event::Mouse(MouseEvent {
                kind: MouseEventKind::Up(MouseButton::Left),
                ..
            })
        ));
    }

    #[test]
    fn moves_are_coalesced_a_long_paste_skipped_and_garbage_bounded() {
        let mut p = InputParser::default();
        let evs = p.feed(&vec![b'l'; 100_000]);
        assert_eq!(evs.len(), MAX_REPEATED_MOVES);
        // Other keys and alternating moves are kept.
        assert_eq!(p.feed(&b"lh".repeat(1000)).len(), 2000);
        assert_eq!(p.feed(&vec![b'x'; 1000]).len(), 1000);
        // A bracketed paste of 1 MiB in chunks: nothing typed, nothing kept.
        assert!(p.feed(b"\x1b[200~").is_empty());
        for _ in 0..16 {
            assert!(p.feed(&vec![b'q'; 65536]).is_empty());
        }
        assert!(p.feed(b"\x1b[20").is_empty());
        assert_eq!(p.feed(b"1~l"), vec![key(KeyCode::Char('l'))]);
        // An endless escape sequence is dropped at the cap, then input works again.
        let mut junk = b"\x1b[".to_vec();
        junk.extend(vec![b'1'; 10_000]);
        p.feed(&junk);
        assert!(p.pending.len() <= INPUT_PENDING_BYTES);
        p.feed(b"~");
        assert_eq!(p.feed(b"q"), vec![key(KeyCode::Char('q'))]);
    }

    #[test]
    fn bracketed_paste_is_not_typed() {
        let mut p = InputParser::default();
        assert_eq!(
            p.feed(b"\x1b[200~qqq\x1b[201~l"),
            vec![key(KeyCode::Char('l'))]
        );
    }
}
