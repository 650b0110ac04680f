//! No frame ever shows "NaN" or "inf": random cursor points (window edges included, where the
//! sleigh presets reach xi_bar ~ -57 and huge multipliers) across every built-in preset, drawn
//! from the real analysis; and the number formats themselves on non-finite input.

use proptest::prelude::*;
use sleigh_roll::app::preset;
use sleigh_roll::app::render::render_frame;
use sleigh_roll::app::scenario::Overlay;
use sleigh_roll::app::tui::fields::num;
use sleigh_roll::app::tui::view::readout::sig4;
use sleigh_roll::app::tui::{ColorDepth, Marker, TuiOptions};

fn assert_finite_text(t: &str, what: &str) {
    for bad in ["NaN", "nan", "inf"] {
        assert!(!t.contains(bad), "{what}: frame shows {bad:?}\n{t}");
    }
}

#[test]
fn number_formats_name_non_finite_values() {
    for f in [num, sig4] {
        assert_eq!(f(f64::INFINITY), "overflow");
        assert_eq!(f(f64::NEG_INFINITY), "-overflow");
        assert_eq!(f(f64::NAN), "n/a");
        assert_eq!(f(f64::MAX), f(f64::MAX).replace("inf", "?"));
    }
    assert_eq!(sig4(1.7976931348623157e308), "1.798e308");
    assert_eq!(sig4(0.072480), "0.07248");
    assert_eq!(sig4(-2.662e-5), "-2.662e-5");
    assert_eq!(sig4(9.99996), "10");
    assert_eq!(sig4(12345.6), "1.235e4");
}

fn fraction() -> impl Strategy<Value = f64> {
    prop_oneof![Just(0.0), Just(1.0), 0.0..1.0f64]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 40, .. ProptestConfig::default() })]
    #[test]
    fn frames_never_show_nan_or_inf(
        which in 0usize..64,
        fd in fraction(),
        fe in fraction(),
        narrow in any::<bool>(),
    ) {
        let presets = preset::builtin();
        let p = &presets[which % presets.len()];
        let mut s = preset::load(&p.name).unwrap();
        // Small grids keep each frame cheap; the curves have their own tests.
        s.chart.grid = [12, 8];
        s.chart.overlays.retain(|o| *o != Overlay::Curves);
        s.trajectory.periods = s.trajectory.periods.min(3);
        let [d0, d1] = s.chart.delta;
        let [e0, e1] = s.chart.epsilon;
        let cursor = (d0 + fd * (d1 - d0), e0 + fe * (e1 - e0));
        let (w, h) = if narrow { (80, 24) } else { (120, 40) };
        let opts = TuiOptions { marker: Marker::Ascii, color: ColorDepth::None, mouse: false };
        let t = render_frame(&s, &p.name, w, h, Some(cursor), &opts).unwrap();
        assert_finite_text(&t, &format!("{} at {cursor:?} {w}x{h}", p.name));
    }
}

#[test]
fn the_edge_of_the_reachable_region_shows_overflow_not_nan() {
    // Bisect towards the sleigh's reachability edge at epsilon = 0.05 (A grows without bound):
    // xi_bar runs to -1e8 and the multipliers leave the f64 range.
    use sleigh_roll::app::tui::engine::{AnalysisEngine, Engine};
    let mut s = preset::load("default").unwrap();
    s.chart.grid = [12, 8];
    s.chart.overlays.retain(|o| *o != Overlay::Curves);
    s.trajectory.periods = 2;
    let e = 0.05;
    let (mut bad, mut good) = (-0.25f64, 0.0f64);
    assert!(AnalysisEngine.readout(&s, bad, e).is_err());
    assert!(AnalysisEngine.readout(&s, good, e).is_ok());
    let mut points = Vec::new();
    let mut overflowed = false;
    for it in 0..60 {
        let m = 0.5 * (bad + good);
        match AnalysisEngine.readout(&s, m, e) {
            Ok(r) => {
                good = m;
                overflowed |= !r.floquet.max_abs.is_finite() || !r.floquet.trace.is_finite();
                if it % 8 == 7 || it > 55 {
                    points.push(m);
                }
            }
            Err(_) => bad = m,
        }
    }
    assert!(
        overflowed,
        "the bisection should reach multipliers beyond f64"
    );
    let opts = TuiOptions {
        marker: Marker::Braille,
        color: ColorDepth::None,
        mouse: false,
    };
    for d in points {
        for (w, h) in [(80, 24), (120, 40)] {
            let t = render_frame(&s, "default", w, h, Some((d, e)), &opts).unwrap();
            assert_finite_text(&t, &format!("default at ({d}, {e}) {w}x{h}"));
        }
    }
}
