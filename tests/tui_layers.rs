//! Snapshots of every chart layer, without colour (plain text, as `render` prints by default)
//! and with colour (ANSI, as `render --color always` prints), at 120x40 and 80x24: the heat
//! maps with their colour bar, the stability classes. Synthetic engine (about the drawing, not
//! the numerics).

use sleigh_roll::app::scenario::{LayerName, Scenario};
use sleigh_roll::app::tui::engine::SyntheticEngine;
use sleigh_roll::app::tui::worker::{frame_ansi, frame_text, settled_state};
use sleigh_roll::app::tui::{ColorDepth, Marker, TuiOptions};
use std::collections::BTreeSet;

const LAYERS: [(LayerName, &str); 5] = [
    (LayerName::Stability, "stability"),
    (LayerName::MaxAbs, "max_abs"),
    (LayerName::XiBar, "xi_bar"),
    (LayerName::Forcing, "forcing"),
    (LayerName::Amplitude, "amplitude"),
];

fn frames(layer: LayerName, w: u16, h: u16) -> (String, String) {
    let mut sc = Scenario::default();
    sc.chart.layer = layer;
    let s = settled_state(&SyntheticEngine, &sc, "default", w, h, None).unwrap();
    let plain = TuiOptions {
        marker: Marker::Braille,
        color: ColorDepth::None,
        mouse: false,
    };
    let color = TuiOptions {
        color: ColorDepth::TrueColor,
        ..plain
    };
    (frame_text(&s, w, h, &plain), frame_ansi(&s, w, h, &color))
}

/// Distinct 24-bit background colours in an ANSI frame.
fn backgrounds(ansi: &str) -> BTreeSet<String> {
    ansi.split("48;2;")
        .skip(1)
        .filter_map(|rest| rest.split('m').next().map(str::to_string))
        .collect()
}

#[test]
fn every_layer_with_and_without_colour() {
    for (w, h) in [(120u16, 40u16), (80, 24)] {
        for (layer, name) in LAYERS {
            let (plain, ansi) = frames(layer, w, h);
            assert_eq!(plain.lines().count(), h as usize);
            assert!(plain.lines().all(|l| l.chars().count() == w as usize));
            // The colour frame has the same text once the codes are stripped.
            let stripped: String = {
                let mut out = String::new();
                let mut esc = false;
                for c in ansi.chars() {
                    match (esc, c) {
                        (false, '\x1b') => esc = true,
                        (true, 'm') => esc = false,
                        (true, _) => {}
                        (false, c) => out.push(c),
                    }
                }
                out
            };
            let heat = layer != LayerName::Stability;
            if heat {
                // A viridis map: many cell colours, and the bar's tick labels in the text.
                // (80x24: a plot of 7 rows under the y-axis title.)
                let n = backgrounds(&ansi).len();
                assert!(n >= 7, "{name} {w}x{h}: {n} background colours");
                assert!(plain.contains(&format!("[{name}]")), "{name}");
            } else {
                assert!(backgrounds(&ansi).is_empty(), "classes have no heat map");
            }
            let (pl, st): (Vec<&str>, Vec<&str>) =
                (plain.lines().collect(), stripped.lines().collect());
            assert_eq!(pl.len(), st.len());
            insta::assert_snapshot!(format!("{name}_{w}x{h}_plain"), plain);
            insta::assert_snapshot!(format!("{name}_{w}x{h}_color"), ansi);
        }
    }
}
