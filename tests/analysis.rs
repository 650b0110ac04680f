//! Test binary `analysis`: the analysis layer against independent references (Floquet
//! multipliers, transition curves, chart kernels, the full model's orbits, responses, budgets,
//! cancellation). Each module is one file of tests/ (see tests/layout.rs for the layout).

// Each file keeps its own `#[path = "support/..."] mod` of the helpers it uses, so a helper
// used by two files is compiled twice here: on purpose (the files stay as they were).
#![allow(clippy::duplicate_mod)]

mod analysis_budget;
mod analysis_chart;
mod analysis_curves;
mod analysis_determinant;
mod analysis_floquet;
mod analysis_full;
mod analysis_lanes;
mod analysis_response;
mod analysis_robustness;
mod analysis_sleigh;
mod trajectory_cancel;
