//! The layout of a figure in pixels: title and caption, a grid of panels (each a plot
//! rectangle with its ticks and axis titles), one key column right of the panels (the colour
//! bar or class swatches, then the legend), notes at the bottom. Every text is measured with the
//! embedded font ([`font::text_width`]) and wrapped or shrunk to fit its box, and no key lies in
//! a plot rectangle: a [`Scene`] lists the plot, legend and colour-bar rectangles and every
//! text with its extent, so tests check the layout that is drawn.

use super::font;
use super::palette::{self, Rgb};
use super::{ChartFigure, FigureData, FigureOptions, LineFigure, layer_label};
use crate::analysis::chart::ChartPoint;
use crate::analysis::floquet::Class;
use crate::app::colormap::{ColorMap, Scale, nice_ticks};
use crate::app::scenario::LayerName;

/// A rectangle in pixels (x right, y down), `x0 <= x1`, `y0 <= y1`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rect {
    /// Left.
    pub x0: f64,
    /// Top.
    pub y0: f64,
    /// Right.
    pub x1: f64,
    /// Bottom.
    pub y1: f64,
}

impl Rect {
    /// Whether the interiors overlap.
    pub fn intersects(&self, o: &Rect) -> bool {
        self.x0 < o.x1 && o.x0 < self.x1 && self.y0 < o.y1 && o.y0 < self.y1
    }
    /// Whether `o` lies inside (borders included).
    pub fn contains(&self, o: &Rect) -> bool {
        o.x0 >= self.x0 && o.x1 <= self.x1 && o.y0 >= self.y0 && o.y1 <= self.y1
    }
    fn w(&self) -> f64 {
        self.x1 - self.x0
    }
    fn h(&self) -> f64 {
        self.y1 - self.y0
    }
}

/// Horizontal alignment of a text on its anchor.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Align {
    /// The anchor is the left end (the bottom end of a vertical text).
    Left,
    /// The anchor is the middle.
    Center,
    /// The anchor is the right end.
    Right,
}

/// A text at an anchor (the top of the line box), horizontal or rotated to read upwards.
#[derive(Debug, Clone, PartialEq)]
pub struct TextItem {
    /// The text.
    pub text: String,
    /// Anchor, px.
    pub at: (f64, f64),
    /// Font size (plotters' size), px.
    pub size: f64,
    /// Alignment on the anchor.
    pub align: Align,
    /// Rotated 90 degrees counter-clockwise (a y-axis title).
    pub vertical: bool,
    /// Colour.
    pub colour: Rgb,
}

impl TextItem {
    /// The box the text's glyphs lie in, from the font's metrics.
    pub fn extent(&self) -> Rect {
        let w = font::text_width(&self.text, self.size);
        let (a, b) = (font::ABOVE * self.size, font::BELOW * self.size);
        let (lo, hi) = match self.align {
            Align::Left => (0.0, w),
            Align::Center => (-w / 2.0, w / 2.0),
            Align::Right => (-w, 0.0),
        };
        let (x, y) = self.at;
        if self.vertical {
            // Rotated: along the text is up the page, below the baseline is to the right.
            Rect {
                x0: x - a,
                x1: x + b,
                y0: y - hi,
                y1: y - lo,
            }
        } else {
            Rect {
                x0: x + lo,
                x1: x + hi,
                y0: y - a,
                y1: y + b,
            }
        }
    }
}

/// Something drawn, in pixels.
#[derive(Debug, Clone, PartialEq)]
pub enum Shape {
    /// A filled rectangle.
    Fill(Rect, Rgb),
    /// A rectangle's outline, of a line width.
    Frame(Rect, Rgb, f64),
    /// A filled polygon.
    Polygon(Vec<(f64, f64)>, Rgb),
    /// A polyline of a width, solid or dashed (dash, gap in px), with an opacity.
    Line {
        /// Points, px.
        points: Vec<(f64, f64)>,
        /// Colour.
        colour: Rgb,
        /// Width, px.
        width: f64,
        /// Dash and gap lengths, px (None: solid).
        dash: Option<(f64, f64)>,
        /// Opacity in [0, 1].
        alpha: f64,
    },
    /// A filled disc (centre, radius).
    Dot((f64, f64), f64, Rgb),
    /// A filled triangle (a colour bar's saturation mark).
    Triangle([(f64, f64); 3], Rgb),
}

/// A drawn curve in pixels, with its legend label and panel (for tests on the drawn data).
#[derive(Debug, Clone, PartialEq)]
pub struct DrawnSeries {
    /// The panel, from 0.
    pub panel: usize,
    /// The legend label.
    pub label: String,
    /// The points, px, inside the panel's plot rectangle.
    pub points: Vec<(f64, f64)>,
}

/// A laid-out figure.
#[derive(Debug, Clone, Default)]
pub struct Scene {
    /// Canvas size, px.
    pub size: (u32, u32),
    /// What is drawn below the texts, in order.
    pub shapes: Vec<Shape>,
    /// Every text.
    pub texts: Vec<TextItem>,
    /// The plot rectangle of each panel.
    pub plots: Vec<Rect>,
    /// Legend boxes.
    pub legends: Vec<Rect>,
    /// Colour bars and class keys.
    pub bars: Vec<Rect>,
    /// The curves of line panels, as drawn.
    pub series: Vec<DrawnSeries>,
    /// The panel labels, "(a)", "(b)", ... (empty for one panel).
    pub panel_labels: Vec<String>,
}

/// One panel of a figure: what it shows and its title (empty for a single figure).
#[derive(Debug, Clone)]
pub struct Panel {
    /// The figure data.
    pub data: FigureData,
    /// The panel's title (the preset's title), drawn after "(a)".
    pub title: String,
}

/// The steady forced amplitude above which the amplitude layer saturates, rad: the linear roll
/// model (small angles, `eq:non_hom_lin`) means nothing beyond about 1 rad (57 degrees), so
/// larger values are drawn in the top colour and marked saturated on the colour bar.
pub const AMPLITUDE_CAP_RAD: f64 = 1.0;

const BLACK: Rgb = (0, 0, 0);
const GREY: Rgb = (80, 80, 80);
/// Cells where a layer is undefined.
const UNDEFINED: Rgb = (255, 255, 255);

/// Base font size for a figure of this size, px.
pub fn font_px(size: (u32, u32)) -> f64 {
    let s = (size.0 as f64 / 1200.0).min(size.1 as f64 / 800.0);
    (18.0 * s).round().max(9.0)
}

/// Split `text` into lines no wider than `width` at `size`, at spaces; a word wider than the
/// line stays whole (the caller shrinks the size until it fits).
fn wrap(text: &str, size: f64, width: f64) -> Vec<String> {
    let mut lines = Vec::new();
    let mut cur = String::new();
    for word in text.split_whitespace() {
        let cand = if cur.is_empty() {
            word.to_string()
        } else {
            format!("{cur} {word}")
        };
        if cur.is_empty() || font::text_width(&cand, size) <= width {
            cur = cand;
        } else {
            lines.push(std::mem::take(&mut cur));
            cur = word.to_string();
        }
    }
    if !cur.is_empty() {
        lines.push(cur);
    }
    lines
}

/// Wrap `text` into at most `max_lines` lines of `width`, shrinking from `size` (to 0.6 of it
/// at least; below that the last line is cut with an ellipsis): (lines, size).
fn fit(text: &str, size: f64, width: f64, max_lines: usize) -> (Vec<String>, f64) {
    let mut s = size;
    loop {
        let lines = wrap(text, s, width);
        let fits =
            lines.len() <= max_lines && lines.iter().all(|l| font::text_width(l, s) <= width);
        if fits || s <= size * 0.6 {
            if fits {
                return (lines, s);
            }
            // Still too long at the smallest size: keep what fits, ending in an ellipsis.
            let mut out: Vec<String> = Vec::new();
            for l in lines.into_iter().take(max_lines) {
                let mut l = l;
                while font::text_width(&l, s) > width && !l.is_empty() {
                    l.pop();
                }
                out.push(l);
            }
            if let Some(last) = out.last_mut() {
                while !last.is_empty() && font::text_width(&format!("{last}…"), s) > width {
                    last.pop();
                }
                last.push('…');
            }
            return (out, s);
        }
        s *= 0.92;
    }
}

