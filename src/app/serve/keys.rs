//! The server's host key (generated on first start, kept mode 0600) and the clients' keys
//! (an OpenSSH `authorized_keys` file).

use anyhow::{Context, Result, bail};
use russh::keys::ssh_key::{LineEnding, authorized_keys::Entry};
use russh::keys::{Algorithm, HashAlg, PrivateKey, PublicKey};
use std::io::Write;
use std::path::{Path, PathBuf};

/// The default host key path: `$XDG_STATE_HOME/sleigh-roll/ssh_host_ed25519_key`, else
/// `~/.local/state/sleigh-roll/ssh_host_ed25519_key`.
pub fn default_host_key_path() -> Result<PathBuf> {
    let state = match std::env::var_os("XDG_STATE_HOME").filter(|v| !v.is_empty()) {
        Some(d) => PathBuf::from(d),
        None => home()?.join(".local").join("state"),
    };
    Ok(state.join("sleigh-roll").join("ssh_host_ed25519_key"))
}

/// The default authorized keys file: `~/.ssh/authorized_keys`.
pub fn default_authorized_keys_path() -> Result<PathBuf> {
    Ok(home()?.join(".ssh").join("authorized_keys"))
}

fn home() -> Result<PathBuf> {
    std::env::var_os("HOME")
        .filter(|v| !v.is_empty())
        .map(PathBuf::from)
        .context("HOME is not set: give the path explicitly")
}

/// The host key at `path`; when the file does not exist, a new Ed25519 key is generated and
/// written there (mode 0600, parent directories created mode 0700). True when generated.
pub fn load_or_create_host_key(path: &Path) -> Result<(PrivateKey, bool)> {
    match std::fs::read_to_string(path) {
        Ok(text) => {
            let key = PrivateKey::from_openssh(&text)
                .with_context(|| format!("{}: not an OpenSSH private key", path.display()))?;
            if key.is_encrypted() {
                bail!("{}: the host key is passphrase-protected", path.display());
            }
            Ok((key, false))
        }
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            let key = PrivateKey::random(&mut rand::rng(), Algorithm::Ed25519)
                .context("generating the host key")?;
            write_private(path, &key)?;
            Ok((key, true))
        }
        Err(e) => Err(e).with_context(|| format!("reading the host key {}", path.display())),
    }
}

/// Write a private key to a new file, readable by its owner only.
fn write_private(path: &Path, key: &PrivateKey) -> Result<()> {
    use std::os::unix::fs::{DirBuilderExt, OpenOptionsExt};
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::DirBuilder::new()
            .recursive(true)
            .mode(0o700)
            .create(dir)
            .with_context(|| format!("creating {}", dir.display()))?;
    }
    let text = key
        .to_openssh(LineEnding::LF)
        .context("encoding the host key")?;
    let mut f = std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .mode(0o600)
        .open(path)
        .with_context(|| format!("creating the host key {}", path.display()))?;
    f.write_all(text.as_bytes())
        .and_then(|()| f.sync_all())
        .with_context(|| format!("writing the host key {}", path.display()))
}

/// `SHA256:...`, as `ssh-keygen -l` prints it.
pub fn fingerprint(key: &PublicKey) -> String {
    key.fingerprint(HashAlg::Sha256).to_string()
}

/// Who may log in.
#[derive(Debug, Clone)]
pub enum Access {
    /// `--open`: any key.
    Open,
    /// The keys of an authorized_keys file.
    Keys(Vec<PublicKey>),
}

impl Access {
    /// True when `key` may log in (compared by key material, not comment).
    pub fn allows(&self, key: &PublicKey) -> bool {
        match self {
            Access::Open => true,
            Access::Keys(keys) => keys.iter().any(|k| k.key_data() == key.key_data()),
        }
    }

    /// The export directory name of an authenticated key: the [`EXPORT_DIR_OPTION`] of its
    /// line in authorized_keys (the server's file; the client's own comment is never read),
    /// else `exports::owner_dir` (its fingerprint).
    pub fn owner_dir(&self, key: &PublicKey) -> String {
        let named = match self {
            Access::Open => None,
            Access::Keys(keys) => keys
                .iter()
                .find(|k| k.key_data() == key.key_data())
                .and_then(|k| export_dir_option(k.comment().as_str_lossy()).ok()?),
        };
        named.unwrap_or_else(|| super::exports::owner_dir(key))
    }
}

