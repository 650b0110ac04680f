//! Running the commands of [`super::update`] in the background: worker threads with one slot
//! per job kind (a new job replaces a pending one and cancels a running chart sweep: newest
//! wins, holding an arrow never queues work; with [`WorkerOptions::trajectory_quiet`], as in
//! served sessions, a moving cursor's trajectories are coalesced into the resting cursor's).
//! What a job does is [`super::jobs`]; file commands go through the session's [`Storage`].

use super::engine::Engine;
use super::jobs::{execute, failure_event};
use super::update::{Command, Event};
use crate::app::storage::Storage;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::Sender;
use std::sync::{Arc, Condvar, Mutex};
use std::time::{Duration, Instant};

/// Quiet period before a transition-curves job starts: a newer job arriving meanwhile replaces
/// it unstarted (holding a nudge key never starts the ~0.1-0.5 s curves computation).
pub const CURVES_QUIET: Duration = Duration::from_millis(100);

/// How a [`Runtime`]'s worker threads run. The default is the local explorer's: every point
/// job starts as soon as its worker is free.
#[derive(Debug, Clone, Copy, Default)]
pub struct WorkerOptions {
    /// Coalescing of the trajectory jobs of a moving cursor (zero: none). A trajectory job
    /// that follows the previous one within this period (a burst: a held or quickly repeated
    /// arrow key) waits until no newer job has arrived for the period, and a newer one
    /// replaces it unstarted; the first job after a rest starts at once. The readout is not
    /// delayed. When the cursor rests, its own trajectory is computed last (newest wins), so
    /// what is finally shown is the resting cursor's.
    pub trajectory_quiet: Duration,
    /// Called on each worker thread before its first job (`serve`: a lower CPU priority).
    pub thread_start: Option<fn()>,
}

/// When the jobs of a slot wait before they start.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Quiet {
    /// Start at once.
    None,
    /// Always wait until no newer job has arrived for the period (trailing edge).
    Always(Duration),
    /// Start at once after a rest; within a burst (the previous job arrived less than the
    /// period before) wait as [`Quiet::Always`] (leading and trailing edge).
    InBursts(Duration),
}

/// A submitted job and when it arrived; `wait` says whether it waits for a quiet period.
struct Pending {
    cmd: Command,
    at: Instant,
    wait: bool,
}

/// One job slot: at most one pending job (a new one replaces it), the cancel flag of the
/// running one, and an optional quiet period (debounce) before a job starts.
struct JobSlot {
    pending: Mutex<Option<Pending>>,
    /// When the previous job arrived (for [`Quiet::InBursts`]).
    last_submit: Mutex<Option<Instant>>,
    cv: Condvar,
    running_cancel: Mutex<Arc<AtomicBool>>,
    shutdown: AtomicBool,
    quiet: Quiet,
}

impl JobSlot {
    fn new(quiet: Quiet) -> Self {
        Self {
            pending: Mutex::new(None),
            last_submit: Mutex::new(None),
            cv: Condvar::new(),
            running_cancel: Mutex::new(Arc::new(AtomicBool::new(false))),
            shutdown: AtomicBool::new(false),
            quiet,
        }
    }

    fn submit(&self, cmd: Command) {
        let at = Instant::now();
        let previous = self.last_submit.lock().expect("slot").replace(at);
        let wait = match self.quiet {
            Quiet::None => false,
            Quiet::Always(_) => true,
            Quiet::InBursts(q) => previous.is_some_and(|t| at.duration_since(t) < q),
        };
        self.running_cancel
            .lock()
            .expect("slot")
            .store(true, Ordering::Relaxed);
        *self.pending.lock().expect("slot") = Some(Pending { cmd, at, wait });
        self.cv.notify_one();
    }

    fn take(&self) -> Option<(Command, Arc<AtomicBool>)> {
        let quiet = match self.quiet {
            Quiet::None => Duration::ZERO,
            Quiet::Always(q) | Quiet::InBursts(q) => q,
        };
        let mut p = self.pending.lock().expect("slot");
        loop {
            if self.shutdown.load(Ordering::Relaxed) {
                return None;
            }
            if let Some(mut job) = p.take() {
                // Debounce: wait until no newer job arrives for `quiet`; newer ones replace
                // this one before it starts (skipped, never computed). A newer job of a
                // burst keeps waiting even if this one would not have.
                while job.wait {
                    let left = quiet.saturating_sub(job.at.elapsed());
                    if left.is_zero() {
                        break;
                    }
                    p = self.cv.wait_timeout(p, left).expect("slot").0;
                    if self.shutdown.load(Ordering::Relaxed) {
                        return None;
                    }
                    if let Some(newer) = p.take() {
                        job = Pending {
                            wait: true,
                            ..newer
                        };
                    }
                }
                let flag = Arc::new(AtomicBool::new(false));
                *self.running_cancel.lock().expect("slot") = flag.clone();
                return Some((job.cmd, flag));
            }
            p = self.cv.wait(p).expect("slot");
        }
    }

    fn stop(&self) {
        self.shutdown.store(true, Ordering::Relaxed);
        self.running_cancel
            .lock()
            .expect("slot")
            .store(true, Ordering::Relaxed);
        self.cv.notify_all();
    }
}

