//! Malformed and invalid preset files: each gets one clear message naming the file, the line
//! and column, and the field (with the valid range where one applies), and nothing panics.

use sleigh_roll::app::preset::{self, PresetError};

const ORIGIN: &str = "my.toml";

/// (what is broken, file text, message fragments that must all appear)
const CASES: &[(&str, &str, &[&str])] = &[
    (
        "bad TOML syntax",
        "version = 1\nmode = \"sleigh\n",
        &["my.toml:2:"],
    ),
    (
        "unknown top-level field",
        "version = 1\ncolour = 3\n",
        &["my.toml:2:1", "colour", "unknown field"],
    ),
    (
        "unknown body field",
        "version = 1\n[body]\ndensity = 990.0\ndensty = 3.0\n",
        &["my.toml:4:1", "body.densty", "unknown field"],
    ),
    (
        "wrong type",
        "version = 1\n[body]\ndensity = \"heavy\"\n",
        &["my.toml:3:11", "body.density", "invalid type"],
    ),
    (
        "negative density",
        "version = 1\n[body]\ndensity = -3.0\n",
        &["my.toml:3:1", "body.density must be > 0 (got -3)"],
    ),
    (
        "a < c",
        "version = 1\n[body]\nsemi_major = 0.04\nsemi_minor = 0.05\n",
        &["my.toml:3:1", "body.semi_major", ">= body.semi_minor"],
    ),
    (
        "empty window",
        "version = 1\n[chart]\ndelta = [1.0, 1.0]\n",
        &["my.toml:3:1", "chart.delta", "min < max"],
    ),
    (
        "reversed window",
        "version = 1\n[chart]\nepsilon = [1.0, 0.0]\n",
        &["my.toml:3:1", "chart.epsilon", "min < max"],
    ),
    (
        "grid 0",
        "version = 1\n[chart]\ngrid = [0, 50]\n",
        &["my.toml:3:1", "chart.grid", "2..=2000"],
    ),
    (
        "absurd grid",
        "version = 1\n[chart]\ngrid = [100, 100000]\n",
        &["my.toml:3:1", "chart.grid", "2..=2000"],
    ),
    (
        "unknown mode",
        "version = 1\nmode = \"boat\"\n",
        &["my.toml:2:8", "mode", "unknown variant `boat`"],
    ),
    (
        "version 2",
        "version = 2\n",
        &["my.toml:1:1", "version must be 1 (got 2)"],
    ),
    (
        "unknown layer",
        "version = 1\n[chart]\nlayer = \"colour\"\n",
        &["my.toml:3:9", "chart.layer", "unknown variant `colour`"],
    ),
    (
        "unknown overlay",
        "version = 1\n[chart]\noverlays = [\"curves\", \"grid\"]\n",
        &["my.toml:3:", "chart.overlays", "unknown variant `grid`"],
    ),
    (
        "unknown trajectory model",
        "version = 1\n[trajectory]\nmodels = [\"chaotic\"]\n",
        &[
            "my.toml:3:",
            "trajectory.models",
            "unknown variant `chaotic`",
        ],
    ),
    (
        "unknown added-mass model",
        "version = 1\n[body]\nadded_mass = \"heavy\"\n",
        &["my.toml:3:", "body.added_mass", "heavy"],
    ),
    (
        "periods 0",
        "version = 1\n[trajectory]\nperiods = 0\n",
        &["my.toml:3:1", "trajectory.periods", "1..="],
    ),
    (
        "NaN value",
        "version = 1\n[hill]\nxi0 = nan\n",
        &["my.toml:3:1", "hill.xi0", "finite"],
    ),
    (
        "negative grid (wrong type for usize)",
        "version = 1\n[chart]\ngrid = [-5, 10]\n",
        &["my.toml:3:", "chart.grid"],
    ),
    (
        "grid of wrong length",
        "version = 1\n[chart]\ngrid = [100]\n",
        &["my.toml:3:", "chart.grid"],
    ),
    (
        "unknown damping field",
        "version = 1\n[damping]\nxi = 0.2\n",
        &["my.toml:3:1", "damping.xi", "unknown field"],
    ),
    (
        "negative explicit added mass",
        "version = 1\n[body]\nadded_mass = { m11 = 1.0, m22 = -2.0, m44 = 0.0, m55 = 0.0 }\n",
        &["my.toml:3:27", "body.added_mass.m22 must be >= 0"],
    ),
];

#[test]
fn malformed_presets_give_one_clear_message() {
    let mut failures = Vec::new();
    for (what, text, fragments) in CASES {
        let result = std::panic::catch_unwind(|| preset::parse(text, ORIGIN));
        let Ok(result) = result else {
            failures.push(format!("{what}: panicked"));
            continue;
        };
        let msg = match result {
            Ok(_) => {
                failures.push(format!("{what}: accepted"));
                continue;
            }
            Err(e) => e.to_string(),
        };
        if msg.contains('\n') {
            failures.push(format!("{what}: message has several lines: {msg:?}"));
        }
        for f in *fragments {
            if !msg.contains(f) {
                failures.push(format!("{what}: {msg:?} lacks {f:?}"));
            }
        }
    }
    assert!(CASES.len() >= 10);
    assert!(failures.is_empty(), "\n{}", failures.join("\n"));
}

#[test]
fn validation_error_without_the_key_in_the_file_has_no_bogus_location() {
    // semi_minor is raised above the default semi_major: the file has no semi_major key, so the
    // message points at the [body] table header.
    let e = preset::parse("version = 1\n\n[body]\nsemi_minor = 0.2\n", ORIGIN).unwrap_err();
    let msg = e.to_string();
    assert!(msg.starts_with("my.toml:3:2: body.semi_major"), "{msg}");
    assert!(matches!(e, PresetError::Invalid { .. }));
}

#[test]
fn unknown_preset_lists_the_builtin_names() {
    let e = preset::load("no-such-preset").unwrap_err();
    let msg = e.to_string();
    assert!(msg.contains("unknown preset `no-such-preset`"), "{msg}");
    assert!(
        msg.contains("default") && msg.contains("fig3a-mathieu"),
        "{msg}"
    );
}

#[test]
fn a_file_path_loads_and_errors_name_the_file() {
    let dir =
        std::env::temp_dir().join(format!("sleigh-roll-presets-errors-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let good = dir.join("good.toml");
    std::fs::write(&good, "version = 1\n[body]\nc_psi = 0.02\n").unwrap();
    let s = preset::load(good.to_str().unwrap()).unwrap();
    assert_eq!(s.body.c_psi, 0.02);
    let bad = dir.join("bad.toml");
    std::fs::write(&bad, "version = 1\n[body]\nc_psi = -0.02\n").unwrap();
    let msg = preset::load(bad.to_str().unwrap()).unwrap_err().to_string();
    assert!(
        msg.starts_with(&format!("{}:3:1: body.c_psi must be >= 0", bad.display())),
        "{msg}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