/// A tick label: as many decimals as the spacing needs, no trailing zeros, never `-0`.
pub fn tick_label(v: f64, step: f64) -> String {
    let v = if v.abs() < step.abs() * 1e-9 { 0.0 } else { v };
    if v != 0.0 && (v.abs() >= 1e5 || v.abs() < 1e-4) {
        let s = format!("{v:.1e}");
        let (m, e) = s.split_once('e').unwrap_or((&s, "0"));
        let m = m.trim_end_matches('0').trim_end_matches('.');
        return format!("{m}e{e}");
    }
    let mut dec = if step > 0.0 && step.is_finite() {
        (-(step.log10() - 1e-9).floor()).clamp(0.0, 8.0) as usize
    } else {
        3
    };
    // More decimals where the value needs them (a step of 0.25).
    while dec < 8 {
        let r: f64 = format!("{v:.dec$}").parse().unwrap_or(v);
        if (r - v).abs() <= step.abs() * 1e-6 {
            break;
        }
        dec += 1;
    }
    let mut s = format!("{v:.dec$}");
    if s.contains('.') {
        s = s.trim_end_matches('0').trim_end_matches('.').to_string();
    }
    if s == "-0" {
        s = "0".into();
    }
    s.replace('-', "−")
}

/// A decade as a label: 1, 10, 100, 0.1, 0.01, else 10 with a superscript exponent.
fn decade_label(k: i32) -> String {
    match k {
        -2..=2 => tick_label(10f64.powi(k), 10f64.powi(k)),
        _ => {
            let sup: String = k
                .to_string()
                .chars()
                .map(|c| match c {
                    '-' => '⁻',
                    '0' => '⁰',
                    '1' => '¹',
                    '2' => '²',
                    '3' => '³',
                    '4' => '⁴',
                    '5' => '⁵',
                    '6' => '⁶',
                    '7' => '⁷',
                    '8' => '⁸',
                    _ => '⁹',
                })
                .collect();
            format!("10{sup}")
        }
    }
}

/// An axis: its window and how values map along it.
#[derive(Debug, Clone, Copy)]
struct Axis {
    lo: f64,
    hi: f64,
    /// Values are log10 of the quantity (ticks at decades).
    log: bool,
}

impl Axis {
    /// (position in data units, label) of about `n` ticks.
    fn ticks(&self, n: usize) -> Vec<(f64, String)> {
        if self.log {
            let (a, b) = (self.lo.ceil() as i32, self.hi.floor() as i32);
            if b >= a {
                let every = ((b - a) as usize / n.max(1) + 1) as i32;
                return (a..=b)
                    .filter(|k| k.rem_euclid(every) == 0)
                    .map(|k| (k as f64, decade_label(k)))
                    .collect();
            }
        }
        let vs = nice_ticks(self.lo, self.hi, n.max(2));
        let step = if vs.len() > 1 {
            vs[1] - vs[0]
        } else {
            self.hi - self.lo
        };
        vs.into_iter()
            .map(|v| {
                let label = if self.log {
                    tick_label(10f64.powf(v), 10f64.powf(v) * 0.1)
                } else {
                    tick_label(v, step)
                };
                (v, label)
            })
            .collect()
    }
}

/// What a panel needs drawn on its axes.
struct PanelAxes {
    x: Axis,
    y: Axis,
    labels: (String, String),
}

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

/// The points of a line figure as plotted: log10 |y| on a log axis (zeros dropped).
fn plotted(l: &LineFigure, log_y: bool) -> Vec<(String, Vec<(f64, f64)>)> {
    l.series
        .iter()
        .map(|s| {
            let pts = s
                .points
                .iter()
                .filter_map(|&(x, y)| {
                    if log_y {
                        (y != 0.0 && y.is_finite()).then(|| (x, y.abs().log10()))
                    } else {
                        Some((x, y))
                    }
                })
                .collect();
            (s.label.clone(), pts)
        })
        .collect()
}

fn panel_axes(data: &FigureData, log_y: bool) -> PanelAxes {
    match data {
        FigureData::Chart(c) => {
            let s = &c.chart.spec;
            PanelAxes {
                x: Axis {
                    lo: s.delta.0,
                    hi: s.delta.1,
                    log: false,
                },
                y: Axis {
                    lo: s.epsilon.0,
                    hi: s.epsilon.1,
                    log: false,
                },
                labels: c.labels.clone(),
            }
        }
        FigureData::Lines(l) => {
            let pts = plotted(l, log_y);
            let all = || pts.iter().flat_map(|(_, p)| p.iter());
            let (x0, x1) = bounds(all().map(|p| p.0)).unwrap_or((0.0, 1.0));
            let (y0, y1) = bounds(all().map(|p| p.1)).unwrap_or((-1.0, 1.0));
            let pad = 0.05 * (y1 - y0);
            let ylabel = if log_y {
                l.labels
                    .1
                    .replace("ψ (rad)", "|ψ| (rad, log scale)")
                    .replace("(rad)", "(log scale)")
            } else {
                l.labels.1.clone()
            };
            PanelAxes {
                x: Axis {
                    lo: x0,
                    hi: x1,
                    log: false,
                },
                y: Axis {
                    lo: y0 - pad,
                    hi: y1 + pad,
                    log: log_y,
                },
                labels: (l.labels.0.clone(), ylabel),
            }
        }
    }
}

/// An entry of the key column.
enum KeyEntry {
    /// A class swatch (colour, hatched) and its label.
    Swatch(Rgb, bool, String),
    /// A line sample and its label.
    Line(Shape, String),
    /// A cross (the cursor).
    Marker(String),
}

/// A key of the key column, with its title.
enum KeyGroup {
    /// The class swatches of a categorical layer.
    Classes(String, Vec<KeyEntry>),
    /// The colour bar of a continuous layer.
    Scale(String, Bar),
}

/// The colour scale of a continuous layer, shared by the panels showing it.
#[derive(Clone)]
struct Bar {
    layer: LayerName,
    map: ColorMap,
    above: bool,
    below: bool,
}

const OKABE_LINES: [Rgb; 4] = [(0, 114, 178), (213, 94, 0), (0, 158, 115), (204, 121, 167)];
/// Dash and gap of each series, in font sizes: solid, dashed, dotted, long dashes.
const DASHES: [Option<(f64, f64)>; 4] = [
    None,
    Some((0.9, 0.45)),
    Some((0.25, 0.35)),
    Some((1.6, 0.5)),
];

