//! Atomic file writes (presets, exports, figures): the bytes go to a temporary file with a
//! random name in the target's directory (`tempfile`: O_EXCL, so a planted file or symlink is
//! never followed), are synced, and the file is renamed into place. Nothing else is ever
//! replaced:
//!
//! - a target that exists and is not a regular file (a directory, FIFO, socket, device, or a
//!   symbolic link to one of them, or to nothing) is refused before anything is written
//!   ([`WriteError::NotRegular`], naming the file type); a symbolic link to a regular file is
//!   written through (its target is replaced, the link kept);
//! - without `force` an existing target is refused ([`WriteError::Exists`]);
//! - the temporary file is removed on every error (EFBIG, ENOSPC, ...) and, once
//!   [`remove_temporaries_on_signals`] is installed, when SIGTERM, SIGINT or SIGHUP ends the
//!   process during a write ([`ignore_file_size_signal`] turns a file-size limit into EFBIG);
//!   [`remove_unfinished`] removes those of writes still running when the program exits.
//!
//! A replaced file keeps its permissions; a new one gets 0666 minus the umask. The check and
//! the rename are separate steps: a file swapped in between by someone who can write the
//! directory is replaced (rename(2) replaces only a file or an empty directory).

use std::ffi::CString;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicPtr, Ordering};

/// Why a write did not happen (the target is untouched, no temporary file is left).
#[derive(Debug, thiserror::Error)]
pub enum WriteError {
    /// The target exists and overwriting was not asked for.
    #[error("already exists")]
    Exists,
    /// The target exists and is not a regular file: the file type, e.g. "a FIFO (named pipe)".
    #[error("is {0}, not a regular file: nothing was written")]
    NotRegular(String),
    /// Creating, writing, syncing or renaming failed.
    #[error(transparent)]
    Io(#[from] std::io::Error),
}

/// Write `bytes` to `path` atomically (see the module docs).
pub fn write(path: &Path, bytes: &[u8], force: bool) -> Result<(), WriteError> {
    write_with(path, force, |f| f.write_all(bytes))
}

/// Write to `path` atomically what `fill` writes into the temporary file.
pub fn write_with(
    path: &Path,
    force: bool,
    fill: impl FnOnce(&mut std::fs::File) -> std::io::Result<()>,
) -> Result<(), WriteError> {
    let target = match existing(path)? {
        None => path.to_path_buf(),
        Some(_) if !force => return Err(WriteError::Exists),
        Some(resolved) => resolved,
    };
    let dir = match target.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let file_name = target
        .file_name()
        .ok_or_else(|| std::io::Error::other("not a file name"))?
        .to_string_lossy()
        .into_owned();
    // A replaced file keeps its permissions (even read-only: the rename needs only the
    // directory to be writable).
    let keep = if force {
        std::fs::metadata(&target).ok().map(|m| m.permissions())
    } else {
        None
    };
    let prefix = format!(".{file_name}.");
    let mut builder = tempfile::Builder::new();
    builder.prefix(&prefix).suffix(".tmp");
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        // tempfile's default is 0600; a new file is created like `File::create` (0666 minus
        // the umask).
        builder.permissions(std::fs::Permissions::from_mode(0o666));
    }
    let mut tmp = builder.tempfile_in(&dir)?;
    // On any error below, dropping `tmp` (or the persist error that owns it) removes it.
    let _pending = Pending::register(tmp.path());
    fill(tmp.as_file_mut())?;
    if let Some(p) = keep {
        tmp.as_file().set_permissions(p)?;
    }
    tmp.as_file().sync_all()?;
    let persisted = if force {
        tmp.persist(&target)
    } else {
        tmp.persist_noclobber(&target)
    };
    match persisted {
        Ok(_) => {
            if let Ok(d) = std::fs::File::open(&dir) {
                let _ = d.sync_all();
            }
            Ok(())
        }
        Err(e) if e.error.kind() == std::io::ErrorKind::AlreadyExists => Err(WriteError::Exists),
        Err(e) => Err(WriteError::Io(e.error)),
    }
}

/// None when nothing is at `path`; the regular file to replace when one is there (through a
/// symbolic link: its target); [`WriteError::NotRegular`] for anything else.
fn existing(path: &Path) -> Result<Option<PathBuf>, WriteError> {
    let meta = match std::fs::symlink_metadata(path) {
        Ok(m) => m,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(e.into()),
    };
    if meta.is_file() {
        return Ok(Some(path.to_path_buf()));
    }
    if !meta.file_type().is_symlink() {
        return Err(WriteError::NotRegular(file_type(&meta).to_string()));
    }
    let to = std::fs::read_link(path)
        .map(|t| t.display().to_string())
        .unwrap_or_default();
    match std::fs::metadata(path) {
        Ok(m) if m.is_file() => Ok(Some(std::fs::canonicalize(path)?)),
        Ok(m) => Err(WriteError::NotRegular(format!(
            "a symbolic link to {} ({to})",
            file_type(&m)
        ))),
        Err(_) => Err(WriteError::NotRegular(format!(
            "a symbolic link to nothing ({to})"
        ))),
    }
}

