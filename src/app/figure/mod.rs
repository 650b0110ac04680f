//! `sleigh-roll figure`: publication figures (SVG or PNG, drawn with plotters) of a scenario:
//! the stability chart (classes or a layer as a heat map, colour bar, transition curves, the
//! xi_bar = 0 locus, the cursor), the roll trajectory psi(tau) of each model, or the figure-8
//! limit cycle (u, thetadot), planar and rolling.
//!
//! This module computes what a figure shows ([`FigureData`]); `draw` turns it into pixels or
//! SVG with the embedded DejaVu Sans font (`font`), so a PNG looks the same on every machine.

pub mod boundary;
mod contour;
mod draw;
pub mod font;
mod palette;
pub mod scene;

pub use scene::{AMPLITUDE_CAP_RAD, Panel, Scene};

use crate::analysis::chart::{self, Cancelled, Chart, ChartPoint};
use crate::analysis::curves::{self, Side};
use crate::analysis::response::{self, ResponseModel};
use crate::app::axes::Plane;
use crate::app::scenario::{LayerName, Mode, Overlay, Scenario, ScenarioError, TrajectoryModel};
use std::path::Path;
use std::sync::atomic::AtomicBool;

/// What a figure shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Kind {
    /// The stability chart (or a layer) over the scenario's axes.
    #[default]
    Chart,
    /// psi(tau) of the scenario's trajectory models at the cursor.
    Trajectory,
    /// The (u, thetadot) limit cycle, planar and rolling (sleigh mode).
    Figure8,
}

/// The file format, from the output file's extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// Scalable vector graphics.
    Svg,
    /// A PNG bitmap.
    Png,
}

impl Format {
    /// `.svg` or `.png` (any case); None otherwise.
    pub fn of_path(path: &Path) -> Option<Format> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        match ext.as_str() {
            "svg" => Some(Format::Svg),
            "png" => Some(Format::Png),
            _ => None,
        }
    }
}

/// Default figure size, px.
pub const DEFAULT_SIZE: (u32, u32) = (1200, 800);

/// Smallest and largest accepted width / height, px.
pub const SIZE_RANGE: std::ops::RangeInclusive<u32> = 200..=8000;

/// Samples per period of the trajectory figures.
const SAMPLES_PER_PERIOD: usize = 48;

/// A figure request.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct FigureOptions {
    /// What is drawn.
    pub kind: Kind,
    /// Width and height, px (the SVG's nominal size).
    pub size: (u32, u32),
    /// Title (the preset's name, by default).
    pub title: String,
    /// A smaller line under the title (the preset's caption), may be empty.
    pub subtitle: String,
    /// Trajectories: log10 |psi| on the y axis (decay and growth are straight lines).
    pub log_y: bool,
    /// Panels in (rows, columns); None: side by side up to three, else two columns.
    pub layout: Option<(usize, usize)>,
}

/// Why a figure could not be made.
#[derive(Debug, thiserror::Error)]
pub enum FigureError {
    /// The scenario is invalid.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// The figure needs something the scenario does not have (e.g. figure8 in hill mode).
    #[error("{0}")]
    Unsupported(String),
    /// The requested size is outside [`SIZE_RANGE`].
    #[error("figure size {0}x{1} px: each side must be in {min}..={max}", min = SIZE_RANGE.start(), max = SIZE_RANGE.end())]
    Size(u32, u32),
    /// Drawing failed (plotters).
    #[error("drawing the figure failed: {0}")]
    Draw(String),
    /// The chart sweep was cancelled.
    #[error(transparent)]
    Cancelled(#[from] Cancelled),
    /// Writing the file failed.
    #[error("{path}: {error}")]
    Io {
        /// The output file.
        path: String,
        /// The I/O error.
        error: std::io::Error,
    },
}

/// A polyline in plot coordinates, with its legend label.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend text.
    pub label: String,
    /// Points (finite).
    pub points: Vec<(f64, f64)>,
}

