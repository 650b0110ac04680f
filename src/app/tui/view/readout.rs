//! The Floquet readout pane: multipliers, exponents, trace, det M against Abel's
//! exp(-2 pi xi0), the class in words, a unit-circle inset; in sleigh mode the physical point.

use super::Theme;
use super::plot::{self, Item, Plot};
use crate::analysis::floquet::{Class, Complex};
use crate::app::tui::engine::Readout;
use crate::app::tui::fields::num;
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
    }
}

fn cnum(z: Complex<f64>) -> String {
    let sign = if z.im < 0.0 { '-' } else { '+' };
    format!("{:.5} {sign} {:.5}i", z.re, z.im.abs())
}

fn fixed(v: f64) -> String {
    if v.abs() >= 1e4 || (v != 0.0 && v.abs() < 1e-4) {
        format!("{v:.4e}")
    } else {
        format!("{v:.6}")
    }
}

/// The text lines of a readout.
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
        format!(
            "exp(-2 pi xi0) = {}",
            fixed((-2.0 * std::f64::consts::PI * r.equation.xi0).exp())
        ),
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
    let text = lines(rd);
    let inset_w = 14u16;
    let inset_h = 7u16;
    let with_inset = r.width >= 38 && r.height >= inset_h;
    let text_w = if with_inset {
        r.width - inset_w - 1
    } else {
        r.width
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
    // Rows beside the inset are narrower; the class line and rows below it use the full width.
    for (i, l) in lines.into_iter().enumerate() {
        let row = i as u16;
        if row >= r.height {
            break;
        }
        let w = if with_inset && row >= 1 && row < inset_h {
            text_w
        } else {
            r.width
        };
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
