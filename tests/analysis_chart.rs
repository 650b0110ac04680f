//! Chart sweep: grid layout, agreement with single-point Floquet, layers, cancellation, progress.

use sleigh_roll::analysis::chart::{ChartSpec, Layers, sweep, sweep_coarse_then_fine};
use sleigh_roll::analysis::floquet::{Class, floquet};
use sleigh_roll::analysis::hill::{Forcing, HillEquation};
use sleigh_roll::analysis::source::EquationSource;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::{Duration, Instant};

fn spec(n_delta: usize, n_epsilon: usize) -> ChartSpec {
    ChartSpec {
        delta: (-0.25, 2.5),
        epsilon: (0.0, 1.0),
        n_delta,
        n_epsilon,
        layers: Layers::default(),
    }
}

#[test]
fn grid_is_row_major_with_endpoints() {
    let s = spec(7, 5);
    let c = sweep(
        &s,
        &EquationSource::Hill(HillEquation::default()),
        &AtomicBool::new(false),
        None,
    )
    .unwrap();
    assert_eq!(c.points.len(), 35);
    assert_eq!(c.point(0, 0).delta, -0.25);
    assert_eq!(c.point(6, 0).delta, 2.5);
    assert_eq!(c.point(0, 4).epsilon, 1.0);
    assert_eq!(c.point(3, 2).epsilon, 0.5);
    assert_eq!(c.points[2 * 7 + 3], *c.point(3, 2));
    for j in 0..5 {
        for i in 0..7 {
            let p = c.point(i, j);
            let f = floquet(&HillEquation::mathieu(p.delta, p.epsilon));
            assert_eq!(p.class, f.class, "({}, {})", p.delta, p.epsilon);
            let m = p.max_abs.unwrap();
            assert!((m - f.max_abs).abs() < 1e-8 * f.max_abs);
            assert_eq!(p.xi_bar, None);
        }
    }
}

#[test]
fn undamped_chart_is_bounded_or_unstable_and_has_the_tongues() {
    let c = sweep(
        &spec(56, 21),
        &EquationSource::Hill(HillEquation::default()),
        &AtomicBool::new(false),
        None,
    )
    .unwrap();
    for p in &c.points {
        assert!(matches!(
            p.class,
            Class::Bounded | Class::UnstableT | Class::UnstableTwoT
        ));
    }
    // delta = 1/4 at eps = 0.5 is inside the n = 1 tongue (2T); delta = 0.6 at eps = 0.3 is
    // bounded; delta < 0 at eps = 0 is unstable-T.
    assert_eq!(c.nearest(0.25, 0.5).unwrap().class, Class::UnstableTwoT);
    assert_eq!(c.nearest(0.6, 0.3).unwrap().class, Class::Bounded);
    assert_eq!(c.nearest(-0.25, 0.0).unwrap().class, Class::UnstableT);
}

#[test]
fn layers_are_filled_when_asked_and_never_nan() {
    let template = HillEquation {
        xi0: 0.2,
        forcing: Forcing {
            c1: 0.03,
            s1: -0.04,
            ..Forcing::default()
        },
        ..HillEquation::default()
    };
    let s = ChartSpec {
        layers: Layers {
            xi_bar: true,
            forcing: true,
            amplitude: true,
            full: false,
        },
        ..spec(12, 6)
    };
    let c = sweep(
        &s,
        &EquationSource::Hill(template),
        &AtomicBool::new(false),
        None,
    )
    .unwrap();
    for p in &c.points {
        assert_eq!(p.xi_bar, Some(0.2));
        if 4.0 * p.delta - 1.0 == 0.0 {
            assert_eq!(p.forcing, None);
            continue;
        }
        let f = p.forcing.unwrap();
        assert!((f - 0.05 / (4.0 * p.delta - 1.0).abs()).abs() < 1e-12 * f.max(1.0));
        if p.class == Class::Stable && p.max_abs.unwrap() < 0.999 {
            let a = p
                .amplitude
                .unwrap_or_else(|| panic!("no amplitude at {p:?}"));
            assert!(a.is_finite() && a > 0.0);
        } else if p.class != Class::Stable {
            // The periodic response exists off the transition curves, but does not attract.
            match p.amplitude {
                Some(a) => {
                    assert!(a.is_finite() && a >= 0.0, "{p:?}");
                    assert_eq!(p.amplitude_attracting, Some(false), "{p:?}");
                }
                None => assert_eq!(p.amplitude_attracting, None),
            }
        }
        if p.class == Class::Stable && p.amplitude.is_some() {
            assert_eq!(p.amplitude_attracting, Some(true), "{p:?}");
        }
        // delta = 0, eps = 0 has the multiplier 1 (psi = const): marginal, whatever the class.
    }
}

#[test]
fn progress_reaches_total() {
    let calls = AtomicUsize::new(0);
    let last = AtomicUsize::new(0);
    let cb = |d: usize, t: usize| {
        assert_eq!(t, 40 * 30);
        calls.fetch_add(1, Ordering::Relaxed);
        last.fetch_max(d, Ordering::Relaxed);
    };
    sweep(
        &spec(40, 30),
        &EquationSource::Hill(HillEquation::default()),
        &AtomicBool::new(false),
        Some(&cb),
    )
    .unwrap();
    assert_eq!(last.load(Ordering::Relaxed), 1200);
    // One report per chunk of the sweep (256 points without the full model).
    assert!(calls.load(Ordering::Relaxed) >= 1200 / 256);
}

