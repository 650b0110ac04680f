//! The CSV formats of `sleigh-roll chart` and `sleigh-roll simulate`, shared by the CLI and
//! the explorer's export (`e`), so both write the same columns.

use crate::analysis::chart::ChartPoint;
use crate::analysis::response::Trajectory;
use crate::app::scenario::LayerName;
use rayon::prelude::*;
use std::io::{self, Write};

/// The column names of an optional chart layer (none for the stability and max |lambda|
/// layers, which the fixed columns already hold).
pub fn layer_columns(l: LayerName) -> &'static [&'static str] {
    match l {
        LayerName::Stability | LayerName::MaxAbs => &[],
        LayerName::XiBar => &["xi_bar"],
        LayerName::Forcing => &["forcing"],
        LayerName::Amplitude => &["amplitude", "amplitude_attracting"],
        LayerName::Full => &["full_class", "full_max_abs", "orbits"],
        LayerName::Roll => &["roll_max_abs_psi", "settled_class"],
        LayerName::Agreement => &["agreement"],
    }
}

/// Append `,FIELD` for each of [`layer_columns`] at one point (empty where undefined).
fn write_layer_fields(out: &mut Vec<u8>, p: &ChartPoint, l: LayerName) -> io::Result<()> {
    let full = p.full.as_ref();
    match l {
        LayerName::Stability | LayerName::MaxAbs => Ok(()),
        LayerName::XiBar => num_field(out, p.xi_bar),
        LayerName::Forcing => num_field(out, p.forcing),
        LayerName::Amplitude => {
            num_field(out, p.amplitude)?;
            text(
                out,
                p.amplitude_attracting
                    .map(|b| if b { "true" } else { "false" }),
            )
        }
        LayerName::Full => {
            text(out, full.map(|f| f.class_str()))?;
            num_field(out, full.and_then(|f| f.max_abs))?;
            match full {
                Some(f) => write!(out, ",{}", f.orbits),
                None => out.write_all(b","),
            }
        }
        LayerName::Roll => {
            num_field(out, full.and_then(|f| f.roll_max_abs_psi))?;
            text(out, full.map(|f| f.settled.as_str()))
        }
        LayerName::Agreement => text(out, full.and_then(|f| f.agreement).map(|a| a.as_str())),
    }
}

/// `,x` (plain decimal) or `,` where undefined.
fn num_field(out: &mut Vec<u8>, v: Option<f64>) -> io::Result<()> {
    match v {
        Some(x) => {
            out.push(b',');
            write_plain(out, x);
            Ok(())
        }
        None => out.write_all(b","),
    }
}

