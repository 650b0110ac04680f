//! The full nonlinear reduced equations of the sleigh, `eq:full`, plus the path (x, y, theta):
//!
//! M(psi) etadot + C(psi, psidot, thetadot) eta + G(psi) = Gamma(t, psi),  eta = (u, thetadot, psidot),
//!
//! with the printed matrices (they are right; ERRATA 9 concerns only the Lagrangian's typo), and
//! xdot = u cos theta - v sin theta, ydot = u sin theta + v cos theta, v = b thetadot (`NHC`).
//! Energy: E = -eta^T M eta / 2 + (m - rho_w V) g h cos psi satisfies
//! dE/dt = -C_u u^2 - C_theta thetadot^2 - C_psi psidot^2 + A sin(Omega t) cos(psi) thetadot
//! (the Coriolis terms are exactly the gyroscopic part, eta^T C eta = eta^T Mdot eta / 2 + dissipation).

use super::body::Body;
use super::limit_cycle::{Gait, LimitCycle};
use super::{ModelError, check};
use crate::numerics::ode::{Dopri5Options, dopri5_cancellable, rk4};
use serde::{Deserialize, Serialize};
use std::sync::atomic::AtomicBool;

/// The state of the sleigh (SI units; time t in s).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct SleighState {
    /// Position of B along X_S, m.
    pub x: f64,
    /// Position of B along Y_S, m.
    pub y: f64,
    /// Yaw angle theta, rad.
    pub theta: f64,
    /// Roll angle psi, rad.
    pub psi: f64,
    /// Forward speed u (along X_B), m/s.
    pub u: f64,
    /// Yaw rate thetadot, rad/s.
    pub theta_dot: f64,
    /// Roll rate psidot, rad/s.
    pub psi_dot: f64,
}

impl SleighState {
    /// The state at t = 0 on the planar limit cycle `lc` of a gait with frequency `omega`
    /// (rad/s): u = u_c + alpha_c, thetadot = beta_c, at the origin with theta = 0, plus the
    /// given roll angle psi (rad) and roll rate psi_dot (rad/s, physical time).
    pub fn on_limit_cycle(lc: &LimitCycle, omega: f64, psi: f64, psi_dot: f64) -> Self {
        Self {
            u: lc.u(omega, 0.0),
            theta_dot: lc.theta_dot(omega, 0.0),
            psi,
            psi_dot,
            ..Self::default()
        }
    }

    fn to_array(self) -> [f64; 7] {
        [
            self.x,
            self.y,
            self.theta,
            self.psi,
            self.u,
            self.theta_dot,
            self.psi_dot,
        ]
    }

    fn from_array(a: &[f64; 7]) -> Self {
        Self {
            x: a[0],
            y: a[1],
            theta: a[2],
            psi: a[3],
            u: a[4],
            theta_dot: a[5],
            psi_dot: a[6],
        }
    }

    /// The energy-like function E = -eta^T M(psi) eta / 2 + (m - rho_w V) g h cos psi, J.
    pub fn energy(&self, body: &Body) -> f64 {
        let m = mass_matrix(body, self.psi);
        let eta = [self.u, self.theta_dot, self.psi_dot];
        let mut q = 0.0;
        for i in 0..3 {
            for j in 0..3 {
                q += eta[i] * m[i][j] * eta[j];
            }
        }
        -0.5 * q + body.net_mass() * body.params.gravity * body.params.h * self.psi.cos()
    }
}

/// The mass matrix M(psi) of `eq:full` (kg, kg m, kg m^2 by entry).
pub fn mass_matrix(body: &Body, psi: f64) -> [[f64; 3]; 3] {
    let (s, c) = psi.sin_cos();
    mass_matrix_sc(body, s, c)
}

/// [`mass_matrix`] from (sin psi, cos psi), for callers that already have them (the full
/// model's field evaluates them once per call).
#[inline]
pub fn mass_matrix_sc(body: &Body, s: f64, c: f64) -> [[f64; 3]; 3] {
    let (b, h) = (body.params.b, body.params.h);
    let (mm1, mm2) = (body.m_axial(), body.m_transverse());
    let m12 = mm1 * h * s;
    let m22 = -(mm1 * h * h * s * s + mm2 * b * b + body.i_y * s * s + body.i_z * c * c + body.m55);
    let m23 = -mm2 * b * h * c;
    let m33 = -(body.i_x + body.m44 + mm2 * h * h);
    [[-mm1, m12, 0.0], [m12, m22, m23], [0.0, m23, m33]]
}

/// The Coriolis and centrifugal matrix C(psi, psidot, thetadot) of `eq:full`, including the
/// dissipation on its diagonal.
pub fn coriolis(body: &Body, psi: f64, psi_dot: f64, theta_dot: f64) -> [[f64; 3]; 3] {
    let (s, c) = psi.sin_cos();
    coriolis_sc(body, s, c, psi_dot, theta_dot)
}

