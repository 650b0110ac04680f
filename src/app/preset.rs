//! Presets: scenarios as TOML files (schema in `presets/README.md`).
//!
//! - [`builtin`] lists the presets embedded in the binary (`include_str!`), so they load from
//!   any directory; [`load`] resolves a built-in name, else a path.
//! - [`parse`] reports every error once, as `FILE:LINE:COL: FIELD: message` (toml's spans,
//!   converted to line and column here), including validation errors from
//!   [`Scenario::validate`], which point at the offending key where the file has it.
//! - [`apply_set`] applies `--set FIELD=VALUE` overrides on the TOML tree, then re-checks.
//! - [`to_toml`] and [`save`] write the same format, atomically; `load(save(s)) == s`.

use crate::app::scenario::{Scenario, ScenarioError};
use std::fmt;
use std::ops::Range;
use std::path::{Path, PathBuf};
use toml::de::{DeTable, DeValue};

/// A built-in preset: its name (the file stem) and its one-line description.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PresetInfo {
    /// Name, as given to `--preset`.
    pub name: String,
    /// The preset's `description` field.
    pub description: String,
    /// The preset's `title` for print (its name when the file has none).
    pub title: String,
}

macro_rules! builtin_presets {
    ($($name:literal),* $(,)?) => {
        /// (name, TOML text) of every built-in preset, in display order.
        const BUILTIN: &[(&str, &str)] = &[
            $(($name, include_str!(concat!("../../presets/", $name, ".toml")))),*
        ];
    };
}

builtin_presets!(
    "default",
    "hill",
    "fig2-limit-cycle",
    "fig3a-mathieu",
    "fig3b-mathieu-damped",
    "fig4a-periodic-damping",
    "fig4b-periodic-damping",
    "fig4c-periodic-damping",
    "fig5a-mean-damping-0",
    "fig5b-mean-damping-0.2",
    "fig6-linear-response",
    "fig6-linear-response-cpsi-0.05",
    "fig7-forcing-coefficient",
    "fig7-forcing-coefficient-xi-bar-0.2",
    "fig8-nonlinear",
    "fig8-nonlinear-cpsi-0.05",
    "fig9-response-amplitude",
    "fig9-response-amplitude-xi-bar-0.2",
    "gait-plane",
    "damping-vs-epsilon",
    "full-vs-reduced",
);

/// A 1-based line and column (in characters) of a preset file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Location {
    /// Line, from 1.
    pub line: usize,
    /// Column, from 1, in characters.
    pub col: usize,
}

impl Location {
    /// The line and column of byte `offset` in `text` (clamped to the text).
    pub fn of_offset(text: &str, offset: usize) -> Location {
        let mut offset = offset.min(text.len());
        while !text.is_char_boundary(offset) {
            offset -= 1;
        }
        let before = &text[..offset];
        let line = before.matches('\n').count() + 1;
        let line_start = before.rfind('\n').map_or(0, |i| i + 1);
        let col = text[line_start..offset].chars().count() + 1;
        Location { line, col }
    }
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}", self.line, self.col)
    }
}

/// `origin[:line:col]`.
fn at(origin: &str, location: &Option<Location>) -> String {
    match location {
        Some(l) => format!("{origin}:{l}"),
        None => origin.to_string(),
    }
}

