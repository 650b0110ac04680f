//! Where the explorer's presets come from and where its saves go: the local explorer reads and
//! writes where its user says; a served session (`sleigh-roll serve`) offers the built-ins plus
//! one directory's `*.toml` files, loads nothing else, and saves only into `--allow-save DIR`.

use super::state::PresetEntry;
use super::update::{Event, ExportRequest};
use crate::app::scenario::Scenario;
use std::path::{Path, PathBuf};

/// The file policy of an explorer session.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub enum Storage {
    /// The local explorer: presets in the working directory, any preset path, save anywhere.
    #[default]
    Local,
    /// A served session: built-ins plus `presets/*.toml` (read-only); saves by file name into
    /// `save` when given, else nowhere.
    Served {
        /// The directory whose `*.toml` files the picker offers.
        presets: PathBuf,
        /// The directory saves go to (`--allow-save DIR`), or none: saving is refused.
        save: Option<PathBuf>,
    },
}

impl Storage {
    /// The picker's entries: built-ins, then the user files.
    pub fn list(&self) -> Vec<PresetEntry> {
        match self {
            Storage::Local => super::worker::io::list_presets(),
            Storage::Served { presets, .. } => super::worker::io::list_presets_in(presets),
        }
    }

    /// Load a preset by name or path; a served session loads only what [`Storage::list`] offers.
    pub fn load(&self, name: &str) -> Result<(String, Scenario), String> {
        if let Storage::Served { .. } = self
            && !self.list().iter().any(|e| e.name == name)
        {
            return Err(format!("{name}: not one of this server's presets"));
        }
        super::worker::io::load_preset(name)
    }

    /// Save atomically; a served session writes only `save/<file name>`, or refuses.
    pub fn save(&self, scenario: &Scenario, path: &str, force: bool) -> Event {
        match self {
            Storage::Local => super::worker::io::save(scenario, path, force),
            Storage::Served { save: None, .. } => Event::Saved(Err(
                "saving is disabled on this server (it was started without --allow-save)".into(),
            )),
            Storage::Served {
                save: Some(dir), ..
            } => match plain_file_name(path) {
                Some(name) => {
                    let target = dir.join(name);
                    super::worker::io::save(scenario, &target.display().to_string(), force)
                }
                None => Event::Saved(Err(format!(
                    "{path}: give a plain file name (saves go to the server's save directory)"
                ))),
            },
        }
    }

    /// Export the chart and trajectories (`e`); a served session writes into `save` only.
    pub fn export(&self, req: &ExportRequest) -> Event {
        match self {
            Storage::Local => super::worker::io::export(req),
            Storage::Served { save: None, .. } => Event::Exported(Err(
                "export is disabled on this server (it was started without --allow-save)".into(),
            )),
            Storage::Served {
                save: Some(dir), ..
            } => {
                let mut req = req.clone();
                req.stem = dir.join(&req.stem).display().to_string();
                super::worker::io::export(&req)
            }
        }
    }
}

/// `path` when it is a single normal file-name component (no directory, no `..`).
fn plain_file_name(path: &str) -> Option<&str> {
    let mut parts = Path::new(path).components();
    match (parts.next(), parts.next()) {
        (Some(std::path::Component::Normal(_)), None) if !path.contains(['/', '\\']) => Some(path),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plain_names_only() {
        assert_eq!(plain_file_name("a.toml"), Some("a.toml"));
        for bad in [
            "",
            "..",
            "../a.toml",
            "/etc/x.toml",
            "d/a.toml",
            "./a.toml",
            "a\\b",
        ] {
            assert_eq!(plain_file_name(bad), None, "{bad:?}");
        }
    }
}
