//! One SSH connection ([`Conn`], a russh handler): public-key authentication, one session
//! channel with a pty, and its explorer: [`run_session`] on its own thread with a
//! [`Remote`] frontend; or, with `--allow-save`, the read-only SFTP subsystem of the key's
//! own export directory ([`super::sftp`]). Everything else a client may ask for is refused.

use super::admission::Admission;
use super::input::InputParser;
use super::keys::{Access, fingerprint};
use super::limits::{INPUT_QUEUE_EVENTS, MAX_CLIENT_STRING, MAX_COLS, MAX_ROWS, terminal_size};
pub use super::log::log;
use super::output::{ChannelWriter, Out, OutQueue};
use super::sftp;
use crate::app::tui::detect::{ColorChoice, Env};
use crate::app::tui::terminal::{Explorer, Frontend, run_session};
use crate::app::tui::update::Event;
use crate::app::tui::{ColorDepth, Marker, TuiOptions};
use russh::server::{
    Auth, ChannelOpenHandle, Handle, Msg, PublicKeyOffer, Session, VerifiedPublicKey,
};
use russh::{Channel, ChannelId, ChannelOpenFailure, ChannelWriteHalf, Pty};
use std::collections::HashMap;
use std::io;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::mpsc::{self, Sender};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};
use tokio::sync::Notify;
use tokio::sync::mpsc::UnboundedReceiver;
use tokio::sync::watch;

/// A client's string as the log shows it: quoted, control characters and quotes escaped (no
/// forged log line, no escape sequence reaches the operator's terminal), at most
/// [`MAX_CLIENT_STRING`] characters (longer: cut, with `...` after the quote).
pub fn quoted(s: &str) -> String {
    let cut: String = s.chars().take(MAX_CLIENT_STRING).collect();
    let more = if cut.len() < s.len() { "..." } else { "" };
    format!("{cut:?}{more}")
}

/// `s` cut to at most [`MAX_CLIENT_STRING`] characters (what is kept of a client's string).
fn capped(s: &str) -> String {
    s.chars().take(MAX_CLIENT_STRING).collect()
}

/// What all connections share.
pub struct Shared {
    /// Who may log in.
    pub access: Access,
    /// What each session explores (cloned per session).
    pub explorer: Explorer,
    /// The display flags of the server.
    pub display: RemoteDisplay,
    /// At most this many explorers at once.
    pub max_sessions: usize,
    /// Close a session after this long without input.
    pub idle_timeout: Duration,
    /// Unsent output bytes allowed per session before it is dropped.
    pub queue_limit: usize,
    /// The connections not yet running an explorer.
    pub admission: Admission,
    /// The running explorers, by connection id.
    live: Mutex<HashMap<u64, Live>>,
}

/// A running explorer, as the server sees it.
struct Live {
    tx: Sender<Event>,
    note: Arc<Mutex<Option<String>>>,
}

impl Shared {
    /// The shared state of a server.
    pub fn new(
        access: Access,
        explorer: Explorer,
        display: RemoteDisplay,
        max_sessions: usize,
        idle_timeout: Duration,
        queue_limit: usize,
    ) -> Self {
        Self {
            access,
            explorer,
            display,
            max_sessions,
            idle_timeout,
            queue_limit,
            admission: Admission::default(),
            live: Mutex::new(HashMap::new()),
        }
    }

    /// Close every explorer (their terminals are restored, then the channels closed).
    pub fn hangup_all(&self, note: &str) -> usize {
        let live = self.live.lock().expect("live sessions");
        for l in live.values() {
            *l.note.lock().expect("note") = Some(note.to_string());
            let _ = l.tx.send(Event::Hangup);
        }
        live.len()
    }

    /// The number of running explorers.
    pub fn running(&self) -> usize {
        self.live.lock().expect("live sessions").len()
    }

    /// Register an explorer unless `max_sessions` are running.
    fn claim(&self, id: u64, live: Live) -> bool {
        let mut map = self.live.lock().expect("live sessions");
        if map.len() >= self.max_sessions {
            return false;
        }
        map.insert(id, live);
        true
    }

