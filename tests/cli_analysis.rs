//! `limit-cycle`, `floquet` and `render` through the binary: JSON keys of the contract, numbers
//! against independent references (Mathieu asymptotics, Abel's identity, the library itself for
//! pass-through), both spellings of negative numbers.

#[path = "support/cli.rs"]
mod cli;

use cli::{json, num, run};
use serde_json::Value;

#[test]
fn limit_cycle_prints_every_contract_key_and_matches_the_library() {
    let v = json(&["limit-cycle", "--amplitude", "0.103", "--omega", "0.77"]);
    for k in [
        "u_c", "alpha_s", "alpha_c", "beta_s", "beta_c", "delta", "epsilon", "gamma", "xi0",
        "xi_cos", "xi_sin", "xi_bar", "c_psi", "c1", "s1", "c3", "s3",
    ] {
        assert!(v[k].is_f64(), "{k} missing in {v}");
    }
    use sleigh_roll::model::{body::Body, limit_cycle::*, roll::RollCoefficients};
    let body = Body::new(Default::default()).unwrap();
    let gait = Gait {
        amplitude: 0.103,
        omega: 0.77,
    };
    let lc = LimitCycle::solve(&body, gait).unwrap();
    let r = RollCoefficients::compute(&body, gait, &lc);
    assert_eq!(num(&v, "u_c"), lc.u_c);
    assert_eq!(num(&v, "delta"), r.delta);
    assert_eq!(num(&v, "epsilon"), r.epsilon);
    assert_eq!(num(&v, "xi_bar"), num(&v, "xi0"));
    assert_eq!(num(&v, "c_psi"), 0.01);
    // --set reaches the body: a larger C_psi raises xi_bar linearly (eq:avg_damping).
    let v2 = json(&[
        "limit-cycle",
        "--amplitude",
        "0.103",
        "--omega",
        "0.77",
        "--set",
        "body.c_psi=0.02",
    ]);
    let xi1_over_omega = body.xi1 / 0.77;
    assert!((num(&v2, "xi_bar") - num(&v, "xi_bar") - 0.01 * xi1_over_omega).abs() < 1e-12);
    // Invalid gait: a usage error, the field named.
    let o = run(&["limit-cycle", "--amplitude", "0.1", "--omega", "-1"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("gait.omega"));
}

#[test]
fn floquet_hill_mode_keys_and_the_first_tongue() {
    let v = json(&[
        "floquet",
        "--mode",
        "hill",
        "--delta",
        "0.25",
        "--epsilon",
        "0.01",
    ]);
    for k in [
        "monodromy",
        "multipliers",
        "max_abs",
        "trace",
        "det",
        "class",
    ] {
        assert!(!v[k].is_null(), "{k} missing in {v}");
    }
    assert_eq!(v["class"], "unstable-2T");
    assert!(v["multipliers"][0]["re"].is_f64() && v["multipliers"][1]["im"].is_f64());
    // Centre of the first tongue: growth rate eps/2 + O(eps^3) per unit tau.
    let re = v["exponents"][0]["re"].as_f64().unwrap();
    assert!((re - 0.005).abs() < 1e-6, "{re}");
    // The tongue's upper edge delta = 1/4 + eps/2 - eps^2/8 - eps^3/32 (asymptotics.md).
    let eps: f64 = 0.1;
    let hi = 0.25 + eps / 2.0 - eps * eps / 8.0 - eps.powi(3) / 32.0;
    let inside = json(&[
        "floquet",
        "--mode",
        "hill",
        "--delta",
        &format!("{}", hi - 2e-3),
        "--epsilon",
        "0.1",
    ]);
    let outside = json(&[
        "floquet",
        "--mode",
        "hill",
        "--delta",
        &format!("{}", hi + 2e-3),
        "--epsilon",
        "0.1",
    ]);
    assert_eq!(inside["class"], "unstable-2T");
    assert_eq!(outside["class"], "bounded");
}

#[test]
fn floquet_negative_numbers_in_both_spellings_and_abel() {
    let a = run(&[
        "floquet",
        "--mode",
        "hill",
        "--delta",
        "-0.1",
        "--epsilon",
        "0.3",
        "--xi0",
        "0.05",
        "--xi-cos",
        "-0.2",
    ]);
    let b = run(&[
        "floquet",
        "--mode=hill",
        "--delta=-0.1",
        "--epsilon=0.3",
        "--xi0=0.05",
        "--xi-cos=-0.2",
    ]);
    assert!(a.status.success(), "{}", String::from_utf8_lossy(&a.stderr));
    assert_eq!(a.stdout, b.stdout);
    let v: Value = serde_json::from_slice(&a.stdout).unwrap();
    assert_eq!(num(&v, "delta"), -0.1);
    assert_eq!(num(&v, "xi_cos"), -0.2);
    // Abel: det M = exp(-2 pi xi0).
    let abel = (-2.0 * std::f64::consts::PI * 0.05).exp();
    assert!((num(&v, "det") - abel).abs() < 1e-10, "{v}");
    // delta < 0 is the inverted pendulum: unstable.
    assert_eq!(v["class"], "unstable-T");
    // The hill preset sets the mode; --set works on the [hill] table too.
    let w = json(&[
        "floquet",
        "--preset",
        "hill",
        "--set",
        "hill.xi0=0.05",
        "--set=hill.xi_cos=-0.2",
        "--delta=-0.1",
        "--epsilon",
        "0.3",
    ]);
    assert_eq!(w["det"], v["det"]);
}

#[test]
fn hill_flags_imply_hill_mode_and_explicit_sleigh_refuses_them() {
    // From the (sleigh-mode) default preset, --xi0 selects the Hill equation: Abel's identity
    // det M = exp(-2 pi xi0) for that xi0, and the JSON says hill.
    let o = run(&[
        "floquet",
        "--delta",
        "0.7",
        "--epsilon",
        "0.02",
        "--xi0",
        "0.1",
    ]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["mode"], "hill");
    let det = v["det"].as_f64().unwrap();
    let abel = (-std::f64::consts::TAU * 0.1).exp();
    assert!((det - abel).abs() < 1e-10 * abel, "{det} vs {abel}");
    let o = run(&[
        "floquet",
        "--mode",
        "sleigh",
        "--delta",
        "0.7",
        "--epsilon",
        "0.02",
        "--xi0",
        "0.1",
    ]);
    // Contradicting flags: a usage error.
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("--xi0") && err.contains("--mode hill"),
        "{err}"
    );
}

