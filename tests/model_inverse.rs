//! Inverse map (delta, epsilon [, xi_bar]) -> (A, Omega [, C_psi]): round trip, reachable
//! region, typed failures, never NaN.

use proptest::prelude::*;
use sleigh_roll::model::body::{AddedMass, Body, BodyParams};
use sleigh_roll::model::inverse::{InverseError, forward, inverse, inverse_with_xi_bar};
use sleigh_roll::model::limit_cycle::Gait;

fn body(added_mass: AddedMass) -> Body {
    Body::new(BodyParams {
        added_mass,
        ..BodyParams::default()
    })
    .unwrap()
}

fn round_trip(b: &Body, gait: Gait) -> (f64, f64) {
    let p = forward(b, gait).unwrap();
    let q = inverse(b, p.roll.delta, p.roll.epsilon)
        .unwrap_or_else(|e| panic!("{gait:?} -> ({}, {}): {e}", p.roll.delta, p.roll.epsilon));
    (
        (q.gait.amplitude - gait.amplitude).abs() / gait.amplitude,
        (q.gait.omega - gait.omega).abs() / gait.omega,
    )
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]
    #[test]
    fn round_trip_lamb(log_a in -3.0f64..1.5, log_w in -1.3f64..1.3) {
        let g = Gait { amplitude: 10f64.powf(log_a), omega: 10f64.powf(log_w) };
        let (ea, ew) = round_trip(&body(AddedMass::Lamb), g);
        prop_assert!(ea < 1e-9 && ew < 1e-9, "{g:?}: rel err A {ea:e}, Omega {ew:e}");
    }

    #[test]
    fn round_trip_none(log_a in -3.0f64..1.5, log_w in -1.3f64..1.3) {
        let g = Gait { amplitude: 10f64.powf(log_a), omega: 10f64.powf(log_w) };
        let (ea, ew) = round_trip(&body(AddedMass::None), g);
        prop_assert!(ea < 1e-9 && ew < 1e-9, "{g:?}: rel err A {ea:e}, Omega {ew:e}");
    }

    /// Anywhere in a wide window: either a finite point reproducing (delta, epsilon), or a
    /// typed Unreachable.
    #[test]
    fn never_nan(delta in -3.0f64..6.0, epsilon in 0.0f64..3.0) {
        for am in [AddedMass::Lamb, AddedMass::None] {
            match inverse(&body(am), delta, epsilon) {
                Ok(p) => {
                    prop_assert!(p.gait.amplitude.is_finite() && p.gait.omega > 0.0);
                    prop_assert!(p.roll.is_finite());
                    let s = delta.abs() + epsilon;
                    prop_assert!((p.roll.delta - delta).abs() < 1e-9 * s);
                    prop_assert!((p.roll.epsilon - epsilon).abs() < 1e-9 * s);
                }
                Err(e @ InverseError::Unreachable { .. }) => prop_assert!(e.to_string().contains("unreachable")),
                Err(e) => prop_assert!(false, "unexpected error {e}"),
            }
        }
    }
}

