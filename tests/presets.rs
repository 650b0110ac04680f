//! Test binary `presets`: preset files (errors, the figures' presets, round trips, atomic
//! saves, fuzzing). Each module is one file of tests/ (see tests/layout.rs).

mod fuzz_presets;
mod presets_errors;
mod presets_figures;
mod presets_roundtrip;
mod presets_save;