/// Lay out the panels in `rows` x `cols`.
pub fn layout(panels: &[Panel], opts: &FigureOptions) -> Scene {
    let (w, h) = (opts.size.0 as f64, opts.size.1 as f64);
    let fs = font_px(opts.size);
    let m = (0.7 * fs).round();
    let mut sc = Scene {
        size: opts.size,
        ..Scene::default()
    };
    sc.shapes.push(Shape::Fill(
        Rect {
            x0: 0.0,
            y0: 0.0,
            x1: w,
            y1: h,
        },
        (255, 255, 255),
    ));
    let n = panels.len().max(1);
    let (rows, cols) = opts.layout.unwrap_or(if n == 1 {
        (1, 1)
    } else if n <= 3 {
        (1, n)
    } else {
        (n.div_ceil(2), 2)
    });
    // Title and caption, centred, wrapped to the width.
    let mut y = m;
    let (lines, ts) = fit(&opts.title, fs * 1.3, w - 2.0 * m, 2);
    for l in lines {
        y += font::ABOVE * ts;
        sc.texts
            .push(text(l, (w / 2.0, y), ts, Align::Center, BLACK));
        y += (font::BELOW + 0.1) * ts;
    }
    if !opts.subtitle.is_empty() {
        let (lines, cs) = fit(&opts.subtitle, fs * 0.85, w - 2.0 * m, 2);
        for l in lines {
            y += font::ABOVE * cs;
            sc.texts
                .push(text(l, (w / 2.0, y), cs, Align::Center, GREY));
            y += (font::BELOW + 0.15) * cs;
        }
    }
    let top = y + 0.4 * fs;
    // Notes at the bottom, wrapped.
    let mut notes: Vec<String> = Vec::new();
    for p in panels {
        let ns = match &p.data {
            FigureData::Chart(c) => &c.notes,
            FigureData::Lines(l) => &l.notes,
        };
        for note in ns {
            if !notes.contains(note) {
                notes.push(note.clone());
            }
        }
    }
    let ns = fs * 0.8;
    let mut note_lines = Vec::new();
    for note in &notes {
        note_lines.extend(fit(note, ns, w - 2.0 * m, 3).0);
    }
    let bottom = h - m - note_lines.len() as f64 * (font::ABOVE + font::BELOW + 0.1) * ns;
    let mut ny = bottom + 0.2 * fs;
    for l in note_lines {
        ny += font::ABOVE * ns;
        sc.texts.push(text(l, (m, ny), ns, Align::Left, GREY));
        ny += (font::BELOW + 0.1) * ns;
    }
    // The key column: one key per layer (class swatches or a colour bar), then the legend.
    let bars = shared_bars(panels);
    let groups = key_groups(panels, &bars);
    let entries = legend_entries(panels, fs);
    let col_max = (0.3 * w).max(6.0 * fs);
    let key_w = key_width(&groups, &entries, fs).min(col_max);
    let gap = fs;
    let grid = Rect {
        x0: m,
        y0: top,
        x1: w - m - key_w - gap,
        y1: bottom,
    };
    draw_key(
        &mut sc,
        &groups,
        &entries,
        fs,
        grid.x1 + gap,
        w - m,
        top,
        bottom,
    );
    // Shared axes: the same labels and windows in every panel.
    let axes: Vec<PanelAxes> = panels
        .iter()
        .map(|p| panel_axes(&p.data, opts.log_y))
        .collect();
    // A panel leaves out its x tick labels and title when the panel below has the same x axis,
    // and its y labels when the panel to its left has the same y axis.
    let same_x = |a: &PanelAxes, b: &PanelAxes| {
        a.labels.0 == b.labels.0
            && (a.x.lo - b.x.lo).abs() < 1e-12
            && (a.x.hi - b.x.hi).abs() < 1e-12
    };
    let same_y = |a: &PanelAxes, b: &PanelAxes| {
        a.labels.1 == b.labels.1
            && a.y.log == b.y.log
            && (a.y.lo - b.y.lo).abs() < 1e-12
            && (a.y.hi - b.y.hi).abs() < 1e-12
    };
    let cell_w = grid.w() / cols as f64;
    let cell_h = grid.h() / rows as f64;
    let mut placed = Vec::new();
    for (k, p) in panels.iter().enumerate() {
        let (r, c) = (k / cols, k % cols);
        let cell = Rect {
            x0: grid.x0 + c as f64 * cell_w,
            y0: grid.y0 + r as f64 * cell_h,
            x1: grid.x0 + (c + 1) as f64 * cell_w,
            y1: grid.y0 + (r + 1) as f64 * cell_h,
        };
        let mut cell_top = cell.y0;
        if n > 1 {
            let label = format!("({})", (b'a' + (k % 26) as u8) as char);
            let (lines, s) = fit(&format!("{label} {}", p.title), fs, cell.w() - 0.5 * fs, 2);
            for l in lines {
                cell_top += font::ABOVE * s;
                sc.texts.push(text(
                    l,
                    (cell.x0 + 0.5 * fs, cell_top),
                    s,
                    Align::Left,
                    BLACK,
                ));
                cell_top += (font::BELOW + 0.1) * s;
            }
            cell_top += 0.3 * fs;
            sc.panel_labels.push(label);
        }
        let x_labels = k + cols >= n || !same_x(&axes[k], &axes[k + cols]);
        let y_labels = c == 0 || !same_y(&axes[k], &axes[k - 1]);
        let a = &axes[k];
        placed.push((r, c, x_labels, y_labels));
        sc.plots
            .push(plot_rect(&a.y, cell, cell_top, fs, x_labels, y_labels));
    }
    // Align the plots: one left edge per column, one top and bottom per row.
    let plots = sc.plots.clone();
    for (k, p) in sc.plots.iter_mut().enumerate() {
        let (r, c, _, _) = placed[k];
        let (mut x0, mut y0, mut y1) = (p.x0, p.y0, p.y1);
        for (j, q) in plots.iter().enumerate() {
            if placed[j].1 == c {
                x0 = x0.max(q.x0);
            }
            if placed[j].0 == r {
                y0 = y0.max(q.y0);
                y1 = y1.min(q.y1);
            }
        }
        (p.x0, p.y0, p.y1) = (x0, y0, y1);
    }
    for (k, p) in panels.iter().enumerate() {
        let (_, _, x_labels, y_labels) = placed[k];
        let a = &axes[k];
        let plot = sc.plots[k];
        match &p.data {
            FigureData::Chart(ch) => draw_chart(&mut sc, ch, plot, &bars, fs),
            FigureData::Lines(l) => draw_lines(&mut sc, k, l, plot, a, opts.log_y, fs),
        }
        draw_axes(&mut sc, a, plot, fs, x_labels, y_labels);
    }
    sc
}

fn text(s: impl Into<String>, at: (f64, f64), size: f64, align: Align, colour: Rgb) -> TextItem {
    TextItem {
        text: s.into(),
        at,
        size,
        align,
        vertical: false,
        colour,
    }
}

/// Room the y tick labels need (the widest label of the ticks on this axis).
fn y_tick_width(y: &Axis, fs: f64, len: f64) -> f64 {
    y.ticks(((len / (2.2 * fs)) as usize).max(2))
        .iter()
        .map(|(_, l)| font::text_width(l, fs))
        .fold(0.0, f64::max)
}

fn plot_rect(y: &Axis, cell: Rect, top: f64, fs: f64, x_labels: bool, y_labels: bool) -> Rect {
    let tick = 0.4 * fs;
    let bottom_room = if x_labels {
        tick + 0.3 * fs
            + (font::ABOVE + font::BELOW) * fs
            + 0.3 * fs
            + (font::ABOVE + font::BELOW) * 1.1 * fs
    } else {
        tick + 0.3 * fs
    };
    let y1 = cell.y1 - bottom_room;
    let y0 = top + 0.6 * fs;
    let left_room = if y_labels {
        tick + 0.3 * fs
            + y_tick_width(y, fs, y1 - y0)
            + 0.4 * fs
            + (font::ABOVE + font::BELOW) * 1.1 * fs
    } else {
        tick + 0.5 * fs
    };
    Rect {
        x0: cell.x0 + left_room,
        y0,
        x1: cell.x1 - 0.8 * fs,
        y1: y1.max(y0 + fs),
    }
}

fn px_of(a: &Axis, v: f64, lo: f64, hi: f64) -> f64 {
    lo + (v - a.lo) / (a.hi - a.lo) * (hi - lo)
}

