//! `sleigh-roll floquet`.

use super::*;

/// Run the subcommand (the arguments are its flags).
#[allow(clippy::too_many_arguments)]
pub(super) fn run(
    global: &Global,
    model: crate::app::cli::FloquetModel,
    delta: Option<f64>,
    epsilon: Option<f64>,
    amplitude: Option<f64>,
    omega: Option<f64>,
    equation: crate::app::cli::EquationFlags,
) -> Result<()> {
    let (mut s, _) = super::super::scenario(global)?;
    equation.apply(&mut s)?;
    let p = resolve_point(&s, delta, epsilon, amplitude, omega)?;
    if model == super::super::FloquetModel::Full {
        // Bounded a priori: a point whose estimated work is over the budget is refused at once.
        if let Some(why) = crate::app::budget::full_point_refusal(&s, &p) {
            anyhow::bail!(why);
        }
        return super::super::full::floquet(&s, &p);
    }
    let eq = p.equation;
    let gait = p.physical.map(|ph| (ph.gait, ph.c_psi, ph.limit_cycle.u_c));
    let fl = floquet(&eq);
    let finite = fl.max_abs.is_finite() && fl.trace.is_finite() && fl.det.is_finite();
    if fl.class != Class::Overflow && !finite {
        anyhow::bail!(
            "the Floquet analysis at (delta = {}, epsilon = {}) gave a non-finite monodromy \
             (mean damping xi_bar = {}); not reporting it as a number",
            eq.delta,
            eq.epsilon,
            eq.xi_bar()
        );
    }
    print_json(&FloquetJson::new(s.mode, &eq, &fl, gait))
}