/// Everything a chart figure shows.
#[derive(Debug, Clone)]
pub struct ChartFigure {
    /// The computed chart over the scenario's axes.
    pub chart: Chart,
    /// The layer shown.
    pub layer: LayerName,
    /// x and y axis labels with units.
    pub labels: (String, String),
    /// Transition curves, one polyline per tongue side (empty when not drawn).
    pub curves: Vec<Series>,
    /// Segments of the xi_bar = 0 locus.
    pub locus: Vec<[(f64, f64); 2]>,
    /// The cursor on the plane.
    pub cursor: Option<(f64, f64)>,
    /// Notes for overlays that cannot be drawn on these axes.
    pub notes: Vec<String>,
    /// Grid squares refined near class boundaries ([`refine`]); empty when not refined.
    pub refined: Vec<RefinedSquare>,
    /// Boundary crossings located by bisection on the drawn lattice ([`boundary::locate`];
    /// boxed: a chart figure is passed by value).
    pub crossings: Box<boundary::Crossings>,
}

/// A grid square between nodes (i, j) and (i + 1, j + 1), evaluated again on an
/// (n + 1) x (n + 1) sub-grid (its corners included) because its corners differ in category:
/// the boundary is drawn from the sub-grid, so it has no staircase of the coarse cells.
#[derive(Debug, Clone)]
pub struct RefinedSquare {
    /// The square's lower-left node.
    pub at: (usize, usize),
    /// Sub-squares per side.
    pub n: usize,
    /// The sub-grid's points, row-major from the lower-left corner ((n + 1)^2 of them).
    pub points: Vec<ChartPoint>,
}

/// Sub-squares per side of a refined square: 4 for the reduced model's layers (a 200 x 100 grid
/// at 1200 x 800 px has cells of about 4 x 6 px, so sub-cells of about one pixel), 2 for the full
/// model's (milliseconds a point).
pub fn refine_factor(layer: LayerName) -> usize {
    if layer.is_full() { 2 } else { 4 }
}

/// Most sub-grid points a refinement evaluates (beyond that the squares keep the coarse
/// marching squares, their crossings located by [`boundary::locate`]). On the full model's
/// layers the new points are at most [`boundary::full_cap`] of the grid (one a grid point).
pub const MAX_REFINE_POINTS: usize = 400_000;

/// The squares of `chart` whose corners differ in what the figure draws there (the category
/// of a categorical layer; on a continuous layer, a category such as unreachable against a
/// value), evaluated again on sub-grids of `n` sub-squares per side, in parallel.
pub fn refine(
    chart: &Chart,
    source: &dyn crate::analysis::source::GridSource,
    layer: LayerName,
    n: usize,
) -> Vec<RefinedSquare> {
    use rayon::prelude::*;
    let spec = &chart.spec;
    let (nx, ny) = (spec.n_delta, spec.n_epsilon);
    if n < 2 || nx < 2 || ny < 2 || chart.points.len() != nx * ny {
        return Vec::new();
    }
    let categorical = palette::layer_scale(layer).is_none();
    let key = |p: &ChartPoint| -> Option<&'static str> {
        match palette::category(p, layer) {
            Some((l, _)) => Some(l),
            None if p.class == crate::analysis::floquet::Class::Unreachable => Some("unreachable"),
            None if categorical => None,
            None => Some(""),
        }
    };
    let mut squares = Vec::new();
    for j in 0..ny - 1 {
        for i in 0..nx - 1 {
            let k0 = key(chart.point(i, j));
            if [(i + 1, j), (i, j + 1), (i + 1, j + 1)]
                .iter()
                .any(|&(a, b)| key(chart.point(a, b)) != k0)
            {
                squares.push((i, j));
            }
        }
    }
    let per = (n + 1) * (n + 1);
    let full_cap = layer.is_full() && squares.len() * (per - 4) > boundary::full_cap(nx * ny);
    if squares.is_empty() || squares.len() * per > MAX_REFINE_POINTS || full_cap {
        return Vec::new();
    }
    squares
        .par_iter()
        .map(|&(i, j)| {
            let (xa, xb) = (spec.delta_at(i), spec.delta_at(i + 1));
            let (ya, yb) = (spec.epsilon_at(j), spec.epsilon_at(j + 1));
            let mut points = Vec::with_capacity(per);
            for b in 0..=n {
                for a in 0..=n {
                    let corner = (a == 0 || a == n) && (b == 0 || b == n);
                    points.push(if corner {
                        *chart.point(i + a / n, j + b / n)
                    } else {
                        let x = xa + (xb - xa) * a as f64 / n as f64;
                        let y = ya + (yb - ya) * b as f64 / n as f64;
                        chart::evaluate(source, x, y, spec.layers)
                    });
                }
            }
            RefinedSquare {
                at: (i, j),
                n,
                points,
            }
        })
        .collect()
}