/// The status message's timer: one thread per runtime, holding the newest message's id and
/// deadline (only the message on screen can expire; an older id would be ignored), so a
/// burst of messages costs no thread each.
struct Expiry {
    next: Mutex<(Option<(u64, Instant)>, bool)>,
    cv: Condvar,
}

impl Expiry {
    fn start(tx: Sender<Event>) -> Arc<Self> {
        let e = Arc::new(Self {
            next: Mutex::new((None, false)),
            cv: Condvar::new(),
        });
        let timer = e.clone();
        std::thread::spawn(move || {
            let mut g = timer.next.lock().expect("expiry");
            loop {
                if g.1 {
                    return;
                }
                match g.0 {
                    None => g = timer.cv.wait(g).expect("expiry"),
                    Some((id, at)) => {
                        let left = at.saturating_duration_since(Instant::now());
                        if left.is_zero() {
                            g.0 = None;
                            if tx.send(Event::MessageExpired(id)).is_err() {
                                return;
                            }
                        } else {
                            g = timer.cv.wait_timeout(g, left).expect("expiry").0;
                        }
                    }
                }
            }
        });
        e
    }

    fn set(&self, id: u64) {
        let at = Instant::now() + Duration::from_secs(super::state::MESSAGE_SECONDS);
        self.next.lock().expect("expiry").0 = Some((id, at));
        self.cv.notify_one();
    }

    fn stop(&self) {
        self.next.lock().expect("expiry").1 = true;
        self.cv.notify_one();
    }
}

/// Background workers: one thread per job kind (chart, curves, readout, trajectory), and the
/// status message's timer.
pub struct Runtime {
    slots: [Arc<JobSlot>; 4],
    tx: Sender<Event>,
    storage: Storage,
    expiry: Arc<Expiry>,
}

impl Runtime {
    /// Start the worker threads; results go to `tx`; presets and saves are local.
    pub fn new(engine: Arc<dyn Engine>, tx: Sender<Event>) -> Self {
        Self::with_storage(engine, tx, Storage::Local)
    }

    /// Start the worker threads with a file policy for the preset and save commands.
    pub fn with_storage(engine: Arc<dyn Engine>, tx: Sender<Event>, storage: Storage) -> Self {
        Self::with_options(engine, tx, storage, WorkerOptions::default())
    }

    /// Start the worker threads with a file policy and [`WorkerOptions`].
    pub fn with_options(
        engine: Arc<dyn Engine>,
        tx: Sender<Event>,
        storage: Storage,
        options: WorkerOptions,
    ) -> Self {
        let slots: [Arc<JobSlot>; 4] = std::array::from_fn(|k| {
            Arc::new(JobSlot::new(match k {
                1 => Quiet::Always(CURVES_QUIET),
                3 if !options.trajectory_quiet.is_zero() => {
                    Quiet::InBursts(options.trajectory_quiet)
                }
                _ => Quiet::None,
            }))
        });
        for slot in &slots {
            let slot = slot.clone();
            let engine = engine.clone();
            let tx = tx.clone();
            std::thread::spawn(move || {
                if let Some(f) = options.thread_start {
                    f();
                }
                let tx = Mutex::new(tx);
                while let Some((cmd, cancel)) = slot.take() {
                    let emit = |e: Event| {
                        let _ = tx.lock().expect("sender").send(e);
                    };
                    // A panicking computation must not kill the worker (its slot would hang):
                    // report it as a failed job of the same generation.
                    let failed = failure_event(&cmd);
                    let run = std::panic::AssertUnwindSafe(|| {
                        execute(engine.as_ref(), cmd, &cancel, &emit)
                    });
                    if std::panic::catch_unwind(run).is_err()
                        && let Some(e) = failed
                    {
                        emit(e);
                    }
                }
            });
        }
        let expiry = Expiry::start(tx.clone());
        Self {
            slots,
            tx,
            storage,
            expiry,
        }
    }

    /// Hand a command to its worker (I/O commands run right here; they are small).
    pub fn dispatch(&self, cmd: Command) {
        let k = match &cmd {
            Command::Chart { .. } => 0,
            Command::Curves { .. } => 1,
            Command::Readout { .. } => 2,
            Command::Trajectory { .. } => 3,
            Command::Quit | Command::Suspend => return,
            Command::ExpireMessage(id) => return self.expiry.set(*id),
            // File commands go through the session's storage policy.
            Command::ListPresets => return self.send(Event::PresetList(self.storage.list())),
            Command::LoadPreset(name) => {
                return self.send(Event::PresetLoaded(self.storage.load(name)));
            }
            Command::Save {
                scenario,
                path,
                force,
            } => return self.send(self.storage.save(scenario, path, *force)),
            Command::Export(req) => return self.send(self.storage.export(req)),
        };
        self.slots[k].submit(cmd);
    }

    fn send(&self, ev: Event) {
        let _ = self.tx.send(ev);
    }

    /// Cancel running work and stop the workers.
    pub fn shutdown(&self) {
        for s in &self.slots {
            s.stop();
        }
        self.expiry.stop();
    }
}

impl Drop for Runtime {
    fn drop(&mut self) {
        self.shutdown();
    }
}
