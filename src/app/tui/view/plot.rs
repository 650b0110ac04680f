//! A small plotting layer shared by the panes: tick-labelled axes around a ratatui `Canvas`
//! (braille or half-block markers) or an ASCII raster (one character per cell).
//!
//! Coordinates map to subpixels exactly like ratatui's canvas does (`x0 + px / (res - 1) * w`),
//! so fills painted per subpixel line up with lines and points drawn as canvas shapes.

use super::Theme;
use crate::app::tui::Marker;
use crate::app::tui::layout::{Y_GUTTER, plot_area};
use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use ratatui::style::{Color, Style};
use ratatui::symbols;
use ratatui::widgets::canvas::{Canvas, Line as CLine, Painter, Points, Shape};
use ratatui::widgets::{Paragraph, Widget};

/// A fill painted per subpixel (braille / half-block) or per cell (ASCII).
pub trait Fill {
    /// Colour of subpixel (px, py) at plot coordinates (x, y), or None to leave it blank.
    fn sub(&self, x: f64, y: f64, px: usize, py: usize) -> Option<Color>;
    /// Character and colour of ASCII cell (cx, cy) at plot coordinates (x, y).
    fn cell(&self, x: f64, y: f64, cx: usize, cy: usize) -> Option<(char, Color)>;
}

/// A background colour per cell (a heat map under the glyphs), applied after the glyphs to
/// every cell whose background is still the default.
pub trait Background {
    /// Background colour of the cell whose centre is at plot coordinates (x, y).
    fn bg(&self, x: f64, y: f64) -> Option<Color>;
}

/// Something drawn in a plot, in order (later items on top).
pub enum Item<'a> {
    /// A per-subpixel fill.
    Fill(&'a dyn Fill),
    /// Cell backgrounds (drawn under everything, whatever its position in the list).
    Background(&'a dyn Background),
    /// A polyline; `ch` is its ASCII character.
    Line {
        /// Vertices.
        pts: Vec<(f64, f64)>,
        /// Colour.
        color: Color,
        /// ASCII character.
        ch: char,
    },
    /// A dotted set of points (braille / half-block): at most one painted subpixel in any 3x3
    /// subpixel block, so a dense locus reads as a dotted line, unlike a solid `Line`. ASCII
    /// draws every point with `ch`.
    Dotted {
        /// Points.
        pts: Vec<(f64, f64)>,
        /// Colour.
        color: Color,
        /// ASCII character.
        ch: char,
    },
    /// Isolated points; `ch` is their ASCII character.
    Points {
        /// Points.
        pts: Vec<(f64, f64)>,
        /// Colour.
        color: Color,
        /// ASCII character.
        ch: char,
    },
}

/// A plot: bounds, x-axis name (shown in the corner) and items.
pub struct Plot<'a> {
    /// x range.
    pub x: (f64, f64),
    /// y range.
    pub y: (f64, f64),
    /// x-axis title (name and unit; right-aligned on the tick row, see [`axis_title`]).
    pub x_label: &'a str,
    /// y-axis title (on the row above the plotting area, left-aligned).
    pub y_label: &'a str,
    /// Items.
    pub items: Vec<Item<'a>>,
    /// Draw tick labels (false for tiny inset plots).
    pub axes: bool,
}

/// An axis title: the full name and the unit in parentheses, `body.semi_major (m)`,
/// `amplitude (N m)`, `delta` (no unit when nondimensional).
pub fn axis_title(name: &str, unit: &str) -> String {
    if unit.is_empty() {
        name.to_string()
    } else {
        format!("{name} ({unit})")
    }
}

/// An axis title shortened to `width` columns by one documented rule that keeps the names
/// of different fields distinct: first the group prefix goes (`body.semi_major (m)` ->
/// `semi_major (m)`; the last component of every field path is unique), then the unit, and
/// only then is the name cut at its end with an ellipsis.
pub fn axis_title_fit(title: &str, width: usize, ascii: bool) -> String {
    let fits = |s: &str| s.chars().count() <= width;
    if fits(title) {
        return title.to_string();
    }
    let (name, unit) = match title.find(" (") {
        Some(i) => (&title[..i], &title[i..]),
        None => (title, ""),
    };
    let leaf = name.rsplit('.').next().unwrap_or(name);
    let short = format!("{leaf}{unit}");
    if fits(&short) {
        return short;
    }
    super::ellipsize(leaf, width, ascii)
}