/// Everything a line figure (trajectory or figure-8) shows.
#[derive(Debug, Clone)]
pub struct LineFigure {
    /// x and y axis labels with units.
    pub labels: (String, String),
    /// The curves, with their legend labels.
    pub series: Vec<Series>,
    /// Notes (e.g. a model that cannot be drawn).
    pub notes: Vec<String>,
}

/// What a figure shows, ready to draw.
#[derive(Debug, Clone)]
pub enum FigureData {
    /// A chart.
    Chart(ChartFigure),
    /// Lines: psi(tau) or (u, thetadot).
    Lines(LineFigure),
}

/// Compute the figure of `scenario` (the chart sweep runs in parallel) to be drawn at
/// [`DEFAULT_SIZE`].
pub fn compute(scenario: &Scenario, kind: Kind) -> Result<FigureData, FigureError> {
    compute_at(scenario, kind, DEFAULT_SIZE)
}

/// Compute the figure of `scenario` to be drawn at `size` px (class boundaries are located to
/// a fraction of a pixel at that size, [`boundary`]).
pub fn compute_at(
    scenario: &Scenario,
    kind: Kind,
    size: (u32, u32),
) -> Result<FigureData, FigureError> {
    scenario.validate()?;
    Ok(match kind {
        Kind::Chart => FigureData::Chart(chart_figure(scenario, size)?),
        Kind::Trajectory => FigureData::Lines(trajectory_figure(scenario)?),
        Kind::Figure8 => FigureData::Lines(figure8(scenario)?),
    })
}

/// Draw `data` as `format` bytes.
pub fn render(
    data: &FigureData,
    opts: &FigureOptions,
    format: Format,
) -> Result<Vec<u8>, FigureError> {
    let panel = Panel {
        data: data.clone(),
        title: String::new(),
    };
    render_panels(std::slice::from_ref(&panel), opts, format)
}

/// The most panels one figure draws.
pub const MAX_PANELS: usize = 9;

/// The laid-out figure of `panels` (what [`render_panels`] paints; tests check it).
pub fn scene(panels: &[Panel], opts: &FigureOptions) -> Result<Scene, FigureError> {
    let (w, h) = opts.size;
    if !SIZE_RANGE.contains(&w) || !SIZE_RANGE.contains(&h) {
        return Err(FigureError::Size(w, h));
    }
    if panels.is_empty() || panels.len() > MAX_PANELS {
        return Err(FigureError::Unsupported(format!(
            "a figure has 1 to {MAX_PANELS} panels (got {})",
            panels.len()
        )));
    }
    if let Some((r, c)) = opts.layout
        && r * c < panels.len()
    {
        return Err(FigureError::Unsupported(format!(
            "layout {r}x{c} has room for {} panels, not {}",
            r * c,
            panels.len()
        )));
    }
    Ok(scene::layout(panels, opts))
}

/// Draw panels (a), (b), ... as `format` bytes: one figure, shared axes where the panels'
/// axes match, one colour bar for one layer.
pub fn render_panels(
    panels: &[Panel],
    opts: &FigureOptions,
    format: Format,
) -> Result<Vec<u8>, FigureError> {
    let sc = scene(panels, opts)?;
    font::register();
    match format {
        Format::Svg => draw::svg(&sc).map(String::into_bytes),
        Format::Png => draw::png(&sc),
    }
}

