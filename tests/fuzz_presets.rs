//! Fuzz-style robustness of preset loading and the analysis behind it (issue 10): every built-in
//! preset, mutated (byte deletions, duplicated slices and lines, random bytes, number literals
//! replaced by huge, subnormal, nan/inf literals or values of the wrong type), goes through
//! `preset::load` (from a file, so non-UTF-8 bytes take the real path), a 10x5 chart and a 60x20
//! frame (`render_report`). Each case: no panic, no non-finite number in the chart or the frame,
//! and either success or an error located by FILE:LINE:COL or naming a schema field. Each case
//! runs in its own process with a time bound (proptest's fork + timeout), so a hang fails it.

use proptest::prelude::*;
use proptest::test_runner::Config;
use sleigh_roll::app::preset;
use sleigh_roll::app::render::render_report;
use sleigh_roll::app::tui::{Marker, TuiOptions};
use std::sync::atomic::AtomicBool;

/// Literals that replace a number: huge, subnormal, non-finite, zero and negative, and values
/// of the wrong type.
const LITERALS: &[&str] = &[
    "1e308",
    "-1e308",
    "1.7976931348623157e308",
    "1e300",
    "5e-324",
    "-5e-324",
    "1e-320",
    "2.2250738585072014e-308",
    "nan",
    "+nan",
    "-nan",
    "inf",
    "+inf",
    "-inf",
    "0",
    "-0.0",
    "-1",
    "1e9",
    "-1e9",
    "99999999999999999999",
    "9223372036854775807",
    "0x7fffffff",
    "1_000",
    "\"text\"",
    "true",
    "[]",
    "[1.0, 2.0, 3.0]",
    "{ a = 1 }",
    "1979-05-27",
];

/// One mutation of a preset's bytes; positions are fractions of the length (0..1), so every
/// mutation applies to every preset.
#[derive(Debug, Clone)]
enum Mutation {
    /// Delete `len` bytes at `at`.
    Delete { at: f64, len: usize },
    /// Copy `len` bytes from `from` to `to`.
    Duplicate { from: f64, len: usize, to: f64 },
    /// Repeat the line at `at` (a duplicate key or table, mostly).
    DuplicateLine { at: f64 },
    /// Insert random bytes at `at`.
    Insert { at: f64, bytes: Vec<u8> },
    /// Overwrite bytes at `at` with random ones.
    Overwrite { at: f64, bytes: Vec<u8> },
    /// Replace the number literal nearest `at` by `LITERALS[k]`.
    Number { at: f64, k: usize },
}

fn mutation() -> impl Strategy<Value = Mutation> {
    let at = 0.0..1.0f64;
    prop_oneof![
        1 => (at.clone(), 1usize..6).prop_map(|(at, len)| Mutation::Delete { at, len }),
        1 => (at.clone(), 1usize..80, 0.0..1.0f64)
            .prop_map(|(from, len, to)| Mutation::Duplicate { from, len, to }),
        1 => at.clone().prop_map(|at| Mutation::DuplicateLine { at }),
        1 => (at.clone(), prop::collection::vec(any::<u8>(), 1..6))
            .prop_map(|(at, bytes)| Mutation::Insert { at, bytes }),
        1 => (at.clone(), prop::collection::vec(any::<u8>(), 1..4))
            .prop_map(|(at, bytes)| Mutation::Overwrite { at, bytes }),
        4 => (at, 0..LITERALS.len()).prop_map(|(at, k)| Mutation::Number { at, k }),
    ]
}

fn pos(at: f64, len: usize) -> usize {
    ((at * len as f64) as usize).min(len)
}

/// Byte ranges of the number literals of `text` (a run of digits and `.eE+-_` that holds a
/// digit and does not continue a word).
fn numbers(text: &[u8]) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut i = 0;
    while i < text.len() {
        let starts = (text[i].is_ascii_digit() || text[i] == b'-' || text[i] == b'+')
            && (i == 0 || !(text[i - 1].is_ascii_alphanumeric() || text[i - 1] == b'_'));
        if starts {
            let mut j = i + 1;
            while j < text.len() && (text[j].is_ascii_digit() || b".eE+-_".contains(&text[j])) {
                j += 1;
            }
            if text[i..j].iter().any(u8::is_ascii_digit) {
                out.push((i, j));
            }
            i = j;
        } else {
            i += 1;
        }
    }
    out
}

