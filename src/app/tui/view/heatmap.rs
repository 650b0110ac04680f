//! Heat maps of the continuous chart layers (max |lambda|, xi_bar, the forcing coefficient of
//! Fig. 7, the response amplitude of Fig. 9) and their colour bar.
//!
//! With colour, each cell's background takes the layer's colour ([`crate::app::colormap`],
//! viridis; 24-bit, 256 or 16 colours as the terminal allows); unstable regions are outlined and
//! lightly hatched in black or white (whichever reads on the cell) so the stability classes stay
//! readable; unreachable points keep the grey hatch. Without colour the layer is an ordered-dither
//! density ramp (braille / half blocks) or the ASCII ramp [`TEXT_RAMP`], unstable regions outlined.
//! The bar draws the same colours or the same ramp, with ticks, units, scale and saturation marks.

use super::Theme;
use super::plot::{Background, Fill};
use crate::analysis::chart::ChartPoint;
use crate::analysis::floquet::Class;
use crate::app::colormap::{self, ColorMap, Palette, Position, Saturation, Scale};
use crate::app::scenario::LayerName;
use crate::app::tui::Marker;
use crate::app::tui::engine::ChartData;
use crate::app::tui::fields::layer_name;
use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use ratatui::style::{Color, Style};

/// What a continuous layer shows: its value at a point, the scale and the units.
#[derive(Debug, Clone, Copy)]
pub struct LayerSpec {
    /// The layer.
    pub layer: LayerName,
    /// Log10 for quantities spanning decades.
    pub scale: Scale,
    /// Units or formula shown with the bar.
    pub units: &'static str,
}

impl LayerSpec {
    /// The continuous layers; None for the stability classes.
    pub fn of(layer: LayerName) -> Option<Self> {
        let (scale, units) = match layer {
            LayerName::Stability | LayerName::Full | LayerName::Agreement => return None,
            LayerName::Roll => (Scale::Linear, "settled max |psi| deg"),
            LayerName::MaxAbs => (Scale::Log10, "max |lambda|"),
            LayerName::XiBar => (Scale::Linear, "mean damping"),
            LayerName::Forcing => (Scale::Log10, "|C1/(4 delta-1)|"),
            LayerName::Amplitude => (Scale::Log10, "max |psi| rad"),
        };
        Some(Self {
            layer,
            scale,
            units,
        })
    }

    /// The layer's value at a point (None where undefined; never NaN).
    pub fn value(&self, p: &ChartPoint) -> Option<f64> {
        self.layer.value_at(p)
    }

    /// The colour map over a chart: its values between the 1% and 99% quantiles, linear or log
    /// (a divergence saturates instead of flattening the map); and how many values saturate.
    pub fn map(&self, c: &ChartData) -> Option<(ColorMap, Saturation)> {
        self.map_in(c, Palette::Viridis)
    }

    /// [`LayerSpec::map`] in another palette.
    pub fn map_in(&self, c: &ChartData, palette: Palette) -> Option<(ColorMap, Saturation)> {
        // The 1 % .. 99 % quantiles on every scale: a few extreme points (xi_bar near a
        // resonance) saturate, marked on the bar, instead of flattening the map.
        let q = 0.01;
        let values = || c.points.iter().filter_map(|p| self.value(p));
        let m = ColorMap::from_values(values(), self.scale, palette, q)?;
        let sat = m.saturation(values());
        Some((m, sat))
    }
}

/// The heat-map fill of a chart (and its cell backgrounds).
pub struct HeatFill<'a> {
    /// The chart.
    pub chart: &'a ChartData,
    /// The layer.
    pub spec: LayerSpec,
    /// Its colour map.
    pub map: ColorMap,
    /// Colours and marker.
    pub theme: Theme,
    /// Plot-coordinate size of a subpixel (dx, dy), for the outline of unstable regions.
    pub sub_step: (f64, f64),
    /// Plot-coordinate size of an ASCII cell.
    pub cell_step: (f64, f64),
    /// Drawn dimmed (a newer chart is computing).
    pub stale: bool,
}

enum Look {
    Unreachable,
    Undefined,
    Value { t: f64, unstable: bool },
}

