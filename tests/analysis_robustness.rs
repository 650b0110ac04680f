//! Bad input through the analysis layer's public API (floquet, try_floquet, stability, sweep,
//! transition_curves, simulate, steady_amplitude, nonlinear): typed errors, None or finite
//! (or saturated +-inf) numbers; never NaN, never a panic, never a hang.

use sleigh_roll::analysis::chart::{ChartSpec, Layers, sweep};
use sleigh_roll::analysis::floquet::{FloquetError, floquet, stability, try_floquet};
use sleigh_roll::analysis::hill::{Forcing, HillEquation};
use sleigh_roll::analysis::response::{ResponseModel, nonlinear, simulate, steady_amplitude};
use sleigh_roll::analysis::source::{EquationSource, SleighSource};
use sleigh_roll::model::body::{Body, BodyParams};
use sleigh_roll::model::inverse::inverse;
use std::sync::atomic::AtomicBool;

const EXTREMES: [f64; 12] = [
    f64::NAN,
    f64::INFINITY,
    f64::NEG_INFINITY,
    -1e300,
    -1e12,
    -1.0,
    0.0,
    1e-300,
    1e3,
    1e12,
    1e300,
    f64::MAX,
];

fn base() -> HillEquation {
    HillEquation {
        delta: 0.7,
        epsilon: 0.3,
        xi0: 0.1,
        forcing: Forcing {
            c1: 0.1,
            ..Forcing::default()
        },
        ..HillEquation::default()
    }
}

fn vary(k: usize, v: f64) -> HillEquation {
    let mut eq = base();
    *match k {
        0 => &mut eq.delta,
        1 => &mut eq.epsilon,
        2 => &mut eq.gamma,
        3 => &mut eq.xi0,
        4 => &mut eq.xi_cos,
        5 => &mut eq.xi_sin,
        _ => &mut eq.forcing.c1,
    } = v;
    eq
}

#[test]
fn extreme_coefficients_never_give_nan() {
    for k in 0..7 {
        for v in EXTREMES {
            let eq = vary(k, v);
            match try_floquet(&eq) {
                Ok(f) => {
                    let values = [f.max_abs, f.trace, f.det, f.exponents[0].re];
                    assert!(values.iter().all(|x| !x.is_nan()), "{eq:?}: {f:?}");
                    assert!(!f.monodromy.iter().flatten().any(|x| x.is_nan()), "{eq:?}");
                }
                Err(FloquetError::NotFinite(e)) => assert!(!eq.is_finite(), "{e}"),
                Err(FloquetError::OutOfRange { scale }) => assert!(scale > 1e3, "{eq:?}"),
            }
            // The unchecked entry points must not panic (NaN is allowed only where
            // try_floquet reports an error).
            let _ = floquet(&eq);
            let _ = stability(&eq);
            if let Some(a) = steady_amplitude(&eq) {
                assert!(a.is_finite() && a >= 0.0, "{eq:?}: {a}");
            }
            if v.abs() <= 1e3 || !v.is_finite() {
                // (Huge coefficients are bounded work too, but slow in the dev profile.)
                let tr = simulate(&eq, ResponseModel::Forced, 0.1, 0.0, 2, 20);
                assert!(tr.psi.iter().chain(&tr.psi_dot).all(|x| x.is_finite()));
                assert_eq!(tr.tau.len(), tr.psi.len());
            }
        }
    }
    // Non-finite initial conditions: empty trajectories.
    for v in [f64::NAN, f64::INFINITY] {
        assert!(
            simulate(&base(), ResponseModel::Homogeneous, v, 0.0, 2, 20)
                .tau
                .is_empty()
        );
        assert!(
            simulate(&base(), ResponseModel::Forced, 0.0, v, 2, 20)
                .tau
                .is_empty()
        );
    }
}

