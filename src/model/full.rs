//! The vector field of `eq:full` on the reduced state y = (u, thetadot, psidot, psi) and its
//! analytic Jacobian, for periodic orbits and their variational equations (the path x, y,
//! theta does not enter `eq:full`, so these four components form a closed system).
//!
//! With eta = (u, thetadot, psidot) and r = Gamma - C eta - G:
//! etadot = M(psi)^-1 r, psidot' = psidot. Differentiating M etadot = r,
//! d etadot / d eta_j = M^-1 (-C e_j - (dC/d eta_j) eta),
//! d etadot / d psi = M^-1 (dGamma/dpsi - (dC/dpsi) eta - dG/dpsi - (dM/dpsi) etadot).

use super::body::Body;
use super::limit_cycle::Gait;
use super::sleigh::{coriolis_sc, mass_matrix_sc};
use crate::numerics::rk8::{C, STAGES};

/// Index of u in the reduced state.
pub const U: usize = 0;
/// Index of thetadot.
pub const THETA_DOT: usize = 1;
/// Index of psidot.
pub const PSI_DOT: usize = 2;
/// Index of psi.
pub const PSI: usize = 3;

/// The reduced state (u m/s, thetadot rad/s, psidot rad/s, psi rad).
pub type State = [f64; 4];

/// The inverse of the mass matrix (adjugate over determinant). M is symmetric with
/// M_13 = M_31 = 0, so only six cofactors are computed, without their products with those
/// zeros (the values of the general 3x3 adjugate, whose zero products are exact zeros), and
/// six divisions instead of nine.
#[inline]
fn inverse_mass(m: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    let (a, b, c, d, e) = (m[0][0], m[0][1], m[1][1], m[1][2], m[2][2]);
    let c00 = c * e - d * d;
    let c01 = -(b * e);
    let c02 = b * d;
    let det = a * c00 + b * c01;
    let (i00, i01, i02) = (c00 / det, c01 / det, c02 / det);
    let i11 = a * e / det;
    let i12 = -(a * d) / det;
    let i22 = (a * c - b * b) / det;
    [[i00, i01, i02], [i01, i11, i12], [i02, i12, i22]]
}

#[inline]
fn mul3(a: &[[f64; 3]; 3], v: &[f64; 3]) -> [f64; 3] {
    [
        a[0][0] * v[0] + a[0][1] * v[1] + a[0][2] * v[2],
        a[1][0] * v[0] + a[1][1] * v[1] + a[1][2] * v[2],
        a[2][0] * v[0] + a[2][1] * v[1] + a[2][2] * v[2],
    ]
}

/// The pieces shared by the field and its Jacobian at one (t, y).
/// (sin psi, cos psi and sin(Omega t)) are evaluated once per call: the trigonometric
/// functions dominated the cost of the variational equations.
struct Terms {
    m_inv: [[f64; 3]; 3],
    c: [[f64; 3]; 3],
    eta: [f64; 3],
    eta_dot: [f64; 3],
    /// sin psi, cos psi.
    s: f64,
    co: f64,
    /// sin(Omega t).
    forcing: f64,
}

#[inline]
fn terms(body: &Body, gait: Gait, forcing: f64, y: &State) -> Terms {
    let (s, co) = y[PSI].sin_cos();
    let eta = [y[U], y[THETA_DOT], y[PSI_DOT]];
    let m_inv = inverse_mass(&mass_matrix_sc(body, s, co));
    let c = coriolis_sc(body, s, co, eta[2], eta[1]);
    let g = body.net_mass() * body.params.gravity * body.params.h * s;
    let torque = -gait.amplitude * forcing * co;
    let ce = mul3(&c, &eta);
    let r = [-ce[0], torque - ce[1], -g - ce[2]];
    Terms {
        eta_dot: mul3(&m_inv, &r),
        m_inv,
        c,
        eta,
        s,
        co,
        forcing,
    }
}

/// y' = f(t, y) of `eq:full` (torque A sin(Omega t), t in s).
pub fn field(body: &Body, gait: Gait, t: f64, y: &State) -> State {
    field_forced(body, gait, (gait.omega * t).sin(), y)
}

/// [`field`] with the torque phase given: `forcing` = sin(Omega t).
#[inline]
pub fn field_forced(body: &Body, gait: Gait, forcing: f64, y: &State) -> State {
    let e = terms(body, gait, forcing, y).eta_dot;
    [e[0], e[1], e[2], y[PSI_DOT]]
}

/// sin(Omega t) at the stages of a fixed-step order-8 integration (step dt): one sin_cos per
/// step, at stage 0, and the angle-addition formula with the stage offsets Omega c_i dt,
/// instead of a sine per stage.
#[derive(Debug, Clone, Copy)]
pub struct StageForcing {
    omega: f64,
    offsets: [(f64, f64); STAGES],
    step: (f64, f64),
}

