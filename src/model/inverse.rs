//! The inverse map (delta, epsilon [, xi_bar]) -> (A, Omega [, C_psi]) of the paper's charts
//! (section 3.2: "we first calculate [A, Omega, u_c, ...] for each point in the delta-epsilon
//! space").
//!
//! Reduction to one monotone equation. At fixed Omega the limit cycle depends on s = B2 only
//! through u_c = K s/(2 C_u) and U = K B^2/(2 (C_u + i w)) (see `limit_cycle::HbCubic`), so
//! `eq:delta` and `eq:epsilon` become
//!   delta   = D0/(4 Omega^2) - s (c + sigma_3)/(8 Omega^2 sigma_1),
//!   epsilon = s E(Omega)/(8 Omega^2 sigma_1),
//! with c = K^2 h^2, D0 = -sigma_4 (m - rho_w V) g h/sigma_1, z = C_u/(C_u - i w),
//! E = |sigma_3 + c z| = sqrt(sigma_3^2 + c (2 sigma_3 + c) x), x = Re z = 1/(1 + y^2),
//! y = w/C_u = 2 Omega (m+m11)/C_u. Eliminating s:
//!   H(y) = D0 (m+m11)^2/(C_u^2 y^2) - epsilon (c + sigma_3)/E(y) - delta = 0.
//! When D0 > 0 (lighter than water), c + sigma_3 > 0 and 2 sigma_3 + c > 0 (true for the
//! default body with either added-mass model), H is strictly decreasing in y, from +inf at
//! y = 0 to -(epsilon R_inf + delta) at y = inf, R_inf = (c + sigma_3)/|sigma_3|: one root
//! exactly when delta > -epsilon R_inf, found by Newton's method in v = 1/y^2 (as a function of v,
//! H is increasing and concave, so Newton converges monotonically from the left end of an explicit
//! bracket; no exp or ln per evaluation), with Brent in ln y inside explicit bounds as the
//! fallback where Newton has not converged to rounding. As delta
//! approaches -epsilon R_inf from above, Omega, s and A grow without bound (the edge of the
//! reachable region). Any other body falls back to a bounded scan in ln y (smallest-A root).
//! Then s = 8 Omega^2 sigma_1 epsilon / E, A = sqrt(s |Z(s)|^2) and the limit cycle follow
//! explicitly. C_psi enters neither delta nor epsilon.

use super::ModelError;
use super::body::Body;
use super::limit_cycle::{Gait, HbCubic, LimitCycle};
use super::roll::RollCoefficients;
use crate::numerics::roots::brent;
use serde::{Deserialize, Serialize};

/// A point of the physical model: the gait, the roll damping and everything derived.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PhysicalPoint {
    /// Torque amplitude A (N m) and frequency Omega (rad/s).
    pub gait: Gait,
    /// Roll damping C_psi used for `roll`, kg m^2/s (may be negative when solved from a target
    /// xi_bar).
    pub c_psi: f64,
    /// The planar limit cycle.
    pub limit_cycle: LimitCycle,
    /// The roll coefficients.
    pub roll: RollCoefficients,
}

/// Why (delta, epsilon) has no physical point.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum InverseError {
    /// No A >= 0, Omega > 0 gives this (delta, epsilon).
    #[error("(delta, epsilon) = ({delta}, {epsilon}) is unreachable: {reason}")]
    Unreachable {
        /// Requested delta.
        delta: f64,
        /// Requested epsilon.
        epsilon: f64,
        /// Why, in words.
        reason: String,
    },
    /// The body cannot produce a limit cycle at all.
    #[error(transparent)]
    Model(#[from] ModelError),
}

/// The forward map: (A, Omega) -> limit cycle -> roll coefficients, with body.params.c_psi.
/// Every returned number is finite (extreme gaits are a typed error).
pub fn forward(body: &Body, gait: Gait) -> Result<PhysicalPoint, ModelError> {
    let lc = LimitCycle::solve(body, gait)?;
    let roll = RollCoefficients::compute(body, gait, &lc);
    if !roll.is_finite() {
        return Err(ModelError::NoLimitCycle(
            "the roll coefficients overflow f64 for this gait (Omega extreme)",
        ));
    }
    Ok(PhysicalPoint {
        gait,
        c_psi: body.params.c_psi,
        limit_cycle: lc,
        roll,
    })
}

