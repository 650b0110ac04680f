//! The background runtime: a burst of cursor moves runs at most a couple of jobs and the newest
//! wins; a superseded chart sweep is cancelled; with a trajectory quiet period (served
//! sessions) a moving cursor's trajectories are coalesced into the resting cursor's.

use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};
use sleigh_roll::app::scenario::Scenario;
use sleigh_roll::app::storage::Storage;
use sleigh_roll::app::tui::engine::{
    ChartData, ChartRequest, CurveSample, Engine, JobError, Progress, Readout, SyntheticEngine,
    TrajectoryData,
};
use sleigh_roll::app::tui::state::State;
use sleigh_roll::app::tui::update::{Command, Event, start, update};
use sleigh_roll::app::tui::worker::{Runtime, WorkerOptions};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::mpsc;
use std::time::{Duration, Instant};

#[derive(Default)]
struct Slow {
    readouts: AtomicUsize,
    charts_started: AtomicUsize,
    charts_cancelled: AtomicUsize,
    curves_calls: std::sync::Mutex<Vec<u32>>,
}

impl Engine for Slow {
    fn chart(
        &self,
        req: &ChartRequest,
        cancel: &AtomicBool,
        p: Option<Progress<'_>>,
    ) -> Result<ChartData, JobError> {
        self.charts_started.fetch_add(1, Ordering::SeqCst);
        let t0 = Instant::now();
        while t0.elapsed() < Duration::from_millis(150) {
            if cancel.load(Ordering::Relaxed) {
                self.charts_cancelled.fetch_add(1, Ordering::SeqCst);
                return Err(JobError::Cancelled);
            }
            std::thread::sleep(Duration::from_millis(1));
        }
        SyntheticEngine.chart(req, cancel, p)
    }
    fn curves(&self, s: &Scenario, n_max: u32) -> Result<Vec<CurveSample>, String> {
        self.curves_calls.lock().unwrap().push(n_max);
        std::thread::sleep(Duration::from_millis(80));
        SyntheticEngine.curves(s, n_max)
    }
    fn readout(&self, s: &Scenario, d: f64, e: f64) -> Result<Readout, String> {
        self.readouts.fetch_add(1, Ordering::SeqCst);
        std::thread::sleep(Duration::from_millis(30));
        SyntheticEngine.readout(s, d, e)
    }
    fn trajectory(&self, s: &Scenario, d: f64, e: f64) -> Result<TrajectoryData, String> {
        SyntheticEngine.trajectory(s, d, e)
    }
}

#[test]
fn a_burst_of_cursor_moves_is_coalesced_and_the_newest_wins() {
    let engine = Arc::new(Slow::default());
    let (tx, rx) = mpsc::channel();
    let rt = Runtime::new(engine.clone(), tx);
    let s = Scenario::default();
    for g in 1..=50u64 {
        rt.dispatch(Command::Readout {
            generation: g,
            scenario: s.clone(),
            delta: 0.5 + g as f64 * 1e-3,
            epsilon: 0.1,
        });
    }
    let mut last = 0;
    let deadline = Instant::now() + Duration::from_secs(5);
    while last != 50 && Instant::now() < deadline {
        if let Ok(Event::ReadoutDone { generation, .. }) =
            rx.recv_timeout(Duration::from_millis(500))
        {
            last = generation;
        }
    }
    assert_eq!(last, 50, "the newest request is computed");
    let n = engine.readouts.load(Ordering::SeqCst);
    assert!(
        n <= 3,
        "{n} readouts computed for 50 moves (at most running + newest)"
    );
}

#[test]
fn a_superseded_chart_sweep_is_cancelled() {
    let engine = Arc::new(Slow::default());
    let (tx, rx) = mpsc::channel();
    let rt = Runtime::new(engine.clone(), tx);
    let mut s = Scenario::default();
    s.chart.grid = [20, 10];
    rt.dispatch(Command::Chart {
        generation: 1,
        scenario: s.clone(),
        progressive: false,
    });
    std::thread::sleep(Duration::from_millis(20));
    rt.dispatch(Command::Chart {
        generation: 2,
        scenario: s.clone(),
        progressive: false,
    });
    let mut done = Vec::new();
    let deadline = Instant::now() + Duration::from_secs(5);
    while !done.contains(&2) && Instant::now() < deadline {
        if let Ok(Event::ChartDone { generation, .. }) = rx.recv_timeout(Duration::from_millis(500))
        {
            done.push(generation);
        }
    }
    assert_eq!(done, vec![2], "generation 1 never reports");
    assert_eq!(engine.charts_cancelled.load(Ordering::SeqCst), 1);
    assert_eq!(engine.charts_started.load(Ordering::SeqCst), 2);
}

