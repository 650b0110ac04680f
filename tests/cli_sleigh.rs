//! `inverse`, sleigh-mode `floquet`, `chart`, `curves` and `simulate` through the binary: the
//! JSON keys and CSV headers of the contract, the inverse/forward round trip, the `unreachable`
//! message and exit code, and CSV values against the library called directly.

#[path = "support/cli.rs"]
mod cli;

use cli::{csv, json, num, ok_text, run};
use sleigh_roll::analysis::curves::transition_curves;
use sleigh_roll::analysis::floquet::floquet;
use sleigh_roll::analysis::hill::HillEquation;
use sleigh_roll::analysis::response::{ResponseModel, simulate};
use sleigh_roll::analysis::source::EquationSource;

fn f(s: &str) -> f64 {
    s.parse().unwrap_or_else(|e| panic!("{s:?}: {e}"))
}

#[test]
fn inverse_round_trips_through_limit_cycle() {
    for (d, e) in [(0.7, 0.02), (0.25, 0.1), (1.5, 0.8), (-0.1, 0.3)] {
        let (ds, es) = (d.to_string(), e.to_string());
        let v = json(&["inverse", "--delta", &ds, "--epsilon", &es]);
        for k in [
            "amplitude",
            "omega",
            "c_psi",
            "u_c",
            "alpha_s",
            "alpha_c",
            "beta_s",
            "beta_c",
        ] {
            assert!(v[k].is_f64(), "{k} missing in {v}");
        }
        assert_eq!(num(&v, "c_psi"), 0.01, "the body's C_psi");
        let (a, w) = (num(&v, "amplitude"), num(&v, "omega"));
        assert!(a >= 0.0 && w > 0.0, "{v}");
        let lc = json(&[
            "limit-cycle",
            "--amplitude",
            &a.to_string(),
            "--omega",
            &w.to_string(),
        ]);
        assert!((num(&lc, "delta") - d).abs() < 1e-8, "{d} {e}: {lc}");
        assert!((num(&lc, "epsilon") - e).abs() < 1e-8, "{d} {e}: {lc}");
        assert!((num(&lc, "u_c") - num(&v, "u_c")).abs() < 1e-9);
    }
}

#[test]
fn inverse_holding_xi_bar_solves_c_psi() {
    let v = json(&[
        "inverse",
        "--delta",
        "0.7",
        "--epsilon",
        "0.2",
        "--xi-bar",
        "0.2",
    ]);
    assert!((num(&v, "xi_bar") - 0.2).abs() < 1e-12, "{v}");
    let c = num(&v, "c_psi");
    assert_ne!(c, 0.01);
    // Forward with the solved C_psi gives back the held mean damping (eq:avg_damping).
    let lc = json(&[
        "limit-cycle",
        "--amplitude",
        &num(&v, "amplitude").to_string(),
        "--omega",
        &num(&v, "omega").to_string(),
        "--set",
        &format!("body.c_psi={c}"),
    ]);
    assert!((num(&lc, "xi_bar") - 0.2).abs() < 1e-9, "{lc}");
    // The preset's [damping] does the same as the flag.
    let p = json(&[
        "inverse",
        "--preset",
        "fig5b-mean-damping-0.2",
        "--delta",
        "0.7",
        "--epsilon",
        "0.2",
    ]);
    assert_eq!(num(&p, "c_psi"), c);
}

