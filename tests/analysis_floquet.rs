//! Floquet accuracy and invariants against an independent Taylor-series reference.

use proptest::prelude::*;
use sleigh_roll::analysis::floquet::{Class, floquet, stability, try_floquet};
use sleigh_roll::analysis::hill::HillEquation;
use sleigh_roll::analysis::integrate::{Coefficients, Method, monodromy_with};
use std::f64::consts::{PI, TAU};

/// Independent reference: a Taylor-series method of order `ORDER` for
/// psi'' = -xi(tau) psi' - k(tau) psi, with the Taylor coefficients of cos/sin known exactly at
/// each step start and the products done by Cauchy convolution. Returns M row-major.
fn taylor_monodromy(eq: &HillEquation, steps: usize) -> [[f64; 2]; 2] {
    const ORDER: usize = 36;
    let h = TAU / steps as f64;
    let mut cols = [[1.0, 0.0], [0.0, 1.0]];
    let mut fact = [1.0f64; ORDER + 2];
    for j in 1..ORDER + 2 {
        fact[j] = fact[j - 1] * j as f64;
    }
    for s in 0..steps {
        let t0 = s as f64 * h;
        // Taylor coefficients of k and xi around t0.
        let mut k = [0.0f64; ORDER + 1];
        let mut x = [0.0f64; ORDER + 1];
        for j in 0..=ORDER {
            let ph = j as f64 * PI / 2.0;
            let cj = (t0 - eq.gamma + ph).cos() / fact[j];
            let cx = (t0 + ph).cos() / fact[j];
            let sx = (t0 + ph).sin() / fact[j];
            k[j] = eq.epsilon * cj;
            x[j] = eq.xi_cos * cx + eq.xi_sin * sx;
        }
        k[0] += eq.delta;
        x[0] += eq.xi0;
        for col in cols.iter_mut() {
            let mut y = [0.0f64; ORDER + 3];
            y[0] = col[0];
            y[1] = col[1];
            for j in 0..=ORDER {
                let mut acc = 0.0;
                for i in 0..=j {
                    acc += x[i] * (j - i + 1) as f64 * y[j - i + 1] + k[i] * y[j - i];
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
    [[cols[0][0], cols[1][0]], [cols[0][1], cols[1][1]]]
}

/// max |lambda| of a 2x2 matrix, computed here (not by the library's multiplier code):
/// eigenvalues tr/2 +- sqrt(tr^2/4 - det) in complex arithmetic.
fn max_abs_of(m: &[[f64; 2]; 2]) -> f64 {
    use sleigh_roll::analysis::floquet::Complex;
    let tr = m[0][0] + m[1][1];
    let det = m[0][0] * m[1][1] - m[0][1] * m[1][0];
    let root = Complex::new(0.25 * tr * tr - det, 0.0).sqrt();
    let half = Complex::new(0.5 * tr, 0.0);
    (half + root).norm().max((half - root).norm())
}

struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
}

fn random_eq(r: &mut Rng) -> HillEquation {
    HillEquation {
        delta: r.range(-0.5, 6.5),
        epsilon: r.range(0.0, 2.0),
        gamma: r.range(0.0, TAU),
        xi0: r.range(-1.0, 1.0),
        xi_cos: r.range(-1.0, 1.0),
        xi_sin: r.range(-1.0, 1.0),
        ..HillEquation::default()
    }
}

#[test]
fn reference_is_converged() {
    // The reference itself: halving the step changes max|lambda| by < 1e-12 relative.
    let mut r = Rng(7);
    for _ in 0..20 {
        let eq = random_eq(&mut r);
        let a = max_abs_of(&taylor_monodromy(&eq, 24));
        let b = max_abs_of(&taylor_monodromy(&eq, 48));
        assert!(((a - b) / b).abs() < 1e-12, "{eq:?}: {a} vs {b}");
    }
}

#[test]
fn max_abs_within_1e8_of_taylor_reference_over_the_box() {
    let mut r = Rng(2024);
    let mut worst: f64 = 0.0;
    let mut worst_fast: f64 = 0.0;
    for _ in 0..400 {
        let eq = random_eq(&mut r);
        let reference = max_abs_of(&taylor_monodromy(&eq, 32));
        let got = floquet(&eq).max_abs;
        let err = ((got - reference) / reference).abs();
        worst = worst.max(err);
        assert!(
            err < 1e-8,
            "{eq:?}: {got} vs reference {reference} (rel {err:e})"
        );
        // The chart's fast path (multipliers only) meets the same target.
        let (fast, class) = stability(&eq);
        let err = ((fast - reference) / reference).abs();
        worst_fast = worst_fast.max(err);
        assert!(
            err < 1e-8,
            "fast {eq:?}: {fast} vs reference {reference} (rel {err:e})"
        );
        assert_eq!(class, floquet(&eq).class);
    }
    println!(
        "worst relative error of max|lambda| over 400 random points: floquet {worst:e}, fast path {worst_fast:e}"
    );
}

#[test]
fn undamped_mathieu_box_within_1e8() {
    let mut r = Rng(99);
    for _ in 0..300 {
        let eq = HillEquation::mathieu(r.range(-0.5, 6.5), r.range(0.0, 2.0));
        let reference = max_abs_of(&taylor_monodromy(&eq, 32));
        let (got, _) = stability(&eq);
        let err = ((got - reference) / reference).abs();
        assert!(err < 1e-8, "{eq:?}: {got} vs {reference}");
    }
}

#[test]
fn monodromy_entries_match_reference() {
    let mut r = Rng(5);
    for _ in 0..100 {
        let eq = random_eq(&mut r);
        let reference = taylor_monodromy(&eq, 32);
        let got = floquet(&eq).monodromy;
        let scale = reference
            .iter()
            .flatten()
            .fold(0.0f64, |a, x| a.max(x.abs()));
        for i in 0..2 {
            for j in 0..2 {
                let err = (got[i][j] - reference[i][j]).abs() / scale;
                assert!(
                    err < 1e-8,
                    "{eq:?} M[{i}][{j}]: {} vs {}",
                    got[i][j],
                    reference[i][j]
                );
            }
        }
    }
}

#[test]
fn half_period_trick_agrees_with_full_period() {
    let mut r = Rng(11);
    for _ in 0..100 {
        let c = Coefficients {
            delta: r.range(-0.5, 6.5),
            ec: r.range(0.0, 2.0),
            x0: r.range(-1.0, 1.0),
            ..Coefficients::default()
        };
        let a = monodromy_with(&c, Method::HalfPeriod);
        let b = monodromy_with(&c, Method::FullPeriod);
        let scale = b.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        for k in 0..4 {
            assert!((a[k] - b[k]).abs() / scale < 1e-9, "{c:?}: {a:?} vs {b:?}");
        }
    }
}

#[test]
fn constant_coefficients_are_exact() {
    // eps = 0, xi = c: psi = exp(-c tau/2)(A cos w tau + B sin w tau), w = sqrt(delta - c^2/4).
    for &(delta, c) in &[(0.7, 0.3), (2.3, -0.4), (0.1, 0.0), (5.0, 1.0)] {
        let eq = HillEquation {
            delta,
            xi0: c,
            ..HillEquation::default()
        };
        let w: f64 = (delta - c * c / 4.0).sqrt();
        let f = (-PI * c).exp();
        let (s, co) = (w * TAU).sin_cos();
        let m11 = f * (co + c / (2.0 * w) * s);
        let m12 = f * s / w;
        let m = floquet(&eq).monodromy;
        assert!(
            (m[0][0] - m11).abs() < 1e-12,
            "{delta} {c}: {} vs {m11}",
            m[0][0]
        );
        assert!((m[0][1] - m12).abs() < 1e-12);
    }
}

#[test]
fn gamma_shifts_time_only_without_periodic_damping() {
    let base = HillEquation {
        delta: 1.1,
        epsilon: 0.8,
        xi0: 0.05,
        ..HillEquation::default()
    };
    let a = floquet(&base);
    for g in [0.3, 1.7, PI, 4.0] {
        let b = floquet(&HillEquation { gamma: g, ..base });
        assert!((a.trace - b.trace).abs() < 1e-10 * a.trace.abs().max(1.0));
        assert!((a.max_abs - b.max_abs).abs() < 1e-10 * a.max_abs);
    }
}

#[test]
fn mathieu_tongues_start_at_n_squared_over_four() {
    // At eps = 0 the trace is 2 cos(2 pi sqrt(delta)): +-2 exactly at delta = n^2/4.
    for n in 1..=4u32 {
        let d = (n * n) as f64 / 4.0;
        let f = floquet(&HillEquation::mathieu(d, 0.0));
        let expect = if n % 2 == 0 { 2.0 } else { -2.0 };
        assert!((f.trace - expect).abs() < 1e-12, "n={n}: tr {}", f.trace);
        // M = +-I there (semisimple double multiplier): bounded, |lambda| = 1. Computing the
        // discriminant as tr^2/4 - det would turn rounding into sqrt(1e-16) = 1e-8.
        let (fast, class) = stability(&HillEquation::mathieu(d, 0.0));
        assert_eq!((f.class, class), (Class::Bounded, Class::Bounded), "n={n}");
        assert!(
            (f.max_abs - 1.0).abs() < 1e-12 && (fast - 1.0).abs() < 1e-12,
            "n={n}"
        );
    }
    // At small eps the tongue centre (series midpoint) is unstable with the right class, and
    // points just outside the series boundaries are bounded.
    let eps: f64 = 0.1;
    let tongues = [
        (1, 0.25 - eps * eps / 8.0, eps / 2.0, Class::UnstableTwoT),
        (2, 1.0 + eps * eps / 6.0, eps * eps / 4.0, Class::UnstableT),
        (
            3,
            9.0 / 4.0 + eps * eps / 16.0,
            eps.powi(3) / 32.0,
            Class::UnstableTwoT,
        ),
    ];
    for (n, centre, half_width, class) in tongues {
        assert_eq!(
            floquet(&HillEquation::mathieu(centre, eps)).class,
            class,
            "n={n}"
        );
        for side in [-1.0, 1.0] {
            let d = centre + side * 1.5 * half_width;
            assert_eq!(
                floquet(&HillEquation::mathieu(d, eps)).class,
                Class::Bounded,
                "n={n} side {side} delta {d}"
            );
        }
    }
}

#[test]
fn classification() {
    assert_eq!(
        floquet(&HillEquation::mathieu(0.7, 0.1)).class,
        Class::Bounded
    );
    assert_eq!(
        floquet(&HillEquation::mathieu(-0.2, 0.1)).class,
        Class::UnstableT
    );
    let damped = HillEquation {
        xi0: 0.1,
        ..HillEquation::mathieu(0.7, 0.1)
    };
    let f = floquet(&damped);
    assert_eq!(f.class, Class::Stable);
    assert!((f.max_abs - (-PI * 0.1f64).exp()).abs() < 1e-12);
    let negative = HillEquation {
        xi0: -0.1,
        ..damped
    };
    assert_eq!(floquet(&negative).class, Class::UnstableComplex);
    // Zero mean damping, periodic damping only: still on the unit circle in the stable zone.
    let periodic = HillEquation {
        xi_cos: 0.2,
        ..HillEquation::mathieu(0.7, 0.1)
    };
    assert_eq!(floquet(&periodic).class, Class::Bounded);
    // Exponents: Re mu = ln|lambda| / (2 pi).
    let u = floquet(&HillEquation::mathieu(0.25, 0.3));
    assert_eq!(u.class, Class::UnstableTwoT);
    assert!((u.exponents[0].re - u.max_abs.ln() / TAU).abs() < 1e-14);
    assert!((u.exponents[0].im.abs() - 0.5).abs() < 1e-14);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]
    #[test]
    fn abel_identity(delta in -0.5f64..6.5, epsilon in 0.0f64..2.0, gamma in 0.0f64..TAU,
                     xi0 in -1.0f64..1.0, xi_cos in -1.0f64..1.0, xi_sin in -1.0f64..1.0) {
        let eq = HillEquation { delta, epsilon, gamma, xi0, xi_cos, xi_sin, ..HillEquation::default() };
        let f = floquet(&eq);
        let abel = (-TAU * xi0).exp();
        prop_assert!(((f.det - abel) / abel).abs() < 1e-10, "det {} vs {}", f.det, abel);
        // The product of the multipliers is det M and their sum is tr M.
        let p = f.multipliers[0] * f.multipliers[1];
        prop_assert!((p.re - f.det).abs() < 1e-9 * f.det.max(1.0));
    }
}

#[test]
fn specialised_mathieu_step_equals_general_step() {
    use sleigh_roll::analysis::integrate::{TauTable, propagate, propagate_mathieu};
    let t = TauTable::new(20, PI);
    for &(d, e) in &[(0.3, 0.7), (-0.4, 1.9), (6.1, 0.2), (2.25, 1.0)] {
        let a = propagate_mathieu(d, e, &t);
        let c = Coefficients {
            delta: d,
            ec: e,
            ..Coefficients::default()
        };
        let b = propagate(&c, &t);
        for k in 0..4 {
            assert!(
                (a[k] - b[k]).abs() < 1e-13 * (1.0 + b[k].abs()),
                "{d} {e}: {a:?} vs {b:?}"
            );
        }
    }
}

#[test]
fn absurd_coefficients_neither_panic_nor_hang() {
    for eq in [
        HillEquation::mathieu(1e300, 1.0),
        HillEquation::mathieu(-1e12, 1e12),
        HillEquation {
            xi_cos: 1e200,
            ..HillEquation::mathieu(0.5, 0.1)
        },
    ] {
        // No panic, no endless loop, and no silent NaN: a typed error or finite-or-inf values.
        match try_floquet(&eq) {
            Ok(f) => assert!(!f.max_abs.is_nan() && !f.exponents[0].re.is_nan(), "{eq:?}"),
            Err(e) => assert!(e.to_string().contains("out of the integrable range"), "{e}"),
        }
        let _ = stability(&eq);
    }
}

#[test]
fn non_finite_coefficients_are_typed_errors() {
    let e = try_floquet(&HillEquation::mathieu(0.5, f64::NAN)).unwrap_err();
    assert_eq!(e.to_string(), "hill.epsilon must be finite (got NaN)");
    assert!(try_floquet(&HillEquation::mathieu(0.5, 0.1)).is_ok());
}

#[test]
fn strongly_unstable_points_keep_their_accuracy() {
    // Outside the contract box, where M grows to 1e86: the half-period trick used to divide by
    // a det p lost to cancellation (max|lambda| off by 6e-5 at delta = -20, NaN at -50).
    // Reference: eps = 0 is psi'' + delta psi = 0, max|lambda| = exp(2 pi sqrt(-delta)).
    for d in [-5.0f64, -20.0, -50.0, -100.0, -400.0, -1000.0] {
        let exact = (TAU * (-d).sqrt()).exp();
        for eq in [
            HillEquation::mathieu(d, 0.0),
            HillEquation {
                xi_cos: 1e-300, // forces the full-period path (of `floquet`; the chart's
                // fast path drops coefficients below 1e-200, subnormal in its products)
                ..HillEquation::mathieu(d, 0.0)
            },
            HillEquation {
                xi_cos: 1e-150, // forces the full-period path of both
                ..HillEquation::mathieu(d, 0.0)
            },
        ] {
            let f = floquet(&eq);
            let (fast, class) = stability(&eq);
            for got in [f.max_abs, fast] {
                assert!(
                    ((got - exact) / exact).abs() < 1e-11,
                    "{d}: {got:e} vs {exact:e}"
                );
            }
            assert_eq!((f.class, class), (Class::UnstableT, Class::UnstableT));
            // Abel: det M = 1; lambda_1 lambda_2 = det; exponents +-sqrt(-delta).
            assert!((f.det - 1.0).abs() < 1e-14, "{d}: det {}", f.det);
            let prod = f.multipliers[0] * f.multipliers[1];
            assert!((prod.re - 1.0).abs() < 1e-9, "{d}: {prod}");
            let mu = (-d).sqrt();
            assert!((f.exponents[0].re - mu).abs() < 1e-11 * mu);
            assert!((f.exponents[1].re + mu).abs() < 1e-11 * mu);
        }
    }
    // With epsilon and damping, against the Taylor reference.
    for (d, e, x0) in [(-20.0, 1.0, 0.0), (-30.0, 2.0, 0.3), (-50.0, 0.5, -0.2)] {
        let eq = HillEquation {
            xi0: x0,
            ..HillEquation::mathieu(d, e)
        };
        let reference = max_abs_of(&taylor_monodromy(&eq, 64));
        for got in [floquet(&eq).max_abs, stability(&eq).0] {
            assert!(
                ((got - reference) / reference).abs() < 1e-9,
                "{eq:?}: {got:e} vs {reference:e}"
            );
        }
    }
}

/// Regression: strong constant damping (xi0^2/4 > delta) makes the traceless propagator strongly
/// hyperbolic (entries ~ e^(2 pi sqrt(xi0^2/4 - delta))); its determinant must not be formed from
/// the entries (catastrophic cancellation gave max |lambda| off by a factor 2 at xi0 = 12 and
/// NaN beyond). Exact: the multipliers are exp(2 pi r), r^2 + xi0 r + delta = 0.
#[test]
fn strong_constant_damping_is_exact_on_both_paths() {
    for &delta in &[0.9, 0.25, 2.0, -0.3] {
        for &xi0 in &[3.0, 6.0, 8.0, 10.0, 12.0, 12.77, 20.0, 50.0, 100.0] {
            let disc: f64 = xi0 * xi0 / 4.0 - delta;
            let expected = if disc > 0.0 {
                (TAU * (-xi0 / 2.0 + disc.sqrt())).exp()
            } else {
                (-PI * xi0).exp()
            };
            // Half-period path (no periodic damping) and full-period path (a negligible
            // periodic damping term forces it).
            for xi_cos in [0.0, 1e-150, 1e-300] {
                let eq = HillEquation {
                    delta,
                    xi0,
                    xi_cos,
                    ..HillEquation::default()
                };
                let r = floquet(&eq);
                let rel = (r.max_abs - expected).abs() / expected;
                assert!(
                    rel < 1e-9,
                    "delta {delta} xi0 {xi0} xi_cos {xi_cos}: {} vs {expected}",
                    r.max_abs
                );
                let class_expected = if expected > 1.0 {
                    Class::UnstableT
                } else {
                    Class::Stable
                };
                assert_eq!(
                    r.class, class_expected,
                    "delta {delta} xi0 {xi0} xi_cos {xi_cos}"
                );
                let (fast, class) = stability(&eq);
                assert!(
                    (fast - expected).abs() / expected < 1e-8,
                    "fast path {fast} vs {expected}"
                );
                assert_eq!(class, class_expected);
                let det = (-TAU * xi0).exp();
                assert!((r.det - det).abs() <= 1e-10 * det, "det {} vs {det}", r.det);
            }
        }
    }
}

/// The chart's fast path beyond its a-priori step budget (strong mean damping, epsilon or
/// |delta| near the window limit of 1000: the points of the slowest 200x100 charts of
/// benches/budget.rs) against the Taylor reference: the passes it compares stop at 512 steps
/// where the a-priori count asked for 2513 plus a refinement to 4096, and still meet the
/// chart's tolerance, with the class of `floquet`.
#[test]
fn fast_path_beyond_the_a_priori_budget_meets_the_chart_tolerance() {
    use sleigh_roll::analysis::integrate::CHART_TOLERANCE;
    let cases = [
        // default --set body.c_psi=1: xi0 = 447 with the sleigh's periodic damping.
        (
            1.4635678391959788,
            0.5656565656565657,
            2.003,
            446.98,
            0.2655,
            0.84,
        ),
        // default, chart.epsilon = [999, 1000].
        (-0.1, 999.5, 0.1502, -27.21, 110.41, 11.33),
        // fig4a-periodic-damping --set body.density=100: growth to 1e232.
        (0.5, 1.0, 3.0897, -85.37, 0.110, 3.549),
        // default, chart.delta = [-1000, 1000].
        (336.0, 0.01, 0.371, 49.13, 0.00184, 0.000546),
        // Half-period path (no periodic damping): strong damping, large epsilon, both signs.
        (1.0, 0.5, 0.0, 400.0, 0.0, 0.0),
        (-1000.0, 1000.0, 0.7, 0.0, 0.0, 0.0),
        (1000.0, 1000.0, 1.0, 30.0, 0.0, 0.0),
        (2.0, 3.0, 0.0, -60.0, 0.0, 0.0),
    ];
    let mut worst: f64 = 0.0;
    for (delta, epsilon, gamma, xi0, xi_cos, xi_sin) in cases {
        let eq = HillEquation {
            delta,
            epsilon,
            gamma,
            xi0,
            xi_cos,
            xi_sin,
            ..HillEquation::default()
        };
        // Scaled by the largest entry first: det M of the growing cases overflows f64.
        let scaled = |m: [[f64; 2]; 2]| {
            let s = m.iter().flatten().fold(0.0f64, |a, x| a.max(x.abs()));
            s * max_abs_of(&m.map(|r| r.map(|x| x / s)))
        };
        let reference = scaled(taylor_monodromy(&eq, 2048));
        let check = scaled(taylor_monodromy(&eq, 4096));
        assert!(
            ((reference - check) / check).abs() < 1e-11,
            "{eq:?}: reference not converged: {reference:e} vs {check:e}"
        );
        let (fast, class) = stability(&eq);
        let err = ((fast - reference) / reference).abs();
        worst = worst.max(err);
        assert!(
            err < CHART_TOLERANCE,
            "{eq:?}: fast {fast:e} vs reference {reference:e} (rel {err:e})"
        );
        assert_eq!(class, floquet(&eq).class, "{eq:?}");
    }
    println!("worst relative error of the fast path beyond the a-priori budget: {worst:e}");
}

/// Constant coefficients on both paths far beyond the old per-point budget (mean damping up to
/// 2000; it was `unresolved` beyond about 650): the fast path is exact there, and a point
/// beyond what 512-step passes resolve is `unresolved`, never a wrong number.
#[test]
fn strong_constant_damping_beyond_the_a_priori_budget_is_exact_or_unresolved() {
    for &delta in &[0.9, -0.3, 2.0] {
        for &xi0 in &[300.0, 1000.0, 2000.0, -100.0] {
            let disc: f64 = xi0 * xi0 / 4.0 - delta;
            let expected = (TAU * (-xi0 / 2.0 + disc.sqrt())).exp();
            for xi_cos in [0.0, 1e-150, 1e-300] {
                let eq = HillEquation {
                    delta,
                    xi0,
                    xi_cos,
                    ..HillEquation::default()
                };
                let (fast, class) = stability(&eq);
                assert!(
                    ((fast - expected) / expected).abs() < 1e-9,
                    "delta {delta} xi0 {xi0} xi_cos {xi_cos}: {fast:e} vs {expected:e}"
                );
                let want = if expected > 1.0 {
                    Class::UnstableT
                } else {
                    Class::Stable
                };
                assert_eq!(class, want, "delta {delta} xi0 {xi0} xi_cos {xi_cos}");
            }
        }
    }
    let far = HillEquation {
        xi0: 2e4,
        xi_cos: 0.5,
        ..HillEquation::mathieu(1.0, 0.5)
    };
    let (m, class) = stability(&far);
    assert_eq!(class, Class::Unresolved);
    assert!(m.is_nan());
}
