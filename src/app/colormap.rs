//! Colour maps for continuous chart layers (heat maps of max |lambda|, xi_bar, the forcing
//! coefficient of Fig. 7, the response amplitude of Fig. 9, ...), shared by the terminal
//! explorer and the figure export. No terminal types: a [`ColorMap`] turns a value into a
//! position `t` in [0, 1] (linear or log10 scale, saturating at both ends) and into RGB from a
//! perceptually uniform, colour-blind-safe gradient of the `colorous` crate (viridis or
//! cividis). It also gives the ticks of a colour bar and the quantisations a display needs:
//! the xterm 256-colour index, a 16-colour ANSI index and an ordered-dither density ramp for
//! displays without colour.

use crate::analysis::floquet::Class;
use crate::analysis::full_floquet::Agreement;
use std::fmt;

/// An sRGB colour, 8 bits per channel.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Rgb {
    /// Red.
    pub r: u8,
    /// Green.
    pub g: u8,
    /// Blue.
    pub b: u8,
}

impl Rgb {
    /// Relative luminance in [0, 1] (Rec. 709 weights on the gamma-encoded channels, enough to
    /// choose a readable black or white glyph on top of the colour).
    pub fn luminance(self) -> f64 {
        (0.2126 * self.r as f64 + 0.7152 * self.g as f64 + 0.0722 * self.b as f64) / 255.0
    }

    /// `#rrggbb`.
    pub fn hex(self) -> String {
        format!("#{:02x}{:02x}{:02x}", self.r, self.g, self.b)
    }
}

/// How values map onto the bar.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Scale {
    /// `t` linear in the value.
    #[default]
    Linear,
    /// `t` linear in log10 of the value (for quantities spanning decades); values <= 0 saturate
    /// at the low end.
    Log10,
}

/// The gradient.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Palette {
    /// Viridis (matplotlib's default; perceptually uniform, colour-blind safe).
    #[default]
    Viridis,
    /// Cividis (optimised for colour-vision deficiency).
    Cividis,
}

impl Palette {
    fn gradient(self) -> colorous::Gradient {
        match self {
            Palette::Viridis => colorous::VIRIDIS,
            Palette::Cividis => colorous::CIVIDIS,
        }
    }
}

/// Where a value falls relative to the map's range.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Position {
    /// Below the range (or <= 0 on a log scale): drawn with the low-end colour, marked saturated.
    Below,
    /// Inside the range at `t` in [0, 1].
    Inside(f64),
    /// Above the range: drawn with the high-end colour, marked saturated.
    Above,
}

impl Position {
    /// The bar position in [0, 1] (0 below, 1 above).
    pub fn t(self) -> f64 {
        match self {
            Position::Below => 0.0,
            Position::Inside(t) => t,
            Position::Above => 1.0,
        }
    }

    /// True outside the range.
    pub fn saturated(self) -> bool {
        !matches!(self, Position::Inside(_))
    }
}

/// Why a map cannot be built.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum ColorMapError {
    /// The range is not finite or not increasing.
    #[error("colour map range must be finite with min < max (got {0} .. {1})")]
    BadRange(f64, f64),
    /// A log10 scale needs a positive range.
    #[error("a log10 colour map needs 0 < min (got {0})")]
    NonPositiveLog(f64),
}

/// A colour map over the value range [lo, hi].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ColorMap {
    lo: f64,
    hi: f64,
    scale: Scale,
    palette: Palette,
}

/// A tick of a colour bar.
#[derive(Debug, Clone, PartialEq)]
pub struct Tick {
    /// Value at the tick (in the quantity's units, not its log).
    pub value: f64,
    /// Position along the bar in [0, 1].
    pub t: f64,
    /// Label, e.g. `0.25`, `1e-3`.
    pub label: String,
}

/// Summary of how many values fell outside a map's range (for saturation marks on the bar).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Saturation {
    /// Values below the range.
    pub below: usize,
    /// Values above the range.
    pub above: usize,
}

