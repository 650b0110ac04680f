//! `sleigh-roll floquet --model full`: the JSON contract of issue 11, checked against the library.

use sleigh_roll::analysis::full_floquet::{FullOptions, analyse};
use sleigh_roll::analysis::hill::HillEquation;
use sleigh_roll::analysis::source::PointEquation;
use sleigh_roll::model::body::{Body, BodyParams};
use sleigh_roll::model::full;
use sleigh_roll::model::inverse;
use sleigh_roll::model::limit_cycle::Gait;
use std::process::{Command, Output};

fn run(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_sleigh-roll"))
        .args(args)
        .output()
        .expect("run sleigh-roll")
}

#[test]
fn floquet_model_full_prints_the_contract_keys() {
    let o = run(&[
        "floquet",
        "--model",
        "full",
        "--delta",
        "0.7",
        "--epsilon",
        "0.02",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let keys: Vec<&str> = v.as_object().unwrap().keys().map(|k| k.as_str()).collect();
    let mut want = vec![
        "model",
        "amplitude",
        "omega",
        "period",
        "orbit",
        "multipliers",
        "max_abs",
        "class",
        "settled",
        "reduced",
        "agreement",
    ];
    let mut got = keys.clone();
    want.sort();
    got.sort();
    assert_eq!(got, want);
    assert_eq!(v["model"], "full");
    let orbit = &v["orbit"];
    assert_eq!(orbit["y0"].as_array().unwrap().len(), 4);
    assert!(orbit["residual"].as_f64().unwrap() < 1e-10);
    assert_eq!(v["multipliers"].as_array().unwrap().len(), 4);
    for k in ["class", "max_abs_psi", "same_orbit"] {
        assert!(v["settled"].get(k).is_some(), "settled.{k}");
    }
    for k in ["max_abs", "class"] {
        assert!(v["reduced"].get(k).is_some(), "reduced.{k}");
    }
    // The same numbers as the library at the same point.
    let body = Body::new(BodyParams::default()).unwrap();
    let ph = inverse::inverse(&body, 0.7, 0.02).unwrap();
    let p = PointEquation {
        equation: HillEquation::from_roll(&ph.roll),
        physical: Some(ph),
    };
    let a = analyse(&body, &p, None, &FullOptions::default()).unwrap();
    let orb = a.orbit.unwrap();
    assert_eq!(v["amplitude"].as_f64().unwrap(), ph.gait.amplitude);
    assert_eq!(v["max_abs"].as_f64().unwrap(), orb.max_abs);
    assert_eq!(v["class"], orb.class.as_str());
    assert_eq!(v["orbit"]["max_abs_psi"].as_f64().unwrap(), orb.max_abs_psi);
    assert_eq!(v["settled"]["class"], "periodic");
    assert_eq!(v["settled"]["same_orbit"], true);
    assert_eq!(v["reduced"]["max_abs"].as_f64().unwrap(), a.reduced.max_abs);
    assert_eq!(v["agreement"], "both-stable");
}

#[test]
fn floquet_model_full_refuses_hill_mode_and_keeps_the_reduced_default() {
    let o = run(&["floquet", "--model", "full", "--mode", "hill"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("sleigh mode"));
    let reduced = run(&["floquet"]);
    let explicit = run(&["floquet", "--model", "reduced"]);
    assert!(reduced.status.success());
    assert_eq!(reduced.stdout, explicit.stdout);
    let bad = run(&["floquet", "--model", "fulll"]);
    assert_eq!(bad.status.code(), Some(2));
}

fn json(args: &[&str]) -> serde_json::Value {
    let o = run(args);
    assert!(
        o.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    serde_json::from_slice(&o.stdout).unwrap()
}

fn num(v: &serde_json::Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

/// Classical RK4 on eq:full with `n` steps over [0, T], independent of the library's
/// integrator; returns the end state and int_0^T tr J dt by Simpson's rule, tr J from central
/// differences of the field (independent of the analytic Jacobian).
fn independent_period(body: &Body, gait: Gait, y0: [f64; 4], n: usize) -> ([f64; 4], f64, f64) {
    let f = |t: f64, y: &[f64; 4]| full::field(body, gait, t, y);
    let trace = |t: f64, y: &[f64; 4]| {
        (0..4)
            .map(|i| {
                let h = 1e-6 * (1.0 + y[i].abs());
                let (mut a, mut b) = (*y, *y);
                a[i] += h;
                b[i] -= h;
                (f(t, &a)[i] - f(t, &b)[i]) / (2.0 * h)
            })
            .sum::<f64>()
    };
    let period = std::f64::consts::TAU / gait.omega;
    let dt = period / n as f64;
    let mut y = y0;
    let mut tr = vec![trace(0.0, &y)];
    let mut max_psi = y[3].abs();
    for k in 0..n {
        let t = k as f64 * dt;
        let add = |a: &[f64; 4], b: &[f64; 4], s: f64| std::array::from_fn(|i| a[i] + s * b[i]);
        let k1 = f(t, &y);
        let k2 = f(t + dt / 2.0, &add(&y, &k1, dt / 2.0));
        let k3 = f(t + dt / 2.0, &add(&y, &k2, dt / 2.0));
        let k4 = f(t + dt, &add(&y, &k3, dt));
        y = std::array::from_fn(|i| y[i] + dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]));
        tr.push(trace(t + dt, &y));
        max_psi = max_psi.max(y[3].abs());
    }
    let simpson = (0..n / 2)
        .map(|k| dt / 3.0 * (tr[2 * k] + 4.0 * tr[2 * k + 1] + tr[2 * k + 2]))
        .sum();
    (y, simpson, max_psi)
}

#[test]
fn floquet_model_full_json_is_a_periodic_orbit_and_obeys_liouville() {
    // A weakly damped body (C_theta = 0.003, C_psi = 0.002) so that the product of the four
    // multipliers (det of the monodromy) is resolvable in double precision; with the default
    // body it is ~1e-86.
    let v = json(&[
        "floquet",
        "--model",
        "full",
        "--amplitude",
        "0.1",
        "--omega",
        "2.5",
        "--set",
        "body.c_theta=0.003",
        "--set",
        "body.c_psi=0.002",
    ]);
    assert_eq!(num(&v["amplitude"]), 0.1);
    assert_eq!(num(&v["omega"]), 2.5);
    assert!((num(&v["period"]) - std::f64::consts::TAU / 2.5).abs() < 1e-15);
    assert!(num(&v["orbit"]["residual"]) < 1e-10);
    let y0: [f64; 4] = std::array::from_fn(|i| num(&v["orbit"]["y0"][i]));
    let body = Body::new(BodyParams {
        c_theta: 0.003,
        c_psi: 0.002,
        ..BodyParams::default()
    })
    .unwrap();
    let gait = Gait {
        amplitude: 0.1,
        omega: 2.5,
    };
    // An independent, much finer integration from the printed y0 comes back to it (to the
    // accuracy of the library's RK4 at its step count).
    let (end, trace_integral, max_psi) = independent_period(&body, gait, y0, 8192);
    let back = (0..4).fold(0.0f64, |m, i| m.max((end[i] - y0[i]).abs()));
    eprintln!("|y(T) - y0| with 8192 steps: {back:e}; int tr J = {trace_integral}");
    assert!(back < 1e-6, "{back:e}");
    assert!((max_psi - num(&v["orbit"]["max_abs_psi"])).abs() < 1e-4);
    // Liouville: the product of the multipliers is det Phi(T) = exp(int_0^T tr J dt).
    let m = v["multipliers"].as_array().unwrap();
    assert_eq!(m.len(), 4);
    let (mut re, mut im) = (1.0, 0.0);
    for z in m {
        let (a, b) = (num(&z["re"]), num(&z["im"]));
        (re, im) = (re * a - im * b, re * b + im * a);
    }
    let det = trace_integral.exp();
    eprintln!("product of multipliers {re} + {im} i, exp(int tr J) = {det}");
    assert!(det > 1e-6 && det < 1.0, "{det}");
    assert!((re - det).abs() < 1e-5 * det, "{re} vs {det}");
    assert!(im.abs() < 1e-9 * det);
    // max_abs is the largest modulus, and the list is sorted by modulus.
    let mods: Vec<f64> = m
        .iter()
        .map(|z| num(&z["re"]).hypot(num(&z["im"])))
        .collect();
    assert!(mods.windows(2).all(|w| w[0] >= w[1]), "{mods:?}");
    assert_eq!(num(&v["max_abs"]), mods[0]);
    let class = v["class"].as_str().unwrap();
    assert_eq!(class.starts_with("unstable"), mods[0] > 1.0, "{class}");
}

#[test]
fn floquet_model_full_reduced_block_is_the_reduced_floquet_output() {
    for point in [
        &["--delta", "0.7", "--epsilon", "0.02"][..],
        &[
            "--delta",
            "1.0",
            "--epsilon",
            "0.3",
            "--set",
            "body.c_psi=0.05",
        ][..],
        &["--amplitude", "0.05", "--omega", "3"][..],
        &["--amplitude", "1", "--omega", "1"][..],
    ] {
        let mut reduced = vec!["floquet"];
        reduced.extend_from_slice(point);
        let mut full = vec!["floquet", "--model", "full"];
        full.extend_from_slice(point);
        let r = json(&reduced);
        let f = json(&full);
        assert_eq!(f["reduced"]["max_abs"], r["max_abs"], "{point:?}");
        assert_eq!(f["reduced"]["class"], r["class"], "{point:?}");
        assert_eq!(f["amplitude"], r["amplitude"], "{point:?}");
        assert_eq!(f["omega"], r["omega"], "{point:?}");
        // The agreement verdict is the two classes compared.
        let ru = r["class"].as_str().unwrap().starts_with("unstable");
        let fu = f["class"].as_str().unwrap().starts_with("unstable");
        let want = match (ru, fu) {
            (false, false) => "both-stable",
            (true, true) => "both-unstable",
            (true, false) => "reduced-only-unstable",
            (false, true) => "full-only-unstable",
        };
        assert_eq!(f["agreement"], want, "{point:?}");
    }
}

#[test]
fn floquet_model_full_failures_are_readable() {
    // No orbit (the continuation in A rolls over before A = 5): a failed valid request.
    let o = run(&[
        "floquet",
        "--model",
        "full",
        "--amplitude",
        "5",
        "--omega",
        "1",
    ]);
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("no periodic orbit of eq:full"), "{err}");
    assert!(!err.contains("inf") && !err.contains("NaN"), "{err}");
    assert!(o.stdout.is_empty());
    // --amplitude without --omega: a usage error.
    let o = run(&["floquet", "--model", "full", "--amplitude", "0.1"]);
    assert_eq!(o.status.code(), Some(2));
}
