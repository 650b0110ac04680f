//! The vector field of `eq:full` on (u, thetadot, psidot, psi) and its analytic Jacobian.

use sleigh_roll::model::body::{AddedMass, Body, BodyParams};
use sleigh_roll::model::full::{self, State};
use sleigh_roll::model::limit_cycle::Gait;
use sleigh_roll::model::sleigh;

/// A small deterministic generator (xorshift) for spread-out test states.
fn rng(seed: u64) -> impl FnMut() -> f64 {
    let mut s = seed;
    move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64
    }
}

fn bodies() -> Vec<Body> {
    let lamb = Body::new(BodyParams::default()).unwrap();
    let none = Body::new(BodyParams {
        added_mass: AddedMass::None,
        c_psi: 0.05,
        ..BodyParams::default()
    })
    .unwrap();
    vec![lamb, none]
}

#[test]
fn field_is_eq_full_of_the_sleigh_module() {
    let mut r = rng(7);
    for body in bodies() {
        let gait = Gait {
            amplitude: 0.3,
            omega: 1.1,
        };
        for _ in 0..50 {
            let y: State = [r() - 0.5, 2.0 * r() - 1.0, 2.0 * r() - 1.0, 2.0 * r() - 1.0];
            let t = 10.0 * r();
            let f = full::field(&body, gait, t, &y);
            let e = sleigh::eta_dot(&body, gait, t, y[3], [y[0], y[1], y[2]]);
            for i in 0..3 {
                assert!(
                    (f[i] - e[i]).abs() <= 1e-12 * (1.0 + e[i].abs()),
                    "{f:?} vs {e:?}"
                );
            }
            assert_eq!(f[3], y[2]);
        }
    }
}

#[test]
fn jacobian_matches_central_differences() {
    let mut r = rng(11);
    let mut worst = 0.0f64;
    for body in bodies() {
        for _ in 0..100 {
            let gait = Gait {
                amplitude: 2.0 * r(),
                omega: 0.2 + 3.0 * r(),
            };
            let y: State = [r() - 0.3, 4.0 * r() - 2.0, 4.0 * r() - 2.0, 3.0 * r() - 1.5];
            let t = 20.0 * r();
            let (f0, j) = full::field_and_jacobian(&body, gait, t, &y);
            assert_eq!(f0, full::field(&body, gait, t, &y));
            let scale = j.iter().flatten().fold(1.0f64, |m, v| m.max(v.abs()));
            for c in 0..4 {
                let h = 1e-5 * (1.0 + y[c].abs());
                let (mut yp, mut ym) = (y, y);
                yp[c] += h;
                ym[c] -= h;
                let (fp, fm) = (
                    full::field(&body, gait, t, &yp),
                    full::field(&body, gait, t, &ym),
                );
                for row in 0..4 {
                    let fd = (fp[row] - fm[row]) / (2.0 * h);
                    let err = (fd - j[row][c]).abs() / scale;
                    worst = worst.max(err);
                    assert!(
                        err < 1e-7,
                        "J[{row}][{c}] = {} vs central difference {fd} at y = {y:?}",
                        j[row][c]
                    );
                }
            }
        }
    }
    eprintln!("worst relative Jacobian error vs central differences: {worst:e}");
}
