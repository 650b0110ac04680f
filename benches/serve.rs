//! `sleigh-roll serve` latency on loopback: 16 concurrent SSH sessions (system OpenSSH clients
//! in ptys, 120 x 40, the default preset), each moving the cursor 10 times a second (`l` / `h`,
//! staggered over the 100 ms period). For every key press, two latencies from the moment the
//! byte is written to the client's pty:
//!
//! - first frame bytes: the first output bytes the client receives after the press;
//! - cursor shown: the frame whose chart legend shows the new cursor `+ (delta, epsilon)`.
//!
//! and, once per session, from its last press to the frame without an "(updating)" pane (the
//! resting cursor's readout and trajectory shown: served sessions coalesce the trajectories of
//! a moving cursor, `serve::TRAJECTORY_QUIET`, so this includes that quiet period).
//!
//! Prints p50 / p99 / max of each (the client terminals, the ssh processes and the server
//! share the machine's cores, as on a real loopback test).
//!
//!     cargo bench --features bench --bench serve     (SERVE_BENCH_SECONDS=N: the 6 s run; SERVE_BENCH_SESSIONS=N: 16)
//!
//! The server binary is the bench profile's (`target/release/sleigh-roll`). A custom harness,
//! not criterion: the result is a latency distribution over concurrent sessions, not the
//! mean time of a repeatable call.

#[path = "../tests/support/ssh.rs"]
mod ssh;

use ssh::{Client, Server};
use std::time::{Duration, Instant};

/// Concurrent sessions (SERVE_BENCH_SESSIONS=N to change).
const SESSIONS: usize = 16;
const PERIOD: Duration = Duration::from_millis(100);

/// The cursor of the chart's legend line, `+ (0.7, 0.02)`.
fn legend_cursor(text: &str) -> Option<&str> {
    let line = text.lines().find(|l| l.contains("unstable"))?;
    let rest = line.split("+ (").nth(1)?;
    rest.split(')').next()
}

fn main() {
    if std::env::args().any(|a| a == "--list") {
        return;
    }
    let seconds: u64 = std::env::var("SERVE_BENCH_SECONDS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(6);
    let sessions: usize = std::env::var("SERVE_BENCH_SESSIONS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(SESSIONS);
    let max = sessions.to_string();
    let preset = std::env::var("SERVE_BENCH_PRESET").unwrap_or_else(|_| "default".into());
    let server = Server::start(&["--max-sessions", &max, "--preset", &preset]);
    let args = server.ssh_args(&server.key);
    let clients: Vec<Client> = (0..sessions)
        .map(|_| Client::spawn(&args, 120, 40))
        .collect();
    for c in &clients {
        c.wait_for(Duration::from_secs(120), |t| {
            t.contains("chart done") && legend_cursor(t).is_some()
        })
        .unwrap_or_else(|| panic!("no settled chart: {}\n{}", c.contents(), server.log_text()));
    }
    let moves = (seconds * 10) as usize;
    let cpu0 = cpu_seconds(server.child.id());
    let wall0 = Instant::now();
    let handles: Vec<_> = clients
        .into_iter()
        .enumerate()
        .map(|(k, mut c)| {
            std::thread::spawn(move || {
                std::thread::sleep(PERIOD * k as u32 / sessions as u32);
                let mut first = Vec::with_capacity(moves);
                let mut shown = Vec::with_capacity(moves);
                let mut cursor = legend_cursor(&c.contents()).unwrap().to_string();
                let t0 = Instant::now();
                let mut last = t0;
                for i in 0..moves {
                    let due = t0 + PERIOD * i as u32;
                    if let Some(wait) = due.checked_duration_since(Instant::now()) {
                        std::thread::sleep(wait);
                    }
                    let before = c.bytes();
                    let sent = Instant::now();
                    // Five steps right, five left: the cursor stays inside the window.
                    c.send(if (i / 5) % 2 == 0 { b"l" } else { b"h" });
                    let at = c
                        .wait_bytes_beyond(before, Duration::from_secs(30))
                        .expect("no frame after a key press");
                    first.push(at.saturating_duration_since(sent));
                    let old = cursor.clone();
                    let (text, at) = c
                        .wait_for_at(Duration::from_secs(30), |t| {
                            legend_cursor(t).is_some_and(|p| p != old)
                        })
                        .expect("the cursor did not move");
                    shown.push(at.saturating_duration_since(sent));
                    cursor = legend_cursor(&text).unwrap().to_string();
                    last = sent;
                }
                // The cursor rests: its readout and trajectory replace the "(updating)" panes.
                let (_, at) = c
                    .wait_for_at(Duration::from_secs(30), |t| !t.contains("(updating)"))
                    .expect("the panes did not settle after the last move");
                let settled = at.saturating_duration_since(last);
                c.send(b"q");
                let _ = c.wait_exit(Duration::from_secs(10));
                (first, shown, settled)
            })
        })
        .collect();
    let (mut first, mut shown, mut settled) = (Vec::new(), Vec::new(), Vec::new());
    for h in handles {
        let (f, s, r) = h.join().unwrap();
        first.extend(f);
        shown.extend(s);
        settled.push(r);
    }
    let cpu = cpu_seconds(server.child.id()) - cpu0;
    let wall = wall0.elapsed().as_secs_f64();
    println!(
        "serve: {sessions} sessions x 10 moves/s x {seconds} s ({} presses, preset {preset}); \
         server CPU {:.2} cores, {:.1} ms per press; key press ->",
        first.len(),
        cpu / wall,
        cpu * 1e3 / first.len() as f64
    );
    report("first frame bytes", &mut first);
    report("cursor shown", &mut shown);
    println!("after the last press of each session (the cursor rests) ->");
    report("panes settled", &mut settled);
}

fn report(what: &str, v: &mut [Duration]) {
    v.sort();
    let q = |p: f64| v[((v.len() - 1) as f64 * p).round() as usize].as_secs_f64() * 1e3;
    println!(
        "  {what:<18} p50 {:.1} ms, p99 {:.1} ms, max {:.1} ms",
        q(0.5),
        q(0.99),
        q(1.0)
    );
}

/// User + system CPU time of process `pid` so far, in seconds (Linux `/proc/PID/stat`).
fn cpu_seconds(pid: u32) -> f64 {
    let Ok(stat) = std::fs::read_to_string(format!("/proc/{pid}/stat")) else {
        return f64::NAN;
    };
    // Fields after the parenthesised command name: state is field 3, utime 14, stime 15.
    let rest = stat.rsplit_once(')').map_or("", |r| r.1);
    let f: Vec<f64> = rest
        .split_whitespace()
        .map(|v| v.parse().unwrap_or(0.0))
        .collect();
    // Clock ticks: 100 per second on Linux.
    (f.get(11).copied().unwrap_or(0.0) + f.get(12).copied().unwrap_or(0.0)) / 100.0
}