fn draw_axes(sc: &mut Scene, a: &PanelAxes, p: Rect, fs: f64, x_labels: bool, y_labels: bool) {
    let tick = 0.4 * fs;
    sc.shapes.push(Shape::Frame(p, BLACK, 1.0));
    let xt = a.x.ticks(((p.w() / (6.0 * fs)) as usize).max(2));
    let ty = p.y1 + tick + 0.3 * fs + font::ABOVE * fs;
    for (v, l) in xt {
        let x = px_of(&a.x, v, p.x0, p.x1);
        sc.shapes
            .push(line(vec![(x, p.y1), (x, p.y1 + tick)], BLACK, 1.0));
        if x_labels {
            sc.texts.push(text(l, (x, ty), fs, Align::Center, BLACK));
        }
    }
    if x_labels {
        let s = fs * 1.1;
        let (lines, s) = fit(&a.labels.0, s, p.w(), 1);
        let y = ty + (font::BELOW + 0.3) * fs + font::ABOVE * s;
        sc.texts.push(text(
            lines.concat(),
            ((p.x0 + p.x1) / 2.0, y),
            s,
            Align::Center,
            BLACK,
        ));
    }
    let yt = a.y.ticks(((p.h() / (2.2 * fs)) as usize).max(2));
    let mut widest: f64 = 0.0;
    for (v, l) in yt {
        let y = px_of(&a.y, v, p.y1, p.y0);
        sc.shapes
            .push(line(vec![(p.x0 - tick, y), (p.x0, y)], BLACK, 1.0));
        if y_labels {
            widest = widest.max(font::text_width(&l, fs));
            let at = (p.x0 - tick - 0.3 * fs, y - 0.25 * fs);
            sc.texts.push(text(l, at, fs, Align::Right, BLACK));
        }
    }
    if y_labels {
        let (lines, s) = fit(&a.labels.1, fs * 1.1, p.h(), 1);
        let x = p.x0 - tick - 0.3 * fs - widest - 0.4 * fs - font::BELOW * s;
        sc.texts.push(TextItem {
            text: lines.concat(),
            at: (x, (p.y0 + p.y1) / 2.0),
            size: s,
            align: Align::Center,
            vertical: true,
            colour: BLACK,
        });
    }
}

fn line(points: Vec<(f64, f64)>, colour: Rgb, width: f64) -> Shape {
    Shape::Line {
        points,
        colour,
        width,
        dash: None,
        alpha: 1.0,
    }
}

/// One colour scale per continuous layer, in the order the panels show them: every chart
/// panel of that layer is coloured on it, from the values of all of them (the same scale, so a
/// reader compares the panels).
fn shared_bars(panels: &[Panel]) -> Vec<Bar> {
    let charts: Vec<&ChartFigure> = panels
        .iter()
        .filter_map(|p| match &p.data {
            FigureData::Chart(c) => Some(c),
            FigureData::Lines(_) => None,
        })
        .collect();
    let mut layers: Vec<LayerName> = Vec::new();
    for c in &charts {
        if palette::layer_scale(c.layer).is_some() && !layers.contains(&c.layer) {
            layers.push(c.layer);
        }
    }
    layers
        .into_iter()
        .filter_map(|layer| {
            let values: Vec<f64> = charts
                .iter()
                .filter(|c| c.layer == layer)
                .flat_map(|c| c.chart.points.iter())
                .filter_map(|p| palette::layer_value(p, layer))
                .collect();
            let mut map = palette::layer_map_of(values.iter().copied(), layer)?;
            if layer == LayerName::Amplitude && map.hi() > AMPLITUDE_CAP_RAD {
                let lo = if map.lo() < AMPLITUDE_CAP_RAD {
                    map.lo()
                } else {
                    AMPLITUDE_CAP_RAD / 10.0
                };
                map = ColorMap::new(lo, AMPLITUDE_CAP_RAD, map.scale(), map.palette()).ok()?;
            }
            let sat = map.saturation(values.iter().copied());
            Some(Bar {
                layer,
                above: sat.above > 0,
                below: sat.below > 0 && map.scale() == Scale::Linear,
                map,
            })
        })
        .collect()
}

/// The panel letters of the chart panels showing `layer`: "(a, c) " (empty for one panel).
fn panel_letters(panels: &[Panel], layer: LayerName) -> String {
    if panels.len() < 2 {
        return String::new();
    }
    let letters: Vec<String> = panels
        .iter()
        .enumerate()
        .filter(|(_, p)| matches!(&p.data, FigureData::Chart(c) if c.layer == layer))
        .map(|(k, _)| ((b'a' + (k % 26) as u8) as char).to_string())
        .collect();
    format!("({}) ", letters.join(", "))
}

/// The keys of the panels' layers: the class swatches of each categorical layer (the
/// categories present in any panel of it, in legend order) and the colour bar of each
/// continuous layer. With more than one key, each title names its panels.
fn key_groups(panels: &[Panel], bars: &[Bar]) -> Vec<KeyGroup> {
    let mut layers: Vec<LayerName> = Vec::new();
    for p in panels {
        if let FigureData::Chart(c) = &p.data
            && !layers.contains(&c.layer)
        {
            layers.push(c.layer);
        }
    }
    let mut groups: Vec<(LayerName, KeyGroup)> = Vec::new();
    for layer in layers {
        if let Some(b) = bars.iter().find(|b| b.layer == layer) {
            groups.push((layer, KeyGroup::Scale(String::new(), b.clone())));
            continue;
        }
        if palette::layer_scale(layer).is_some() {
            continue;
        }
        let present = |label: &str| {
            panels.iter().any(|p| match &p.data {
                FigureData::Chart(c) if c.layer == layer => c
                    .chart
                    .points
                    .iter()
                    .any(|q| palette::category(q, layer).is_some_and(|(l, _)| l == label)),
                _ => false,
            })
        };
        let swatches: Vec<KeyEntry> = palette::categories(layer)
            .into_iter()
            .filter(|(label, _, _)| present(label))
            .map(|(label, colour, hatched)| {
                KeyEntry::Swatch(colour, hatched, palette::category_name(label))
            })
            .collect();
        if !swatches.is_empty() {
            groups.push((layer, KeyGroup::Classes(String::new(), swatches)));
        }
    }
    let many = groups.len() > 1;
    groups
        .into_iter()
        .map(|(layer, g)| {
            let prefix = if many {
                panel_letters(panels, layer)
            } else {
                String::new()
            };
            let title = format!("{prefix}{}", layer_label(layer));
            match g {
                KeyGroup::Classes(_, s) => KeyGroup::Classes(title, s),
                KeyGroup::Scale(_, b) => KeyGroup::Scale(title, b),
            }
        })
        .collect()
}

/// The legend: the curves, the locus, the cursor, the series, once each.
fn legend_entries(panels: &[Panel], fs: f64) -> Vec<KeyEntry> {
    let mut out = Vec::new();
    let mut labels: Vec<String> = Vec::new();
    let mut push = |e: KeyEntry, out: &mut Vec<KeyEntry>| {
        let l = entry_label(&e).to_string();
        if !labels.contains(&l) {
            labels.push(l);
            out.push(e);
        }
    };
    let lw = (fs / 8.0).max(1.0) + 1.0;
    for p in panels {
        match &p.data {
            FigureData::Chart(c) => {
                if !c.curves.is_empty() {
                    push(
                        KeyEntry::Line(
                            line(vec![], BLACK, lw),
                            "transition curves, |λ| = 1".into(),
                        ),
                        &mut out,
                    );
                }
                if !c.locus.is_empty() {
                    push(
                        KeyEntry::Line(locus_style(vec![], fs), "mean damping ξ̄ = 0".into()),
                        &mut out,
                    );
                }
                if c.cursor.is_some() {
                    push(KeyEntry::Marker("cursor".into()), &mut out);
                }
            }
            FigureData::Lines(l) => {
                for (k, s) in l.series.iter().enumerate() {
                    push(
                        KeyEntry::Line(series_style(k, vec![], fs), s.label.clone()),
                        &mut out,
                    );
                }
            }
        }
    }
    out
}

fn entry_label(e: &KeyEntry) -> &str {
    match e {
        KeyEntry::Swatch(_, _, l) | KeyEntry::Line(_, l) | KeyEntry::Marker(l) => l,
    }
}

