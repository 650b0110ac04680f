//! `sleigh-roll serve`.

use super::*;

/// Run the subcommand (the arguments are its flags).
#[allow(clippy::too_many_arguments)]
pub(super) fn run(
    global: &Global,
    listen: std::net::SocketAddr,
    authorized_keys: Option<std::path::PathBuf>,
    open: bool,
    host_key: Option<std::path::PathBuf>,
    max_sessions: u32,
    idle_timeout: u64,
    preset_dir: Option<std::path::PathBuf>,
    allow_save: Option<std::path::PathBuf>,
    display: crate::app::cli::Display,
) -> Result<()> {
    let (s, name) = super::super::scenario(global)?;
    s.validate().map_err(|e| anyhow::anyhow!(e.to_string()))?;
    let (marker, color) = display_choice(&display, ColorChoice::Auto);
    let dir = |flag: &str, p: std::path::PathBuf| -> Result<std::path::PathBuf> {
        anyhow::ensure!(p.is_dir(), "{flag} {}: not a directory", p.display());
        Ok(p)
    };
    let presets = dir("--preset-dir", preset_dir.unwrap_or_else(|| ".".into()))?;
    let save = allow_save.map(|p| dir("--allow-save", p)).transpose()?;
    crate::app::serve::run(crate::app::serve::ServeOptions {
        listen,
        authorized_keys,
        open,
        host_key,
        max_sessions: max_sessions as usize,
        idle_timeout: std::time::Duration::from_secs(idle_timeout),
        display: crate::app::serve::session::RemoteDisplay {
            marker,
            color,
            mouse: !display.no_mouse,
        },
        explorer: tui::terminal::Explorer {
            engine: std::sync::Arc::new(tui::engine::AnalysisEngine),
            scenario: s,
            preset_name: name,
            opts: TuiOptions::default(),
            storage: crate::app::storage::Storage::Served { presets, save },
            // `serve::run` sets the served sessions' own.
            workers: Default::default(),
        },
    })
}
