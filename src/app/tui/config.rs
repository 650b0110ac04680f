//! The explorer's configuration file: the user's own defaults for the display (marker, colour
//! depth, theme), the preset it starts with and the chart's step sizes.
//!
//! The file is TOML, at most [`MAX_CONFIG_BYTES`], found at `--config PATH` or else in the
//! platform's configuration directory ([`default_path`]: `$XDG_CONFIG_HOME/sleigh-roll/
//! config.toml`, `~/.config/sleigh-roll/config.toml` when that is unset). A missing file is no
//! error. A bad one never stops the explorer: [`parse`] keeps every good key, and each problem
//! (a syntax error, an unknown key, a wrong type, a value out of range) is one located message,
//! `FILE:LINE:COL: KEY: what`, that the explorer shows in its status line and message log
//! while that key keeps its default (a syntax error leaves every key at its default).
//!
//! ```toml
//! marker = "braille"   # braille | halfblock | ascii
//! color = "auto"       # auto | truecolor | 256 | 16 | never
//! theme = "okabe-ito"  # default | okabe-ito (colour-blind safe: Okabe-Ito classes, cividis)
//! preset = "fig6"      # a built-in preset or a preset file path
//!
//! [steps]
//! cursor_x = 50        # cursor steps across the chart window's width
//! cursor_y = 25        # and its height
//! large = 10           # a capital (H J K L, Shift+arrow) moves this many steps
//! pan = 0.25           # [ ] { } pan by this fraction of the window
//! zoom = 2.0           # + / - zoom by this factor
//! ```

use super::{ColorDepth, Marker, ThemeName};
use crate::app::preset::Location;
use std::path::{Path, PathBuf};
use toml::de::{DeTable, DeValue};

/// The largest configuration file read (64 KiB; a larger one is refused unread, with a message).
pub const MAX_CONFIG_BYTES: u64 = 64 * 1024;

/// Colour depth asked for by the config file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ColorSetting {
    /// Detect from the environment and the terminal (as without a config file).
    Auto,
    /// This depth (`never` is [`ColorDepth::None`]).
    Depth(ColorDepth),
}

/// The chart's step sizes (keys of the main screen).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Steps {
    /// Cursor steps across the window's width (h / l, Left / Right).
    pub cursor_x: u32,
    /// Cursor steps across the window's height (j / k, Down / Up).
    pub cursor_y: u32,
    /// How many steps a capital (H J K L, Shift+arrow) moves.
    pub large: u32,
    /// Pan step as a fraction of the window ([ ] { }, Ctrl+arrow).
    pub pan: f64,
    /// Zoom factor of + and - (the window shrinks or grows by it).
    pub zoom: f64,
}

impl Default for Steps {
    fn default() -> Self {
        Self {
            cursor_x: 50,
            cursor_y: 25,
            large: 10,
            pan: 0.25,
            zoom: 2.0,
        }
    }
}

/// What the explorer's state takes from the configuration (the rest goes into the display
/// options and the choice of the starting preset).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Settings {
    /// Colour theme.
    pub theme: ThemeName,
    /// Step sizes.
    pub steps: Steps,
}

/// A parsed configuration: None where the file does not set a key (or sets it wrongly).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Config {
    /// Plot marker (a `--marker` flag wins).
    pub marker: Option<Marker>,
    /// Colour depth (`--color` / `--no-color` win).
    pub color: Option<ColorSetting>,
    /// Theme and step sizes.
    pub settings: Settings,
    /// Starting preset (`--preset` wins).
    pub preset: Option<String>,
}

/// A problem in the configuration file, located: `FILE:LINE:COL: KEY: message`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ConfigError {
    /// The file.
    pub origin: String,
    /// Where, when known.
    pub location: Option<Location>,
    /// The dotted key, when known.
    pub key: Option<String>,
    /// What is wrong (and that the default is used).
    pub message: String,
}

impl std::fmt::Display for ConfigError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}", self.origin)?;
        if let Some(l) = &self.location {
            write!(f, ":{l}")?;
        }
        if let Some(k) = &self.key {
            write!(f, ": {k}")?;
        }
        write!(f, ": {}", self.message)
    }
}

