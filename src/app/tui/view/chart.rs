//! The Stability chart pane: classes (or a layer) over (delta, epsilon), transition curves,
//! the xi_bar = 0 locus (sleigh mode), unreachable points, the cursor crosshair.
//!
//! Without colour, regions differ by shading density: unstable is filled densely, stable gets
//! one dot per cell, unreachable a diagonal hatch; layers use ordered dithering.

use super::Theme;
use super::heatmap::{self, HeatFill, LayerSpec};
use super::plot::{self, Fill, Item, Plot};
use crate::analysis::floquet::Class;
use crate::analysis::full_floquet::Agreement;
use crate::app::colormap::{self, ClassPalette, ClassTheme};
use crate::app::scenario::{LayerName, Mode, Overlay};
use crate::app::tui::engine::ChartData;
use crate::app::tui::fields::{layer_name, num};
use crate::app::tui::layout::inner;
use crate::app::tui::state::{Focus, State};
use crate::app::tui::{ColorDepth, Marker, ThemeName};
use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use ratatui::style::Color;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Paragraph, Widget};

struct ChartFill<'a> {
    chart: &'a ChartData,
    stale: bool,
    layer: LayerName,
    theme: Theme,
}

enum Look {
    Unstable,
    Stable,
    Unreachable,
    /// Agreement layer: only the reduced model is unstable.
    ReducedOnly,
    /// Agreement layer: only the full model is unstable.
    FullOnly,
    /// Full-model layers: no periodic orbit found (or no full-model value).
    NoOrbit,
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
        let verdict = |unstable: bool| {
            if unstable {
                Look::Unstable
            } else {
                Look::Stable
            }
        };
        Some(match self.layer {
            LayerName::Full => match p.full.and_then(|f| f.class) {
                Some(k) => verdict(k.is_unstable()),
                None => Look::NoOrbit,
            },
            LayerName::Agreement => match p.full.and_then(|f| f.agreement) {
                Some(Agreement::BothStable) => Look::Stable,
                Some(Agreement::BothUnstable) => Look::Unstable,
                Some(Agreement::ReducedOnlyUnstable) => Look::ReducedOnly,
                Some(Agreement::FullOnlyUnstable) => Look::FullOnly,
                // No stability verdict where the upright branch capsizes.
                Some(Agreement::Capsizes) | None => Look::NoOrbit,
            },
            _ => verdict(p.class.is_unstable()),
        })
    }

    fn color(&self, look: &Look) -> Color {
        if self.stale {
            return Color::DarkGray;
        }
        class_color(&self.theme, look)
    }
}

/// A class's colour in the theme.
fn class_color(th: &Theme, look: &Look) -> Color {
    if th.theme == ThemeName::OkabeIto {
        return look_color(th, look);
    }
    match look {
        Look::Unstable => Color::Red,
        Look::Stable => Color::Green,
        Look::Unreachable => Color::DarkGray,
        Look::ReducedOnly => Color::LightBlue,
        Look::FullOnly => Color::LightMagenta,
        Look::NoOrbit => Color::Gray,
    }
}

/// The explorer's class palette: the figures' ([`colormap::class_palette`]).
fn classes(_th: &Theme) -> ClassPalette {
    colormap::class_palette(ClassTheme::default())
}

/// The terminal colour of a look, from the class palette at the theme's colour depth (the
/// nearest xterm-256 colour, or a near ANSI colour of its own on 16 colours). Unreachable and
/// unresolved points are the palette's mid grey (the figures' near-white would be the brightest
/// thing on a dark terminal).
fn look_color(th: &Theme, look: &Look) -> Color {
    let p = classes(th);
    let c = match look {
        Look::Unstable => p.unstable_t,
        Look::Stable => p.stable,
        Look::Unreachable => p.unresolved,
        Look::ReducedOnly => p.reduced_only,
        Look::FullOnly => p.full_only,
        Look::NoOrbit => p.no_orbit,
    };
    match th.depth {
        ColorDepth::None => Color::Reset,
        ColorDepth::TrueColor => Color::Rgb(c.r, c.g, c.b),
        ColorDepth::Ansi256 => Color::Indexed(colormap::xterm256(c)),
        // The nearest ANSI colours would merge bluish green and blue (both cyan): near ones,
        // each used once, none a colour of the chart's marks or the roll pane's curves.
        ColorDepth::Ansi16 => match look {
            Look::Unstable => Color::Red,
            Look::Stable => Color::LightBlue,
            Look::Unreachable => Color::DarkGray,
            Look::ReducedOnly => Color::LightMagenta,
            Look::FullOnly => Color::Green,
            Look::NoOrbit => Color::Gray,
        },
    }
}

