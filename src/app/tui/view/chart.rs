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
    marker: Marker,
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
/// nearest xterm-256 or ANSI colour where the terminal has fewer colours). Unreachable and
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
        ColorDepth::Ansi16 => Color::Indexed(colormap::ansi16_nearest(c)),
    }
}

impl Fill for ChartFill<'_> {
    fn sub(&self, x: f64, y: f64, px: usize, py: usize) -> Option<Color> {
        let look = self.look(x, y)?;
        // Half blocks: stable sparse upper halves on alternate rows, unreachable full columns
        // on alternate columns, unstable solid (distinct without colour too).
        let on = match look {
            Look::Unstable => true,
            Look::Stable => px.is_multiple_of(2) && py.is_multiple_of(4),
            Look::Unreachable if self.marker == Marker::HalfBlock => px.is_multiple_of(3),
            Look::Unreachable => (px + py).is_multiple_of(4),
            // Vertical stripes, horizontal stripes, a sparse grid: distinct without colour.
            Look::ReducedOnly => px.is_multiple_of(2),
            Look::FullOnly => py.is_multiple_of(2),
            Look::NoOrbit => px.is_multiple_of(4) && py.is_multiple_of(2),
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

/// The colour of the coexisting-orbits marker.
const COEXIST_COLOR: Color = Color::LightCyan;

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
        marker: th.marker,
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
    // Over a heat map: colours the viridis map never uses.
    let (curve_color, cursor_color) = if spec.is_some() {
        (Color::LightRed, Color::White)
    } else {
        (Color::Yellow, Color::Cyan)
    };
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
            color: Color::Magenta,
            ch: 'o',
        });
    }
    // Full-model layers: where several periodic orbits coexist (hysteresis), dotted.
    let coexist = chart
        .filter(|_| layer.is_full())
        .map(coexisting)
        .unwrap_or_default();
    if !coexist.is_empty() {
        items.push(Item::Dotted {
            pts: coexist,
            color: COEXIST_COLOR,
            ch: 'h',
        });
    }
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
        color: Color::White,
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
    if state.default_axes() {
        for b in &sc.bookmarks {
            if let (Some((cx, cy)), Some(ch)) = (cell_of(b.delta, b.epsilon), b.name.chars().next())
                && let Some(cell) = buf.cell_mut((cx, cy))
            {
                cell.set_char(ch);
                cell.set_style(th.style(Color::LightYellow).patch(th.bold()));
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

fn legend(state: &State, chart: Option<&ChartData>, th: &Theme) -> Vec<Span<'static>> {
    let (unst, stab, unr) = match th.marker {
        Marker::Ascii => ("#", ".", "/"),
        Marker::Braille => ("\u{28ff}", "\u{2801}", "\u{2811}"),
        Marker::HalfBlock => ("\u{2588}", "\u{2580}", "\u{2588} \u{2588}"),
    };
    let (cd, ce) = state.cursor;
    // The cursor names its coordinates (x first), by their last path component.
    let (ax0, ay0) = state.scenario.axes();
    let leaf = |a: crate::app::axes::Axis| a.name().rsplit('.').next().unwrap_or("").to_string();
    let cur = format!("+ {} {}, {} {}", leaf(ax0), num(cd), leaf(ay0), num(ce));
    let sleigh = state.scenario.mode == Mode::Sleigh;
    let overlays = &state.scenario.chart.overlays;
    let spec = LayerSpec::of(state.scenario.chart.layer);
    // Glyphs as drawn, in their colours: the curves are solid lines, the xi_bar = 0 locus is
    // dotted; without colour half blocks draw the curves as `*`.
    let (ax, ay) = state.scenario.axes();
    let curves_defined = crate::app::axes::curves_defined(ax, ay);
    let curves =
        (overlays.contains(&Overlay::Curves) && curves_defined).then_some(match th.marker {
            Marker::Ascii => "*",
            Marker::HalfBlock if !th.color => "*",
            Marker::Braille => "\u{2847}",
            Marker::HalfBlock => "\u{2588}",
        });
    let locus = (sleigh && overlays.contains(&Overlay::XiBarZero)).then_some(match th.marker {
        Marker::Ascii => ("o", " xi_bar=0"),
        Marker::Braille => ("\u{2805}", " xi_bar=0 dotted"),
        Marker::HalfBlock => ("\u{2591}", " xi_bar=0"),
    });
    let (curve_color, cursor_color) = if spec.is_some() {
        (Color::LightRed, Color::White)
    } else {
        (Color::Yellow, Color::Cyan)
    };
    let mut out: Vec<Span<'static>> = Vec::new();
    let mut key = |glyph: &str, color: Color, text: &str| {
        out.push(Span::styled(glyph.to_string(), th.style(color)));
        out.push(Span::raw(format!("{text}  ")));
    };
    match spec {
        None if state.scenario.chart.layer == LayerName::Agreement => {
            let (r, f) = match th.marker {
                Marker::Ascii => ("r", "f"),
                Marker::Braille => ("\u{2847}", "\u{282d}"),
                Marker::HalfBlock => ("\u{2588} \u{2588}", "\u{2580}\u{2580}"),
            };
            key(unst, class_color(th, &Look::Unstable), " both unstable");
            key(stab, class_color(th, &Look::Stable), " both stable");
            key(r, class_color(th, &Look::ReducedOnly), " reduced-only");
            key(f, class_color(th, &Look::FullOnly), " full-only");
            key(unr, class_color(th, &Look::Unreachable), " unreachable");
        }
        None => {
            let full = state.scenario.chart.layer == LayerName::Full;
            key(
                unst,
                class_color(th, &Look::Unstable),
                if full { " full unstable" } else { " unstable" },
            );
            key(
                stab,
                class_color(th, &Look::Stable),
                if full { " full stable" } else { " stable" },
            );
            if sleigh {
                key(unr, class_color(th, &Look::Unreachable), " unreachable");
            }
        }
        Some(sp) => {
            let map = chart.and_then(|c| sp.map_in(c, th.heat_palette()));
            let at = chart
                .and_then(|c| c.nearest(cd, ce))
                .and_then(|p| sp.value(p));
            // The cursor's value first: it is what the user looks for.
            let (text, units) = heatmap::legend(&sp, map.as_ref().map(|m| &m.0), at);
            out.push(Span::raw(format!("{text} ")));
            if !units.is_empty() {
                out.push(Span::raw(format!("{units}  ")));
            }
            let outline = if th.marker == Marker::Ascii {
                "#"
            } else {
                unst
            };
            out.push(Span::raw(format!("{outline} unstable edge  ")));
        }
    }
    if state.scenario.chart.layer.is_full() && chart.is_some_and(|c| !coexisting(c).is_empty()) {
        let g = match th.marker {
            Marker::Ascii => "h",
            Marker::Braille => "\u{2805}",
            Marker::HalfBlock => "\u{2591}",
        };
        out.push(Span::styled(g.to_string(), th.style(COEXIST_COLOR)));
        out.push(Span::raw(" 2+ orbits  "));
    }
    // Refused or failed curves: only the note below, no key for lines that are not drawn.
    if let Some(g) = curves
        && !matches!(state.curves.value, Some(Err(_)))
    {
        out.push(Span::styled(g.to_string(), th.style(curve_color)));
        out.push(Span::raw(" curves  "));
    }
    if let Some((g, text)) = locus {
        out.push(Span::styled(g.to_string(), th.style(Color::Magenta)));
        out.push(Span::raw(format!("{text}  ")));
    }
    out.push(Span::styled(cur, th.style(cursor_color)));
    if overlays.contains(&Overlay::Curves) && !curves_defined {
        // Traced in (delta, epsilon): drawn on those axes and on the gait plane only.
        out.push(Span::raw("  (curves undefined here)"));
    }
    if curves.is_some()
        && let Some(Err(e)) = &state.curves.value
    {
        out.push(Span::raw(format!("  (curves: {e})")));
    }
    out
}
