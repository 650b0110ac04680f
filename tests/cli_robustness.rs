//! The reproducers of issue 10 through the binary: exit codes (2 usage, 1 failure), no
//! non-finite number in any output (class `overflow`), bounded inputs refused with the cap,
//! located errors.

#[path = "support/cli.rs"]
mod cli;

use cli::{run, stderr, stdout};

/// Exit code of `args`, with its stderr for the failure message.
fn code(args: &[&str]) -> (i32, String) {
    let o = run(args);
    (o.status.code().expect("exit code"), stderr(&o))
}

/// True when `text` holds inf or NaN as a number (a field of CSV or a JSON value).
fn has_non_finite(text: &str) -> bool {
    text.split(|c: char| c == ',' || c == '\n' || c.is_whitespace() || c == ':')
        .map(|f| f.trim_matches(|c| c == '"' || c == '[' || c == ']'))
        .any(|f| {
            let l = f.to_ascii_lowercase();
            matches!(
                l.as_str(),
                "inf" | "-inf" | "+inf" | "nan" | "-nan" | "infinity" | "-infinity"
            )
        })
}

#[test]
fn usage_errors_exit_2() {
    let cases: &[&[&str]] = &[
        // Out of range (exited 1 before).
        &["chart", "--grid", "0x0"],
        &["chart", "--grid", "2001x10"],
        &["curves", "--samples", "0"],
        &["curves", "--samples", "100000"],
        &["curves", "--n-max", "1000"],
        &["curves", "--epsilon-max", "10000"],
        &["curves", "--epsilon-max=-1"],
        &["simulate", "--periods", "0"],
        &["simulate", "--periods", "10001"],
        &["simulate", "--samples-per-period", "0"],
        &[
            "simulate",
            "--periods",
            "10000",
            "--samples-per-period",
            "10000",
        ],
        &["render", "--size", "65535x65535"],
        &["render", "--size", "6000x6000"],
        &["render", "--size", "0x10"],
        &["floquet", "--delta", "1e300", "--epsilon", "0.1"],
        &["render", "--cursor", "1e300,0.1"],
        // Unparsable or reversed (exited 2 before too).
        &["chart", "--grid", "10x-1"],
        &["chart", "--delta=1:0"],
        // Windows whose span is not finite or that leave the accepted range.
        &[
            "chart",
            "--mode",
            "hill",
            "--grid",
            "3x2",
            "--delta=-1e308:1e308",
        ],
        &["chart", "--delta=-0.25:1e308"],
        &["chart", "--epsilon", "0:1e9"],
        // --set and preset names typed wrong.
        &["floquet", "--set", "body.density=-3"],
        &["chart", "--set", "chart.delta=[-0.25,1e308]"],
        &["chart", "--set", "chart.grid=[0,0]"],
        &["floquet", "--set", "nonsense"],
        &["floquet", "--preset", "no-such-preset-or-file"],
        // Contradicting flags.
        &["floquet", "--mode", "sleigh", "--xi0", "0.1"],
        &["floquet", "--mode", "hill", "--xi-bar", "0.1"],
    ];
    let mut bad = Vec::new();
    for args in cases {
        let (c, err) = code(args);
        if c != 2 {
            bad.push(format!("{args:?} exited {c}: {err}"));
        }
        if err.trim().is_empty() {
            bad.push(format!("{args:?} printed no message"));
        }
    }
    assert!(bad.is_empty(), "\n{}", bad.join("\n"));
}

#[test]
fn caps_are_named_in_the_message() {
    let (_, e) = code(&["curves", "--samples", "100000"]);
    assert!(e.contains("1..=10000"), "{e}");
    let (_, e) = code(&["render", "--size", "6000x6000"]);
    assert!(e.contains("1000x500"), "{e}");
    let (_, e) = code(&[
        "simulate",
        "--periods",
        "10000",
        "--samples-per-period",
        "10000",
    ]);
    assert!(e.contains("1000000"), "{e}");
    let (_, e) = code(&["chart", "--set", "chart.delta=[-0.25,1e308]"]);
    assert!(
        e.contains("--set chart.delta=[-0.25,1e308]") && e.contains("1000"),
        "{e}"
    );
    let o = run(&["curves", "--help"]);
    let h = stdout(&o);
    assert!(h.contains("1..=10000") && h.contains("0..=50"), "{h}");
}