impl ColorMap {
    /// A map over [lo, hi] (finite, lo < hi; lo > 0 on a log10 scale).
    pub fn new(lo: f64, hi: f64, scale: Scale, palette: Palette) -> Result<Self, ColorMapError> {
        if !(lo.is_finite() && hi.is_finite() && lo < hi) {
            return Err(ColorMapError::BadRange(lo, hi));
        }
        if scale == Scale::Log10 && lo <= 0.0 {
            return Err(ColorMapError::NonPositiveLog(lo));
        }
        Ok(Self {
            lo,
            hi,
            scale,
            palette,
        })
    }

    /// A map over the finite values (the positive ones on a log10 scale) between the quantiles
    /// `q` and `1 - q` (`q` in [0, 0.5); 0 takes min and max), so that a few extreme values (a
    /// divergence such as the forcing coefficient's at delta = 1/4) saturate instead of
    /// flattening the rest of the map. A single distinct value gets a small range around it.
    /// None when there is no usable value.
    pub fn from_values(
        values: impl IntoIterator<Item = f64>,
        scale: Scale,
        palette: Palette,
        q: f64,
    ) -> Option<Self> {
        let mut v: Vec<f64> = values
            .into_iter()
            .filter(|x| x.is_finite() && (scale == Scale::Linear || *x > 0.0))
            .collect();
        if v.is_empty() {
            return None;
        }
        v.sort_by(f64::total_cmp);
        let q = if q.is_finite() {
            q.clamp(0.0, 0.49)
        } else {
            0.0
        };
        let at = |f: f64| v[((v.len() - 1) as f64 * f).round() as usize];
        let (mut lo, mut hi) = (at(q), at(1.0 - q));
        if lo >= hi {
            (lo, hi) = (v[0], v[v.len() - 1]);
        }
        if lo >= hi {
            (lo, hi) = match scale {
                Scale::Linear => {
                    let pad = (lo.abs() * 1e-3).max(1e-12);
                    (lo - pad, hi + pad)
                }
                Scale::Log10 => (lo / 1.01, hi * 1.01),
            };
        }
        Self::new(lo, hi, scale, palette).ok()
    }

    /// Lower end of the range.
    pub fn lo(&self) -> f64 {
        self.lo
    }

    /// Upper end of the range.
    pub fn hi(&self) -> f64 {
        self.hi
    }

    /// The scale.
    pub fn scale(&self) -> Scale {
        self.scale
    }

    /// The palette.
    pub fn palette(&self) -> Palette {
        self.palette
    }

    fn map(&self, v: f64) -> f64 {
        match self.scale {
            Scale::Linear => v,
            Scale::Log10 => v.log10(),
        }
    }

    /// Where `v` falls; None for NaN (an undefined value has no colour).
    pub fn position(&self, v: f64) -> Option<Position> {
        if v.is_nan() {
            return None;
        }
        if self.scale == Scale::Log10 && v <= 0.0 {
            return Some(Position::Below);
        }
        if v < self.lo {
            return Some(Position::Below);
        }
        if v > self.hi {
            return Some(Position::Above);
        }
        let (a, b) = (self.map(self.lo), self.map(self.hi));
        Some(Position::Inside(
            ((self.map(v) - a) / (b - a)).clamp(0.0, 1.0),
        ))
    }

    /// The value at bar position `t` in [0, 1] (inverse of [`ColorMap::position`]).
    pub fn value_at(&self, t: f64) -> f64 {
        let t = t.clamp(0.0, 1.0);
        let (a, b) = (self.map(self.lo), self.map(self.hi));
        let m = a + t * (b - a);
        match self.scale {
            Scale::Linear => m,
            Scale::Log10 => 10f64.powf(m),
        }
    }

