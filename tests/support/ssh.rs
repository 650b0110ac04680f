//! Test and bench support for `sleigh-roll serve`: a server process on an ephemeral loopback
//! port with generated keys, and system OpenSSH clients (`/usr/bin/ssh`) in ptys whose output
//! is read continuously into a terminal emulator (vt100).
#![allow(dead_code)]

#[path = "pty.rs"]
mod pty;

pub use pty::set_size;
use pty::{attach, openpty};
use std::io::{BufRead, BufReader, Read, Write};
use std::os::fd::AsRawFd;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::sync::{Arc, Condvar, Mutex};
use std::time::{Duration, Instant};

/// A fresh directory under the system temp dir, removed on drop.
pub struct TempDir(pub PathBuf);

impl TempDir {
    pub fn new(tag: &str) -> Self {
        use std::sync::atomic::{AtomicUsize, Ordering};
        static N: AtomicUsize = AtomicUsize::new(0);
        let p = std::env::temp_dir().join(format!(
            "sleigh-roll-{tag}-{}-{}",
            std::process::id(),
            N.fetch_add(1, Ordering::Relaxed)
        ));
        let _ = std::fs::remove_dir_all(&p);
        std::fs::create_dir_all(&p).unwrap();
        Self(p)
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// Generate an Ed25519 key pair with ssh-keygen; the private key path.
pub fn keygen(dir: &Path, name: &str) -> PathBuf {
    let key = dir.join(name);
    let st = Command::new("ssh-keygen")
        .args(["-q", "-t", "ed25519", "-N", "", "-C", name, "-f"])
        .arg(&key)
        .stdin(Stdio::null())
        .status()
        .expect("ssh-keygen");
    assert!(st.success(), "ssh-keygen failed");
    key
}

/// A running `sleigh-roll serve`; killed on drop.
pub struct Server {
    pub child: Child,
    pub port: u16,
    /// The server's directory (host key, authorized_keys, client keys); shared by restarts.
    pub dir: Arc<TempDir>,
    /// The client key in authorized_keys.
    pub key: PathBuf,
    /// The host key fingerprint of the `listening on` line (`SHA256:...`).
    pub fingerprint: String,
    /// Everything the server printed on stderr so far.
    pub log: Arc<Mutex<String>>,
    /// Set once the server's stderr reached EOF (every line is in `log`).
    log_done: Arc<std::sync::atomic::AtomicBool>,
}

impl Server {
    /// Start a server with a generated host key and one authorized client key, plus `extra`
    /// arguments; waits for its `listening on` line.
    pub fn start(extra: &[&str]) -> Self {
        let dir = Arc::new(TempDir::new("serve"));
        let key = keygen(&dir.0, "client");
        std::fs::copy(key.with_extension("pub"), dir.0.join("authorized_keys")).unwrap();
        Self::start_in(dir, key, extra)
    }

    /// Start a server in `dir` (its `host_key`, and its `authorized_keys` unless `extra` has
    /// `--open`), `key` being the client key the tests use.
    pub fn start_in(dir: Arc<TempDir>, key: PathBuf, extra: &[&str]) -> Self {
        let mut cmd = Command::new(env!("CARGO_BIN_EXE_sleigh-roll"));
        cmd.arg("serve")
            .arg("--listen")
            .arg("127.0.0.1:0")
            .arg("--host-key")
            .arg(dir.0.join("host_key"));
        if !extra.contains(&"--open") {
            cmd.arg("--authorized-keys")
                .arg(dir.0.join("authorized_keys"));
        }
        let mut child = cmd
            .args(extra)
            .current_dir(&dir.0)
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .expect("start sleigh-roll serve");
        let stderr = child.stderr.take().unwrap();
        let log = Arc::new(Mutex::new(String::new()));
        let (tx, rx) = std::sync::mpsc::channel();
        let log2 = log.clone();
        let log_done = Arc::new(std::sync::atomic::AtomicBool::new(false));
        let done2 = log_done.clone();
        std::thread::spawn(move || {
            for line in BufReader::new(stderr).lines() {
                let Ok(line) = line else { break };
                if let Some(rest) = line.split("listening on 127.0.0.1:").nth(1) {
                    let port: String = rest.chars().take_while(|c| c.is_ascii_digit()).collect();
                    let fp: String = rest
                        .split("host key ")
                        .nth(1)
                        .unwrap_or("")
                        .chars()
                        .take_while(|c| !c.is_whitespace())
                        .collect();
                    let _ = tx.send((port.parse::<u16>().unwrap(), fp));
                }
                let mut l = log2.lock().unwrap();
                l.push_str(&line);
                l.push('\n');
            }
            done2.store(true, std::sync::atomic::Ordering::SeqCst);
        });
        let (port, fingerprint) = rx
            .recv_timeout(Duration::from_secs(60))
            .unwrap_or_else(|_| panic!("no listening line; log:\n{}", log.lock().unwrap()));
        Self {
            child,
            port,
            dir,
            key,
            fingerprint,
            log,
            log_done,
        }
    }

    /// The ssh command line (without the pty) for this server: `ssh -tt -i KEY -p PORT ...`.
    pub fn ssh_args(&self, key: &Path) -> Vec<String> {
        vec![
            "-tt".into(),
            "-i".into(),
            key.display().to_string(),
            "-p".into(),
            self.port.to_string(),
            "-F".into(),
            "/dev/null".into(),
            "-o".into(),
            "StrictHostKeyChecking=no".into(),
            "-o".into(),
            "UserKnownHostsFile=/dev/null".into(),
            "-o".into(),
            "IdentitiesOnly=yes".into(),
            "-o".into(),
            "BatchMode=yes".into(),
            "-o".into(),
            "LogLevel=ERROR".into(),
            "127.0.0.1".into(),
        ]
    }

    /// Wait until the log contains `needle` (true) or `timeout` passes (false).
    pub fn wait_log(&self, needle: &str, timeout: Duration) -> bool {
        let t0 = Instant::now();
        while t0.elapsed() < timeout {
            if self.log.lock().unwrap().contains(needle) {
                return true;
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        false
    }

    pub fn log_text(&self) -> String {
        self.log.lock().unwrap().clone()
    }

    /// Send a signal to the server process.
    pub fn signal(&self, sig: i32) {
        unsafe {
            libc::kill(self.child.id() as i32, sig);
        }
    }

    /// Wait for the server to exit, at most `timeout`; then for the last lines of its log
    /// (the reader thread may lag behind the exit under load).
    pub fn wait_exit(&mut self, timeout: Duration) -> Option<ExitStatus> {
        let st = wait_child(&mut self.child, timeout)?;
        let t0 = Instant::now();
        while !self.log_done.load(std::sync::atomic::Ordering::SeqCst)
            && t0.elapsed() < Duration::from_secs(10)
        {
            std::thread::sleep(Duration::from_millis(10));
        }
        Some(st)
    }
}

impl Drop for Server {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// Wait until `f()` holds (true) or `timeout` passes (false), looking every 20 ms.
pub fn wait_until(timeout: Duration, mut f: impl FnMut() -> bool) -> bool {
    let t0 = Instant::now();
    while t0.elapsed() < timeout {
        if f() {
            return true;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    false
}

/// Wait for `child` to exit, at most `timeout`.
pub fn wait_child(child: &mut Child, timeout: Duration) -> Option<ExitStatus> {
    let t0 = Instant::now();
    loop {
        if let Ok(Some(st)) = child.try_wait() {
            return Some(st);
        }
        if t0.elapsed() > timeout {
            return None;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// What a client's pty has shown: a terminal emulator plus the arrival time of every chunk.
pub struct Screen {
    pub parser: vt100::Parser,
    /// Total bytes received.
    pub bytes: usize,
    /// (arrival time, total bytes after it) of every chunk.
    pub arrivals: Vec<(Instant, usize)>,
    /// Every byte received (up to [`RAW_LIMIT`]).
    pub raw: Vec<u8>,
    /// Set once the pty reached EOF: every byte ssh wrote has been read and shown.
    pub closed: bool,
    /// The bytes of a frame still arriving (held back from `parser`).
    frames: Frames,
}

/// The emulator shows whole frames only, as a terminal that implements synchronized updates
/// (the explorer wraps each frame in CSI ? 2026 h ... CSI ? 2026 l): the bytes from a frame's
/// start marker are held back until its end marker arrives, so a screen read between two
/// chunks never sees a frame drawn only down to some row. Bytes outside frames (the messages
/// after the explorer left) are shown as they arrive.
#[derive(Default)]
struct Frames {
    /// Bytes of an unfinished frame, from its start marker.
    held: Vec<u8>,
    /// Inside a frame (its start marker seen, not yet its end marker).
    inside: bool,
    /// How many bytes of the marker `CSI ? 2026` were matched at the end of the last chunk.
    matched: usize,
}

const SYNC: &[u8] = b"\x1b[?2026";

impl Frames {
    fn feed(&mut self, bytes: &[u8], parser: &mut vt100::Parser) {
        // `from`: the start of the bytes not yet given to the parser or held.
        let mut from = 0;
        for (i, &b) in bytes.iter().enumerate() {
            if self.matched == SYNC.len() {
                self.matched = 0;
                match b {
                    b'h' if !self.inside => {
                        // Everything before the marker is shown; the frame is held.
                        let start = (i + 1).saturating_sub(SYNC.len() + 1).max(from);
                        parser.process(&bytes[from..start]);
                        // (A marker split across chunks: its first bytes were shown already,
                        // which the emulator ignores as an unfinished sequence would be.)
                        from = start;
                        self.inside = true;
                    }
                    b'l' if self.inside => {
                        self.held.extend_from_slice(&bytes[from..=i]);
                        parser.process(&self.held);
                        self.held.clear();
                        from = i + 1;
                        self.inside = false;
                    }
                    _ => {}
                }
                continue;
            }
            if b == SYNC[self.matched] {
                self.matched += 1;
            } else {
                self.matched = usize::from(b == SYNC[0]);
            }
        }
        if self.inside {
            self.held.extend_from_slice(&bytes[from..]);
        } else {
            parser.process(&bytes[from..]);
        }
    }

    /// Show what is held (the stream ended inside a frame).
    fn flush(&mut self, parser: &mut vt100::Parser) {
        parser.process(&self.held);
        self.held.clear();
        self.inside = false;
    }
}

/// Every whole frame in `raw` (a client's bytes from its first): replayed into a fresh
/// emulator of `cols` x `rows`, the offset just past each frame's end marker and the screen's
/// text then. A screen read by polling can miss a frame that is soon drawn over; this sees
/// each one (the emulator's size must be the client's throughout).
pub fn frames(raw: &[u8], cols: u16, rows: u16) -> Vec<(usize, String)> {
    const END: &[u8] = b"\x1b[?2026l";
    let mut parser = vt100::Parser::new(nz(rows), nz(cols), 0);
    let mut out = Vec::new();
    let mut from = 0;
    while let Some(i) = raw[from..].windows(END.len()).position(|w| w == END) {
        let end = from + i + END.len();
        parser.process(&raw[from..end]);
        out.push((end, parser.screen().contents()));
        from = end;
    }
    out
}

/// At most this many received bytes are kept in [`Screen::raw`].
pub const RAW_LIMIT: usize = 8 << 20;

/// An OpenSSH client in a pty of `cols` x `rows`; its output is read on a thread.
pub struct Client {
    pub child: Child,
    master: std::fs::File,
    pub screen: Arc<(Mutex<Screen>, Condvar)>,
    /// While true, the reader thread stops reading (a client that stalls).
    pub stalled: Arc<std::sync::atomic::AtomicBool>,
}

impl Client {
    /// Start `ssh ARGS` in a new pty.
    pub fn spawn(args: &[String], cols: u16, rows: u16) -> Self {
        Self::spawn_env(args, cols, rows, &[])
    }

    /// Start `ssh ARGS` in a new pty with extra environment variables (TERM and LANG
    /// default to xterm-256color and C.UTF-8).
    pub fn spawn_env(args: &[String], cols: u16, rows: u16, env: &[(&str, &Path)]) -> Self {
        Self::spawn_full(args, (cols, rows), (cols, rows), env)
    }

    /// Start `ssh ARGS` in a pty of `pty` (columns, rows) whose output is read by an emulator
    /// of `screen` (a pty far larger than any emulator should hold).
    pub fn spawn_full(
        args: &[String],
        pty: (u16, u16),
        screen: (u16, u16),
        env: &[(&str, &Path)],
    ) -> Self {
        let (cols, rows) = screen;
        let (master, slave) = openpty(pty.0, pty.1);
        let mut cmd = Command::new("/usr/bin/ssh");
        cmd.args(args)
            .env("TERM", "xterm-256color")
            .env("LANG", "C.UTF-8")
            .envs(env.iter().copied());
        attach(&mut cmd, &slave, None);
        let child = cmd.spawn().expect("start ssh");
        let master = std::fs::File::from(master);
        let screen = Arc::new((
            Mutex::new(Screen {
                parser: vt100::Parser::new(nz(rows), nz(cols), 0),
                bytes: 0,
                arrivals: Vec::new(),
                raw: Vec::new(),
                closed: false,
                frames: Frames::default(),
            }),
            Condvar::new(),
        ));
        let stalled = Arc::new(std::sync::atomic::AtomicBool::new(false));
        let mut reader = master.try_clone().unwrap();
        let (screen2, stalled2) = (screen.clone(), stalled.clone());
        std::thread::spawn(move || {
            let mut buf = [0u8; 65536];
            loop {
                while stalled2.load(std::sync::atomic::Ordering::Relaxed) {
                    std::thread::sleep(Duration::from_millis(10));
                }
                match reader.read(&mut buf) {
                    Ok(0) | Err(_) => break,
                    Ok(n) => {
                        let (m, cv) = &*screen2;
                        let mut s = m.lock().unwrap();
                        let Screen { parser, frames, .. } = &mut *s;
                        frames.feed(&buf[..n], parser);
                        s.bytes += n;
                        if s.raw.len() < RAW_LIMIT {
                            s.raw.extend_from_slice(&buf[..n]);
                        }
                        let total = s.bytes;
                        s.arrivals.push((Instant::now(), total));
                        cv.notify_all();
                    }
                }
            }
            let (m, cv) = &*screen2;
            let mut s = m.lock().unwrap();
            let Screen { parser, frames, .. } = &mut *s;
            frames.flush(parser);
            s.closed = true;
            cv.notify_all();
        });
        Self {
            child,
            master,
            screen,
            stalled,
        }
    }

    /// Another handle on the pty master, to type from another thread.
    pub fn master_writer(&self) -> std::fs::File {
        self.master.try_clone().unwrap()
    }

    /// The pty master's descriptor (to resize the client's terminal).
    pub fn master_fd(&self) -> i32 {
        self.master.as_raw_fd()
    }

    /// Resize the client's pty to `pty` and its emulator to `screen`: ssh sends a window
    /// change.
    pub fn resize_full(&self, pty: (u16, u16), screen: (u16, u16)) {
        self.screen
            .0
            .lock()
            .unwrap()
            .parser
            .screen_mut()
            .set_size(nz(screen.1), nz(screen.0));
        set_size(self.master_fd(), pty.0, pty.1);
    }

    /// Resize the client's terminal (the pty and the emulator): ssh sends a window change.
    pub fn resize(&self, cols: u16, rows: u16) {
        self.screen
            .0
            .lock()
            .unwrap()
            .parser
            .screen_mut()
            .set_size(nz(rows), nz(cols));
        set_size(self.master_fd(), cols, rows);
    }

    /// Type bytes.
    pub fn send(&mut self, bytes: &[u8]) {
        self.master.write_all(bytes).unwrap();
        self.master.flush().unwrap();
    }

    /// The screen's text.
    pub fn contents(&self) -> String {
        self.screen.0.lock().unwrap().parser.screen().contents()
    }

    /// The bytes received after the first `from`.
    pub fn raw_since(&self, from: usize) -> Vec<u8> {
        let s = self.screen.0.lock().unwrap();
        s.raw.get(from..).unwrap_or_default().to_vec()
    }

    /// Every byte received so far, checked under one lock to be all of them (the record
    /// stops at [`RAW_LIMIT`], [`Client::bytes`] counts on): offsets from `bytes` index it.
    pub fn raw_all(&self) -> Vec<u8> {
        let s = self.screen.0.lock().unwrap();
        assert_eq!(
            s.raw.len(),
            s.bytes,
            "more than {RAW_LIMIT} bytes received: the raw record is cut short"
        );
        s.raw.clone()
    }

    /// Total bytes received so far.
    pub fn bytes(&self) -> usize {
        self.screen.0.lock().unwrap().bytes
    }

    /// Wait until `pred(screen text)` holds; the text, or None after `timeout`.
    pub fn wait_for(&self, timeout: Duration, pred: impl Fn(&str) -> bool) -> Option<String> {
        let t0 = Instant::now();
        let (m, cv) = &*self.screen;
        let mut s = m.lock().unwrap();
        loop {
            let text = s.parser.screen().contents();
            if pred(&text) {
                return Some(text);
            }
            let left = timeout.checked_sub(t0.elapsed())?;
            if s.closed {
                return None;
            }
            s = cv
                .wait_timeout(s, left.min(Duration::from_millis(100)))
                .unwrap()
                .0;
        }
    }

    /// Wait until `pred(screen text)` holds; the text and the arrival time of the last chunk
    /// processed when it first held, or None after `timeout`.
    pub fn wait_for_at(
        &self,
        timeout: Duration,
        pred: impl Fn(&str) -> bool,
    ) -> Option<(String, Instant)> {
        let t0 = Instant::now();
        let (m, cv) = &*self.screen;
        let mut s = m.lock().unwrap();
        loop {
            let text = s.parser.screen().contents();
            if pred(&text) {
                let at = s.arrivals.last().map_or_else(Instant::now, |a| a.0);
                return Some((text, at));
            }
            let left = timeout.checked_sub(t0.elapsed())?;
            if s.closed {
                return None;
            }
            s = cv.wait_timeout(s, left).unwrap().0;
        }
    }

    /// Wait until more than `n` bytes have arrived; the arrival time of the chunk that did it.
    pub fn wait_bytes_beyond(&self, n: usize, timeout: Duration) -> Option<Instant> {
        let t0 = Instant::now();
        let (m, cv) = &*self.screen;
        let mut s = m.lock().unwrap();
        loop {
            if s.bytes > n {
                let i = s.arrivals.partition_point(|&(_, total)| total <= n);
                return s.arrivals.get(i).map(|a| a.0);
            }
            let left = timeout.checked_sub(t0.elapsed())?;
            if s.closed {
                return None;
            }
            s = cv.wait_timeout(s, left).unwrap().0;
        }
    }

    /// Wait for ssh to exit, at most `timeout`.
    pub fn wait_exit(&mut self, timeout: Duration) -> Option<ExitStatus> {
        wait_child(&mut self.child, timeout)
    }

    /// Wait until every byte ssh wrote has been read and shown (its pty reached EOF: ssh has
    /// exited); false after `timeout`.
    pub fn wait_closed(&self, timeout: Duration) -> bool {
        let t0 = Instant::now();
        let (m, cv) = &*self.screen;
        let mut s = m.lock().unwrap();
        while !s.closed {
            let Some(left) = timeout.checked_sub(t0.elapsed()) else {
                return false;
            };
            s = cv.wait_timeout(s, left).unwrap().0;
        }
        true
    }
}

impl Drop for Client {
    fn drop(&mut self) {
        self.stalled
            .store(false, std::sync::atomic::Ordering::Relaxed);
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// A process's peak resident memory (VmHWM), bytes.
pub fn peak_rss(pid: u32) -> u64 {
    let s = std::fs::read_to_string(format!("/proc/{pid}/status")).unwrap();
    let line = s.lines().find(|l| l.starts_with("VmHWM:")).unwrap();
    let kb: u64 = line.split_whitespace().nth(1).unwrap().parse().unwrap();
    kb * 1024
}

/// The number of open descriptors of a process.
pub fn open_fds(pid: u32) -> usize {
    std::fs::read_dir(format!("/proc/{pid}/fd"))
        .unwrap()
        .count()
}

/// Run ssh without a pty to completion (stdin null); (exit code, stderr).
pub fn ssh_output(args: &[String], timeout: Duration) -> (Option<i32>, String) {
    let mut child = Command::new("/usr/bin/ssh")
        .args(args)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start ssh");
    let mut stderr = child.stderr.take().unwrap();
    let reader = std::thread::spawn(move || {
        let mut s = String::new();
        let _ = stderr.read_to_string(&mut s);
        s
    });
    let status = wait_child(&mut child, timeout);
    if status.is_none() {
        let _ = child.kill();
        let _ = child.wait();
    }
    (status.and_then(|s| s.code()), reader.join().unwrap())
}

fn nz(v: u16) -> std::num::NonZeroU16 {
    std::num::NonZeroU16::new(v.max(1)).unwrap()
}

/// The emulator shows a frame only once all of it has arrived, wherever the chunks split it.
#[test]
fn frames_are_shown_whole_whatever_the_chunks() {
    let stream: &[u8] =
        b"before\r\n\x1b[?2026hFIRST\x1b[?2026l\x1b[?2026h\x1b[3;1HSECOND\x1b[?2026lafter";
    for a in 0..stream.len() {
        for b in a..stream.len() {
            let mut parser = vt100::Parser::new(nz(5), nz(40), 0);
            let mut f = Frames::default();
            let mut shown = Vec::new();
            for chunk in [&stream[..a], &stream[a..b], &stream[b..]] {
                f.feed(chunk, &mut parser);
                shown.push(parser.screen().contents());
            }
            for text in &shown {
                // Never the first row's text without the frame's end, nor half a word.
                assert!(
                    !text.contains("FIR") || text.contains("FIRST"),
                    "{a} {b}: {text:?}"
                );
                assert!(
                    !text.contains("SEC") || text.contains("SECOND"),
                    "{a} {b}: {text:?}"
                );
            }
            assert_eq!(
                shown.last().unwrap(),
                "before\nFIRST\nSECONDafter",
                "{a} {b}"
            );
        }
    }
}
