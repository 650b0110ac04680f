//! Chart sweep and Floquet benchmarks: `cargo bench --features bench --bench chart`.
//! Targets of the chart kernel (2 cores, quiet machine): undamped Mathieu 400 x 200 over delta
//! [-0.25, 2.5], epsilon [0, 1] (`chart --preset hill --grid 400x200`) <= 10 ms
//! (`chart/mathieu_400x200`); the sleigh default 200 x 100 (`chart --preset default`) <= 20 ms
//! (`chart/sleigh_default_200x100`); the amplitude layer of fig9 at 400 x 200 <= 150 ms
//! (`chart/fig9_amplitude_400x200`); a cancelled sweep returns within 10 ms.
//! `chart/mathieu_400x200_csv` is the `chart` command's work after start-up: the grid swept
//! block by block into one buffer, each block's CSV formatted (into a sink).

use criterion::{Criterion, criterion_group, criterion_main};
use sleigh_roll::analysis::chart::{ChartSpec, Layers, sweep, sweep_range_into};
use sleigh_roll::analysis::curves::transition_curves;
use sleigh_roll::analysis::floquet::floquet;
use sleigh_roll::analysis::hill::HillEquation;
use sleigh_roll::analysis::source::{EquationSource, SleighSource};
use sleigh_roll::model::body::{Body, BodyParams};
use std::hint::black_box;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

fn mathieu_spec() -> ChartSpec {
    ChartSpec {
        delta: (-0.25, 2.5),
        epsilon: (0.0, 1.0),
        n_delta: 400,
        n_epsilon: 200,
        layers: Layers::default(),
    }
}

fn bench_mathieu_chart(c: &mut Criterion) {
    let source = EquationSource::Hill(HillEquation::default());
    let spec = mathieu_spec();
    let cancel = AtomicBool::new(false);
    let mut g = c.benchmark_group("chart");
    g.sample_size(20);
    g.bench_function("mathieu_400x200", |b| {
        b.iter(|| sweep(black_box(&spec), &source, &cancel, None).unwrap())
    });
    let damped = EquationSource::Hill(HillEquation {
        xi0: 0.05,
        xi_cos: 0.1,
        xi_sin: -0.05,
        gamma: 0.4,
        ..HillEquation::default()
    });
    g.bench_function("mathieu_400x200_csv", |b| {
        let mut points = Vec::new();
        b.iter(|| {
            let mut out = std::io::sink();
            // The `chart` command's blocks of 8192 points.
            for at in (0..spec.len()).step_by(8192) {
                let end = spec.len().min(at + 8192);
                sweep_range_into(&spec, &source, at..end, &cancel, None, &mut points).unwrap();
                sleigh_roll::app::csv::write_chart(&mut out, &points, &[], at == 0).unwrap();
            }
        })
    });
    g.bench_function("periodic_damping_400x200", |b| {
        b.iter(|| sweep(black_box(&spec), &damped, &cancel, None).unwrap())
    });
    g.finish();
}

fn bench_preset_targets(c: &mut Criterion) {
    let body = Body::new(BodyParams::default()).unwrap();
    let cancel = AtomicBool::new(false);
    let mut g = c.benchmark_group("chart");
    g.sample_size(20);
    // presets/default.toml: the paper's body, C_psi = 0.01, no layers (as `chart` computes it).
    let default = ChartSpec {
        delta: (-0.25, 2.5),
        epsilon: (0.0, 1.0),
        n_delta: 200,
        n_epsilon: 100,
        layers: Layers::default(),
    };
    let plain = EquationSource::Sleigh(SleighSource { body, xi_bar: None });
    g.bench_function("sleigh_default_200x100", |b| {
        b.iter(|| sweep(black_box(&default), &plain, &cancel, None).unwrap())
    });
    // presets/fig9-response-amplitude.toml at 400 x 200: xi_bar held at 0, small epsilon.
    let fig9 = ChartSpec {
        delta: (-0.25, 2.5),
        epsilon: (0.0, 0.02),
        n_delta: 400,
        n_epsilon: 200,
        layers: Layers {
            amplitude: true,
            ..Layers::default()
        },
    };
    let held = EquationSource::Sleigh(SleighSource {
        body,
        xi_bar: Some(0.0),
    });
    g.bench_function("fig9_amplitude_400x200", |b| {
        b.iter(|| sweep(black_box(&fig9), &held, &cancel, None).unwrap())
    });
    g.finish();
}

