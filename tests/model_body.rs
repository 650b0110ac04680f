//! Body: geometry, inertia and Lamb's added-mass coefficients against published values.

use sleigh_roll::model::body::{AddedMass, Body, BodyParams, lamb_coefficients};

/// Lamb, "The inertia-coefficients of an ellipsoid moving in fluid" (1918) / Hydrodynamics, table of k1, k2, k' for prolate spheroids
/// (a/b = ratio of semi-axes), printed to three decimals.
/// Lamb chose the eccentricities, so the ratios are not round (R&M 623, 1918). The a/c = 2.00
/// row's k2 = 0.702 is 2e-3 below the formula (0.7042); the rest agree to 2e-3 (Lamb rounded u, not k).
const LAMB_TABLE: [(f64, f64, f64, f64); 10] = [
    (1.50, 0.305, 0.621, 0.094),
    (2.00, 0.209, 0.702, 0.240),
    (2.51, 0.156, 0.763, 0.367),
    (2.99, 0.122, 0.803, 0.465),
    (3.99, 0.082, 0.860, 0.608),
    (4.99, 0.059, 0.895, 0.701),
    (6.01, 0.045, 0.918, 0.764),
    (6.97, 0.036, 0.933, 0.805),
    (8.01, 0.029, 0.945, 0.840),
    (9.97, 0.021, 0.960, 0.883),
];

#[test]
fn lamb_coefficients_match_lambs_table() {
    for &(ratio, k1, k2, kr) in &LAMB_TABLE {
        let k = lamb_coefficients(ratio, 1.0);
        assert!(
            (k.k1 - k1).abs() < 2.5e-3,
            "a/c={ratio}: k1 {} vs {k1}",
            k.k1
        );
        assert!(
            (k.k2 - k2).abs() < 2.5e-3,
            "a/c={ratio}: k2 {} vs {k2}",
            k.k2
        );
        assert!(
            (k.k_rot - kr).abs() < 2.5e-3,
            "a/c={ratio}: k' {} vs {kr}",
            k.k_rot
        );
    }
}

#[test]
fn lamb_sphere_limit_is_continuous() {
    // a -> c: k1 = k2 = 1/2, k' = 0; the series branch and the closed form join smoothly.
    let s = lamb_coefficients(1.0, 1.0);
    assert!((s.k1 - 0.5).abs() < 1e-15 && (s.k2 - 0.5).abs() < 1e-15 && s.k_rot == 0.0);
    for ratio in [1.0 + 1e-8, 1.0005, 1.00125, 1.0013, 1.01, 1.1] {
        let k = lamb_coefficients(ratio, 1.0);
        // alpha0 + 2 beta0 = 2  <=>  k1/(1+k1) + 2 k2/(1+k2) = 2 * (2/3)... check the identity form:
        let alpha0 = 2.0 * k.k1 / (1.0 + k.k1);
        let beta0 = 2.0 * k.k2 / (1.0 + k.k2);
        assert!((alpha0 + 2.0 * beta0 - 2.0).abs() < 1e-13, "ratio {ratio}");
        assert!(k.k1 < 0.5 && k.k2 > 0.5 && k.k_rot >= 0.0, "ratio {ratio}");
    }
    // Continuity across the series switch (e = 0.05 <=> a/c = 1/sqrt(1-0.0025)).
    let r = 1.0 / (1.0f64 - 0.0025).sqrt();
    let lo = lamb_coefficients(r * (1.0 - 1e-13), 1.0);
    let hi = lamb_coefficients(r * (1.0 + 1e-13), 1.0);
    assert!((lo.k1 - hi.k1).abs() < 1e-10);
    assert!((lo.k_rot - hi.k_rot).abs() < 1e-10);
}

#[test]
fn default_body_derived_quantities() {
    let body = Body::new(BodyParams::default()).unwrap();
    let (a, c) = (0.125_f64, 0.05_f64);
    let v = 4.0 / 3.0 * std::f64::consts::PI * a * c * c;
    assert!((body.volume - v).abs() < 1e-18);
    assert!((body.mass - 990.0 * v).abs() < 1e-13);
    assert!((body.i_x - 0.4 * body.mass * c * c).abs() < 1e-16);
    assert!((body.i_z - body.mass * (a * a + c * c) / 5.0).abs() < 1e-16);
    assert_eq!(body.i_y, body.i_z);
    // a/c = 2.5 -> Lamb's table row.
    assert!((body.m11 / (1000.0 * v) - 0.156).abs() < 1.5e-3);
    assert!((body.m22 / (1000.0 * v) - 0.763).abs() < 1.5e-3);
    assert_eq!(body.m44, 0.0);
    // Slender body: m11 < m22 so xi_2 < 0 (paper after eq:avg_damping).
    assert!(body.xi2 < 0.0);
    assert!(body.net_mass() < 0.0);
    // sigma_1 is the determinant of the (theta, psi) block of the mass matrix at psi = 0.
    let mm2 = body.mass + body.m22;
    let (b, h) = (0.125, 0.05);
    let det = body.sigma4 * (body.i_x + body.m44 + mm2 * h * h) - (mm2 * b * h).powi(2);
    assert!((det - body.sigma1).abs() < 1e-12 * body.sigma1);
    assert!((body.xi1 - body.sigma4 / (2.0 * body.sigma1)).abs() < 1e-12 * body.xi1);
}

#[test]
fn no_added_mass_and_explicit_values() {
    let none = Body::new(BodyParams {
        added_mass: AddedMass::None,
        ..BodyParams::default()
    })
    .unwrap();
    assert_eq!(
        (none.m11, none.m22, none.m44, none.m55),
        (0.0, 0.0, 0.0, 0.0)
    );
    assert_eq!(none.xi2, 0.0);
    let ex = Body::new(BodyParams {
        added_mass: AddedMass::Explicit {
            m11: 0.1,
            m22: 0.2,
            m44: 0.003,
            m55: 0.004,
        },
        ..BodyParams::default()
    })
    .unwrap();
    assert_eq!((ex.m11, ex.m22, ex.m44, ex.m55), (0.1, 0.2, 0.003, 0.004));
    let w = ex.with_c_psi(-0.5);
    assert_eq!(w.params.c_psi, -0.5);
    assert_eq!(w.sigma1, ex.sigma1);
}

#[test]
fn body_new_rejects_invalid() {
    let e = Body::new(BodyParams {
        b: 0.0,
        ..BodyParams::default()
    })
    .unwrap_err();
    assert_eq!(e.to_string(), "body.b must be > 0 (got 0)");
    let e = Body::new(BodyParams {
        c_psi: -0.01,
        ..BodyParams::default()
    })
    .unwrap_err();
    assert_eq!(e.to_string(), "body.c_psi must be >= 0 (got -0.01)");
}
