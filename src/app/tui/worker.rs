//! Running the commands of [`super::update`]: background worker threads with one slot per job
//! kind (a new job replaces a pending one and cancels a running chart sweep: newest wins, holding
//! an arrow never queues work; with [`WorkerOptions::trajectory_quiet`], as in served sessions,
//! a moving cursor's trajectories are coalesced into the resting cursor's), and a synchronous
//! runner for `render_frame` and tests.

use super::engine::{ChartRequest, Engine, JobError};
use super::state::{PresetEntry, State};
use super::storage::Storage;
use super::update::{Command, Event, start, update};
use super::{TuiOptions, view};
use crate::app::scenario::Scenario;
use std::collections::VecDeque;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::mpsc::Sender;
use std::sync::{Arc, Condvar, Mutex};
use std::time::{Duration, Instant};

/// Sink for job results (called from worker and rayon threads).
pub type Emit<'a> = &'a (dyn Fn(Event) + Sync);

/// The coarse grid of the first, progressive chart pass (None when the grid is small enough).
pub fn coarse_grid(grid: [usize; 2]) -> Option<[usize; 2]> {
    let [nd, ne] = grid;
    if nd * ne <= 2500 {
        return None;
    }
    Some([(nd / 4).max(8), (ne / 4).max(6)])
}

/// Compute a chart (coarse pass first when `progressive`), emitting results and progress.
pub fn run_chart(
    engine: &dyn Engine,
    generation: u64,
    scenario: &Scenario,
    progressive: bool,
    cancel: &AtomicBool,
    emit: Emit<'_>,
) {
    let mut passes = Vec::new();
    if progressive && let Some(c) = coarse_grid(scenario.chart.grid) {
        passes.push((c, true));
    }
    passes.push((scenario.chart.grid, false));
    for ([nd, ne], coarse) in passes {
        if cancel.load(Ordering::Relaxed) {
            return;
        }
        let req = ChartRequest {
            scenario: scenario.clone(),
            n_delta: nd,
            n_epsilon: ne,
        };
        let last = AtomicUsize::new(0);
        let progress = |done: usize, total: usize| {
            // At most about 20 progress events per pass.
            let step = (total / 20).max(1);
            let prev = last.load(Ordering::Relaxed);
            if done >= prev + step
                && last
                    .compare_exchange(prev, done, Ordering::Relaxed, Ordering::Relaxed)
                    .is_ok()
            {
                emit(Event::ChartProgress {
                    generation,
                    done,
                    total,
                    coarse,
                });
            }
        };
        let (result, ms) = timed(|| engine.chart(&req, cancel, Some(&progress)));
        match result {
            Err(JobError::Cancelled) => return,
            Err(JobError::Failed(e)) => {
                emit(Event::ChartDone {
                    generation,
                    coarse: false,
                    result: Err(e),
                    ms,
                });
                return;
            }
            Ok(c) => emit(Event::ChartDone {
                generation,
                coarse,
                result: Ok(c),
                ms,
            }),
        }
    }
}

/// Tongues of the first stage of a curves job.
pub const CURVES_FIRST_STAGE: u32 = 2;

/// Compute the transition curves in two stages, tongues n <= 2 first (shown at once, the main
/// tongues) then all of them, checking `cancel` before and between the stages, so a superseded
/// job stops early. (The analysis API computes tongues 0 ..= n_max per call, so finer stages
/// would recompute the low tongues each time; two stages cost ~20% extra, measured.)
pub fn run_curves(
    engine: &dyn Engine,
    generation: u64,
    scenario: &Scenario,
    cancel: &AtomicBool,
    emit: Emit<'_>,
) {
    let n_full = super::engine::curves_n_max(scenario);
    let mut stages = vec![n_full];
    if n_full > CURVES_FIRST_STAGE {
        stages.insert(0, CURVES_FIRST_STAGE);
    }
    let last = stages.len() - 1;
    for (k, n_max) in stages.into_iter().enumerate() {
        if cancel.load(Ordering::Relaxed) {
            return;
        }
        let result = engine.curves(scenario, n_max);
        let failed = result.is_err();
        emit(Event::CurvesDone {
            generation,
            result,
            partial: k < last && !failed,
        });
        if failed {
            return;
        }
    }
}