fn bench_sleigh_chart(c: &mut Criterion) {
    let body = Body::new(BodyParams::default()).unwrap();
    // The fig4 window (presets/fig4a-periodic-damping.toml), default body.
    let spec = ChartSpec {
        delta: (-0.25, 2.5),
        epsilon: (0.0, 2.5),
        n_delta: 100,
        n_epsilon: 50,
        layers: Layers {
            xi_bar: true,
            forcing: true,
            amplitude: false,
            full: false,
        },
    };
    let cancel = AtomicBool::new(false);
    let mut g = c.benchmark_group("chart");
    g.sample_size(30);
    let plain = EquationSource::Sleigh(SleighSource { body, xi_bar: None });
    g.bench_function("sleigh_100x50", |b| {
        b.iter(|| sweep(black_box(&spec), &plain, &cancel, None).unwrap())
    });
    let held = EquationSource::Sleigh(SleighSource {
        body,
        xi_bar: Some(0.2),
    });
    g.bench_function("sleigh_xi_bar_0.2_100x50", |b| {
        b.iter(|| sweep(black_box(&spec), &held, &cancel, None).unwrap())
    });
    let with_amplitude = ChartSpec {
        layers: Layers {
            amplitude: true,
            ..spec.layers
        },
        ..spec
    };
    g.bench_function("sleigh_xi_bar_0.2_amplitude_100x50", |b| {
        b.iter(|| sweep(black_box(&with_amplitude), &held, &cancel, None).unwrap())
    });
    g.finish();
}

fn bench_curves(c: &mut Criterion) {
    let src = EquationSource::Hill(HillEquation::default());
    let mut g = c.benchmark_group("curves");
    g.sample_size(10);
    g.bench_function("mathieu_eps1_101_samples_n4", |b| {
        b.iter(|| transition_curves(black_box(&src), 1.0, 101, 4))
    });
    g.finish();
}

fn bench_floquet(c: &mut Criterion) {
    let eq = HillEquation {
        delta: 1.3,
        epsilon: 0.6,
        gamma: 0.3,
        xi0: 0.1,
        xi_cos: 0.05,
        xi_sin: 0.02,
        ..HillEquation::default()
    };
    c.bench_function("floquet_single_damped", |b| {
        b.iter(|| floquet(black_box(&eq)))
    });
    let m = HillEquation::mathieu(1.3, 0.6);
    c.bench_function("floquet_single_mathieu", |b| {
        b.iter(|| floquet(black_box(&m)))
    });
}

fn bench_cancel_latency(c: &mut Criterion) {
    let source = EquationSource::Hill(HillEquation::default());
    let spec = ChartSpec {
        n_delta: 2000,
        n_epsilon: 1000,
        ..mathieu_spec()
    };
    c.bench_function("cancel_latency_2000x1000", |b| {
        b.iter_custom(|iters| {
            let mut total = Duration::ZERO;
            for _ in 0..iters {
                let cancel = AtomicBool::new(false);
                let latency = std::thread::scope(|s| {
                    let h = s.spawn(|| {
                        let r = sweep(&spec, &source, &cancel, None);
                        (r.is_err(), Instant::now())
                    });
                    std::thread::sleep(Duration::from_millis(20));
                    let t = Instant::now();
                    cancel.store(true, Ordering::Relaxed);
                    let (cancelled, end) = h.join().unwrap();
                    assert!(cancelled);
                    end - t
                });
                total += latency;
            }
            total
        })
    });
}

criterion_group! {
    name = benches;
    // No plots: criterion's plotters backend needs system fonts (it panicked without them).
    config = Criterion::default().without_plots();
    targets = bench_mathieu_chart,
        bench_preset_targets,
        bench_sleigh_chart,
        bench_floquet,
        bench_curves,
        bench_cancel_latency
}
criterion_main!(benches);
