//! Closed-form roll coefficients (eq:delta, eq:epsilon, eq:damping, eq:nonhom with ERRATA 2-6)
//! against an independent numerical linearisation of eq:full, pointwise in tau.

use sleigh_roll::model::body::{AddedMass, Body, BodyParams};
use sleigh_roll::model::limit_cycle::{Gait, LimitCycle};
use sleigh_roll::model::roll::{RollCoefficients, linearise_numerically};

fn body(added_mass: AddedMass) -> Body {
    Body::new(BodyParams {
        added_mass,
        ..BodyParams::default()
    })
    .unwrap()
}

fn gaits() -> Vec<Gait> {
    let mut v = vec![];
    for &amplitude in &[0.005, 0.05, 0.103, 0.4, 2.0] {
        for &omega in &[0.2, 0.5, 0.77, 1.5, 4.0] {
            v.push(Gait { amplitude, omega });
        }
    }
    v
}

/// max over tau of |closed - numeric| / scale, for stiffness, damping, forcing.
fn worst_disagreement(body: &Body, gait: Gait) -> (f64, f64, f64, RollCoefficients) {
    let lc = LimitCycle::solve(body, gait).unwrap();
    let rc = RollCoefficients::compute(body, gait, &lc);
    let k_scale = rc.delta.abs() + rc.epsilon;
    let x_scale = rc.xi0.abs() + rc.xi_cos.hypot(rc.xi_sin);
    let c_scale = rc.c1.hypot(rc.s1) + rc.c3.hypot(rc.s3);
    let (mut ek, mut ex, mut ec) = (0.0f64, 0.0f64, 0.0f64);
    // 97 points over two tau periods (C(tau) has period 4 pi).
    for i in 0..97 {
        let tau = 4.0 * std::f64::consts::PI * i as f64 / 96.0 + 0.1;
        let n = linearise_numerically(body, gait, &lc, tau);
        ek = ek.max((n.stiffness - rc.stiffness(tau)).abs() / k_scale);
        ex = ex.max((n.damping - rc.damping(tau)).abs() / x_scale);
        ec = ec.max((n.forcing - rc.forcing(tau)).abs() / c_scale);
    }
    (ek, ex, ec, rc)
}

#[test]
fn closed_forms_match_numerical_linearisation_pointwise() {
    let mut saw_negative_gamma_s = false;
    for am in [AddedMass::Lamb, AddedMass::None] {
        let b = body(am);
        let mut worst = (0.0f64, 0.0f64, 0.0f64);
        for gait in gaits() {
            let (ek, ex, ec, rc) = worst_disagreement(&b, gait);
            assert!(ek < 1e-8, "{am:?} {gait:?}: stiffness rel err {ek:e}");
            assert!(ex < 1e-8, "{am:?} {gait:?}: damping rel err {ex:e}");
            assert!(ec < 1e-8, "{am:?} {gait:?}: forcing rel err {ec:e}");
            worst = (worst.0.max(ek), worst.1.max(ex), worst.2.max(ec));
            saw_negative_gamma_s |= rc.gamma < 0.0;
        }
        eprintln!(
            "{am:?}: worst relative disagreement stiffness {:.1e}, damping {:.1e}, forcing {:.1e}",
            worst.0, worst.1, worst.2
        );
    }
    // ERRATA 2: the spread includes points where gamma_s < 0, where arccos would give the
    // wrong phase; the pointwise agreement above would then fail.
    assert!(saw_negative_gamma_s);
}

#[test]
fn arccos_phase_would_be_wrong_where_gamma_s_negative() {
    // ERRATA 2 made visible: with the printed arccos, gamma >= 0 always; at a point with
    // gamma < 0 the stiffness then disagrees with the linearisation.
    let b = body(AddedMass::Lamb);
    let found = gaits().into_iter().find_map(|g| {
        let lc = LimitCycle::solve(&b, g).unwrap();
        let rc = RollCoefficients::compute(&b, g, &lc);
        (rc.gamma < -0.1).then_some((g, lc, rc))
    });
    let (g, lc, rc) = found.expect("a point with gamma_s < 0");
    let printed = RollCoefficients {
        gamma: rc.gamma.abs(),
        ..rc
    };
    let tau = rc.gamma.abs() + 0.5 * std::f64::consts::PI;
    let n = linearise_numerically(&b, g, &lc, tau);
    assert!((n.stiffness - rc.stiffness(tau)).abs() < 1e-8 * (rc.delta.abs() + rc.epsilon));
    assert!((n.stiffness - printed.stiffness(tau)).abs() > 0.1 * rc.epsilon);
}

