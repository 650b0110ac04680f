//! Colours and glyphs as a reader tells them apart: the 16-colour heat-map ramp rises in
//! lightness, and every meaning of the chart and trajectory panes has its own glyph and colour.

use sleigh_roll::app::colormap::{self, Rgb};

/// The relative luminance of xterm's default colour for an ANSI index, from the RGB of
/// xterm's documented palette (written out here, not taken from the code under test).
fn xterm_luminance(index: u8) -> f64 {
    const XTERM: [(u8, u8, u8); 16] = [
        (0, 0, 0),
        (205, 0, 0),
        (0, 205, 0),
        (205, 205, 0),
        (0, 0, 238),
        (205, 0, 205),
        (0, 205, 205),
        (229, 229, 229),
        (127, 127, 127),
        (255, 0, 0),
        (0, 255, 0),
        (255, 255, 0),
        (92, 92, 255),
        (255, 0, 255),
        (0, 255, 255),
        (255, 255, 255),
    ];
    let (r, g, b) = XTERM[index as usize];
    assert_eq!(colormap::xterm16(index), Rgb { r, g, b });
    // WCAG: linearised sRGB, Rec. 709 weights.
    let lin = |c: u8| {
        let v = c as f64 / 255.0;
        if v <= 0.04045 {
            v / 12.92
        } else {
            ((v + 0.055) / 1.055).powf(2.4)
        }
    };
    0.2126 * lin(r) + 0.7152 * lin(g) + 0.0722 * lin(b)
}

#[test]
fn the_16_colour_ramp_rises_in_lightness_and_the_xi_bar_locus_is_not_on_it() {
    let ramp: Vec<u8> = (0..=64)
        .map(|k| colormap::ansi16_by_lightness(k as f64 / 64.0))
        .collect();
    let lum: Vec<f64> = ramp.iter().map(|&i| xterm_luminance(i)).collect();
    for w in lum.windows(2) {
        assert!(w[1] >= w[0], "ramp {ramp:?} luminance {lum:?}");
    }
    // Every step of the ramp is used and is lighter than the one before.
    let mut steps = ramp.clone();
    steps.dedup();
    assert_eq!(steps, colormap::ANSI16_LIGHTNESS_RAMP);
    for w in steps.windows(2) {
        assert!(
            xterm_luminance(w[1]) > xterm_luminance(w[0]) + 0.03,
            "{steps:?}"
        );
    }
    assert_eq!(
        colormap::xterm16(4).relative_luminance(),
        xterm_luminance(4)
    );
    // The locus over a heat map is magenta (ANSI 5), which the ramp never uses, and it
    // differs in lightness from the ramp's low end (blue) by a visible step.
    assert!(!steps.contains(&5));
    assert!(xterm_luminance(5) - xterm_luminance(steps[0]) > 0.1);
}

use ratatui::style::Color;
use sleigh_roll::app::render::{frame_text, settled_state};
use sleigh_roll::app::scenario::{Bookmark, LayerName, Scenario};
use sleigh_roll::app::tui::engine::SyntheticEngine;
use sleigh_roll::app::tui::state::{State, TrajView};
use sleigh_roll::app::tui::view::{Theme, chart, heatmap, trajectory};
use sleigh_roll::app::tui::{ColorDepth, Marker, ThemeName, TuiOptions};

/// The display modes a reader meets: colour depths, NO_COLOR (braille and half blocks) and
/// ASCII.
const MODES: [(&str, Marker, ColorDepth); 8] = [
    ("truecolor", Marker::Braille, ColorDepth::TrueColor),
    ("256 colours", Marker::Braille, ColorDepth::Ansi256),
    ("16 colours", Marker::Braille, ColorDepth::Ansi16),
    (
        "16 colours, half blocks",
        Marker::HalfBlock,
        ColorDepth::Ansi16,
    ),
    ("NO_COLOR", Marker::Braille, ColorDepth::None),
    ("NO_COLOR, half blocks", Marker::HalfBlock, ColorDepth::None),
    ("ASCII", Marker::Ascii, ColorDepth::None),
    ("ASCII, colour", Marker::Ascii, ColorDepth::Ansi16),
];

const LAYERS: [LayerName; 5] = [
    LayerName::Stability,
    LayerName::Agreement,
    LayerName::Full,
    LayerName::XiBar,
    LayerName::Roll,
];

