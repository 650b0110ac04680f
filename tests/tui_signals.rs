//! Signals to the local explorer (issue 10): SIGTERM, SIGHUP, SIGINT and SIGQUIT restore the
//! terminal exactly and exit with 128 + signal. The binary runs in a pty as the session leader
//! (as a login shell's job would); the test records every byte it writes and the pty's termios
//! before and after. A hung-up pty (its master closed) and a terminal that stopped reading end
//! promptly too.

#[path = "support/pty.rs"]
mod pty;

use pty::{attach, openpty};
use std::io::Read;
use std::os::fd::{AsRawFd, OwnedFd};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// What the explorer writes when it leaves (mouse was on): end of synchronized update, mouse
/// reporting off (1006, 1002, 1000), the main screen, the cursor shown.
const RESTORE: &[u8] = b"\x1b[?2026l\x1b[?1006l\x1b[?1002l\x1b[?1000l\x1b[?1049l\x1b[?25h";

/// The termios fields that a program changes (flags, control characters, speeds).
fn termios(fd: i32) -> (u32, u32, u32, u32, Vec<u8>, u32, u32) {
    let mut t: libc::termios = unsafe { std::mem::zeroed() };
    assert_eq!(unsafe { libc::tcgetattr(fd, &mut t) }, 0);
    (
        t.c_iflag,
        t.c_oflag,
        t.c_cflag,
        t.c_lflag,
        t.c_cc.to_vec(),
        unsafe { libc::cfgetispeed(&t) },
        unsafe { libc::cfgetospeed(&t) },
    )
}

/// The explorer in a pty; its output is read on a thread into `out` until `stop` is set or the
/// pty closes (the master is closed when the reader ends: a hangup of the terminal).
struct Tui {
    child: Child,
    /// The pty's termios before the explorer started.
    before: (u32, u32, u32, u32, Vec<u8>, u32, u32),
    slave: Option<OwnedFd>,
    out: Arc<Mutex<Vec<u8>>>,
    stop: Arc<AtomicBool>,
    /// While set, the reader does not read (a terminal that stopped reading).
    stall: Arc<AtomicBool>,
    reader: Option<std::thread::JoinHandle<()>>,
    _dir: tempfile::TempDir,
}

impl Tui {
    /// Start the explorer; its stderr is the pty too when `stderr_on_pty` (as in a terminal),
    /// else a file ([`Tui::stderr`]).
    fn start(stderr_on_pty: bool) -> Self {
        // 100 x 30; the child must not inherit the master, or closing ours would not hang the
        // pty up (`pty::openpty` makes both close-on-exec).
        let (master, slave) = openpty(100, 30);
        let before = termios(slave.as_raw_fd());
        let dir = tempfile::tempdir().unwrap();
        let mut cmd = Command::new(env!("CARGO_BIN_EXE_sleigh-roll"));
        cmd.current_dir(dir.path())
            .env_clear()
            .env("PATH", std::env::var_os("PATH").unwrap_or_default())
            .env("TERM", "xterm-256color")
            .env("LANG", "C.UTF-8");
        let stderr = (!stderr_on_pty)
            .then(|| Stdio::from(std::fs::File::create(dir.path().join("stderr")).unwrap()));
        attach(&mut cmd, &slave, stderr);
        let child = cmd.spawn().expect("start sleigh-roll");
        let out = Arc::new(Mutex::new(Vec::new()));
        let stop = Arc::new(AtomicBool::new(false));
        let stall = Arc::new(AtomicBool::new(false));
        let (out2, stop2, stall2) = (out.clone(), stop.clone(), stall.clone());
        let reader = std::thread::spawn(move || {
            let mut master = std::fs::File::from(master);
            let mut buf = [0u8; 65536];
            while !stop2.load(Ordering::Relaxed) {
                if stall2.load(Ordering::Relaxed) {
                    std::thread::sleep(Duration::from_millis(10));
                    continue;
                }
                let mut pfd = libc::pollfd {
                    fd: master.as_raw_fd(),
                    events: libc::POLLIN,
                    revents: 0,
                };
                if unsafe { libc::poll(&mut pfd, 1, 20) } <= 0 {
                    continue;
                }
                match master.read(&mut buf) {
                    Ok(0) | Err(_) => break,
                    Ok(n) => out2.lock().unwrap().extend_from_slice(&buf[..n]),
                }
            }
            // Dropping `master` here closes the pty: the terminal hangs up.
        });
        Self {
            child,
            before,
            slave: Some(slave),
            out,
            stop,
            stall,
            reader: Some(reader),
            _dir: dir,
        }
    }

    fn slave_fd(&self) -> i32 {
        self.slave.as_ref().unwrap().as_raw_fd()
    }

    /// What the explorer printed on stderr (a file, so it can be read after a hangup).
    fn stderr(&self) -> String {
        std::fs::read_to_string(self._dir.path().join("stderr")).unwrap_or_default()
    }

    fn output(&self) -> Vec<u8> {
        self.out.lock().unwrap().clone()
    }

    /// Wait until the first frame is complete (alternate screen on, a synchronized update ended).
    fn wait_first_frame(&self) {
        let t0 = Instant::now();
        loop {
            let o = self.output();
            if let Some(at) = find(&o, b"\x1b[?1049h")
                && find(&o[at..], b"\x1b[?2026l").is_some()
            {
                return;
            }
            assert!(
                t0.elapsed() < Duration::from_secs(60),
                "no frame; output: {:?}",
                String::from_utf8_lossy(&o)
            );
            std::thread::sleep(Duration::from_millis(20));
        }
    }