/// `$XDG_CONFIG_HOME/sleigh-roll/config.toml` on Linux and other Unix systems (the XDG base
/// directories, through `etcetera`: `~/.config` when the variable is unset or not absolute),
/// `%APPDATA%\sleigh-roll\config.toml` on Windows; None without a home directory.
pub fn default_path() -> Option<PathBuf> {
    use etcetera::BaseStrategy;
    let base = etcetera::choose_base_strategy().ok()?;
    Some(base.config_dir().join("sleigh-roll").join("config.toml"))
}

/// Read and parse the configuration at `path`. A missing file is an empty configuration when
/// `required` is false (the default location); with `--config` it is an error.
pub fn load(path: &Path, required: bool) -> (Config, Vec<ConfigError>) {
    let origin = path.display().to_string();
    let whole = |message: String| ConfigError {
        origin: origin.clone(),
        location: None,
        key: None,
        message,
    };
    let bytes = match read_capped(path) {
        Ok(b) => b,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound && !required => {
            return (Config::default(), Vec::new());
        }
        Err(e) => {
            return (
                Config::default(),
                vec![whole(format!("{e}; defaults used"))],
            );
        }
    };
    match String::from_utf8(bytes) {
        Ok(text) => parse(&text, &origin),
        Err(e) => {
            let ok = e.utf8_error().valid_up_to();
            let valid = std::str::from_utf8(&e.as_bytes()[..ok]).unwrap_or_default();
            let err = ConfigError {
                origin,
                location: Some(Location::of_offset(valid, ok)),
                key: None,
                message: "the file is not valid UTF-8; defaults used".into(),
            };
            (Config::default(), vec![err])
        }
    }
}

/// At most [`MAX_CONFIG_BYTES`] of `path` (an error beyond, checked before reading when the
/// size is known and after reading one byte more otherwise).
fn read_capped(path: &Path) -> std::io::Result<Vec<u8>> {
    use std::io::Read;
    let file = std::fs::File::open(path)?;
    let too_large = |n: u64| {
        std::io::Error::other(format!(
            "the file has {n} bytes, more than the {MAX_CONFIG_BYTES} a configuration may have"
        ))
    };
    let len = file.metadata()?.len();
    if len > MAX_CONFIG_BYTES {
        return Err(too_large(len));
    }
    let mut bytes = Vec::new();
    file.take(MAX_CONFIG_BYTES + 1).read_to_end(&mut bytes)?;
    if bytes.len() as u64 > MAX_CONFIG_BYTES {
        return Err(too_large(bytes.len() as u64));
    }
    Ok(bytes)
}

/// Parse a configuration's TOML `text` (`origin` names it in messages): every good key is
/// kept, every bad one reported and left at its default.
pub fn parse(text: &str, origin: &str) -> (Config, Vec<ConfigError>) {
    let mut cfg = Config::default();
    let mut errors = Vec::new();
    let tree = match DeTable::parse(text) {
        Ok(t) => t,
        Err(e) => {
            errors.push(ConfigError {
                origin: origin.to_string(),
                location: e.span().map(|s| Location::of_offset(text, s.start)),
                key: None,
                message: format!("{}; defaults used", e.message().trim().replace('\n', " ")),
            });
            return (cfg, errors);
        }
    };
    let mut fail = |span: std::ops::Range<usize>, key: &str, message: String| {
        errors.push(ConfigError {
            origin: origin.to_string(),
            location: Some(Location::of_offset(text, span.start)),
            key: Some(key.to_string()),
            message: format!("{message}; default used"),
        });
    };
    for (k, v) in tree.get_ref().iter() {
        let key = k.get_ref().as_ref();
        let span = v.span();
        let value = v.get_ref();
        match key {
            "marker" => match string(value).map(|s| s.parse::<Marker>()) {
                Some(Ok(m)) => cfg.marker = Some(m),
                Some(Err(e)) => fail(span, key, e),
                None => fail(span, key, expected("a string", value)),
            },
            "color" | "colour" => match string(value).map(color_setting) {
                Some(Ok(c)) => cfg.color = Some(c),
                Some(Err(e)) => fail(span, key, e),
                None => fail(span, key, expected("a string", value)),
            },
            "theme" => match string(value).map(|s| s.parse::<ThemeName>()) {
                Some(Ok(t)) => cfg.settings.theme = t,
                Some(Err(e)) => fail(span, key, e),
                None => fail(span, key, expected("a string", value)),
            },
            "preset" => match string(value) {
                Some(s) if !s.trim().is_empty() => cfg.preset = Some(s.to_string()),
                Some(_) => fail(span, key, "the preset name is empty".into()),
                None => fail(span, key, expected("a string", value)),
            },
            "steps" => match value {
                DeValue::Table(t) => {
                    for (sk, sv) in t.iter() {
                        let name = format!("steps.{}", sk.get_ref());
                        if let Err(e) = step(&mut cfg.settings.steps, sk.get_ref(), sv.get_ref()) {
                            let span = if e.starts_with("unknown") {
                                sk.span()
                            } else {
                                sv.span()
                            };
                            fail(span, &name, e);
                        }
                    }
                }
                _ => fail(span, key, expected("a table ([steps])", value)),
            },
            _ => fail(
                k.span(),
                key,
                "unknown key (known: marker, color, theme, preset, [steps])".into(),
            ),
        }
    }
    // In file order (the table is a map).
    errors.sort_by_key(|e| e.location.as_ref().map(|l| (l.line, l.col)));
    (cfg, errors)
}