#[test]
fn constant_damping_with_equal_added_masses() {
    // ERRATA 5: m11 = m22 != 0 -> xi constant = C_psi sigma_4 / (2 Omega sigma_1);
    // the printed eq:cosntant_damping (no added mass) is right only for m11 = m22 = m55 = 0.
    let eq = Body::new(BodyParams {
        added_mass: AddedMass::Explicit {
            m11: 0.5,
            m22: 0.5,
            m44: 0.0,
            m55: 0.002,
        },
        ..BodyParams::default()
    })
    .unwrap();
    let g = Gait {
        amplitude: 0.103,
        omega: 0.77,
    };
    let lc = LimitCycle::solve(&eq, g).unwrap();
    let rc = RollCoefficients::compute(&eq, g, &lc);
    let cpsi = eq.params.c_psi;
    let expected = cpsi * eq.sigma4 / (2.0 * g.omega * eq.sigma1);
    assert_eq!((rc.xi_cos, rc.xi_sin), (0.0, 0.0));
    assert!((rc.xi0 - expected).abs() < 1e-14 * expected);
    let n = linearise_numerically(&eq, g, &lc, 1.234);
    assert!((n.damping - expected).abs() < 1e-9 * expected);
    // Printed form with the added mass left out differs from the truth here ...
    let (m, ix, iz, bb, h) = (eq.mass, eq.i_x, eq.i_z, eq.params.b, eq.params.h);
    let printed =
        cpsi * (m * bb * bb + iz) / (2.0 * g.omega * (iz * (m * h * h + ix) + ix * m * bb * bb));
    assert!((printed - expected).abs() > 0.05 * expected);
    // ... and is right without added mass.
    let none = body(AddedMass::None);
    let lc = LimitCycle::solve(&none, g).unwrap();
    let rc = RollCoefficients::compute(&none, g, &lc);
    assert!((rc.xi0 - printed).abs() < 1e-13 * printed);
}

#[test]
fn mean_damping_is_the_average_of_xi() {
    // xi_bar = (xi_1 C_psi + xi_2 u_c)/Omega (ERRATA 8), and the mean of xi(tau) over 2 pi.
    let b = body(AddedMass::Lamb);
    let g = Gait {
        amplitude: 0.103,
        omega: 0.77,
    };
    let lc = LimitCycle::solve(&b, g).unwrap();
    let rc = RollCoefficients::compute(&b, g, &lc);
    let direct = (b.xi1 * b.params.c_psi + b.xi2 * lc.u_c) / g.omega;
    assert!((rc.xi_bar() - direct).abs() < 1e-15 * direct.abs());
    let n = 64;
    let mean: f64 = (0..n)
        .map(|i| {
            linearise_numerically(&b, g, &lc, std::f64::consts::TAU * i as f64 / n as f64).damping
        })
        .sum::<f64>()
        / n as f64;
    assert!((mean - rc.xi_bar()).abs() < 1e-9 * rc.xi_bar().abs());
}

/// The linear roll equation psi'' + xi psi' + (delta + eps cos(tau - gamma)) psi = C(tau)
/// (ERRATA 4: +xi psi' in the ODE, i.e. -xi in the state matrix), integrated with RK4 in tau,
/// against (a) eq:psidot, the nonlinear roll with u, thetadot prescribed on the limit cycle:
/// agreement to O(psi) relative; (b) the full eq:full started on the limit cycle: the roll
/// acts back on yaw and surge at linear order (through M_23 and C_21), which the paper's
/// one-degree-of-freedom reduction neglects: measured 34% of the forced amplitude here.
#[test]
fn linear_roll_against_prescribed_and_full_models() {
    use sleigh_roll::model::sleigh::{SleighState, eta_dot, simulate};
    use sleigh_roll::numerics::ode::rk4;
    let b = body(AddedMass::Lamb);
    let g = Gait {
        amplitude: 0.001,
        omega: 0.77,
    };
    let om = g.omega;
    let lc = LimitCycle::solve(&b, g).unwrap();
    let rc = RollCoefficients::compute(&b, g, &lc);
    let tau_end = 3.0 * std::f64::consts::TAU;
    let steps = 3000;
    let dtau = tau_end / steps as f64;
    let lin = |sign: f64| {
        rk4(
            |tau, y: &[f64; 2]| {
                [
                    y[1],
                    rc.forcing(tau) - sign * rc.damping(tau) * y[1] - rc.stiffness(tau) * y[0],
                ]
            },
            0.0,
            [0.0, 0.0],
            dtau,
            steps,
        )
        .unwrap()
    };
    let linear = lin(1.0);
    let wrong_sign = lin(-1.0);
    let prescribed = rk4(
        |tau, y: &[f64; 2]| {
            let t = tau / (2.0 * om);
            let eta = [lc.u(om, t), lc.theta_dot(om, t), 2.0 * om * y[1]];
            [y[1], eta_dot(&b, g, t, y[0], eta)[2] / (4.0 * om * om)]
        },
        0.0,
        [0.0, 0.0],
        dtau,
        steps,
    )
    .unwrap();
    let ts: Vec<f64> = (0..=steps).map(|i| i as f64 * dtau / (2.0 * om)).collect();
    let x0 = SleighState::on_limit_cycle(&lc, om, 0.0, 0.0);
    let full: Vec<[f64; 2]> = simulate(&b, g, x0, *ts.last().unwrap(), &ts)
        .unwrap()
        .iter()
        .map(|x| [x.psi, 0.0])
        .collect();
    let amp = linear.iter().map(|y| y[0].abs()).fold(0.0, f64::max);
    let dist = |other: &[[f64; 2]]| {
        other
            .iter()
            .zip(&linear)
            .map(|(x, y)| (x[0] - y[0]).abs())
            .fold(0.0, f64::max)
            / amp
    };
    let (e_pres, e_full, e_wrong) = (dist(&prescribed), dist(&full), dist(&wrong_sign));
    eprintln!(
        "max |psi| {amp:.3e}; rel. deviation from linear: eq:psidot {e_pres:.1e}, eq:full {e_full:.2}, linear with -xi {e_wrong:.1e}"
    );
    assert!(e_pres < 1e-3, "eq:psidot vs linear {e_pres}");
    assert!(e_full > 0.1 && e_full < 0.5, "eq:full vs linear {e_full}");
    assert!(e_wrong > 1e6);
}