/// A word `export-dir=NAME` in a key's comment in authorized_keys names that key's export
/// directory under `--allow-save DIR` (`DIR/NAME` instead of `DIR/SHA256-<fingerprint>`;
/// several keys of one user may name the same one). NAME: 1 to 64 of `A-Z a-z 0-9 . _ -`,
/// not starting with `.` nor `SHA256-` (the fingerprint directories).
pub const EXPORT_DIR_OPTION: &str = "export-dir=";

/// The export directory a key comment names, None when it names none, or why the name is
/// refused.
fn export_dir_option(comment: &str) -> Result<Option<String>, String> {
    let mut found = None;
    for word in comment.split_whitespace() {
        let Some(name) = word.strip_prefix(EXPORT_DIR_OPTION) else {
            continue;
        };
        let ok = (1..=64).contains(&name.len())
            && name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || matches!(c, '.' | '_' | '-'))
            && !name.starts_with('.')
            && !name.starts_with("SHA256-");
        if !ok {
            return Err(format!(
                "{EXPORT_DIR_OPTION}{name:?}: an export directory name is 1 to 64 of \
                 A-Z a-z 0-9 . _ -, not starting with '.' or 'SHA256-'"
            ));
        }
        if found.replace(name.to_string()).is_some() {
            return Err(format!("more than one {EXPORT_DIR_OPTION} in the comment"));
        }
    }
    Ok(found)
}

/// The public keys of an OpenSSH `authorized_keys` file (options such as `from=` are not
/// supported: a line with options is an error naming the line, never silently widened). Only
/// Ed25519 and RSA keys can log in to this server (its SSH library is built with those); a
/// line with another kind (ECDSA, DSA, a security key) is an error naming the line and the
/// kind, rather than a key that would silently never work.
pub fn read_authorized_keys(path: &Path) -> Result<Vec<PublicKey>> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("reading the authorized keys {}", path.display()))?;
    parse_authorized_keys(&text)
        .map_err(|(line, e)| anyhow::anyhow!("{}:{line}: {e}", path.display()))
}

fn parse_authorized_keys(text: &str) -> Result<Vec<PublicKey>, (usize, String)> {
    let mut keys = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let entry: Entry = line
            .parse()
            .map_err(|e| (i + 1, format!("not an OpenSSH public key line ({e})")))?;
        if !entry.config_opts().is_empty() {
            return Err((
                i + 1,
                format!(
                    "key options ({}) are not supported by sleigh-roll serve",
                    entry.config_opts().as_str()
                ),
            ));
        }
        let algorithm = entry.public_key().algorithm();
        if !matches!(algorithm, Algorithm::Ed25519 | Algorithm::Rsa { .. }) {
            return Err((
                i + 1,
                format!(
                    "{} keys are not supported by sleigh-roll serve: use an Ed25519 key \
                     (ssh-keygen -t ed25519) or an RSA key",
                    algorithm.as_str()
                ),
            ));
        }
        export_dir_option(entry.public_key().comment().as_str_lossy()).map_err(|e| (i + 1, e))?;
        keys.push(entry.public_key().clone());
    }
    Ok(keys)
}

#[cfg(test)]
mod tests {
    use super::*;

    const ED: &str = "ssh-ed25519 AAAAC3NzaC1lZDI1NTE5AAAAIOu4s4hn0m7oLDrSV3VNoyBiG+Ywcd2p5gMgfGGTAqHr alice@lab";

    const ECDSA: &str = "ecdsa-sha2-nistp256 AAAAE2VjZHNhLXNoYTItbmlzdHAyNTYAAAAIbmlzdHAyNTYAAABBBHcaFhTfxLkp5/uhhp2zMv7p4SEYbMQZuH7BOM89LSOKodS9g3IajFoD7AdDcg5RgEf7miMF8v8Ysgl/VYq4xAs= bob@lab";

    const RSA: &str = "ssh-rsa AAAAB3NzaC1yc2EAAAADAQABAAABAQCxig5tK+9Vde0lPdlOWJa7JDXHTtTngvrl3Sc0Zk8V1nXRgkznq47yDZ3W4NknhZQ+aDZr7UwAfigHyJ2WUSeIt6LPmadQnQmxCKaIBHGou9WVl7K2Aw8PsF8G933930pEqPmrYQWvRQHsj9ClSbpZ5ZWZKOzTRmWDSYttfqjTKGdQ/OCufm231JNE9pbbz02qGxm252i1Yyz8KEm7AiDao9OxPlMk/XpU7K46emEHE1w40pbpnLjhCpwHFPgspv2+NAJeeIxo6V2n+AxHcC5l9V5ePfO7PW7PFB/weW45Nt4bC6UYykWeC95OSEpzLFRFaj9fb85YtobP3jQGAy0t carol@lab";