#[test]
fn valid_requests_that_fail_exit_1() {
    // An unreachable point (sleigh mode).
    let (c, e) = code(&["floquet", "--delta", "-3", "--epsilon", "0.1"]);
    assert_eq!(c, 1, "{e}");
    assert!(e.contains("unreachable"), "{e}");
    // A bad preset file.
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.toml");
    std::fs::write(&bad, "version = 1\n[chart]\ngrid = [0, 50]\n").unwrap();
    let (c, e) = code(&["chart", "--preset", bad.to_str().unwrap()]);
    assert_eq!(c, 1, "{e}");
    assert!(e.contains("bad.toml:3:1"), "{e}");
    // An I/O error: the target directory does not exist.
    let out = dir.path().join("missing").join("x.toml");
    let (c, e) = code(&["save", "--out", out.to_str().unwrap()]);
    assert_eq!(c, 1, "{e}");
}

/// The chart rows' (max_abs, class) pairs.
fn chart_rows(args: &[&str]) -> Vec<(String, String)> {
    let o = run(args);
    assert!(o.status.success(), "{args:?}: {}", stderr(&o));
    let text = stdout(&o);
    assert!(!has_non_finite(&text), "{args:?} printed inf/NaN:\n{text}");
    text.lines()
        .skip(1)
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            (f[2].to_string(), f[3].to_string())
        })
        .collect()
}

#[test]
fn overflowing_multipliers_are_class_overflow_with_empty_max_abs() {
    let cases: &[&[&str]] = &[
        &[
            "chart",
            "--set",
            "body.water_density=10000",
            "--grid",
            "20x10",
        ],
        &["chart", "--set", "body.density=100", "--grid", "20x10"],
        &["chart", "--set", "body.gravity=10001", "--grid", "20x10"],
        &[
            "chart",
            "--set",
            "body.added_mass={m11=1,m22=10,m44=0,m55=0}",
            "--grid",
            "20x10",
        ],
        &[
            "chart",
            "--delta=-0.2046023011505753:-0.2",
            "--epsilon",
            "0.060530265132566284:0.07",
            "--grid",
            "2x2",
        ],
        &["chart", "--mode", "hill", "--grid", "3x2", "--xi0=-1000"],
    ];
    for args in cases {
        let rows = chart_rows(args);
        let overflow: Vec<_> = rows.iter().filter(|r| r.1 == "overflow").collect();
        assert!(!overflow.is_empty(), "{args:?}: no overflow row");
        assert!(overflow.iter().all(|r| r.0.is_empty()), "{args:?}");
        // Every other reachable row has a finite max_abs.
        for (m, c) in &rows {
            if c != "overflow" && c != "unreachable" {
                assert!(m.parse::<f64>().unwrap().is_finite(), "{args:?}: {m} {c}");
            }
        }
    }
    // Hill mode with xi0 = -1000: det M = exp(2000 pi) is beyond f64 everywhere.
    let rows = chart_rows(&["chart", "--mode", "hill", "--grid", "3x2", "--xi0=-1000"]);
    assert!(rows.iter().all(|r| r.1 == "overflow"), "{rows:?}");
}

#[test]
fn floquet_reports_the_same_overflow_class_as_the_chart() {
    let (d, e) = ("-0.2046023011505753", "0.060530265132566284");
    let rows = chart_rows(&[
        "chart",
        &format!("--delta={d}:-0.2"),
        "--epsilon",
        &format!("{e}:0.07"),
        "--grid",
        "2x2",
    ]);
    let o = run(&["floquet", &format!("--delta={d}"), "--epsilon", e]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["class"], rows[0].1.as_str());
    assert_eq!(v["class"], "overflow");
    assert!(v["max_abs"].is_null() && v["trace"].is_null() && v["det"].is_null());
    // The exponents stay exact: Re mu_1 + Re mu_2 = -xi_bar (Abel).
    let re = |k: usize| v["exponents"][k]["re"].as_f64().unwrap();
    let xi_bar = v["xi_bar"].as_f64().unwrap();
    assert!((re(0) + re(1) + xi_bar).abs() < 1e-9 * xi_bar.abs(), "{v}");
    assert!(re(0) > 700.0 / std::f64::consts::TAU, "{v}");
}