/// Subpixel resolution of a plotting rectangle for a marker.
pub fn resolution(marker: Marker, r: Rect) -> (usize, usize) {
    let (w, h) = (r.width as usize, r.height as usize);
    match marker {
        Marker::Braille => (w * 2, h * 4),
        Marker::HalfBlock => (w, h * 2),
        Marker::Ascii => (w, h),
    }
}

/// "Nice" tick values (1, 2, 5 x 10^k) inside [lo, hi], at most about `max_n` of them.
pub fn ticks(lo: f64, hi: f64, max_n: usize) -> Vec<f64> {
    crate::app::colormap::nice_ticks(lo, hi, max_n)
}

/// Tick label with as many decimals as the spacing needs.
pub fn tick_label(v: f64, step: f64) -> String {
    crate::app::colormap::tick_label(v, step)
}

fn put_str(buf: &mut Buffer, x: u16, y: u16, s: &str, max_x: u16, style: Style) {
    for (cx, ch) in (x..max_x).zip(s.chars()) {
        if let Some(cell) = buf.cell_mut((cx, y)) {
            cell.set_char(ch).set_style(style);
        }
    }
}

/// A one-line message across the middle of the plotting rectangle of `area` (as laid out by
/// [`draw`] with axes), e.g. while the data is computing.
pub fn message(buf: &mut Buffer, area: Rect, msg: &str) {
    let pr = plot_area(area);
    if pr.height > 0 {
        let mr = Rect::new(
            pr.x + 1,
            pr.y + pr.height / 2,
            pr.width.saturating_sub(2),
            1,
        );
        Paragraph::new(msg).render(mr, buf);
    }
}

/// Draw `plot` into `area` (plotting rectangle plus a y-label gutter and an x-label row when
/// `plot.axes`, else the whole area).
pub fn draw(buf: &mut Buffer, area: Rect, plot: &Plot, th: &Theme) {
    let area = area.intersection(buf.area);
    if area.width == 0 || area.height == 0 {
        return;
    }
    let r = if plot.axes { plot_area(area) } else { area };
    if r.width < 2 || r.height < 2 {
        return;
    }
    let (x0, x1) = plot.x;
    let (y0, y1) = plot.y;
    if x1.partial_cmp(&x0) != Some(std::cmp::Ordering::Greater)
        || y1.partial_cmp(&y0) != Some(std::cmp::Ordering::Greater)
        || !(x1 - x0).is_finite()
        || !(y1 - y0).is_finite()
    {
        return;
    }
    if plot.axes {
        let label_style = th.style(Color::Gray);
        // y ticks: right-aligned in the gutter.
        let yt = ticks(y0, y1, (r.height as usize / 3).max(2));
        let ystep = if yt.len() > 1 { yt[1] - yt[0] } else { y1 - y0 };
        for v in &yt {
            let row = ((y1 - v) / (y1 - y0) * (r.height - 1) as f64).round() as u16;
            let s = tick_label(*v, ystep);
            let w = Y_GUTTER as usize - 1;
            let s = if s.len() > w {
                s[..w].to_string()
            } else {
                format!("{s:>w$}")
            };
            put_str(buf, area.x, r.y + row, &s, r.x, label_style);
        }
        // x ticks: below the plot, no overlaps.
        let xt = ticks(x0, x1, (r.width as usize / 10).max(2));
        let xstep = if xt.len() > 1 { xt[1] - xt[0] } else { x1 - x0 };
        let row = r.y + r.height;
        let mut next_free = r.x;
        for v in &xt {
            let col = ((v - x0) / (x1 - x0) * (r.width - 1) as f64).round() as u16;
            let s = tick_label(*v, xstep);
            let start = (r.x + col).saturating_sub(s.len() as u16 / 2).max(r.x);
            if start < next_free || start + s.len() as u16 > r.x + r.width {
                continue;
            }
            put_str(buf, start, row, &s, r.x + r.width, label_style);
            next_free = start + s.len() as u16 + 1;
        }
        // The y title above the plot, the x title at the right end of the tick row; the
        // ticks leave room for it (drawn over them, then the ticks it covered cleared).
        let title_style = th.style(Color::White);
        let ascii = th.marker == Marker::Ascii;
        let y_title = axis_title_fit(plot.y_label, area.width as usize, ascii);
        put_str(
            buf,
            area.x,
            area.y,
            &y_title,
            area.x + area.width,
            title_style,
        );
        if !plot.x_label.is_empty() {
            let x_title = axis_title_fit(plot.x_label, r.width as usize, ascii);
            let w = x_title.chars().count() as u16;
            let start = (r.x + r.width).saturating_sub(w);
            // Clear the tick labels the title would cut (a whole label or nothing).
            let mut cx = start.saturating_sub(1);
            while cx > r.x {
                let blank = buf.cell((cx, row)).is_none_or(|c| c.symbol() == " ");
                if blank {
                    break;
                }
                if let Some(c) = buf.cell_mut((cx, row)) {
                    c.set_char(' ');
                }
                cx -= 1;
            }
            put_str(buf, start, row, &x_title, r.x + r.width, title_style);
        }
    }
    match th.marker {
        Marker::Ascii => draw_ascii(buf, r, plot, th, true),
        m => draw_canvas(buf, r, plot, th, m),
    }
    paint_background(buf, r, plot, th);
}

