//! Drawing a [`FigureData`] with plotters, on the SVG backend or into an RGB buffer encoded as
//! PNG. Sizes of text and lines scale with the figure.

use super::font::FAMILY;
use super::palette::{self, Rgb};
use super::{ChartFigure, FigureData, FigureError, FigureOptions, LineFigure, layer_label};
use crate::app::colormap::ColorMap;

/// Cells where a layer is undefined.
const UNDEFINED: Rgb = (225, 225, 225);
use crate::analysis::chart::ChartPoint;
use crate::analysis::floquet::Class;
use crate::app::scenario::LayerName;
use plotters::coord::Shift;
use plotters::prelude::*;

type DrawResult<DB> = Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

fn draw_err(e: impl std::fmt::Display) -> FigureError {
    FigureError::Draw(e.to_string())
}

/// The figure as an SVG document.
pub fn svg(data: &FigureData, opts: &FigureOptions) -> Result<String, FigureError> {
    let mut out = String::new();
    {
        let root = SVGBackend::with_string(&mut out, opts.size).into_drawing_area();
        draw(&root, data, opts).map_err(draw_err)?;
        root.present().map_err(draw_err)?;
    }
    Ok(out)
}

/// The figure as PNG bytes (8-bit RGB).
pub fn png(data: &FigureData, opts: &FigureOptions) -> Result<Vec<u8>, FigureError> {
    let (w, h) = opts.size;
    let mut buf = vec![0u8; w as usize * h as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        draw(&root, data, opts).map_err(draw_err)?;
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

/// Base font size for a figure of this size, px.
fn font_px(size: (u32, u32)) -> u32 {
    let s = (size.0 as f64 / 1200.0).min(size.1 as f64 / 800.0);
    ((18.0 * s).round() as u32).max(9)
}

fn rgb(c: Rgb) -> RGBColor {
    RGBColor(c.0, c.1, c.2)
}

fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    data: &FigureData,
    opts: &FigureOptions,
) -> DrawResult<DB> {
    root.fill(&WHITE)?;
    let fs = font_px(opts.size);
    let mut area = root.titled(&opts.title, (FAMILY, fs as f64 * 1.3))?;
    if !opts.subtitle.is_empty() {
        area = area.titled(&opts.subtitle, (FAMILY, fs as f64 * 0.8))?;
    }
    match data {
        FigureData::Chart(c) => draw_chart(&area, c, fs),
        FigureData::Lines(l) => draw_lines(&area, l, fs),
    }
}

/// Bounds of the finite values, widened when degenerate.
fn bounds(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| {
            (l.min(v), h.max(v))
        });
    if lo > hi {
        return None;
    }
    if hi - lo <= 1e-12 * (lo.abs() + hi.abs()).max(1e-300) {
        let pad = (lo.abs() * 0.05).max(1e-6);
        return Some((lo - pad, hi + pad));
    }
    Some((lo, hi))
}

/// Cell edges of a grid axis: the window ends and the midpoints between nodes.
fn edges(lo: f64, hi: f64, n: usize, at: impl Fn(usize) -> f64) -> Vec<f64> {
    let mut e = Vec::with_capacity(n + 1);
    e.push(lo);
    for i in 1..n {
        e.push(0.5 * (at(i - 1) + at(i)));
    }
    e.push(hi);
    e
}

