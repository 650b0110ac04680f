//! Value parsers for the CLI's compound arguments: windows `MIN:MAX`, grids `NDxNE`, sizes
//! `WxH`, points `DELTA,EPSILON`, shards `K/N` and axes `FIELD:MIN:MAX`. Negative numbers are accepted everywhere
//! (`--delta -0.25:2.5`, `--delta=-0.25:2.5`).

use crate::app::axes::Axis;
use crate::app::scenario::{MAX_GRID, MAX_PERIODS};
use std::str::FromStr;

/// Largest `render --size` width, columns.
pub const MAX_WIDTH: u16 = 1000;
/// Largest `render --size` height, rows.
pub const MAX_HEIGHT: u16 = 500;
/// Largest `curves --samples`.
pub const MAX_SAMPLES: usize = 10_000;
/// Largest `curves --n-max`.
pub const MAX_N_MAX: u32 = 50;
/// Largest `simulate --samples-per-period`.
pub const MAX_SAMPLES_PER_PERIOD: usize = 10_000;
/// Largest `simulate` output: periods x samples-per-period rows.
pub const MAX_SIMULATE_ROWS: u64 = 1_000_000;
/// Largest `simulate` output in bytes, checked before the run from the row count and the
/// widest number (`csv::NUMBER_BYTES` plus a separator per column).
pub const MAX_SIMULATE_BYTES: u64 = 128 << 20;

/// An integer in lo..=hi.
fn int_in<T>(s: &str, lo: T, hi: T) -> Result<T, String>
where
    T: FromStr + PartialOrd + std::fmt::Display + Copy,
{
    let v: T = s
        .trim()
        .parse()
        .map_err(|_| format!("`{s}` is not a whole number in {lo}..={hi}"))?;
    if lo <= v && v <= hi {
        Ok(v)
    } else {
        Err(format!("must be in {lo}..={hi} (got {s})"))
    }
}

/// `curves --samples`: 1..=[`MAX_SAMPLES`].
pub fn samples(s: &str) -> Result<usize, String> {
    int_in(s, 1, MAX_SAMPLES)
}

/// `curves --n-max`: 0..=[`MAX_N_MAX`].
pub fn n_max(s: &str) -> Result<u32, String> {
    int_in(s, 0, MAX_N_MAX)
}

/// `simulate --periods`: 1..=[`MAX_PERIODS`].
pub fn periods(s: &str) -> Result<u32, String> {
    int_in(s, 1, MAX_PERIODS)
}

/// `simulate --samples-per-period`: 1..=[`MAX_SAMPLES_PER_PERIOD`].
pub fn samples_per_period(s: &str) -> Result<usize, String> {
    int_in(s, 1, MAX_SAMPLES_PER_PERIOD)
}

/// A finite f64 >= 0.
pub fn non_negative(s: &str) -> Result<f64, String> {
    let v = number(s, "value")?;
    if v >= 0.0 {
        Ok(v)
    } else {
        Err(format!("must be >= 0 (got {s})"))
    }
}

fn number(s: &str, what: &str) -> Result<f64, String> {
    let v: f64 = s
        .trim()
        .parse()
        .map_err(|_| format!("`{s}` is not a number ({what})"))?;
    if v.is_finite() {
        Ok(v)
    } else {
        Err(format!("{what} must be finite (got {s})"))
    }
}

/// A window `MIN:MAX` with MIN < MAX.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Window(pub f64, pub f64);

impl FromStr for Window {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let (lo, hi) = s
            .split_once(':')
            .ok_or_else(|| format!("expected MIN:MAX, e.g. -0.25:2.5 (got `{s}`)"))?;
        let (lo, hi) = (number(lo, "MIN")?, number(hi, "MAX")?);
        if lo >= hi {
            Err(format!("MIN must be < MAX (got {lo}:{hi})"))
        } else if !(hi - lo).is_finite() {
            Err(format!("MAX - MIN must be finite (got {lo:e}:{hi:e})"))
        } else {
            Ok(Window(lo, hi))
        }
    }
}

fn pair<T: FromStr>(s: &str, seps: &[char], shape: &str) -> Result<(T, T), String> {
    let (a, b) = s
        .split_once(|c| seps.contains(&c))
        .ok_or_else(|| format!("expected {shape} (got `{s}`)"))?;
    let a = a
        .trim()
        .parse()
        .map_err(|_| format!("expected {shape} (got `{s}`)"))?;
    let b = b
        .trim()
        .parse()
        .map_err(|_| format!("expected {shape} (got `{s}`)"))?;
    Ok((a, b))
}

/// A chart grid `NDxNE` (N_delta by N_epsilon points, endpoints included).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Grid(pub usize, pub usize);

impl FromStr for Grid {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let (a, b) = pair(s, &['x', 'X'], "NDxNE, e.g. 200x100")?;
        for n in [a, b] {
            if !(2..=MAX_GRID).contains(&n) {
                return Err(format!(
                    "each grid size must be in 2..={MAX_GRID} (got `{s}`)"
                ));
            }
        }
        Ok(Grid(a, b))
    }
}

/// A terminal size `WxH` in columns and rows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Size(pub u16, pub u16);

impl FromStr for Size {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let (w, h): (u16, u16) = pair(s, &['x', 'X'], "WxH, e.g. 120x40")?;
        if !(1..=MAX_WIDTH).contains(&w) || !(1..=MAX_HEIGHT).contains(&h) {
            return Err(format!(
                "the size must be at most {MAX_WIDTH}x{MAX_HEIGHT} (and at least 1x1; got `{s}`)"
            ));
        }
        Ok(Size(w, h))
    }
}

