//! Colours of the figures: the stability classes in the explorer's hues, and the layers through
//! the explorer's colour map (`app::colormap`: viridis, log10 scale for quantities spanning
//! decades, the 1% / 99% quantiles on a log scale so a divergence saturates).

use crate::analysis::chart::ChartPoint;
use crate::analysis::floquet::Class;
use crate::analysis::full_floquet::Agreement;
use crate::analysis::settle::SettledClass;
use crate::app::colormap::{ColorMap, Palette, Scale};
use crate::app::scenario::LayerName;

/// An sRGB colour.
pub type Rgb = (u8, u8, u8);

/// The colour of a stability class.
pub fn class_rgb(class: Class) -> Rgb {
    // The explorer's hues: red unstable (shades by kind; overflow darkest), green stable, grey
    // unreachable or unresolved (no verdict).
    match class {
        Class::Stable => (44, 160, 44),
        Class::Bounded => (152, 223, 138),
        Class::UnstableT => (214, 39, 40),
        Class::UnstableTwoT => (240, 110, 80),
        Class::UnstableComplex => (150, 20, 60),
        Class::Overflow => (100, 10, 10),
        Class::Unreachable | Class::Unresolved => (170, 170, 170),
    }
}

/// The scale of a continuous layer (as in the explorer); None for the categorical layers
/// (stability classes, the full model's classes, the agreement verdicts).
pub fn layer_scale(layer: LayerName) -> Option<Scale> {
    match layer {
        LayerName::Stability | LayerName::Full | LayerName::Agreement => None,
        LayerName::XiBar | LayerName::Roll => Some(Scale::Linear),
        LayerName::MaxAbs | LayerName::Forcing | LayerName::Amplitude => Some(Scale::Log10),
    }
}

/// A layer's value at a point (None where undefined or not finite). The roll layer is in
/// degrees, and None where the motion capsized (drawn as a category, [`category`]).
pub fn layer_value(p: &ChartPoint, layer: LayerName) -> Option<f64> {
    layer.value_at(p).filter(|x| x.is_finite())
}

/// No verdict (no full-model value at a reachable point, or no orbit found).
const NO_VERDICT: Rgb = (120, 120, 120);
/// A capsized motion on the roll layer.
const CAPSIZED: Rgb = (20, 20, 20);

/// The colour of an agreement verdict: green both stable, red both unstable, orange where
/// only the reduced model is unstable, purple where only the full one is, the capsized colour
/// where the upright branch rolls past pi/2 (no verdict).
pub fn agreement_rgb(a: Agreement) -> Rgb {
    match a {
        Agreement::BothStable => (44, 160, 44),
        Agreement::BothUnstable => (214, 39, 40),
        Agreement::ReducedOnlyUnstable => (255, 127, 14),
        Agreement::FullOnlyUnstable => (148, 103, 189),
        Agreement::Capsizes => CAPSIZED,
    }
}

/// The categories a categorical layer can show, in legend order (label, colour). The roll
/// layer has one: capsized.
pub fn categories(layer: LayerName) -> Vec<(&'static str, Rgb)> {
    let classes = [
        Class::Stable,
        Class::Bounded,
        Class::UnstableT,
        Class::UnstableTwoT,
        Class::UnstableComplex,
        Class::Overflow,
        Class::Unresolved,
        Class::Unreachable,
    ];
    let class = |k: Class| (k.as_str(), class_rgb(k));
    match layer {
        LayerName::Stability => classes.into_iter().map(class).collect(),
        LayerName::Full => classes
            .into_iter()
            .map(class)
            .chain([("no-orbit", NO_VERDICT)])
            .collect(),
        LayerName::Agreement => [
            Agreement::BothStable,
            Agreement::BothUnstable,
            Agreement::ReducedOnlyUnstable,
            Agreement::FullOnlyUnstable,
            Agreement::Capsizes,
        ]
        .into_iter()
        .map(|a| (a.as_str(), agreement_rgb(a)))
        .chain([("no-orbit", NO_VERDICT), class(Class::Unreachable)])
        .collect(),
        LayerName::Roll => vec![("capsized", CAPSIZED)],
        LayerName::MaxAbs | LayerName::XiBar | LayerName::Forcing | LayerName::Amplitude => {
            vec![]
        }
    }
}

/// The category of a point on a categorical layer (and a capsized point on the roll layer):
/// its label and colour. None on continuous layers.
pub fn category(p: &ChartPoint, layer: LayerName) -> Option<(&'static str, Rgb)> {
    let unreachable = (Class::Unreachable.as_str(), class_rgb(Class::Unreachable));
    match layer {
        LayerName::Stability => Some((p.class.as_str(), class_rgb(p.class))),
        LayerName::Full => Some(match (p.class, p.full) {
            (Class::Unreachable, _) | (_, None) => unreachable,
            (_, Some(f)) => match f.class {
                Some(k) => (k.as_str(), class_rgb(k)),
                None => ("no-orbit", NO_VERDICT),
            },
        }),
        LayerName::Agreement => Some(match (p.class, p.full) {
            (Class::Unreachable, _) | (_, None) => unreachable,
            (_, Some(f)) => match f.agreement {
                Some(a) => (a.as_str(), agreement_rgb(a)),
                None => ("no-orbit", NO_VERDICT),
            },
        }),
        LayerName::Roll => p
            .full
            .filter(|f| f.settled == SettledClass::Capsized)
            .map(|_| ("capsized", CAPSIZED)),
        LayerName::MaxAbs | LayerName::XiBar | LayerName::Forcing | LayerName::Amplitude => None,
    }
}

/// The colour map of a continuous layer over the chart's points (None for the classes or when
/// no value is usable).
pub fn layer_map(points: &[ChartPoint], layer: LayerName) -> Option<ColorMap> {
    let scale = layer_scale(layer)?;
    let q = if scale == Scale::Log10 { 0.01 } else { 0.0 };
    ColorMap::from_values(
        points.iter().filter_map(|p| layer_value(p, layer)),
        scale,
        Palette::Viridis,
        q,
    )
}

/// The map's colour at a value.
pub fn map_rgb(map: &ColorMap, v: f64) -> Option<Rgb> {
    map.rgb(v).map(|c| (c.r, c.g, c.b))
}

/// The map's colour at bar position t in [0, 1].
pub fn bar_rgb(map: &ColorMap, t: f64) -> Rgb {
    let c = map.rgb_at(t);
    (c.r, c.g, c.b)
}
