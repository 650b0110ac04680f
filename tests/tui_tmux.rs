//! The explorer binary in tmux, as a user meets it: loading a preset with unsaved edits asks,
//! `n` keeps the edits, and `u` after a confirmed load returns to them.

#[path = "support/tmux.rs"]
mod tmux;
use tmux::Tmux;

const BIN: &str = env!("CARGO_BIN_EXE_sleigh-roll");

/// The status line (the screen's last non-empty line).
fn status(screen: &str) -> String {
    screen
        .lines()
        .rev()
        .find(|l| !l.trim().is_empty())
        .unwrap_or_default()
        .to_string()
}

#[test]
fn loading_a_preset_with_unsaved_edits_asks_and_undo_restores() {
    let dir = tempfile::tempdir().unwrap();
    let Some(t) = Tmux::start(
        "load",
        120,
        40,
        dir.path(),
        &[("TERM", "xterm-256color"), ("LANG", "C.UTF-8")],
        &[BIN, "--preset", "hill"],
    ) else {
        return;
    };
    t.wait("chart done", |s| status(s).contains("chart done"));
    // An edit: zoom in.
    t.keys(&["+"]);
    t.wait("[+]", |s| status(s).contains("hill [+]"));
    // p, Enter (the picker opens on the current preset) asks.
    t.keys(&["p"]);
    t.wait_for("Presets");
    t.keys(&["Down", "Enter"]);
    let s = t.wait_for("anyway?");
    assert!(s.contains("unsaved edits"), "{s}");
    // n keeps the edit.
    t.keys(&["n"]);
    let s = t.wait("not loaded", |s| status(s).contains("not loaded"));
    assert!(status(&s).contains("hill [+]"), "{s}");
    // Confirmed load, then undo.
    t.keys(&["p"]);
    t.wait_for("Presets");
    t.keys(&["Down", "Enter"]);
    t.wait_for("anyway?");
    t.keys(&["y"]);
    let s = t.wait("loaded", |s| status(s).contains("loaded preset"));
    assert!(!status(&s).contains("[+]"), "{s}");
    let loaded = status(&s).split_whitespace().next().unwrap().to_string();
    assert_ne!(loaded, "hill", "{s}");
    t.keys(&["u"]);
    let s = t.wait("undone", |s| status(s).contains("preset load undone"));
    assert!(status(&s).contains("hill [+]"), "{s}");
    t.keys(&["Q"]);
}
