//! Test binary `cli`: the `sleigh-roll` binary's subcommands run to completion, their JSON,
//! CSV and figures checked; the README's samples; the layout of tests/ itself. Each module is
//! one file of tests/ (see tests/layout.rs).

// Each file keeps its own `#[path = "support/..."] mod` of the helpers it uses, so a helper
// used by two files is compiled twice here: on purpose (the files stay as they were).
#![allow(clippy::duplicate_mod)]

mod cli_analysis;
mod cli_chart;
mod cli_figure;
mod cli_full;
mod cli_presets;
mod cli_reduced;
mod cli_robustness;
mod cli_sleigh;
mod csv_plain;
mod layout;
mod readme;
