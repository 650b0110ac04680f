//! Frames drawn from the real analysis (render_frame): what the panes show agrees with the
//! analysis layer at the same point, and a rendered frame is byte-for-byte reproducible.

use sleigh_roll::analysis::floquet::floquet;
use sleigh_roll::analysis::hill::HillEquation;
use sleigh_roll::app::preset;
use sleigh_roll::app::render::render_frame;
use sleigh_roll::app::scenario::{Mode, Scenario};
use sleigh_roll::app::tui::{ColorDepth, Marker, TuiOptions};

fn opts(marker: Marker) -> TuiOptions {
    TuiOptions {
        marker,
        color: ColorDepth::None,
        mouse: false,
    }
}

fn small_hill() -> Scenario {
    let mut s = Scenario {
        mode: Mode::Hill,
        ..Scenario::default()
    };
    s.chart.grid = [60, 30];
    s.trajectory.periods = 10;
    s
}

#[test]
fn hill_frame_shows_the_floquet_readout_of_the_cursor_point() {
    let s = small_hill();
    let t = render_frame(&s, "hill", 120, 40, Some((0.25, 0.1)), &opts(Marker::Ascii)).unwrap();
    assert_eq!(t.lines().count(), 40);
    assert!(t.lines().all(|l| l.chars().count() == 120));
    // Independent: the analysis layer at the same point.
    let f = floquet(&HillEquation::mathieu(0.25, 0.1));
    assert!(
        f.class.is_unstable(),
        "the first Mathieu tongue at (0.25, 0.1)"
    );
    assert!(t.contains("unstable-2T"), "{t}");
    let tr = sleigh_roll::app::tui::view::readout::sig(f.trace, 5);
    assert!(t.contains(&format!("tr M = {tr}")), "{t}");
    // det M from the monodromy's entries next to Abel's exp(-2 pi xi0) = 1 (undamped).
    let de = sleigh_roll::app::tui::view::readout::sig(f.det_from_entries(), 5);
    assert!(t.contains(&format!("det M = {de} (entries)")), "{t}");
    assert!(t.contains("exp(-2 pi xi0) = 1"), "{t}");
    assert!(t.contains("Floquet at (0.25, 0.1)"));
    assert!(t.contains("chart done"));
    // Stable point between the tongues.
    let t = render_frame(&s, "hill", 120, 40, Some((0.5, 0.1)), &opts(Marker::Ascii)).unwrap();
    assert!(t.contains("bounded"), "{t}");
}

#[test]
fn the_chart_shows_tongues_dense_and_stable_sparse() {
    let s = small_hill();
    let t = render_frame(&s, "hill", 120, 40, None, &opts(Marker::Ascii)).unwrap();
    // The bottom plot row (epsilon = 0 .. small) has stable dots; the negative-delta corner
    // (delta < 0 is unstable for the Mathieu equation) is dense.
    let rows: Vec<&str> = t.lines().collect();
    let chart_row = rows
        .iter()
        .find(|l| l.contains("   0.0 "))
        .expect("epsilon = 0 row");
    let plot = &chart_row[chart_row.find("   0.0 ").unwrap() + 7..];
    assert!(plot.starts_with('#'), "{chart_row}");
    assert!(plot.contains('.'), "{chart_row}");
}

#[test]
fn render_is_reproducible_byte_for_byte() {
    let s = small_hill();
    let a = render_frame(
        &s,
        "hill",
        100,
        30,
        Some((1.0, 0.3)),
        &opts(Marker::Braille),
    )
    .unwrap();
    let b = render_frame(
        &s,
        "hill",
        100,
        30,
        Some((1.0, 0.3)),
        &opts(Marker::Braille),
    )
    .unwrap();
    assert_eq!(a, b);
}

#[test]
fn every_builtin_preset_renders_at_80x24_without_panicking() {
    for p in preset::builtin() {
        let mut s = preset::load(&p.name).unwrap();
        s.chart.grid = [24, 12];
        s.trajectory.periods = s.trajectory.periods.min(5);
        // Transition curves in sleigh mode cost ~0.3 s each in the dev profile; they have their
        // own tests in the analysis layer.
        s.chart
            .overlays
            .retain(|o| *o != sleigh_roll::app::scenario::Overlay::Curves);
        let t = render_frame(&s, &p.name, 80, 24, None, &opts(Marker::Ascii)).unwrap();
        assert_eq!(t.lines().count(), 24, "{}", p.name);
        assert!(
            t.contains(&p.name),
            "{}: status bar names the preset",
            p.name
        );
        // The Floquet readout (bottom right) fits: no row runs into the right border (nothing
        // cut mid-number), and the last items of the compact form are on screen.
        let rows: Vec<Vec<char>> = t.lines().map(|l| l.chars().collect()).collect();
        let top = rows
            .iter()
            .position(|r| r.iter().collect::<String>().contains("Floquet at"))
            .unwrap_or_else(|| panic!("{}: no readout pane\n{t}", p.name));
        // (Rows 1-6 may hold the unit-circle inset, which reaches the border by design.)
        for r in &rows[top + 8..rows.len() - 2] {
            assert_eq!(r[78], ' ', "{}: readout row cut at the border\n{t}", p.name);
        }
        if s.mode == Mode::Sleigh && s.chart.layer.is_full() {
            // A full-model layer: the two models' verdicts side by side come first (the
            // physical point's lines below the reduced readout may be cut at this size).
            for item in ["reduced: ", "full: ", "agreement: ", "Abel ", "rel "] {
                assert!(t.contains(item), "{}: {item} missing\n{t}", p.name);
            }
        } else if s.mode == Mode::Sleigh && !t.contains("no readout here") {
            for item in ["Abel ", "rel ", "beta ", "xi_bar ", "C_psi "] {
                assert!(t.contains(item), "{}: {item} missing\n{t}", p.name);
            }
        } else {
            assert!(t.contains("Abel "), "{}\n{t}", p.name);
        }
    }
}