impl Fill for ChartFill<'_> {
    fn sub(&self, x: f64, y: f64, px: usize, py: usize) -> Option<Color> {
        let look = self.look(x, y)?;
        // Unstable solid, stable sparse dots, unreachable a diagonal hatch; vertical stripes,
        // horizontal stripes and an offset sparse grid for the full model's looks: each its
        // own pattern without colour ([`legend_glyphs`] draws them).
        let on = match look {
            Look::Unstable => true,
            Look::Stable => px.is_multiple_of(2) && py.is_multiple_of(4),
            Look::Unreachable => (px + py).is_multiple_of(4),
            Look::ReducedOnly => px.is_multiple_of(2),
            Look::FullOnly => py.is_multiple_of(2),
            Look::NoOrbit => px % 2 == 1 && py % 2 == 1,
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
            Look::ReducedOnly => 'r',
            Look::FullOnly => 'f',
            Look::NoOrbit => '?',
        };
        Some((ch, self.color(&look)))
    }
}

/// The colours of the chart's marks drawn over its classes or heat map, each its own among
/// everything the chart and the roll pane draw (tests/tui_legend.rs): the transition curves,
/// the xi_bar = 0 locus, the coexisting-orbits marker, the cursor (the terminal's own
/// foreground, in reverse video) and the bookmarks. Over a heat map the curves and the marker
/// take colours its ramp never uses.
#[derive(Debug, Clone, Copy)]
struct Marks {
    curves: Color,
    locus: Color,
    coexist: Color,
    cursor: Color,
    bookmark: Color,
}

fn marks(heat: bool) -> Marks {
    Marks {
        curves: if heat { Color::LightRed } else { Color::Yellow },
        locus: Color::Magenta,
        coexist: if heat { Color::Red } else { Color::LightCyan },
        cursor: Color::Reset,
        bookmark: Color::LightYellow,
    }
}

/// The glyph of each meaning in the legend, by marker (and, for lines in half blocks, by
/// colour): what the chart draws for it, each distinct from the others without colour.
struct Glyphs {
    unstable: &'static str,
    stable: &'static str,
    unreachable: &'static str,
    reduced_only: &'static str,
    full_only: &'static str,
    no_orbit: &'static str,
    edge: &'static str,
    curves: &'static str,
    locus: &'static str,
    coexist: &'static str,
}

fn legend_glyphs(th: &Theme) -> Glyphs {
    match th.marker {
        Marker::Ascii => Glyphs {
            unstable: "#",
            stable: ".",
            unreachable: "/",
            reduced_only: "r",
            full_only: "f",
            no_orbit: "?",
            edge: "#",
            curves: "*",
            locus: "o",
            coexist: "h",
        },
        Marker::Braille => Glyphs {
            unstable: "\u{28ff}",
            stable: "\u{2801}",
            unreachable: "\u{2811}",
            reduced_only: "\u{2847}",
            full_only: "\u{282d}",
            no_orbit: "\u{2890}",
            // An outline (the edge is drawn as one), never a cell of the dithered ramp.
            edge: "\u{284f}\u{28b9}",
            curves: "\u{2824}\u{2824}",
            locus: "\u{2802}\u{2802}",
            coexist: COEXIST_GLYPH,
        },
        Marker::HalfBlock => Glyphs {
            unstable: "\u{2588}",
            stable: "\u{2580}",
            unreachable: "\u{2580}  \u{2584}",
            reduced_only: "\u{2588} \u{2588}",
            full_only: "\u{2580}\u{2580}",
            no_orbit: "\u{2584} \u{2584}",
            edge: "\u{259b}\u{259c}",
            curves: if th.color { "\u{2588}" } else { "*" },
            locus: "\u{2591}",
            coexist: COEXIST_GLYPH,
        },
    }
}

/// The coexisting-orbits marker of braille and half-block charts (ASCII: `h`).
const COEXIST_GLYPH: &str = "\u{2218}";

/// The chart points with more than one periodic orbit of the full model
/// ([`crate::app::tui::engine::orbit_count`]).
pub fn coexisting(c: &ChartData) -> Vec<(f64, f64)> {
    c.points
        .iter()
        .filter(|p| {
            p.full
                .is_some_and(|f| crate::app::tui::engine::orbit_count(&f) > 1)
        })
        .map(|p| (p.delta, p.epsilon))
        .collect()
}

