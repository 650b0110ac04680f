//! Random event sequences and random terminal sizes (1x1 included): no panic, the cursor stays
//! inside the chart window, every frame has exactly the terminal's size.

use crossterm::event::{KeyCode, KeyEvent, KeyModifiers, MouseButton, MouseEvent, MouseEventKind};
use proptest::prelude::*;
use sleigh_roll::app::render::frame_text;
use sleigh_roll::app::scenario::{Mode, Scenario};
use sleigh_roll::app::tui::engine::SyntheticEngine;
use sleigh_roll::app::tui::jobs::run_sync;
use sleigh_roll::app::tui::state::State;
use sleigh_roll::app::tui::update::{Event, start, update};
use sleigh_roll::app::tui::{ColorDepth, Marker, TuiOptions};

fn key_strategy() -> impl Strategy<Value = Event> {
    let codes = prop_oneof![
        Just(KeyCode::Left),
        Just(KeyCode::Right),
        Just(KeyCode::Up),
        Just(KeyCode::Down),
        Just(KeyCode::Enter),
        Just(KeyCode::Esc),
        Just(KeyCode::Tab),
        Just(KeyCode::Backspace),
        "[hjklHJKL+\\-0?v8123\\[\\]{}.5xp]".prop_map(|s| KeyCode::Char(s.chars().next().unwrap())),
    ];
    let mods = prop_oneof![
        Just(KeyModifiers::NONE),
        Just(KeyModifiers::SHIFT),
        Just(KeyModifiers::CONTROL),
    ];
    (codes, mods).prop_map(|(c, m)| Event::Key(KeyEvent::new(c, m)))
}

fn event_strategy() -> impl Strategy<Value = Event> {
    prop_oneof![
        6 => key_strategy(),
        1 => (1u16..200, 1u16..70).prop_map(|(w, h)| Event::Resize(w, h)),
        1 => (0u16..200, 0u16..70).prop_map(|(c, r)| Event::Mouse(MouseEvent {
            kind: MouseEventKind::Down(MouseButton::Left),
            column: c,
            row: r,
            modifiers: KeyModifiers::NONE,
        })),
    ]
}

/// Inside the window of the chart's axes (delta, epsilon unless a key changed `chart.x` / `y`).
fn inside(s: &State) -> bool {
    let [d0, d1] = s.scenario.axis_window(0);
    let [e0, e1] = s.scenario.axis_window(1);
    let (d, e) = s.cursor;
    d0 <= d && d <= d1 && e0 <= e && e <= e1
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, .. ProptestConfig::default() })]
    #[test]
    fn random_sessions_never_panic_and_keep_the_cursor_inside(
        hill in any::<bool>(),
        ascii in any::<bool>(),
        size in (1u16..160, 1u16..60),
        events in proptest::collection::vec(event_strategy(), 1..40),
    ) {
        let sc = Scenario { mode: if hill { Mode::Hill } else { Mode::Sleigh }, ..Scenario::default() };
        let opts = TuiOptions {
            marker: if ascii { Marker::Ascii } else { Marker::Braille },
            color: if ascii { ColorDepth::None } else { ColorDepth::TrueColor },
            mouse: true,
        };
        let (mut s, mut pending) = start(State::new(sc, "prop", size));
        for (k, ev) in events.into_iter().enumerate() {
            // Quit is only a command; keep going to exercise more states.
            let (n, cmds) = update(s, ev);
            s = n;
            s.quit = false;
            pending.extend(cmds.into_iter().filter(|c| !matches!(c, sleigh_roll::app::tui::update::Command::Quit)));
            prop_assert!(inside(&s), "cursor {:?} outside {:?} x {:?}", s.cursor, s.scenario.axis_window(0), s.scenario.axis_window(1));
            // Let the background work land now and then (results arrive between keys).
            if k % 7 == 3 {
                s = run_sync(&SyntheticEngine, s, std::mem::take(&mut pending));
            }
            let (w, h) = s.size;
            let text = frame_text(&s, w, h, &opts);
            prop_assert_eq!(text.lines().count(), h as usize);
            prop_assert!(text.lines().all(|l| l.chars().count() == w as usize));
            if ascii {
                prop_assert!(text.chars().all(|c| c == '\n' || (' '..='~').contains(&c)), "non-ASCII in ascii mode:\n{}", text);
            }
        }
        prop_assert!(inside(&s));
    }
}