/// A settled sleigh-mode explorer on `layer`, with a bookmark, and on full-model layers a
/// point where two orbits coexist (so every mark the chart can draw is drawn).
fn state(layer: LayerName, view: TrajView) -> State {
    let mut sc = Scenario::default();
    sc.chart.layer = layer;
    sc.bookmarks.push(Bookmark {
        name: "r".into(),
        delta: 1.2,
        epsilon: 0.5,
    });
    let mut s = settled_state(&SyntheticEngine, &sc, "default", 200, 60, None).unwrap();
    if layer.is_full()
        && let Some(Ok(c)) = &mut s.chart.value
    {
        let n = c.points.len();
        for p in c.points[n / 2..n / 2 + 3].iter_mut() {
            if let Some(f) = &mut p.full {
                f.orbits = 2;
            }
        }
    }
    s.traj_view = view;
    s
}

/// The 16 named colours as ANSI indices (the ramp's colours are indexed).
fn ansi(c: Color) -> Option<u8> {
    use Color::*;
    Some(match c {
        Black => 0,
        Red => 1,
        Green => 2,
        Yellow => 3,
        Blue => 4,
        Magenta => 5,
        Cyan => 6,
        Gray => 7,
        DarkGray => 8,
        LightRed => 9,
        LightGreen => 10,
        LightYellow => 11,
        LightBlue => 12,
        LightMagenta => 13,
        LightCyan => 14,
        White => 15,
        Indexed(i) if i < 16 => i,
        _ => return None,
    })
}

#[test]
fn every_meaning_of_the_chart_and_roll_panes_has_its_own_glyph_and_colour() {
    let mut checked = 0;
    for (mode, marker, depth) in MODES {
        for theme in [ThemeName::Default, ThemeName::OkabeIto] {
            let opts = TuiOptions {
                marker,
                color: depth,
                mouse: false,
            };
            let th = Theme {
                theme,
                ..Theme::new(&opts)
            };
            for layer in LAYERS {
                for view in [TrajView::Time, TrajView::Figure8] {
                    let s = state(layer, view);
                    let what = format!("{mode}, {theme:?}, {layer:?}, {view:?}");
                    let chart_keys = chart::legend_keys(&s, &th);
                    let traj_keys = trajectory::legend_keys(&s, &th);
                    // Each chart key is in the drawn legend as glyph and words.
                    let frame = frame_text(&s, 200, 60, &opts);
                    for k in &chart_keys {
                        let shown = format!("{} {}", k.glyph, k.text);
                        assert!(
                            frame.contains(&shown),
                            "{what}: {shown:?} not drawn\n{frame}"
                        );
                    }
                    for k in &traj_keys {
                        let shown = format!("{}{}", k.glyph, k.text);
                        assert!(
                            frame.contains(&shown),
                            "{what}: {shown:?} not drawn\n{frame}"
                        );
                    }
                    // The bookmark as the chart draws it.
                    assert!(frame.contains("'r"), "{what}: bookmark\n{frame}");
                    let mut keys: Vec<(String, Color, String)> = chart_keys
                        .iter()
                        .chain(&traj_keys)
                        .map(|k| (k.glyph.clone(), k.color, k.text.clone()))
                        .collect();
                    let bookmark = if th.color {
                        Color::LightYellow
                    } else {
                        Color::Reset
                    };
                    keys.push(("'".into(), bookmark, "bookmark".into()));
                    for (i, a) in keys.iter().enumerate() {
                        for b in &keys[i + 1..] {
                            assert!(
                                (a.0.as_str(), a.1) != (b.0.as_str(), b.1),
                                "{what}: {a:?} and {b:?} share glyph and colour"
                            );
                            if th.color {
                                // With colour, a colour means one thing (Reset: the
                                // terminal's own foreground or a contrasting ink).
                                assert!(
                                    a.1 == Color::Reset || a.1 != b.1,
                                    "{what}: {a:?} and {b:?} share a colour"
                                );
                            } else {
                                assert_ne!(a.0, b.0, "{what}: {a:?} and {b:?} share a glyph");
                            }
                        }
                    }
                    let heat = heatmap::LayerSpec::of(layer).is_some();
                    if heat && !th.color {
                        // Without colour the heat map is a density ramp: no key is one of
                        // its glyphs.
                        let ramp = heatmap::ramp_glyphs(marker);
                        for k in &keys {
                            let mut cs = k.0.chars();
                            if let (Some(c), None) = (cs.next(), cs.next()) {
                                assert!(!ramp.contains(&c), "{what}: {k:?} is a ramp glyph");
                            }
                        }
                    }
                    if heat && depth == ColorDepth::Ansi16 {
                        // The marks over a heat map are in colours its ramp never uses.
                        for k in &chart_keys {
                            if let Some(i) = ansi(k.color) {
                                assert!(
                                    !colormap::ANSI16_LIGHTNESS_RAMP.contains(&i),
                                    "{what}: {k:?} is a ramp colour"
                                );
                            }
                        }
                    }
                    checked += keys.len();
                }
            }
        }
    }
    assert!(checked > 1000, "{checked}");
}
