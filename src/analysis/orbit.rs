//! The forced periodic orbit of the full sleigh `eq:full` (beyond the paper): the T-periodic
//! solution y(t) = (u, thetadot, psidot, psi), T = 2 pi / Omega (tau = 2 Omega t from 0 to
//! 4 pi), by Newton shooting on y(T) = y(0), with the monodromy matrix from the variational
//! equations Phi' = J(t, y) Phi integrated together with the state.
//!
//! Integrator: fixed-step explicit Runge-Kutta of order 8 ([`crate::numerics::rk8`]), N steps
//! per period, deterministic. The variational equations (and the derivative in the torque
//! amplitude A, for continuation) are integrated with the same stages as the state, so the
//! monodromy is the exact derivative of the discrete period map and Newton converges
//! quadratically on it. N: a-priori h rho(J) <= [`STEP_RADIUS`] at the start and along the
//! orbit, then an a-posteriori step-doubling check ([`solve`]: the period map with 2N steps
//! moves y(0) by less than [`STEP_CHECK`]).
//!
//! Which orbit: [`newton_orbit`] / [`solve`] find the orbit near a given start;
//! [`super::branch`] defines the upright branch (continuation from the small-forcing limit)
//! and [`super::orbit_set`] collects every orbit found from a set of starts.

use super::floquet::{Class, Complex};
use super::hill::HillEquation;
use super::response;
use crate::model::body::Body;
use crate::model::full::{self, PSI, PSI_DOT, State, U};
use crate::model::full::{Field, StageForcing, StageRoll};
use crate::model::limit_cycle::{Gait, LimitCycle};
use crate::numerics::rk8::{STAGES, Stages, rk8_step, rk8_step_with};
use crate::numerics::roots::brent;
use nalgebra::{Matrix4, Vector4};
use std::f64::consts::TAU;

/// Numerical settings of the orbit search.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OrbitOptions {
    /// Steps per period T (at least; see [`steps_for`]).
    pub steps_per_period: usize,
    /// Newton stops once max_i |y_i(T) - y_i(0)| (SI units) is below this.
    pub tolerance: f64,
    /// Newton iterations per attempt.
    pub max_newton: usize,
}

impl Default for OrbitOptions {
    fn default() -> Self {
        Self {
            steps_per_period: 64,
            tolerance: 1e-12,
            max_newton: 25,
        }
    }
}

/// The spectral radius of the Jacobian of `eq:full` at (t, y).
pub fn jacobian_radius(body: &Body, gait: Gait, t: f64, y: &State) -> f64 {
    crate::numerics::count::jacobian();
    let (_, j) = full::field_and_jacobian(body, gait, t, y);
    if !j.iter().flatten().all(|v| v.is_finite()) {
        return f64::INFINITY;
    }
    let m = Matrix4::from_fn(|i, k| j[i][k]);
    let r = m
        .complex_eigenvalues()
        .iter()
        .map(|z| z.norm())
        .fold(0.0, f64::max);
    if r.is_finite() { r } else { f64::INFINITY }
}

/// h rho(J) allowed per step a priori. The stiffest mode of `eq:full` is the yaw damping (a
/// real eigenvalue, about -26 /s for the default body), and the order-8 method's amplification
/// |R(z)| on the negative real axis is 0.013 at z = -4 (exp(-4) = 0.018; stable to about -6.3);
/// on the imaginary axis |R(4i)| = 0.977 (stable to about 5.9i). Accuracy, not stability, decides
/// beyond this, through [`STEP_CHECK`].
pub const STEP_RADIUS: f64 = 4.0;

/// Nondimensional max-norm change of y(0) under the period map with twice the steps below
/// which the step count is accepted ([`solve`]).
pub const STEP_CHECK: f64 = 1e-10;

/// Most steps per period.
pub const MAX_STEPS: usize = 16384;

/// Steps per period for `gait`: at least `min_steps`, and enough that h rho(J) <= [`STEP_RADIUS`] at the
/// reference states `refs` and at rest (rho(J) the spectral radius of the Jacobian; the yaw
/// mode of the default body decays at about 26 /s). A multiple of 8, at most [`MAX_STEPS`].
pub fn steps_for(body: &Body, gait: Gait, refs: &[State], min_steps: usize) -> usize {
    let rho = refs
        .iter()
        .chain([&[0.0; 4]])
        .map(|y| jacobian_radius(body, gait, 0.0, y))
        .fold(0.0, f64::max);
    steps_for_radius(gait, rho, min_steps)
}

fn steps_for_radius(gait: Gait, rho: f64, min_steps: usize) -> usize {
    let need = (TAU / gait.omega * rho / STEP_RADIUS).ceil();
    let n = if need.is_finite() {
        need.min(MAX_STEPS as f64) as usize
    } else {
        MAX_STEPS
    };
    n.max(min_steps).max(8).div_ceil(8) * 8
}

/// The steps per period that the orbit through `y0` needs (as [`steps_for`], with rho(J) at
/// 16 points along one period integrated with `steps` steps), at least `steps`.
pub fn steps_along(body: &Body, gait: Gait, y0: &State, steps: usize) -> usize {
    steps_along_states(body, gait, &trajectory(body, gait, y0, steps), steps)
}

/// [`steps_along`] from the states at the `steps + 1` steps of the period (`ys[k]` at
/// t = k T / steps): rho(J) at every ceil(steps / 16)-th step and at the end.
fn steps_along_states(body: &Body, gait: Gait, ys: &[State], steps: usize) -> usize {
    let dt = TAU / gait.omega / steps as f64;
    let per = steps.div_ceil(16).max(1);
    let mut rho = jacobian_radius(body, gait, 0.0, &ys[0]);
    let mut k = 0;
    while k < steps {
        k += per.min(steps - k);
        rho = rho.max(jacobian_radius(body, gait, k as f64 * dt, &ys[k]));
    }
    steps_for_radius(gait, rho, steps)
}

