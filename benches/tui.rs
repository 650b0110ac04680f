//! TUI latency: keypress -> updated frame (pure update + full redraw into ratatui's TestBackend
//! at 120x40 and 80x24), and the readout + trajectory jobs for a new cursor point in hill mode.
//!
//! Run: `cargo bench --bench tui`

use criterion::{Criterion, criterion_group, criterion_main};
use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};
use ratatui::Terminal;
use ratatui::backend::TestBackend;
use sleigh_roll::app::scenario::{Mode, Scenario};
use sleigh_roll::app::tui::engine::{AnalysisEngine, Engine};
use sleigh_roll::app::tui::update::{Event, update};
use sleigh_roll::app::tui::view::view;
use sleigh_roll::app::tui::worker::settled_state;
use sleigh_roll::app::tui::{Marker, TuiOptions};
use std::hint::black_box;

fn hill() -> Scenario {
    Scenario {
        mode: Mode::Hill,
        ..Scenario::default()
    }
}

fn placeholder() -> sleigh_roll::app::tui::state::State {
    sleigh_roll::app::tui::state::State::new(Scenario::default(), "", (1, 1))
}

fn keypress_to_frame(c: &mut Criterion) {
    for (name, mode, marker, (w, h)) in [
        (
            "keypress_to_frame/hill_braille_120x40",
            Mode::Hill,
            Marker::Braille,
            (120, 40),
        ),
        (
            "keypress_to_frame/sleigh_braille_120x40",
            Mode::Sleigh,
            Marker::Braille,
            (120, 40),
        ),
        (
            "keypress_to_frame/hill_ascii_120x40",
            Mode::Hill,
            Marker::Ascii,
            (120, 40),
        ),
        (
            "keypress_to_frame/sleigh_braille_80x24",
            Mode::Sleigh,
            Marker::Braille,
            (80, 24),
        ),
    ] {
        let sc = Scenario {
            mode,
            ..Scenario::default()
        };
        let mut state = settled_state(&AnalysisEngine, &sc, "bench", w, h, None).expect("valid");
        let opts = TuiOptions {
            marker,
            color: true,
            mouse: false,
        };
        let mut term = Terminal::new(TestBackend::new(w, h)).expect("test backend");
        let mut right = true;
        c.bench_function(name, |b| {
            b.iter(|| {
                // Alternate Right/Left so the cursor never sticks at an edge.
                let code = if right { KeyCode::Right } else { KeyCode::Left };
                right = !right;
                let ev = Event::Key(KeyEvent::new(code, KeyModifiers::NONE));
                // The event loop moves the state through update (no clone).
                let (s, cmds) = update(std::mem::replace(&mut state, placeholder()), ev);
                state = s;
                term.draw(|f| view(&state, f, &opts)).expect("draw");
                black_box(cmds.len())
            })
        });
    }
}

fn readout_and_trajectory(c: &mut Criterion) {
    let sc = hill();
    let engine = AnalysisEngine;
    let mut k = 0u32;
    c.bench_function("new_cursor_point/hill_readout_plus_trajectory", |b| {
        b.iter(|| {
            k = (k + 1) % 100;
            let d = 0.3 + 0.01 * k as f64;
            let r = engine.readout(&sc, d, 0.4);
            let t = engine.trajectory(&sc, d, 0.4);
            black_box((r.is_ok(), t.is_ok()))
        })
    });
}

fn readout_and_trajectory_sleigh(c: &mut Criterion) {
    // Sleigh mode: inverse map + Floquet, and the linear plus full nonlinear (adaptive) runs.
    let sc = Scenario::default();
    let engine = AnalysisEngine;
    let mut k = 0u32;
    c.bench_function("new_cursor_point/sleigh_readout_plus_trajectory", |b| {
        b.iter(|| {
            k = (k + 1) % 50;
            let d = 0.6 + 0.01 * k as f64;
            let r = engine.readout(&sc, d, 0.02);
            let t = engine.trajectory(&sc, d, 0.02);
            black_box((r.is_ok(), t.is_ok()))
        })
    });
}

criterion_group!(
    benches,
    keypress_to_frame,
    readout_and_trajectory,
    readout_and_trajectory_sleigh
);
criterion_main!(benches);
