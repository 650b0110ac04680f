//! `sleigh-roll chart`.

use super::*;

/// Run the subcommand (the arguments are its flags).
#[allow(clippy::too_many_arguments)]
pub(super) fn run(
    global: &Global,
    delta: Option<crate::app::cli::Window>,
    epsilon: Option<crate::app::cli::Window>,
    grid: Option<crate::app::cli::Grid>,
    layer: Vec<crate::app::cli::LayerArg>,
    stats: bool,
    shard: Option<crate::app::cli::Shard>,
    no_header: bool,
    axes: crate::app::cli::AxesFlags,
    equation: crate::app::cli::EquationFlags,
) -> Result<()> {
    let (mut s, _) = super::super::scenario(global)?;
    if let Some(w) = delta {
        s.chart.delta = [w.0, w.1];
    }
    if let Some(w) = epsilon {
        s.chart.epsilon = [w.0, w.1];
    }
    if let Some(g) = grid {
        s.chart.grid = [g.0, g.1];
    }
    // The window flags are checked like the preset's window (span, bounds).
    axes.apply(&mut s);
    equation.apply(&mut s)?;
    chart(&s, &layer, stats, shard, !no_header)
}