/// `x` exactly as `{}` (f64's Display) writes it: the shortest digits that round-trip, in plain
/// decimal without an exponent (`1`, `0.0001`, `1000000000000000000000`), `-` for negatives;
/// zero, infinities, NaN and possible ties (below) through Display itself. The digits come
/// from `ryu` (several times faster than the standard formatting). Where x lies exactly halfway
/// between two shortest candidates, ryu rounds to even and Display away from zero: such a tie
/// needs an exact decimal expansion of at most 18 significant digits. x = m 2^-k (m odd) has
/// the digits of m 5^k, about 0.30103 bits(m) + 0.69897 k of them, so only short mantissas,
/// integers and |x| beyond about 2^46 can tie; those go through Display.
pub fn write_plain(out: &mut Vec<u8>, x: f64) {
    if x != 0.0 && x.abs() < 9007199254740992.0 && (x as i64) as f64 == x {
        // An integer below 2^53 (a chart's max |lambda| = 1 on the unit circle): Display
        // writes its digits without a point.
        let n = x as i64;
        if n < 0 {
            out.push(b'-');
        }
        let mut digits = [0u8; 20];
        let mut m = n.unsigned_abs();
        let mut i = digits.len();
        while m > 0 {
            i -= 1;
            digits[i] = b'0' + (m % 10) as u8;
            m /= 10;
        }
        out.extend_from_slice(&digits[i..]);
        return;
    }
    if x == 0.0 || !x.is_finite() || may_tie(x) {
        let _ = write!(out, "{x}");
        return;
    }
    // ryu's digits straight into `out` (at most 24 bytes).
    let at = out.len();
    out.reserve(24);
    // SAFETY: x is finite (checked above) and `out` has 24 bytes of spare capacity from `at`,
    // the most ryu writes; the `n` bytes it wrote are initialised when the length covers them.
    let n = unsafe {
        let n = ryu::raw::format64(x, out.as_mut_ptr().add(at));
        out.set_len(at + n);
        n
    };
    // An exponent (`e-7`, `e16`, at most `e-324`) is within the last 5 bytes.
    if !out[at + n.saturating_sub(5)..].contains(&b'e') {
        // Plain decimal with a fractional part: Display's form already.
        return;
    }
    let mut text = [0u8; 24];
    text[..n].copy_from_slice(&out[at..]);
    out.truncate(at);
    let s = &text[..n];
    let (neg, s) = match s.split_first() {
        Some((b'-', rest)) => (true, rest),
        _ => (false, s),
    };
    // s = mantissa [e exponent]; the mantissa has at most one '.'.
    let (mantissa, exp) = match s.iter().position(|&c| c == b'e') {
        Some(i) => {
            let e = std::str::from_utf8(&s[i + 1..])
                .ok()
                .and_then(|e| e.parse::<i32>().ok())
                .unwrap_or(0);
            (&s[..i], e)
        }
        None => (s, 0),
    };
    let point = mantissa
        .iter()
        .position(|&c| c == b'.')
        .unwrap_or(mantissa.len());
    let mut digits = [0u8; 32];
    let mut n = 0;
    for &c in mantissa.iter().filter(|&&c| c != b'.') {
        digits[n] = c;
        n += 1;
    }
    // value = 0.d1 d2 ... dn x 10^pos, without leading or trailing zeros.
    let mut pos = point as i32 + exp;
    let lead = digits[..n].iter().take_while(|&&c| c == b'0').count();
    pos -= lead as i32;
    let trail = digits[lead..n]
        .iter()
        .rev()
        .take_while(|&&c| c == b'0')
        .count();
    let d = &digits[lead..n - trail];
    if neg {
        out.push(b'-');
    }
    if pos <= 0 {
        out.extend_from_slice(b"0.");
        out.extend(std::iter::repeat_n(b'0', (-pos) as usize));
        out.extend_from_slice(d);
    } else if pos as usize >= d.len() {
        out.extend_from_slice(d);
        out.extend(std::iter::repeat_n(b'0', pos as usize - d.len()));
    } else {
        out.extend_from_slice(&d[..pos as usize]);
        out.push(b'.');
        out.extend_from_slice(&d[pos as usize..]);
    }
}

/// Whether the exact value of x (finite, nonzero) has at most about 20 significant decimal
/// digits (see [`write_plain`]).
fn may_tie(x: f64) -> bool {
    let bits = x.abs().to_bits();
    let field = (bits >> 52) as i32;
    let frac = bits & ((1u64 << 52) - 1);
    let (m, e) = if field == 0 {
        (frac, -1074)
    } else {
        (frac | (1u64 << 52), field - 1075)
    };
    let tz = m.trailing_zeros();
    let (m, e) = (m >> tz, e + tz as i32);
    if e >= 0 {
        return true;
    }
    let m_bits = (64 - m.leading_zeros()) as f64;
    let log10_5 = 1.0 - std::f64::consts::LOG10_2;
    m_bits * std::f64::consts::LOG10_2 + (-e) as f64 * log10_5 <= 21.0
}

/// `,s` or `,` where undefined.
fn text(out: &mut Vec<u8>, v: Option<&str>) -> io::Result<()> {
    out.write_all(b",")?;
    out.write_all(v.unwrap_or("").as_bytes())
}

/// Rows formatted per parallel task (the formatting of 80,000 rows took about as long as
/// their computation on one thread).
const ROWS_PER_TASK: usize = 2048;

/// Rows formatted before they are written (bounds the memory of the formatted text).
const ROWS_PER_WINDOW: usize = 16 * ROWS_PER_TASK;

/// `delta,epsilon,max_abs,class[,LAYER...]`, one row per point in the given order; the
/// amplitude layer adds `amplitude_attracting` after `amplitude`, the full-model layers
/// `full_class,full_max_abs,orbits` (full; `orbits`: how many distinct periodic orbits were
/// found), `roll_max_abs_psi,settled_class` (roll) and `agreement`;
/// a missing value is an empty field.
pub fn write_chart<W: Write>(
    out: &mut W,
    points: &[ChartPoint],
    layers: &[LayerName],
    header: bool,
) -> io::Result<()> {
    write_chart_axes(out, ("delta", "epsilon"), points, layers, header)
}