#[test]
fn paper_point_and_edge_of_reachable_region() {
    let b = body(AddedMass::Lamb);
    // The paper's (delta, epsilon) = (0.7, 0.02) is reachable.
    let p = inverse(&b, 0.7, 0.02).unwrap();
    assert!(p.gait.amplitude > 0.0 && p.gait.omega > 0.0);
    // Beyond the edge delta <= -R_inf epsilon: unreachable, with a message.
    let e = inverse(&b, -5.0, 0.01).unwrap_err();
    assert!(e.to_string().contains("unreachable"), "{e}");
    // Approaching the edge along fixed epsilon, A grows without bound.
    let eps = 0.5;
    let mut lo = -5.0;
    let mut hi = 0.7;
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if inverse(&b, mid, eps).is_ok() {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    let a_near = inverse(&b, hi + 1e-6, eps).unwrap().gait.amplitude;
    let a_far = inverse(&b, hi + 0.5, eps).unwrap().gait.amplitude;
    assert!(a_near > 30.0 * a_far, "A near edge {a_near}, far {a_far}");
    // epsilon = 0 with delta > 0: no torque.
    let z = inverse(&b, 0.5, 0.0).unwrap();
    assert_eq!(z.gait.amplitude, 0.0);
    assert!((z.roll.delta - 0.5).abs() < 1e-12);
    // Negative epsilon, NaN: typed.
    assert!(matches!(
        inverse(&b, 0.5, -0.1),
        Err(InverseError::Unreachable { .. })
    ));
    assert!(matches!(
        inverse(&b, f64::NAN, 0.1),
        Err(InverseError::Unreachable { .. })
    ));
}

#[test]
fn xi_bar_target_solves_c_psi() {
    let b = body(AddedMass::Lamb);
    for &(d, e, xb) in &[
        (0.7, 0.02, 0.2),
        (1.0, 0.4, 0.0),
        (0.25, 0.1, -0.05),
        (2.0, 1.0, 0.2),
    ] {
        let p = inverse_with_xi_bar(&b, d, e, xb).unwrap();
        assert!((p.roll.xi_bar() - xb).abs() < 1e-12);
        // Recompute from scratch with the solved C_psi: same xi_bar, same delta/epsilon.
        let q = forward(&b.with_c_psi(p.c_psi), p.gait).unwrap();
        assert!(
            (q.roll.xi_bar() - xb).abs() < 1e-9,
            "{} vs {xb}",
            q.roll.xi_bar()
        );
        assert!((q.roll.delta - d).abs() < 1e-9 * (d.abs() + e));
        assert!((q.c_psi - p.c_psi).abs() == 0.0);
    }
    // xi_bar = 0 at large u_c needs positive C_psi (xi_2 < 0); a negative target may need
    // negative C_psi, which is reported, not rejected.
    let p = inverse_with_xi_bar(&b, 0.7, 0.02, -5.0).unwrap();
    assert!(p.c_psi < 0.0);
}

#[test]
fn general_bodies_use_the_bounded_scan() {
    // Heavier than water (D0 < 0): H(y) is no longer monotone; the scan must still find a
    // root reproducing (delta, epsilon), with A no larger than the one that produced it.
    for (density, am) in [
        (1100.0, AddedMass::None),
        (1100.0, AddedMass::Lamb),
        (
            990.0,
            AddedMass::Explicit {
                m11: 2.0,
                m22: 0.1,
                m44: 0.0,
                m55: 0.0,
            },
        ),
    ] {
        let b = Body::new(BodyParams {
            density,
            added_mass: am,
            ..BodyParams::default()
        })
        .unwrap();
        for i in 0..25 {
            for j in 0..25 {
                let g = Gait {
                    amplitude: 10f64.powf(-3.0 + 4.5 * i as f64 / 24.0),
                    omega: 10f64.powf(-1.3 + 2.6 * j as f64 / 24.0),
                };
                let p = forward(&b, g).unwrap();
                let (d, e) = (p.roll.delta, p.roll.epsilon);
                let q =
                    inverse(&b, d, e).unwrap_or_else(|err| panic!("{density} {am:?} {g:?}: {err}"));
                let s = d.abs() + e;
                assert!((q.roll.delta - d).abs() < 1e-9 * s);
                assert!((q.roll.epsilon - e).abs() < 1e-9 * s);
                assert!(q.gait.amplitude <= g.amplitude * (1.0 + 1e-9));
            }
        }
    }
}

/// The inverse map against the forward map (an independent computation: the limit cycle and
/// the closed forms `eq:delta`, `eq:epsilon` from the solved gait): forward(inverse(delta,
/// epsilon)) gives back delta and epsilon to 1e-13 relative to |delta| + epsilon, over a grid
/// of the charts' window and beyond, along delta = 1/4, with epsilon = 0, and approaching the
/// edge delta = -R_inf epsilon of the reachable region (where the edge's own rounding,
/// |delta| / (delta + R_inf epsilon) times 1e-16, is allowed on top).
#[test]
fn forward_of_inverse_reproduces_delta_and_epsilon() {
    for am in [AddedMass::Lamb, AddedMass::None] {
        let b = body(am);
        // R_inf from the edge itself: the last reachable delta at epsilon = 1 (bisection).
        let (mut lo, mut hi) = (-10.0, 0.5);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if inverse(&b, mid, 1.0).is_ok() {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        let r_inf = -hi;
        let mut points = vec![];
        for i in 0..=60 {
            for j in 0..=30 {
                points.push((-0.5 + 4.0 * i as f64 / 60.0, 2.5 * j as f64 / 30.0));
            }
        }
        for &epsilon in &[1e-9, 1e-3, 0.02, 0.3, 1.0, 2.5] {
            points.push((0.25, epsilon));
            for &off in &[1e-6, 1e-4, 1e-2, 0.1, 0.5] {
                points.push((-r_inf * epsilon * (1.0 - off), epsilon));
            }
        }
        for &delta in &[1e-6, 0.25, 0.7, 3.0] {
            points.push((delta, 0.0));
        }
        let (mut checked, mut worst) = (0, 0.0f64);
        for (delta, epsilon) in points {
            let Ok(p) = inverse(&b, delta, epsilon) else {
                // Only beyond (or within rounding of) the edge.
                assert!(
                    delta <= -r_inf * epsilon * (1.0 - 1e-5),
                    "({delta}, {epsilon}) refused"
                );
                continue;
            };
            let q = forward(&b, p.gait).unwrap();
            let scale = delta.abs() + epsilon;
            let edge = (delta + r_inf * epsilon).max(1e-300);
            let tol = 1e-13 + 1e-16 * (delta.abs() / edge);
            let err = (q.roll.delta - delta)
                .abs()
                .max((q.roll.epsilon - epsilon).abs())
                / scale;
            assert!(
                err <= tol,
                "{am:?} ({delta}, {epsilon}): forward gives ({}, {}), error {err:e}",
                q.roll.delta,
                q.roll.epsilon
            );
            worst = worst.max(err);
            checked += 1;
        }
        assert!(checked > 1800, "{am:?}: {checked} points");
        eprintln!("{am:?}: {checked} points, worst {worst:e}");
    }
}
