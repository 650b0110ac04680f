//! Where the explorer's presets come from and where its saves go: the local explorer reads and
//! writes where its user says; a served session (`sleigh-roll serve`) offers the built-ins plus
//! one directory's `*.toml` files, loads nothing else, and saves only into `--allow-save DIR`.
//! A served preset is a regular file of the directory itself (no symlink, whatever it points
//! to), at most `preset::MAX_SERVED_PRESET_BYTES`, and its errors name the file, line and
//! field without quoting its contents to the remote user.

use crate::app::scenario::Scenario;
use crate::app::tui::state::PresetEntry;
use crate::app::tui::update::{Event, ExportRequest};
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
            Storage::Local => io::list_presets(),
            Storage::Served { presets, .. } => {
                let mut entries = io::list_presets_in(presets);
                entries.retain(|e| {
                    crate::app::preset::builtin_text(&e.name).is_some()
                        || served_file(Path::new(&e.name)).is_ok()
                });
                // A served file's problem as a served load words it (never quoting it).
                for e in entries.iter_mut().filter(|e| e.problem.is_some()) {
                    let why = load_served(Path::new(&e.name)).err();
                    e.description = io::cannot_load(why.as_deref().unwrap_or("unknown"));
                    e.problem = why;
                }
                entries
            }
        }
    }

    /// Load a preset by name or path; a served session loads only what [`Storage::list`] offers.
    pub fn load(&self, name: &str) -> Result<(String, Scenario), String> {
        if let Storage::Served { .. } = self {
            if !self.list().iter().any(|e| e.name == name) {
                return Err(format!("{name}: not one of this server's presets"));
            }
            if crate::app::preset::builtin_text(name).is_none() {
                return load_served(Path::new(name));
            }
        }
        io::load_preset(name)
    }

    /// Why saving and exporting are refused here, or None when they work.
    pub fn save_refusal(&self) -> Option<String> {
        match self {
            Storage::Served { save: None, .. } => Some(
                "saving and export are disabled on this server (it was started without --allow-save)"
                    .into(),
            ),
            _ => None,
        }
    }

    /// The server's save directory (`--allow-save DIR`), when saving is allowed.
    pub fn save_dir(&self) -> Option<&Path> {
        match self {
            Storage::Served { save, .. } => save.as_deref(),
            Storage::Local => None,
        }
    }

    /// The storage of one served session: its saves and exports go to `owner`, a directory
    /// of its own inside the save directory (created on the first save, mode 0700).
    pub fn owned_by(&self, owner: &str) -> Storage {
        match self {
            Storage::Served {
                presets,
                save: Some(dir),
            } => Storage::Served {
                presets: presets.clone(),
                save: Some(dir.join(owner)),
            },
            other => other.clone(),
        }
    }

    /// Save atomically; a served session writes only `save/<file name>`, or refuses. A served
    /// session's messages name the file only, never the server's directories.
    pub fn save(&self, scenario: &Scenario, path: &str, force: bool) -> Event {
        match self {
            Storage::Local => io::save(scenario, path, force),
            Storage::Served { save: None, .. } => {
                Event::Saved(Err(self.save_refusal().unwrap_or_default()))
            }
            Storage::Served {
                save: Some(dir), ..
            } => match plain_file_name(path) {
                Some(name) => {
                    if let Err(e) = own_dir(dir) {
                        return Event::Saved(Err(e));
                    }
                    let target = dir.join(name);
                    match io::save(scenario, &target.display().to_string(), force) {
                        Event::Saved(Ok(_)) => Event::Saved(Ok(name.to_string())),
                        // Asked again with the name, which the confirmation sends back.
                        Event::SaveExists(_) => Event::SaveExists(name.to_string()),
                        Event::Saved(Err(e)) => Event::Saved(Err(unrooted(&e, dir))),
                        other => other,
                    }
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
            Storage::Local => crate::app::export::export(req),
            Storage::Served { save: None, .. } => {
                Event::Exported(Err(self.save_refusal().unwrap_or_default()))
            }
            Storage::Served {
                save: Some(dir), ..
            } => {
                if let Err(e) = own_dir(dir) {
                    return Event::Exported(Err(e));
                }
                let mut req = req.clone();
                req.stem = dir.join(&req.stem).display().to_string();
                let names =
                    |paths: Vec<String>| paths.iter().map(|p| unrooted(p, dir)).collect::<Vec<_>>();
                match crate::app::export::export(&req) {
                    Event::Exported(Ok(paths)) => Event::Exported(Ok(names(paths))),
                    Event::ExportExists(paths) => Event::ExportExists(names(paths)),
                    Event::Exported(Err(e)) => Event::Exported(Err(unrooted(&e, dir))),
                    other => other,
                }
            }
        }
    }
}

/// The size of a served preset file: a regular file (not a symlink) of at most
/// `MAX_SERVED_PRESET_BYTES`, else why not.
fn served_file(path: &Path) -> Result<u64, String> {
    use crate::app::preset::MAX_SERVED_PRESET_BYTES;
    let name = path.file_name().map_or_else(
        || path.display().to_string(),
        |n| n.to_string_lossy().into_owned(),
    );
    let meta = std::fs::symlink_metadata(path).map_err(|e| format!("{name}: {e}"))?;
    if !meta.file_type().is_file() {
        return Err(format!("{name}: not a regular file"));
    }
    if meta.len() > MAX_SERVED_PRESET_BYTES {
        return Err(format!(
            "{name}: {} bytes, more than the {MAX_SERVED_PRESET_BYTES} a served preset may have",
            meta.len()
        ));
    }
    Ok(meta.len())
}

/// Load a served preset file: checked by [`served_file`], read through a handle opened
/// without following a symlink and at most the cap, parsed; an error names the file, the
/// line and the field, never quoting the file.
fn load_served(path: &Path) -> Result<(String, Scenario), String> {
    use crate::app::preset::MAX_SERVED_PRESET_BYTES;
    use crate::app::preset::PresetError;
    use std::io::Read;
    use std::os::unix::fs::OpenOptionsExt;
    served_file(path)?;
    let shown = path
        .file_stem()
        .map_or_else(String::new, |s| s.to_string_lossy().into_owned());
    let file = format!("{shown}.toml");
    let mut bytes = Vec::new();
    std::fs::OpenOptions::new()
        .read(true)
        .custom_flags(libc::O_NOFOLLOW | libc::O_NONBLOCK)
        .open(path)
        .and_then(|f| f.take(MAX_SERVED_PRESET_BYTES + 1).read_to_end(&mut bytes))
        .map_err(|e| format!("{file}: cannot read it ({})", e.kind()))?;
    if bytes.len() as u64 > MAX_SERVED_PRESET_BYTES {
        return Err(format!(
            "{file}: larger than {MAX_SERVED_PRESET_BYTES} bytes"
        ));
    }
    let text = String::from_utf8(bytes).map_err(|_| format!("{file}: not valid UTF-8"))?;
    let at = |loc: &Option<crate::app::preset::Location>| {
        loc.as_ref()
            .map_or_else(String::new, |l| format!(" at line {}", l.line))
    };
    match crate::app::preset::parse(&text, &file) {
        Ok(s) => Ok((shown, s)),
        Err(PresetError::Format {
            location, field, ..
        }) => Err(format!(
            "{file}: not a valid preset{}{}",
            at(&location),
            field.map_or_else(String::new, |f| format!(" (field {f})"))
        )),
        Err(PresetError::Invalid {
            location, error, ..
        }) => Err(format!(
            "{file}: {} is out of range{}",
            error.field(),
            at(&location)
        )),
        Err(_) => Err(format!("{file}: not a valid preset")),
    }
}

/// `text` without the prefix `dir/` wherever it occurs (a served session's paths as its user
/// knows them: file names in its own directory).
fn unrooted(text: &str, dir: &Path) -> String {
    text.replace(&format!("{}/", dir.display()), "")
}

/// Make sure a session's own save directory is there: created mode 0700 (its parent, the
/// server's save directory, must exist), and refused when something else has the name.
fn own_dir(dir: &Path) -> Result<(), String> {
    use std::os::unix::fs::DirBuilderExt;
    match std::fs::symlink_metadata(dir) {
        Ok(m) if m.is_dir() => Ok(()),
        Ok(m) => {
            server_log(format_args!(
                "{}: is {}, not a directory: saves refused",
                dir.display(),
                crate::app::atomic::file_type(&m)
            ));
            Err("this session's save directory is unusable (see the server's log)".into())
        }
        Err(_) => std::fs::DirBuilder::new()
            .mode(0o700)
            .create(dir)
            .or_else(|e| {
                // Another session of the same key created it first.
                if e.kind() == std::io::ErrorKind::AlreadyExists && dir.is_dir() {
                    Ok(())
                } else {
                    Err(e)
                }
            })
            .map_err(|e| {
                server_log(format_args!("creating {}: {e}", dir.display()));
                "cannot create this session's save directory (see the server's log)".to_string()
            }),
    }
}

/// A line in the server's log (stderr), for what a remote user is only told in general.
fn server_log(line: std::fmt::Arguments) {
    use std::io::Write;
    let _ = writeln!(std::io::stderr(), "sleigh-roll serve: {line}");
}

/// `path` when it is a single normal file-name component (no directory, no `..`).
fn plain_file_name(path: &str) -> Option<&str> {
    let mut parts = Path::new(path).components();
    match (parts.next(), parts.next()) {
        (Some(std::path::Component::Normal(_)), None) if !path.contains(['/', '\\']) => Some(path),
        _ => None,
    }
}

/// Preset listing, loading and saving through `app::preset` (the local explorer's policy).
pub mod io {
    use crate::app::scenario::Scenario;
    use crate::app::tui::state::PresetEntry;
    use crate::app::tui::update::Event;

    /// Built-in presets, then `*.toml` files in the current directory (user scenarios) with
    /// their `description` field (read without validating, so a broken file still lists).
    pub fn list_presets() -> Vec<PresetEntry> {
        list_presets_in(std::path::Path::new("."))
    }

    /// Built-in presets, then the `*.toml` files of `dir`, as [`list_presets`].
    pub fn list_presets_in(dir: &std::path::Path) -> Vec<PresetEntry> {
        let mut out = crate::app::tui::update::builtin_entries();
        if let Ok(rd) = std::fs::read_dir(dir) {
            let mut files: Vec<std::path::PathBuf> = rd
                .filter_map(|e| e.ok())
                .map(|e| e.path())
                .filter(|p| p.extension().is_some_and(|x| x == "toml") && p.is_file())
                .filter(|p| p.file_name().is_some_and(|n| n != "Cargo.toml"))
                .collect();
            files.sort();
            out.extend(files.into_iter().map(|f| {
                let name = f.display().to_string();
                // Loaded as `p` Enter would load it: a file that fails says why.
                let problem = crate::app::preset::load(&name).err().map(|e| e.to_string());
                PresetEntry {
                    description: match &problem {
                        Some(why) => cannot_load(why),
                        None => user_description(&f),
                    },
                    name,
                    problem,
                }
            }));
        }
        out
    }

    /// The picker's description of a file that does not load.
    pub fn cannot_load(why: &str) -> String {
        format!("cannot load: {why}")
    }

    /// A user file's `description`, or why it has none.
    fn user_description(path: &std::path::Path) -> String {
        // (A file larger than any preset is not read to find out.)
        let max = crate::app::preset::MAX_SERVED_PRESET_BYTES;
        if std::fs::metadata(path).is_ok_and(|m| m.len() > max) {
            return "(user file, too large)".into();
        }
        let Ok(text) = std::fs::read_to_string(path) else {
            return "(user file, unreadable)".into();
        };
        match toml::from_str::<toml::Table>(&text) {
            Ok(t) => match t.get("description").and_then(|d| d.as_str()) {
                Some(d) if !d.trim().is_empty() => d.trim().to_string(),
                _ => "(user file, no description)".into(),
            },
            Err(_) => "(user file, not valid TOML)".into(),
        }
    }

    /// Load a preset by name or path (the message names file, line, column and field).
    pub fn load_preset(name: &str) -> Result<(String, Scenario), String> {
        let s = crate::app::preset::load(name).map_err(|e| e.to_string())?;
        let shown = std::path::Path::new(name)
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| name.to_string());
        Ok((shown, s))
    }

    /// Save atomically through `preset::save`; never overwrite unless `force`.
    pub fn save(scenario: &Scenario, path: &str, force: bool) -> Event {
        match crate::app::preset::save(scenario, std::path::Path::new(path), force) {
            Ok(()) => Event::Saved(Ok(path.to_string())),
            Err(crate::app::preset::PresetError::Exists { .. }) => {
                Event::SaveExists(path.to_string())
            }
            Err(e) => Event::Saved(Err(e.to_string())),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn served_presets_are_regular_capped_files_and_errors_do_not_quote_them() {
        use crate::app::preset::MAX_SERVED_PRESET_BYTES;
        let dir = std::env::temp_dir().join(format!("sleigh-roll-served-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let good = crate::app::preset::to_toml(&crate::app::preset::load("hill").unwrap());
        std::fs::write(dir.join("good.toml"), &good).unwrap();
        std::fs::write(dir.join("secret.txt"), "SECRET-CONTENTS = 1\n").unwrap();
        std::os::unix::fs::symlink(dir.join("secret.txt"), dir.join("link.toml")).unwrap();
        std::fs::write(dir.join("bad.toml"), "SECRET-CONTENTS = [\n").unwrap();
        let big = format!(
            "{good}\n#{}\n",
            "x".repeat(MAX_SERVED_PRESET_BYTES as usize)
        );
        std::fs::write(dir.join("big.toml"), big).unwrap();
        let st = Storage::Served {
            presets: dir.clone(),
            save: None,
        };
        let names: Vec<String> = st.list().into_iter().map(|e| e.name).collect();
        let has = |f: &str| names.iter().any(|n| n.ends_with(f));
        assert!(has("good.toml") && has("bad.toml"), "{names:?}");
        assert!(!has("link.toml") && !has("big.toml"), "{names:?}");
        let path = |f: &str| dir.join(f).display().to_string();
        assert_eq!(st.load(&path("good.toml")).unwrap().0, "good");
        let e = st.load(&path("bad.toml")).unwrap_err();
        assert!(e.contains("bad.toml: not a valid preset at line"), "{e}");
        assert!(!e.contains("SECRET"), "{e}");
        for f in ["link.toml", "big.toml", "secret.txt"] {
            let e = st.load(&path(f)).unwrap_err();
            assert!(e.contains("not one of this server's presets"), "{e}");
        }
        assert!(
            served_file(&dir.join("link.toml"))
                .unwrap_err()
                .contains("regular")
        );
        assert!(
            served_file(&dir.join("big.toml"))
                .unwrap_err()
                .contains("bytes")
        );
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn a_served_save_goes_to_its_owner_dir_and_names_the_file_only() {
        use std::os::unix::fs::PermissionsExt;
        let tmp = tempfile::tempdir().unwrap();
        let saves = tmp.path().join("saves");
        std::fs::create_dir(&saves).unwrap();
        let served = Storage::Served {
            presets: tmp.path().to_path_buf(),
            save: Some(saves.clone()),
        };
        assert_eq!(served.save_refusal(), None);
        let mine = served.owned_by("SHA256-abc");
        let s = Scenario::default();
        assert_eq!(
            mine.save(&s, "a.toml", false),
            Event::Saved(Ok("a.toml".into()))
        );
        let own = saves.join("SHA256-abc");
        assert!(own.join("a.toml").is_file());
        let mode = std::fs::metadata(&own).unwrap().permissions().mode() & 0o777;
        assert_eq!(mode, 0o700);
        // The confirmation sends the name back: asked with the name, then it overwrites.
        assert_eq!(
            mine.save(&s, "a.toml", false),
            Event::SaveExists("a.toml".into())
        );
        assert_eq!(
            mine.save(&s, "a.toml", true),
            Event::Saved(Ok("a.toml".into()))
        );
        // Another owner does not see the file.
        let theirs = served.owned_by("SHA256-def");
        assert_eq!(
            theirs.save(&s, "a.toml", false),
            Event::Saved(Ok("a.toml".into()))
        );
        // An error names the file, not the server's directory.
        std::fs::create_dir(own.join("d.toml")).unwrap();
        let Event::Saved(Err(e)) = mine.save(&s, "d.toml", true) else {
            panic!("a directory was replaced")
        };
        assert!(e.starts_with("d.toml is a directory"), "{e}");
        // Something else in the owner's place is refused.
        std::fs::write(saves.join("SHA256-file"), "x").unwrap();
        assert!(matches!(
            served.owned_by("SHA256-file").save(&s, "a.toml", false),
            Event::Saved(Err(_))
        ));
        let off = Storage::Served {
            presets: tmp.path().to_path_buf(),
            save: None,
        };
        assert!(off.save_refusal().is_some());
        assert_eq!(off.owned_by("x"), off);
        assert_eq!(Storage::Local.save_refusal(), None);
    }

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
