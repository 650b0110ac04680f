//! The Stability chart pane: classes (or a layer) over (delta, epsilon), transition curves,
//! the xi_bar = 0 locus (sleigh mode), unreachable points, the cursor crosshair.
//!
//! Without colour, regions differ by shading density: unstable is filled densely, stable gets
//! one dot per cell, unreachable a diagonal hatch; layers use ordered dithering.

use super::Theme;
use super::plot::{self, Fill, Item, Plot};
use crate::analysis::chart::ChartPoint;
use crate::analysis::floquet::Class;
use crate::app::scenario::{LayerName, Mode, Overlay};
use crate::app::tui::Marker;
use crate::app::tui::engine::ChartData;
use crate::app::tui::fields::{layer_name, num};
use crate::app::tui::layout::inner;
use crate::app::tui::state::{Focus, State};
use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use ratatui::style::Color;
use ratatui::text::Line;
use ratatui::widgets::{Paragraph, Widget};

const BAYER4: [[u8; 4]; 4] = [[0, 8, 2, 10], [12, 4, 14, 6], [3, 11, 1, 9], [15, 7, 13, 5]];
const ASCII_RAMP: &[u8] = b" .:-=+*#%@";

/// The layer value of a point, mapped for display (log10 for forcing and amplitude).
fn layer_value(p: &ChartPoint, layer: LayerName) -> Option<f64> {
    let v = match layer {
        LayerName::Stability => p.max_abs,
        LayerName::XiBar => p.xi_bar,
        LayerName::Forcing => p.forcing.map(|f| f.max(1e-12).log10()),
        LayerName::Amplitude => p.amplitude.map(|a| a.max(1e-12).log10()),
    };
    v.filter(|x| x.is_finite())
}

/// Range of the layer values over a chart (None when no finite values).
pub fn layer_range(c: &ChartData, layer: LayerName) -> Option<(f64, f64)> {
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for p in &c.points {
        if let Some(v) = layer_value(p, layer) {
            lo = lo.min(v);
            hi = hi.max(v);
        }
    }
    (lo <= hi).then_some((lo, hi))
}

struct ChartFill<'a> {
    chart: &'a ChartData,
    layer: LayerName,
    range: Option<(f64, f64)>,
    stale: bool,
}

enum Look {
    Unstable,
    Stable,
    Unreachable,
    Level(f64),
}

impl ChartFill<'_> {
    fn look(&self, x: f64, y: f64) -> Option<Look> {
        let c = self.chart;
        let tol_d = (c.delta.1 - c.delta.0).abs() * 1e-9;
        let tol_e = (c.epsilon.1 - c.epsilon.0).abs() * 1e-9;
        if x < c.delta.0 - tol_d
            || x > c.delta.1 + tol_d
            || y < c.epsilon.0 - tol_e
            || y > c.epsilon.1 + tol_e
        {
            return None;
        }
        let p = c.nearest(x, y)?;
        if matches!(p.class, Class::Unreachable | Class::Unresolved) {
            return Some(Look::Unreachable);
        }
        if self.layer == LayerName::Stability {
            return Some(if p.class.is_unstable() {
                Look::Unstable
            } else {
                Look::Stable
            });
        }
        let (lo, hi) = self.range?;
        let v = layer_value(p, self.layer)?;
        let t = if hi > lo { (v - lo) / (hi - lo) } else { 0.5 };
        Some(Look::Level(t.clamp(0.0, 1.0)))
    }

    fn color(&self, look: &Look) -> Color {
        if self.stale {
            return Color::DarkGray;
        }
        match look {
            Look::Unstable => Color::Red,
            Look::Stable => Color::Green,
            Look::Unreachable => Color::DarkGray,
            Look::Level(t) => {
                if *t < 0.25 {
                    Color::Blue
                } else if *t < 0.5 {
                    Color::Cyan
                } else if *t < 0.75 {
                    Color::Yellow
                } else {
                    Color::Red
                }
            }
        }
    }
}

