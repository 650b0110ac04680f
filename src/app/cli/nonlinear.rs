//! The full nonlinear sleigh at a chart point (`eq:full`), sampled like the linear roll
//! responses. A stand-in for `analysis::response::nonlinear` until it lands; same output.

use crate::analysis::response::Trajectory;
use crate::model::ModelError;
use crate::model::body::Body;
use crate::model::inverse::PhysicalPoint;
use crate::model::sleigh::{self, SleighState};
use std::f64::consts::TAU;

/// A nonlinear run: the roll in the linear responses' units plus the planar motion.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct NonlinearTrajectory {
    /// tau = 2 Omega t, psi (rad) and dpsi/dtau.
    pub roll: Trajectory,
    /// Physical time t, s.
    pub t: Vec<f64>,
    /// Forward speed u, m/s.
    pub u: Vec<f64>,
    /// Yaw rate thetadot, rad/s.
    pub theta_dot: Vec<f64>,
}

/// Start on the planar limit cycle of `point` (t = 0 at tau = 0) with psi(0) = `psi0` (rad) and
/// dpsi/dtau(0) = `psidot0`, and integrate `eq:full` adaptively over `periods` periods 2 pi in
/// tau, sampled `samples_per_period` times per period plus the initial point. `body` must carry
/// the point's C_psi.
pub fn simulate(
    body: &Body,
    point: &PhysicalPoint,
    psi0: f64,
    psidot0: f64,
    periods: u32,
    samples_per_period: usize,
) -> Result<NonlinearTrajectory, ModelError> {
    let two_omega = 2.0 * point.gait.omega;
    let spp = samples_per_period.max(1);
    let n = periods as usize * spp;
    let tau: Vec<f64> = (0..=n).map(|k| k as f64 * TAU / spp as f64).collect();
    let t: Vec<f64> = tau.iter().map(|x| x / two_omega).collect();
    let initial = SleighState::on_limit_cycle(
        &point.limit_cycle,
        point.gait.omega,
        psi0,
        psidot0 * two_omega,
    );
    let t_end = *t.last().unwrap_or(&0.0);
    let states = sleigh::simulate(body, point.gait, initial, t_end, &t)?;
    Ok(NonlinearTrajectory {
        roll: Trajectory {
            psi: states.iter().map(|s| s.psi).collect(),
            psi_dot: states.iter().map(|s| s.psi_dot / two_omega).collect(),
            tau,
        },
        u: states.iter().map(|s| s.u).collect(),
        theta_dot: states.iter().map(|s| s.theta_dot).collect(),
        t,
    })
}
