//! The interactive event loop, generic over where it runs ([`Frontend`]): the local terminal
//! ([`LocalTerminal`]: crossterm on stdin/stdout) or a remote one (an SSH channel, `serve`).
//! Redraws on events only (keys, mouse, resize, job results); restores the terminal on every
//! exit path: normal return, error and panic (a drop guard writes [`leave`]); the local terminal
//! also restores from a panic hook on the UI thread, before the message is printed, and on the
//! signals that end it ([`super::signals`]). Worker
//! panics are caught and shown as failed jobs.
//!
//! One place for each terminal concern: [`enter`] / [`leave`] write the mode-switching escape
//! sequences, [`draw`] draws one frame, [`Frontend::setup`] / [`Frontend::teardown`] change the
//! device state that is not bytes (raw mode).

use super::TuiOptions;
use super::backend::LeanBackend;
use super::engine::{AnalysisEngine, Engine};
pub use super::screen::{MOUSE_OFF, MOUSE_ON, enter, leave, leave_bytes};
use super::signals::Watcher;
use super::state::State;
use super::update::{Command, Event, start, update};
use super::view::view;
use super::worker::{Runtime, WorkerOptions};
use crate::app::scenario::Scenario;
use crate::app::storage::Storage;
use crossterm::event::{self as ct};
use crossterm::queue;
use crossterm::terminal::{BeginSynchronizedUpdate, EndSynchronizedUpdate};
use ratatui::layout::Rect;
use ratatui::{Terminal, TerminalOptions, Viewport};
use std::io::{self, Write};
use std::sync::Arc;
use std::sync::mpsc::{self, Receiver, Sender};
use std::time::{Duration, Instant};

/// A terminal the explorer runs in. Its input is a channel of [`Event`]s (see [`run_session`]),
/// fed by [`Frontend::start_input`] or by whoever holds another sender (an SSH channel handler).
pub trait Frontend {
    /// The byte sink of the ratatui backend (stdout, an SSH channel).
    type Writer: Write;
    /// A writer to the terminal (called for the frames and again for [`leave`] on exit).
    fn writer(&mut self) -> io::Result<Self::Writer>;
    /// The current size (columns, rows).
    fn size(&self) -> io::Result<(u16, u16)>;
    /// True when ratatui can query the size from the device itself (a local tty); false when
    /// the size is known only from [`Event::Resize`] (a remote pty).
    fn queries_size(&self) -> bool {
        false
    }
    /// Put the device into the state the explorer needs, before the first byte (raw mode).
    fn setup(&mut self) -> io::Result<()> {
        Ok(())
    }
    /// Undo [`Frontend::setup`]; called on every exit path, after [`leave`].
    fn teardown(&mut self) {}
    /// Start feeding input events into `tx`, once the terminal is set up (the local terminal
    /// starts its stdin reader here; a remote frontend's handler already holds a sender).
    fn start_input(&mut self, tx: Sender<Event>) {
        let _ = tx;
    }
    /// Ctrl-Z: stop the process until the shell resumes it (`fg`), with the device state of
    /// [`Frontend::setup`] undone meanwhile; false when this frontend cannot (a remote one).
    fn suspend(&mut self) -> io::Result<bool> {
        Ok(false)
    }
    /// How long the frame after an input waits for the readout and trajectory it asked for
    /// (one frame per input instead of a stale one and then the final one): [`COALESCE`].
    fn coalesce(&self) -> Duration {
        COALESCE
    }
}

/// Draw one frame of `state`, wrapped in synchronized-update markers (CSI ? 2026 h / l) so the
/// terminal shows it at once, never half drawn.
pub fn draw<W: Write>(
    terminal: &mut Terminal<LeanBackend<W>>,
    state: &State,
    opts: &TuiOptions,
) -> io::Result<()> {
    queue!(terminal.backend_mut(), BeginSynchronizedUpdate)?;
    terminal.draw(|f| view(state, f, opts))?;
    queue!(terminal.backend_mut(), EndSynchronizedUpdate)?;
    terminal.backend_mut().flush()
}

/// How long a batch of input waits for the results it asked for (the readout and trajectory at
/// a new cursor take a few ms) before the frame is drawn anyway: one frame per input, without an
/// intermediate frame of stale panes.
pub const COALESCE: Duration = Duration::from_millis(120);

/// While the readout and trajectory at a new cursor are pending after an input, the next event
/// that arrives within `deadline` (None once it has passed): their results join the input's
/// batch, so a cursor move draws one frame, not a stale one and then the final one.
fn coalesce(events: &Receiver<Event>, state: &State, deadline: Instant) -> Option<Event> {
    let now = Instant::now();
    if !(state.readout.pending || state.trajectory.pending) || now >= deadline {
        return None;
    }
    events.recv_timeout(deadline - now).ok()
}

