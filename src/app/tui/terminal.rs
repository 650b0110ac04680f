//! The interactive event loop, generic over where it runs ([`Frontend`]): the local terminal
//! ([`LocalTerminal`]: crossterm on stdin/stdout) or a remote one (an SSH channel, `serve`).
//! Redraws on events only (keys, mouse, resize, job results); restores the terminal on every
//! exit path: normal return, error and panic (a drop guard writes [`leave`]); the local terminal
//! also restores from a panic hook on the UI thread, before the message is printed. Worker
//! panics are caught and shown as failed jobs.
//!
//! One place for each terminal concern: [`enter`] / [`leave`] write the mode-switching escape
//! sequences, [`draw`] draws one frame, [`Frontend::setup`] / [`Frontend::teardown`] change the
//! device state that is not bytes (raw mode).

use super::TuiOptions;
use super::engine::{AnalysisEngine, Engine};
use super::state::State;
use super::storage::Storage;
use super::update::{Command, Event, start, update};
use super::view::view;
use super::worker::Runtime;
use crate::app::scenario::Scenario;
use crossterm::event::{self as ct, DisableMouseCapture, EnableMouseCapture};
use crossterm::queue;
use crossterm::terminal::{EnterAlternateScreen, LeaveAlternateScreen};
use ratatui::backend::CrosstermBackend;
use ratatui::layout::Rect;
use ratatui::{Terminal, TerminalOptions, Viewport};
use std::io::{self, Write};
use std::sync::Arc;
use std::sync::mpsc::{self, Receiver, Sender};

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
}

/// The escape sequences that switch a terminal to the explorer: the alternate screen, and
/// mouse reporting when `opts.mouse`.
pub fn enter(w: &mut impl Write, opts: &TuiOptions) -> io::Result<()> {
    queue!(w, EnterAlternateScreen)?;
    if opts.mouse {
        queue!(w, EnableMouseCapture)?;
    }
    w.flush()
}

/// The escape sequences that undo [`enter`] (and show the cursor).
pub fn leave(w: &mut impl Write, opts: &TuiOptions) -> io::Result<()> {
    if opts.mouse {
        queue!(w, DisableMouseCapture)?;
    }
    queue!(w, LeaveAlternateScreen, crossterm::cursor::Show)?;
    w.flush()
}

/// Draw one frame of `state`.
pub fn draw<W: Write>(
    terminal: &mut Terminal<CrosstermBackend<W>>,
    state: &State,
    opts: &TuiOptions,
) -> io::Result<()> {
    terminal.draw(|f| view(state, f, opts))?;
    Ok(())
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
    let mut terminal =
        Terminal::with_options(CrosstermBackend::new(w), TerminalOptions { viewport })?;
    guard.frontend.start_input(tx.clone());
    let runtime = Runtime::with_storage(engine, tx, storage);
    let mut state = State::new(scenario, &preset_name, (width, height));
    state.interactive = true;
    state.progressive = true;
    let (s, cmds) = start(state);
    state = s;
    for c in cmds {
        runtime.dispatch(c);
    }
    loop {
        draw(&mut terminal, &state, &opts)?;
        let Ok(first) = events.recv() else { break };
        let batch: Vec<Event> = std::iter::once(first).chain(events.try_iter()).collect();
        for ev in batch {
            if fixed && let Event::Resize(w, h) = ev {
                terminal.resize(Rect::new(0, 0, w, h))?;
            }
            let (s, cmds) = update(state, ev);
            state = s;
            for c in cmds {
                if matches!(c, Command::Quit) {
                    runtime.shutdown();
                    return Ok(());
                }
                runtime.dispatch(c);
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
    run_with(Arc::new(AnalysisEngine), scenario, preset_name, opts)
}

/// Run the explorer in the local terminal with a given engine.
pub fn run_with(
    engine: Arc<dyn Engine>,
    scenario: Scenario,
    preset_name: String,
    opts: TuiOptions,
) -> anyhow::Result<()> {
    super::fields::check(&scenario).map_err(|e| anyhow::anyhow!(e))?;
    install_panic_hook(opts);
    let (tx, rx) = mpsc::channel::<Event>();
    let explorer = Explorer {
        engine,
        scenario,
        preset_name,
        opts,
        storage: Storage::Local,
    };
    run_session(&mut LocalTerminal, tx, rx, explorer)
}
