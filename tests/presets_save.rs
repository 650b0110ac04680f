//! `preset::save` is safe: it never writes through a planted temp-file symlink, keeps the
//! permissions of a file it replaces, and leaves no temp file behind on success or error.
#![cfg(unix)]

use sleigh_roll::app::preset::{self, PresetError};
use sleigh_roll::app::scenario::Scenario;
use std::os::unix::fs::{PermissionsExt, symlink};
use std::path::Path;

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
    assert!(matches!(e, PresetError::Io { .. }), "{e}");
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
