//! The periodic orbit of the full sleigh `eq:full`, its variational monodromy and the
//! comparison with the reduced Hill equation (issue 11, item 4).

use sleigh_roll::analysis::branch;
use sleigh_roll::analysis::floquet::{self, Class, Complex};
use sleigh_roll::analysis::full_floquet::{Agreement, FullOptions, analyse};
use sleigh_roll::analysis::hill::HillEquation;
use sleigh_roll::analysis::orbit::{self, OrbitOptions, PeriodicOrbit};
use sleigh_roll::analysis::settle::{self, SettledClass};
use sleigh_roll::analysis::source::PointEquation;
use sleigh_roll::model::body::{Body, BodyParams};
use sleigh_roll::model::full::{self, State};
use sleigh_roll::model::inverse;
use sleigh_roll::model::limit_cycle::Gait;
use sleigh_roll::model::sleigh::{self, SleighState};
use std::f64::consts::TAU;

fn body() -> Body {
    Body::new(BodyParams::default()).unwrap()
}

fn point(body: &Body, gait: Gait) -> PointEquation {
    let ph = inverse::forward(body, gait).unwrap();
    PointEquation {
        equation: HillEquation::from_roll(&ph.roll),
        physical: Some(ph),
    }
}

/// The paper's comparison point (delta, epsilon) = (0.7, 0.02), default body.
fn paper_point(body: &Body) -> PointEquation {
    let ph = inverse::inverse(body, 0.7, 0.02).unwrap();
    PointEquation {
        equation: HillEquation::from_roll(&ph.roll),
        physical: Some(ph),
    }
}

fn orbit_at(body: &Body, p: &PointEquation) -> PeriodicOrbit {
    let opts = FullOptions {
        settle: false,
        ..FullOptions::default()
    };
    analyse(body, p, &opts).unwrap().orbit.unwrap()
}

#[test]
fn variational_monodromy_equals_central_differences_of_the_flow() {
    let body = body();
    let p = paper_point(&body);
    let gait = p.physical.as_ref().unwrap().gait;
    let o = orbit_at(&body, &p);
    assert!(o.residual < orbit::ACCEPT_RESIDUAL, "{}", o.residual);
    let steps = o.steps_per_period;
    let mut worst = 0.0f64;
    for c in 0..4 {
        let h = 1e-6 * (1.0 + o.y0[c].abs());
        let (mut yp, mut ym) = (o.y0, o.y0);
        yp[c] += h;
        ym[c] -= h;
        let fp = orbit::period_map(&body, gait, 0.0, &yp, steps);
        let fm = orbit::period_map(&body, gait, 0.0, &ym, steps);
        for r in 0..4 {
            let fd = (fp[r] - fm[r]) / (2.0 * h);
            worst = worst.max((fd - o.monodromy[r][c]).abs());
        }
    }
    let scale = o
        .monodromy
        .iter()
        .flatten()
        .fold(0.0f64, |m, v| m.max(v.abs()));
    eprintln!("max |M_var - M_cd| = {worst:e} (max |M_ij| = {scale:e})");
    assert!(worst < 1e-6 * scale.max(1.0), "{worst:e}");
}

#[test]
fn multipliers_do_not_depend_on_the_start_phase() {
    let body = body();
    let p = paper_point(&body);
    let gait = p.physical.as_ref().unwrap().gait;
    let o = orbit_at(&body, &p);
    let steps = o.steps_per_period;
    let dt = TAU / gait.omega / steps as f64;
    for k in [steps / 3, steps / 2, 7 * steps / 8] {
        let t0 = k as f64 * dt;
        let y = orbit::advance(&body, gait, 0.0, &o.y0, k, steps);
        let v = orbit::variational(&body, gait, t0, &y, steps);
        // The orbit closes at this phase too.
        let closing = (0..4).fold(0.0f64, |m, i| m.max((v.end[i] - y[i]).abs()));
        assert!(closing < 1e-9, "{closing:e}");
        let l = orbit::multipliers(&v.monodromy);
        for i in 0..4 {
            let d = (l[i] - o.multipliers[i]).norm();
            assert!(
                d < 1e-8 * o.max_abs.max(1e-3),
                "phase {t0}: {:?} vs {:?}",
                l,
                o.multipliers
            );
        }
    }
}

