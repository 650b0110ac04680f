//! `preset::save` is safe: it never writes through a planted temp-file symlink, keeps the
//! permissions of a file it replaces, replaces nothing but a regular file (`save --out FIFO
//! --force` and `--out DEV --force` exit 1 naming the file type, never skipped: a device node of
//! our own as root, /dev/null otherwise), and leaves no temp file behind on
//! success, on error (EFBIG under a file-size limit) or when SIGTERM/SIGINT/SIGHUP ends it.
#![cfg(unix)]

use sleigh_roll::app::preset::{self, PresetError};
use sleigh_roll::app::scenario::Scenario;
use std::os::unix::fs::{PermissionsExt, symlink};
use std::path::Path;
use std::process::{Command, Output};

fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

fn mode(p: &Path) -> u32 {
    std::fs::metadata(p).unwrap().permissions().mode() & 0o777
}

#[test]
fn a_planted_symlink_at_the_old_temp_name_is_not_followed() {
    let dir = tempfile::tempdir().unwrap();
    let victim = dir.path().join("victim.txt");
    std::fs::write(&victim, "precious\n").unwrap();
    // The name the old implementation used: .NAME.PID.tmp.
    let planted = dir
        .path()
        .join(format!(".out.toml.{}.tmp", std::process::id()));
    symlink(&victim, &planted).unwrap();
    let out = dir.path().join("out.toml");
    preset::save(&Scenario::default(), &out, false).unwrap();
    assert_eq!(std::fs::read_to_string(&victim).unwrap(), "precious\n");
    assert_eq!(
        preset::load(out.to_str().unwrap()).unwrap(),
        Scenario::default()
    );
    // Again with --force over the existing file.
    preset::save(&Scenario::default(), &out, true).unwrap();
    assert_eq!(std::fs::read_to_string(&victim).unwrap(), "precious\n");
    assert!(std::fs::symlink_metadata(&planted).unwrap().is_symlink());
    assert_eq!(
        names(dir.path()),
        vec![
            format!(".out.toml.{}.tmp", std::process::id()),
            "out.toml".into(),
            "victim.txt".into()
        ]
    );
}

#[test]
fn force_over_a_read_only_file_keeps_its_mode() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("ro.toml");
    std::fs::write(&out, "old\n").unwrap();
    std::fs::set_permissions(&out, std::fs::Permissions::from_mode(0o444)).unwrap();
    let s = Scenario {
        description: "replaced".into(),
        ..Scenario::default()
    };
    preset::save(&s, &out, true).unwrap();
    assert_eq!(mode(&out), 0o444);
    assert_eq!(preset::load(out.to_str().unwrap()).unwrap(), s);
    // An unusual mode is kept exactly, too.
    std::fs::set_permissions(&out, std::fs::Permissions::from_mode(0o640)).unwrap();
    preset::save(&s, &out, true).unwrap();
    assert_eq!(mode(&out), 0o640);
    assert_eq!(names(dir.path()), vec!["ro.toml".to_string()]);
}

#[test]
fn a_new_file_gets_the_usual_mode_not_tempfiles_0600() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("new.toml");
    preset::save(&Scenario::default(), &out, false).unwrap();
    // Whatever the umask, group/other bits that File::create would give are not all dropped:
    // compare with a file created the ordinary way.
    let plain = dir.path().join("plain");
    std::fs::File::create(&plain).unwrap();
    assert_eq!(mode(&out), mode(&plain));
}

#[test]
fn errors_leave_no_temp_file() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("x.toml");
    preset::save(&Scenario::default(), &out, false).unwrap();
    // Exists without --force.
    let e = preset::save(&Scenario::default(), &out, false).unwrap_err();
    assert!(matches!(e, PresetError::Exists { .. }), "{e}");
    // The target is a directory: persisting (rename) fails after the temp file was written.
    let sub = dir.path().join("sub");
    std::fs::create_dir(&sub).unwrap();
    std::fs::write(sub.join("keep"), "x").unwrap();
    let e = preset::save(&Scenario::default(), &sub, true).unwrap_err();
    assert!(
        matches!(&e, PresetError::NotRegular { kind, .. } if kind == "a directory"),
        "{e}"
    );
    assert_eq!(
        names(dir.path()),
        vec!["sub".to_string(), "x.toml".to_string()]
    );
    // A directory that does not exist: nothing is created anywhere.
    let e = preset::save(&Scenario::default(), &dir.path().join("no/x.toml"), false).unwrap_err();
    assert!(matches!(e, PresetError::Io { .. }), "{e}");
    assert_eq!(
        names(dir.path()),
        vec!["sub".to_string(), "x.toml".to_string()]
    );
}

