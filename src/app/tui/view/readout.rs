//! The Floquet readout pane: multipliers, exponents, trace, det M against Abel's
//! exp(-2 pi xi0), the class in words, a unit-circle inset; in sleigh mode the physical point.

use super::Theme;
use super::plot::{self, Item, Plot};
use crate::analysis::floquet::{Class, Complex};
use crate::app::tui::engine::Readout;
use crate::app::tui::fields::{non_finite, num};
use crate::app::tui::layout::inner;
use crate::app::tui::state::State;
use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use ratatui::style::Color;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Paragraph, Widget};

/// The class in words.
pub fn class_words(c: Class) -> &'static str {
    match c {
        Class::Stable => "stable: both |lambda| < 1",
        Class::Bounded => "bounded: |lambda| = 1, undamped",
        Class::UnstableT => "unstable-T: real lambda > 1",
        Class::UnstableTwoT => "unstable-2T: real lambda < -1",
        Class::UnstableComplex => "unstable: complex pair |lambda| > 1",
        Class::Unreachable => "unreachable: no physical (A, Omega)",
        Class::Overflow => "overflow: |lambda| beyond 1.8e308, unstable",
        Class::Unresolved => "unresolved: beyond a chart point's work budget",
    }
}

fn cnum(z: Complex<f64>) -> String {
    if let Some(w) = non_finite(z.re).or(non_finite(z.im)) {
        return w.to_string();
    }
    let sign = if z.im < 0.0 { '-' } else { '+' };
    format!("{:.5} {sign} {:.5}i", z.re, z.im.abs())
}

fn fixed(v: f64) -> String {
    if let Some(w) = non_finite(v) {
        return w.to_string();
    }
    if v.abs() >= 1e4 || (v != 0.0 && v.abs() < 1e-4) {
        format!("{v:.4e}")
    } else {
        format!("{v:.6}")
    }
}

/// `v` to 4 significant digits, trailing zeros trimmed ("0.07248", "1.929e-6", "12.5").
pub fn sig4(v: f64) -> String {
    if let Some(w) = non_finite(v) {
        return w.to_string();
    }
    if v == 0.0 {
        return "0".into();
    }
    let a = v.abs();
    let trim = |s: String| {
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    };
    let plain = |digits: usize| trim(format!("{v:.digits$}"));
    // Plain below 9999.5 (which would round to 5 digits), else e-notation.
    if (1e-3..9999.5).contains(&a) {
        let digits = (3 - a.log10().floor() as i32).clamp(0, 6) as usize;
        return plain(digits);
    }
    let e = format!("{v:.3e}");
    match e.split_once('e') {
        Some((m, x)) => format!("{}e{x}", trim(m.to_string())),
        None => e,
    }
}

/// A complex number, 4 significant digits, no spaces ("0.4828+0.8758i", "-0.4177+0i"); a
/// component below 1e-12 of the modulus is rounding residue and shows as 0 (the real part of
/// the exponents of an undamped pair on the unit circle, ~1e-17).
fn csig(z: Complex<f64>) -> String {
    if let Some(w) = non_finite(z.re).or(non_finite(z.im)) {
        return w.to_string();
    }
    let tiny = 1e-12 * z.norm();
    let snap = |v: f64| if v.abs() < tiny { 0.0 } else { v };
    let (re, im) = (snap(z.re), snap(z.im));
    let sign = if im < 0.0 { '-' } else { '+' };
    format!("{}{sign}{}i", sig4(re), sig4(im.abs()))
}

/// The text lines of a readout (the full form, for panes of 40 columns and more).
pub fn lines(r: &Readout) -> Vec<String> {
    let f = &r.floquet;
    let mut out = vec![
        class_words(f.class).to_string(),
        format!("l1 = {}", cnum(f.multipliers[0])),
        format!("     |l1| = {}", fixed(f.multipliers[0].norm())),
        format!("l2 = {}", cnum(f.multipliers[1])),
        format!("     |l2| = {}", fixed(f.multipliers[1].norm())),
        format!("mu1 = {}", cnum(f.exponents[0])),
        format!("mu2 = {}", cnum(f.exponents[1])),
        format!("tr M  = {}", fixed(f.trace)),
        format!("det M = {}", fixed(f.det)),
        format!("exp(-2 pi xi0) = {}", fixed(abel(r))),
    ];
    if let Some(p) = &r.physical {
        out.push(format!(
            "A = {} N m  Omega = {} rad/s",
            num(p.amplitude),
            num(p.omega)
        ));
        out.push(format!("u_c = {} m/s", num(p.u_c)));
        out.push(format!(
            "alpha s,c = {}, {} m/s",
            num(p.alpha.0),
            num(p.alpha.1)
        ));
        out.push(format!(
            "beta s,c = {}, {} rad/s",
            num(p.beta.0),
            num(p.beta.1)
        ));
        out.push(format!(
            "C_psi = {} kg m2/s  xi_bar = {}",
            num(p.c_psi),
            num(p.xi_bar)
        ));
    }
    out
}