#[test]
fn progressive_charts_send_a_coarse_pass_first() {
    let (tx, rx) = mpsc::channel();
    let rt = Runtime::new(Arc::new(SyntheticEngine), tx);
    let s = Scenario::default(); // 200 x 100
    rt.dispatch(Command::Chart {
        generation: 7,
        scenario: s,
        progressive: true,
    });
    let mut passes = Vec::new();
    let deadline = Instant::now() + Duration::from_secs(5);
    while passes.len() < 2 && Instant::now() < deadline {
        if let Ok(Event::ChartDone {
            generation: 7,
            coarse,
            result,
            ..
        }) = rx.recv_timeout(Duration::from_millis(500))
        {
            let c = result.unwrap();
            passes.push((coarse, c.n_delta, c.n_epsilon));
        }
    }
    assert_eq!(passes, vec![(true, 50, 25), (false, 200, 100)]);
}

struct Panicky;

impl Engine for Panicky {
    fn chart(
        &self,
        _: &ChartRequest,
        _: &AtomicBool,
        _: Option<Progress<'_>>,
    ) -> Result<ChartData, JobError> {
        panic!("boom (expected in this test)")
    }
    fn curves(&self, _: &Scenario, _: u32) -> Result<Vec<CurveSample>, String> {
        Ok(Vec::new())
    }
    fn readout(&self, _: &Scenario, _: f64, _: f64) -> Result<Readout, String> {
        panic!("boom (expected in this test)")
    }
    fn trajectory(&self, s: &Scenario, d: f64, e: f64) -> Result<TrajectoryData, String> {
        SyntheticEngine.trajectory(s, d, e)
    }
}

#[test]
fn a_panicking_job_is_reported_and_the_worker_survives() {
    let (tx, rx) = mpsc::channel();
    let rt = Runtime::new(Arc::new(Panicky), tx);
    let s = Scenario::default();
    for g in [1u64, 2] {
        rt.dispatch(Command::Readout {
            generation: g,
            scenario: s.clone(),
            delta: 0.5,
            epsilon: 0.1,
        });
        let ev = rx
            .recv_timeout(Duration::from_secs(5))
            .expect("a result, not a hang");
        match ev {
            Event::ReadoutDone {
                generation,
                result: Err(e),
                ..
            } => {
                assert_eq!(generation, g);
                assert!(e.contains("internal error"));
            }
            other => panic!("unexpected {other:?}"),
        }
    }
}

fn curves_events(rx: &mpsc::Receiver<Event>, until_gen: u64) -> Vec<(u64, bool)> {
    let mut out = Vec::new();
    let deadline = Instant::now() + Duration::from_secs(5);
    while !out.contains(&(until_gen, false)) && Instant::now() < deadline {
        if let Ok(Event::CurvesDone {
            generation,
            partial,
            result,
        }) = rx.recv_timeout(Duration::from_millis(500))
        {
            assert!(result.is_ok());
            out.push((generation, partial));
        }
    }
    out
}

#[test]
fn a_burst_of_curves_jobs_is_debounced_to_the_newest() {
    // Holding a nudge key: 20 scenario changes 10 ms apart; only the last curves job runs.
    let engine = Arc::new(Slow::default());
    let (tx, rx) = mpsc::channel();
    let rt = Runtime::new(engine.clone(), tx);
    let s = Scenario::default(); // window reaches tongue 5: two stages (n <= 2, then n <= 5)
    let n_full = sleigh_roll::app::tui::engine::curves_n_max(&s);
    assert!(n_full > 2);
    for g in 1..=20u64 {
        rt.dispatch(Command::Curves {
            generation: g,
            scenario: s.clone(),
        });
        std::thread::sleep(Duration::from_millis(10));
    }
    let events = curves_events(&rx, 20);
    assert_eq!(events, vec![(20, true), (20, false)]);
    assert_eq!(*engine.curves_calls.lock().unwrap(), vec![2, n_full]);
}

#[test]
fn a_superseded_curves_job_stops_after_its_first_stage() {
    let engine = Arc::new(Slow::default());
    let (tx, rx) = mpsc::channel();
    let rt = Runtime::new(engine.clone(), tx);
    let s = Scenario::default();
    let n_full = sleigh_roll::app::tui::engine::curves_n_max(&s);
    rt.dispatch(Command::Curves {
        generation: 1,
        scenario: s.clone(),
    });
    // Past the quiet period, inside the first stage (80 ms per call here).
    std::thread::sleep(Duration::from_millis(140));
    rt.dispatch(Command::Curves {
        generation: 2,
        scenario: s.clone(),
    });
    let events = curves_events(&rx, 2);
    assert_eq!(events, vec![(1, true), (2, true), (2, false)]);
    // Generation 1 never computed its full stage.
    assert_eq!(*engine.curves_calls.lock().unwrap(), vec![2, 2, n_full]);
}

/// The synthetic engine, counting the trajectories it computes.
#[derive(Default)]
struct CountingTrajectories(AtomicUsize);