#[test]
fn derived_quantity_failures_name_the_schema_field_and_location() {
    let dir = tempfile::tempdir().unwrap();
    for (field, value) in [
        ("semi_minor", "1e-320"),
        ("semi_major", "1e9"),
        ("density", "1e-320"),
    ] {
        let p = dir.path().join(format!("{field}.toml"));
        std::fs::write(&p, format!("version = 1\n\n[body]\n{field} = {value}\n")).unwrap();
        let (c, e) = code(&["chart", "--preset", p.to_str().unwrap()]);
        assert_eq!(c, 1, "{e}");
        let at = format!("{}:4:1: body.{field} = ", p.display());
        assert!(e.contains(&at), "{field}: {e}");
        assert!(!e.contains("body.volume"), "{field}: {e}");
        let set = format!("body.{field}={value}");
        let (c, e) = code(&["chart", "--set", &set]);
        assert_eq!(c, 2, "{e}");
        assert!(e.contains(&format!("--set {set}:")), "{e}");
        assert!(e.contains(&format!("body.{field} = ")), "{e}");
    }
}

#[test]
fn non_utf8_and_duplicate_keys_are_located() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("n.toml");
    std::fs::write(&p, b"version = 1\n[body]\ndensity = 9\xff0\n").unwrap();
    let (c, e) = code(&["floquet", "--preset", p.to_str().unwrap()]);
    assert_eq!(c, 1, "{e}");
    assert!(e.contains(&format!("{}:3:12", p.display())), "{e}");
    assert!(e.contains("UTF-8") && e.contains("byte offset 30"), "{e}");
    let p = dir.path().join("dup.toml");
    std::fs::write(&p, "version = 1\n[body]\ndensity = 990.0\ndensity = 1.0\n").unwrap();
    let (c, e) = code(&["floquet", "--preset", p.to_str().unwrap()]);
    assert_eq!(c, 1, "{e}");
    assert!(e.contains(&format!("{}:4:1", p.display())), "{e}");
    assert!(e.contains("duplicate key") && e.contains("density"), "{e}");
}

#[test]
fn absurd_windows_are_refused_quickly() {
    // The window used to take minutes (and print 1e308-sized deltas); now a usage error.
    let start = std::time::Instant::now();
    let (c, e) = code(&["chart", "--set", "chart.delta=[-0.25,1e308]"]);
    assert_eq!(c, 2, "{e}");
    assert!(e.contains("chart.delta"), "{e}");
    assert!(start.elapsed() < std::time::Duration::from_secs(20));
}

#[test]
fn curves_beyond_the_work_budget_fail_instead_of_running_for_hours() {
    // 10000 samples of tongues 0..=50 took over an hour; each cap alone is accepted.
    let (c, e) = code(&[
        "curves",
        "--mode",
        "hill",
        "--samples",
        "10000",
        "--n-max",
        "50",
        "--epsilon-max",
        "1",
    ]);
    assert_eq!(c, 1, "{e}");
    assert!(e.contains("work budget") && e.contains("--samples"), "{e}");
    // Within the budget the same flags give the curves.
    let o = run(&[
        "curves",
        "--mode",
        "hill",
        "--samples",
        "11",
        "--n-max",
        "3",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).lines().count() > 40);
}

