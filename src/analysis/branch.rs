//! The upright branch of forced periodic orbits of `eq:full` (beyond the paper): the one orbit
//! per gait whose Floquet multipliers are the full model's analogue of the paper's verdict,
//! defined as the orbit continued from the small-forcing (small-roll) limit.
//!
//! Homotopy: the torque amplitude A_s = s A, s in [0, 1], at fixed Omega and body. At s = 0 the
//! upright sleigh at rest (y = 0) is the periodic orbit (an equilibrium, asymptotically stable
//! with the damping C_u, C_theta, C_psi); for small s the orbit is the linear response of order
//! s, the small gait of `eq:lc` with the small forced roll of `eq:non_hom_lin`, where the
//! linearisation behind the paper's verdict holds. The branch is followed in s by
//! natural-parameter continuation:
//!
//! - predictor: the tangent dy(0)/ds = A (I - Phi)^-1 dy(T)/dA, from the variational equations
//!   at the last orbit; at rest, the linear response to the torque itself plus the part of the
//!   orbit quadratic in s (the curvature at rest, above all the mean forward speed, which the
//!   tangent misses: without it the first step was rejected as a jump at most points; the same
//!   orbits, measured on whole grids with the CLI, and a quarter fewer variational periods);
//! - corrector: Newton shooting, at most [`CORRECTOR_NEWTON`] iterations to a residual of
//!   [`CORRECTOR_TOLERANCE`], accepted only when it
//!   ends within [`JUMP`] times the predictor's step plus [`JUMP_ABS`] of the prediction (it
//!   did not jump to another orbit). Few iterations on purpose: a corrector that needs more
//!   started far from the branch (the branch bends within the step), and where it bends
//!   towards a fold a long step can converge to a nearby orbit of another branch that the
//!   distance test cannot tell apart; the step is halved instead;
//! - step ([`Continuation`]): 1/4 at first, doubled after an accepted step (at most 1/2),
//!   halved when rejected or when the prediction moves y(0) by more than [`MAX_PREDICTION`]
//!   (nondimensional), down to [`MIN_STEP`].
//!
//! The result does not depend on the step sizes: on the default 20 x 10 grids of the default
//! body and of C_psi = 0.05 the orbit is the one a continuation with steps of 1/256 to 1/64
//! finds, at every point but one (which capsizes either way; measured once with the CLI); a
//! test checks the points next to folds, where longer steps jumped, against steps of 1/128 to
//! 1/32.
//!
//! Where the continuation cannot pass some s < 1 (a fold: a multiplier through +1, a
//! saddle-node of the branch) there is no upright branch at this gait (the motion continued
//! from small forcing jumps elsewhere): an error, reported as no orbit, that says where the
//! continuation stopped ([`orbit::Stop`]): its step fell below [`MIN_STEP`] (`fold`), I - Phi
//! became singular (`singular`), or it spent its budget of
//! [`orbit::MAX_PERIODS_INTEGRATED`] periods first (`budget`: the branch bends so strongly
//! that the steps stay short; whether it would pass s = 1 with more work is not known, so
//! such a point has no verdict of its own, not a proven fold). The orbit reached at
//! s = 1 is refined by [`orbit::solve`] (steps along it, a-posteriori step doubling) from the
//! continuation's end, and accepted only within 1e-3 (nondimensional) of it.
//!
//! It depends on (body, gait) only: the same orbit for one point, a chart point of any grid,
//! any shard, and the explorer.

use super::orbit::distance;
use super::orbit::{self, OrbitError, OrbitOptions, PeriodicOrbit, Stop};
use crate::model::body::Body;
use crate::model::full::{self, State};
use crate::model::limit_cycle::Gait;
use crate::numerics::count;
use nalgebra::{Complex, Matrix4, Vector4};

