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
        assert!(!render_parts(&s, None).is_empty(), "{name}");
        if s.chart.layer.is_full() {
            continue;
        }
        assert_eq!(render_refusal(&s, None), None, "{name}");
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
    // The full model's layers count in the same budget, in RK8 steps: the `full-vs-reduced`
    // preset's 100 x 50 chart took 27 s of CPU (estimated 25 s), and is refused; on 10 x 5
    // points it is accepted (0.55 s of CPU at load 12).
    for grid in ["[100, 50]", "[400, 200]"] {
        let s = scenario("full-vs-reduced", &[&format!("chart.grid={grid}")]);
        let why = render_refusal(&s, None).expect("refused");
        assert!(
            why.contains("full-model chart")
                && why.contains("(the full model's part is the largest): lower chart.grid"),
            "{grid}: {why}"
        );
    }
    // With gravity 1e300 only 90 points are reachable, all on the window's edge epsilon = 0,
    // and they took 3 s of CPU: the estimate samples the edges too.
    let s = scenario("full-vs-reduced", &["body.gravity=1e300"]);
    let why = render_refusal(&s, None).expect("refused");
    assert!(why.contains("full-model chart 100x50"), "{why}");
    let s = scenario("full-vs-reduced", &["chart.grid=[10, 5]"]);
    assert_eq!(render_refusal(&s, None), None);
    let parts = render_parts(&s, None);
    assert!(
        parts
            .iter()
            .any(|p| p.full && p.what == "full-model readout")
            && parts
                .iter()
                .any(|p| p.full && p.what == "full-model chart 10x5"),
        "{parts:?}"
    );
}

/// `render --preset fig4a-periodic-damping --set body.b=100` took 1.2 s of CPU: the body
/// capsizes in the first period and spins at ~1000 rad/s, and the nonlinear run took 3.3e6
/// Dopri5 steps (it failed at its 1e6) where the Jacobian's rate at the start gave 3.3e4. The
/// estimate now sees the spin: the run is refused before any work, so the frame is within the
/// budget; at the default preset (2e3 rad a period, 3.4e5 steps counted) the trajectory is the
/// frame's largest part and `render` is refused naming it.
#[test]
fn a_capsizing_spin_counts_in_the_nonlinear_estimate() {
    use sleigh_roll::analysis::response::{NONLINEAR_MAX_STEPS, nonlinear_steps};
    use sleigh_roll::app::budget::render_refusal;
    let steps = |preset: &str| {
        let s = scenario(preset, &["body.b=100"]);
        let p = s
            .source()
            .unwrap()
            .at(s.cursor.delta, s.cursor.epsilon)
            .unwrap();
        let t = &s.trajectory;
        nonlinear_steps(&s.body().unwrap(), &p.physical.unwrap(), t.psi0, t.periods)
    };
    let fig4a = steps("fig4a-periodic-damping");
    assert!(
        fig4a > 3.3e6 && fig4a > NONLINEAR_MAX_STEPS as f64,
        "{fig4a}"
    );
    assert_eq!(
        render_refusal(&scenario("fig4a-periodic-damping", &["body.b=100"]), None),
        None
    );
    let default = steps("default");
    assert!(default > 3.4e5, "{default}");
    let why = render_refusal(&scenario("default", &["body.b=100"]), None).expect("refused");
    assert!(
        why.contains("trajectory of 20 periods")
            && why.ends_with("lower trajectory.periods (or body.c_psi)"),
        "{why}"
    );
}

/// `floquet --model full` is estimated before any work from its RK8 steps a period at the
/// point: `fig3a-mathieu --set body.c_theta=100` (13168 steps a period) took 2.8 s of CPU and
/// is refused naming the fields; the presets' cursors are accepted.
#[test]
fn the_full_model_point_estimate_refuses_stiff_bodies_and_accepts_the_presets() {
    use sleigh_roll::app::budget::{full_point_refusal, full_point_steps};
    use sleigh_roll::app::preset;
    for name in preset::builtin_names() {
        let s = preset::load(name).unwrap();
        let Ok(p) = s.source().unwrap().at(s.cursor.delta, s.cursor.epsilon) else {
            continue;
        };
        assert_eq!(full_point_refusal(&s, &p), None, "{name}");
    }
    let s = scenario("fig3a-mathieu", &["body.c_theta=100"]);
    let p = s
        .source()
        .unwrap()
        .at(s.cursor.delta, s.cursor.epsilon)
        .unwrap();
    assert_eq!(full_point_steps(&s, &p), Some(13168.0));
    let why = full_point_refusal(&s, &p).expect("refused");
    assert!(
        why.starts_with("the full model at this point needs about")
            && why.contains("13168 RK8 steps a period")
            && why
                .contains("more than the budget of 10 s: lower body.c_psi, body.c_theta or body.h"),
        "{why}"
    );
    // Hill mode has no full model: nothing to estimate (the command refuses it as a usage).
    let s = scenario("hill", &[]);
    let p = s
        .source()
        .unwrap()
        .at(s.cursor.delta, s.cursor.epsilon)
        .unwrap();
    assert_eq!(full_point_steps(&s, &p), None);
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
