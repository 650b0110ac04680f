//! The reduced-model subcommands from outside: negative numbers in every spelling, the
//! forcing layer at its pole, `render --color always`.

#[path = "support/cli.rs"]
mod cli;

use cli::{fails, ok_text, run};

#[test]
fn negative_numbers_in_exponent_and_leading_dot_form_are_values() {
    // `--flag -7e-05` must mean the same as `--flag=-7e-05` (clap took "-7" for a flag).
    let cases: [&[&str]; 4] = [
        &[
            "floquet",
            "--mode",
            "hill",
            "--epsilon",
            "0.1",
            "--delta",
            "-7e-05",
        ],
        &[
            "floquet", "--mode", "hill", "--delta", "1", "--xi0", "-5e-1",
        ],
        &[
            "floquet",
            "--mode",
            "hill",
            "--epsilon",
            "0.2",
            "--delta",
            "-.5",
        ],
        &[
            "simulate",
            "--mode",
            "hill",
            "--periods",
            "1",
            "--psi0",
            "-1e-2",
        ],
    ];
    for args in cases {
        let spaced = ok_text(args);
        let n = args.len();
        let joined = format!("{}={}", args[n - 2], args[n - 1]);
        let mut eq: Vec<&str> = args[..n - 2].to_vec();
        eq.push(&joined);
        assert_eq!(spaced, ok_text(&eq), "{args:?}");
    }
    // The value really arrived: psi(0) = -0.01 is the first row of the trajectory.
    let csv = ok_text(&[
        "simulate",
        "--mode",
        "hill",
        "--periods",
        "1",
        "--psi0",
        "-1e-2",
    ]);
    let first: Vec<&str> = csv.lines().nth(1).unwrap().split(',').collect();
    assert_eq!((first[0], first[1]), ("0", "-0.01"), "{csv:.200}");
    // xi0 = -0.5: det M = exp(pi) by Abel's identity.
    let j = ok_text(&[
        "floquet", "--mode", "hill", "--delta", "1", "--xi0", "-5e-1",
    ]);
    let v: serde_json::Value = serde_json::from_str(&j).unwrap();
    let det = v["det"].as_f64().unwrap();
    assert!(
        (det / std::f64::consts::PI.exp() - 1.0).abs() < 1e-12,
        "{j}"
    );
    // Real usage errors stay exit 2: a flag where a number belongs, a word, a missing value.
    for bad in [
        &["floquet", "--mode", "hill", "--delta", "--xi0", "1"][..],
        &["floquet", "--mode", "hill", "--delta", "-x"],
        &["floquet", "--mode", "hill", "--delta"],
        &["curves", "--epsilon-max", "-1e-3"],
    ] {
        let o = run(bad);
        assert_eq!(
            o.status.code(),
            Some(2),
            "{bad:?}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
    }
}

#[test]
fn the_forcing_layer_is_empty_at_the_pole() {
    // Sleigh mode: the inverse map's delta at the grid's 0.25 is a few ulps off 1/4, where
    // |C1 / (4 delta - 1)| printed 2.4e16; the layer is empty there and finite beside it.
    let csv = ok_text(&[
        "chart",
        "--preset",
        "fig7-forcing-coefficient",
        "--grid",
        "12x3",
        "--layer",
        "forcing",
    ]);
    let mut at_pole = 0;
    for line in csv.lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        let delta: f64 = f[0].parse().unwrap();
        if delta == 0.25 {
            assert_eq!(f[4], "", "{line}");
            at_pole += 1;
        } else if f[3] != "unreachable" {
            let v: f64 = f[4].parse().unwrap();
            assert!(v < 1e3, "{line}");
        }
    }
    assert_eq!(at_pole, 3);
}

#[test]
fn render_color_always_prints_sgr_colours() {
    let plain = ok_text(&["render", "--size", "80x24"]);
    assert!(!plain.contains('\x1b'), "{plain:.200}");
    let coloured = ok_text(&["render", "--size", "80x24", "--color", "always"]);
    // SGR sequences with foreground colours (31 red for the unstable-T heat in the default
    // theme, 36 cyan frame; theme okabe-ito draws the figures' palette, tests/tui_tmux.rs).
    assert!(coloured.contains("\x1b[0;31;"), "{coloured:.300}");
    assert!(coloured.contains("\x1b[0;36;"), "{coloured:.300}");
    assert!(coloured.lines().all(|l| l.ends_with("\x1b[0m")));
    let never = ok_text(&[
        "render",
        "--size",
        "80x24",
        "--color",
        "always",
        "--no-color",
    ]);
    assert!(!never.contains('\x1b'));
}

#[test]
fn over_budget_requests_are_refused_naming_the_knob() {
    // curves: the a-priori estimate refuses strong damping before any work.
    let (code, e) = fails(&["curves", "--set", "body.c_psi=2"]);
    assert_eq!(code, Some(1), "{e}");
    assert!(
        e.contains("work budget") && e.contains("--samples") && e.contains("--n-max"),
        "{e}"
    );
    let (code, e) = fails(&["curves", "--n-max", "50", "--samples", "10000"]);
    assert_eq!(code, Some(1), "{e}");
    // simulate: a fast roll needs more RK4 steps than the budget.
    let (code, e) = fails(&["simulate", "--set", "body.c_psi=1000"]);
    assert_eq!(code, Some(1), "{e}");
    assert!(e.contains("work budget") && e.contains("--periods"), "{e}");
    // simulate: the output could exceed the byte cap.
    let (code, e) = fails(&[
        "simulate",
        "--model",
        "nonlinear",
        "--periods",
        "10000",
        "--samples-per-period",
        "100",
    ]);
    assert_eq!(code, Some(2), "{e}");
    assert!(e.contains("134217728") && e.contains("--periods"), "{e}");
}

#[test]
fn simulate_prints_tiny_numbers_with_an_exponent() {
    // A roll from psi0 = 1e-300: the plain decimal of such numbers has hundreds of digits
    // (664 MB of output at the row cap); shortest round-trip with an exponent keeps rows short.
    let csv = ok_text(&[
        "simulate",
        "--mode",
        "hill",
        "--xi0",
        "0.5",
        "--delta",
        "1",
        "--periods",
        "3",
        "--samples-per-period",
        "8",
        "--psi0",
        "1e-300",
    ]);
    let mut tiny = 0;
    for line in csv.lines().skip(1) {
        assert!(line.len() <= 3 * 26, "{line}");
        for f in line.split(',') {
            let v: f64 = f.parse().unwrap();
            // Round trip: the printed text parses back to a number that prints the same.
            assert_eq!(format!("{}", sleigh_roll::app::csv::Short(v)), f);
            if v != 0.0 && v.abs() < 1e-100 {
                tiny += 1;
                assert!(f.contains('e'), "{f}");
            }
        }
    }
    assert!(tiny > 0, "{csv:.300}");
}

#[test]
fn oversized_preset_files_are_refused_before_reading() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("huge.toml");
    let f = std::fs::File::create(&path).unwrap();
    // A sparse file of 3 GiB: reading it would take seconds and 3 GiB of memory.
    f.set_len(3 << 30).unwrap();
    let (code, e) = fails(&["--preset", path.to_str().unwrap(), "curves"]);
    assert_eq!(code, Some(1), "{e}");
    assert!(
        e.contains("3221225472 bytes") && e.contains("1048576"),
        "{e}"
    );
    let (code, e) = fails(&["--preset", "/dev/zero", "curves"]);
    assert_eq!(code, Some(1), "{e}");
    assert!(e.contains("cap"), "{e}");
}
