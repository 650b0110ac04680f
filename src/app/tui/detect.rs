//! What the terminal can show, from the command line and the environment, following the usual
//! conventions: `--color never` / `--no-color` / `NO_COLOR` (set, non-empty) turn colour off;
//! `FORCE_COLOR` / `CLICOLOR_FORCE` force it; `COLORTERM` and `TERM` decide the depth (the
//! `supports-color` crate reads these and whether stdout is a terminal); a non-UTF-8 locale
//! (`LC_ALL`, `LC_CTYPE`, `LANG`) selects ASCII; `TERM=dumb` or no terminal refuses the
//! interactive explorer. Every decision is a pure function of an [`Env`] so tests can inject one.

use super::{ColorDepth, Marker};

/// `--color`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ColorChoice {
    /// Follow the environment and the terminal.
    #[default]
    Auto,
    /// Colour even when not detected (depth from `COLORTERM`, else 256 colours).
    Always,
    /// No colour.
    Never,
}

/// The environment the decisions read.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Env {
    /// Environment variables that matter (name, value).
    pub vars: Vec<(String, String)>,
    /// Depth that `supports-color` detected for stdout (None: no colour support or no terminal).
    pub detected: Option<ColorDepth>,
    /// stdin and stdout are terminals.
    pub tty: bool,
}

/// The variables [`Env::from_process`] captures.
const VARS: [&str; 9] = [
    "NO_COLOR",
    "FORCE_COLOR",
    "CLICOLOR_FORCE",
    "COLORTERM",
    "TERM",
    "LC_ALL",
    "LC_CTYPE",
    "LANG",
    "TERM_PROGRAM",
];

impl Env {
    /// This process's environment and terminal.
    pub fn from_process() -> Self {
        use std::io::IsTerminal;
        let vars = VARS
            .iter()
            .filter_map(|k| std::env::var(k).ok().map(|v| (k.to_string(), v)))
            .collect();
        let detected = supports_color::on(supports_color::Stream::Stdout).map(|l| {
            if l.has_16m {
                ColorDepth::TrueColor
            } else if l.has_256 {
                ColorDepth::Ansi256
            } else {
                ColorDepth::Ansi16
            }
        });
        Self {
            vars,
            detected,
            tty: std::io::stdout().is_terminal() && std::io::stdin().is_terminal(),
        }
    }

    /// The value of a variable (None when unset).
    pub fn var(&self, name: &str) -> Option<&str> {
        self.vars
            .iter()
            .find(|(k, _)| k == name)
            .map(|(_, v)| v.as_str())
    }

    fn set_non_empty(&self, name: &str) -> bool {
        self.var(name).is_some_and(|v| !v.is_empty())
    }

    fn forced(&self) -> bool {
        self.var("FORCE_COLOR")
            .is_some_and(|v| !matches!(v, "0" | "false"))
            || self.var("CLICOLOR_FORCE").is_some_and(|v| v != "0")
    }

    /// The colour depth for a `--color` choice. `Never`, and `NO_COLOR` unless colour is forced,
    /// give no colour (so `--no-color`, `--color never` and `NO_COLOR=1` draw the same bytes);
    /// `Auto` takes the detected depth; `Always` the detected one, else 24-bit when `COLORTERM`
    /// says `truecolor` / `24bit`, else 256 colours.
    pub fn color_depth(&self, choice: ColorChoice) -> ColorDepth {
        let no_color = self.set_non_empty("NO_COLOR") && !self.forced();
        match choice {
            ColorChoice::Never => ColorDepth::None,
            ColorChoice::Auto if no_color => ColorDepth::None,
            ColorChoice::Auto => self.detected.unwrap_or(ColorDepth::None),
            ColorChoice::Always => self
                .detected
                .unwrap_or_else(|| match self.var("COLORTERM") {
                    Some("truecolor" | "24bit") => ColorDepth::TrueColor,
                    _ => ColorDepth::Ansi256,
                }),
        }
    }