#[test]
fn unreachable_points_exit_non_zero_with_the_word() {
    for args in [
        &["inverse", "--delta", "-3", "--epsilon", "0.1"][..],
        &["inverse", "--delta=-3", "--epsilon=0.1"][..],
        &["floquet", "--delta", "-3", "--epsilon", "0.1"][..],
        &[
            "simulate",
            "--model",
            "forced",
            "--delta",
            "-3",
            "--epsilon",
            "0.1",
        ][..],
    ] {
        let o = run(args);
        assert!(!o.status.success(), "{args:?}");
        assert!(o.stdout.is_empty(), "{args:?}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains("unreachable"), "{args:?}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    }
}

#[test]
fn floquet_in_sleigh_mode_adds_the_physical_point() {
    let v = json(&["floquet", "--delta", "0.7", "--epsilon", "0.2"]);
    for k in [
        "amplitude",
        "omega",
        "c_psi",
        "xi_bar",
        "gamma",
        "xi0",
        "xi_cos",
        "xi_sin",
        "max_abs",
        "trace",
        "det",
    ] {
        assert!(v[k].is_f64(), "{k} missing in {v}");
    }
    assert_eq!(v["mode"], "sleigh");
    assert_eq!(v["multipliers"].as_array().unwrap().len(), 2);
    let inv = json(&["inverse", "--delta", "0.7", "--epsilon", "0.2"]);
    for k in [
        "amplitude",
        "omega",
        "c_psi",
        "gamma",
        "xi0",
        "xi_cos",
        "xi_sin",
    ] {
        assert_eq!(num(&v, k), num(&inv, k), "{k}");
    }
    // The same equation in hill mode (coefficients copied over) has the same multipliers.
    let h = json(&[
        "floquet",
        "--mode",
        "hill",
        "--delta",
        &num(&v, "delta").to_string(),
        "--epsilon",
        &num(&v, "epsilon").to_string(),
        "--gamma",
        &num(&v, "gamma").to_string(),
        "--xi0",
        &num(&v, "xi0").to_string(),
        "--xi-cos",
        &num(&v, "xi_cos").to_string(),
        "--xi-sin",
        &num(&v, "xi_sin").to_string(),
    ]);
    assert!((num(&h, "max_abs") - num(&v, "max_abs")).abs() < 1e-12 * num(&v, "max_abs"));
    assert_eq!(h["class"], v["class"]);
    // --xi-bar in sleigh mode holds the mean damping.
    let x = json(&[
        "floquet",
        "--delta",
        "0.7",
        "--epsilon",
        "0.2",
        "--xi-bar=-0.1",
    ]);
    assert!((num(&x, "xi_bar") + 0.1).abs() < 1e-12);
    assert!(x["class"].as_str().unwrap().starts_with("unstable"), "{x}");
}

#[test]
fn chart_csv_is_row_major_with_layer_columns_and_matches_floquet() {
    for window in [
        &["--delta", "-0.25:2.5", "--epsilon", "0:1"][..],
        &["--delta=-0.25:2.5", "--epsilon=0:1"][..],
    ] {
        let mut args = vec!["chart", "--mode", "hill", "--grid", "12x5", "--xi0", "0.05"];
        args.extend_from_slice(window);
        let (header, rows) = csv(&ok_text(&args));
        assert_eq!(header, "delta,epsilon,max_abs,class");
        assert_eq!(rows.len(), 60);
        for (idx, r) in rows.iter().enumerate() {
            let (i, j) = (idx % 12, idx / 12);
            let (d, e) = (f(&r[0]), f(&r[1]));
            assert!(
                (d - (-0.25 + 2.75 * i as f64 / 11.0)).abs() < 1e-12,
                "{r:?}"
            );
            assert!((e - j as f64 / 4.0).abs() < 1e-12, "{r:?}");
            let eq = HillEquation {
                xi0: 0.05,
                ..HillEquation::mathieu(d, e)
            };
            let fl = floquet(&eq);
            assert!(
                (f(&r[2]) - fl.max_abs).abs() <= 1e-9 * fl.max_abs.max(1.0),
                "{r:?}"
            );
            assert_eq!(r[3], fl.class.as_str(), "{r:?}");
        }
    }
    // Sleigh mode with every layer column; --stats on stderr.
    let o = run(&[
        "chart",
        "--grid",
        "8x4",
        "--layer",
        "xi_bar,forcing",
        "--layer",
        "amplitude",
        "--stats",
    ]);
    assert!(o.status.success());
    let (header, rows) = csv(&String::from_utf8(o.stdout).unwrap());
    assert_eq!(
        header,
        "delta,epsilon,max_abs,class,xi_bar,forcing,amplitude,amplitude_attracting"
    );
    assert_eq!(rows.len(), 32);
    for r in &rows {
        assert_eq!(r.len(), 8, "{r:?}");
        if r[3] == "unreachable" {
            assert!(
                r[2].is_empty() && r[4].is_empty() && r[6].is_empty(),
                "{r:?}"
            );
        } else {
            assert!(f(&r[2]).is_finite() && f(&r[4]).is_finite(), "{r:?}");
        }
        // The periodic response wherever it exists; it attracts exactly at stable points.
        match r[6].is_empty() {
            true => assert!(r[7].is_empty(), "{r:?}"),
            false => assert_eq!(r[7] == "true", r[3] == "stable", "{r:?}"),
        }
    }
    let err = String::from_utf8(o.stderr).unwrap();
    let words: Vec<&str> = err.trim_end().split(' ').collect();
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert_eq!(
        (
            words[0], words[1], words[2], words[3], words[5], words[6], words[8]
        ),
        ("computed", "32", "points", "in", "ms", "on", "threads"),
        "{err}"
    );
    assert!(
        f(words[4]) >= 0.0 && words[7].parse::<usize>().unwrap() >= 1,
        "{err}"
    );
}

#[test]
fn chart_rejects_a_bad_window_with_the_field() {
    let o = run(&["chart", "--delta", "1:0"]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("--delta") && err.contains("MIN must be < MAX"),
        "{err}"
    );
    let o = run(&["chart", "--set", "chart.epsilon=[0.5,0.5]"]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("chart.epsilon") && err.contains("min < max"),
        "{err}"
    );
}

#[test]
fn curves_csv_matches_the_library() {
    let out = ok_text(&[
        "curves",
        "--mode",
        "hill",
        "--epsilon-max",
        "0.4",
        "--samples",
        "5",
        "--n-max",
        "3",
        "--xi0",
        "0.02",
    ]);
    let (header, rows) = csv(&out);
    assert_eq!(header, "n,side,epsilon,delta");
    let eq = HillEquation {
        xi0: 0.02,
        ..HillEquation::mathieu(0.0, 0.0)
    };
    let lib = transition_curves(&EquationSource::Hill(eq), 0.4, 5, 3);
    assert_eq!(rows.len(), lib.len());
    assert!(rows.len() > 10);
    for (r, c) in rows.iter().zip(&lib) {
        assert_eq!(r[0], c.n.to_string());
        assert_eq!(r[1], c.side.as_str());
        assert_eq!(f(&r[2]), c.epsilon);
        assert_eq!(f(&r[3]), c.delta);
    }
    assert!(rows.iter().filter(|r| r[0] == "0").all(|r| r[1] == "hi"));
    // Sleigh mode (the default preset, through the inverse map): the same as the library with
    // the scenario's source; the damped tongues lift off the axis.
    let out = ok_text(&[
        "curves",
        "--epsilon-max",
        "1",
        "--samples",
        "3",
        "--n-max",
        "2",
    ]);
    let (header, sleigh_rows) = csv(&out);
    assert_eq!(header, "n,side,epsilon,delta");
    let source = sleigh_roll::app::preset::load("default")
        .unwrap()
        .source()
        .unwrap();
    let lib = transition_curves(&source, 1.0, 3, 2);
    assert_eq!(sleigh_rows.len(), lib.len());
    assert!(!lib.is_empty());
    for (r, c) in sleigh_rows.iter().zip(&lib) {
        assert_eq!((f(&r[2]), f(&r[3])), (c.epsilon, c.delta));
    }
    // Damped: the first tongue does not reach epsilon = 0.
    assert!(!rows.iter().any(|r| r[0] == "1" && f(&r[2]) == 0.0));
}

#[test]
fn simulate_linear_models_match_the_library_and_nonlinear_has_its_header() {
    for (model, m) in [
        ("homogeneous", ResponseModel::Homogeneous),
        ("forced", ResponseModel::Forced),
    ] {
        let out = ok_text(&[
            "simulate",
            "--model",
            model,
            "--mode",
            "hill",
            "--delta",
            "0.7",
            "--epsilon",
            "0.2",
            "--xi0",
            "0.1",
            "--c1",
            "0.3",
            "--periods",
            "3",
            "--samples-per-period",
            "16",
            "--psi0=-0.02",
        ]);
        let (header, rows) = csv(&out);
        assert_eq!(header, "tau,psi,psi_dot");
        let eq = HillEquation {
            xi0: 0.1,
            forcing: sleigh_roll::analysis::hill::Forcing {
                c1: 0.3,
                ..Default::default()
            },
            ..HillEquation::mathieu(0.7, 0.2)
        };
        let t = simulate(&eq, m, -0.02, 0.0, 3, 16);
        assert_eq!(rows.len(), 49);
        assert_eq!(rows.len(), t.tau.len());
        for (k, r) in rows.iter().enumerate() {
            assert_eq!(
                (f(&r[0]), f(&r[1]), f(&r[2])),
                (t.tau[k], t.psi[k], t.psi_dot[k])
            );
        }
    }
    let out = ok_text(&[
        "simulate",
        "--model",
        "nonlinear",
        "--delta",
        "0.7",
        "--epsilon",
        "0.02",
        "--periods",
        "2",
        "--samples-per-period",
        "8",
        "--psi0",
        "0.01",
    ]);
    let (header, rows) = csv(&out);
    assert_eq!(header, "tau,psi,psi_dot,t,u,theta_dot");
    assert_eq!(rows.len(), 17);
    assert_eq!(
        (f(&rows[0][0]), f(&rows[0][1]), f(&rows[0][2])),
        (0.0, 0.01, 0.0)
    );
    let inv = json(&["inverse", "--delta", "0.7", "--epsilon", "0.02"]);
    let w = num(&inv, "omega");
    for r in &rows {
        let v: Vec<f64> = r.iter().map(|x| f(x)).collect();
        assert!(v.iter().all(|x| x.is_finite()), "{r:?}");
        assert!(
            (v[3] - v[0] / (2.0 * w)).abs() < 1e-12,
            "t = tau / (2 Omega): {r:?}"
        );
        assert!(v[4] > 0.0, "the sleigh moves forward: {r:?}");
    }
    // A gait instead of a point gives the same columns; hill mode refuses the nonlinear model.
    let (h2, _) = csv(&ok_text(&[
        "simulate",
        "--model",
        "nonlinear",
        "--amplitude",
        "0.103",
        "--omega",
        "0.77",
        "--periods",
        "1",
    ]));
    assert_eq!(h2, "tau,psi,psi_dot,t,u,theta_dot");
    let o = run(&["simulate", "--model", "nonlinear", "--mode", "hill"]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("sleigh mode"));
}