fn draw_chart<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    c: &ChartFigure,
    fs: u32,
) -> DrawResult<DB> {
    let (w, _) = area.dim_in_pixel();
    let bar_w = (fs * 12).min(w / 3);
    let (main, bar) = area.split_horizontally(w - bar_w);
    let spec = &c.chart.spec;
    let (x0, x1) = spec.delta;
    let (y0, y1) = spec.epsilon;
    let map = palette::layer_map(&c.chart.points, c.layer);
    let colour = |p: &ChartPoint| -> RGBColor {
        if let Some((_, k)) = palette::category(p, c.layer) {
            return rgb(k);
        }
        if p.class == Class::Unreachable {
            return rgb(palette::class_rgb(p.class));
        }
        match (palette::layer_value(p, c.layer), &map) {
            (Some(v), Some(m)) => rgb(palette::map_rgb(m, v).unwrap_or(UNDEFINED)),
            _ => rgb(UNDEFINED),
        }
    };
    let notes_h = fs * 3 / 2 * c.notes.len() as u32;
    let (plot_area, notes_area) = main.split_vertically(main.dim_in_pixel().1 - notes_h);
    let mut ch = ChartBuilder::on(&plot_area)
        .margin(fs)
        .x_label_area_size(fs * 3)
        .y_label_area_size(fs * 5)
        .build_cartesian_2d(x0..x1, y0..y1)?;
    ch.configure_mesh()
        .disable_mesh()
        .x_desc(c.labels.0.as_str())
        .y_desc(c.labels.1.as_str())
        .label_style((FAMILY, fs as f64))
        .axis_desc_style((FAMILY, fs as f64 * 1.2))
        .draw()?;
    // Cells, with runs of equal colour along x merged into one rectangle.
    let ex = edges(x0, x1, spec.n_delta, |i| spec.delta_at(i));
    let ey = edges(y0, y1, spec.n_epsilon, |j| spec.epsilon_at(j));
    let mut rects = Vec::new();
    for j in 0..spec.n_epsilon {
        let mut i = 0;
        while i < spec.n_delta {
            let col = colour(c.chart.point(i, j));
            let mut k = i + 1;
            while k < spec.n_delta && colour(c.chart.point(k, j)) == col {
                k += 1;
            }
            rects.push(Rectangle::new(
                [(ex[i], ey[j]), (ex[k], ey[j + 1])],
                col.filled(),
            ));
            i = k;
        }
    }
    ch.draw_series(rects)?;
    let line = (fs / 8).max(1);
    let curve_style = BLACK.stroke_width(line + 1);
    let window = ((x0, x1), (y0, y1));
    let pieces: Vec<Vec<(f64, f64)>> = c
        .curves
        .iter()
        .flat_map(|s| clip_polyline(&s.points, window))
        .collect();
    for (k, piece) in pieces.into_iter().enumerate() {
        let series = ch.draw_series(LineSeries::new(piece, curve_style))?;
        if k == 0 {
            series
                .label("transition curves (|λ| = 1)")
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], curve_style));
        }
    }
    let locus_style = RGBColor(20, 40, 160).filled();
    let r = (fs / 6).max(1);
    if !c.locus.is_empty() {
        let dots = c.locus.iter().map(|s| {
            let m = (0.5 * (s[0].0 + s[1].0), 0.5 * (s[0].1 + s[1].1));
            Circle::new(m, r, locus_style)
        });
        ch.draw_series(dots)?
            .label("mean damping ξ_bar = 0 (dotted)")
            .legend(move |(x, y)| {
                EmptyElement::at((x, y))
                    + Circle::new((4, 0), r, locus_style)
                    + Circle::new((12, 0), r, locus_style)
                    + Circle::new((20, 0), r, locus_style)
            });
    }
    if let Some(cur) = c.cursor
        && cur.0 >= x0
        && cur.0 <= x1
        && cur.1 >= y0
        && cur.1 <= y1
    {
        let size = fs as i32 / 2 + 2;
        let style = BLACK.stroke_width(line + 1);
        ch.draw_series(std::iter::once(Cross::new(cur, size, style)))?
            .label("cursor")
            .legend(move |(x, y)| Cross::new((x + 10, y), size, style));
    }
    if !c.curves.is_empty() || !c.locus.is_empty() || c.cursor.is_some() {
        ch.configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font((FAMILY, fs as f64))
            .position(SeriesLabelPosition::UpperLeft)
            .draw()?;
    }
    draw_notes(&notes_area, &c.notes, fs as i32 * 5, fs)?;
    let continuous = palette::layer_scale(c.layer).is_some();
    match map {
        Some(m) if continuous => layer_bar(&bar, c.layer, &m, fs),
        _ if continuous => {
            bar.draw(&Text::new(
                layer_label(c.layer),
                (fs as i32 / 2, fs as i32 * 2),
                (FAMILY, fs as f64),
            ))?;
            bar.draw(&Text::new(
                "no finite values",
                (fs as i32 / 2, fs as i32 * 4),
                (FAMILY, fs as f64),
            ))?;
            Ok(())
        }
        _ => class_bar(&bar, c, fs),
    }
}

/// The parts of a polyline inside the window (Liang-Barsky clipping of each segment): plotters
/// would draw coordinates outside the plot at its border.
/// The figure's notes, one per line of height 1.5 fs, in grey, `left` pixels from the edge.
fn draw_notes<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    notes: &[String],
    left: i32,
    fs: u32,
) -> DrawResult<DB> {
    for (k, note) in notes.iter().enumerate() {
        area.draw(&Text::new(
            note.clone(),
            (left, (k as u32 * fs * 3 / 2) as i32),
            (FAMILY, fs as f64 * 0.9)
                .into_font()
                .color(&RGBColor(90, 90, 90)),
        ))?;
    }
    Ok(())
}