/// The unit of an axis as the Parameters pane writes it (ASCII: `kg m2/s`), "" when
/// nondimensional.
pub fn axis_unit(a: crate::app::axes::Axis) -> String {
    use crate::app::axes::Axis;
    match a {
        Axis::Amplitude => "N m".into(),
        Axis::Omega => "rad/s".into(),
        Axis::Field(f) => f.unit.replace('²', "2").replace('³', "3"),
        _ => String::new(),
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
    let (ax, ay) = sc.axes();
    let mut title = format!(" Stability: {ay} vs {ax} [{}] ", layer_name(layer));
    if stale {
        title.push_str(&format!("({}) ", super::chart_status(state)));
    }
    th.block(title, state.focus == Focus::Chart)
        .render(area, buf);
    let r = inner(area);
    if r.width < 12 || r.height < 4 {
        return;
    }
    let spec = LayerSpec::of(layer);
    let chart = state.chart.ok();
    let heat = spec
        .zip(chart)
        .and_then(|(sp, c)| sp.map_in(c, th.heat_palette()).map(|m| (sp, c, m)));
    // A heat map takes a colour bar at the right when the pane is wide enough.
    let bar_w = if spec.is_some() && r.width >= 40 {
        heatmap::BAR_WIDTH
    } else {
        0
    };
    // The legend: one line, or two when it does not fit on one and the pane is tall enough;
    // entries are never cut (the ones that do not fit give way to a `more` marker).
    let legend_lines = legend_layout(
        legend(state, chart, th),
        r.width as usize,
        if r.height >= 14 { 2 } else { 1 },
        th.marker == Marker::Ascii,
    );
    let lh = legend_lines.len().max(1) as u16;
    let plot_r = Rect::new(r.x, r.y, r.width - bar_w, r.height - lh);
    let legend_r = Rect::new(r.x, r.y + r.height - lh, r.width, lh);
    let [x0, x1] = sc.axis_window(0);
    let [y0, y1] = sc.axis_window(1);
    let (x, y) = ((x0, x1), (y0, y1));
    let pr = crate::app::tui::layout::plot_area(plot_r);
    let step = |(w, h): (usize, usize)| {
        (
            (x.1 - x.0) / (w.max(2) - 1) as f64,
            (y.1 - y.0) / (h.max(2) - 1) as f64,
        )
    };
    let class_fill = chart.filter(|_| spec.is_none()).map(|c| ChartFill {
        chart: c,
        stale: stale && th.color,
        layer,
        theme: *th,
    });
    let heat_fill = heat.as_ref().map(|(sp, c, (m, _))| HeatFill {
        chart: c,
        spec: *sp,
        map: *m,
        theme: *th,
        sub_step: step(plot::resolution(th.marker, pr)),
        cell_step: step((pr.width as usize, pr.height as usize)),
        stale: stale && th.color,
    });
    let mut items: Vec<Item> = Vec::new();
    if let Some(f) = &class_fill {
        items.push(Item::Fill(f));
    }
    if let Some(f) = &heat_fill {
        items.push(Item::Fill(f));
        items.push(Item::Background(f));
    }
    let mk = marks(spec.is_some());
    let (curve_color, cursor_color) = (mk.curves, mk.cursor);
    if sc.chart.overlays.contains(&Overlay::Curves)
        && let Some(curves) = state.curves.ok()
    {
        let mut keys: Vec<(u32, bool)> = curves.iter().map(|c| (c.n, c.hi)).collect();
        keys.sort_unstable();
        keys.dedup();
        for (n, hi) in keys {
            // In the order they were traced (by epsilon), at their place on the axes.
            let mut pts: Vec<(f64, (f64, f64))> = curves
                .iter()
                .filter(|c| c.n == n && c.hi == hi)
                .map(|c| (c.epsilon, c.at))
                .collect();
            pts.sort_by(|a, b| a.0.total_cmp(&b.0));
            items.push(Item::Line {
                pts: pts.into_iter().map(|(_, at)| at).collect(),
                color: curve_color,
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
            color: mk.locus,
            ch: 'o',
        });
    }
    // Full-model layers: where several periodic orbits coexist (hysteresis), a marker in
    // their cells (drawn after the plot).
    let coexist = chart
        .filter(|_| layer.is_full())
        .map(coexisting)
        .unwrap_or_default();
    // Crosshair: short arms around the cursor.
    let (cd, ce) = state.cursor;
    let (cw, ch) = (
        (x.1 - x.0) / pr.width.max(1) as f64,
        (y.1 - y.0) / pr.height.max(1) as f64,
    );
    items.push(Item::Line {
        pts: vec![(cd - 3.0 * cw, ce), (cd + 3.0 * cw, ce)],
        color: cursor_color,
        ch: '-',
    });
    items.push(Item::Line {
        pts: vec![(cd, ce - 1.5 * ch), (cd, ce + 1.5 * ch)],
        color: cursor_color,
        ch: '|',
    });
    items.push(Item::Points {
        pts: vec![(cd, ce)],
        color: cursor_color,
        ch: '+',
    });
    let (x_title, y_title) = (
        plot::axis_title(ax.name(), &axis_unit(ax)),
        plot::axis_title(ay.name(), &axis_unit(ay)),
    );
    let p = Plot {
        x,
        y,
        x_label: &x_title,
        y_label: &y_title,
        items,
        axes: true,
    };
    plot::draw(buf, plot_r, &p, th);
    // The cursor's cell in reverse video, and the bookmarks as their letters.
    let cell_of = |px: f64, py: f64| -> Option<(u16, u16)> {
        let (rw, rh) = plot::resolution(th.marker, pr);
        if !(x.0..=x.1).contains(&px) || !(y.0..=y.1).contains(&py) || pr.width == 0 {
            return None;
        }
        let sx = ((px - x.0) / (x.1 - x.0) * (rw.max(2) - 1) as f64).round();
        let sy = ((y.1 - py) / (y.1 - y.0) * (rh.max(2) - 1) as f64).round();
        let cx = (sx as usize * pr.width as usize / rw.max(1)).min(pr.width as usize - 1);
        let cy = (sy as usize * pr.height as usize / rh.max(1)).min(pr.height as usize - 1);
        Some((pr.x + cx as u16, pr.y + cy as u16))
    };
    let coexist_glyph = if th.marker == Marker::Ascii {
        "h"
    } else {
        COEXIST_GLYPH
    };
    // (Not over the cursor's crosshair: its arms reach 3 columns and 1.5 rows.)
    let cursor_cell = cell_of(cd, ce);
    let on_cursor = |cx: u16, cy: u16| {
        cursor_cell.is_some_and(|(x, y)| {
            (cy == y && cx.abs_diff(x) <= 3) || (cx == x && cy.abs_diff(y) <= 2)
        })
    };
    for &(px, py) in &coexist {
        if let Some((cx, cy)) = cell_of(px, py)
            && !on_cursor(cx, cy)
            && let Some(cell) = buf.cell_mut((cx, cy))
        {
            cell.set_symbol(coexist_glyph);
            cell.set_fg(th.fg(mk.coexist));
        }
    }
    // Bookmarks as `'` and their letter (the key that jumps there), so that a letter never
    // reads as one of the chart's own one-letter marks; over a heat map on a dark cell.
    if state.default_axes() {
        for b in &sc.bookmarks {
            let Some(((cx, cy), ch)) = cell_of(b.delta, b.epsilon).zip(b.name.chars().next())
            else {
                continue;
            };
            let mut style = th.style(mk.bookmark).patch(th.bold());
            if spec.is_some() && th.color {
                style = style.bg(Color::Black);
            }
            for (x, c) in [
                (cx.checked_sub(1).filter(|&x| x >= pr.x), '\''),
                (Some(cx), ch),
            ] {
                if let Some(cell) = x.and_then(|x| buf.cell_mut((x, cy))) {
                    cell.set_char(c);
                    cell.set_style(style);
                }
            }
        }
    }
    if let Some((cx, cy)) = cell_of(cd, ce)
        && let Some(cell) = buf.cell_mut((cx, cy))
    {
        cell.modifier.insert(ratatui::style::Modifier::REVERSED);
    }
    if let Some((_, _, (m, sat))) = &heat
        && bar_w > 0
    {
        let bar = Rect::new(plot_r.x + plot_r.width, pr.y, bar_w, pr.height);
        heatmap::draw_bar(buf, bar, m, *sat, th);
    }
    if chart.is_none() {
        let msg = match &state.chart.value {
            Some(Err(e)) => format!("chart failed: {e}"),
            _ => format!("computing chart... {}", super::chart_status(state)),
        };
        plot::message(buf, plot_r, &msg);
    }
    let lines: Vec<Line> = legend_lines.into_iter().map(Line::from).collect();
    Paragraph::new(lines).render(legend_r, buf);
}

fn spans_width(sp: &[Span]) -> usize {
    sp.iter().map(|s| s.content.chars().count()).sum()
}

/// Lay the legend's spans out in at most `max_lines` lines of `width`: first shortened
/// (the locus glyph itself shows the dots, then single spaces, then `edge` goes); then, on
/// two lines, wrapped between entries; what still does not fit is dropped entry by entry
/// before the cursor (the last entry, always kept) with a `more` marker in its place.
/// Entries (a glyph and its text) end with two spaces; no entry is ever cut.
fn legend_layout(
    mut spans: Vec<Span<'static>>,
    width: usize,
    max_lines: usize,
    ascii: bool,
) -> Vec<Vec<Span<'static>>> {
    if spans_width(&spans) <= width {
        return vec![spans];
    }
    // Entries: runs of spans up to one ending with the separator.
    let entries = |spans: &[Span<'static>], sep: &str| {
        let mut out: Vec<Vec<Span<'static>>> = vec![Vec::new()];
        for sp in spans {
            out.last_mut().expect("one entry").push(sp.clone());
            if sp.content.ends_with(sep) {
                out.push(Vec::new());
            }
        }
        out.retain(|e| !e.is_empty());
        out
    };
    let shorten = |spans: &mut Vec<Span<'static>>, from: &str, to: &str| {
        for sp in spans.iter_mut() {
            sp.content = sp.content.replace(from, to).into();
        }
    };
    shorten(&mut spans, " dotted", "");
    if spans_width(&spans) <= width {
        return vec![spans];
    }
    let spaced = spans.clone();
    for (from, to) in [("  ", " "), (" edge", "")] {
        shorten(&mut spans, from, to);
        if spans_width(&spans) <= width {
            return vec![spans];
        }
    }
    if max_lines >= 2 {
        // Wrap between entries (with their double spaces).
        let mut lines: Vec<Vec<Span<'static>>> = vec![Vec::new()];
        for e in entries(&spaced, "  ") {
            let cur = lines.last().expect("a line");
            if !cur.is_empty() && spans_width(cur) + spans_width(&e) > width + 2 {
                lines.push(Vec::new());
            }
            lines.last_mut().expect("a line").extend(e);
        }
        if lines.len() <= max_lines && lines.iter().all(|l| spans_width(l) <= width + 2) {
            return lines;
        }
    }
    // One line: drop whole entries before the cursor, marking that there is more.
    let mut es = entries(&spans, " ");
    let cursor = es.pop().unwrap_or_default();
    let more = Span::raw(if ascii { "...more " } else { "\u{2026}more " });
    loop {
        let mut line: Vec<Span<'static>> = es.iter().flatten().cloned().collect();
        line.push(more.clone());
        line.extend(cursor.iter().cloned());
        if spans_width(&line) <= width || es.is_empty() {
            return vec![line];
        }
        es.pop();
    }
}

