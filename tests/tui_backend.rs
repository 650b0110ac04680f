//! The explorer's backend (`LeanBackend`, issue 8's bytes per cursor move): a sequence of frames
//! written through it and through ratatui's `CrosstermBackend` leaves the same screen in a
//! terminal emulator (vt100): same characters, colours and bold in every cell, and the same as
//! the frame's buffer; and it writes fewer bytes for the cursor moves. Frames: a walk of cursor
//! moves, then parameter selection (reversed rows) and the preset picker.

use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};
use sleigh_roll::app::render::settled_state;
use sleigh_roll::app::scenario::{LayerName, Scenario};
use sleigh_roll::app::tui::backend::LeanBackend;
use sleigh_roll::app::tui::engine::SyntheticEngine;
use sleigh_roll::app::tui::state::State;
use sleigh_roll::app::tui::terminal::draw;
use sleigh_roll::app::tui::update::{Event, update};
use sleigh_roll::app::tui::{ColorDepth, Marker, TuiOptions};

#[path = "support/recorder.rs"]
mod recorder;
use recorder::Recorder;

const W: u16 = 120;
const H: u16 = 40;

/// Settled states at a walk of cursor positions (right, right, up, left...).
fn states(scenario: &Scenario) -> Vec<State> {
    let s0 = settled_state(&SyntheticEngine, scenario, "t", W, H, None).unwrap();
    let (d0, e0) = s0.cursor;
    let (dd, de) = (
        (scenario.chart.delta[1] - scenario.chart.delta[0]) / 50.0,
        (scenario.chart.epsilon[1] - scenario.chart.epsilon[0]) / 25.0,
    );
    let walk = [
        (0, 0),
        (1, 0),
        (2, 0),
        (2, 1),
        (1, 1),
        (1, -1),
        (-3, -1),
        (-3, 2),
        (0, 0),
    ];
    let mut out: Vec<State> = walk
        .iter()
        .map(|&(i, j)| {
            let c = (d0 + i as f64 * dd, e0 + j as f64 * de);
            settled_state(&SyntheticEngine, scenario, "t", W, H, Some(c)).unwrap()
        })
        .collect();
    // Then the parameters focused and a selection moving (reversed rows), the picker open
    // and moving, and closed again.
    let key = |c| Event::Key(KeyEvent::new(c, KeyModifiers::NONE));
    for k in [
        KeyCode::Tab,
        KeyCode::Down,
        KeyCode::Down,
        KeyCode::Tab,
        KeyCode::Char('p'),
        KeyCode::Down,
        KeyCode::Down,
        KeyCode::Esc,
    ] {
        let last = out.last().unwrap().clone();
        out.push(update(last, key(k)).0);
    }
    out
}

/// A cell as it looks: (contents, fg, bg, bold, underline, inverse).
type Look = (String, vt100::Color, vt100::Color, bool, bool, bool);

/// Each cell of the emulator's screen.
fn screen(p: &vt100::Parser) -> Vec<Look> {
    let s = p.screen();
    let mut out = Vec::new();
    for row in 0..H {
        for col in 0..W {
            let c = s.cell(row, col).expect("cell");
            // A cell never written and a written blank look the same, and a blank shows no
            // foreground colour or boldness (only its background, underline, inverse).
            let (text, fg, bold) = match c.contents() {
                "" | " " => (" ".to_string(), vt100::Color::Default, false),
                t => (t.to_string(), c.fgcolor(), c.bold()),
            };
            out.push((text, fg, c.bgcolor(), bold, c.underline(), c.inverse()));
        }
    }
    out
}