impl HeatFill<'_> {
    fn point(&self, x: f64, y: f64) -> Option<&ChartPoint> {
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
        c.nearest(x, y)
    }

    fn look(&self, x: f64, y: f64) -> Option<Look> {
        let p = self.point(x, y)?;
        if p.class == Class::Unreachable {
            return Some(Look::Unreachable);
        }
        let Some(v) = self.spec.value(p) else {
            return Some(Look::Undefined);
        };
        let t = self.map.position(v).map(Position::t)?;
        Some(Look::Value {
            t,
            unstable: p.class.is_unstable(),
        })
    }

    /// On the edge of an unstable region: unstable here, not unstable one step away.
    fn edge(&self, x: f64, y: f64, (dx, dy): (f64, f64)) -> bool {
        let unstable = |x: f64, y: f64| self.point(x, y).map(|p| p.class.is_unstable());
        unstable(x, y) == Some(true)
            && [(dx, 0.0), (-dx, 0.0), (0.0, dy), (0.0, -dy)]
                .iter()
                .any(|(a, b)| unstable(x + a, y + b) == Some(false))
    }

    /// The colour of a glyph drawn over the cell colour at `t`: black or white, whichever
    /// contrasts (the terminal default without colour).
    fn ink(&self, t: f64) -> Color {
        // The cell's colour as the terminal shows it: on 16 colours, the ramp's ANSI colour.
        let cell = match self.theme.depth {
            crate::app::tui::ColorDepth::Ansi16 => {
                colormap::xterm16(colormap::ansi16_by_lightness(t))
            }
            _ => self.map.rgb_at(t),
        };
        if !self.theme.color {
            Color::Reset
        } else if cell.luminance() > 0.45 {
            Color::Black
        } else {
            Color::White
        }
    }
}

impl Fill for HeatFill<'_> {
    fn sub(&self, x: f64, y: f64, px: usize, py: usize) -> Option<Color> {
        match self.look(x, y)? {
            Look::Unreachable => (px + py).is_multiple_of(4).then_some(if self.theme.color {
                Color::DarkGray
            } else {
                Color::Reset
            }),
            Look::Undefined => None,
            Look::Value { t, unstable } => {
                let edge = unstable && self.edge(x, y, self.sub_step);
                if self.theme.color {
                    // The cell colour is the background; glyphs mark the unstable regions.
                    let hatch = unstable && (px + 2 * py).is_multiple_of(8);
                    (edge || hatch).then(|| self.ink(t))
                } else {
                    (edge || colormap::dither(t, px, py)).then_some(Color::Reset)
                }
            }
        }
    }

    fn cell(&self, x: f64, y: f64, cx: usize, cy: usize) -> Option<(char, Color)> {
        match self.look(x, y)? {
            Look::Unreachable => Some(('/', self.ink(0.0))),
            Look::Undefined => None,
            Look::Value { t, unstable } => {
                let edge = unstable && self.edge(x, y, self.cell_step);
                if self.theme.color {
                    let hatch = unstable && (cx + cy).is_multiple_of(3);
                    (edge || hatch).then(|| (if edge { '#' } else { ':' }, self.ink(t)))
                } else if edge {
                    Some(('#', Color::Reset))
                } else {
                    Some((text_level(t), Color::Reset))
                }
            }
        }
    }
}

impl Background for HeatFill<'_> {
    fn bg(&self, x: f64, y: f64) -> Option<Color> {
        if !self.theme.color {
            return None;
        }
        match self.look(x, y)? {
            Look::Value { .. } if self.stale => Some(Color::DarkGray),
            Look::Value { t, .. } => Some(self.heat(t)),
            _ => None,
        }
    }
}

impl HeatFill<'_> {
    fn heat(&self, t: f64) -> Color {
        self.theme.heat(&self.map, t)
    }
}

/// The density ramp of ASCII heat maps, from empty to full: none of its characters is one
/// the chart draws for another meaning (`#` edge, `/` unreachable, `*` curves, `o` locus,
/// `h` orbits, `+ - |` cursor, `'` bookmarks).
pub const TEXT_RAMP: &str = " .,:;=%&$@";

/// The character of the [`TEXT_RAMP`] for `t` in [0, 1].
pub fn text_level(t: f64) -> char {
    let n = TEXT_RAMP.len() - 1;
    let i = (t.clamp(0.0, 1.0) * n as f64).round() as usize;
    TEXT_RAMP.as_bytes()[i.min(n)] as char
}

/// Every glyph the monochrome ramp draws with a marker (map cells and colour bar alike).
pub fn ramp_glyphs(marker: Marker) -> std::collections::BTreeSet<char> {
    (0..=64)
        .flat_map(|k| {
            let t = k as f64 / 64.0;
            (0..4).flat_map(move |cx| (0..4).map(move |cy| ramp_glyph(marker, t, cx, cy)))
        })
        .collect()
}

/// Columns the colour bar takes at the right of the plot.
pub const BAR_WIDTH: u16 = 9;