fn mkfifo(p: &Path) {
    use std::os::unix::ffi::OsStrExt;
    let c = std::ffi::CString::new(p.as_os_str().as_bytes()).unwrap();
    assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o644) }, 0, "mkfifo");
}

fn is_fifo(p: &Path) -> bool {
    use std::os::unix::fs::FileTypeExt;
    std::fs::symlink_metadata(p).unwrap().file_type().is_fifo()
}

fn is_char_device(p: &Path) -> bool {
    use std::os::unix::fs::FileTypeExt;
    std::fs::symlink_metadata(p)
        .unwrap()
        .file_type()
        .is_char_device()
}

fn save_cli(out: &Path, force: bool) -> Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_sleigh-roll"));
    c.args(["save", "--out"]).arg(out);
    if force {
        c.arg("--force");
    }
    c.output().unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn save_onto_a_fifo_exits_1_naming_the_file_type_and_keeps_it() {
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("pipe.toml");
    mkfifo(&fifo);
    for force in [false, true] {
        let o = save_cli(&fifo, force);
        assert_eq!(o.status.code(), Some(1), "force {force}: {}", stderr(&o));
        let e = stderr(&o);
        assert!(
            e.contains("pipe.toml is a FIFO (named pipe), not a regular file"),
            "{e}"
        );
        assert!(is_fifo(&fifo));
        assert_eq!(names(dir.path()), vec!["pipe.toml".to_string()]);
    }
    // Through a symbolic link, too; a dangling link is refused as well.
    let link = dir.path().join("link.toml");
    symlink(&fifo, &link).unwrap();
    let o = save_cli(&link, true);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("is a symbolic link to a FIFO (named pipe)"),
        "{}",
        stderr(&o)
    );
    assert!(std::fs::symlink_metadata(&link).unwrap().is_symlink() && is_fifo(&fifo));
    let dangling = dir.path().join("dangling.toml");
    symlink(dir.path().join("nowhere"), &dangling).unwrap();
    let o = save_cli(&dangling, true);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("a symbolic link to nothing"),
        "{}",
        stderr(&o)
    );
    assert!(!dir.path().join("nowhere").exists());
    assert_eq!(
        names(dir.path()),
        vec![
            "dangling.toml".to_string(),
            "link.toml".into(),
            "pipe.toml".into()
        ]
    );
}

/// Major/minor numbers of a character device (`st_rdev`); panics unless `p` is one.
fn char_device_numbers(p: &Path) -> u64 {
    use std::os::unix::fs::MetadataExt;
    assert!(
        is_char_device(p),
        "{} is not a character device",
        p.display()
    );
    std::fs::symlink_metadata(p).unwrap().rdev()
}

#[test]
fn save_onto_a_character_device_is_refused() {
    // /dev/null through the library and without --force (persist_noclobber never replaces).
    let e = preset::save(&Scenario::default(), Path::new("/dev/null"), false).unwrap_err();
    assert!(
        matches!(&e, PresetError::NotRegular { kind, .. } if kind == "a character device"),
        "{e}"
    );
    let null_rdev = char_device_numbers(Path::new("/dev/null"));
    // `save --out DEV --force` through the binary, never skipped. As root, onto a device node of
    // our own in a temporary directory (a copy of /dev/null's numbers), so that a broken check
    // could replace only that node. Unprivileged (or where mknod is refused even to root), onto
    // /dev/null itself: the refusal comes before anything is written, and a user who may not
    // write /dev could not replace it anyway.
    let dir = tempfile::tempdir().unwrap();
    let node = dir.path().join("null");
    let root = unsafe { libc::geteuid() } == 0;
    let made = root && {
        let c = std::ffi::CString::new(node.to_str().unwrap()).unwrap();
        let r = unsafe { libc::mknod(c.as_ptr(), libc::S_IFCHR | 0o666, null_rdev as libc::dev_t) };
        if r != 0 {
            eprintln!(
                "root, but mknod failed ({}): checking --force onto /dev/null",
                std::io::Error::last_os_error()
            );
        }
        r == 0
    };
    let target = if made {
        node.as_path()
    } else {
        Path::new("/dev/null")
    };
    eprintln!(
        "save --out {} --force (euid root: {root})",
        target.display()
    );
    for force in [true, false] {
        let o = save_cli(target, force);
        assert_eq!(o.status.code(), Some(1), "force {force}: {}", stderr(&o));
        let want = format!(
            "{} is a character device, not a regular file",
            target.display()
        );
        assert!(stderr(&o).contains(&want), "force {force}: {}", stderr(&o));
        assert_eq!(char_device_numbers(target), null_rdev, "force {force}");
        assert_eq!(char_device_numbers(Path::new("/dev/null")), null_rdev);
    }
    // No temporary file left beside the target (in its directory: /dev when unprivileged),
    // where the atomic write would make it (`.null.*.tmp`); our own directory holds the node
    // only.
    let beside = names(target.parent().unwrap());
    let temps: Vec<&String> = beside
        .iter()
        .filter(|n| n.starts_with(".null.") && n.ends_with(".tmp"))
        .collect();
    assert!(temps.is_empty(), "{temps:?}");
    assert_eq!(
        names(dir.path()),
        if made {
            vec!["null".to_string()]
        } else {
            vec![]
        }
    );
}

