//! Responses: time series against Floquet and closed forms; steady amplitude against a long
//! simulation and the exact constant-coefficient amplitude.

use sleigh_roll::analysis::floquet::floquet;
use sleigh_roll::analysis::hill::{Forcing, HillEquation};
use sleigh_roll::analysis::response::{
    ResponseModel, forced_response, forcing_coefficient, periodic_amplitude_rk4, simulate,
    steady_amplitude, steady_amplitude_rk4, steady_harmonics, steady_initial_state,
};

fn forced_eq() -> HillEquation {
    HillEquation {
        delta: 0.7,
        epsilon: 0.3,
        gamma: 0.4,
        xi0: 0.3,
        xi_cos: 0.1,
        xi_sin: -0.05,
        forcing: Forcing {
            c1: 0.02,
            s1: -0.01,
            c3: 0.005,
            s3: 0.003,
        },
    }
}

#[test]
fn homogeneous_samples_at_periods_follow_the_monodromy() {
    let eq = HillEquation {
        forcing: Forcing::default(),
        ..forced_eq()
    };
    let m = floquet(&eq).monodromy;
    let tr = simulate(&eq, ResponseModel::Homogeneous, 1.0, 0.0, 5, 40);
    assert_eq!(tr.tau.len(), 201);
    let mut x = [1.0, 0.0];
    for k in 1..=5 {
        x = [
            m[0][0] * x[0] + m[0][1] * x[1],
            m[1][0] * x[0] + m[1][1] * x[1],
        ];
        let i = 40 * k;
        assert!((tr.tau[i] - k as f64 * std::f64::consts::TAU).abs() < 1e-12);
        assert!(
            (tr.psi[i] - x[0]).abs() < 1e-6,
            "period {k}: {} vs {}",
            tr.psi[i],
            x[0]
        );
        assert!((tr.psi_dot[i] - x[1]).abs() < 1e-6);
    }
}

#[test]
fn constant_coefficient_solution_is_exact() {
    // psi'' + c psi' + d psi = 0 from (1, 0).
    let (d, c) = (2.0f64, 0.2f64);
    let eq = HillEquation {
        delta: d,
        xi0: c,
        ..HillEquation::default()
    };
    let w = (d - c * c / 4.0).sqrt();
    let tr = simulate(&eq, ResponseModel::Homogeneous, 1.0, 0.0, 3, 50);
    for (t, p) in tr.tau.iter().zip(&tr.psi) {
        let exact = (-c * t / 2.0).exp() * ((w * t).cos() + c / (2.0 * w) * (w * t).sin());
        assert!((p - exact).abs() < 1e-6, "tau {t}: {p} vs {exact}");
    }
}

#[test]
fn steady_amplitude_matches_a_long_simulation() {
    let eq = forced_eq();
    let a = steady_amplitude(&eq).unwrap();
    // Transients decay like exp(-0.3 tau / 2): after 60 periods they are ~1e-25.
    let tr = simulate(&eq, ResponseModel::Forced, 0.0, 0.0, 62, 400);
    let tail = &tr.psi[60 * 400..];
    let long = tail.iter().fold(0.0f64, |m, p| m.max(p.abs()));
    assert!(
        (a - long).abs() < 1e-5 * a,
        "steady {a} vs long simulation {long}"
    );
    // The steady state is 4 pi periodic: starting on it returns to it after two periods (to the
    // RK4 accuracy, with a different step than steady_initial_state's).
    let x0 = steady_initial_state(&eq).unwrap();
    let tr = simulate(&eq, ResponseModel::Forced, x0[0], x0[1], 2, 100);
    assert!((tr.psi[200] - x0[0]).abs() < 1e-7 && (tr.psi_dot[200] - x0[1]).abs() < 1e-7);
    // After one period it is the opposite state: C(tau + 2 pi) = -C(tau) and the coefficients
    // are 2 pi periodic, so the steady response is 2 pi antiperiodic (odd half-harmonics only).
    assert!(x0[0].abs() > 1e-3);
    assert!((tr.psi[100] + x0[0]).abs() < 1e-7 && (tr.psi_dot[100] + x0[1]).abs() < 1e-7);
}