fn clip_polyline(
    points: &[(f64, f64)],
    ((x0, x1), (y0, y1)): ((f64, f64), (f64, f64)),
) -> Vec<Vec<(f64, f64)>> {
    let mut out: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut current: Vec<(f64, f64)> = Vec::new();
    for w in points.windows(2) {
        let (a, b) = (w[0], w[1]);
        let (dx, dy) = (b.0 - a.0, b.1 - a.1);
        let (mut t0, mut t1) = (0.0f64, 1.0f64);
        let mut inside = true;
        for (p, q) in [
            (-dx, a.0 - x0),
            (dx, x1 - a.0),
            (-dy, a.1 - y0),
            (dy, y1 - a.1),
        ] {
            if p == 0.0 {
                if q < 0.0 {
                    inside = false;
                }
            } else {
                let r = q / p;
                if p < 0.0 {
                    t0 = t0.max(r);
                } else {
                    t1 = t1.min(r);
                }
            }
        }
        if !inside || t0 > t1 {
            if current.len() >= 2 {
                out.push(std::mem::take(&mut current));
            }
            current.clear();
            continue;
        }
        // Unclipped ends stay exact (so consecutive segments join).
        let start = if t0 == 0.0 {
            a
        } else {
            (a.0 + t0 * dx, a.1 + t0 * dy)
        };
        let end = if t1 == 1.0 {
            b
        } else {
            (a.0 + t1 * dx, a.1 + t1 * dy)
        };
        if current.last() != Some(&start) {
            if current.len() >= 2 {
                out.push(std::mem::take(&mut current));
            }
            current = vec![start];
        }
        current.push(end);
        if t1 < 1.0 {
            out.push(std::mem::take(&mut current));
        }
    }
    if current.len() >= 2 {
        out.push(current);
    }
    out
}

/// The stability layer's colour bar: one swatch per class present in the chart.
fn class_bar<DB: DrawingBackend>(
    bar: &DrawingArea<DB, Shift>,
    c: &ChartFigure,
    fs: u32,
) -> DrawResult<DB> {
    let fs_i = fs as i32;
    let title = (FAMILY, fs as f64 * 1.1).into_font();
    bar.draw(&Text::new(
        layer_label(c.layer),
        (fs_i / 2, fs_i * 2),
        title,
    ))?;
    let sub = match c.layer {
        LayerName::Full => "(4x4 monodromy of eq:full)",
        LayerName::Agreement => "(Hill eq. vs eq:full)",
        _ => "(Floquet multipliers)",
    };
    bar.draw(&Text::new(
        sub,
        (fs_i / 2, fs_i * 7 / 2),
        (FAMILY, fs as f64 * 0.8).into_font(),
    ))?;
    let present: Vec<(&str, palette::Rgb)> = palette::categories(c.layer)
        .into_iter()
        .filter(|(label, _)| {
            c.chart
                .points
                .iter()
                .any(|p| palette::category(p, c.layer).is_some_and(|(l, _)| l == *label))
        })
        .collect();
    for (k, (label, colour)) in present.iter().enumerate() {
        let y = fs_i * 5 + k as i32 * fs_i * 2;
        bar.draw(&Rectangle::new(
            [(fs_i / 2, y), (fs_i * 2, y + fs_i * 3 / 2)],
            rgb(*colour).filled(),
        ))?;
        bar.draw(&Rectangle::new(
            [(fs_i / 2, y), (fs_i * 2, y + fs_i * 3 / 2)],
            BLACK.stroke_width(1),
        ))?;
        bar.draw(&Text::new(
            *label,
            (fs_i * 5 / 2, y + fs_i / 4),
            (FAMILY, fs as f64).into_font(),
        ))?;
    }
    Ok(())
}