impl Engine for CountingTrajectories {
    fn chart(
        &self,
        req: &ChartRequest,
        cancel: &AtomicBool,
        p: Option<Progress<'_>>,
    ) -> Result<ChartData, JobError> {
        SyntheticEngine.chart(req, cancel, p)
    }
    fn curves(&self, s: &Scenario, n_max: u32) -> Result<Vec<CurveSample>, String> {
        SyntheticEngine.curves(s, n_max)
    }
    fn readout(&self, s: &Scenario, d: f64, e: f64) -> Result<Readout, String> {
        SyntheticEngine.readout(s, d, e)
    }
    fn trajectory(&self, s: &Scenario, d: f64, e: f64) -> Result<TrajectoryData, String> {
        self.0.fetch_add(1, Ordering::SeqCst);
        SyntheticEngine.trajectory(s, d, e)
    }
}

/// The explorer's loop on a runtime, without a terminal: apply `ev`, dispatch its commands.
fn step(rt: &Runtime, s: State, ev: Event) -> State {
    let (s, cmds) = update(s, ev);
    for c in cmds {
        rt.dispatch(c);
    }
    s
}

#[test]
fn a_moving_cursor_computes_the_resting_cursors_trajectory_last() {
    // A served session's workers: 20 arrow presses 10 ms apart (a burst), then rest.
    let engine = Arc::new(CountingTrajectories::default());
    let (tx, rx) = mpsc::channel();
    let quiet = Duration::from_millis(200);
    let options = WorkerOptions {
        trajectory_quiet: quiet,
        thread_start: None,
    };
    let rt = Runtime::with_options(engine.clone(), tx, Storage::Local, options);
    let scenario = Scenario::default();
    let (mut s, cmds) = start(State::new(scenario.clone(), "default", (120, 40)));
    for c in cmds {
        rt.dispatch(c);
    }
    let from = s.cursor;
    for _ in 0..20 {
        let right = Event::Key(KeyEvent::new(KeyCode::Right, KeyModifiers::NONE));
        s = step(&rt, s, right);
        // Results that arrive meanwhile are applied, as in the explorer's loop.
        while let Ok(ev) = rx.try_recv() {
            s = step(&rt, s, ev);
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    let to = s.cursor;
    assert!(
        to.0 > from.0 && to.1 == from.1,
        "moved right: {from:?} -> {to:?}"
    );
    let deadline = Instant::now() + Duration::from_secs(10);
    while (s.readout.pending || s.trajectory.pending) && Instant::now() < deadline {
        if let Ok(ev) = rx.recv_timeout(Duration::from_millis(500)) {
            s = step(&rt, s, ev);
        }
    }
    assert!(!s.trajectory.pending && !s.readout.pending, "settled");
    assert_eq!(s.cursor, to, "the cursor rested where the burst left it");
    // What is shown is the resting cursor's: its generation's results, equal to a fresh
    // computation at the final cursor.
    assert_eq!(
        s.trajectory.value,
        Some(SyntheticEngine.trajectory(&scenario, to.0, to.1)),
    );
    assert_eq!(
        s.readout.value,
        Some(SyntheticEngine.readout(&scenario, to.0, to.1)),
    );
    // 21 trajectories asked (the start and 20 moves): the start's at once unless the first
    // move replaced it first, the burst's coalesced into the last (a little slack for a
    // stalled test thread; without coalescing all 21 run).
    let n = engine.0.load(Ordering::SeqCst);
    assert!(
        (1..=4).contains(&n),
        "{n} trajectories computed for 21 asked"
    );
}

#[test]
fn a_move_after_a_rest_does_not_wait_for_the_quiet_period() {
    // Leading edge: the first trajectory starts at once (well inside the 3 s quiet period);
    // the two that follow it at once are a burst: the newer replaces the older unstarted.
    let engine = Arc::new(CountingTrajectories::default());
    let (tx, rx) = mpsc::channel();
    let options = WorkerOptions {
        trajectory_quiet: Duration::from_secs(3),
        thread_start: None,
    };
    let rt = Runtime::with_options(engine.clone(), tx, Storage::Local, options);
    let s = Scenario::default();
    let job = |g: u64| Command::Trajectory {
        generation: g,
        scenario: s.clone(),
        delta: 0.5 + g as f64 * 1e-2,
        epsilon: 0.1,
    };
    let done = |timeout: Duration| match rx.recv_timeout(timeout) {
        Ok(Event::TrajectoryDone { generation, .. }) => Some(generation),
        Ok(other) => panic!("unexpected {other:?}"),
        Err(_) => None,
    };
    rt.dispatch(job(1));
    assert_eq!(
        done(Duration::from_millis(1500)),
        Some(1),
        "started at once"
    );
    rt.dispatch(job(2));
    rt.dispatch(job(3));
    assert_eq!(
        done(Duration::from_secs(10)),
        Some(3),
        "the newest of the burst"
    );
    assert_eq!(
        done(Duration::from_millis(200)),
        None,
        "nothing else reports"
    );
    assert_eq!(engine.0.load(Ordering::SeqCst), 2, "generation 2 never ran");
}