/// [`coriolis`] from (sin psi, cos psi) (sin 2 psi = 2 sin psi cos psi).
#[inline]
pub fn coriolis_sc(body: &Body, s: f64, c: f64, psi_dot: f64, theta_dot: f64) -> [[f64; 3]; 3] {
    let s2 = 2.0 * s * c;
    let (b, h) = (body.params.b, body.params.h);
    let p = &body.params;
    let (m, m11, m22) = (body.mass, body.m11, body.m22);
    let (mm1, mm2) = (m + m11, m + m22);
    let x = mm1 * h * h + body.i_y - body.i_z;
    [
        [
            -p.c_u,
            mm2 * b * theta_dot + (2.0 * m + m11 + m22) * h * psi_dot * c,
            0.0,
        ],
        [
            (m11 - m22) * h * psi_dot * c - mm2 * b * theta_dot,
            -p.c_theta - psi_dot * s2 * x,
            mm2 * b * h * psi_dot * s,
        ],
        [-mm1 * h * theta_dot * c, 0.5 * theta_dot * s2 * x, -p.c_psi],
    ]
}

/// The gravity-minus-buoyancy term G(psi) = (0, 0, (m - rho_w V) g h sin psi), N m.
pub fn gravity_term(body: &Body, psi: f64) -> [f64; 3] {
    [
        0.0,
        0.0,
        body.net_mass() * body.params.gravity * body.params.h * psi.sin(),
    ]
}

/// The generalised force Gamma = (0, -A sin(Omega t) cos psi, 0), N m.
pub fn torque(gait: Gait, t: f64, psi: f64) -> [f64; 3] {
    [
        0.0,
        -gait.amplitude * (gait.omega * t).sin() * psi.cos(),
        0.0,
    ]
}

/// Solve the symmetric 3x3 system M x = r (Cramer's rule; M is negative definite here).
#[inline]
fn solve3(m: &[[f64; 3]; 3], r: &[f64; 3]) -> [f64; 3] {
    let det = |a: &[[f64; 3]; 3]| {
        a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1])
            - a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0])
            + a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0])
    };
    let d = det(m);
    let mut x = [0.0; 3];
    for (k, xk) in x.iter_mut().enumerate() {
        let mut a = *m;
        for i in 0..3 {
            a[i][k] = r[i];
        }
        *xk = det(&a) / d;
    }
    x
}

/// etadot = M^-1 (Gamma - C eta - G) of `eq:full` at time t (s), roll angle psi (rad) and
/// eta = (u, thetadot, psidot).
pub fn eta_dot(body: &Body, gait: Gait, t: f64, psi: f64, eta: [f64; 3]) -> [f64; 3] {
    let m = mass_matrix(body, psi);
    let c = coriolis(body, psi, eta[2], eta[1]);
    let g = gravity_term(body, psi);
    let gam = torque(gait, t, psi);
    let mut r = [0.0; 3];
    for i in 0..3 {
        r[i] = gam[i] - g[i] - (c[i][0] * eta[0] + c[i][1] * eta[1] + c[i][2] * eta[2]);
    }
    solve3(&m, &r)
}

fn rhs_full(body: &Body, gait: Gait, t: f64, y: &[f64; 7]) -> [f64; 7] {
    let (theta, psi, u, thd, psd) = (y[2], y[3], y[4], y[5], y[6]);
    let v = body.params.b * thd;
    let (s, c) = theta.sin_cos();
    let ed = eta_dot(body, gait, t, psi, [u, thd, psd]);
    [u * c - v * s, u * s + v * c, thd, psd, ed[0], ed[1], ed[2]]
}

/// Rows 1-2 of `eq:full` at psi = psidot = 0 (the planar sleigh):
/// (m+m11) udot = (m+m22) b thetadot^2 - C_u u,
/// sigma_4 thetaddot = A sin(Omega t) - C_theta thetadot - (m+m22) b u thetadot.
fn rhs_planar(body: &Body, gait: Gait, t: f64, y: &[f64; 7]) -> [f64; 7] {
    let (theta, u, thd) = (y[2], y[4], y[5]);
    let p = &body.params;
    let v = p.b * thd;
    let (s, c) = theta.sin_cos();
    let k = body.m_transverse() * p.b;
    let udot = (k * thd * thd - p.c_u * u) / body.m_axial();
    let thdd =
        (gait.amplitude * (gait.omega * t).sin() - p.c_theta * thd - k * u * thd) / body.sigma4;
    [u * c - v * s, u * s + v * c, thd, 0.0, udot, thdd, 0.0]
}

/// Default tolerances of [`simulate`]: rtol 1e-10, atol 1e-12.
pub fn default_options() -> Dopri5Options {
    Dopri5Options {
        rtol: 1e-10,
        atol: 1e-12,
        ..Dopri5Options::default()
    }
}