fn apply(text: &mut Vec<u8>, m: &Mutation) {
    let n = text.len();
    match m {
        Mutation::Delete { at, len } => {
            let a = pos(*at, n);
            text.drain(a..(a + len).min(n));
        }
        Mutation::Duplicate { from, len, to } => {
            let a = pos(*from, n);
            let slice = text[a..(a + len).min(n)].to_vec();
            let t = pos(*to, n);
            text.splice(t..t, slice);
        }
        Mutation::DuplicateLine { at } => {
            let a = pos(*at, n);
            let start = text[..a]
                .iter()
                .rposition(|&b| b == b'\n')
                .map_or(0, |i| i + 1);
            let end = text[a..]
                .iter()
                .position(|&b| b == b'\n')
                .map_or(n, |i| a + i + 1);
            let mut line = text[start..end].to_vec();
            if line.last() != Some(&b'\n') {
                line.insert(0, b'\n');
            }
            text.splice(end..end, line);
        }
        Mutation::Insert { at, bytes } => {
            let a = pos(*at, n);
            text.splice(a..a, bytes.iter().copied());
        }
        Mutation::Overwrite { at, bytes } => {
            let a = pos(*at, n);
            let end = (a + bytes.len()).min(n);
            text.splice(a..end, bytes.iter().copied());
        }
        Mutation::Number { at, k } => {
            let nums = numbers(text);
            if nums.is_empty() {
                return;
            }
            let (a, b) = nums[pos(*at, nums.len() - 1)];
            text.splice(a..b, LITERALS[*k].bytes());
        }
    }
}

/// True when `text` shows inf or NaN as a number: a token (split at anything but letters,
/// digits, `.`, `+`, `-`) spelled nan, inf or infinity, in any case and sign.
fn has_non_finite(text: &str) -> bool {
    text.split(|c: char| !(c.is_alphanumeric() || c == '.' || c == '+' || c == '-'))
        .map(|t| t.trim_start_matches(['+', '-']).to_ascii_lowercase())
        .any(|t| t == "nan" || t == "inf" || t == "infinity")
}

/// The sections of the schema: an error naming `SECTION.field` names a schema field.
const SECTIONS: &[&str] = &[
    "body.",
    "damping.",
    "hill.",
    "chart.",
    "cursor.",
    "trajectory.",
    "bookmarks",
    "version",
    "mode",
    "description",
];

/// Load, chart 10x5, render 60x20; Err(why) when a property fails.
fn check(name: &str, bytes: &[u8]) -> Result<(), String> {
    let dir = tempfile::tempdir().map_err(|e| e.to_string())?;
    let path = dir.path().join(format!("{name}.toml"));
    std::fs::write(&path, bytes).map_err(|e| e.to_string())?;
    let origin = path.to_str().unwrap();
    let scenario = match preset::load(origin) {
        Ok(s) => s,
        Err(e) => {
            let msg = e.to_string();
            let located = msg
                .strip_prefix(origin)
                .and_then(|rest| rest.strip_prefix(':'))
                .is_some_and(|rest| {
                    let mut parts = rest.splitn(3, ':');
                    let line = parts.next().unwrap_or("");
                    let col = parts.next().unwrap_or("");
                    !line.is_empty()
                        && !col.is_empty()
                        && line.bytes().all(|b| b.is_ascii_digit())
                        && col.bytes().all(|b| b.is_ascii_digit())
                });
            let names_field = msg.starts_with(origin) && SECTIONS.iter().any(|s| msg.contains(s));
            if !(located || names_field) {
                return Err(format!("unlocated error: {msg}"));
            }
            if msg.contains('\n') {
                return Err(format!("error of more than one line: {msg:?}"));
            }
            return Ok(());
        }
    };
    let mut s = scenario;
    s.chart.grid = [10, 5];
    let chart = s
        .chart(&s.chart_spec(), &AtomicBool::new(false))
        .map_err(|e| format!("chart of a loaded preset failed: {e}"))?;
    if chart.points.len() != 50 {
        return Err(format!("{} chart points", chart.points.len()));
    }
    for p in &chart.points {
        let values = [
            Some(p.delta),
            Some(p.epsilon),
            p.max_abs,
            p.xi_bar,
            p.forcing,
            p.amplitude,
        ];
        if values.iter().flatten().any(|v| !v.is_finite()) {
            return Err(format!("non-finite chart point {p:?}"));
        }
    }
    let (frame, errors) =
        render_report(&s, name, 60, 20, None, &TuiOptions::plain(Marker::Braille))
            .map_err(|e| format!("render failed: {e}"))?;
    if has_non_finite(&frame) {
        return Err(format!("non-finite number in the frame:\n{frame}"));
    }
    if let Some(e) = errors.iter().find(|e| has_non_finite(e)) {
        return Err(format!("non-finite number in an analysis error: {e}"));
    }
    Ok(())
}

