//! The Floquet readout pane: multipliers, exponents, trace, det M against Abel's
//! exp(-2 pi xi0), the class in words, a unit-circle inset; in sleigh mode the physical point.

use super::Theme;
use super::plot::{self, Item, Plot};
use crate::analysis::floquet::{Class, Complex};
use crate::analysis::full_floquet::FullAnalysis;
use crate::analysis::settle::SettledClass;
use crate::app::tui::engine::{OrbitSummary, Readout};
use crate::app::tui::fields::{non_finite, num};
use crate::app::tui::layout::inner;
use crate::app::tui::state::State;
use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use ratatui::style::Color;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Paragraph, Widget};

/// The symbols of the readout: Greek letters in Unicode mode, ASCII names otherwise.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Glyphs {
    /// lambda (multiplier).
    pub lambda: &'static str,
    /// mu (Floquet exponent).
    pub mu: &'static str,
    /// pi.
    pub pi: &'static str,
    /// xi.
    pub xi: &'static str,
    /// psi (roll angle).
    pub psi: &'static str,
    /// Squared.
    pub squared: &'static str,
    /// Degrees (after a number).
    pub degrees: &'static str,
    /// delta (the chart's default x).
    pub delta: &'static str,
    /// epsilon (the chart's default y).
    pub epsilon: &'static str,
}

impl Glyphs {
    /// `λ μ π ξ`.
    pub const UNICODE: Glyphs = Glyphs {
        lambda: "\u{3bb}",
        mu: "\u{3bc}",
        pi: "\u{3c0}",
        xi: "\u{3be}",
        psi: "\u{3c8}",
        squared: "\u{b2}",
        degrees: "\u{b0}",
        delta: "\u{3b4}",
        epsilon: "\u{3b5}",
    };
    /// `l mu pi xi`.
    pub const ASCII: Glyphs = Glyphs {
        lambda: "l",
        mu: "mu",
        pi: " pi",
        xi: " xi",
        psi: "psi",
        squared: "^2",
        degrees: " deg",
        delta: "delta",
        epsilon: "epsilon",
    };

    /// The glyphs for a theme (ASCII with `--marker ascii`).
    pub fn of(th: &Theme) -> Glyphs {
        if th.marker == crate::app::tui::Marker::Ascii {
            Glyphs::ASCII
        } else {
            Glyphs::UNICODE
        }
    }

    /// Abel's determinant, `exp(-2π ξ0)` / `exp(-2 pi xi0)`.
    fn abel(&self) -> String {
        format!("exp(-2{} {}0)", self.pi, self.xi.trim_start())
    }
}

/// The class in words, with the multipliers named as in the lines below it.
pub fn class_words(c: Class, g: &Glyphs) -> String {
    let l = g.lambda;
    match c {
        Class::Stable => format!("stable: |{l}1|, |{l}2| < 1"),
        Class::Bounded => format!("bounded: |{l}1| = |{l}2| = 1"),
        Class::UnstableT => format!("unstable-T: real {l}1 > 1"),
        Class::UnstableTwoT => format!("unstable-2T: real {l}1 < -1"),
        Class::UnstableComplex => format!("unstable: complex pair |{l}1| > 1"),
        Class::Unreachable => "unreachable: no physical (A, Omega)".to_string(),
        Class::Overflow => format!("overflow: |{l}1| beyond 1.8e308, unstable"),
        Class::Unresolved => "unresolved: beyond a chart point's work budget".to_string(),
    }
}

/// `v` to `digits` significant digits, trailing zeros trimmed, never "-0"; plain from 1e-3 to
/// below 1e4, else e-notation ("0.07248", "2.662e-5", "1.235e4").
pub fn sig(v: f64, digits: usize) -> String {
    if let Some(w) = non_finite(v) {
        return w.to_string();
    }
    let digits = digits.max(1);
    // Zero, and what rounds to zero, print as "0" (never "-0").
    if v == 0.0 {
        return "0".into();
    }
    let a = v.abs();
    let trim = |s: String| {
        let s = if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        };
        if s == "-0" { "0".to_string() } else { s }
    };
    let top = 10f64.powi(4) - 0.5 * 10f64.powi(4 - digits as i32);
    if (1e-3..top).contains(&a) {
        let d = (digits as i32 - 1 - a.log10().floor() as i32).clamp(0, 12) as usize;
        return trim(format!("{v:.d$}"));
    }
    let e = format!("{v:.*e}", digits - 1);
    match e.split_once('e') {
        Some((m, x)) => format!("{}e{x}", trim(m.to_string())),
        None => e,
    }
}

