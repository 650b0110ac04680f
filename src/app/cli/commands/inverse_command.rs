//! `sleigh-roll inverse`.

use super::*;

/// Run the subcommand (the arguments are its flags).
#[allow(clippy::too_many_arguments)]
pub(super) fn run(global: &Global, delta: f64, epsilon: f64, xi_bar: Option<f64>) -> Result<()> {
    let (s, _) = super::super::scenario(global)?;
    scenario::check_point(delta, epsilon).map_err(usage)?;
    let body = s.body()?;
    let target = xi_bar.or(s.damping.map(|d| d.xi_bar));
    let p = match target {
        None => inverse::inverse(&body, delta, epsilon),
        Some(x) => inverse::inverse_with_xi_bar(&body, delta, epsilon, x),
    }?;
    print_json(&PhysicalJson::new(p.gait, p.c_psi, &p.limit_cycle, &p.roll))
}
