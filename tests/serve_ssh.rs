//! `sleigh-roll serve` over loopback with the system OpenSSH client in ptys (issue 13).
//! Waits are generous (a loaded 2-core CI machine); the only strict bound is the issue's:
//! a client that stops reading delays another session's frames by at most 100 ms.

#[path = "support/ssh.rs"]
mod ssh;

use ssh::{Client, Server, keygen, ssh_output};
use std::time::{Duration, Instant};

const LONG: Duration = Duration::from_secs(60);

/// A cheap scenario: Hill mode, a 60 x 30 chart.
const CHEAP: &[&str] = &["--preset", "hill", "--set", "chart.grid=[60,30]"];

fn readout_point(text: &str) -> Option<(f64, f64)> {
    let rest = text.split("Floquet at (").nth(1)?;
    let inner = rest.split(')').next()?;
    let (d, e) = inner.split_once(',')?;
    Some((d.trim().parse().ok()?, e.trim().parse().ok()?))
}

fn shows_chart(text: &str) -> bool {
    text.contains("Stability: epsilon vs delta") && text.contains("unstable")
}

#[test]
fn a_session_shows_the_chart_moves_the_cursor_and_quits_with_status_0() {
    let server = Server::start(CHEAP);
    let mut c = Client::spawn(&server.ssh_args(&server.key), 100, 30);
    let first = c
        .wait_for(LONG, |t| shows_chart(t) && readout_point(t).is_some())
        .unwrap_or_else(|| {
            panic!(
                "no chart; screen:\n{}\nlog:\n{}",
                c.contents(),
                server.log_text()
            )
        });
    let (d0, e0) = readout_point(&first).unwrap();
    assert_eq!((d0, e0), (0.7, 0.2), "the hill preset's cursor");
    c.send(b"l");
    // One step right is 1/50 of the delta window [-0.25, 2.5].
    let moved = c
        .wait_for(LONG, |t| readout_point(t).is_some_and(|p| p.0 != d0))
        .unwrap_or_else(|| panic!("cursor did not move; screen:\n{}", c.contents()));
    let (d1, e1) = readout_point(&moved).unwrap();
    assert!(
        (d1 - (d0 + 2.75 / 50.0)).abs() < 1e-9 && e1 == e0,
        "({d1}, {e1})"
    );
    c.send(b"q");
    let st = c.wait_exit(LONG).expect("ssh did not exit after q");
    assert_eq!(st.code(), Some(0), "ssh exit status after q");
    assert!(
        server.wait_log("disconnected", LONG),
        "{}",
        server.log_text()
    );
    let log = server.log_text();
    assert!(
        log.contains("auth ok") && log.contains("connection from 127.0.0.1"),
        "{log}"
    );
    assert!(log.contains("host key SHA256:"), "{log}");
}

#[test]
fn wrong_key_exec_sftp_and_forwarding_are_refused() {
    let server = Server::start(CHEAP);
    // A key not in authorized_keys: ssh exits 255.
    let stranger = keygen(&server.dir.0, "stranger");
    let mut args = server.ssh_args(&stranger);
    args.retain(|a| a != "-tt");
    let (code, err) = ssh_output(&args, LONG);
    assert_eq!(code, Some(255), "{err}");
    assert!(err.contains("Permission denied"), "{err}");
    assert!(
        server.wait_log("auth refused", LONG),
        "{}",
        server.log_text()
    );

    // A command (exec): refused, with the reason on stderr.
    let mut args = server.ssh_args(&server.key);
    args.retain(|a| a != "-tt");
    let mut exec = args.clone();
    exec.push("ls".into());
    let (code, err) = ssh_output(&exec, LONG);
    assert_ne!(code, Some(0), "{err}");
    // OpenSSH reports the refused channel request as "exec request failed".
    assert!(
        err.contains("refused") || err.contains("exec request failed"),
        "{err}"
    );

    // The sftp subsystem: refused.
    let mut sftp = args.clone();
    sftp.insert(0, "-s".into());
    sftp.push("sftp".into());
    let (code, err) = ssh_output(&sftp, LONG);
    assert_ne!(code, Some(0), "{err}");

    // -L forwarding: the forwarded connection is closed without a byte, the server refuses.
    let free = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let lport = free.local_addr().unwrap().port();
    drop(free);
    let mut fwd = args.clone();
    fwd.insert(0, "-N".into());
    fwd.insert(1, "-L".into());
    fwd.insert(2, format!("{lport}:127.0.0.1:{}", server.port));
    let mut child = std::process::Command::new("/usr/bin/ssh")
        .args(&fwd)
        .stdin(std::process::Stdio::null())
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let t0 = Instant::now();
    let stream = loop {
        if let Ok(s) = std::net::TcpStream::connect(("127.0.0.1", lport)) {
            break s;
        }
        assert!(t0.elapsed() < LONG, "ssh -L never listened");
        std::thread::sleep(Duration::from_millis(50));
    };
    use std::io::Read;
    stream.set_read_timeout(Some(LONG)).unwrap();
    let mut buf = [0u8; 64];
    let n = (&stream).read(&mut buf).unwrap_or(0);
    assert_eq!(n, 0, "a forwarded connection must not reach anything");
    assert!(
        server.wait_log("refused: port forwarding", LONG),
        "{}",
        server.log_text()
    );
    let _ = child.kill();
    let _ = child.wait();
    let log = server.log_text();
    assert!(log.contains("refused: running a command"), "{log}");
    assert!(log.contains("refused: subsystem \"sftp\""), "{log}");
}

