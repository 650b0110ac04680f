//! `sleigh-roll floquet --model full`: the JSON contract of issue 11, checked against the library.

use sleigh_roll::analysis::full_floquet::{FullOptions, analyse};
use sleigh_roll::analysis::hill::HillEquation;
use sleigh_roll::analysis::source::PointEquation;
use sleigh_roll::model::body::{Body, BodyParams};
use sleigh_roll::model::inverse;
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
