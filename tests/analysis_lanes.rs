//! The chart's multipoint kernel (analysis::lanes): bit for bit the one-point fast path, and as
//! accurate as the precise Floquet path on grids with large epsilon, strong and periodic
//! damping.

use sleigh_roll::analysis::chart::{self, ChartSpec, Layers};
use sleigh_roll::analysis::floquet::{self, ChartStability, Class};
use sleigh_roll::analysis::hill::HillEquation;
use sleigh_roll::analysis::integrate::{self, CHART_MAX_STEPS, Coefficients};
use sleigh_roll::analysis::lanes;
use sleigh_roll::analysis::source::{EquationSource, SleighSource};
use sleigh_roll::model::body::{Body, BodyParams};
use std::sync::atomic::AtomicBool;

#[path = "support/hill_grid.rs"]
mod hill_grid;
use hill_grid::grid;

/// Damping cases: undamped, mean, periodic (with phase), strong, negative, tiny, large.
fn cases() -> Vec<Vec<HillEquation>> {
    let h = HillEquation::default();
    let with = |xi0: f64, xi_cos: f64, xi_sin: f64, gamma: f64| HillEquation {
        xi0,
        xi_cos,
        xi_sin,
        gamma,
        ..h
    };
    vec![
        grid(h, (-0.25, 2.5), (0.0, 1.0), 23, 11),
        grid(with(0.1, 0.0, 0.0, 0.7), (-1.0, 6.5), (0.0, 2.0), 19, 9),
        grid(
            with(0.05, 0.1, -0.05, 0.4),
            (-0.25, 2.5),
            (0.0, 2.5),
            21,
            10,
        ),
        grid(with(0.8, 0.6, 0.3, 2.0), (-3.0, 8.0), (0.0, 6.0), 17, 9),
        grid(with(-0.3, 0.0, 0.0, 0.0), (-2.0, 10.0), (0.0, 20.0), 17, 9),
        grid(with(-0.2, 0.15, 0.1, 1.0), (-2.0, 10.0), (0.0, 20.0), 17, 9),
        // Strong damping: beyond the a-priori count (the doubling passes).
        grid(with(40.0, 5.0, 0.0, 0.0), (-5.0, 500.0), (0.0, 50.0), 9, 5),
        grid(with(300.0, 0.0, 0.0, 0.3), (-5.0, 500.0), (0.0, 50.0), 9, 5),
        // Tiny coefficients (flushed below 1e-200) and large epsilon.
        grid(
            with(1e-250, 1e-220, 0.0, 0.0),
            (0.2, 0.3),
            (0.0, 1e-210),
            7,
            3,
        ),
        grid(with(0.0, 0.0, 0.0, 0.0), (-50.0, 300.0), (0.0, 400.0), 9, 5),
    ]
}

#[test]
fn batch_equals_the_one_point_path_bit_for_bit() {
    let mut compared = 0;
    for eqs in cases() {
        let cs: Vec<Coefficients> = eqs.iter().map(Coefficients::of).collect();
        // Batches of awkward lengths (spare lanes, groups of different step counts).
        for len in [1, 3, 5, 64] {
            for chunk in cs.chunks(len) {
                let mut out = vec![None; chunk.len()];
                lanes::spectrum_batch(chunk, &mut out);
                for (c, got) in chunk.iter().zip(&out) {
                    let want = integrate::spectrum_within(c, CHART_MAX_STEPS);
                    let bits = |m: &Option<integrate::ScaledMonodromy>| {
                        m.map(|m| (m.p.map(f64::to_bits), m.log_scale.to_bits()))
                    };
                    assert_eq!(bits(got), bits(&want), "at {c:?}");
                    compared += 1;
                }
            }
        }
        let mut verdicts = vec![
            ChartStability {
                max_abs: 0.0,
                class: Class::Stable,
                multipliers: None,
            };
            eqs.len()
        ];
        floquet::chart_stability_batch(&eqs, &mut verdicts);
        for (eq, v) in eqs.iter().zip(&verdicts) {
            let want = floquet::chart_stability(eq);
            assert_eq!(v.class, want.class, "at {eq:?}");
            assert_eq!(v.max_abs.to_bits(), want.max_abs.to_bits(), "at {eq:?}");
        }
    }
    assert!(compared > 4 * 1200, "{compared}");
}

