//! The qualitative claims in the figure presets' comments, checked with the model's forward
//! map (gait -> limit cycle -> roll coefficients) and Floquet analysis. (The sleigh-mode chart
//! sweep through the inverse map is the analysis layer's; these checks do not need it.)

use sleigh_roll::analysis::floquet::{Class, floquet};
use sleigh_roll::analysis::hill::HillEquation;
use sleigh_roll::app::preset;
use sleigh_roll::model::body::Body;
use sleigh_roll::model::limit_cycle::{Gait, LimitCycle};
use sleigh_roll::model::roll::RollCoefficients;

/// Roll coefficients over a spread of gaits (A in N m, Omega in rad/s).
fn gaits(body: &Body) -> Vec<RollCoefficients> {
    let mut out = Vec::new();
    for i in 1..=30 {
        let omega = 0.2 + 0.05 * i as f64;
        for j in 1..=40 {
            let gait = Gait {
                amplitude: 0.03 * j as f64,
                omega,
            };
            let lc = LimitCycle::solve(body, gait).unwrap();
            out.push(RollCoefficients::compute(body, gait, &lc));
        }
    }
    out
}

#[test]
fn fig3_without_added_mass_the_damping_is_constant_and_fig3a_is_mathieu() {
    for (name, undamped) in [("fig3a-mathieu", true), ("fig3b-mathieu-damped", false)] {
        let s = preset::load(name).unwrap();
        let body = Body::new(s.body).unwrap();
        for r in gaits(&body) {
            assert_eq!(
                (r.xi_cos, r.xi_sin),
                (0.0, 0.0),
                "{name}: xi(tau) not constant"
            );
            if undamped {
                assert_eq!(r.xi0, 0.0, "{name}");
            } else {
                assert!(r.xi0 > 0.0, "{name}: xi0 = {}", r.xi0);
            }
        }
    }
    // With xi = 0 the phase gamma is a time shift: the classic Mathieu chart.
    for gamma in [0.0, 1.0, -2.5] {
        let at = |delta, epsilon| {
            floquet(&HillEquation {
                gamma,
                ..HillEquation::mathieu(delta, epsilon)
            })
            .class
        };
        assert_eq!(at(0.25, 0.1), Class::UnstableTwoT);
        assert_eq!(at(0.5, 0.1), Class::Bounded);
        assert_eq!(at(1.0, 0.1), Class::UnstableT);
    }
}

#[test]
fn fig4_xi_bar_changes_sign_inside_the_window_and_its_negative_side_is_unstable() {
    for name in [
        "fig4a-periodic-damping",
        "fig4b-periodic-damping",
        "fig4c-periodic-damping",
    ] {
        let s = preset::load(name).unwrap();
        let body = Body::new(s.body).unwrap();
        let [d0, d1] = s.chart.delta;
        let [e0, e1] = s.chart.epsilon;
        let inside: Vec<RollCoefficients> = gaits(&body)
            .into_iter()
            .filter(|r| (d0..=d1).contains(&r.delta) && (e0..=e1).contains(&r.epsilon))
            .collect();
        let negative: Vec<_> = inside.iter().filter(|r| r.xi_bar() < 0.0).collect();
        let positive: Vec<_> = inside.iter().filter(|r| r.xi_bar() > 0.0).collect();
        assert!(
            negative.len() >= 10,
            "{name}: {} points with xi_bar < 0",
            negative.len()
        );
        assert!(
            positive.len() >= 10,
            "{name}: {} points with xi_bar > 0",
            positive.len()
        );
        for r in &negative {
            let f = floquet(&HillEquation::from_roll(r));
            assert!(f.class.is_unstable(), "{name}: {r:?} is {}", f.class);
        }
        // Right of the locus the roll is mostly stable.
        let stable = positive
            .iter()
            .filter(|r| floquet(&HillEquation::from_roll(r)).class == Class::Stable)
            .count();
        assert!(
            stable * 10 >= positive.len() * 8,
            "{name}: {stable}/{}",
            positive.len()
        );
    }
}

