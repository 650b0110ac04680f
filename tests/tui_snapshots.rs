//! Whole-frame snapshots (plain text of ratatui's buffer) of every pane, in hill and sleigh mode,
//! at 120x40, 80x24 and below the minimum, braille / half-block / ascii, overlays open.
//! The synthetic engine keeps these about the TUI (layout, glyphs, labels), independent of the
//! numerics; `tui_render.rs` checks frames drawn from the real analysis.

use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};
use sleigh_roll::app::scenario::{LayerName, Mode, Scenario};
use sleigh_roll::app::tui::engine::SyntheticEngine;
use sleigh_roll::app::tui::state::{Focus, Overlay, PresetEntry, State, TrajView};
use sleigh_roll::app::tui::update::{Event, update};
use sleigh_roll::app::tui::worker::{frame_text, run_sync, settled_state};
use sleigh_roll::app::tui::{Marker, TuiOptions};

fn opts(marker: Marker) -> TuiOptions {
    TuiOptions {
        marker,
        color: false,
        mouse: false,
    }
}

fn scenario(mode: Mode) -> Scenario {
    Scenario {
        mode,
        ..Scenario::default()
    }
}

fn state(mode: Mode, w: u16, h: u16) -> State {
    settled_state(&SyntheticEngine, &scenario(mode), "default", w, h, None).unwrap()
}

fn frame(s: &State, m: Marker) -> String {
    let t = frame_text(s, s.size.0, s.size.1, &opts(m));
    assert_eq!(t.lines().count(), s.size.1 as usize);
    assert!(t.lines().all(|l| l.chars().count() == s.size.0 as usize));
    t
}

fn key(s: State, c: KeyCode) -> State {
    let (s, cmds) = update(s, Event::Key(KeyEvent::new(c, KeyModifiers::NONE)));
    run_sync(&SyntheticEngine, s, cmds)
}

#[test]
fn hill_120x40_braille() {
    insta::assert_snapshot!(frame(&state(Mode::Hill, 120, 40), Marker::Braille));
}

#[test]
fn sleigh_120x40_braille() {
    insta::assert_snapshot!(frame(&state(Mode::Sleigh, 120, 40), Marker::Braille));
}

#[test]
fn sleigh_120x40_halfblock() {
    insta::assert_snapshot!(frame(&state(Mode::Sleigh, 120, 40), Marker::HalfBlock));
}

#[test]
fn hill_120x40_ascii() {
    let t = frame(&state(Mode::Hill, 120, 40), Marker::Ascii);
    assert!(t.chars().all(|c| c == '\n' || (' '..='~').contains(&c)));
    insta::assert_snapshot!(t);
}

#[test]
fn sleigh_80x24_ascii() {
    let t = frame(&state(Mode::Sleigh, 80, 24), Marker::Ascii);
    assert!(t.chars().all(|c| c == '\n' || (' '..='~').contains(&c)));
    insta::assert_snapshot!(t);
}

#[test]
fn hill_80x24_braille() {
    insta::assert_snapshot!(frame(&state(Mode::Hill, 80, 24), Marker::Braille));
}

#[test]
fn below_minimum_59x19() {
    let t = frame(&state(Mode::Sleigh, 59, 19), Marker::Braille);
    assert!(t.contains("terminal too small (need 60x20"));
    insta::assert_snapshot!(t);
}

#[test]
fn help_overlay_120x40_ascii() {
    let s = key(state(Mode::Sleigh, 120, 40), KeyCode::Char('?'));
    assert_eq!(s.overlay, Overlay::Help);
    insta::assert_snapshot!(frame(&s, Marker::Ascii));
}

#[test]
fn phase_portrait_and_figure8_sleigh_120x40() {
    let s = key(state(Mode::Sleigh, 120, 40), KeyCode::Char('v'));
    assert_eq!(s.traj_view, TrajView::Phase);
    insta::assert_snapshot!("phase_portrait", frame(&s, Marker::Braille));
    let s = key(s, KeyCode::Char('8'));
    assert_eq!(s.traj_view, TrajView::Figure8);
    insta::assert_snapshot!("figure8", frame(&s, Marker::Ascii));
}

#[test]
fn params_focus_with_refused_value_hill_120x40() {
    let mut s = key(state(Mode::Hill, 120, 40), KeyCode::Tab);
    assert_eq!(s.focus, Focus::Params);
    for _ in 0..14 {
        s = key(s, KeyCode::Down); // to grid.delta
    }
    s = key(s, KeyCode::Enter);
    for _ in 0..3 {
        s = key(s, KeyCode::Backspace);
    }
    s = key(s, KeyCode::Char('1'));
    s = key(s, KeyCode::Enter);
    let t = frame(&s, Marker::Ascii);
    assert!(t.contains("chart.grid"), "{t}");
    insta::assert_snapshot!(t);
}

#[test]
fn xi_bar_layer_sleigh_120x40() {
    let mut sc = scenario(Mode::Sleigh);
    sc.chart.layer = LayerName::XiBar;
    let s = settled_state(&SyntheticEngine, &sc, "default", 120, 40, Some((1.5, 0.3))).unwrap();
    insta::assert_snapshot!(frame(&s, Marker::Braille));
}

#[test]
fn preset_picker_80x24() {
    let s = state(Mode::Hill, 80, 24);
    let entries = vec![
        PresetEntry {
            name: "default".into(),
            description: "sleigh mode at the paper's body".into(),
        },
        PresetEntry {
            name: "hill".into(),
            description: "nondimensional explorer".into(),
        },
        PresetEntry {
            name: "./mine.toml".into(),
            description: "user file".into(),
        },
    ];
    let (s, _) = update(s, Event::PresetList(entries));
    let s = key(s, KeyCode::Down);
    insta::assert_snapshot!(frame(&s, Marker::Ascii));
}

#[test]
fn rendering_is_deterministic() {
    let a = frame(&state(Mode::Sleigh, 120, 40), Marker::Braille);
    let b = frame(&state(Mode::Sleigh, 120, 40), Marker::Braille);
    assert_eq!(a, b);
    assert!(!a.contains(" ms"), "no compute times in a rendered frame");
}

#[test]
fn stale_chart_while_recomputing_80x24_ascii() {
    // After an edit the old chart stays on screen, marked in the title, until the new one lands.
    let s = state(Mode::Hill, 80, 24);
    let (s, _) = update(
        s,
        Event::Key(KeyEvent::new(KeyCode::Char('+'), KeyModifiers::NONE)),
    );
    assert!(s.chart.pending && s.chart.value.is_some());
    let t = frame(&s, Marker::Ascii);
    assert!(t.contains("(chart 0%)"), "{t}");
    insta::assert_snapshot!(t);
}
