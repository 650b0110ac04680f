//! Whole-frame snapshots (plain text of ratatui's buffer) of every pane, in hill and sleigh mode,
//! at 120x40, 80x24 and below the minimum, braille / half-block / ascii, overlays open.
//! The synthetic engine keeps these about the TUI (layout, glyphs, labels), independent of the
//! numerics; `tui_render.rs` checks frames drawn from the real analysis.

use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};
use sleigh_roll::app::render::{frame_text, settled_state};
use sleigh_roll::app::scenario::{LayerName, Mode, Scenario};
use sleigh_roll::app::tui::engine::SyntheticEngine;
use sleigh_roll::app::tui::jobs::run_sync;
use sleigh_roll::app::tui::state::{Focus, Overlay, PresetEntry, State, TrajView};
use sleigh_roll::app::tui::update::{Event, update};
use sleigh_roll::app::tui::{ColorDepth, Marker, TuiOptions};

fn opts(marker: Marker) -> TuiOptions {
    TuiOptions {
        marker,
        color: ColorDepth::None,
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
    assert_eq!(s.overlay, Overlay::Help { first: 0 });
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
    for _ in 0..16 {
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
            problem: None,
        },
        PresetEntry {
            name: "hill".into(),
            description: "nondimensional explorer".into(),
            problem: None,
        },
        PresetEntry {
            name: "./mine.toml".into(),
            description: "user file".into(),
            problem: None,
        },
    ];
    let s = key(s, KeyCode::Char('p'));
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

#[test]
fn params_shown_on_focus_sleigh_80x24_braille() {
    // Below 100 columns the chart takes the full width; Tab shows the parameters in place of
    // the trajectory pane (the chart keeps its size, the readout stays).
    let s = state(Mode::Sleigh, 80, 24);
    let before = frame(&s, Marker::Braille);
    assert!(!before.contains("Parameters"), "{before}");
    assert!(before.contains("Roll psi(tau)"), "{before}");
    let s = key(s, KeyCode::Tab);
    let s = key(s, KeyCode::Down);
    let t = frame(&s, Marker::Braille);
    assert!(t.contains("Parameters"), "{t}");
    assert!(!t.contains("Roll psi(tau)"), "{t}");
    assert!(t.contains("Tab chart"), "{t}");
    // The chart pane shows the same plot either way (only its focus border differs).
    let chart_rows = |f: &str| {
        f.lines()
            .take(12)
            .map(|l| l.chars().skip(1).take(78).collect::<String>())
            .collect::<Vec<_>>()
    };
    assert_eq!(chart_rows(&before)[1..11], chart_rows(&t)[1..11]);
    insta::assert_snapshot!(t);
}

#[test]
fn hill_80x24_ascii_readout_compact() {
    let t = frame(&state(Mode::Hill, 80, 24), Marker::Ascii);
    assert!(t.contains("det M "), "{t}");
    assert!(t.contains("Abel "), "{t}");
    insta::assert_snapshot!(t);
}

/// Cells of the chart's plot rows (1..=17 at 120x40) that differ between two frames.
fn differing_plot_cells(a: &str, b: &str) -> Vec<char> {
    let mut out = Vec::new();
    for (la, lb) in a.lines().zip(b.lines()).skip(1).take(17) {
        for (ca, cb) in la.chars().zip(lb.chars()).skip(34 + 8).take(76) {
            if ca != cb {
                out.push(cb);
            }
        }
    }
    out
}

#[test]
fn xi_bar_locus_is_dotted_unlike_the_solid_curves_without_colour() {
    use sleigh_roll::app::scenario::Overlay;
    let mut sc = scenario(Mode::Sleigh);
    sc.chart.overlays = vec![];
    let cursor = Some((2.4, 0.95));
    let plain = settled_state(&SyntheticEngine, &sc, "default", 120, 40, cursor).unwrap();
    sc.chart.overlays = vec![Overlay::XiBarZero];
    let locus = settled_state(&SyntheticEngine, &sc, "default", 120, 40, cursor).unwrap();
    sc.chart.overlays = vec![Overlay::Curves];
    let curves = settled_state(&SyntheticEngine, &sc, "default", 120, 40, cursor).unwrap();
    let dots = |c: char| (c as u32).wrapping_sub(0x2800).count_ones();
    // Braille: the synthetic xi_bar = delta - 1 locus is vertical at delta = 1; dotted means at
    // most 2 of a cell's 4 dot rows are set, where a solid line sets all 4.
    let (p, l, c) = (
        frame(&plain, Marker::Braille),
        frame(&locus, Marker::Braille),
        frame(&curves, Marker::Braille),
    );
    let cells = differing_plot_cells(&p, &l);
    assert!(cells.len() >= 10, "{l}");
    assert!(cells.iter().all(|&ch| dots(ch) <= 2), "{cells:?}\n{l}");
    let curve_cells = differing_plot_cells(&p, &c);
    assert!(curve_cells.iter().any(|&ch| dots(ch) >= 3), "{c}");
    assert!(l.contains("\u{2802}\u{2802} xi_bar=0 dotted"), "{l}");
    // Half blocks: the locus is a light shade, a glyph nothing else in the chart uses.
    let (p, l, c) = (
        frame(&plain, Marker::HalfBlock),
        frame(&locus, Marker::HalfBlock),
        frame(&curves, Marker::HalfBlock),
    );
    let cells = differing_plot_cells(&p, &l);
    assert!(
        cells.len() >= 10 && cells.iter().all(|&ch| ch == '\u{2591}'),
        "{l}"
    );
    assert!(!differing_plot_cells(&p, &c).contains(&'\u{2591}'), "{c}");
    assert!(l.contains("\u{2591} xi_bar=0"), "{l}");
}

#[test]
fn refused_curves_have_a_note_and_no_key_in_the_legend() {
    use sleigh_roll::app::scenario::Overlay;
    let mut sc = scenario(Mode::Sleigh);
    sc.chart.overlays = vec![Overlay::Curves];
    let mut s = settled_state(&SyntheticEngine, &sc, "default", 120, 40, None).unwrap();
    let drawn = frame(&s, Marker::Ascii);
    assert!(drawn.contains("* curves"), "{drawn}");
    s.curves.value = Some(Err("over this server's budget: a test".into()));
    let refused = frame(&s, Marker::Ascii);
    assert!(
        refused.contains("(curves: over this server's budget"),
        "{refused}"
    );
    assert!(!refused.contains("* curves"), "{refused}");
}