    fn release(&self, id: u64) {
        self.live.lock().expect("live sessions").remove(&id);
    }
}

/// The pty a client asked for.
#[derive(Debug, Clone)]
struct PtyInfo {
    term: String,
    /// The size drawn (at most the cap).
    size: (u16, u16),
    /// The size asked for, when larger than the cap.
    asked: Option<(u32, u32)>,
}

/// The explorer of this connection, from the handler's side.
struct Running {
    tx: Sender<Event>,
    parser: InputParser,
    /// The clock of `last_input` (ms since `epoch`), shared with the idle watchdog.
    epoch: Instant,
    last_input: Arc<AtomicU64>,
    /// The explorer's frame count, and its output queue (which says when it has ended).
    frames: watch::Receiver<u64>,
    queue: Arc<OutQueue>,
    /// Input events handed over since the explorer's last frame.
    handed: usize,
    /// The client's terminal is larger than the cap (said once per change).
    capped: bool,
}

impl Running {
    /// Hand `ev` to the explorer; at most [`INPUT_QUEUE_EVENTS`] between two of its frames,
    /// waiting for the next frame beyond that (and meanwhile russh reads nothing from this
    /// client). False once the explorer has ended.
    async fn hand(&mut self, ev: Event) -> bool {
        if self.frames.has_changed().unwrap_or(false) {
            self.frames.borrow_and_update();
            self.handed = 0;
        }
        while self.handed >= INPUT_QUEUE_EVENTS {
            if self.queue.ended() || self.frames.changed().await.is_err() {
                return false;
            }
            self.frames.borrow_and_update();
            self.handed = 0;
        }
        if self.queue.ended() {
            return false;
        }
        self.handed += 1;
        self.tx.send(ev).is_ok()
    }
}

/// The status line's note for a terminal of `cols` x `rows`, larger than the cap.
fn cap_note(cols: u32, rows: u32) -> String {
    format!(
        "this terminal is {cols}x{rows}: the server draws at most {MAX_COLS}x{MAX_ROWS} (the top left)"
    )
}

/// One connection (a russh handler).
pub struct Conn {
    id: u64,
    shared: Arc<Shared>,
    /// Notified to drop the connection at once (a client that stopped reading).
    pub kill: Arc<Notify>,
    channel: Option<ChannelId>,
    pty: Option<PtyInfo>,
    lang: Option<String>,
    running: Option<Running>,
    /// The authenticated key's export directory name (`keys::Access::owner_dir`).
    owner: Option<String>,
    /// The session channel's window-aware writer (for the SFTP subsystem's replies).
    writer: Option<ChannelWriteHalf<Msg>>,
    /// The running SFTP subsystem's input.
    sftp: Option<sftp::Input>,
}

impl Conn {
    /// The handler of connection `id`.
    pub fn new(id: u64, shared: Arc<Shared>) -> Self {
        Self {
            id,
            shared,
            kill: Arc::new(Notify::new()),
            channel: None,
            pty: None,
            lang: None,
            running: None,
            owner: None,
            writer: None,
            sftp: None,
        }
    }

    /// Start the read-only SFTP subsystem on `channel`: the key's own export directory.
    fn start_sftp(
        &mut self,
        channel: ChannelId,
        session: &mut Session,
    ) -> Result<(), russh::Error> {
        let Some(dir) = self
            .shared
            .explorer
            .storage
            .save_dir()
            .map(|d| d.to_path_buf())
        else {
            log(format_args!(
                "#{} refused: sftp (the server was started without --allow-save)",
                self.id
            ));
            session.channel_success(channel)?;
            return self.end_with(
                channel,
                "nothing to fetch: this server was started without --allow-save",
                session,
            );
        };
        // Both are set before a channel request can arrive (authentication, channel open).
        let (Some(owner), Some(writer)) = (self.owner.clone(), self.writer.take()) else {
            return session.channel_failure(channel);
        };
        log(format_args!(
            "#{} sftp started (read-only): {owner}",
            self.id
        ));
        // An sftp subsystem is this connection's session: no session-start grace applies.
        self.shared.admission.session(self.id);
        session.channel_success(channel)?;
        self.sftp = Some(sftp::start(
            self.id,
            dir.join(owner),
            writer,
            session.handle(),
            channel,
            self.shared.idle_timeout,
            self.kill.clone(),
        ));
        Ok(())
    }

