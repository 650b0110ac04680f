//! The Floquet readout's text: symbols per mode, significant digits, no negative zero, one
//! form per pane size, and det M from the monodromy's entries checked against Abel's identity.

use sleigh_roll::analysis::floquet::floquet;
use sleigh_roll::analysis::hill::HillEquation;
use sleigh_roll::app::render::{frame_text, settled_state};
use sleigh_roll::app::scenario::{Mode, Scenario};
use sleigh_roll::app::tui::engine::{AnalysisEngine, Engine};
use sleigh_roll::app::tui::view::readout::{Glyphs, compact_lines, full_width, lines, sig};
use sleigh_roll::app::tui::{Marker, TuiOptions};

fn opts(marker: Marker) -> TuiOptions {
    TuiOptions {
        marker,
        color: sleigh_roll::app::tui::ColorDepth::None,
        mouse: false,
    }
}

#[test]
fn significant_digits_and_no_negative_zero() {
    assert_eq!(sig(2.662e-5, 4), "2.662e-5");
    assert_eq!(sig(0.072480, 4), "0.07248");
    assert_eq!(sig(-0.0, 4), "0");
    assert_eq!(sig(-1e-20, 4), "-1e-20", "small is not zero");
    assert_eq!(sig(-0.00000004, 2), "-4e-8");
    assert_eq!(sig(1.0, 5), "1");
    assert_eq!(sig(-1.23456e-100, 5), "-1.2346e-100");
    assert_eq!(sig(123456.0, 5), "1.2346e5");
    assert_eq!(sig(9999.96, 5), "1e4");
}

#[test]
fn det_from_entries_matches_abel_to_integration_accuracy() {
    // Independent reference: Abel's identity det M = exp(-2 pi xi0) for eq:hom_lin.
    for (d, e, xi0) in [
        (0.7, 0.3, 0.05),
        (0.25, 0.1, 0.0),
        (1.3, 0.8, 0.2),
        (2.1, 0.4, -0.03),
    ] {
        let eq = HillEquation {
            xi0,
            ..HillEquation::mathieu(d, e)
        };
        let f = floquet(&eq);
        let abel = (-std::f64::consts::TAU * xi0).exp();
        let rel = ((f.det_from_entries() - abel) / abel).abs();
        assert!(rel < 1e-9, "({d}, {e}, {xi0}): rel {rel:e}");
        // `det` itself is set from Abel (unchanged numerics).
        assert!(((f.det - abel) / abel).abs() < 1e-14);
    }
}

#[test]
fn unicode_mode_writes_lambda_and_mu_ascii_mode_l_and_mu() {
    let mut s = Scenario {
        mode: Mode::Hill,
        ..Scenario::default()
    };
    s.hill.xi0 = 0.05;
    let r = AnalysisEngine.readout(&s, 0.7, 0.02).unwrap();
    let u = compact_lines(&r, 44, &Glyphs::UNICODE).join("\n");
    assert!(u.contains("\u{3bb}1 ") && u.contains("|\u{3bb}2| "), "{u}");
    assert!(u.contains("\u{3bc}1 ") && u.contains("Abel "), "{u}");
    let full = lines(&r, &Glyphs::UNICODE).join("\n");
    assert!(full.contains("exp(-2\u{3c0} \u{3be}0) = "), "{full}");
    assert!(
        u.contains("|\u{3bb}1|, |\u{3bb}2| < 1"),
        "class names the same symbols: {u}"
    );
    let a = lines(&r, &Glyphs::ASCII).join("\n");
    assert!(
        a.contains("l1 = ") && a.contains("mu2 = ") && a.contains("exp(-2 pi xi0) = "),
        "{a}"
    );
    assert!(a.is_ascii() && !a.contains("lambda"), "{a}");
    // Small values keep their digits (not 0.00003 + 0.00000i); no negative zero anywhere.
    let r = AnalysisEngine
        .readout(&Scenario::default(), 0.7, 0.02)
        .unwrap();
    let t = compact_lines(&r, 44, &Glyphs::ASCII).join("\n");
    let l2 = r.floquet.multipliers[1];
    assert!(t.contains(&format!("l2 {}+0i", sig(l2.re, 4))), "{t}");
    assert!(
        !t.contains("-0 ") && !t.contains("-0+") && !t.contains("-0i"),
        "{t}"
    );
}

