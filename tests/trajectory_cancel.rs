//! Trajectory jobs stop midway when cancelled: the linear runs (`analysis::response::
//! simulate_cancellable`), the full nonlinear sleigh (`nonlinear_cancellable`, Dopri5) and
//! the engine's trajectory job that runs both. A stiff roll (large C_psi) takes seconds; set
//! while it runs, the flag ends it with `Cancelled` instead of a result. Without the flag the
//! cancellable forms give exactly the results of the plain ones. Through a served session's
//! runtime (its budget and quiet period): a new trajectory job (a field changed) or the end of
//! the session stops the running one, counted as cancelled, and it reports nothing. (No timing
//! assertions: the time from the flag to the return is printed.)

use sleigh_roll::analysis::response::{
    ResponseModel, nonlinear, nonlinear_cancellable, simulate, simulate_cancellable,
};
use sleigh_roll::app::axes::Plane;
use sleigh_roll::app::scenario::Scenario;
use sleigh_roll::app::serve::SESSION_WORKERS;
use sleigh_roll::app::serve::budget::Budgeted;
use sleigh_roll::app::storage::Storage;
use sleigh_roll::app::tui::engine::{
    AnalysisEngine, ChartData, ChartRequest, CurveSample, Engine, JobError, Progress, Readout,
    SAMPLES_PER_PERIOD, TrajectoryData,
};
use sleigh_roll::app::tui::update::{Command, Event};
use sleigh_roll::app::tui::worker::{Runtime, WorkerOptions};
use sleigh_roll::model::ModelError;
use sleigh_roll::numerics::ode::OdeError;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, mpsc};
use std::time::{Duration, Instant};

/// The default preset (sleigh mode) with these overrides.
fn scenario(sets: &[&str]) -> Scenario {
    let s = sleigh_roll::app::preset::load("default").unwrap();
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    sleigh_roll::app::preset::apply_set(&s, &sets).unwrap()
}

/// A stiff roll: C_psi = 10 (the default preset has 0.01), a trajectory of seconds.
const STIFF: &[&str] = &["body.c_psi=10"];

#[test]
fn without_the_flag_the_cancellable_runs_give_the_same_numbers() {
    let s = scenario(&[]);
    let pe = Plane::new(&s)
        .unwrap()
        .equation_at(s.cursor.delta, s.cursor.epsilon)
        .unwrap();
    let never = AtomicBool::new(false);
    let t = &s.trajectory;
    for m in [ResponseModel::Homogeneous, ResponseModel::Forced] {
        let plain = simulate(&pe.equation, m, t.psi0, t.psidot0, t.periods, 64);
        let c = simulate_cancellable(&pe.equation, m, (t.psi0, t.psidot0), t.periods, 64, &never)
            .unwrap();
        assert_eq!(plain, c);
        assert_eq!(plain.tau.len(), t.periods as usize * 64 + 1);
    }
    let body = s.body().unwrap();
    let p = pe.physical.as_ref().expect("sleigh mode");
    let plain = nonlinear(&body, p, t.psi0, t.psidot0, 5, 16).unwrap();
    let c = nonlinear_cancellable(&body, p, (t.psi0, t.psidot0), 5, 16, &never).unwrap();
    assert_eq!(plain.roll, c.roll);
    assert_eq!((plain.u, plain.t), (c.u, c.t));
}

#[test]
fn a_set_flag_stops_each_run_at_its_first_check() {
    let s = scenario(STIFF);
    let pe = Plane::new(&s)
        .unwrap()
        .equation_at(s.cursor.delta, s.cursor.epsilon)
        .unwrap();
    let set = AtomicBool::new(true);
    let t = &s.trajectory;
    let r = simulate_cancellable(
        &pe.equation,
        ResponseModel::Forced,
        (t.psi0, t.psidot0),
        t.periods,
        SAMPLES_PER_PERIOD,
        &set,
    );
    assert!(r.is_err(), "not cancelled");
    let body = s.body().unwrap();
    let p = pe.physical.as_ref().unwrap();
    match nonlinear_cancellable(&body, p, (t.psi0, t.psidot0), t.periods, 64, &set) {
        Err(ModelError::Ode(OdeError::Cancelled { t })) => {
            // Stopped at the first check (64 Dopri5 steps), within the first of 20 periods.
            assert!(t < std::f64::consts::PI / p.gait.omega, "{t}")
        }
        other => panic!("{:?}", other.map(|n| n.t.len())),
    }
}

