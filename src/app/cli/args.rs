//! Value parsers for the CLI's compound arguments: windows `MIN:MAX`, grids `NDxNE`, sizes
//! `WxH` and points `DELTA,EPSILON`. Negative numbers are accepted everywhere
//! (`--delta -0.25:2.5`, `--delta=-0.25:2.5`).

use std::str::FromStr;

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
        if lo < hi {
            Ok(Window(lo, hi))
        } else {
            Err(format!("MIN must be < MAX (got {lo}:{hi})"))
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
        Ok(Grid(a, b))
    }
}

/// A terminal size `WxH` in columns and rows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Size(pub u16, pub u16);

impl FromStr for Size {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let (w, h) = pair(s, &['x', 'X'], "WxH, e.g. 120x40")?;
        Ok(Size(w, h))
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
        assert_eq!("120x40".parse(), Ok(Size(120, 40)));
        assert_eq!("0.7,-0.02".parse(), Ok(Point(0.7, -0.02)));
        assert!(finite("inf").is_err());
        assert_eq!(finite("-0.25"), Ok(-0.25));
    }
}