fn locus_style(points: Vec<(f64, f64)>, fs: f64) -> Shape {
    Shape::Line {
        points,
        colour: (0, 60, 170),
        width: (fs / 6.0).max(1.5),
        dash: Some((0.5 * fs, 0.4 * fs)),
        alpha: 1.0,
    }
}

fn series_style(k: usize, points: Vec<(f64, f64)>, fs: f64) -> Shape {
    Shape::Line {
        points,
        colour: OKABE_LINES[k % OKABE_LINES.len()],
        width: (fs / 8.0).max(1.0) + 1.0,
        dash: DASHES[k % DASHES.len()].map(|(d, g)| (d * fs, g * fs)),
        alpha: 1.0,
    }
}

fn key_width(groups: &[KeyGroup], legend: &[KeyEntry], fs: f64) -> f64 {
    let sample = 2.2 * fs;
    let mut w: f64 = 0.0;
    let row = |e: &KeyEntry| sample + 0.5 * fs + font::text_width(entry_label(e), fs) + 2.0;
    for e in legend {
        w = w.max(row(e));
    }
    for g in groups {
        match g {
            KeyGroup::Classes(_, swatches) => {
                for e in swatches {
                    w = w.max(row(e));
                }
            }
            KeyGroup::Scale(title, b) => {
                let ticks = bar_ticks(b, 8, 0.0);
                let tw = ticks
                    .iter()
                    .map(|(_, l)| font::text_width(l, fs))
                    .fold(0.0, f64::max);
                w = w.max(1.3 * fs + 0.5 * fs + tw + 0.3 * fs);
                w = w.max((font::text_width(title, fs * 0.9) + 2.0).min(14.0 * fs));
            }
        }
    }
    w
}

/// Ticks of a colour bar: the map's ticks plus both ends (labelled with their values unless a
/// tick is nearer than `sep` along the bar, at least 0.08 of it), as (t in [0, 1], label).
fn bar_ticks(b: &Bar, n: usize, sep: f64) -> Vec<(f64, String)> {
    let mut t: Vec<(f64, String)> = b
        .map
        .ticks(n)
        .into_iter()
        .map(|k| (k.t, clean_label(&k.label)))
        .collect();
    for (end, v) in [(0.0, b.map.lo()), (1.0, b.map.hi())] {
        if t.iter().all(|(p, _)| (p - end).abs() > sep.max(0.08)) {
            let label = if b.map.scale() == Scale::Log10 {
                significant(v)
            } else {
                let step = (b.map.hi() - b.map.lo()) / 100.0;
                tick_label(v, step)
            };
            t.push((end, label));
        }
    }
    t.sort_by(|a, b| a.0.total_cmp(&b.0));
    t
}

/// Two significant digits, no trailing zeros.
fn significant(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return "0".into();
    }
    let step = 10f64.powf(v.abs().log10().floor() - 1.0);
    tick_label((v / step).round() * step, step)
}

fn clean_label(l: &str) -> String {
    let l = if l.contains('.') && !l.contains('e') {
        l.trim_end_matches('0').trim_end_matches('.')
    } else {
        l
    };
    let l = if l == "-0" { "0" } else { l };
    l.replace('-', "−")
}

#[allow(clippy::too_many_arguments)]
fn draw_key(
    sc: &mut Scene,
    groups: &[KeyGroup],
    legend: &[KeyEntry],
    fs: f64,
    x0: f64,
    x1: f64,
    top: f64,
    bottom: f64,
) {
    let width = x1 - x0;
    let mut y = top + 0.5 * fs;
    // The class keys first, then the colour bars sharing the height left above the legend.
    for g in groups {
        if let KeyGroup::Classes(title, swatches) = g {
            let start = y;
            let (lines, s) = fit(title, fs * 0.9, width, 2);
            for l in lines {
                y += font::ABOVE * s;
                sc.texts.push(text(l, (x0, y), s, Align::Left, BLACK));
                y += (font::BELOW + 0.1) * s;
            }
            y += 0.4 * fs;
            y = draw_rows(sc, swatches, fs, x0, x1, y);
            sc.bars.push(Rect {
                x0,
                x1,
                y0: start,
                y1: y,
            });
            if legend.is_empty() || groups.len() > 1 {
                y += 0.8 * fs;
            }
        }
    }
    let scales: Vec<(&String, &Bar)> = groups
        .iter()
        .filter_map(|g| match g {
            KeyGroup::Scale(t, b) => Some((t, b)),
            _ => None,
        })
        .collect();
    let legend_h = legend.len() as f64 * 1.8 * fs + 1.5 * fs;
    let bars_top = y;
    let share = (bottom - legend_h - bars_top) / scales.len().max(1) as f64;
    for (k, (title, b)) in scales.iter().enumerate() {
        let limit = bars_top + (k + 1) as f64 * share;
        y = draw_bar(sc, title, b, fs, (x0, x1), y, limit, top, bottom);
    }
    if legend.is_empty() {
        return;
    }
    let start = y;
    y = draw_rows(sc, legend, fs, x0, x1, y);
    sc.legends.push(Rect {
        x0,
        x1,
        y0: start,
        y1: y,
    });
}

/// A colour bar from `y` (its title, the strip, its ticks and saturation marks), its strip
/// ending above `limit`: the y where the next key starts.
#[allow(clippy::too_many_arguments)]
fn draw_bar(
    sc: &mut Scene,
    title: &str,
    b: &Bar,
    fs: f64,
    (x0, x1): (f64, f64),
    mut y: f64,
    limit: f64,
    top: f64,
    bottom: f64,
) -> f64 {
    let width = x1 - x0;
    let (lines, s) = fit(title, fs * 0.9, width, 3);
    let start = y;
    for l in lines {
        y += font::ABOVE * s;
        sc.texts.push(text(l, (x0, y), s, Align::Left, BLACK));
        y += (font::BELOW + 0.1) * s;
    }
    // The strip, leaving room below for the saturation mark.
    let tri = 0.9 * fs;
    let y_top = y + 0.6 * fs + if b.above { tri } else { 0.0 };
    let y_bot = (limit - if b.below { tri } else { 0.0 })
        .min(y_top + 0.7 * (bottom - top))
        .max(y_top + 4.0 * fs);
    let strip = Rect {
        x0,
        x1: x0 + 1.3 * fs,
        y0: y_top,
        y1: y_bot,
    };
    let steps = 160;
    for k in 0..steps {
        let (a, c) = (k as f64 / steps as f64, (k + 1) as f64 / steps as f64);
        let r = Rect {
            x0: strip.x0,
            x1: strip.x1,
            y0: strip.y1 - c * strip.h(),
            y1: strip.y1 - a * strip.h() + 0.5,
        };
        sc.shapes
            .push(Shape::Fill(r, palette::bar_rgb(&b.map, (a + c) / 2.0)));
    }
    sc.shapes.push(Shape::Frame(strip, BLACK, 1.0));
    let n = ((strip.h() / (2.2 * fs)) as usize).max(2);
    for (t, l) in bar_ticks(b, n, 1.5 * fs / strip.h()) {
        let ty = strip.y1 - t * strip.h();
        sc.shapes.push(line(
            vec![(strip.x1, ty), (strip.x1 + 0.4 * fs, ty)],
            BLACK,
            1.0,
        ));
        sc.texts.push(text(
            l,
            (strip.x1 + 0.6 * fs, ty - 0.25 * fs),
            fs,
            Align::Left,
            BLACK,
        ));
    }
    let mut marks = Rect { ..strip };
    if b.above {
        let c = palette::bar_rgb(&b.map, 1.0);
        let pts = [
            (strip.x0, strip.y0),
            (strip.x1, strip.y0),
            ((strip.x0 + strip.x1) / 2.0, strip.y0 - tri),
        ];
        sc.shapes.push(Shape::Triangle(pts, c));
        sc.shapes
            .push(line(vec![pts[0], pts[2], pts[1]], BLACK, 1.0));
        sc.texts.push(text(
            "saturated",
            (strip.x1 + 0.6 * fs, strip.y0 - tri - 0.1 * fs),
            fs * 0.8,
            Align::Left,
            GREY,
        ));
        marks.y0 = strip.y0 - tri - 0.4 * fs;
    }
    if b.below {
        let c = palette::bar_rgb(&b.map, 0.0);
        let pts = [
            (strip.x0, strip.y1),
            (strip.x1, strip.y1),
            ((strip.x0 + strip.x1) / 2.0, strip.y1 + tri),
        ];
        sc.shapes.push(Shape::Triangle(pts, c));
        sc.shapes
            .push(line(vec![pts[0], pts[2], pts[1]], BLACK, 1.0));
        marks.y1 = strip.y1 + tri;
    }
    sc.bars.push(Rect {
        x0: strip.x0,
        x1,
        y0: start,
        y1: marks.y1,
    });
    y = marks.y1 + 1.2 * fs;
    y
}