    fn ours(&self, channel: ChannelId) -> bool {
        self.channel == Some(channel)
    }

    /// Refuse a command or subsystem with a one-line reason on the client's stderr and exit
    /// status 1. OpenSSH quits on a failed channel request without showing the channel's
    /// stderr, so the request is acknowledged, nothing runs, and the channel is ended with
    /// the reason (as git hosts answer a shell request).
    fn refuse(
        &self,
        channel: ChannelId,
        what: &str,
        session: &mut Session,
    ) -> Result<(), russh::Error> {
        log(format_args!("#{} refused: {what}", self.id));
        if !self.ours(channel) || self.running.is_some() {
            return session.channel_failure(channel);
        }
        session.channel_success(channel)?;
        self.end_with(
            channel,
            &format!("{what} refused (this server only runs the explorer)"),
            session,
        )
    }

    /// End the channel at once with a message (no explorer was started).
    fn end_with(
        &self,
        channel: ChannelId,
        line: &str,
        session: &mut Session,
    ) -> Result<(), russh::Error> {
        session.extended_data(
            channel,
            1,
            format!("sleigh-roll serve: {line}\r\n").into_bytes(),
        )?;
        session.exit_status_request(channel, 1)?;
        session.eof(channel)?;
        session.close(channel)
    }

    /// Start the explorer on `channel` with the pty's size and TERM.
    fn start(&mut self, channel: ChannelId, pty: PtyInfo, handle: Handle) -> bool {
        let (tx, rx) = mpsc::channel::<Event>();
        let note = Arc::new(Mutex::new(None));
        let live = Live {
            tx: tx.clone(),
            note: note.clone(),
        };
        if !self.shared.claim(self.id, live) {
            return false;
        }
        self.shared.admission.session(self.id);
        let (queue, out_rx) = OutQueue::new(self.shared.queue_limit);
        let frames = queue.frames();
        tokio::spawn(send_output(handle, channel, out_rx, queue.clone()));
        let last_input = Arc::new(AtomicU64::new(0));
        let epoch = Instant::now();
        tokio::spawn(idle_watchdog(
            tx.clone(),
            epoch,
            last_input.clone(),
            self.shared.idle_timeout,
            note.clone(),
        ));
        let mut explorer = self.shared.explorer.clone();
        if let Some(owner) = &self.owner {
            explorer.storage = explorer.storage.owned_by(owner);
        }
        explorer.opts = remote_options(
            &remote_env(&pty.term, self.lang.as_deref()),
            &self.shared.display,
        );
        let mut remote = Remote {
            out: ChannelWriter::new(queue.clone()),
            size: pty.size,
        };
        let (id, shared, kill) = (self.id, self.shared.clone(), self.kill.clone());
        if let Some((c, r)) = pty.asked {
            let _ = tx.send(Event::Notice(cap_note(c, r)));
        }
        let input = tx.clone();
        let queue2 = queue.clone();
        let spawned = std::thread::Builder::new()
            .name(format!("serve-session-{id}"))
            .spawn(move || {
                let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                    run_session(&mut remote, input, rx, explorer)
                }));
                shared.release(id);
                log(format_args!("#{id} explorer ended"));
                if queue.overflowed() {
                    log(format_args!(
                        "#{id} dropped: the client stopped reading (more than {} bytes queued)",
                        shared.queue_limit
                    ));
                    kill.notify_one();
                    return;
                }
                let (code, error) = match result {
                    Ok(Ok(())) => (0, None),
                    Ok(Err(e)) => (1, Some(format!("{e:#}"))),
                    Err(_) => (1, Some("internal error (see the server's log)".to_string())),
                };
                let mut w = remote.out.clone();
                let note = note.lock().expect("note").take().or(error);
                if let Some(n) = note {
                    use std::io::Write;
                    let _ = write!(w, "sleigh-roll serve: {n}\r\n").and_then(|()| w.flush());
                }
                queue.exit(code);
            });
        if spawned.is_err() {
            self.shared.release(self.id);
            return false;
        }
        self.running = Some(Running {
            tx,
            parser: InputParser::default(),
            epoch,
            last_input,
            frames,
            queue: queue2,
            handed: 0,
            capped: pty.asked.is_some(),
        });
        true
    }
}

