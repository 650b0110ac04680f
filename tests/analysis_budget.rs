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

fn scenario(preset: &str, sets: &[&str]) -> sleigh_roll::app::scenario::Scenario {
    let s = sleigh_roll::app::preset::load(preset).unwrap();
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    sleigh_roll::app::preset::apply_set(&s, &sets).unwrap()
}

#[test]
fn the_render_estimate_accepts_every_preset_and_refuses_the_known_offenders() {
    use sleigh_roll::app::budget::{render_parts, render_refusal};
    use sleigh_roll::app::preset;
    for name in preset::builtin_names() {
        let s = preset::load(name).unwrap();
        assert_eq!(render_refusal(&s, None), None, "{name}");
        assert!(!render_parts(&s, None).is_empty(), "{name}");
    }
    // `render --set body.c_psi=2` took 5.6-6.8 s (1024 Magnus steps at every chart point, the
    // curves' whole budget); a 2000 x 2000 grid is 200 default charts.
    for (sets, knob) in [
        (&["body.c_psi=2"][..], "lower chart.grid"),
        (&["body.c_psi=2"][..], "body.c_psi"),
        (&["chart.grid=[2000, 2000]"][..], "lower chart.grid"),
    ] {
        let why = render_refusal(&scenario("default", sets), None).expect("refused");
        assert!(
            why.starts_with("this frame needs about")
                && why.contains("more than the budget of 0.65 s")
                && why.contains(knob),
            "{sets:?}: {why}"
        );
    }
    let why = render_refusal(
        &scenario("full-vs-reduced", &["chart.grid=[400, 200]"]),
        None,
    )
    .expect("refused");
    assert!(
        why.contains("for the full model: lower chart.grid"),
        "{why}"
    );
}

#[test]
fn the_nonlinear_estimate_refuses_stiff_and_long_runs_and_accepts_the_presets() {
    use sleigh_roll::analysis::response::{NONLINEAR_MAX_STEPS, nonlinear_steps};
    use sleigh_roll::app::preset;
    let budget = NONLINEAR_MAX_STEPS as f64;
    for name in preset::builtin_names() {
        let s = preset::load(name).unwrap();
        let Ok(src) = s.source() else { continue };
        let Ok(p) = src.at(s.cursor.delta, s.cursor.epsilon) else {
            continue;
        };
        let Some(ph) = p.physical else { continue };
        let body = s.body().unwrap();
        let steps = nonlinear_steps(&body, &ph, s.trajectory.psi0, s.trajectory.periods);
        assert!(steps < 0.1 * budget, "{name}: {steps}");
    }
    // At the default point: C_psi = 1000 took 24 s for 20 periods; 10000 periods ~5e6 steps.
    let at = |sets: &[&str], periods| {
        let s = scenario("default", sets);
        let p = s.source().unwrap().at(0.7, 0.02).unwrap();
        nonlinear_steps(&s.body().unwrap(), &p.physical.unwrap(), 0.01, periods)
    };
    assert!(at(&["body.c_psi=1000"], 20) > budget);
    assert!(at(&[], 10_000) > budget);
    assert!(at(&[], 500) < budget);
    // The stability limit of Dopri5 (2 pi / 3.3 steps per unit rate a period): C_psi = 1000
    // has a mean damping of 2.3e5, 4.5e5 steps a period counted.
    let per_period = at(&["body.c_psi=1000"], 1);
    assert!((4.5e5..1e6).contains(&per_period), "{per_period}");
}

#[test]
fn the_curves_command_refuses_its_known_offender_from_the_estimate() {
    use sleigh_roll::analysis::curves::curves_cost;
    // `curves --set body.c_psi=2` worked 9.3 s, then refused; the command's budget is 3e7.
    let s = scenario("default", &["body.c_psi=2"]);
    let cost = curves_cost(&s.source().unwrap(), s.chart.epsilon[1], 11, 4);
    assert!(cost > 3e7, "{cost}");
}