/// `v` to 4 significant digits ("0.07248", "1.929e-6", "12.5").
pub fn sig4(v: f64) -> String {
    sig(v, 4)
}

/// A complex number in significant digits, no spaces ("0.4828+0.8758i", "-0.4177+0i"); a
/// component below 1e-12 of the modulus is rounding residue and shows as 0 (the real part of
/// the exponents of an undamped pair on the unit circle, ~1e-17).
fn csig(z: Complex<f64>, digits: usize) -> String {
    if let Some(w) = non_finite(z.re).or(non_finite(z.im)) {
        return w.to_string();
    }
    let tiny = 1e-12 * z.norm();
    let snap = |v: f64| if v.abs() < tiny { 0.0 } else { v };
    let (re, im) = (snap(z.re), snap(z.im));
    let ims = sig(im.abs(), digits);
    let sign = if im < 0.0 && ims != "0" { '-' } else { '+' };
    format!("{}{sign}{ims}i", sig(re, digits))
}

/// det M from the entries, Abel's exp(-2 pi xi0), and their relative difference.
fn det_check(r: &Readout) -> (f64, f64, f64) {
    let entries = r.floquet.det_from_entries();
    let abel = abel(r);
    let rel = if abel != 0.0 && abel.is_finite() {
        ((entries - abel) / abel).abs()
    } else {
        f64::NAN
    };
    (entries, abel, rel)
}

/// The text lines of a readout (the full form, for panes wide enough: see [`full_width`]).
pub fn lines(r: &Readout, g: &Glyphs) -> Vec<String> {
    let f = &r.floquet;
    let (l, m) = (g.lambda, g.mu);
    let (de, ab, rel) = det_check(r);
    let mut out = vec![class_words(f.class, g)];
    for (i, z) in f.multipliers.iter().enumerate() {
        out.push(format!("{l}{} = {}", i + 1, csig(*z, 5)));
        out.push(format!("     |{l}{}| = {}", i + 1, sig(z.norm(), 5)));
    }
    out.extend([
        format!("{m}1 = {}", csig(f.exponents[0], 5)),
        format!("{m}2 = {}", csig(f.exponents[1], 5)),
        format!("tr M = {}", sig(f.trace, 5)),
        format!("det M = {} (entries)", sig(de, 5)),
        format!("{} = {}", g.abel(), sig(ab, 5)),
        format!("rel. difference = {}", rel_text(rel)),
    ]);
    if let Some(p) = &r.physical {
        out.push(format!(
            "A = {} N m  Omega = {} rad/s",
            sig4(p.amplitude),
            sig4(p.omega)
        ));
        out.push(format!("u_c = {} m/s", sig4(p.u_c)));
        out.push(format!(
            "alpha s,c = {}, {} m/s",
            sig4(p.alpha.0),
            sig4(p.alpha.1)
        ));
        out.push(format!(
            "beta s,c = {}, {} rad/s",
            sig4(p.beta.0),
            sig4(p.beta.1)
        ));
        out.push(format!(
            "C_psi = {} kg m2/s  xi_bar = {}",
            sig4(p.c_psi),
            sig4(p.xi_bar)
        ));
    }
    out
}

/// The relative difference of the two determinants ("n/a" when Abel's is 0 or overflows).
fn rel_text(rel: f64) -> String {
    if rel.is_finite() {
        sig(rel, 2)
    } else {
        "n/a".into()
    }
}

/// Abel's det M = exp(-2 pi xi0) over one period 2 pi.
fn abel(r: &Readout) -> f64 {
    (-2.0 * std::f64::consts::PI * r.equation.xi0).exp()
}

/// The compact form for narrow or short panes: 4 significant digits, "name value", items
/// packed greedily into lines of `width` columns without ever splitting an item (a number is
/// never cut). Floquet items keep their order; the physical point's items fill the first line
/// with room.
pub fn compact_lines(r: &Readout, width: usize, g: &Glyphs) -> Vec<String> {
    compact_lines_within(r, width, |_| width, 0, g)
}