/// The state at each of the `steps + 1` steps of one period from `y0` (t = 0), the state alone.
fn trajectory(body: &Body, gait: Gait, y0: &State, steps: usize) -> Vec<State> {
    let mut ys = Vec::with_capacity(steps + 1);
    ys.push(*y0);
    let _ = steps_while(body, gait, 0.0, y0, steps, steps, |y| {
        ys.push(*y);
        true
    });
    ys
}

/// The residual below which an orbit counts as found (the 1e-10).
pub const ACCEPT_RESIDUAL: f64 = 1e-10;

/// Bound on the Newton trials of one [`find`] (each one period, with the variational
/// equations or, for a halved step, the state alone; iterations, step halvings and
/// continuation together), so that a point without an orbit costs a bounded time.
pub const MAX_PERIODS_INTEGRATED: usize = 200;

/// |psi| beyond which a Newton iterate is abandoned (the sleigh would have rolled over).
const PSI_LIMIT: f64 = std::f64::consts::PI;

/// Why no periodic orbit was found.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum OrbitError {
    /// A gait or body value is outside its range.
    #[error("invalid input: {field} must be {range} (got {value})")]
    Input {
        /// The field.
        field: &'static str,
        /// Its valid range.
        range: &'static str,
        /// The value.
        value: f64,
    },
    /// Newton shooting (with continuation in A) did not converge.
    #[error(
        "no periodic orbit of eq:full found at A = {amplitude}, Omega = {omega} (continuation reached A = {reached}, {}; {})",
        describe_residual(*residual),
        stop.describe()
    )]
    NoConvergence {
        /// Torque amplitude A, N m.
        amplitude: f64,
        /// Frequency Omega, rad/s.
        omega: f64,
        /// Largest A at which an orbit was found on the continuation path.
        reached: f64,
        /// Best residual at the target A.
        residual: f64,
        /// Where the search stopped.
        stop: Stop,
    },
}

/// Where a search for an orbit stopped without one ([`OrbitError::NoConvergence`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stop {
    /// Newton shooting from a start did not converge.
    Newton,
    /// The continuation in A spent its budget of [`MAX_PERIODS_INTEGRATED`] periods before
    /// reaching the gait's A (the branch bends so strongly that the steps stay short; whether
    /// it folds further on is not known).
    Budget,
    /// The continuation's step fell below its least step before the gait's A (a fold: the
    /// branch turns back, or its orbits leave the corrector's reach).
    Fold,
    /// I - Phi is singular on the branch before the gait's A (a multiplier at +1: a fold).
    Singular,
    /// The continuation reached the gait's A, but the refinement of its orbit did not converge
    /// or moved it (not the same orbit).
    Refinement,
}

impl Stop {
    /// The JSON spelling.
    pub fn as_str(self) -> &'static str {
        match self {
            Stop::Newton => "newton",
            Stop::Budget => "budget",
            Stop::Fold => "fold",
            Stop::Singular => "singular",
            Stop::Refinement => "refinement",
        }
    }

    /// In words, for messages.
    pub fn describe(self) -> &'static str {
        match self {
            Stop::Newton => "Newton shooting did not converge",
            Stop::Budget => "the continuation spent its budget of periods",
            Stop::Fold => "the continuation's step fell below its least step (a fold)",
            Stop::Singular => "I - Phi became singular (a multiplier at +1: a fold)",
            Stop::Refinement => "the refinement of the orbit reached failed or moved it",
        }
    }
}

/// The best residual in words (never `inf` or `NaN` in a message).
fn describe_residual(r: f64) -> String {
    if r.is_finite() {
        format!("best residual {r:e}")
    } else {
        "the Newton iterates diverged or rolled over".to_string()
    }
}

/// The forced periodic orbit and its Floquet analysis.
#[derive(Debug, Clone, PartialEq)]
pub struct PeriodicOrbit {
    /// The gait.
    pub gait: Gait,
    /// Period T = 2 pi / Omega, s.
    pub period: f64,
    /// y(0) = (u, thetadot, psidot, psi) at t = 0 (torque phase 0).
    pub y0: State,
    /// max_i |y_i(T) - y_i(0)| of the discrete period map, SI units.
    pub residual: f64,
    /// Monodromy matrix Phi(T), `monodromy[row][col]`.
    pub monodromy: [[f64; 4]; 4],
    /// The 4 Floquet multipliers over one period T, larger modulus first.
    pub multipliers: [Complex<f64>; 4],
    /// Indices into `multipliers` of the roll pair (eigenvectors mostly in (psidot, psi)).
    pub roll_pair: [usize; 2],
    /// max |multiplier|.
    pub max_abs: f64,
    /// Stability class over T (a real multiplier > 1: `unstable-T`, < -1: `unstable-2T`).
    pub class: Class,
    /// max |psi| over one period, rad (at the extremum: psidot = 0 solved between steps).
    pub max_abs_psi: f64,
    /// Mean forward speed (1/T) int u dt, m/s.
    pub mean_u: f64,
    /// int_0^T tr J dt along the orbit (Liouville: det Phi(T) = exp of it).
    pub trace_integral: f64,
    /// Newton iterations used in the final solve.
    pub iterations: usize,
    /// Steps per period of the integration.
    pub steps_per_period: usize,
    /// True when found by continuation in A.
    pub continued: bool,
    /// The a-posteriori check of [`solve`]: the nondimensional change of y(0) under the
    /// period map with twice the steps (NaN where not checked).
    pub step_check: f64,
    /// y(T/2) along the orbit (at step `steps_per_period / 2`): where its mirror image starts
    /// ([`mirror`], [`PeriodicOrbit::mirror_start`]).
    pub half_period: State,
}

