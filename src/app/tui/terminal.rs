//! The interactive event loop. Redraws on events only (keys, mouse, resize, job results);
//! restores the terminal on every exit path: normal return, error (a drop guard) and a panic on
//! the UI thread (a panic hook); worker panics are caught and shown as failed jobs.

use super::TuiOptions;
use super::engine::{AnalysisEngine, Engine};
use super::state::State;
use super::update::{Command, Event, start, update};
use super::view::view;
use super::worker::Runtime;
use crate::app::scenario::Scenario;
use crossterm::event::{self as ct, DisableMouseCapture, EnableMouseCapture};
use crossterm::execute;
use std::io::stdout;
use std::sync::Arc;
use std::sync::mpsc;

fn restore_terminal(mouse: bool) {
    if mouse {
        let _ = execute!(stdout(), DisableMouseCapture);
    }
    ratatui::restore();
}

/// Restores the terminal when dropped (normal return and `?` errors) and puts back the default
/// panic hook.
struct Restore {
    mouse: bool,
}

impl Drop for Restore {
    fn drop(&mut self) {
        restore_terminal(self.mouse);
        let _ = std::panic::take_hook();
    }
}

/// A panic on the UI thread restores the terminal, then reports as usual. A panic on a worker
/// (or rayon) thread is caught by the worker and shown as a failed job; it is not printed,
/// which would scribble over the alternate screen.
fn install_panic_hook(mouse: bool) {
    let ui = std::thread::current().id();
    let prev = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        if std::thread::current().id() == ui {
            restore_terminal(mouse);
            prev(info);
        }
    }));
}

/// Ctrl-Z: give the terminal back to the shell, stop the process as job control expects
/// (SIGTSTP), and after `fg` take the terminal again and clear it so the next draw repaints
/// everything.
fn suspend<B: ratatui::backend::Backend>(
    terminal: &mut ratatui::Terminal<B>,
    mouse: bool,
) -> anyhow::Result<()>
where
    B::Error: Send + Sync + 'static,
{
    restore_terminal(mouse);
    #[cfg(unix)]
    signal_hook::low_level::raise(signal_hook::consts::SIGTSTP)?;
    // Execution continues here after SIGCONT (`fg`).
    crossterm::terminal::enable_raw_mode()?;
    execute!(stdout(), crossterm::terminal::EnterAlternateScreen)?;
    if mouse {
        execute!(stdout(), EnableMouseCapture)?;
    }
    terminal.clear()?;
    Ok(())
}

/// Run the explorer with the analysis engine.
pub fn run(scenario: Scenario, preset_name: String, opts: TuiOptions) -> anyhow::Result<()> {
    run_with(Arc::new(AnalysisEngine), scenario, preset_name, opts)
}

/// Run the explorer with a given engine.
pub fn run_with(
    engine: Arc<dyn Engine>,
    scenario: Scenario,
    preset_name: String,
    opts: TuiOptions,
) -> anyhow::Result<()> {
    super::fields::check(&scenario).map_err(|e| anyhow::anyhow!(e))?;
    install_panic_hook(opts.mouse);
    let _restore = Restore { mouse: opts.mouse };
    crossterm::terminal::enable_raw_mode()?;
    execute!(stdout(), crossterm::terminal::EnterAlternateScreen)?;
    if opts.mouse {
        execute!(stdout(), EnableMouseCapture)?;
    }
    let mut terminal = ratatui::Terminal::new(ratatui::backend::CrosstermBackend::new(stdout()))?;
    let (tx, rx) = mpsc::channel::<Event>();
    let input_tx = tx.clone();
    let resume_tx = tx.clone();
    std::thread::spawn(move || {
        while let Ok(ev) = ct::read() {
            let e = match ev {
                ct::Event::Key(k) => Event::Key(k),
                ct::Event::Mouse(m) => Event::Mouse(m),
                ct::Event::Resize(w, h) => Event::Resize(w, h),
                _ => continue,
            };
            if input_tx.send(e).is_err() {
                break;
            }
        }
    });
    let runtime = Runtime::new(engine, tx);
    let size = terminal.size()?;
    let mut state = State::new(scenario, &preset_name, (size.width, size.height));
    state.interactive = true;
    state.progressive = true;
    let (s, cmds) = start(state);
    state = s;
    for c in cmds {
        runtime.dispatch(c);
    }
    loop {
        terminal.draw(|f| view(&state, f, &opts))?;
        let Ok(first) = rx.recv() else { break };
        let batch: Vec<Event> = std::iter::once(first).chain(rx.try_iter()).collect();
        for ev in batch {
            let (s, cmds) = update(state, ev);
            state = s;
            for c in cmds {
                match c {
                    Command::Quit => {
                        runtime.shutdown();
                        return Ok(());
                    }
                    Command::Suspend => {
                        suspend(&mut terminal, opts.mouse)?;
                        let _ = resume_tx.send(Event::Resumed);
                    }
                    c => runtime.dispatch(c),
                }
            }
        }
        if state.quit {
            break;
        }
    }
    runtime.shutdown();
    Ok(())
}