/// `f()` and its wall time in milliseconds.
fn timed<T>(f: impl FnOnce() -> T) -> (T, f64) {
    let t0 = Instant::now();
    let v = f();
    (v, t0.elapsed().as_secs_f64() * 1e3)
}

/// Execute one compute command synchronously, emitting its events (I/O commands included).
pub fn execute(engine: &dyn Engine, cmd: Command, cancel: &AtomicBool, emit: Emit<'_>) {
    match cmd {
        Command::Chart {
            generation,
            scenario,
            progressive,
        } => run_chart(engine, generation, &scenario, progressive, cancel, emit),
        Command::Curves {
            generation,
            scenario,
        } => run_curves(engine, generation, &scenario, cancel, emit),
        Command::Readout {
            generation,
            scenario,
            delta,
            epsilon,
        } => {
            let (result, ms) = timed(|| engine.readout(&scenario, delta, epsilon));
            emit(Event::ReadoutDone {
                generation,
                result,
                ms,
            });
        }
        Command::Trajectory {
            generation,
            scenario,
            delta,
            epsilon,
        } => {
            let (result, ms) = timed(|| engine.trajectory(&scenario, delta, epsilon));
            emit(Event::TrajectoryDone {
                generation,
                result,
                ms,
            });
        }
        Command::ListPresets => emit(Event::PresetList(io::list_presets())),
        Command::Export(req) => emit(io::export(&req)),
        Command::LoadPreset(name) => emit(Event::PresetLoaded(io::load_preset(&name))),
        Command::Save {
            scenario,
            path,
            force,
        } => emit(io::save(&scenario, &path, force)),
        // Timers and the terminal belong to the runtime (`Runtime::dispatch`, the event loop).
        Command::Quit | Command::Suspend | Command::ExpireMessage(_) => {}
    }
}

/// Run `cmds` and everything they lead to until no work is left (deterministic: the compute
/// times in the events are zeroed).
pub fn run_sync(engine: &dyn Engine, mut state: State, cmds: Vec<Command>) -> State {
    let mut queue: VecDeque<Command> = cmds.into();
    let never = AtomicBool::new(false);
    while let Some(cmd) = queue.pop_front() {
        // No timers and no terminal here: messages stay (deterministic frames).
        if matches!(
            cmd,
            Command::Quit | Command::Suspend | Command::ExpireMessage(_)
        ) {
            continue;
        }
        let events = Mutex::new(Vec::new());
        execute(engine, cmd, &never, &|e| {
            events.lock().expect("event list").push(e)
        });
        for ev in events.into_inner().expect("event list") {
            let ev = zero_times(ev);
            let (s, more) = update(state, ev);
            state = s;
            queue.extend(more);
        }
    }
    state
}

fn zero_times(ev: Event) -> Event {
    match ev {
        Event::ChartDone {
            generation,
            coarse,
            result,
            ..
        } => Event::ChartDone {
            generation,
            coarse,
            result,
            ms: 0.0,
        },
        Event::ReadoutDone {
            generation, result, ..
        } => Event::ReadoutDone {
            generation,
            result,
            ms: 0.0,
        },
        Event::TrajectoryDone {
            generation, result, ..
        } => Event::TrajectoryDone {
            generation,
            result,
            ms: 0.0,
        },
        e => e,
    }
}

/// Render a buffer as plain text: `height` lines of `width` columns joined by `\n`.
pub fn buffer_text(buf: &ratatui::buffer::Buffer) -> String {
    let a = buf.area;
    let mut out = String::with_capacity((a.width as usize + 1) * a.height as usize);
    for y in a.y..a.y + a.height {
        if y > a.y {
            out.push('\n');
        }
        for x in a.x..a.x + a.width {
            let s = buf[(x, y)].symbol();
            out.push_str(if s.is_empty() { " " } else { s });
        }
    }
    out
}

