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
    // Every check waits for all it reads (a frame can reach tmux in pieces).
    t.wait("the unsaved-edits question", |s| {
        s.contains("anyway?") && s.contains("unsaved edits")
    });
    // n keeps the edit.
    t.keys(&["n"]);
    t.wait("not loaded, the edit kept", |s| {
        status(s).contains("not loaded") && status(s).contains("hill [+]")
    });
    // Confirmed load, then undo.
    t.keys(&["p"]);
    t.wait_for("Presets");
    t.keys(&["Down", "Enter"]);
    t.wait_for("anyway?");
    t.keys(&["y"]);
    // (The status line is drawn left to right: the name and its [+] before the message.)
    let s = t.wait("loaded, no edits", |s| {
        status(s).contains("loaded preset") && !status(s).contains("[+]")
    });
    let loaded = status(&s).split_whitespace().next().unwrap().to_string();
    assert_ne!(loaded, "hill", "{s}");
    t.keys(&["u"]);
    t.wait("undone, the edit back", |s| {
        status(s).contains("preset load undone") && status(s).contains("hill [+]")
    });
    t.keys(&["Q"]);
}
