//! Test binary `analysis`: the analysis layer against independent references (Floquet
//! multipliers, transition curves, chart kernels, the full model's orbits, responses, budgets,
//! cancellation). Each module is one file of tests/ (see tests/layout.rs for the layout).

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
