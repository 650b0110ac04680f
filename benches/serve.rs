//! `sleigh-roll serve` latency: key press -> first frame bytes received by the client, with 16
//! concurrent SSH sessions (system OpenSSH clients in ptys, loopback) each moving the cursor 10
//! times a second on the default preset. Prints p50 / p99 / max.
//!
//!     cargo bench --bench serve            (SERVE_BENCH_SECONDS=N to change the 6 s run)

#[path = "../tests/support/ssh.rs"]
mod ssh;

use ssh::{Client, Server};
use std::time::{Duration, Instant};

const SESSIONS: usize = 16;

fn main() {
    if std::env::args().any(|a| a == "--list") {
        return;
    }
    let seconds: u64 = std::env::var("SERVE_BENCH_SECONDS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(6);
    let server = Server::start(&["--max-sessions", "16"]);
    let args = server.ssh_args(&server.key);
    let clients: Vec<Client> = (0..SESSIONS)
        .map(|_| Client::spawn(&args, 120, 40))
        .collect();
    for c in &clients {
        c.wait_for(Duration::from_secs(120), |t| t.contains("chart done"))
            .unwrap_or_else(|| panic!("no settled chart: {}\n{}", c.contents(), server.log_text()));
    }
    let moves = (seconds * 10) as usize;
    let handles: Vec<_> = clients
        .into_iter()
        .enumerate()
        .map(|(k, mut c)| {
            std::thread::spawn(move || {
                // Stagger the sessions over the 100 ms period.
                std::thread::sleep(Duration::from_millis(100 * k as u64 / SESSIONS as u64));
                let mut lat = Vec::with_capacity(moves);
                let t0 = Instant::now();
                for i in 0..moves {
                    let due = t0 + Duration::from_millis(100 * i as u64);
                    if let Some(wait) = due.checked_duration_since(Instant::now()) {
                        std::thread::sleep(wait);
                    }
                    let before = c.bytes();
                    let sent = Instant::now();
                    c.send(if (i / 5) % 2 == 0 { b"l" } else { b"h" });
                    let at = c
                        .wait_bytes_beyond(before, Duration::from_secs(30))
                        .expect("no frame after a key press");
                    lat.push(at.saturating_duration_since(sent));
                }
                c.send(b"q");
                let _ = c.wait_exit(Duration::from_secs(10));
                lat
            })
        })
        .collect();
    let mut all: Vec<Duration> = handles
        .into_iter()
        .flat_map(|h| h.join().unwrap())
        .collect();
    all.sort();
    let q = |p: f64| all[((all.len() - 1) as f64 * p).round() as usize];
    println!(
        "serve: key press -> frame bytes, {SESSIONS} sessions x 10 moves/s x {seconds} s ({} presses): \
         p50 {:.1} ms, p99 {:.1} ms, max {:.1} ms",
        all.len(),
        q(0.5).as_secs_f64() * 1e3,
        q(0.99).as_secs_f64() * 1e3,
        all[all.len() - 1].as_secs_f64() * 1e3
    );
}