/// The buffer as ANSI-coloured text (SGR codes; lines `\n`-separated, each ending with a
/// reset): what `render --color always` prints, for colour snapshots.
pub fn buffer_ansi(buf: &ratatui::buffer::Buffer) -> String {
    use ratatui::style::{Color, Modifier};
    fn code(c: Color, fg: bool) -> String {
        let base = if fg { 30 } else { 40 };
        match c {
            Color::Reset => format!("{}", base + 9),
            Color::Rgb(r, g, b) => format!("{};2;{r};{g};{b}", base + 8),
            Color::Indexed(i) => format!("{};5;{i}", base + 8),
            named => {
                let i = match named {
                    Color::Black => 0,
                    Color::Red => 1,
                    Color::Green => 2,
                    Color::Yellow => 3,
                    Color::Blue => 4,
                    Color::Magenta => 5,
                    Color::Cyan => 6,
                    Color::Gray => 7,
                    Color::DarkGray => 8,
                    Color::LightRed => 9,
                    Color::LightGreen => 10,
                    Color::LightYellow => 11,
                    Color::LightBlue => 12,
                    Color::LightMagenta => 13,
                    Color::LightCyan => 14,
                    _ => 15,
                };
                if i < 8 {
                    format!("{}", base + i)
                } else {
                    format!("{}", base + 60 + i - 8)
                }
            }
        }
    }
    let a = buf.area;
    let mut out = String::new();
    for y in a.y..a.y + a.height {
        if y > a.y {
            out.push('\n');
        }
        let mut cur = None;
        for x in a.x..a.x + a.width {
            let cell = &buf[(x, y)];
            let bold = cell.modifier.contains(Modifier::BOLD);
            let style = (cell.fg, cell.bg, bold);
            if cur != Some(style) {
                let b = if bold { "1;" } else { "" };
                out.push_str(&format!(
                    "\x1b[0;{b}{};{}m",
                    code(cell.fg, true),
                    code(cell.bg, false)
                ));
                cur = Some(style);
            }
            let s = cell.symbol();
            out.push_str(if s.is_empty() { " " } else { s });
        }
        out.push_str("\x1b[0m");
    }
    out
}

/// The settled state for a scenario: all background work run to completion.
pub fn settled_state(
    engine: &dyn Engine,
    scenario: &Scenario,
    preset_name: &str,
    width: u16,
    height: u16,
    cursor: Option<(f64, f64)>,
) -> anyhow::Result<State> {
    super::fields::check(scenario).map_err(|e| anyhow::anyhow!(e))?;
    let mut s = State::new(scenario.clone(), preset_name, (width, height));
    if let Some(c) = cursor {
        s.cursor = c;
        s.clamp_cursor();
    }
    let (s, cmds) = start(s);
    Ok(run_sync(engine, s, cmds))
}

/// Draw a state into a `width` x `height` buffer.
pub fn frame_buffer(
    state: &State,
    width: u16,
    height: u16,
    opts: &TuiOptions,
) -> ratatui::buffer::Buffer {
    let area = ratatui::layout::Rect::new(0, 0, width, height);
    let mut buf = ratatui::buffer::Buffer::empty(area);
    view::draw(state, area, &mut buf, opts);
    buf
}

/// Draw a state into a `width` x `height` plain-text frame (colours dropped).
pub fn frame_text(state: &State, width: u16, height: u16, opts: &TuiOptions) -> String {
    buffer_text(&frame_buffer(state, width, height, opts))
}

/// Draw a state into a `width` x `height` ANSI-coloured frame ([`buffer_ansi`]).
pub fn frame_ansi(state: &State, width: u16, height: u16, opts: &TuiOptions) -> String {
    buffer_ansi(&frame_buffer(state, width, height, opts))
}

/// `render_frame` with an explicit engine.
pub fn render_with(
    engine: &dyn Engine,
    scenario: &Scenario,
    preset_name: &str,
    width: u16,
    height: u16,
    cursor: Option<(f64, f64)>,
    opts: &TuiOptions,
) -> anyhow::Result<String> {
    let s = settled_state(engine, scenario, preset_name, width, height, cursor)?;
    Ok(if opts.color.on() {
        frame_ansi(&s, width, height, opts)
    } else {
        frame_text(&s, width, height, opts)
    })
}