#[test]
fn render_fails_when_its_frame_shows_an_analysis_error() {
    // The cursor (clamped into the window at delta = -0.25, epsilon = 0.02) is unreachable in
    // sleigh mode: the readout pane shows the error, and render exits 1 after printing it.
    let o = run(&["render", "--size", "80x24", "--set", "cursor.delta=-3"]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let (out, err) = (stdout(&o), stderr(&o));
    assert_eq!(out.lines().count(), 24, "{out}");
    assert!(out.contains("unreachable"), "{out}");
    assert!(
        err.contains("the frame shows an analysis error") && err.contains("readout:"),
        "{err}"
    );
    // At a reachable cursor the same frame size renders with status 0.
    let o = run(&["render", "--size", "80x24"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
}

#[test]
fn nonlinear_simulations_are_bounded_a_priori_and_fail_once() {
    // 10000 periods at the default point: about 1.3e7 Dopri5 steps estimated (5.6e6 counted,
    // seconds of work), over the run's budget of 1e6: refused before any work, naming the
    // knobs.
    let (c, e) = code(&[
        "simulate",
        "--model",
        "nonlinear",
        "--periods",
        "10000",
        "--samples-per-period",
        "1",
    ]);
    assert_eq!(c, 1, "{e}");
    assert!(
        e.contains("Dopri5 steps, more than the work budget of 1e6")
            && e.contains("lower --periods or body.c_psi"),
        "{e}"
    );
    // 500 periods are within it and run to the end.
    let o = run(&[
        "simulate",
        "--model",
        "nonlinear",
        "--periods",
        "500",
        "--samples-per-period",
        "1",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    assert_eq!(text.lines().count(), 1 + 501, "rows");
    assert!(!has_non_finite(&text));
    let last: f64 = text
        .lines()
        .last()
        .unwrap()
        .split(',')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    assert!(
        (last - 500.0 * std::f64::consts::TAU).abs() < 1e-9,
        "{last}"
    );
    // A run that fails says why once, on one line.
    let (c, e) = code(&[
        "simulate",
        "--model",
        "nonlinear",
        "--periods",
        "5",
        "--psi0",
        "1e150",
        "--psidot0",
        "1e150",
    ]);
    assert_eq!(c, 1, "{e}");
    assert_eq!(e.trim().lines().count(), 1, "{e}");
    let first = e.split(": ").nth(1).unwrap_or("");
    assert_eq!(e.matches(first).count(), 1, "repeated message: {e}");
}

/// Every `chart` is estimated before any work (`app::budget::chart_seconds`): a 2000 x 2000
/// chart with strong roll damping (1024 Magnus steps at every point, ~100 s) and a 400 x 200
/// full-model chart (~6 min) are refused at once with exit 1 naming `--grid` and `--shard`;
/// one twentieth of the full-model chart is within the budget.
#[test]
fn charts_over_the_work_budget_are_refused_before_any_work() {
    for args in [
        &["chart", "--grid", "2000x2000", "--set", "body.c_psi=2"][..],
        &[
            "chart",
            "--preset",
            "full-vs-reduced",
            "--layer",
            "full",
            "--grid",
            "400x200",
        ][..],
    ] {
        let (c, err) = code(args);
        assert_eq!(c, 1, "{args:?}: {err}");
        assert!(
            err.contains("this chart needs about")
                && err.contains("more than the budget of 60 s: lower --grid, or compute it in parts with --shard K/N"),
            "{args:?}: {err}"
        );
    }
    use sleigh_roll::analysis::chart::Layers;
    use sleigh_roll::app::budget::chart_refusal;
    let s = sleigh_roll::app::preset::load("full-vs-reduced").unwrap();
    let full = Layers {
        full: true,
        ..Layers::default()
    };
    assert!(
        chart_refusal(&s, full, 80_000)
            .unwrap()
            .contains("80000 points with the full model")
    );
    assert_eq!(chart_refusal(&s, full, 4_000), None);
    let s = sleigh_roll::app::preset::load("default").unwrap();
    assert_eq!(chart_refusal(&s, Layers::default(), 4_000_000), None);
}

/// A chart figure is bounded the same way before any work (its chart and the sharp
/// boundaries' extra points, at most three times the chart's on a full-model layer): the
/// full-vs-reduced figure on 200 x 100 is refused at once and writes nothing; the preset's
/// own 100 x 50 and the default figure are accepted by the estimate.
#[test]
fn figures_over_the_work_budget_are_refused_before_any_work() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("f.svg");
    let out_s = out.to_str().unwrap();
    let (c, err) = code(&[
        "figure",
        "--preset",
        "full-vs-reduced",
        "--grid",
        "200x100",
        "--out",
        out_s,
    ]);
    assert_eq!(c, 1, "{err}");
    assert!(
        err.contains("this figure needs about")
            && err.contains("more than the budget of 180 s: lower --grid"),
        "{err}"
    );
    assert!(!out.exists());
    use sleigh_roll::app::budget::figure_refusal;
    let load = |n: &str| sleigh_roll::app::preset::load(n).unwrap();
    assert_eq!(figure_refusal([&load("full-vs-reduced")]), None);
    assert_eq!(figure_refusal([&load("default")]), None);
    let fig4: Vec<_> = [
        "fig4a-periodic-damping",
        "fig4b-periodic-damping",
        "fig4c-periodic-damping",
    ]
    .into_iter()
    .map(load)
    .collect();
    assert_eq!(figure_refusal(fig4.iter()), None);
}
