//! The figures' font, DejaVu Sans (Bitstream Vera licence, `assets/fonts/DejaVu-LICENSE.txt`),
//! embedded in the binary and registered with plotters' ab_glyph text renderer: PNG figures
//! render the same glyphs on a machine with no fonts installed.

use plotters::style::FontStyle;
use std::sync::Once;

/// The family name figures use for every text.
pub const FAMILY: &str = "sans-serif";

static DEJAVU_SANS: &[u8] = include_bytes!("../../../assets/fonts/DejaVuSans.ttf");

/// Register the embedded font (once per process).
pub fn register() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The embedded file is a valid TrueType font (checked by the tests); a failure here
        // would only leave text undrawn.
        let _ = plotters::style::register_font(FAMILY, FontStyle::Normal, DEJAVU_SANS);
    });
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_embedded_font_parses() {
        assert!(
            plotters::style::register_font(
                "test-family",
                plotters::style::FontStyle::Normal,
                super::DEJAVU_SANS
            )
            .is_ok()
        );
    }
}
