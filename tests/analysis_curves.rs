//! Transition curves against the published small-epsilon series, an independent brute-force
//! bisection with a Taylor-series reference integrator, and the damped n = 1 tip.

use sleigh_roll::analysis::curves::{CurvePoint, Side, tongue_tip, transition_curves};
use sleigh_roll::analysis::hill::HillEquation;
use sleigh_roll::analysis::source::EquationSource;
use std::f64::consts::{PI, TAU};

fn find(c: &[CurvePoint], n: u32, side: Side, eps: f64) -> Option<f64> {
    c.iter()
        .find(|p| p.n == n && p.side == side && (p.epsilon - eps).abs() < 1e-14)
        .map(|p| p.delta)
}

/// Independent Taylor-series monodromy (order 30) of psi'' + xi0 psi' + (delta + eps cos tau) psi = 0.
fn taylor_trace_det(delta: f64, eps: f64, xi0: f64) -> (f64, f64) {
    const ORDER: usize = 30;
    let steps = 24;
    let h = TAU / steps as f64;
    let mut fact = [1.0f64; ORDER + 2];
    for j in 1..ORDER + 2 {
        fact[j] = fact[j - 1] * j as f64;
    }
    let mut cols = [[1.0, 0.0], [0.0, 1.0]];
    for s in 0..steps {
        let t0 = s as f64 * h;
        let mut k = [0.0f64; ORDER + 1];
        for (j, kj) in k.iter_mut().enumerate() {
            *kj = eps * (t0 + j as f64 * PI / 2.0).cos() / fact[j];
        }
        k[0] += delta;
        for col in cols.iter_mut() {
            let mut y = [0.0f64; ORDER + 3];
            y[0] = col[0];
            y[1] = col[1];
            for j in 0..=ORDER {
                let mut acc = xi0 * (j + 1) as f64 * y[j + 1];
                for i in 0..=j {
                    acc += k[i] * y[j - i];
                }
                y[j + 2] = -acc / ((j + 2) * (j + 1)) as f64;
            }
            let (mut p, mut dp) = (0.0, 0.0);
            for j in (0..ORDER + 2).rev() {
                p = p * h + y[j];
            }
            for j in (1..ORDER + 2).rev() {
                dp = dp * h + j as f64 * y[j];
            }
            *col = [p, dp];
        }
    }
    let (a, b, c, d) = (cols[0][0], cols[1][0], cols[0][1], cols[1][1]);
    (a + d, a * d - b * c)
}

/// Brute force: scan delta on a fine grid for sign changes of s tr - (1 + det), then bisect.
fn brute_force_roots(eps: f64, xi0: f64, s: f64, lo: f64, hi: f64) -> Vec<f64> {
    let f = |d: f64| {
        let (t, det) = taylor_trace_det(d, eps, xi0);
        s * t - (1.0 + det)
    };
    let n = 400;
    let mut roots = Vec::new();
    let mut x0 = lo;
    let mut f0 = f(x0);
    for k in 1..=n {
        let x1 = lo + (hi - lo) * k as f64 / n as f64;
        let f1 = f(x1);
        if f0 * f1 < 0.0 {
            let (mut a, mut b, mut fa) = (x0, x1, f0);
            for _ in 0..60 {
                let m = 0.5 * (a + b);
                let fm = f(m);
                if fa * fm <= 0.0 {
                    b = m;
                } else {
                    a = m;
                    fa = fm;
                }
            }
            roots.push(0.5 * (a + b));
        }
        x0 = x1;
        f0 = f1;
    }
    roots
}

