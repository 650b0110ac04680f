//! The explorer over any two chart axes: the Parameters pane shows and edits `chart.x`,
//! `chart.y` and their windows; the chart, the readout and the transition curves follow the
//! axes (the gait plane (A, Omega) through the forward map, checked against the inverse map);
//! the legend says where the curves are not defined; a gait-plane frame (snapshot).

use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};
use sleigh_roll::app::axes::Axis;
use sleigh_roll::app::preset;
use sleigh_roll::app::render::{frame_text, settled_state};
use sleigh_roll::app::scenario::Scenario;
use sleigh_roll::app::tui::engine::{AnalysisEngine, Engine};
use sleigh_roll::app::tui::fields::FieldId;
use sleigh_roll::app::tui::jobs::run_sync;
use sleigh_roll::app::tui::state::{Focus, State};
use sleigh_roll::app::tui::update::{Command, Event, update};
use sleigh_roll::app::tui::{ColorDepth, Marker, TuiOptions};

fn opts() -> TuiOptions {
    TuiOptions {
        marker: Marker::Braille,
        color: ColorDepth::None,
        mouse: false,
    }
}

/// A preset with a small grid (the debug-build tests stay fast).
fn small(name: &str, grid: [usize; 2]) -> Scenario {
    let mut s = preset::load(name).unwrap();
    s.chart.grid = grid;
    s
}

fn press(s: State, c: KeyCode) -> (State, Vec<Command>) {
    update(s, Event::Key(KeyEvent::new(c, KeyModifiers::NONE)))
}

fn key(s: State, c: KeyCode) -> State {
    let (s, cmds) = press(s, c);
    run_sync(&AnalysisEngine, s, cmds)
}

fn select(mut s: State, id: FieldId) -> State {
    if s.focus != Focus::Params {
        s = key(s, KeyCode::Tab);
    }
    let i = s.fields().iter().position(|f| *f == id).unwrap();
    s.selected = i;
    s
}

#[test]
fn the_parameters_pane_cycles_the_x_axis_to_the_gait_plane() {
    let s = settled_state(
        &AnalysisEngine,
        &small("default", [12, 8]),
        "default",
        120,
        40,
        None,
    )
    .unwrap();
    let s = select(s, FieldId::XAxis);
    let t = frame_text(&s, 120, 40, &opts());
    assert!(t.contains(">x             delta"), "{t}");
    assert!(t.contains(" y             epsilon"), "{t}");
    // Right: x = epsilon (y swaps to delta); right again: the gait (A, Omega).
    let s = key(s, KeyCode::Right);
    assert_eq!(s.scenario.axes(), (Axis::Epsilon, Axis::Delta));
    let (s, cmds) = press(s, KeyCode::Right);
    assert_eq!(s.scenario.axes(), (Axis::Amplitude, Axis::Omega));
    assert!(
        cmds.iter().any(|c| matches!(c, Command::Chart { .. })),
        "a new axis recomputes the chart"
    );
    let s = run_sync(&AnalysisEngine, s, cmds);
    assert_eq!(s.scenario.axis_window(0), [0.02, 1.0]);
    assert_eq!(s.scenario.axis_window(1), [0.3, 2.0]);
    // The cursor is the scenario cursor's gait: (0.7, 0.02) is A = 0.168 N m, Omega = 0.987
    // rad/s (inverse map); the readout there is back at (0.7, 0.02) (forward map).
    let (a, w) = s.cursor;
    assert!(
        (a - 0.1683).abs() < 5e-4 && (w - 0.9872).abs() < 5e-4,
        "{a} {w}"
    );
    let rd = s.readout.ok().unwrap();
    assert!(
        (rd.equation.delta - 0.7).abs() < 1e-6,
        "{}",
        rd.equation.delta
    );
    assert!(
        (rd.equation.epsilon - 0.02).abs() < 1e-6,
        "{}",
        rd.equation.epsilon
    );
    let t = frame_text(&s, 120, 40, &opts());
    for want in [
        "Stability: omega vs amplitude",
        ">x             amplitude",
        " y             omega",
        " x.min         0.02",
        " y.max         2",
        "amplitude (N m)",
        "omega (rad/s)",
        "Floquet at delta 0.7, epsilon 0.02",
    ] {
        assert!(t.contains(want), "{want:?} missing:\n{t}");
    }
    // The window fields edit the gait window, with the axis's own step (1/50 of the window
    // rounded down to a power of ten: 0.01 N m).
    let s = select(s, FieldId::DeltaMax);
    let s = key(s, KeyCode::Left);
    assert_eq!(s.scenario.axis_window(0), [0.02, 0.99]);
    assert_eq!(s.scenario.chart.x_range, Some([0.02, 0.99]));
}