/// int tr J dt over one period of the orbit, by composite Simpson on 2048 intervals of the
/// analytic Jacobian's trace along an adaptive Dormand-Prince run of the orbit (independent of the
/// RK4 shooting).
fn simpson_trace(body: &Body, gait: Gait, y0: &State) -> f64 {
    let n = 2048;
    let period = TAU / gait.omega;
    let samples: Vec<f64> = (0..=n).map(|k| period * k as f64 / n as f64).collect();
    let init = SleighState {
        u: y0[0],
        theta_dot: y0[1],
        psi_dot: y0[2],
        psi: y0[3],
        ..SleighState::default()
    };
    let states = sleigh::simulate(body, gait, init, period, &samples).unwrap();
    let tr: Vec<f64> = samples
        .iter()
        .zip(&states)
        .map(|(t, s)| {
            let y: State = [s.u, s.theta_dot, s.psi_dot, s.psi];
            let (_, j) = full::field_and_jacobian(body, gait, *t, &y);
            j[0][0] + j[1][1] + j[2][2] + j[3][3]
        })
        .collect();
    let h = period / n as f64;
    (0..n / 2)
        .map(|k| h / 3.0 * (tr[2 * k] + 4.0 * tr[2 * k + 1] + tr[2 * k + 2]))
        .sum()
}

#[test]
fn liouville_det_equals_exp_of_the_trace_integral() {
    // Weakly damped yaw and roll (C_theta = 0.003, C_psi = 0.002) so that det M is resolvable
    // from the entries of M (with the default body det M ~ 1e-86 over one period).
    let light = Body::new(BodyParams {
        c_theta: 0.003,
        c_psi: 0.002,
        ..BodyParams::default()
    })
    .unwrap();
    for gait in [
        Gait {
            amplitude: 0.02,
            omega: 1.5,
        },
        Gait {
            amplitude: 0.1,
            omega: 2.5,
        },
    ] {
        let o = orbit_at(&light, &point(&light, gait));
        let m = nalgebra::Matrix4::from_fn(|i, j| o.monodromy[i][j]);
        let det = m.determinant();
        let product = o
            .multipliers
            .iter()
            .fold(Complex::new(1.0, 0.0), |p, l| p * l);
        let simpson = simpson_trace(&light, gait, &o.y0);
        let rel = (det.ln() - simpson).abs() / simpson.abs();
        eprintln!(
            "A = {}, Omega = {}: ln det M = {}, int tr J = {simpson} (rel {rel:e}), along the RK4 run {}",
            gait.amplitude,
            gait.omega,
            det.ln(),
            o.trace_integral
        );
        assert!(det > 0.0 && det < 1.0, "{det}");
        assert!(rel < 1e-6, "{rel:e}");
        assert!((product.re - det).abs() < 1e-9 * det && product.im.abs() < 1e-9 * det);
        assert!((o.trace_integral - simpson).abs() < 1e-6 * simpson.abs());
    }
    // The default body: det M underflows any entry-wise evaluation, but the trace integral that
    // Liouville's formula needs still agrees between the two quadratures.
    let body = body();
    let gait = Gait {
        amplitude: 0.103,
        omega: 0.77,
    };
    let o = orbit_at(&body, &point(&body, gait));
    let simpson = simpson_trace(&body, gait, &o.y0);
    assert!(simpson < -100.0, "{simpson}");
    assert!((o.trace_integral - simpson).abs() < 1e-6 * simpson.abs());
}

/// The roll pair of exp(T eig J) at rest (A = 0): for the default body the complex pair.
fn rest_roll_pair(body: &Body, omega: f64) -> [Complex<f64>; 2] {
    let g = Gait {
        amplitude: 0.0,
        omega,
    };
    let (_, j) = full::field_and_jacobian(body, g, 0.0, &[0.0; 4]);
    let ev = nalgebra::Matrix4::from_fn(|r, c| j[r][c]).complex_eigenvalues();
    let t = TAU / omega;
    let mut pair: Vec<Complex<f64>> = ev
        .iter()
        .filter(|z| z.im != 0.0)
        .map(|z| (z * t).exp())
        .collect();
    assert_eq!(pair.len(), 2, "{ev:?}");
    pair.sort_by(|a, b| b.im.total_cmp(&a.im));
    [pair[0], pair[1]]
}

fn roll_multipliers(o: &PeriodicOrbit) -> [Complex<f64>; 2] {
    let mut p = o.roll_pair.map(|i| o.multipliers[i]);
    p.sort_by(|a, b| b.im.total_cmp(&a.im));
    p
}

