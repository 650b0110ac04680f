//! Test support for the CLI tests (tests/cli_*.rs): the `sleigh-roll` binary run to
//! completion, its output as text (which must be UTF-8), a run that must succeed (failing with
//! its arguments and stderr otherwise), and small readers of its JSON and CSV.
#![allow(dead_code)]

use serde_json::Value;
use std::process::{Command, Output};

/// Run the binary with `args` to completion.
pub fn run(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_sleigh-roll"))
        .args(args)
        .output()
        .expect("run sleigh-roll")
}

/// What a run printed on stdout (UTF-8).
pub fn stdout(o: &Output) -> String {
    String::from_utf8(o.stdout.clone()).expect("stdout is UTF-8")
}

/// What a run printed on stderr (UTF-8).
pub fn stderr(o: &Output) -> String {
    String::from_utf8(o.stderr.clone()).expect("stderr is UTF-8")
}

/// The stdout of a run that must succeed.
#[track_caller]
pub fn ok(args: &[&str]) -> Vec<u8> {
    let o = run(args);
    assert!(
        o.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    o.stdout
}

/// [`ok`] as text (UTF-8).
#[track_caller]
pub fn ok_text(args: &[&str]) -> String {
    String::from_utf8(ok(args)).unwrap_or_else(|e| panic!("{args:?}: {e}"))
}

/// The exit code and stderr of a run (expected to fail).
pub fn fails(args: &[&str]) -> (Option<i32>, String) {
    let o = run(args);
    (
        o.status.code(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

/// The JSON a successful run printed.
#[track_caller]
pub fn json(args: &[&str]) -> Value {
    serde_json::from_str(&ok_text(args)).unwrap_or_else(|e| panic!("{args:?}: {e}"))
}

/// A JSON value that must be a number.
#[track_caller]
pub fn number(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

/// The number under `key` of a JSON object.
#[track_caller]
pub fn num(v: &Value, key: &str) -> f64 {
    v[key]
        .as_f64()
        .unwrap_or_else(|| panic!("{key} missing in {v}"))
}

/// A CSV text as its header line and its rows split at commas.
#[track_caller]
pub fn csv(text: &str) -> (String, Vec<Vec<String>>) {
    let mut lines = text.lines();
    let header = lines.next().expect("a header").to_string();
    let rows = lines
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect();
    (header, rows)
}
