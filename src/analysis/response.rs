//! Roll responses: time series of psi(tau) for the homogeneous and forced Hill equation, and the
//! steady amplitude of the forced response (paper section 3.4, Figs. 6 and 9).

use super::floquet::{self, Class};
use super::hill::HillEquation;
use super::integrate::{rk4_forced, rk4_step_bound};
use std::f64::consts::TAU;

/// A sampled roll trajectory. All three vectors have the same length.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Trajectory {
    /// Nondimensional time tau = 2 Omega t.
    pub tau: Vec<f64>,
    /// Roll angle psi, rad.
    pub psi: Vec<f64>,
    /// d psi / d tau.
    pub psi_dot: Vec<f64>,
}

/// Which linear roll equation a time series solves.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ResponseModel {
    /// `eq:hom_lin`: no forcing.
    Homogeneous,
    /// `eq:non_hom_lin`: with C(tau).
    Forced,
}

/// psi(tau) over `periods` periods 2 pi from (psi0, psidot0) at tau = 0, sampled
/// `samples_per_period` times per period (plus the initial point), by classical RK4 with
/// sub-steps of at most [`rk4_step_bound`]. Non-finite coefficients give an empty trajectory.
pub fn simulate(
    eq: &HillEquation,
    model: ResponseModel,
    psi0: f64,
    psidot0: f64,
    periods: u32,
    samples_per_period: usize,
) -> Trajectory {
    let mut out = Trajectory::default();
    if eq.validate().is_err() || !psi0.is_finite() || !psidot0.is_finite() {
        return out;
    }
    let spp = samples_per_period.max(1);
    let n = periods as usize * spp;
    let dt = TAU / spp as f64;
    let sub = (dt / rk4_step_bound(eq)).ceil().max(1.0) as usize;
    let h = dt / sub as f64;
    let forced = model == ResponseModel::Forced;
    out.tau.reserve(n + 1);
    out.psi.reserve(n + 1);
    out.psi_dot.reserve(n + 1);
    let mut y = [psi0, psidot0];
    out.tau.push(0.0);
    out.psi.push(y[0]);
    out.psi_dot.push(y[1]);
    for k in 0..n {
        y = rk4_forced(eq, forced, k as f64 * dt, y, h, sub, |_, _| {});
        if !(y[0].is_finite() && y[1].is_finite()) {
            break;
        }
        out.tau.push((k + 1) as f64 * dt);
        out.psi.push(y[0]);
        out.psi_dot.push(y[1]);
    }
    out
}

/// The forcing coefficient |C1 / (4 delta - 1)| of `eq:sol_order_e0` (Fig. 7); None at
/// delta = 1/4 where it diverges.
pub fn forcing_coefficient(eq: &HillEquation) -> Option<f64> {
    let d = 4.0 * eq.delta - 1.0;
    let v = (eq.forcing.c1_amplitude() / d).abs();
    (d != 0.0 && v.is_finite()).then_some(v)
}

/// The initial state x0 = (psi, psi') at tau = 0 of the steady forced response: C(tau) has
/// period 4 pi, so the steady state is the 4 pi-periodic solution x0 = (I - M_{4 pi})^{-1} p,
/// where p is the state at 4 pi from rest and M_{4 pi} the homogeneous propagator over 4 pi.
/// None unless the homogeneous equation is asymptotically stable (all |lambda| < 1).
pub fn steady_initial_state(eq: &HillEquation) -> Option<[f64; 2]> {
    if eq.validate().is_err() || floquet::stability(eq).1 != Class::Stable {
        return None;
    }
    let (h, steps) = four_pi_steps(eq);
    let c1 = rk4_forced(eq, false, 0.0, [1.0, 0.0], h, steps, |_, _| {});
    let c2 = rk4_forced(eq, false, 0.0, [0.0, 1.0], h, steps, |_, _| {});
    let p = rk4_forced(eq, true, 0.0, [0.0, 0.0], h, steps, |_, _| {});
    // (I - M) x0 = p with M = [[c1[0], c2[0]], [c1[1], c2[1]]].
    let (a, b, c, d) = (1.0 - c1[0], -c2[0], -c1[1], 1.0 - c2[1]);
    let det = a * d - b * c;
    let x0 = [(d * p[0] - b * p[1]) / det, (a * p[1] - c * p[0]) / det];
    (det != 0.0 && x0[0].is_finite() && x0[1].is_finite()).then_some(x0)
}

fn four_pi_steps(eq: &HillEquation) -> (f64, usize) {
    let steps = (2.0 * TAU / rk4_step_bound(eq)).ceil().max(8.0) as usize;
    (2.0 * TAU / steps as f64, steps)
}

/// Max |psi| (rad) of the steady (4 pi-periodic) forced response (Fig. 9); None when the
/// homogeneous equation is not asymptotically stable. The maximum is refined between RK4 steps
/// by the cubic Hermite interpolant of (psi, psi').
pub fn steady_amplitude(eq: &HillEquation) -> Option<f64> {
    let x0 = steady_initial_state(eq)?;
    let (h, steps) = four_pi_steps(eq);
    let mut best = x0[0].abs();
    let mut prev = x0;
    rk4_forced(eq, true, 0.0, x0, h, steps, |_, y| {
        best = best.max(y[0].abs()).max(hermite_max_abs(prev, y, h));
        prev = y;
    });
    best.is_finite().then_some(best)
}

/// Max |p(s)| over s in [0, 1] of the cubic Hermite interpolant between (psi, psi') states a
/// and b a step h apart (checked at the interior critical points).
fn hermite_max_abs(a: [f64; 2], b: [f64; 2], h: f64) -> f64 {
    // p(s) = c0 + c1 s + c2 s^2 + c3 s^3.
    let (p0, p1, m0, m1) = (a[0], b[0], a[1] * h, b[1] * h);
    let c0 = p0;
    let c1 = m0;
    let c2 = 3.0 * (p1 - p0) - 2.0 * m0 - m1;
    let c3 = 2.0 * (p0 - p1) + m0 + m1;
    let eval = |s: f64| ((c3 * s + c2) * s + c1) * s + c0;
    // p'(s) = c1 + 2 c2 s + 3 c3 s^2 = 0.
    let (qa, qb, qc) = (3.0 * c3, 2.0 * c2, c1);
    let mut best: f64 = 0.0;
    let mut check = |s: f64| {
        if s > 0.0 && s < 1.0 {
            best = best.max(eval(s).abs());
        }
    };
    if qa.abs() < 1e-300 {
        if qb != 0.0 {
            check(-qc / qb);
        }
    } else {
        let disc = qb * qb - 4.0 * qa * qc;
        if disc >= 0.0 {
            let r = disc.sqrt();
            check((-qb + r) / (2.0 * qa));
            check((-qb - r) / (2.0 * qa));
        }
    }
    best
}