/// Frames of `states` through both backends: (bytes per frame for crossterm, for lean).
fn compare(states: &[State], opts: &TuiOptions) -> (Vec<usize>, Vec<usize>) {
    let area = ratatui::layout::Rect::new(0, 0, W, H);
    let (ra, rb) = (Recorder::default(), Recorder::default());
    let mut ta = ratatui::Terminal::with_options(
        ratatui::backend::CrosstermBackend::new(ra.clone()),
        ratatui::TerminalOptions {
            viewport: ratatui::Viewport::Fixed(area),
        },
    )
    .unwrap();
    let mut tb = ratatui::Terminal::with_options(
        LeanBackend::new(rb.clone()),
        ratatui::TerminalOptions {
            viewport: ratatui::Viewport::Fixed(area),
        },
    )
    .unwrap();
    let nz = |n| std::num::NonZeroU16::new(n).unwrap();
    let parser = || vt100::Parser::new(nz(H), nz(W), 0);
    let (mut pa, mut pb) = (parser(), parser());
    let (mut na, mut nb) = (Vec::new(), Vec::new());
    for (k, s) in states.iter().enumerate() {
        // The reference: ratatui's own backend (frame markers and all).
        ta.draw(|f| sleigh_roll::app::tui::view::view(s, f, opts))
            .unwrap();
        draw(&mut tb, s, opts).unwrap();
        let (a, b) = (ra.take(), rb.take());
        pa.process(&a);
        pb.process(&b);
        na.push(a.len());
        nb.push(b.len());
        let (sa, sb) = (screen(&pa), screen(&pb));
        let diff = sa.iter().zip(&sb).position(|(x, y)| x != y);
        if let Some(i) = diff {
            panic!(
                "frame {k}: screens differ at row {}, col {}: crossterm {:?}, lean {:?}",
                i / W as usize,
                i % W as usize,
                sa[i],
                sb[i]
            );
        }
        // And the screen is the frame itself.
        let buf = sleigh_roll::app::render::frame_buffer(s, W, H, opts);
        for y in 0..H {
            for x in 0..W {
                let want = buf[(x, y)].symbol();
                let got = &sb[(y * W + x) as usize].0;
                assert_eq!(got, want, "frame {k}: cell ({x}, {y})");
            }
        }
    }
    (na, nb)
}

fn opts(marker: Marker, color: ColorDepth) -> TuiOptions {
    TuiOptions {
        marker,
        color,
        mouse: true,
    }
}

#[test]
fn same_screen_as_crossterm_with_fewer_bytes_per_move() {
    let heat = Scenario {
        chart: sleigh_roll::app::scenario::ChartParams {
            layer: LayerName::XiBar,
            ..Scenario::default().chart
        },
        ..Scenario::default()
    };
    let cases = [
        (
            Scenario::default(),
            opts(Marker::Braille, ColorDepth::Ansi256),
        ),
        (
            Scenario::default(),
            opts(Marker::HalfBlock, ColorDepth::Ansi16),
        ),
        (Scenario::default(), opts(Marker::Ascii, ColorDepth::None)),
        (heat.clone(), opts(Marker::Braille, ColorDepth::TrueColor)),
        (heat, opts(Marker::HalfBlock, ColorDepth::Ansi256)),
    ];
    for (sc, o) in cases {
        let (a, b) = compare(&states(&sc), &o);
        let (ma, mb): (usize, usize) = (a[1..].iter().sum(), b[1..].iter().sum());
        assert!(
            mb < ma,
            "{o:?}: lean wrote {mb} B over the moves, crossterm {ma} B"
        );
        // Colour frames gain most (one short code per change instead of fg + bg).
        if o.color != ColorDepth::None {
            assert!(
                (mb as f64) < 0.85 * ma as f64,
                "{o:?}: lean {mb} B vs crossterm {ma} B"
            );
        }
    }
}

#[test]
fn sixteen_colours_use_only_the_basic_codes() {
    // A 16-colour terminal (TERM=xterm, linux, screen, vt100) may not know `38;5;n`: a heat map
    // at that depth is written with SGR 30-37 / 90-97 (and 40-47 / 100-107) only.
    let heat = Scenario {
        chart: sleigh_roll::app::scenario::ChartParams {
            layer: LayerName::Forcing,
            ..Scenario::default().chart
        },
        ..Scenario::default()
    };
    let s = settled_state(&SyntheticEngine, &heat, "t", W, H, None).unwrap();
    let rec = Recorder::default();
    let mut t = ratatui::Terminal::with_options(
        LeanBackend::new(rec.clone()),
        ratatui::TerminalOptions {
            viewport: ratatui::Viewport::Fixed(ratatui::layout::Rect::new(0, 0, W, H)),
        },
    )
    .unwrap();
    draw(&mut t, &s, &opts(Marker::Braille, ColorDepth::Ansi16)).unwrap();
    let text = String::from_utf8(rec.take()).unwrap();
    let mut colours = std::collections::BTreeSet::new();
    for part in text.split("\x1b[").skip(1) {
        let Some(end) = part.find(|c: char| !(c.is_ascii_digit() || c == ';')) else {
            continue;
        };
        if part[end..].starts_with('m') {
            let ps: Vec<&str> = part[..end].split(';').collect();
            assert!(
                !ps.contains(&"38") && !ps.contains(&"48"),
                "extended colour code {:?}",
                &part[..end]
            );
            colours.extend(ps.iter().filter_map(|p| p.parse::<u32>().ok()));
        }
    }
    // The heat map does use several of the 16 (backgrounds) and the classes' foregrounds.
    let bgs = colours
        .iter()
        .filter(|c| matches!(c, 40..=47 | 100..=107))
        .count();
    assert!(bgs >= 4, "{colours:?}");
}
