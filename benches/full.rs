//! The full model `eq:full` (issue 11): `cargo bench --bench full`.
//! Targets: one `floquet --model full` point (periodic orbit by Newton shooting with the
//! variational monodromy, settling run, reduced verdict) under 20 ms; a 100 x 50 agreement
//! chart over the default window (delta [-0.25, 2.5], epsilon [0, 1], default body) under 3 s
//! on 2 cores.

use criterion::{Criterion, criterion_group, criterion_main};
use sleigh_roll::analysis::chart::{ChartSpec, Layers, sweep};
use sleigh_roll::analysis::full_floquet::{FullOptions, analyse};
use sleigh_roll::analysis::source::{EquationSource, SleighSource};
use sleigh_roll::model::body::{Body, BodyParams};
use std::hint::black_box;
use std::sync::atomic::AtomicBool;
use std::time::Duration;

fn bench_full_point(c: &mut Criterion) {
    let body = Body::new(BodyParams::default()).unwrap();
    let source = EquationSource::Sleigh(SleighSource { body, xi_bar: None });
    let mut g = c.benchmark_group("full");
    // The paper's comparison point, and a large-roll point where the harmonic start needs
    // more Newton iterations.
    for (name, d, e) in [
        ("point_delta0.7_eps0.02", 0.7, 0.02),
        ("point_delta0.67_eps0.25", 0.67, 0.25),
    ] {
        let p = source.at(d, e).unwrap();
        g.bench_function(name, |b| {
            b.iter(|| analyse(&body, black_box(&p), &FullOptions::default()).unwrap())
        });
    }
    g.finish();
}

fn bench_agreement_chart(c: &mut Criterion) {
    let body = Body::new(BodyParams::default()).unwrap();
    let source = EquationSource::Sleigh(SleighSource { body, xi_bar: None });
    let spec = ChartSpec {
        delta: (-0.25, 2.5),
        epsilon: (0.0, 1.0),
        n_delta: 100,
        n_epsilon: 50,
        layers: Layers {
            full: true,
            ..Layers::default()
        },
    };
    let cancel = AtomicBool::new(false);
    let mut g = c.benchmark_group("full");
    g.sample_size(10);
    g.measurement_time(Duration::from_secs(30));
    g.bench_function("agreement_chart_100x50", |b| {
        b.iter(|| sweep(black_box(&spec), &source, &cancel, None).unwrap())
    });
    g.finish();
}

criterion_group! {
    name = benches;
    // No HTML plots: criterion's plotters backend panics where no system font is found.
    config = Criterion::default().without_plots();
    targets = bench_full_point, bench_agreement_chart
}
criterion_main!(benches);
