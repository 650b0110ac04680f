//! Full nonlinear sleigh (eq:full): planar check of the harmonic balance, energy balance,
//! decay without forcing, adaptive vs fixed-step agreement.

use sleigh_roll::model::body::{AddedMass, Body, BodyParams};
use sleigh_roll::model::limit_cycle::{Gait, LimitCycle};
use sleigh_roll::model::sleigh::{
    SleighState, eta_dot, mass_matrix, simulate, simulate_fixed, simulate_planar,
};
use std::f64::consts::TAU;

fn body(added_mass: AddedMass) -> Body {
    Body::new(BodyParams {
        added_mass,
        ..BodyParams::default()
    })
    .unwrap()
}

/// Fit u_c, beta_s, beta_c (and alpha_s, alpha_c) over whole periods of a planar simulation
/// started at rest, after `skip` periods of transient.
fn fitted_harmonics(b: &Body, gait: Gait, skip: usize, fit: usize) -> LimitCycle {
    let period = TAU / gait.omega;
    let per = 256;
    let t0 = skip as f64 * period;
    let ts: Vec<f64> = (0..fit * per)
        .map(|i| t0 + period * i as f64 / per as f64)
        .collect();
    let t_end = t0 + fit as f64 * period;
    let xs = simulate_planar(b, gait, SleighState::default(), t_end, &ts).unwrap();
    let n = ts.len() as f64;
    let mut lc = LimitCycle::default();
    for (t, x) in ts.iter().zip(&xs) {
        let (s1, c1) = (gait.omega * t).sin_cos();
        let (s2, c2) = (2.0 * gait.omega * t).sin_cos();
        lc.u_c += x.u / n;
        lc.alpha_s += 2.0 * x.u * s2 / n;
        lc.alpha_c += 2.0 * x.u * c2 / n;
        lc.beta_s += 2.0 * x.theta_dot * s1 / n;
        lc.beta_c += 2.0 * x.theta_dot * c1 / n;
    }
    lc
}

#[test]
fn planar_simulation_matches_harmonic_balance() {
    // Issue 2 acceptance: A = 0.103, Omega = 0.77, default body, after transients,
    // relative error of u_c, beta_s, beta_c <= 1e-4.
    let b = body(AddedMass::Lamb);
    let gait = Gait {
        amplitude: 0.103,
        omega: 0.77,
    };
    let hb = LimitCycle::solve(&b, gait).unwrap();
    let sim = fitted_harmonics(&b, gait, 12, 4);
    let rel = |x: f64, y: f64| (x - y).abs() / y.abs();
    let amp = hb.b2().sqrt();
    let (eu, es, ec) = (
        rel(sim.u_c, hb.u_c),
        rel(sim.beta_s, hb.beta_s),
        (sim.beta_c - hb.beta_c).abs() / hb.beta_c.abs(),
    );
    eprintln!(
        "HB vs simulation: u_c {eu:.2e}, beta_s {es:.2e}, beta_c {ec:.2e} (beta_c rel. to |beta| {:.2e})",
        (sim.beta_c - hb.beta_c).abs() / amp
    );
    assert!(eu < 1e-4, "u_c: sim {} vs HB {}", sim.u_c, hb.u_c);
    assert!(es < 1e-4, "beta_s: sim {} vs HB {}", sim.beta_s, hb.beta_s);
    assert!(ec < 1e-4, "beta_c: sim {} vs HB {}", sim.beta_c, hb.beta_c);
    // ERRATA 1: the printed (e) (Omega beta_s sigma_4 on the left instead of 2 Omega ...)
    // gives a beta_c far from the simulation.
    let printed = printed_hb(&b, gait, hb);
    let r = printed.beta_c / sim.beta_c;
    eprintln!("printed eq:parameter_eqn_e: beta_c ratio to simulation {r:.3}");
    assert!((r - 1.0).abs() > 0.3, "printed form ratio {r}");
}