#[test]
fn small_torque_limit_is_the_linearisation_at_rest_with_rate_a_squared() {
    let body = body();
    let omega = inverse::inverse(&body, 0.7, 0.02).unwrap().gait.omega;
    let reference = rest_roll_pair(&body, omega);
    let mut errors = Vec::new();
    let mut reduced = Vec::new();
    for k in 0..5 {
        let a = 0.1 / f64::powi(2.0, k);
        let p = point(
            &body,
            Gait {
                amplitude: a,
                omega,
            },
        );
        let o = orbit_at(&body, &p);
        let l = roll_multipliers(&o);
        let e = (0..2).fold(0.0f64, |m, i| m.max((l[i] - reference[i]).norm()));
        errors.push(e);
        let fl = floquet::floquet(&p.equation);
        reduced.push(fl.max_abs * fl.max_abs);
        eprintln!(
            "A = {a}: full roll pair {l:?} (|.| = {}), error vs rest {e:e}; reduced |lambda|^2 = {}",
            l[0].norm(),
            fl.max_abs * fl.max_abs
        );
    }
    let rates: Vec<f64> = errors.windows(2).map(|w| (w[0] / w[1]).log2()).collect();
    eprintln!("convergence orders per halving of A: {rates:?}");
    for r in &rates[1..] {
        assert!((r - 2.0).abs() < 0.25, "{rates:?}");
    }
    assert!(
        errors[4] < 1e-4 * reference[0].norm().max(1e-2) * 100.0,
        "{errors:?}"
    );
    // The A = 0 orbit is the rest state: Newton and the variational RK4 reproduce exp(T J).
    let o = orbit_at(
        &body,
        &point(
            &body,
            Gait {
                amplitude: 0.0,
                omega,
            },
        ),
    );
    let l = roll_multipliers(&o);
    for i in 0..2 {
        assert!(
            (l[i] - reference[i]).norm() < 1e-6 * reference[i].norm(),
            "{l:?} vs {reference:?}"
        );
    }
    // ... but that limit is not the reduced |lambda|^2: the yaw, damped by C_theta, stays
    // coupled to the roll through M_23 at A = 0 (measured: |mu| 0.01465 vs 0.00740).
    let red = reduced[4];
    assert!(
        reference[0].norm() > 1.5 * red,
        "{} vs {red}",
        reference[0].norm()
    );
}

#[test]
fn with_free_yaw_the_small_torque_limit_is_the_reduced_hill_equation() {
    // C_theta -> 0: yaw momentum is conserved and the roll sees the free-yaw inertia
    // sigma_1 / sigma_4 of eq:delta, so exp(T J) at rest equals the reduced |lambda|^2.
    let body = Body::new(BodyParams {
        c_theta: 1e-7,
        ..BodyParams::default()
    })
    .unwrap();
    let omega = 0.9872;
    let p = point(
        &body,
        Gait {
            amplitude: 0.0,
            omega,
        },
    );
    let o = orbit_at(&body, &p);
    let fl = floquet::floquet(&p.equation);
    let mut full: Vec<f64> = o.roll_pair.iter().map(|&i| o.multipliers[i].re).collect();
    full.sort_by(|a, b| b.total_cmp(a));
    let red: Vec<f64> = fl.multipliers.iter().map(|z| (z * z).re).collect();
    eprintln!("free yaw: full roll {full:?}, reduced lambda^2 {red:?}");
    // The second multiplier (~2.4e-11, a fast decay) carries the RK4 error of 128 steps.
    assert!(
        (full[0] - red[0]).abs() < 2e-5 * red[0],
        "{full:?} vs {red:?}"
    );
    assert!(
        (full[1] - red[1]).abs() < 1e-3 * red[1],
        "{full:?} vs {red:?}"
    );
}