/// The inverse map (delta, epsilon) -> (A, Omega), using body.params.c_psi for the damping.
/// epsilon = 0 maps to A = 0 (no torque, Omega from delta alone) when delta > 0.
pub fn inverse(body: &Body, delta: f64, epsilon: f64) -> Result<PhysicalPoint, InverseError> {
    let unreachable = |reason: String| InverseError::Unreachable {
        delta,
        epsilon,
        reason,
    };
    if !(delta.is_finite() && epsilon.is_finite()) {
        return Err(unreachable("delta and epsilon must be finite".into()));
    }
    if epsilon < 0.0 {
        return Err(unreachable(
            "epsilon is an amplitude, it must be >= 0".into(),
        ));
    }
    if body.params.c_u <= 0.0 {
        return Err(ModelError::NoLimitCycle("body.c_u must be > 0").into());
    }
    let map = Map::new(body);
    let y = map.solve(delta, epsilon).map_err(unreachable)?;
    let omega = map.omega(y);
    let s = 8.0 * omega * omega * body.sigma1 * epsilon / map.e(y);
    let (amplitude, lc) = LimitCycle::from_b2(body, omega, s);
    if !(omega.is_finite() && amplitude.is_finite() && omega > 0.0 && lc.u_c.is_finite()) {
        return Err(unreachable(
            "at the edge of the reachable region (A or Omega not finite)".into(),
        ));
    }
    let gait = Gait { amplitude, omega };
    let roll = RollCoefficients::compute(body, gait, &lc);
    // Guard against silent numerical failure near the edge.
    let scale = delta.abs() + epsilon + 1e-300;
    if !roll.is_finite()
        || (roll.delta - delta).abs() > 1e-7 * scale
        || (roll.epsilon - epsilon).abs() > 1e-7 * scale
    {
        return Err(unreachable(format!(
            "too close to the edge of the reachable region to resolve (A = {amplitude:e} N m, Omega = {omega:e} rad/s)"
        )));
    }
    Ok(PhysicalPoint {
        gait,
        c_psi: body.params.c_psi,
        limit_cycle: lc,
        roll,
    })
}

/// The inverse map holding the mean damping: also solves
/// C_psi = (xi_bar Omega - xi_2 u_c)/xi_1 (`eq:avg_damping`). A negative C_psi is reported,
/// not rejected (it means the target needs an active roll "anti-damping").
pub fn inverse_with_xi_bar(
    body: &Body,
    delta: f64,
    epsilon: f64,
    xi_bar: f64,
) -> Result<PhysicalPoint, InverseError> {
    if !xi_bar.is_finite() {
        return Err(InverseError::Unreachable {
            delta,
            epsilon,
            reason: format!("xi_bar must be finite (got {xi_bar})"),
        });
    }
    let mut p = inverse(body, delta, epsilon)?;
    let om = p.gait.omega;
    let c_psi = (xi_bar * om - body.xi2 * p.limit_cycle.u_c) / body.xi1;
    p.c_psi = c_psi;
    p.roll.xi0 = (body.xi1 * c_psi + body.xi2 * p.limit_cycle.u_c) / om;
    if !(c_psi.is_finite() && p.roll.xi0.is_finite()) {
        return Err(InverseError::Unreachable {
            delta,
            epsilon,
            reason: format!("xi_bar = {xi_bar} needs a C_psi beyond the f64 range"),
        });
    }
    Ok(p)
}

/// Everything of H(y) that does not depend on (delta, epsilon).
struct Map {
    /// D0 (m+m11)^2 / C_u^2.
    a0: f64,
    /// c + sigma_3.
    num: f64,
    /// sigma_3^2.
    e0: f64,
    /// c (2 sigma_3 + c).
    beta: f64,
    /// C_u / (2 (m+m11)): Omega = y * this.
    omega_per_y: f64,
    /// |sigma_3|.
    abs_s3: f64,
    monotone: bool,
}

