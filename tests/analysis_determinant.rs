//! Hill's determinant (analysis::determinant), the chart's verdict without periodic damping,
//! against the precise Floquet path (floquet::floquet: Magnus-6 at five times the chart's step
//! density with its own refinement, an independent method) over whole grids, and the box edge
//! against the chart's integrated path.

use sleigh_roll::analysis::determinant::{self, A_MAX, EPSILON_MAX};
use sleigh_roll::analysis::floquet::{self, ChartStability, Class};
use sleigh_roll::analysis::hill::HillEquation;
use sleigh_roll::analysis::integrate::{self, CHART_MAX_STEPS, Coefficients};

#[path = "support/hill_grid.rs"]
mod hill_grid;
use hill_grid::grid;

fn verdicts(eqs: &[HillEquation]) -> Vec<ChartStability> {
    let mut out = vec![
        ChartStability {
            max_abs: 0.0,
            class: Class::Unresolved,
            multipliers: None,
        };
        eqs.len()
    ];
    floquet::chart_stability_batch(eqs, &mut out);
    out
}

/// Worst relative error of max |lambda| against floquet::floquet; classes must agree except
/// within 1e-8 of |lambda| = 1.
fn worst_against_floquet(eqs: &[HillEquation]) -> (f64, usize) {
    let mut worst = 0.0f64;
    let mut n = 0;
    for (eq, v) in eqs.iter().zip(verdicts(eqs)) {
        let r = floquet::floquet(eq);
        assert!(v.max_abs.is_finite(), "at {eq:?}");
        let rel = ((v.max_abs - r.max_abs) / r.max_abs).abs();
        worst = worst.max(rel);
        n += 1;
        if (r.max_abs - 1.0).abs() > 1e-8 {
            assert_eq!(
                v.class, r.class,
                "at {eq:?}: {} vs {}",
                v.max_abs, r.max_abs
            );
        }
    }
    (worst, n)
}

#[test]
fn chart_verdicts_match_the_precise_floquet_path_on_whole_grids() {
    let h = HillEquation::default();
    let damped = |xi0: f64, gamma: f64| HillEquation { xi0, gamma, ..h };
    let cases = [
        // The hill preset's window (undamped Mathieu), fig3b-like mean damping with a phase,
        // negative mean damping, large epsilon and the box's corners in a = delta - xi0^2/4.
        (h, (-0.25, 2.5), (0.0, 1.0), 80, 40),
        (damped(0.1, 0.7), (-1.0, 6.5), (0.0, 2.0), 60, 30),
        (damped(-0.3, 0.0), (-2.0, 10.0), (0.0, 3.0), 60, 30),
        (damped(0.8, 2.0), (-3.0, 8.0), (0.0, 3.0), 40, 20),
        (damped(2.0, 0.0), (-19.0, 21.0), (0.0, 3.0), 40, 20),
        (h, (-20.0, 20.0), (0.0, 3.0), 40, 20),
    ];
    let mut total = 0;
    for (k, (base, d, e, nd, ne)) in cases.into_iter().enumerate() {
        let eqs = grid(base, d, e, nd, ne);
        let (worst, n) = worst_against_floquet(&eqs);
        eprintln!("case {k}: {n} points, worst relative error {worst:.2e}");
        // floquet::floquet itself is good to about 5e-11 here (tests/analysis_floquet.rs).
        assert!(worst < 1e-10, "case {k}: {worst:e}");
        total += n;
    }
    assert!(total > 9000, "{total}");
}

