//! The Roll trajectory pane: psi(tau) for the homogeneous, forced and nonlinear models
//! (toggles 1/2/3), the phase portrait (psi, psi') (`v`), and in sleigh mode the (u, thetadot)
//! figure-8 of the limit cycle (`8`).

use super::Theme;
use super::plot::{self, Item, Plot};
use crate::analysis::response::Trajectory;
use crate::app::scenario::{Mode, TrajectoryModel};
use crate::app::tui::Marker;
use crate::app::tui::layout::inner;
use crate::app::tui::state::{State, TrajView};
use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use ratatui::style::Color;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Paragraph, Widget};

struct Series<'a> {
    name: &'static str,
    short: &'static str,
    key: char,
    ch: char,
    /// Legend glyph of the pattern drawn without colour.
    pattern: char,
    color: Color,
    traj: Option<&'a Trajectory>,
}

const SOLID: char = '\u{2500}';

/// The curves' colours: each its own among everything the chart and this pane draw
/// (tests/tui_legend.rs); without colour, letters (`H F N`, `L` for the limit cycle) or line
/// patterns tell them apart.
const HOMOGENEOUS: Color = Color::Cyan;
const FORCED: Color = Color::LightGreen;
const NONLINEAR: Color = Color::White;
const HARMONIC_BALANCE: Color = Color::Blue;
const DOTTED: char = '\u{2504}';
const DASHED: char = '\u{254c}';

/// At most `n` evenly strided samples (keeps every plotted frame cheap).
fn decimate(pts: Vec<(f64, f64)>, n: usize) -> Vec<(f64, f64)> {
    if pts.len() <= n || n < 2 {
        return pts;
    }
    let stride = pts.len().div_ceil(n);
    let last = *pts.last().expect("non-empty");
    let mut out: Vec<(f64, f64)> = pts.into_iter().step_by(stride).collect();
    if out.last() != Some(&last) {
        out.push(last);
    }
    out
}

/// A time series drawn in `columns` columns over `x`: per column the samples' minimum and
/// maximum, in time order, so an oscillation faster than the columns shows as its envelope
/// (a band from its low to its high) instead of aliasing into a few samples' bars.
fn envelope(pts: &[(f64, f64)], (x0, x1): (f64, f64), columns: usize) -> Vec<(f64, f64)> {
    if columns < 2
        || pts.len() <= 2 * columns
        || x1.partial_cmp(&x0) != Some(std::cmp::Ordering::Greater)
    {
        return pts.to_vec();
    }
    let col = |x: f64| (((x - x0) / (x1 - x0)) * (columns - 1) as f64).round() as i64;
    let mut out: Vec<(f64, f64)> = Vec::with_capacity(4 * columns);
    let mut k = 0;
    while k < pts.len() {
        let c = col(pts[k].0);
        let mut end = k;
        let (mut lo, mut hi) = (k, k);
        while end < pts.len() && col(pts[end].0) == c {
            if pts[end].1 < pts[lo].1 {
                lo = end;
            }
            if pts[end].1 > pts[hi].1 {
                hi = end;
            }
            end += 1;
        }
        // Enter and leave the column where the series does, touching its extremes between.
        let mut idx = vec![k, lo.min(hi), lo.max(hi), end - 1];
        idx.dedup();
        out.extend(idx.into_iter().map(|i| pts[i]));
        k = end;
    }
    out
}

fn bounds(pts: &[(f64, f64)], axis: usize, symmetric: bool) -> (f64, f64) {
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for p in pts {
        let v = if axis == 0 { p.0 } else { p.1 };
        if v.is_finite() {
            lo = lo.min(v);
            hi = hi.max(v);
        }
    }
    if lo > hi {
        return (-1.0, 1.0);
    }
    // Ends and span stay finite (a plot needs both) however large the samples: values beyond
    // f64::MAX / 4 in size are drawn at the edge.
    const LIMIT: f64 = f64::MAX / 4.0;
    let (lo, hi) = (lo.max(-LIMIT), hi.min(LIMIT));
    if symmetric {
        let m = (lo.abs().max(hi.abs()).max(1e-9) * 1.05).min(LIMIT);
        return (-m, m);
    }
    let pad = ((hi - lo) * 0.05).max(1e-9);
    (lo - pad, hi + pad)
}

