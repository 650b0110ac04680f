//! What finished background work and the runtime's notes do to the state: results are kept
//! only when their generation is current.

use super::*;

/// A finished job, a preset list, a load or save outcome, a timer or a note from the runtime
/// (any event but a key, a mouse event or a resize).
pub(super) fn finished(mut s: State, ev: Event) -> (State, Vec<Command>) {
    let mut cmds = Vec::new();
    match ev {
        Event::Key(_) | Event::Mouse(_) | Event::Resize(..) => {}
        Event::ChartDone {
            generation,
            coarse,
            result,
            ms,
        } => {
            if generation == s.chart_gen {
                let full = s.chart_job.as_ref().is_some_and(|k| k.layers.full);
                if let Ok(c) = &result
                    && full
                    && ms > 0.0
                    && !c.points.is_empty()
                {
                    s.full_point_ms = Some(ms / c.points.len() as f64);
                }
                if !coarse && let Some(key) = s.chart_job.take() {
                    // A finished sweep is kept while the scenario still matches it.
                    if let Ok(c) = &result
                        && key.still_valid(&s.scenario)
                    {
                        let layers = key.layers;
                        s.sweeps
                            .retain(|e| !crate::app::tui::engine::has_all(layers, e.key.layers));
                        s.sweeps.insert(
                            0,
                            crate::app::tui::state::CachedSweep {
                                key,
                                chart: c.clone(),
                            },
                        );
                        s.sweeps.truncate(crate::app::tui::state::MAX_SWEEPS);
                    }
                }
                // Drawn when the chart on screen waits for this sweep.
                if s.chart.pending {
                    s.chart.value = Some(result);
                    s.chart.pending = coarse;
                    s.progress.coarse = coarse;
                    if coarse {
                        s.progress.done = 0;
                        let [nd, ne] = s.scenario.chart.grid;
                        s.progress.total = nd * ne;
                    } else {
                        s.progress.done = s.progress.total;
                        s.timings.chart_ms = Some(ms);
                    }
                }
            }
        }
        Event::ChartProgress {
            generation,
            done,
            total,
            coarse,
        } => {
            if generation == s.chart_gen && s.chart_job.is_some() {
                s.progress.done = done;
                s.progress.total = total;
                s.progress.coarse = coarse;
            }
        }
        Event::CurvesDone {
            generation,
            result,
            partial,
        } => {
            if generation == s.curves_gen {
                s.curves.value = Some(result);
                s.curves.pending = partial;
            }
        }
        Event::ReadoutDone {
            generation,
            result,
            ms,
        } => {
            if generation == s.point_gen {
                s.readout.value = Some(result);
                s.readout.pending = false;
                s.timings.readout_ms = Some(ms);
            }
        }
        Event::TrajectoryDone {
            generation,
            result,
            ms,
        } => {
            if generation == s.point_gen {
                s.trajectory.value = Some(result);
                s.trajectory.pending = false;
                s.timings.trajectory_ms = Some(ms);
            }
        }
        Event::PresetList(entries) => {
            if let Overlay::Picker(p) = &mut s.overlay {
                let keep = p.selected_entry().map(|e| e.name.clone());
                p.entries = entries;
                if !keep.is_some_and(|n| p.select_name(&n)) {
                    p.selected = 0;
                }
            }
        }
        Event::PresetLoaded(Ok((name, scenario))) => {
            let size = s.size;
            let (interactive, progressive) = (s.interactive, s.progressive);
            let (cg, pg, timings, seq) = (s.chart_gen, s.point_gen, s.timings, s.message_seq);
            let mut n = State::new(scenario, &name, size);
            n.preset_source = s.loading.take().unwrap_or(name.clone());
            // A load is an undoable step: undo returns to the scenario as it was.
            n.history = std::mem::take(&mut s.history);
            n.history.redo.clear();
            push_undo(
                &mut n,
                Step {
                    scenario: s.scenario.clone(),
                    origin: Some(Box::new(s.origin())),
                },
            );
            n.interactive = interactive;
            n.progressive = progressive;
            n.chart_gen = cg;
            n.curves_gen = s.curves_gen;
            n.full_point_ms = s.full_point_ms;
            n.point_gen = pg;
            n.timings = timings;
            n.message_seq = seq;
            n.log = std::mem::take(&mut s.log);
            n.settings = s.settings;
            // Keep the old pictures visible (marked stale) until the new ones arrive.
            n.chart.value = s.chart.value.take();
            n.curves.value = s.curves.value.take();
            n.readout.value = s.readout.value.take();
            n.trajectory.value = s.trajectory.value.take();
            info(&mut n, format!("loaded preset {name}"));
            let (n, c) = start(n);
            return (n, c);
        }
        Event::PresetLoaded(Err(e)) => {
            s.loading = None;
            // A load error too long for the status line (a preset parse error) opens the log
            // at its end; any key closes it.
            let room = (s.size.0 as usize).saturating_sub(STATUS_HEAD);
            if e.chars().count() + 2 > room && s.overlay == Overlay::None {
                s.overlay = Overlay::Messages { first: usize::MAX };
            }
            error(&mut s, e)
        }
        Event::Saved(Ok(path)) => {
            s.overlay = Overlay::None;
            if let Some(saved) = s.saving.take() {
                s.saved = saved;
            }
            info(&mut s, format!("saved {path}"));
            match s.after_save.take() {
                Some(AfterSave::Quit) => quit(&mut s, &mut cmds),
                Some(AfterSave::Load(name)) => load(&mut s, name, &mut cmds),
                None => {}
            }
        }
        Event::Saved(Err(e)) => {
            s.overlay = Overlay::None;
            s.saving = None;
            let then = match s.after_save.take() {
                Some(AfterSave::Quit) => " (not quitting)",
                Some(AfterSave::Load(_)) => " (preset not loaded)",
                None => "",
            };
            error(&mut s, format!("{e}{then}"));
        }
        Event::SaveExists(path) => s.overlay = Overlay::ConfirmOverwrite { path },
        Event::MessageExpired(id) => {
            if s.message.as_ref().is_some_and(|m| m.id == id) {
                s.message = None;
            }
        }
        Event::Exported(Ok(paths)) => {
            s.overlay = Overlay::None;
            info(&mut s, format!("exported {}", paths.join(", ")));
        }
        Event::Exported(Err(e)) => {
            s.overlay = Overlay::None;
            error(&mut s, format!("export failed: {e}"));
        }
        Event::ExportExists(paths) => s.overlay = Overlay::ConfirmExport { paths },
        Event::Resumed => info(&mut s, "resumed"),
        Event::SuspendRefused => error(&mut s, "Ctrl-Z: this terminal cannot suspend"),
        Event::Notice(text) => info(&mut s, text),
        Event::Configure { settings, problems } => {
            s.settings = settings;
            for p in &problems {
                error(&mut s, p.clone());
            }
            if problems.len() > 1 {
                let n = problems.len();
                error(
                    &mut s,
                    format!("config: {n} problems, their keys use defaults (! lists them)"),
                );
            }
        }
        Event::Hangup => {
            s.quit = true;
            cmds.push(Command::Quit);
        }
    }
    (s, cmds)
}
