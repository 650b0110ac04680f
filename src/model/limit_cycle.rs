//! The planar limit cycle by harmonic balance: `eq:lc` and `eq:parameter_eqn` (a-e), with
//! ERRATA 1 (`2 Omega beta_s sigma_4` on the left of (e)).

use serde::{Deserialize, Serialize};

/// The periodic yaw torque A sin(Omega t) (`eq:full`, Gamma).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Gait {
    /// Torque amplitude A, N m.
    pub amplitude: f64,
    /// Torque angular frequency Omega, rad/s.
    pub omega: f64,
}

/// u(t) = u_c + alpha_s sin(2 Omega t) + alpha_c cos(2 Omega t),
/// thetadot(t) = beta_s sin(Omega t) + beta_c cos(Omega t)  (`eq:lc`).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct LimitCycle {
    /// Mean forward speed u_c, m/s.
    pub u_c: f64,
    /// sin(2 Omega t) coefficient of u, m/s.
    pub alpha_s: f64,
    /// cos(2 Omega t) coefficient of u, m/s.
    pub alpha_c: f64,
    /// sin(Omega t) coefficient of the yaw rate, rad/s.
    pub beta_s: f64,
    /// cos(Omega t) coefficient of the yaw rate, rad/s.
    pub beta_c: f64,
}

use super::body::Body;
use super::{ModelError, check};

/// The harmonic balance (`eq:parameter_eqn` a-e, ERRATA 1) reduced to one real equation in
/// s = B2 = beta_s^2 + beta_c^2 at fixed Omega.
///
/// Derivation (complex amplitudes): write thetadot = Re(B e^{i Omega t}) with B = beta_c - i beta_s
/// and u = u_c + Re(U e^{2 i Omega t}) with U = alpha_c - i alpha_s. With K = (m+m22) b and
/// w = 2 Omega (m+m11), (a) gives u_c = K s / (2 C_u) and (b), (c) give U = K B^2 / (2 (C_u + i w)).
/// Then (d), (e) read Z(s) B = -i A with
/// Z(s) = C_theta + i Omega sigma_4 + s K^2 (1/(2 C_u) + 1/(4 (C_u + i w)))
///      = (C_theta + s p) + i (Omega sigma_4 - s q),
/// p = K^2 (1/(2 C_u) + C_u/(4 (C_u^2 + w^2))), q = K^2 w/(4 (C_u^2 + w^2)).
/// Taking |.|^2: the cubic  s |Z(s)|^2 = c3 s^3 + c2 s^2 + c1 s = A^2.
///
/// Uniqueness: g(s) = s |Z(s)|^2 is strictly increasing on s >= 0. Its derivative is
/// g'(s) = 3 (p^2+q^2) s^2 + 4 (p C_theta - q Omega sigma_4) s + C_theta^2 + Omega^2 sigma_4^2.
/// If p C_theta - q Omega sigma_4 >= 0 every term is >= 0. Otherwise Omega sigma_4 / C_theta >
/// p/q >= 4 (since q <= K^2/(8 C_u) <= p/4), so the vectors (p, -q) and (C_theta, Omega sigma_4)
/// are more than 76 degrees apart, (p C_theta - q Omega sigma_4)^2 < (3/4)(p^2+q^2)(C_theta^2 +
/// Omega^2 sigma_4^2), and the discriminant of g' is negative. Hence exactly one root s >= 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HbCubic {
    /// Coefficient of s^3: p^2 + q^2.
    pub c3: f64,
    /// Coefficient of s^2: 2 (p C_theta - q Omega sigma_4).
    pub c2: f64,
    /// Coefficient of s: C_theta^2 + Omega^2 sigma_4^2.
    pub c1: f64,
    /// p (see above), kg m^2 s.
    pub p: f64,
    /// q (see above), kg m^2 s.
    pub q: f64,
    /// C_theta, kg m^2/s.
    pub c_theta: f64,
    /// Omega sigma_4, kg m^2/s.
    pub omega_sigma4: f64,
    /// K = (m+m22) b, kg m.
    pub k: f64,
    /// C_u, kg/s.
    pub c_u: f64,
    /// w = 2 Omega (m+m11), kg/s.
    pub w: f64,
}

