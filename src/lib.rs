//! sleigh-roll: parametric roll stability of a hydrodynamic Chaplygin sleigh.
//!
//! The specification of the science is the paper "Parametric roll oscillations of a
//! hydrodynamic Chaplygin sleigh" (Loya & Tallapragada); equation labels in doc comments
//! (`eq:full`, `eq:delta`, ...) refer to it, with the misprints listed in `docs/errata.md` fixed.
//!
//! Layers, each knowing only those below it:
//! - [`numerics`]: generic ODE integrators and root finders (no physics).
//! - [`model`]: the physical sleigh: body, added mass, limit cycle, roll coefficients,
//!   inverse map, full nonlinear equations.
//! - [`analysis`]: the Hill equation, Floquet monodromy, charts, transition curves, responses.
//! - [`app`]: scenarios and presets, the CLI and the TUI (the only layer doing I/O).

pub mod analysis;
pub mod app;
pub mod model;
pub mod numerics;
