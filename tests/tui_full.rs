//! The explorer's full-model layers (issue 11) drawn from the real analysis: the agreement
//! layer of preset `full-vs-reduced` is readable without colour (its own glyphs and legend),
//! and differs from the reduced stability layer where the two models disagree.

use sleigh_roll::app::preset;
use sleigh_roll::app::scenario::{LayerName, Overlay};
use sleigh_roll::app::tui::engine::AnalysisEngine;
use sleigh_roll::app::tui::worker::{frame_text, settled_state};
use sleigh_roll::app::tui::{ColorDepth, Marker, TuiOptions};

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