impl Drop for Conn {
    fn drop(&mut self) {
        if let Some(r) = &self.running {
            let _ = r.tx.send(Event::Hangup);
        }
    }
}

/// The server's display flags (`--marker`, `--color` / `--no-color`, `--no-mouse`).
#[derive(Debug, Clone, Copy, Default)]
pub struct RemoteDisplay {
    /// The marker given, else chosen per session.
    pub marker: Option<Marker>,
    /// The colour choice.
    pub color: ColorChoice,
    /// Capture the mouse.
    pub mouse: bool,
}

/// The environment of a client's terminal, as far as SSH tells it: TERM from the pty request,
/// the locale if the client sent one (OpenSSH's `SendEnv LANG LC_*`; none sent is taken as
/// UTF-8, what nearly every terminal is), a colour depth from TERM.
pub fn remote_env(term: &str, lang: Option<&str>) -> Env {
    let t = term.to_ascii_lowercase();
    let detected = if matches!(
        t.as_str(),
        "" | "dumb" | "vt52" | "vt100" | "vt102" | "vt220"
    ) {
        None
    } else if t.contains("direct") || t.contains("truecolor") || t.contains("24bit") {
        Some(ColorDepth::TrueColor)
    } else if t.contains("256") {
        Some(ColorDepth::Ansi256)
    } else {
        Some(ColorDepth::Ansi16)
    };
    Env {
        vars: vec![
            ("TERM".into(), term.to_string()),
            ("LANG".into(), lang.unwrap_or("C.UTF-8").to_string()),
        ],
        detected,
        tty: true,
    }
}

/// The explorer's display options for a client: the server's flags first, else from the
/// client's [`remote_env`]; ASCII on terminals without Unicode line drawing (`vt100`, `linux`).
pub fn remote_options(env: &Env, d: &RemoteDisplay) -> TuiOptions {
    let term = env.var("TERM").unwrap_or("").to_ascii_lowercase();
    let ascii_term = matches!(
        term.as_str(),
        "vt52" | "vt100" | "vt102" | "vt220" | "ansi" | "linux" | "cons25"
    );
    TuiOptions {
        marker: d.marker.unwrap_or(if ascii_term {
            Marker::Ascii
        } else {
            env.marker(None)
        }),
        color: env.color_depth(d.color),
        mouse: d.mouse,
    }
}

/// The frontend of a served session: frames go to the channel, the size is the pty's.
struct Remote {
    out: ChannelWriter,
    size: (u16, u16),
}

impl Frontend for Remote {
    type Writer = ChannelWriter;
    fn writer(&mut self) -> io::Result<ChannelWriter> {
        Ok(self.out.clone())
    }
    fn size(&self) -> io::Result<(u16, u16)> {
        Ok(self.size)
    }
    /// A served session shares the cores with the others: its frame after a key press does
    /// not wait for the point jobs ([`SERVED_COALESCE`]), so one session's cursor never waits
    /// for the whole machine's load; the readout and trajectory are drawn when they arrive.
    fn coalesce(&self) -> Duration {
        SERVED_COALESCE
    }
}

/// How long a served session's frame after an input waits for the readout and trajectory at
/// the new cursor: not at all. Measured with `cargo bench --features bench --bench serve` and one session in
/// sleigh mode (~12 ms of point jobs per move), key press -> new cursor on the client went
/// from p50 11 ms with an 8 ms wait (and more with the local explorer's 120 ms) to 3 ms.
pub const SERVED_COALESCE: Duration = Duration::from_millis(0);