impl PeriodicOrbit {
    /// The start of the mirror image of the orbit, S y(T/2) ([`mirror`] without integrating
    /// again: the same numbers).
    pub fn mirror_start(&self) -> State {
        let h = self.half_period;
        [h[0], -h[1], -h[2], -h[3]]
    }

    /// max |multiplier| of the roll pair (compare with |lambda_reduced|^2: the Hill equation's
    /// period is T/2).
    pub fn roll_max_abs(&self) -> f64 {
        self.roll_pair
            .iter()
            .map(|&i| self.multipliers[i].norm())
            .fold(0.0, f64::max)
    }
}

/// One period of the state alone (no variational equations), from t = t0.
pub fn period_map(body: &Body, gait: Gait, t0: f64, y0: &State, steps: usize) -> State {
    advance(body, gait, t0, y0, steps, steps)
}

/// `n` steps of the state from t = t0, with `steps` steps per period.
pub fn advance(body: &Body, gait: Gait, t0: f64, y0: &State, n: usize, steps: usize) -> State {
    match steps_while(body, gait, t0, y0, n, steps, |_| true) {
        Ok(y) | Err(y) => y,
    }
}

/// One period T of the state alone from `y0` (t = 0 at its start) in `steps` steps, `keep`
/// checked after every step: the state at T, or `Err` with the state at the first step `keep`
/// refused (the same steps as [`advance`]).
pub fn period_while(
    body: &Body,
    gait: Gait,
    y0: &State,
    steps: usize,
    keep: impl FnMut(&State) -> bool,
) -> Result<State, State> {
    steps_while(body, gait, 0.0, y0, steps, steps, keep)
}

/// The stepping of the state alone, behind [`advance`], [`period_while`] and the states of a
/// period: `n` steps from t = t0 with `steps` steps per period, `keep` checked after every
/// step (`Err` with the state at the first step it refused).
fn steps_while(
    body: &Body,
    gait: Gait,
    t0: f64,
    y0: &State,
    n: usize,
    steps: usize,
    keep: impl FnMut(&State) -> bool,
) -> Result<State, State> {
    #[cfg(target_arch = "x86_64")]
    if has_avx2() {
        // SAFETY: the CPU has AVX2 (checked just above), the only feature the function enables.
        return unsafe { steps_while_avx2(body, gait, t0, y0, n, steps, keep) };
    }
    steps_while_generic(body, gait, t0, y0, n, steps, keep)
}

/// [`steps_while`] compiled for AVX2 (no FMA: the same arithmetic, to the last bit, as the
/// generic code; the compiler only has the wider registers for it).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn steps_while_avx2(
    body: &Body,
    gait: Gait,
    t0: f64,
    y0: &State,
    n: usize,
    steps: usize,
    keep: impl FnMut(&State) -> bool,
) -> Result<State, State> {
    steps_while_generic(body, gait, t0, y0, n, steps, keep)
}

#[cfg(target_arch = "x86_64")]
use crate::numerics::has_avx2;

#[inline(always)]
fn steps_while_generic(
    body: &Body,
    gait: Gait,
    t0: f64,
    y0: &State,
    n: usize,
    steps: usize,
    mut keep: impl FnMut(&State) -> bool,
) -> Result<State, State> {
    let dt = TAU / gait.omega / steps as f64;
    let mut f = StateStages::new(body, gait, dt);
    let mut scratch = [[0.0; 4]; STAGES];
    let mut y = *y0;
    for k in 0..n {
        y = rk8_step_with(&mut f, t0 + k as f64 * dt, &y, dt, &mut scratch);
        if !keep(&y) {
            crate::numerics::count::plain(k + 1);
            return Err(y);
        }
    }
    crate::numerics::count::plain(n);
    Ok(y)
}

/// The stages of `eq:full` for the state alone, with the torque phase of [`StageForcing`].
struct StateStages {
    field: Field,
    forcing: StageForcing,
    roll: StageRoll,
}

impl StateStages {
    fn new(body: &Body, gait: Gait, dt: f64) -> Self {
        Self {
            field: Field::new(body, gait),
            forcing: StageForcing::new(gait.omega, dt),
            roll: StageRoll::new(),
        }
    }
}

impl Stages<4> for StateStages {
    #[inline(always)]
    fn eval(&mut self, stage: usize, t: f64, z: &State, k: &mut State) {
        let roll = self.roll.at(stage, z[PSI]);
        *k = self.field.eval_rolled(self.forcing.at(stage, t), roll, z);
    }
}

/// The mirror image of the orbit through `y0`: `eq:full` is invariant under
/// (u, thetadot, psidot, psi)(t) -> (u, -thetadot, -psidot, -psi)(t + T/2) (M and C are even in
/// psi up to the signs of their (u, thetadot) / (thetadot, psidot) couplings, G is odd, and the
/// torque -A sin(Omega t) cos psi changes sign over half a period), so S y(T/2) starts a
/// T-periodic orbit too, S = diag(1, -1, -1, -1). `steps` even.
pub fn mirror(body: &Body, gait: Gait, y0: &State, steps: usize) -> State {
    let h = advance(body, gait, 0.0, y0, steps / 2, steps);
    [h[0], -h[1], -h[2], -h[3]]
}