/// Paint a laid-out scene as PNG bytes (what [`render_panels`] does after [`scene`]; tests
/// paint a scene with some shapes left out).
pub fn png_of_scene(scene: &Scene) -> Result<Vec<u8>, FigureError> {
    font::register();
    draw::png(scene)
}

/// Compute, draw and write a multi-panel figure of `scenarios` (each with its panel title).
pub fn write_panels(
    scenarios: &[(Scenario, String)],
    opts: &FigureOptions,
    path: &Path,
) -> Result<(), FigureError> {
    let format = Format::of_path(path).ok_or_else(|| {
        FigureError::Unsupported(format!(
            "{}: the figure file must end in .svg or .png",
            path.display()
        ))
    })?;
    let mut panels = Vec::new();
    for (s, title) in scenarios {
        panels.push(Panel {
            data: compute_at(s, opts.kind, opts.size)?,
            title: title.clone(),
        });
    }
    let bytes = render_panels(&panels, opts, format)?;
    write_atomic(path, &bytes)
}

/// Compute, draw and write the figure to `path` atomically (a temporary file in the same
/// directory, renamed into place): the format from the extension.
pub fn write(scenario: &Scenario, opts: &FigureOptions, path: &Path) -> Result<(), FigureError> {
    let format = Format::of_path(path).ok_or_else(|| {
        FigureError::Unsupported(format!(
            "{}: the figure file must end in .svg or .png",
            path.display()
        ))
    })?;
    let data = compute_at(scenario, opts.kind, opts.size)?;
    let bytes = render(&data, opts, format)?;
    write_atomic(path, &bytes)
}

fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), FigureError> {
    use crate::app::atomic::{self, WriteError};
    atomic::write(path, bytes, true).map_err(|e| FigureError::Io {
        path: path.display().to_string(),
        error: match e {
            WriteError::Io(error) => error,
            other => std::io::Error::new(std::io::ErrorKind::InvalidInput, other.to_string()),
        },
    })
}

/// The highest tongue index whose transition curves can enter a (delta, epsilon) window.
fn curves_n_max(delta_max: f64, epsilon_max: f64) -> u32 {
    let top = delta_max + epsilon_max;
    ((2.0 * top.max(0.0).sqrt()).ceil() as u32 + 1).min(10)
}

/// Curve samples from epsilon = 0 to `eps_max`: at least 48, and spaced no wider than the
/// curve tracer's own continuation step (0.02), so that every traced epsilon is a drawn sample
/// (a wider spacing would make the tracer subdivide each gap and trace more points than it
/// returns: at epsilon_max = 1, 48 samples trace 95 epsilon values, 53 trace 53).
fn curve_samples(eps_max: f64) -> usize {
    ((eps_max.max(0.0) / 0.0195).ceil() as usize + 1).clamp(48, 400)
}

fn chart_figure(s: &Scenario, size: (u32, u32)) -> Result<ChartFigure, FigureError> {
    let plane = Plane::new(s)?;
    let spec = s.chart_spec();
    let want_curves = s.chart.overlays.contains(&Overlay::Curves);
    let eps_max = s.chart.epsilon[1];
    // The sweep and the curves at once (both rayon-parallel inside).
    let (chart, rows) = rayon::join(
        || chart::sweep(&spec, &plane, &AtomicBool::new(false), None),
        || {
            (want_curves && plane.has_curves()).then(|| {
                curves::transition_curves(
                    plane.source(),
                    eps_max,
                    curve_samples(eps_max),
                    curves_n_max(s.chart.delta[1], eps_max),
                )
            })
        },
    );
    let chart = chart?;
    let curves_out = rows.map(|rows| {
        let mut out: Vec<Series> = Vec::new();
        let mut current: Option<(u32, Side)> = None;
        for r in rows {
            if current != Some((r.n, r.side)) {
                current = Some((r.n, r.side));
                out.push(Series {
                    label: format!("n = {} {}", r.n, r.side),
                    points: Vec::new(),
                });
            }
            if let (Some(xy), Some(last)) =
                (plane.from_chart_point(r.delta, r.epsilon), out.last_mut())
                && xy.0.is_finite()
                && xy.1.is_finite()
            {
                last.points.push(xy);
            }
        }
        out
    });
    let mut fig = chart_figure_of(s, chart, curves_out, plane.cursor());
    sharpen(&mut fig, &plane, size);
    if fig.crossings.unlocated > 0 {
        fig.notes.push(format!(
            "{} class-boundary crossings drawn at the middle of their cell edges: locating \
             them would take more than {} further full-model points",
            fig.crossings.unlocated,
            boundary::full_cap(fig.chart.points.len())
        ));
    }
    Ok(fig)
}