/// Key rows from `y` (a swatch, line sample or cross, and its label, wrapped): the y below.
fn draw_rows(sc: &mut Scene, entries: &[KeyEntry], fs: f64, x0: f64, x1: f64, mut y: f64) -> f64 {
    let width = x1 - x0;
    let sample = 2.2 * fs;
    let label_w = width - sample - 0.5 * fs;
    for e in entries {
        let (lines, s) = fit(entry_label(e), fs, label_w, 2);
        let row_h = (lines.len() as f64 * (font::ABOVE + font::BELOW + 0.05) * s).max(1.4 * fs);
        let mid = y + row_h / 2.0;
        match e {
            KeyEntry::Swatch(c, hatched, _) => {
                let r = Rect {
                    x0,
                    x1: x0 + sample,
                    y0: mid - 0.6 * fs,
                    y1: mid + 0.6 * fs,
                };
                sc.shapes.push(Shape::Fill(r, *c));
                if *hatched {
                    hatch_rect(sc, r, fs);
                }
                sc.shapes.push(Shape::Frame(r, BLACK, 1.0));
            }
            KeyEntry::Line(shape, _) => {
                let mut s2 = shape.clone();
                if let Shape::Line { points, .. } = &mut s2 {
                    *points = vec![(x0, mid), (x0 + sample, mid)];
                }
                sc.shapes.push(s2);
            }
            KeyEntry::Marker(_) => {
                cross(sc, (x0 + sample / 2.0, mid), fs);
            }
        }
        let mut ly = mid - row_h / 2.0
            + (row_h - lines.len() as f64 * (font::ABOVE + font::BELOW + 0.05) * s) / 2.0;
        for l in lines {
            ly += font::ABOVE * s;
            sc.texts
                .push(text(l, (x0 + sample + 0.5 * fs, ly), s, Align::Left, BLACK));
            ly += (font::BELOW + 0.05) * s;
        }
        y += row_h + 0.4 * fs;
    }
    y
}

fn cross(sc: &mut Scene, (x, y): (f64, f64), fs: f64) {
    let r = 0.45 * fs;
    let w = (fs / 8.0).max(1.0) + 1.0;
    sc.shapes
        .push(line(vec![(x - r, y - r), (x + r, y + r)], BLACK, w));
    sc.shapes
        .push(line(vec![(x - r, y + r), (x + r, y - r)], BLACK, w));
}

/// Diagonal hatching over a rectangle (the key's swatch).
fn hatch_rect(sc: &mut Scene, r: Rect, fs: f64) {
    let step = hatch_step(fs);
    let mut c = (r.x0 + r.y0) - (r.x0 + r.y0).rem_euclid(step);
    while c < r.x1 + r.y1 {
        // The line x + y = c inside r.
        let xa = (c - r.y1).max(r.x0);
        let xb = (c - r.y0).min(r.x1);
        if xb > xa {
            sc.shapes
                .push(hatch_line(vec![(xa, c - xa), (xb, c - xb)], fs));
        }
        c += step;
    }
}

fn hatch_step(fs: f64) -> f64 {
    (0.5 * fs).max(4.0)
}

fn hatch_line(points: Vec<(f64, f64)>, fs: f64) -> Shape {
    Shape::Line {
        points,
        colour: (0, 0, 0),
        width: (fs / 12.0).max(1.0),
        dash: None,
        alpha: 0.55,
    }
}

/// The colour of a chart point on a panel's layer.
fn point_rgb(p: &ChartPoint, layer: LayerName, bar: Option<&Bar>) -> (Rgb, bool) {
    if let Some((label, k)) = palette::category(p, layer) {
        return (k, palette::hatched(label));
    }
    if p.class == Class::Unreachable {
        return (palette::class_rgb(p.class), false);
    }
    match (palette::layer_value(p, layer), bar) {
        (Some(v), Some(b)) if b.layer == layer => {
            (palette::map_rgb(&b.map, v).unwrap_or(UNDEFINED), false)
        }
        _ => (UNDEFINED, false),
    }
}

