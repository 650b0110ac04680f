//! Roll responses: time series of psi(tau) for the homogeneous and forced Hill equation, and the
//! steady amplitude of the forced response (paper section 3.4, Figs. 6 and 9).

use super::cancel::Cancelled;
use super::floquet::{self, Class, Complex};
use super::hill::HillEquation;
use super::integrate::{rk4_forced, rk4_step_bound};
use crate::model::ModelError;
use crate::model::body::Body;
use crate::model::inverse::PhysicalPoint;
use crate::model::sleigh::{self, SleighState};
use crate::numerics::ode::Dopri5Options;
use std::f64::consts::{PI, TAU};
use std::sync::atomic::{AtomicBool, Ordering};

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

/// Upper bound on RK4 steps per sample interval (and per 4 pi for the steady state): reached only
/// for coefficients far outside the paper's range, where accuracy degrades instead of the run
/// never ending.
const MAX_RK4_STEPS: f64 = 1e5;

/// Which linear roll equation a time series solves.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ResponseModel {
    /// `eq:hom_lin`: no forcing.
    Homogeneous,
    /// `eq:non_hom_lin`: with C(tau).
    Forced,
}

/// Work budget of one [`simulate`] run, in RK4 steps (about half a second on one core; a run
/// takes periods x samples-per-period x the sub-steps of [`rk4_step_bound`]).
pub const SIMULATE_MAX_STEPS: f64 = 2e6;

/// Work budget of one [`nonlinear`] run, in accepted and rejected Dopri5 steps (measured: 1e6
/// of them took 0.84 s of CPU). Callers refuse a run whose a-priori estimate
/// ([`nonlinear_steps`]) exceeds it before any work; a run that takes more anyway (the estimate
/// is low by up to 100 times at a few extreme bodies, see [`NONLINEAR_STEPS_BASE`]) fails at it.
pub const NONLINEAR_MAX_STEPS: usize = 1_000_000;

/// The RK4 steps [`simulate`] takes for these arguments (a-priori; infinite for non-finite
/// coefficients).
pub fn simulate_steps(eq: &HillEquation, periods: u32, samples_per_period: usize) -> f64 {
    let spp = samples_per_period.max(1);
    let dt = TAU / spp as f64;
    let sub = (dt / rk4_step_bound(eq)).ceil().clamp(1.0, MAX_RK4_STEPS);
    let n = f64::from(periods) * spp as f64 * sub;
    if n.is_nan() { f64::INFINITY } else { n }
}

/// The fastest rate of the full sleigh `eq:full` on the limit cycle of `point` in units of tau
/// (1/rad of tau = 2 Omega t): the spectral radius of the Jacobian of (psi, u, thetadot, psidot)'
/// (by central differences of `sleigh::eta_dot`; the path x, y, theta does not feed back), the
/// largest of eight times over a period of the gait, estimated as ||J^64||^(1/64) by repeated
/// squaring. Strong roll damping C_psi, planar damping or a large b make it large: an explicit
/// Runge-Kutta step must stay below about 3.3 over it (the stability limit of Dopri5). Infinite
/// when not finite.
pub fn nonlinear_rate(body: &Body, point: &PhysicalPoint, psi0: f64) -> f64 {
    let omega = point.gait.omega;
    let body = body.with_c_psi(point.c_psi);
    let lc = &point.limit_cycle;
    let mut worst = 0.0f64;
    for k in 0..8 {
        let t = PI / omega * f64::from(k) / 8.0;
        let x = [psi0, lc.u(omega, t), lc.theta_dot(omega, t), 0.0];
        let f = |x: &[f64; 4]| {
            let e = sleigh::eta_dot(&body, point.gait, t, x[0], [x[1], x[2], x[3]]);
            [x[3], e[0], e[1], e[2]]
        };
        // Central differences, column by column.
        let mut j = [[0.0f64; 4]; 4];
        for c in 0..4 {
            let h = 1e-6 * x[c].abs().max(1e-3);
            let (mut a, mut b) = (x, x);
            a[c] += h;
            b[c] -= h;
            let (fa, fb) = (f(&a), f(&b));
            for r in 0..4 {
                j[r][c] = (fa[r] - fb[r]) / (2.0 * h);
            }
        }
        worst = worst.max(spectral_radius(j));
    }
    let rate = worst / (2.0 * omega);
    if rate.is_finite() {
        rate
    } else {
        f64::INFINITY
    }
}