/// Why a preset could not be loaded, overridden or saved. Each variant displays as one line.
#[derive(Debug, thiserror::Error)]
pub enum PresetError {
    /// The file is not valid TOML, or does not fit the schema (unknown field, wrong type,
    /// unknown mode / layer / overlay / model).
    #[error("{}: {}{message}", at(origin, location), field.as_ref().map(|f| format!("{f}: ")).unwrap_or_default())]
    Format {
        /// File path or preset name.
        origin: String,
        /// Where in the file, when toml reports a span.
        location: Option<Location>,
        /// Key path of the field involved, when known (e.g. `body.density`).
        field: Option<String>,
        /// toml's message.
        message: String,
    },
    /// The file parses but a value is out of range.
    #[error("{}: {error}", at(origin, location))]
    Invalid {
        /// File path or preset name.
        origin: String,
        /// The line of the offending key (or of its table) when the file has it.
        location: Option<Location>,
        /// What is wrong.
        error: ScenarioError,
    },
    /// Neither a built-in preset nor a readable file.
    #[error(
        "unknown preset `{name}`: not a built-in preset, and {reason}; built-in presets: {available}"
    )]
    NotFound {
        /// What was asked for.
        name: String,
        /// Why it is not a file.
        reason: String,
        /// The built-in names, comma separated.
        available: String,
    },
    /// A `--set FIELD=VALUE` override that cannot be applied.
    #[error("--set {assignment}: {message}")]
    Set {
        /// The assignment as given.
        assignment: String,
        /// What is wrong (names the field).
        message: String,
    },
    /// Saving would overwrite an existing file.
    #[error("{} already exists (use --force to overwrite)", path.display())]
    Exists {
        /// The target file.
        path: PathBuf,
    },
    /// The target exists and is not a regular file (a device, FIFO, socket, directory, or a
    /// symbolic link to one): nothing was written.
    #[error("{} is {kind}, not a regular file: nothing was written", path.display())]
    NotRegular {
        /// The target file.
        path: PathBuf,
        /// Its type in words, e.g. "a FIFO (named pipe)".
        kind: String,
    },
    /// The file is larger than [`MAX_PRESET_BYTES`] (refused before reading it).
    #[error("{}: the file has {size} bytes, more than a preset's cap of {max} bytes", path.display())]
    TooLarge {
        /// The file.
        path: PathBuf,
        /// Its size (or a lower bound, for a file that is not regular).
        size: u64,
        /// [`MAX_PRESET_BYTES`].
        max: u64,
    },
    /// Reading or writing failed.
    #[error("{}: {error}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        error: std::io::Error,
    },
}

/// Every built-in preset with its description, in display order.
pub fn builtin() -> Vec<PresetInfo> {
    BUILTIN
        .iter()
        .map(|(name, text)| match parse(text, name) {
            Ok(s) => PresetInfo {
                name: (*name).to_string(),
                title: s.title_or(name),
                description: s.description,
            },
            Err(e) => PresetInfo {
                name: (*name).to_string(),
                title: (*name).to_string(),
                description: format!("(invalid: {e})"),
            },
        })
        .collect()
}

/// The names of the built-in presets, in display order.
pub fn builtin_names() -> Vec<&'static str> {
    BUILTIN.iter().map(|(n, _)| *n).collect()
}

/// The embedded TOML text of a built-in preset.
pub fn builtin_text(name: &str) -> Option<&'static str> {
    BUILTIN.iter().find(|(n, _)| *n == name).map(|(_, t)| *t)
}

/// Largest preset file, bytes (the built-in ones have 1 to 3 KiB): a larger file is refused
/// from its size before it is read, and a file that is not regular (a pipe, a device) is read
/// only up to one byte more.
pub const MAX_PRESET_BYTES: u64 = 1 << 20;

/// Largest preset file a served session reads from `--preset-dir` (`serve::limits` lists it
/// with the server's other caps).
pub const MAX_SERVED_PRESET_BYTES: u64 = 256 << 10;

/// Read at most [`MAX_PRESET_BYTES`] of `path` ([`PresetError::TooLarge`] beyond it).
fn read_capped(path: &str) -> std::io::Result<Result<Vec<u8>, PresetError>> {
    use std::io::Read;
    let file = std::fs::File::open(path)?;
    let too_large = |size| PresetError::TooLarge {
        path: PathBuf::from(path),
        size,
        max: MAX_PRESET_BYTES,
    };
    let len = file.metadata()?.len();
    if len > MAX_PRESET_BYTES {
        return Ok(Err(too_large(len)));
    }
    let mut bytes = Vec::with_capacity(len as usize);
    file.take(MAX_PRESET_BYTES + 1).read_to_end(&mut bytes)?;
    if bytes.len() as u64 > MAX_PRESET_BYTES {
        return Ok(Err(too_large(bytes.len() as u64)));
    }
    Ok(Ok(bytes))
}

