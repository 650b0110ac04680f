//! The interactive event loop. Redraws on events only (keys, mouse, resize, job results);
//! restores the terminal on every exit path: normal return, error (a drop guard) and panic
//! (ratatui's hook plus ours for the mouse capture).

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

struct Restore {
    mouse: bool,
}

impl Drop for Restore {
    fn drop(&mut self) {
        if self.mouse {
            let _ = execute!(stdout(), DisableMouseCapture);
        }
        ratatui::restore();
    }
}

fn install_mouse_panic_hook() {
    let prev = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        let _ = execute!(stdout(), DisableMouseCapture);
        prev(info);
    }));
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
    let mut terminal = ratatui::try_init()?;
    let _restore = Restore { mouse: opts.mouse };
    if opts.mouse {
        install_mouse_panic_hook();
        execute!(stdout(), EnableMouseCapture)?;
    }
    let (tx, rx) = mpsc::channel::<Event>();
    let input_tx = tx.clone();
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