impl Map {
    fn new(body: &Body) -> Map {
        let cubic = HbCubic::new(body, 1.0);
        let h = body.params.h;
        let c = cubic.k * cubic.k * h * h;
        let s3 = body.sigma3;
        let cu = body.params.c_u;
        let mm1 = body.m_axial();
        let d0 = -body.sigma4 * body.net_mass() * body.params.gravity * h / body.sigma1;
        let a0 = d0 * mm1 * mm1 / (cu * cu);
        let num = c + s3;
        let beta = c * (2.0 * s3 + c);
        Map {
            a0,
            num,
            e0: s3 * s3,
            beta,
            omega_per_y: cu / (2.0 * mm1),
            abs_s3: s3.abs(),
            monotone: a0 > 0.0 && num > 0.0 && beta >= 0.0 && s3 != 0.0,
        }
    }

    fn omega(&self, y: f64) -> f64 {
        y * self.omega_per_y
    }

    fn e(&self, y: f64) -> f64 {
        (self.e0 + self.beta / (1.0 + y * y)).sqrt()
    }

    fn h(&self, y: f64, delta: f64, epsilon: f64) -> f64 {
        self.a0 / (y * y) - epsilon * self.num / self.e(y) - delta
    }

    /// G(v) = H(1/sqrt v) and its derivative G'(v): with x = 1/(1 + y^2) = v/(1 + v) and
    /// R = (c + sigma_3)/E, G(v) = a0 v - epsilon R(v) - delta and
    /// G'(v) = a0 + epsilon R beta / (2 E^2 (1 + v)^2).
    #[inline]
    fn g(&self, v: f64, delta: f64, epsilon: f64) -> (f64, f64) {
        let w = 1.0 + v;
        let e2 = self.e0 + self.beta * (v / w);
        let r = self.num / e2.sqrt();
        (
            self.a0 * v - epsilon * r - delta,
            self.a0 + epsilon * r * self.beta / (2.0 * e2 * w * w),
        )
    }

    /// The root of H for a monotone body as v = 1/y^2, by Newton's method on G(v) = H(1/sqrt v)
    /// inside its bracket (None if it has not converged to rounding; the caller then brackets
    /// and runs Brent). G is increasing (a0 > 0, R decreasing) and concave (E^2 is concave in v,
    /// R = (c + sigma_3) / E convex decreasing), and 1 <= R <= R_inf (R = 1 at y = 0), so the
    /// root lies in [max(0, delta + epsilon), delta + epsilon R_inf] / a0 and Newton's iterates
    /// from the left end of that bracket increase monotonically to it: no exp or ln per
    /// evaluation, typically 3 to 5 evaluations where Brent in ln y took about 15 with an exp
    /// each. A step that leaves the bracket (only rounding can make one) is replaced by
    /// bisection.
    /// Also returns the number of evaluations of G.
    fn newton(&self, delta: f64, epsilon: f64, edge: f64) -> Option<(f64, usize)> {
        let mut lo = (delta + epsilon).max(0.0) / self.a0;
        let mut hi = edge / self.a0;
        let mut v = lo;
        for n in 1..=64 {
            let (g, dg) = self.g(v, delta, epsilon);
            if !(g.is_finite() && dg > 0.0 && dg.is_finite()) {
                return None;
            }
            if g < 0.0 {
                lo = v;
            } else if g > 0.0 {
                hi = v;
            } else {
                return (v > 0.0).then_some((v, n));
            }
            let step = g / dg;
            // Converged: a step at the rounding of v, or a residual at the rounding of G's
            // terms (near the edge, where a0 v and epsilon R + delta cancel, the root is
            // defined only to that).
            // (epsilon R = a0 v - delta - G is at most a0 v + |delta| + |G|.)
            let noise = 4.0 * f64::EPSILON * (2.0 * (self.a0 * v + delta.abs()) + g.abs());
            if step.abs() <= 4.0 * f64::EPSILON * v || g.abs() <= noise {
                let root = v - step;
                return (root > 0.0 && root.is_finite()).then_some((root, n));
            }
            let next = v - step;
            v = if next > lo && next < hi {
                next
            } else {
                0.5 * (lo + hi)
            };
        }
        None
    }