/// max |psi| over one period of the orbit through `y0`: every local maximum of |psi| at the
/// steps within 0.1 % of the largest is refined at its extremum (psidot = 0 by Brent's method
/// on the time within the two neighbouring steps, each evaluation one step of the integrator
/// from the earlier one), and the largest refined value is returned (two lobes of |psi| may
/// differ by less than the sampling error).
pub fn max_abs_psi(body: &Body, gait: Gait, y0: &State, steps: usize) -> f64 {
    let ys = trajectory(body, gait, y0, steps);
    max_abs_psi_states(body, gait, &ys, steps)
}

/// [`max_abs_psi`] from the states at the `steps + 1` steps of the period (`ys[k]` at
/// t = k T / steps, as [`variational`] integrates them).
fn max_abs_psi_states(body: &Body, gait: Gait, ys: &[State], steps: usize) -> f64 {
    let dt = TAU / gait.omega / steps as f64;
    let mut f = |t: f64, y: &State| full::field(body, gait, t, y);
    let a = |k: usize| ys[k % steps][PSI].abs();
    let m = (0..steps).map(a).fold(0.0f64, f64::max);
    if !m.is_finite() {
        return m;
    }
    let mut best = m;
    for k in 0..steps {
        let (prev, here, next) = (a(k + steps - 1), a(k), a(k + 1));
        if here < prev || here < next || here < m * (1.0 - 1e-3) {
            continue;
        }
        // The extremum lies between the neighbouring steps k - 1 and k + 1.
        let k0 = (k + steps - 1) % steps;
        let (t0, z0) = (k0 as f64 * dt, ys[k0]);
        let mut g = |tau: f64| {
            if tau == 0.0 {
                z0
            } else {
                rk8_step(&mut f, t0, &z0, tau)
            }
        };
        let (lo, hi) = (g(0.0)[PSI_DOT], g(2.0 * dt)[PSI_DOT]);
        if lo * hi >= 0.0 {
            continue;
        }
        if let Ok(tau) = brent(|tau| g(tau)[PSI_DOT], 0.0, 2.0 * dt, 1e-13 * dt.max(1.0)) {
            best = best.max(g(tau)[PSI].abs());
        }
    }
    best
}

/// What one period with the variational equations gives.
#[derive(Debug, Clone, PartialEq)]
pub struct Variational {
    /// y(T).
    pub end: State,
    /// Phi(T), `[row][col]`.
    pub monodromy: [[f64; 4]; 4],
    /// int_0^T tr J dt.
    pub trace_integral: f64,
    /// int_0^T u dt / T.
    pub mean_u: f64,
    /// max |psi| at the steps (parabola-refined at the largest).
    pub max_abs_psi: f64,
    /// d y(T) / d A at fixed y(0) (the torque amplitude's derivative of the period map).
    pub d_amplitude: State,
    /// The state at each of the `steps + 1` steps (`states[k]` at t0 + k T / steps): the same
    /// numbers as the state alone integrated with [`advance`] from y(0) (the state part of the
    /// augmented step is the same arithmetic).
    pub states: Vec<State>,
}

/// Augmented state: y (4), Phi row-major (16), int tr J, int u, d y / d A (4).
const AUG: usize = 26;

/// One period [t0, t0 + T] of the state and its variational equations Phi' = J Phi,
/// Phi(t0) = I, with the same stages; also int tr J dt, the mean of u, max |psi| at the steps
/// and d y(T) / d A.
pub fn variational(body: &Body, gait: Gait, t0: f64, y0: &State, steps: usize) -> Variational {
    #[cfg(target_arch = "x86_64")]
    if has_avx2() {
        // SAFETY: the CPU has AVX2 (checked just above), the only feature the function enables.
        return unsafe { variational_avx2(body, gait, t0, y0, steps) };
    }
    variational_generic(body, gait, t0, y0, steps)
}

/// [`variational`] compiled for AVX2 (no FMA: the same arithmetic, to the last bit, as the
/// generic code).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn variational_avx2(body: &Body, gait: Gait, t0: f64, y0: &State, steps: usize) -> Variational {
    variational_generic(body, gait, t0, y0, steps)
}

#[inline(always)]
fn variational_generic(body: &Body, gait: Gait, t0: f64, y0: &State, steps: usize) -> Variational {
    crate::numerics::count::variational(steps);
    let period = TAU / gait.omega;
    let dt = period / steps as f64;
    let mut f = VariationalStages(StateStages::new(body, gait, dt));
    let mut z = [0.0; AUG];
    z[..4].copy_from_slice(y0);
    for i in 0..4 {
        z[4 + 5 * i] = 1.0;
    }
    let mut scratch = [[0.0; AUG]; STAGES];
    let mut states = Vec::with_capacity(steps + 1);
    states.push(*y0);
    for n in 0..steps {
        z = rk8_step_with(&mut f, t0 + n as f64 * dt, &z, dt, &mut scratch);
        states.push([z[0], z[1], z[2], z[3]]);
    }
    let psi: Vec<f64> = states.iter().map(|y| y[PSI]).collect();
    let mut monodromy = [[0.0; 4]; 4];
    for (r, row) in monodromy.iter_mut().enumerate() {
        row.copy_from_slice(&z[4 + 4 * r..8 + 4 * r]);
    }
    Variational {
        end: [z[0], z[1], z[2], z[3]],
        monodromy,
        trace_integral: z[20],
        mean_u: z[21] / period,
        max_abs_psi: max_abs_periodic(&psi),
        d_amplitude: [z[22], z[23], z[24], z[25]],
        states,
    }
}

/// The stages of the augmented state of [`variational`].
struct VariationalStages(StateStages);

