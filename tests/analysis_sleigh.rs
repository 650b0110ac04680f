//! Sleigh mode: the inverse map per point, unreachable points, held mean damping, and the full
//! nonlinear sleigh against the linear forced roll equation at small roll.

use sleigh_roll::analysis::chart::{ChartSpec, Layers, sweep};
use sleigh_roll::analysis::floquet::Class;
use sleigh_roll::analysis::hill::HillEquation;
use sleigh_roll::analysis::response::{ResponseModel, nonlinear, simulate};
use sleigh_roll::analysis::source::{EquationSource, SleighSource};
use sleigh_roll::model::body::{Body, BodyParams};
use std::sync::atomic::AtomicBool;

fn source(xi_bar: Option<f64>) -> EquationSource {
    EquationSource::Sleigh(SleighSource {
        body: Body::new(BodyParams::default()).unwrap(),
        xi_bar,
    })
}

#[test]
fn point_equation_reproduces_the_requested_delta_epsilon() {
    let src = source(None);
    for &(d, e) in &[(0.7, 0.02), (0.25, 0.3), (1.5, 0.8), (2.2, 1.2)] {
        let p = src.at(d, e).unwrap();
        assert!((p.equation.delta - d).abs() < 1e-7 * (1.0 + d.abs()));
        assert!((p.equation.epsilon - e).abs() < 1e-7 * (1.0 + e));
        let phys = p.physical.expect("sleigh mode carries the physical point");
        assert!(phys.gait.amplitude >= 0.0 && phys.gait.omega > 0.0);
        assert_eq!(p.equation, HillEquation::from_roll(&phys.roll));
        assert!(src.is_sleigh());
    }
}

#[test]
fn unreachable_points_are_reported_not_nan() {
    let src = source(None);
    let err = src.at(-5.0, 0.01).unwrap_err();
    assert!(err.to_string().contains("unreachable"), "{err}");
    let spec = ChartSpec {
        delta: (-3.0, 2.5),
        epsilon: (0.0, 1.0),
        n_delta: 23,
        n_epsilon: 9,
        layers: Layers {
            xi_bar: true,
            forcing: true,
            amplitude: false,
            full: false,
        },
    };
    let c = sweep(&spec, &src, &AtomicBool::new(false), None).unwrap();
    let unreachable = c.count(Class::Unreachable);
    assert!(
        unreachable > 0 && unreachable < c.points.len(),
        "{unreachable}"
    );
    for p in &c.points {
        if p.class == Class::Unreachable {
            assert_eq!((p.max_abs, p.xi_bar, p.forcing), (None, None, None));
        } else {
            let m = p.max_abs.unwrap();
            assert!(m.is_finite() && m > 0.0, "{p:?}");
            let xi = p.xi_bar.unwrap();
            assert!(xi.is_finite());
            // The layer is the point's own mean damping.
            let eq = src.at(p.delta, p.epsilon).unwrap().equation;
            assert_eq!(xi, eq.xi0);
        }
    }
}

#[test]
fn held_mean_damping_is_held() {
    for target in [0.0, 0.2] {
        let src = source(Some(target));
        for &(d, e) in &[(0.7, 0.1), (1.2, 0.6), (0.3, 1.0)] {
            let p = src.at(d, e).unwrap();
            assert!(
                (p.equation.xi0 - target).abs() < 1e-12,
                "{d} {e}: {}",
                p.equation.xi0
            );
            // Periodic damping remains (Lamb added mass: m11 != m22).
            assert!(p.equation.xi_cos != 0.0 || p.equation.xi_sin != 0.0);
        }
    }
}

