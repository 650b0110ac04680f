//! The signals that end the local explorer: SIGHUP (the terminal or SSH connection is gone),
//! SIGINT, SIGQUIT and SIGTERM (`kill`). Each one ends the session the way `q` does, so the
//! terminal is restored exactly (the session's drop guard writes [`leave`], raw mode goes off),
//! and the process exits with 128 + signal ([`Interrupted`]).
//!
//! A [`Watcher`] thread receives the signals (signal-hook's self-pipe iterator, so nothing runs
//! in the signal handler) and wakes the event loop with [`Event::Hangup`]. Should the loop not
//! finish within [`GRACE`] (a write blocked on a terminal that no longer reads), the watcher
//! restores raw mode itself, writes [`leave_bytes`] without blocking and exits at once.

use super::TuiOptions;
use super::screen::leave_bytes;
use super::update::Event;
use signal_hook::consts::{SIGHUP, SIGINT, SIGQUIT, SIGTERM};
use signal_hook::iterator::{Handle, Signals};
use std::io;
use std::sync::mpsc::{self, Receiver, RecvTimeoutError, Sender};
use std::time::Duration;

/// The signals that end the explorer with the terminal restored.
pub const ENDING: [i32; 4] = [SIGHUP, SIGINT, SIGQUIT, SIGTERM];

/// How long the event loop has to restore the terminal after a signal before the watcher does
/// it itself and exits (the loop takes milliseconds unless a write is blocked).
pub const GRACE: Duration = Duration::from_secs(1);

/// How long a session that ended with an error (a write to a hung-up terminal fails with EIO)
/// waits for the SIGHUP that comes with the hangup, so the exit code says what happened.
pub const HANGUP_WAIT: Duration = Duration::from_millis(300);

/// The explorer was ended by a signal; the process should exit with [`Interrupted::exit_code`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("ended by {} (signal {signal})", name(*.signal))]
pub struct Interrupted {
    /// The signal number.
    pub signal: i32,
}

impl Interrupted {
    /// 128 + signal, as a shell reports a job ended by that signal.
    pub fn exit_code(self) -> u8 {
        u8::try_from(128 + self.signal).unwrap_or(u8::MAX)
    }
}

/// The conventional name of one of the [`ENDING`] signals.
pub fn name(signal: i32) -> &'static str {
    match signal {
        SIGHUP => "SIGHUP",
        SIGINT => "SIGINT",
        SIGQUIT => "SIGQUIT",
        SIGTERM => "SIGTERM",
        _ => "a signal",
    }
}

/// Receives the [`ENDING`] signals while a local session runs (see the module docs).
pub struct Watcher {
    handle: Handle,
    caught: Receiver<i32>,
    /// Dropped by [`Watcher::finish`]: tells a watcher waiting out [`GRACE`] that the loop has
    /// restored the terminal.
    done: Option<Sender<()>>,
}

impl Watcher {
    /// Start catching the signals; the first one sends [`Event::Hangup`] into `wake`.
    /// `opts` says which modes the emergency restore has to undo.
    pub fn start(wake: Sender<Event>, opts: TuiOptions) -> io::Result<Self> {
        let mut signals = Signals::new(ENDING)?;
        let handle = signals.handle();
        let (caught_tx, caught) = mpsc::channel();
        let (done, done_rx) = mpsc::channel::<()>();
        let leave = leave_bytes(&opts);
        std::thread::Builder::new()
            .name("signals".into())
            .spawn(move || {
                let Some(signal) = signals.forever().next() else {
                    return;
                };
                let _ = caught_tx.send(signal);
                let _ = wake.send(Event::Hangup);
                if let Err(RecvTimeoutError::Timeout) = done_rx.recv_timeout(GRACE) {
                    emergency_exit(&leave, signal);
                }
            })?;
        Ok(Self {
            handle,
            caught,
            done: Some(done),
        })
    }

    /// The session has ended and restored the terminal: stop watching. The signal that ended
    /// it, if any; `failed` (the session ended with an error) waits up to [`HANGUP_WAIT`] for a
    /// SIGHUP that may still be on its way.
    pub fn finish(mut self, failed: bool) -> Option<Interrupted> {
        let signal = if failed {
            self.caught.recv_timeout(HANGUP_WAIT).ok()
        } else {
            self.caught.try_recv().ok()
        };
        self.done.take();
        self.handle.close();
        signal.map(|signal| Interrupted { signal })
    }
}

/// The loop did not restore the terminal in time: raw mode off, the restore sequences written
/// without blocking (to a fresh `/dev/tty` description, so stdout's stays blocking for the
/// shell), then `_exit(128 + signal)` (no stdout flush, which could block too).
fn emergency_exit(leave: &[u8], signal: i32) -> ! {
    let _ = crossterm::terminal::disable_raw_mode();
    write_nonblocking(leave);
    signal_hook::low_level::exit(128 + signal)
}

fn write_nonblocking(bytes: &[u8]) {
    use std::io::Write;
    use std::os::unix::fs::OpenOptionsExt;
    let tty = std::fs::OpenOptions::new()
        .write(true)
        .custom_flags(libc::O_NONBLOCK | libc::O_NOCTTY)
        .open("/dev/tty");
    if let Ok(mut tty) = tty {
        let _ = tty.write_all(bytes);
    }
}