impl Stages<AUG> for VariationalStages {
    #[inline(always)]
    fn eval(&mut self, stage: usize, t: f64, z: &[f64; AUG], out: &mut [f64; AUG]) {
        let StateStages {
            field,
            forcing,
            roll,
        } = &mut self.0;
        let y = [z[0], z[1], z[2], z[3]];
        let sc = roll.at(stage, y[PSI]);
        let (fy, j, da) = field.eval_jacobian_rolled(forcing.at(stage, t), sc, &y);
        out[..4].copy_from_slice(&fy);
        let phi = |k: usize| [z[4 + 4 * k], z[5 + 4 * k], z[6 + 4 * k], z[7 + 4 * k]];
        let p = [phi(0), phi(1), phi(2), phi(3)];
        let dy_da = [z[22], z[23], z[24], z[25]];
        // Phi' = J Phi and (d y / d A)' = J (d y / d A) + d f / d A on the first three rows; the
        // last row of J is e_psidot (psi' = psidot), so the last rows are the psidot rows.
        for (r, jr) in j.iter().enumerate() {
            for c in 0..4 {
                out[4 + 4 * r + c] =
                    jr[0] * p[0][c] + jr[1] * p[1][c] + jr[2] * p[2][c] + jr[3] * p[3][c];
            }
            out[22 + r] =
                da[r] + (jr[0] * dy_da[0] + jr[1] * dy_da[1] + jr[2] * dy_da[2] + jr[3] * dy_da[3]);
        }
        out[4 + 4 * PSI..8 + 4 * PSI].copy_from_slice(&p[PSI_DOT]);
        out[22 + PSI] = dy_da[PSI_DOT];
        out[20] = j[0][0] + j[1][1] + j[2][2];
        out[21] = y[U];
    }
}

/// max |x| of samples of a periodic function (last sample = first), refined by the parabola
/// through the largest sample and its neighbours.
pub fn max_abs_periodic(x: &[f64]) -> f64 {
    let n = x.len().saturating_sub(1).max(1);
    let (k, m) =
        x[..n].iter().enumerate().fold(
            (0, 0.0f64),
            |b, (i, v)| if v.abs() > b.1 { (i, v.abs()) } else { b },
        );
    if x.len() < 4 {
        return m;
    }
    let (a, b, c) = (x[(k + n - 1) % n].abs(), m, x[(k + 1) % n].abs());
    let den = a - 2.0 * b + c;
    if den < 0.0 {
        let s = 0.5 * (a - c) / den;
        let v = b - 0.25 * (a - c) * s;
        if v.is_finite() && v >= m { v } else { m }
    } else {
        m
    }
}

fn residual(a: &State, b: &State) -> f64 {
    (0..4).fold(0.0f64, |m, i| m.max((a[i] - b[i]).abs()))
}

fn finite(y: &State) -> bool {
    y.iter().all(|v| v.is_finite())
}

/// The start of Newton: the harmonic-balance state at t = 0 (u = u_c + alpha_c,
/// thetadot = beta_c) with the linear forced roll of `eq:non_hom_lin` at tau = 0 (its 4 pi-periodic
/// solution by harmonic balance; psidot = 2 Omega dpsi/dtau). The roll is 0 where that
/// balance is singular, and scaled down to max(|psi|, 2 |dpsi/dtau|) = 1 rad where it is
/// larger (near a resonance the linear response is far beyond any physical roll).
pub fn harmonic_start(gait: Gait, lc: &LimitCycle, hill: &HillEquation) -> State {
    let (psi, dpsi) = response::steady_harmonics(hill)
        .map(|a| {
            a.iter().enumerate().fold((0.0, 0.0), |(p, d), (j, ak)| {
                let k = (2 * j + 1) as f64;
                (p + 2.0 * ak.re, d - k * ak.im)
            })
        })
        .filter(|(p, d): &(f64, f64)| p.is_finite() && d.is_finite())
        .map(|(p, d)| {
            let s = (1.0 / p.abs().max(2.0 * d.abs())).min(1.0);
            (s * p, s * d)
        })
        .unwrap_or((0.0, 0.0));
    [
        lc.u(gait.omega, 0.0),
        lc.theta_dot(gait.omega, 0.0),
        2.0 * gait.omega * dpsi,
        psi,
    ]
}

/// A Newton iterate: y(0), its variational period and residual.
#[derive(Clone)]
pub(crate) struct Iterate {
    pub(crate) y: State,
    pub(crate) v: Variational,
    pub(crate) r: f64,
}

/// How a Newton run ended.
pub(crate) struct NewtonRun {
    /// The best iterate.
    pub(crate) at: Iterate,
    /// Iterations done.
    pub(crate) iterations: usize,
    /// Converged (residual below the tolerance, or below [`ACCEPT_RESIDUAL`] at the end).
    pub(crate) ok: bool,
}

/// Newton on y(T) = y(0) from `start`; the best iterate and its variational period.
pub(crate) fn newton(
    body: &Body,
    gait: Gait,
    start: State,
    opts: &OrbitOptions,
    budget: &mut usize,
) -> NewtonRun {
    let v = variational(body, gait, 0.0, &start, opts.steps_per_period);
    *budget = budget.saturating_sub(1);
    let at = Iterate {
        y: start,
        r: residual(&v.end, &start),
        v,
    };
    newton_from(body, gait, at, opts, budget)
}

