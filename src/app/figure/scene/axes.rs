//! Axes and ticks: the windows of a panel (chart or line figure, log |psi| on a log axis), tick
//! positions and labels (no `-0`, no trailing zeros, decades as powers of ten), the plot
//! rectangle left after the tick labels and axis titles, and the drawn frame, ticks and titles.

use super::*;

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

/// The labels of the ticks of one log axis, in one style: decimals (0.01, 0.5, 20) when every
/// value lies in [0.01, 1000), else every label a power of ten (10⁻⁴, 10⁰, 2.5×10⁻³).
pub(super) fn log_labels(values: &[f64]) -> Vec<String> {
    let decimal = values.iter().all(|v| (0.01..1000.0).contains(&v.abs()));
    values
        .iter()
        .map(|&v| {
            if decimal {
                significant(v)
            } else {
                power_label(v)
            }
        })
        .collect()
}

/// m×10ᵏ with two significant digits in m (10ᵏ alone when m is 1).
pub(super) fn power_label(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return "0".into();
    }
    let mut k = v.abs().log10().floor() as i32;
    let mut m = ((v / 10f64.powi(k)) * 10.0).round() / 10.0;
    if m.abs() >= 10.0 {
        m /= 10.0;
        k += 1;
    }
    if (m - 1.0).abs() < 1e-9 {
        power_of_ten(k)
    } else {
        format!("{}×{}", tick_label(m, 0.1), power_of_ten(k))
    }
}

/// 10 with a superscript exponent.
fn power_of_ten(k: i32) -> String {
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

/// An axis: its window and how values map along it.
#[derive(Debug, Clone, Copy)]
pub(super) struct Axis {
    pub(super) lo: f64,
    pub(super) hi: f64,
    /// Values are log10 of the quantity (ticks at decades).
    pub(super) log: bool,
}

impl Axis {
    /// (position in data units, label) of about `n` ticks.
    pub(super) fn ticks(&self, n: usize) -> Vec<(f64, String)> {
        if self.log {
            let (a, b) = (self.lo.ceil() as i32, self.hi.floor() as i32);
            if b >= a {
                let every = ((b - a) as usize / n.max(1) + 1) as i32;
                let ks: Vec<i32> = (a..=b).filter(|k| k.rem_euclid(every) == 0).collect();
                let values: Vec<f64> = ks.iter().map(|&k| 10f64.powi(k)).collect();
                return ks
                    .into_iter()
                    .map(f64::from)
                    .zip(log_labels(&values))
                    .collect();
            }
        }
        let vs = nice_ticks(self.lo, self.hi, n.max(2));
        let step = if vs.len() > 1 {
            vs[1] - vs[0]
        } else {
            self.hi - self.lo
        };
        if self.log {
            let values: Vec<f64> = vs.iter().map(|&v| 10f64.powf(v)).collect();
            return vs.into_iter().zip(log_labels(&values)).collect();
        }
        vs.into_iter().map(|v| (v, tick_label(v, step))).collect()
    }
}

/// What a panel needs drawn on its axes.
pub(super) struct PanelAxes {
    pub(super) x: Axis,
    pub(super) y: Axis,
    pub(super) labels: (String, String),
}

pub(super) fn bounds(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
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
pub(super) fn plotted(l: &LineFigure, log_y: bool) -> Vec<(String, Vec<(f64, f64)>)> {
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

pub(super) fn panel_axes(data: &FigureData, log_y: bool) -> PanelAxes {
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

/// Room the y tick labels need (the widest label of the ticks on this axis).
pub(super) fn y_tick_width(y: &Axis, fs: f64, len: f64) -> f64 {
    y.ticks(((len / (2.2 * fs)) as usize).max(2))
        .iter()
        .map(|(_, l)| font::text_width(l, fs))
        .fold(0.0, f64::max)
}

pub(super) fn plot_rect(
    y: &Axis,
    cell: Rect,
    top: f64,
    fs: f64,
    x_labels: bool,
    y_labels: bool,
) -> Rect {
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

pub(super) fn px_of(a: &Axis, v: f64, lo: f64, hi: f64) -> f64 {
    lo + (v - a.lo) / (a.hi - a.lo) * (hi - lo)
}

pub(super) fn draw_axes(
    sc: &mut Scene,
    a: &PanelAxes,
    p: Rect,
    fs: f64,
    x_labels: bool,
    y_labels: bool,
) {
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