/// Hand a session's queued output to its channel, in order, waiting for the client's window;
/// then the exit status, EOF and close.
async fn send_output(
    handle: Handle,
    channel: ChannelId,
    mut rx: UnboundedReceiver<Out>,
    queue: Arc<OutQueue>,
) {
    while let Some(out) = rx.recv().await {
        match out {
            Out::Data(bytes) => {
                let n = bytes.len();
                let sent = handle.data(channel, bytes).await;
                queue.sent(n);
                if sent.is_err() {
                    return;
                }
            }
            Out::Exit(code) => {
                let _ = handle.exit_status_request(channel, code).await;
                let _ = handle.eof(channel).await;
                let _ = handle.close(channel).await;
                return;
            }
        }
    }
}

/// Close the session after `idle` without input (`last_input`: ms since `epoch`).
async fn idle_watchdog(
    tx: Sender<Event>,
    epoch: Instant,
    last_input: Arc<AtomicU64>,
    idle: Duration,
    note: Arc<Mutex<Option<String>>>,
) {
    loop {
        let last = epoch + Duration::from_millis(last_input.load(Ordering::Relaxed));
        let deadline = last + idle;
        if Instant::now() >= deadline {
            *note.lock().expect("note") = Some(format!(
                "session closed after {} s without input",
                idle.as_secs()
            ));
            let _ = tx.send(Event::Hangup);
            return;
        }
        tokio::time::sleep_until(deadline.into()).await;
    }
}

impl russh::server::Handler for Conn {
    type Error = russh::Error;

    async fn auth_publickey_offered(
        &mut self,
        user: &str,
        offer: PublicKeyOffer<'_>,
    ) -> Result<Auth, Self::Error> {
        if self.shared.access.allows(offer.public_key) {
            Ok(Auth::Accept)
        } else {
            log(format_args!(
                "#{} auth refused: user {}, key {} is not authorized",
                self.id,
                quoted(user),
                fingerprint(offer.public_key)
            ));
            Ok(Auth::reject())
        }
    }

    async fn auth_publickey(
        &mut self,
        user: &str,
        key: VerifiedPublicKey<'_>,
    ) -> Result<Auth, Self::Error> {
        let fp = fingerprint(key.public_key);
        if !self.shared.access.allows(key.public_key) {
            log(format_args!(
                "#{} auth refused: user {}, key {fp}",
                self.id,
                quoted(user)
            ));
            return Ok(Auth::reject());
        }
        if !self.shared.admission.authenticated(self.id) {
            log(format_args!(
                "#{} auth refused: user {}, key {fp}: {} logged-in connections are already \
                 waiting without an explorer",
                self.id,
                quoted(user),
                super::limits::MAX_IDLE_AUTHENTICATED
            ));
            return Ok(Auth::reject());
        }
        log(format_args!(
            "#{} auth ok: user {}, key {fp}",
            self.id,
            quoted(user)
        ));
        self.owner = Some(self.shared.access.owner_dir(key.public_key));
        Ok(Auth::Accept)
    }

    async fn channel_open_session(
        &mut self,
        channel: Channel<Msg>,
        reply: ChannelOpenHandle,
        _session: &mut Session,
    ) -> Result<(), Self::Error> {
        if self.channel.is_some() {
            log(format_args!(
                "#{} refused: a second session channel",
                self.id
            ));
            reply
                .reject(ChannelOpenFailure::AdministrativelyProhibited)
                .await;
        } else {
            self.channel = Some(channel.id());
            // Only the writer is kept: the client's data arrives through `data`, and with
            // no reader russh never waits for one.
            self.writer = Some(channel.split().1);
            reply.accept().await;
        }
        Ok(())
    }

    async fn channel_open_direct_tcpip(
        &mut self,
        _channel: Channel<Msg>,
        host: &str,
        port: u32,
        _originator_address: &str,
        _originator_port: u32,
        reply: ChannelOpenHandle,
        _session: &mut Session,
    ) -> Result<(), Self::Error> {
        log(format_args!(
            "#{} refused: port forwarding to {}:{port}",
            self.id,
            quoted(host)
        ));
        reply
            .reject(ChannelOpenFailure::AdministrativelyProhibited)
            .await;
        Ok(())
    }

