//! The physical model (paper section 2 and 3.1): body and added mass, the planar limit cycle
//! (harmonic balance, `eq:lc`, `eq:parameter_eqn`), the roll coefficients (`eq:delta`,
//! `eq:epsilon`, `eq:damping`, `eq:nonhom`), the inverse map (delta, epsilon) -> (A, Omega),
//! and the full nonlinear reduced equations (`eq:full`).
//!
//! Pure code: no I/O, no terminal, no threads.

pub mod body;
pub mod inverse;
pub mod limit_cycle;
pub mod roll;
pub mod sleigh;