/// Apply the [`Item::Background`] items: the cell centre in the marker's subpixel coordinates.
fn paint_background(buf: &mut Buffer, r: Rect, plot: &Plot, th: &Theme) {
    let (rw, rh) = resolution(th.marker, r);
    let (kx, ky) = (rw as f64 / r.width as f64, rh as f64 / r.height as f64);
    let sx = (plot.x.1 - plot.x.0) / (rw.max(2) - 1) as f64;
    let sy = (plot.y.1 - plot.y.0) / (rh.max(2) - 1) as f64;
    for item in &plot.items {
        let Item::Background(b) = item else { continue };
        for cy in 0..r.height {
            let y = plot.y.1 - ((cy as f64 + 0.5) * ky - 0.5) * sy;
            for cx in 0..r.width {
                let x = plot.x.0 + ((cx as f64 + 0.5) * kx - 0.5) * sx;
                let Some(c) = b.bg(x, y) else { continue };
                if let Some(cell) = buf.cell_mut((r.x + cx, r.y + cy))
                    && cell.bg == Color::Reset
                {
                    cell.set_bg(c);
                }
            }
        }
    }
}

struct FillShape<'a> {
    fill: &'a dyn Fill,
    res: (usize, usize),
    x: (f64, f64),
    y: (f64, f64),
    th: &'a Theme,
}

impl Shape for FillShape<'_> {
    fn draw(&self, painter: &mut Painter) {
        let (rw, rh) = self.res;
        let sx = (self.x.1 - self.x.0) / (rw.max(2) - 1) as f64;
        let sy = (self.y.1 - self.y.0) / (rh.max(2) - 1) as f64;
        for py in 0..rh {
            let y = self.y.1 - py as f64 * sy;
            for px in 0..rw {
                let x = self.x.0 + px as f64 * sx;
                if let Some(c) = self.fill.sub(x, y, px, py) {
                    painter.paint(px, py, self.th.fg(c));
                }
            }
        }
    }
}