#[test]
fn one_form_per_size_whatever_the_values() {
    // Across points of every kind the readout pane of a given size uses one form: the full
    // form's "=" lines, or the compact "name value" items.
    for (mode, size) in [
        (Mode::Hill, (120, 40)),
        (Mode::Hill, (80, 24)),
        (Mode::Sleigh, (120, 40)),
        (Mode::Sleigh, (80, 24)),
        (Mode::Hill, (200, 60)),
    ] {
        let mut sc = Scenario {
            mode,
            ..Scenario::default()
        };
        sc.chart.grid = [8, 6];
        sc.chart.overlays.clear();
        sc.trajectory.periods = 2;
        let mut forms = std::collections::BTreeSet::new();
        for cursor in [
            (0.7, 0.02),
            (0.25, 0.1),
            (1.0, 0.9),
            (-0.2, 0.5),
            (2.4, 0.05),
        ] {
            let s = settled_state(&AnalysisEngine, &sc, "t", size.0, size.1, Some(cursor)).unwrap();
            let Some(Ok(_)) = &s.readout.value else {
                continue;
            };
            let t = frame_text(&s, size.0, size.1, &opts(Marker::Ascii));
            forms.insert(t.contains("tr M = "));
        }
        assert_eq!(forms.len(), 1, "{mode:?} {size:?}: both forms seen");
    }
    // The full form needs its widest possible line.
    assert!(
        full_width(false, &Glyphs::ASCII) <= 34,
        "hill full form fits a 34-column pane"
    );
}

#[test]
fn the_unreachable_message_reads_as_one_bound() {
    // Was "delta must exceed -3.380747 epsilon = -0.000000": two numbers, and a negative zero.
    let e = AnalysisEngine
        .readout(&Scenario::default(), -0.3, 0.0)
        .unwrap_err();
    assert!(e.contains("delta must exceed 0 here"), "{e}");
    // No negative zero anywhere (the point's own delta = -0.3 is a real negative number).
    assert!(
        !e.contains("-0.000000") && !e.contains("-0 ") && !e.contains("-0)"),
        "{e}"
    );
    let e = AnalysisEngine
        .readout(&Scenario::default(), -0.3, 0.01)
        .unwrap_err();
    assert!(e.contains("delta must exceed -0.033807 here"), "{e}");
}

#[test]
fn status_messages_end_in_an_ellipsis_and_typing_shows_the_range() {
    use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};
    use sleigh_roll::app::tui::engine::SyntheticEngine;
    use sleigh_roll::app::tui::update::{Event, update};
    let sc = Scenario {
        mode: Mode::Hill,
        ..Scenario::default()
    };
    let mut s = settled_state(&SyntheticEngine, &sc, "t", 80, 24, None).unwrap();
    s.message = Some(sleigh_roll::app::tui::state::Message {
        text: "refused: ".to_string() + &"a long reason ".repeat(10),
        error: true,
        id: 1,
    });
    for (m, dots) in [(Marker::Ascii, "..."), (Marker::Braille, "\u{2026}")] {
        let t = frame_text(&s, 80, 24, &opts(m));
        let last = t.lines().last().unwrap();
        // Cut with an ellipsis, and the message log holds the rest.
        assert!(
            last.trim_end().ends_with(&format!("{dots}(! log)")),
            "{last:?}"
        );
        assert_eq!(last.chars().count(), 80);
    }
    // Typing a value: the hint names Enter / Esc and the field's valid range.
    let key = |s, c| update(s, Event::Key(KeyEvent::new(c, KeyModifiers::NONE))).0;
    s.message = None;
    let mut s = key(s, KeyCode::Tab);
    while s.selected_field() != sleigh_roll::app::tui::fields::FieldId::NEps {
        s = key(s, KeyCode::Down);
    }
    s.size = (120, 40);
    let s = key(s, KeyCode::Enter);
    let t = frame_text(&s, 120, 40, &opts(Marker::Ascii));
    let last = t.lines().last().unwrap();
    assert!(
        last.contains("Enter accept  Esc cancel") && last.contains("2..=2000"),
        "{last}"
    );
}