#[test]
fn fig2_cursor_is_the_point_of_the_papers_gait() {
    let s = preset::load("fig2-limit-cycle").unwrap();
    let body = Body::new(s.body).unwrap();
    let gait = Gait {
        amplitude: 0.103,
        omega: 0.77,
    };
    let r = RollCoefficients::compute(&body, gait, &LimitCycle::solve(&body, gait).unwrap());
    assert!((r.delta - s.cursor.delta).abs() < 1e-12);
    assert!((r.epsilon - s.cursor.epsilon).abs() < 1e-12);
}

// ---- Through the scenario's own point source and chart sweep (inverse map per point). ----

use sleigh_roll::analysis::chart::{Chart, ChartSpec};
use sleigh_roll::app::scenario::Scenario;
use std::sync::atomic::AtomicBool;

/// The preset's chart at a reduced grid.
fn reduced_chart(s: &Scenario, n_delta: usize, n_epsilon: usize) -> Chart {
    let spec = ChartSpec {
        n_delta,
        n_epsilon,
        ..s.chart_spec()
    };
    s.chart(&spec, &AtomicBool::new(false)).unwrap()
}

#[test]
fn every_builtin_preset_renders_a_reduced_chart_without_nan() {
    for info in preset::builtin() {
        let s = preset::load(&info.name).unwrap();
        let chart = reduced_chart(&s, 20, 10);
        assert_eq!(chart.points.len(), 200, "{}", info.name);
        let mut reachable = 0;
        for p in &chart.points {
            match p.max_abs {
                Some(m) => {
                    reachable += 1;
                    assert!(m.is_finite() && m >= 0.0, "{}: {p:?}", info.name);
                    assert_ne!(p.class, Class::Unreachable, "{}: {p:?}", info.name);
                }
                None => assert_eq!(p.class, Class::Unreachable, "{}: {p:?}", info.name),
            }
            for v in [p.xi_bar, p.forcing, p.amplitude].into_iter().flatten() {
                assert!(v.is_finite(), "{}: {p:?}", info.name);
            }
        }
        // Most of every window is reachable (only a corner at delta < 0 is not).
        assert!(reachable >= 150, "{}: {reachable}/200 reachable", info.name);
    }
}

#[test]
fn fig3a_through_the_inverse_map_is_the_mathieu_chart() {
    let s = preset::load("fig3a-mathieu").unwrap();
    let pts = s.source().unwrap();
    let at = |d, e| {
        let p = pts.at(d, e).unwrap();
        // The inverse map lands exactly on the requested point.
        assert!((p.equation.delta - d).abs() < 1e-9 && (p.equation.epsilon - e).abs() < 1e-9);
        floquet(&p.equation).class
    };
    assert_eq!(at(0.25, 0.1), Class::UnstableTwoT);
    assert_eq!(at(0.5, 0.1), Class::Bounded);
    assert_eq!(at(1.0, 0.1), Class::UnstableT);
    // Same classes as the pure Mathieu equation over a grid (gamma is only a time shift here).
    let chart = reduced_chart(&s, 23, 11);
    let mut compared = 0;
    for p in chart.points.iter().filter(|p| p.max_abs.is_some()) {
        let m = floquet(&HillEquation::mathieu(p.delta, p.epsilon));
        assert_eq!(p.class, m.class, "{p:?}");
        assert!((p.max_abs.unwrap() - m.max_abs).abs() <= 1e-6 * m.max_abs.max(1.0));
        compared += 1;
    }
    assert!(compared > 200, "{compared}");
}

#[test]
fn fig3b_damping_lifts_the_tongues_off_the_axis() {
    let s = preset::load("fig3b-mathieu-damped").unwrap();
    let pts = s.source().unwrap();
    let class = |d, e| floquet(&pts.at(d, e).unwrap().equation).class;
    // Between the tongues the damped roll is asymptotically stable ...
    assert_eq!(class(0.5, 0.1), Class::Stable);
    assert_eq!(class(1.6, 0.1), Class::Stable);
    // ... and at the bottom of the first tongue too (it no longer touches epsilon = 0; with
    // this body its tip is near epsilon = 1.2, hence the preset's window epsilon [0, 3]) ...
    assert_eq!(class(0.25, 0.001), Class::Stable);
    assert_eq!(class(0.25, 1.0), Class::Stable);
    // ... while high enough in it, inside the window, the roll is still unstable.
    assert_eq!(class(0.25, 2.0), Class::UnstableTwoT);
    assert!(s.chart.epsilon[1] > 2.0);
}