#[test]
fn steady_amplitude_of_a_damped_oscillator_is_exact() {
    // eps = 0: psi'' + c psi' + d psi = C1 cos(tau/2): amplitude C1 / |d - 1/4 + i c/2|.
    for &(d, c, c1) in &[(0.7, 0.3, 0.02), (2.0, 0.1, 1.0), (0.26, 0.05, 0.01)] {
        let eq = HillEquation {
            delta: d,
            xi0: c,
            forcing: Forcing {
                c1,
                ..Forcing::default()
            },
            ..HillEquation::default()
        };
        let exact = c1 / ((d - 0.25f64).powi(2) + (c / 2.0f64).powi(2)).sqrt();
        let a = steady_amplitude(&eq).unwrap();
        assert!((a - exact).abs() < 1e-12 * exact, "{d} {c}: {a} vs {exact}");
        let b = steady_amplitude_rk4(&eq).unwrap();
        assert!((b - exact).abs() < 1e-6 * exact, "{d} {c}: {b} vs {exact}");
    }
}

#[test]
fn no_steady_amplitude_without_asymptotic_stability() {
    let mut eq = forced_eq();
    eq.xi0 = 0.0;
    eq.xi_cos = 0.0;
    eq.xi_sin = 0.0;
    assert_eq!(steady_amplitude(&eq), None); // bounded, not asymptotically stable
    eq.delta = 0.25;
    eq.epsilon = 0.5;
    eq.xi0 = 0.05;
    assert_eq!(steady_amplitude(&eq), None); // inside the n = 1 tongue
}

#[test]
fn forcing_coefficient_values() {
    let mut eq = forced_eq();
    let c1 = (0.02f64 * 0.02 + 0.01 * 0.01).sqrt();
    assert!((forcing_coefficient(&eq).unwrap() - c1 / 1.8).abs() < 1e-15);
    eq.delta = 0.25;
    assert_eq!(forcing_coefficient(&eq), None);
}

#[test]
fn non_finite_input_gives_empty_trajectory() {
    let eq = HillEquation::mathieu(f64::NAN, 0.1);
    assert!(
        simulate(&eq, ResponseModel::Forced, 0.0, 0.0, 3, 10)
            .tau
            .is_empty()
    );
    assert_eq!(steady_amplitude(&eq), None);
}

#[test]
fn harmonic_balance_agrees_with_time_stepping() {
    // Two independent routes to the steady response: harmonic balance and
    // x0 = (I - M_{4 pi})^{-1} p by RK4, over random asymptotically stable equations.
    let mut state: u64 = 17;
    let mut rnd = |lo: f64, hi: f64| {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        lo + (hi - lo) * ((state >> 11) as f64 / (1u64 << 53) as f64)
    };
    let mut checked = 0;
    for _ in 0..60 {
        let eq = HillEquation {
            delta: rnd(-0.2, 6.5),
            epsilon: rnd(0.0, 2.0),
            gamma: rnd(0.0, std::f64::consts::TAU),
            xi0: rnd(0.05, 1.0),
            xi_cos: rnd(-0.5, 0.5),
            xi_sin: rnd(-0.5, 0.5),
            forcing: Forcing {
                c1: rnd(-1.0, 1.0),
                s1: rnd(-1.0, 1.0),
                c3: rnd(-1.0, 1.0),
                s3: rnd(-1.0, 1.0),
            },
        };
        match (steady_amplitude(&eq), steady_amplitude_rk4(&eq)) {
            (Some(a), Some(b)) => {
                assert!((a - b).abs() < 1e-5 * a, "{eq:?}: {a} vs {b}");
                checked += 1;
            }
            (None, None) => {}
            other => panic!("{eq:?}: {other:?}"),
        }
    }
    assert!(checked > 30, "{checked}");
}