    fn signal(&self, sig: i32) {
        assert_eq!(unsafe { libc::kill(self.child.id() as i32, sig) }, 0);
    }

    fn wait_exit(&mut self, timeout: Duration) -> Option<ExitStatus> {
        let t0 = Instant::now();
        while t0.elapsed() < timeout {
            if let Some(st) = self.child.try_wait().unwrap() {
                return Some(st);
            }
            std::thread::sleep(Duration::from_millis(10));
        }
        None
    }

    /// Stop reading and close the master (everything the child wrote has been read when the
    /// child has exited first).
    fn close(&mut self) {
        self.stall.store(false, Ordering::Relaxed);
        self.stop.store(true, Ordering::Relaxed);
        if let Some(r) = self.reader.take() {
            r.join().unwrap();
        }
    }

    /// Read what is left after the child exited: close our slave so the master reads EOF/EIO.
    fn drain(&mut self) {
        self.slave.take();
        // The reader stops on EIO once the buffer is empty; bounded in case it does not.
        let t0 = Instant::now();
        while self.reader.as_ref().is_some_and(|r| !r.is_finished())
            && t0.elapsed() < Duration::from_secs(5)
        {
            std::thread::sleep(Duration::from_millis(10));
        }
        self.close();
    }
}

impl Drop for Tui {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
        self.close();
    }
}

fn find(hay: &[u8], needle: &[u8]) -> Option<usize> {
    hay.windows(needle.len()).position(|w| w == needle)
}

#[test]
fn each_ending_signal_restores_the_terminal_and_exits_128_plus_signal() {
    for sig in [libc::SIGTERM, libc::SIGHUP, libc::SIGINT, libc::SIGQUIT] {
        let mut tui = Tui::start(false);
        let before = tui.before.clone();
        tui.wait_first_frame();
        let during = termios(tui.slave_fd());
        assert_ne!(during, before, "signal {sig}: raw mode was never on");
        tui.signal(sig);
        let st = tui
            .wait_exit(Duration::from_secs(10))
            .unwrap_or_else(|| panic!("signal {sig}: still running after 10 s"));
        assert_eq!(st.code(), Some(128 + sig), "signal {sig}: {st:?}");
        assert_eq!(termios(tui.slave_fd()), before, "signal {sig}: termios");
        tui.drain();
        let out = tui.output();
        assert!(
            out.ends_with(RESTORE),
            "signal {sig}: output ends {:?}",
            String::from_utf8_lossy(&out[out.len().saturating_sub(120)..])
        );
        assert_eq!(tui.stderr(), "", "signal {sig}: stderr");
    }
}

#[test]
fn a_hung_up_terminal_ends_the_explorer_with_129() {
    // stderr is the dead terminal too: nothing on the way out may panic writing to it.
    let mut tui = Tui::start(true);
    tui.wait_first_frame();
    // Closing the master hangs the pty up: the kernel sends SIGHUP to the session leader, and
    // writes to the terminal fail from then on.
    tui.close();
    let st = tui
        .wait_exit(Duration::from_secs(10))
        .expect("still running 10 s after the hangup");
    assert_eq!(
        st.code(),
        Some(128 + libc::SIGHUP),
        "{st:?}: {}",
        tui.stderr()
    );
}

/// The state of the process's main thread (/proc/PID/stat field 3) and its wait channel.
fn main_thread(pid: u32) -> String {
    let wchan = std::fs::read_to_string(format!("/proc/{pid}/wchan")).unwrap_or_default();
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).unwrap_or_default();
    let state = stat.rsplit(')').next().unwrap_or("").trim().chars().next();
    format!("{state:?} {wchan}")
}

#[test]
fn sigterm_while_a_write_is_blocked_still_restores_termios_and_exits_143() {
    let mut tui = Tui::start(false);
    let before = tui.before.clone();
    tui.wait_first_frame();
    // The terminal stops reading; resizes make the explorer draw whole frames until its write
    // blocks on the full pty buffer.
    tui.stall.store(true, Ordering::Relaxed);
    // A size change of the pty sends SIGWINCH to the explorer (its foreground group).
    let pty_fd = tui.slave_fd();
    let t0 = Instant::now();
    let mut blocked = false;
    let mut k = 0u16;
    while t0.elapsed() < Duration::from_secs(30) {
        let ws = libc::winsize {
            ws_row: 30 + k % 10,
            ws_col: 100 + k % 20,
            ws_xpixel: 0,
            ws_ypixel: 0,
        };
        unsafe { libc::ioctl(pty_fd, libc::TIOCSWINSZ, &ws) };
        k += 1;
        std::thread::sleep(Duration::from_millis(30));
        let s = main_thread(tui.child.id());
        if s.contains("tty") || s.contains("wait_woken") {
            blocked = true;
            break;
        }
    }
    assert!(
        blocked,
        "the explorer's writes never blocked: {}",
        main_thread(tui.child.id())
    );
    let t_signal = Instant::now();
    tui.signal(libc::SIGTERM);
    let st = tui
        .wait_exit(Duration::from_secs(10))
        .expect("still running 10 s after SIGTERM with a blocked write");
    assert_eq!(st.code(), Some(128 + libc::SIGTERM), "{st:?}");
    // The loop could not restore (its write is blocked): the watcher did, after its grace
    // period (signals::GRACE, 1 s).
    let took = t_signal.elapsed();
    assert!(took >= Duration::from_millis(900), "{took:?}");
    assert_eq!(termios(tui.slave_fd()), before, "termios");
}