fn validate_run(gait: Gait, initial: &SleighState, t_end: f64) -> Result<(), ModelError> {
    check("gait.amplitude", gait.amplitude, "finite", |_| true)?;
    check("gait.omega", gait.omega, "finite", |_| true)?;
    check("t_end", t_end, "> 0 and finite", |v| v > 0.0)?;
    for (f, v) in [
        ("initial.x", initial.x),
        ("initial.y", initial.y),
        ("initial.theta", initial.theta),
        ("initial.psi", initial.psi),
        ("initial.u", initial.u),
        ("initial.theta_dot", initial.theta_dot),
        ("initial.psi_dot", initial.psi_dot),
    ] {
        check(f, v, "finite", |_| true)?;
    }
    Ok(())
}

/// Simulate the full nonlinear sleigh (`eq:full` + path) from t = 0 to `t_end` (s) with
/// adaptive Dormand-Prince 5(4), returning the state at each of `samples` (ascending, in
/// [0, t_end], s). The torque is A sin(Omega t).
pub fn simulate(
    body: &Body,
    gait: Gait,
    initial: SleighState,
    t_end: f64,
    samples: &[f64],
) -> Result<Vec<SleighState>, ModelError> {
    simulate_with(body, gait, initial, t_end, samples, &default_options())
}

/// [`simulate`] with explicit integrator options.
pub fn simulate_with(
    body: &Body,
    gait: Gait,
    initial: SleighState,
    t_end: f64,
    samples: &[f64],
    opts: &Dopri5Options,
) -> Result<Vec<SleighState>, ModelError> {
    simulate_cancellable(
        body,
        gait,
        initial,
        t_end,
        samples,
        opts,
        &AtomicBool::new(false),
    )
}

/// [`simulate_with`] that stops with `ModelError::Ode(OdeError::Cancelled)` soon after
/// `cancel` is set (a served session's trajectory superseded by a newer one).
pub fn simulate_cancellable(
    body: &Body,
    gait: Gait,
    initial: SleighState,
    t_end: f64,
    samples: &[f64],
    opts: &Dopri5Options,
    cancel: &AtomicBool,
) -> Result<Vec<SleighState>, ModelError> {
    adaptive_cancellable(rhs_full, body, gait, initial, t_end, samples, opts, cancel)
}

/// Validate, then integrate `rhs` adaptively from t = 0 and sample it.
fn adaptive(
    rhs: fn(&Body, Gait, f64, &[f64; 7]) -> [f64; 7],
    body: &Body,
    gait: Gait,
    initial: SleighState,
    t_end: f64,
    samples: &[f64],
    opts: &Dopri5Options,
) -> Result<Vec<SleighState>, ModelError> {
    let never = AtomicBool::new(false);
    adaptive_cancellable(rhs, body, gait, initial, t_end, samples, opts, &never)
}

/// [`adaptive`], stopping soon after `cancel` is set.
#[allow(clippy::too_many_arguments)]
fn adaptive_cancellable(
    rhs: fn(&Body, Gait, f64, &[f64; 7]) -> [f64; 7],
    body: &Body,
    gait: Gait,
    initial: SleighState,
    t_end: f64,
    samples: &[f64],
    opts: &Dopri5Options,
    cancel: &AtomicBool,
) -> Result<Vec<SleighState>, ModelError> {
    validate_run(gait, &initial, t_end)?;
    let ys = dopri5_cancellable(
        |t, y| rhs(body, gait, t, y),
        0.0,
        initial.to_array(),
        t_end,
        opts,
        samples,
        cancel,
    )?;
    Ok(ys.iter().map(SleighState::from_array).collect())
}

/// The planar sleigh: rows 1-2 of `eq:full` with psi = psidot = 0 held (the initial psi and
/// psidot are ignored and reported as 0), plus the path. Adaptive, like [`simulate`].
pub fn simulate_planar(
    body: &Body,
    gait: Gait,
    initial: SleighState,
    t_end: f64,
    samples: &[f64],
) -> Result<Vec<SleighState>, ModelError> {
    let y0 = SleighState {
        psi: 0.0,
        psi_dot: 0.0,
        ..initial
    };
    adaptive(
        rhs_planar,
        body,
        gait,
        y0,
        t_end,
        samples,
        &default_options(),
    )
}

/// The full sleigh with fixed-step RK4: `steps` steps of `dt` (s) from t = 0; returns the
/// `steps + 1` states at t = 0, dt, ..., steps dt.
pub fn simulate_fixed(
    body: &Body,
    gait: Gait,
    initial: SleighState,
    dt: f64,
    steps: usize,
) -> Result<Vec<SleighState>, ModelError> {
    validate_run(gait, &initial, dt * steps.max(1) as f64)?;
    let ys = rk4(
        |t, y| rhs_full(body, gait, t, y),
        0.0,
        initial.to_array(),
        dt,
        steps,
    )?;
    Ok(ys.iter().map(SleighState::from_array).collect())
}