    /// The colour at bar position `t` (clamped to [0, 1]).
    pub fn rgb_at(&self, t: f64) -> Rgb {
        let t = if t.is_finite() {
            t.clamp(0.0, 1.0)
        } else {
            0.0
        };
        let c = self.palette.gradient().eval_continuous(t);
        Rgb {
            r: c.r,
            g: c.g,
            b: c.b,
        }
    }

    /// The colour of `v` (saturating at the ends); None for NaN.
    pub fn rgb(&self, v: f64) -> Option<Rgb> {
        self.position(v).map(|p| self.rgb_at(p.t()))
    }

    /// How many of `values` lie below and above the range (NaN ignored).
    pub fn saturation(&self, values: impl IntoIterator<Item = f64>) -> Saturation {
        let mut s = Saturation::default();
        for v in values {
            match self.position(v) {
                Some(Position::Below) => s.below += 1,
                Some(Position::Above) => s.above += 1,
                _ => {}
            }
        }
        s
    }

    /// At most about `max_n` ticks for a colour bar, at "nice" values inside the range:
    /// 1, 2, 5 x 10^k on a linear scale; whole decades on a log10 scale (every k-th decade when
    /// there are many; 1, 2, 5 within a decade when the range spans less than one).
    pub fn ticks(&self, max_n: usize) -> Vec<Tick> {
        let max_n = max_n.max(2);
        let mk = |value: f64, label: String| Tick {
            value,
            t: self.position(value).map(Position::t).unwrap_or(0.0),
            label,
        };
        match self.scale {
            Scale::Linear => {
                let vs = nice_ticks(self.lo, self.hi, max_n);
                let step = if vs.len() > 1 {
                    vs[1] - vs[0]
                } else {
                    self.hi - self.lo
                };
                vs.into_iter().map(|v| mk(v, tick_label(v, step))).collect()
            }
            Scale::Log10 => {
                let (a, b) = (self.lo.log10(), self.hi.log10());
                let (k0, k1) = (a.ceil() as i64, b.floor() as i64);
                if k1 - k0 >= 1 {
                    let every = ((k1 - k0) as usize / max_n + 1) as i64;
                    (k0..=k1)
                        .filter(|k| k.rem_euclid(every) == 0)
                        .map(|k| mk(10f64.powi(k as i32), decade_label(k)))
                        .collect()
                } else {
                    // Less than a decade: 1, 2, 5 x 10^k (or the linear ticks when even those
                    // are too sparse).
                    let mut vs: Vec<f64> = Vec::new();
                    for k in (a.floor() as i64)..=(b.ceil() as i64) {
                        for m in [1.0, 2.0, 5.0] {
                            let v = m * 10f64.powi(k as i32);
                            if v >= self.lo && v <= self.hi {
                                vs.push(v);
                            }
                        }
                    }
                    if vs.len() < 2 {
                        vs = nice_ticks(self.lo, self.hi, max_n);
                    }
                    vs.into_iter().map(|v| mk(v, short_number(v))).collect()
                }
            }
        }
    }
}

impl fmt::Display for ColorMap {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let s = match self.scale {
            Scale::Linear => "linear",
            Scale::Log10 => "log10",
        };
        write!(
            f,
            "{} .. {} ({s})",
            short_number(self.lo),
            short_number(self.hi)
        )
    }
}

/// "Nice" values (1, 2, 5 x 10^k steps) inside [lo, hi], at most about `max_n` of them; empty
/// for an empty or non-finite range.
pub fn nice_ticks(lo: f64, hi: f64, max_n: usize) -> Vec<f64> {
    if hi.partial_cmp(&lo) != Some(std::cmp::Ordering::Greater)
        || !lo.is_finite()
        || !hi.is_finite()
        || max_n == 0
    {
        return Vec::new();
    }
    let span = hi - lo;
    let raw = if span.is_finite() {
        span / max_n as f64
    } else {
        // Halves where hi - lo overflows (ends near +-f64::MAX).
        (hi / 2.0 - lo / 2.0) / max_n as f64 * 2.0
    };
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * mag);
    if !(step.is_finite() && step > 0.0) {
        return Vec::new();
    }
    let first = (lo / step).ceil() as i64;
    let last = (hi / step).floor() as i64;
    if last - first > 1000 {
        return Vec::new();
    }
    (first..=last)
        .map(|k| {
            let v = k as f64 * step;
            if v.abs() < step * 1e-9 { 0.0 } else { v }
        })
        .collect()
}