/// [`newton`] from an iterate (its variational period already integrated), at most
/// `opts.max_newton` iterations.
fn newton_from(
    body: &Body,
    gait: Gait,
    at: Iterate,
    opts: &OrbitOptions,
    budget: &mut usize,
) -> NewtonRun {
    let steps = opts.steps_per_period;
    let Iterate {
        mut y,
        mut v,
        mut r,
    } = at;
    let run = |y, v, r, iterations, ok| NewtonRun {
        at: Iterate { y, v, r },
        iterations,
        ok,
    };
    for it in 0..opts.max_newton {
        if !(r.is_finite()) {
            return run(y, v, r, it, false);
        }
        if r < opts.tolerance {
            let ok = monodromy_finite(&v);
            return run(y, v, r, it, ok);
        }
        if *budget == 0 {
            let ok = r < ACCEPT_RESIDUAL && monodromy_finite(&v);
            return run(y, v, r, it, ok);
        }
        let j = Matrix4::from_fn(|i, k| v.monodromy[i][k] - if i == k { 1.0 } else { 0.0 });
        let rhs = Vector4::from_fn(|i, _| y[i] - v.end[i]);
        let Some(dy) = j.lu().solve(&rhs) else {
            return run(y, v, r, it, false);
        };
        // Damped step: halve until the residual decreases (at most 6 halvings). The full step
        // is tried with the variational equations (it is usually accepted); the halved ones
        // with the state alone, about a third of the cost, and the variational period is
        // integrated only at the one accepted. The state part of the augmented step is the
        // same arithmetic as the state alone, so the iterates are the same either way.
        let mut lambda = 1.0;
        let mut accepted = false;
        for _ in 0..7 {
            let trial: State = std::array::from_fn(|i| y[i] + lambda * dy[i]);
            if finite(&trial) && trial[PSI].abs() < PSI_LIMIT {
                let full_step = lambda == 1.0;
                let (end, tv) = if full_step {
                    let tv = variational(body, gait, 0.0, &trial, steps);
                    (tv.end, Some(tv))
                } else {
                    (period_map(body, gait, 0.0, &trial, steps), None)
                };
                *budget = budget.saturating_sub(1);
                let tr = residual(&end, &trial);
                if tr < r || (tr.is_finite() && r > 1e3 * opts.tolerance && lambda < 0.02) {
                    y = trial;
                    v = tv.unwrap_or_else(|| variational(body, gait, 0.0, &trial, steps));
                    r = tr;
                    accepted = true;
                    break;
                }
            }
            lambda *= 0.5;
        }
        if !accepted {
            let ok = r < ACCEPT_RESIDUAL && monodromy_finite(&v);
            return run(y, v, r, it + 1, ok);
        }
    }
    // The last update's residual counts like the others (below the tolerance: converged).
    let ok = r < opts.tolerance.max(ACCEPT_RESIDUAL) && monodromy_finite(&v);
    run(y, v, r, opts.max_newton, ok)
}

fn monodromy_finite(v: &Variational) -> bool {
    v.monodromy.iter().flatten().all(|x| x.is_finite())
}

fn check(field: &'static str, value: f64, range: &'static str, ok: bool) -> Result<(), OrbitError> {
    if value.is_finite() && ok {
        Ok(())
    } else {
        Err(OrbitError::Input {
            field,
            range,
            value,
        })
    }
}

/// Newton shooting on y(T) = y(0) from `start` with `opts.steps_per_period` steps (no
/// continuation, no step refinement): the orbit the discrete period map has near `start`.
pub fn newton_orbit(
    body: &Body,
    gait: Gait,
    start: State,
    opts: &OrbitOptions,
) -> Result<PeriodicOrbit, OrbitError> {
    newton_orbit_seeded(body, gait, start, None, opts).map(|(o, _)| o)
}

/// [`newton_orbit`], with the variational period at `start` already integrated (`seed`, with
/// `opts.steps_per_period` steps) when given; also the orbit's own variational period.
fn newton_orbit_seeded(
    body: &Body,
    gait: Gait,
    start: State,
    seed: Option<Variational>,
    opts: &OrbitOptions,
) -> Result<(PeriodicOrbit, Variational), OrbitError> {
    check_inputs(gait, opts)?;
    let mut budget = MAX_PERIODS_INTEGRATED;
    let run = match seed {
        Some(v) => {
            let at = Iterate {
                y: start,
                r: residual(&v.end, &start),
                v,
            };
            newton_from(body, gait, at, opts, &mut budget)
        }
        None => newton(body, gait, start, opts, &mut budget),
    };
    if run.ok {
        let Iterate { y, v, .. } = run.at;
        let o = finish(
            body,
            gait,
            y,
            &v,
            run.iterations,
            false,
            opts.steps_per_period,
        );
        return Ok((o, v));
    }
    Err(OrbitError::NoConvergence {
        amplitude: gait.amplitude,
        omega: gait.omega,
        reached: 0.0,
        residual: run.at.r,
        stop: Stop::Newton,
    })
}

/// The gait and step count are valid.
pub(crate) fn check_inputs(gait: Gait, opts: &OrbitOptions) -> Result<(), OrbitError> {
    check(
        "gait.amplitude",
        gait.amplitude,
        ">= 0 and finite",
        gait.amplitude >= 0.0,
    )?;
    check("gait.omega", gait.omega, "> 0 and finite", gait.omega > 0.0)?;
    let steps = opts.steps_per_period as f64;
    check("steps_per_period", steps, ">= 8", steps >= 8.0)
}

/// [`newton_orbit`] with the step count made sufficient along the orbit found: at least the
/// a-priori count of [`steps_for`] at `start`, raised to [`steps_along`] the orbit, then
/// doubled until the a-posteriori check holds (the period map with twice the steps moves y(0)
/// by less than [`STEP_CHECK`], nondimensional; at most [`MAX_STEPS`]; the count raised by the
/// factor the order 8 predicts). Each refinement
/// restarts Newton from the orbit just found, so it lands on the same orbit of the finer map.
pub fn solve(
    body: &Body,
    gait: Gait,
    start: State,
    opts: &OrbitOptions,
) -> Result<PeriodicOrbit, OrbitError> {
    solve_seeded(body, gait, start, None, opts)
}

