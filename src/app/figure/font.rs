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

/// Size of a subscript relative to its text.
pub const SUB_SCALE: f64 = 0.7;

/// A piece of a text: drawn at the text's size, or as a subscript ([`SUB_SCALE`], lowered).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Run {
    /// The characters.
    pub text: String,
    /// A subscript.
    pub sub: bool,
}

/// The runs of a text with subscript markup: `_x` sets the one character `x` (a letter, digit
/// or Greek letter) as a subscript, `_{...}` a group; `\_` and any other `_` are a literal
/// underscore ([`escape`]). "C_ψ = 0.01" is "C", "ψ" (subscript), " = 0.01".
pub fn runs(text: &str) -> Vec<Run> {
    let mut out: Vec<Run> = Vec::new();
    let push = |c: &str, sub: bool, out: &mut Vec<Run>| match out.last_mut() {
        Some(r) if r.sub == sub => r.text.push_str(c),
        _ => out.push(Run {
            text: c.to_string(),
            sub,
        }),
    };
    let chars: Vec<char> = text.chars().collect();
    let mut k = 0;
    while k < chars.len() {
        let c = chars[k];
        let next = chars.get(k + 1).copied();
        if c == '\\' && next == Some('_') {
            push("_", false, &mut out);
            k += 2;
            continue;
        }
        if c == '_'
            && next == Some('{')
            && let Some(end) = chars[k + 2..].iter().position(|&d| d == '}')
        {
            let group: String = chars[k + 2..k + 2 + end].iter().collect();
            if !group.is_empty() {
                push(&group, true, &mut out);
            }
            k += end + 3;
            continue;
        }
        if c == '_'
            && let Some(n) = next
            && n.is_alphanumeric()
        {
            let mut s = n.to_string();
            // A combining mark stays with its letter.
            let mut j = k + 2;
            while let Some(&m) = chars
                .get(j)
                .filter(|m| ('\u{300}'..='\u{36f}').contains(*m))
            {
                s.push(m);
                j += 1;
            }
            push(&s, true, &mut out);
            k = j;
            continue;
        }
        push(&c.to_string(), false, &mut out);
        k += 1;
    }
    out
}

/// `text` with its underscores escaped (`\_`): read by [`runs`] as it is, no subscript. For a
/// name the user chose (a preset's slug, an export's file stem) standing in for a title.
pub fn escape(text: &str) -> String {
    text.replace('_', "\\_")
}

/// The text as read, without the subscript markup ("C_ψ" is "Cψ").
pub fn plain(text: &str) -> String {
    runs(text).into_iter().map(|r| r.text).collect()
}

/// Whether the text has a subscript.
pub fn has_sub(text: &str) -> bool {
    runs(text).iter().any(|r| r.sub)
}

/// Width in px of `text` (subscript markup read, [`runs`]) drawn at plotters font size
/// `size`: the advances and kerning at the bitmap backend's scale (ascent - descent = `size`
/// px), which is the wider of the two backends (the SVG's em is `size / 1.24`). Runs follow
/// each other at their advances ([`run_advance`]); only the last one's overhang is added.
pub fn text_width(text: &str, size: f64) -> f64 {
    if !text.contains('_') {
        return plain_width(text, size);
    }
    let mut w = 0.0;
    let mut overhang = 0.0;
    for r in runs(text) {
        let s = if r.sub { size * SUB_SCALE } else { size };
        w += run_advance(&r.text, s);
        overhang = OVERHANG * s;
    }
    w + overhang
}

/// How far the pen moves over a run at `size` (its [`plain_width`] without the overhang).
pub fn run_advance(text: &str, size: f64) -> f64 {
    plain_width(text, size) - OVERHANG * size
}

/// What [`plain_width`] adds to the advances, in units of the size: the last glyph's outline
/// may reach a little past its advance.
const OVERHANG: f64 = 0.08;

/// Width in px of `text` as it is (no markup).
pub fn plain_width(text: &str, size: f64) -> f64 {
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
    w as f64 + OVERHANG * size
}

/// How far above its anchor a top-anchored text reaches, in units of its size: the bitmap
/// backend puts the baseline at 0.5 size (ascent 0.80 size above it), the SVG at 0.76 em
/// (em = size / 1.24): the higher of the two, rounded up.
pub const ABOVE: f64 = 0.32;
/// How far below its anchor a top-anchored text reaches, in units of its size (the SVG's
/// descent, the lower of the two).
pub const BELOW: f64 = 0.82;
/// How much further below a subscript reaches, in units of the text's size.
pub const SUB_BELOW: f64 = 0.12;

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

    #[test]
    fn subscript_markup_is_read() {
        use super::{Run, plain, runs};
        let r = |t: &str, sub| Run {
            text: t.into(),
            sub,
        };
        assert_eq!(
            runs("C_ψ = 0.01"),
            vec![r("C", false), r("ψ", true), r(" = 0.01", false)]
        );
        assert_eq!(
            runs("x_{10}y"),
            vec![r("x", false), r("10", true), r("y", false)]
        );
        assert_eq!(plain("a_b and c__ d_"), "ab and c__ d_");
        assert_eq!(plain("C_ψ (kg m²/s)"), "Cψ (kg m²/s)");
        // Escaped underscores are literal.
        assert_eq!(runs(r"my\_preset"), vec![r("my_preset", false)]);
        assert_eq!(
            runs(&super::escape("run_2 x_{1}")),
            vec![r("run_2 x_{1}", false)]
        );
        assert_eq!(plain(&super::escape(r"a\_b")), r"a\_b");
        // A subscript is narrower than the same text at full size.
        assert!(super::text_width("C_ψ", 20.0) < super::text_width("Cψ", 20.0));
    }
}
