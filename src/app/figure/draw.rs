//! Painting a laid-out [`Scene`] with plotters, on the SVG backend or into an RGB buffer
//! encoded as PNG: the same shapes and texts, in pixels, on both.

use super::FigureError;
use super::font::FAMILY;
use super::scene::{Align, Scene, Shape};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// U+0304 COMBINING MACRON.
const MACRON: char = '\u{304}';
/// The combining marks the figures use: the macron and U+0307 COMBINING DOT ABOVE.
const COMBINING: [char; 2] = [MACRON, '\u{307}'];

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
    Ok(out)
}

/// The scene as PNG bytes (8-bit RGB).
pub fn png(scene: &Scene) -> Result<Vec<u8>, FigureError> {
    let (w, h) = scene.size;
    let mut buf = vec![0u8; w as usize * h as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        paint(&root, scene, false).map_err(draw_err)?;
        root.present().map_err(draw_err)?;
    }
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
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    #[test]
    fn dashes_alternate_along_the_line() {
        let d = super::dashes(&[(0.0, 0.0), (10.0, 0.0)], 3.0, 2.0);
        assert_eq!(d.len(), 2);
        assert_eq!(d[0], vec![(0.0, 0.0), (3.0, 0.0)]);
        assert_eq!(d[1], vec![(5.0, 0.0), (8.0, 0.0)]);
    }
}
