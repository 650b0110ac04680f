//! `sleigh-roll serve`: the explorer as an SSH service (russh). Each connection that
//! authenticates with a public key from `authorized_keys` and asks for a terminal gets its own
//! explorer (state, cursor, edits), sized to the client's pty and redrawn on its window
//! changes; shells, commands, subsystems and forwarding are refused. The sessions share the
//! process's compute pool (rayon) and each keeps the explorer's one-job-per-kind workers.
//!
//! - [`limits`]: every cap on what a client controls (sizes, queues, connections, work).
//! - [`admission`]: connections before their explorer (login grace, counts, eviction).
//! - [`budget`]: a served session's grid and trajectory budget.
//! - [`keys`]: host key (generated once, mode 0600) and authorized keys.
//! - [`exports`]: each key's own export directory under `--allow-save DIR`.
//! - [`sftp`]: the read-only SFTP subsystem serving that directory to its key.
//! - [`session`]: one connection's handler and its explorer thread.
//! - [`input`]: the client's bytes as explorer events (terminput).
//! - [`output`]: the bounded per-session output queue.
//! - [`priority`]: computations at a lower CPU priority than input and frames.

pub mod admission;
pub mod budget;
pub mod exports;
pub mod input;
pub mod keys;
pub mod limits;
pub mod log;
pub mod output;
pub mod priority;
pub mod session;
pub mod sftp;

use crate::app::tui::WorkerOptions;
use crate::app::tui::terminal::Explorer;
use anyhow::{Context, Result};
use russh::MethodKind;
use session::{Conn, Shared, log};
use std::net::SocketAddr;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Duration;
use tokio::net::{TcpListener, TcpStream};
use tokio::task::JoinSet;

/// Unsent output allowed per session before it is dropped (a client that stopped reading).
pub const QUEUE_LIMIT: usize = limits::OUTPUT_QUEUE_BYTES;

/// Coalescing of a served session's trajectory jobs while its cursor moves: a sleigh-mode
/// trajectory (the full nonlinear sleigh over the scenario's periods) costs ~7 ms of CPU, so
/// 16 sessions moving 10 times a second would want more than the 2 cores the service is sized
/// for. Within a burst of moves less than this apart, only the resting cursor's trajectory is
/// computed; the first move after a rest and the readout (~0.01 ms) are not delayed.
pub const TRAJECTORY_QUIET: Duration = Duration::from_millis(150);

/// The served sessions' workers: trajectories coalesced ([`TRAJECTORY_QUIET`]), and every
/// computing thread at background priority ([`priority::lower_this_thread`]).
pub const SESSION_WORKERS: WorkerOptions = WorkerOptions {
    trajectory_quiet: TRAJECTORY_QUIET,
    thread_start: Some(priority::lower_this_thread),
};

/// How long shutdown waits for the sessions to close before exiting anyway.
const SHUTDOWN_GRACE: Duration = Duration::from_secs(3);

/// What `serve` was asked for.
#[derive(Clone)]
pub struct ServeOptions {
    /// Address to listen on.
    pub listen: SocketAddr,
    /// The authorized_keys file (None: `~/.ssh/authorized_keys`); ignored with `open`.
    pub authorized_keys: Option<PathBuf>,
    /// Accept any key.
    pub open: bool,
    /// Host key file (None: [`keys::default_host_key_path`]).
    pub host_key: Option<PathBuf>,
    /// At most this many explorers at once.
    pub max_sessions: usize,
    /// Close a session after this long without input.
    pub idle_timeout: Duration,
    /// The display flags; each session completes them from its client's TERM and locale.
    pub display: session::RemoteDisplay,
    /// What each session explores (its storage: the read-only preset directory and saves).
    pub explorer: Explorer,
}

/// Run the server until SIGTERM, SIGINT, SIGHUP or SIGQUIT; then close every session and
/// return.
pub fn run(opts: ServeOptions) -> Result<()> {
    match admission::raise_nofile_limit() {
        Ok((soft, hard)) => log(format_args!("descriptor limit {soft} (hard limit {hard})")),
        Err(e) => log(format_args!("descriptor limit unknown: {e}")),
    }
    let host_key_path = match &opts.host_key {
        Some(p) => p.clone(),
        None => keys::default_host_key_path()?,
    };
    let (host_key, created) = keys::load_or_create_host_key(&host_key_path)?;
    if created {
        log(format_args!(
            "generated a new host key {}",
            host_key_path.display()
        ));
    }
    let access = if opts.open {
        log(
            "WARNING: --open accepts ANY public key: anyone who can reach this address gets an explorer",
        );
        keys::Access::Open
    } else {
        let path = match &opts.authorized_keys {
            Some(p) => p.clone(),
            None => keys::default_authorized_keys_path()?,
        };
        let keys = keys::read_authorized_keys(&path)?;
        log(format_args!(
            "{} authorized key(s) from {}",
            keys.len(),
            path.display()
        ));
        keys::Access::Keys(keys)
    };
    let fingerprint = keys::fingerprint(host_key.public_key());
    let config = Arc::new(russh::server::Config {
        methods: russh::MethodSet::from(&[MethodKind::PublicKey][..]),
        keys: vec![host_key],
        auth_rejection_time: Duration::from_millis(300),
        auth_rejection_time_initial: Some(Duration::ZERO),
        // The explorer's own idle timeout closes sessions politely, and connections without
        // an explorer have their grace times (`admission`); this one is a backstop.
        inactivity_timeout: Some(opts.idle_timeout + Duration::from_secs(60)),
        window_size: limits::CHANNEL_WINDOW_BYTES,
        nodelay: true,
        ..Default::default()
    });
    // Chart sweeps (rayon) and point jobs (the explorers' workers) yield to input and frames.
    let _ = rayon::ThreadPoolBuilder::new()
        .start_handler(|_| priority::lower_this_thread())
        .build_global();
    let [nd, ne] = opts.explorer.scenario.chart.grid;
    if let Some(why) = budget::chart_refusal(nd, ne) {
        log(format_args!(
            "WARNING: the sessions' starting chart is {why}: it will not be drawn"
        ));
    }
    let mut explorer = opts.explorer.clone();
    explorer.workers = SESSION_WORKERS;
    explorer.engine = Arc::new(budget::Budgeted::new(explorer.engine.clone()));
    let shared = Arc::new(Shared::new(
        access,
        explorer,
        opts.display,
        opts.max_sessions,
        opts.idle_timeout,
        QUEUE_LIMIT,
    ));
    let rt = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
        .context("starting the async runtime")?;
    rt.block_on(async move {
        let listener = TcpListener::bind(opts.listen)
            .await
            .with_context(|| format!("listening on {}", opts.listen))?;
        let addr = listener.local_addr()?;
        log(format_args!(
            "listening on {addr}, host key {fingerprint} ({}); connect with: ssh -p {} {}",
            host_key_path.display(),
            addr.port(),
            addr.ip()
        ));
        accept_loop(listener, config, shared).await
    })?;
    rt.shutdown_timeout(Duration::from_millis(200));
    Ok(())
}