/// Run the engine's trajectory job on a thread; set the flag once it has worked `after`;
/// (the result, the time from the flag to the return).
fn cancel_after(s: &Scenario, after: Duration) -> (Result<usize, JobError>, Duration) {
    let cancel = AtomicBool::new(false);
    std::thread::scope(|scope| {
        let job = scope.spawn(|| {
            AnalysisEngine
                .trajectory_cancellable(s, s.cursor.delta, s.cursor.epsilon, &cancel)
                .map(|t| t.forced.map_or(0, |f| f.tau.len()))
        });
        std::thread::sleep(after);
        let at = Instant::now();
        cancel.store(true, Ordering::Relaxed);
        let r = job.join().unwrap();
        (r, at.elapsed())
    })
}

#[test]
fn a_stiff_trajectory_job_is_cancelled_midway_and_runs_to_the_end_without_the_flag() {
    let s = scenario(STIFF);
    // Uncancelled it finishes: linear runs of the full length and the nonlinear sleigh.
    let t0 = Instant::now();
    let full = AnalysisEngine
        .trajectory(&s, s.cursor.delta, s.cursor.epsilon)
        .unwrap();
    let took = t0.elapsed();
    let n = s.trajectory.periods as usize * SAMPLES_PER_PERIOD + 1;
    assert_eq!(full.forced.as_ref().unwrap().tau.len(), n);
    assert!(full.nonlinear.as_ref().unwrap().is_ok());
    // Cancelled after a tenth of that (the linear runs, then the nonlinear one, midway).
    let mut latencies = Vec::new();
    for frac in [0.1, 0.5] {
        let (r, latency) = cancel_after(&s, took.mul_f64(frac));
        assert_eq!(r, Err(JobError::Cancelled), "at {frac} of {took:?}");
        latencies.push(latency);
    }
    eprintln!(
        "C_psi = 10 trajectory job: {took:?} to the end; cancelled at 10% and 50%, it \
         returned {latencies:?} after the flag (load {})",
        std::fs::read_to_string("/proc/loadavg")
            .unwrap_or_default()
            .trim()
    );
}

/// The served sessions' engine (the server's budget around the analysis) with counters of the
/// trajectory jobs that started, ended cancelled and ran to the end.
#[derive(Default)]
struct Counting {
    started: AtomicUsize,
    cancelled: AtomicUsize,
    finished: AtomicUsize,
}

struct Counted(Arc<Counting>, Budgeted);

impl Engine for Counted {
    fn chart(
        &self,
        req: &ChartRequest,
        cancel: &AtomicBool,
        p: Option<Progress<'_>>,
    ) -> Result<ChartData, JobError> {
        self.1.chart(req, cancel, p)
    }
    fn curves(&self, s: &Scenario, n_max: u32) -> Result<Vec<CurveSample>, String> {
        self.1.curves(s, n_max)
    }
    fn readout(&self, s: &Scenario, d: f64, e: f64) -> Result<Readout, String> {
        self.1.readout(s, d, e)
    }
    fn trajectory(&self, s: &Scenario, d: f64, e: f64) -> Result<TrajectoryData, String> {
        self.1.trajectory(s, d, e)
    }
    fn trajectory_cancellable(
        &self,
        s: &Scenario,
        d: f64,
        e: f64,
        cancel: &AtomicBool,
    ) -> Result<TrajectoryData, JobError> {
        self.0.started.fetch_add(1, Ordering::SeqCst);
        let r = self.1.trajectory_cancellable(s, d, e, cancel);
        let n = match r {
            Err(JobError::Cancelled) => &self.0.cancelled,
            _ => &self.0.finished,
        };
        n.fetch_add(1, Ordering::SeqCst);
        r
    }
}