/// The type of a file in words: "a directory", "a FIFO (named pipe)", ...
pub fn file_type(meta: &std::fs::Metadata) -> &'static str {
    let t = meta.file_type();
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if t.is_fifo() {
            return "a FIFO (named pipe)";
        } else if t.is_char_device() {
            return "a character device";
        } else if t.is_block_device() {
            return "a block device";
        } else if t.is_socket() {
            return "a socket";
        }
    }
    if t.is_dir() {
        "a directory"
    } else if t.is_symlink() {
        "a symbolic link"
    } else if t.is_file() {
        "a regular file"
    } else {
        "not a regular file"
    }
}

/// The temporary files being written, for the signal handler: each slot holds a path (a
/// leaked `CString`) or null. Whoever swaps a path out of its slot owns it, so the handler
/// and the writer never both touch one; the handler never frees (the process is ending).
const SLOTS: usize = 64;
static PENDING: [AtomicPtr<libc::c_char>; SLOTS] =
    [const { AtomicPtr::new(std::ptr::null_mut()) }; SLOTS];

/// A temporary file registered in [`PENDING`] while it exists (unregistered on drop). With
/// every slot taken, the file is not registered (the signal cleanup is best effort).
struct Pending(Option<usize>);

impl Pending {
    fn register(path: &Path) -> Self {
        use std::os::unix::ffi::OsStrExt;
        let Ok(c) = CString::new(path.as_os_str().as_bytes()) else {
            return Self(None);
        };
        let raw = c.into_raw();
        for (i, slot) in PENDING.iter().enumerate() {
            if slot
                .compare_exchange(
                    std::ptr::null_mut(),
                    raw,
                    Ordering::AcqRel,
                    Ordering::Relaxed,
                )
                .is_ok()
            {
                return Self(Some(i));
            }
        }
        // SAFETY: `raw` came from `into_raw` just above and was never shared.
        drop(unsafe { CString::from_raw(raw) });
        Self(None)
    }
}

impl Drop for Pending {
    fn drop(&mut self) {
        if let Some(i) = self.0 {
            let raw = PENDING[i].swap(std::ptr::null_mut(), Ordering::AcqRel);
            if !raw.is_null() {
                // SAFETY: only `register` stores pointers (from `into_raw`), and the swap made
                // this the only owner.
                drop(unsafe { CString::from_raw(raw) });
            }
        }
    }
}

/// Remove the temporary files of writes still running in other threads when the program is
/// about to exit (a signal ended the explorer or the server): those writes fail instead.
pub fn remove_unfinished() {
    remove_pending();
}

/// Remove every temporary file being written (async-signal-safe: atomics and unlink(2)).
fn remove_pending() {
    for slot in &PENDING {
        let raw = slot.swap(std::ptr::null_mut(), Ordering::AcqRel);
        if !raw.is_null() {
            // SAFETY: a NUL-terminated path from `CString::into_raw`, owned after the swap.
            unsafe { libc::unlink(raw) };
        }
    }
}

/// For commands that end by the default action of SIGTERM, SIGINT and SIGHUP (`save`,
/// `figure`): remove the temporary file of a write in progress, then end the process as the
/// signal would have (same exit status). Not for the explorer or `serve`, which handle these
/// signals themselves and finish their writes.
pub fn remove_temporaries_on_signals() -> std::io::Result<()> {
    use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
    for sig in [SIGTERM, SIGINT, SIGHUP] {
        // SAFETY: the action is async-signal-safe (atomics, unlink, then signal-hook's
        // emulation of the default action, made for signal handlers).
        unsafe {
            signal_hook::low_level::register(sig, move || {
                remove_pending();
                let _ = signal_hook::low_level::emulate_default_handler(sig);
            })?;
        }
    }
    Ok(())
}

/// Ignore SIGXFSZ, so that a write past the file-size limit (RLIMIT_FSIZE) fails with EFBIG
/// (and the temporary file is removed) instead of killing the process.
pub fn ignore_file_size_signal() {
    // SAFETY: setting a signal's disposition to SIG_IGN has no preconditions.
    unsafe {
        libc::signal(libc::SIGXFSZ, libc::SIG_IGN);
    }
}