/// [`write_chart`] over other chart axes: the header starts with the two axis names
/// (`amplitude,omega,max_abs,class`, ...), the rows with each point's x and y.
pub fn write_chart_axes<W: Write>(
    out: &mut W,
    (x, y): (&str, &str),
    points: &[ChartPoint],
    layers: &[LayerName],
    header: bool,
) -> io::Result<()> {
    if header {
        write!(out, "{x},{y},max_abs,class")?;
        for l in layers {
            for c in layer_columns(*l) {
                write!(out, ",{c}")?;
            }
        }
        writeln!(out)?;
    }
    for window in points.chunks(ROWS_PER_WINDOW) {
        let parts: Vec<io::Result<Vec<u8>>> = window
            .par_chunks(ROWS_PER_TASK)
            .map(|rows| {
                let mut buf = Vec::with_capacity(rows.len() * (80 + 24 * layers.len()));
                // A row-major grid repeats y along each row: its digits are formed once.
                let mut y_text = (None, Vec::new());
                for p in rows {
                    write_plain(&mut buf, p.delta);
                    buf.push(b',');
                    if y_text.0 != Some(p.epsilon.to_bits()) {
                        y_text.1.clear();
                        write_plain(&mut y_text.1, p.epsilon);
                        y_text.0 = Some(p.epsilon.to_bits());
                    }
                    buf.extend_from_slice(&y_text.1);
                    buf.push(b',');
                    if let Some(m) = p.max_abs {
                        write_plain(&mut buf, m);
                    }
                    buf.push(b',');
                    buf.write_all(p.class.as_str().as_bytes())?;
                    for l in layers {
                        write_layer_fields(&mut buf, p, *l)?;
                    }
                    buf.write_all(b"\n")?;
                }
                Ok(buf)
            })
            .collect();
        for part in parts {
            out.write_all(&part?)?;
        }
    }
    Ok(())
}

/// A number of a time series in shortest round-trip form: `{}` (plain decimal) where that is
/// short, `{:e}` (exponent) for |x| below 1e-5 or from 1e16 on, where the plain decimal would
/// spell out hundreds of zeros (1e-300). At most [`NUMBER_BYTES`] bytes.
pub struct Short(pub f64);

/// The longest [`Short`]: sign, 17 significant digits, point and exponent `e-308`, or
/// `-0.0000` and 17 digits.
pub const NUMBER_BYTES: usize = 25;

impl std::fmt::Display for Short {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let a = self.0.abs();
        if a == 0.0 || (1e-5..1e16).contains(&a) || !a.is_finite() {
            write!(f, "{}", self.0)
        } else {
            write!(f, "{:e}", self.0)
        }
    }
}

/// `tau,psi,psi_dot` of a linear roll trajectory (`simulate --model homogeneous|forced`),
/// numbers as [`Short`].
pub fn write_roll<W: Write>(out: &mut W, tr: &Trajectory) -> io::Result<()> {
    writeln!(out, "tau,psi,psi_dot")?;
    for k in 0..tr.tau.len() {
        writeln!(
            out,
            "{},{},{}",
            Short(tr.tau[k]),
            Short(tr.psi[k]),
            Short(tr.psi_dot[k])
        )?;
    }
    Ok(())
}

/// `tau,psi,psi_dot,t,u,theta_dot` of the full nonlinear sleigh (`simulate --model
/// nonlinear`): the roll at the samples, time t (s), forward speed u (m/s), yaw rate (rad/s);
/// numbers as [`Short`].
pub fn write_nonlinear<W: Write>(
    out: &mut W,
    roll: &Trajectory,
    t: &[f64],
    u: &[f64],
    theta_dot: &[f64],
) -> io::Result<()> {
    writeln!(out, "tau,psi,psi_dot,t,u,theta_dot")?;
    let n = t
        .len()
        .min(u.len())
        .min(theta_dot.len())
        .min(roll.tau.len());
    for k in 0..n {
        writeln!(
            out,
            "{},{},{},{},{},{}",
            Short(roll.tau[k]),
            Short(roll.psi[k]),
            Short(roll.psi_dot[k]),
            Short(t[k]),
            Short(u[k]),
            Short(theta_dot[k])
        )?;
    }
    Ok(())
}
