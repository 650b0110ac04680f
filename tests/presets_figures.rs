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
