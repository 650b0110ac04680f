//! `sleigh-roll curves`.

use super::*;

/// Run the subcommand (the arguments are its flags).
#[allow(clippy::too_many_arguments)]
pub(super) fn run(
    global: &Global,
    epsilon_max: Option<f64>,
    samples: usize,
    n_max: u32,
    equation: crate::app::cli::EquationFlags,
) -> Result<()> {
    let (mut s, _) = super::super::scenario(global)?;
    equation.apply(&mut s)?;
    let e_max = epsilon_max.unwrap_or(s.chart.epsilon[1]);
    if e_max > MAX_EPSILON {
        return Err(usage(format!(
            "--epsilon-max must be in 0..={MAX_EPSILON} (got {e_max})"
        )));
    }
    let source = s.source()?;
    let advice = "higher epsilon, tongues and damping cost more: ask for fewer --samples, \
                  a lower --n-max or --epsilon-max";
    let cost = curves::curves_cost(&source, e_max, samples, n_max);
    if cost > CURVES_COMMAND_STEPS {
        anyhow::bail!(
            "the curves for --samples {samples} --n-max {n_max} --epsilon-max {e_max} would \
             take about {cost:.2e} Magnus steps, more than the work budget of \
             {CURVES_COMMAND_STEPS:e} ({advice})"
        );
    }
    let found =
        curves::transition_curves_within(&source, e_max, samples, n_max, CURVES_COMMAND_STEPS);
    if !found.complete {
        anyhow::bail!(
            "the curves for --samples {samples} --n-max {n_max} --epsilon-max {e_max} need \
             more than the work budget of {CURVES_COMMAND_STEPS:e} Magnus steps \
             ({advice})"
        );
    }
    let rows = found.points;
    let mut out = std::io::BufWriter::new(std::io::stdout().lock());
    writeln!(out, "n,side,epsilon,delta")?;
    for r in rows {
        writeln!(out, "{},{},{},{}", r.n, r.side.as_str(), r.epsilon, r.delta)?;
    }
    out.flush()?;
    Ok(())
}