/// Ctrl-Z: give the terminal back ([`leave`]), let the frontend stop the process, then take
/// the terminal again ([`enter`]) and clear it so the next draw repaints everything. False when
/// the frontend cannot suspend (then nothing is stopped, and the screen is repainted anyway).
fn suspend<F: Frontend, W: Write>(
    frontend: &mut F,
    terminal: &mut Terminal<LeanBackend<W>>,
    opts: &TuiOptions,
) -> io::Result<bool> {
    leave(&mut frontend.writer()?, opts)?;
    let stopped = frontend.suspend()?;
    enter(&mut frontend.writer()?, opts)?;
    // Clear the screen, then draw an empty frame so ratatui's previous buffer matches it and the
    // next draw repaints every cell (`Terminal::clear` would query the cursor position, whose
    // reply the input thread would take).
    queue!(
        terminal.backend_mut(),
        crossterm::terminal::Clear(crossterm::terminal::ClearType::All)
    )?;
    terminal.draw(|_| {})?;
    Ok(stopped)
}

/// What a session explores: the engine, the starting scenario and the display options.
#[derive(Clone)]
pub struct Explorer {
    /// The computations.
    pub engine: Arc<dyn Engine>,
    /// The starting scenario.
    pub scenario: Scenario,
    /// The preset name shown in the title.
    pub preset_name: String,
    /// Display options.
    pub opts: TuiOptions,
    /// Where presets come from and saves go.
    pub storage: Storage,
    /// How the background workers run (`serve` coalesces a moving cursor's trajectories).
    pub workers: WorkerOptions,
}

/// The frames' writer: once a write or flush has failed (a hung-up terminal: EIO), later ones
/// succeed without writing, so nothing on the way out meets the error again (ratatui's
/// `Terminal` shows the cursor when dropped and prints to stderr if that fails, which panics
/// when stderr is the same dead terminal). The first error is returned as usual.
struct Sticky<W> {
    inner: W,
    failed: bool,
}

impl<W> Sticky<W> {
    fn new(inner: W) -> Self {
        Self {
            inner,
            failed: false,
        }
    }

    fn note<T>(&mut self, r: io::Result<T>) -> io::Result<T> {
        if let Err(e) = &r
            && !matches!(
                e.kind(),
                io::ErrorKind::Interrupted | io::ErrorKind::WouldBlock
            )
        {
            self.failed = true;
        }
        r
    }
}

impl<W: Write> Write for Sticky<W> {
    fn write(&mut self, b: &[u8]) -> io::Result<usize> {
        if self.failed {
            return Ok(b.len());
        }
        let r = self.inner.write(b);
        self.note(r)
    }
    fn flush(&mut self) -> io::Result<()> {
        if self.failed {
            return Ok(());
        }
        let r = self.inner.flush();
        self.note(r)
    }
}

/// The session's ratatui terminal. Dropped, it shows the cursor once through [`Sticky`], so
/// that `Terminal`'s own drop finds it shown, or the writer failed and quiet.
struct Frames<W: Write>(Terminal<LeanBackend<Sticky<W>>>);

impl<W: Write> Drop for Frames<W> {
    fn drop(&mut self) {
        let _ = self.0.show_cursor();
    }
}

/// Writes [`leave`] and tears the frontend down when dropped (every exit path of a session).
struct Restore<'a, F: Frontend> {
    frontend: &'a mut F,
    opts: TuiOptions,
}

impl<F: Frontend> Drop for Restore<'_, F> {
    fn drop(&mut self) {
        if let Ok(mut w) = self.frontend.writer() {
            let _ = leave(&mut w, &self.opts);
        }
        self.frontend.teardown();
    }
}

/// Run one explorer session on `frontend` until the user quits, [`Event::Hangup`] arrives or
/// the terminal cannot be written. `events` is the session's input; `tx` is a sender into the
/// same channel, for the background workers' results.
pub fn run_session<F: Frontend>(
    frontend: &mut F,
    tx: Sender<Event>,
    events: Receiver<Event>,
    explorer: Explorer,
) -> anyhow::Result<()> {
    let Explorer {
        engine,
        scenario,
        preset_name,
        opts,
        storage,
        workers,
    } = explorer;
    super::fields::check(&scenario).map_err(|e| anyhow::anyhow!(e))?;
    frontend.setup()?;
    let guard = Restore { frontend, opts };
    let mut w = guard.frontend.writer()?;
    enter(&mut w, &opts)?;
    let (width, height) = guard.frontend.size()?;
    let area = Rect::new(0, 0, width, height);
    let viewport = if guard.frontend.queries_size() {
        Viewport::Fullscreen
    } else {
        Viewport::Fixed(area)
    };
    let fixed = matches!(viewport, Viewport::Fixed(_));
    let mut terminal = Frames(Terminal::with_options(
        LeanBackend::new(Sticky::new(w)),
        TerminalOptions { viewport },
    )?);
    let terminal = &mut terminal.0;
    guard.frontend.start_input(tx.clone());
    let resume_tx = tx.clone();
    let save_refusal = storage.save_refusal();
    let runtime = Runtime::with_options(engine, tx, storage, workers);
    let mut state = State::new(scenario, &preset_name, (width, height));
    state.interactive = true;
    state.progressive = true;
    state.save_refusal = save_refusal;
    let (s, cmds) = start(state);
    state = s;
    for c in cmds {
        runtime.dispatch(c);
    }
    loop {
        draw(terminal, &state, &opts)?;
        let Ok(first) = events.recv() else { break };
        let input = matches!(first, Event::Key(_) | Event::Mouse(_));
        let deadline = Instant::now() + guard.frontend.coalesce();
        let mut batch: Vec<Event> = std::iter::once(first).chain(events.try_iter()).collect();
        loop {
            for ev in batch.drain(..) {
                if fixed && let Event::Resize(w, h) = ev {
                    terminal.resize(Rect::new(0, 0, w, h))?;
                }
                let (s, cmds) = update(state, ev);
                state = s;
                for c in cmds {
                    match c {
                        Command::Quit => {
                            runtime.shutdown();
                            return Ok(());
                        }
                        Command::Suspend => {
                            let resumed = suspend(guard.frontend, terminal, &opts)?;
                            let _ = resume_tx.send(if resumed {
                                Event::Resumed
                            } else {
                                Event::SuspendRefused
                            });
                        }
                        c => runtime.dispatch(c),
                    }
                }
            }
            let next = if input && !state.quit {
                coalesce(&events, &state, deadline)
            } else {
                None
            };
            match next {
                Some(ev) => batch.push(ev),
                None => break,
            }
        }
        if state.quit {
            break;
        }
    }
    runtime.shutdown();
    Ok(())
}