    #[test]
    fn an_export_dir_option_in_the_comment_names_the_directory() {
        let named = ED.replace("alice@lab", "alice@lab export-dir=alice.k1");
        let keys = parse_authorized_keys(&format!("{named}\n{RSA}\n")).unwrap();
        let access = Access::Keys(keys);
        let alice = PublicKey::from_openssh(ED).unwrap();
        assert_eq!(access.owner_dir(&alice), "alice.k1");
        // Without the option: the fingerprint's directory; under --open too.
        let carol = PublicKey::from_openssh(RSA).unwrap();
        assert_eq!(
            access.owner_dir(&carol),
            crate::app::serve::exports::owner_dir(&carol)
        );
        assert!(access.owner_dir(&carol).starts_with("SHA256-"));
        let offered = PublicKey::from_openssh(&named).unwrap();
        assert_eq!(
            Access::Open.owner_dir(&offered),
            crate::app::serve::exports::owner_dir(&offered)
        );
        for bad in ["../x", "", ".hidden", "SHA256-abc", "a/b", &"x".repeat(65)] {
            let line = ED.replace("alice@lab", &format!("export-dir={bad}"));
            let (n, e) = parse_authorized_keys(&format!("# c\n{line}\n")).unwrap_err();
            assert!(
                n == 2 && e.contains("an export directory name is"),
                "{bad}: {e}"
            );
        }
        let two = ED.replace("alice@lab", "export-dir=a export-dir=b");
        let (_, e) = parse_authorized_keys(&two).unwrap_err();
        assert!(e.contains("more than one"), "{e}");
    }

    #[test]
    fn authorized_keys_lines_comments_and_errors() {
        let text = format!("# users\n\n{ED}\n");
        let keys = parse_authorized_keys(&text).unwrap();
        assert_eq!(keys.len(), 1);
        assert_eq!(keys[0].comment().as_str_lossy(), "alice@lab");
        let access = Access::Keys(keys.clone());
        // Same key, other comment: allowed.
        let other_comment = PublicKey::from_openssh(&ED.replace("alice@lab", "x")).unwrap();
        assert!(access.allows(&other_comment));
        let stranger = PrivateKey::random(&mut rand::rng(), Algorithm::Ed25519).unwrap();
        assert!(!access.allows(stranger.public_key()));
        assert!(Access::Open.allows(stranger.public_key()));
        let (line, e) = parse_authorized_keys(&format!("{ED}\nssh-ed25519 garbage\n")).unwrap_err();
        assert_eq!(line, 2, "{e}");
        let (line, e) = parse_authorized_keys(&format!("from=\"10.0.0.1\" {ED}\n")).unwrap_err();
        assert!(line == 1 && e.contains("options"), "{e}");
        // ECDSA (generated with ssh-keygen -t ecdsa): refused, naming the line and the kind.
        let (line, e) = parse_authorized_keys(&format!("{ED}\n# x\n{ECDSA}\n")).unwrap_err();
        assert!(line == 3 && e.contains("ecdsa-sha2-nistp256"), "{e}");
        assert_eq!(parse_authorized_keys(RSA).unwrap().len(), 1);
    }

    #[test]
    fn host_key_is_generated_once_mode_0600_and_kept() {
        use std::os::unix::fs::PermissionsExt;
        let dir = std::env::temp_dir().join(format!("sleigh-roll-hostkey-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let path = dir.join("sub").join("host_key");
        let (k1, created) = load_or_create_host_key(&path).unwrap();
        assert!(created);
        let mode = std::fs::metadata(&path).unwrap().permissions().mode() & 0o777;
        assert_eq!(mode, 0o600);
        let (k2, created) = load_or_create_host_key(&path).unwrap();
        assert!(!created);
        assert_eq!(fingerprint(k1.public_key()), fingerprint(k2.public_key()));
        assert!(fingerprint(k1.public_key()).starts_with("SHA256:"));
        std::fs::write(&path, "not a key").unwrap();
        assert!(load_or_create_host_key(&path).is_err());
        let _ = std::fs::remove_dir_all(&dir);
    }
}