/// [`solve`], with the variational period at `start` with `opts.steps_per_period` steps
/// already integrated (`seed`): used where the first step count is that one (the same
/// arithmetic as integrating it again).
pub(crate) fn solve_seeded(
    body: &Body,
    gait: Gait,
    start: State,
    seed: Option<Variational>,
    opts: &OrbitOptions,
) -> Result<PeriodicOrbit, OrbitError> {
    let mut steps = steps_for(body, gait, &[start], opts.steps_per_period);
    let mut seed = seed.filter(|_| steps == opts.steps_per_period);
    if let Some(v) = &seed {
        // The step check at the start first (the period maps with N and 2N steps from it):
        // where N is not enough, Newton at N would be thrown away.
        let fine = period_map(body, gait, 0.0, &start, 2 * steps);
        let e = distance(&fine, &v.end, gait.omega, body.params.b);
        if e > STEP_CHECK && 2 * steps <= MAX_STEPS {
            crate::numerics::count::event(crate::numerics::count::Event::StartCheckFailed);
            steps = refined_steps(steps, e);
            seed = None;
        }
    }
    let mut y = start;
    let mut last = None;
    for _ in 0..6 {
        let (o, v) = newton_orbit_seeded(
            body,
            gait,
            y,
            seed.take(),
            &OrbitOptions {
                steps_per_period: steps,
                ..*opts
            },
        )?;
        let need = steps_along_states(body, gait, &v.states, steps);
        if need > steps {
            crate::numerics::count::event(crate::numerics::count::Event::StepsRaised);
            steps = need;
            y = o.y0;
            last = Some(o);
            continue;
        }
        let fine = period_map(body, gait, 0.0, &o.y0, 2 * steps);
        let e = distance(&fine, &o.y0, gait.omega, body.params.b);
        if e <= STEP_CHECK || 2 * steps > MAX_STEPS {
            return Ok(PeriodicOrbit { step_check: e, ..o });
        }
        crate::numerics::count::event(crate::numerics::count::Event::StepsRaised);
        steps = refined_steps(steps, e);
        y = o.y0;
        last = Some(o);
    }
    last.ok_or(OrbitError::NoConvergence {
        amplitude: gait.amplitude,
        omega: gait.omega,
        reached: 0.0,
        residual: f64::INFINITY,
        stop: Stop::Newton,
    })
}

/// The step count after a failed step check `e` at `steps`: order 8, the error falls as N^-8;
/// the count that meets the check with 20 % margin, at least 1.25 and at most 4 times `steps`
/// (doubled when the estimate is not finite), a multiple of 8, at most [`MAX_STEPS`].
fn refined_steps(steps: usize, e: f64) -> usize {
    let factor = (e / STEP_CHECK).powf(1.0 / 8.0) * 1.2;
    let next = if factor.is_finite() {
        (steps as f64 * factor.clamp(1.25, 4.0)).ceil() as usize
    } else {
        2 * steps
    };
    next.min(MAX_STEPS).div_ceil(8) * 8
}

/// The nondimensional max-norm distance of two states at frequency Omega, body length b:
/// (u / (2 Omega b), thetadot / (2 Omega), psidot / (2 Omega), psi).
pub fn distance(a: &State, b: &State, omega: f64, length_b: f64) -> f64 {
    let w = [
        1.0 / (2.0 * omega * length_b),
        1.0 / (2.0 * omega),
        1.0 / (2.0 * omega),
        1.0,
    ];
    (0..4).fold(0.0f64, |m, i| m.max(w[i] * (a[i] - b[i]).abs()))
}

/// Multipliers (eigenvalues of Phi(T)), larger modulus first; all NaN when an entry of Phi(T)
/// is not finite (the eigenvalue iteration would not terminate on it).
pub fn multipliers(m: &[[f64; 4]; 4]) -> [Complex<f64>; 4] {
    if !m.iter().flatten().all(|v| v.is_finite()) {
        return [Complex::new(f64::NAN, f64::NAN); 4];
    }
    let mat = Matrix4::from_fn(|i, j| m[i][j]);
    let ev = mat.complex_eigenvalues();
    let mut l: [Complex<f64>; 4] = std::array::from_fn(|i| ev[i]);
    l.sort_by(|a, b| b.norm().total_cmp(&a.norm()));
    l
}

/// Indices of the two multipliers whose eigenvectors lie most in the roll plane (psidot, psi),
/// in the nondimensional scaling (u / (2 Omega b), thetadot / (2 Omega), psidot / (2 Omega), psi).
pub fn roll_pair(m: &[[f64; 4]; 4], lambda: &[Complex<f64>; 4], omega: f64, b: f64) -> [usize; 2] {
    let d = [
        1.0 / (2.0 * omega * b),
        1.0 / (2.0 * omega),
        1.0 / (2.0 * omega),
        1.0,
    ];
    let scaled = Matrix4::from_fn(|i, j| Complex::new(d[i] * m[i][j] / d[j], 0.0));
    let fraction = |l: Complex<f64>| {
        let a = scaled - Matrix4::from_diagonal_element(l);
        let svd = a.svd(false, true);
        let Some(vt) = svd.v_t else { return 0.0 };
        let (k, _) =
            svd.singular_values
                .iter()
                .enumerate()
                .fold(
                    (0, f64::INFINITY),
                    |b, (i, s)| if *s < b.1 { (i, *s) } else { b },
                );
        let v: [f64; 4] = std::array::from_fn(|j| vt[(k, j)].norm_sqr());
        let total: f64 = v.iter().sum();
        if total > 0.0 {
            (v[PSI_DOT] + v[PSI]) / total
        } else {
            0.0
        }
    };
    let f: [f64; 4] = std::array::from_fn(|i| fraction(lambda[i]));
    let mut idx = [0usize, 1, 2, 3];
    idx.sort_by(|&a, &b| f[b].total_cmp(&f[a]).then(a.cmp(&b)));
    let mut pair = [idx[0], idx[1]];
    pair.sort();
    pair
}