#[test]
fn tiny_and_zero_sizes() {
    let s = small_hill();
    for (w, h) in [(1, 1), (2, 1), (59, 40), (120, 19), (60, 20)] {
        let t = render_frame(&s, "hill", w, h, None, &opts(Marker::Braille)).unwrap();
        assert_eq!(t.lines().count(), h as usize);
        if w < 60 || h < 20 {
            assert!(
                t.starts_with(&"terminal too small (need 60x20"[..w.min(30) as usize]),
                "{t}"
            );
        }
    }
    assert_eq!(
        render_frame(&s, "hill", 0, 0, None, &opts(Marker::Ascii)).unwrap(),
        ""
    );
}

#[test]
fn an_invalid_scenario_is_an_error_not_a_panic() {
    let mut s = small_hill();
    s.chart.grid = [0, 10];
    let e = render_frame(&s, "hill", 120, 40, None, &opts(Marker::Ascii)).unwrap_err();
    assert!(e.to_string().contains("chart.grid"), "{e}");
}

#[test]
fn sleigh_readout_shows_the_physical_point_of_the_inverse_map() {
    use sleigh_roll::app::tui::view::readout::sig4;
    let mut s = preset::load("fig2-limit-cycle").unwrap();
    s.chart.grid = [40, 20];
    s.trajectory.periods = 4;
    let t = render_frame(&s, "fig2-limit-cycle", 120, 40, None, &opts(Marker::Ascii)).unwrap();
    // The preset's cursor is the image of the paper's gait A = 0.103 N m, Omega = 0.77 rad/s.
    assert!(t.contains("A 0.103 N m  Omega 0.77 rad/s"), "{t}");
    // Independent: the analysis layer's point at the same cursor.
    let src = sleigh_roll::analysis::source::EquationSource::Sleigh(
        sleigh_roll::analysis::source::SleighSource {
            body: s.body().unwrap(),
            xi_bar: None,
        },
    );
    let pe = src.at(s.cursor.delta, s.cursor.epsilon).unwrap();
    let p = pe.physical.unwrap();
    assert!(
        t.contains(&format!("u_c {} m/s", sig4(p.limit_cycle.u_c))),
        "{t}"
    );
    assert!(
        t.contains(&format!("xi_bar {}", sig4(pe.equation.xi0))),
        "{t}"
    );
    // fig2 opens on its figure-8, with the nonlinear sleigh in the legend.
    assert!(t.contains("Limit cycle thetadot vs u"), "{t}");
    assert!(t.contains("N=nonlinear"), "{t}");
    // In psi(tau) the trajectory legend offers the nonlinear model in sleigh mode.
    s.trajectory.view = sleigh_roll::app::scenario::TrajectoryView::Time;
    let t = render_frame(&s, "fig2-limit-cycle", 120, 40, None, &opts(Marker::Ascii)).unwrap();
    assert!(t.contains("[3]N=nonlin"), "{t}");
}

#[test]
fn compact_readout_lines_fit_44_columns_and_9_rows_across_presets() {
    // The 80x24 readout is 44 x 9 inside its border: the compact form of real readouts at
    // points across every built-in preset's window fits it whole.
    use sleigh_roll::app::tui::engine::{AnalysisEngine, Engine};
    use sleigh_roll::app::tui::view::readout::{Glyphs, compact_lines};
    for p in preset::builtin() {
        let s = preset::load(&p.name).unwrap();
        let [d0, d1] = s.chart.delta;
        let [e0, e1] = s.chart.epsilon;
        for k in 0..9 {
            let (fd, fe) = ((k % 3) as f64 / 2.0, (k / 3) as f64 / 2.0);
            let (d, e) = (d0 + fd * (d1 - d0), e0 + fe * (e1 - e0));
            let Ok(r) = AnalysisEngine.readout(&s, d, e) else {
                continue;
            };
            let lines = compact_lines(&r, 44, &Glyphs::UNICODE);
            let text = lines.join("\n");
            assert!(lines.len() <= 9, "{} at ({d}, {e}):\n{text}", p.name);
            for l in &lines {
                assert!(l.chars().count() <= 44, "{} at ({d}, {e}): {l}", p.name);
            }
        }
    }
}
