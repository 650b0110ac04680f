//! Painting a laid-out [`Scene`] with plotters, on the SVG backend or into an RGB buffer
//! encoded as PNG: the same shapes and texts, in pixels, on both.

use super::FigureError;
use super::font::{FAMILY, SUB_SCALE};
use super::scene::{Align, Scene, Shape, TextItem};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// U+0304 COMBINING MACRON.
const MACRON: char = '\u{304}';
/// The combining marks the figures use: the macron and U+0307 COMBINING DOT ABOVE.
const COMBINING: [char; 2] = [MACRON, '\u{307}'];

/// Private-use characters around a shifted run in the text handed to the SVG backend (which
/// escapes markup), replaced by a `<tspan>` in the document it writes: `SUB_OPEN dy SUB_MID
/// text SUB_CLOSE` is a subscript run lowered by dy px, `SHIFT_OPEN dy SUB_MID text
/// SUB_CLOSE` a run at the text's size moved by dy px (back up after a subscript).
const SUB_OPEN: char = '\u{E000}';
const SUB_CLOSE: char = '\u{E001}';
const SUB_MID: char = '\u{E002}';
const SHIFT_OPEN: char = '\u{E003}';
/// The markers, dropped from a text before it is marked (so they cannot unbalance it).
const MARKERS: [char; 4] = [SUB_OPEN, SUB_CLOSE, SUB_MID, SHIFT_OPEN];

/// How far a subscript's baseline lies below the text's, in text sizes (both backends).
const SUB_DROP: f64 = 0.22;

type DrawResult<DB> = Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

fn draw_err(e: impl std::fmt::Display) -> FigureError {
    FigureError::Draw(e.to_string())
}

/// The scene as an SVG document.
pub fn svg(scene: &Scene) -> Result<String, FigureError> {
    let mut out = String::new();
    {
        let root = SVGBackend::with_string(&mut out, scene.size).into_drawing_area();
        paint(&root, scene, true).map_err(draw_err)?;
        root.present().map_err(draw_err)?;
    }
    Ok(tspans(&out))
}