#[test]
fn the_determinant_and_the_integrated_path_agree_across_the_box_edge() {
    // Just inside the box the determinant, just outside the integrated path: the verdicts of
    // the same equations by both methods agree to the accuracy of the chart.
    let mut worst = 0.0f64;
    for i in 0..41 {
        for &(delta, xi0) in &[(A_MAX, 0.0), (-A_MAX, 0.0), (1.3, 0.0), (A_MAX - 0.5, 1.0)] {
            let epsilon = EPSILON_MAX * i as f64 / 40.0;
            let eq = HillEquation {
                delta,
                epsilon,
                xi0,
                ..HillEquation::default()
            };
            let v = floquet::chart_stability(&eq);
            let m = integrate::spectrum_within(&Coefficients::of(&eq), CHART_MAX_STEPS).unwrap();
            let r = floquet::from_scaled_abel(&m, xi0, xi0 == 0.0);
            let rel = ((v.max_abs - r.max_abs) / r.max_abs).abs();
            worst = worst.max(rel);
            if (r.max_abs - 1.0).abs() > 1e-8 {
                assert_eq!(v.class, r.class, "at {eq:?}");
            }
        }
    }
    assert!(worst < 1e-10, "{worst:e}");
}

#[test]
fn near_the_transition_curves_the_discriminant_keeps_its_sign() {
    // Along the edges of the tongues from delta = 1/4 and 1 (found by bisection on the class
    // with the precise path) the determinant's class flips within 1e-8 in delta of the edge
    // the independent path finds.
    let brackets = [
        (0.1, (0.175, 0.25)),
        (0.1, (0.25, 0.325)),
        (0.3, (0.025, 0.25)),
        (0.3, (0.25, 0.475)),
        (0.9, (0.8, 1.0)),
        (0.9, (1.0, 1.6)),
    ];
    for (eps, (lo, hi)) in brackets {
        let unstable =
            |d: f64| floquet::floquet(&HillEquation::mathieu(d, eps)).max_abs > 1.0 + 1e-7;
        let (mut a, mut b) = (lo, hi);
        let ua = unstable(a);
        assert_ne!(ua, unstable(b));
        for _ in 0..60 {
            let m = 0.5 * (a + b);
            if unstable(m) == ua { a = m } else { b = m }
        }
        let edge = 0.5 * (a + b);
        for (d, want) in [(edge - 1e-8, ua), (edge + 1e-8, !ua)] {
            let v = floquet::chart_stability(&HillEquation::mathieu(d, eps));
            let class_unstable = v.class.is_unstable();
            assert_eq!(class_unstable, want, "eps {eps}, delta {d} (edge {edge})");
        }
    }
}

#[test]
fn one_lane_equals_the_batch() {
    // half_traces is one lane of half_traces_lanes, whatever the other lanes hold.
    let a: [f64; determinant::LANES] = std::array::from_fn(|l| -3.0 + 1.7 * l as f64);
    let e: [f64; determinant::LANES] = std::array::from_fn(|l| 0.35 * l as f64);
    let (m, p) = determinant::half_traces_lanes(&a, &e);
    for l in 0..determinant::LANES {
        let (m1, p1) = determinant::half_traces(a[l], e[l]).unwrap();
        assert_eq!(
            (m1.to_bits(), p1.to_bits()),
            (m[l].to_bits(), p[l].to_bits())
        );
    }
    assert!(determinant::half_traces(A_MAX * 1.01, 0.0).is_none());
    assert!(determinant::half_traces(0.0, EPSILON_MAX * 1.01).is_none());
    assert!(determinant::half_traces(f64::NAN, 0.0).is_none());
}