impl Fill for ChartFill<'_> {
    fn sub(&self, x: f64, y: f64, px: usize, py: usize) -> Option<Color> {
        let look = self.look(x, y)?;
        let on = match look {
            Look::Unstable => true,
            Look::Stable => px.is_multiple_of(2) && py.is_multiple_of(4),
            Look::Unreachable => (px + py).is_multiple_of(4),
            Look::Level(t) => (BAYER4[py % 4][px % 4] as f64) < t * 16.0,
        };
        on.then(|| self.color(&look))
    }

    fn cell(&self, x: f64, y: f64, cx: usize, _cy: usize) -> Option<(char, Color)> {
        let look = self.look(x, y)?;
        let ch = match look {
            Look::Unstable => '#',
            Look::Stable => {
                if cx.is_multiple_of(2) {
                    '.'
                } else {
                    return None;
                }
            }
            Look::Unreachable => '/',
            Look::Level(t) => {
                let i = (t * (ASCII_RAMP.len() - 1) as f64).round() as usize;
                ASCII_RAMP[i.min(ASCII_RAMP.len() - 1)] as char
            }
        };
        Some((ch, self.color(&look)))
    }
}

/// Points where xi_bar changes sign between grid neighbours (linear interpolation).
pub fn xi_bar_zero_locus(c: &ChartData) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    for j in 0..c.n_epsilon {
        for i in 0..c.n_delta {
            let Some(p) = c.at(i, j) else { continue };
            let Some(a) = p.xi_bar else { continue };
            for (ni, nj) in [(i + 1, j), (i, j + 1)] {
                let Some(q) = c.at(ni, nj) else { continue };
                let Some(b) = q.xi_bar else { continue };
                if (a < 0.0) != (b < 0.0) && a != b {
                    let t = a / (a - b);
                    out.push((
                        p.delta + t * (q.delta - p.delta),
                        p.epsilon + t * (q.epsilon - p.epsilon),
                    ));
                }
            }
        }
    }
    out
}

/// Draw the pane.
pub fn draw(state: &State, area: Rect, buf: &mut Buffer, th: &Theme) {
    let sc = &state.scenario;
    let layer = sc.chart.layer;
    let stale = state.chart.pending && state.chart.value.is_some();
    let mut title = format!(" Stability: epsilon vs delta [{}] ", layer_name(layer));
    if stale {
        title.push_str(&format!("({}) ", super::chart_status(state)));
    }
    th.block(title, state.focus == Focus::Chart)
        .render(area, buf);
    let r = inner(area);
    if r.width < 12 || r.height < 4 {
        return;
    }
    let plot_r = Rect::new(r.x, r.y, r.width, r.height - 1);
    let legend_r = Rect::new(r.x, r.y + r.height - 1, r.width, 1);
    let x = (sc.chart.delta[0], sc.chart.delta[1]);
    let y = (sc.chart.epsilon[0], sc.chart.epsilon[1]);
    let chart = state.chart.ok();
    let fill = chart.map(|c| ChartFill {
        chart: c,
        layer,
        range: layer_range(c, layer),
        stale: stale && th.color,
    });
    let mut items: Vec<Item> = Vec::new();
    if let Some(f) = &fill {
        items.push(Item::Fill(f));
    }
    if sc.chart.overlays.contains(&Overlay::Curves)
        && let Some(curves) = state.curves.ok()
    {
        let mut keys: Vec<(u32, bool)> = curves.iter().map(|c| (c.n, c.hi)).collect();
        keys.sort_unstable();
        keys.dedup();
        for (n, hi) in keys {
            let mut pts: Vec<(f64, f64)> = curves
                .iter()
                .filter(|c| c.n == n && c.hi == hi)
                .map(|c| (c.epsilon, c.delta))
                .collect();
            pts.sort_by(|a, b| a.0.total_cmp(&b.0));
            items.push(Item::Line {
                pts: pts.into_iter().map(|(e, d)| (d, e)).collect(),
                color: Color::Yellow,
                ch: '*',
            });
        }
    }
    if sc.mode == Mode::Sleigh
        && sc.chart.overlays.contains(&Overlay::XiBarZero)
        && let Some(c) = chart
    {
        // Dotted, so that without colour it differs from the solid transition curves.
        items.push(Item::Dotted {
            pts: xi_bar_zero_locus(c),
            color: Color::Magenta,
            ch: 'o',
        });
    }
    // Crosshair: short arms around the cursor.
    let (cd, ce) = state.cursor;
    let pr = crate::app::tui::layout::plot_area(plot_r);
    let (cw, ch) = (
        (x.1 - x.0) / pr.width.max(1) as f64,
        (y.1 - y.0) / pr.height.max(1) as f64,
    );
    items.push(Item::Line {
        pts: vec![(cd - 3.0 * cw, ce), (cd + 3.0 * cw, ce)],
        color: Color::Cyan,
        ch: '-',
    });
    items.push(Item::Line {
        pts: vec![(cd, ce - 1.5 * ch), (cd, ce + 1.5 * ch)],
        color: Color::Cyan,
        ch: '|',
    });
    items.push(Item::Points {
        pts: vec![(cd, ce)],
        color: Color::White,
        ch: '+',
    });
    let p = Plot {
        x,
        y,
        x_label: "delta",
        items,
        axes: true,
    };
    plot::draw(buf, plot_r, &p, th);
    if chart.is_none() {
        let msg = match &state.chart.value {
            Some(Err(e)) => format!("chart failed: {e}"),
            _ => format!("computing chart... {}", super::chart_status(state)),
        };
        plot::message(buf, plot_r, &msg);
    }
    // Legend.
    let mut legend = legend(state, chart, th);
    // Narrow panes: the locus glyph itself shows the dots; then single spaces.
    let w = legend_r.width as usize;
    if legend.chars().count() > w {
        legend = legend.replace(" dotted", "");
    }
    if legend.chars().count() > w {
        legend = legend.replace("  ", " ");
    }
    Paragraph::new(Line::from(legend)).render(legend_r, buf);
}