/// The class over T of the multipliers (larger modulus first), as for the Hill equation.
pub fn classify(lambda: &[Complex<f64>; 4]) -> Class {
    let l = lambda[0];
    if l.norm() < 1.0 {
        Class::Stable
    } else if l.im.abs() > 1e-12 * l.norm() {
        Class::UnstableComplex
    } else if l.re > 0.0 {
        Class::UnstableT
    } else {
        Class::UnstableTwoT
    }
}

pub(crate) fn finish(
    body: &Body,
    gait: Gait,
    y0: State,
    v: &Variational,
    iterations: usize,
    continued: bool,
    steps_per_period: usize,
) -> PeriodicOrbit {
    let multipliers = multipliers(&v.monodromy);
    PeriodicOrbit {
        gait,
        period: TAU / gait.omega,
        y0,
        residual: residual(&v.end, &y0),
        monodromy: v.monodromy,
        roll_pair: roll_pair(&v.monodromy, &multipliers, gait.omega, body.params.b),
        max_abs: multipliers[0].norm(),
        class: classify(&multipliers),
        max_abs_psi: {
            debug_assert_eq!(v.states.len(), steps_per_period + 1, "one state a step");
            max_abs_psi_states(body, gait, &v.states, steps_per_period)
        },
        half_period: v.states[steps_per_period / 2],
        mean_u: v.mean_u,
        trace_integral: v.trace_integral,
        iterations,
        continued,
        steps_per_period,
        step_check: f64::NAN,
        multipliers,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::body::BodyParams;

    /// The AVX2 build of the periods (used where the CPU has it) and the generic one give the
    /// same bits: no fused multiply-add, the same operations in the same order. Upright and
    /// tumbling starts (psi up to 20 rad).
    #[test]
    fn avx2_and_generic_periods_agree_bit_for_bit() {
        #[cfg(target_arch = "x86_64")]
        if !crate::numerics::has_avx2() {
            eprintln!("no AVX2 here: the AVX2 and generic periods are the same code");
        }
        let body = Body::new(BodyParams::default()).unwrap();
        let gait = Gait {
            amplitude: 0.587957013586342,
            omega: 0.7381217946913252,
        };
        let starts = [
            [0.16885, -0.06759, -0.64139, 0.70765],
            [0.2, 0.3, 5.0, 20.0],
            [0.1, -0.05, 1.0, -3.0],
        ];
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        for y0 in &starts {
            let a = variational(&body, gait, 0.0, y0, 168);
            let b = variational_generic(&body, gait, 0.0, y0, 168);
            assert_eq!(bits(&a.end), bits(&b.end));
            assert_eq!(
                bits(a.monodromy.as_flattened()),
                bits(b.monodromy.as_flattened())
            );
            assert_eq!(bits(&a.d_amplitude), bits(&b.d_amplitude));
            assert_eq!(
                bits(&[a.trace_integral, a.mean_u, a.max_abs_psi]),
                bits(&[b.trace_integral, b.mean_u, b.max_abs_psi])
            );
            let p = advance(&body, gait, 0.0, y0, 100, 168);
            let q = steps_while_generic(&body, gait, 0.0, y0, 100, 168, |_| true).unwrap();
            assert_eq!(bits(&p), bits(&q));
            let w = period_while(&body, gait, y0, 168, |_| true).unwrap();
            let g = steps_while_generic(&body, gait, 0.0, y0, 168, 168, |_| true).unwrap();
            assert_eq!(bits(&w), bits(&period_map(&body, gait, 0.0, y0, 168)));
            assert_eq!(bits(&w), bits(&g));
            // The state part of the augmented step is the state's step.
            assert_eq!(bits(&a.end), bits(&period_map(&body, gait, 0.0, y0, 168)));
        }
    }

    /// What the orbit reuses from its variational period is what integrating the state alone
    /// again gives, to the last bit: the states at the steps, max |psi| over the period, the
    /// start of the mirror image, the steps needed along the orbit (upright and tumbling
    /// starts).
    #[test]
    fn the_variational_period_gives_the_state_alones_numbers_bit_for_bit() {
        let body = Body::new(BodyParams::default()).unwrap();
        let gait = Gait {
            amplitude: 0.587957013586342,
            omega: 0.7381217946913252,
        };
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        for (y0, steps) in [
            ([0.16885, -0.06759, -0.64139, 0.70765], 168),
            ([0.2, 0.3, 5.0, 20.0], 256),
            ([0.1, -0.05, 1.0, -3.0], 96),
        ] {
            let v = variational(&body, gait, 0.0, &y0, steps);
            let ys = trajectory(&body, gait, &y0, steps);
            assert_eq!(bits(v.states.as_flattened()), bits(ys.as_flattened()));
            for k in [1, steps / 3, steps - 1] {
                let p = advance(&body, gait, 0.0, &y0, k, steps);
                assert_eq!(bits(&v.states[k]), bits(&p));
            }
            let o = finish(&body, gait, y0, &v, 0, false, steps);
            assert_eq!(
                o.max_abs_psi.to_bits(),
                max_abs_psi(&body, gait, &y0, steps).to_bits()
            );
            assert_eq!(
                bits(&o.mirror_start()),
                bits(&mirror(&body, gait, &y0, steps))
            );
            assert_eq!(
                steps_along_states(&body, gait, &v.states, steps),
                steps_along(&body, gait, &y0, steps)
            );
        }
    }
}