/// One meaning the chart draws, as its legend names it: the glyph, its colour (Reset where
/// the glyph takes the terminal's own or a contrasting colour) and the words.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LegendEntry {
    /// The glyph as drawn.
    pub glyph: String,
    /// Its colour.
    pub color: Color,
    /// What it means.
    pub text: String,
}

/// The chart's legend keys (every meaning it draws now, in legend order) and the text that
/// goes with them: a heat map's value and units before the keys, a note after them.
fn legend_parts(
    state: &State,
    chart: Option<&ChartData>,
    th: &Theme,
) -> (Vec<String>, Vec<LegendEntry>, Vec<String>) {
    let g = legend_glyphs(th);
    let (cd, ce) = state.cursor;
    // The cursor names its coordinates (x first), by their last path component.
    let (ax, ay) = state.scenario.axes();
    let leaf = |a: crate::app::axes::Axis| a.name().rsplit('.').next().unwrap_or("").to_string();
    let cur = format!(" {} {}, {} {}", leaf(ax), num(cd), leaf(ay), num(ce));
    let sleigh = state.scenario.mode == Mode::Sleigh;
    let overlays = &state.scenario.chart.overlays;
    let layer = state.scenario.chart.layer;
    let spec = LayerSpec::of(layer);
    let mk = marks(spec.is_some());
    let curves_defined = crate::app::axes::curves_defined(ax, ay);
    let mut head = Vec::new();
    let mut keys: Vec<LegendEntry> = Vec::new();
    let mut key = |glyph: &str, color: Color, text: &str| {
        keys.push(LegendEntry {
            glyph: glyph.to_string(),
            color: th.fg(color),
            text: text.to_string(),
        })
    };
    let class = |look: Look| class_color(th, &look);
    match spec {
        None if layer == LayerName::Agreement => {
            key(g.unstable, class(Look::Unstable), "both unstable");
            key(g.stable, class(Look::Stable), "both stable");
            key(g.reduced_only, class(Look::ReducedOnly), "reduced-only");
            key(g.full_only, class(Look::FullOnly), "full-only");
            key(g.no_orbit, class(Look::NoOrbit), "no orbit");
            key(g.unreachable, class(Look::Unreachable), "unreachable");
        }
        None => {
            let full = layer == LayerName::Full;
            let (u, st) = if full {
                ("full unstable", "full stable")
            } else {
                ("unstable", "stable")
            };
            key(g.unstable, class(Look::Unstable), u);
            key(g.stable, class(Look::Stable), st);
            if full {
                key(g.no_orbit, class(Look::NoOrbit), "no orbit");
            }
            if sleigh {
                key(g.unreachable, class(Look::Unreachable), "unreachable");
            }
        }
        Some(sp) => {
            let map = chart.and_then(|c| sp.map_in(c, th.heat_palette()));
            let at = chart
                .and_then(|c| c.nearest(cd, ce))
                .and_then(|p| sp.value(p));
            // The value at the cursor's grid point first: it is what the user looks for.
            let (text, units) = heatmap::legend(&sp, map.as_ref().map(|m| &m.0), at);
            head.push(text);
            if !units.is_empty() {
                head.push(units);
            }
            // The edge takes black or white, whichever reads on its cell.
            key(g.edge, Color::Reset, "unstable edge");
            if sleigh
                && chart.is_some_and(|c| c.points.iter().any(|p| p.class == Class::Unreachable))
            {
                key(g.unreachable, Color::DarkGray, "unreachable");
            }
        }
    }
    if layer.is_full() && chart.is_some_and(|c| !coexisting(c).is_empty()) {
        key(g.coexist, mk.coexist, "2+ orbits");
    }
    // Refused or failed curves: only the note below, no key for lines that are not drawn.
    let curves_refused = matches!(&state.curves.value, Some(Err(_)));
    if overlays.contains(&Overlay::Curves) && curves_defined && !curves_refused {
        key(g.curves, mk.curves, "curves");
    }
    if sleigh && overlays.contains(&Overlay::XiBarZero) {
        key(g.locus, mk.locus, "xi_bar=0 dotted");
    }
    key("+", mk.cursor, &cur[1..]);
    let mut tail = Vec::new();
    if overlays.contains(&Overlay::Curves) && !curves_defined {
        // Traced in (delta, epsilon): drawn on those axes and on the gait plane only.
        tail.push("(curves undefined here)".to_string());
    }
    if overlays.contains(&Overlay::Curves)
        && curves_defined
        && let Some(Err(e)) = &state.curves.value
    {
        // Refused (e.g. over a served session's budget): said, not keyed.
        tail.push(format!("(curves: {e})"));
    }
    (head, keys, tail)
}

/// The chart's legend keys: every meaning it draws now, with its glyph and colour.
pub fn legend_keys(state: &State, th: &Theme) -> Vec<LegendEntry> {
    legend_parts(state, state.chart.ok(), th).1
}

fn legend(state: &State, chart: Option<&ChartData>, th: &Theme) -> Vec<Span<'static>> {
    let (head, keys, tail) = legend_parts(state, chart, th);
    let mut out: Vec<Span<'static>> = Vec::new();
    if let Some((text, rest)) = head.split_first() {
        out.push(Span::raw(format!("{text} ")));
        out.extend(rest.iter().map(|u| Span::raw(format!("{u}  "))));
    }
    let n = keys.len();
    for (i, k) in keys.into_iter().enumerate() {
        let style = if k.color == Color::Reset {
            ratatui::style::Style::default()
        } else {
            th.style(k.color)
        };
        if i + 1 == n {
            // The cursor: glyph and coordinates as one entry.
            out.push(Span::styled(format!("{} {}", k.glyph, k.text), style));
        } else {
            out.push(Span::styled(k.glyph, style));
            out.push(Span::raw(format!(" {}  ", k.text)));
        }
    }
    out.extend(tail.into_iter().map(|t| Span::raw(format!("  {t}"))));
    out
}