/// One `[steps]` key.
fn step(steps: &mut Steps, key: &str, value: &DeValue<'_>) -> Result<(), String> {
    let int = |lo: u32, hi: u32| -> Result<u32, String> {
        match value {
            DeValue::Integer(i) => {
                let v = i64::from_str_radix(i.as_str(), i.radix()).ok();
                match v {
                    Some(v) if (lo as i64..=hi as i64).contains(&v) => Ok(v as u32),
                    _ => Err(format!(
                        "must be a whole number from {lo} to {hi} (got {})",
                        raw(value)
                    )),
                }
            }
            _ => Err(expected("a whole number", value)),
        }
    };
    let float = |lo: f64, hi: f64, what: &str| -> Result<f64, String> {
        let v = match value {
            DeValue::Float(f) => f.as_str().replace('_', "").parse::<f64>().ok(),
            DeValue::Integer(i) => i64::from_str_radix(i.as_str(), i.radix())
                .ok()
                .map(|v| v as f64),
            _ => return Err(expected("a number", value)),
        };
        match v {
            Some(v) if v.is_finite() && v > lo && v <= hi => Ok(v),
            _ => Err(format!("must be {what} (got {})", raw(value))),
        }
    };
    match key {
        "cursor_x" => steps.cursor_x = int(2, 1000)?,
        "cursor_y" => steps.cursor_y = int(2, 1000)?,
        "large" => steps.large = int(2, 100)?,
        "pan" => steps.pan = float(0.0, 1.0, "above 0 and at most 1 (a fraction of the window)")?,
        "zoom" => steps.zoom = float(1.0, 10.0, "above 1 and at most 10")?,
        _ => {
            return Err("unknown key (known: cursor_x, cursor_y, large, pan, zoom)".into());
        }
    }
    Ok(())
}

fn color_setting(s: &str) -> Result<ColorSetting, String> {
    Ok(match s.to_ascii_lowercase().as_str() {
        "auto" => ColorSetting::Auto,
        "truecolor" | "24bit" | "24-bit" => ColorSetting::Depth(ColorDepth::TrueColor),
        "256" => ColorSetting::Depth(ColorDepth::Ansi256),
        "16" => ColorSetting::Depth(ColorDepth::Ansi16),
        "never" | "none" => ColorSetting::Depth(ColorDepth::None),
        other => {
            return Err(format!(
                "color must be one of auto, truecolor, 256, 16, never (got {other:?})"
            ));
        }
    })
}

fn string<'a>(v: &'a DeValue<'_>) -> Option<&'a str> {
    match v {
        DeValue::String(s) => Some(s.as_ref()),
        _ => None,
    }
}

/// The value as written (numbers and booleans), or its kind.
fn raw(v: &DeValue<'_>) -> String {
    match v {
        DeValue::Integer(i) => i.to_string(),
        DeValue::Float(f) => f.as_str().to_string(),
        DeValue::Boolean(b) => b.to_string(),
        DeValue::String(s) => format!("{:?}", s.as_ref()),
        DeValue::Datetime(d) => d.to_string(),
        DeValue::Array(_) => "an array".into(),
        DeValue::Table(_) => "a table".into(),
    }
}

