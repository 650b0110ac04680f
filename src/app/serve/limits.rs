//! Every cap the server puts on what a client controls, in one place (the README's serve
//! section lists them with their values). A client never chooses how much memory, how many
//! descriptors or how much CPU its connection costs: sizes are clamped, queues are bounded,
//! connections that have not logged in are counted and timed, and a served session's
//! scenario is held to a grid and work budget.

use std::time::Duration;

/// Largest terminal a session draws (columns): the same as `render --size`. A pty request or
/// window change beyond it draws at the cap and says so.
pub const MAX_COLS: u16 = crate::app::cli::MAX_WIDTH;
/// Largest terminal a session draws (rows): the same as `render --size`.
pub const MAX_ROWS: u16 = crate::app::cli::MAX_HEIGHT;

/// The explorer's size for a client's pty of `cols` x `rows`: each clamped to 1 ..= the cap;
/// `true` when the client asked for more than the cap.
pub fn terminal_size(cols: u32, rows: u32) -> ((u16, u16), bool) {
    let c = cols.clamp(1, MAX_COLS as u32) as u16;
    let r = rows.clamp(1, MAX_ROWS as u32) as u16;
    ((c, r), cols > MAX_COLS as u32 || rows > MAX_ROWS as u32)
}

/// Unsent output allowed per session before it is dropped (a client that stopped reading).
pub const OUTPUT_QUEUE_BYTES: usize = 4 << 20;

/// Input events (keys, mouse reports, window changes) a connection hands its explorer between
/// two of its frames; at most twice this many wait for it. Beyond it, the connection's handler
/// waits for the explorer's next frame, and meanwhile russh reads nothing more from that
/// client (so it sends no window adjust: the client's bytes stay in its own and the kernel's
/// buffers): memory does not grow with the size of a paste.
pub const INPUT_QUEUE_EVENTS: usize = 4096;

/// A run of identical cursor moves (an arrow or h/j/k/l) in one read of input is cut to this
/// many: four widths of the chart at the default step of 1/50 of the window.
pub const MAX_REPEATED_MOVES: usize = 200;

/// Bytes of an incomplete escape sequence kept between chunks of input; a longer one is
/// dropped (no terminal sends such a sequence).
pub const INPUT_PENDING_BYTES: usize = 256;

/// The SSH receive window of a connection (bytes a client may send before it must wait for
/// the server): what one paste can put in flight at once.
pub const CHANNEL_WINDOW_BYTES: u32 = 256 << 10;

/// Time a connection has to finish the version exchange and authenticate (as OpenSSH's
/// `LoginGraceTime`); a connection still not logged in then is closed.
pub const LOGIN_GRACE: Duration = Duration::from_secs(20);

/// Connections not yet logged in, all addresses together (as OpenSSH's `MaxStartups`): a
/// further one is closed at once, before any byte is read.
pub const MAX_UNAUTHENTICATED: usize = 64;

/// Connections not yet logged in from one source address.
pub const MAX_UNAUTHENTICATED_PER_ADDRESS: usize = 16;

/// Logged-in connections that have not (yet) started an explorer, all together; a further
/// login is closed. They hold no explorer, but a descriptor and a handshake's memory each.
pub const MAX_IDLE_AUTHENTICATED: usize = 64;

/// Time a logged-in connection has to start its explorer (a pty and a shell request).
pub const SESSION_START_GRACE: Duration = Duration::from_secs(30);

/// At most one "accept failed" line per this interval (the others are counted in it).
pub const ACCEPT_ERROR_LOG_INTERVAL: Duration = Duration::from_secs(10);

/// After a failed accept (out of descriptors), wait this long before accepting again.
pub const ACCEPT_ERROR_BACKOFF: Duration = Duration::from_millis(100);

/// The largest chart grid (points) a served session computes: 400 x 250. A larger
/// `chart.grid` (a preset or an edit) is refused with a message naming the limit.
pub const SERVED_MAX_GRID_POINTS: usize = 100_000;

/// The most trajectory periods a served session integrates (the nonlinear sleigh costs about
/// 0.35 ms of CPU per period).
pub const SERVED_MAX_PERIODS: u32 = 400;

/// The most RK4 steps of a served session's linear trajectories (both models together): about
/// half a second of one core. A stiff point (a large xi_bar, e.g. `body.c_psi=1000`) needs up
/// to 1e5 steps per sample and is refused with a message instead of costing ~24 s.
pub const SERVED_MAX_TRAJECTORY_STEPS: u64 = 4_000_000;

/// The most Magnus steps a served session's transition curves may cost, by the a-priori
/// estimate `analysis::curves::curves_cost` (before any work): four times the costliest
/// built-in preset's (7.2e7, `fig6-linear-response-cpsi-0.05`), about 2 s of one core. Strong
/// roll damping (`body.c_psi=1` costs ~4 s of CPU, not cancellable within a stage) is
/// refused with a message instead.
pub const SERVED_MAX_CURVES_STEPS: f64 = 3e8;

/// Longest client string (TERM, a locale) kept; the log shows at most this much of it.
pub const MAX_CLIENT_STRING: usize = 256;

/// Largest preset file a served session reads from `--preset-dir`.
pub const MAX_PRESET_BYTES: u64 = crate::app::preset::MAX_SERVED_PRESET_BYTES;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_are_clamped_to_the_cap_and_flagged() {
        assert_eq!(terminal_size(80, 24), ((80, 24), false));
        assert_eq!(terminal_size(0, 0), ((1, 1), false));
        assert_eq!(terminal_size(65535, 65535), ((MAX_COLS, MAX_ROWS), true));
        assert_eq!(terminal_size(u32::MAX, 10), ((MAX_COLS, 10), true));
        assert_eq!(
            terminal_size(MAX_COLS as u32, MAX_ROWS as u32),
            ((MAX_COLS, MAX_ROWS), false)
        );
    }
}
