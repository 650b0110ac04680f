//! Test binary `model`: the model layer (body, sleigh, roll, limit cycle, full model, inverse
//! problems, robustness). Each module is one file of tests/ (see tests/layout.rs).

// Each file keeps its own `#[path = "support/..."] mod` of the helpers it uses, so a helper
// used by two files is compiled twice here: on purpose (the files stay as they were).
#![allow(clippy::duplicate_mod)]

mod model_body;
mod model_full;
mod model_inverse;
mod model_limit_cycle;
mod model_robustness;
mod model_roll;
mod model_sleigh;