    async fn pty_request(
        &mut self,
        channel: ChannelId,
        term: &str,
        col_width: u32,
        row_height: u32,
        _pix_width: u32,
        _pix_height: u32,
        _modes: &[(Pty, u32)],
        session: &mut Session,
    ) -> Result<(), Self::Error> {
        if !self.ours(channel) || self.running.is_some() {
            return session.channel_failure(channel);
        }
        let (size, over) = terminal_size(col_width, row_height);
        self.pty = Some(PtyInfo {
            term: capped(term),
            size,
            asked: over.then_some((col_width, row_height)),
        });
        session.channel_success(channel)
    }

    async fn env_request(
        &mut self,
        channel: ChannelId,
        name: &str,
        value: &str,
        session: &mut Session,
    ) -> Result<(), Self::Error> {
        // Only the locale is used (to choose ASCII plots); nothing reaches an environment.
        if self.ours(channel) && matches!(name, "LANG" | "LC_ALL" | "LC_CTYPE") {
            if name != "LANG" || self.lang.is_none() {
                self.lang = Some(capped(value));
            }
            return session.channel_success(channel);
        }
        session.channel_failure(channel)
    }

    async fn shell_request(
        &mut self,
        channel: ChannelId,
        session: &mut Session,
    ) -> Result<(), Self::Error> {
        if !self.ours(channel) || self.running.is_some() || self.sftp.is_some() {
            return session.channel_failure(channel);
        }
        session.channel_success(channel)?;
        let Some(pty) = self.pty.clone() else {
            log(format_args!(
                "#{} refused: no terminal (pty) requested",
                self.id
            ));
            return self.end_with(
                channel,
                "the explorer needs a terminal: connect with ssh -t",
                session,
            );
        };
        if let Some(why) = remote_env(&pty.term, None).refusal() {
            log(format_args!(
                "#{} refused: TERM={}",
                self.id,
                quoted(&pty.term)
            ));
            return self.end_with(channel, &why, session);
        }
        if !self.start(channel, pty.clone(), session.handle()) {
            log(format_args!(
                "#{} refused: {} sessions running (--max-sessions)",
                self.id, self.shared.max_sessions
            ));
            return self.end_with(
                channel,
                &format!(
                    "the server is full ({} sessions); try again later",
                    self.shared.max_sessions
                ),
                session,
            );
        }
        let asked = match pty.asked {
            Some((c, r)) => format!(" (asked for {c}x{r}: capped)"),
            None => String::new(),
        };
        log(format_args!(
            "#{} explorer started: {}x{}{asked}, TERM={}",
            self.id,
            pty.size.0,
            pty.size.1,
            quoted(&pty.term)
        ));
        Ok(())
    }

    async fn exec_request(
        &mut self,
        channel: ChannelId,
        _data: &[u8],
        session: &mut Session,
    ) -> Result<(), Self::Error> {
        self.refuse(channel, "running a command", session)
    }

    async fn subsystem_request(
        &mut self,
        channel: ChannelId,
        name: &str,
        session: &mut Session,
    ) -> Result<(), Self::Error> {
        if name == "sftp" && self.ours(channel) && self.running.is_none() && self.sftp.is_none() {
            return self.start_sftp(channel, session);
        }
        self.refuse(channel, &format!("subsystem {}", quoted(name)), session)
    }

    async fn x11_request(
        &mut self,
        channel: ChannelId,
        _single_connection: bool,
        _x11_auth_protocol: &str,
        _x11_auth_cookie: &str,
        _x11_screen_number: u32,
        session: &mut Session,
    ) -> Result<(), Self::Error> {
        log(format_args!("#{} refused: X11 forwarding", self.id));
        session.channel_failure(channel)
    }

    async fn agent_request(
        &mut self,
        _channel: ChannelId,
        _session: &mut Session,
    ) -> Result<bool, Self::Error> {
        log(format_args!("#{} refused: agent forwarding", self.id));
        Ok(false)
    }