/// A continuous layer's colour bar: the gradient, the map's ticks (whole decades on a log
/// scale) and the layer's name with its unit.
fn layer_bar<DB: DrawingBackend>(
    bar: &DrawingArea<DB, Shift>,
    layer: LayerName,
    map: &ColorMap,
    fs: u32,
) -> DrawResult<DB> {
    let (w, h) = bar.dim_in_pixel();
    let fs_i = fs as i32;
    let (top, bottom) = (fs_i * 3, h as i32 - fs_i * 4);
    let (left, right) = (fs_i, fs_i * 5 / 2);
    // The name with its unit on one line, smaller where the bar is narrow.
    let label = layer_label(layer);
    let mut size = fs as f64 * 0.9;
    while size > 8.0 {
        match bar.estimate_text_size(label, &TextStyle::from((FAMILY, size).into_font())) {
            Ok((tw, _)) if tw as i32 > w as i32 - fs_i / 2 => size -= 1.0,
            _ => break,
        }
    }
    bar.draw(&Text::new(
        label,
        (fs_i / 4, fs_i),
        (FAMILY, size).into_font(),
    ))?;
    let n = 128;
    let y_of = |t: f64| bottom - ((bottom - top) as f64 * t).round() as i32;
    for k in 0..n {
        let (a, b) = (k as f64 / n as f64, (k + 1) as f64 / n as f64);
        bar.draw(&Rectangle::new(
            [(left, y_of(b)), (right, y_of(a))],
            rgb(palette::bar_rgb(map, (a + b) / 2.0)).filled(),
        ))?;
    }
    bar.draw(&Rectangle::new(
        [(left, top), (right, bottom)],
        BLACK.stroke_width(1),
    ))?;
    let max_ticks = ((bottom - top) / (fs_i * 2)).max(2) as usize;
    for tick in map.ticks(max_ticks) {
        let y = y_of(tick.t);
        bar.draw(&PathElement::new(
            vec![(right, y), (right + fs_i / 2, y)],
            BLACK,
        ))?;
        bar.draw(&Text::new(
            tick.label,
            (right + fs_i * 3 / 4, y - fs_i / 2),
            (FAMILY, fs as f64).into_font(),
        ))?;
    }
    Ok(())
}

const LINE_COLOURS: [Rgb; 5] = [
    (31, 119, 180),
    (214, 39, 40),
    (44, 160, 44),
    (148, 103, 189),
    (255, 127, 14),
];

fn draw_lines<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    l: &LineFigure,
    fs: u32,
) -> DrawResult<DB> {
    let (xr, yr) = (
        bounds(l.series.iter().flat_map(|s| s.points.iter().map(|p| p.0))),
        bounds(l.series.iter().flat_map(|s| s.points.iter().map(|p| p.1))),
    );
    let (x0, x1) = xr.unwrap_or((0.0, 1.0));
    let (y0, y1) = yr.unwrap_or((-1.0, 1.0));
    let pad = 0.05 * (y1 - y0);
    let notes_h = fs * 3 / 2 * l.notes.len() as u32;
    let (plot_area, notes_area) = area.split_vertically(area.dim_in_pixel().1 - notes_h);
    let mut ch = ChartBuilder::on(&plot_area)
        .margin(fs)
        .x_label_area_size(fs * 3)
        .y_label_area_size(fs * 6)
        .build_cartesian_2d(x0..x1, (y0 - pad)..(y1 + pad))?;
    ch.configure_mesh()
        .light_line_style(RGBColor(235, 235, 235))
        .bold_line_style(RGBColor(210, 210, 210))
        .x_desc(l.labels.0.as_str())
        .y_desc(l.labels.1.as_str())
        .label_style((FAMILY, fs as f64))
        .axis_desc_style((FAMILY, fs as f64 * 1.2))
        .draw()?;
    let width = (fs / 8).max(1) + 1;
    for (k, s) in l.series.iter().enumerate() {
        let style = rgb(LINE_COLOURS[k % LINE_COLOURS.len()]).stroke_width(width);
        ch.draw_series(LineSeries::new(s.points.iter().copied(), style))?
            .label(s.label.as_str())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], style));
    }
    if !l.series.is_empty() {
        ch.configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font((FAMILY, fs as f64))
            .position(SeriesLabelPosition::UpperRight)
            .draw()?;
    }
    draw_notes(&notes_area, &l.notes, fs as i32 * 6, fs)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::clip_polyline;

    #[test]
    fn polylines_are_clipped_to_the_window() {
        let w = ((0.0, 1.0), (0.0, 1.0));
        // In, out through x = 1 at y = 0.5, back in at y = 0.9: two pieces ending on the border.
        let p = [(0.5, 0.5), (1.5, 0.5), (1.5, 0.9), (0.5, 0.9)];
        let pieces = clip_polyline(&p, w);
        assert_eq!(
            pieces,
            vec![vec![(0.5, 0.5), (1.0, 0.5)], vec![(1.0, 0.9), (0.5, 0.9)]]
        );
        // Entirely inside: unchanged; entirely outside: nothing.
        let q = [(0.1, 0.1), (0.2, 0.3), (0.9, 0.9)];
        assert_eq!(clip_polyline(&q, w), vec![q.to_vec()]);
        assert!(clip_polyline(&[(2.0, 2.0), (3.0, 2.0)], w).is_empty());
    }
}
