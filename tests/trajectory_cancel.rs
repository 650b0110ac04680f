//! Trajectory jobs stop midway when cancelled: the linear runs (`analysis::response::
//! simulate_cancellable`), the full nonlinear sleigh (`nonlinear_cancellable`, Dopri5) and
//! the engine's trajectory job that runs both. A stiff roll (large C_psi) takes seconds; set
//! while it runs, the flag ends it with `Cancelled` instead of a result. Without the flag the
//! cancellable forms give exactly the results of the plain ones. (No timing assertions: the
//! time from the flag to the return is printed.)

use sleigh_roll::analysis::response::{
    ResponseModel, nonlinear, nonlinear_cancellable, simulate, simulate_cancellable,
};
use sleigh_roll::app::axes::Plane;
use sleigh_roll::app::scenario::Scenario;
use sleigh_roll::app::tui::engine::{AnalysisEngine, Engine, JobError, SAMPLES_PER_PERIOD};
use sleigh_roll::model::ModelError;
use sleigh_roll::numerics::ode::OdeError;
use std::sync::atomic::{AtomicBool, Ordering};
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