/// A runtime as a served session has it (the budget, the trajectory quiet period).
fn served_runtime() -> (Arc<Counting>, Runtime, mpsc::Receiver<Event>) {
    let counts = Arc::new(Counting::default());
    let engine = Counted(counts.clone(), Budgeted::new(Arc::new(AnalysisEngine)));
    let (tx, rx) = mpsc::channel();
    let options = WorkerOptions {
        trajectory_quiet: SESSION_WORKERS.trajectory_quiet,
        thread_start: None,
    };
    let rt = Runtime::with_options(Arc::new(engine), tx, Storage::Local, options);
    (counts, rt, rx)
}

fn trajectory_job(generation: u64, s: &Scenario) -> Command {
    Command::Trajectory {
        generation,
        scenario: s.clone(),
        delta: s.cursor.delta,
        epsilon: s.cursor.epsilon,
    }
}

/// Wait until `f` holds (60 s at most: a loaded machine).
fn wait_until(f: impl Fn() -> bool) -> bool {
    let t0 = Instant::now();
    while t0.elapsed() < Duration::from_secs(60) {
        if f() {
            return true;
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    false
}

#[test]
fn a_field_change_cancels_the_running_trajectory_of_a_served_session() {
    let (counts, rt, rx) = served_runtime();
    let stiff = scenario(STIFF);
    // Within the server's budget (the linear runs' steps): it is computed, for seconds.
    assert!(
        sleigh_roll::app::serve::budget::trajectory_refusal(
            &stiff,
            stiff.cursor.delta,
            stiff.cursor.epsilon
        )
        .is_none()
    );
    rt.dispatch(trajectory_job(1, &stiff));
    assert!(wait_until(|| counts.started.load(Ordering::SeqCst) == 1));
    std::thread::sleep(Duration::from_millis(150));
    // The user edits C_psi back: a new job for the new scenario.
    let edited = scenario(&[]);
    let at = Instant::now();
    rt.dispatch(trajectory_job(2, &edited));
    assert!(
        wait_until(|| counts.cancelled.load(Ordering::SeqCst) == 1),
        "the stiff job was not cancelled"
    );
    let latency = at.elapsed();
    // Only the new job's result arrives.
    let mut done = Vec::new();
    while !done.contains(&2) {
        match rx.recv_timeout(Duration::from_secs(60)) {
            Ok(Event::TrajectoryDone {
                generation, result, ..
            }) => {
                assert!(result.is_ok(), "{:?}", result.err());
                done.push(generation);
            }
            Ok(_) => {}
            Err(e) => panic!("no result: {e}"),
        }
    }
    assert_eq!(done, [2], "the cancelled job reported");
    assert_eq!(counts.started.load(Ordering::SeqCst), 2);
    assert_eq!(
        counts.finished.load(Ordering::SeqCst),
        1,
        "only the new job finished"
    );
    eprintln!(
        "field change: the stiff job stopped {latency:?} after the new one was dispatched \
         (load {})",
        std::fs::read_to_string("/proc/loadavg")
            .unwrap_or_default()
            .trim()
    );
}

#[test]
fn the_end_of_a_served_session_cancels_its_running_trajectory() {
    let (counts, rt, rx) = served_runtime();
    rt.dispatch(trajectory_job(1, &scenario(STIFF)));
    assert!(wait_until(|| counts.started.load(Ordering::SeqCst) == 1));
    std::thread::sleep(Duration::from_millis(150));
    // The session ends (q, a hang-up, the server's shutdown): its runtime is dropped.
    let at = Instant::now();
    drop(rt);
    assert!(
        wait_until(|| counts.cancelled.load(Ordering::SeqCst) == 1),
        "the job ran on after its session"
    );
    let latency = at.elapsed();
    assert_eq!(counts.finished.load(Ordering::SeqCst), 0);
    assert!(
        !rx.try_iter()
            .any(|e| matches!(e, Event::TrajectoryDone { .. })),
        "a result after the end"
    );
    eprintln!(
        "session end: the stiff job stopped {latency:?} after the runtime was dropped (load {})",
        std::fs::read_to_string("/proc/loadavg")
            .unwrap_or_default()
            .trim()
    );
}
