//! The explorer binary in tmux, as a user meets it: loading a preset with unsaved edits asks,
//! `n` keeps the edits, and `u` after a confirmed load returns to them; a configuration file's
//! theme changes the chart's colours, and a broken one starts with defaults and says where.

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
    let env = [
        ("TERM", "xterm-256color"),
        ("LANG", "C.UTF-8"),
        ("XDG_CONFIG_HOME", home_s.as_str()),
    ];
    // Okabe-Ito vermillion (unstable) and sky blue (stable) as 24-bit colours.
    let okabe = ["38;2;213;94;0", "38;2;86;180;233"];
    let Some(t) = Tmux::start(
        "theme",
        120,
        40,
        dir.path(),
        &env,
        &[BIN, "--preset", "hill"],
    ) else {
        return;
    };
    t.wait("chart done", |s| status(s).contains("chart done"));
    let s = t.wait("okabe-ito colours", |_| {
        let e = t.screen_escaped();
        okabe.iter().all(|c| e.contains(c))
    });
    assert!(!status(&s).contains("config"), "{s}");
    t.keys(&["Q"]);
    drop(t);
    // The same with --config naming a file without a theme: the default colours.
    let cfg_s = cfg.display().to_string();
    let Some(t) = Tmux::start(
        "notheme",
        120,
        40,
        dir.path(),
        &env,
        &[BIN, "--preset", "hill", "--config", &cfg_s],
    ) else {
        return;
    };
    t.wait("chart done", |s| status(s).contains("chart done"));
    let e = t.screen_escaped();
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
    let Some(t) = Tmux::start(
        "badcfg",
        120,
        40,
        dir.path(),
        &[("TERM", "xterm-256color"), ("LANG", "C.UTF-8")],
        &[BIN, "--preset", "hill", "--config", cfg_s],
    ) else {
        return;
    };
    let s = t.wait("config message", |s| status(s).contains("theme"));
    assert!(
        status(&s).contains("bad.toml:2:9: theme: theme must be one of"),
        "{s}"
    );
    // The good key is kept (ASCII borders), the explorer runs: the message log holds it.
    assert!(s.contains("+ Parameters -"), "{s}");
    t.keys(&["!"]);
    let s = t.wait_for("default used");
    assert!(s.contains("okabe"), "{s}");
    t.keys(&["Escape", "Q"]);
    drop(t);
    // A syntax error: every default (braille, not ASCII), and the line named.
    std::fs::write(&cfg, "marker = \"ascii\"\ntheme = \n").unwrap();
    let Some(t) = Tmux::start(
        "syntax",
        120,
        40,
        dir.path(),
        &[("TERM", "xterm-256color"), ("LANG", "C.UTF-8")],
        &[BIN, "--preset", "hill", "--config", cfg_s],
    ) else {
        return;
    };
    let s = t.wait("syntax message", |s| status(s).contains("bad.toml:2:"));
    assert!(status(&s).contains("defaults used"), "{s}");
    assert!(s.contains("\u{250c} Parameters \u{2500}"), "{s}");
    t.keys(&["Q"]);
}