#[test]
fn the_general_determinant_matches_the_precise_floquet_path_on_sleigh_grids() {
    // Periodic damping: the chart's verdict from the general Hill determinant
    // (analysis::hill_determinant, eq:hom_lin as w'' + q w = 0) against floquet::floquet (the
    // integrated monodromy) over whole sleigh grids: the default body, fig4a's C_psi = 7e-3
    // with epsilon up to 2.5, C_psi = 0.05 and 0.5. Classes equal everywhere, max |lambda|
    // within 1e-10 relative.
    use sleigh_roll::analysis::hill_determinant::Thetas;
    use sleigh_roll::analysis::source::{EquationSource, GridSource, SleighSource};
    use sleigh_roll::model::body::{Body, BodyParams};
    let (mut general, mut total, mut worst) = (0, 0, 0.0f64);
    let mut near_transition = 0;
    for (c_psi, e_max) in [(0.01, 1.0), (0.007, 2.5), (0.05, 1.0), (0.5, 1.0)] {
        let body = Body::new(BodyParams {
            c_psi,
            ..BodyParams::default()
        })
        .unwrap();
        let source = EquationSource::Sleigh(SleighSource { body, xi_bar: None });
        let (nd, ne) = (120, 60);
        let mut eqs = Vec::new();
        for j in 0..ne {
            for i in 0..nd {
                let d = -0.25 + 2.75 * i as f64 / (nd - 1) as f64;
                let e = e_max * j as f64 / (ne - 1) as f64;
                eqs.extend(source.equation_at(d, e));
            }
        }
        let mut worst_here = 0.0f64;
        for (eq, v) in eqs.iter().zip(verdicts(&eqs)) {
            let c = Coefficients::of(eq);
            let th = Thetas::of(c.delta, c.ec, c.es, c.x0, c.xc, c.xs);
            if eq.xi_cos == 0.0 && eq.xi_sin == 0.0 || !th.in_box() {
                continue;
            }
            general += 1;
            let r = floquet::floquet(eq);
            assert_eq!(
                v.class, r.class,
                "at {eq:?}: {} vs {}",
                v.max_abs, r.max_abs
            );
            let rel = ((v.max_abs - r.max_abs) / r.max_abs).abs();
            worst_here = worst_here.max(rel);
            // h = +-1 within 1e-3: next to a transition curve.
            let h = 0.5 * r.trace * (std::f64::consts::PI * eq.xi0).exp();
            if (h.abs() - 1.0).abs() < 1e-3 {
                near_transition += 1;
            }
        }
        eprintln!(
            "C_psi {c_psi}: {} points, worst relative error {worst_here:.2e}",
            eqs.len()
        );
        worst = worst.max(worst_here);
        total += eqs.len();
    }
    eprintln!(
        "{general} of {total} grid points by the general determinant ({near_transition} within 1e-3 of h = +-1), worst {worst:.2e}"
    );
    assert!(general > 5000, "{general}");
    assert!(
        near_transition > 0,
        "no grid point next to a transition curve"
    );
    assert!(worst < 1e-10, "{worst:e}");
}

