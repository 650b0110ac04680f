//! Colours of the figures: the stability classes and the layer colour map.
//! (A stand-in until the explorer's colour-map module lands; then both use that one.)

use crate::analysis::floquet::Class;

/// An sRGB colour.
pub type Rgb = (u8, u8, u8);

/// The colour of a stability class.
pub fn class_rgb(class: Class) -> Rgb {
    // The explorer's hues: red unstable (shades by kind), green stable, grey unreachable.
    match class {
        Class::Stable => (44, 160, 44),
        Class::Bounded => (152, 223, 138),
        Class::UnstableT => (214, 39, 40),
        Class::UnstableTwoT => (240, 110, 80),
        Class::UnstableComplex => (150, 20, 60),
        Class::Unreachable => (170, 170, 170),
    }
}

/// The layer colour map at t in [0, 1] (clamped): viridis.
pub fn layer_rgb(t: f64) -> Rgb {
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let c = colorous::VIRIDIS.eval_continuous(t);
    (c.r, c.g, c.b)
}
