//! What each command of [`super::update`] does: the compute jobs (a chart in a coarse then a
//! full pass, transition curves in two stages, a readout, a trajectory) and the file commands,
//! run on the calling thread and reporting through an [`Emit`] sink; and [`run_sync`], which
//! runs a command list and everything it leads to to completion (headless rendering, tests).

use super::engine::{ChartRequest, Engine, JobError, coarse_grid};
use super::state::State;
use super::update::{Command, Event, update};
use crate::app::scenario::Scenario;
use crate::app::storage::io;
use std::collections::VecDeque;
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::Instant;

/// Sink for job results (called from worker and rayon threads).
pub type Emit<'a> = &'a (dyn Fn(Event) + Sync);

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
            // A newer trajectory job (or the end of the session) sets `cancel`: this one
            // stops midway and emits nothing (the newer one's result follows).
            let (result, ms) =
                timed(|| engine.trajectory_cancellable(&scenario, delta, epsilon, cancel));
            let result = match result {
                Err(JobError::Cancelled) => return,
                Err(JobError::Failed(m)) => Err(m),
                Ok(t) => Ok(t),
            };
            emit(Event::TrajectoryDone {
                generation,
                result,
                ms,
            });
        }
        Command::ListPresets => emit(Event::PresetList(io::list_presets())),
        Command::Export(req) => emit(crate::app::export::export(&req)),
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
        let emit = |e| events.lock().expect("event list").push(e);
        match cmd {
            // One stage: nothing is drawn in between (the first stage would cost ~20% more).
            Command::Curves {
                generation,
                scenario,
            } => emit(Event::CurvesDone {
                generation,
                result: engine.curves(&scenario, super::engine::curves_n_max(&scenario)),
                partial: false,
            }),
            cmd => execute(engine, cmd, &never, &emit),
        }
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

/// The event reporting that `cmd` failed with an internal error.
pub(super) fn failure_event(cmd: &Command) -> Option<Event> {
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
