//! Figure benchmark: `cargo bench --features bench --bench figure`.
//! Target (issue 12): a 1200x800 PNG of the default preset (its 200 x 100 sleigh-mode chart, the
//! transition curves, the xi_bar = 0 locus, the cursor) in under 1 s, chart included.

use criterion::{Criterion, criterion_group, criterion_main};
use sleigh_roll::analysis::chart;
use sleigh_roll::analysis::curves::transition_curves;
use sleigh_roll::app::figure::{self, FigureOptions, Format, Kind};
use sleigh_roll::app::preset;
use std::hint::black_box;

/// As `sleigh-roll figure` makes them: the preset's title and caption.
fn options(name: &str, description: &str) -> FigureOptions {
    FigureOptions {
        kind: Kind::Chart,
        size: figure::DEFAULT_SIZE,
        title: name.into(),
        subtitle: description.into(),
        ..FigureOptions::default()
    }
}

fn bench_default_png(c: &mut Criterion) {
    let scenario = preset::load("default").unwrap();
    let opts = options(&scenario.title_or("default"), &scenario.caption);
    let mut g = c.benchmark_group("figure");
    g.sample_size(10);
    // Everything `sleigh-roll figure --out default.png` does but the file write.
    g.bench_function("default_png_1200x800_with_chart", |b| {
        b.iter(|| {
            let data = figure::compute(black_box(&scenario), Kind::Chart).unwrap();
            figure::render(&data, &opts, Format::Png).unwrap()
        })
    });
    // Its two computations: the 200 x 100 sleigh-mode sweep and the transition curves
    // (tongues 0..=5, 48 samples, as the figure traces them), run together in the figure.
    let source = scenario.source().unwrap();
    let spec = scenario.chart_spec();
    let cancel = std::sync::atomic::AtomicBool::new(false);
    g.bench_function("default_chart_sweep_200x100", |b| {
        b.iter(|| chart::sweep(black_box(&spec), &source, &cancel, None).unwrap())
    });
    g.bench_function("default_curves_n5_48_samples", |b| {
        b.iter(|| transition_curves(black_box(&source), 1.0, 48, 5))
    });
    let data = figure::compute(&scenario, Kind::Chart).unwrap();
    g.bench_function("default_png_1200x800_drawing_only", |b| {
        b.iter(|| figure::render(black_box(&data), &opts, Format::Png).unwrap())
    });
    g.bench_function("default_svg_1200x800_drawing_only", |b| {
        b.iter(|| figure::render(black_box(&data), &opts, Format::Svg).unwrap())
    });
    g.finish();
}

criterion_group! {
    name = benches;
    // No plots: criterion's plotters backend needs system fonts (it panicked without them).
    config = Criterion::default().without_plots();
    targets = bench_default_png
}
criterion_main!(benches);