fn draw_canvas(buf: &mut Buffer, r: Rect, plot: &Plot, th: &Theme, m: Marker) {
    let marker = match m {
        Marker::HalfBlock => symbols::Marker::HalfBlock,
        _ => symbols::Marker::Braille,
    };
    let res = resolution(m, r);
    // The canvas maps x to a subpixel as (x - x0) * (res - 1) / (x1 - x0): beyond f64 for
    // windows near the f64 range, where its line drawing would then walk ~1e10 subpixels.
    // Such windows are drawn in coordinates normalised to [0, 1] (halves first: no overflow).
    let fits = |(lo, hi): (f64, f64), n: usize| ((hi - lo) * n as f64).is_finite();
    let normalise = !(fits(plot.x, res.0) && fits(plot.y, res.1));
    let unit = |v: f64, (lo, hi): (f64, f64)| (v / 2.0 - lo / 2.0) / (hi / 2.0 - lo / 2.0);
    let at = |p: (f64, f64)| {
        if normalise {
            (unit(p.0, plot.x), unit(p.1, plot.y))
        } else {
            p
        }
    };
    let (xb, yb) = if normalise {
        ([0.0, 1.0], [0.0, 1.0])
    } else {
        ([plot.x.0, plot.x.1], [plot.y.0, plot.y.1])
    };
    let canvas = Canvas::default()
        .marker(marker)
        .x_bounds(xb)
        .y_bounds(yb)
        .paint(|ctx| {
            for (k, item) in plot.items.iter().enumerate() {
                // A new canvas layer replaces the cells it touches. Without colour, lines and
                // points share one layer so that crossing curves keep each other's dots.
                let is_fill = |i: &Item| matches!(i, Item::Fill(_) | Item::Background(_));
                let merge = !th.color && k > 0 && !is_fill(item) && !is_fill(&plot.items[k - 1]);
                if k > 0 && !merge {
                    ctx.layer();
                }
                match item {
                    Item::Background(_) => {}
                    // Half blocks without colour cannot tell a line from a fill: drawn as
                    // characters on top after rendering.
                    Item::Line { .. } | Item::Points { .. }
                        if m == Marker::HalfBlock && !th.color => {}
                    Item::Fill(f) => ctx.draw(&FillShape {
                        fill: *f,
                        res,
                        x: plot.x,
                        y: plot.y,
                        th,
                    }),
                    Item::Line { pts, color, .. } => {
                        let c = th.fg(*color);
                        for w in pts.windows(2) {
                            let (a, b) = (w[0], w[1]);
                            if [a.0, a.1, b.0, b.1].iter().all(|v| v.is_finite()) {
                                let (a, b) = clip(a, b, plot.x, plot.y);
                                if let (Some(a), Some(b)) = (a, b) {
                                    let (a, b) = (at(a), at(b));
                                    ctx.draw(&CLine::new(a.0, a.1, b.0, b.1, c));
                                }
                            }
                        }
                    }
                    // Half blocks cannot dot a line distinctly: stamped after rendering.
                    Item::Dotted { .. } if m == Marker::HalfBlock => {}
                    Item::Dotted { pts, color, .. } => {
                        let pts: Vec<(f64, f64)> = pts.iter().map(|&p| at(p)).collect();
                        ctx.draw(&DottedShape {
                            pts: &pts,
                            color: th.fg(*color),
                        })
                    }
                    Item::Points { pts, color, .. } => {
                        // A NaN coordinate would map to subpixel (0, 0): skip non-finite points.
                        let finite: Vec<(f64, f64)> = pts
                            .iter()
                            .copied()
                            .filter(|p| p.0.is_finite() && p.1.is_finite())
                            .map(at)
                            .collect();
                        ctx.draw(&Points {
                            coords: &finite,
                            color: th.fg(*color),
                        })
                    }
                }
            }
        });
    canvas.render(r, buf);
    if m == Marker::HalfBlock {
        stamp_dotted(buf, r, plot, th);
        if !th.color {
            draw_ascii(buf, r, plot, th, false);
        }
    }
}

/// Half-block mode: the cells of a dotted item get a light shade (U+2591), a texture no
/// half-block fill or line uses.
fn stamp_dotted(buf: &mut Buffer, r: Rect, plot: &Plot, th: &Theme) {
    let (x0, x1) = plot.x;
    let (y0, y1) = plot.y;
    let (rw, rh) = resolution(Marker::HalfBlock, r);
    for item in &plot.items {
        let Item::Dotted { pts, color, .. } = item else {
            continue;
        };
        for &(x, y) in pts {
            if !(x >= x0 && x <= x1 && y >= y0 && y <= y1) {
                continue;
            }
            let px = ((x - x0) * (rw - 1) as f64 / (x1 - x0)).round() as u16;
            let py = ((y1 - y) * (rh - 1) as f64 / (y1 - y0)).round() as u16;
            if let Some(cell) = buf.cell_mut((r.x + px, r.y + py / 2)) {
                cell.set_char('\u{2591}').set_style(th.style(*color));
            }
        }
    }
}

struct DottedShape<'a> {
    pts: &'a [(f64, f64)],
    color: Color,
}

impl Shape for DottedShape<'_> {
    fn draw(&self, painter: &mut Painter) {
        let mut px: Vec<(usize, usize)> = self
            .pts
            .iter()
            .filter(|p| p.0.is_finite() && p.1.is_finite())
            .filter_map(|&(x, y)| painter.get_point(x, y))
            .collect();
        px.sort_unstable_by_key(|&(x, y)| (y, x));
        px.dedup();
        // Greedy thinning in a fixed order (deterministic): keep a subpixel only when no kept
        // one is within Chebyshev distance 1, leaving gaps along the locus.
        let mut kept: Vec<(usize, usize)> = Vec::new();
        for p in px {
            if kept
                .iter()
                .rev()
                .take_while(|k| k.1 + 1 >= p.1)
                .all(|k| k.0.abs_diff(p.0) > 1 || k.1.abs_diff(p.1) > 1)
            {
                kept.push(p);
            }
        }
        for (x, y) in kept {
            painter.paint(x, y, self.color);
        }
    }
}