/// A tick label with as many decimals as the spacing `step` needs.
pub fn tick_label(v: f64, step: f64) -> String {
    let dec = if step > 0.0 {
        (-step.log10().floor()).clamp(0.0, 6.0) as usize
    } else {
        2
    };
    if v.abs() >= 1e5 || (v != 0.0 && v.abs() < 1e-4 && dec > 5) {
        return format!("{v:.0e}");
    }
    format!("{v:.dec$}")
}

/// 10^k as a short label: `1`, `10`, `100`, `0.1`, `0.01`, else `1e-3`, `1e4`.
fn decade_label(k: i64) -> String {
    match k {
        -2..=2 => short_number(10f64.powi(k as i32)),
        _ => format!("1e{k}"),
    }
}

/// A number in at most about 6 characters (3 significant digits).
fn short_number(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let a = v.abs();
    if (1e-2..1e4).contains(&a) {
        let dec = (2 - a.log10().floor() as i32).clamp(0, 4) as usize;
        let s = format!("{v:.dec$}");
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    } else {
        let s = format!("{v:.1e}");
        s.replace(".0e", "e")
    }
}

/// The 4x4 Bayer matrix of ordered dithering (thresholds 0..15).
const BAYER4: [[u8; 4]; 4] = [[0, 8, 2, 10], [12, 4, 14, 6], [3, 11, 1, 9], [15, 7, 13, 5]];

/// Ordered dithering: is dot (px, py) of a density `t` in [0, 1] on? About `t` of the dots in any
/// 4x4 block are on, spread evenly, so a monochrome display shows `t` as a grey level.
pub fn dither(t: f64, px: usize, py: usize) -> bool {
    (BAYER4[py % 4][px % 4] as f64) < t.clamp(0.0, 1.0) * 16.0
}

/// The density ramp of text-only displays, from empty to full.
pub const ASCII_RAMP: &str = " .:-=+*#%@";

/// The character of the [`ASCII_RAMP`] for `t` in [0, 1].
pub fn ascii_level(t: f64) -> char {
    let n = ASCII_RAMP.len() - 1;
    let i = (t.clamp(0.0, 1.0) * n as f64).round() as usize;
    ASCII_RAMP.as_bytes()[i.min(n)] as char
}

/// The nearest colour of the xterm 256-colour palette (the 6x6x6 cube 16..=231 or the grey ramp
/// 232..=255), by squared distance in RGB.
pub fn xterm256(c: Rgb) -> u8 {
    const LEVELS: [u8; 6] = [0, 95, 135, 175, 215, 255];
    let near = |v: u8| -> usize {
        (0..6)
            .min_by_key(|&i| (LEVELS[i] as i32 - v as i32).abs())
            .unwrap_or(0)
    };
    let (ri, gi, bi) = (near(c.r), near(c.g), near(c.b));
    let cube = Rgb {
        r: LEVELS[ri],
        g: LEVELS[gi],
        b: LEVELS[bi],
    };
    let grey_i = ((c.r as u32 + c.g as u32 + c.b as u32) / 3).saturating_sub(3) / 10;
    let grey_i = grey_i.min(23) as u8;
    let gv = 8 + 10 * grey_i;
    let grey = Rgb {
        r: gv,
        g: gv,
        b: gv,
    };
    let d = |a: Rgb| -> i32 {
        let (dr, dg, db) = (
            a.r as i32 - c.r as i32,
            a.g as i32 - c.g as i32,
            a.b as i32 - c.b as i32,
        );
        dr * dr + dg * dg + db * db
    };
    if d(grey) < d(cube) {
        232 + grey_i
    } else {
        16 + 36 * ri as u8 + 6 * gi as u8 + bi as u8
    }
}