    async fn tcpip_forward(
        &mut self,
        address: &str,
        port: &mut u32,
        _session: &mut Session,
    ) -> Result<bool, Self::Error> {
        log(format_args!(
            "#{} refused: remote port forwarding of {}:{port}",
            self.id,
            quoted(address)
        ));
        Ok(false)
    }

    async fn streamlocal_forward(
        &mut self,
        path: &str,
        _session: &mut Session,
    ) -> Result<bool, Self::Error> {
        log(format_args!(
            "#{} refused: socket forwarding of {}",
            self.id,
            quoted(path)
        ));
        Ok(false)
    }

    async fn data(
        &mut self,
        channel: ChannelId,
        data: &[u8],
        _session: &mut Session,
    ) -> Result<(), Self::Error> {
        if !self.ours(channel) {
            return Ok(());
        }
        if let Some(s) = &self.sftp {
            if !s.feed(data) {
                log(format_args!(
                    "#{} dropped: more than {} bytes of sftp requests unanswered",
                    self.id,
                    sftp::INPUT_LIMIT
                ));
                self.kill.notify_one();
            }
            return Ok(());
        }
        if let Some(r) = &mut self.running {
            let now = r.epoch.elapsed().as_millis() as u64;
            r.last_input.store(now, Ordering::Relaxed);
            for ev in r.parser.feed(data) {
                if !r.hand(ev).await {
                    break;
                }
            }
        }
        Ok(())
    }

    async fn window_change_request(
        &mut self,
        channel: ChannelId,
        col_width: u32,
        row_height: u32,
        _pix_width: u32,
        _pix_height: u32,
        _session: &mut Session,
    ) -> Result<(), Self::Error> {
        if self.ours(channel)
            && let Some(r) = &mut self.running
        {
            let ((w, h), over) = terminal_size(col_width, row_height);
            if r.hand(Event::Resize(w, h)).await && over && !r.capped {
                r.hand(Event::Notice(cap_note(col_width, row_height))).await;
            }
            r.capped = over;
        }
        Ok(())
    }

    async fn channel_eof(
        &mut self,
        channel: ChannelId,
        _session: &mut Session,
    ) -> Result<(), Self::Error> {
        if self.ours(channel) {
            // The subsystem reads to the end of its input, then closes the channel.
            self.sftp = None;
        }
        if self.ours(channel)
            && let Some(r) = &self.running
        {
            let _ = r.tx.send(Event::Hangup);
        }
        Ok(())
    }

    async fn channel_close(
        &mut self,
        channel: ChannelId,
        _session: &mut Session,
    ) -> Result<(), Self::Error> {
        self.channel_eof(channel, _session).await
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn term_and_locale_choose_the_marker_and_colour() {
        let d = RemoteDisplay {
            mouse: true,
            ..Default::default()
        };
        let o = remote_options(&remote_env("xterm-256color", Some("en_US.UTF-8")), &d);
        assert_eq!((o.marker, o.color), (Marker::Braille, ColorDepth::Ansi256));
        let o = remote_options(&remote_env("xterm", None), &d);
        assert_eq!((o.marker, o.color), (Marker::Braille, ColorDepth::Ansi16));
        let o = remote_options(&remote_env("vt100", None), &d);
        assert_eq!((o.marker, o.color), (Marker::Ascii, ColorDepth::None));
        let o = remote_options(&remote_env("xterm-direct", Some("C")), &d);
        assert_eq!((o.marker, o.color), (Marker::Ascii, ColorDepth::TrueColor));
        let never = RemoteDisplay {
            marker: Some(Marker::HalfBlock),
            color: ColorChoice::Never,
            mouse: false,
        };
        let o = remote_options(&remote_env("xterm-256color", None), &never);
        assert_eq!(
            (o.marker, o.color, o.mouse),
            (Marker::HalfBlock, ColorDepth::None, false)
        );
        assert!(remote_env("dumb", None).refusal().is_some());
        assert!(remote_env("xterm", None).refusal().is_none());
    }
}