#[test]
fn fig4_chart_xi_bar_layer_changes_sign_and_its_negative_side_is_unstable() {
    for name in [
        "fig4a-periodic-damping",
        "fig4b-periodic-damping",
        "fig4c-periodic-damping",
    ] {
        let s = preset::load(name).unwrap();
        let chart = reduced_chart(&s, 30, 20);
        let xi: Vec<_> = chart
            .points
            .iter()
            .filter_map(|p| p.xi_bar.map(|x| (x, p)))
            .collect();
        let neg: Vec<_> = xi.iter().filter(|(x, _)| *x < 0.0).collect();
        let pos = xi.iter().filter(|(x, _)| *x > 0.0).count();
        assert!(
            neg.len() >= 10 && pos >= 10,
            "{name}: {} < 0, {pos} > 0",
            neg.len()
        );
        for (x, p) in &neg {
            assert!(p.class.is_unstable(), "{name}: xi_bar = {x} at {p:?}");
        }
    }
}

#[test]
fn fig5_the_mean_damping_is_held_at_every_point() {
    for (name, target) in [
        ("fig5a-mean-damping-0", 0.0),
        ("fig5b-mean-damping-0.2", 0.2),
    ] {
        let s = preset::load(name).unwrap();
        let pts = s.source().unwrap();
        let body = Body::new(s.body).unwrap();
        let mut c_psis = Vec::new();
        for d in [0.1, 0.25, 0.7, 1.0, 2.0] {
            for e in [0.05, 0.3, 0.9] {
                let p = pts.at(d, e).unwrap();
                assert!(
                    (p.equation.xi_bar() - target).abs() < 1e-12,
                    "{name} {d} {e}"
                );
                // Independently: the forward map at the solved gait and C_psi gives the same point.
                let ph = p.physical.unwrap();
                let fwd = sleigh_roll::model::inverse::forward(&body.with_c_psi(ph.c_psi), ph.gait)
                    .unwrap();
                assert!((fwd.roll.delta - d).abs() < 1e-8 && (fwd.roll.epsilon - e).abs() < 1e-8);
                assert!(
                    (fwd.roll.xi_bar() - target).abs() < 1e-9,
                    "{name}: {}",
                    fwd.roll.xi_bar()
                );
                c_psis.push(ph.c_psi);
            }
        }
        // C_psi really varies from point to point.
        let (lo, hi) = c_psis
            .iter()
            .fold((f64::MAX, f64::MIN), |(a, b), &c| (a.min(c), b.max(c)));
        assert!(hi - lo > 1e-4, "{name}: C_psi in [{lo}, {hi}]");
    }
    // xi_bar = 0: Mathieu-like, bounded (not decaying) between the tongues, which still reach
    // down to the axis.
    let s = preset::load("fig5a-mean-damping-0").unwrap();
    let pts = s.source().unwrap();
    assert_eq!(
        floquet(&pts.at(0.6, 0.1).unwrap().equation).class,
        Class::Bounded
    );
    assert!(
        floquet(&pts.at(0.25, 0.05).unwrap().equation)
            .class
            .is_unstable()
    );
    // xi_bar = 0.2: the point between the first tongues is asymptotically stable, and the
    // first tongue (delta = 1/4) is unstable at moderate epsilon.
    let s = preset::load("fig5b-mean-damping-0.2").unwrap();
    let pts = s.source().unwrap();
    assert_eq!(
        floquet(&pts.at(0.6, 0.1).unwrap().equation).class,
        Class::Stable
    );
    assert!(
        floquet(&pts.at(0.25, 0.5).unwrap().equation)
            .class
            .is_unstable()
    );
}