/// Newton on the printed (uncorrected) eq:parameter_eqn a-e, from the corrected root.
#[allow(clippy::needless_range_loop)]
fn printed_hb(b: &Body, gait: Gait, start: LimitCycle) -> LimitCycle {
    let res = |x: &[f64; 5]| {
        let lc = LimitCycle {
            u_c: x[0],
            alpha_s: x[1],
            alpha_c: x[2],
            beta_s: x[3],
            beta_c: x[4],
        };
        let mut r = lc.residuals(b, gait);
        // corrected (e) has -2 Omega beta_s sigma_4; the printed one -Omega beta_s sigma_4.
        r[4] += gait.omega * x[3] * b.sigma4;
        r
    };
    let mut x = [
        start.u_c,
        start.alpha_s,
        start.alpha_c,
        start.beta_s,
        start.beta_c,
    ];
    for _ in 0..50 {
        let r0 = res(&x);
        let mut j = [[0.0; 5]; 5];
        for k in 0..5 {
            let mut xp = x;
            let hk = 1e-7 * (1.0 + x[k].abs());
            xp[k] += hk;
            let rp = res(&xp);
            for i in 0..5 {
                j[i][k] = (rp[i] - r0[i]) / hk;
            }
        }
        // Gaussian elimination with partial pivoting for J dx = -r0.
        let mut a = j;
        let mut rhs = r0.map(|v| -v);
        for c in 0..5 {
            let p = (c..5)
                .max_by(|&i, &k| a[i][c].abs().total_cmp(&a[k][c].abs()))
                .unwrap();
            a.swap(c, p);
            rhs.swap(c, p);
            for i in c + 1..5 {
                let f = a[i][c] / a[c][c];
                for k in c..5 {
                    a[i][k] -= f * a[c][k];
                }
                rhs[i] -= f * rhs[c];
            }
        }
        let mut dx = [0.0; 5];
        for c in (0..5).rev() {
            let s: f64 = (c + 1..5).map(|k| a[c][k] * dx[k]).sum();
            dx[c] = (rhs[c] - s) / a[c][c];
        }
        for k in 0..5 {
            x[k] += dx[k];
        }
    }
    let r = res(&x);
    assert!(
        r.iter().all(|v| v.abs() < 1e-12),
        "printed HB did not converge: {r:?}"
    );
    LimitCycle {
        u_c: x[0],
        alpha_s: x[1],
        alpha_c: x[2],
        beta_s: x[3],
        beta_c: x[4],
    }
}

#[test]
fn energy_balance_of_the_printed_matrices() {
    // dE/dt = -C_u u^2 - C_theta thetadot^2 - C_psi psidot^2 + A sin(Omega t) cos(psi) thetadot,
    // at arbitrary states: the Coriolis matrix is exactly gyroscopic plus dissipation.
    let gait = Gait {
        amplitude: 0.3,
        omega: 1.3,
    };
    for am in [AddedMass::Lamb, AddedMass::None] {
        let b = body(am);
        let p = b.params;
        for k in 0..50 {
            let f = k as f64;
            let (t, psi) = (0.37 * f, 1.1 * (0.7 * f).sin());
            let eta = [
                0.2 * (1.3 * f).cos(),
                0.9 * (0.4 * f).sin(),
                2.0 * (0.9 * f).cos(),
            ];
            let ed = eta_dot(&b, gait, t, psi, eta);
            let m = mass_matrix(&b, psi);
            let hstep = 1e-5;
            let (mp, mm) = (mass_matrix(&b, psi + hstep), mass_matrix(&b, psi - hstep));
            let mut de = -b.net_mass() * p.gravity * p.h * psi.sin() * eta[2];
            for i in 0..3 {
                for j in 0..3 {
                    let mdot = (mp[i][j] - mm[i][j]) / (2.0 * hstep) * eta[2];
                    de -= eta[i] * m[i][j] * ed[j] + 0.5 * eta[i] * mdot * eta[j];
                }
            }
            let expected =
                -p.c_u * eta[0].powi(2) - p.c_theta * eta[1].powi(2) - p.c_psi * eta[2].powi(2)
                    + gait.amplitude * (gait.omega * t).sin() * psi.cos() * eta[1];
            let scale =
                p.c_u * eta[0].powi(2) + p.c_theta * eta[1].powi(2) + gait.amplitude * eta[1].abs();
            assert!(
                (de - expected).abs() < 1e-8 * scale,
                "{am:?} k={k}: dE/dt {de} vs {expected}"
            );
        }
    }
}

