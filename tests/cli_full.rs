//! `sleigh-roll floquet --model full`: the JSON contract of issue 11, checked against the library.

#[path = "support/cli.rs"]
mod cli;

use cli::{json, number, run};
use sleigh_roll::analysis::full_floquet::{FullOptions, analyse};
use sleigh_roll::analysis::hill::HillEquation;
use sleigh_roll::analysis::source::PointEquation;
use sleigh_roll::model::body::{Body, BodyParams};
use sleigh_roll::model::full;
use sleigh_roll::model::inverse;
use sleigh_roll::model::limit_cycle::Gait;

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
        "orbits",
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
    let a = analyse(&body, &p, &FullOptions::default()).unwrap();
    let orb = a.orbit.unwrap();
    assert_eq!(v["amplitude"].as_f64().unwrap(), ph.gait.amplitude);
    assert_eq!(v["max_abs"].as_f64().unwrap(), orb.max_abs);
    assert_eq!(v["class"], orb.class.as_str());
    assert_eq!(v["orbit"]["max_abs_psi"].as_f64().unwrap(), orb.max_abs_psi);
    assert_eq!(v["settled"]["class"], "periodic");
    assert_eq!(v["settled"]["same_orbit"], true);
    assert_eq!(v["reduced"]["max_abs"].as_f64().unwrap(), a.reduced.max_abs);
    assert_eq!(v["agreement"], "both-stable");
    // One orbit there: the upright branch, reached from the upright start.
    let orbits = v["orbits"].as_array().unwrap();
    assert_eq!(orbits.len(), 1, "{v}");
    let o = &orbits[0];
    for k in [
        "y0",
        "residual",
        "multipliers",
        "max_abs",
        "class",
        "max_abs_psi",
        "upright",
        "branch",
        "reached",
    ] {
        assert!(o.get(k).is_some(), "orbits[0].{k}");
    }
    assert_eq!(o["y0"], v["orbit"]["y0"]);
    assert_eq!(o["max_abs"], v["max_abs"]);
    assert_eq!(
        (
            o["upright"].clone(),
            o["branch"].clone(),
            o["reached"].clone()
        ),
        (true.into(), true.into(), true.into())
    );
}

/// The reproducers: the stable orbits that coexist with an unstable one are listed,
/// and an orbit past pi/2 gets no stability verdict.
#[test]
fn floquet_model_full_lists_coexisting_orbits_and_refuses_a_verdict_past_capsize() {
    let orbits = |d: &str, e: &str| {
        let v = json(&["floquet", "--model", "full", "--delta", d, "--epsilon", e]);
        let list: Vec<serde_json::Value> = v["orbits"].as_array().unwrap().clone();
        (v, list)
    };
    for (d, e, stable) in [
        ("0.18421052631578946", "0.1111111111111111", 0.315),
        ("-0.25", "0.5555555555555556", 0.358),
    ] {
        let (v, list) = orbits(d, e);
        let found = list
            .iter()
            .filter(|o| o["class"] == "stable")
            .map(|o| number(&o["max_abs"]))
            .any(|m| (m - stable).abs() < 1e-3);
        assert!(
            found,
            "no stable orbit with max |multiplier| {stable} at ({d}, {e}): {v}"
        );
        // Exactly one branch entry, equal to `orbit`.
        let branches: Vec<_> = list.iter().filter(|o| o["branch"] == true).collect();
        assert_eq!(branches.len(), 1, "{v}");
        assert_eq!(branches[0]["y0"], v["orbit"]["y0"]);
        // Distinct orbits.
        for (i, a) in list.iter().enumerate() {
            for b in &list[i + 1..] {
                assert_ne!(a["y0"], b["y0"]);
            }
        }
    }
    // (0.1842, 0.1111): an unstable orbit (max |multiplier| ~1.515) coexists.
    let (v, list) = orbits("0.18421052631578946", "0.1111111111111111");
    assert!(
        list.iter()
            .any(|o| o["class"] == "unstable-T" && (number(&o["max_abs"]) - 1.5149).abs() < 1e-3),
        "{v}"
    );
    // (-0.25, 0.7778): a tumbling orbit (max |psi| 16.27 rad) is listed, not upright, and the
    // agreement is `capsizes`.
    let (v, list) = orbits("-0.25", "0.7777777777777778");
    assert_eq!(v["agreement"], "capsizes", "{v}");
    let tumbling = list
        .iter()
        .find(|o| (number(&o["max_abs_psi"]) - 16.27).abs() < 0.01)
        .unwrap_or_else(|| panic!("{v}"));
    assert_eq!(tumbling["upright"], false);
    for o in &list {
        assert_eq!(
            o["upright"],
            number(&o["max_abs_psi"]) < std::f64::consts::FRAC_PI_2
        );
    }
}