    /// The root of H for a monotone body by Brent's method in ln y inside explicit bounds
    /// (where [`Map::newton`] has not converged): `edge` = epsilon R_inf + delta > 0.
    fn bracketed(&self, delta: f64, epsilon: f64, edge: f64) -> Result<f64, String> {
        let h = |t: f64| self.h(t.exp(), delta, epsilon);
        let r_inf = self.num / self.abs_s3;
        // H(y) >= a0/y^2 - edge, so H > 0 below y_lo.
        let mut t_lo = (0.5 * (self.a0 / edge).sqrt()).ln();
        // H(y) <= a0/y^2 - epsilon - delta; otherwise use the y -> inf expansion and double.
        let mut t_hi = if delta + epsilon > 0.0 {
            (2.0 * (self.a0 / (delta + epsilon)).sqrt()).ln()
        } else {
            let k = self.a0 + epsilon * r_inf * self.beta / (2.0 * self.e0);
            (2.0 * (k / edge).sqrt()).ln()
        };
        let mut n = 0;
        while h(t_lo) <= 0.0 && n < 60 {
            t_lo -= 1.0;
            n += 1;
        }
        while h(t_hi) >= 0.0 && n < 120 {
            t_hi += 1.0;
            n += 1;
        }
        if !(h(t_lo) > 0.0 && h(t_hi) < 0.0) {
            return Err("too close to the edge of the reachable region".into());
        }
        brent(h, t_lo, t_hi, 1e-15)
            .map(f64::exp)
            .map_err(|e| format!("root finding failed: {e}"))
    }