/// The coarse map of 16-colour terminals: ANSI colour indices (0..=15) in viridis order,
/// dark purple-blue to yellow. Eight steps: the same bar, quantised.
pub const ANSI16_RAMP: [u8; 8] = [5, 4, 12, 6, 14, 2, 10, 11];

/// The [`ANSI16_RAMP`] index colour for `t` in [0, 1].
pub fn ansi16(t: f64) -> u8 {
    let n = ANSI16_RAMP.len();
    let i = (t.clamp(0.0, 1.0) * n as f64).floor() as usize;
    ANSI16_RAMP[i.min(n - 1)]
}

/// The heat-map ramp of 16-colour terminals, ordered by lightness: ANSI colour indices whose
/// xterm default colours ([`xterm16`]) rise strictly in relative luminance ([`Rgb::relative_luminance`]),
/// from blue (0.06) through light blue, green, cyan, yellow, bright green and bright cyan to bright
/// yellow (0.93): a dark-to-light bar like viridis. No magenta (the explorer draws the
/// xi_bar = 0 locus over heat maps in bright magenta, which this ramp never uses), no black or
/// white (a terminal's background).
pub const ANSI16_LIGHTNESS_RAMP: [u8; 8] = [4, 12, 2, 6, 3, 10, 14, 11];

/// The [`ANSI16_LIGHTNESS_RAMP`] index colour for `t` in [0, 1].
pub fn ansi16_by_lightness(t: f64) -> u8 {
    let n = ANSI16_LIGHTNESS_RAMP.len();
    let i = (t.clamp(0.0, 1.0) * n as f64).floor() as usize;
    ANSI16_LIGHTNESS_RAMP[i.min(n - 1)]
}

/// xterm's default RGB for an ANSI colour index (0..=15; larger indices give white).
pub fn xterm16(index: u8) -> Rgb {
    XTERM16.get(index as usize).copied().unwrap_or(XTERM16[15])
}

impl Rgb {
    /// WCAG relative luminance in [0, 1]: the sRGB channels linearised, then weighted
    /// 0.2126 / 0.7152 / 0.0722 (what "lighter" means for ordering a ramp).
    pub fn relative_luminance(self) -> f64 {
        let lin = |c: u8| {
            let v = c as f64 / 255.0;
            if v <= 0.04045 {
                v / 12.92
            } else {
                ((v + 0.055) / 1.055).powf(2.4)
            }
        };
        0.2126 * lin(self.r) + 0.7152 * lin(self.g) + 0.0722 * lin(self.b)
    }
}

/// The class palettes a theme can name (`okabe-ito`, the default).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ClassTheme {
    /// Okabe and Ito's colour-blind-safe set ([`ClassPalette::OKABE_ITO`]).
    #[default]
    OkabeIto,
}

impl ClassTheme {
    /// Every theme, in the order a picker lists them.
    pub const ALL: [ClassTheme; 1] = [ClassTheme::OkabeIto];

    /// The theme's name in a configuration file.
    pub fn name(self) -> &'static str {
        match self {
            ClassTheme::OkabeIto => "okabe-ito",
        }
    }

    /// The theme of a name (as [`ClassTheme::name`] prints it); None for an unknown name.
    pub fn from_name(name: &str) -> Option<ClassTheme> {
        Self::ALL.into_iter().find(|t| t.name() == name)
    }
}

