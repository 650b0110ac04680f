//! A served session's work budget: the explorer's [`Engine`] wrapped so that a chart grid
//! larger than [`SERVED_MAX_GRID_POINTS`], a trajectory costlier than
//! [`SERVED_MAX_TRAJECTORY_STEPS`] (or longer than [`SERVED_MAX_PERIODS`]) and transition
//! curves costlier than [`SERVED_MAX_CURVES_STEPS`] are refused with a message naming the
//! limit (shown in the chart or trajectory pane, or the chart's legend), before any work: one
//! session's edits (`chart.grid=[2000,2000]`, `body.c_psi=1000`) cost at most what the
//! server allows, whatever they are.

use super::limits::{
    SERVED_MAX_CURVES_STEPS, SERVED_MAX_GRID_POINTS, SERVED_MAX_PERIODS,
    SERVED_MAX_TRAJECTORY_STEPS,
};
use crate::analysis::curves::curves_cost;
use crate::analysis::response::simulate_steps;
use crate::app::scenario::Scenario;
use crate::app::tui::engine::{
    CURVE_SAMPLES, ChartData, ChartRequest, CurveSample, Engine, JobError, Progress, Readout,
    SAMPLES_PER_PERIOD, TrajectoryData,
};
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

/// An engine that refuses work beyond the served sessions' budget and passes the rest on.
pub struct Budgeted {
    inner: Arc<dyn Engine>,
}

impl Budgeted {
    /// `inner` within the budget.
    pub fn new(inner: Arc<dyn Engine>) -> Self {
        Self { inner }
    }
}

/// Why a chart of `n_delta` x `n_epsilon` points is refused, if it is.
pub fn chart_refusal(n_delta: usize, n_epsilon: usize) -> Option<String> {
    let points = n_delta.saturating_mul(n_epsilon);
    (points > SERVED_MAX_GRID_POINTS).then(|| {
        format!(
            "over this server's budget: chart.grid {n_delta}x{n_epsilon} is {points} points, \
             at most {SERVED_MAX_GRID_POINTS} (e.g. 400x250)"
        )
    })
}

/// The RK4 steps of the two linear trajectories (homogeneous and forced) at (x, y):
/// [`simulate_steps`] of each.
pub fn trajectory_steps(scenario: &Scenario, x: f64, y: f64) -> Result<f64, String> {
    let plane = crate::app::axes::Plane::new(scenario).map_err(|e| e.to_string())?;
    let pe = plane.equation_at(x, y).map_err(|e| e.to_string())?;
    let periods = scenario.trajectory.periods;
    Ok(2.0 * simulate_steps(&pe.equation, periods, SAMPLES_PER_PERIOD))
}

/// Why the trajectory at (x, y) is refused, if it is.
pub fn trajectory_refusal(scenario: &Scenario, x: f64, y: f64) -> Option<String> {
    let periods = scenario.trajectory.periods;
    if periods > SERVED_MAX_PERIODS {
        return Some(format!(
            "over this server's budget: trajectory.periods {periods}, at most \
             {SERVED_MAX_PERIODS}"
        ));
    }
    // An error here is the engine's to report (it finds the same one).
    let steps = trajectory_steps(scenario, x, y).ok()?;
    (steps > SERVED_MAX_TRAJECTORY_STEPS as f64).then(|| {
        format!(
            "over this server's budget: {steps:.1e} integration steps, at most \
             {SERVED_MAX_TRAJECTORY_STEPS:.0e} (a stiff point: lower body.c_psi, xi_bar or \
             trajectory.periods)"
        )
    })
}

/// Why the transition curves of tongues 0 ..= `n_max` are refused, if they are (by their
/// a-priori cost).
pub fn curves_refusal(scenario: &Scenario, n_max: u32) -> Option<String> {
    // An error here is the engine's to report (it finds the same one).
    let plane = crate::app::axes::Plane::new(scenario).ok()?;
    let eps_max = scenario.chart.epsilon[1];
    if eps_max <= 0.0 || !plane.has_curves() {
        return None;
    }
    let cost = curves_cost(plane.source(), eps_max, CURVE_SAMPLES, n_max);
    (cost > SERVED_MAX_CURVES_STEPS).then(|| {
        format!(
            "over this server's budget: {cost:.1e} steps, at most {SERVED_MAX_CURVES_STEPS:.0e} \
             (lower body.c_psi or the window's epsilon)"
        )
    })
}

impl Engine for Budgeted {
    fn chart(
        &self,
        req: &ChartRequest,
        cancel: &AtomicBool,
        progress: Option<Progress<'_>>,
    ) -> Result<ChartData, JobError> {
        // The scenario's grid, not only this pass's (a progressive chart's coarse pass first).
        let [nd, ne] = req.scenario.chart.grid;
        if let Some(why) =
            chart_refusal(nd, ne).or_else(|| chart_refusal(req.n_delta, req.n_epsilon))
        {
            return Err(JobError::Failed(why));
        }
        self.inner.chart(req, cancel, progress)
    }

    fn curves(&self, scenario: &Scenario, n_max: u32) -> Result<Vec<CurveSample>, String> {
        if let Some(why) = curves_refusal(scenario, n_max) {
            return Err(why);
        }
        self.inner.curves(scenario, n_max)
    }