/// [`compact_lines`] with the physical point's lines starting at row k packed to
/// `phys_width(k)` columns, kept in order when that still fits `height` rows.
fn compact_lines_within(
    r: &Readout,
    width: usize,
    phys_width: impl Fn(usize) -> usize,
    height: usize,
    g: &Glyphs,
) -> Vec<String> {
    let f = &r.floquet;
    let [l1, l2] = f.multipliers;
    let [m1, m2] = f.exponents;
    let (l, m) = (g.lambda, g.mu);
    let (de, ab, rel) = det_check(r);
    let rows: Vec<Vec<String>> = vec![
        vec![class_words(f.class, g)],
        vec![
            format!("{l}1 {}", csig(l1, 4)),
            format!("{l}2 {}", csig(l2, 4)),
        ],
        vec![
            format!("|{l}1| {}", sig4(l1.norm())),
            format!("|{l}2| {}", sig4(l2.norm())),
            format!("tr M {}", sig4(f.trace)),
        ],
        vec![
            format!("{m}1 {}", csig(m1, 4)),
            format!("{m}2 {}", csig(m2, 4)),
        ],
        vec![
            format!("det M {}", sig4(de)),
            format!("Abel {}", sig4(ab)),
            format!("rel {}", rel_text(rel)),
        ],
    ];
    let mut out = Vec::new();
    for row in rows {
        let mut cur = String::new();
        for item in row {
            if !cur.is_empty() && w(&cur) + 2 + w(&item) > width {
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
                let fits = |l: &&mut String| w(l) + 2 + w(item) <= width;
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

/// The full model beside the reduced verdict ([`Readout::full`]): the reduced Hill class with
/// |lambda|^2 (its multipliers are over T/2, so the square compares with the full orbit's over
/// T), the full orbit's class and max |multiplier|, the agreement verdict, and the max |psi|
/// in degrees of the motion from the upright gait once settled, with its settled class (or
/// that it capsized); the values and spellings of `floquet --model full`. Items (at most 32
/// columns) packed greedily into lines of `width` columns, never split.
pub fn full_lines(fa: &FullAnalysis, width: usize, g: &Glyphs) -> Vec<String> {
    let deg = |rad: f64| format!("{}{}", sig4(rad.to_degrees()), g.degrees);
    let mut items = vec![format!(
        "reduced: {} |{}|{} {}",
        fa.reduced.class.as_str(),
        g.lambda,
        g.squared,
        sig4(fa.reduced.max_abs * fa.reduced.max_abs)
    )];
    items.push(match &fa.orbit {
        Ok(o) => format!("full: {} max|mult| {}", o.class.as_str(), sig4(o.max_abs)),
        Err(_) => "full: no orbit found".to_string(),
    });
    if let Some(a) = fa.agreement {
        items.push(format!("agreement: {}", a.as_str()));
    }
    if let Some(st) = &fa.settled {
        items.push(match st.class {
            SettledClass::Capsized => format!("capsized: |{}| past 90{}", g.psi, g.degrees),
            c => format!("max|{}| {} ({})", g.psi, deg(st.max_abs_psi), c.as_str()),
        });
    }
    let mut out: Vec<String> = Vec::new();
    for item in items {
        match out.last_mut() {
            Some(l) if w(l) + 3 + w(&item) <= width => {
                l.push_str("   ");
                l.push_str(&item);
            }
            _ => out.push(item),
        }
    }
    out
}

/// The full model's periodic orbits at the cursor ([`Readout::orbits`]): with several, how
/// many coexist (the motion depends on where it starts), then one line per orbit: its class
/// and max |multiplier| over T ("attracting" where only the settled motion is known), max
/// |psi| in degrees, and which is the branch the verdicts judge and which the upright start
/// reaches; with one, its max |psi| and whether it is reached (nothing when it is the branch
/// and reached: the verdicts above say it). Items never split; a line that does not fit
/// `width` continues on the next, indented.
pub fn orbit_lines(orbits: &[OrbitSummary], width: usize, g: &Glyphs) -> Vec<String> {
    let psi = |o: &OrbitSummary| format!("max|{}| {}{}", g.psi, sig4(o.max_abs_psi_deg), g.degrees);
    match orbits {
        [] => return Vec::new(),
        // One orbit, judged by the verdicts above and reached: they say it all.
        [o] if o.branch && o.reached => return Vec::new(),
        // One orbit the upright start does not reach (or only the motion it settles on).
        [o] => {
            let what = if o.branch {
                "orbit"
            } else {
                "attracting motion"
            };
            let reached = if o.reached { "reached" } else { "not reached" };
            let mut out = vec![format!("{what} {}", psi(o))];
            if w(&out[0]) + 2 + w(reached) <= width {
                out[0] = format!("{}  {reached}", out[0]);
            } else {
                out.push(format!("  {reached}"));
            }
            return out;
        }
        _ => {}
    }
    let n = orbits.len();
    let mut out = vec![if n > 1 {
        format!("{n} orbits coexist (history matters)")
    } else {
        "1 orbit".to_string()
    }];
    if w(&out[0]) > width && n > 1 {
        out[0] = format!("{n} orbits coexist");
    }
    for (k, o) in orbits.iter().enumerate() {
        let mut items = vec![match o.class {
            Some(c) => format!("{} {}", k + 1, c.as_str()),
            None => format!("{} attracting", k + 1),
        }];
        items.extend(o.max_abs.map(|m| format!("max|mult| {}", sig4(m))));
        items.push(psi(o));
        let tags: Vec<&str> = [
            (o.branch, "branch"),
            (o.reached, "reached"),
            (!o.upright(), "past 90"),
        ]
        .into_iter()
        .filter_map(|(on, t)| on.then_some(t))
        .collect();
        if !tags.is_empty() {
            items.push(tags.join(", "));
        }
        let mut line = String::new();
        for item in items {
            if line.is_empty() {
                line = item;
            } else if w(&line) + 2 + w(&item) <= width {
                line.push_str("  ");
                line.push_str(&item);
            } else {
                out.push(std::mem::take(&mut line));
                line = format!("  {item}");
            }
        }
        out.push(line);
    }
    out
}

/// Display width in characters.
fn w(s: &str) -> usize {
    s.chars().count()
}

/// The widest line of the full form for any values (every number at its widest), in sleigh
/// mode (`physical`) or hill mode: the full form is used only when the pane has this room,
/// so which form shows depends on the size alone, never on the values.
pub fn full_width(physical: bool, g: &Glyphs) -> usize {
    use crate::analysis::floquet::FloquetResult;
    use crate::app::tui::engine::PhysicalInfo;
    let x = -1.2345e-100;
    let z = Complex::new(x, x);
    let mut widest = 0;
    for class in [
        Class::Stable,
        Class::Bounded,
        Class::UnstableT,
        Class::UnstableTwoT,
        Class::UnstableComplex,
    ] {
        let r = Readout {
            equation: crate::analysis::hill::HillEquation {
                xi0: 36.6,
                ..crate::analysis::hill::HillEquation::mathieu(0.0, 0.0)
            },
            floquet: FloquetResult {
                monodromy: [[x, 0.0], [0.0, 1.0]],
                multipliers: [z, z],
                exponents: [z, z],
                max_abs: x,
                trace: x,
                det: x,
                class,
            },
            physical: physical.then_some(PhysicalInfo {
                amplitude: x,
                omega: x,
                u_c: x,
                alpha: (x, x),
                beta: (x, x),
                c_psi: x,
                xi_bar: x,
            }),
            full: None,
            orbits: Vec::new(),
        };
        widest = widest.max(lines(&r, g).iter().map(|l| w(l)).max().unwrap_or(0));
    }
    widest
}

/// Draw the pane.
pub fn draw(state: &State, area: Rect, buf: &mut Buffer, th: &Theme) {
    let (d, e) = state.cursor;
    let mut title = format!(" Floquet at ({}, {}) ", num(d), num(e));
    // On other axes than (delta, epsilon): the point's delta and epsilon instead.
    if !state.default_axes()
        && let Some(Ok(rd)) = &state.readout.value
    {
        // (The cursor's (x, y) is in the chart's legend.)
        title = format!(
            " Floquet at delta {}, epsilon {} ",
            num(rd.equation.delta),
            num(rd.equation.epsilon)
        );
    }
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
    let g = Glyphs::of(th);
    // A full-model layer: the two models' verdicts side by side in the top rows, the reduced
    // readout below them.
    let mut r = r;
    if rd.full.is_some() || !rd.orbits.is_empty() {
        // A disagreement in the agreement layer's colour for it (reduced-only, full-only).
        use crate::analysis::full_floquet::Agreement;
        let style = match rd.full.as_ref().and_then(|fa| fa.agreement) {
            Some(Agreement::ReducedOnlyUnstable) => th.style(Color::LightBlue),
            Some(Agreement::FullOnlyUnstable) => th.style(Color::LightMagenta),
            Some(a) if !a.agrees() => th.style(Color::Gray),
            _ => ratatui::style::Style::default(),
        };
        let wd = r.width as usize;
        let mut side: Vec<(String, ratatui::style::Style)> = rd
            .full
            .as_ref()
            .map(|fa| full_lines(fa, wd, &g))
            .unwrap_or_default()
            .into_iter()
            .map(|l| (l, style))
            .collect();
        // The orbits below the verdicts, in the chart's 2+ orbits colour where several coexist.
        let orbit_style = if rd.orbits.len() > 1 {
            th.style(Color::LightCyan)
        } else {
            ratatui::style::Style::default()
        };
        side.extend(
            orbit_lines(&rd.orbits, wd, &g)
                .into_iter()
                .map(|l| (l, orbit_style)),
        );
        let n = side.len().min(r.height as usize);
        for (i, (l, st)) in side.into_iter().take(n).enumerate() {
            Paragraph::new(Line::from(Span::styled(l, st)))
                .render(Rect::new(r.x, r.y + i as u16, r.width, 1), buf);
        }
        r = Rect::new(r.x, r.y + n as u16, r.width, r.height - n as u16);
        if r.height == 0 {
            return;
        }
    }
    let full = lines(rd, &g);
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
    // The form depends on the size (and the mode) only: the full form where its widest line
    // fits for any values, else the compact one; beside the inset when the pane is tall
    // enough for the mode's lines.
    let h = r.height as usize;
    // A heat-map layer keeps a row for its grid-point value.
    let ht = h.saturating_sub(usize::from(layer_line(state).is_some()));
    let need = full_width(rd.physical.is_some(), &g);
    let full_fits = full.len() <= ht;
    let below = |row: usize| {
        if row >= inset_h as usize {
            r.width as usize
        } else {
            text_w as usize
        }
    };
    let compact_inset = inset_fits && ht >= if rd.physical.is_some() { 16 } else { 10 };
    let (text, with_inset) = if full_fits && inset_fits && text_w as usize >= need {
        (full, true)
    } else if full_fits && r.width as usize >= need {
        (full, false)
    } else if compact_inset {
        (
            compact_lines_within(rd, text_w as usize, below, ht, &g),
            true,
        )
    } else {
        let wd = r.width as usize;
        (compact_lines_within(rd, wd, |_| wd, ht, &g), false)
    };
    // A heat-map layer: its value at the nearest grid point (as the map draws it), labelled
    // as such (the lines above are computed at the cursor itself): a heading with the grid
    // point and the value below it where two rows are free, else one labelled row.
    let mut text = text;
    if let Some(l) = layer_line(state) {
        let room = |row: usize| if with_inset { row_w(row) } else { r.width } as usize;
        let (heading, short) = grid_point_heading(state, &g);
        let free = h.saturating_sub(text.len());
        let row = text.len();
        if free >= 2 && room(row + 1) >= w(&l) + 2 {
            let head = [
                heading.clone(),
                short.clone(),
                "nearest grid point:".to_string(),
            ]
            .into_iter()
            .find(|t| w(t) <= room(row));
            if let Some(head) = head {
                text.push(head);
                text.push(format!("  {l}"));
            }
        } else if free >= 1 {
            let one = [
                format!("{short} {l}"),
                format!("nearest grid pt: {l}"),
                format!("grid pt: {l}"),
            ];
            if let Some(t) = one.into_iter().find(|t| w(t) <= room(row)) {
                text.push(t);
            }
        }
    }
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

/// The heading of the heat-map layer's value in the readout: the nearest grid point with its
/// coordinates named ("nearest grid point (δ, ε) = (0.6985, 0.02):"), and a shorter form
/// without the names ("nearest grid point (0.6985, 0.02):"). Empty before a chart.
pub fn grid_point_heading(state: &State, g: &Glyphs) -> (String, String) {
    let Some(p) = state
        .chart
        .ok()
        .and_then(|c| c.nearest(state.cursor.0, state.cursor.1))
    else {
        return (String::new(), String::new());
    };
    let names = if state.default_axes() {
        format!("{}, {}", g.delta, g.epsilon)
    } else {
        let (ax, ay) = state.scenario.axes();
        let leaf =
            |a: crate::app::axes::Axis| a.name().rsplit('.').next().unwrap_or("").to_string();
        format!("{}, {}", leaf(ax), leaf(ay))
    };
    let at = format!("({}, {})", sig4(p.delta), sig4(p.epsilon));
    (
        format!("nearest grid point ({names}) = {at}:"),
        format!("nearest grid point {at}:"),
    )
}

/// The selected heat-map layer's value at the nearest grid point ("forcing 0.5054", "amplitude 60.52 not
/// attracting", "xi_bar: none here"); None for the stability classes or before a chart.
pub fn layer_line(state: &State) -> Option<String> {
    use crate::app::scenario::LayerName;
    let layer = state.scenario.chart.layer;
    let spec = super::heatmap::LayerSpec::of(layer)?;
    let chart = state.chart.ok()?;
    let name = crate::app::tui::fields::layer_name(layer);
    let (d, e) = state.cursor;
    let p = chart.nearest(d, e)?;
    Some(match spec.value(p) {
        Some(v) if layer == LayerName::Amplitude && p.amplitude_attracting == Some(false) => {
            format!("{name} {} not attracting", sig4(v))
        }
        Some(v) => format!("{name} {}", sig4(v)),
        None => format!("{name}: none here"),
    })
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
        y_label: "",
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