/// Abel's det M = exp(-2 pi xi0) over one period 2 pi.
fn abel(r: &Readout) -> f64 {
    (-2.0 * std::f64::consts::PI * r.equation.xi0).exp()
}

/// The compact form for narrow or short panes: 4 significant digits, "name value", items
/// packed greedily into lines of `width` columns without ever splitting an item (a number is
/// never cut). Floquet items keep their order; the physical point's items fill the first line
/// with room.
pub fn compact_lines(r: &Readout, width: usize) -> Vec<String> {
    compact_lines_within(r, width, |_| width, 0)
}

/// [`compact_lines`] with the physical point's lines starting at row k packed to
/// `phys_width(k)` columns, kept in order when that still fits `height` rows.
fn compact_lines_within(
    r: &Readout,
    width: usize,
    phys_width: impl Fn(usize) -> usize,
    height: usize,
) -> Vec<String> {
    let f = &r.floquet;
    let [l1, l2] = f.multipliers;
    let [m1, m2] = f.exponents;
    let rows: Vec<Vec<String>> = vec![
        vec![class_words(f.class).to_string()],
        vec![format!("l1 {}", csig(l1)), format!("l2 {}", csig(l2))],
        vec![
            format!("|l1| {}", sig4(l1.norm())),
            format!("|l2| {}", sig4(l2.norm())),
            format!("tr M {}", sig4(f.trace)),
        ],
        vec![format!("mu1 {}", csig(m1)), format!("mu2 {}", csig(m2))],
        vec![
            format!("det M {}", sig4(f.det)),
            format!("exp(-2 pi xi0) {}", sig4(abel(r))),
        ],
    ];
    let mut out = Vec::new();
    for row in rows {
        let mut cur = String::new();
        for item in row {
            if !cur.is_empty() && cur.len() + 2 + item.len() > width {
                out.push(std::mem::take(&mut cur));
            }
            if !cur.is_empty() {
                cur.push_str("  ");
            }
            cur.push_str(&item);
        }
        out.push(cur);
    }
    if let Some(p) = &r.physical {
        let width = phys_width(out.len());
        let items = [
            format!("A {} N m", sig4(p.amplitude)),
            format!("Omega {} rad/s", sig4(p.omega)),
            format!("u_c {} m/s", sig4(p.u_c)),
            format!("C_psi {} kg m2/s", sig4(p.c_psi)),
            format!("alpha {}, {} m/s", sig4(p.alpha.0), sig4(p.alpha.1)),
            format!("beta {}, {} rad/s", sig4(p.beta.0), sig4(p.beta.1)),
            format!("xi_bar {}", sig4(p.xi_bar)),
        ];
        let pack = |first_fit: bool| {
            let mut phys: Vec<String> = Vec::new();
            for item in items.iter() {
                let fits = |l: &&mut String| l.len() + 2 + item.len() <= width;
                let slot = if first_fit {
                    phys.iter_mut().find(fits)
                } else {
                    phys.last_mut().filter(fits)
                };
                match slot {
                    Some(l) => {
                        l.push_str("  ");
                        l.push_str(item);
                    }
                    None => phys.push(item.clone()),
                }
            }
            phys
        };
        let in_order = pack(false);
        if out.len() + in_order.len() <= height {
            out.extend(in_order);
        } else {
            out.extend(pack(true));
        }
    }
    out
}