fn draw_chart(sc: &mut Scene, c: &ChartFigure, plot: Rect, bars: &[Bar], fs: f64) {
    let bar = bars.iter().find(|b| b.layer == c.layer);
    let spec = &c.chart.spec;
    let (nx, ny) = (spec.n_delta, spec.n_epsilon);
    let (x0, x1) = spec.delta;
    let (y0, y1) = spec.epsilon;
    let to_px = |x: f64, y: f64| {
        (
            plot.x0 + (x - x0) / (x1 - x0) * plot.w(),
            plot.y1 - (y - y0) / (y1 - y0) * plot.h(),
        )
    };
    if nx >= 2 && ny >= 2 && c.chart.points.len() == nx * ny {
        let cols: Vec<(Rgb, bool)> = c
            .chart
            .points
            .iter()
            .map(|p| point_rgb(p, c.layer, bar))
            .collect();
        let at = |i: usize, j: usize| cols[j * nx + i];
        let node = |i: usize, j: usize| to_px(spec.delta_at(i), spec.epsilon_at(j));
        // Refined squares: their sub-grids' colours, by lower-left node.
        let refined: std::collections::HashMap<(usize, usize), (usize, Vec<(Rgb, bool)>)> = c
            .refined
            .iter()
            .filter(|r| r.at.0 + 1 < nx && r.at.1 + 1 < ny && r.points.len() == (r.n + 1).pow(2))
            .map(|r| {
                let sub = r
                    .points
                    .iter()
                    .map(|p| point_rgb(p, c.layer, bar))
                    .collect();
                (r.at, (r.n, sub))
            })
            .collect();
        let sub_node = |(i, j): (usize, usize), n: usize, a: usize, b: usize| {
            let f = |k: usize| k as f64 / n as f64;
            let x = spec.delta_at(i) + (spec.delta_at(i + 1) - spec.delta_at(i)) * f(a);
            let y = spec.epsilon_at(j) + (spec.epsilon_at(j + 1) - spec.epsilon_at(j)) * f(b);
            to_px(x, y)
        };
        let categorical = palette::layer_scale(c.layer).is_none();
        if categorical {
            squares(sc, nx, ny, &at, &node, &|i, j| {
                refined.contains_key(&(i, j))
            });
            for (ij, (n, sub)) in c
                .refined
                .iter()
                .filter_map(|r| refined.get(&r.at).map(|v| (r.at, v)))
            {
                let n = *n;
                squares(
                    sc,
                    n + 1,
                    n + 1,
                    &|a, b| sub[b * (n + 1) + a],
                    &|a, b| sub_node(ij, n, a, b),
                    &|_, _| false,
                );
            }
        } else {
            cells(sc, c, nx, ny, &at, &plot, &to_px);
            // Each sub-node's colour on its sub-cell, inside the square.
            for (ij, (n, sub)) in c
                .refined
                .iter()
                .filter_map(|r| refined.get(&r.at).map(|v| (r.at, v)))
            {
                let n = *n;
                let (lo, hi) = (sub_node(ij, n, 0, n), sub_node(ij, n, n, 0));
                for b in 0..=n {
                    for a in 0..=n {
                        let (p, q) = (
                            sub_node(ij, n, a.saturating_sub(1), b + 1),
                            sub_node(ij, n, (a + 1).min(n), b.saturating_sub(1)),
                        );
                        let here = sub_node(ij, n, a, b);
                        let half = |u: f64, v: f64| (u + v) / 2.0;
                        let r = Rect {
                            x0: if a == 0 { here.0 } else { half(p.0, here.0) }.max(lo.0),
                            x1: if a == n { here.0 } else { half(q.0, here.0) }.min(hi.0) + 0.5,
                            y0: if b == n { here.1 } else { half(p.1, here.1) }.max(lo.1),
                            y1: if b == 0 { here.1 } else { half(q.1, here.1) }.min(hi.1) + 0.5,
                        };
                        if r.x1 > r.x0 && r.y1 > r.y0 {
                            sc.shapes.push(Shape::Fill(r, sub[b * (n + 1) + a].0));
                        }
                    }
                }
            }
        }
        // Hatching of the hatched categories, sampled along each line (bilinear on the
        // sub-grid inside a refined square).
        let hatch_any =
            cols.iter().any(|c| c.1) || refined.values().any(|(_, s)| s.iter().any(|c| c.1));
        if hatch_any {
            let bilinear = |h: &dyn Fn(usize, usize) -> f64, u: f64, v: f64| {
                h(0, 0) * (1.0 - u) * (1.0 - v)
                    + h(1, 0) * u * (1.0 - v)
                    + h(0, 1) * (1.0 - u) * v
                    + h(1, 1) * u * v
            };
            hatch_field(sc, plot, fs, |px, py| {
                let fx = (px - plot.x0) / plot.w() * (x1 - x0) + x0;
                let fy = (plot.y1 - py) / plot.h() * (y1 - y0) + y0;
                let gi = ((fx - spec.delta.0) / (spec.delta.1 - spec.delta.0) * (nx - 1) as f64)
                    .clamp(0.0, (nx - 1) as f64);
                let gj = ((fy - spec.epsilon.0) / (spec.epsilon.1 - spec.epsilon.0)
                    * (ny - 1) as f64)
                    .clamp(0.0, (ny - 1) as f64);
                let (i, j) = ((gi as usize).min(nx - 2), (gj as usize).min(ny - 2));
                let (u, v) = (gi - i as f64, gj - j as f64);
                let on = |c: (Rgb, bool)| if c.1 { 1.0 } else { 0.0 };
                if !categorical {
                    return on(at(gi.round() as usize, gj.round() as usize)) > 0.5;
                }
                if let Some((n, sub)) = refined.get(&(i, j)) {
                    let n = *n;
                    let (su, sv) = (u * n as f64, v * n as f64);
                    let (a, b) = ((su as usize).min(n - 1), (sv as usize).min(n - 1));
                    let h = |da: usize, db: usize| on(sub[(b + db) * (n + 1) + a + da]);
                    return bilinear(&h, su - a as f64, sv - b as f64) >= 0.5;
                }
                let h = |da: usize, db: usize| on(at(i + da, j + db));
                bilinear(&h, u, v) >= 0.5
            });
        }
    }
    let lw = (fs / 8.0).max(1.0) + 1.0;
    let window = ((x0, x1), (y0, y1));
    for s in &c.curves {
        for piece in clip_polyline(&s.points, window) {
            let pts = piece.into_iter().map(|(x, y)| to_px(x, y)).collect();
            sc.shapes.push(line(pts, BLACK, lw));
        }
    }
    for chain in chain_segments(&c.locus) {
        for piece in clip_polyline(&chain, window) {
            let pts = piece.into_iter().map(|(x, y)| to_px(x, y)).collect();
            sc.shapes.push(locus_style(pts, fs));
        }
    }
    if let Some(cur) = c.cursor
        && cur.0 >= x0
        && cur.0 <= x1
        && cur.1 >= y0
        && cur.1 <= y1
    {
        cross(sc, to_px(cur.0, cur.1), fs);
    }
}

/// Categorical fill on the squares between grid nodes: a square whose four corners agree is
/// one colour (runs along x merged); a square of two colours is split by marching squares at
/// the edge midpoints, so boundaries run diagonally, not in steps of a cell.
fn squares(
    sc: &mut Scene,
    nx: usize,
    ny: usize,
    at: &dyn Fn(usize, usize) -> (Rgb, bool),
    node: &dyn Fn(usize, usize) -> (f64, f64),
    skip: &dyn Fn(usize, usize) -> bool,
) {
    for j in 0..ny - 1 {
        let mut i = 0;
        while i < nx - 1 {
            let corners = [at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)];
            let c0 = corners[0].0;
            if corners.iter().all(|c| c.0 == c0) {
                let mut k = i + 1;
                while k < nx - 1 && at(k + 1, j).0 == c0 && at(k + 1, j + 1).0 == c0 {
                    k += 1;
                }
                let (a, b) = (node(i, j + 1), node(k, j));
                sc.shapes.push(Shape::Fill(
                    Rect {
                        x0: a.0,
                        y0: a.1,
                        x1: b.0 + 0.5,
                        y1: b.1 + 0.5,
                    },
                    c0,
                ));
                i = k;
                continue;
            }
            if skip(i, j) {
                i += 1;
                continue;
            }
            let pos = [
                node(i, j),
                node(i + 1, j),
                node(i + 1, j + 1),
                node(i, j + 1),
            ];
            let mid =
                |a: usize, b: usize| ((pos[a].0 + pos[b].0) / 2.0, (pos[a].1 + pos[b].1) / 2.0);
            let centre = mid(0, 2);
            let mut distinct: Vec<Rgb> = corners.iter().map(|c| c.0).collect();
            distinct.dedup();
            if distinct.first() == distinct.last() && distinct.len() > 1 {
                distinct.pop();
            }
            let mut uniq = distinct.clone();
            uniq.sort();
            uniq.dedup();
            if uniq.len() == 2 {
                // The background: corner 0's colour on the whole square, the other's region
                // on top (corners of it and the midpoints where the colour changes).
                let bg = corners[0].0;
                let fg = if uniq[0] == bg { uniq[1] } else { uniq[0] };
                sc.shapes.push(Shape::Polygon(pos.to_vec(), bg));
                let mut poly = Vec::new();
                for k in 0..4 {
                    let n = (k + 1) % 4;
                    if corners[k].0 == fg {
                        poly.push(pos[k]);
                    }
                    if (corners[k].0 == fg) != (corners[n].0 == fg) {
                        poly.push(mid(k, n));
                    }
                }
                sc.shapes.push(Shape::Polygon(poly, fg));
            } else {
                // Three or four colours: each corner's quarter.
                for k in 0..4 {
                    let (p, n) = ((k + 3) % 4, (k + 1) % 4);
                    sc.shapes.push(Shape::Polygon(
                        vec![pos[k], mid(k, n), centre, mid(p, k)],
                        corners[k].0,
                    ));
                }
            }
            i += 1;
        }
    }
}

