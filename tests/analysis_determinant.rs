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