proptest! {
    #![proptest_config(Config {
        // About a third of the cases load (each then costs up to ~2 s of chart and frame), the
        // rest fail in milliseconds: about 20 s in all on 2 cores.
        cases: 64,
        // Each case in its own process, killed after 60 s (a hang fails the case; the slowest
        // cases, windows up to epsilon = 1000, take a few seconds).
        timeout: 60_000,
        // A fixed seed keeps CI deterministic (a random run found the case kept in
        // `a_huge_initial_roll_draws_finite_axes`); remove `rng_seed` to explore.
        rng_seed: proptest::test_runner::RngSeed::Fixed(20_261_215),
        ..Config::default()
    })]

    #[test]
    fn mutated_builtin_presets_load_chart_and_render_or_fail_located(
        k in 0..preset::builtin_names().len(),
        mutations in prop::collection::vec(mutation(), 1..4),
    ) {
        let name = preset::builtin_names()[k];
        let mut bytes = preset::builtin_text(name).unwrap().as_bytes().to_vec();
        for m in &mutations {
            apply(&mut bytes, m);
        }
        if let Err(why) = check(name, &bytes) {
            prop_assert!(false, "{}: {}\n--- file ---\n{}", name, why, String::from_utf8_lossy(&bytes));
        }
    }
}

#[test]
fn the_mutations_change_the_file_and_the_detector_sees_non_finite_tokens() {
    // Number replacement hits a literal of the default preset (an assignment's value).
    let text = preset::builtin_text("default").unwrap();
    let mut b = text.as_bytes().to_vec();
    apply(&mut b, &Mutation::Number { at: 0.5, k: 8 });
    assert_ne!(b, text.as_bytes());
    assert!(String::from_utf8_lossy(&b).contains("nan"));
    // The detector sees inf / NaN tokens and not words that merely contain them.
    assert!(has_non_finite("max 1.2 -inf x") && has_non_finite("(got NaN)"));
    assert!(!has_non_finite("info influence nano 1e-3"));
    // A non-finite literal where a finite number is required is a located error.
    let bad = text.replace("density = 990.0", "density = nan");
    let e = preset::parse(&bad, "x.toml").unwrap_err().to_string();
    assert!(
        e.starts_with("x.toml:") && e.contains("body.density"),
        "{e}"
    );
    assert!(check("default", bad.as_bytes()).is_ok());
    // An unmutated preset passes (chart and frame included).
    check("hill", preset::builtin_text("hill").unwrap().as_bytes()).unwrap();
}

#[test]
fn a_huge_initial_roll_draws_finite_axes() {
    // Found by a random run: `psi0 = 1e308` in the hill preset made the roll pane's y axis
    // span 2.1e308 (beyond f64), and its tick label read NaN.
    let text = preset::builtin_text("hill").unwrap();
    assert!(text.contains("psi0 = 0.01"));
    for v in ["1e308", "-1e308", "1.7976931348623157e308"] {
        let mutated = text.replace("psi0 = 0.01", &format!("psi0 = {v}"));
        check("hill", mutated.as_bytes()).unwrap_or_else(|why| panic!("psi0 = {v}: {why}"));
    }
}

#[test]
fn an_axis_window_near_the_f64_range_draws_promptly() {
    // Found by an exhaustive single-literal scan: `x_range = [0.02, 1e308]` on the gait plane
    // made the canvas map a curve's end to subpixel ~1.6e10 (the product (x - x0) * resolution
    // overflowed f64), and its line drawing walked every subpixel up to it: the frame never
    // finished. Such windows are now drawn in normalised coordinates.
    let text = preset::builtin_text("gait-plane").unwrap();
    assert!(text.contains("x_range = [0.02, 1.0]"));
    for w in ["[0.02, 1e308]", "[-1e308, 1e307]"] {
        let mutated = text.replace("x_range = [0.02, 1.0]", &format!("x_range = {w}"));
        let (tx, rx) = std::sync::mpsc::channel();
        std::thread::spawn(move || {
            let _ = tx.send(check("gait-plane", mutated.as_bytes()));
        });
        let r = rx
            .recv_timeout(std::time::Duration::from_secs(60))
            .unwrap_or_else(|_| panic!("x_range = {w}: no frame within 60 s"));
        r.unwrap_or_else(|why| panic!("x_range = {w}: {why}"));
    }
}

#[test]
fn an_axis_window_wider_than_f64_is_refused_naming_the_field() {
    let text = preset::builtin_text("gait-plane").unwrap();
    let mutated = text.replace("x_range = [0.02, 1.0]", "x_range = [-1e308, 1e308]");
    let e = preset::parse(&mutated, "g.toml").unwrap_err().to_string();
    assert!(
        e.starts_with("g.toml:") && e.contains("chart.x_range") && e.contains("width"),
        "{e}"
    );
}