/// ||J^64||^(1/64) (max-entry norm), an estimate of the spectral radius of J from above
/// within a factor 4^(1/64) (Gelfand's formula), by six squarings with rescaling.
fn spectral_radius(mut j: [[f64; 4]; 4]) -> f64 {
    let mut log = 0.0f64;
    let mut power = 1.0;
    for _ in 0..6 {
        let big = j.iter().flatten().fold(0.0f64, |m, x| m.max(x.abs()));
        if big == 0.0 || !big.is_finite() {
            return if big == 0.0 { 0.0 } else { f64::INFINITY };
        }
        for v in j.iter_mut().flatten() {
            *v /= big;
        }
        // J^power = e^log big j now; its square is e^(2 (log + ln big)) j^2.
        log = 2.0 * (log + big.ln());
        let mut q = [[0.0f64; 4]; 4];
        for r in 0..4 {
            for c in 0..4 {
                q[r][c] = (0..4).map(|k| j[r][k] * j[k][c]).sum();
            }
        }
        j = q;
        power *= 2.0;
    }
    let big = j.iter().flatten().fold(0.0f64, |m, x| m.max(x.abs()));
    if big == 0.0 {
        return 0.0;
    }
    ((log + big.ln()) / power).exp()
}

/// Dopri5 steps (accepted and rejected) per period 2 pi of tau of [`nonlinear`] at the
/// fastest rate r = [`nonlinear_rate`]: the sum of `NONLINEAR_STEPS_BASE`,
/// `NONLINEAR_STEPS_SQRT` sqrt r and `NONLINEAR_STEPS_LINEAR` r, calibrated against counted
/// steps (see [`nonlinear_steps`]).
fn nonlinear_steps_per_period(rate: f64) -> f64 {
    NONLINEAR_STEPS_BASE + NONLINEAR_STEPS_SQRT * rate.sqrt() + NONLINEAR_STEPS_LINEAR * rate
}

/// Steps per period of a slow point. Calibration (steps counted by bisecting Dopri5's step
/// limit over 4 periods, the default preset's body with one field changed): estimate / counted
/// 1.2 to 1.5 from C_psi = 1 to 1000 (rate 240 to 2.3e5), 1.6 to 3.2 at the paper's point and
/// C_psi = 0, 1.4 at C_theta = 100, 1.0 at gravity 0.01; low at gravity 100 and density 100
/// (0.6), semi_minor 0.01 (0.7), semi_major 100 (0.13) and b = 100 (0.01: 3e5 steps a period
/// at rate 42, where the capsized body's spin, not the Jacobian's rate, sets the step: the
/// term of [`NONLINEAR_STEPS_PER_RADIAN`]).
const NONLINEAR_STEPS_BASE: f64 = 600.0;
/// Steps per period per sqrt of the rate: the accuracy-limited steps of a moderately fast
/// roll (C_psi = 1: 3552 counted at rate 233).
const NONLINEAR_STEPS_SQRT: f64 = 200.0;
/// Steps per period per unit rate: the stability limit 2 pi / 3.3 of Dopri5 (C_psi = 1000:
/// 446464 counted at rate 2.3e5).
const NONLINEAR_STEPS_LINEAR: f64 = 2.0;

/// A-priori Dopri5 steps of [`nonlinear`] over `periods` periods from psi0 (before any work):
/// periods x the steps per period at the fastest rate of the full sleigh at the point
/// ([`nonlinear_rate`]) and for the roll angle a capsized body could sweep
/// ([`nonlinear_spin`]). Infinite where the rate is not finite.
pub fn nonlinear_steps(body: &Body, point: &PhysicalPoint, psi0: f64, periods: u32) -> f64 {
    if point.roll.xi_bar() < NONLINEAR_RUNAWAY_XI0 {
        return f64::INFINITY;
    }
    let per_period = nonlinear_steps_per_period(nonlinear_rate(body, point, psi0))
        + NONLINEAR_STEPS_PER_RADIAN * nonlinear_spin(body, point, psi0);
    let n = f64::from(periods.max(1)) * per_period;
    if n.is_nan() { f64::INFINITY } else { n }
}