/// Newton iterations of one corrector.
pub const CORRECTOR_NEWTON: usize = 3;
/// Residual (SI units) at which a corrector before s = 1 stops (the final orbit is refined to
/// the full tolerance by [`orbit::solve`]).
pub const CORRECTOR_TOLERANCE: f64 = 1e-6;
/// The corrector may end at most this fraction of the predictor's step (nondimensional) from
/// the prediction (plus 1e-6 for rounding).
pub const JUMP: f64 = 0.5;
/// Allowed on top of [`JUMP`] times the step (nondimensional): a tangent misses the parts of
/// the orbit quadratic in A (the mean forward speed), so the corrector moves by more than the
/// linear prediction; coexisting orbits differ by far more.
pub const JUMP_ABS: f64 = 0.05;
/// Largest nondimensional change of y(0) that a predictor step may make.
pub const MAX_PREDICTION: f64 = 0.5;
/// Smallest step in s.
pub const MIN_STEP: f64 = 1.0 / 1024.0;

/// The tangent dy(0)/dA of the branch at an orbit (variational period `v` from its y0):
/// (I - Phi) dy0/dA = dy(T)/dA. None where I - Phi is singular (a fold).
fn tangent(v: &orbit::Variational) -> Option<State> {
    let m = Matrix4::from_fn(|i, k| if i == k { 1.0 } else { 0.0 } - v.monodromy[i][k]);
    let rhs = Vector4::from_fn(|i, _| v.d_amplitude[i]);
    let x = m.lu().solve(&rhs)?;
    let t: State = std::array::from_fn(|i| x[i]);
    t.iter().all(|v| v.is_finite()).then_some(t)
}

/// The tangent at rest, dy(0)/dA at A = 0: the initial value of the T-periodic solution of
/// the linearisation at rest w' = L w + b sin(Omega t) (L the Jacobian at y = 0, b = d f / d A
/// per unit sin(Omega t)), w(0) = Im x with (i Omega - L) x = b. The exact value of what the
/// variational equations give to the integrator's accuracy. None where i Omega - L is singular.
fn tangent_at_rest(body: &Body, omega: f64) -> Option<State> {
    let rest = Gait {
        amplitude: 0.0,
        omega,
    };
    let (_, l, b) = full::field_jacobian_and_amplitude_forced(body, rest, 1.0, &[0.0; 4]);
    let m = Matrix4::from_fn(|i, k| Complex::new(-l[i][k], if i == k { omega } else { 0.0 }));
    let rhs = Vector4::from_fn(|i, _| Complex::new(b[i], 0.0));
    let x = m.lu().solve(&rhs)?;
    let t: State = std::array::from_fn(|i| x[i].im);
    t.iter().all(|v| v.is_finite()).then_some(t)
}

/// The curvature of the branch at rest, d^2 y(0) / dA^2 at A = 0 (the part of the orbit
/// quadratic in A, above all the mean forward speed, which the tangent at rest misses): with
/// the period map P(y, A) and the tangent t at rest, F(e) = P(e t, e) - e t has F(0) = F'(0) = 0
/// and F''(0) = P_yy[t, t] + 2 P_yA t + P_AA = (I - Phi) y'', Phi = exp(L T) the monodromy at
/// rest. F''(0) by the central difference (F(e) + F(-e)) / e^2 (odd terms cancel; two periods
/// of the state alone at `steps` steps), e = A / 64. A predictor only: None where A = 0 or
/// I - Phi is singular.
fn curvature_at_rest(body: &Body, gait: Gait, t: &State, steps: usize) -> Option<State> {
    let e = gait.amplitude / 64.0;
    if e.is_nan() || e <= 0.0 {
        return None;
    }
    let f = |e: f64| {
        let g = Gait {
            amplitude: e,
            omega: gait.omega,
        };
        let y: State = std::array::from_fn(|i| e * t[i]);
        let end = orbit::period_map(body, g, 0.0, &y, steps);
        Vector4::from_fn(|i, _| end[i] - y[i])
    };
    let f2 = (f(e) + f(-e)) / (e * e);
    let rest = Gait {
        amplitude: 0.0,
        omega: gait.omega,
    };
    let (_, l, _) = full::field_jacobian_and_amplitude_forced(body, rest, 1.0, &[0.0; 4]);
    let phi = (Matrix4::from_fn(|i, k| l[i][k]) * (std::f64::consts::TAU / gait.omega)).exp();
    let x = (Matrix4::identity() - phi).lu().solve(&f2)?;
    let c: State = std::array::from_fn(|i| x[i]);
    c.iter().all(|v| v.is_finite()).then_some(c)
}