#[test]
fn batch_agrees_with_the_precise_floquet_path() {
    // Relative error of max |lambda| against floquet::floquet (PRECISE_DENSITY and its own
    // refinement: 5 times the steps of the chart's first pass, a different discretisation).
    let mut worst = 0.0f64;
    let mut n = 0;
    for (case, eqs) in cases().into_iter().enumerate() {
        let mut verdicts = vec![
            ChartStability {
                max_abs: 0.0,
                class: Class::Stable,
                multipliers: None,
            };
            eqs.len()
        ];
        floquet::chart_stability_batch(&eqs, &mut verdicts);
        let mut case_worst = (0.0f64, None);
        for (eq, v) in eqs.iter().zip(&verdicts) {
            let r = floquet::floquet(eq);
            if v.class == Class::Unresolved || !r.max_abs.is_finite() || r.max_abs == 0.0 {
                continue;
            }
            let rel = ((v.max_abs - r.max_abs) / r.max_abs).abs();
            worst = worst.max(rel);
            if rel > case_worst.0 {
                case_worst = (rel, Some((eq.delta, eq.epsilon, v.max_abs)));
            }
            n += 1;
            // Classes agree except within the accuracy of |lambda| = 1.
            if (r.max_abs - 1.0).abs() > 1e-8 {
                assert_eq!(
                    v.class, r.class,
                    "at {eq:?}: {} vs {}",
                    v.max_abs, r.max_abs
                );
            }
        }
        eprintln!(
            "case {case}: worst relative error {:.2e} at {:?}",
            case_worst.0, case_worst.1
        );
        // The strong-damping cases 6 and 7 take the doubling passes, whose error estimate is
        // the difference of two passes (measured 3.0e-10 at xi0 = 40, delta = 437).
        let limit = if (6..=7).contains(&case) { 1e-9 } else { 1e-10 };
        assert!(case_worst.0 < limit, "case {case}: {case_worst:?}");
    }
    assert!(n > 1200, "{n} points compared");
    assert!(worst < 1e-9, "worst relative error {worst:e}");
}

#[test]
fn sweep_equals_point_by_point_evaluation() {
    let body = Body::new(BodyParams::default()).unwrap();
    let sources = [
        // Undamped and mean damping only: Hill's determinant.
        EquationSource::Hill(HillEquation::default()),
        EquationSource::Hill(HillEquation {
            xi0: 0.3,
            gamma: 1.1,
            ..HillEquation::default()
        }),
        EquationSource::Hill(HillEquation {
            xi0: 0.05,
            xi_cos: 0.1,
            xi_sin: -0.05,
            gamma: 0.4,
            ..HillEquation::default()
        }),
        EquationSource::Sleigh(SleighSource { body, xi_bar: None }),
        EquationSource::Sleigh(SleighSource {
            body,
            xi_bar: Some(0.0),
        }),
    ];
    let spec = ChartSpec {
        delta: (-0.25, 2.5),
        epsilon: (0.0, 1.0),
        n_delta: 37,
        n_epsilon: 11,
        layers: Layers {
            xi_bar: true,
            forcing: true,
            amplitude: true,
            full: false,
        },
    };
    let cancel = AtomicBool::new(false);
    for source in &sources {
        let c = chart::sweep(&spec, source, &cancel, None).unwrap();
        assert_eq!(c.points.len(), spec.len());
        for j in 0..spec.n_epsilon {
            for i in 0..spec.n_delta {
                let want =
                    chart::evaluate(source, spec.delta_at(i), spec.epsilon_at(j), spec.layers);
                assert_eq!(*c.point(i, j), want);
            }
        }
        assert!(c.points.iter().any(|p| p.class.is_unstable()));
        assert!(
            c.points
                .iter()
                .any(|p| p.class == Class::Stable || p.class == Class::Bounded)
        );
    }
}
