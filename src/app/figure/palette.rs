//! Colours of the figures: the stability classes in the explorer's hues, and the layers through
//! the explorer's colour map (`app::colormap`: viridis, log10 scale for quantities spanning
//! decades, the 1% / 99% quantiles on a log scale so a divergence saturates).

use crate::analysis::chart::ChartPoint;
use crate::analysis::floquet::Class;
use crate::analysis::full_floquet::Agreement;
use crate::analysis::settle::SettledClass;
use crate::app::colormap::{ClassPalette, ClassTheme, ColorMap, Palette, Scale, class_palette};
use crate::app::scenario::LayerName;

/// An sRGB colour.
pub type Rgb = (u8, u8, u8);

/// The figures' class palette (the default theme's, as the explorer's).
fn theme_palette() -> ClassPalette {
    class_palette(ClassTheme::default())
}

/// The colour of a stability class ([`class_palette`], shared with the explorer).
pub fn class_rgb(class: Class) -> Rgb {
    rgb(theme_palette().class(class))
}

fn rgb(c: crate::app::colormap::Rgb) -> Rgb {
    (c.r, c.g, c.b)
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
fn no_verdict() -> Rgb {
    rgb(theme_palette().no_orbit)
}

/// The colour of an agreement verdict.
pub fn agreement_rgb(a: Agreement) -> Rgb {
    rgb(theme_palette().agreement(a))
}

/// Whether a category is drawn hatched (the unstable ones, so a greyscale print shows them).
pub fn hatched(label: &str) -> bool {
    label.starts_with("unstable") || label == "overflow" || label.ends_with("-unstable")
}

/// The printed name of a category label (the CLI's and CSV's short names stay as they are).
pub fn category_name(label: &str) -> String {
    match label {
        "stable" => "stable, |λ| < 1",
        "bounded" => "bounded, |λ| = 1",
        "unstable-T" => "unstable, λ > 1 (period T)",
        "unstable-2T" => "unstable, λ < −1 (period 2T)",
        "unstable-complex" => "unstable, complex λ",
        "overflow" => "unstable, overflow",
        "unresolved" => "unresolved",
        "unreachable" => "unreachable (no gait)",
        "no-orbit" => "no periodic orbit",
        "both-stable" => "both stable",
        "both-unstable" => "both unstable",
        "reduced-only-unstable" => "only the reduced model unstable",
        "full-only-unstable" => "only the full sleigh unstable",
        "capsized" => "capsized",
        "capsizes" => "capsizes (no verdict)",
        other => other,
    }
    .to_string()
}

/// The categories a categorical layer can show, in legend order (label, colour). The roll
/// layer has one: capsized.
pub fn categories(layer: LayerName) -> Vec<(&'static str, Rgb, bool)> {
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
    let list: Vec<(&'static str, Rgb)> = match layer {
        LayerName::Stability => classes.into_iter().map(class).collect(),
        LayerName::Full => classes
            .into_iter()
            .map(class)
            .chain([("no-orbit", no_verdict())])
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
        .chain([("no-orbit", no_verdict()), class(Class::Unreachable)])
        .collect(),
        LayerName::Roll => vec![("capsized", rgb(theme_palette().capsized))],
        LayerName::MaxAbs | LayerName::XiBar | LayerName::Forcing | LayerName::Amplitude => {
            vec![]
        }
    };
    list.into_iter().map(|(l, c)| (l, c, hatched(l))).collect()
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
                None => ("no-orbit", no_verdict()),
            },
        }),
        LayerName::Agreement => Some(match (p.class, p.full) {
            (Class::Unreachable, _) | (_, None) => unreachable,
            (_, Some(f)) => match f.agreement {
                Some(a) => (a.as_str(), agreement_rgb(a)),
                None => ("no-orbit", no_verdict()),
            },
        }),
        LayerName::Roll => p
            .full
            .filter(|f| f.settled == SettledClass::Capsized)
            .map(|_| ("capsized", rgb(theme_palette().capsized))),
        LayerName::MaxAbs | LayerName::XiBar | LayerName::Forcing | LayerName::Amplitude => None,
    }
}

/// The colour map of a continuous layer over these values (several panels share one).
pub fn layer_map_of(values: impl IntoIterator<Item = f64>, layer: LayerName) -> Option<ColorMap> {
    let scale = layer_scale(layer)?;
    let q = if scale == Scale::Log10 { 0.01 } else { 0.0 };
    ColorMap::from_values(values, scale, Palette::Viridis, q)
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
