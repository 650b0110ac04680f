//! `sleigh-roll figure`.

use super::*;

/// Run the subcommand (the arguments are its flags).
#[allow(clippy::too_many_arguments)]
pub(super) fn run(
    global: &Global,
    kind: crate::app::cli::FigureKindArg,
    layer: Option<crate::app::cli::FigureLayerArg>,
    px: crate::app::cli::PxSize,
    grid: Option<crate::app::cli::Grid>,
    title: Option<String>,
    log_y: bool,
    layout: Option<crate::app::cli::args::PanelLayout>,
    axes: crate::app::cli::AxesFlags,
    out: std::path::PathBuf,
) -> Result<()> {
    crate::app::atomic::remove_temporaries_on_signals()?;
    // `--preset A,B,C`: one panel per preset (a name that is itself a file stays whole).
    let names: Vec<String> = match &global.preset {
        Some(p) if p.contains(',') && !std::path::Path::new(p).exists() => {
            p.split(',').map(|n| n.trim().to_string()).collect()
        }
        _ => vec![global.preset.clone().unwrap_or_else(|| "default".into())],
    };
    if names.len() > figure::MAX_PANELS || names.iter().any(|n| n.is_empty()) {
        return Err(usage(format!(
            "--preset A,B,...: 1 to {} preset names, none empty",
            figure::MAX_PANELS
        )));
    }
    let mut scenarios = Vec::new();
    for name in &names {
        let g = Global {
            preset: Some(name.clone()),
            ..global.clone()
        };
        let (mut s, name) = super::super::scenario(&g)?;
        axes.apply(&mut s);
        if let Some(g) = grid {
            s.chart.grid = [g.0, g.1];
        }
        if let Some(l) = layer {
            s.chart.layer = match l {
                FigureLayerArg::Stability => LayerName::Stability,
                FigureLayerArg::MaxAbs => LayerName::MaxAbs,
                FigureLayerArg::XiBar => LayerName::XiBar,
                FigureLayerArg::Forcing => LayerName::Forcing,
                FigureLayerArg::Amplitude => LayerName::Amplitude,
            };
        }
        // Everything here comes from the command line: an invalid scenario is a usage
        // error.
        s.validate().map_err(usage)?;
        // A name standing in for a title is printed as it is (no subscript markup).
        let t = s.title_or(&figure::font::escape(&name));
        scenarios.push((s, t));
    }
    if let Some(l) = layout
        && l.0 * l.1 < scenarios.len()
    {
        return Err(usage(format!(
            "--layout {}x{} has room for {} panels, not {}",
            l.0,
            l.1,
            l.0 * l.1,
            scenarios.len()
        )));
    }
    let kind = match kind {
        FigureKindArg::Chart => Kind::Chart,
        FigureKindArg::Trajectory => Kind::Trajectory,
        FigureKindArg::Figure8 => Kind::Figure8,
    };
    // Bounded a priori: a chart figure whose estimated work is over the budget is refused at
    // once (nothing written).
    if kind == Kind::Chart
        && let Some(why) = crate::app::budget::figure_refusal(scenarios.iter().map(|(s, _)| s))
    {
        anyhow::bail!(why);
    }
    let one = scenarios.len() == 1;
    let opts = FigureOptions {
        kind,
        size: (px.0, px.1),
        title: match (&title, one) {
            (Some(t), _) => t.clone(),
            (None, true) => scenarios[0].1.clone(),
            (None, false) => String::new(),
        },
        subtitle: if one {
            scenarios[0].0.caption.clone()
        } else {
            String::new()
        },
        // The flag, or every preset's `figure.log_y`.
        log_y: log_y || scenarios.iter().all(|(s, _)| s.figure.log_y),
        layout: layout.map(|l| (l.0, l.1)),
    };
    if one {
        figure::write(&scenarios[0].0, &opts, &out)?;
    } else {
        figure::write_panels(&scenarios, &opts, &out)?;
    }
    eprintln!("wrote {}", out.display());
    Ok(())
}