impl HbCubic {
    /// The cubic for a body at frequency Omega (rad/s). Requires C_u > 0.
    pub fn new(body: &Body, omega: f64) -> HbCubic {
        let k = body.m_transverse() * body.params.b;
        let c_u = body.params.c_u;
        let w = 2.0 * omega * body.m_axial();
        let den = c_u * c_u + w * w;
        let p = k * k * (0.5 / c_u + c_u / (4.0 * den));
        let q = k * k * w / (4.0 * den);
        let c_theta = body.params.c_theta;
        let omega_sigma4 = omega * body.sigma4;
        HbCubic {
            c3: p * p + q * q,
            c2: 2.0 * (p * c_theta - q * omega_sigma4),
            c1: c_theta * c_theta + omega_sigma4 * omega_sigma4,
            p,
            q,
            c_theta,
            omega_sigma4,
            k,
            c_u,
            w,
        }
    }

    /// Z(s) as (real, imaginary).
    #[inline]
    pub fn z(&self, s: f64) -> (f64, f64) {
        (self.c_theta + s * self.p, self.omega_sigma4 - s * self.q)
    }

    /// g(s) = s |Z(s)|^2 = A^2, N^2 m^2.
    #[inline]
    pub fn g(&self, s: f64) -> f64 {
        ((self.c3 * s + self.c2) * s + self.c1) * s
    }

    /// g'(s).
    #[inline]
    pub fn dg(&self, s: f64) -> f64 {
        (3.0 * self.c3 * s + 2.0 * self.c2) * s + self.c1
    }

    /// The unique root s >= 0 of g(s) = A^2 (safeguarded Newton inside a shrinking bracket).
    pub fn solve(&self, amplitude: f64) -> f64 {
        let a2 = amplitude * amplitude;
        if a2 == 0.0 {
            return 0.0;
        }
        // g(s) >= c3 s^3 and g(s) >= s (C_theta + s p)^2 >= s C_theta^2 bound the root above.
        let mut hi = (a2 / self.c3).cbrt();
        if self.c_theta > 0.0 {
            hi = hi.min(a2 / (self.c_theta * self.c_theta));
        }
        let mut lo = 0.0;
        let mut s = (a2 / self.c1.max(f64::MIN_POSITIVE)).min(hi);
        for _ in 0..200 {
            let r = self.g(s) - a2;
            if r > 0.0 {
                hi = s;
            } else {
                lo = s;
            }
            let d = self.dg(s);
            let mut next = s - r / d;
            if !(next > lo && next < hi && next.is_finite()) {
                next = 0.5 * (lo + hi);
            }
            if (next - s).abs() <= 4.0 * f64::EPSILON * s.abs() || hi - lo <= f64::EPSILON * hi {
                return next;
            }
            s = next;
        }
        s
    }
}

impl LimitCycle {
    /// Solve the harmonic balance `eq:parameter_eqn` a-e (ERRATA 1) for a gait with
    /// A >= 0 (N m) and Omega > 0 (rad/s): the unique root of [`HbCubic`], then
    /// beta from Z(s) B = -i A, u_c and the alphas from (a)-(c).
    pub fn solve(body: &Body, gait: Gait) -> Result<LimitCycle, ModelError> {
        check("gait.amplitude", gait.amplitude, ">= 0 and finite", |v| {
            v >= 0.0
        })?;
        check("gait.omega", gait.omega, "> 0 and finite", |v| v > 0.0)?;
        if body.params.c_u <= 0.0 {
            return Err(ModelError::NoLimitCycle(
                "body.c_u must be > 0 (with C_u = 0 the mean speed u_c is unbounded)",
            ));
        }
        let cubic = HbCubic::new(body, gait.omega);
        let finite = |v: &[f64]| v.iter().all(|x| x.is_finite());
        if !finite(&[
            cubic.c1,
            cubic.c2,
            cubic.c3,
            gait.amplitude * gait.amplitude,
        ]) {
            return Err(ModelError::NoLimitCycle(
                "the harmonic balance overflows f64 for this gait (A or Omega extreme)",
            ));
        }
        let s = cubic.solve(gait.amplitude);
        let lc = Self::from_b2_with(&cubic, s, gait.amplitude);
        if !finite(&[s, lc.u_c, lc.alpha_s, lc.alpha_c, lc.beta_s, lc.beta_c]) {
            return Err(ModelError::NoLimitCycle(
                "the harmonic balance has no finite root in f64 for this gait (A or Omega extreme)",
            ));
        }
        Ok(lc)
    }