#[test]
fn unforced_motion_decays() {
    let b = body(AddedMass::Lamb);
    let gait = Gait {
        amplitude: 0.0,
        omega: 1.0,
    };
    let x0 = SleighState {
        psi: 0.4,
        psi_dot: -1.0,
        u: 0.3,
        theta_dot: 1.5,
        ..SleighState::default()
    };
    let ts: Vec<f64> = (0..=400).map(|i| i as f64 * 0.1).collect();
    let xs = simulate(&b, gait, x0, 40.0, &ts).unwrap();
    let e: Vec<f64> = xs.iter().map(|x| x.energy(&b)).collect();
    let e_min = b.net_mass() * b.params.gravity * b.params.h; // upright at rest
    for w in e.windows(2) {
        assert!(w[1] <= w[0] + 1e-12, "energy rose: {} -> {}", w[0], w[1]);
    }
    let (first, last) = (e[0] - e_min, e[e.len() - 1] - e_min);
    assert!(last < 1e-3 * first, "excess energy {first} -> {last}");
    let end = xs.last().unwrap();
    assert!(end.psi.abs() < 1e-2 && end.u.abs() < 1e-2 && end.theta_dot.abs() < 1e-3);
}

#[test]
fn adaptive_and_fixed_step_agree() {
    let b = body(AddedMass::Lamb);
    let gait = Gait {
        amplitude: 0.103,
        omega: 0.77,
    };
    let x0 = SleighState {
        psi: 0.05,
        ..SleighState::default()
    };
    let steps = 20_000;
    let dt = 20.0 / steps as f64;
    let fixed = simulate_fixed(&b, gait, x0, dt, steps).unwrap();
    let adaptive = simulate(&b, gait, x0, 20.0, &[20.0]).unwrap();
    let (f, a) = (fixed[steps], adaptive[0]);
    for (x, y) in [
        (f.x, a.x),
        (f.y, a.y),
        (f.theta, a.theta),
        (f.psi, a.psi),
        (f.u, a.u),
        (f.theta_dot, a.theta_dot),
        (f.psi_dot, a.psi_dot),
    ] {
        assert!((x - y).abs() < 1e-7, "{x} vs {y}");
    }
}

#[test]
fn planar_rows_are_the_full_model_at_zero_roll() {
    // psi = 0 is not invariant (C(tau) forces roll), but at psi = psidot = 0 row 1 of the full
    // model is the planar udot equation exactly.
    let b = body(AddedMass::Lamb);
    let gait = Gait {
        amplitude: 0.103,
        omega: 0.77,
    };
    let p = b.params;
    let k = b.m_transverse() * p.b;
    for &(t, u, thd) in &[(0.3, 0.05, 0.4), (2.0, 0.01, -0.3), (5.5, 0.2, 0.0)] {
        let ed = eta_dot(&b, gait, t, 0.0, [u, thd, 0.0]);
        let udot = (k * thd * thd - p.c_u * u) / b.m_axial();
        assert!((ed[0] - udot).abs() < 1e-12 * (1.0 + udot.abs()));
    }
}

#[test]
fn simulate_rejects_bad_input() {
    let b = body(AddedMass::Lamb);
    let g = Gait {
        amplitude: 0.1,
        omega: 1.0,
    };
    assert!(simulate(&b, g, SleighState::default(), -1.0, &[]).is_err());
    let bad = SleighState {
        psi: f64::NAN,
        ..SleighState::default()
    };
    let e = simulate(&b, g, bad, 1.0, &[]).unwrap_err();
    assert!(e.to_string().contains("initial.psi"), "{e}");
}

#[test]
fn harmonic_balance_error_is_truncation_only() {
    // At small A the neglected harmonics vanish faster than the retained ones, so simulation
    // and HB must agree far below the 1e-4 of the A = 0.103 check: measured ~2e-9 at A = 0.01.
    let b = body(AddedMass::Lamb);
    let gait = Gait {
        amplitude: 0.01,
        omega: 0.77,
    };
    let hb = LimitCycle::solve(&b, gait).unwrap();
    let sim = fitted_harmonics(&b, gait, 12, 4);
    for (s, h) in [
        (sim.u_c, hb.u_c),
        (sim.beta_s, hb.beta_s),
        (sim.beta_c, hb.beta_c),
    ] {
        assert!((s - h).abs() < 2e-8 * h.abs(), "sim {s} vs HB {h}");
    }
}