    /// The root y of H, or why there is none.
    fn solve(&self, delta: f64, epsilon: f64) -> Result<f64, String> {
        let h = |t: f64| self.h(t.exp(), delta, epsilon);
        if self.monotone {
            let r_inf = self.num / self.abs_s3;
            let edge = epsilon * r_inf + delta;
            if edge <= 0.0 {
                // One number to beat, then the edge's law (rounded; + 0.0 turns -0 into 0).
                let bound = (-epsilon * r_inf * 1e6).round() / 1e6 + 0.0;
                return Err(format!(
                    "delta must exceed {bound} here (the edge delta = -{r_inf:.6} x epsilon, where A grows without bound)"
                ));
            }
            if let Some((v, _)) = self.newton(delta, epsilon, edge) {
                return Ok(1.0 / v.sqrt());
            }
            self.bracketed(delta, epsilon, edge)
        } else {
            // General body: bounded scan of ln y in [-25, 25]; a pair of roots inside one cell
            // is caught by refining every local extremum of H that does not cross zero at the
            // samples. Smallest-A root wins.
            let n = 400;
            let ts: Vec<f64> = (0..=n)
                .map(|i| -25.0 + 50.0 * i as f64 / n as f64)
                .collect();
            let hs: Vec<f64> = ts.iter().map(|&t| h(t)).collect();
            let mut brackets: Vec<(f64, f64)> = vec![];
            for i in 0..n {
                if hs[i].is_finite() && hs[i + 1].is_finite() && hs[i] * hs[i + 1] <= 0.0 {
                    brackets.push((ts[i], ts[i + 1]));
                }
            }
            for i in 1..n {
                let (a, m, c) = (hs[i - 1], hs[i], hs[i + 1]);
                let is_max = m >= a && m >= c && m < 0.0;
                let is_min = m <= a && m <= c && m > 0.0;
                // A plateau (H constant to rounding, e.g. ln y beyond ~20 where a0/y^2 and
                // beta/(1 + y^2) have vanished) is no extremum: an extremum that crosses zero
                // between samples of one sign lies at least |m| beyond m, so its neighbours
                // differ from m by about |m|, far more than rounding. Refining every plateau
                // sample cost 160 evaluations each (0.15 ms per unreachable point).
                let noise = 1e-9 * m.abs();
                if !(is_max || is_min) || ((m - a).abs() <= noise && (m - c).abs() <= noise) {
                    continue;
                }
                // Golden-section search for the extremum of H on [t_{i-1}, t_{i+1}].
                let sign = if is_max { 1.0 } else { -1.0 };
                let (mut lo, mut hi) = (ts[i - 1], ts[i + 1]);
                let g = 0.5 * (5f64.sqrt() - 1.0);
                for _ in 0..80 {
                    let x1 = hi - g * (hi - lo);
                    let x2 = lo + g * (hi - lo);
                    if sign * h(x1) > sign * h(x2) {
                        hi = x2;
                    } else {
                        lo = x1;
                    }
                }
                let te = 0.5 * (lo + hi);
                if h(te) * m <= 0.0 {
                    brackets.push((ts[i - 1], te));
                    brackets.push((te, ts[i + 1]));
                }
            }
            let mut best: Option<(f64, f64)> = None;
            for (a, b) in brackets {
                if let Ok(t) = brent(h, a, b, 1e-15) {
                    let y = t.exp();
                    let om = self.omega(y);
                    // s grows with Omega^2 / E: use it as a proxy for A.
                    let s = om * om * epsilon / self.e(y);
                    if best.is_none_or(|(_, bs)| s < bs) {
                        best = Some((y, s));
                    }
                }
            }
            best.map(|(y, _)| y).ok_or_else(|| {
                "no Omega in [1e-11, 1e11] C_u/(2(m+m11)) rad/s solves eq:delta and eq:epsilon"
                    .into()
            })
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::body::{AddedMass, BodyParams};

    /// Newton in v = 1/y^2 against the bracketed Brent in ln y (the previous method): the same
    /// Omega to 1e-14 relative over a grid of the default window and beyond, at delta = 1/4 and
    /// with epsilon = 0, and near the edge delta = -epsilon R_inf to 1e-14 times the condition
    /// of edge = epsilon R_inf + delta; and few evaluations.
    #[test]
    fn newton_agrees_with_brent() {
        for am in [AddedMass::Lamb, AddedMass::None] {
            let body = Body::new(BodyParams {
                added_mass: am,
                ..BodyParams::default()
            })
            .unwrap();
            let map = Map::new(&body);
            assert!(map.monotone);
            let r_inf = map.num / map.abs_s3;
            let (mut worst, mut most, mut count, mut total) = (0.0f64, 0, 0, 0);
            let mut check = |delta: f64, epsilon: f64| {
                let edge = epsilon * r_inf + delta;
                if edge <= 0.0 {
                    return;
                }
                let brent = map.bracketed(delta, epsilon, edge);
                let (v, n) = map
                    .newton(delta, epsilon, edge)
                    .unwrap_or_else(|| panic!("({delta}, {epsilon}): Newton did not converge"));
                let y = 1.0 / v.sqrt();
                let yb = brent.unwrap_or_else(|e| panic!("({delta}, {epsilon}): {e}"));
                // Near the edge, edge = epsilon R_inf + delta cancels: the root is only defined
                // to the rounding of edge, amplified by (|delta| + epsilon R_inf) / edge.
                let cond = (delta.abs() + epsilon * r_inf) / edge;
                let rel = (map.omega(y) - map.omega(yb)).abs() / map.omega(yb);
                assert!(
                    rel <= 1e-14 * cond,
                    "({delta}, {epsilon}): Omega off by {rel:e} (condition {cond:e})"
                );
                worst = worst.max(rel / cond);
                most = most.max(n);
                total += n;
                count += 1;
            };
            for i in 0..=80 {
                for j in 0..=40 {
                    check(-0.5 + 4.0 * i as f64 / 80.0, 2.0 * j as f64 / 40.0);
                }
            }
            for &epsilon in &[1e-12, 1e-6, 0.01, 0.3, 1.0, 5.0] {
                check(0.25, epsilon);
                for &off in &[1e-9, 1e-6, 1e-3, 0.1] {
                    check(-epsilon * r_inf * (1.0 - off), epsilon);
                }
            }
            for &delta in &[1e-8, 0.25, 1.0, 100.0] {
                check(delta, 0.0);
            }
            assert!(
                total <= 6 * count && most <= 12,
                "{am:?}: {total} evaluations for {count} roots (at most {most}), worst {worst:e}"
            );
            eprintln!(
                "{am:?}: {total} evaluations for {count} roots (at most {most}), worst {worst:e}"
            );
        }
    }
}