#[test]
fn the_general_determinant_holds_at_the_corners_of_its_box() {
    // The box of the general determinant (theta0 in [-70, 4], |theta1| <= 2, |theta2| <= 0.5)
    // swept to its extremes, which the sleigh grids do not reach: strong periodic damping
    // (|theta2| up to 0.5), large epsilon (|theta1| up to 2), theta0 down to -70, negative
    // damping, and undamped equations beyond the Mathieu box (a < -20, epsilon > 3), which the
    // general determinant takes too. Against floquet::floquet (the integrated monodromy): the
    // same class, max |lambda| within 1e-10 relative, at every point inside the box.
    use sleigh_roll::analysis::hill_determinant::Thetas;
    let (mut n, mut worst) = (0, 0.0f64);
    let (mut deep, mut strong1, mut strong2, mut undamped) = (0, 0, 0, 0);
    let mut on_curve = 0;
    for (xi0, xc, xs, gamma) in [
        (0.5, 2.8, 0.0, 0.0),
        (0.0, 2.0, 1.5, 0.7),
        (3.0, 0.5, 0.0, 1.3),
        (0.0, 2.8, 0.0, 0.0),
        (0.0, 0.0, 0.0, 0.0),
        (-0.3, 1.0, -2.0, 2.5),
    ] {
        for i in 0..=38 {
            for j in 0..=16 {
                let eq = HillEquation {
                    delta: -70.0 + 76.0 * i as f64 / 38.0,
                    epsilon: 4.0 * j as f64 / 16.0,
                    gamma,
                    xi0,
                    xi_cos: xc,
                    xi_sin: xs,
                    ..HillEquation::default()
                };
                let c = Coefficients::of(&eq);
                let th = Thetas::of(c.delta, c.ec, c.es, c.x0, c.xc, c.xs);
                if !th.in_box() {
                    continue;
                }
                n += 1;
                deep += usize::from(th.t0 < -60.0);
                strong1 += usize::from(th.t1.norm() > 1.8);
                strong2 += usize::from(th.t2.norm() > 0.45);
                undamped += usize::from(xi0 == 0.0 && xc == 0.0 && c.delta < -20.0);
                let v = floquet::chart_stability(&eq);
                let r = floquet::floquet(&eq);
                // On a transition curve (h = tr M e^(pi xi0) / 2 = +-1, or with damping a
                // multiplier of modulus 1: delta = 0 at epsilon = 0, psi = const) the class is decided by rounding, and where the
                // multiplier is double (zero mean damping) it is known to sqrt(rounding) only.
                let h = 0.5 * r.trace * (std::f64::consts::PI * eq.xi0).exp();
                let unit = eq.xi0 != 0.0 && (r.max_abs - 1.0).abs() <= 1e-9;
                if (h.abs() - 1.0).abs() <= 1e-9 || unit {
                    on_curve += 1;
                    continue;
                }
                assert_eq!(
                    v.class, r.class,
                    "at {eq:?}: {} vs {}",
                    v.max_abs, r.max_abs
                );
                let rel = ((v.max_abs - r.max_abs) / r.max_abs).abs();
                assert!(
                    rel < 1e-10,
                    "at {eq:?}: {} vs {} ({rel:e})",
                    v.max_abs,
                    r.max_abs
                );
                worst = worst.max(rel);
            }
        }
    }
    eprintln!(
        "{n} points in the box (theta0 < -60: {deep}, |theta1| > 1.8: {strong1}, |theta2| > 0.45: {strong2}, undamped a < -20: {undamped}; {on_curve} on a transition curve), worst {worst:.2e}"
    );
    assert!(on_curve < 20, "{on_curve}");
    assert!(deep > 0 && strong1 > 0 && strong2 > 0 && undamped > 0);
}

