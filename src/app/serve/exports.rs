//! Each key's own export directory under `serve --allow-save DIR`, and the paths an SFTP
//! client may name in it.
//!
//! A session authenticated with a key saves and exports into `DIR/<owner>`, where the owner
//! name is the key's SHA-256 fingerprint ([`owner_dir`]), so two users never share a file name
//! and the same key finds its files again in its next connection. The SFTP subsystem shows that
//! directory as `/`: it holds only files (saves and exports are plain names), so a path is
//! either the directory itself or one file name in it ([`resolve`]); `..`, subdirectories and
//! the dot files of writes in progress are refused.

use russh::keys::{HashAlg, PublicKey};

/// The directory name of a key's exports: `SHA256-` and the fingerprint's base64 with `/` and
/// `+` replaced by `_` and `-` (a file name, as `ssh-keygen -l` shows the key otherwise).
pub fn owner_dir(key: &PublicKey) -> String {
    let fp = key.fingerprint(HashAlg::Sha256).to_string();
    let b64 = fp.strip_prefix("SHA256:").unwrap_or(&fp);
    let safe: String = b64
        .chars()
        .map(|c| match c {
            '/' => '_',
            '+' => '-',
            c => c,
        })
        .collect();
    format!("SHA256-{safe}")
}

/// What an SFTP path names inside the owner's directory.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Target {
    /// The directory itself (`/`, `.`, empty).
    Root,
    /// One file in it, by name.
    File(String),
}

/// Why a path is refused.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Refused {
    /// A `..` component: nothing above the directory is reachable.
    Parent,
    /// More than one name: the directory has no subdirectories.
    Nested,
    /// A dot file (a write in progress, or hidden).
    Hidden,
}

impl std::fmt::Display for Refused {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Refused::Parent => "'..' is not allowed: only your export directory is served",
            Refused::Nested => "no such directory: your export directory holds only files",
            Refused::Hidden => "hidden files are not served",
        })
    }
}

/// The target of `path`, absolute (from the directory shown as `/`) or relative (to it).
pub fn resolve(path: &str) -> Result<Target, Refused> {
    let mut names = Vec::new();
    for part in path.split('/') {
        match part {
            "" | "." => {}
            ".." => return Err(Refused::Parent),
            name => names.push(name),
        }
    }
    match names.as_slice() {
        [] => Ok(Target::Root),
        [name] if name.starts_with('.') => Err(Refused::Hidden),
        [name] if !name.contains(['\0', '\\']) => Ok(Target::File((*name).to_string())),
        _ => Err(Refused::Nested),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paths_stay_in_the_directory() {
        for root in ["", ".", "/", "//", "/./", "./."] {
            assert_eq!(resolve(root), Ok(Target::Root), "{root:?}");
        }
        for (p, name) in [
            ("default-chart.svg", "default-chart.svg"),
            ("/default-chart.svg", "default-chart.svg"),
            ("./a.csv", "a.csv"),
            ("//a.csv", "a.csv"),
        ] {
            assert_eq!(resolve(p), Ok(Target::File(name.into())), "{p:?}");
        }
        for p in ["..", "/..", "../x", "/../../etc/passwd", "a/../b", "./.."] {
            assert_eq!(resolve(p), Err(Refused::Parent), "{p:?}");
        }
        for p in ["/etc/passwd", "sub/a.csv", "a\\b"] {
            assert_eq!(resolve(p), Err(Refused::Nested), "{p:?}");
        }
        assert_eq!(resolve(".a.csv.x1.tmp"), Err(Refused::Hidden));
    }

    #[test]
    fn owner_dir_is_a_plain_name_per_key() {
        let a = russh::keys::PrivateKey::random(&mut rand::rng(), russh::keys::Algorithm::Ed25519)
            .unwrap();
        let b = russh::keys::PrivateKey::random(&mut rand::rng(), russh::keys::Algorithm::Ed25519)
            .unwrap();
        let (da, db) = (owner_dir(a.public_key()), owner_dir(b.public_key()));
        assert_ne!(da, db);
        assert_eq!(da, owner_dir(a.public_key()));
        assert!(da.starts_with("SHA256-") && da.len() == 7 + 43, "{da}");
        assert_eq!(resolve(&da), Ok(Target::File(da.clone())));
    }
}
