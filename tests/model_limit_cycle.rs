//! Harmonic balance: residuals of eq:parameter_eqn a-e, uniqueness of the cubic root,
//! small-amplitude limit.

use sleigh_roll::model::body::{AddedMass, Body, BodyParams};
use sleigh_roll::model::limit_cycle::{Gait, HbCubic, LimitCycle};

fn bodies() -> Vec<Body> {
    let lamb = Body::new(BodyParams::default()).unwrap();
    let none = Body::new(BodyParams {
        added_mass: AddedMass::None,
        ..BodyParams::default()
    })
    .unwrap();
    let odd = Body::new(BodyParams {
        semi_major: 0.3,
        semi_minor: 0.04,
        b: 0.05,
        c_u: 0.05,
        c_theta: 0.01,
        ..BodyParams::default()
    })
    .unwrap();
    vec![lamb, none, odd]
}

fn gaits() -> Vec<Gait> {
    let mut v = vec![];
    for &amplitude in &[1e-4, 0.01, 0.103, 0.5, 3.0, 50.0] {
        for &omega in &[0.05, 0.3, 0.77, 2.0, 8.0, 40.0] {
            v.push(Gait { amplitude, omega });
        }
    }
    v
}

#[test]
fn residuals_of_parameter_eqn_vanish() {
    let mut worst = 0.0f64;
    for body in bodies() {
        for gait in gaits() {
            let lc = LimitCycle::solve(&body, gait).unwrap();
            let r = lc.residuals(&body, gait);
            // Scale: the largest single term of each equation.
            let cu = body.params.c_u;
            let force = (body.m_transverse() * body.params.b * lc.b2()).max(cu * lc.u_c.abs());
            let torque = gait.amplitude;
            for (i, ri) in r.iter().enumerate() {
                let scale = if i < 3 { force } else { torque };
                let rel = ri.abs() / scale;
                worst = worst.max(rel);
                assert!(rel < 1e-13, "eq {i} residual {rel:e} at {gait:?}");
            }
        }
    }
    eprintln!("worst relative residual of eq:parameter_eqn: {worst:e}");
}

#[test]
fn cubic_root_is_unique_non_negative() {
    // g'(s) > 0 on s >= 0 (no positive critical point), checked from the cubic's coefficients
    // over a wide sweep of bodies and frequencies, including extreme damping ratios.
    for body in bodies() {
        for &(cu, ct) in &[
            (0.5, 0.3),
            (1e-3, 5.0),
            (5.0, 1e-3),
            (0.01, 0.0),
            (2.0, 2.0),
        ] {
            let b = Body::new(BodyParams {
                c_u: cu,
                c_theta: ct,
                ..body.params
            })
            .unwrap();
            for i in 0..200 {
                let omega = 1e-3 * 1.08f64.powi(i);
                let c = HbCubic::new(&b, omega);
                // Quadratic g'(s) = 3 c3 s^2 + 2 c2 s + c1.
                let disc = 4.0 * c.c2 * c.c2 - 12.0 * c.c3 * c.c1;
                let both_roots_negative = c.c2 > 0.0; // sum of roots = -2 c2 / (3 c3) < 0
                assert!(
                    disc < 0.0 || both_roots_negative,
                    "g' has a positive root at omega {omega}: c = {c:?}"
                );
                // And the q <= p/4 bound the proof relies on.
                assert!(c.q <= 0.25 * c.p * (1.0 + 1e-12));
            }
        }
    }
}

#[test]
fn small_amplitude_is_the_linear_yaw_response() {
    // A -> 0: sigma_4 thetaddot + C_theta thetadot = A sin(Omega t), u_c = O(A^2).
    let body = &bodies()[0];
    let (a, om) = (1e-6, 0.77);
    let lc = LimitCycle::solve(
        body,
        Gait {
            amplitude: a,
            omega: om,
        },
    )
    .unwrap();
    let (ct, s4) = (body.params.c_theta, body.sigma4);
    let d = ct * ct + om * om * s4 * s4;
    assert!((lc.beta_s - a * ct / d).abs() < 1e-9 * (a * ct / d));
    assert!((lc.beta_c + a * om * s4 / d).abs() < 1e-9 * (a * om * s4 / d));
    assert!(lc.u_c > 0.0 && lc.u_c < 1e-9);
    let zero = LimitCycle::solve(
        body,
        Gait {
            amplitude: 0.0,
            omega: om,
        },
    )
    .unwrap();
    assert_eq!(zero, LimitCycle::default());
}

#[test]
fn from_b2_inverts_solve() {
    for body in bodies() {
        for gait in gaits() {
            let lc = LimitCycle::solve(&body, gait).unwrap();
            let (a, lc2) = LimitCycle::from_b2(&body, gait.omega, lc.b2());
            assert!((a - gait.amplitude).abs() < 1e-12 * gait.amplitude);
            assert!((lc2.beta_c - lc.beta_c).abs() < 1e-12 * lc.b2().sqrt());
            assert!((lc2.alpha_s - lc.alpha_s).abs() < 1e-12 * lc.u_c);
        }
    }
}

#[test]
fn invalid_gaits_are_typed_errors() {
    let body = &bodies()[0];
    for (a, w) in [
        (-1.0, 0.77),
        (0.1, 0.0),
        (0.1, -2.0),
        (f64::NAN, 1.0),
        (0.1, f64::INFINITY),
    ] {
        let e = LimitCycle::solve(
            body,
            Gait {
                amplitude: a,
                omega: w,
            },
        )
        .unwrap_err();
        assert!(e.to_string().contains("gait."), "{e}");
    }
    let no_cu = Body::new(BodyParams {
        c_u: 0.0,
        ..BodyParams::default()
    })
    .unwrap();
    assert!(
        LimitCycle::solve(
            &no_cu,
            Gait {
                amplitude: 0.1,
                omega: 1.0
            }
        )
        .is_err()
    );
}