fn expected(what: &str, got: &DeValue<'_>) -> String {
    let kind = match got {
        DeValue::String(_) => "a string",
        DeValue::Integer(_) => "a whole number",
        DeValue::Float(_) => "a number",
        DeValue::Boolean(_) => "a boolean",
        DeValue::Datetime(_) => "a date",
        DeValue::Array(_) => "an array",
        DeValue::Table(_) => "a table",
    };
    format!("expected {what}, found {kind} ({})", raw(got))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_key_is_read() {
        let text = "marker = \"ascii\"\ncolor = \"16\"\ntheme = \"okabe-ito\"\npreset = \"fig6\"\n\
                    [steps]\ncursor_x = 100\ncursor_y = 40\nlarge = 5\npan = 0.5\nzoom = 1.5\n";
        let (c, e) = parse(text, "c.toml");
        assert!(e.is_empty(), "{e:?}");
        assert_eq!(c.marker, Some(Marker::Ascii));
        assert_eq!(c.color, Some(ColorSetting::Depth(ColorDepth::Ansi16)));
        assert_eq!(c.settings.theme, ThemeName::OkabeIto);
        assert_eq!(c.preset.as_deref(), Some("fig6"));
        let s = c.settings.steps;
        assert_eq!((s.cursor_x, s.cursor_y, s.large), (100, 40, 5));
        assert_eq!((s.pan, s.zoom), (0.5, 1.5));
    }

    #[test]
    fn bad_keys_are_located_and_the_good_ones_kept() {
        let text = "theme = \"okabe-ito\"\nmarkr = \"ascii\"\ncolor = 256\n\n[steps]\npan = 2\nlarge = \"x\"\n";
        let (c, e) = parse(text, "c.toml");
        let lines: Vec<String> = e.iter().map(|e| e.to_string()).collect();
        assert_eq!(
            lines,
            [
                "c.toml:2:1: markr: unknown key (known: marker, color, theme, preset, [steps]); default used",
                "c.toml:3:9: color: expected a string, found a whole number (256); default used",
                "c.toml:6:7: steps.pan: must be above 0 and at most 1 (a fraction of the window) (got 2); default used",
                "c.toml:7:9: steps.large: expected a whole number, found a string (\"x\"); default used",
            ]
        );
        assert_eq!(c.settings.theme, ThemeName::OkabeIto);
        assert_eq!(c.settings.steps, Steps::default());
        assert_eq!(c.marker, None);
    }

    #[test]
    fn a_syntax_error_is_located_and_leaves_every_default() {
        let (c, e) = parse("theme = \"okabe-ito\"\nmarker = \n", "c.toml");
        assert_eq!(c, Config::default());
        assert_eq!(e.len(), 1);
        let line = e[0].to_string();
        assert!(line.starts_with("c.toml:2:"), "{line}");
        assert!(line.ends_with("; defaults used"), "{line}");
        let (_, e) = parse("theme = \"solarized\"\n", "c.toml");
        assert_eq!(
            e[0].to_string(),
            "c.toml:1:9: theme: theme must be one of default, okabe-ito (got \"solarized\"); default used"
        );
    }

    #[test]
    fn a_missing_default_file_is_no_error_but_a_missing_given_one_is() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("none.toml");
        assert!(load(&p, false).1.is_empty());
        let e = load(&p, true).1;
        assert_eq!(e.len(), 1);
        assert!(e[0].to_string().contains("none.toml: "), "{}", e[0]);
    }

    #[test]
    fn a_file_over_the_cap_is_refused_unread() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("big.toml");
        std::fs::write(&p, "#".repeat(MAX_CONFIG_BYTES as usize + 1)).unwrap();
        let (c, e) = load(&p, true);
        assert_eq!(c, Config::default());
        assert!(e[0].message.contains("more than the 65536"), "{}", e[0]);
        let p = dir.path().join("bad.toml");
        std::fs::write(&p, b"theme = \"okabe-ito\"\n\xff\n").unwrap();
        let e = load(&p, true).1;
        assert!(
            e[0].to_string()
                .contains("bad.toml:2:1: the file is not valid UTF-8")
        );
    }
}
