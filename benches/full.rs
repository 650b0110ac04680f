//! The full model `eq:full`: `cargo bench --features bench --bench full`.
//! One `floquet --model full` point (upright branch by continuation in A, settling run, orbit
//! set, reduced verdict), and the full-model chart (all full-model columns: one sweep gives
//! `full`, `roll`, `agreement` and `orbits`) over the default window (delta [-0.25, 2.5],
//! epsilon [0, 1], default body) on 20 x 10, 100 x 50 and 200 x 100 grids. Targets (issue):
//! 100 x 50 <= 1 s and 200 x 100 <= 3 s on 2 cores. Filter by name to run one, e.g.
//! `cargo bench --features bench --bench full -- chart_20x10`.
//! The cost of one period: `variational_period` (state, Phi and d y / d A) and `plain_period`
//! (the state alone, as settling and the halved Newton steps integrate it) on the upright orbit
//! at (delta, epsilon) = (0.67, 0.25), at the orbit's own step count.
//! The work behind a sweep, RK8 steps per phase of a point (continuation, refinement, settling,
//! orbit set): `SR_COUNT=1 cargo run --release --features counters -- chart --layer full ...`
//! ([`sleigh_roll::numerics::count`]).

use criterion::{Criterion, criterion_group, criterion_main};
use sleigh_roll::analysis::chart::{ChartSpec, Layers, sweep};
use sleigh_roll::analysis::full_floquet::{FullOptions, analyse};
use sleigh_roll::analysis::orbit::{period_map, variational};
use sleigh_roll::analysis::source::{EquationSource, SleighSource};
use sleigh_roll::model::body::{Body, BodyParams};
use std::hint::black_box;
use std::sync::atomic::AtomicBool;
use std::time::Duration;

fn bench_full_point(c: &mut Criterion) {
    let body = Body::new(BodyParams::default()).unwrap();
    let source = EquationSource::Sleigh(SleighSource { body, xi_bar: None });
    let mut g = c.benchmark_group("full");
    // The paper's comparison point, and a large-roll point.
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

fn bench_full_period(c: &mut Criterion) {
    let body = Body::new(BodyParams::default()).unwrap();
    let source = EquationSource::Sleigh(SleighSource { body, xi_bar: None });
    let p = source.at(0.67, 0.25).unwrap();
    let a = analyse(&body, &p, &FullOptions::default()).unwrap();
    let o = a.orbit.unwrap();
    let body = body.with_c_psi(p.physical.as_ref().unwrap().c_psi);
    let (gait, y0, steps) = (o.gait, o.y0, o.steps_per_period);
    let mut g = c.benchmark_group("full");
    g.bench_function("variational_period", |b| {
        b.iter(|| variational(&body, gait, 0.0, black_box(&y0), steps))
    });
    g.bench_function("plain_period", |b| {
        b.iter(|| period_map(&body, gait, 0.0, black_box(&y0), steps))
    });
    g.finish();
    eprintln!("full/*_period: {steps} steps per period, y0 = {y0:?}");
}

fn bench_full_chart(c: &mut Criterion) {
    let body = Body::new(BodyParams::default()).unwrap();
    let source = EquationSource::Sleigh(SleighSource { body, xi_bar: None });
    let cancel = AtomicBool::new(false);
    let mut g = c.benchmark_group("full");
    g.sample_size(10);
    g.warm_up_time(Duration::from_secs(1));
    for (n, m) in [(20, 10), (100, 50), (200, 100)] {
        let spec = ChartSpec {
            delta: (-0.25, 2.5),
            epsilon: (0.0, 1.0),
            n_delta: n,
            n_epsilon: m,
            layers: Layers {
                full: true,
                ..Layers::default()
            },
        };
        g.measurement_time(Duration::from_secs(if n <= 20 { 10 } else { 60 }));
        g.bench_function(format!("chart_{n}x{m}"), |b| {
            b.iter(|| sweep(black_box(&spec), &source, &cancel, None).unwrap())
        });
    }
    g.finish();
}

criterion_group! {
    name = benches;
    // No HTML plots: criterion's plotters backend panics where no system font is found.
    config = Criterion::default().without_plots();
    targets = bench_full_point, bench_full_period, bench_full_chart
}
criterion_main!(benches);