#[test]
fn undamped_curves_follow_the_series_at_small_epsilon() {
    let src = EquationSource::Hill(HillEquation::default());
    let c = transition_curves(&src, 0.1, 11, 3);
    // At eps = 0 every tongue starts at n^2/4.
    for n in 0..=3u32 {
        let d0 = (n * n) as f64 / 4.0;
        assert!(
            (find(&c, n, Side::Hi, 0.0).unwrap() - d0).abs() < 1e-8,
            "n={n}"
        );
        if n > 0 {
            assert!((find(&c, n, Side::Lo, 0.0).unwrap() - d0).abs() < 1e-8);
        }
    }
    // Series (asymptotics.md) with tolerances of the next order.
    type Series = (u32, Side, fn(f64) -> f64, fn(f64) -> f64);
    let series: [Series; 7] = [
        (
            0,
            Side::Hi,
            |e| -e * e / 2.0 + 7.0 * e.powi(4) / 32.0,
            |e| e.powi(6),
        ),
        (
            1,
            Side::Lo,
            |e| 0.25 - e / 2.0 - e * e / 8.0 + e.powi(3) / 32.0,
            |e| e.powi(4) / 8.0,
        ),
        (
            1,
            Side::Hi,
            |e| 0.25 + e / 2.0 - e * e / 8.0 - e.powi(3) / 32.0,
            |e| e.powi(4) / 8.0,
        ),
        (
            2,
            Side::Lo,
            |e| 1.0 - e * e / 12.0 + 5.0 * e.powi(4) / 3456.0,
            |e| e.powi(6),
        ),
        (
            2,
            Side::Hi,
            |e| 1.0 + 5.0 * e * e / 12.0 - 763.0 * e.powi(4) / 3456.0,
            |e| e.powi(6),
        ),
        (
            3,
            Side::Lo,
            |e| 2.25 + e * e / 16.0 - e.powi(3) / 32.0,
            |e| e.powi(4) / 8.0,
        ),
        (
            3,
            Side::Hi,
            |e| 2.25 + e * e / 16.0 + e.powi(3) / 32.0,
            |e| e.powi(4) / 8.0,
        ),
    ];
    for (n, side, curve, err) in series {
        for k in 1..=10 {
            let e = 0.01 * k as f64;
            let got =
                find(&c, n, side, e).unwrap_or_else(|| panic!("n={n} {side} eps={e} missing"));
            assert!(
                (got - curve(e)).abs() < err(e) + 1e-10,
                "n={n} {side} eps={e}: {got} vs series {} (tol {:e})",
                curve(e),
                err(e)
            );
        }
    }
}

#[test]
fn curves_match_brute_force_bisection() {
    for &(xi0, eps) in &[
        (0.0, 0.6),
        (0.0, 1.0),
        (0.08, 0.5),
        (0.05, 1.0),
        (0.0, 2.0),
        (0.3, 2.5),
    ] {
        let src = EquationSource::Hill(HillEquation {
            xi0,
            ..HillEquation::default()
        });
        let c = transition_curves(&src, eps, 3, 2);
        // Multiplier -1 curves: n = 1; multiplier +1: n = 0 and n = 2.
        let minus = brute_force_roots(eps, xi0, -1.0, -2.5, 2.2);
        let plus = brute_force_roots(eps, xi0, 1.0, -2.5, 2.2);
        let ours_minus = [find(&c, 1, Side::Lo, eps), find(&c, 1, Side::Hi, eps)];
        let ours_plus: Vec<f64> = [
            find(&c, 0, Side::Hi, eps),
            find(&c, 2, Side::Lo, eps),
            find(&c, 2, Side::Hi, eps),
        ]
        .into_iter()
        .flatten()
        .collect();
        assert_eq!(minus.len(), 2, "xi0={xi0} eps={eps}: {minus:?}");
        // Undamped, n = 2 reaches every epsilon; with damping it may not have lifted off yet:
        // whatever brute force finds, we must find too, and nothing else.
        assert_eq!(
            ours_plus.len(),
            plus.len(),
            "xi0={xi0} eps={eps}: {plus:?} vs {ours_plus:?}"
        );
        if xi0 == 0.0 {
            assert_eq!(plus.len(), 3);
        }
        for (r, o) in minus.iter().zip(ours_minus) {
            let o = o.expect("n = 1 curve point present");
            assert!(
                (r - o).abs() < 1e-8,
                "xi0={xi0} eps={eps}: {o} vs brute force {r}"
            );
        }
        for (r, o) in plus.iter().zip(ours_plus) {
            assert!(
                (r - o).abs() < 1e-8,
                "xi0={xi0} eps={eps}: {o} vs brute force {r}"
            );
        }
    }
}