/// Roll angle (rad) a capsized sleigh could sweep in one period pi / Omega of its gait: the
/// roll rate sqrt(2 E / I) it reaches where the roll takes all the energy of the start on the
/// limit cycle (its kinetic energy and the range 2 |(m - rho_w V) g h| of the potential;
/// I = I_x + m44 + (m + m22) h^2, the roll entry of M), times the period. The Jacobian's rate
/// at the start does not see this: at `fig4a-periodic-damping --set body.b=100` (u_c = 270 m/s,
/// 64 kJ) the body capsizes in the first period and spins at ~1000 rad/s, and Dopri5 took
/// 1.7e5 steps a period (rate 25 gives 1.6e3).
fn nonlinear_spin(body: &Body, point: &PhysicalPoint, psi0: f64) -> f64 {
    let omega = point.gait.omega;
    let body = body.with_c_psi(point.c_psi);
    let start = SleighState::on_limit_cycle(&point.limit_cycle, omega, psi0, 0.0);
    let m = sleigh::mass_matrix(&body, 0.0);
    let potential = body.net_mass() * body.params.gravity * body.params.h;
    let kinetic = start.energy(&body) - potential * psi0.cos();
    let rate = (2.0 * (kinetic.max(0.0) + 2.0 * potential.abs()) / -m[2][2]).sqrt();
    rate * PI / omega
}

/// Dopri5 steps per radian of roll swept ([`nonlinear_spin`]): counted 13.5 at
/// `fig4a-periodic-damping --set body.b=100` (1.67e5 a period over the 1.24e4 rad bound),
/// 7.4 at `default --set body.b=100`; below the rate's steps at the presets (the default
/// body at b = 1 sweeps at most 24 rad a period: 350 steps).
const NONLINEAR_STEPS_PER_RADIAN: f64 = 15.0;

/// Mean damping below which the full sleigh's roll runs away: the negative damping pumps it
/// faster than the nonlinear terms bound it, and its rate, hence the step count, grows without
/// bound (`fig3a-mathieu` and `default` with `damping.xi_bar` held: 20 periods took 0.02 and
/// 0.08 s of CPU at -3 and -5; at -7, -10 and -100 the run failed at 1e6 steps, 0.7 s).
const NONLINEAR_RUNAWAY_XI0: f64 = -6.0;

/// psi(tau) over `periods` periods 2 pi from (psi0, psidot0) at tau = 0, sampled
/// `samples_per_period` times per period (plus the initial point), by classical RK4 with
/// sub-steps of at most [`rk4_step_bound`]. Non-finite coefficients give an empty trajectory.
/// Bounded: a run that would take more than [`SIMULATE_MAX_STEPS`] ([`simulate_steps`]) ends
/// at the last sample within them (check [`simulate_steps`] first to refuse instead).
pub fn simulate(
    eq: &HillEquation,
    model: ResponseModel,
    psi0: f64,
    psidot0: f64,
    periods: u32,
    samples_per_period: usize,
) -> Trajectory {
    let never = AtomicBool::new(false);
    simulate_cancellable(
        eq,
        model,
        (psi0, psidot0),
        periods,
        samples_per_period,
        &never,
    )
    .unwrap_or_default()
}

/// [`simulate`] from (psi0, psidot0) that returns `Err(Cancelled)` once `cancel` is set: read
/// every [`CANCEL_CHECK_STEPS`] RK4 steps or so (at least once per sample), well under a
/// millisecond of work apart.
pub fn simulate_cancellable(
    eq: &HillEquation,
    model: ResponseModel,
    (psi0, psidot0): (f64, f64),
    periods: u32,
    samples_per_period: usize,
    cancel: &AtomicBool,
) -> Result<Trajectory, Cancelled> {
    let mut out = Trajectory::default();
    if eq.validate().is_err() || !psi0.is_finite() || !psidot0.is_finite() {
        return Ok(out);
    }
    let spp = samples_per_period.max(1);
    let n = periods as usize * spp;
    let dt = TAU / spp as f64;
    let sub = (dt / rk4_step_bound(eq)).ceil().clamp(1.0, MAX_RK4_STEPS) as usize;
    let h = dt / sub as f64;
    let n = n.min((SIMULATE_MAX_STEPS / sub as f64) as usize);
    let forced = model == ResponseModel::Forced;
    out.tau.reserve(n + 1);
    out.psi.reserve(n + 1);
    out.psi_dot.reserve(n + 1);
    let mut y = [psi0, psidot0];
    out.tau.push(0.0);
    out.psi.push(y[0]);
    out.psi_dot.push(y[1]);
    let check_every = (CANCEL_CHECK_STEPS / sub).max(1);
    for k in 0..n {
        if k.is_multiple_of(check_every) && cancel.load(Ordering::Relaxed) {
            return Err(Cancelled);
        }
        y = rk4_forced(eq, forced, k as f64 * dt, y, h, sub, |_, _| {});
        if !(y[0].is_finite() && y[1].is_finite()) {
            break;
        }
        out.tau.push((k + 1) as f64 * dt);
        out.psi.push(y[0]);
        out.psi_dot.push(y[1]);
    }
    Ok(out)
}