#[test]
fn typed_axes_are_checked_and_undo_restores_the_axes() {
    let s = settled_state(
        &AnalysisEngine,
        &small("default", [8, 6]),
        "default",
        120,
        40,
        None,
    )
    .unwrap();
    let mut s = select(s, FieldId::YAxis);
    s = key(s, KeyCode::Enter);
    s.edit = Some("body.c_psi".into());
    s = key(s, KeyCode::Enter);
    assert_eq!(s.scenario.axes().1.name(), "body.c_psi");
    let w = s.scenario.axis_window(1);
    assert!(
        (w[0] - 0.005).abs() < 1e-15 && (w[1] - 0.015).abs() < 1e-15,
        "{w:?}"
    );
    // The cursor's c_psi is the body's (0.01); delta stays the scenario cursor's.
    assert_eq!(s.cursor, (0.7, 0.01));
    // No curves on (delta, C_psi): the legend says so.
    assert!(s.curves.ok().is_none_or(|c| c.is_empty()));
    let t = frame_text(&s, 120, 40, &opts());
    assert!(t.contains("(curves undefined here)"), "{t}");
    // A name that is not an axis is refused with the list of axes.
    s = key(s, KeyCode::Enter);
    s.edit = Some("body.nope".into());
    s = key(s, KeyCode::Enter);
    let msg = s.message.clone().unwrap();
    assert!(msg.error && msg.text.contains("is not an axis"), "{msg:?}");
    assert_eq!(s.scenario.axes().1.name(), "body.c_psi");
    // Undo: back to (delta, epsilon) and the scenario cursor.
    s.edit = None;
    s = key(s, KeyCode::Esc);
    s.focus = Focus::Chart;
    s = key(s, KeyCode::Char('u'));
    assert_eq!(s.scenario.axes(), (Axis::Delta, Axis::Epsilon));
    assert_eq!(s.cursor, (0.7, 0.02));
}

#[test]
fn gait_plane_curves_and_readouts_agree_with_the_inverse_map() {
    let sc = small("gait-plane", [16, 12]);
    // Curves: traced in (delta, epsilon), placed at their gait; the forward map of that gait
    // is the traced (delta, epsilon) again.
    let curves = AnalysisEngine.curves(&sc, 2).unwrap();
    assert!(curves.len() > 20, "{}", curves.len());
    let plane = sleigh_roll::app::axes::Plane::new(&sc).unwrap();
    for c in &curves {
        let back = plane.equation_at(c.at.0, c.at.1).unwrap().equation;
        assert!(
            (back.delta - c.delta).abs() < 1e-6 * c.delta.abs().max(1.0)
                && (back.epsilon - c.epsilon).abs() < 1e-6 * c.epsilon.max(1.0),
            "{c:?} -> ({}, {})",
            back.delta,
            back.epsilon
        );
    }
    // The chart's classes are the readout's at the same gait, and both the CLI's (`floquet
    // --amplitude A --omega W` computes the same forward map; here through the source's own
    // inverse map from the readout's (delta, epsilon)).
    let chart = AnalysisEngine
        .chart(
            &sleigh_roll::app::tui::engine::ChartRequest {
                scenario: sc.clone(),
                n_delta: 16,
                n_epsilon: 12,
            },
            &std::sync::atomic::AtomicBool::new(false),
            None,
        )
        .unwrap();
    let source = sc.source().unwrap();
    for p in chart.points.iter().step_by(7) {
        let rd = AnalysisEngine.readout(&sc, p.delta, p.epsilon).unwrap();
        assert_eq!(rd.floquet.class, p.class, "{p:?}");
        let ph = rd.physical.unwrap();
        assert!((ph.amplitude - p.delta).abs() < 1e-12 && (ph.omega - p.epsilon).abs() < 1e-12);
        let inv = source
            .at(rd.equation.delta, rd.equation.epsilon)
            .unwrap()
            .physical
            .unwrap()
            .gait;
        assert!(
            (inv.amplitude - p.delta).abs() < 1e-6 * p.delta
                && (inv.omega - p.epsilon).abs() < 1e-6 * p.epsilon,
            "{p:?} -> {inv:?}"
        );
    }
}

