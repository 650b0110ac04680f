//! `sleigh-roll limit-cycle`.

use super::*;

/// Run the subcommand (the arguments are its flags).
#[allow(clippy::too_many_arguments)]
pub(super) fn run(global: &Global, amplitude: f64, omega: f64) -> Result<()> {
    let (s, _) = super::super::scenario(global)?;
    // The preset's body in any mode, with its C_psi or held mean damping.
    let sleigh = SleighSource {
        body: s.body()?,
        xi_bar: s.damping.map(|d| d.xi_bar),
    };
    let Some(ph) = sleigh
        .at_gait(Gait { amplitude, omega })
        .map_err(gait_error)?
        .physical
    else {
        anyhow::bail!("the forward map gave no physical point");
    };
    print_json(&PhysicalJson::new(
        ph.gait,
        ph.c_psi,
        &ph.limit_cycle,
        &ph.roll,
    ))
}