/// The document with each marked run ([`SUB_OPEN`], [`SHIFT_OPEN`]) as a `<tspan>` moved by
/// `dy` (every viewer honours `dy`; Firefox ignores `baseline-shift`).
fn tspans(doc: &str) -> String {
    let mut out = String::with_capacity(doc.len() + 256);
    let mut rest = doc;
    while let Some(k) = rest.find([SUB_OPEN, SHIFT_OPEN]) {
        out.push_str(&rest[..k]);
        let sub = rest[k..].starts_with(SUB_OPEN);
        let after = &rest[k + SUB_OPEN.len_utf8()..];
        let (dy, tail) = after.split_once(SUB_MID).unwrap_or(("0", after));
        out.push_str(&format!(r#"<tspan dy="{dy}""#));
        if sub {
            out.push_str(&format!(r#" font-size="{:.0}%""#, 100.0 * SUB_SCALE));
        }
        out.push('>');
        rest = tail;
    }
    out.push_str(rest);
    out.replace(SUB_CLOSE, "</tspan>")
}

/// Samples per pixel side of a PNG: the scene is painted at this multiple of its size and
/// each pixel is the mean of its samples (plotters' bitmap backend draws aliased lines and
/// polygon edges; 3 x 3 samples give edges and lines 10 levels of coverage).
pub const SUPERSAMPLE: u32 = 3;

/// Most samples the supersampling of a PNG paints: a figure above `MAX_SAMPLES / 9` px gets
/// fewer samples per pixel, one above `MAX_SAMPLES` px one (36 M samples are 108 MB). What
/// bounds a figure itself is its size, each side in [`super::SIZE_RANGE`]: at most 8000 x 8000,
/// 64 M pixels painted once.
const MAX_SAMPLES: u64 = 36_000_000;

/// Samples per pixel side for a figure of this size: [`SUPERSAMPLE`], fewer on a large one.
fn supersample((w, h): (u32, u32)) -> u32 {
    (1..=SUPERSAMPLE)
        .rev()
        .find(|k| w as u64 * h as u64 * (k * k) as u64 <= MAX_SAMPLES)
        .unwrap_or(1)
}

/// The scene with every coordinate, width and size multiplied by `k`.
fn scaled(scene: &Scene, k: f64) -> Scene {
    use super::scene::Rect;
    let p = |q: &(f64, f64)| (q.0 * k, q.1 * k);
    let r = |r: &Rect| Rect {
        x0: r.x0 * k,
        y0: r.y0 * k,
        x1: r.x1 * k,
        y1: r.y1 * k,
    };
    let shapes = scene
        .shapes
        .iter()
        .map(|s| match s {
            Shape::Fill(a, c) => Shape::Fill(r(a), *c),
            Shape::Frame(a, c, w) => Shape::Frame(r(a), *c, w * k),
            Shape::Polygon(v, c) => Shape::Polygon(v.iter().map(p).collect(), *c),
            Shape::Triangle(v, c) => Shape::Triangle([p(&v[0]), p(&v[1]), p(&v[2])], *c),
            Shape::Dot(q, rad, c) => Shape::Dot(p(q), rad * k, *c),
            Shape::Line {
                points,
                colour,
                width,
                dash,
                alpha,
            } => Shape::Line {
                points: points.iter().map(p).collect(),
                colour: *colour,
                width: width * k,
                dash: dash.map(|(d, g)| (d * k, g * k)),
                alpha: *alpha,
            },
        })
        .collect();
    let texts = scene
        .texts
        .iter()
        .map(|t| TextItem {
            at: p(&t.at),
            size: t.size * k,
            ..t.clone()
        })
        .collect();
    Scene {
        size: (
            (scene.size.0 as f64 * k) as u32,
            (scene.size.1 as f64 * k) as u32,
        ),
        shapes,
        texts,
        ..Scene::default()
    }
}

/// The mean of each `k` x `k` block of an RGB image `w * k` wide.
fn box_filter(big: &[u8], (w, h): (u32, u32), k: u32) -> Vec<u8> {
    let (w, h, k) = (w as usize, h as usize, k as usize);
    let bw = w * k;
    let mut out = vec![0u8; w * h * 3];
    let n = (k * k) as u32;
    for y in 0..h {
        for x in 0..w {
            let mut sum = [0u32; 3];
            for dy in 0..k {
                let row = ((y * k + dy) * bw + x * k) * 3;
                for px in big[row..row + 3 * k].chunks_exact(3) {
                    sum[0] += px[0] as u32;
                    sum[1] += px[1] as u32;
                    sum[2] += px[2] as u32;
                }
            }
            let o = (y * w + x) * 3;
            for c in 0..3 {
                out[o + c] = ((sum[c] + n / 2) / n) as u8;
            }
        }
    }
    out
}

/// The scene's pixels (8-bit RGB, row-major), antialiased by supersampling ([`SUPERSAMPLE`]).
fn pixels(scene: &Scene) -> Result<Vec<u8>, FigureError> {
    let (w, h) = scene.size;
    let k = supersample(scene.size);
    let big_scene = scaled(scene, k as f64);
    let (bw, bh) = big_scene.size;
    let mut big = vec![0u8; bw as usize * bh as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut big, (bw, bh)).into_drawing_area();
        paint(&root, &big_scene, false).map_err(draw_err)?;
        root.present().map_err(draw_err)?;
    }
    Ok(box_filter(&big, (w, h), k))
}

/// The scene as PNG bytes (8-bit RGB), antialiased by supersampling ([`SUPERSAMPLE`]).
pub fn png(scene: &Scene) -> Result<Vec<u8>, FigureError> {
    let (w, h) = scene.size;
    let buf = pixels(scene)?;
    let mut out = Vec::new();
    let mut enc = png::Encoder::new(&mut out, w, h);
    enc.set_color(png::ColorType::Rgb);
    enc.set_depth(png::BitDepth::Eight);
    // Per-row adaptive filtering: flat colour regions and gradients compress several times
    // smaller than with the default (Sub) filter, at little encoding cost.
    enc.set_adaptive_filter(png::AdaptiveFilterType::Adaptive);
    let mut writer = enc.write_header().map_err(draw_err)?;
    writer.write_image_data(&buf).map_err(draw_err)?;
    writer.finish().map_err(draw_err)?;
    Ok(out)
}

fn px(p: (f64, f64)) -> (i32, i32) {
    (p.0.round() as i32, p.1.round() as i32)
}

fn colour(c: (u8, u8, u8)) -> RGBColor {
    RGBColor(c.0, c.1, c.2)
}

/// Split a polyline into dashes of `dash` px separated by `gap` px, the pattern running on
/// across vertices.
fn dashes(points: &[(f64, f64)], dash: f64, gap: f64) -> Vec<Vec<(f64, f64)>> {
    let mut out = Vec::new();
    let mut cur: Vec<(f64, f64)> = Vec::new();
    let (mut on, mut left) = (true, dash);
    for w in points.windows(2) {
        let (mut a, b) = (w[0], w[1]);
        let mut len = ((b.0 - a.0).powi(2) + (b.1 - a.1).powi(2)).sqrt();
        while len > 0.0 {
            let step = left.min(len);
            let t = step / len;
            let p = (a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1));
            if on {
                if cur.is_empty() {
                    cur.push(a);
                }
                cur.push(p);
            }
            left -= step;
            len -= step;
            a = p;
            if left <= 1e-9 {
                if on && cur.len() >= 2 {
                    out.push(std::mem::take(&mut cur));
                }
                cur.clear();
                on = !on;
                left = if on { dash } else { gap };
            }
        }
    }
    if on && cur.len() >= 2 {
        out.push(cur);
    }
    out
}

fn paint<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    scene: &Scene,
    svg: bool,
) -> DrawResult<DB> {
    for s in &scene.shapes {
        match s {
            Shape::Fill(r, c) => root.draw(&Rectangle::new(
                [px((r.x0, r.y0)), px((r.x1, r.y1))],
                colour(*c).filled(),
            ))?,
            Shape::Frame(r, c, w) => root.draw(&Rectangle::new(
                [px((r.x0, r.y0)), px((r.x1, r.y1))],
                colour(*c).stroke_width(w.round().max(1.0) as u32),
            ))?,
            Shape::Polygon(p, c) => root.draw(&Polygon::new(
                p.iter().map(|&q| px(q)).collect::<Vec<_>>(),
                colour(*c).filled(),
            ))?,
            Shape::Triangle(p, c) => root.draw(&Polygon::new(
                p.iter().map(|&q| px(q)).collect::<Vec<_>>(),
                colour(*c).filled(),
            ))?,
            Shape::Dot(c, r, col) => root.draw(&Circle::new(
                px(*c),
                r.round().max(1.0) as i32,
                colour(*col).filled(),
            ))?,
            Shape::Line {
                points,
                colour: c,
                width,
                dash,
                alpha,
            } => {
                let style = colour(*c)
                    .mix(*alpha)
                    .stroke_width(width.round().max(1.0) as u32);
                let pieces = match dash {
                    Some((d, g)) => dashes(points, *d, *g),
                    None => vec![points.clone()],
                };
                for piece in pieces {
                    root.draw(&PathElement::new(
                        piece.iter().map(|&q| px(q)).collect::<Vec<_>>(),
                        style,
                    ))?;
                }
            }
        }
    }
    for t in &scene.texts {
        if svg {
            // Subscripts: marked here, made <tspan>s once plotters has written the document
            // (a marker in the text itself would unbalance them: dropped).
            let mut marked = t.clone();
            let text: String = t.text.chars().filter(|c| !MARKERS.contains(c)).collect();
            let drop = format!("{:.2}", SUB_DROP * t.size);
            let mut lowered = false;
            marked.text = super::font::runs(&text)
                .into_iter()
                .map(|r| {
                    let was = std::mem::replace(&mut lowered, r.sub);
                    match (r.sub, was) {
                        (true, _) => format!("{SUB_OPEN}{drop}{SUB_MID}{}{SUB_CLOSE}", r.text),
                        // Back on the text's baseline after a subscript.
                        (false, true) => {
                            format!("{SHIFT_OPEN}-{drop}{SUB_MID}{}{SUB_CLOSE}", r.text)
                        }
                        (false, false) => r.text,
                    }
                })
                .collect();
            draw_text(root, &marked, true)?;
            continue;
        }
        for piece in sub_pieces(t) {
            draw_text(root, &piece, false)?;
        }
    }
    Ok(())
}

/// A text with subscript markup as pieces the bitmap backend draws one by one: each run
/// left-aligned at its pen position, a subscript at [`SUB_SCALE`] of the size and lowered
/// by 0.22 size (its baseline), on a vertical text along the text and to the right.
fn sub_pieces(t: &TextItem) -> Vec<TextItem> {
    use super::font::{run_advance, runs, text_width};
    if !t.text.contains('_') {
        return vec![t.clone()];
    }
    let runs = runs(&t.text);
    if runs.iter().all(|r| !r.sub) {
        let mut p = t.clone();
        p.text = runs.into_iter().map(|r| r.text).collect();
        return vec![p];
    }
    let total = text_width(&t.text, t.size);
    let mut along = match t.align {
        Align::Left => 0.0,
        Align::Center => -total / 2.0,
        Align::Right => -total,
    };
    let mut out = Vec::new();
    for r in runs {
        let size = if r.sub { t.size * SUB_SCALE } else { t.size };
        // The bitmap backend's baseline is 0.5 size below a top anchor.
        let down = if r.sub {
            0.5 * t.size + SUB_DROP * t.size - 0.5 * size
        } else {
            0.0
        };
        let at = if t.vertical {
            (t.at.0 + down, t.at.1 - along)
        } else {
            (t.at.0 + along, t.at.1 + down)
        };
        along += run_advance(&r.text, size);
        out.push(TextItem {
            text: r.text,
            at,
            size,
            align: Align::Left,
            vertical: t.vertical,
            colour: t.colour,
        });
    }
    out
}

/// Draw one text (no markup) at its anchor.
fn draw_text<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    t: &TextItem,
    svg: bool,
) -> DrawResult<DB> {
    let h = match t.align {
        Align::Left => HPos::Left,
        Align::Center => HPos::Center,
        Align::Right => HPos::Right,
    };
    let c = colour(t.colour);
    let mut style = TextStyle::from((FAMILY, t.size).into_font())
        .pos(Pos::new(h, VPos::Top))
        .color(&c);
    if t.vertical {
        style = style.transform(FontTransform::Rotate270);
    }
    // Combining marks (ξ̄, θ̇): the bitmap backend does not place them, so the text is
    // drawn without them and each mark is drawn over its letter (a bar or a dot). An SVG
    // viewer composes them itself: the SVG keeps the text as it is.
    let plain: String = if svg {
        t.text.clone()
    } else {
        t.text.chars().filter(|c| !COMBINING.contains(c)).collect()
    };
    if !svg && plain.len() != t.text.len() {
        let total = super::font::text_width(&plain, t.size);
        let start = match t.align {
            Align::Left => 0.0,
            Align::Center => -total / 2.0,
            Align::Right => -total,
        };
        // (along the text, above the anchor) to pixels: upwards for a vertical text.
        let at = |along: f64, up: f64| {
            if t.vertical {
                (t.at.0 - up, t.at.1 - along)
            } else {
                (t.at.0 + along, t.at.1 - up)
            }
        };
        // Over a Greek ascender: 0.25 size above the anchor (the baseline is 0.5 size
        // below it on the bitmap backend).
        let up = 0.25 * t.size;
        let mut before = String::new();
        for ch in t.text.chars() {
            if !COMBINING.contains(&ch) {
                before.push(ch);
                continue;
            }
            let pad = 0.08 * t.size;
            let b = start + super::font::text_width(&before, t.size) - pad;
            let last = before.chars().last().map(String::from).unwrap_or_default();
            let a = b - super::font::text_width(&last, t.size) + pad;
            if ch == MACRON {
                root.draw(&PathElement::new(
                    vec![px(at(a + 0.05 * t.size, up)), px(at(b - 0.05 * t.size, up))],
                    c.stroke_width((t.size / 14.0).round().max(1.0) as u32),
                ))?;
            } else {
                root.draw(&Circle::new(
                    px(at((a + b) / 2.0, up)),
                    (t.size / 14.0).round().max(1.0) as i32,
                    c.filled(),
                ))?;
            }
        }
    }
    root.draw(&Text::new(plain, px(t.at), style))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::{Align, Scene, Shape};

    #[test]
    fn dashes_alternate_along_the_line() {
        let d = super::dashes(&[(0.0, 0.0), (10.0, 0.0)], 3.0, 2.0);
        assert_eq!(d.len(), 2);
        assert_eq!(d[0], vec![(0.0, 0.0), (3.0, 0.0)]);
        assert_eq!(d[1], vec![(5.0, 0.0), (8.0, 0.0)]);
    }

    /// The ink box (x0, y0, x1, y1) of a text drawn alone, right of `from` px.
    fn ink(text: &str, from: usize) -> (usize, usize, usize, usize) {
        use super::super::scene::{Rect, TextItem};
        super::super::font::register();
        let (w, h) = (240u32, 100u32);
        let scene = Scene {
            size: (w, h),
            shapes: vec![Shape::Fill(
                Rect {
                    x0: 0.0,
                    y0: 0.0,
                    x1: w as f64,
                    y1: h as f64,
                },
                (255, 255, 255),
            )],
            texts: vec![TextItem {
                text: text.into(),
                at: (10.0, 20.0),
                size: 40.0,
                align: Align::Left,
                vertical: false,
                colour: (0, 0, 0),
            }],
            ..Scene::default()
        };
        let px = super::pixels(&scene).unwrap();
        let mut b = (usize::MAX, usize::MAX, 0, 0);
        for y in 0..h as usize {
            for x in from..w as usize {
                if px[(y * w as usize + x) * 3] < 128 {
                    b = (b.0.min(x), b.1.min(y), b.2.max(x), b.3.max(y));
                }
            }
        }
        b
    }

    #[test]
    fn the_extent_of_a_text_with_subscripts_ends_where_its_ink_does() {
        // The same letters with and without a subscript end as far from their extent's right
        // edge (the last run is the same "m" at full size).
        let gap = |text: &str| {
            let e = super::super::scene::TextItem {
                text: text.into(),
                at: (10.0, 20.0),
                size: 40.0,
                align: Align::Left,
                vertical: false,
                colour: (0, 0, 0),
            }
            .extent();
            e.x1 - ink(text, 0).2 as f64
        };
        let (plain, sub) = (gap("Cψm"), gap("C_ψm"));
        assert!((sub - plain).abs() <= 1.5, "{sub} vs {plain}");
    }

    #[test]
    fn a_png_subscript_is_smaller_and_lower() {
        // ψ after C (10 px + the advance of C at size 40): full size, then as a subscript.
        let after_c = 10 + (super::super::font::plain_width("C", 40.0) - 3.2) as usize;
        let full = ink("Cψ", after_c + 1);
        let sub = ink("C_ψ", after_c + 1);
        let height = |b: (usize, usize, usize, usize)| (b.3 - b.1) as f64;
        assert!(height(sub) < 0.8 * height(full), "{sub:?} vs {full:?}");
        assert!(
            sub.1 as f64 > full.1 as f64 + 8.0,
            "top {sub:?} vs {full:?}"
        );
        assert!(sub.3 > full.3 + 2, "bottom {sub:?} vs {full:?}");
        // The C itself is where it was.
        assert_eq!(ink("Cψ", 0).0, ink("C_ψ", 0).0);
    }
}