/// The three models' curves, with the trajectories computed so far.
fn all_series(state: &State) -> Vec<Series<'_>> {
    let data = state.trajectory.ok();
    vec![
        Series {
            name: "homogeneous",
            short: "hom",
            key: '1',
            ch: 'H',
            pattern: SOLID,
            color: HOMOGENEOUS,
            traj: data.and_then(|d| d.homogeneous.as_ref()),
        },
        Series {
            name: "forced",
            short: "forced",
            key: '2',
            ch: 'F',
            pattern: DOTTED,
            color: FORCED,
            traj: data.and_then(|d| d.forced.as_ref()),
        },
        Series {
            name: "nonlinear",
            short: "nonlin",
            key: '3',
            ch: 'N',
            pattern: DASHED,
            color: NONLINEAR,
            traj: data.and_then(|d| match &d.nonlinear {
                Some(Ok(n)) => Some(&n.roll),
                _ => None,
            }),
        },
    ]
}

/// How curves are told apart: letters where a line is one character per cell (ASCII, and
/// half blocks without colour); braille without colour: solid, dotted, dashed.
fn styles(th: &Theme) -> (bool, bool) {
    let letters = th.marker == Marker::Ascii || (th.marker == Marker::HalfBlock && !th.color);
    (letters, !th.color && !letters)
}

/// A series' legend glyph: its letter, its pattern, or a solid line in its colour.
fn series_glyph(s: &Series, th: &Theme) -> String {
    match styles(th) {
        (true, _) => format!("{}=", s.ch),
        (_, true) => s.pattern.to_string(),
        _ => SOLID.to_string(),
    }
}

/// The figure-8's legend glyphs (harmonic balance, nonlinear): letters, or a solid line and,
/// without colour, a dashed one for the nonlinear motion.
fn figure8_glyphs(th: &Theme) -> (String, String) {
    match styles(th) {
        (true, _) => ("L=".into(), "N=".into()),
        (_, true) => (SOLID.to_string(), DASHED.to_string()),
        _ => (SOLID.to_string(), SOLID.to_string()),
    }
}

/// The view the pane shows (the figure-8 only in sleigh mode).
fn shown_view(state: &State) -> TrajView {
    if state.traj_view == TrajView::Figure8 && state.scenario.mode != Mode::Sleigh {
        TrajView::Time
    } else {
        state.traj_view
    }
}

/// The pane's legend keys: every curve it can draw in the current view (on or toggled off),
/// with its glyph and colour.
pub fn legend_keys(state: &State, th: &Theme) -> Vec<super::chart::LegendEntry> {
    let sleigh = state.scenario.mode == Mode::Sleigh;
    let entry = |glyph: String, color: Color, text: &str| super::chart::LegendEntry {
        glyph,
        color: th.fg(color),
        text: text.to_string(),
    };
    let series = all_series(state);
    match shown_view(state) {
        TrajView::Figure8 => {
            let (hb, nl) = figure8_glyphs(th);
            vec![
                entry(hb, HARMONIC_BALANCE, "harmonic balance (eq:lc)"),
                entry(nl, NONLINEAR, "nonlinear"),
            ]
        }
        _ => series
            .iter()
            .filter(|s| sleigh || s.key != '3')
            .map(|s| entry(series_glyph(s, th), s.color, s.name))
            .collect(),
    }
}