#[test]
fn the_general_determinant_keeps_its_digits_next_to_the_transition_curves() {
    // Along rows of the default sleigh's and fig4a's grids: where the precise path's
    // multipliers turn from complex to real (h = +-1) or its class changes, the edge is found
    // by bisection in delta (60 steps, floquet::floquet) and the chart's verdict at 1e-9 ..
    // 1e-5 from it must have the class of the precise path (unless |lambda| is within 1e-9 of
    // 1) and max |lambda| within 1e-10 relative.
    use sleigh_roll::analysis::hill_determinant::Thetas;
    use sleigh_roll::analysis::source::{EquationSource, GridSource, SleighSource};
    use sleigh_roll::model::body::{Body, BodyParams};
    let (mut checked, mut edges, mut worst) = (0, 0, 0.0f64);
    for (c_psi, e_max) in [(0.01, 1.0), (0.007, 2.5)] {
        let body = Body::new(BodyParams {
            c_psi,
            ..BodyParams::default()
        })
        .unwrap();
        let source = EquationSource::Sleigh(SleighSource { body, xi_bar: None });
        let general = |d: f64, e: f64| {
            source.equation_at(d, e).filter(|eq| {
                let c = Coefficients::of(eq);
                (eq.xi_cos != 0.0 || eq.xi_sin != 0.0)
                    && Thetas::of(c.delta, c.ec, c.es, c.x0, c.xc, c.xs).in_box()
            })
        };
        let key = |eq: &HillEquation| {
            let r = floquet::floquet(eq);
            (r.multipliers[0].im == 0.0, r.class)
        };
        let nd = 200;
        for j in 1..12 {
            let e = e_max * j as f64 / 12.0;
            let ds: Vec<f64> = (0..nd)
                .map(|i| -0.25 + 2.75 * i as f64 / (nd - 1) as f64)
                .collect();
            for w in ds.windows(2) {
                let (Some(a), Some(b)) = (general(w[0], e), general(w[1], e)) else {
                    continue;
                };
                let ka = key(&a);
                if ka == key(&b) {
                    continue;
                }
                let (mut lo, mut hi) = (w[0], w[1]);
                for _ in 0..60 {
                    let m = 0.5 * (lo + hi);
                    match general(m, e) {
                        Some(eq) if key(&eq) == ka => lo = m,
                        Some(_) => hi = m,
                        None => break,
                    }
                }
                edges += 1;
                let edge = 0.5 * (lo + hi);
                for off in [-1e-5, -1e-7, -1e-9, 1e-9, 1e-7, 1e-5] {
                    let Some(eq) = general(edge + off, e) else {
                        continue;
                    };
                    let v = floquet::chart_stability(&eq);
                    let r = floquet::floquet(&eq);
                    if (r.max_abs - 1.0).abs() > 1e-9 {
                        assert_eq!(
                            v.class, r.class,
                            "at {eq:?}: {} vs {}",
                            v.max_abs, r.max_abs
                        );
                    }
                    let rel = ((v.max_abs - r.max_abs) / r.max_abs).abs();
                    // Next to h = +-1 an absolute error of h moves max |lambda| by about
                    // that error / sqrt|h^2 - 1|: the integrated path's h is good to about
                    // 1e-11 there (the mpmath points below, where it is the path that is off),
                    // so twice that is allowed.
                    let h = 0.5 * r.trace * (std::f64::consts::PI * eq.xi0).exp();
                    let allowed = 1e-10 + 2e-11 / (h * h - 1.0).abs().sqrt();
                    worst = worst.max(rel / allowed);
                    checked += 1;
                }
            }
        }
    }
    eprintln!("{edges} edges, {checked} points, worst error / allowed {worst:.2e}");
    assert!(edges > 40 && checked > 200, "{edges} {checked}");
    assert!(worst < 1.0, "{worst:e}");
}

#[test]
fn next_to_the_transition_curves_the_general_determinant_matches_mpmath() {
    // Two of fig4a's (C_psi = 7e-3) points within 1e-9 in delta of a change of the precise
    // path's multipliers from complex to real (h = -1, h = +1), with max |lambda| by mpmath's
    // Taylor integrator at 30 digits of `eq:hom_lin` itself (mp.odefun, tol 1e-25, degree 30;
    // its det M matched exp(-2 pi xi0) to 20 digits). The determinant is within 1e-10 of them
    // (measured 2.6e-11 and 1.0e-11); floquet::floquet is 7.2e-9 and 6.9e-10 off.
    let point = |delta, epsilon, gamma, xi0, xi_cos, xi_sin| HillEquation {
        delta,
        epsilon,
        gamma,
        xi0,
        xi_cos,
        xi_sin,
        ..HillEquation::default()
    };
    let cases = [
        (
            point(
                1.217180648727823,
                1.6666666666666667,
                1.7057180042800186,
                -1.6307062861305845,
                1.0184869115382273,
                1.9691760308113926,
            ),
            167.946_519_893_740_82,
            Class::UnstableTwoT,
        ),
        (
            point(
                0.02334565679680651,
                1.0416666666666663,
                1.974726509081399,
                -2.607307344521813,
                0.5822169143313215,
                1.5583550619839863,
            ),
            3_722.081_103_363_51,
            Class::UnstableT,
        ),
    ];
    for (eq, reference, class) in cases {
        let v = floquet::chart_stability(&eq);
        let rel = ((v.max_abs - reference) / reference).abs();
        eprintln!("determinant {} vs mpmath {reference}: {rel:.1e}", v.max_abs);
        assert!(rel < 1e-10, "{rel:e}");
        assert_eq!(v.class, class);
    }
}