async fn accept_loop(
    listener: TcpListener,
    config: Arc<russh::server::Config>,
    shared: Arc<Shared>,
) -> Result<()> {
    use tokio::signal::unix::{SignalKind, signal};
    let mut term = signal(SignalKind::terminate())?;
    let mut int = signal(SignalKind::interrupt())?;
    let mut hup = signal(SignalKind::hangup())?;
    let mut quit = signal(SignalKind::quit())?;
    let mut conns = JoinSet::new();
    let mut next_id = 0u64;
    let accept_errors = admission::RateLog::new(limits::ACCEPT_ERROR_LOG_INTERVAL);
    let why = loop {
        tokio::select! {
            accepted = listener.accept() => match accepted {
                Ok((socket, peer)) => {
                    next_id += 1;
                    conns.spawn(connection(next_id, socket, peer, config.clone(), shared.clone()));
                }
                Err(e) => {
                    // Out of file descriptors and the like: wait a little, keep serving; one
                    // line per interval.
                    if let Some(n) = accept_errors.hit() {
                        log(format_args!(
                            "accept failed: {e} ({n} time(s) since the last such line; at most \
                             one line per {} s)",
                            limits::ACCEPT_ERROR_LOG_INTERVAL.as_secs()
                        ));
                    }
                    tokio::time::sleep(limits::ACCEPT_ERROR_BACKOFF).await;
                }
            },
            Some(_) = conns.join_next(), if !conns.is_empty() => {}
            _ = term.recv() => break "SIGTERM",
            _ = int.recv() => break "SIGINT",
            _ = hup.recv() => break "SIGHUP",
            _ = quit.recv() => break "SIGQUIT",
        }
    };
    drop(listener);
    let n = shared.hangup_all("the server is shutting down");
    log(format_args!("{why}: closing {n} session(s)"));
    let all_closed = tokio::time::timeout(SHUTDOWN_GRACE, async {
        while conns.join_next().await.is_some() {}
    })
    .await;
    if all_closed.is_err() {
        log(format_args!(
            "{} connection(s) still open after {} s: closing them",
            conns.len(),
            SHUTDOWN_GRACE.as_secs()
        ));
        conns.abort_all();
    }
    Ok(())
}

/// One connection, from accept to disconnect (logged).
async fn connection(
    id: u64,
    socket: TcpStream,
    peer: SocketAddr,
    config: Arc<russh::server::Config>,
    shared: Arc<Shared>,
) {
    log(format_args!("#{id} connection from {peer}"));
    let _ = socket.set_nodelay(true);
    let handler = Conn::new(id, shared.clone());
    let kill = handler.kill.clone();
    if shared.admission.admit(id, peer.ip(), kill.clone()).evicted
        && let Some(n) = EVICTIONS.hit()
    {
        log(format_args!(
            "too many connections not logged in (at most {} in all, {} per address): closed \
             the oldest ({n} time(s) since the last such line)",
            limits::MAX_UNAUTHENTICATED,
            limits::MAX_UNAUTHENTICATED_PER_ADDRESS
        ));
    }
    let run = async move {
        let (_handle, session) = russh::server::start_stream(config, socket, handler).await?;
        session.await?;
        Ok::<(), anyhow::Error>(())
    };
    let outcome = tokio::select! {
        r = run => match r {
            Ok(()) => "closed".to_string(),
            Err(e) => format!("closed: {e}"),
        },
        () = kill.notified() => "dropped".to_string(),
        why = shared.admission.overstayed(id) => format!("closed: {why}"),
    };
    shared.admission.release(id);
    log(format_args!("#{id} disconnected ({outcome})"));
}

/// Evictions of connections not logged in, logged at most once per interval.
static EVICTIONS: admission::RateLog = admission::RateLog::new(limits::ACCEPT_ERROR_LOG_INTERVAL);