#[test]
fn a_stable_orbit_is_where_a_long_direct_simulation_goes() {
    let body = body();
    let p = paper_point(&body);
    let ph = p.physical.unwrap();
    let o = orbit_at(&body, &p);
    assert_eq!(o.class, Class::Stable);
    // Adaptive Dormand-Prince (rtol 1e-10) from the upright gait with psi0 = 0.01, 40 periods.
    let periods = 40.0;
    let t_end = periods * o.period;
    let init = SleighState::on_limit_cycle(&ph.limit_cycle, ph.gait.omega, 0.01, 0.0);
    let end = sleigh::simulate(&body, ph.gait, init, t_end, &[t_end]).unwrap()[0];
    let y: State = [end.u, end.theta_dot, end.psi_dot, end.psi];
    let d = settle::distance(&y, &o.y0, ph.gait.omega, body.params.b);
    // The same orbit with 4x finer RK4 steps: the discretisation error of the default 128 steps
    // is what separates the two (order 4: 256x smaller).
    let fine_opts = OrbitOptions {
        steps_per_period: 4 * o.steps_per_period,
        ..OrbitOptions::default()
    };
    let fine = branch::find(&body, ph.gait, o.y0, &fine_opts).unwrap();
    let d_fine = settle::distance(&y, &fine.y0, ph.gait.omega, body.params.b);
    eprintln!(
        "distance after {periods} periods: {d:e} ({} steps), {d_fine:e} ({} steps)",
        o.steps_per_period, fine.steps_per_period
    );
    assert!(d < 5e-6, "{d:e}");
    assert!(d_fine < 3e-8, "{d_fine:e}");
    // The settling classification says the same.
    let a = analyse(&body, &p, &FullOptions::default()).unwrap();
    let s = a.settled.unwrap();
    assert_eq!(s.class, SettledClass::Periodic);
    assert!(s.same_orbit);
    // Its max |psi| is the direct simulation's over its last period (400 samples).
    let last: Vec<f64> = (0..=400)
        .map(|k| t_end - o.period + o.period * k as f64 / 400.0)
        .collect();
    let direct = sleigh::simulate(&body, ph.gait, init, t_end, &last)
        .unwrap()
        .iter()
        .fold(0.0f64, |m, st| m.max(st.psi.abs()));
    assert!(
        (s.max_abs_psi - direct).abs() < 1e-4,
        "{} vs {direct}",
        s.max_abs_psi
    );
    assert_eq!(a.agreement, Some(Agreement::BothStable));
}

#[test]
fn continuation_in_a_finds_the_same_orbit_from_a_bad_start() {
    let body = body();
    let p = paper_point(&body);
    let gait = p.physical.as_ref().unwrap().gait;
    let good = orbit_at(&body, &p);
    let opts = OrbitOptions {
        steps_per_period: good.steps_per_period,
        ..OrbitOptions::default()
    };
    let bad = branch::find(&body, gait, [0.0, -3.0, 3.0, 2.5], &opts).unwrap();
    assert!(bad.continued);
    for i in 0..4 {
        assert!(
            (bad.y0[i] - good.y0[i]).abs() < 1e-9,
            "{:?} vs {:?}",
            bad.y0,
            good.y0
        );
    }
}

#[path = "support/reference.rs"]
mod reference;

/// The grid points of the default window (delta [-0.25, 2.5], epsilon [0, 1]) on an n x m grid.
fn grid(n: usize, m: usize) -> Vec<(f64, f64)> {
    let at = |lo: f64, hi: f64, k: usize, n: usize| {
        if k + 1 == n {
            hi
        } else {
            lo + (hi - lo) * (k as f64 / (n - 1) as f64)
        }
    };
    (0..m)
        .flat_map(|j| (0..n).map(move |i| (at(-0.25, 2.5, i, n), at(0.0, 1.0, j, m))))
        .collect()
}