#[test]
fn damped_tongues_lift_off() {
    let c0 = 0.1;
    let src = EquationSource::Hill(HillEquation {
        xi0: c0,
        ..HillEquation::default()
    });
    let (tip, d_tip) = tongue_tip(&src, 1, 1.0).unwrap();
    let approx = c0 * (1.0 + 3.0 * c0 * c0 / 16.0);
    assert!((tip - approx).abs() < 2e-3 * c0, "tip {tip} vs {approx}");
    assert!(
        (d_tip - (0.25 - c0 * c0 / 8.0)).abs() < 2e-3,
        "tip delta {d_tip}"
    );
    // Rows below the tip are absent, rows above present.
    let c = transition_curves(&src, 0.2, 21, 1);
    for k in 0..21 {
        let e = 0.01 * k as f64;
        let has = find(&c, 1, Side::Lo, e).is_some();
        assert_eq!(has, e > tip, "eps {e} tip {tip}");
        if e > tip + 0.02 {
            // Rough second-order estimate 1/4 - e^2/8 - sqrt(e^2 - c^2)/2 (asymptotics.md).
            let w = 0.5 * (e * e - c0 * c0).sqrt();
            let lo = find(&c, 1, Side::Lo, e).unwrap();
            assert!(
                (lo - (0.25 - e * e / 8.0 - w)).abs() < 1e-3,
                "eps {e}: {lo}"
            );
        }
    }
    // The n = 0 boundary still starts at delta = 0 on the axis.
    assert!(find(&c, 0, Side::Hi, 0.0).unwrap().abs() < 1e-10);
}

#[test]
fn empty_requests() {
    let src = EquationSource::Hill(HillEquation::default());
    assert!(transition_curves(&src, 0.5, 0, 3).is_empty());
    assert!(transition_curves(&src, f64::NAN, 5, 3).is_empty());
    assert_eq!(Side::Lo.as_str(), "lo");
    assert_eq!(Side::Hi.to_string(), "hi");
}

#[test]
fn sleigh_mode_curves_are_multiplier_crossings() {
    use sleigh_roll::analysis::floquet::floquet;
    use sleigh_roll::analysis::source::SleighSource;
    use sleigh_roll::model::body::{Body, BodyParams};
    let body = Body::new(BodyParams::default()).unwrap();
    let src = EquationSource::Sleigh(SleighSource {
        body,
        xi_bar: Some(0.2),
    });
    let c = transition_curves(&src, 1.0, 5, 2);
    // With xi_bar = 0.2 the n = 2 tongue lifts off between eps = 0.5 and 0.75 (default body).
    assert!(find(&c, 2, Side::Lo, 0.5).is_none() && find(&c, 2, Side::Lo, 0.75).is_some());
    assert!(c.len() >= 10, "{c:?}");
    for p in &c {
        let s = if p.n % 2 == 0 { 1.0 } else { -1.0 };
        let f = floquet(&src.at(p.delta, p.epsilon).unwrap().equation);
        assert!(
            (s * f.trace - (1.0 + f.det)).abs() < 1e-9,
            "{p:?}: tr {} det {}",
            f.trace,
            f.det
        );
        // Inside the tongue (towards its centre) unstable, outside not.
        let inward = match (p.n, p.side) {
            (0, _) => -1.0,
            (_, Side::Lo) => 1.0,
            (_, Side::Hi) => -1.0,
        };
        let at = |d: f64| floquet(&src.at(d, p.epsilon).unwrap().equation).class;
        assert!(at(p.delta + inward * 1e-5).is_unstable(), "{p:?}");
        assert!(!at(p.delta - inward * 1e-5).is_unstable(), "{p:?}");
    }
}

#[test]
fn absurd_requests_finish() {
    // A huge epsilon_max (or tongue count) must neither hang nor panic: the continuation grid
    // and the tongue index are bounded. Rows present must still be multiplier crossings.
    use sleigh_roll::analysis::floquet::floquet;
    let src = EquationSource::Hill(HillEquation::default());
    for (e_max, samples) in [(200.0, 2), (f64::MAX, 3), (1e300, 2)] {
        let t = std::time::Instant::now();
        let c = transition_curves(&src, e_max, samples, 1);
        eprintln!(
            "epsilon_max {e_max:e}: {} rows in {:?}",
            c.len(),
            t.elapsed()
        );
        for p in &c {
            assert!(p.delta.is_finite() && p.epsilon.is_finite(), "{p:?}");
            if p.epsilon <= 2.0 {
                let m = floquet(&HillEquation::mathieu(p.delta, p.epsilon));
                let s = if p.n % 2 == 0 { 1.0 } else { -1.0 };
                assert!((s * m.trace - (1.0 + m.det)).abs() < 1e-8, "{p:?}");
            }
        }
    }
    assert!(transition_curves(&src, f64::INFINITY, 3, 1).is_empty());
}