/// [`simulate_cancellable`] reads its flag about once per this many RK4 steps.
pub const CANCEL_CHECK_STEPS: usize = 1024;

/// The forcing coefficient |C1 / (4 delta - 1)| of `eq:sol_order_e0` (Fig. 7); None at
/// delta = 1/4 where it diverges, and within [`POLE_TOLERANCE`] of it.
pub fn forcing_coefficient(eq: &HillEquation) -> Option<f64> {
    let d = 4.0 * eq.delta - 1.0;
    let v = (eq.forcing.c1_amplitude() / d).abs();
    (d.abs() > POLE_TOLERANCE && v.is_finite()).then_some(v)
}

/// |4 delta - 1| up to which delta counts as the pole 1/4 of [`forcing_coefficient`]: in sleigh
/// mode delta is the inverse map's image of the grid's delta, a few ulps off (0.25 comes back
/// as 0.2500000000000003, where the coefficient would print as 2e16).
pub const POLE_TOLERANCE: f64 = 1e-12;

/// The initial state x0 = (psi, psi') at tau = 0 of the steady forced response: C(tau) has
/// period 4 pi, so the steady state is the 4 pi-periodic solution x0 = (I - M_{4 pi})^{-1} p,
/// where p is the state at 4 pi from rest and M_{4 pi} the homogeneous propagator over 4 pi.
/// None unless the homogeneous equation is asymptotically stable (all |lambda| < 1).
pub fn steady_initial_state(eq: &HillEquation) -> Option<[f64; 2]> {
    if floquet::stability(eq).1 != Class::Stable {
        return None;
    }
    periodic_initial_state(eq)
}

/// The initial state x0 = (I - M_{4 pi})^{-1} p of the 4 pi-periodic forced response, whether
/// it attracts or not; None where I - M_{4 pi} is singular (or the coefficients not finite).
pub fn periodic_initial_state(eq: &HillEquation) -> Option<[f64; 2]> {
    if eq.validate().is_err() {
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
    let steps = (2.0 * TAU / rk4_step_bound(eq))
        .ceil()
        .clamp(8.0, MAX_RK4_STEPS) as usize;
    (2.0 * TAU / steps as f64, steps)
}

/// The 4 pi-periodic solution of the forced roll equation `eq:non_hom_lin`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ForcedResponse {
    /// Max |psi| over a period, rad.
    pub amplitude: f64,
    /// True when the homogeneous equation is asymptotically stable (all |lambda| < 1): every
    /// solution tends to this one, the steady response of Fig. 9. False: it exists but an
    /// undamped or growing homogeneous part does not decay.
    pub attracting: bool,
}

/// |lambda^2 - 1| below which M_{4 pi} = M^2 is taken to have the eigenvalue 1 (a multiplier
/// +-1: on a transition curve, where the periodic response does not exist).
pub const RESONANCE_TOLERANCE: f64 = 1e-9;

/// The 4 pi-periodic forced response wherever it exists, i.e. where M_{4 pi} - I is invertible
/// (no Floquet multiplier lambda with lambda^2 = 1), attracting or not (Fig. 9 with xi_bar = 0
/// has no asymptotically stable point, yet the response exists and is large near delta = 1/4).
/// None on the transition curves and for non-finite coefficients. Amplitude by harmonic balance
/// as in [`steady_amplitude`].
pub fn forced_response(eq: &HillEquation) -> Option<ForcedResponse> {
    if eq.validate().is_err() {
        return None;
    }
    let f = floquet::floquet(eq);
    response_from(eq, &f.multipliers, f.class, MAX_HARMONIC)
}

/// [`forced_response`] from the multipliers and class of the homogeneous equation already
/// known (the chart's, [`floquet::chart_stability`]: its per-point work budget then holds for
/// the amplitude layer too).
pub fn forced_response_with(
    eq: &HillEquation,
    multipliers: &[Complex<f64>; 2],
    class: Class,
) -> Option<ForcedResponse> {
    response_from(eq, multipliers, class, CHART_MAX_HARMONIC)
}