/// Sharp class boundaries for `fig` at `size` px: the squares whose corners differ evaluated
/// again on sub-grids ([`refine`]) and the crossings without an indicator located by bisection
/// ([`boundary::locate`]), with the model behind `plane`.
pub fn sharpen(fig: &mut ChartFigure, plane: &Plane, size: (u32, u32)) {
    fig.refined = refine(&fig.chart, plane, fig.layer, refine_factor(fig.layer));
    *fig.crossings = boundary::locate(&fig.chart, &fig.refined, plane, fig.layer, size);
}

/// The chart figure of results already computed for `s` (the explorer's export draws what it
/// shows): the chart over the scenario's axes, the transition curves as polylines on those
/// axes (None when they were not computed), the cursor on the plane. Adds the xi_bar = 0 locus
/// (sleigh mode) from the chart's xi_bar values, the axis labels and the notes for overlays
/// that cannot be drawn on these axes.
pub fn chart_figure_of(
    s: &Scenario,
    chart: Chart,
    curves: Option<Vec<Series>>,
    cursor: Option<(f64, f64)>,
) -> ChartFigure {
    let (x, y) = s.axes();
    let mut notes = Vec::new();
    let mut curves_out = Vec::new();
    if s.chart.overlays.contains(&Overlay::Curves) {
        if !crate::app::axes::curves_defined(x, y) {
            notes.push(
                "transition curves are not drawn on these axes: they are defined on \
                 (δ, ε) and (A, Ω)"
                    .to_string(),
            );
        } else if let Some(c) = curves {
            curves_out = c;
            curves_out.retain(|c| c.points.len() >= 2);
        }
    }
    let mut locus = Vec::new();
    if s.chart.overlays.contains(&Overlay::XiBarZero) {
        if s.mode == Mode::Sleigh {
            locus = contour::zero_segments(&chart, |p| p.xi_bar);
        } else {
            notes.push("the ξ̄ = 0 locus is drawn in sleigh mode".into());
        }
    }
    ChartFigure {
        chart,
        layer: s.chart.layer,
        labels: (x.label(), y.label()),
        curves: curves_out,
        locus,
        cursor,
        notes,
        refined: Vec::new(),
        crossings: Box::default(),
    }
}

fn model_name(m: TrajectoryModel) -> &'static str {
    match m {
        TrajectoryModel::Homogeneous => "homogeneous linear",
        TrajectoryModel::Forced => "linear forced",
        TrajectoryModel::Nonlinear => "full sleigh",
    }
}

fn finite_pairs(x: &[f64], y: &[f64]) -> Vec<(f64, f64)> {
    x.iter()
        .zip(y)
        .map(|(&a, &b)| (a, b))
        .filter(|(a, b)| a.is_finite() && b.is_finite())
        .collect()
}

