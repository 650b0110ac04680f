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