    /// True when the locale's character set is UTF-8 (the first of `LC_ALL`, `LC_CTYPE`, `LANG`
    /// that is set and non-empty names it); an unset locale is the C locale, ASCII.
    pub fn utf8(&self) -> bool {
        ["LC_ALL", "LC_CTYPE", "LANG"]
            .iter()
            .find_map(|k| self.var(k).filter(|v| !v.is_empty()))
            .is_some_and(|v| {
                let v = v.to_ascii_lowercase();
                v.contains("utf-8") || v.contains("utf8")
            })
    }

    /// The marker: the one given, else braille in a UTF-8 locale and ASCII otherwise.
    pub fn marker(&self, given: Option<Marker>) -> Marker {
        given.unwrap_or(if self.utf8() {
            Marker::Braille
        } else {
            Marker::Ascii
        })
    }

    /// Why the interactive explorer cannot run here (`TERM=dumb`, or stdin / stdout not a
    /// terminal), as one line pointing to `sleigh-roll render`; None when it can.
    pub fn refusal(&self) -> Option<String> {
        let why = if self.var("TERM") == Some("dumb") {
            "TERM=dumb cannot show it"
        } else if !self.tty {
            "stdin and stdout must be a terminal"
        } else {
            return None;
        };
        Some(format!(
            "the interactive explorer needs a full terminal ({why}); \
             use `sleigh-roll render` to print a frame as text"
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn env(vars: &[(&str, &str)], detected: Option<ColorDepth>) -> Env {
        Env {
            vars: vars
                .iter()
                .map(|(k, v)| (k.to_string(), v.to_string()))
                .collect(),
            detected,
            tty: true,
        }
    }

    #[test]
    fn no_color_equals_never_and_force_wins_over_no_color() {
        let tc = Some(ColorDepth::TrueColor);
        let e = env(&[("NO_COLOR", "1")], tc);
        assert_eq!(e.color_depth(ColorChoice::Auto), ColorDepth::None);
        assert_eq!(
            env(&[], tc).color_depth(ColorChoice::Never),
            e.color_depth(ColorChoice::Auto)
        );
        assert_eq!(
            env(&[("NO_COLOR", "")], tc).color_depth(ColorChoice::Auto),
            ColorDepth::TrueColor
        );
        let f = env(&[("NO_COLOR", "1"), ("FORCE_COLOR", "1")], tc);
        assert_eq!(f.color_depth(ColorChoice::Auto), ColorDepth::TrueColor);
        assert_eq!(f.color_depth(ColorChoice::Never), ColorDepth::None);
    }

    #[test]
    fn always_falls_back_on_colorterm() {
        let e = env(&[("COLORTERM", "truecolor")], None);
        assert_eq!(e.color_depth(ColorChoice::Auto), ColorDepth::None);
        assert_eq!(e.color_depth(ColorChoice::Always), ColorDepth::TrueColor);
        assert_eq!(
            env(&[], None).color_depth(ColorChoice::Always),
            ColorDepth::Ansi256
        );
        let d = env(&[], Some(ColorDepth::Ansi16));
        assert_eq!(d.color_depth(ColorChoice::Always), ColorDepth::Ansi16);
    }

    #[test]
    fn locale_and_refusal() {
        assert!(env(&[("LANG", "en_US.UTF-8")], None).utf8());
        assert!(env(&[("LC_ALL", "C.utf8"), ("LANG", "C")], None).utf8());
        assert!(!env(&[("LC_ALL", "C"), ("LANG", "en_US.UTF-8")], None).utf8());
        assert!(!env(&[], None).utf8());
        let c = env(&[("LANG", "C")], None);
        assert_eq!(c.marker(None), Marker::Ascii);
        assert_eq!(c.marker(Some(Marker::HalfBlock)), Marker::HalfBlock);
        assert!(env(&[("TERM", "xterm")], None).refusal().is_none());
        let r = env(&[("TERM", "dumb")], None).refusal().unwrap();
        assert!(r.contains("sleigh-roll render") && !r.contains('\n'));
        let mut n = env(&[("TERM", "xterm")], None);
        n.tty = false;
        assert!(n.refusal().unwrap().contains("terminal"));
    }
}