/// The n = 0 boundary (multiplier +1) at (eps, xi0) by bisection on s tr - (1 + det) with the
/// Taylor reference's trace and Abel's det = exp(-2 pi xi0), in [lo, hi] (f > 0 at lo).
fn taylor_abel_root(eps: f64, xi0: f64, lo: f64, hi: f64) -> f64 {
    let f = |d: f64| {
        let (t, _) = taylor_trace_det(d, eps, xi0);
        (t - 1.0 - (-TAU * xi0).exp()) / (1.0 + (-TAU * xi0).exp())
    };
    let (mut a, mut b) = (lo, hi);
    assert!(f(a) > 0.0 && f(b) < 0.0, "{} {}", f(a), f(b));
    for _ in 0..60 {
        let m = 0.5 * (a + b);
        if f(m) > 0.0 { a = m } else { b = m }
    }
    0.5 * (a + b)
}

#[test]
fn strongly_negative_mean_damping_keeps_the_curves() {
    // det M = exp(12 pi) ~ 2.4e16 at xi0 = -6: det M recomputed from the entries cancelled
    // (n = 0 at eps = 0 came out 0.0072 instead of 0, at eps = 0.5 -0.366 instead of -0.003379,
    // with spurious n = 1, 2 rows). Expected values: the DOP853 reference (-0.0033790)
    // and the Taylor reference with Abel's det.
    for xi0 in [-4.0, -5.0, -6.0] {
        let src = EquationSource::Hill(HillEquation {
            xi0,
            ..HillEquation::default()
        });
        let c = transition_curves(&src, 2.0, 5, 2);
        let at0 = find(&c, 0, Side::Hi, 0.0).unwrap();
        // psi = const solves psi'' + xi0 psi' = 0: multiplier +1 at delta = 0 exactly.
        assert!(at0.abs() < 1e-10, "xi0 {xi0}: {at0}");
        for eps in [0.5, 1.0, 2.0] {
            let got = find(&c, 0, Side::Hi, eps).unwrap();
            let want = taylor_abel_root(eps, xi0, -0.5, 0.0);
            assert!(
                (got - want).abs() < 1e-9,
                "xi0 {xi0} eps {eps}: {got} vs {want}"
            );
        }
        if xi0 == -6.0 {
            let got = find(&c, 0, Side::Hi, 0.5).unwrap();
            assert!((got + 0.0033790).abs() < 1e-7, "{got}");
            // Tongues 1 and 2 do not reach below eps = 2 at this damping.
            assert!(c.iter().all(|p| p.n == 0), "{c:?}");
        }
    }
}

#[test]
fn strongly_negative_damping_sleigh_curves() {
    // Sleigh mode with C_psi = 0 (negative mean damping from the surge coupling) and a body
    // where `floquet` shows multipliers 7.8e18 and 0.79 at the n = 0 boundary; expected values
    // from the DOP853 reference.
    use sleigh_roll::analysis::source::SleighSource;
    use sleigh_roll::model::body::{Body, BodyParams};
    let sleigh = |params: BodyParams| {
        EquationSource::Sleigh(SleighSource {
            body: Body::new(params).unwrap(),
            xi_bar: None,
        })
    };
    let src = sleigh(BodyParams {
        c_psi: 0.0,
        ..BodyParams::default()
    });
    let got = find(&transition_curves(&src, 1.0, 11, 0), 0, Side::Hi, 1.0).unwrap();
    assert!((got + 0.134242).abs() < 1e-6, "{got}");
    let src = sleigh(BodyParams {
        c_psi: 0.007,
        semi_major: 0.16,
        ..BodyParams::default()
    });
    let got = find(&transition_curves(&src, 1.25, 6, 0), 0, Side::Hi, 1.25).unwrap();
    assert!((got + 0.23689).abs() < 1e-5, "{got}");
}
