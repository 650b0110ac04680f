//! The key map is one table (`app::tui::keymap::BINDINGS`): `update` dispatches through it,
//! the help overlay and the README list it. These tests keep the three from drifting apart.

use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};
use sleigh_roll::app::render::frame_text;
use sleigh_roll::app::scenario::{Mode, Scenario};
use sleigh_roll::app::tui::engine::SyntheticEngine;
use sleigh_roll::app::tui::jobs::run_sync;
use sleigh_roll::app::tui::keymap::{BINDINGS, Section, lookup, markdown_table};
use sleigh_roll::app::tui::state::{Overlay, State};
use sleigh_roll::app::tui::update::{start, update};
use sleigh_roll::app::tui::{Marker, TuiOptions};

fn settled() -> State {
    let s = Scenario {
        mode: Mode::Hill,
        ..Scenario::default()
    };
    let (st, cmds) = start(State::new(s, "test", (120, 40)));
    run_sync(&SyntheticEngine, st, cmds)
}

fn label_tokens(label: &str) -> Vec<&str> {
    label
        .split([' ', ','])
        .filter(|t| !t.is_empty() && *t != "/")
        .collect()
}

#[test]
fn every_chord_is_named_in_its_label_and_bound_once_per_section() {
    for b in BINDINGS {
        let tokens = label_tokens(b.label);
        for (chord, action) in b.chords {
            let name = chord.name();
            assert!(
                tokens.contains(&name.as_str())
                    || (name == "/" && (b.label.ends_with("/ /") || b.label == "/")),
                "{name} is bound to {action:?} but the help row says {:?}",
                b.label
            );
        }
    }
    for (i, a) in BINDINGS.iter().enumerate() {
        for b in &BINDINGS[i + 1..] {
            if a.section != b.section {
                continue;
            }
            for (ca, _) in a.chords {
                assert!(
                    b.chords.iter().all(|(cb, _)| cb != ca),
                    "{} bound in two rows of {:?}",
                    ca.name(),
                    a.section
                );
            }
        }
    }
}

#[test]
fn lookup_finds_each_chord_of_the_table() {
    for b in BINDINGS {
        for (chord, action) in b.chords {
            let mut mods = KeyModifiers::NONE;
            if chord.ctrl {
                mods |= KeyModifiers::CONTROL;
            }
            if chord.shift {
                mods |= KeyModifiers::SHIFT;
            }
            let e = KeyEvent::new(chord.code, mods);
            assert_eq!(lookup(b.section, &e), Some(*action), "{}", chord.name());
        }
    }
    // Capital letters arrive with Shift from most terminals: still the capital's binding.
    let big_l = KeyEvent::new(KeyCode::Char('L'), KeyModifiers::SHIFT);
    assert_eq!(
        lookup(Section::Main, &big_l),
        lookup(
            Section::Main,
            &KeyEvent::new(KeyCode::Char('L'), KeyModifiers::NONE)
        )
    );
}

#[test]
fn the_help_overlay_lists_every_row_of_the_table() {
    let opts = TuiOptions {
        marker: Marker::Ascii,
        color: sleigh_roll::app::tui::ColorDepth::None,
        mouse: false,
    };
    let mut s = settled();
    s.size = (130, 60);
    let (s, _) = update(
        s,
        sleigh_roll::app::tui::update::Event::Key(KeyEvent::new(
            KeyCode::Char('?'),
            KeyModifiers::NONE,
        )),
    );
    assert_eq!(s.overlay, Overlay::Help { first: 0 });
    let t = frame_text(&s, 130, 60, &opts);
    for b in BINDINGS {
        let row = t
            .lines()
            .find(|l| l.contains(b.help))
            .unwrap_or_else(|| panic!("help lacks {:?}\n{t}", b.help));
        assert!(
            row.contains(b.label),
            "{:?} not next to {:?}\n{t}",
            b.label,
            b.help
        );
    }
    assert!(t.contains("mu = ln(lambda) / 2 pi"), "{t}");
}

#[test]
fn keys_outside_the_table_do_nothing() {
    let s = settled();
    let mut probes: Vec<KeyEvent> = (' '..='~')
        .flat_map(|c| {
            [
                KeyEvent::new(KeyCode::Char(c), KeyModifiers::NONE),
                KeyEvent::new(KeyCode::Char(c), KeyModifiers::CONTROL),
            ]
        })
        .collect();
    for code in [
        KeyCode::Left,
        KeyCode::Right,
        KeyCode::Up,
        KeyCode::Down,
        KeyCode::Home,
        KeyCode::End,
        KeyCode::PageUp,
        KeyCode::PageDown,
        KeyCode::Enter,
        KeyCode::Esc,
        KeyCode::Tab,
        KeyCode::Backspace,
        KeyCode::Delete,
        KeyCode::Insert,
        KeyCode::F(1),
    ] {
        for m in [
            KeyModifiers::NONE,
            KeyModifiers::SHIFT,
            KeyModifiers::CONTROL,
        ] {
            probes.push(KeyEvent::new(code, m));
        }
    }
    let mut unbound = 0;
    for k in probes {
        if lookup(Section::Main, &k).is_some() {
            continue;
        }
        unbound += 1;
        for focus in [false, true] {
            let mut s0 = s.clone();
            if focus {
                s0.focus = sleigh_roll::app::tui::state::Focus::Params;
            }
            let (n, cmds) = update(s0.clone(), sleigh_roll::app::tui::update::Event::Key(k));
            assert!(
                cmds.is_empty(),
                "{k:?} is not in the key map but asked for {cmds:?}"
            );
            assert!(n == s0, "{k:?} is not in the key map but changed the state");
        }
    }
    assert!(unbound > 100, "{unbound}");
}

#[test]
fn readme_key_table_is_generated_from_the_key_map() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/README.md");
    let readme = std::fs::read_to_string(path).unwrap();
    let (begin, end) = (
        "<!-- keys:begin (generated: tests/tui_keymap.rs) -->\n",
        "<!-- keys:end -->",
    );
    let a = readme
        .find(begin)
        .expect("README has the keys:begin marker")
        + begin.len();
    let b = readme.find(end).expect("README has the keys:end marker");
    let want = markdown_table();
    if std::env::var_os("UPDATE_README").is_some() {
        let new = format!("{}{want}{}", &readme[..a], &readme[b..]);
        std::fs::write(path, new).unwrap();
        return;
    }
    assert_eq!(
        &readme[a..b],
        want,
        "README key table is stale: run UPDATE_README=1 cargo test --release --test tui tui_keymap::"
    );
}