#[test]
fn upright_branch_matches_an_independent_adaptive_reference() {
    use sleigh_roll::analysis::source::{EquationSource, SleighSource};
    let body = body();
    let source = EquationSource::Sleigh(SleighSource { body, xi_bar: None });
    let opts = FullOptions {
        settle: false,
        orbits: false,
        ..FullOptions::default()
    };
    let (mut upright, mut worst_mult, mut worst_y0, mut worst_psi) = (0, 0.0f64, 0.0f64, 0.0f64);
    let (mut worst_large, mut worst_all) = (0.0f64, 0.0f64);
    for (d, e) in grid(20, 10) {
        let Ok(p) = source.at(d, e) else { continue };
        let a = analyse(&body, &p, &opts).unwrap();
        let Ok(o) = a.orbit else { continue };
        let ph = p.physical.as_ref().unwrap();
        let body_p = body.with_c_psi(ph.c_psi);
        let r = reference::orbit(&body_p, ph.gait, o.y0);
        assert!(
            r.residual < 1e-11,
            "reference did not close at ({d}, {e}): {:e}",
            r.residual
        );
        let rel_mult = (o.max_abs - r.max_abs).abs() / r.max_abs;
        // Every multiplier: 1e-7 relative, 1e-9 absolute below 1e-2.
        let mult_err = (0..4).fold(0.0f64, |m, i| {
            let (a, b) = (o.multipliers[i].norm(), r.multipliers[i].norm());
            let err = if b < 1e-2 {
                (a - b).abs() / 1e-2
            } else {
                (a - b).abs() / b
            };
            m.max(err)
        });
        let scale = [
            2.0 * ph.gait.omega * body.params.b,
            2.0 * ph.gait.omega,
            2.0 * ph.gait.omega,
            1.0,
        ];
        let y0_err = (0..4).fold(0.0f64, |m, i| m.max((o.y0[i] - r.y0[i]).abs() / scale[i]));
        let psi_err = (o.max_abs_psi - r.max_abs_psi).abs() / r.max_abs_psi.max(1e-3);
        eprintln!(
            "({d:.4}, {e:.4}) |psi| {:.4} max|mult| {:.8} ref {:.8}: rel {rel_mult:.1e}, mults {mult_err:.1e}, y0 {y0_err:.1e}, max|psi| {psi_err:.1e} ({} steps, check {:.1e})",
            o.max_abs_psi, o.max_abs, r.max_abs, o.steps_per_period, o.step_check
        );
        if o.max_abs_psi < std::f64::consts::FRAC_PI_2 {
            upright += 1;
            worst_mult = worst_mult.max(rel_mult);
        } else {
            worst_large = worst_large.max(rel_mult);
        }
        worst_y0 = worst_y0.max(y0_err);
        worst_psi = worst_psi.max(psi_err);
        worst_all = worst_all.max(mult_err);
    }
    eprintln!(
        "{upright} upright orbits: worst max|mult| rel {worst_mult:e}; all orbits: y0 {worst_y0:e}, every multiplier {worst_all:e}, max|psi| {worst_psi:e}, large-roll max|mult| {worst_large:e}"
    );
    assert!(upright >= 30, "{upright}");
    assert!(worst_mult < 1e-6, "{worst_mult:e}");
    // Every orbit, large rolls included: y0, all multipliers and max |psi| within 1e-7.
    assert!(worst_y0 < 1e-7 && worst_psi < 1e-7 && worst_all < 1e-7 && worst_large < 1e-7);
}

/// The chart's full-model columns are the single point's at every reachable point of a whole
/// 20 x 10 grid (no neighbour seeding: each point depends on its own gait only), for the
/// default body and a heavier-damped one.
#[test]
fn chart_full_point_equals_the_single_point_on_a_whole_grid() {
    use sleigh_roll::analysis::chart::{ChartSpec, Layers, sweep};
    use sleigh_roll::analysis::source::{EquationSource, SleighSource};
    use std::sync::atomic::AtomicBool;
    for c_psi in [0.01, 0.05] {
        let body = Body::new(BodyParams {
            c_psi,
            ..BodyParams::default()
        })
        .unwrap();
        let source = EquationSource::Sleigh(SleighSource { body, xi_bar: None });
        let spec = ChartSpec {
            delta: (-0.25, 2.5),
            epsilon: (0.0, 1.0),
            n_delta: 20,
            n_epsilon: 10,
            layers: Layers {
                full: true,
                ..Layers::default()
            },
        };
        let chart = sweep(&spec, &source, &AtomicBool::new(false), None).unwrap();
        let mut reachable = 0;
        for p in &chart.points {
            let Ok(pe) = source.at(p.delta, p.epsilon) else {
                assert!(p.full.is_none());
                continue;
            };
            let Some(f) = p.full else { continue };
            reachable += 1;
            let a = analyse(&body, &pe, &FullOptions::default()).unwrap();
            let o = a.orbit.as_ref().ok();
            assert_eq!(f.class, o.map(|o| o.class), "({}, {})", p.delta, p.epsilon);
            assert_eq!(
                f.max_abs,
                o.map(|o| o.max_abs),
                "({}, {})",
                p.delta,
                p.epsilon
            );
            assert_eq!(f.agreement, a.agreement);
            assert_eq!(f.orbits, a.orbits.as_ref().unwrap().len());
            assert_eq!(f.settled, a.settled.unwrap().class);
        }
        assert!(reachable >= 180, "{reachable}");
    }
}