#[test]
fn harmonic_balance_solution_is_the_periodic_orbit() {
    // psi(0), psi'(0) from the harmonics equal x0 from the monodromy route.
    let eq = forced_eq();
    let a = steady_harmonics(&eq).unwrap();
    let psi0: f64 = a.iter().map(|z| 2.0 * z.re).sum();
    let dpsi0: f64 = a
        .iter()
        .enumerate()
        .map(|(j, z)| -2.0 * z.im * (2 * j + 1) as f64 / 2.0)
        .sum();
    let x0 = steady_initial_state(&eq).unwrap();
    assert!(
        (psi0 - x0[0]).abs() < 1e-7 && (dpsi0 - x0[1]).abs() < 1e-7,
        "{psi0} {dpsi0} vs {x0:?}"
    );
}

#[test]
fn forced_response_exists_without_stability_and_not_on_transition_curves() {
    // Undamped Mathieu with forcing, between the tongues (bounded) and inside the n = 1 tongue
    // (unstable): the periodic response exists and does not attract; the harmonic balance agrees
    // with the monodromy route x0 = (I - M_{4 pi})^{-1} p.
    let mut eq = forced_eq();
    eq.xi0 = 0.0;
    eq.xi_cos = 0.0;
    eq.xi_sin = 0.0;
    for (d, e) in [(0.7, 0.1), (0.25, 0.5), (1.6, 0.3)] {
        eq.delta = d;
        eq.epsilon = e;
        let r = forced_response(&eq).expect("M(4 pi) - I invertible");
        assert!(!r.attracting);
        let b = periodic_amplitude_rk4(&eq).unwrap();
        assert!(
            (r.amplitude - b).abs() < 1e-6 * b,
            "{d} {e}: {} vs {b}",
            r.amplitude
        );
    }
    // A damped stable point: attracting, the same as steady_amplitude.
    let stable = forced_eq();
    let r = forced_response(&stable).unwrap();
    assert!(r.attracting);
    assert_eq!(Some(r.amplitude), steady_amplitude(&stable));
    // epsilon = 0, delta = 1: lambda = e^{+-2 pi i}, M(4 pi) = I: no periodic response.
    eq.delta = 1.0;
    eq.epsilon = 0.0;
    assert_eq!(forced_response(&eq), None);
}

/// The chart's amplitude layer (`forced_response_with` on the chart's multipliers) within its
/// harmonic budget: equal to `forced_response` (and to the RK4 periodic orbit) where the
/// response needs few harmonics, empty where it needs more than `CHART_MAX_HARMONIC`.
#[test]
fn chart_amplitude_within_its_harmonic_budget() {
    use sleigh_roll::analysis::floquet::chart_stability;
    use sleigh_roll::analysis::response::forced_response_with;
    let forcing = forced_eq().forcing;
    for (delta, epsilon, xi0) in [
        (0.7, 0.3, 0.3),
        (2.0, 1.0, 0.05),
        (0.3, 0.5, 0.0),
        (6.0, 2.0, 0.2),
    ] {
        let eq = HillEquation {
            delta,
            epsilon,
            xi0,
            forcing,
            ..forced_eq()
        };
        let v = chart_stability(&eq);
        let chart = forced_response_with(&eq, &v.multipliers.unwrap(), v.class).unwrap();
        let full = forced_response(&eq).unwrap();
        assert!(
            (chart.amplitude - full.amplitude).abs() < 1e-12 * full.amplitude,
            "{eq:?}: {} vs {}",
            chart.amplitude,
            full.amplitude
        );
        assert_eq!(chart.attracting, full.attracting);
        let rk4 = periodic_amplitude_rk4(&eq).unwrap();
        assert!((chart.amplitude - rk4).abs() < 1e-4 * rk4, "{eq:?}: {rk4}");
    }
    // w = 915 needs about 4 sqrt(915) + 15 = 135 harmonics: beyond the chart's 127.
    let far = HillEquation {
        delta: 904.7,
        epsilon: 10.0,
        xi0: 0.3,
        forcing,
        ..forced_eq()
    };
    let v = chart_stability(&far);
    assert_eq!(
        forced_response_with(&far, &v.multipliers.unwrap(), v.class),
        None
    );
    assert!(forced_response(&far).is_some());
}