fn response_from(
    eq: &HillEquation,
    multipliers: &[Complex<f64>; 2],
    class: Class,
    max_harmonic: usize,
) -> Option<ForcedResponse> {
    if eq.validate().is_err() {
        return None;
    }
    let one = Complex::new(1.0, 0.0);
    let resonant = multipliers.iter().any(|l| {
        !(l.re.is_finite() && l.im.is_finite()) || (l * l - one).norm() < RESONANCE_TOLERANCE
    });
    if resonant {
        return None;
    }
    let amplitude = periodic_amplitude_within(eq, max_harmonic)?;
    Some(ForcedResponse {
        amplitude,
        attracting: class == Class::Stable,
    })
}

/// Largest harmonic index of the chart's amplitude layer ([`forced_response_with`]): its work
/// budget (64 unknowns; the maximum is sampled at 8 x 64 points). Harmonics up to about
/// 2 sqrt(w) matter (w = |delta| + epsilon + |xi0| + |xi periodic|), so the chart's amplitude
/// is empty beyond about w = 780, or where 127 harmonics leave a tail above 1e-14.
pub const CHART_MAX_HARMONIC: usize = 127;

/// Max |psi| (rad) of the steady (4 pi-periodic) forced response (Fig. 9); None when the
/// homogeneous equation is not asymptotically stable (all |lambda| < 1), or the coefficients are
/// not finite. [`forced_response`] also gives it where it exists without attracting.
///
/// Method: harmonic balance. C(tau) holds the odd half-harmonics e^{i k tau/2}, k = +-1, +-3, and
/// the coefficients shift harmonics by +-2 (in units of tau/2), so the periodic solution is
/// psi = sum over odd k of a_k e^{i k tau/2} (hence antiperiodic: psi(tau + 2 pi) = -psi(tau)),
/// with a tridiagonal system for the a_k, solved with partial pivoting; the truncation K grows
/// until the last harmonics are negligible (spectral accuracy, ~1e-12). The maximum over one
/// period is sampled and polished by Newton on psi' = 0. Independent of the time-stepping route
/// [`steady_initial_state`] (tests compare the two).
pub fn steady_amplitude(eq: &HillEquation) -> Option<f64> {
    if eq.validate().is_err() || floquet::stability(eq).1 != Class::Stable {
        return None;
    }
    periodic_amplitude(eq)
}

/// Max |psi| of the harmonic-balance periodic solution (no stability check).
fn periodic_amplitude(eq: &HillEquation) -> Option<f64> {
    periodic_amplitude_within(eq, MAX_HARMONIC)
}

/// [`periodic_amplitude`] with at most `max_harmonic` harmonics (None when the tail of the
/// balance is not negligible by then).
fn periodic_amplitude_within(eq: &HillEquation, max_harmonic: usize) -> Option<f64> {
    let a = steady_harmonics_within(eq, max_harmonic)?;
    // The chart locates the maximum on the harmonics above 1e-9 of the largest only (the
    // sampling costs m x len; the tail moves a sample by < 1e-9 len of the amplitude), then
    // evaluates and polishes it with all of them.
    let located = if max_harmonic < MAX_HARMONIC {
        let last = last_above(&a, 1e-9);
        &a[..=last]
    } else {
        &a[..]
    };
    let m = 8 * located.len().max(8);
    let mut best = (0.0f64, 0.0f64);
    // z = e^{i tau/2} at tau = 2 pi j / m by rotation (one sin_cos for all samples; the
    // sample only locates the maximum, which Newton then polishes).
    let (s1, c1) = (PI / m as f64).sin_cos();
    let rot = Complex::new(c1, s1);
    let mut z = Complex::new(1.0, 0.0);
    // SAMPLES samples at a time: their Horner recurrences interleave (each is a chain of
    // dependent multiply-adds), each with exactly the operations of `psi_at_z`.
    let mut j0 = 0;
    while j0 < m {
        let n = SAMPLES.min(m - j0);
        let mut zs = [Complex::new(0.0, 0.0); SAMPLES];
        for zl in zs.iter_mut().take(n) {
            *zl = z;
            z *= rot;
        }
        let values = psi_at_z_samples(located, &zs);
        for (l, v) in values.iter().enumerate().take(n) {
            let tau = TAU * (j0 + l) as f64 / m as f64;
            let v = v.abs();
            if v > best.0 {
                best = (v, tau);
            }
        }
        j0 += n;
    }
    if located.len() < a.len() {
        best.0 = psi_at(&a, best.1).abs();
    }
    let mut tau = best.1;
    for _ in 0..4 {
        let d2 = harmonic_sum(&a, tau, 2);
        if d2 == 0.0 {
            break;
        }
        let step = harmonic_sum(&a, tau, 1) / d2;
        if !step.is_finite() || step.abs() > TAU / m as f64 {
            break;
        }
        tau -= step;
    }
    let amp = best.0.max(harmonic_sum(&a, tau, 0).abs());
    amp.is_finite().then_some(amp)
}

