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

/// The body and gait constants of `eq:full` that the field uses, each product formed in the
/// order the field's expressions `mass_matrix_sc`, `coriolis_sc`, the gravity term and the
/// torque form it (left to right), so that the field computed from them is the same to the last
/// bit as the one computed from the body each time. Built once per integration: the stepping
/// loops evaluate the field a dozen times per step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Field {
    amplitude: f64,
    neg_amplitude: f64,
    /// M_11 = -(m + m11).
    m11_entry: f64,
    /// (m + m11) h.
    mm1_h: f64,
    /// -(m + m11) h.
    neg_mm1_h: f64,
    /// (m + m11) h h.
    mm1_h_h: f64,
    /// (m + m22) b, and with its sign changed.
    mm2_b: f64,
    neg_mm2_b: f64,
    /// (m + m22) b b.
    mm2_b_b: f64,
    /// (m + m22) b h, and with its sign changed.
    mm2_b_h: f64,
    neg_mm2_b_h: f64,
    i_y: f64,
    i_z: f64,
    m55: f64,
    /// M_33 = -(I_x + m44 + (m + m22) h h).
    m33_entry: f64,
    /// M_11 M_33.
    m11_m33: f64,
    /// (2 m + m11 + m22) h, and with its sign changed.
    k: f64,
    neg_k: f64,
    /// (m11 - m22) h, and with its sign changed.
    dm_h: f64,
    neg_dm_h: f64,
    /// (m + m11) h h + I_y - I_z.
    x: f64,
    neg_c_u: f64,
    neg_c_theta: f64,
    neg_c_psi: f64,
    /// (m - rho_w V) g h.
    weight: f64,
}

/// The pieces shared by the field and its Jacobian at one (t, y).
/// sin psi and cos psi are evaluated once per call (the torque phase sin(Omega t) is given):
/// the trigonometric functions dominated the cost of the variational equations.
struct Terms {
    m_inv: [[f64; 3]; 3],
    c: [[f64; 3]; 3],
    eta_dot: [f64; 3],
    /// sin psi, cos psi.
    s: f64,
    co: f64,
}

impl Field {
    /// The constants for `body` and `gait`.
    pub fn new(body: &Body, gait: Gait) -> Self {
        let p = &body.params;
        let (b, h) = (p.b, p.h);
        let (m, m11, m22) = (body.mass, body.m11, body.m22);
        let (mm1, mm2) = (body.m_axial(), body.m_transverse());
        let m33_entry = -(body.i_x + body.m44 + mm2 * h * h);
        let k = (2.0 * m + m11 + m22) * h;
        Self {
            amplitude: gait.amplitude,
            neg_amplitude: -gait.amplitude,
            m11_entry: -mm1,
            mm1_h: mm1 * h,
            neg_mm1_h: -mm1 * h,
            mm1_h_h: mm1 * h * h,
            mm2_b: mm2 * b,
            neg_mm2_b: -mm2 * b,
            mm2_b_b: mm2 * b * b,
            mm2_b_h: mm2 * b * h,
            neg_mm2_b_h: -mm2 * b * h,
            i_y: body.i_y,
            i_z: body.i_z,
            m55: body.m55,
            m33_entry,
            m11_m33: -mm1 * m33_entry,
            k,
            neg_k: -k,
            dm_h: (m11 - m22) * h,
            neg_dm_h: -(m11 - m22) * h,
            x: (m + m11) * h * h + body.i_y - body.i_z,
            neg_c_u: -p.c_u,
            neg_c_theta: -p.c_theta,
            neg_c_psi: -p.c_psi,
            weight: body.net_mass() * p.gravity * h,
        }
    }