type Segment = (Option<(f64, f64)>, Option<(f64, f64)>);

/// Clip a segment to the box (Liang-Barsky); None when it lies outside.
fn clip(a: (f64, f64), b: (f64, f64), xr: (f64, f64), yr: (f64, f64)) -> Segment {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let mut t0: f64 = 0.0;
    let mut t1: f64 = 1.0;
    for (p, q) in [
        (-dx, a.0 - xr.0),
        (dx, xr.1 - a.0),
        (-dy, a.1 - yr.0),
        (dy, yr.1 - a.1),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return (None, None);
            }
        } else {
            let t = q / p;
            if p < 0.0 {
                t0 = t0.max(t);
            } else {
                t1 = t1.min(t);
            }
        }
    }
    if t0 > t1 {
        return (None, None);
    }
    (
        Some((a.0 + t0 * dx, a.1 + t0 * dy)),
        Some((a.0 + t1 * dx, a.1 + t1 * dy)),
    )
}

/// The ASCII raster: fills (when `fills`), lines and points one character per cell; cells no
/// item touches are left as they are.
fn draw_ascii(buf: &mut Buffer, r: Rect, plot: &Plot, th: &Theme, fills: bool) {
    let (w, h) = (r.width as usize, r.height as usize);
    let mut grid: Vec<Option<(char, Color)>> = vec![None; w * h];
    let (x0, x1) = plot.x;
    let (y0, y1) = plot.y;
    let to_cell = |x: f64, y: f64| -> Option<(usize, usize)> {
        if !(x >= x0 && x <= x1 && y >= y0 && y <= y1) {
            return None;
        }
        let cx = ((x - x0) / (x1 - x0) * (w - 1) as f64).round() as usize;
        let cy = ((y1 - y) / (y1 - y0) * (h - 1) as f64).round() as usize;
        Some((cx.min(w - 1), cy.min(h - 1)))
    };
    for item in &plot.items {
        match item {
            Item::Background(_) => {}
            Item::Dotted { .. } if !fills => {}
            Item::Fill(_) if !fills => {}
            Item::Fill(f) => {
                for cy in 0..h {
                    let y = y1 - cy as f64 / (h - 1) as f64 * (y1 - y0);
                    for cx in 0..w {
                        let x = x0 + cx as f64 / (w - 1) as f64 * (x1 - x0);
                        if let Some(v) = f.cell(x, y, cx, cy) {
                            grid[cy * w + cx] = Some(v);
                        }
                    }
                }
            }
            Item::Line { pts, color, ch } => {
                for s in pts.windows(2) {
                    let (a, b) = clip(s[0], s[1], plot.x, plot.y);
                    let (Some(a), Some(b)) = (a, b) else { continue };
                    let (Some(ca), Some(cb)) = (to_cell(a.0, a.1), to_cell(b.0, b.1)) else {
                        continue;
                    };
                    let n = (ca.0.abs_diff(cb.0)).max(ca.1.abs_diff(cb.1)).max(1);
                    for k in 0..=n {
                        let t = k as f64 / n as f64;
                        let x = a.0 + t * (b.0 - a.0);
                        let y = a.1 + t * (b.1 - a.1);
                        if let Some((cx, cy)) = to_cell(x, y) {
                            grid[cy * w + cx] = Some((*ch, *color));
                        }
                    }
                }
            }
            Item::Points { pts, color, ch } | Item::Dotted { pts, color, ch } => {
                for &(x, y) in pts {
                    if let Some((cx, cy)) = to_cell(x, y) {
                        grid[cy * w + cx] = Some((*ch, *color));
                    }
                }
            }
        }
    }
    for cy in 0..h {
        for cx in 0..w {
            if let Some((ch, c)) = grid[cy * w + cx]
                && let Some(cell) = buf.cell_mut((r.x + cx as u16, r.y + cy as u16))
            {
                cell.set_char(ch).set_style(th.style(c));
            }
        }
    }
}