/// Largest (odd) harmonic index k of the harmonic balance: 512 unknowns a_k.
const MAX_HARMONIC: usize = 1023;

/// The coefficients a_k (k = 1, 3, 5, ...) of the steady response
/// psi = 2 Re sum_k a_k e^{i k tau / 2}; None if the balance is singular (resonance).
pub fn steady_harmonics(eq: &HillEquation) -> Option<Vec<Complex<f64>>> {
    steady_harmonics_within(eq, MAX_HARMONIC)
}

/// [`steady_harmonics`] with at most `max_harmonic` (< MAX_HARMONIC: None when the tail is
/// still above 1e-14 there; MAX_HARMONIC: the last balance, whatever its tail).
fn steady_harmonics_within(eq: &HillEquation, max_harmonic: usize) -> Option<Vec<Complex<f64>>> {
    let w = eq.delta.abs() + eq.epsilon.abs() + eq.xi0.abs() + eq.xi_cos.hypot(eq.xi_sin);
    // Harmonics up to about 2 sqrt(w) matter; never more than MAX_HARMONIC (the float-to-int
    // cast saturates, so absurd coefficients cannot overflow or allocate without bound).
    let wanted = 2 * ((2.0 * w.sqrt()).min(MAX_HARMONIC as f64) as usize) + 15;
    if max_harmonic < MAX_HARMONIC && wanted > max_harmonic {
        return None;
    }
    let mut k_max = wanted.min(MAX_HARMONIC);
    loop {
        let a = solve_balance(eq, k_max)?;
        let negligible = last_above(&a, 1e-14) + 2 < a.len();
        if negligible || k_max >= MAX_HARMONIC {
            return Some(a);
        }
        if k_max >= max_harmonic {
            return None;
        }
        k_max = (2 * k_max + 1).min(max_harmonic);
    }
}

/// The index of the last a_j with |a_j| > rel max |a| (0 when none), compared in squared moduli
/// (no hypot per harmonic) unless they overflow.
fn last_above(a: &[Complex<f64>], rel: f64) -> usize {
    let big2 = a.iter().fold(0.0f64, |m, z| m.max(z.norm_sqr()));
    if big2.is_finite() && big2 > 0.0 {
        let bound = rel * rel * big2;
        a.iter().rposition(|z| z.norm_sqr() > bound).unwrap_or(0)
    } else {
        let big = a.iter().fold(0.0f64, |m, z| m.max(z.norm()));
        a.iter().rposition(|z| z.norm() > rel * big).unwrap_or(0)
    }
}

/// Samples of [`psi_at_z`] evaluated together.
const SAMPLES: usize = 4;

/// [`psi_at_z`] at `SAMPLES` points, bit for bit.
#[inline]
fn psi_at_z_samples(a: &[Complex<f64>], z: &[Complex<f64>; SAMPLES]) -> [f64; SAMPLES] {
    let z2: [Complex<f64>; SAMPLES] = std::array::from_fn(|l| z[l] * z[l]);
    let mut acc = [Complex::new(0.0, 0.0); SAMPLES];
    for ak in a.iter().rev() {
        for l in 0..SAMPLES {
            acc[l] = acc[l] * z2[l] + ak;
        }
    }
    std::array::from_fn(|l| 2.0 * (acc[l] * z[l]).re)
}

/// psi(tau) = 2 Re (z sum_j a_j (z^2)^j), z = e^{i tau/2}, by Horner in z^2.
fn psi_at(a: &[Complex<f64>], tau: f64) -> f64 {
    let (s, c) = (0.5 * tau).sin_cos();
    psi_at_z(a, Complex::new(c, s))
}

/// [`psi_at`] at z = e^{i tau/2}.
fn psi_at_z(a: &[Complex<f64>], z: Complex<f64>) -> f64 {
    let z2 = z * z;
    let mut acc = Complex::new(0.0, 0.0);
    for ak in a.iter().rev() {
        acc = acc * z2 + ak;
    }
    2.0 * (acc * z).re
}

