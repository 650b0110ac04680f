//! Test binary `presets`: preset files (errors, the figures' presets, round trips, atomic
//! saves, fuzzing). Each module is one file of tests/ (see tests/layout.rs).

// Each file keeps its own `#[path = "support/..."] mod` of the helpers it uses, so a helper
// used by two files is compiled twice here: on purpose (the files stay as they were).
#![allow(clippy::duplicate_mod)]

mod fuzz_presets;
mod presets_errors;
mod presets_figures;
mod presets_roundtrip;
mod presets_save;