#[test]
fn closed_stdout_ends_quietly() {
    use std::io::Read;
    use std::process::{Command, Stdio};
    let mut child = Command::new(env!("CARGO_BIN_EXE_sleigh-roll"))
        .args([
            "simulate",
            "--model",
            "homogeneous",
            "--delta",
            "0.7",
            "--epsilon",
            "0.02",
        ])
        .args(["--mode", "hill", "--periods", "2000"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut first = [0u8; 16];
    child
        .stdout
        .as_mut()
        .unwrap()
        .read_exact(&mut first)
        .unwrap();
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    assert!(first.starts_with(b"tau,psi,psi_dot"));
    assert_eq!(out.status.code(), Some(0));
    assert!(
        out.stderr.is_empty(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// The same for the JSON commands (serde_json wraps the write's error): stdout closed before
/// `floquet --model full` (a tenth of a second of work) writes its JSON.
#[test]
fn closed_stdout_ends_json_output_quietly() {
    use std::process::{Command, Stdio};
    let mut child = Command::new(env!("CARGO_BIN_EXE_sleigh-roll"))
        .args([
            "floquet",
            "--model",
            "full",
            "--delta",
            "0.7",
            "--epsilon",
            "0.02",
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    assert_eq!(out.status.code(), Some(0));
    assert!(
        out.stderr.is_empty(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn render_prints_exactly_h_lines_of_w_columns() {
    let o = run(&[
        "render",
        "--preset",
        "hill",
        "--size",
        "90x28",
        "--marker",
        "ascii",
        "--no-color",
        "--cursor",
        "0.5,0.3",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = String::from_utf8(o.stdout).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 28);
    for l in &lines {
        assert_eq!(l.chars().count(), 90, "{l:?}");
        assert!(
            l.chars().all(|c| c.is_ascii() && !c.is_ascii_control()),
            "{l:?}"
        );
    }
    // Deterministic: the same state gives the same bytes.
    let again = run(&[
        "render",
        "--preset",
        "hill",
        "--size",
        "90x28",
        "--marker",
        "ascii",
        "--no-color",
        "--cursor",
        "0.5,0.3",
    ]);
    assert_eq!(again.stdout, text.as_bytes());
}