#[test]
fn degenerate_chart_windows_never_give_nan() {
    let body = Body::new(BodyParams::default()).unwrap();
    let sources = [
        EquationSource::Hill(base()),
        EquationSource::Sleigh(SleighSource { body, xi_bar: None }),
        EquationSource::Sleigh(SleighSource {
            body,
            xi_bar: Some(1e300),
        }),
    ];
    let layers = Layers {
        xi_bar: true,
        forcing: true,
        amplitude: true,
        full: false,
    };
    let windows = [
        ((f64::NAN, 1.0), (0.0, 1.0)),
        ((1.0, -1.0), (-1.0, 1e300)),
        ((-1e300, 1e300), (0.0, f64::INFINITY)),
        ((0.25, 0.25), (0.0, 0.0)),
    ];
    for src in &sources {
        for (delta, epsilon) in windows {
            for (n_delta, n_epsilon) in [(3, 3), (1, 1), (0, 4), (4, 0)] {
                let spec = ChartSpec {
                    delta,
                    epsilon,
                    n_delta,
                    n_epsilon,
                    layers,
                };
                let c = sweep(&spec, src, &AtomicBool::new(false), None).unwrap();
                assert_eq!(c.points.len(), n_delta * n_epsilon);
                for p in &c.points {
                    for x in [p.max_abs, p.xi_bar, p.forcing, p.amplitude]
                        .into_iter()
                        .flatten()
                    {
                        assert!(!x.is_nan(), "{spec:?}: {p:?}");
                    }
                }
            }
        }
    }
}

#[test]
fn nonlinear_rejects_non_finite_initial_roll() {
    let body = Body::new(BodyParams::default()).unwrap();
    let p = inverse(&body, 0.7, 0.02).unwrap();
    for (psi0, psidot0) in [(f64::NAN, 0.0), (0.0, f64::INFINITY), (1e300, 0.0)] {
        match nonlinear(&body, &p, psi0, psidot0, 1, 10) {
            Ok(t) => assert!(t.roll.psi.iter().all(|x| x.is_finite()), "{psi0} {psidot0}"),
            Err(e) => assert!(!e.to_string().is_empty()),
        }
    }
    // Zero periods / samples are clamped to one, not an empty or panicking run.
    let t = nonlinear(&body, &p, 0.01, 0.0, 0, 0).unwrap();
    assert_eq!(t.roll.tau.len(), 2);
}

#[test]
fn transition_curves_stay_within_their_work_budget() {
    use sleigh_roll::analysis::curves::{
        CURVES_MAX_STEPS, transition_curves, transition_curves_within,
    };
    let mathieu = EquationSource::Hill(HillEquation::default());
    // Small curves are complete within the budget, and identical to the unbudgeted call.
    let small = transition_curves_within(&mathieu, 1.0, 11, 3, CURVES_MAX_STEPS);
    assert!(small.complete);
    assert_eq!(small.points, transition_curves(&mathieu, 1.0, 11, 3));
    // Every tongue 0..=3 is there at epsilon = 1 (hi side; lo for n >= 1).
    for n in 0..=3 {
        assert!(
            small.points.iter().any(|p| p.n == n && p.epsilon == 1.0),
            "tongue {n} missing"
        );
    }
    // A budget of a tenth of that work: each tongue is traced from epsilon = 0 up to where its
    // share ran out, the rest is absent, and the result says so.
    let cut = transition_curves_within(&mathieu, 1.0, 11, 3, 2e4);
    assert!(!cut.complete);
    assert!(
        cut.points.len() < small.points.len(),
        "{}",
        cut.points.len()
    );
    assert!(cut.points.iter().all(|p| small.points.contains(p)));
    // What took hours (10000 samples, tongues 0..=50, the reproducer of issue 10) now stops at
    // the budget; the points it has are on the unbudgeted curves' tongues.
    let big = transition_curves_within(&mathieu, 1.0, 10_000, 50, 1e6);
    assert!(!big.complete);
    assert!(big.points.iter().all(|p| p.n <= 50 && p.delta.is_finite()));
}
