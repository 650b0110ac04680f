//! The roll coefficients of the linearised roll equation `eq:non_hom_lin`: `eq:delta`,
//! `eq:epsilon`, `eq:damping` (`eq:compact_damping`), `eq:nonhom`, with ERRATA 2-6 applied.

use serde::{Deserialize, Serialize};

/// psi'' + xi(tau) psi' + (delta + epsilon cos(tau - gamma)) psi = C(tau), tau = 2 Omega t.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct RollCoefficients {
    /// `eq:delta`.
    pub delta: f64,
    /// `eq:epsilon`.
    pub epsilon: f64,
    /// atan2(gamma_s, gamma_c), rad (ERRATA 2).
    pub gamma: f64,
    /// Constant part of xi(tau) (= xi_bar, `eq:avg_damping`).
    pub xi0: f64,
    /// cos(tau) coefficient of xi(tau).
    pub xi_cos: f64,
    /// sin(tau) coefficient of xi(tau).
    pub xi_sin: f64,
    /// C(tau) coefficient of cos(tau/2).
    pub c1: f64,
    /// C(tau) coefficient of sin(tau/2).
    pub s1: f64,
    /// C(tau) coefficient of cos(3 tau/2).
    pub c3: f64,
    /// C(tau) coefficient of sin(3 tau/2).
    pub s3: f64,
}

use super::body::Body;
use super::limit_cycle::{Gait, LimitCycle};
use super::sleigh::eta_dot;

impl RollCoefficients {
    /// The closed forms on the limit cycle `lc` of `gait` (ERRATA 2-6 applied):
    /// - `eq:delta`: delta = -(sigma_4 (m - rho_w V) g h + (m+m22) C_u u_c b h^2
    ///   + sigma_3 (beta_c^2 + beta_s^2)/2) / (4 Omega^2 sigma_1);
    /// - `eq:epsilon`: epsilon = sqrt(gamma_c^2 + gamma_s^2)/(4 Omega^2 sigma_1),
    ///   gamma = atan2(gamma_s, gamma_c) (ERRATA 2), with
    ///   gamma_c = -(sigma_3 (beta_c^2 - beta_s^2)/2 + C_u (m+m22) b h^2 alpha_c),
    ///   gamma_s = -(sigma_3 beta_s beta_c + C_u (m+m22) b h^2 alpha_s);
    /// - `eq:compact_damping`: xi(tau) = (xi_1 C_psi + xi_2 (u_c + alpha_c cos tau + alpha_s sin tau))/Omega;
    /// - `eq:nonhom`: C(tau) harmonics (nu_1, nu_3 as Cartesian coefficients, ERRATA 2-3).
    ///
    /// All are nondimensional (tau = 2 Omega t).
    pub fn compute(body: &Body, gait: Gait, lc: &LimitCycle) -> RollCoefficients {
        let p = &body.params;
        let om = gait.omega;
        let (b, h) = (p.b, p.h);
        let mm2 = body.m_transverse();
        let LimitCycle {
            u_c,
            alpha_s,
            alpha_c,
            beta_s,
            beta_c,
        } = *lc;
        let den = 4.0 * om * om * body.sigma1;
        let kh2 = mm2 * b * h * h;
        let delta = -(body.sigma4 * body.net_mass() * p.gravity * h
            + kh2 * p.c_u * u_c
            + body.sigma3 * 0.5 * (beta_c * beta_c + beta_s * beta_s))
            / den;
        let gamma_c =
            -(body.sigma3 * 0.5 * (beta_c * beta_c - beta_s * beta_s) + p.c_u * kh2 * alpha_c);
        let gamma_s = -(body.sigma3 * beta_s * beta_c + p.c_u * kh2 * alpha_s);
        let epsilon = gamma_c.hypot(gamma_s) / den;
        let gamma = gamma_s.atan2(gamma_c);
        let xi0 = (body.xi1 * p.c_psi + body.xi2 * u_c) / om;
        let xi_cos = body.xi2 * alpha_c / om;
        let xi_sin = body.xi2 * alpha_s / om;
        let f = -h / (2.0 * den);
        let s2 = body.sigma2;
        let k = mm2 * b;
        let c1 = f
            * (s2 * (2.0 * beta_c * u_c + alpha_s * beta_s + alpha_c * beta_c)
                - 2.0 * p.c_theta * k * beta_c);
        let s1 = f
            * (2.0 * k * (gait.amplitude - p.c_theta * beta_s)
                + s2 * (2.0 * beta_s * u_c + alpha_s * beta_c - alpha_c * beta_s));
        let c3 = f * s2 * (alpha_c * beta_c - alpha_s * beta_s);
        let s3 = f * s2 * (alpha_s * beta_c + alpha_c * beta_s);
        RollCoefficients {
            delta,
            epsilon,
            gamma,
            xi0,
            xi_cos,
            xi_sin,
            c1,
            s1,
            c3,
            s3,
        }
    }

