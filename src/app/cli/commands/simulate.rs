//! `sleigh-roll simulate`.

use super::*;

/// Run the subcommand (the arguments are its flags).
#[allow(clippy::too_many_arguments)]
pub(super) fn run(
    global: &Global,
    model: crate::app::cli::ModelArg,
    delta: Option<f64>,
    epsilon: Option<f64>,
    amplitude: Option<f64>,
    omega: Option<f64>,
    periods: Option<u32>,
    psi0: Option<f64>,
    psidot0: Option<f64>,
    samples_per_period: usize,
    equation: crate::app::cli::EquationFlags,
) -> Result<()> {
    let (mut s, _) = super::super::scenario(global)?;
    equation.apply(&mut s)?;
    let periods = periods.unwrap_or(s.trajectory.periods);
    let rows = u64::from(periods) * samples_per_period as u64;
    if rows > MAX_SIMULATE_ROWS {
        return Err(usage(format!(
            "--periods x --samples-per-period must be at most {MAX_SIMULATE_ROWS} \
             (got {periods} x {samples_per_period} = {rows})"
        )));
    }
    let columns: u64 = if model == ModelArg::Nonlinear { 6 } else { 3 };
    let bytes = (rows + 2) * columns * (crate::app::csv::NUMBER_BYTES as u64 + 1);
    if bytes > MAX_SIMULATE_BYTES {
        return Err(usage(format!(
            "the output of --periods {periods} x --samples-per-period {samples_per_period} \
             could reach {bytes} bytes, more than the cap of {MAX_SIMULATE_BYTES}: ask for \
             fewer --periods or --samples-per-period"
        )));
    }
    let psi0 = psi0.unwrap_or(s.trajectory.psi0);
    let psidot0 = psidot0.unwrap_or(s.trajectory.psidot0);
    let point = resolve_point(&s, delta, epsilon, amplitude, omega)?;
    if model != ModelArg::Nonlinear {
        let steps = response::simulate_steps(&point.equation, periods, samples_per_period);
        if steps > response::SIMULATE_MAX_STEPS {
            anyhow::bail!(
                "this run needs {steps:.3e} RK4 steps, more than the work budget of \
                 {:e} (the point's roll is fast: strong damping or stiffness needs small \
                 steps): ask for fewer --periods or --samples-per-period",
                response::SIMULATE_MAX_STEPS
            );
        }
    }
    if model == ModelArg::Nonlinear
        && let Some(ph) = &point.physical
    {
        let steps = response::nonlinear_steps(&s.body()?, ph, psi0, periods);
        if steps > response::NONLINEAR_MAX_STEPS as f64 {
            anyhow::bail!(
                "this run needs about {steps:.2e} Dopri5 steps, more than the work budget of \
                 {:e} (the full sleigh's fastest rate here is {:.3e} per unit tau: strong \
                 damping or stiffness needs small steps; a mean damping below -6 drives the \
                 roll without bound): lower --periods or body.c_psi",
                response::NONLINEAR_MAX_STEPS as f64,
                response::nonlinear_rate(&s.body()?, ph, psi0),
            );
        }
    }
    let mut out = std::io::BufWriter::new(std::io::stdout().lock());
    match model {
        ModelArg::Homogeneous | ModelArg::Forced => {
            let m = if model == ModelArg::Forced {
                ResponseModel::Forced
            } else {
                ResponseModel::Homogeneous
            };
            let tr = response::simulate(
                &point.equation,
                m,
                psi0,
                psidot0,
                periods,
                samples_per_period,
            );
            crate::app::csv::write_roll(&mut out, &tr)?;
            if tr.tau.len() < periods as usize * samples_per_period + 1 {
                out.flush()?;
                let tau = tr.tau.last().copied().unwrap_or(0.0);
                if tr.tau.len() <= 1 {
                    anyhow::bail!(
                        "the roll left the floating point range in the first step: the \
                         initial state (psi0 = {psi0:e}, psidot0 = {psidot0:e}) is too large"
                    );
                }
                anyhow::bail!(
                    "the roll grew beyond floating point range at tau = {tau} (the point is strongly unstable)"
                );
            }
        }
        ModelArg::Nonlinear => {
            let Some(ph) = point.physical else {
                anyhow::bail!("--model nonlinear simulates the physical sleigh: sleigh mode only");
            };
            let body = s.body()?;
            let tr = response::nonlinear(&body, &ph, psi0, psidot0, periods, samples_per_period)
                .with_context(|| {
                    format!(
                        "the nonlinear run failed (its work budget is {:e} Dopri5 steps: \
                         lower --periods or body.c_psi)",
                        response::NONLINEAR_MAX_STEPS as f64
                    )
                })?;
            crate::app::csv::write_nonlinear(&mut out, &tr.roll, &tr.t, &tr.u, &tr.theta_dot)?;
        }
    }
    out.flush()?;
    Ok(())
}