/// sum over k > 0 of 2 Re (a_k (i k/2)^order e^{i k tau/2}): psi, psi' or psi'' at tau.
/// The phases e^{i k tau/2} follow by multiplication with e^{i tau} (one sin_cos per sum; the
/// sums ran ~13 per chart point, each with a sin_cos per harmonic).
fn harmonic_sum(a: &[Complex<f64>], tau: f64, order: u32) -> f64 {
    let mut acc = 0.0;
    let (s, c) = (0.5 * tau).sin_cos();
    let mut phase = Complex::new(c, s);
    let step = phase * phase;
    for (j, ak) in a.iter().enumerate() {
        let om = (2 * j + 1) as f64 / 2.0;
        // (i om)^order for order 0, 1, 2.
        let factor = match order {
            0 => Complex::new(1.0, 0.0),
            1 => Complex::new(0.0, om),
            _ => Complex::new(-om * om, 0.0),
        };
        acc += 2.0 * (ak * phase * factor).re;
        phase *= step;
    }
    acc
}

/// Harmonic balance truncated at |k| <= k_max (odd): returns a_1, a_3, ..., a_{k_max}.
fn solve_balance(eq: &HillEquation, k_max: usize) -> Option<Vec<Complex<f64>>> {
    let kk = k_max as i64 | 1;
    let n = (kk + 1) as usize; // k = -kk, -kk + 2, ..., kk
    let i = Complex::new(0.0, 1.0);
    // epsilon cos(tau - gamma) = E e^{i tau} + conj(E) e^{-i tau}; likewise xi's periodic part.
    let e = Complex::from_polar(0.5 * eq.epsilon, -eq.gamma);
    let x = Complex::new(0.5 * eq.xi_cos, -0.5 * eq.xi_sin);
    let f = &eq.forcing;
    let f1 = Complex::new(0.5 * f.c1, -0.5 * f.s1);
    let f3 = Complex::new(0.5 * f.c3, -0.5 * f.s3);
    let mut dl = vec![Complex::new(0.0, 0.0); n];
    let mut d = vec![Complex::new(0.0, 0.0); n];
    let mut du = vec![Complex::new(0.0, 0.0); n];
    let mut b = vec![Complex::new(0.0, 0.0); n];
    for j in 0..n {
        let k = -kk + 2 * j as i64;
        let om = k as f64 / 2.0;
        d[j] = Complex::new(eq.delta - om * om, om * eq.xi0);
        if j > 0 {
            dl[j - 1] = e + x * i * (om - 1.0);
        }
        if j + 1 < n {
            du[j] = e.conj() + x.conj() * i * (om + 1.0);
        }
        b[j] = match k {
            1 => f1,
            -1 => f1.conj(),
            3 => f3,
            -3 => f3.conj(),
            _ => Complex::new(0.0, 0.0),
        };
    }
    gtsv(&mut dl, &mut d, &mut du, &mut b)?;
    if b.iter().any(|z| !z.re.is_finite() || !z.im.is_finite()) {
        return None;
    }
    Some(b[n / 2..].to_vec())
}

/// Tridiagonal solve with partial pivoting (LAPACK gtsv): dl[i] = A[i+1][i], d[i] = A[i][i],
/// du[i] = A[i][i+1]; the solution replaces b. None if singular.
fn gtsv(
    dl: &mut [Complex<f64>],
    d: &mut [Complex<f64>],
    du: &mut [Complex<f64>],
    b: &mut [Complex<f64>],
) -> Option<()> {
    let n = d.len();
    let zero = Complex::new(0.0, 0.0);
    for i in 0..n.saturating_sub(1) {
        let (pd, pl) = (d[i].norm_sqr(), dl[i].norm_sqr());
        let keep = if pd.is_finite() && pl.is_finite() {
            pd >= pl
        } else {
            d[i].norm() >= dl[i].norm()
        };
        if keep {
            if d[i] == zero {
                return None;
            }
            let fact = dl[i] / d[i];
            d[i + 1] -= fact * du[i];
            let bi = b[i];
            b[i + 1] -= fact * bi;
            dl[i] = zero;
        } else {
            let fact = d[i] / dl[i];
            d[i] = dl[i];
            let temp = d[i + 1];
            d[i + 1] = du[i] - fact * temp;
            if i + 2 < n {
                dl[i] = du[i + 1];
                du[i + 1] = -fact * dl[i];
            } else {
                dl[i] = zero;
            }
            du[i] = temp;
            let tb = b[i];
            b[i] = b[i + 1];
            b[i + 1] = tb - fact * b[i + 1];
        }
    }
    if d[n - 1] == zero {
        return None;
    }
    b[n - 1] /= d[n - 1];
    if n > 1 {
        b[n - 2] = (b[n - 2] - du[n - 2] * b[n - 1]) / d[n - 2];
    }
    for i in (0..n.saturating_sub(2)).rev() {
        b[i] = (b[i] - du[i] * b[i + 1] - dl[i] * b[i + 2]) / d[i];
    }
    Some(())
}