/// The upright branch at `gait` (see the module doc). `opts.steps_per_period`: the least step
/// count (raised a priori by [`orbit::steps_for`] at rest; along the final orbit by
/// [`orbit::solve`]).
pub fn upright_branch(
    body: &Body,
    gait: Gait,
    opts: &OrbitOptions,
) -> Result<PeriodicOrbit, OrbitError> {
    continue_branch(body, gait, opts).map(|b| b.orbit)
}

/// The steps in s of the continuation (see the module doc).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Continuation {
    /// The first step from rest.
    pub first_step: f64,
    /// The longest step.
    pub max_step: f64,
}

impl Default for Continuation {
    fn default() -> Self {
        Self {
            first_step: 0.25,
            max_step: 0.5,
        }
    }
}

/// The upright branch and the step count its continuation used.
#[derive(Debug, Clone, PartialEq)]
pub struct Branch {
    /// The orbit, refined ([`orbit::solve`]).
    pub orbit: PeriodicOrbit,
    /// Steps per period of the continuation (at most the orbit's): the step count at which
    /// other starts are located cheaply ([`super::orbit_set`]).
    pub continuation_steps: usize,
}

/// [`upright_branch`], with the continuation's step count.
pub fn continue_branch(body: &Body, gait: Gait, opts: &OrbitOptions) -> Result<Branch, OrbitError> {
    continue_branch_with(body, gait, opts, &Continuation::default())
}

/// [`continue_branch`] with other steps in s (the same branch; for tests of that).
pub fn continue_branch_with(
    body: &Body,
    gait: Gait,
    opts: &OrbitOptions,
    steps_in_s: &Continuation,
) -> Result<Branch, OrbitError> {
    orbit::check_inputs(gait, opts)?;
    let (omega, b) = (gait.omega, body.params.b);
    let steps = orbit::steps_for(body, gait, &[], opts.steps_per_period);
    let at = |s: f64| Gait {
        amplitude: s * gait.amplitude,
        omega,
    };
    let fail = |s: f64, residual: f64, stop: Stop| OrbitError::NoConvergence {
        amplitude: gait.amplitude,
        omega,
        reached: s * gait.amplitude,
        residual,
        stop,
    };
    let mut s = 0.0;
    let mut y: State = [0.0; 4];
    let _continuation = count::phase(count::Phase::Continuation);
    let mut dyda = tangent_at_rest(body, omega).ok_or(fail(0.0, f64::INFINITY, Stop::Singular))?;
    // d^2 y / dA^2, at rest only (dropped after the first step).
    let mut curvature = curvature_at_rest(body, gait, &dyda, steps);
    let mut last_v = None;
    let mut ds: f64 = steps_in_s.first_step;
    let mut budget = orbit::MAX_PERIODS_INTEGRATED;
    let corrector = OrbitOptions {
        max_newton: CORRECTOR_NEWTON,
        tolerance: CORRECTOR_TOLERANCE,
        steps_per_period: steps,
    };
    let mut best_r = f64::INFINITY;
    while s < 1.0 {
        let next = (s + ds).min(1.0);
        let da = (next - s) * gait.amplitude;
        let pred: State = std::array::from_fn(|i| match curvature {
            Some(c) => y[i] + da * dyda[i] + 0.5 * da * da * c[i],
            None => y[i] + da * dyda[i],
        });
        let step = distance(&pred, &y, omega, b);
        if step > MAX_PREDICTION && ds > MIN_STEP {
            count::event(count::Event::PredictionHalved);
            ds *= 0.5;
            continue;
        }
        let run = orbit::newton(body, at(next), pred, &corrector, &mut budget);
        let jumped = distance(&run.at.y, &pred, omega, b) > JUMP * step + JUMP_ABS;
        count::event(count::Event::Corrector);
        count::event(match (run.ok, jumped) {
            (true, false) => count::Event::Accepted,
            (_, true) => count::Event::Jumped,
            _ => count::Event::NotConverged,
        });
        (0..run.iterations).for_each(|_| count::event(count::Event::CorrectorIteration));
        if run.ok && !jumped {
            s = next;
            y = run.at.y;
            curvature = None;
            match tangent(&run.at.v) {
                Some(t) => dyda = t,
                None if s >= 1.0 => {}
                None => return Err(fail(s, run.at.r, Stop::Singular)),
            }
            last_v = Some(run.at.v);
            ds = (2.0 * ds).min(steps_in_s.max_step);
        } else {
            if next >= 1.0 {
                best_r = best_r.min(run.at.r);
            }
            // Halve the step actually tried (a step cut at s = 1 is shorter than ds; halving
            // ds alone could retry the same corrector).
            ds = 0.5 * (next - s);
            if budget == 0 {
                return Err(fail(s, best_r, Stop::Budget));
            }
            if ds < MIN_STEP {
                return Err(fail(s, best_r, Stop::Fold));
            }
        }
    }
    let _refinement = count::phase(count::Phase::Refinement);
    // The last corrector's variational period (at s = 1, from y, with `steps` steps) starts
    // the refinement.
    let refined = orbit::solve_seeded(
        body,
        gait,
        y,
        last_v,
        &OrbitOptions {
            steps_per_period: steps,
            ..*opts
        },
    )
    .map_err(|e| match e {
        // The branch was followed to s = 1; its refinement did not converge.
        OrbitError::NoConvergence { residual, .. } => fail(1.0, residual, Stop::Refinement),
        e => e,
    })?;
    let moved = distance(&refined.y0, &y, omega, b);
    if moved > 1e-3 {
        return Err(fail(1.0, refined.residual, Stop::Refinement));
    }
    Ok(Branch {
        orbit: PeriodicOrbit {
            continued: true,
            ..refined
        },
        continuation_steps: steps,
    })
}