    /// M(psi), its inverse (adjugate over determinant: M is symmetric with M_13 = M_31 = 0, so
    /// six cofactors without their products with those zeros, six divisions), C(psi, psidot,
    /// thetadot) and etadot = M^-1 (Gamma - C eta - G), `forcing` = sin(Omega t).
    #[inline(always)]
    fn terms(&self, forcing: f64, roll: (f64, f64), y: &State) -> Terms {
        let f = self;
        let (s, co) = roll;
        let (u, thd, psd) = (y[U], y[THETA_DOT], y[PSI_DOT]);
        let a = f.m11_entry;
        let b = f.mm1_h * s;
        let c = -(f.mm1_h_h * s * s + f.mm2_b_b + f.i_y * s * s + f.i_z * co * co + f.m55);
        let d = f.neg_mm2_b_h * co;
        let e = f.m33_entry;
        let c00 = c * e - d * d;
        let c01 = -(b * e);
        let c02 = b * d;
        let det = a * c00 + b * c01;
        let (i00, i01, i02) = (c00 / det, c01 / det, c02 / det);
        let i11 = f.m11_m33 / det;
        let i12 = -(a * d) / det;
        let i22 = (a * c - b * b) / det;
        let m_inv = [[i00, i01, i02], [i01, i11, i12], [i02, i12, i22]];
        let s2 = 2.0 * s * co;
        let cm = [
            [f.neg_c_u, f.mm2_b * thd + f.k * psd * co, 0.0],
            [
                f.dm_h * psd * co - f.mm2_b * thd,
                f.neg_c_theta - psd * s2 * f.x,
                f.mm2_b_h * psd * s,
            ],
            [f.neg_mm1_h * thd * co, 0.5 * thd * s2 * f.x, f.neg_c_psi],
        ];
        let g = f.weight * s;
        let torque = f.neg_amplitude * forcing * co;
        // C eta without the product with C_13 = 0.
        let ce = [
            cm[0][0] * u + cm[0][1] * thd,
            cm[1][0] * u + cm[1][1] * thd + cm[1][2] * psd,
            cm[2][0] * u + cm[2][1] * thd + cm[2][2] * psd,
        ];
        let r = [-ce[0], torque - ce[1], -g - ce[2]];
        Terms {
            eta_dot: mul3(&m_inv, &r),
            m_inv,
            c: cm,
            s,
            co,
        }
    }

    /// y' = f(t, y) of `eq:full`, `forcing` = sin(Omega t).
    #[inline(always)]
    pub fn eval(&self, forcing: f64, y: &State) -> State {
        self.eval_rolled(forcing, y[PSI].sin_cos(), y)
    }

    /// [`Field::eval`] with `roll` = (sin psi, cos psi) given (e.g. by [`StageRoll`]).
    #[inline(always)]
    pub fn eval_rolled(&self, forcing: f64, roll: (f64, f64), y: &State) -> State {
        let e = self.terms(forcing, roll, y).eta_dot;
        [e[0], e[1], e[2], y[PSI_DOT]]
    }

    /// The field, the first three rows of its Jacobian (the last is e_psidot: psi' = psidot)
    /// and the first three components of d f / d A (the last is 0), `forcing` = sin(Omega t).
    #[inline(always)]
    pub fn eval_jacobian(&self, forcing: f64, y: &State) -> (State, [[f64; 4]; 3], [f64; 3]) {
        self.eval_jacobian_rolled(forcing, y[PSI].sin_cos(), y)
    }

    /// [`Field::eval_jacobian`] with `roll` = (sin psi, cos psi) given (e.g. by [`StageRoll`]).
    #[inline(always)]
    pub fn eval_jacobian_rolled(
        &self,
        forcing: f64,
        roll: (f64, f64),
        y: &State,
    ) -> (State, [[f64; 4]; 3], [f64; 3]) {
        let f = self;
        let Terms {
            m_inv,
            c,
            eta_dot,
            s,
            co,
        } = self.terms(forcing, roll, y);
        let eta = [y[U], y[THETA_DOT], y[PSI_DOT]];
        let x = f.x;
        let (s2, c2) = (2.0 * s * co, co * co - s * s);
        let (thd, psd) = (eta[1], eta[2]);
        // dC/dthetadot eta and dC/dpsidot eta (only C_12, C_21, C_22, C_23, C_31, C_32 vary;
        // the third component of the second is 0).
        let dc_dthd_eta = [
            f.mm2_b * eta[1],
            f.neg_mm2_b * eta[0],
            f.neg_mm1_h * co * eta[0] + 0.5 * s2 * x * eta[1],
        ];
        let dc_dpsd_eta = [
            f.k * co * eta[1],
            f.dm_h * co * eta[0] - s2 * x * eta[1] + f.mm2_b_h * s * eta[2],
        ];
        let dc_dpsi_eta = [
            f.neg_k * psd * s * eta[1],
            f.neg_dm_h * psd * s * eta[0] - 2.0 * psd * c2 * x * eta[1]
                + f.mm2_b_h * psd * co * eta[2],
            f.mm1_h * thd * s * eta[0] + thd * c2 * x * eta[1],
        ];
        // dM/dpsi etadot.
        let dm_ed = [
            f.mm1_h * co * eta_dot[1],
            f.mm1_h * co * eta_dot[0] - s2 * x * eta_dot[1] + f.mm2_b_h * s * eta_dot[2],
            f.mm2_b_h * s * eta_dot[1],
        ];
        let torque_dpsi = f.amplitude * forcing * s;
        let g_dpsi = f.weight * co;
        let dr_dpsi = [
            -dc_dpsi_eta[0] - dm_ed[0],
            torque_dpsi - dc_dpsi_eta[1] - dm_ed[1],
            -g_dpsi - dc_dpsi_eta[2] - dm_ed[2],
        ];
        let d_u = mul3(&m_inv, &[-c[0][0], -c[1][0], -c[2][0]]);
        let d_thd = mul3(
            &m_inv,
            &[
                -c[0][1] - dc_dthd_eta[0],
                -c[1][1] - dc_dthd_eta[1],
                -c[2][1] - dc_dthd_eta[2],
            ],
        );
        let d_psd = mul3(
            &m_inv,
            &[
                -c[0][2] - dc_dpsd_eta[0],
                -c[1][2] - dc_dpsd_eta[1],
                -c[2][2],
            ],
        );
        let d_psi = mul3(&m_inv, &dr_dpsi);
        let jac = [
            [d_u[0], d_thd[0], d_psd[0], d_psi[0]],
            [d_u[1], d_thd[1], d_psd[1], d_psi[1]],
            [d_u[2], d_thd[2], d_psd[2], d_psi[2]],
        ];
        let da = -forcing * co;
        (
            [eta_dot[0], eta_dot[1], eta_dot[2], y[PSI_DOT]],
            jac,
            [m_inv[0][1] * da, m_inv[1][1] * da, m_inv[2][1] * da],
        )
    }
}

