//! The layout of a figure in pixels: title and caption, a grid of panels (each a plot
//! rectangle with its ticks and axis titles), one key column right of the panels (the colour
//! bar or class swatches, then the legend), notes at the bottom. Every text is measured with the
//! embedded font ([`font::text_width`]) and wrapped or shrunk to fit its box, and no key lies in
//! a plot rectangle: a [`Scene`] lists the plot, legend and colour-bar rectangles and every
//! text with its extent, so tests check the layout that is drawn.
//!
//! This file holds the scene's types; `layout` places the title, panels and key column, `axes`
//! the windows, ticks and axis titles, `legend` the key column, `colour_bar` the colour scales,
//! `panels` what a chart or line panel draws in its plot, `text` the fitting of texts to a width.

mod axes;
mod colour_bar;
mod layout;
mod legend;
mod panels;
mod text;

pub use axes::tick_label;
pub use layout::layout;
pub use panels::clip_polyline;

use axes::*;
use colour_bar::*;
use legend::*;
use panels::*;
use text::*;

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
        let below = font::BELOW
            + if font::has_sub(&self.text) {
                font::SUB_BELOW
            } else {
                0.0
            };
        let (a, b) = (font::ABOVE * self.size, below * self.size);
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

pub(super) const BLACK: Rgb = (0, 0, 0);

pub(super) const GREY: Rgb = (80, 80, 80);

/// Cells where a layer is undefined.
pub(super) const UNDEFINED: Rgb = (255, 255, 255);

/// Base font size for a figure of this size, px.
pub fn font_px(size: (u32, u32)) -> f64 {
    let s = (size.0 as f64 / 1200.0).min(size.1 as f64 / 800.0);
    (18.0 * s).round().max(9.0)
}

pub(super) fn text(
    s: impl Into<String>,
    at: (f64, f64),
    size: f64,
    align: Align,
    colour: Rgb,
) -> TextItem {
    TextItem {
        text: s.into(),
        at,
        size,
        align,
        vertical: false,
        colour,
    }
}

pub(super) fn line(points: Vec<(f64, f64)>, colour: Rgb, width: f64) -> Shape {
    Shape::Line {
        points,
        colour,
        width,
        dash: None,
        alpha: 1.0,
    }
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
        assert_eq!(significant(0.07632668), "0.076");
        assert_eq!(significant(1234.0), "1200");
        assert_eq!(power_label(1e-3), "10⁻³");
        assert_eq!(power_label(0.0076), "7.6×10⁻³");
        assert_eq!(power_label(9.96e4), "10⁵");
    }

    #[test]
    fn a_log_axis_labels_its_ticks_in_one_style() {
        // Decimals while every value is in [0.01, 1000) ...
        assert_eq!(
            log_labels(&[0.01, 0.1, 1.0, 10.0]),
            ["0.01", "0.1", "1", "10"]
        );
        // ... else powers of ten for all (10⁰, not 1, beside 10⁻⁴).
        assert_eq!(log_labels(&[1e-4, 1e-2, 1.0]), ["10⁻⁴", "10⁻²", "10⁰"]);
        assert_eq!(
            log_labels(&[0.0076, 1.0, 1000.0]),
            ["7.6×10⁻³", "10⁰", "10³"]
        );
        // The axis of log |psi| from 1e-25 to 1: every tick a power of ten.
        let a = Axis {
            lo: -25.0,
            hi: 0.4,
            log: true,
        };
        let labels: Vec<String> = a.ticks(12).into_iter().map(|t| t.1).collect();
        assert!(labels.iter().all(|l| l.starts_with("10")), "{labels:?}");
        assert!(labels.contains(&"10⁰".to_string()), "{labels:?}");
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