#[test]
fn cancelled_sweep_returns_promptly() {
    // Issue 3: a cancelled sweep stops instead of finishing its ~6e6 points (tens of seconds).
    // The latency itself (well under 10 ms on an idle machine) is measured in benches/chart.rs,
    // not here: under CI load a timing bound is noise. Every trial must end far sooner than the
    // full sweep could, and with the cancellation error.
    let source = EquationSource::Hill(HillEquation::default());
    let big = spec(3000, 2000); // ~6e6 points: tens of seconds if not cancelled
    for _ in 0..3 {
        let cancel = AtomicBool::new(false);
        let (result, latency) = std::thread::scope(|s| {
            let h = s.spawn(|| {
                let r = sweep(&big, &source, &cancel, None);
                (r, Instant::now())
            });
            std::thread::sleep(Duration::from_millis(20));
            let t = Instant::now();
            cancel.store(true, Ordering::Relaxed);
            let (r, end) = h.join().unwrap();
            (r, end - t)
        });
        assert!(result.is_err());
        assert!(latency < Duration::from_secs(3), "latency {latency:?}");
    }
    // A flag set before the start cancels at once.
    assert!(sweep(&big, &source, &AtomicBool::new(true), None).is_err());
}

#[test]
fn coarse_then_fine() {
    let s = spec(101, 41);
    let coarse = s.coarsened(4);
    assert_eq!((coarse.n_delta, coarse.n_epsilon), (26, 11));
    let mut seen = 0;
    let fine = sweep_coarse_then_fine(
        &s,
        &EquationSource::Hill(HillEquation::default()),
        4,
        &AtomicBool::new(false),
        &mut |c| {
            seen = c.points.len();
            // Same window: the corners coincide.
            assert_eq!(c.point(25, 10).delta, 2.5);
        },
    )
    .unwrap();
    assert_eq!(seen, 26 * 11);
    assert_eq!(fine.points.len(), 101 * 41);
}

#[test]
fn shards_tile_the_grid_and_match_the_full_sweep() {
    use sleigh_roll::analysis::chart::{shard, sweep_range};
    for total in [0, 1, 5, 45, 100] {
        for n in [1, 2, 3, 7, 200] {
            let mut next = 0;
            for k in 0..n {
                let r = shard(total, k, n).unwrap();
                assert_eq!(r.start, next, "total {total}, {k}/{n}");
                assert!(r.len() == total / n || r.len() == total / n + 1);
                next = r.end;
            }
            assert_eq!(next, total);
            assert_eq!(shard(total, n, n), None);
        }
    }
    let s = spec(9, 5);
    let source = EquationSource::Hill(HillEquation::default());
    let full = sweep(&s, &source, &AtomicBool::new(false), None).unwrap();
    let part = sweep_range(&s, &source, 10..23, &AtomicBool::new(false), None).unwrap();
    assert_eq!(part[..], full.points[10..23]);
}

#[test]
fn blocks_swept_into_one_reused_buffer_are_the_full_sweep() {
    // The CLI sweeps a grid block by block into one buffer (chart::sweep_range_into) and writes
    // each block before the next: the blocks, whatever their boundaries (mid-row, shorter
    // than a chunk, longer than the previous, empty), give the points of the whole sweep.
    use sleigh_roll::analysis::chart::sweep_range_into;
    use sleigh_roll::analysis::source::SleighSource;
    use sleigh_roll::model::body::{Body, BodyParams};
    let body = Body::new(BodyParams::default()).unwrap();
    let sources = [
        EquationSource::Hill(HillEquation::default()),
        EquationSource::Hill(HillEquation {
            xi0: 0.05,
            xi_cos: 0.1,
            xi_sin: -0.05,
            gamma: 0.4,
            ..HillEquation::default()
        }),
        EquationSource::Sleigh(SleighSource { body, xi_bar: None }),
    ];
    let mut s = spec(37, 11);
    s.layers = Layers {
        xi_bar: true,
        forcing: true,
        amplitude: true,
        full: false,
    };
    let cancel = AtomicBool::new(false);
    for source in &sources {
        let full = sweep(&s, source, &cancel, None).unwrap();
        assert!(
            full.points.iter().any(|p| p.class.is_unstable())
                && full.points.iter().any(|p| !p.class.is_unstable()),
            "both kinds of points"
        );
        let mut buffer = Vec::new();
        let mut joined = Vec::new();
        for (a, b) in [(0, 5), (5, 5), (5, 200), (200, 203), (203, 407)] {
            sweep_range_into(&s, source, a..b, &cancel, None, &mut buffer).unwrap();
            assert_eq!(buffer.len(), b - a);
            joined.extend_from_slice(&buffer);
        }
        assert_eq!(joined, full.points);
        // A range beyond the grid is clamped, as in sweep_range.
        sweep_range_into(&s, source, 400..500, &cancel, None, &mut buffer).unwrap();
        assert_eq!(buffer[..], full.points[400..]);
    }
}
