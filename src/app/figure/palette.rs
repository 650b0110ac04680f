//! Colours of the figures: the stability classes in the explorer's hues, and the layers through
//! the explorer's colour map (`app::colormap`: viridis, log10 scale for quantities spanning
//! decades, the 1% / 99% quantiles on a log scale so a divergence saturates).

use crate::analysis::chart::ChartPoint;
use crate::analysis::floquet::Class;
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

/// The scale of a continuous layer (as in the explorer); None for the classes.
pub fn layer_scale(layer: LayerName) -> Option<Scale> {
    match layer {
        LayerName::Stability => None,
        LayerName::XiBar => Some(Scale::Linear),
        LayerName::MaxAbs | LayerName::Forcing | LayerName::Amplitude => Some(Scale::Log10),
    }
}

/// A layer's value at a point (None where undefined or not finite).
pub fn layer_value(p: &ChartPoint, layer: LayerName) -> Option<f64> {
    let v = match layer {
        LayerName::Stability | LayerName::MaxAbs => p.max_abs,
        LayerName::XiBar => p.xi_bar,
        LayerName::Forcing => p.forcing,
        LayerName::Amplitude => p.amplitude,
    };
    v.filter(|x| x.is_finite())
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
