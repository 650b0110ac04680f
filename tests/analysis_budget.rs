//! The reduced engine's work bounds: where a chart point stops being resolved (the measured
//! thresholds documented at `integrate::CHART_MAX_STEPS`), and that below them the chart's
//! class is `floquet`'s.

use sleigh_roll::analysis::floquet::{Class, floquet, stability};
use sleigh_roll::analysis::hill::HillEquation;
use sleigh_roll::analysis::integrate::CHART_TOLERANCE;

fn eq(xi0: f64, xi_cos: f64) -> HillEquation {
    HillEquation {
        delta: 0.7,
        epsilon: 1.0,
        xi0,
        xi_cos,
        ..HillEquation::default()
    }
}

#[test]
fn periodic_damping_is_resolved_up_to_the_documented_mean_damping() {
    // (xi_cos, first unresolved xi0 on a grid of step 10) as documented.
    for (xc, limit) in [
        (1.0, 2100.0),
        (10.0, 1200.0),
        (100.0, 710.0),
        (600.0, 540.0),
    ] {
        for k in 0..8 {
            let xi0 = limit * (0.5 + 0.06 * k as f64);
            let (max_abs, class) = stability(&eq(xi0, xc));
            let f = floquet(&eq(xi0, xc));
            assert_eq!(class, f.class, "xi_cos {xc} xi0 {xi0}");
            assert!(
                (max_abs / f.max_abs - 1.0).abs() < CHART_TOLERANCE,
                "xi_cos {xc} xi0 {xi0}: {max_abs} vs {}",
                f.max_abs
            );
        }
        let (_, class) = stability(&eq(limit + 20.0, xc));
        assert_eq!(
            class,
            Class::Unresolved,
            "xi_cos {xc}: the documented limit moved"
        );
    }
    // Without periodic damping the half period reaches further.
    let (_, class) = stability(&eq(3000.0, 0.0));
    assert_eq!(class, floquet(&eq(3000.0, 0.0)).class);
}

#[test]
fn the_curves_cost_estimate_bounds_the_work_of_every_preset() {
    use sleigh_roll::analysis::curves::{curves_cost, transition_curves_within};
    use sleigh_roll::app::preset;
    for name in preset::builtin_names() {
        let s = preset::load(name).unwrap();
        let Ok(src) = s.source() else { continue };
        let e_max = s.chart.epsilon[1];
        // The `curves` command's defaults.
        let (samples, n_max) = (11, 4);
        let cost = curves_cost(&src, e_max, samples, n_max);
        let c = transition_curves_within(&src, e_max, samples, n_max, f64::INFINITY);
        eprintln!(
            "{name} {samples}x{n_max}: estimate {cost:.3e}, spent {:.3e} (ratio {:.2})",
            c.steps,
            c.steps / cost
        );
        assert!(
            c.complete && c.steps <= cost,
            "{name}: {} > {cost}",
            c.steps
        );
    }
}
