//! The explorer's full-model layers (issue 11) drawn from the real analysis: the agreement
//! layer of preset `full-vs-reduced` is readable without colour (its own glyphs and legend),
//! and differs from the reduced stability layer where the two models disagree; with a
//! full-model layer the Floquet readout shows the reduced and the full verdicts side by side,
//! the values of `sleigh-roll floquet --model full` at the cursor.

use sleigh_roll::app::preset;
use sleigh_roll::app::render::{frame_text, settled_state};
use sleigh_roll::app::scenario::{LayerName, Overlay};
use sleigh_roll::app::tui::engine::AnalysisEngine;
use sleigh_roll::app::tui::view::readout::sig4;
use sleigh_roll::app::tui::{ColorDepth, Marker, TuiOptions};
use std::process::Command;

const OPTS: TuiOptions = TuiOptions {
    marker: Marker::Ascii,
    color: ColorDepth::None,
    mouse: false,
};

fn frame(layer: LayerName) -> String {
    let mut s = preset::load("full-vs-reduced").unwrap();
    s.chart.grid = [30, 12];
    s.chart.overlays.retain(|o| *o != Overlay::Curves);
    s.trajectory.periods = 3;
    s.chart.layer = layer;
    let st = settled_state(&AnalysisEngine, &s, "full-vs-reduced", 80, 24, None).unwrap();
    frame_text(&st, 80, 24, &OPTS)
}

/// The chart pane's plot cells at 80x24 (rows 1-8 right of the epsilon labels, inside the
/// border).
fn plot_chars(t: &str) -> String {
    t.lines()
        .skip(1)
        .take(8)
        .map(|l| l.chars().skip(7).take(71).collect::<String>())
        .collect()
}

#[test]
fn agreement_layer_of_full_vs_reduced_80x24_ascii() {
    let t = frame(LayerName::Agreement);
    assert!(t.contains("[agreement]"), "{t}");
    assert!(t.contains("reduced-only"), "legend: {t}");
    // The reduced-only-unstable region (upper left of the window) is drawn with its own glyph,
    // and so is the stable agreement.
    let plot = plot_chars(&t);
    assert!(plot.contains('r'), "{t}");
    assert!(plot.contains('.'), "{t}");
    // The stability layer at the same grid calls those points unstable instead.
    let stab = frame(LayerName::Stability);
    assert!(!plot_chars(&stab).contains('r'), "{stab}");
    assert!(plot_chars(&stab).matches('#').count() > plot.matches('#').count());
    insta::assert_snapshot!(t);
}

/// `floquet --model full` of the installed binary at (delta, epsilon) of preset
/// `full-vs-reduced`: the independent reference of the readout (another process, the CLI's own
/// code path).
fn cli_full(delta: f64, epsilon: f64) -> serde_json::Value {
    let o = Command::new(env!("CARGO_BIN_EXE_sleigh-roll"))
        .args(["floquet", "--preset", "full-vs-reduced", "--model", "full"])
        .args([
            "--delta",
            &delta.to_string(),
            "--epsilon",
            &epsilon.to_string(),
        ])
        .output()
        .expect("run sleigh-roll");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).unwrap()
}

