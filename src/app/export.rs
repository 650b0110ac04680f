//! The explorer's export: the chart as CSV (`sleigh-roll chart` columns, with the shown layer)
//! and SVG (`sleigh-roll figure`'s drawing), and one CSV per shown trajectory model
//! (`sleigh-roll simulate` columns), from what is on screen (nothing is recomputed); written
//! atomically, never over an existing file unless forced.

use crate::app::tui::update::{Event, ExportRequest};

/// The export targets of a request with their contents: the chart CSV (`sleigh-roll
/// chart` columns, with the shown layer) and one CSV per shown trajectory model
/// (`sleigh-roll simulate` columns).
pub fn export_files(req: &ExportRequest) -> Result<Vec<(String, Vec<u8>)>, String> {
    use crate::app::csv;
    use crate::app::scenario::TrajectoryModel as M;
    let e = |e: std::io::Error| e.to_string();
    let mut files = Vec::new();
    let mut chart = Vec::new();
    let (x, y) = req.scenario.axes();
    csv::write_chart_axes(
        &mut chart,
        (x.name(), y.name()),
        &req.chart.points,
        &[req.scenario.chart.layer],
        true,
    )
    .map_err(e)?;
    files.push((format!("{}-chart.csv", req.stem), chart));
    files.push((format!("{}-chart.svg", req.stem), chart_svg(req)?));
    let t = &req.trajectory;
    for m in &req.scenario.trajectory.models {
        let mut buf = Vec::new();
        let name = match m {
            M::Homogeneous | M::Forced => {
                let (tr, name) = if *m == M::Homogeneous {
                    (&t.homogeneous, "homogeneous")
                } else {
                    (&t.forced, "forced")
                };
                let Some(tr) = tr else { continue };
                csv::write_roll(&mut buf, tr).map_err(e)?;
                name
            }
            M::Nonlinear => {
                let Some(Ok(n)) = &t.nonlinear else { continue };
                csv::write_nonlinear(&mut buf, &n.roll, &n.t, &n.u, &n.theta_dot).map_err(e)?;
                "nonlinear"
            }
        };
        files.push((format!("{}-{name}.csv", req.stem), buf));
    }
    Ok(files)
}

/// The SVG figure of the chart on screen (`sleigh-roll figure`'s drawing at its default
/// size, from the computed chart and curves: nothing is recomputed).
fn chart_svg(req: &ExportRequest) -> Result<Vec<u8>, String> {
    use crate::app::figure::{self, FigureData, FigureOptions, Format, Kind, Series};
    let c = &req.chart;
    let mut spec = req.scenario.chart_spec();
    spec.delta = c.delta;
    spec.epsilon = c.epsilon;
    spec.n_delta = c.n_delta;
    spec.n_epsilon = c.n_epsilon;
    let chart = crate::analysis::chart::Chart {
        spec,
        points: c.points.clone(),
        elapsed: std::time::Duration::ZERO,
        threads: 1,
    };
    // One polyline per tongue side, in the order the curves were traced (by epsilon).
    let curves = req.curves.as_ref().map(|samples| {
        let mut keys: Vec<(u32, bool)> = samples.iter().map(|c| (c.n, c.hi)).collect();
        keys.sort_unstable();
        keys.dedup();
        keys.into_iter()
            .map(|(n, hi)| {
                let mut pts: Vec<_> = samples
                    .iter()
                    .filter(|c| c.n == n && c.hi == hi)
                    .map(|c| (c.epsilon, c.at))
                    .collect();
                pts.sort_by(|a, b| a.0.total_cmp(&b.0));
                Series {
                    label: format!("n = {n} {}", if hi { "hi" } else { "lo" }),
                    points: pts.into_iter().map(|(_, at)| at).collect(),
                }
            })
            .collect()
    });
    let mut fig = figure::chart_figure_of(&req.scenario, chart, curves, Some(req.cursor));
    // Sharp boundaries where that is cheap: the reduced model's layers are evaluated again
    // near their boundaries, as `figure` does (a fraction of a second); on the full model's
    // layers, which would cost up to twice the chart's full-model points again, the
    // boundaries stay at the middle of the cell edges and the figure says so.
    if fig.layer.is_full() {
        fig.notes.push(
            "class boundaries drawn at the middle of the cell edges (sleigh-roll figure \
             locates them)"
                .into(),
        );
    } else if let Ok(plane) = crate::app::axes::Plane::new(&req.scenario) {
        figure::sharpen(&mut fig, &plane, figure::DEFAULT_SIZE);
    }
    let data = FigureData::Chart(fig);
    let title = std::path::Path::new(&req.stem)
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| req.stem.clone());
    let opts = FigureOptions {
        kind: Kind::Chart,
        size: figure::DEFAULT_SIZE,
        // The file stem as it is (no subscript markup).
        title: req.scenario.title_or(&figure::font::escape(&title)),
        subtitle: req.scenario.caption.clone(),
        ..FigureOptions::default()
    };
    figure::render(&data, &opts, Format::Svg).map_err(|e| e.to_string())
}

/// Write the export atomically; never overwrite unless `force` (then ask first).
pub fn export(req: &ExportRequest) -> Event {
    let files = match export_files(req) {
        Ok(f) => f,
        Err(e) => return Event::Exported(Err(e)),
    };
    if !req.force {
        let existing: Vec<String> = files
            .iter()
            .filter(|(p, _)| std::path::Path::new(p).exists())
            .map(|(p, _)| p.clone())
            .collect();
        if !existing.is_empty() {
            return Event::ExportExists(existing);
        }
    }
    let mut written = Vec::new();
    for (path, bytes) in &files {
        if let Err(e) =
            crate::app::preset::write_atomic(std::path::Path::new(path), bytes, req.force)
        {
            return Event::Exported(Err(e.to_string()));
        }
        written.push(path.clone());
    }
    Event::Exported(Ok(written))
}
