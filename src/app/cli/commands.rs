//! The subcommands' bodies: build the scenario or equation, call the library, format.

use super::{Cli, Command};
use crate::app::preset;
use anyhow::{Context, Result};
use std::io::Write;

/// Run the parsed command line.
pub fn dispatch(cli: Cli) -> Result<()> {
    let Cli {
        global,
        display: _display,
        command,
    } = cli;
    match command {
        Some(Command::Presets) => presets(),
        Some(Command::Save { out, force }) => {
            let (s, _) = super::scenario(&global)?;
            preset::save(&s, &out, force)?;
            eprintln!("saved {}", out.display());
            Ok(())
        }
        Some(_) | None => {
            let (_s, _name) = super::scenario(&global)?;
            anyhow::bail!(
                "this subcommand needs the model and analysis layers, which have not landed yet"
            )
        }
    }
}

/// `sleigh-roll presets`: one line per built-in preset, name and description.
fn presets() -> Result<()> {
    let list = preset::builtin();
    let width = list.iter().map(|p| p.name.len()).max().unwrap_or(0);
    let mut out = std::io::stdout().lock();
    for p in list {
        writeln!(out, "{:width$}  {}", p.name, p.description).context("writing to stdout")?;
    }
    Ok(())
}