/// Load a preset: a built-in name (see [`builtin`]), else a TOML file path of at most
/// [`MAX_PRESET_BYTES`].
pub fn load(name_or_path: &str) -> Result<Scenario, PresetError> {
    if let Some(text) = builtin_text(name_or_path) {
        return parse(text, name_or_path);
    }
    let bytes = match read_capped(name_or_path) {
        Ok(Ok(b)) => b,
        Ok(Err(e)) => return Err(e),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            return Err(PresetError::NotFound {
                name: name_or_path.to_string(),
                reason: format!("cannot read it as a file ({e})"),
                available: builtin_names().join(", "),
            });
        }
        Err(error) => {
            return Err(PresetError::Io {
                path: PathBuf::from(name_or_path),
                error,
            });
        }
    };
    match String::from_utf8(bytes) {
        Ok(text) => parse(&text, name_or_path),
        Err(e) => Err(not_utf8(name_or_path, e.as_bytes(), e.utf8_error())),
    }
}

/// A preset file that is not UTF-8: where (line and column of the valid prefix, and the byte
/// offset) the first invalid byte is.
fn not_utf8(origin: &str, bytes: &[u8], e: std::str::Utf8Error) -> PresetError {
    let offset = e.valid_up_to();
    let valid = std::str::from_utf8(&bytes[..offset]).unwrap_or_default();
    PresetError::Format {
        origin: origin.to_string(),
        location: Some(Location::of_offset(valid, offset)),
        field: None,
        message: format!(
            "the file is not valid UTF-8 (invalid byte 0x{:02x} at byte offset {offset})",
            bytes[offset]
        ),
    }
}

/// Parse and validate the TOML `text` of a preset; `origin` (a path or name) prefixes messages.
pub fn parse(text: &str, origin: &str) -> Result<Scenario, PresetError> {
    let tree = match DeTable::parse(text) {
        Ok(t) => t,
        Err(e) => return Err(format_error(text, origin, None, &e)),
    };
    let scenario: Scenario = match toml::from_str(text) {
        Ok(s) => s,
        Err(e) => return Err(format_error(text, origin, Some(tree.get_ref()), &e)),
    };
    if let Err(error) = scenario.validate() {
        let location =
            key_span(tree.get_ref(), &error.field()).map(|s| Location::of_offset(text, s.start));
        return Err(PresetError::Invalid {
            origin: origin.to_string(),
            location,
            error,
        });
    }
    Ok(scenario)
}

/// Turn a toml error into a one-line [`PresetError::Format`].
fn format_error(
    text: &str,
    origin: &str,
    tree: Option<&DeTable<'_>>,
    e: &toml::de::Error,
) -> PresetError {
    let span = e.span();
    let field = match (tree, &span) {
        (Some(t), Some(s)) => key_path_at(t, s.start).filter(|p| !p.is_empty()),
        (None, Some(s)) if e.message().contains("duplicate key") => duplicate_key_path(text, s),
        _ => None,
    };
    PresetError::Format {
        origin: origin.to_string(),
        location: span.map(|s| Location::of_offset(text, s.start)),
        field,
        message: e.message().trim().replace('\n', " "),
    }
}

/// The key path of a duplicate key at `span` (toml reports the span of the repeated key, but
/// no name): the key as written, prefixed by the last `[table]` header above it.
fn duplicate_key_path(text: &str, span: &Range<usize>) -> Option<String> {
    let key = text.get(span.clone())?.trim();
    if key.is_empty() {
        return None;
    }
    let before = text.get(..span.start)?;
    let header = before
        .lines()
        .rev()
        .map(str::trim)
        .find(|l| l.starts_with('['))
        .map(|l| l.trim_matches(|c| c == '[' || c == ']').trim().to_string());
    // A repeated `[table]` header: the span is the header's name itself.
    let on_header = before
        .rsplit('\n')
        .next()
        .is_some_and(|l| l.trim_start().starts_with('['));
    Some(match header {
        Some(h) if !on_header && !h.is_empty() => format!("{h}.{key}"),
        _ => key.to_string(),
    })
}