fn trajectory_figure(s: &Scenario) -> Result<LineFigure, FigureError> {
    let (d, e) = (s.cursor.delta, s.cursor.epsilon);
    let point = s
        .source()?
        .at(d, e)
        .map_err(|u| FigureError::Unsupported(format!("the cursor: {u}")))?;
    let t = &s.trajectory;
    let mut series = Vec::new();
    let mut notes = Vec::new();
    for &m in &t.models {
        let tr = match m {
            TrajectoryModel::Homogeneous | TrajectoryModel::Forced => {
                let model = if m == TrajectoryModel::Forced {
                    ResponseModel::Forced
                } else {
                    ResponseModel::Homogeneous
                };
                response::simulate(
                    &point.equation,
                    model,
                    t.psi0,
                    t.psidot0,
                    t.periods,
                    SAMPLES_PER_PERIOD,
                )
            }
            TrajectoryModel::Nonlinear => {
                let Some(ph) = &point.physical else {
                    notes.push("the full sleigh is drawn in sleigh mode".into());
                    continue;
                };
                match response::nonlinear(
                    &s.body()?,
                    ph,
                    t.psi0,
                    t.psidot0,
                    t.periods,
                    SAMPLES_PER_PERIOD,
                ) {
                    Ok(n) => n.roll,
                    Err(err) => {
                        notes.push(format!("full sleigh: {err}"));
                        continue;
                    }
                }
            }
        };
        series.push(Series {
            label: model_name(m).into(),
            points: finite_pairs(&tr.tau, &tr.psi),
        });
    }
    Ok(LineFigure {
        labels: ("τ = 2Ωt".into(), "ψ (rad)".into()),
        series,
        notes,
    })
}

fn figure8(s: &Scenario) -> Result<LineFigure, FigureError> {
    if s.mode != Mode::Sleigh {
        return Err(FigureError::Unsupported(
            "--kind figure8 draws the physical sleigh's limit cycle: sleigh mode only".into(),
        ));
    }
    let (d, e) = (s.cursor.delta, s.cursor.epsilon);
    let point = s
        .source()?
        .at(d, e)
        .map_err(|u| FigureError::Unsupported(format!("the cursor: {u}")))?;
    let Some(ph) = point.physical else {
        return Err(FigureError::Unsupported(
            "no physical point at the cursor".into(),
        ));
    };
    let omega = ph.gait.omega;
    let period = std::f64::consts::TAU / omega;
    let n = 400;
    let planar: Vec<(f64, f64)> = (0..=n)
        .map(|k| {
            let t = period * k as f64 / n as f64;
            (
                ph.limit_cycle.u(omega, t),
                ph.limit_cycle.theta_dot(omega, t),
            )
        })
        .collect();
    let t = &s.trajectory;
    let mut series = vec![Series {
        label: "planar limit cycle (harmonic balance)".into(),
        points: finite_pairs(
            &planar.iter().map(|p| p.0).collect::<Vec<_>>(),
            &planar.iter().map(|p| p.1).collect::<Vec<_>>(),
        ),
    }];
    let mut notes = Vec::new();
    match response::nonlinear(
        &s.body()?,
        &ph,
        t.psi0,
        t.psidot0,
        t.periods,
        SAMPLES_PER_PERIOD,
    ) {
        Ok(nl) => series.push(Series {
            label: format!("full sleigh rolling, ψ₀ = {} rad", t.psi0),
            points: finite_pairs(&nl.u, &nl.theta_dot),
        }),
        Err(err) => notes.push(format!("full sleigh rolling: {err}")),
    }
    Ok(LineFigure {
        labels: ("u (m/s)".into(), "θ̇ (rad/s)".into()),
        series,
        notes,
    })
}

/// The category a categorical layer draws at a point, with its colour (None on a continuous
/// layer, except a capsized point on the roll layer).
pub fn category(p: &ChartPoint, layer: LayerName) -> Option<(&'static str, (u8, u8, u8))> {
    palette::category(p, layer)
}

/// The axis label of a layer's colour bar, with units.
pub fn layer_label(layer: LayerName) -> &'static str {
    match layer {
        LayerName::Stability => "stability class",
        LayerName::MaxAbs => "max |λ| (log scale)",
        LayerName::XiBar => "mean damping ξ̄ (nondimensional)",
        LayerName::Forcing => "forcing coefficient |C₁/(4δ − 1)| (log scale)",
        LayerName::Amplitude => "steady amplitude of ψ (rad, log scale)",
        LayerName::Full => "full sleigh: orbit class",
        LayerName::Roll => "settled max |ψ|, degrees",
        LayerName::Agreement => "Hill equation vs full sleigh",
    }
}
