//! A session's input bytes (what the client's terminal sends over the SSH channel) as the
//! explorer's [`Event`]s, through `terminput`'s ANSI parser (crossterm's own parser, so a
//! served session reads keys, SGR mouse reports and bracketed sequences exactly as the local
//! explorer does).

use crate::app::tui::update::Event;

/// An incremental parser: bytes may arrive in any chunks; an escape sequence split across
/// chunks is completed by the next one.
#[derive(Debug, Default)]
pub struct InputParser {
    pending: Vec<u8>,
}

impl InputParser {
    /// The events completed by `bytes`.
    pub fn feed(&mut self, bytes: &[u8]) -> Vec<Event> {
        let mut out = Vec::new();
        for (i, &b) in bytes.iter().enumerate() {
            self.pending.push(b);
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
    fn bracketed_paste_is_not_typed() {
        let mut p = InputParser::default();
        assert_eq!(
            p.feed(b"\x1b[200~qqq\x1b[201~l"),
            vec![key(KeyCode::Char('l'))]
        );
    }
}
