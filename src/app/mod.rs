//! The application layer: scenarios and presets (TOML), the headless CLI and the TUI.

pub mod scenario;