#[test]
fn render_takes_the_axes_and_the_legend_notes_missing_curves() {
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_sleigh-roll"))
        .args([
            "render",
            "--x",
            "epsilon:0:1",
            "--y",
            "body.c_psi:0.001:0.05",
            "--set",
            "chart.grid=[12,8]",
            "--size",
            "120x40",
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let t = String::from_utf8(o.stdout).unwrap();
    assert!(t.contains("Stability: body.c_psi vs epsilon"), "{t}");
    assert!(t.contains("(curves undefined here)"), "{t}");
    assert!(t.contains(" y.min         0.001"), "{t}");
    assert!(
        t.contains("body.c_psi (kg m2/s)"),
        "the y title with its unit:\n{t}"
    );
    // A bad axis typed on the command line is a usage error.
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_sleigh-roll"))
        .args(["render", "--x", "amplitude:0.1:1"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("chart.y"));
}

/// The gait-plane preset's frame from the real analysis (a reduced grid).
#[test]
fn gait_plane_frame_snapshot() {
    let s = settled_state(
        &AnalysisEngine,
        &small("gait-plane", [40, 30]),
        "gait-plane",
        120,
        40,
        None,
    )
    .unwrap();
    let t = frame_text(&s, 120, 40, &opts());
    insta::assert_snapshot!("gait_plane_120x40_braille", t);
}

#[test]
fn render_titles_both_axes_with_full_names_and_units() {
    for size in ["120x40", "200x60"] {
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_sleigh-roll"))
            .args([
                "render",
                "--x",
                "body.semi_major:0.1:0.2",
                "--y",
                "body.semi_minor:0.03:0.06",
                "--set",
                "chart.grid=[12,8]",
                "--size",
                size,
            ])
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let t = String::from_utf8(o.stdout).unwrap();
        assert!(t.contains("body.semi_major (m)"), "{size}:\n{t}");
        assert!(t.contains("body.semi_minor (m)"), "{size}:\n{t}");
        // The legend's cursor names its coordinates.
        assert!(
            t.contains("+ semi_major 0.125, semi_minor 0.05"),
            "{size}:\n{t}"
        );
        // The window rows sit under their axis row.
        let rows: Vec<&str> = t.lines().collect();
        let at = |p: &str| rows.iter().position(|l| l.contains(p)).unwrap();
        assert_eq!(at("│ x.min"), at("│ x   ") + 1, "{t}");
        assert_eq!(at("│ y.min"), at("│ y   ") + 1, "{t}");
    }
}

#[test]
fn axis_titles_shorten_by_the_documented_rule_and_stay_distinct() {
    use sleigh_roll::app::axes::FIELDS;
    use sleigh_roll::app::tui::view::plot::axis_title_fit;
    let t = "body.semi_major (m)";
    assert_eq!(axis_title_fit(t, 40, false), t);
    assert_eq!(axis_title_fit(t, 15, false), "semi_major (m)");
    assert_eq!(axis_title_fit(t, 8, false), "semi_ma…");
    assert_eq!(axis_title_fit(t, 8, true), "semi_...");
    // The group prefix can go because the last components are unique.
    let mut leaves: Vec<&str> = FIELDS
        .iter()
        .map(|f| f.path.rsplit('.').next().unwrap())
        .chain(["delta", "epsilon", "amplitude", "omega", "xi_bar"])
        .collect();
    let n = leaves.len();
    leaves.sort_unstable();
    leaves.dedup();
    assert_eq!(leaves.len(), n, "field names' last components are distinct");
}
