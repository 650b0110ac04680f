//! TUI latency: keypress -> updated frame (pure update + full redraw into ratatui's TestBackend
//! at 120x40 and 80x24), and the readout + trajectory jobs for a new cursor point in hill and
//! sleigh mode (in sleigh mode also each job alone).
//!
//! Run: `cargo bench --features bench --bench tui`

use criterion::{Criterion, criterion_group, criterion_main};
use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};
use ratatui::Terminal;
use ratatui::backend::TestBackend;
use sleigh_roll::app::render::settled_state;
use sleigh_roll::app::scenario::{Mode, Scenario};
use sleigh_roll::app::tui::engine::{AnalysisEngine, Engine};
use sleigh_roll::app::tui::update::{Event, update};
use sleigh_roll::app::tui::view::view;
use sleigh_roll::app::tui::{ColorDepth, Marker, TuiOptions};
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
            color: ColorDepth::TrueColor,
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

/// Readout + trajectory for a new cursor point (the two background jobs a cursor move starts),
/// cycling delta over `cycle` values from `delta0` in steps of 0.01 at fixed epsilon.
fn new_cursor_point(
    c: &mut Criterion,
    name: &str,
    sc: Scenario,
    delta0: f64,
    cycle: u32,
    eps: f64,
) {
    let engine = AnalysisEngine;
    let mut k = 0u32;
    c.bench_function(name, |b| {
        b.iter(|| {
            k = (k + 1) % cycle;
            let d = delta0 + 0.01 * k as f64;
            let r = engine.readout(&sc, d, eps);
            let t = engine.trajectory(&sc, d, eps);
            black_box((r.is_ok(), t.is_ok()))
        })
    });
}

fn readout_and_trajectory(c: &mut Criterion) {
    new_cursor_point(
        c,
        "new_cursor_point/hill_readout_plus_trajectory",
        hill(),
        0.3,
        100,
        0.4,
    );
}

fn readout_and_trajectory_sleigh(c: &mut Criterion) {
    // Sleigh mode: inverse map + Floquet, and the linear plus full nonlinear (adaptive) runs.
    let name = "new_cursor_point/sleigh_readout_plus_trajectory";
    new_cursor_point(c, name, Scenario::default(), 0.6, 50, 0.02);
    // The split (which job a served session can afford per move: README, serving).
    let sc = Scenario::default();
    let engine = AnalysisEngine;
    let mut k = 0u32;
    let mut next = move || {
        k = (k + 1) % 50;
        0.6 + 0.01 * k as f64
    };
    c.bench_function("new_cursor_point/sleigh_readout", |b| {
        b.iter(|| black_box(engine.readout(&sc, next(), 0.02).is_ok()))
    });
    c.bench_function("new_cursor_point/sleigh_trajectory", |b| {
        b.iter(|| black_box(engine.trajectory(&sc, next(), 0.02).is_ok()))
    });
}

/// A layer switch among `full`, `roll`, `agreement` on the default 200 x 100 grid: update and
/// the full redraw at 120x40 from the kept sweep (synthetic full-model points, the real
/// sweep's size: nothing is swept).
fn full_layer_switch(c: &mut Criterion) {
    use sleigh_roll::app::scenario::LayerName;
    use sleigh_roll::app::tui::engine::SyntheticEngine;
    let mut sc = Scenario::default();
    sc.chart.layer = LayerName::Agreement;
    assert_eq!(sc.chart.grid, [200, 100]);
    let mut state = settled_state(&SyntheticEngine, &sc, "bench", 120, 40, None).expect("valid");
    let opts = TuiOptions {
        marker: Marker::Braille,
        color: ColorDepth::TrueColor,
        mouse: false,
    };
    let mut term = Terminal::new(TestBackend::new(120, 40)).expect("test backend");
    // agreement -> roll -> full -> roll -> agreement ...
    let keys = ['C', 'C', 'c', 'c'];
    let mut k = 0;
    c.bench_function("layer_switch/full_roll_agreement_200x100_120x40", |b| {
        b.iter(|| {
            let ev = Event::Key(KeyEvent::new(KeyCode::Char(keys[k]), KeyModifiers::NONE));
            k = (k + 1) % keys.len();
            let (s, cmds) = update(std::mem::replace(&mut state, placeholder()), ev);
            state = s;
            assert!(!state.chart.pending, "drawn from the kept sweep");
            term.draw(|f| view(&state, f, &opts)).expect("draw");
            black_box(cmds.len())
        })
    });
}

criterion_group!(
    name = benches;
    // No HTML plots: criterion's plotters backend panics where no system font is found.
    config = Criterion::default().without_plots();
    targets = keypress_to_frame, readout_and_trajectory, readout_and_trajectory_sleigh,
        full_layer_switch
);
criterion_main!(benches);