#[test]
fn sixteen_sessions_work_the_seventeenth_is_refused_and_a_kill_frees_a_slot() {
    let server = Server::start(&[CHEAP, &["--max-sessions", "16"]].concat());
    let args = server.ssh_args(&server.key);
    let mut clients: Vec<Client> = (0..16).map(|_| Client::spawn(&args, 90, 28)).collect();
    for (i, c) in clients.iter().enumerate() {
        assert!(
            c.wait_for(LONG, shows_chart).is_some(),
            "session {i} got no chart; log:\n{}",
            server.log_text()
        );
    }
    let mut extra = Client::spawn(&args, 90, 28);
    let refused = extra.wait_for(LONG, |t| t.contains("the server is full"));
    assert!(refused.is_some(), "17th: {}", extra.contents());
    assert_eq!(extra.wait_exit(LONG).and_then(|s| s.code()), Some(1));
    // Kill one client: the others keep working.
    let mut killed = clients.remove(3);
    let _ = killed.child.kill();
    let _ = killed.child.wait();
    for c in clients.iter_mut().take(8) {
        c.send(b"l");
    }
    for (i, c) in clients.iter().take(8).enumerate() {
        assert!(
            c.wait_for(LONG, |t| readout_point(t).is_some_and(|p| p.0 > 0.7))
                .is_some(),
            "session {i} stopped after another was killed: {}",
            c.contents()
        );
    }
    // Its slot is free again once its explorer has ended (the refused 17th started none).
    assert!(
        wait_until(LONG, || server.log_text().contains("explorer ended")),
        "{}",
        server.log_text()
    );
    let again = Client::spawn(&args, 90, 28);
    assert!(
        again.wait_for(LONG, shows_chart).is_some(),
        "{}",
        again.contents()
    );
}

fn wait_until(timeout: Duration, f: impl Fn() -> bool) -> bool {
    let t0 = Instant::now();
    while t0.elapsed() < timeout {
        if f() {
            return true;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    false
}

/// Key press -> first frame bytes on `c`, for `n` presses of `key` `gap` apart.
fn latencies(c: &mut Client, key: &[u8], n: usize, gap: Duration) -> Vec<Duration> {
    let mut out = Vec::new();
    for _ in 0..n {
        std::thread::sleep(gap);
        let before = c.bytes();
        let t0 = Instant::now();
        c.send(key);
        let at = c
            .wait_bytes_beyond(before, LONG)
            .expect("no frame after a key press");
        out.push(at.saturating_duration_since(t0));
    }
    out
}

fn median(v: &[Duration]) -> Duration {
    let mut v = v.to_vec();
    v.sort();
    v[v.len() / 2]
}

#[test]
fn a_client_that_stops_reading_does_not_delay_another_session() {
    let server = Server::start(CHEAP);
    let args = server.ssh_args(&server.key);
    let stalled = Client::spawn(&args, 250, 80);
    let mut b = Client::spawn(&args, 100, 30);
    assert!(
        stalled.wait_for(LONG, shows_chart).is_some(),
        "{}",
        stalled.contents()
    );
    assert!(b.wait_for(LONG, shows_chart).is_some(), "{}", b.contents());
    // Baseline, alternating right and left so the cursor stays inside the window.
    let base = latencies(&mut b, b"l", 5, Duration::from_millis(100));
    // The first client stops reading; its session keeps producing full frames (resizes) until
    // its output queue overflows and the server drops it.
    stalled
        .stalled
        .store(true, std::sync::atomic::Ordering::Relaxed);
    let stop = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    let resizer = {
        let stop = stop.clone();
        let fd = stalled.master_fd();
        std::thread::spawn(move || {
            let mut k = 0u16;
            while !stop.load(std::sync::atomic::Ordering::Relaxed) {
                k += 1;
                ssh::set_size(fd, 250 - (k % 2), 80);
                std::thread::sleep(Duration::from_millis(20));
            }
        })
    };
    let during = latencies(&mut b, b"h", 10, Duration::from_millis(100));
    let dropped = server.wait_log("dropped", LONG);
    stop.store(true, std::sync::atomic::Ordering::Relaxed);
    resizer.join().unwrap();
    let (mb, md) = (median(&base), median(&during));
    eprintln!("baseline {base:?}\nwhile stalled {during:?}");
    assert!(
        md < mb + Duration::from_millis(100),
        "median latency {md:?} while the other client stalls vs {mb:?}"
    );
    assert!(
        dropped,
        "the stalled session was not dropped: {}",
        server.log_text()
    );
    // B still works after the drop.
    let after = latencies(&mut b, b"l", 3, Duration::from_millis(100));
    assert!(
        median(&after) < mb + Duration::from_millis(100),
        "{after:?}"
    );
}

#[test]
fn sigterm_restores_every_terminal_and_exits_0() {
    let mut server = Server::start(CHEAP);
    let args = server.ssh_args(&server.key);
    let mut clients: Vec<Client> = (0..2).map(|_| Client::spawn(&args, 90, 28)).collect();
    for c in &clients {
        assert!(c.wait_for(LONG, shows_chart).is_some(), "{}", c.contents());
    }
    server.signal(libc::SIGTERM);
    let st = server
        .wait_exit(LONG)
        .expect("server did not exit on SIGTERM");
    assert_eq!(st.code(), Some(0));
    for c in &mut clients {
        let text = c
            .wait_for(LONG, |t| t.contains("shutting down"))
            .unwrap_or_else(|| panic!("{}", c.contents()));
        assert!(!text.contains("Stability"), "alternate screen left: {text}");
        let alt = c
            .screen
            .0
            .lock()
            .unwrap()
            .parser
            .screen()
            .alternate_screen();
        assert!(!alt, "still on the alternate screen");
        assert!(c.wait_exit(LONG).is_some());
    }
}