/// The upright branch does not depend on the continuation's steps in s: at the grid points of
/// the default 20 x 10 window next to folds of the branch (where the branch rolls towards
/// pi/2 and longer steps, or correctors allowed more iterations, converged to an orbit of
/// another branch), the default steps give the orbit that steps of 1/128 to 1/32 give, or
/// both find no branch.
#[test]
fn the_upright_branch_does_not_depend_on_the_steps_in_s() {
    use sleigh_roll::analysis::source::{EquationSource, SleighSource};
    let fine = branch::Continuation {
        first_step: 1.0 / 128.0,
        max_step: 1.0 / 32.0,
    };
    let points = grid(20, 10);
    // (C_psi, delta index, epsilon index) on the 20 x 10 grid.
    let cases = [
        (0.01, 2, 1),
        (0.01, 3, 1),
        (0.01, 1, 2),
        (0.01, 1, 1),
        (0.01, 0, 2),
        (0.05, 1, 1),
        (0.05, 0, 1),
    ];
    let mut found = 0;
    for (c_psi, i, j) in cases {
        let body = Body::new(BodyParams {
            c_psi,
            ..BodyParams::default()
        })
        .unwrap();
        let (d, e) = points[j * 20 + i];
        let source = EquationSource::Sleigh(SleighSource { body, xi_bar: None });
        let p = source.at(d, e).unwrap();
        let ph = p.physical.as_ref().unwrap();
        let body_p = body.with_c_psi(ph.c_psi);
        let hb = orbit::harmonic_start(ph.gait, &ph.limit_cycle, &p.equation);
        let opts = OrbitOptions {
            steps_per_period: orbit::steps_for(&body_p, ph.gait, &[hb], 64),
            ..OrbitOptions::default()
        };
        let coarse = branch::continue_branch(&body_p, ph.gait, &opts);
        let reference = branch::continue_branch_with(&body_p, ph.gait, &opts, &fine);
        match (&coarse, &reference) {
            (Ok(a), Ok(b)) => {
                found += 1;
                let d0 = orbit::distance(&a.orbit.y0, &b.orbit.y0, ph.gait.omega, body.params.b);
                let rel = (a.orbit.max_abs - b.orbit.max_abs).abs() / b.orbit.max_abs;
                eprintln!(
                    "C_psi {c_psi} ({d:.4}, {e:.4}): max|mult| {:.6} vs {:.6}, y0 {d0:.1e}",
                    a.orbit.max_abs, b.orbit.max_abs
                );
                assert!(d0 < 1e-6 && rel < 1e-6, "({d}, {e}): {d0:e}, {rel:e}");
            }
            (Err(_), Err(_)) => eprintln!("C_psi {c_psi} ({d:.4}, {e:.4}): no branch either way"),
            _ => panic!(
                "C_psi {c_psi} ({d}, {e}): default {:?} vs fine {:?}",
                coarse.as_ref().map(|b| b.orbit.max_abs),
                reference.as_ref().map(|b| b.orbit.max_abs)
            ),
        }
    }
    assert!(found >= 5, "{found}");
}

/// A capsized motion is followed on: at (0.1842, 0.1111) (default body, 20 x 10 grid) the
/// motion from the upright gait passes pi/2 in its first period, then settles on a stable
/// orbit (max |multiplier| 0.3152) that rolls 1.573 rad; the orbit set lists it from the
/// settled start, not reached, beside the branch (unstable-T 1.5149, 1.451 rad).
#[test]
fn a_capsized_motion_is_followed_to_the_orbit_it_settles_on() {
    use sleigh_roll::analysis::orbit_set::Start;
    use sleigh_roll::analysis::source::{EquationSource, SleighSource};
    let body = body();
    let source = EquationSource::Sleigh(SleighSource { body, xi_bar: None });
    let (d, e) = grid(20, 10)[20 + 3];
    let p = source.at(d, e).unwrap();
    let a = analyse(&body, &p, &FullOptions::default()).unwrap();
    let s = a.settled.unwrap();
    assert_eq!(s.class, SettledClass::Capsized);
    assert!(s.after_capsize, "{s:?}");
    let o = a.orbit.as_ref().unwrap();
    assert!((o.max_abs - 1.5149).abs() < 1e-3 && o.max_abs_psi < std::f64::consts::FRAC_PI_2);
    let set = a.orbits.unwrap();
    let found = set
        .orbits
        .iter()
        .find(|f| f.start == Start::Settled)
        .expect("the orbit the capsized motion settles on");
    assert!(
        (found.orbit.max_abs - 0.3152).abs() < 1e-3,
        "{}",
        found.orbit.max_abs
    );
    assert!(found.orbit.max_abs_psi > std::f64::consts::FRAC_PI_2);
    assert!(!found.reached && !found.branch && !found.upright);
}