/// The dotted key path of the deepest key whose key or (scalar) value span contains `offset`.
fn key_path_at(table: &DeTable<'_>, offset: usize) -> Option<String> {
    fn walk(value: &DeValue<'_>, prefix: &str, offset: usize, best: &mut Option<String>) {
        match value {
            DeValue::Table(t) => {
                for (k, v) in t.iter() {
                    let path = if prefix.is_empty() {
                        k.get_ref().to_string()
                    } else {
                        format!("{prefix}.{}", k.get_ref())
                    };
                    let inside =
                        |r: Range<usize>| r.start <= offset && offset < r.end.max(r.start + 1);
                    let hit = inside(k.span())
                        || (!matches!(v.get_ref(), DeValue::Table(_)) && inside(v.span()));
                    if hit && best.as_ref().is_none_or(|b| b.len() < path.len()) {
                        *best = Some(path.clone());
                    }
                    walk(v.get_ref(), &path, offset, best);
                }
            }
            DeValue::Array(a) => {
                for v in a.iter() {
                    walk(v.get_ref(), prefix, offset, best);
                }
            }
            _ => {}
        }
    }
    let mut best = None;
    for (k, v) in table.iter() {
        let inside = |r: Range<usize>| r.start <= offset && offset < r.end.max(r.start + 1);
        let name = k.get_ref().to_string();
        if inside(k.span()) || (!matches!(v.get_ref(), DeValue::Table(_)) && inside(v.span())) {
            best = Some(name.clone());
        }
        let mut deeper = None;
        walk(v.get_ref(), &name, offset, &mut deeper);
        if let Some(d) = deeper
            && best.as_ref().is_none_or(|b| b.len() < d.len())
        {
            best = Some(d);
        }
    }
    best
}

/// The span of the key at dotted `path` (or of its deepest existing ancestor key).
fn key_span(table: &DeTable<'_>, path: &str) -> Option<Range<usize>> {
    let mut current = table;
    let mut found = None;
    for segment in path.split('.') {
        let Some((k, v)) = current.get_key_value(segment) else {
            break;
        };
        found = Some(k.span());
        match v.get_ref() {
            DeValue::Table(t) => current = t,
            _ => break,
        }
    }
    found
}

/// Parse the right-hand side of `--set FIELD=VALUE` as a TOML value, falling back to a string.
fn parse_value(raw: &str) -> toml::Value {
    let doc = format!("v = {raw}");
    match toml::from_str::<toml::Table>(&doc) {
        Ok(mut t) => t
            .remove("v")
            .unwrap_or_else(|| toml::Value::String(raw.to_string())),
        Err(_) => toml::Value::String(raw.to_string()),
    }
}

/// Apply `--set FIELD=VALUE` overrides (TOML key paths, e.g. `body.c_psi=0.02`,
/// `chart.grid=[100,50]`, `body.added_mass=none`, `damping.xi_bar=0.2`) and re-validate.
pub fn apply_set(scenario: &Scenario, assignments: &[String]) -> Result<Scenario, PresetError> {
    let mut tree = toml::Table::try_from(scenario).map_err(|e| PresetError::Set {
        assignment: String::new(),
        message: format!("cannot represent the scenario as TOML: {e}"),
    })?;
    let mut current = scenario.clone();
    for assignment in assignments {
        let set_err = |message: String| PresetError::Set {
            assignment: assignment.clone(),
            message,
        };
        let Some((path, raw)) = assignment.split_once('=') else {
            return Err(set_err("expected FIELD=VALUE, e.g. body.c_psi=0.02".into()));
        };
        let path = path.trim();
        if path.is_empty() || path.split('.').any(|s| s.is_empty()) {
            return Err(set_err(format!(
                "`{path}` is not a field path (e.g. body.c_psi)"
            )));
        }
        let segments: Vec<&str> = path.split('.').collect();
        let mut table = &mut tree;
        for (i, seg) in segments[..segments.len() - 1].iter().enumerate() {
            let entry = table
                .entry(seg.to_string())
                .or_insert_with(|| toml::Value::Table(toml::Table::new()));
            match entry {
                toml::Value::Table(t) => table = t,
                other => {
                    return Err(set_err(format!(
                        "{} is not a table (its value is of type {})",
                        segments[..=i].join("."),
                        other.type_str()
                    )));
                }
            }
        }
        table.insert(
            segments[segments.len() - 1].to_string(),
            parse_value(raw.trim()),
        );
        let text = toml::to_string(&tree).map_err(|e| set_err(e.to_string()))?;
        current = match toml::from_str::<Scenario>(&text) {
            Ok(s) => s,
            Err(e) => {
                let parsed = DeTable::parse(&text).ok();
                let field = parsed
                    .as_ref()
                    .zip(e.span())
                    .and_then(|(t, s)| key_path_at(t.get_ref(), s.start))
                    .unwrap_or_else(|| path.to_string());
                return Err(set_err(format!("{field}: {}", e.message().trim())));
            }
        };
    }
    if let Err(error) = current.validate() {
        let culprit = assignments.iter().rev().find(|a| {
            a.split_once('=').is_some_and(|(p, _)| {
                let p = p.trim();
                error.field() == p
                    || error.field().starts_with(&format!("{p}."))
                    || p.starts_with(&format!("{}.", error.field()))
            })
        });
        return Err(PresetError::Set {
            assignment: culprit.cloned().unwrap_or_else(|| assignments.join(" ")),
            message: error.to_string(),
        });
    }
    Ok(current)
}

