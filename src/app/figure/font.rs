//! The figures' font, DejaVu Sans (Bitstream Vera licence, `assets/fonts/DejaVu-LICENSE.txt`),
//! embedded in the binary and registered with plotters' ab_glyph text renderer: PNG figures
//! render the same glyphs on a machine with no fonts installed. [`text_width`] and
//! [`ABOVE`] / [`BELOW`] measure a text with the same font, so a layout keeps every text inside
//! the canvas.

use ab_glyph::{Font, FontRef, ScaleFont};
use plotters::style::FontStyle;
use std::sync::{Once, OnceLock};

/// The family name figures use for every text.
pub const FAMILY: &str = "sans-serif";

/// The embedded TrueType file.
pub static DEJAVU_SANS: &[u8] = include_bytes!("../../../assets/fonts/DejaVuSans.ttf");

/// Register the embedded font (once per process).
pub fn register() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The embedded file is a valid TrueType font (checked by the tests); a failure here
        // would only leave text undrawn.
        let _ = plotters::style::register_font(FAMILY, FontStyle::Normal, DEJAVU_SANS);
    });
}

fn font() -> Option<&'static FontRef<'static>> {
    static FONT: OnceLock<Option<FontRef<'static>>> = OnceLock::new();
    FONT.get_or_init(|| FontRef::try_from_slice(DEJAVU_SANS).ok())
        .as_ref()
}

/// Width in px of `text` drawn at plotters font size `size`: the advances and kerning at the
/// bitmap backend's scale (ascent - descent = `size` px), which is the wider of the two
/// backends (the SVG's em is `size / 1.24`).
pub fn text_width(text: &str, size: f64) -> f64 {
    let Some(f) = font() else {
        return 0.6 * size * text.chars().count() as f64;
    };
    let f = f.as_scaled(size as f32);
    let mut w = 0.0f32;
    let mut prev = None;
    for c in text.chars() {
        let g = f.glyph_id(c);
        if let Some(p) = prev {
            w += f.kern(p, g);
        }
        w += f.h_advance(g);
        prev = Some(g);
    }
    // The bitmap backend places each glyph's outline at its pen position (no bearing), so the
    // last glyph may reach a little past its advance.
    w as f64 + 0.08 * size
}

/// How far above its anchor a top-anchored text reaches, in units of its size: the bitmap
/// backend puts the baseline at 0.5 size (ascent 0.80 size above it), the SVG at 0.76 em
/// (em = size / 1.24): the higher of the two, rounded up.
pub const ABOVE: f64 = 0.32;
/// How far below its anchor a top-anchored text reaches, in units of its size (the SVG's
/// descent, the lower of the two).
pub const BELOW: f64 = 0.82;

#[cfg(test)]
mod tests {
    #[test]
    fn the_embedded_font_parses_and_measures() {
        assert!(
            plotters::style::register_font(
                "test-family",
                plotters::style::FontStyle::Normal,
                super::DEJAVU_SANS
            )
            .is_ok()
        );
        assert!(super::font().is_some());
        // DejaVu Sans: 'm' advance 1995/2048 em, em = 2048/2384 size at the bitmap scale.
        let w = super::text_width("mm", 100.0) - 8.0;
        assert!((w - 2.0 * 1995.0 / 2384.0 * 100.0).abs() < 0.5, "{w}");
        assert!(super::text_width("wide text", 20.0) > super::text_width("text", 20.0));
    }
}