fn num(v: &serde_json::Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

/// Equal up to serde_json's float parsing (may be an ulp or so off the shortest round trip).
fn same(a: f64, b: f64) -> bool {
    (a - b).abs() <= 4.0 * f64::EPSILON * a.abs()
}

#[test]
fn readout_shows_reduced_and_full_verdicts_of_floquet_model_full_side_by_side() {
    // The paper's comparison point (both stable) and one where only the reduced model is
    // unstable and the sleigh capsizes.
    for (name, d, e) in [("paper_point", 0.7, 0.02), ("reduced_only", 0.37, 0.5)] {
        let mut s = preset::load("full-vs-reduced").unwrap();
        s.chart.grid = [30, 12];
        s.chart.overlays.retain(|o| *o != Overlay::Curves);
        s.trajectory.periods = 3;
        let st = settled_state(
            &AnalysisEngine,
            &s,
            "full-vs-reduced",
            100,
            30,
            Some((d, e)),
        )
        .unwrap();
        let f = cli_full(d, e);
        // The readout's values are the CLI's.
        let rd = st.readout.value.as_ref().unwrap().as_ref().unwrap();
        let fa = rd
            .full
            .as_ref()
            .expect("full-model readout on the agreement layer");
        let o = fa.orbit.as_ref().unwrap();
        assert_eq!(o.class.as_str(), f["class"].as_str().unwrap(), "{name}");
        assert!(
            same(o.max_abs, num(&f["max_abs"])),
            "{name}: {} vs {f}",
            o.max_abs
        );
        assert!(
            same(fa.reduced.max_abs, num(&f["reduced"]["max_abs"])),
            "{name}"
        );
        assert_eq!(
            fa.reduced.class.as_str(),
            f["reduced"]["class"].as_str().unwrap()
        );
        assert_eq!(
            fa.agreement.unwrap().as_str(),
            f["agreement"].as_str().unwrap()
        );
        let settled = fa.settled.unwrap();
        assert_eq!(
            settled.class.as_str(),
            f["settled"]["class"].as_str().unwrap()
        );
        assert!(same(settled.max_abs_psi, num(&f["settled"]["max_abs_psi"])));
        // The orbits listed at the cursor: the CLI's `orbit` (the one the verdicts judge),
        // reached where the CLI's settled motion is that orbit.
        let [orbit] = rd.orbits.as_slice() else {
            panic!("{name}: one orbit expected: {:?}", rd.orbits)
        };
        assert_eq!(
            orbit.class.map(|c| c.as_str()),
            f["class"].as_str(),
            "{name}"
        );
        assert!(same(orbit.max_abs.unwrap(), num(&f["max_abs"])), "{name}");
        let deg = num(&f["orbit"]["max_abs_psi"]).to_degrees();
        assert!((orbit.max_abs_psi_deg - deg).abs() <= 1e-12 * deg, "{name}");
        assert!(orbit.branch, "{name}");
        assert_eq!(
            orbit.reached,
            f["settled"]["class"] == "periodic" && f["settled"]["same_orbit"] == true,
            "{name}"
        );
        // And the pane shows them, side by side where the width allows.
        let t = frame_text(&st, 100, 30, &OPTS);
        let reduced = format!(
            "reduced: {} |l|^2 {}",
            f["reduced"]["class"].as_str().unwrap(),
            sig4(num(&f["reduced"]["max_abs"]).powi(2))
        );
        let full = format!(
            "full: {} max|mult| {}",
            f["class"].as_str().unwrap(),
            sig4(num(&f["max_abs"]))
        );
        let agreement = format!("agreement: {}", f["agreement"].as_str().unwrap());
        for item in [&reduced, &full, &agreement] {
            assert!(t.contains(item.as_str()), "{name}: {item} not in\n{t}");
        }
        let settled_text = match f["settled"]["class"].as_str().unwrap() {
            "capsized" => "capsized: |psi| past 90 deg".to_string(),
            c => format!(
                "max|psi| {} deg ({c})",
                sig4(num(&f["settled"]["max_abs_psi"]).to_degrees())
            ),
        };
        assert!(
            t.contains(&settled_text),
            "{name}: {settled_text} not in\n{t}"
        );
        // An orbit the upright start does not reach is listed with its roll.
        if !orbit.reached {
            let line = format!("orbit max|psi| {} deg", sig4(deg));
            assert!(t.contains(&line), "{name}: {line} not in\n{t}");
            assert!(t.contains("not reached"), "{name}\n{t}");
        }
        insta::assert_snapshot!(format!("readout_side_by_side_{name}_100x30_ascii"), t);
    }
    // Without a full-model layer the readout stays the reduced one (no full-model work).
    let mut s = preset::load("full-vs-reduced").unwrap();
    s.chart.grid = [12, 6];
    s.chart.layer = LayerName::Stability;
    let st = settled_state(&AnalysisEngine, &s, "full-vs-reduced", 100, 30, None).unwrap();
    let rd = st.readout.value.as_ref().unwrap().as_ref().unwrap();
    assert!(rd.full.is_none());
    assert!(!frame_text(&st, 100, 30, &OPTS).contains("agreement:"));
}

/// The orbits of the synthetic engine's coexistence region (delta near 1, epsilon < 0.2: an
/// unstable branch and a stable orbit the upright start reaches), as the readout lists them
/// and the chart marks them, at 120x40 and 80x24 (about the drawing: the values are the
/// synthetic engine's).
#[test]
fn coexisting_orbits_are_listed_at_the_cursor_and_marked_on_the_chart() {
    use sleigh_roll::app::scenario::Scenario;
    use sleigh_roll::app::tui::engine::SyntheticEngine;
    let mut sc = Scenario::default();
    sc.chart.layer = LayerName::Agreement;
    sc.chart.grid = [60, 30];
    for (w, h) in [(120u16, 40u16), (80, 24)] {
        let st = settled_state(&SyntheticEngine, &sc, "default", w, h, Some((1.0, 0.1))).unwrap();
        let rd = st.readout.value.as_ref().unwrap().as_ref().unwrap();
        assert_eq!(rd.orbits.len(), 2);
        let t = frame_text(&st, w, h, &OPTS);
        for item in [
            "2 orbits coexist",
            "1 unstable-T  max|mult| 1.2",
            "max|psi| 34.38 deg",
            "2 stable  max|mult| 0.315",
            "max|psi| 11.46 deg",
            "reached",
        ] {
            assert!(t.contains(item), "{w}x{h}: {item} not in\n{t}");
        }
        // The chart marks the coexistence region with `h`, and says so in its legend.
        assert!(
            t.lines()
                .skip(1)
                .take(h as usize / 2)
                .any(|l| l.contains('h')),
            "{t}"
        );
        // (At 80 columns the agreement legend is cut before it.)
        assert!(t.contains("h 2+ orbits") || w == 80, "{w}x{h}\n{t}");
        insta::assert_snapshot!(format!("coexisting_orbits_{w}x{h}_ascii"), t);
    }
    // Away from it: one orbit, reached: nothing listed beyond the verdicts.
    let st = settled_state(&SyntheticEngine, &sc, "default", 120, 40, Some((0.7, 0.1))).unwrap();
    let t = frame_text(&st, 120, 40, &OPTS);
    assert!(
        !t.contains("orbits coexist") && !t.contains("not reached"),
        "{t}"
    );
}

#[test]
fn orbit_lines_never_exceed_the_width_nor_split_an_item() {
    use sleigh_roll::analysis::floquet::Class;
    use sleigh_roll::app::tui::engine::OrbitSummary;
    use sleigh_roll::app::tui::view::readout::{Glyphs, orbit_lines};
    let o = |class, max_abs, deg, branch, reached| OrbitSummary {
        class,
        max_abs,
        max_abs_psi_deg: deg,
        branch,
        reached,
    };
    let orbits = [
        o(
            Some(Class::UnstableComplex),
            Some(1.2346e4),
            932.2,
            true,
            false,
        ),
        o(Some(Class::Stable), Some(0.315), 11.46, false, true),
        o(None, None, 45.0, false, false),
    ];
    for width in 24..80 {
        let lines = orbit_lines(&orbits, width, &Glyphs::ASCII);
        assert!(
            lines.iter().all(|l| l.chars().count() <= width),
            "{width}: {lines:?}"
        );
        let all = lines.join("\n");
        for item in [
            "1 unstable-complex",
            "max|mult| 1.235e4",
            "max|psi| 932.2 deg",
            "branch, past 90",
            "2 stable",
            "max|mult| 0.315",
            "3 attracting",
        ] {
            assert!(all.contains(item), "{width}: {item} in {lines:?}");
        }
    }
    // One orbit, the branch, reached: the verdicts above say it all; not reached: its roll.
    assert_eq!(orbit_lines(&orbits[..1], 30, &Glyphs::ASCII).len(), 2);
    let reached = [o(Some(Class::Stable), Some(0.3), 10.0, true, true)];
    assert!(orbit_lines(&reached, 40, &Glyphs::ASCII).is_empty());
    assert_eq!(
        orbit_lines(&orbits[..1], 40, &Glyphs::UNICODE),
        ["orbit max|\u{3c8}| 932.2\u{b0}  not reached"]
    );
}