/// Draw the pane.
pub fn draw(state: &State, area: Rect, buf: &mut Buffer, th: &Theme) {
    let (d, e) = state.cursor;
    let mut title = format!(" Floquet at ({}, {}) ", num(d), num(e));
    if state.readout.pending && state.readout.value.is_some() {
        title.push_str("(updating) ");
    }
    th.block(title, false).render(area, buf);
    let r = inner(area);
    if r.width == 0 || r.height == 0 {
        return;
    }
    let Some(res) = &state.readout.value else {
        Paragraph::new("computing...").render(r, buf);
        return;
    };
    let rd = match res {
        Ok(rd) => rd,
        Err(e) => {
            Paragraph::new(vec![
                Line::from(Span::styled("no readout here:", th.style(Color::Red))),
                Line::from(e.as_str()),
            ])
            .wrap(ratatui::widgets::Wrap { trim: true })
            .render(r, buf);
            return;
        }
    };
    let full = lines(rd);
    let inset_w = 14u16;
    let inset_h = 7u16;
    let inset_fits = r.width >= 38 && r.height >= inset_h;
    let text_w = if inset_fits {
        r.width - inset_w - 1
    } else {
        r.width
    };
    // Rows beside the inset are narrower; the class line and rows below it use the full width.
    let row_w = |row: usize| {
        if inset_fits && (1..inset_h as usize).contains(&row) {
            text_w
        } else {
            r.width
        }
    };
    let compact = full.len() > r.height as usize
        || full
            .iter()
            .enumerate()
            .any(|(i, l)| l.chars().count() > row_w(i) as usize);
    // Compact: packed beside the inset when that still fits the height, else full width.
    let h = r.height as usize;
    // Physical lines that start below the inset may use the full width.
    let below = |row: usize| {
        if row >= inset_h as usize {
            r.width as usize
        } else {
            text_w as usize
        }
    };
    let beside = compact_lines_within(rd, text_w as usize, below, h);
    let (text, with_inset) = if !compact {
        (full, inset_fits)
    } else if inset_fits && beside.len() <= h {
        (beside, true)
    } else {
        let w = r.width as usize;
        (compact_lines_within(rd, w, |_| w, h), false)
    };
    let class_style = if rd.floquet.class.is_unstable() {
        th.style(Color::Red)
    } else {
        th.style(Color::Green)
    };
    let lines: Vec<Line> = text
        .into_iter()
        .enumerate()
        .map(|(i, l)| {
            if i == 0 {
                Line::from(Span::styled(l, class_style))
            } else {
                Line::from(l)
            }
        })
        .collect();
    for (i, l) in lines.into_iter().enumerate() {
        let row = i as u16;
        if row >= r.height {
            break;
        }
        let w = if with_inset { row_w(i) } else { r.width };
        Paragraph::new(l).render(Rect::new(r.x, r.y + row, w, 1), buf);
    }
    if with_inset {
        let ir = Rect::new(r.x + r.width - inset_w, r.y + 1, inset_w, inset_h - 1);
        unit_circle(rd, ir, buf, th);
    }
}

fn unit_circle(rd: &Readout, r: Rect, buf: &mut Buffer, th: &Theme) {
    let m = rd
        .floquet
        .multipliers
        .iter()
        .map(|z| z.norm())
        .fold(1.0f64, f64::max)
        .min(1e6)
        * 1.15;
    // Terminal cells are about twice as tall as wide.
    let aspect = r.width as f64 / (2.0 * r.height as f64);
    let (xr, yr) = if aspect >= 1.0 {
        ((-m * aspect, m * aspect), (-m, m))
    } else {
        ((-m, m), (-m / aspect, m / aspect))
    };
    let circle: Vec<(f64, f64)> = (0..=64)
        .map(|k| {
            let t = k as f64 / 64.0 * std::f64::consts::TAU;
            (t.cos(), t.sin())
        })
        .collect();
    let pts: Vec<(f64, f64)> = rd
        .floquet
        .multipliers
        .iter()
        .map(|z| (z.re, z.im))
        .collect();
    let p = Plot {
        x: xr,
        y: yr,
        x_label: "",
        items: vec![
            Item::Line {
                pts: vec![(xr.0, 0.0), (xr.1, 0.0)],
                color: Color::DarkGray,
                ch: '-',
            },
            Item::Line {
                pts: vec![(0.0, yr.0), (0.0, yr.1)],
                color: Color::DarkGray,
                ch: '|',
            },
            Item::Line {
                pts: circle,
                color: Color::Gray,
                ch: '.',
            },
            Item::Points {
                pts,
                color: Color::Red,
                ch: 'x',
            },
        ],
        axes: false,
    };
    plot::draw(buf, r, &p, th);
}