#[test]
fn fig7_forcing_layer_is_finite_and_peaks_near_a_quarter() {
    for name in [
        "fig7-forcing-coefficient",
        "fig7-forcing-coefficient-xi-bar-0.2",
    ] {
        let s = preset::load(name).unwrap();
        let pts = s.source().unwrap();
        let forcing = |d: f64| {
            let eq = pts.at(d, 0.2).unwrap().equation;
            let v = sleigh_roll::analysis::response::forcing_coefficient(&eq).unwrap();
            // Independent: the definition |C1| / |4 delta - 1| with |C1| = hypot(c1, s1).
            let c1 = eq.forcing.c1.hypot(eq.forcing.s1);
            assert!((v - c1 / (4.0 * d - 1.0).abs()).abs() <= 1e-12 * v.max(1.0));
            v
        };
        let near = forcing(0.26);
        assert!(
            near > 10.0 * forcing(0.7),
            "{name}: {near} vs {}",
            forcing(0.7)
        );
        assert!(near > 10.0 * forcing(2.0), "{name}");
        let chart = reduced_chart(&s, 20, 10);
        assert!(chart.points.iter().any(|p| p.forcing.is_some()));
    }
}

#[test]
fn fig9_amplitude_layer_is_large_near_a_quarter_with_mean_damping() {
    let s = preset::load("fig9-response-amplitude-xi-bar-0.2").unwrap();
    let pts = s.source().unwrap();
    let amp = |d: f64, e: f64| {
        sleigh_roll::analysis::response::steady_amplitude(&pts.at(d, e).unwrap().equation)
    };
    let far = amp(1.5, 0.05).expect("stable far from the tongues");
    let near = amp(0.2, 0.05).expect("stable just left of the first tongue");
    assert!(near > 3.0 * far, "near {near} far {far}");
    let chart = reduced_chart(&s, 20, 10);
    let amps: Vec<f64> = chart.points.iter().filter_map(|p| p.amplitude).collect();
    assert!(amps.len() >= 20 && amps.iter().all(|a| a.is_finite() && *a >= 0.0));
}

#[test]
fn fig9_with_zero_mean_damping_shows_the_large_response_around_a_quarter() {
    // xi_bar = 0: no point is asymptotically stable, but the 4 pi-periodic response exists
    // wherever M(4 pi) - I is invertible, and the layer shows it (not attracting).
    let s = preset::load("fig9-response-amplitude").unwrap();
    let chart = reduced_chart(&s, 28, 6);
    let defined: Vec<_> = chart
        .points
        .iter()
        .filter(|p| p.amplitude.is_some())
        .collect();
    assert!(defined.len() * 2 > chart.points.len(), "{}", defined.len());
    assert!(defined.iter().all(|p| p.amplitude.unwrap().is_finite()));
    assert!(
        defined
            .iter()
            .all(|p| p.amplitude_attracting == Some(false))
    );
    // Independent check at two points: the periodic orbit by time stepping,
    // x0 = (I - M_{4 pi})^{-1} p, then max |psi| over 4 pi.
    let pts = s.source().unwrap();
    let amp = |d: f64| {
        let eq = pts.at(d, 0.01).unwrap().equation;
        let r = sleigh_roll::analysis::response::forced_response(&eq).expect("exists");
        let rk4 = sleigh_roll::analysis::response::periodic_amplitude_rk4(&eq).unwrap();
        assert!(
            (r.amplitude - rk4).abs() < 1e-4 * rk4,
            "{d}: {} vs {rk4}",
            r.amplitude
        );
        r.amplitude
    };
    let (near, far) = (amp(0.23), amp(1.5));
    assert!(near > 5.0 * far, "near {near} far {far}");
    // In the chart: the median amplitude around delta = 1/4 (0.1 ..= 0.4) is several times the
    // median far from it (1.2 ..= 2), over epsilon in (0, 0.5]. (Near the transition curves it
    // grows without bound: there M(4 pi) - I is nearly singular.)
    let median = |lo: f64, hi: f64| {
        let mut v: Vec<f64> = chart
            .points
            .iter()
            .filter(|p| p.epsilon > 0.0 && p.epsilon <= 0.5 && p.delta >= lo && p.delta <= hi)
            .filter_map(|p| p.amplitude)
            .collect();
        assert!(v.len() >= 6, "{lo}..{hi}: {}", v.len());
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let (near, far) = (median(0.1, 0.4), median(1.2, 2.0));
    assert!(near > 5.0 * far, "median near 1/4 {near}, far {far}");
}
