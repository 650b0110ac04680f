//! The explorer binary in tmux, as a user meets it: loading a preset with unsaved edits asks,
//! `n` keeps the edits, and `u` after a confirmed load returns to them; a configuration file's
//! theme changes the chart's colours, and a broken one starts with defaults and says where.

#[path = "support/tmux.rs"]
mod tmux;
use std::path::Path;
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

/// The explorer with `args` in a 120 x 40 tmux session in `dir`, TERM xterm-256color and a
/// UTF-8 locale plus `env`; None without tmux.
fn explorer(name: &str, dir: &Path, env: &[(&str, &str)], args: &[&str]) -> Option<Tmux> {
    let env = [&[("TERM", "xterm-256color"), ("LANG", "C.UTF-8")], env].concat();
    Tmux::start(name, 120, 40, dir, &env, &[&[BIN], args].concat())
}

/// Wait until `pred` holds for the status line; the whole screen.
fn wait_status(t: &Tmux, what: &str, pred: impl Fn(&str) -> bool) -> String {
    t.wait(what, |s| pred(&status(s)))
}

#[test]
fn loading_a_preset_with_unsaved_edits_asks_and_undo_restores() {
    let dir = tempfile::tempdir().unwrap();
    let Some(t) = explorer("load", dir.path(), &[], &["--preset", "hill"]) else {
        return;
    };
    wait_status(&t, "chart done", |l| l.contains("chart done"));
    // An edit: zoom in.
    t.keys(&["+"]);
    wait_status(&t, "[+]", |l| l.contains("hill [+]"));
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
    wait_status(&t, "not loaded, the edit kept", |l| {
        l.contains("not loaded") && l.contains("hill [+]")
    });
    // Confirmed load, then undo.
    t.keys(&["p"]);
    t.wait_for("Presets");
    t.keys(&["Down", "Enter"]);
    t.wait_for("anyway?");
    t.keys(&["y"]);
    // (The status line is drawn left to right: the name and its [+] before the message.)
    let s = wait_status(&t, "loaded, no edits", |l| {
        l.contains("loaded preset") && !l.contains("[+]")
    });
    let loaded = status(&s).split_whitespace().next().unwrap().to_string();
    assert_ne!(loaded, "hill", "{s}");
    t.keys(&["u"]);
    wait_status(&t, "undone, the edit back", |l| {
        l.contains("preset load undone") && l.contains("hill [+]")
    });
    t.keys(&["Q"]);
}

#[test]
fn a_config_theme_changes_the_chart_colours() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = dir.path().join("config.toml");
    // Found in $XDG_CONFIG_HOME/sleigh-roll/ (the default place), no flag needed.
    let home = dir.path().join("xdg");
    std::fs::create_dir_all(home.join("sleigh-roll")).unwrap();
    std::fs::write(
        home.join("sleigh-roll/config.toml"),
        "theme = \"okabe-ito\"\ncolor = \"truecolor\"\n",
    )
    .unwrap();
    std::fs::write(&cfg, "color = \"truecolor\"\n").unwrap();
    let home_s = home.display().to_string();
    let env = [("XDG_CONFIG_HOME", home_s.as_str())];
    // Okabe-Ito vermillion (unstable) and sky blue (stable) as 24-bit colours.
    let okabe = ["38;2;213;94;0", "38;2;86;180;233"];
    let Some(t) = explorer("theme", dir.path(), &env, &["--preset", "hill"]) else {
        return;
    };
    let s = wait_status(&t, "chart done", |l| l.contains("chart done"));
    assert!(!status(&s).contains("config"), "{s}");
    t.wait_escaped("okabe-ito colours", |e| okabe.iter().all(|c| e.contains(c)));
    t.keys(&["Q"]);
    drop(t);
    // The same with --config naming a file without a theme: the default colours.
    let cfg_s = cfg.display().to_string();
    let args = ["--preset", "hill", "--config", &cfg_s];
    let Some(t) = explorer("notheme", dir.path(), &env, &args) else {
        return;
    };
    wait_status(&t, "chart done", |l| l.contains("chart done"));
    // Wait for the default theme's classic class colours (red unstable, green stable) to be
    // drawn, then look for the Okabe-Ito ones.
    let e = t.wait_escaped("the classic colours", |e| {
        e.contains("\x1b[31m") && e.contains("\x1b[32m")
    });
    assert!(okabe.iter().all(|c| !e.contains(c)), "{e}");
    t.keys(&["Q"]);
}

#[test]
fn a_broken_config_starts_with_defaults_and_a_located_message() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = dir.path().join("bad.toml");
    std::fs::write(&cfg, "marker = \"ascii\"\ntheme = \"okabe\"\n").unwrap();
    // Relative to the session's directory, so that the status line has room for the message.
    let cfg_s = "bad.toml";
    let Some(t) = explorer(
        "badcfg",
        dir.path(),
        &[],
        &["--preset", "hill", "--config", cfg_s],
    ) else {
        return;
    };
    wait_status(&t, "the located config message", |l| {
        l.contains("bad.toml:2:9: theme: theme must be one of")
    });
    // The good key is kept (ASCII borders), the explorer runs: the message log holds it.
    t.wait_for("+ Parameters -");
    t.keys(&["!"]);
    let s = t.wait_for("default used");
    assert!(s.contains("okabe"), "{s}");
    t.keys(&["Escape", "Q"]);
    drop(t);
    // A syntax error: every default (braille, not ASCII), and the line named.
    std::fs::write(&cfg, "marker = \"ascii\"\ntheme = \n").unwrap();
    let Some(t) = explorer(
        "syntax",
        dir.path(),
        &[],
        &["--preset", "hill", "--config", cfg_s],
    ) else {
        return;
    };
    wait_status(&t, "the syntax message", |l| {
        l.contains("bad.toml:2:") && l.contains("defaults used")
    });
    t.wait_for("\u{250c} Parameters \u{2500}");
    t.keys(&["Q"]);
}
