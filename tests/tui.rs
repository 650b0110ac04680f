//! Test binary `tui`: the explorer in-process (update as a pure function, rendering into
//! ratatui's TestBackend and insta snapshots, workers, the crossterm backend into a recorder).
//! Each module is one file of tests/ (see tests/layout.rs).

// Each file keeps its own `#[path = "support/..."] mod` of the helpers it uses, so a helper
// used by two files is compiled twice here: on purpose (the files stay as they were).
#![allow(clippy::duplicate_mod)]

mod tui_axes;
mod tui_backend;
mod tui_config;
mod tui_finite;
mod tui_full;
mod tui_keymap;
mod tui_layers;
mod tui_legend;
mod tui_props;
mod tui_readout;
mod tui_render;
mod tui_snapshots;
mod tui_terminal;
mod tui_update;
mod tui_worker;