#[inline(always)]
fn mul3(a: &[[f64; 3]; 3], v: &[f64; 3]) -> [f64; 3] {
    [
        a[0][0] * v[0] + a[0][1] * v[1] + a[0][2] * v[2],
        a[1][0] * v[0] + a[1][1] * v[1] + a[1][2] * v[2],
        a[2][0] * v[0] + a[2][1] * v[1] + a[2][2] * v[2],
    ]
}

/// y' = f(t, y) of `eq:full` (torque A sin(Omega t), t in s).
pub fn field(body: &Body, gait: Gait, t: f64, y: &State) -> State {
    field_forced(body, gait, (gait.omega * t).sin(), y)
}

/// [`field`] with the torque phase given: `forcing` = sin(Omega t). (A loop evaluating the
/// field many times builds the [`Field`] once.)
#[inline]
pub fn field_forced(body: &Body, gait: Gait, forcing: f64, y: &State) -> State {
    Field::new(body, gait).eval(forcing, y)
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

/// sin psi and cos psi at the stages of a fixed-step order-8 integration: at stage 0 of a step
/// `f64::sin_cos` of psi_0, at the other stages, where psi = psi_0 + d moved by at most
/// [`StageRoll::ROTATE`] rad, the angle-addition formula with sin d and cos d - 1 from their
/// Taylor series (to d^11 and d^12: the truncation below 1e-17 relative for |d| <= 0.25), and
/// `f64::sin_cos` beyond. Within about an ulp of `sin_cos` (not the same last bits), at a
/// fraction of its cost: the sine and cosine of the roll were a third of the time of the
/// full model's periods.
#[derive(Debug, Clone, Copy)]
pub struct StageRoll {
    psi: f64,
    s: f64,
    c: f64,
}

impl Default for StageRoll {
    fn default() -> Self {
        Self::new()
    }
}

impl StageRoll {
    /// Largest |psi - psi_0| at which the rotation is used, rad.
    pub const ROTATE: f64 = 0.25;

    /// Before the first step.
    pub fn new() -> Self {
        Self {
            psi: f64::NAN,
            s: f64::NAN,
            c: f64::NAN,
        }
    }

    /// (sin psi, cos psi) at stage `stage` of the step whose stage 0 came last.
    #[inline(always)]
    pub fn at(&mut self, stage: usize, psi: f64) -> (f64, f64) {
        if stage == 0 {
            let (s, c) = psi.sin_cos();
            *self = Self { psi, s, c };
            return (s, c);
        }
        let d = psi - self.psi;
        if d.is_nan() || d.abs() > Self::ROTATE {
            return psi.sin_cos();
        }
        let d2 = d * d;
        let sd = d
            * (1.0
                + d2 * (-1.0 / 6.0
                    + d2 * (1.0 / 120.0
                        + d2 * (-1.0 / 5040.0
                            + d2 * (1.0 / 362880.0 + d2 * (-1.0 / 39916800.0))))));
        let cm1 = d2
            * (-0.5
                + d2 * (1.0 / 24.0
                    + d2 * (-1.0 / 720.0
                        + d2 * (1.0 / 40320.0
                            + d2 * (-1.0 / 3628800.0 + d2 * (1.0 / 479001600.0))))));
        let (s, c) = (self.s, self.c);
        (s + (s * cm1 + c * sd), c + (c * cm1 - s * sd))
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
/// ([`Field::eval_jacobian`] without the constant last rows.)
#[inline]
pub fn field_jacobian_and_amplitude_forced(
    body: &Body,
    gait: Gait,
    forcing: f64,
    y: &State,
) -> (State, [[f64; 4]; 4], State) {
    let (f, j, da) = Field::new(body, gait).eval_jacobian(forcing, y);
    let mut e_psi_dot = [0.0; 4];
    e_psi_dot[PSI_DOT] = 1.0;
    (f, [j[0], j[1], j[2], e_psi_dot], [da[0], da[1], da[2], 0.0])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::body::BodyParams;
    use crate::model::sleigh::{coriolis_sc, mass_matrix_sc};

    /// Uniform numbers in [-1, 1) from a xorshift generator seeded with `seed` (deterministic
    /// test states).
    fn uniform(mut seed: u64) -> impl FnMut() -> f64 {
        move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        }
    }

    /// etadot from the sleigh's M(psi) and C (`mass_matrix_sc`, `coriolis_sc`), M inverted by
    /// the general adjugate: the field as computed before [`Field`] held the constants.
    fn eta_dot_from_sleigh(body: &Body, gait: Gait, forcing: f64, y: &State) -> [f64; 3] {
        let (s, co) = y[PSI].sin_cos();
        let eta = [y[U], y[THETA_DOT], y[PSI_DOT]];
        let m = mass_matrix_sc(body, s, co);
        let (a, b, c, d, e) = (m[0][0], m[0][1], m[1][1], m[1][2], m[2][2]);
        let c00 = c * e - d * d;
        let c01 = -(b * e);
        let c02 = b * d;
        let det = a * c00 + b * c01;
        let (i00, i01, i02) = (c00 / det, c01 / det, c02 / det);
        let i11 = a * e / det;
        let i12 = -(a * d) / det;
        let i22 = (a * c - b * b) / det;
        let m_inv = [[i00, i01, i02], [i01, i11, i12], [i02, i12, i22]];
        let cm = coriolis_sc(body, s, co, eta[2], eta[1]);
        let g = body.net_mass() * body.params.gravity * body.params.h * s;
        let torque = -gait.amplitude * forcing * co;
        let ce = mul3(&cm, &eta);
        mul3(&m_inv, &[-ce[0], torque - ce[1], -g - ce[2]])
    }

    /// The stage roll is `sin_cos` at stage 0 to the last bit, within 2.5e-16 (about an ulp of
    /// values up to 1) of it at the other stages where psi moved by up to 0.25 rad, and
    /// `sin_cos` again beyond (psi up to 40 rad, moves up to 1 rad).
    #[test]
    fn the_stage_roll_is_sin_cos_within_an_ulp() {
        let mut next = uniform(0x2545_f491_4f6c_dd1d_u64);
        let mut roll = StageRoll::new();
        let mut worst = 0.0f64;
        for _ in 0..20000 {
            let psi0 = 40.0 * next();
            let (s0, c0) = roll.at(0, psi0);
            assert_eq!((s0.to_bits(), c0.to_bits()), {
                let (s, c) = psi0.sin_cos();
                (s.to_bits(), c.to_bits())
            });
            for stage in 1..STAGES {
                let psi = psi0 + next() * if stage % 3 == 0 { 1.0 } else { 0.25 };
                let (s, c) = roll.at(stage, psi);
                let (ws, wc) = psi.sin_cos();
                if (psi - psi0).abs() > StageRoll::ROTATE {
                    assert_eq!((s.to_bits(), c.to_bits()), (ws.to_bits(), wc.to_bits()));
                }
                worst = worst.max((s - ws).abs()).max((c - wc).abs());
            }
        }
        assert!(worst < 2.5e-16, "{worst:e}");
    }

    /// The field from the held constants is the sleigh's, to the last bit, on states from
    /// upright to tumbling (|psi| up to 40 rad), for two bodies.
    #[test]
    fn field_constants_give_the_sleighs_field_bit_for_bit() {
        let bodies = [
            Body::new(BodyParams::default()).unwrap(),
            Body::new(BodyParams {
                c_psi: 3.0,
                h: 0.08,
                semi_minor: 0.07,
                ..BodyParams::default()
            })
            .unwrap(),
        ];
        let gait = Gait {
            amplitude: 0.587957013586342,
            omega: 0.7381217946913252,
        };
        let mut next = uniform(0x9e37_79b9_7f4a_7c15_u64);
        for body in &bodies {
            let field = Field::new(body, gait);
            for _ in 0..2000 {
                let y = [0.3 * next(), 2.0 * next(), 8.0 * next(), 40.0 * next()];
                let forcing = next();
                let want = eta_dot_from_sleigh(body, gait, forcing, &y);
                let got = field.eval(forcing, &y);
                let (got_j, _, _) = field.eval_jacobian(forcing, &y);
                for i in 0..3 {
                    assert_eq!(
                        got[i].to_bits(),
                        want[i].to_bits(),
                        "{y:?}: {got:?} vs {want:?}"
                    );
                    assert_eq!(got_j[i].to_bits(), want[i].to_bits());
                }
                assert_eq!(got[PSI].to_bits(), y[PSI_DOT].to_bits());
            }
        }
    }
}