/// Draw the pane.
pub fn draw(state: &State, area: Rect, buf: &mut Buffer, th: &Theme) {
    let sleigh = state.scenario.mode == Mode::Sleigh;
    let data = state.trajectory.ok();
    let series = all_series(state);
    let models = [
        TrajectoryModel::Homogeneous,
        TrajectoryModel::Forced,
        TrajectoryModel::Nonlinear,
    ];
    let view = shown_view(state);
    let mut title = match view {
        TrajView::Time => " Roll psi(tau) ".to_string(),
        TrajView::Phase => " Phase portrait psi' vs psi ".to_string(),
        TrajView::Figure8 => " Limit cycle thetadot vs u ".to_string(),
    };
    if state.trajectory.pending && state.trajectory.value.is_some() {
        title.push_str("(updating) ");
    }
    th.block(title, false).render(area, buf);
    let r = inner(area);
    if r.width < 10 || r.height < 4 {
        return;
    }
    let plot_r = Rect::new(r.x, r.y, r.width, r.height - 1);
    let legend_r = Rect::new(r.x, r.y + r.height - 1, r.width, 1);
    let max_pts = (plot_r.width as usize * 4).max(16);
    // The time axis and its subpixel columns (the series' envelope per column).
    let time_x = (
        0.0,
        state.scenario.trajectory.periods.max(1) as f64 * std::f64::consts::TAU,
    );
    let columns = plot::resolution(th.marker, crate::app::tui::layout::plot_area(plot_r)).0;
    let (_, patterns) = styles(th);
    let (hb_glyph, nl_glyph) = figure8_glyphs(th);
    let mut items: Vec<Item> = Vec::new();
    let mut all: Vec<(f64, f64)> = Vec::new();
    let mut legend: Vec<Span> = Vec::new();
    let mut short_legend: Vec<Span> = Vec::new();
    let (x_label, y_label);
    match view {
        TrajView::Time | TrajView::Phase => {
            (x_label, y_label) = if view == TrajView::Time {
                ("tau", "psi (rad)")
            } else {
                ("psi (rad)", "dpsi/dtau (rad)")
            };
            for (s, m) in series.iter().zip(models) {
                if m == TrajectoryModel::Nonlinear && !sleigh {
                    continue;
                }
                let on = state.shows(m);
                let mark = if on { s.key.to_string() } else { "-".into() };
                let glyph = series_glyph(s, th);
                // Entries in their curve's colour.
                let style = th.style(s.color);
                for (out, name) in [(&mut legend, s.name), (&mut short_legend, s.short)] {
                    out.push(Span::raw(format!("[{mark}]")));
                    out.push(Span::styled(glyph.clone(), style));
                    out.push(Span::styled(format!("{name} "), style));
                }
                if !on {
                    continue;
                }
                let Some(t) = s.traj else { continue };
                let pts: Vec<(f64, f64)> = if view == TrajView::Time {
                    t.tau.iter().copied().zip(t.psi.iter().copied()).collect()
                } else {
                    t.psi
                        .iter()
                        .copied()
                        .zip(t.psi_dot.iter().copied())
                        .collect()
                };
                let pts = if view == TrajView::Time {
                    envelope(&pts, time_x, columns)
                } else {
                    decimate(pts, 4 * max_pts)
                };
                all.extend_from_slice(&pts);
                push_series(&mut items, pts, s, patterns);
            }
            if let Some(Some(Err(e))) = data.map(|d| &d.nonlinear)
                && sleigh
                && state.shows(TrajectoryModel::Nonlinear)
            {
                legend.push(Span::raw(format!("(nonlinear: {e})")));
                short_legend.push(Span::raw(format!("(nonlin: {e})")));
            }
        }
        TrajView::Figure8 => {
            (x_label, y_label) = ("u (m/s)", "thetadot (rad/s)");
            if let Some(p) = state.readout.ok().and_then(|r| r.physical) {
                let pts: Vec<(f64, f64)> = (0..=128)
                    .map(|k| {
                        let wt = k as f64 / 128.0 * std::f64::consts::TAU;
                        let u = p.u_c + p.alpha.0 * (2.0 * wt).sin() + p.alpha.1 * (2.0 * wt).cos();
                        let td = p.beta.0 * wt.sin() + p.beta.1 * wt.cos();
                        (u, td)
                    })
                    .collect();
                all.extend_from_slice(&pts);
                items.push(Item::Line {
                    pts,
                    color: HARMONIC_BALANCE,
                    ch: 'L',
                });
                legend.push(Span::styled(
                    format!("{hb_glyph}harmonic balance (eq:lc) "),
                    th.style(HARMONIC_BALANCE),
                ));
            }
            if let Some(Some(Ok(n))) = data.map(|d| &d.nonlinear) {
                let pts: Vec<(f64, f64)> =
                    n.u.iter()
                        .copied()
                        .zip(n.theta_dot.iter().copied())
                        .collect();
                let pts = decimate(pts, max_pts);
                all.extend_from_slice(&pts);
                // As in the roll view: dashed without colour (the limit cycle is solid).
                push_series(&mut items, pts, &series[2], patterns);
                legend.push(Span::styled(
                    format!("{nl_glyph}nonlinear"),
                    th.style(NONLINEAR),
                ));
            }
        }
    }
    let (x, y) = match view {
        TrajView::Time => (time_x, bounds(&all, 1, true)),
        TrajView::Phase => (bounds(&all, 0, true), bounds(&all, 1, true)),
        TrajView::Figure8 => (bounds(&all, 0, false), bounds(&all, 1, true)),
    };
    let p = Plot {
        x,
        y,
        x_label,
        y_label,
        items,
        axes: true,
    };
    plot::draw(buf, plot_r, &p, th);
    let msg = match &state.trajectory.value {
        None => Some("computing...".to_string()),
        Some(Err(e)) => Some(format!("no trajectory: {e}")),
        Some(Ok(_)) if view == TrajView::Figure8 && all.is_empty() => {
            Some("no physical point here".to_string())
        }
        _ => None,
    };
    if let Some(msg) = msg {
        plot::message(buf, plot_r, &msg);
    }
    // Narrow panes: abbreviated model names so every toggle stays visible.
    let width = |l: &[Span]| l.iter().map(|s| s.content.chars().count()).sum::<usize>();
    if width(&legend) > legend_r.width as usize + 1 && !short_legend.is_empty() {
        legend = short_legend;
    }
    Paragraph::new(Line::from(legend)).render(legend_r, buf);
}