    fn readout(&self, scenario: &Scenario, delta: f64, epsilon: f64) -> Result<Readout, String> {
        self.inner.readout(scenario, delta, epsilon)
    }

    fn trajectory(
        &self,
        scenario: &Scenario,
        delta: f64,
        epsilon: f64,
    ) -> Result<TrajectoryData, String> {
        if let Some(why) = trajectory_refusal(scenario, delta, epsilon) {
            return Err(why);
        }
        self.inner.trajectory(scenario, delta, epsilon)
    }

    fn trajectory_cancellable(
        &self,
        scenario: &Scenario,
        delta: f64,
        epsilon: f64,
        cancel: &AtomicBool,
    ) -> Result<TrajectoryData, JobError> {
        if let Some(why) = trajectory_refusal(scenario, delta, epsilon) {
            return Err(JobError::Failed(why));
        }
        self.inner
            .trajectory_cancellable(scenario, delta, epsilon, cancel)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::app::tui::engine::AnalysisEngine;

    fn scenario(sets: &[(&str, &str)]) -> Scenario {
        let s = crate::app::preset::load("default").expect("default preset");
        let sets: Vec<String> = sets.iter().map(|(k, v)| format!("{k}={v}")).collect();
        crate::app::preset::apply_set(&s, &sets).unwrap()
    }

    #[test]
    fn large_grids_are_refused_before_any_work() {
        let e = Budgeted::new(Arc::new(AnalysisEngine));
        let s = scenario(&[]);
        let never = AtomicBool::new(false);
        let req = ChartRequest {
            scenario: s.clone(),
            n_delta: 2000,
            n_epsilon: 2000,
        };
        match e.chart(&req, &never, None) {
            Err(JobError::Failed(m)) => {
                assert!(m.contains("chart.grid 2000x2000 is 4000000 points"), "{m}")
            }
            other => panic!("{:?}", other.map(|c| c.n_delta)),
        }
        assert!(chart_refusal(400, 250).is_none());
        assert!(chart_refusal(401, 250).is_some());
        assert!(chart_refusal(usize::MAX, usize::MAX).is_some());
        let small = ChartRequest {
            n_delta: 5,
            n_epsilon: 4,
            ..req
        };
        assert_eq!(e.chart(&small, &never, None).unwrap().points.len(), 20);
    }

    #[test]
    fn a_stiff_trajectory_is_refused_a_normal_one_computed() {
        let e = Budgeted::new(Arc::new(AnalysisEngine));
        let s = scenario(&[]);
        let (x, y) = (s.cursor.delta, s.cursor.epsilon);
        let steps = trajectory_steps(&s, x, y).unwrap();
        assert!(steps < 1e5, "{steps}");
        assert!(e.trajectory(&s, x, y).is_ok());
        let stiff = scenario(&[("body.c_psi", "1000")]);
        let steps = trajectory_steps(&stiff, x, y).unwrap();
        assert!(steps > 1e8, "{steps}");
        let m = e.trajectory(&stiff, x, y).unwrap_err();
        assert!(m.contains("budget"), "{m}");
        let long = scenario(&[("trajectory.periods", "5000")]);
        let m = e.trajectory(&long, x, y).unwrap_err();
        assert!(m.contains("periods 5000, at most 400"), "{m}");
    }

    #[test]
    fn strongly_damped_curves_are_refused_the_presets_computed() {
        use crate::app::tui::engine::curves_n_max;
        let e = Budgeted::new(Arc::new(AnalysisEngine));
        // Every built-in preset's curves are within the budget (by the same estimate).
        for name in crate::app::preset::builtin_names() {
            let s = crate::app::preset::load(name).unwrap();
            assert_eq!(curves_refusal(&s, curves_n_max(&s)), None, "{name}");
        }
        let s = scenario(&[]);
        assert!(!e.curves(&s, 2).unwrap().is_empty());
        let stiff = scenario(&[("body.c_psi", "1")]);
        let m = e.curves(&stiff, curves_n_max(&stiff)).unwrap_err();
        assert!(
            m.contains("over this server's budget") && m.contains("at most 3e8"),
            "{m}"
        );
        // The first stage (tongues 0..=2) is refused too: no work at all.
        assert!(e.curves(&stiff, 2).is_err());
    }

    #[test]
    fn the_cancel_flag_reaches_the_engine_after_the_budget() {
        let e = Budgeted::new(Arc::new(AnalysisEngine));
        let s = scenario(&[]);
        let (x, y) = (s.cursor.delta, s.cursor.epsilon);
        let set = AtomicBool::new(true);
        assert_eq!(
            e.trajectory_cancellable(&s, x, y, &set).err(),
            Some(JobError::Cancelled)
        );
        let never = AtomicBool::new(false);
        assert!(e.trajectory_cancellable(&s, x, y, &never).is_ok());
        // Refused before any work, flag or not.
        let stiff = scenario(&[("body.c_psi", "1000")]);
        match e.trajectory_cancellable(&stiff, x, y, &set) {
            Err(JobError::Failed(m)) => assert!(m.contains("budget"), "{m}"),
            other => panic!("{:?}", other.map(|_| ())),
        }
    }
}
