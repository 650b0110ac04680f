//! `chart --shard K/N --no-header`: the shards, concatenated in order, are the unsharded CSV
//! byte for byte; bad shards are usage errors.

#[path = "support/cli.rs"]
mod cli;

use cli::{csv, ok, ok_text, run};

fn concatenated_shards(base: &[&str], n: usize) -> Vec<u8> {
    let mut all = Vec::new();
    for k in 0..n {
        let shard = format!("{k}/{n}");
        let mut args = base.to_vec();
        args.extend(["--shard", &shard]);
        if k > 0 {
            args.push("--no-header");
        }
        all.extend(ok(&args));
    }
    all
}

#[test]
fn shards_concatenate_to_the_unsharded_csv() {
    // Sleigh mode (unreachable rows with empty cells included) with layer columns, and hill
    // mode; 45 and 24 points, so N = 7 gives uneven shards.
    let sleigh = ["chart", "--grid", "9x5", "--layer", "xi_bar,forcing"];
    let hill = ["chart", "--mode", "hill", "--xi0", "0.05", "--grid", "6x4"];
    for base in [&sleigh[..], &hill[..]] {
        let whole = ok(base);
        let lines = whole.iter().filter(|&&b| b == b'\n').count();
        assert!(lines == 46 || lines == 25, "{lines}");
        for n in [1, 2, 3, 7] {
            assert_eq!(
                String::from_utf8(concatenated_shards(base, n)).unwrap(),
                String::from_utf8(whole.clone()).unwrap(),
                "{base:?} N = {n}"
            );
        }
    }
}

#[test]
fn no_header_drops_only_the_header_and_shards_are_balanced() {
    let whole = String::from_utf8(ok(&["chart", "--mode", "hill", "--grid", "5x3"])).unwrap();
    let bare = String::from_utf8(ok(&[
        "chart",
        "--mode",
        "hill",
        "--grid",
        "5x3",
        "--no-header",
    ]))
    .unwrap();
    let (header, rest) = whole.split_once('\n').unwrap();
    assert_eq!(header, "delta,epsilon,max_abs,class");
    assert_eq!(bare, rest);
    // 15 rows in 7 shards: sizes 2 or 3, the first shard the smallest.
    let sizes: Vec<usize> = (0..7)
        .map(|k| {
            let s = format!("{k}/7");
            let out = ok(&[
                "chart",
                "--mode",
                "hill",
                "--grid",
                "5x3",
                "--shard",
                &s,
                "--no-header",
            ]);
            out.iter().filter(|&&b| b == b'\n').count()
        })
        .collect();
    assert_eq!(sizes, vec![2, 2, 2, 2, 2, 2, 3]);
}

#[test]
fn bad_shards_are_usage_errors() {
    for bad in ["3/3", "0/0", "-1/2", "1", "a/b"] {
        let arg = format!("--shard={bad}");
        let o = run(&["chart", "--grid", "4x4", &arg]);
        assert_eq!(o.status.code(), Some(2), "{bad}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains("K/N"), "{bad}: {err}");
        assert!(o.stdout.is_empty());
    }
}

#[test]
fn the_gait_plane_chart_agrees_with_floquet_at_every_point() {
    let text = ok_text(&[
        "chart",
        "--x",
        "amplitude:0.05:1",
        "--y",
        "omega:0.3:2",
        "--grid",
        "20x10",
    ]);
    let (header, rows) = csv(&text);
    assert_eq!(header, "amplitude,omega,max_abs,class");
    assert_eq!(rows.len(), 200);
    let mut classes = std::collections::BTreeSet::new();
    for (idx, r) in rows.iter().enumerate() {
        let (i, j) = (idx % 20, idx / 20);
        let (a, w): (f64, f64) = (r[0].parse().unwrap(), r[1].parse().unwrap());
        assert!((a - (0.05 + 0.95 * i as f64 / 19.0)).abs() < 1e-12, "{r:?}");
        assert!((w - (0.3 + 1.7 * j as f64 / 9.0)).abs() < 1e-12, "{r:?}");
        let v: serde_json::Value =
            serde_json::from_slice(&ok(&["floquet", "--amplitude", &r[0], "--omega", &r[1]]))
                .unwrap();
        assert_eq!(v["class"].as_str().unwrap(), r[3], "{r:?}");
        // (serde_json's default float parsing may differ from Rust's by one ulp.)
        assert!((v["amplitude"].as_f64().unwrap() - a).abs() <= 1e-15 * a);
        assert!((v["omega"].as_f64().unwrap() - w).abs() <= 1e-15 * w);
        let m: f64 = r[2].parse().unwrap();
        let want = v["max_abs"].as_f64().unwrap();
        assert!((m - want).abs() <= 1e-9 * want.max(1.0), "{r:?} vs {want}");
        classes.insert(r[3].clone());
    }
    // The window holds both stable and unstable gaits.
    assert!(classes.contains("stable"), "{classes:?}");
    assert!(
        classes.iter().any(|c| c.starts_with("unstable")),
        "{classes:?}"
    );
}

#[test]
fn a_body_field_against_epsilon_matches_the_preset_with_that_field_set() {
    // y = body.c_psi: each row equals floquet at (cursor delta, epsilon) with --set body.c_psi.
    let text = ok_text(&[
        "chart",
        "--x",
        "epsilon:0:0.6",
        "--y",
        "body.c_psi:0.001:0.05",
        "--grid",
        "4x3",
        "--set",
        "cursor.delta=0.25",
    ]);
    let (header, rows) = csv(&text);
    assert_eq!(header, "epsilon,body.c_psi,max_abs,class");
    assert_eq!(rows.len(), 12);
    for r in &rows {
        let set = format!("body.c_psi={}", r[1]);
        let v: serde_json::Value = serde_json::from_slice(&ok(&[
            "floquet",
            "--delta",
            "0.25",
            "--epsilon",
            &r[0],
            "--set",
            &set,
        ]))
        .unwrap();
        assert_eq!(v["class"].as_str().unwrap(), r[3], "{r:?}");
        let (m, want) = (r[2].parse::<f64>().unwrap(), v["max_abs"].as_f64().unwrap());
        assert!((m - want).abs() <= 1e-9 * want.max(1.0), "{r:?} vs {want}");
    }
    // Default axes: the header is unchanged.
    let (header, _) = csv(&ok_text(&["chart", "--grid", "3x3"]));
    assert_eq!(header, "delta,epsilon,max_abs,class");
}

#[test]
fn bad_axes_are_refused_with_the_field() {
    for (args, code, want) in [
        (vec!["chart", "--x", "body.nope:0:1"], 2, "is not an axis"),
        (
            vec!["chart", "--x", "amplitude:1:0"],
            2,
            "MIN must be < MAX",
        ),
        (vec!["chart", "--x", "amplitude:0:1"], 2, "chart.y"),
        (vec!["chart", "--x", "epsilon:0:1"], 2, "chart.y"),
        (
            vec![
                "chart",
                "--mode",
                "hill",
                "--x",
                "amplitude:0:1",
                "--y",
                "omega:0.3:2",
            ],
            2,
            "chart.x",
        ),
        (
            vec!["chart", "--set", "chart.x=body.c_psi"],
            2,
            "chart.x_range",
        ),
        (vec!["chart", "--set", "chart.x=omega"], 2, "chart.y"),
    ] {
        // Every one is typed on the command line: a usage error (exit 2).
        let o = run(&args);
        assert_eq!(o.status.code(), Some(code), "{args:?}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(want), "{args:?}: {err}");
    }
}
