//! The analysis layer (paper sections 3.2-4): everything computed from the linearised roll
//! equation `eq:non_hom_lin`, represented by one type, [`hill::HillEquation`].
//!
//! Pure code: no I/O, no terminal; threads only inside a rayon sweep.

pub mod branch;
pub mod cancel;
pub mod chart;
pub mod cost;
pub mod curves;
pub mod determinant;
pub mod floquet;
pub mod full_floquet;
pub mod hill;
pub mod hill_determinant;
pub mod integrate;
pub mod lanes;
pub mod orbit;
pub mod orbit_set;
pub mod response;
pub mod settle;
pub mod source;