fn legend(state: &State, chart: Option<&ChartData>, th: &Theme) -> String {
    let (unst, stab, unr) = match th.marker {
        Marker::Ascii => ("#", ".", "/"),
        Marker::Braille => ("\u{28ff}", "\u{2801}", "\u{2811}"),
        Marker::HalfBlock => ("\u{2588}", "\u{2580}", "\u{2580}"),
    };
    let (cd, ce) = state.cursor;
    let cur = format!("+ ({}, {})", num(cd), num(ce));
    let sleigh = state.scenario.mode == Mode::Sleigh;
    let overlays = &state.scenario.chart.overlays;
    // Glyphs as drawn: the curves are solid lines, the xi_bar = 0 locus is dotted.
    let curves = if overlays.contains(&Overlay::Curves) {
        match th.marker {
            Marker::Ascii => "  * curves",
            Marker::Braille => "  \u{2847} curves",
            Marker::HalfBlock => "  \u{2588} curves",
        }
    } else {
        ""
    };
    let locus = if sleigh && overlays.contains(&Overlay::XiBarZero) {
        match th.marker {
            Marker::Ascii => "  o xi_bar=0",
            Marker::Braille => "  \u{2805} xi_bar=0 dotted",
            Marker::HalfBlock => "  \u{2591} xi_bar=0",
        }
    } else {
        ""
    };
    match state.scenario.chart.layer {
        LayerName::Stability => {
            let unr = if sleigh {
                format!("  {unr} unreachable")
            } else {
                String::new()
            };
            format!("{unst} unstable  {stab} stable{unr}{curves}{locus}  {cur}")
        }
        l => {
            let range = chart
                .and_then(|c| layer_range(c, l))
                .map(|(lo, hi)| {
                    let log = matches!(l, LayerName::Forcing | LayerName::Amplitude);
                    let pre = if log { "log10 " } else { "" };
                    format!("{pre}{} .. {} (sparse..dense)", num(lo), num(hi))
                })
                .unwrap_or_else(|| "no values".into());
            format!("{}: {range}{locus}  {cur}", layer_name(l))
        }
    }
}