#[test]
fn save_onto_a_socket_or_through_a_link_to_a_regular_file() {
    let dir = tempfile::tempdir().unwrap();
    let sock = dir.path().join("s.toml");
    let _listener = std::os::unix::net::UnixListener::bind(&sock).unwrap();
    let e = preset::save(&Scenario::default(), &sock, true).unwrap_err();
    assert!(
        matches!(&e, PresetError::NotRegular { kind, .. } if kind == "a socket"),
        "{e}"
    );
    // A link to a regular file: the file is replaced, the link kept.
    let real = dir.path().join("real.toml");
    std::fs::write(&real, "old\n").unwrap();
    let link = dir.path().join("link.toml");
    symlink(&real, &link).unwrap();
    assert!(matches!(
        preset::save(&Scenario::default(), &link, false).unwrap_err(),
        PresetError::Exists { .. }
    ));
    preset::save(&Scenario::default(), &link, true).unwrap();
    assert!(std::fs::symlink_metadata(&link).unwrap().is_symlink());
    assert_eq!(
        preset::load(real.to_str().unwrap()).unwrap(),
        Scenario::default()
    );
    assert_eq!(
        names(dir.path()),
        vec!["link.toml".to_string(), "real.toml".into(), "s.toml".into()]
    );
}

#[test]
fn a_file_size_limit_fails_the_save_with_efbig_and_leaves_no_temp_file() {
    use std::os::unix::process::CommandExt;
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("x.toml");
    std::fs::write(&out, "old\n").unwrap();
    let mut c = Command::new(env!("CARGO_BIN_EXE_sleigh-roll"));
    c.args(["save", "--force", "--out"]).arg(&out);
    // SIGXFSZ is left at its default action here: the program ignores it itself, so the write
    // fails with EFBIG instead of the process being killed.
    unsafe {
        c.pre_exec(|| {
            let lim = libc::rlimit {
                rlim_cur: 64,
                rlim_max: 64,
            };
            if libc::setrlimit(libc::RLIMIT_FSIZE, &lim) != 0 {
                return Err(std::io::Error::last_os_error());
            }
            Ok(())
        });
    }
    let o = c.output().unwrap();
    assert_eq!(o.status.code(), Some(1), "{:?} {}", o.status, stderr(&o));
    assert!(stderr(&o).contains("File too large"), "{}", stderr(&o));
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "old\n");
    assert_eq!(names(dir.path()), vec!["x.toml".to_string()]);
}

/// The child of [`a_signal_during_a_write_removes_the_temporary_file`]: writes into
/// `$SIGNAL_CHILD_DIR/out.toml` and stalls there until signalled.
fn signal_child(dir: &Path) {
    use std::io::Write;
    sleigh_roll::app::atomic::remove_temporaries_on_signals().unwrap();
    let _ = sleigh_roll::app::atomic::write_with(&dir.join("out.toml"), false, |f| {
        f.write_all(b"partial")?;
        f.sync_all()?;
        std::fs::write(dir.join("ready"), "")?;
        std::thread::sleep(std::time::Duration::from_secs(30));
        Ok(())
    });
    std::process::exit(3);
}