/// A stable orbit near multiplier 1 with strong roll damping (C_psi = 3): exit 0, and the
/// reduced verdict from the precise Floquet path.
#[test]
fn floquet_model_full_strong_roll_damping_point_is_answered() {
    let v = json(&[
        "floquet",
        "--model",
        "full",
        "--set",
        "body.c_psi=3",
        "--delta",
        "1.583",
        "--epsilon",
        "1.55",
    ]);
    assert_eq!(v["class"], "stable", "{v}");
    assert!((number(&v["max_abs"]) - 0.98426).abs() < 1e-5, "{v}");
    assert!(
        (number(&v["orbit"]["max_abs_psi"]) - 0.0682).abs() < 1e-4,
        "{v}"
    );
    let r = json(&[
        "floquet",
        "--set",
        "body.c_psi=3",
        "--delta",
        "1.583",
        "--epsilon",
        "1.55",
    ]);
    assert_eq!(v["reduced"]["max_abs"], r["max_abs"]);
    assert_eq!(r["class"], "stable");
    assert!((number(&r["max_abs"]) - 0.99437).abs() < 1e-5, "{r}");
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
    assert_eq!(number(&v["amplitude"]), 0.1);
    assert_eq!(number(&v["omega"]), 2.5);
    assert!((number(&v["period"]) - std::f64::consts::TAU / 2.5).abs() < 1e-15);
    assert!(number(&v["orbit"]["residual"]) < 1e-10);
    let y0: [f64; 4] = std::array::from_fn(|i| number(&v["orbit"]["y0"][i]));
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
    assert!((max_psi - number(&v["orbit"]["max_abs_psi"])).abs() < 1e-4);
    // Liouville: the product of the multipliers is det Phi(T) = exp(int_0^T tr J dt).
    let m = v["multipliers"].as_array().unwrap();
    assert_eq!(m.len(), 4);
    let (mut re, mut im) = (1.0, 0.0);
    for z in m {
        let (a, b) = (number(&z["re"]), number(&z["im"]));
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
        .map(|z| number(&z["re"]).hypot(number(&z["im"])))
        .collect();
    assert!(mods.windows(2).all(|w| w[0] >= w[1]), "{mods:?}");
    assert_eq!(number(&v["max_abs"]), mods[0]);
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
        // The agreement verdict is the two classes compared where the branch stays upright.
        let ru = r["class"].as_str().unwrap().starts_with("unstable");
        let fu = f["class"].as_str().unwrap().starts_with("unstable");
        let upright = f["orbit"]["max_abs_psi"]
            .as_f64()
            .is_some_and(|p| p < std::f64::consts::FRAC_PI_2);
        let want = match (ru, fu) {
            _ if !upright => "capsizes",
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

const FULL_HEADER: &str = "delta,epsilon,max_abs,class,full_class,full_max_abs,orbits,roll_max_abs_psi,settled_class,agreement";

fn chart_rows(extra: &[&str]) -> Vec<Vec<String>> {
    let mut args = vec![
        "chart",
        "--delta",
        "-0.25:1.5",
        "--epsilon",
        "0:0.6",
        "--grid",
        "6x4",
        "--layer",
        "full,roll,agreement",
    ];
    args.extend_from_slice(extra);
    let o = run(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8(o.stdout)
        .unwrap()
        .lines()
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect()
}

#[test]
fn chart_full_layers_match_floquet_model_full() {
    let rows = chart_rows(&[]);
    assert_eq!(rows[0].join(","), FULL_HEADER);
    assert_eq!(rows.len(), 1 + 24);
    let mut reachable = 0;
    for r in &rows[1..] {
        assert_eq!(r.len(), 10, "{r:?}");
        if r[3] == "unreachable" {
            assert!(r[4..].iter().all(|f| f.is_empty()), "{r:?}");
            continue;
        }
        reachable += 1;
        assert!(["periodic", "capsized", "not-settled"].contains(&r[8].as_str()));
        let psi: f64 = r[7].parse().unwrap();
        assert!(psi.is_finite() && psi >= 0.0);
        // Every point is exactly the point of `floquet --model full` (no neighbour seeding);
        // where no orbit at all was found that is a failed request (exit 1, documented).
        let args = [
            "floquet",
            "--model",
            "full",
            "--delta",
            &r[0],
            "--epsilon",
            &r[1],
        ];
        if r[4] == "no-orbit" && r[6] == "0" {
            let o = run(&args);
            assert_eq!(o.status.code(), Some(1), "{r:?}");
            let err = String::from_utf8_lossy(&o.stderr);
            assert!(err.contains("no periodic orbit of eq:full"), "{err}");
            continue;
        }
        let f = json(&args);
        assert_eq!(r[4], f["class"].as_str().unwrap(), "{r:?}");
        // serde_json's float parsing may be 1 ulp off the shortest round-trip text.
        let same = |a: &str, b: &serde_json::Value| {
            let (a, b) = (a.parse::<f64>().unwrap(), number(b));
            (a - b).abs() <= 4.0 * f64::EPSILON * a.abs()
        };
        if r[4] != "no-orbit" {
            assert!(same(&r[5], &f["max_abs"]), "{r:?} {f}");
        }
        assert_eq!(r[6], f["orbits"].as_array().unwrap().len().to_string());
        assert_eq!(r[8], f["settled"]["class"].as_str().unwrap());
        assert!(same(&r[7], &f["settled"]["max_abs_psi"]), "{r:?} {f}");
        assert_eq!(r[9], f["agreement"].as_str().unwrap());
    }
    let compared = reachable;
    assert!(reachable >= 12 && compared >= 3, "{reachable} {compared}");
    // Both verdicts occur in this window, and they disagree somewhere.
    let col = |c: usize, v: &str| rows[1..].iter().filter(|r| r[c] == v).count();
    assert!(col(9, "both-stable") > 0, "{rows:?}");
    assert!(col(9, "capsizes") > 0, "{rows:?}");
}

#[test]
fn chart_full_layers_shards_tile_the_full_sweep_and_hill_mode_is_refused() {
    let all = chart_rows(&[]);
    let mut tiled = chart_rows(&["--shard", "0/3"]);
    for k in 1..3 {
        let shard = format!("{k}/3");
        tiled.extend(chart_rows(&["--shard", &shard, "--no-header"]));
    }
    assert_eq!(tiled, all);
    let o = run(&[
        "chart",
        "--mode",
        "hill",
        "--grid",
        "3x3",
        "--layer",
        "agreement",
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("sleigh mode"));
    assert!(o.stdout.is_empty());
}