/// Max |psi| of the steady response by time stepping: RK4 from [`steady_initial_state`] over
/// 4 pi, with the maximum refined between steps by the cubic Hermite interpolant of
/// (psi, psi'). Accurate to about 1e-6; an independent check of [`steady_amplitude`].
pub fn steady_amplitude_rk4(eq: &HillEquation) -> Option<f64> {
    steady_initial_state(eq)?;
    periodic_amplitude_rk4(eq)
}

/// [`steady_amplitude_rk4`] for the periodic response whether it attracts or not (from
/// [`periodic_initial_state`]): the independent check of [`forced_response`].
pub fn periodic_amplitude_rk4(eq: &HillEquation) -> Option<f64> {
    let x0 = periodic_initial_state(eq)?;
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

/// The full nonlinear sleigh at a physical point, sampled like a roll [`Trajectory`].
#[derive(Debug, Clone, PartialEq, Default)]
pub struct NonlinearTrajectory {
    /// tau = 2 Omega t, psi (rad) and d psi / d tau.
    pub roll: Trajectory,
    /// Time t, s.
    pub t: Vec<f64>,
    /// Forward speed u, m/s.
    pub u: Vec<f64>,
    /// Yaw rate thetadot, rad/s.
    pub theta_dot: Vec<f64>,
}

/// The full nonlinear sleigh `eq:full` (model::sleigh::simulate, adaptive) at `point`, with the
/// point's C_psi, starting on the planar limit cycle at t = 0 (u = u_c + alpha_c,
/// thetadot = beta_c) with roll psi0 (rad) and d psi / d tau = psidot0 (so psidot = 2 Omega
/// psidot0 in rad/s). `periods` periods of tau (each pi / Omega seconds), `samples_per_period`
/// samples each, plus the initial point. Compare with [`simulate`] of
/// `HillEquation::from_roll(&point.roll)`.
pub fn nonlinear(
    body: &Body,
    point: &PhysicalPoint,
    psi0: f64,
    psidot0: f64,
    periods: u32,
    samples_per_period: usize,
) -> Result<NonlinearTrajectory, ModelError> {
    let never = AtomicBool::new(false);
    nonlinear_cancellable(
        body,
        point,
        (psi0, psidot0),
        periods,
        samples_per_period,
        &never,
    )
}

/// [`nonlinear`] from (psi0, psidot0) that stops with
/// `ModelError::Ode(OdeError::Cancelled)` once `cancel` is set (read every
/// `numerics::ode::CANCEL_CHECK_STEPS` Dopri5 steps).
pub fn nonlinear_cancellable(
    body: &Body,
    point: &PhysicalPoint,
    (psi0, psidot0): (f64, f64),
    periods: u32,
    samples_per_period: usize,
    cancel: &AtomicBool,
) -> Result<NonlinearTrajectory, ModelError> {
    let omega = point.gait.omega;
    let body = body.with_c_psi(point.c_psi);
    let spp = samples_per_period.max(1);
    let n = periods.max(1) as usize * spp;
    let period_t = PI / omega;
    let dt = period_t / spp as f64;
    let samples: Vec<f64> = (0..=n).map(|k| k as f64 * dt).collect();
    let t_end = n as f64 * dt;
    let initial =
        SleighState::on_limit_cycle(&point.limit_cycle, omega, psi0, 2.0 * omega * psidot0);
    // The run's work budget (callers refuse beforehand what `nonlinear_steps` puts beyond it;
    // what the estimate misses fails here, within about a second).
    let opts = Dopri5Options {
        max_steps: NONLINEAR_MAX_STEPS,
        ..sleigh::default_options()
    };
    let states =
        sleigh::simulate_cancellable(&body, point.gait, initial, t_end, &samples, &opts, cancel)?;
    let mut out = NonlinearTrajectory::default();
    for (t, s) in samples.iter().zip(&states) {
        out.roll.tau.push(2.0 * omega * t);
        out.roll.psi.push(s.psi);
        out.roll.psi_dot.push(s.psi_dot / (2.0 * omega));
        out.t.push(*t);
        out.u.push(s.u);
        out.theta_dot.push(s.theta_dot);
    }
    Ok(out)
}