    /// The limit cycle at frequency Omega whose yaw-rate amplitude squared is s = B2 (rad^2/s^2),
    /// and the torque amplitude A (N m) that produces it: A = sqrt(s |Z(s)|^2) (used by the
    /// inverse map, where s is known first).
    pub fn from_b2(body: &Body, omega: f64, s: f64) -> (f64, LimitCycle) {
        let cubic = HbCubic::new(body, omega);
        let a = cubic.g(s).max(0.0).sqrt();
        (a, Self::from_b2_with(&cubic, s, a))
    }

    fn from_b2_with(cubic: &HbCubic, s: f64, amplitude: f64) -> LimitCycle {
        let (zr, zi) = cubic.z(s);
        let z2 = zr * zr + zi * zi;
        // B = -i A / Z = A (-zi - i zr) / |Z|^2 = beta_c - i beta_s.
        let beta_c = -amplitude * zi / z2;
        let beta_s = amplitude * zr / z2;
        let b2 = beta_c * beta_c + beta_s * beta_s;
        let k = cubic.k;
        let u_c = k * b2 / (2.0 * cubic.c_u);
        // U = K B^2 / (2 (C_u + i w)), B^2 = (beta_c^2 - beta_s^2) - 2 i beta_c beta_s.
        let (br, bi) = (beta_c * beta_c - beta_s * beta_s, -2.0 * beta_c * beta_s);
        let den = 2.0 * (cubic.c_u * cubic.c_u + cubic.w * cubic.w);
        // (br + i bi)(C_u - i w) / den
        let ur = k * (br * cubic.c_u + bi * cubic.w) / den;
        let ui = k * (bi * cubic.c_u - br * cubic.w) / den;
        LimitCycle {
            u_c,
            alpha_s: -ui,
            alpha_c: ur,
            beta_s,
            beta_c,
        }
    }

    /// The residuals (right side minus left side) of `eq:parameter_eqn` a-e, with ERRATA 1 in (e).
    /// Units: (a)-(c) N, (d)-(e) N m.
    pub fn residuals(&self, body: &Body, gait: Gait) -> [f64; 5] {
        let LimitCycle {
            u_c,
            alpha_s,
            alpha_c,
            beta_s,
            beta_c,
        } = *self;
        let (b, cu, ct) = (body.params.b, body.params.c_u, body.params.c_theta);
        let (mm1, mm2) = (body.m_axial(), body.m_transverse());
        let (om, a, s4) = (gait.omega, gait.amplitude, body.sigma4);
        [
            b * mm2 * (beta_c * beta_c + beta_s * beta_s) - 2.0 * cu * u_c,
            2.0 * b * beta_c * beta_s * mm2 - 2.0 * cu * alpha_s + 4.0 * om * alpha_c * mm1,
            b * mm2 * (beta_c * beta_c - beta_s * beta_s)
                - 2.0 * cu * alpha_c
                - 4.0 * om * alpha_s * mm1,
            2.0 * a
                - 2.0 * ct * beta_s
                - b * mm2 * (alpha_s * beta_c - alpha_c * beta_s + 2.0 * beta_s * u_c)
                + 2.0 * om * beta_c * s4,
            -2.0 * ct * beta_c
                - b * mm2 * (alpha_c * beta_c + alpha_s * beta_s + 2.0 * beta_c * u_c)
                - 2.0 * om * beta_s * s4,
        ]
    }

    /// u(t) = u_c + alpha_s sin(2 Omega t) + alpha_c cos(2 Omega t), m/s (`eq:lc`).
    #[inline]
    pub fn u(&self, omega: f64, t: f64) -> f64 {
        let (s, c) = (2.0 * omega * t).sin_cos();
        self.u_c + self.alpha_s * s + self.alpha_c * c
    }

    /// thetadot(t) = beta_s sin(Omega t) + beta_c cos(Omega t), rad/s (`eq:lc`).
    #[inline]
    pub fn theta_dot(&self, omega: f64, t: f64) -> f64 {
        let (s, c) = (omega * t).sin_cos();
        self.beta_s * s + self.beta_c * c
    }

    /// beta_s^2 + beta_c^2, rad^2/s^2.
    pub fn b2(&self) -> f64 {
        self.beta_s * self.beta_s + self.beta_c * self.beta_c
    }
}
