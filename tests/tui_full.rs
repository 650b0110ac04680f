//! The explorer's full-model layers (issue 11) drawn from the real analysis: the agreement
//! layer of preset `full-vs-reduced` is readable without colour (its own glyphs and legend),
//! and differs from the reduced stability layer where the two models disagree; with a
//! full-model layer the Floquet readout shows the reduced and the full verdicts side by side,
//! the values of `sleigh-roll floquet --model full` at the cursor.

use sleigh_roll::app::preset;
use sleigh_roll::app::scenario::{LayerName, Overlay};
use sleigh_roll::app::tui::engine::AnalysisEngine;
use sleigh_roll::app::tui::view::readout::sig4;
use sleigh_roll::app::tui::worker::{frame_text, settled_state};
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