/// The colours of the stability classes, the full model's verdicts and the agreement layer,
/// shared by the explorer's chart and the figures ([`class_palette`] of a theme).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ClassPalette {
    /// Asymptotically stable, |lambda| < 1.
    pub stable: Rgb,
    /// Bounded, |lambda| = 1 (undamped).
    pub bounded: Rgb,
    /// Unstable, real multiplier > 1 (period T).
    pub unstable_t: Rgb,
    /// Unstable, real multiplier < -1 (period 2T).
    pub unstable_2t: Rgb,
    /// Unstable, complex multipliers.
    pub unstable_complex: Rgb,
    /// Growth beyond the representable range.
    pub overflow: Rgb,
    /// No verdict at a reachable point.
    pub unresolved: Rgb,
    /// No gait reaches the point.
    pub unreachable: Rgb,
    /// The full model found no periodic orbit.
    pub no_orbit: Rgb,
    /// Both models stable.
    pub both_stable: Rgb,
    /// Both models unstable.
    pub both_unstable: Rgb,
    /// Only the reduced model unstable.
    pub reduced_only: Rgb,
    /// Only the full model unstable.
    pub full_only: Rgb,
    /// A capsized motion on the roll layer.
    pub capsized: Rgb,
}

const fn rgb(r: u8, g: u8, b: u8) -> Rgb {
    Rgb { r, g, b }
}

impl ClassPalette {
    /// Okabe and Ito's colour-blind-safe set (no red / green pair), ordered so the classes also
    /// differ in lightness (luminance in brackets); the unstable classes are in addition hatched
    /// in figures and drawn solid in the explorer, so a greyscale print keeps them apart.
    pub const OKABE_ITO: ClassPalette = ClassPalette {
        // Sky blue (0.64).
        stable: rgb(86, 180, 233),
        // Yellow (0.86).
        bounded: rgb(240, 228, 66),
        // Vermillion (0.44).
        unstable_t: rgb(213, 94, 0),
        // Orange (0.64).
        unstable_2t: rgb(230, 159, 0),
        // Reddish purple (0.56).
        unstable_complex: rgb(204, 121, 167),
        // Near black (0.13).
        overflow: rgb(40, 30, 30),
        // Mid grey (0.50).
        unresolved: rgb(128, 128, 128),
        // Very light grey (0.92).
        unreachable: rgb(235, 235, 235),
        // Blue (0.37).
        no_orbit: rgb(0, 114, 178),
        // As stable.
        both_stable: rgb(86, 180, 233),
        // As unstable (period T).
        both_unstable: rgb(213, 94, 0),
        // Orange, as unstable (period 2T).
        reduced_only: rgb(230, 159, 0),
        // Bluish green (0.47).
        full_only: rgb(0, 158, 115),
        // Black.
        capsized: rgb(0, 0, 0),
    };
}

impl ClassPalette {
    /// The colour of a stability class of the reduced model (or of the full model's orbit).
    pub fn class(&self, k: Class) -> Rgb {
        match k {
            Class::Stable => self.stable,
            Class::Bounded => self.bounded,
            Class::UnstableT => self.unstable_t,
            Class::UnstableTwoT => self.unstable_2t,
            Class::UnstableComplex => self.unstable_complex,
            Class::Overflow => self.overflow,
            Class::Unresolved => self.unresolved,
            Class::Unreachable => self.unreachable,
        }
    }

    /// The colour of an agreement verdict (reduced against full model).
    pub fn agreement(&self, a: Agreement) -> Rgb {
        match a {
            Agreement::BothStable => self.both_stable,
            Agreement::BothUnstable => self.both_unstable,
            Agreement::ReducedOnlyUnstable => self.reduced_only,
            Agreement::FullOnlyUnstable => self.full_only,
            Agreement::Capsizes => self.capsized,
        }
    }
}

/// The class palette of a theme.
pub fn class_palette(theme: ClassTheme) -> ClassPalette {
    match theme {
        ClassTheme::OkabeIto => ClassPalette::OKABE_ITO,
    }
}