/// The event reporting that `cmd` failed with an internal error.
fn failure_event(cmd: &Command) -> Option<Event> {
    const MSG: &str = "internal error while computing (see stderr)";
    Some(match cmd {
        Command::Chart { generation, .. } => Event::ChartDone {
            generation: *generation,
            coarse: false,
            result: Err(MSG.to_string()),
            ms: 0.0,
        },
        Command::Curves { generation, .. } => Event::CurvesDone {
            generation: *generation,
            result: Err(MSG.to_string()),
            partial: false,
        },
        Command::Readout { generation, .. } => Event::ReadoutDone {
            generation: *generation,
            result: Err(MSG.to_string()),
            ms: 0.0,
        },
        Command::Trajectory { generation, .. } => Event::TrajectoryDone {
            generation: *generation,
            result: Err(MSG.to_string()),
            ms: 0.0,
        },
        _ => return None,
    })
}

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

/// Preset listing, loading and saving through `app::preset`.
pub mod io {
    use super::*;

    /// Built-in presets, then `*.toml` files in the current directory (user scenarios) with
    /// their `description` field (read without validating, so a broken file still lists).
    pub fn list_presets() -> Vec<PresetEntry> {
        list_presets_in(std::path::Path::new("."))
    }

    /// Built-in presets, then the `*.toml` files of `dir`, as [`list_presets`].
    pub fn list_presets_in(dir: &std::path::Path) -> Vec<PresetEntry> {
        let mut out = crate::app::tui::update::builtin_entries();
        if let Ok(rd) = std::fs::read_dir(dir) {
            let mut files: Vec<std::path::PathBuf> = rd
                .filter_map(|e| e.ok())
                .map(|e| e.path())
                .filter(|p| p.extension().is_some_and(|x| x == "toml") && p.is_file())
                .filter(|p| p.file_name().is_some_and(|n| n != "Cargo.toml"))
                .collect();
            files.sort();
            out.extend(files.into_iter().map(|f| PresetEntry {
                description: user_description(&f),
                name: f.display().to_string(),
            }));
        }
        out
    }

    /// A user file's `description`, or why it has none.
    fn user_description(path: &std::path::Path) -> String {
        // (A file larger than any preset is not read to find out.)
        let max = crate::app::serve::limits::MAX_PRESET_BYTES;
        if std::fs::metadata(path).is_ok_and(|m| m.len() > max) {
            return "(user file, too large)".into();
        }
        let Ok(text) = std::fs::read_to_string(path) else {
            return "(user file, unreadable)".into();
        };
        match toml::from_str::<toml::Table>(&text) {
            Ok(t) => match t.get("description").and_then(|d| d.as_str()) {
                Some(d) if !d.trim().is_empty() => d.trim().to_string(),
                _ => "(user file, no description)".into(),
            },
            Err(_) => "(user file, not valid TOML)".into(),
        }
    }

    /// The export targets of a request with their contents: the chart CSV (`sleigh-roll
    /// chart` columns, with the shown layer) and one CSV per shown trajectory model
    /// (`sleigh-roll simulate` columns).
    pub fn export_files(
        req: &crate::app::tui::update::ExportRequest,
    ) -> Result<Vec<(String, Vec<u8>)>, String> {
        use crate::app::csv;
        use crate::app::scenario::TrajectoryModel as M;
        let e = |e: std::io::Error| e.to_string();
        let mut files = Vec::new();
        let mut chart = Vec::new();
        let (x, y) = req.scenario.axes();
        csv::write_chart_axes(
            &mut chart,
            (x.name(), y.name()),
            &req.chart.points,
            &[req.scenario.chart.layer],
            true,
        )
        .map_err(e)?;
        files.push((format!("{}-chart.csv", req.stem), chart));
        files.push((format!("{}-chart.svg", req.stem), chart_svg(req)?));
        let t = &req.trajectory;
        for m in &req.scenario.trajectory.models {
            let mut buf = Vec::new();
            let name = match m {
                M::Homogeneous | M::Forced => {
                    let (tr, name) = if *m == M::Homogeneous {
                        (&t.homogeneous, "homogeneous")
                    } else {
                        (&t.forced, "forced")
                    };
                    let Some(tr) = tr else { continue };
                    csv::write_roll(&mut buf, tr).map_err(e)?;
                    name
                }
                M::Nonlinear => {
                    let Some(Ok(n)) = &t.nonlinear else { continue };
                    csv::write_nonlinear(&mut buf, &n.roll, &n.t, &n.u, &n.theta_dot).map_err(e)?;
                    "nonlinear"
                }
            };
            files.push((format!("{}-{name}.csv", req.stem), buf));
        }
        Ok(files)
    }

