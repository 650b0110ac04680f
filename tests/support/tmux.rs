//! The explorer in a real tmux session, driven as a user would: `send-keys`, then
//! `capture-pane` until the screen shows what is expected. Each session has its own server
//! socket (`tmux -L`), killed when the [`Tmux`] is dropped.
#![allow(dead_code)]

use std::path::Path;
use std::process::Command;
use std::time::{Duration, Instant};

/// A tmux server with one session running the explorer.
pub struct Tmux {
    socket: String,
}

impl Tmux {
    /// Start `args` (the explorer binary and its arguments) in a `cols` x `rows` session with
    /// `dir` as its working directory and `env` set; None when tmux is not installed.
    pub fn start(
        name: &str,
        cols: u16,
        rows: u16,
        dir: &Path,
        env: &[(&str, &str)],
        args: &[&str],
    ) -> Option<Tmux> {
        if Command::new("tmux").arg("-V").output().is_err() {
            eprintln!("tmux not installed: test skipped");
            return None;
        }
        let socket = format!("sleigh-roll-test-{name}-{}", std::process::id());
        let mut cmd = String::new();
        // The user's own configuration file stays out of the tests (an empty config home).
        if !env.iter().any(|(k, _)| *k == "XDG_CONFIG_HOME") {
            cmd.push_str(&format!("XDG_CONFIG_HOME='{}/.no-config' ", dir.display()));
        }
        for (k, v) in env {
            cmd.push_str(&format!("{k}='{v}' "));
        }
        for a in args {
            cmd.push_str(&format!("'{a}' "));
        }
        let ok = Command::new("tmux")
            .args(["-L", &socket, "-f", "/dev/null", "new-session", "-d"])
            .args(["-x", &cols.to_string(), "-y", &rows.to_string()])
            .arg("-c")
            .arg(dir)
            .arg(cmd)
            .status()
            .expect("tmux new-session");
        assert!(ok.success(), "tmux new-session failed");
        Some(Tmux { socket })
    }

    /// Send keys (tmux key names: `Enter`, `Escape`, or literal text).
    pub fn keys(&self, keys: &[&str]) {
        let ok = Command::new("tmux")
            .args(["-L", &self.socket, "send-keys"])
            .args(keys)
            .status()
            .expect("tmux send-keys");
        assert!(ok.success());
    }

    /// The screen as text.
    pub fn screen(&self) -> String {
        let out = Command::new("tmux")
            .args(["-L", &self.socket, "capture-pane", "-p"])
            .output()
            .expect("tmux capture-pane");
        String::from_utf8_lossy(&out.stdout).into_owned()
    }

    /// The screen with its colours and attributes as escape sequences (`capture-pane -e`).
    pub fn screen_escaped(&self) -> String {
        let out = Command::new("tmux")
            .args(["-L", &self.socket, "capture-pane", "-p", "-e"])
            .output()
            .expect("tmux capture-pane");
        String::from_utf8_lossy(&out.stdout).into_owned()
    }

    /// Wait up to 60 s until `pred` holds for the screen; panics with the screen otherwise.
    pub fn wait(&self, what: &str, pred: impl Fn(&str) -> bool) -> String {
        self.wait_on(what, || self.screen(), pred)
    }

    /// [`Tmux::wait`] on the screen with its colours ([`Tmux::screen_escaped`]).
    pub fn wait_escaped(&self, what: &str, pred: impl Fn(&str) -> bool) -> String {
        self.wait_on(what, || self.screen_escaped(), pred)
    }

    /// Capture with `capture` every 100 ms until `pred` holds (60 s at most).
    fn wait_on(
        &self,
        what: &str,
        capture: impl Fn() -> String,
        pred: impl Fn(&str) -> bool,
    ) -> String {
        let t0 = Instant::now();
        loop {
            let s = capture();
            if pred(&s) {
                return s;
            }
            if t0.elapsed() > Duration::from_secs(60) {
                panic!("timed out waiting for {what}; screen:\n{s}");
            }
            std::thread::sleep(Duration::from_millis(100));
        }
    }

    /// Wait until the screen contains `text`.
    pub fn wait_for(&self, text: &str) -> String {
        self.wait(text, |s| s.contains(text))
    }
}

impl Drop for Tmux {
    fn drop(&mut self) {
        let _ = Command::new("tmux")
            .args(["-L", &self.socket, "kill-server"])
            .status();
    }
}
