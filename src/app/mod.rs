//! The application layer: scenarios and presets (TOML), the headless CLI and the TUI.
//! The only layer that does I/O or knows about terminals.

pub mod atomic;
pub mod axes;
pub mod budget;
pub mod cli;
pub mod colormap;
pub mod csv;
pub mod export;
pub mod figure;
pub mod preset;
pub mod render;
pub mod scenario;
pub mod serve;
pub mod storage;
pub mod tui;
