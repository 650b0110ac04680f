//! Inverse map cost per call (sleigh-mode charts call it once per grid point).

use criterion::{Criterion, criterion_group, criterion_main};
use sleigh_roll::model::body::{Body, BodyParams};
use sleigh_roll::model::inverse::inverse;
use std::hint::black_box;

fn bench_inverse(c: &mut Criterion) {
    let body = Body::new(BodyParams::default()).unwrap();
    c.bench_function("inverse (0.7, 0.02)", |b| {
        b.iter(|| inverse(black_box(&body), black_box(0.7), black_box(0.02)))
    });
    c.bench_function("inverse 20x20 grid delta -0.5..3, epsilon 0..1", |b| {
        b.iter(|| {
            let mut ok = 0;
            for i in 0..20 {
                for j in 0..20 {
                    let d = -0.5 + 3.5 * i as f64 / 19.0;
                    let e = j as f64 / 19.0;
                    ok += inverse(&body, d, e).is_ok() as usize;
                }
            }
            black_box(ok)
        })
    });
}

criterion_group! {
    name = benches;
    // No plots: criterion's plotters backend needs system fonts (it panicked without them).
    config = Criterion::default().without_plots();
    targets = bench_inverse
}
criterion_main!(benches);