    /// Mean damping xi_bar = (xi_1 C_psi + xi_2 u_c)/Omega (`eq:avg_damping`, ERRATA 8).
    pub fn xi_bar(&self) -> f64 {
        self.xi0
    }

    /// delta + epsilon cos(tau - gamma).
    pub fn stiffness(&self, tau: f64) -> f64 {
        self.delta + self.epsilon * (tau - self.gamma).cos()
    }

    /// xi(tau).
    pub fn damping(&self, tau: f64) -> f64 {
        let (s, c) = tau.sin_cos();
        self.xi0 + self.xi_cos * c + self.xi_sin * s
    }

    /// C(tau) = c1 cos(tau/2) + s1 sin(tau/2) + c3 cos(3 tau/2) + s3 sin(3 tau/2).
    pub fn forcing(&self, tau: f64) -> f64 {
        let (s, c) = (0.5 * tau).sin_cos();
        let (s3, c3) = (1.5 * tau).sin_cos();
        self.c1 * c + self.s1 * s + self.c3 * c3 + self.s3 * s3
    }

    /// True when every coefficient is finite.
    pub fn is_finite(&self) -> bool {
        [
            self.delta,
            self.epsilon,
            self.gamma,
            self.xi0,
            self.xi_cos,
            self.xi_sin,
            self.c1,
            self.s1,
            self.c3,
            self.s3,
        ]
        .iter()
        .all(|v| v.is_finite())
    }
}

/// The roll equation's coefficients at one instant, by numerical linearisation of `eq:full`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinearisedRoll {
    /// -dF/dpsi / (4 Omega^2) = delta + epsilon cos(tau - gamma).
    pub stiffness: f64,
    /// -dF/dpsidot / (2 Omega) = xi(tau).
    pub damping: f64,
    /// F(0, 0) / (4 Omega^2) = C(tau).
    pub forcing: f64,
}

/// Linearise F(psi, psidot) = [M^-1 (Gamma - C eta - G)]_3 of `eq:full` about psi = psidot = 0
/// with u, thetadot on the limit cycle at t = tau / (2 Omega), numerically (central differences
/// with two Richardson extrapolations, step 0.02 rad), independently of the closed forms.
pub fn linearise_numerically(body: &Body, gait: Gait, lc: &LimitCycle, tau: f64) -> LinearisedRoll {
    let om = gait.omega;
    let t = tau / (2.0 * om);
    let (u, thd) = (lc.u(om, t), lc.theta_dot(om, t));
    let f = |psi: f64, psi_dot: f64| eta_dot(body, gait, t, psi, [u, thd, psi_dot])[2];
    let central = |g: &dyn Fn(f64) -> f64, h: f64| (g(h) - g(-h)) / (2.0 * h);
    let richardson = |g: &dyn Fn(f64) -> f64, h: f64| {
        let d = |h: f64| central(g, h);
        let r1 = |h: f64| (4.0 * d(0.5 * h) - d(h)) / 3.0;
        (16.0 * r1(0.5 * h) - r1(h)) / 15.0
    };
    let d_psi = richardson(&|x| f(x, 0.0), 0.02);
    // psidot scale: the limit cycle's yaw rate (F is linear in psidot at psi = 0).
    let hs = 0.02 * lc.b2().sqrt().max(1e-3);
    let d_psidot = richardson(&|x| f(0.0, x), hs);
    LinearisedRoll {
        stiffness: -d_psi / (4.0 * om * om),
        damping: -d_psidot / (2.0 * om),
        forcing: f(0.0, 0.0) / (4.0 * om * om),
    }
}
