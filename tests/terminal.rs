//! Test binary `terminal`: the explorer binary on a real terminal (a pty it leads, signals and
//! termios; tmux). Kept apart from the in-process and CLI tests, whose many short-lived child
//! processes are no company for tests that watch a pty's bytes. Each module is one file of
//! tests/ (see tests/layout.rs).

mod tui_signals;
mod tui_tmux;