/// Newton from `start` ([`orbit::solve`]); where that fails, the upright branch
/// ([`upright_branch`], continuation in A from rest).
pub fn find(
    body: &Body,
    gait: Gait,
    start: State,
    opts: &OrbitOptions,
) -> Result<PeriodicOrbit, OrbitError> {
    orbit::solve(body, gait, start, opts).or_else(|_| upright_branch(body, gait, opts))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::body::BodyParams;

    /// The curvature at rest is the second derivative of the orbits found by Newton at small
    /// torques: with y0(0) = 0, (y0(2h) - 2 y0(h)) / h^2 = y'' + h y''' + O(h^2), so the
    /// Richardson limit 2 D(h/2) - D(h) is y''. The u component (the mean forward speed, even in
    /// A; the tangent at rest is 0 there) is what the first step needs; the others are 0 (odd
    /// in A: the symmetry (thetadot, psidot, psi, A) -> -(thetadot, psidot, psi, A)). The
    /// central difference's own error is O(e^2) (e = A / 64): a small A here.
    #[test]
    fn the_curvature_at_rest_is_the_second_derivative_of_the_small_torque_orbits() {
        let body = Body::new(BodyParams::default()).unwrap();
        let omega = 0.7381217946913252;
        let steps = 168;
        let t = tangent_at_rest(&body, omega).unwrap();
        let c = curvature_at_rest(
            &body,
            Gait {
                amplitude: 1.0 / 64.0,
                omega,
            },
            &t,
            steps,
        )
        .unwrap();
        let h = 1e-3;
        let opts = OrbitOptions {
            steps_per_period: steps,
            ..OrbitOptions::default()
        };
        let y0 = |a: f64| {
            let g = Gait {
                amplitude: a,
                omega,
            };
            let start: State = std::array::from_fn(|i| a * t[i]);
            orbit::newton_orbit(&body, g, start, &opts).unwrap().y0
        };
        let d = |h: f64| -> State {
            let (y1, y2) = (y0(h), y0(2.0 * h));
            std::array::from_fn(|i| (y2[i] - 2.0 * y1[i]) / (h * h))
        };
        let (coarse, fine) = (d(h), d(0.5 * h));
        let second: State = std::array::from_fn(|i| 2.0 * fine[i] - coarse[i]);
        assert!(t[0].abs() < 1e-12, "{t:?}");
        assert!(
            c[0].abs() > 1.0 && c[1..].iter().all(|v| *v == 0.0),
            "{c:?}"
        );
        let scale = c[0].abs();
        for i in 0..4 {
            assert!(
                (second[i] - c[i]).abs() < 1e-4 * scale,
                "{i}: {second:?} vs {c:?}"
            );
        }
    }
}