#[test]
fn a_signal_during_a_write_removes_the_temporary_file() {
    use std::os::unix::process::ExitStatusExt;
    if let Some(dir) = std::env::var_os("SIGNAL_CHILD_DIR") {
        return signal_child(Path::new(&dir));
    }
    // This test's name as its binary lists it: the module path without the crate's name.
    let path = concat!(
        module_path!(),
        "::a_signal_during_a_write_removes_the_temporary_file"
    );
    let name = path.split_once("::").map_or(path, |(_, rest)| rest);
    for sig in [libc::SIGTERM, libc::SIGINT, libc::SIGHUP] {
        let dir = tempfile::tempdir().unwrap();
        let mut child = Command::new(std::env::current_exe().unwrap())
            .args([name, "--exact", "--test-threads=1"])
            .env("SIGNAL_CHILD_DIR", dir.path())
            .stdout(std::process::Stdio::null())
            .spawn()
            .unwrap();
        let t0 = std::time::Instant::now();
        while !dir.path().join("ready").exists() {
            assert!(
                t0.elapsed().as_secs() < 20,
                "the child never started writing"
            );
            std::thread::sleep(std::time::Duration::from_millis(10));
        }
        // The temporary file is there, with the partial content.
        let temps: Vec<String> = names(dir.path())
            .into_iter()
            .filter(|n| n.starts_with(".out.toml.") && n.ends_with(".tmp"))
            .collect();
        assert_eq!(temps.len(), 1, "{:?}", names(dir.path()));
        unsafe { libc::kill(child.id() as i32, sig) };
        let status = child.wait().unwrap();
        assert_eq!(status.signal(), Some(sig), "{status:?}");
        assert_eq!(names(dir.path()), vec!["ready".to_string()], "signal {sig}");
    }
}

/// `cmd` with a file-size limit of `bytes` (RLIMIT_FSIZE; SIGXFSZ left at its default action,
/// which the program ignores itself).
fn with_file_size_limit(cmd: &mut Command, bytes: u64) {
    use std::os::unix::process::CommandExt;
    unsafe {
        cmd.pre_exec(move || {
            let lim = libc::rlimit {
                rlim_cur: bytes,
                rlim_max: bytes,
            };
            if libc::setrlimit(libc::RLIMIT_FSIZE, &lim) != 0 {
                return Err(std::io::Error::last_os_error());
            }
            Ok(())
        });
    }
}

#[test]
fn a_file_size_limit_fails_a_figure_with_efbig_and_leaves_no_temp_file() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("fig.svg");
    std::fs::write(&out, "old\n").unwrap();
    let mut c = Command::new(env!("CARGO_BIN_EXE_sleigh-roll"));
    c.args([
        "--preset",
        "hill",
        "--set",
        "chart.grid=[20,10]",
        "figure",
        "--out",
    ])
    .arg(&out);
    with_file_size_limit(&mut c, 256);
    let o = c.output().unwrap();
    assert_eq!(o.status.code(), Some(1), "{:?} {}", o.status, stderr(&o));
    assert!(stderr(&o).contains("File too large"), "{}", stderr(&o));
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "old\n");
    assert_eq!(names(dir.path()), vec!["fig.svg".to_string()]);
}

#[test]
fn a_full_disk_fails_the_write_and_leaves_no_temp_file() {
    use std::io::Write;
    // ENOSPC as the file system reports it, after part of the bytes went out.
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("x.csv");
    std::fs::write(&out, "old\n").unwrap();
    let e = sleigh_roll::app::atomic::write_with(&out, true, |f| {
        f.write_all(b"partial")?;
        Err(std::io::Error::from_raw_os_error(libc::ENOSPC))
    })
    .unwrap_err();
    assert!(e.to_string().contains("No space left on device"), "{e}");
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "old\n");
    assert_eq!(names(dir.path()), vec!["x.csv".to_string()]);
}

#[test]
fn save_to_dev_stdout_with_force_is_refused_when_stdout_is_a_pipe() {
    // /dev/stdout is a symbolic link (to /proc/self/fd/1): the pipe behind it is named, and
    // the link is kept (the report: it was replaced by a regular file).
    let before = std::fs::symlink_metadata("/dev/stdout")
        .map(|m| m.file_type().is_symlink())
        .ok();
    let o = save_cli(Path::new("/dev/stdout"), true);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("/dev/stdout is a symbolic link to a FIFO (named pipe)"),
        "{}",
        stderr(&o)
    );
    assert!(o.stdout.is_empty());
    assert_eq!(
        std::fs::symlink_metadata("/dev/stdout")
            .map(|m| m.file_type().is_symlink())
            .ok(),
        before
    );
}