/// A series as drawn: a solid line, or without colour its pattern (solid, dotted or dashed).
fn push_series<'a>(items: &mut Vec<Item<'a>>, pts: Vec<(f64, f64)>, s: &Series, patterns: bool) {
    let (color, ch) = (s.color, s.ch);
    match (patterns, s.pattern) {
        (true, DOTTED) => items.push(Item::Dotted {
            pts: densify(&pts, 4),
            color,
            ch,
        }),
        (true, DASHED) => {
            // Dashes of 6 samples, gaps of 4 (samples are about 4 per column).
            let mut k = 0;
            while k + 1 < pts.len() {
                let end = (k + 6).min(pts.len() - 1);
                items.push(Item::Line {
                    pts: pts[k..=end].to_vec(),
                    color,
                    ch,
                });
                k = end + 4;
            }
        }
        _ => items.push(Item::Line { pts, color, ch }),
    }
}

/// `k` points per segment (linear interpolation), so a dotted locus follows the curve.
fn densify(pts: &[(f64, f64)], k: usize) -> Vec<(f64, f64)> {
    let mut out = Vec::with_capacity(pts.len() * k);
    for w in pts.windows(2) {
        for j in 0..k {
            let t = j as f64 / k as f64;
            out.push((
                w[0].0 + t * (w[1].0 - w[0].0),
                w[0].1 + t * (w[1].1 - w[0].1),
            ));
        }
    }
    out.extend(pts.last().copied());
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// 20 periods of a fast oscillation in 70 columns: every column shows the full swing (a
    /// stride through the samples would catch some columns near a node only).
    #[test]
    fn a_fast_oscillation_draws_its_envelope_in_every_column() {
        let x = (0.0, 20.0 * std::f64::consts::TAU);
        let n = 20_000;
        let pts: Vec<(f64, f64)> = (0..=n)
            .map(|k| {
                let t = x.1 * k as f64 / n as f64;
                (t, (5.3 * t).sin())
            })
            .collect();
        let columns = 70;
        let env = envelope(&pts, x, columns);
        assert!(env.len() <= 4 * columns, "{}", env.len());
        let col = |t: f64| ((t - x.0) / (x.1 - x.0) * (columns - 1) as f64).round() as usize;
        let mut lo = vec![f64::INFINITY; columns];
        let mut hi = vec![f64::NEG_INFINITY; columns];
        for &(t, v) in &env {
            lo[col(t)] = lo[col(t)].min(v);
            hi[col(t)] = hi[col(t)].max(v);
        }
        // Each inner column holds about 1.5 oscillations: its envelope is the full swing.
        for c in 1..columns - 1 {
            assert!(
                lo[c] < -0.99 && hi[c] > 0.99,
                "column {c}: {} .. {}",
                lo[c],
                hi[c]
            );
        }
        // The samples a stride keeps miss it in some columns.
        let strided = decimate(pts.clone(), 4 * columns);
        let mut shi = vec![f64::NEG_INFINITY; columns];
        for &(t, v) in &strided {
            shi[col(t)] = shi[col(t)].max(v);
        }
        assert!((1..columns - 1).any(|c| shi[c] < 0.9));
        // In time order, starting and ending where the series does.
        assert!(env.windows(2).all(|w| w[0].0 <= w[1].0));
        assert_eq!(env.first(), pts.first());
        assert_eq!(env.last(), pts.last());
    }
}
