//! The binary's `presets`, `save` and `--help`, and how it reports bad input (stderr, exit code).

#[path = "support/cli.rs"]
mod cli;

use cli::{run, stderr, stdout};

#[test]
fn presets_lists_every_builtin_with_a_description() {
    let o = run(&["presets"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    let names: Vec<&str> = out
        .lines()
        .map(|l| l.split_whitespace().next().unwrap())
        .collect();
    for want in [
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
        "fig7-forcing-coefficient",
        "fig8-nonlinear",
        "fig9-response-amplitude",
    ] {
        assert!(names.contains(&want), "{want} missing from\n{out}");
    }
    for line in out.lines() {
        let desc = line.split_once(' ').unwrap().1.trim();
        assert!(desc.len() > 10, "no description: {line}");
    }
}

#[test]
fn save_writes_the_overridden_scenario_and_refuses_to_overwrite() {
    let dir = std::env::temp_dir().join(format!("sleigh-roll-cli-save-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("mine.toml");
    let _ = std::fs::remove_file(&out);
    let o = run(&[
        "save",
        "--preset",
        "fig3a-mathieu",
        "--set",
        "body.c_psi=0.003",
        "--set=chart.delta=[-0.5,1.0]",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let saved = sleigh_roll::app::preset::load(out.to_str().unwrap()).unwrap();
    let mut want = sleigh_roll::app::preset::load("fig3a-mathieu").unwrap();
    want.body.c_psi = 0.003;
    want.chart.delta = [-0.5, 1.0];
    assert_eq!(saved, want);

    let o = run(&["save", "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("already exists (use --force to overwrite)"),
        "{}",
        stderr(&o)
    );
    assert_eq!(
        sleigh_roll::app::preset::load(out.to_str().unwrap()).unwrap(),
        want
    );

    let o = run(&["save", "--force", "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        sleigh_roll::app::preset::load(out.to_str().unwrap()).unwrap(),
        sleigh_roll::app::preset::load("default").unwrap()
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bad_presets_and_overrides_fail_with_one_line_on_stderr() {
    let dir = std::env::temp_dir().join(format!("sleigh-roll-cli-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("bad.toml");
    std::fs::write(&bad, "version = 1\n[body]\ndensity = -3.0\n").unwrap();
    let bad = bad.to_str().unwrap().to_string();
    // (args, message, exit code): 2 for what was typed wrong on the command line (an unknown
    // preset name, a bad --set), 1 for a bad file.
    let cases: Vec<(Vec<&str>, String, i32)> = vec![
        (
            vec!["save", "--preset", "nope", "--out", "x.toml"],
            "unknown preset `nope`".into(),
            2,
        ),
        (vec!["presets", "--preset", &bad], String::new(), 0),
        (
            vec!["save", "--preset", &bad, "--out", "x.toml"],
            format!("{bad}:3:1: body.density must be > 0 (got -3)"),
            1,
        ),
        (
            vec!["save", "--set", "body.densty=1", "--out", "x.toml"],
            "--set body.densty=1: body.densty: unknown field `densty`".into(),
            2,
        ),
    ];
    for (args, want, code) in cases {
        let o = run(&args);
        if want.is_empty() {
            // `presets` does not read the scenario.
            assert!(o.status.success());
            continue;
        }
        assert_eq!(o.status.code(), Some(code), "{args:?}");
        let err = stderr(&o);
        assert!(err.contains(&want), "{args:?}: {err:?} lacks {want:?}");
        assert_eq!(err.trim_end().lines().count(), 1, "{err:?}");
        assert!(stdout(&o).is_empty());
    }
    assert!(!std::path::Path::new("x.toml").exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn every_subcommand_has_help_and_usage_errors_exit_2() {
    for sub in [
        "limit-cycle",
        "inverse",
        "simulate",
        "floquet",
        "chart",
        "curves",
        "presets",
        "save",
        "render",
    ] {
        let o = run(&[sub, "--help"]);
        assert!(o.status.success(), "{sub}");
        assert!(stdout(&o).contains("Usage: sleigh-roll"), "{sub}");
    }
    let o = run(&["--help"]);
    assert!(stdout(&o).contains("--preset"));
    let o = run(&["chart", "--grid", "ten"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("NDxNE"), "{}", stderr(&o));
    let o = run(&["chart", "--delta", "2.5:-0.25"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("MIN must be < MAX"), "{}", stderr(&o));
    let o = run(&["no-such-subcommand"]);
    assert_eq!(o.status.code(), Some(2));
}
