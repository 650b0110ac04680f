//! Bad input through the model's public API: NaN, infinities, negative, tiny and huge values
//! give a typed error or finite numbers; never NaN, never a panic, never a hang.

use proptest::prelude::*;
use sleigh_roll::model::body::{Body, BodyParams};
use sleigh_roll::model::inverse::{PhysicalPoint, forward, inverse, inverse_with_xi_bar};
use sleigh_roll::model::limit_cycle::{Gait, LimitCycle};
use sleigh_roll::model::sleigh::{SleighState, simulate, simulate_fixed};

const EXTREMES: [f64; 12] = [
    f64::NAN,
    f64::INFINITY,
    f64::NEG_INFINITY,
    -1.0,
    0.0,
    f64::MIN_POSITIVE,
    1e-300,
    1e-30,
    1e30,
    1e300,
    f64::MAX,
    -f64::MAX,
];

const FIELDS: [&str; 10] = [
    "density",
    "water_density",
    "semi_major",
    "semi_minor",
    "b",
    "h",
    "c_u",
    "c_theta",
    "c_psi",
    "gravity",
];

fn with_field(field: &str, v: f64) -> BodyParams {
    let mut p = BodyParams::default();
    *match field {
        "density" => &mut p.density,
        "water_density" => &mut p.water_density,
        "semi_major" => &mut p.semi_major,
        "semi_minor" => &mut p.semi_minor,
        "b" => &mut p.b,
        "h" => &mut p.h,
        "c_u" => &mut p.c_u,
        "c_theta" => &mut p.c_theta,
        "c_psi" => &mut p.c_psi,
        _ => &mut p.gravity,
    } = v;
    p
}

fn body_is_finite(b: &Body) -> bool {
    [
        b.volume, b.mass, b.i_x, b.i_y, b.i_z, b.m11, b.m22, b.m44, b.m55, b.sigma1, b.sigma2,
        b.sigma3, b.sigma4, b.xi1, b.xi2,
    ]
    .iter()
    .all(|x| x.is_finite())
}

fn point_is_finite(p: &PhysicalPoint) -> bool {
    let lc = p.limit_cycle;
    p.roll.is_finite()
        && [
            p.gait.amplitude,
            p.gait.omega,
            p.c_psi,
            lc.u_c,
            lc.alpha_s,
            lc.alpha_c,
            lc.beta_s,
            lc.beta_c,
        ]
        .iter()
        .all(|x| x.is_finite())
}

#[test]
fn extreme_body_parameters_are_typed_errors_or_finite() {
    let mut rejected = 0;
    for field in FIELDS {
        for v in EXTREMES {
            let body = match Body::new(with_field(field, v)) {
                Ok(b) => b,
                Err(e) => {
                    // The message names a field.
                    assert!(e.to_string().starts_with("body."), "{field}={v}: {e}");
                    rejected += 1;
                    continue;
                }
            };
            assert!(body_is_finite(&body), "{field}={v}: {body:?}");
            let gait = Gait {
                amplitude: 0.103,
                omega: 0.77,
            };
            if let Ok(p) = forward(&body, gait) {
                assert!(point_is_finite(&p), "{field}={v}: forward {p:?}");
            }
            for (d, e) in [(0.7, 0.02), (1.0, 1.0), (-0.5, 0.5)] {
                if let Ok(p) = inverse(&body, d, e) {
                    assert!(point_is_finite(&p), "{field}={v}: inverse {p:?}");
                }
                if let Ok(p) = inverse_with_xi_bar(&body, d, e, 0.1) {
                    assert!(
                        point_is_finite(&p),
                        "{field}={v}: inverse_with_xi_bar {p:?}"
                    );
                }
            }
        }
    }
    // NaN, inf, -inf and the negative ones are rejected for every field (10 x 5 at least).
    assert!(rejected >= 50, "{rejected}");
}

#[test]
fn extreme_gaits_and_points_are_typed_errors_or_finite() {
    let body = Body::new(BodyParams::default()).unwrap();
    for a in EXTREMES {
        for w in EXTREMES {
            let g = Gait {
                amplitude: a,
                omega: w,
            };
            if let Ok(lc) = LimitCycle::solve(&body, g) {
                let v = [lc.u_c, lc.alpha_s, lc.alpha_c, lc.beta_s, lc.beta_c];
                assert!(v.iter().all(|x| x.is_finite()), "A={a} Omega={w}: {lc:?}");
            }
            if let Ok(p) = forward(&body, g) {
                assert!(point_is_finite(&p), "A={a} Omega={w}: {p:?}");
            }
            // (a, w) as (delta, epsilon), and as a target xi_bar.
            if let Ok(p) = inverse(&body, a, w) {
                assert!(point_is_finite(&p), "delta={a} eps={w}: {p:?}");
            }
            for xb in [0.0, a, w] {
                match inverse_with_xi_bar(&body, 0.7, 0.1, xb) {
                    Ok(p) => assert!(point_is_finite(&p), "xi_bar={xb}: {p:?}"),
                    Err(e) => assert!(e.to_string().contains("unreachable"), "{e}"),
                }
            }
        }
    }
}

#[test]
fn simulations_reject_non_finite_input_and_blow_up() {
    let body = Body::new(BodyParams::default()).unwrap();
    let gait = Gait {
        amplitude: 0.103,
        omega: 0.77,
    };
    for v in [f64::NAN, f64::INFINITY, 1e300] {
        let x0 = SleighState {
            psi_dot: v,
            ..SleighState::default()
        };
        // 1e300 is finite but the rates overflow at once: an error, not NaN samples.
        match simulate(&body, gait, x0, 1.0, &[0.5, 1.0]) {
            Ok(xs) => panic!("{v}: {xs:?}"),
            Err(e) => assert!(!e.to_string().is_empty()),
        }
        assert!(simulate_fixed(&body, gait, x0, 0.01, 100).is_err(), "{v}");
        let g = Gait {
            amplitude: v,
            omega: 0.77,
        };
        if let Ok(xs) = simulate(&body, g, SleighState::default(), 1.0, &[1.0]) {
            let s = xs[0];
            assert!(
                [s.u, s.theta_dot, s.psi, s.psi_dot]
                    .iter()
                    .all(|x| x.is_finite())
            );
        }
    }
    assert!(simulate(&body, gait, SleighState::default(), f64::NAN, &[]).is_err());
    assert!(simulate_fixed(&body, gait, SleighState::default(), -0.1, 10).is_err());
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]
    /// Random magnitudes over 600 decades and both signs.
    #[test]
    fn random_magnitudes_never_give_nan(
        la in -300.0f64..300.0, lw in -300.0f64..300.0, sa in any::<bool>(), sw in any::<bool>(),
        lx in -300.0f64..300.0,
    ) {
        let body = Body::new(BodyParams::default()).unwrap();
        let (a, w) = (
            if sa { -1.0 } else { 1.0 } * 10f64.powf(la),
            if sw { -1.0 } else { 1.0 } * 10f64.powf(lw),
        );
        if let Ok(p) = forward(&body, Gait { amplitude: a, omega: w }) {
            prop_assert!(point_is_finite(&p), "A={a} Omega={w}: {p:?}");
        }
        if let Ok(p) = inverse(&body, a, w) {
            prop_assert!(point_is_finite(&p), "delta={a} eps={w}: {p:?}");
        }
        if let Ok(p) = inverse_with_xi_bar(&body, a, w.abs(), 10f64.powf(lx)) {
            prop_assert!(point_is_finite(&p), "delta={a} eps={w}: {p:?}");
        }
    }
}