/// The process's own terminal: crossterm raw mode, stdout, and a stdin reader thread.
pub struct LocalTerminal;

impl Frontend for LocalTerminal {
    type Writer = io::Stdout;
    fn writer(&mut self) -> io::Result<io::Stdout> {
        Ok(io::stdout())
    }
    fn size(&self) -> io::Result<(u16, u16)> {
        crossterm::terminal::size()
    }
    fn queries_size(&self) -> bool {
        true
    }
    fn setup(&mut self) -> io::Result<()> {
        crossterm::terminal::enable_raw_mode()
    }
    fn teardown(&mut self) {
        let _ = crossterm::terminal::disable_raw_mode();
        // Back to the default panic hook (installed by `install_panic_hook`).
        let _ = std::panic::take_hook();
    }
    /// Raw mode off, SIGTSTP (the shell's job control stops us), raw mode on after `fg`.
    fn suspend(&mut self) -> io::Result<bool> {
        crossterm::terminal::disable_raw_mode()?;
        #[cfg(unix)]
        signal_hook::low_level::raise(signal_hook::consts::SIGTSTP)?;
        // Execution continues here after SIGCONT.
        crossterm::terminal::enable_raw_mode()?;
        Ok(cfg!(unix))
    }
    /// crossterm's events from stdin, on a background thread until `tx` closes.
    fn start_input(&mut self, tx: Sender<Event>) {
        std::thread::spawn(move || {
            while let Ok(ev) = ct::read() {
                let e = match ev {
                    ct::Event::Key(k) => Event::Key(k),
                    ct::Event::Mouse(m) => Event::Mouse(m),
                    ct::Event::Resize(w, h) => Event::Resize(w, h),
                    _ => continue,
                };
                if tx.send(e).is_err() {
                    break;
                }
            }
        });
    }
}

/// A panic on the UI thread restores the terminal, then reports as usual. A panic on a worker
/// (or rayon) thread is caught by the worker and shown as a failed job; it is not printed,
/// which would scribble over the alternate screen.
fn install_panic_hook(opts: TuiOptions) {
    let ui = std::thread::current().id();
    let prev = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        if std::thread::current().id() == ui {
            let _ = leave(&mut io::stdout(), &opts);
            let _ = crossterm::terminal::disable_raw_mode();
            prev(info);
        }
    }));
}

/// Run the explorer with the analysis engine.
pub fn run(scenario: Scenario, preset_name: String, opts: TuiOptions) -> anyhow::Result<()> {
    run_with(
        Arc::new(AnalysisEngine),
        scenario,
        preset_name,
        opts,
        Vec::new(),
    )
}

/// Run the explorer in the local terminal with a given engine, `first` handled before any
/// input. SIGHUP, SIGINT, SIGQUIT and
/// SIGTERM end it with the terminal restored, as the error [`super::signals::Interrupted`].
pub fn run_with(
    engine: Arc<dyn Engine>,
    scenario: Scenario,
    preset_name: String,
    opts: TuiOptions,
    first: Vec<Event>,
) -> anyhow::Result<()> {
    super::fields::check(&scenario).map_err(|e| anyhow::anyhow!(e))?;
    install_panic_hook(opts);
    let (tx, rx) = mpsc::channel::<Event>();
    // Events the session handles before any input (the configuration's settings).
    for e in first {
        let _ = tx.send(e);
    }
    let explorer = Explorer {
        engine,
        scenario,
        preset_name,
        opts,
        storage: Storage::Local,
        workers: WorkerOptions::default(),
    };
    let watcher = Watcher::start(tx.clone(), opts)?;
    let result = run_session(&mut LocalTerminal, tx, rx, explorer);
    match watcher.finish(result.is_err()) {
        Some(ended) => Err(ended.into()),
        None => result,
    }
}
