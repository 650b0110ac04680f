//! `sleigh-roll serve` over loopback with the system OpenSSH client in ptys.
//! Waits are generous (a loaded 2-core CI machine); the only strict bound is the issue's:
//! a client that stops reading delays another session's frames by at most 100 ms.

#[path = "support/ssh.rs"]
mod ssh;

use ssh::{Client, Server, keygen, ssh_output, wait_until};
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

/// Wait until the client's screen shows `needle` (fails with the screen after `LONG`).
fn expect_text(c: &Client, needle: &str) {
    assert!(
        c.wait_for(LONG, |t| t.contains(needle)).is_some(),
        "{needle:?} not shown: {}",
        c.contents()
    );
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
    // A window change: the frame is redrawn at the new size (the status line on the last row).
    c.resize(120, 36);
    assert!(
        c.wait_for(LONG, |t| t
            .lines()
            .nth(35)
            .is_some_and(|l| l.contains("q quit"))
            && t.lines().any(|l| l.chars().count() == 120))
            .is_some(),
        "not redrawn at 120x36:\n{}",
        c.contents()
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
    // Logged with the key's fingerprint, never the key.
    let fp = keygen_fingerprint(&stranger.with_extension("pub"));
    assert!(
        server.wait_log(
            &format!("auth refused: user {:?}, key {fp}", whoami()),
            LONG
        ),
        "{}",
        server.log_text()
    );
    let pubkey = std::fs::read_to_string(stranger.with_extension("pub")).unwrap();
    let base64 = pubkey.split_whitespace().nth(1).unwrap();
    assert!(
        !server.log_text().contains(base64),
        "the key itself is logged"
    );

    // A command (exec): refused, with the reason on the client's stderr and exit status 1.
    let mut args = server.ssh_args(&server.key);
    args.retain(|a| a != "-tt");
    let mut exec = args.clone();
    exec.push("ls".into());
    let (code, err) = ssh_output(&exec, LONG);
    assert_eq!(code, Some(1), "{err}");
    assert!(
        err.contains("sleigh-roll serve: running a command refused"),
        "{err}"
    );

    // The sftp subsystem without --allow-save: refused the same way (tests/serve_sftp.rs
    // has it with --allow-save).
    let mut sftp = args.clone();
    sftp.insert(0, "-s".into());
    sftp.push("sftp".into());
    let (code, err) = ssh_output(&sftp, LONG);
    assert_eq!(code, Some(1), "{err}");
    assert!(
        err.contains("nothing to fetch: this server was started without --allow-save"),
        "{err}"
    );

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
    for line in ["refused: running a command", "refused: sftp"] {
        assert!(server.wait_log(line, LONG), "{}", server.log_text());
    }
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

/// Key press -> first frame bytes on `c`, for `n` presses `gap` apart, cycling through `keys`.
fn latencies(c: &mut Client, keys: &[&[u8]], n: usize, gap: Duration) -> Vec<Duration> {
    let mut out = Vec::new();
    for i in 0..n {
        std::thread::sleep(gap);
        let before = c.bytes();
        let t0 = Instant::now();
        c.send(keys[i % keys.len()]);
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
    let base = latencies(&mut b, &[b"l", b"h"], 6, Duration::from_millis(100));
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
    let during = latencies(&mut b, &[b"l", b"h"], 20, Duration::from_millis(50));
    let dropped_within = server.log_text().contains("dropped");
    let dropped = server.wait_log("dropped", LONG);
    stop.store(true, std::sync::atomic::Ordering::Relaxed);
    resizer.join().unwrap();
    let mb = median(&base);
    let mut sorted = during.clone();
    sorted.sort();
    eprintln!(
        "baseline {base:?}\nwhile stalled {during:?}\nstalled session dropped {}",
        if dropped_within {
            "during the presses"
        } else {
            "after them"
        }
    );
    // Every frame within 100 ms of the baseline median (one outlier of 20 allowed: a loaded
    // CI machine runs the other tests at the same time).
    let bound = mb + Duration::from_millis(100);
    assert!(
        sorted[sorted.len() - 2] < bound,
        "latencies {during:?} while the other client stalls vs median {mb:?}"
    );
    assert!(
        dropped,
        "the stalled session was not dropped: {}",
        server.log_text()
    );
    // B still works after the drop.
    let after = latencies(&mut b, &[b"l", b"h"], 4, Duration::from_millis(100));
    assert!(median(&after) < bound, "{after:?}");
}

/// The bytes that give a client's terminal back: mouse reporting off, the main screen, the
/// cursor shown.
const RESTORE: [&[u8]; 5] = [
    b"\x1b[?1006l",
    b"\x1b[?1002l",
    b"\x1b[?1000l",
    b"\x1b[?1049l",
    b"\x1b[?25h",
];

fn contains(hay: &[u8], needle: &[u8]) -> bool {
    hay.windows(needle.len()).any(|w| w == needle)
}

/// The client's terminal is as before the session: the restore bytes arrived after the
/// session's frames, the emulator is on the main screen with the cursor shown and no mouse
/// reporting.
fn assert_restored(c: &Client, since: usize) {
    let tail = c.raw_all().split_off(since);
    for seq in RESTORE {
        assert!(
            contains(&tail, seq),
            "{:?} missing from the session's last bytes {:?}",
            String::from_utf8_lossy(seq),
            String::from_utf8_lossy(&tail[tail.len().saturating_sub(300)..])
        );
    }
    let s = c.screen.0.lock().unwrap();
    let screen = s.parser.screen();
    assert!(!screen.alternate_screen(), "still on the alternate screen");
    assert!(!screen.hide_cursor(), "cursor still hidden");
    assert_eq!(
        screen.mouse_protocol_mode(),
        vt100::MouseProtocolMode::None,
        "mouse reporting still on"
    );
}

/// Start `n` sessions, send `sig` to the server: every client gets its terminal back and the
/// reason, ssh exits, the server exits 0.
fn signal_closes_every_session(sig: i32, n: usize) {
    let mut server = Server::start(CHEAP);
    let args = server.ssh_args(&server.key);
    let mut clients: Vec<Client> = (0..n).map(|_| Client::spawn(&args, 90, 28)).collect();
    let mut marks = Vec::new();
    for c in &clients {
        assert!(c.wait_for(LONG, shows_chart).is_some(), "{}", c.contents());
        marks.push(c.bytes());
    }
    server.signal(sig);
    let st = server
        .wait_exit(LONG)
        .expect("server did not exit on the signal");
    assert_eq!(st.code(), Some(0), "{}", server.log_text());
    for (c, &mark) in clients.iter_mut().zip(&marks) {
        assert!(c.wait_exit(LONG).is_some(), "ssh still running");
        // Everything ssh wrote has been read: the screen is final.
        assert!(c.wait_closed(LONG), "the pty never closed");
        let text = c.contents();
        assert!(text.contains("shutting down"), "{text}");
        assert!(!text.contains("Stability"), "alternate screen left: {text}");
        assert_restored(c, mark);
    }
    let log = server.log_text();
    let name = match sig {
        libc::SIGTERM => "SIGTERM",
        libc::SIGHUP => "SIGHUP",
        libc::SIGQUIT => "SIGQUIT",
        _ => "SIGINT",
    };
    assert!(
        log.contains(&format!("{name}: closing {n} session(s)")),
        "{log}"
    );
    assert_eq!(log.matches("disconnected").count(), n, "{log}");
}

#[test]
fn sigterm_restores_every_terminal_and_exits_0() {
    signal_closes_every_session(libc::SIGTERM, 2);
}

#[test]
fn sigint_restores_every_terminal_and_exits_0() {
    signal_closes_every_session(libc::SIGINT, 1);
}

#[test]
fn an_idle_session_is_closed_and_its_terminal_restored() {
    let server = Server::start(&[CHEAP, &["--idle-timeout", "1"]].concat());
    let mut c = Client::spawn(&server.ssh_args(&server.key), 90, 28);
    assert!(c.wait_for(LONG, shows_chart).is_some(), "{}", c.contents());
    let mark = c.bytes();
    // Input keeps it open: 2.4 s of typing, a key every 300 ms, is longer than the timeout.
    let t0 = Instant::now();
    for k in 0..8 {
        std::thread::sleep(Duration::from_millis(300));
        c.send(if k % 2 == 0 { b"l" } else { b"h" });
    }
    assert!(
        c.child.try_wait().unwrap().is_none(),
        "closed while typing; {}",
        server.log_text()
    );
    assert!(!server.log_text().contains("without input"));
    // Then silence: closed about 1 s after the last key.
    assert!(
        c.wait_for(LONG, |t| {
            t.contains("session closed after 1 s without input")
        })
        .is_some(),
        "{}\n{}",
        c.contents(),
        server.log_text()
    );
    assert!(c.wait_exit(LONG).is_some(), "ssh still running");
    // Everything ssh wrote has been read: the screen is final.
    assert!(c.wait_closed(LONG), "the pty never closed");
    let text = c.contents();
    assert!(!text.contains("Stability"), "{text}");
    assert!(
        t0.elapsed() > Duration::from_millis(3000),
        "{:?}",
        t0.elapsed()
    );
    assert_restored(&c, mark);
    assert!(
        server.wait_log("disconnected", LONG),
        "{}",
        server.log_text()
    );
}

#[test]
fn agent_forwarding_is_refused_and_the_session_still_works() {
    let server = Server::start(CHEAP);
    let sock = server.dir.0.join("agent.sock");
    let mut agent = std::process::Command::new("ssh-agent")
        .arg("-D")
        .arg("-a")
        .arg(&sock)
        .stdin(std::process::Stdio::null())
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .expect("ssh-agent");
    assert!(wait_until(LONG, || sock.exists()), "no agent socket");
    let mut args = server.ssh_args(&server.key);
    args.insert(0, "-A".into());
    let mut c = Client::spawn_env(&args, 90, 28, &[("SSH_AUTH_SOCK", sock.as_path())]);
    let ok = c.wait_for(LONG, shows_chart);
    let _ = agent.kill();
    let _ = agent.wait();
    assert!(ok.is_some(), "{}", c.contents());
    assert!(
        server.wait_log("refused: agent forwarding", LONG),
        "{}",
        server.log_text()
    );
    c.send(b"q");
    assert_eq!(c.wait_exit(LONG).and_then(|s| s.code()), Some(0));
}

/// `ssh-keygen -l -f FILE`'s `SHA256:...` fingerprint.
fn keygen_fingerprint(file: &std::path::Path) -> String {
    let out = std::process::Command::new("ssh-keygen")
        .arg("-l")
        .arg("-f")
        .arg(file)
        .output()
        .expect("ssh-keygen -l");
    assert!(out.status.success(), "{out:?}");
    String::from_utf8(out.stdout)
        .unwrap()
        .split_whitespace()
        .nth(1)
        .unwrap()
        .to_string()
}

#[test]
fn the_host_key_is_kept_0600_across_restarts_and_open_warns() {
    use std::os::unix::fs::PermissionsExt;
    let mut first = Server::start(CHEAP);
    let host_key = first.dir.0.join("host_key");
    let mode = std::fs::metadata(&host_key).unwrap().permissions().mode();
    assert_eq!(mode & 0o777, 0o600, "host key mode {mode:o}");
    // The fingerprint printed at start is the key's, as ssh-keygen computes it.
    assert_eq!(first.fingerprint, keygen_fingerprint(&host_key));
    assert!(
        first.wait_log("generated a new host key", LONG),
        "{}",
        first.log_text()
    );
    // The client records the host key (under an alias: the port changes across restarts).
    let known = first.dir.0.join("known_hosts");
    let ssh_opts = |server: &Server, key: &std::path::Path, strict: &str| {
        // (ssh takes the first value of an option: replace the ones of ssh_args.)
        let mut a: Vec<String> = server
            .ssh_args(key)
            .into_iter()
            .filter(|a| a != "-tt")
            .map(|a| match a.split_once('=') {
                Some(("StrictHostKeyChecking", _)) => format!("StrictHostKeyChecking={strict}"),
                Some(("UserKnownHostsFile", _)) => {
                    format!("UserKnownHostsFile={}", known.display())
                }
                _ => a,
            })
            .collect();
        let at = a.len() - 1;
        a.insert(at, "-o".into());
        a.insert(at + 1, "HostKeyAlias=sleigh-roll-test".into());
        a.push("true".into());
        a
    };
    let (code, err) = ssh_output(&ssh_opts(&first, &first.key, "accept-new"), LONG);
    assert_eq!(code, Some(1), "{err}");
    assert!(
        std::fs::read_to_string(&known)
            .unwrap()
            .contains("sleigh-roll-test")
    );
    first.signal(libc::SIGTERM);
    assert_eq!(first.wait_exit(LONG).and_then(|s| s.code()), Some(0));

    // Restarted on the same file: the same key, and the client accepts it strictly.
    let dir = first.dir.clone();
    let key = first.key.clone();
    drop(first);
    let mut second = Server::start_in(dir.clone(), key.clone(), CHEAP);
    assert_eq!(second.fingerprint, keygen_fingerprint(&host_key));
    assert!(!second.log_text().contains("generated a new host key"));
    let (code, err) = ssh_output(&ssh_opts(&second, &key, "yes"), LONG);
    assert_eq!(code, Some(1), "host key changed? {err}");
    assert!(err.contains("running a command refused"), "{err}");
    let mode = std::fs::metadata(&host_key).unwrap().permissions().mode();
    assert_eq!(mode & 0o777, 0o600);
    second.signal(libc::SIGTERM);
    assert_eq!(second.wait_exit(LONG).and_then(|s| s.code()), Some(0));
    drop(second);

    // --open: a warning at start, and any key gets in (logged with its fingerprint).
    let stranger = keygen(&dir.0, "stranger");
    let open = Server::start_in(dir.clone(), key, &[CHEAP, &["--open"]].concat());
    assert!(
        open.wait_log("WARNING: --open accepts ANY public key", LONG),
        "{}",
        open.log_text()
    );
    let (code, err) = ssh_output(&ssh_opts(&open, &stranger, "yes"), LONG);
    assert_eq!(code, Some(1), "{err}");
    let fp = keygen_fingerprint(&stranger.with_extension("pub"));
    assert!(
        open.wait_log(&format!("auth ok: user {:?}, key {fp}", whoami()), LONG),
        "{}",
        open.log_text()
    );
}

/// The user name ssh logs in as (the local one).
fn whoami() -> String {
    let out = std::process::Command::new("id")
        .arg("-un")
        .output()
        .unwrap();
    String::from_utf8(out.stdout).unwrap().trim().to_string()
}

#[test]
fn served_presets_are_read_only_and_saves_go_only_to_allow_save() {
    let dir = std::sync::Arc::new(ssh::TempDir::new("serve-presets"));
    let key = keygen(&dir.0, "client");
    std::fs::copy(key.with_extension("pub"), dir.0.join("authorized_keys")).unwrap();
    let presets = dir.0.join("presets");
    let saves = dir.0.join("saves");
    std::fs::create_dir_all(&presets).unwrap();
    std::fs::create_dir_all(&saves).unwrap();
    let st = std::process::Command::new(env!("CARGO_BIN_EXE_sleigh-roll"))
        .args(["--preset", "hill", "save", "--out"])
        .arg(presets.join("course-demo.toml"))
        .output()
        .unwrap();
    assert!(st.status.success(), "{st:?}");
    let files = |d: &std::path::Path| {
        let mut v: Vec<String> = std::fs::read_dir(d)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    };
    let p = presets.display().to_string();

    // Without --allow-save: the preset directory is offered, saving and export write nothing.
    let server = Server::start_in(
        dir.clone(),
        key.clone(),
        &[CHEAP, &["--preset-dir", &p]].concat(),
    );
    let before = files(&dir.0);
    let mut c = Client::spawn(&server.ssh_args(&key), 100, 30);
    assert!(c.wait_for(LONG, shows_chart).is_some(), "{}", c.contents());
    // The list of 21 built-ins and the server's preset is longer than this 30-row terminal:
    // filter to it.
    c.send(b"p");
    c.send(b"course");
    assert!(
        c.wait_for(LONG, |t| t.contains("course-demo")).is_some(),
        "the picker does not offer the server's preset: {}",
        c.contents()
    );
    c.send(b"\x1b");
    assert!(c.wait_for(LONG, |t| !t.contains("course-demo")).is_some());
    c.send(b"s");
    expect_text(&c, "saving and export are disabled on this server");
    // Esc clears the message before `e` (so `e`'s answer is its own).
    c.send(b"\x1b");
    assert!(
        c.wait_for(LONG, |t| shows_chart(t) && !t.contains("disabled on this"))
            .is_some(),
        "{}",
        c.contents()
    );
    c.send(b"e");
    expect_text(&c, "saving and export are disabled on this server");
    c.send(b"q");
    assert_eq!(c.wait_exit(LONG).and_then(|s| s.code()), Some(0));
    drop(server);
    assert_eq!(
        files(&dir.0),
        before,
        "a file appeared in the server's directory"
    );
    assert_eq!(files(&presets), ["course-demo.toml"]);

    // With --allow-save DIR: `s` writes DIR/OWNER/NAME (OWNER: the key's own directory),
    // and only a plain file name.
    let s = saves.display().to_string();
    let server = Server::start_in(
        dir.clone(),
        key.clone(),
        &[CHEAP, &["--preset-dir", &p, "--allow-save", &s]].concat(),
    );
    let mut c = Client::spawn(&server.ssh_args(&key), 100, 30);
    assert!(c.wait_for(LONG, shows_chart).is_some(), "{}", c.contents());
    c.send(b"s");
    expect_text(&c, "Save scenario");
    c.send(b"\r");
    assert!(
        wait_until(LONG, || files(&saves).len() == 1),
        "{}",
        c.contents()
    );
    let own = saves.join(&files(&saves)[0]);
    assert!(
        files(&saves)[0].starts_with("SHA256-"),
        "{:?}",
        files(&saves)
    );
    let saved = own.join("hill-copy.toml");
    assert!(wait_until(LONG, || saved.exists()), "{}", c.contents());
    // The saved file is a preset the CLI loads, with the session's scenario (the hill grid).
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_sleigh-roll"))
        .arg("--preset")
        .arg(&saved)
        .args(["save", "--out"])
        .arg(dir.0.join("reloaded.toml"))
        .output()
        .unwrap();
    assert!(out.status.success(), "{out:?}");
    assert_eq!(
        std::fs::read_to_string(&saved).unwrap(),
        std::fs::read_to_string(dir.0.join("reloaded.toml")).unwrap()
    );
    std::fs::remove_file(dir.0.join("reloaded.toml")).unwrap();
    c.send(b"s");
    expect_text(&c, "Save scenario");
    c.send(b"\x15../escaped.toml\r");
    expect_text(&c, "give a plain file name");
    assert!(!dir.0.join("escaped.toml").exists());
    assert_eq!(files(&own), ["hill-copy.toml"]);
    assert_eq!(files(&dir.0), before);
}

// ---- A server that survives its users: every resource a client controls is capped. ----

/// The server's size cap (`serve::limits::MAX_COLS` x `MAX_ROWS`, the same as `render`).
const CAP: (u16, u16) = (1000, 500);

/// At most this much peak RSS for the server in the abuse tests (the issue's bound).
const RSS_BOUND: u64 = 300 << 20;

#[test]
fn a_terminal_of_65535x65535_draws_at_the_cap_and_the_others_keep_working() {
    let server = Server::start(CHEAP);
    let args = server.ssh_args(&server.key);
    let mut a = Client::spawn(&args, 100, 30);
    let first = a
        .wait_for(LONG, |t| shows_chart(t) && readout_point(t).is_some())
        .unwrap_or_else(|| panic!("{}", a.contents()));
    let d0 = readout_point(&first).unwrap().0;
    // B asks for 65535x65535 in its pty request; C starts small and changes to it.
    let b = Client::spawn_full(&args, (65535, 65535), CAP, &[]);
    let c = Client::spawn(&args, 100, 30);
    assert!(c.wait_for(LONG, shows_chart).is_some(), "{}", c.contents());
    c.resize_full((65535, 65535), CAP);
    // The status line on row 500, and the note (shown there for a few seconds) among the
    // bytes received.
    let at_cap = |t: &str| {
        t.lines()
            .nth(CAP.1 as usize - 1)
            .is_some_and(|l| l.contains("| hill |"))
    };
    for (name, cl) in [("pty request", &b), ("window change", &c)] {
        assert!(
            cl.wait_for(LONG, at_cap).is_some(),
            "{name}: not drawn at the cap; log:\n{}",
            server.log_text()
        );
        let note = b"this terminal is 65535x65535: the server draws at most 1000x500";
        assert!(
            wait_until(LONG, || contains(&cl.raw_since(0), note)),
            "{name}: no note"
        );
    }
    // A still gets its frames: its cursor moves.
    a.send(b"l");
    assert!(
        a.wait_for(LONG, |t| readout_point(t).is_some_and(|p| p.0 > d0))
            .is_some(),
        "{}",
        a.contents()
    );
    let rss = ssh::peak_rss(server.child.id());
    eprintln!(
        "server peak RSS with two 65535x65535 sessions: {} MB",
        rss >> 20
    );
    assert!(rss < RSS_BOUND, "peak RSS {} MB", rss >> 20);
    assert!(
        server.wait_log("1000x500 (asked for 65535x65535: capped)", LONG),
        "{}",
        server.log_text()
    );
    a.send(b"q");
    assert_eq!(a.wait_exit(LONG).and_then(|s| s.code()), Some(0));
}

#[test]
fn eight_mib_of_pasted_moves_stay_bounded_and_another_session_answers() {
    let server = Server::start(CHEAP);
    let args = server.ssh_args(&server.key);
    let mut paster = Client::spawn(&args, 100, 30);
    let mut b = Client::spawn(&args, 100, 30);
    assert!(
        paster.wait_for(LONG, shows_chart).is_some(),
        "{}",
        paster.contents()
    );
    assert!(b.wait_for(LONG, shows_chart).is_some(), "{}", b.contents());
    let base = latencies(&mut b, &[b"l", b"h"], 6, Duration::from_millis(100));
    // 8 MiB of `l` into the paster's terminal, from a thread (the pty blocks while ssh and
    // the server take it).
    let mut master = paster.master_writer();
    let writer = std::thread::spawn(move || {
        use std::io::Write;
        let chunk = vec![b'l'; 64 << 10];
        let t0 = Instant::now();
        for _ in 0..128 {
            master.write_all(&chunk).unwrap();
        }
        master.flush().unwrap();
        t0.elapsed()
    });
    let mut during = Vec::new();
    while !writer.is_finished() {
        during.extend(latencies(
            &mut b,
            &[b"l", b"h"],
            1,
            Duration::from_millis(50),
        ));
        assert!(during.len() < 5000, "the paste never ended");
    }
    let paste_time = writer.join().unwrap();
    // The paster's cursor went right as far as the window allows, and it still answers.
    assert!(
        paster
            .wait_for(LONG, |t| readout_point(t).is_some_and(|p| p.0 > 2.4))
            .is_some(),
        "{}",
        paster.contents()
    );
    paster.send(b"q");
    assert_eq!(paster.wait_exit(LONG).and_then(|s| s.code()), Some(0));
    let rss = ssh::peak_rss(server.child.id());
    let mut sorted = during.clone();
    sorted.sort();
    let p = |q: f64| sorted[((sorted.len() - 1) as f64 * q) as usize];
    eprintln!(
        "paste of 8 MiB took {paste_time:?}; other session's key -> frame: baseline median \
         {:?}, during the paste ({} keys) median {:?} p90 {:?} max {:?}; server peak RSS {} MB",
        median(&base),
        sorted.len(),
        p(0.5),
        p(0.9),
        p(1.0),
        rss >> 20
    );
    assert!(rss < RSS_BOUND, "peak RSS {} MB", rss >> 20);
    // Generous margins (a loaded 2-core CI machine): the issue's 200 ms is measured in the
    // report, the test only catches a session starved by another's paste.
    assert!(
        p(0.5) < median(&base) + Duration::from_millis(200),
        "{during:?}"
    );
    assert!(p(1.0) < Duration::from_secs(5), "{during:?}");
}

#[test]
fn eleven_hundred_sockets_that_never_log_in_do_not_lock_out_a_login() {
    use std::io::Write;
    raise_own_nofile_limit(4096);
    let server = Server::start(CHEAP);
    let mut flood = Vec::new();
    for _ in 0..1100 {
        let mut s = std::net::TcpStream::connect(("127.0.0.1", server.port)).unwrap();
        let _ = s.write_all(b"SSH-2.0-flood\r\n");
        flood.push(s);
    }
    // Every socket has been accepted (or closed) by the server; its descriptors stay few.
    assert!(
        wait_until(LONG, || server
            .log_text()
            .matches("connection from")
            .count()
            >= 1100),
        "{}",
        server
            .log_text()
            .lines()
            .rev()
            .take(5)
            .collect::<Vec<_>>()
            .join("\n")
    );
    let fds = ssh::open_fds(server.child.id());
    let mut args = server.ssh_args(&server.key);
    args.retain(|a| a != "-tt");
    args.push("true".into());
    let t0 = Instant::now();
    let (code, err) = ssh_output(&args, LONG);
    let login = t0.elapsed();
    eprintln!("with 1100 pre-auth sockets held: server fds {fds}, ssh login in {login:?}");
    assert_eq!(code, Some(1), "{err}");
    assert!(
        err.contains("running a command refused"),
        "not logged in: {err}"
    );
    assert!(login < Duration::from_secs(15), "{login:?}");
    assert!(fds < 300, "the server holds {fds} descriptors");
    assert!(
        server.wait_log("too many connections not logged in", LONG),
        "{}",
        server.log_text()
    );
    assert!(
        server
            .log_text()
            .matches("too many connections not logged in")
            .count()
            <= 3,
        "logged per connection"
    );
    drop(flood);
}

/// Raise this test process's descriptor limit to at least `n` (the flood's sockets).
fn raise_own_nofile_limit(n: u64) {
    unsafe {
        let mut r = libc::rlimit {
            rlim_cur: 0,
            rlim_max: 0,
        };
        libc::getrlimit(libc::RLIMIT_NOFILE, &mut r);
        r.rlim_cur = r.rlim_max.min(n.max(r.rlim_cur));
        libc::setrlimit(libc::RLIMIT_NOFILE, &r);
    }
}

#[test]
fn a_connection_that_never_logs_in_is_closed_after_the_login_grace() {
    use std::io::Read;
    let server = Server::start(CHEAP);
    let mut s = std::net::TcpStream::connect(("127.0.0.1", server.port)).unwrap();
    s.set_read_timeout(Some(LONG)).unwrap();
    let t0 = Instant::now();
    let mut buf = [0u8; 4096];
    // The server's version line, then nothing from us: closed after LOGIN_GRACE (20 s).
    while s.read(&mut buf).is_ok_and(|n| n > 0) {}
    let after = t0.elapsed();
    assert!(
        after > Duration::from_secs(15) && after < Duration::from_secs(50),
        "{after:?}"
    );
    assert!(
        server.wait_log("not logged in within the login grace time", LONG),
        "{}",
        server.log_text()
    );
}

#[test]
fn sighup_restores_every_terminal_and_exits_0() {
    signal_closes_every_session(libc::SIGHUP, 2);
}

#[test]
fn sigquit_restores_every_terminal_and_exits_0() {
    signal_closes_every_session(libc::SIGQUIT, 2);
}

#[test]
fn client_strings_are_logged_escaped() {
    let server = Server::start(CHEAP);
    let term = std::path::Path::new("xterm\x1b[31m\nFORGED log line");
    let mut c = Client::spawn_env(&server.ssh_args(&server.key), 90, 28, &[("TERM", term)]);
    assert!(c.wait_for(LONG, shows_chart).is_some(), "{}", c.contents());
    assert!(
        server.wait_log("explorer started", LONG),
        "{}",
        server.log_text()
    );
    let log = server.log_text();
    assert!(
        log.contains(r#"TERM="xterm\u{1b}[31m\nFORGED log line""#),
        "{log}"
    );
    assert!(!log.contains('\x1b'), "an escape sequence reached the log");
    assert!(!log.lines().any(|l| l.starts_with("FORGED")), "{log}");
    c.send(b"q");
    assert_eq!(c.wait_exit(LONG).and_then(|s| s.code()), Some(0));
}

#[test]
fn an_ecdsa_key_in_authorized_keys_is_refused_at_start_naming_the_line() {
    let dir = ssh::TempDir::new("serve-ecdsa");
    let key = dir.0.join("ec");
    let st = std::process::Command::new("ssh-keygen")
        .args(["-q", "-t", "ecdsa", "-N", "", "-f"])
        .arg(&key)
        .status()
        .unwrap();
    assert!(st.success());
    let ed = keygen(&dir.0, "ed");
    let mut text = std::fs::read_to_string(ed.with_extension("pub")).unwrap();
    text.push_str("# a comment\n");
    text.push_str(&std::fs::read_to_string(key.with_extension("pub")).unwrap());
    std::fs::write(dir.0.join("authorized_keys"), text).unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_sleigh-roll"))
        .args(["serve", "--listen", "127.0.0.1:0", "--host-key"])
        .arg(dir.0.join("host_key"))
        .arg("--authorized-keys")
        .arg(dir.0.join("authorized_keys"))
        .stdin(std::process::Stdio::null())
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.contains("authorized_keys:3: ecdsa-sha2-nistp256 keys are not supported"),
        "{err}"
    );
}

#[test]
fn a_served_session_refuses_a_huge_grid_and_a_stiff_trajectory_with_a_message() {
    let server = Server::start(&[
        "--set",
        "chart.grid=[2000,2000]",
        "--set",
        "body.c_psi=1000",
    ]);
    let mut c = Client::spawn(&server.ssh_args(&server.key), 160, 45);
    let text = c
        .wait_for(LONG, |t| {
            t.contains("over this server's budget: chart.grid 2000x2000")
                && t.contains("no trajectory: over this server's budget")
        })
        .unwrap_or_else(|| panic!("{}\n{}", c.contents(), server.log_text()));
    assert!(!text.contains("updating"), "{text}");
    assert!(
        server.wait_log(
            "WARNING: the sessions' starting chart is over this server's budget: chart.grid \
             2000x2000",
            LONG
        ),
        "{}",
        server.log_text()
    );
    // Refused before any work: the server's CPU time stays small.
    let cpu = cpu_seconds(server.child.id());
    eprintln!("server CPU after the refusals: {cpu} s");
    assert!(cpu < 10.0, "{cpu} s");
    c.send(b"q");
    assert_eq!(c.wait_exit(LONG).and_then(|s| s.code()), Some(0));
}

/// User + system CPU seconds of a process so far.
fn cpu_seconds(pid: u32) -> f64 {
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).unwrap();
    let after = stat.rsplit(')').next().unwrap();
    let f: Vec<&str> = after.split_whitespace().collect();
    let ticks: f64 = f[11].parse::<f64>().unwrap() + f[12].parse::<f64>().unwrap();
    ticks / 100.0
}

/// The Roll pane of a screen: its title row and the rows below it, down to its bottom border
/// (the columns between its corners), or None when it is not shown.
fn roll_pane(text: &str) -> Option<(String, Vec<String>)> {
    let lines: Vec<Vec<char>> = text.lines().map(|l| l.chars().collect()).collect();
    let (top, left) = text.lines().enumerate().find_map(|(i, l)| {
        let at = l.find("┌ Roll psi(tau)")?;
        Some((i, l[..at].chars().count()))
    })?;
    let row = &lines[top];
    let right = left + row[left..].iter().position(|&c| c == '┐')?;
    let cut = |l: &Vec<char>| -> String { l.get(left..=right).unwrap_or(&[]).iter().collect() };
    let title = cut(row);
    let mut body = Vec::new();
    for l in &lines[top + 1..] {
        let r = cut(l);
        if r.starts_with('└') {
            return Some((title, body));
        }
        body.push(r);
    }
    None
}

/// The Roll pane's rows when it shows a trajectory that is not being updated (neither
/// "computing...", nor "(updating)" in its title, nor "no trajectory: ...").
fn shown_trajectory(text: &str) -> Option<Vec<String>> {
    let (title, body) = roll_pane(text)?;
    let busy = body
        .iter()
        .any(|l| l.contains("computing...") || l.contains("no trajectory"));
    (!title.contains("(updating)") && !busy).then_some(body)
}

/// The selected parameter row shows `value` (after the edit is accepted).
fn param_shows(text: &str, field: &str, value: &str) -> bool {
    text.lines().any(|l| {
        l.split_once(&format!(">{field} "))
            .is_some_and(|(_, rest)| rest.trim_start().starts_with(value))
    })
}

/// The last compute time of the point (readout + trajectory) in the status line, ms: the
/// number after its last "point ".
fn point_ms(text: &str) -> f64 {
    let line = text.lines().last().unwrap_or_default();
    line.rsplit_once("point ")
        .and_then(|(_, rest)| rest.split_whitespace().next()?.parse().ok())
        .unwrap_or_else(|| panic!("no \"point <ms>\" in the status line {line:?}:\n{text}"))
}

#[test]
fn a_field_change_interrupts_a_stiff_trajectory_and_the_stale_one_is_never_shown() {
    // The default preset (sleigh mode, C_psi = 0.01); a small chart, so that the trajectory
    // is the session's long job. C_psi = 10 makes each trajectory seconds of CPU (within the
    // server's budget: it is computed, not refused).
    let (cols, rows) = (160, 45);
    let server = Server::start(&["--set", "chart.grid=[50,25]"]);
    let mut c = Client::spawn(&server.ssh_args(&server.key), cols, rows);
    let settled = |c: &Client, what: &str, pred: &dyn Fn(&str) -> bool| -> String {
        c.wait_for(LONG, |t| {
            pred(t) && t.contains("chart done") && shown_trajectory(t).is_some()
        })
        .unwrap_or_else(|| panic!("{what}: {}\n{}", c.contents(), server.log_text()))
    };
    let first = settled(&c, "first frame", &|t| t.contains("C_psi 0.01 kg m2/s"));
    let cheap = shown_trajectory(&first).unwrap();
    // Select C_psi among the parameters.
    c.send(b"\t/c_psi\r");
    expect_text(&c, "c_psi (kg m2/s): roll viscous damping");
    let edit = |c: &mut Client, v: &str| c.send(format!("\r\x15{v}\r").as_bytes());
    let pid = server.child.id();
    // Once to the end: the stiff trajectory as it is drawn, and what it costs.
    let cpu0 = cpu_seconds(pid);
    edit(&mut c, "10");
    let stiff_text = settled(&c, "stiff", &|t| {
        t.contains("C_psi 10 kg m2/s") && param_shows(t, "c_psi", "10 kg")
    });
    let stiff = shown_trajectory(&stiff_text).unwrap();
    let stiff_ms = point_ms(&stiff_text);
    let stiff_cpu = cpu_seconds(pid) - cpu0;
    assert_ne!(
        stiff, cheap,
        "the two trajectories look alike: the test could not tell"
    );
    edit(&mut c, "0.01");
    let back = settled(&c, "back", &|t| param_shows(t, "c_psi", "0.01 kg"));
    assert_eq!(shown_trajectory(&back).unwrap(), cheap, "{back}");
    // Now interrupt it: C_psi = 10 again, and while that trajectory runs, back to 0.01.
    let from = c.bytes();
    edit(&mut c, "10");
    c.wait_for(LONG, |t| {
        param_shows(t, "c_psi", "10 kg")
            && roll_pane(t).is_some_and(|(title, _)| title.contains("(updating)"))
    })
    .unwrap_or_else(|| panic!("no stiff job: {}", c.contents()));
    std::thread::sleep(Duration::from_millis(300));
    let sent = Instant::now();
    let cpu1 = cpu_seconds(pid);
    edit(&mut c, "0.01");
    let (answer, at) = c
        .wait_for_at(LONG, |t| {
            param_shows(t, "c_psi", "0.01 kg")
                && t.contains("C_psi 0.01 kg m2/s")
                && shown_trajectory(t).is_some()
        })
        .unwrap_or_else(|| panic!("no new answer: {}", c.contents()));
    let latency = at.saturating_duration_since(sent);
    assert_eq!(shown_trajectory(&answer).unwrap(), cheap, "{answer}");
    // The session keeps answering: back to the chart, a cursor step.
    let (d0, _) = readout_point(&answer).unwrap();
    c.send(b"\tl");
    c.wait_for(LONG, |t| readout_point(t).is_some_and(|p| p.0 > d0))
        .unwrap_or_else(|| panic!("the cursor did not move: {}", c.contents()));
    // Let the stiff job's time pass twice over (had it run on, it would have ended by then).
    let hold = Duration::from_secs_f64((2.0 * stiff_ms / 1e3).clamp(2.0, 30.0));
    std::thread::sleep(hold);
    let end = c
        .wait_for(LONG, |t| shown_trajectory(t).is_some())
        .unwrap_or_else(|| panic!("{}", c.contents()));
    assert!(readout_point(&end).is_some_and(|p| p.0 > d0), "{end}");
    let after_cpu = cpu_seconds(pid) - cpu1;
    // Every frame since the interrupted edit: the stiff trajectory never drawn, no failure in
    // the pane (a cancelled job reports nothing), and before the cursor step the cheap one
    // only (shown as the old value while the stiff job ran, then as the new answer).
    // `from` (a count of bytes) indexes the raw record: it must hold every byte.
    let all = ssh::frames(&c.raw_all(), cols, rows);
    let since: Vec<&(usize, String)> = all.iter().filter(|(end, _)| *end > from).collect();
    assert!(since.len() > 2, "{} frames", since.len());
    let mut before_move = 0;
    for (_, f) in &since {
        let (title, body) = roll_pane(f).unwrap_or_else(|| panic!("no pane: {f}"));
        assert_ne!(body, stiff, "a stale trajectory was drawn:\n{f}");
        let failed =
            |l: &String| l.contains("no trajectory") || l.to_lowercase().contains("cancel");
        assert!(!body.iter().any(failed), "{f}");
        if readout_point(f).is_some_and(|p| p.0 == d0) {
            before_move += 1;
            assert_eq!(body, cheap, "{title}\n{f}");
        }
    }
    assert!(before_move > 0);
    eprintln!(
        "C_psi 10 -> 0.01 while the C_psi = 10 trajectory ran (it takes {stiff_ms} ms in \
         full, server CPU {stiff_cpu:.2} s): the new trajectory shown {latency:?} after the \
         Enter; server CPU from the Enter to the end {after_cpu:.2} s ({hold:?} idle); {} \
         frames checked; load {}",
        since.len(),
        std::fs::read_to_string("/proc/loadavg")
            .unwrap_or_default()
            .trim()
    );
    c.send(b"q");
    // Unsaved edits: q asks, q again quits.
    c.send(b"q");
    assert_eq!(c.wait_exit(LONG).and_then(|s| s.code()), Some(0));
}

#[test]
fn strongly_damped_transition_curves_are_refused_in_the_legend() {
    // C_psi = 1: the curves would cost ~4 s of CPU (an a-priori 1.3e9 Magnus steps); the
    // chart and the trajectory are within the budget and drawn.
    let server = Server::start(&["--set", "chart.grid=[50,25]", "--set", "body.c_psi=1"]);
    let mut c = Client::spawn(&server.ssh_args(&server.key), 160, 45);
    let text = c
        .wait_for(LONG, |t| {
            t.contains("chart done")
                && t.contains("(curves: over this server's budget:")
                && t.contains("at most 3e8")
                && shown_trajectory(t).is_some()
        })
        .unwrap_or_else(|| panic!("{}\n{}", c.contents(), server.log_text()));
    assert!(text.contains("C_psi 1 kg m2/s"), "{text}");
    let cpu = cpu_seconds(server.child.id());
    eprintln!("server CPU with the curves refused: {cpu} s");
    // Back to the default damping: the curves are computed, the note is gone.
    c.send(b"\t/c_psi\r\r\x150.01\r");
    c.wait_for(LONG, |t| {
        t.contains("C_psi 0.01 kg m2/s") && t.contains("chart done") && !t.contains("(curves:")
    })
    .unwrap_or_else(|| panic!("{}", c.contents()));
    c.send(b"Q");
    assert_eq!(c.wait_exit(LONG).and_then(|s| s.code()), Some(0));
}