impl StageForcing {
    /// For frequency `omega` and step `dt`.
    pub fn new(omega: f64, dt: f64) -> Self {
        Self {
            omega,
            offsets: std::array::from_fn(|i| (omega * C[i] * dt).sin_cos()),
            step: (0.0, 1.0),
        }
    }

    /// sin(Omega t) at stage `stage` of the step that started at stage 0 (t = its time).
    #[inline]
    pub fn at(&mut self, stage: usize, t: f64) -> f64 {
        if stage == 0 {
            self.step = (self.omega * t).sin_cos();
            return self.step.0;
        }
        let (s, c) = self.step;
        let (so, co) = self.offsets[stage];
        s * co + c * so
    }
}

/// The field and its Jacobian J[i][j] = d f_i / d y_j at (t, y).
pub fn field_and_jacobian(body: &Body, gait: Gait, t: f64, y: &State) -> (State, [[f64; 4]; 4]) {
    let (f, j, _) = field_jacobian_and_amplitude(body, gait, t, y);
    (f, j)
}

/// [`field_jacobian_and_amplitude`] at (t, y).
pub fn field_jacobian_and_amplitude(
    body: &Body,
    gait: Gait,
    t: f64,
    y: &State,
) -> (State, [[f64; 4]; 4], State) {
    field_jacobian_and_amplitude_forced(body, gait, (gait.omega * t).sin(), y)
}

/// The field, its Jacobian and d f / d A (the derivative in the torque amplitude A: the torque
/// -A sin(Omega t) cos psi enters the yaw row of M etadot = r, so d etadot / d A =
/// M^-1 (0, -sin(Omega t) cos psi, 0)), with the torque phase given: `forcing` = sin(Omega t).
#[inline]
pub fn field_jacobian_and_amplitude_forced(
    body: &Body,
    gait: Gait,
    forcing: f64,
    y: &State,
) -> (State, [[f64; 4]; 4], State) {
    let Terms {
        m_inv,
        c,
        eta,
        eta_dot,
        s,
        co,
        forcing,
    } = terms(body, gait, forcing, y);
    let p = &body.params;
    let (b, h) = (p.b, p.h);
    let (m, m11, m22) = (body.mass, body.m11, body.m22);
    let (mm1, mm2) = (m + m11, m + m22);
    let x = mm1 * h * h + body.i_y - body.i_z;
    let (s2, c2) = (2.0 * s * co, co * co - s * s);
    let (thd, psd) = (eta[1], eta[2]);
    // dC/dthetadot eta and dC/dpsidot eta (only C_12, C_21, C_22, C_23, C_31, C_32 vary).
    let dc_dthd_eta = [
        mm2 * b * eta[1],
        -mm2 * b * eta[0],
        -mm1 * h * co * eta[0] + 0.5 * s2 * x * eta[1],
    ];
    let k = (2.0 * m + m11 + m22) * h;
    let dc_dpsd_eta = [
        k * co * eta[1],
        (m11 - m22) * h * co * eta[0] - s2 * x * eta[1] + mm2 * b * h * s * eta[2],
        0.0,
    ];
    let dc_dpsi_eta = [
        -k * psd * s * eta[1],
        -(m11 - m22) * h * psd * s * eta[0] - 2.0 * psd * c2 * x * eta[1]
            + mm2 * b * h * psd * co * eta[2],
        mm1 * h * thd * s * eta[0] + thd * c2 * x * eta[1],
    ];
    // dM/dpsi etadot.
    let dm_ed = [
        mm1 * h * co * eta_dot[1],
        mm1 * h * co * eta_dot[0] - s2 * x * eta_dot[1] + mm2 * b * h * s * eta_dot[2],
        mm2 * b * h * s * eta_dot[1],
    ];
    let torque_dpsi = gait.amplitude * forcing * s;
    let g_dpsi = body.net_mass() * p.gravity * h * co;
    let dr_dpsi = [
        -dc_dpsi_eta[0] - dm_ed[0],
        torque_dpsi - dc_dpsi_eta[1] - dm_ed[1],
        -g_dpsi - dc_dpsi_eta[2] - dm_ed[2],
    ];
    let col = |j: usize, extra: [f64; 3]| {
        mul3(
            &m_inv,
            &[
                -c[0][j] - extra[0],
                -c[1][j] - extra[1],
                -c[2][j] - extra[2],
            ],
        )
    };
    let d_u = col(0, [0.0; 3]);
    let d_thd = col(1, dc_dthd_eta);
    let d_psd = col(2, dc_dpsd_eta);
    let d_psi = mul3(&m_inv, &dr_dpsi);
    let mut jac = [[0.0; 4]; 4];
    for i in 0..3 {
        jac[i] = [d_u[i], d_thd[i], d_psd[i], d_psi[i]];
    }
    jac[PSI][PSI_DOT] = 1.0;
    let da = -forcing * co;
    let d_amplitude = [m_inv[0][1] * da, m_inv[1][1] * da, m_inv[2][1] * da, 0.0];
    (
        [eta_dot[0], eta_dot[1], eta_dot[2], y[PSI_DOT]],
        jac,
        d_amplitude,
    )
}