    /// The SVG figure of the chart on screen (`sleigh-roll figure`'s drawing at its default
    /// size, from the computed chart and curves: nothing is recomputed).
    fn chart_svg(req: &crate::app::tui::update::ExportRequest) -> Result<Vec<u8>, String> {
        use crate::app::figure::{self, FigureData, FigureOptions, Format, Kind, Series};
        let c = &req.chart;
        let mut spec = req.scenario.chart_spec();
        spec.delta = c.delta;
        spec.epsilon = c.epsilon;
        spec.n_delta = c.n_delta;
        spec.n_epsilon = c.n_epsilon;
        let chart = crate::analysis::chart::Chart {
            spec,
            points: c.points.clone(),
            elapsed: std::time::Duration::ZERO,
            threads: 1,
        };
        // One polyline per tongue side, in the order the curves were traced (by epsilon).
        let curves = req.curves.as_ref().map(|samples| {
            let mut keys: Vec<(u32, bool)> = samples.iter().map(|c| (c.n, c.hi)).collect();
            keys.sort_unstable();
            keys.dedup();
            keys.into_iter()
                .map(|(n, hi)| {
                    let mut pts: Vec<_> = samples
                        .iter()
                        .filter(|c| c.n == n && c.hi == hi)
                        .map(|c| (c.epsilon, c.at))
                        .collect();
                    pts.sort_by(|a, b| a.0.total_cmp(&b.0));
                    Series {
                        label: format!("n = {n} {}", if hi { "hi" } else { "lo" }),
                        points: pts.into_iter().map(|(_, at)| at).collect(),
                    }
                })
                .collect()
        });
        let data = FigureData::Chart(figure::chart_figure_of(
            &req.scenario,
            chart,
            curves,
            Some(req.cursor),
        ));
        let title = std::path::Path::new(&req.stem)
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|| req.stem.clone());
        let opts = FigureOptions {
            kind: Kind::Chart,
            size: figure::DEFAULT_SIZE,
            title: req.scenario.title_or(&title),
            subtitle: req.scenario.caption.clone(),
            ..FigureOptions::default()
        };
        figure::render(&data, &opts, Format::Svg).map_err(|e| e.to_string())
    }

    /// Write the export atomically; never overwrite unless `force` (then ask first).
    pub fn export(req: &crate::app::tui::update::ExportRequest) -> Event {
        let files = match export_files(req) {
            Ok(f) => f,
            Err(e) => return Event::Exported(Err(e)),
        };
        if !req.force {
            let existing: Vec<String> = files
                .iter()
                .filter(|(p, _)| std::path::Path::new(p).exists())
                .map(|(p, _)| p.clone())
                .collect();
            if !existing.is_empty() {
                return Event::ExportExists(existing);
            }
        }
        let mut written = Vec::new();
        for (path, bytes) in &files {
            if let Err(e) =
                crate::app::preset::write_atomic(std::path::Path::new(path), bytes, req.force)
            {
                return Event::Exported(Err(e.to_string()));
            }
            written.push(path.clone());
        }
        Event::Exported(Ok(written))
    }

    /// Load a preset by name or path (the message names file, line, column and field).
    pub fn load_preset(name: &str) -> Result<(String, Scenario), String> {
        let s = crate::app::preset::load(name).map_err(|e| e.to_string())?;
        let shown = std::path::Path::new(name)
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| name.to_string());
        Ok((shown, s))
    }

    /// Save atomically through `preset::save`; never overwrite unless `force`.
    pub fn save(scenario: &Scenario, path: &str, force: bool) -> Event {
        match crate::app::preset::save(scenario, std::path::Path::new(path), force) {
            Ok(()) => Event::Saved(Ok(path.to_string())),
            Err(crate::app::preset::PresetError::Exists { .. }) => {
                Event::SaveExists(path.to_string())
            }
            Err(e) => Event::Saved(Err(e.to_string())),
        }
    }
}