/// A glyph of the monochrome ramp for `t` at cell (cx, cy): braille dots or half blocks
/// dithered like the map, or the ASCII ramp.
fn ramp_glyph(marker: Marker, t: f64, cx: usize, cy: usize) -> char {
    match marker {
        Marker::Ascii => text_level(t),
        Marker::HalfBlock => {
            let up = colormap::dither(t, cx, 2 * cy);
            let down = colormap::dither(t, cx, 2 * cy + 1);
            match (up, down) {
                (false, false) => ' ',
                (true, false) => '\u{2580}',
                (false, true) => '\u{2584}',
                (true, true) => '\u{2588}',
            }
        }
        Marker::Braille => {
            // Braille dot bits: column 0 rows 0..3 = 0x01 0x02 0x04 0x40, column 1 = 0x08 0x10
            // 0x20 0x80.
            const BITS: [[u32; 2]; 4] = [[0x01, 0x08], [0x02, 0x10], [0x04, 0x20], [0x40, 0x80]];
            let mut b = 0;
            for (dy, row) in BITS.iter().enumerate() {
                for (dx, bit) in row.iter().enumerate() {
                    if colormap::dither(t, 2 * cx + dx, 4 * cy + dy) {
                        b |= bit;
                    }
                }
            }
            char::from_u32(0x2800 + b).unwrap_or(' ')
        }
    }
}

fn put(buf: &mut Buffer, x: u16, y: u16, s: &str, style: Style) {
    for (i, ch) in s.chars().enumerate() {
        if let Some(cell) = buf.cell_mut((x + i as u16, y)) {
            cell.set_char(ch).set_style(style);
        }
    }
}

/// Draw the colour bar in `r` (BAR_WIDTH columns; rows aligned with the plot rows): a
/// saturation mark row at each end (`^` / `v` when values lie beyond the range), the bar
/// (colours, or the monochrome ramp), and tick labels.
pub fn draw_bar(buf: &mut Buffer, r: Rect, map: &ColorMap, sat: Saturation, th: &Theme) {
    if r.height < 4 || r.width < BAR_WIDTH {
        return;
    }
    let x = r.x + 1;
    let n = r.height - 2;
    let (up, down) = match th.marker {
        Marker::Ascii => ("^", "v"),
        _ => ("\u{25b2}", "\u{25bc}"),
    };
    let label = th.style(Color::Gray);
    if sat.above > 0 {
        put(buf, x, r.y, up, th.style(th.heat(map, 1.0)));
        put(buf, x + 1, r.y, up, th.style(th.heat(map, 1.0)));
        put(buf, x + 3, r.y, "sat", label);
    }
    if sat.below > 0 {
        let yb = r.y + r.height - 1;
        put(buf, x, yb, down, th.style(th.heat(map, 0.0)));
        put(buf, x + 1, yb, down, th.style(th.heat(map, 0.0)));
        put(buf, x + 3, yb, "sat", label);
    }
    for k in 0..n {
        let t = 1.0 - (k as f64 + 0.5) / n as f64;
        let y = r.y + 1 + k;
        for dx in 0..2u16 {
            if th.color {
                put(buf, x + dx, y, " ", Style::default().bg(th.heat(map, t)));
            } else {
                let g = ramp_glyph(th.marker, t, dx as usize, k as usize);
                put(buf, x + dx, y, &g.to_string(), Style::default());
            }
        }
    }
    // Ticks from the low end (bottom row) up, each at least two rows above the previous one.
    let mut last: Option<u16> = None;
    for tick in map.ticks((n as usize / 2).max(2)) {
        let row = ((1.0 - tick.t) * (n as f64 - 1.0)).round() as u16;
        if last.is_some_and(|l| row + 2 > l) {
            continue;
        }
        last = Some(row);
        let s: String = tick.label.chars().take((BAR_WIDTH - 4) as usize).collect();
        put(buf, x + 3, r.y + 1 + row, &s, label);
    }
}

/// The legend of a heat-map layer: the layer's value at the cursor (the nearest grid point)
/// and, separately (dropped first when the line is too narrow), units and scale in brackets.
pub fn legend(
    spec: &LayerSpec,
    map: Option<&ColorMap>,
    at_cursor: Option<f64>,
) -> (String, String) {
    let scale = match spec.scale {
        Scale::Log10 => "log",
        Scale::Linear => "lin",
    };
    let name = layer_name(spec.layer);
    if map.is_none() {
        return (format!("{name}: no values here"), String::new());
    }
    let v = at_cursor
        .map(crate::app::tui::fields::num)
        .unwrap_or_else(|| "undefined".into());
    (
        format!("{name} = {v} (grid pt)"),
        format!("[{}, {scale}]", spec.units),
    )
}