#[test]
fn the_typing_hint_keeps_the_range_over_the_timings() {
    // Interactively the status line also shows compute times; the field's valid range (for
    // xi_bar: "a number, or off") goes first, the timings only in the room left.
    use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};
    use sleigh_roll::app::tui::engine::SyntheticEngine;
    use sleigh_roll::app::tui::fields::FieldId;
    use sleigh_roll::app::tui::update::{Event, update};
    let key = |s, c| update(s, Event::Key(KeyEvent::new(c, KeyModifiers::NONE))).0;
    let mut s = settled_state(
        &SyntheticEngine,
        &Scenario::default(),
        "default",
        120,
        40,
        None,
    )
    .unwrap();
    s.interactive = true;
    s.timings.chart_ms = Some(269.0);
    s.timings.readout_ms = Some(20.0);
    s.timings.trajectory_ms = Some(25.0);
    // (On the chart: with the Parameters focused the selected field's description takes
    // the room.)
    let idle = frame_text(&s, 120, 40, &opts(Marker::Braille));
    let mut s = key(s, KeyCode::Tab);
    while s.selected_field() != FieldId::XiBarTarget {
        s = key(s, KeyCode::Down);
    }
    assert!(
        idle.lines().last().unwrap().contains("chart 269 ms"),
        "timings shown when there is room:\n{}",
        idle.lines().last().unwrap()
    );
    let s = key(s, KeyCode::Enter);
    let t = frame_text(&s, 120, 40, &opts(Marker::Braille));
    let last = t.lines().last().unwrap();
    assert!(
        last.contains("Enter accept  Esc cancel") && last.contains("a number, or off"),
        "{last}"
    );
}

#[test]
fn the_readout_shows_the_heat_map_layer_at_the_cursor() {
    use sleigh_roll::app::scenario::LayerName;
    use sleigh_roll::app::tui::view::readout::{layer_line, sig4};
    let mut sc = Scenario::default();
    sc.chart.grid = [40, 20];
    for (layer, name) in [
        (LayerName::Forcing, "forcing"),
        (LayerName::XiBar, "xi_bar"),
        (LayerName::MaxAbs, "max_abs"),
    ] {
        sc.chart.layer = layer;
        let s = settled_state(&AnalysisEngine, &sc, "t", 120, 40, Some((0.7, 0.02))).unwrap();
        let chart = s.chart.ok().unwrap();
        let p = chart.nearest(0.7, 0.02).unwrap();
        let v = match layer {
            LayerName::Forcing => p.forcing,
            LayerName::XiBar => p.xi_bar,
            _ => p.max_abs,
        }
        .unwrap();
        let want = format!("{name} {}", sig4(v));
        assert_eq!(layer_line(&s).as_deref(), Some(want.as_str()));
        // In the readout pane: in a free row, or (the physical point's lines fill it here)
        // at the end of the last one.
        let t = frame_text(&s, 120, 40, &opts(Marker::Braille));
        let pane: Vec<&str> = t.lines().filter_map(|l| l.split("││").nth(2)).collect();
        assert!(pane.iter().any(|l| l.contains(&want)), "{layer:?}:\n{t}");
    }
    // The classes layer has no value line.
    sc.chart.layer = LayerName::Stability;
    let s = settled_state(&AnalysisEngine, &sc, "t", 120, 40, Some((0.7, 0.02))).unwrap();
    assert_eq!(layer_line(&s), None);
    assert!(!frame_text(&s, 120, 40, &opts(Marker::Braille)).contains("nearest chart point"));
}