/// A continuous layer: one cell per grid node (runs of equal colour along x merged).
fn cells(
    sc: &mut Scene,
    c: &ChartFigure,
    nx: usize,
    ny: usize,
    at: &dyn Fn(usize, usize) -> (Rgb, bool),
    plot: &Rect,
    to_px: &dyn Fn(f64, f64) -> (f64, f64),
) {
    let spec = &c.chart.spec;
    let edge = |n: usize, lo: f64, hi: f64, f: &dyn Fn(usize) -> f64| -> Vec<f64> {
        let mut e = vec![lo];
        for i in 1..n {
            e.push(0.5 * (f(i - 1) + f(i)));
        }
        e.push(hi);
        e
    };
    let ex = edge(nx, spec.delta.0, spec.delta.1, &|i| spec.delta_at(i));
    let ey = edge(ny, spec.epsilon.0, spec.epsilon.1, &|j| spec.epsilon_at(j));
    for j in 0..ny {
        let mut i = 0;
        while i < nx {
            let col = at(i, j).0;
            let mut k = i + 1;
            while k < nx && at(k, j).0 == col {
                k += 1;
            }
            let (a, b) = (to_px(ex[i], ey[j + 1]), to_px(ex[k], ey[j]));
            sc.shapes.push(Shape::Fill(
                Rect {
                    x0: a.0.max(plot.x0),
                    y0: a.1.max(plot.y0),
                    x1: (b.0 + 0.5).min(plot.x1),
                    y1: (b.1 + 0.5).min(plot.y1),
                },
                col,
            ));
            i = k;
        }
    }
}

/// 45-degree hatching over the part of the plot where `inside` holds, sampled every pixel
/// along each line.
fn hatch_field(sc: &mut Scene, plot: Rect, fs: f64, inside: impl Fn(f64, f64) -> bool) {
    let step = hatch_step(fs);
    let mut c = (plot.x0 + plot.y0) - (plot.x0 + plot.y0).rem_euclid(step) + step;
    while c < plot.x1 + plot.y1 {
        let xa = (c - plot.y1).max(plot.x0);
        let xb = (c - plot.y0).min(plot.x1);
        let mut run: Option<f64> = None;
        let mut x = xa;
        while x <= xb {
            let on = inside(x, c - x);
            match (on, run) {
                (true, None) => run = Some(x),
                (false, Some(s)) => {
                    sc.shapes.push(hatch_line(vec![(s, c - s), (x, c - x)], fs));
                    run = None;
                }
                _ => {}
            }
            x += 1.0;
        }
        if let Some(s) = run {
            sc.shapes
                .push(hatch_line(vec![(s, c - s), (xb, c - xb)], fs));
        }
        c += step;
    }
}

/// Join marching-squares segments that share end points into polylines (so a dashed line
/// has a continuous dash pattern).
fn chain_segments(segs: &[[(f64, f64); 2]]) -> Vec<Vec<(f64, f64)>> {
    use std::collections::HashMap;
    let key = |p: (f64, f64)| ((p.0 * 1e7).round() as i64, (p.1 * 1e7).round() as i64);
    let mut by_end: HashMap<(i64, i64), Vec<usize>> = HashMap::new();
    for (k, s) in segs.iter().enumerate() {
        by_end.entry(key(s[0])).or_default().push(k);
        by_end.entry(key(s[1])).or_default().push(k);
    }
    let mut used = vec![false; segs.len()];
    let mut out = Vec::new();
    for start in 0..segs.len() {
        if used[start] {
            continue;
        }
        used[start] = true;
        let mut chain = std::collections::VecDeque::from(vec![segs[start][0], segs[start][1]]);
        for forward in [true, false] {
            loop {
                let end = if forward {
                    *chain.back().unwrap()
                } else {
                    *chain.front().unwrap()
                };
                let next = by_end
                    .get(&key(end))
                    .and_then(|v| v.iter().copied().find(|&k| !used[k]));
                let Some(k) = next else { break };
                used[k] = true;
                let s = segs[k];
                let other = if key(s[0]) == key(end) { s[1] } else { s[0] };
                if forward {
                    chain.push_back(other);
                } else {
                    chain.push_front(other);
                }
            }
        }
        out.push(chain.into_iter().collect());
    }
    out
}

fn draw_lines(
    sc: &mut Scene,
    panel: usize,
    l: &LineFigure,
    plot: Rect,
    a: &PanelAxes,
    log_y: bool,
    fs: f64,
) {
    // Light grid at the ticks.
    for (v, _) in a.x.ticks(((plot.w() / (6.0 * fs)) as usize).max(2)) {
        let x = px_of(&a.x, v, plot.x0, plot.x1);
        sc.shapes
            .push(line(vec![(x, plot.y0), (x, plot.y1)], (225, 225, 225), 1.0));
    }
    for (v, _) in a.y.ticks(((plot.h() / (2.2 * fs)) as usize).max(2)) {
        let y = px_of(&a.y, v, plot.y1, plot.y0);
        sc.shapes
            .push(line(vec![(plot.x0, y), (plot.x1, y)], (225, 225, 225), 1.0));
    }
    let window = ((a.x.lo, a.x.hi), (a.y.lo, a.y.hi));
    for (k, (label, pts)) in plotted(l, log_y).into_iter().enumerate() {
        let mut drawn = Vec::new();
        for piece in clip_polyline(&pts, window) {
            let px: Vec<(f64, f64)> = piece
                .into_iter()
                .map(|(x, y)| {
                    (
                        px_of(&a.x, x, plot.x0, plot.x1),
                        px_of(&a.y, y, plot.y1, plot.y0),
                    )
                })
                .collect();
            drawn.extend(px.iter().copied());
            sc.shapes.push(series_style(k, px, fs));
        }
        sc.series.push(DrawnSeries {
            panel,
            label,
            points: drawn,
        });
    }
}

/// The parts of a polyline inside the window (Liang-Barsky clipping of each segment).
pub fn clip_polyline(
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn polylines_are_clipped_to_the_window() {
        let w = ((0.0, 1.0), (0.0, 1.0));
        let p = [(0.5, 0.5), (1.5, 0.5), (1.5, 0.9), (0.5, 0.9)];
        let pieces = clip_polyline(&p, w);
        assert_eq!(
            pieces,
            vec![vec![(0.5, 0.5), (1.0, 0.5)], vec![(1.0, 0.9), (0.5, 0.9)]]
        );
        let q = [(0.1, 0.1), (0.2, 0.3), (0.9, 0.9)];
        assert_eq!(clip_polyline(&q, w), vec![q.to_vec()]);
        assert!(clip_polyline(&[(2.0, 2.0), (3.0, 2.0)], w).is_empty());
    }

    #[test]
    fn tick_labels_have_no_minus_zero_and_no_trailing_zeros() {
        assert_eq!(tick_label(-0.0, 0.5), "0");
        assert_eq!(tick_label(-1e-17, 0.5), "0");
        assert_eq!(tick_label(20.0, 20.0), "20");
        assert_eq!(tick_label(0.5, 0.5), "0.5");
        assert_eq!(tick_label(1.0, 0.5), "1");
        assert_eq!(tick_label(-0.25, 0.25), "−0.25");
        assert_eq!(tick_label(0.002, 0.001), "0.002");
        assert_eq!(tick_label(2e-5, 1e-5), "2e-5");
        assert_eq!(decade_label(-3), "10⁻³");
        assert_eq!(significant(0.07632668), "0.076");
        assert_eq!(significant(1234.0), "1200");
        assert_eq!(decade_label(1), "10");
        assert_eq!(decade_label(-1), "0.1");
    }

    #[test]
    fn wrapping_keeps_lines_inside_the_width() {
        let t = "Nonlinear and linear forced roll at (δ, ε) = (0.7, 0.02), C_ψ = 0.01 kg m²/s";
        let (lines, s) = fit(t, 20.0, 300.0, 3);
        assert!(lines.len() >= 2);
        for l in &lines {
            assert!(font::text_width(l, s) <= 300.0, "{l}");
        }
        assert_eq!(lines.join(" "), t);
    }

    #[test]
    fn segments_chain_into_one_polyline() {
        let segs = [
            [(1.0, 0.0), (2.0, 0.0)],
            [(0.0, 0.0), (1.0, 0.0)],
            [(3.0, 0.0), (2.0, 0.0)],
        ];
        let c = chain_segments(&segs);
        assert_eq!(c.len(), 1);
        assert_eq!(c[0].len(), 4);
    }
}