/// A figure size `WxH` in pixels.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PxSize(pub u32, pub u32);

impl FromStr for PxSize {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let (w, h): (u32, u32) = pair(s, &['x', 'X'], "WxH in px, e.g. 1200x800")?;
        let range = crate::app::figure::SIZE_RANGE;
        if !range.contains(&w) || !range.contains(&h) {
            return Err(format!(
                "each side must be in {}..={} px (got `{s}`)",
                range.start(),
                range.end()
            ));
        }
        Ok(PxSize(w, h))
    }
}

/// A multi-panel figure's layout `ROWSxCOLS` (e.g. `1x3`: three panels side by side).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PanelLayout(pub usize, pub usize);

impl FromStr for PanelLayout {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let (r, c): (usize, usize) = pair(s, &['x', 'X'], "ROWSxCOLS, e.g. 1x3 or 2x2")?;
        let max = crate::app::figure::MAX_PANELS;
        if r == 0 || c == 0 || r * c > max {
            return Err(format!("ROWSxCOLS needs 1 to {max} cells (got `{s}`)"));
        }
        Ok(PanelLayout(r, c))
    }
}

/// A chart point `DELTA,EPSILON`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Point(pub f64, pub f64);

impl FromStr for Point {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let (d, e) = s
            .split_once(',')
            .ok_or_else(|| format!("expected DELTA,EPSILON, e.g. 0.7,0.02 (got `{s}`)"))?;
        Ok(Point(number(d, "DELTA")?, number(e, "EPSILON")?))
    }
}

/// A chart axis with its window, `FIELD:MIN:MAX` (e.g. `amplitude:0.05:1`,
/// `body.c_psi:0:0.05`, `delta:-0.25:2.5`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AxisWindow(pub Axis, pub Window);

impl FromStr for AxisWindow {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let (field, window) = s
            .split_once(':')
            .ok_or_else(|| format!("expected FIELD:MIN:MAX, e.g. amplitude:0.05:1 (got `{s}`)"))?;
        Ok(AxisWindow(field.parse()?, window.parse()?))
    }
}

/// A shard `K/N` of a chart: K from 0, K < N.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard(pub usize, pub usize);

impl FromStr for Shard {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let (k, n): (usize, usize) = pair(s, &['/'], "K/N with 0 <= K < N, e.g. 0/4")?;
        if n == 0 || k >= n {
            return Err(format!("expected K/N with 0 <= K < N (got `{s}`)"));
        }
        Ok(Shard(k, n))
    }
}

/// A figure file path ending in `.svg` or `.png`.
pub fn figure_path(s: &str) -> Result<std::path::PathBuf, String> {
    let p = std::path::PathBuf::from(s);
    match crate::app::figure::Format::of_path(&p) {
        Some(_) => Ok(p),
        None => Err(format!(
            "the figure file must end in .svg or .png (got `{s}`)"
        )),
    }
}

/// A finite f64 (rejects NaN and infinities at the command line).
pub fn finite(s: &str) -> Result<f64, String> {
    number(s, "value")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn windows_grids_sizes_points() {
        assert_eq!("-0.25:2.5".parse(), Ok(Window(-0.25, 2.5)));
        assert_eq!("-1:-0.5".parse(), Ok(Window(-1.0, -0.5)));
        assert!("1:1".parse::<Window>().is_err());
        assert!("2.5".parse::<Window>().is_err());
        assert!("nan:1".parse::<Window>().is_err());
        assert_eq!("200x100".parse(), Ok(Grid(200, 100)));
        assert!("200".parse::<Grid>().is_err());
        assert!("-2x3".parse::<Grid>().is_err());
        assert!("0x0".parse::<Grid>().is_err());
        assert!("2001x2".parse::<Grid>().is_err());
        assert!("65535x65535".parse::<Size>().is_err());
        assert!("-1e308:1e308".parse::<Window>().is_err());
        assert_eq!(samples("0").unwrap_err(), "must be in 1..=10000 (got 0)");
        assert!(n_max("1000").is_err());
        assert_eq!("120x40".parse(), Ok(Size(120, 40)));
        assert_eq!("0.7,-0.02".parse(), Ok(Point(0.7, -0.02)));
        assert_eq!(
            "amplitude:0.05:1".parse(),
            Ok(AxisWindow(Axis::Amplitude, Window(0.05, 1.0)))
        );
        assert_eq!(
            "delta:-0.25:2.5".parse(),
            Ok(AxisWindow(Axis::Delta, Window(-0.25, 2.5)))
        );
        let c: AxisWindow = "body.c_psi:0:0.05".parse().unwrap();
        assert_eq!((c.0.name(), c.1), ("body.c_psi", Window(0.0, 0.05)));
        assert!("body.nope:0:1".parse::<AxisWindow>().is_err());
        assert!("omega:1".parse::<AxisWindow>().is_err());
        assert!("omega".parse::<AxisWindow>().is_err());
        assert_eq!("1200x800".parse(), Ok(PxSize(1200, 800)));
        assert!("10x10".parse::<PxSize>().is_err());
        assert!("1200".parse::<PxSize>().is_err());
        assert_eq!("0/1".parse(), Ok(Shard(0, 1)));
        assert_eq!("6/7".parse(), Ok(Shard(6, 7)));
        assert!("7/7".parse::<Shard>().is_err());
        assert!("0/0".parse::<Shard>().is_err());
        assert!("-1/3".parse::<Shard>().is_err());
        assert!("1".parse::<Shard>().is_err());
        assert!(finite("inf").is_err());
        assert_eq!(finite("-0.25"), Ok(-0.25));
    }
}