/// xterm's default 16 colours (the ANSI indices 0-15).
const XTERM16: [Rgb; 16] = [
    rgb(0, 0, 0),
    rgb(205, 0, 0),
    rgb(0, 205, 0),
    rgb(205, 205, 0),
    rgb(0, 0, 238),
    rgb(205, 0, 205),
    rgb(0, 205, 205),
    rgb(229, 229, 229),
    rgb(127, 127, 127),
    rgb(255, 0, 0),
    rgb(0, 255, 0),
    rgb(255, 255, 0),
    rgb(92, 92, 255),
    rgb(255, 0, 255),
    rgb(0, 255, 255),
    rgb(255, 255, 255),
];

/// The nearest of the 16 ANSI colours (xterm's defaults, squared RGB distance): the index, for
/// a terminal without 256 colours.
pub fn ansi16_nearest(c: Rgb) -> u8 {
    let d = |a: &Rgb| {
        let (r, g, b) = (
            a.r as i32 - c.r as i32,
            a.g as i32 - c.g as i32,
            a.b as i32 - c.b as i32,
        );
        r * r + g * g + b * b
    };
    (0..16u8)
        .min_by_key(|&i| d(&XTERM16[i as usize]))
        .unwrap_or(15)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nice_ticks_near_the_f64_range_are_finite() {
        // hi - lo overflows here; the ticks are still 1, 2, 5 x 10^k multiples inside.
        let t = nice_ticks(-1.05e308, 1.05e308, 5);
        assert!(!t.is_empty() && t.iter().all(|v| v.is_finite()), "{t:?}");
        assert!(t.contains(&0.0) && t.iter().all(|v| v.abs() <= 1.05e308));
        assert!(nice_ticks(0.0, f64::INFINITY, 5).is_empty());
        let unit = nice_ticks(0.0, 1.0, 5);
        assert_eq!(unit.len(), 6);
        assert!(
            unit.iter()
                .enumerate()
                .all(|(k, v)| (v - 0.2 * k as f64).abs() < 1e-12)
        );
    }

    #[test]
    fn the_class_palette_is_a_themes_and_survives_fewer_colours() {
        assert_eq!(
            ClassTheme::from_name("okabe-ito"),
            Some(ClassTheme::OkabeIto)
        );
        assert_eq!(ClassTheme::from_name("rainbow"), None);
        for t in ClassTheme::ALL {
            assert_eq!(ClassTheme::from_name(t.name()), Some(t));
        }
        let p = class_palette(ClassTheme::default());
        assert_eq!(p, ClassPalette::OKABE_ITO);
        assert_eq!(p.class(Class::Stable), p.agreement(Agreement::BothStable));
        assert_eq!(
            p.class(Class::UnstableT),
            p.agreement(Agreement::BothUnstable)
        );
        // Stable and unstable stay apart in lightness and on a 16-colour terminal, and not as
        // the red / green pair: vermillion -> red (1), sky blue -> bright blue (12).
        assert!((p.stable.luminance() - p.unstable_t.luminance()).abs() > 0.15);
        assert_eq!(ansi16_nearest(p.unstable_t), 1);
        assert_eq!(ansi16_nearest(p.stable), 12);
        assert_eq!(ansi16_nearest(p.reduced_only), 3);
        assert_eq!(ansi16_nearest(rgb(0, 0, 0)), 0);
        assert_eq!(ansi16_nearest(rgb(255, 255, 255)), 15);
    }

    #[test]
    fn viridis_ends_match_matplotlib() {
        let m = ColorMap::new(0.0, 1.0, Scale::Linear, Palette::Viridis).unwrap();
        // matplotlib's viridis: #440154 at 0, #fde725 at 1.
        assert_eq!(m.rgb_at(0.0).hex(), "#440154");
        assert_eq!(m.rgb_at(1.0).hex(), "#fde725");
        assert!(m.rgb_at(0.0).luminance() < m.rgb_at(0.5).luminance());
        assert!(m.rgb_at(0.5).luminance() < m.rgb_at(1.0).luminance());
    }

    #[test]
    fn log_positions_and_saturation() {
        let m = ColorMap::new(1e-3, 10.0, Scale::Log10, Palette::Cividis).unwrap();
        assert_eq!(m.position(0.0), Some(Position::Below));
        assert_eq!(m.position(-1.0), Some(Position::Below));
        assert_eq!(m.position(1e3), Some(Position::Above));
        assert_eq!(m.position(f64::NAN), None);
        let Some(Position::Inside(t)) = m.position(0.1) else {
            panic!()
        };
        assert!((t - 0.5).abs() < 1e-12);
        assert!((m.value_at(0.5) - 0.1).abs() < 1e-15);
        let s = m.saturation([0.0, 5.0, 20.0, 30.0, f64::NAN]);
        assert_eq!(s, Saturation { below: 1, above: 2 });
        let labels: Vec<String> = m.ticks(8).into_iter().map(|t| t.label).collect();
        assert_eq!(labels, ["1e-3", "0.01", "0.1", "1", "10"]);
        // Four decades for about two ticks: every third decade.
        let labels: Vec<String> = m.ticks(2).into_iter().map(|t| t.label).collect();
        assert_eq!(labels, ["1e-3", "1"]);
    }

    #[test]
    fn from_values_quantiles_and_errors() {
        let v: Vec<f64> = (0..=100).map(|k| k as f64).chain([1e9]).collect();
        let m = ColorMap::from_values(v.iter().copied(), Scale::Linear, Palette::Viridis, 0.02)
            .unwrap();
        assert_eq!((m.lo(), m.hi()), (2.0, 99.0)); // indices round(101 q), round(101 (1 - q))
        let m = ColorMap::from_values([3.0, 3.0], Scale::Linear, Palette::Viridis, 0.0).unwrap();
        assert!(m.lo() < 3.0 && m.hi() > 3.0);
        assert!(ColorMap::from_values([0.0, -1.0], Scale::Log10, Palette::Viridis, 0.0).is_none());
        assert!(ColorMap::new(1.0, 1.0, Scale::Linear, Palette::Viridis).is_err());
        assert!(ColorMap::new(0.0, 1.0, Scale::Log10, Palette::Viridis).is_err());
        let lin = ColorMap::new(-0.3, 0.7, Scale::Linear, Palette::Viridis).unwrap();
        let labels: Vec<String> = lin.ticks(5).into_iter().map(|t| t.label).collect();
        assert_eq!(labels, ["-0.2", "0.0", "0.2", "0.4", "0.6"]);
        assert!((lin.ticks(5)[1].t - 0.3).abs() < 1e-12);
    }

    #[test]
    fn quantisations() {
        assert_eq!(xterm256(Rgb { r: 0, g: 0, b: 0 }), 16);
        assert_eq!(
            xterm256(Rgb {
                r: 255,
                g: 255,
                b: 255
            }),
            231
        );
        assert_eq!(
            xterm256(Rgb {
                r: 128,
                g: 128,
                b: 128
            }),
            244
        );
        assert_eq!(xterm256(Rgb { r: 255, g: 0, b: 0 }), 196);
        assert_eq!(ansi16(0.0), 5);
        assert_eq!(ansi16(1.0), 11);
        // Dither density: t of the 16 dots of a block.
        for k in 0..=16 {
            let t = k as f64 / 16.0;
            let on = (0..4)
                .flat_map(|y| (0..4).map(move |x| (x, y)))
                .filter(|&(x, y)| dither(t, x, y))
                .count();
            assert_eq!(on, k);
        }
        assert_eq!(ascii_level(0.0), ' ');
        assert_eq!(ascii_level(1.0), '@');
    }
}