/// The scenario as a preset file (the same format [`parse`] reads).
pub fn to_toml(scenario: &Scenario) -> String {
    let body = toml::to_string(scenario).unwrap_or_else(|e| format!("# cannot serialise: {e}\n"));
    format!(
        "# sleigh-roll scenario (preset format version {})\n\n{body}",
        scenario.version
    )
}

/// Write `scenario` to `path` atomically ([`write_atomic`]). Refuses to overwrite an existing
/// file unless `force`.
pub fn save(scenario: &Scenario, path: &Path, force: bool) -> Result<(), PresetError> {
    write_atomic(path, to_toml(scenario).as_bytes(), force)
}

/// Write `bytes` to `path` atomically (for [`save`] and the explorer's exports), as
/// [`crate::app::atomic::write`] does: never over anything but a regular file, never over an
/// existing file unless `force`, no temporary file left behind.
pub fn write_atomic(path: &Path, bytes: &[u8], force: bool) -> Result<(), PresetError> {
    use crate::app::atomic::{self, WriteError};
    atomic::write(path, bytes, force).map_err(|e| match e {
        WriteError::Exists => PresetError::Exists {
            path: path.to_path_buf(),
        },
        WriteError::NotRegular(kind) => PresetError::NotRegular {
            path: path.to_path_buf(),
            kind,
        },
        WriteError::Io(error) => PresetError::Io {
            path: path.to_path_buf(),
            error,
        },
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn location_counts_lines_and_chars() {
        let t = "ab\ncdé\nf";
        assert_eq!(Location::of_offset(t, 0), Location { line: 1, col: 1 });
        assert_eq!(Location::of_offset(t, 3), Location { line: 2, col: 1 });
        assert_eq!(Location::of_offset(t, 7), Location { line: 2, col: 4 });
        assert_eq!(Location::of_offset(t, 8), Location { line: 3, col: 1 });
    }

    #[test]
    fn every_builtin_parses() {
        for (name, text) in BUILTIN {
            let s = parse(text, name).unwrap_or_else(|e| panic!("{e}"));
            assert!(!s.description.is_empty(), "{name} has no description");
            assert!(!s.title.is_empty(), "{name} has no title");
            assert!(
                !s.title.contains("eq:"),
                "{name}: a LaTeX label in the title"
            );
        }
    }

    #[test]
    fn a_file_without_a_title_loads_and_falls_back_to_its_name() {
        let s = parse("version = 1\ndescription = \"old file\"\n", "old.toml").unwrap();
        assert_eq!(s.title, "");
        assert_eq!(s.title_or("old"), "old");
        let t = parse(
            "version = 1\ntitle = \"Undamped Mathieu equation, C_ψ = 0\"\n",
            "t",
        )
        .unwrap();
        assert_eq!(t.title_or("t"), "Undamped Mathieu equation, C_ψ = 0");
        // Written back only when set, and read back the same.
        assert!(!to_toml(&s).contains("title"));
        assert_eq!(parse(&to_toml(&t), "t").unwrap(), t);
        let long = format!("version = 1\ntitle = \"{}\"\n", "x".repeat(161));
        let e = parse(&long, "long.toml").unwrap_err().to_string();
        assert!(e.contains("long.toml:2:1: title must be one line"), "{e}");
    }
}