#[test]
fn nonlinear_sleigh_starts_on_the_limit_cycle_in_roll_time() {
    let src = source(None);
    let p = src.at(0.7, 0.02).unwrap();
    let phys = p.physical.unwrap();
    let body = Body::new(BodyParams::default()).unwrap();
    let (psi0, psidot0) = (0.01, 0.02);
    let spp = 400;
    let nl = nonlinear(&body, &phys, psi0, psidot0, 2, spp).unwrap();
    assert_eq!(nl.roll.tau.len(), 2 * spp + 1);
    let om = phys.gait.omega;
    let lc = phys.limit_cycle;
    // tau = 2 Omega t, and the sample times span two roll periods (2 x pi / Omega seconds).
    for (tau, t) in nl.roll.tau.iter().zip(&nl.t) {
        assert!((tau - 2.0 * om * t).abs() < 1e-12);
    }
    assert!((nl.t[2 * spp] - 2.0 * std::f64::consts::PI / om).abs() < 1e-12);
    assert_eq!((nl.roll.psi[0], nl.roll.psi_dot[0]), (psi0, psidot0));
    assert!((nl.u[0] - (lc.u_c + lc.alpha_c)).abs() < 1e-15);
    assert!((nl.theta_dot[0] - lc.beta_c).abs() < 1e-15);
    // The first step follows the roll initial slope in tau units: psi(dtau) ~ psi0 + psidot0 dtau.
    let dtau = nl.roll.tau[1];
    let slope = (nl.roll.psi[1] - psi0) / dtau;
    assert!(
        (slope - psidot0).abs() < 0.05 * psidot0.abs() + 2.0 * dtau,
        "slope {slope}"
    );
}

#[test]
fn nonlinear_and_linear_forced_roll_agree_at_early_times() {
    // From rest on the limit cycle, the forcing C(tau) drives the roll in both models; the
    // reduced linear model prescribes (u, thetadot) on the limit cycle, while the full sleigh lets
    // the roll act back on them (docs/errata.md: the two differ noticeably later). At early times
    // both follow psi ~ C(0) tau^2 / 2.
    let src = source(None);
    let p = src.at(0.7, 0.02).unwrap();
    let phys = p.physical.unwrap();
    let body = Body::new(BodyParams::default()).unwrap();
    let spp = 4000;
    let nl = nonlinear(&body, &phys, 0.0, 0.0, 1, spp).unwrap();
    let lin = simulate(&p.equation, ResponseModel::Forced, 0.0, 0.0, 1, spp);
    let rel = |k: usize| (nl.roll.psi[k] - lin.psi[k]).abs() / lin.psi[k].abs();
    let tau = lin.tau[1];
    let leading = p.equation.forcing.at(0.0) * tau * tau / 2.0;
    assert!(
        (lin.psi[1] - leading).abs() < 0.01 * leading.abs(),
        "{} vs {leading}",
        lin.psi[1]
    );
    // Same psi''(0): the relative difference vanishes as tau -> 0 (about linearly).
    assert!(
        rel(1) < 0.01,
        "tau {tau}: {} vs {}",
        nl.roll.psi[1],
        lin.psi[1]
    );
    assert!(
        rel(1) < rel(10) && rel(10) < rel(100),
        "{} {} {}",
        rel(1),
        rel(10),
        rel(100)
    );
    // Later the back-coupling shows: after one period they differ by far more than at the start.
    assert!(rel(spp) > 10.0 * rel(1));
}

#[test]
fn strong_negative_damping_saturates_without_nan() {
    // Near the edge of the reachable region the mean damping is hugely negative.
    let src = source(None);
    let p = src.at(-2.5, 0.75).unwrap();
    assert!(p.equation.xi0 < -50.0);
    let f = sleigh_roll::analysis::floquet::floquet(&p.equation);
    assert!(f.class.is_unstable());
    assert!(f.max_abs > 1e100 && !f.max_abs.is_nan());
    // The growth rate stays exact: Re mu >= -xi0/2 - (periodic part), here about 28.7.
    assert!(f.exponents[0].re > 25.0 && f.exponents[0].re.is_finite());
    let eq = HillEquation {
        xi0: -300.0,
        ..p.equation
    };
    let f = sleigh_roll::analysis::floquet::floquet(&eq);
    assert_eq!(f.max_abs, f64::INFINITY);
    assert!(f.class.is_unstable() && f.exponents[0].re.is_finite());
}

#[test]
fn zero_mean_damping_chart_is_bounded_not_noise() {
    // Fig. 5a: xi_bar held at 0: outside the tongues the multipliers sit on the unit circle.
    let src = source(Some(0.0));
    let spec = ChartSpec {
        delta: (0.4, 0.9),
        epsilon: (0.05, 0.2),
        n_delta: 11,
        n_epsilon: 4,
        layers: Layers::default(),
    };
    let c = sweep(&spec, &src, &AtomicBool::new(false), None).unwrap();
    let bounded = c.count(Class::Bounded);
    assert!(bounded > 30, "bounded {bounded} of {}", c.points.len());
    assert_eq!(c.count(Class::Stable) + c.count(Class::UnstableComplex), 0);
}
