//! Test binary `terminal`: the explorer binary on a real terminal (a pty it leads, signals and
//! termios; tmux). Kept apart from the in-process and CLI tests, whose many short-lived child
//! processes are no company for tests that watch a pty's bytes. Each module is one file of
//! tests/ (see tests/layout.rs).

// Each file keeps its own `#[path = "support/..."] mod` of the helpers it uses, so a helper
// used by two files is compiled twice here: on purpose (the files stay as they were).
#![allow(clippy::duplicate_mod)]

mod tui_signals;
mod tui_tmux;
