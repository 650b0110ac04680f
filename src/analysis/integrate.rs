//! Specialised fixed-step kernels for the 2x2 linear Hill system (the hot loop of charts).
//!
//! The homogeneous equation `eq:hom_lin` (with the `-xi` of ERRATA 4) is
//! y' = A(tau) y, y = (psi, psi'), A = [[0, 1], [-k(tau), -xi(tau)]],
//! k(tau) = delta + epsilon cos(tau - gamma), xi(tau) = xi0 + xi_cos cos tau + xi_sin sin tau.
//!
//! Method: the sixth-order Magnus integrator with three Gauss-Legendre nodes per step
//! (Blanes, Casas & Ros 2000; Blanes et al., Phys. Rep. 470 (2009), eq. (253)). Each step is
//! exp(Omega_k) with Omega_k a 2x2 matrix, and the exponential of a 2x2 matrix is closed form:
//! Omega = t I + N with N traceless, N^2 = q I, exp(Omega) = e^t (ch(q) I + sh(q) N) where
//! ch(q) = cosh(sqrt q) and sh(q) = sinh(sqrt q)/sqrt q are entire in q (a short power series).
//! The scalar factors e^t of all steps multiply to exp(-1/2 int xi dtau) exactly (commutators are
//! traceless), which is applied once: Abel's identity det M = exp(-2 pi xi0) holds by construction
//! up to rounding.
//!
//! Every grid point of a chart shares one [`TauTable`] per step count: the node times and their
//! cos/sin values are computed once; with cos(tau - gamma) = cos gamma cos tau + sin gamma sin tau
//! a point only supplies six numbers ([`Coefficients`]).
//!
//! Structure exploited ([`monodromy_of`]): without periodic damping, psi = exp(-xi0 tau/2) phi turns
//! the equation into Mathieu's with delta - xi0^2/4, whose even coefficients (gamma = 0 or pi)
//! give M from an integration over [0, pi] only (the half-period trick).

use super::hill::HillEquation;
use std::f64::consts::{PI, TAU};
use std::sync::OnceLock;

/// A 2x2 matrix stored row-major: [m11, m12, m21, m22].
pub type Mat2 = [f64; 4];

pub(super) const IDENTITY: Mat2 = [1.0, 0.0, 0.0, 1.0];

/// The six numbers that fix A(tau) for one point:
/// k(tau) = delta + ec cos tau + es sin tau, xi(tau) = x0 + xc cos tau + xs sin tau.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Coefficients {
    /// delta (constant stiffness).
    pub delta: f64,
    /// epsilon cos gamma.
    pub ec: f64,
    /// epsilon sin gamma.
    pub es: f64,
    /// xi0 (mean damping).
    pub x0: f64,
    /// xi_cos.
    pub xc: f64,
    /// xi_sin.
    pub xs: f64,
}

impl Coefficients {
    /// The coefficients of a Hill equation (the forcing is ignored).
    pub fn of(eq: &HillEquation) -> Self {
        let (s, c) = eq.gamma.sin_cos();
        Self {
            delta: eq.delta,
            ec: eq.epsilon * c,
            es: eq.epsilon * s,
            x0: eq.xi0,
            xc: eq.xi_cos,
            xs: eq.xi_sin,
        }
    }

    /// A scale of the solution's squared angular frequency (1/rad^2 in tau): it decides the
    /// step count.
    pub(super) fn frequency_scale(&self) -> f64 {
        let eps = self.ec.hypot(self.es);
        // One libm call for |xi_periodic| (used twice; the compiler cannot merge the calls).
        let periodic = self.xc.hypot(self.xs);
        let xi = self.x0.abs() + periodic;
        self.delta.abs() + eps + 0.25 * xi * xi + periodic
    }
}

/// Shared node table for `steps` Magnus steps over [0, length]: per step, the products of the
/// step size with cos/sin at the nodes, already combined as the Magnus coefficients need them.
#[derive(Debug, Clone)]
pub struct TauTable {
    /// Number of steps.
    pub steps: usize,
    /// Interval length in tau (2 pi or pi).
    pub length: f64,
    /// Step size h = length / steps.
    pub h: f64,
    /// h cos(tau_mid), h sin(tau_mid).
    pub(super) hc: Vec<f64>,
    pub(super) hs: Vec<f64>,
    /// (sqrt 15 h / 3) (cos tau_3 - cos tau_1), same for sin.
    pub(super) d1c: Vec<f64>,
    pub(super) d1s: Vec<f64>,
    /// (10 h / 3) (cos tau_3 - 2 cos tau_mid + cos tau_1), same for sin.
    pub(super) d2c: Vec<f64>,
    pub(super) d2s: Vec<f64>,
}

impl TauTable {
    /// Build the table for `steps` (>= 1) steps over [0, length].
    pub fn new(steps: usize, length: f64) -> Self {
        let steps = steps.max(1);
        let h = length / steps as f64;
        let r = 15f64.sqrt() / 10.0;
        let s1 = 15f64.sqrt() * h / 3.0;
        let s2 = 10.0 * h / 3.0;
        let mut t = Self {
            steps,
            length,
            h,
            hc: Vec::with_capacity(steps),
            hs: Vec::with_capacity(steps),
            d1c: Vec::with_capacity(steps),
            d1s: Vec::with_capacity(steps),
            d2c: Vec::with_capacity(steps),
            d2s: Vec::with_capacity(steps),
        };
        for k in 0..steps {
            let t0 = k as f64 * h;
            let (sa, ca) = (t0 + (0.5 - r) * h).sin_cos();
            let (sm, cm) = (t0 + 0.5 * h).sin_cos();
            let (sb, cb) = (t0 + (0.5 + r) * h).sin_cos();
            t.hc.push(h * cm);
            t.hs.push(h * sm);
            t.d1c.push(s1 * (cb - ca));
            t.d1s.push(s1 * (sb - sa));
            t.d2c.push(s2 * (cb - 2.0 * cm + ca));
            t.d2s.push(s2 * (sb - 2.0 * sm + sa));
        }
        t
    }
}

/// Step counts of the shared tables (a ladder; a point uses the first that is large enough).
const LADDER: [usize; 34] = [
    4, 6, 8, 10, 12, 14, 16, 20, 24, 28, 32, 40, 48, 56, 64, 80, 96, 112, 128, 160, 192, 224, 256,
    320, 384, 448, 512, 640, 768, 1024, 1536, 2048, 3072, 4096,
];

/// The largest step count with a shared table.
pub(super) const LARGEST_SHARED_TABLE: usize = LADDER[LADDER.len() - 1];

static FULL: [OnceLock<TauTable>; LADDER.len()] = [const { OnceLock::new() }; LADDER.len()];
static HALF: [OnceLock<TauTable>; LADDER.len()] = [const { OnceLock::new() }; LADDER.len()];

/// A-priori step count over an interval of `length` for the frequency scale w (see
/// `Coefficients::frequency_scale`): `BASE_DENSITY` steps per unit tau per unit sqrt(w + 1).
/// This suffices wherever max |lambda| is well conditioned (complex multipliers, whose modulus
/// sqrt(det M) is exact by construction); [`refined_steps`] adds steps where it is not.
pub(super) fn steps_for(w: f64, length: f64, density: f64) -> usize {
    let n = density * (w + 1.0).sqrt() * length;
    if n.is_finite() {
        (n.ceil().min(MAX_STEPS as f64) as usize).max(4)
    } else {
        MAX_STEPS
    }
}

/// Upper bound on Magnus steps per integration (reached only for |delta| + epsilon beyond
/// ~1e6, far outside the accuracy box, where the result degrades instead of running away).
pub const MAX_STEPS: usize = 1 << 16;

/// Steps per unit tau per unit sqrt(w + 1) of the first pass (charts: multipliers only).
pub(super) const BASE_DENSITY: f64 = 2.0;

/// Steps per unit tau per unit sqrt(w + 1) when every entry of M matters (`floquet`):
/// ERROR_CONSTANT / PRECISE_DENSITY^6 = 1e-10.
const PRECISE_DENSITY: f64 = 10.0;

/// Empirical Magnus-6 error model (calibrated in tests/analysis_floquet.rs against a Taylor
/// series reference): relative error of M entries <= ERROR_CONSTANT (h sqrt(w + 1))^6.
const ERROR_CONSTANT: f64 = 1e-4;

/// Smallest h sqrt(w + 1) the refinement goes to (see `refined_steps`).
const MIN_X: f64 = 0.03;

/// Target relative error of max |lambda| (the contract asks for 1e-8).
const TARGET: f64 = 1e-10;

/// After a first pass with `steps` steps giving M, the step count that brings the predicted
/// relative error of max |lambda| below `TARGET` (None if the first pass already does).
/// With real multipliers, max |lambda| = |tr|/2 + sqrt(disc) amplifies the error of tr by
/// cond = max|M_ij| (1/2 + |tr| / (4 sqrt disc)) / max|lambda|.
pub(super) fn refined_steps(m: &Mat2, w: f64, length: f64, steps: usize) -> Option<usize> {
    let tr = m[0] + m[3];
    let det = m[0] * m[3] - m[1] * m[2];
    let disc = 0.25 * tr * tr - det;
    let big = m.iter().fold(0.0f64, |a, x| a.max(x.abs()));
    let x = length / steps as f64 * (w + 1.0).sqrt();
    let rel = ERROR_CONSTANT * x.powi(6);
    if disc.is_nan() || !rel.is_finite() {
        return None;
    }
    // Absolute error of tr, hence of disc (det is exact by construction).
    let err_tr = rel * big;
    let err_disc = 0.5 * tr.abs() * err_tr;
    if disc <= -4.0 * err_disc {
        // Surely a complex pair: max |lambda| = sqrt(det) is exact.
        return None;
    }
    let sq = disc.abs().max(err_disc).sqrt();
    let lam = 0.5 * tr.abs() + sq;
    let cond = big * (0.5 + tr.abs() / (4.0 * sq)) / lam;
    let predicted = rel * cond;
    if predicted.is_nan() || predicted <= TARGET {
        return None;
    }
    let factor = (predicted / TARGET).powf(1.0 / 6.0).min(64.0);
    // Beyond h sqrt(w + 1) = MIN_X the truncation error (< 1e-13) is below the rounding error
    // that more steps accumulate: refining further only adds noise.
    let cap = (length * (w + 1.0).sqrt() / MIN_X).ceil();
    let n = (steps as f64 * factor).min(cap).max(steps as f64).ceil();
    Some(n.min(MAX_STEPS as f64) as usize)
}

/// Run `f` with the shared table of at least `steps` steps over [0, length] (length is 2 pi or
/// pi); very large counts beyond the ladder get a one-off table.
fn with_table<R>(steps: usize, half: bool, f: impl FnOnce(&TauTable) -> R) -> R {
    match shared_table(steps, half) {
        Some(t) => f(t),
        None => f(&TauTable::new(steps, if half { PI } else { TAU })),
    }
}

/// The shared table of at least `steps` steps over [0, pi] (`half`) or [0, 2 pi]: the first
/// ladder entry that is large enough (None beyond the ladder).
pub(super) fn shared_table(steps: usize, half: bool) -> Option<&'static TauTable> {
    let length = if half { PI } else { TAU };
    let i = LADDER.iter().position(|&n| n >= steps)?;
    let cells = if half { &HALF } else { &FULL };
    Some(cells[i].get_or_init(|| TauTable::new(LADDER[i], length)))
}

#[inline(always)]
fn commutator(l: &Mat2, r: &Mat2) -> Mat2 {
    let d_l = l[0] - l[3];
    let d_r = r[0] - r[3];
    let c11 = l[1] * r[2] - r[1] * l[2];
    [c11, r[1] * d_l - l[1] * d_r, l[2] * d_r - r[2] * d_l, -c11]
}

/// Taylor coefficients of cosh sqrt q in q: 1/(2k)!.
pub(super) const CH_COEFFS: [f64; 11] = [
    1.0,
    1.0 / 2.0,
    1.0 / 24.0,
    1.0 / 720.0,
    1.0 / 40320.0,
    1.0 / 3628800.0,
    1.0 / 479001600.0,
    1.0 / 87178291200.0,
    1.0 / 20922789888000.0,
    1.0 / 6402373705728000.0,
    1.0 / 2432902008176640000.0,
];
/// Taylor coefficients of sinh sqrt q / sqrt q in q: 1/(2k+1)!.
pub(super) const SH_COEFFS: [f64; 11] = [
    1.0,
    1.0 / 6.0,
    1.0 / 120.0,
    1.0 / 5040.0,
    1.0 / 362880.0,
    1.0 / 39916800.0,
    1.0 / 6227020800.0,
    1.0 / 1307674368000.0,
    1.0 / 355687428096000.0,
    1.0 / 121645100408832000.0,
    1.0 / 51090942171709440000.0,
];

/// (cosh sqrt q, sinh sqrt q / sqrt q), for any real q.
#[inline(always)]
pub(super) fn ch_sh(q: f64) -> (f64, f64) {
    // Plain multiply-add (f64::mul_add is a libm call without the fma target feature).
    let horner = |deg: usize| {
        let (mut c, mut s) = (CH_COEFFS[deg], SH_COEFFS[deg]);
        for k in (0..deg).rev() {
            c = c * q + CH_COEFFS[k];
            s = s * q + SH_COEFFS[k];
        }
        (c, s)
    };
    let a = q.abs();
    if a <= 0.0625 {
        // Remainder below 0.0625^7 / 14! < 1e-19.
        horner(6)
    } else if a <= 1.0 {
        // Remainder below 1 / 22! < 1e-21.
        horner(10)
    } else if q > 0.0 {
        let r = q.sqrt();
        (r.cosh(), r.sinh() / r)
    } else {
        let r = (-q).sqrt();
        (r.cos(), r.sin() / r)
    }
}

/// Left-multiply m by exp(N) = ch(q) I + sh(q) N, N = [[n11, n12], [n21, -n11]].
#[inline(always)]
fn step(m: &Mat2, n11: f64, n12: f64, n21: f64) -> Mat2 {
    let q = n11 * n11 + n12 * n21;
    let (chq, shq) = ch_sh(q);
    let e: Mat2 = [chq + shq * n11, shq * n12, shq * n21, chq - shq * n11];
    [
        e[0] * m[0] + e[1] * m[2],
        e[0] * m[1] + e[1] * m[3],
        e[2] * m[0] + e[3] * m[2],
        e[2] * m[1] + e[3] * m[3],
    ]
}

/// The Magnus-6 propagator of the undamped Mathieu equation psi'' + (delta + ec cos tau) psi = 0
/// (the general step of [`propagate`] with xi = 0 and es = 0 written out: Omega is traceless).
#[inline]
pub fn propagate_mathieu(delta: f64, ec: f64, table: &TauTable) -> Mat2 {
    let (m, log) = propagate_mathieu_log(delta, ec, table);
    scale(&m, log)
}

/// e^log m = the propagator of [`propagate_mathieu`], renormalised against overflow.
#[inline]
pub(super) fn propagate_mathieu_log(delta: f64, ec: f64, table: &TauTable) -> (Mat2, f64) {
    let mut log = 0.0;
    let h = table.h;
    let hd = h * delta;
    let mut m = IDENTITY;
    for k in 0..table.steps {
        let p = -(hd + ec * table.hc[k]);
        let u = -ec * table.d1c[k];
        let w = -ec * table.d2c[k];
        let hu = h * u;
        let l21 = -20.0 * p - w;
        let r21 = u - p * hu * R30;
        let c11 = -20.0 * h * r21 - (h * hu * R30) * l21;
        let c12 = h * hu * hu * R15 - 4.0 * h * h * w * R3;
        let c21 = l21 * (-h * w * R15) - r21 * (2.0 * hu);
        m = step(&m, c11 * R240, h + c12 * R240, p + w * R12 + c21 * R240);
        if k % 16 == 15 {
            renormalise(&mut m, &mut log);
        }
    }
    (m, log)
}

// The constant divisors of the Magnus-6 terms as reciprocals: a multiplication costs a
// fraction of a division (the hot loop had nine divisions a step), at one rounding in 1e16.
pub(super) const R3: f64 = 1.0 / 3.0;
pub(super) const R12: f64 = 1.0 / 12.0;
pub(super) const R15: f64 = 1.0 / 15.0;
pub(super) const R30: f64 = 1.0 / 30.0;
pub(super) const R60: f64 = 1.0 / 60.0;
pub(super) const R240: f64 = 1.0 / 240.0;

/// Divide m by its largest entry when that exceeds 1e100 (keeping e^log m unchanged).
#[inline(always)]
pub(super) fn renormalise(m: &mut Mat2, log: &mut f64) {
    let big = m[0].abs().max(m[1].abs()).max(m[2].abs()).max(m[3].abs());
    if big > 1e100 && big.is_finite() {
        *m = m.map(|x| x / big);
        *log += big.ln();
    }
}

/// e^log m, keeping exact zeros.
fn scale(m: &Mat2, log: f64) -> Mat2 {
    let f = log.exp();
    m.map(|x| if x == 0.0 { 0.0 } else { f * x })
}

/// The traceless part of the product of Magnus steps over the table, i.e. the propagator over
/// [0, table.length] divided by exp(-1/2 int xi). Starts from the identity.
#[inline]
pub fn propagate(c: &Coefficients, table: &TauTable) -> Mat2 {
    let (m, log) = propagate_log(c, table);
    scale(&m, log)
}

/// e^log m = the propagator of [`propagate`], renormalised against overflow.
#[inline]
pub(super) fn propagate_log(c: &Coefficients, table: &TauTable) -> (Mat2, f64) {
    let mut log = 0.0;
    let h = table.h;
    let mut m = IDENTITY;
    for k in 0..table.steps {
        // alpha1 = h A(mid) = [[0, h], [p, r]].
        let p = -(h * c.delta + c.ec * table.hc[k] + c.es * table.hs[k]);
        let r = -(h * c.x0 + c.xc * table.hc[k] + c.xs * table.hs[k]);
        // alpha2 = [[0, 0], [u, v]], alpha3 = [[0, 0], [w, z]].
        let u = -(c.ec * table.d1c[k] + c.es * table.d1s[k]);
        let v = -(c.xc * table.d1c[k] + c.xs * table.d1s[k]);
        let w = -(c.ec * table.d2c[k] + c.es * table.d2s[k]);
        let z = -(c.xc * table.d2c[k] + c.xs * table.d2s[k]);
        let a1: Mat2 = [0.0, h, p, r];
        let a2: Mat2 = [0.0, 0.0, u, v];
        // C1 = [alpha1, alpha2].
        let c1: Mat2 = [h * u, h * v, r * u - p * v, -h * u];
        // C2 = -(1/60) [alpha1, 2 alpha3 + C1].
        let g: Mat2 = [c1[0], c1[1], 2.0 * w + c1[2], 2.0 * z + c1[3]];
        let cg = commutator(&a1, &g);
        let c2: Mat2 = [-cg[0] * R60, -cg[1] * R60, -cg[2] * R60, -cg[3] * R60];
        // Omega = alpha1 + alpha3/12 + (1/240) [-20 alpha1 - alpha3 + C1, alpha2 + C2].
        let l: Mat2 = [
            c1[0],
            -20.0 * h + c1[1],
            -20.0 * p - w + c1[2],
            -20.0 * r - z + c1[3],
        ];
        let rr: Mat2 = [c2[0], c2[1], a2[2] + c2[2], a2[3] + c2[3]];
        let lr = commutator(&l, &rr);
        let o: Mat2 = [
            lr[0] * R240,
            h + lr[1] * R240,
            p + w * R12 + lr[2] * R240,
            r + z * R12 + lr[3] * R240,
        ];
        // Traceless part N and N^2 = q I.
        let t = 0.5 * (o[0] + o[3]);
        m = step(&m, o[0] - t, o[1], o[2]);
        if k % 16 == 15 {
            renormalise(&mut m, &mut log);
        }
    }
    (m, log)
}

/// M from the propagator Phi(pi) = e^log p of an equation with even coefficients and no damping:
/// Phi(-pi) = R Phi(pi) R with R = diag(1, -1), so M = R Phi(pi)^{-1} R Phi(pi); returns (q, l)
/// with M = e^l q, max |q_ij| = 1.
/// det Phi = 1 exactly (the Mathieu propagator is traceless), so Phi^{-1} = adj Phi = e^log adj p
/// and M = e^{2 log} R adj(p) R p. Dividing by the computed det p instead would be wrong once
/// Phi grows: det p = e^{-2 log} is then the difference of two products ~|p|^2 that cancel
/// (relative error ~1e-16 |Phi|^2: max |lambda| off by 6e-5 at delta = -20, NaN at -50).
pub(super) fn unfold_half_scaled(p: &Mat2, log: f64) -> (Mat2, f64) {
    let a = [p[3], p[1], p[2], p[0]];
    let q = [
        a[0] * p[0] + a[1] * p[2],
        a[0] * p[1] + a[1] * p[3],
        a[2] * p[0] + a[3] * p[2],
        a[2] * p[1] + a[3] * p[3],
    ];
    let big = q.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    if big > 0.0 && big.is_finite() {
        (q.map(|x| x / big), 2.0 * log + big.ln())
    } else {
        (q, 2.0 * log)
    }
}

/// Which algorithm [`monodromy_of`] uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    /// Magnus-6 over the full period.
    FullPeriod,
    /// Damping transform + half-period trick (no periodic damping, gamma = 0 or pi).
    HalfPeriod,
}

/// A monodromy matrix in overflow-safe form M = exp(log_scale) p, where p is the propagator of
/// the traceless part (det p = 1 up to rounding) and log_scale = -1/2 int_0^{2 pi} xi dtau =
/// -pi xi0 (Abel). With strong negative damping M itself overflows f64; p and log_scale do not.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScaledMonodromy {
    /// The unit-determinant factor, row-major.
    pub p: Mat2,
    /// ln of the scalar factor.
    pub log_scale: f64,
}

impl ScaledMonodromy {
    /// M itself (entries may overflow to +-inf when log_scale > ~700).
    pub fn matrix(&self) -> Mat2 {
        let f = self.log_scale.exp();
        self.p.map(|x| if x == 0.0 { 0.0 } else { f * x })
    }
}

/// The monodromy matrix M = Phi(2 pi) (columns: solutions from (1, 0) and (0, 1)), row-major,
/// every entry to about 1e-10 relative to max |M_ij|, choosing the fastest exact-structure
/// method.
pub fn monodromy_of(c: &Coefficients) -> Mat2 {
    monodromy_scaled(c).matrix()
}

/// [`monodromy_of`] in overflow-safe form.
pub fn monodromy_scaled(c: &Coefficients) -> ScaledMonodromy {
    monodromy_counted(c).0
}

/// [`monodromy_scaled`] and the number of Magnus steps it took (every pass).
pub fn monodromy_counted(c: &Coefficients) -> (ScaledMonodromy, usize) {
    monodromy_density(c, best_method(c), PRECISE_DENSITY, MAX_STEPS, false)
        .expect("MAX_STEPS is the cap of steps_for")
}

/// The a-priori Magnus steps of [`monodromy_scaled`]'s first pass (its refinement, where
/// max |lambda| is ill conditioned, multiplies them by up to 64).
pub fn precise_steps(c: &Coefficients) -> usize {
    let (w, length) = if best_method(c) == Method::HalfPeriod {
        (half_period_scale(c), PI)
    } else {
        (c.frequency_scale(), TAU)
    };
    table_steps(steps_for(w, length, PRECISE_DENSITY))
}

/// The frequency scale of the Mathieu equation the half-period method integrates.
fn half_period_scale(c: &Coefficients) -> f64 {
    Coefficients {
        delta: c.delta - 0.25 * c.x0 * c.x0,
        ec: c.ec,
        ..Coefficients::default()
    }
    .frequency_scale()
}

/// The steps of the table [`with_table`] uses for a request of `steps`.
pub(super) fn table_steps(steps: usize) -> usize {
    LADDER
        .iter()
        .copied()
        .find(|&n| n >= steps)
        .unwrap_or(steps)
}

fn best_method(c: &Coefficients) -> Method {
    if c.xc == 0.0 && c.xs == 0.0 && c.es == 0.0 {
        Method::HalfPeriod
    } else {
        Method::FullPeriod
    }
}

/// The monodromy matrix by a chosen method (HalfPeriod requires xc = xs = es = 0; it falls back
/// to FullPeriod otherwise).
pub fn monodromy_with(c: &Coefficients, method: Method) -> Mat2 {
    monodromy_density(c, method, PRECISE_DENSITY, MAX_STEPS, false)
        .expect("MAX_STEPS is the cap of steps_for")
        .0
        .matrix()
}

/// M with a first pass of `density` steps per unit tau per unit sqrt(w + 1), refined where
/// max |lambda| is ill conditioned; None when the first pass needs more than `max_steps` steps.
/// A refinement is capped at `max_steps` steps, or at what is left of them after the first
/// pass when `total` (the chart's per-point budget: both passes together).
fn monodromy_density(
    c: &Coefficients,
    method: Method,
    density: f64,
    max_steps: usize,
    total: bool,
) -> Option<(ScaledMonodromy, usize)> {
    let refine_cap = |steps: usize| {
        if total { max_steps - steps } else { max_steps }
    };
    let half_ok = c.xc == 0.0 && c.xs == 0.0 && c.es == 0.0;
    let log_scale = -PI * c.x0;
    if method == Method::HalfPeriod && half_ok {
        // phi'' + (delta - x0^2/4 + ec cos tau) phi = 0.
        let mathieu = Coefficients {
            delta: c.delta - 0.25 * c.x0 * c.x0,
            ec: c.ec,
            ..Coefficients::default()
        };
        let w = mathieu.frequency_scale();
        let steps = steps_for(w, PI, density);
        if steps > max_steps {
            return None;
        }
        let run = |t: &TauTable| {
            let (p, log) = propagate_mathieu_log(mathieu.delta, mathieu.ec, t);
            unfold_half_scaled(&p, log)
        };
        let (mut mphi, mut log_phi) = with_table(steps, true, run);
        let mut spent = table_steps(steps);
        if let Some(n) = refined_steps(&mphi, w, PI, steps)
            && refine_cap(steps) > steps
        {
            let n = n.min(refine_cap(steps));
            (mphi, log_phi) = with_table(n, true, run);
            spent += table_steps(n);
        }
        Some((
            ScaledMonodromy {
                p: unshear(&mphi, c.x0),
                log_scale: log_scale + log_phi,
            },
            spent,
        ))
    } else {
        let w = c.frequency_scale();
        let steps = steps_for(w, TAU, density);
        if steps > max_steps {
            return None;
        }
        let (mut p, mut log_p) = with_table(steps, false, |t| propagate_log(c, t));
        let mut spent = table_steps(steps);
        // The refinement criterion is invariant under scaling, so p stands in for M.
        if let Some(n) = refined_steps(&p, w, TAU, steps)
            && refine_cap(steps) > steps
        {
            let n = n.min(refine_cap(steps));
            (p, log_p) = with_table(n, false, |t| propagate_log(c, t));
            spent += table_steps(n);
        }
        Some((
            ScaledMonodromy {
                p,
                log_scale: log_scale + log_p,
            },
            spent,
        ))
    }
}

/// The work budget of one chart point: at most this many Magnus steps in all (every pass
/// together). Points whose a-priori step count is small get the calibrated first pass and one
/// refinement within it; larger ones the step-doubling passes of [`spectrum_within`] (64, 128,
/// 256, 512 steps; the first of them at most 256 for two to fit), which reach a frequency scale
/// w of about 6e6 (mean damping about 4800) on the half period (no periodic damping), where the
/// passes agree (benches/budget.rs measures the cost). Periodic damping xi_cos, xi_sin needs the
/// full period and its time dependence adds Magnus error, so less is reached; measured at
/// (delta, epsilon) = (0.7, 1) (tests/analysis_budget.rs), the first unresolved xi0 is
/// 2100, 1600, 1200, 920, 710, 570, 540 for xi_cos = 1, 3, 10, 30, 100, 300, 600 (about 2400
/// at epsilon = 0).
pub const CHART_MAX_STEPS: usize = 1024;

/// Up to this a-priori step count ([`steps_for`] at `BASE_DENSITY`) a chart point gets the
/// calibrated first pass and refinement (the accuracy box of the tests); beyond it, passes
/// checked against each other.
pub(super) const A_PRIORI_MAX: usize = 256;

/// The first step count of the doubling passes.
pub(super) const DOUBLING_START: usize = 64;

/// Largest h sqrt(w + 1) of one doubling pass: a step then grows the propagator by at most
/// e^30, so the 16 steps between renormalisations stay far inside the f64 range.
pub(super) const MAX_STEP_SCALE: f64 = 30.0;

/// Predicted relative error of max |lambda| up to which a chart point is still classified when
/// its last pass within the budget has not reached `TARGET` (a chart, unlike `floquet`, trades
/// digits for a bounded cost); beyond it the point is `None` (class `unresolved`).
pub const CHART_TOLERANCE: f64 = 1e-6;

/// The monodromy of psi from that of phi = exp(x0 tau / 2) psi (without the factor
/// exp(-pi x0)): M_psi = S M_phi S^{-1}, S = [[1, 0], [-x0/2, 1]].
pub(super) fn unshear(mphi: &Mat2, x0: f64) -> Mat2 {
    let s = -0.5 * x0;
    // S M: row2 += s row1; then (S M) S^{-1}: col1 -= s col2.
    let sm = [
        mphi[0],
        mphi[1],
        mphi[2] + s * mphi[0],
        mphi[3] + s * mphi[1],
    ];
    [sm[0] - s * sm[1], sm[1], sm[2] - s * sm[3], sm[3]]
}

/// One pass of `steps` Magnus steps: the monodromy as [`monodromy_density`] forms it.
fn chart_pass(c: &Coefficients, half: bool, steps: usize) -> ScaledMonodromy {
    let log_scale = -PI * c.x0;
    if half {
        let run = |t: &TauTable| {
            let (p, log) = propagate_mathieu_log(c.delta - 0.25 * c.x0 * c.x0, c.ec, t);
            unfold_half_scaled(&p, log)
        };
        let (mphi, log_phi) = with_table(steps, true, run);
        ScaledMonodromy {
            p: unshear(&mphi, c.x0),
            log_scale: log_scale + log_phi,
        }
    } else {
        let (p, log_p) = with_table(steps, false, |t| propagate_log(c, t));
        ScaledMonodromy {
            p,
            log_scale: log_scale + log_p,
        }
    }
}

/// What a chart point's verdict is made of, as [`crate::analysis::floquet::stability`] forms
/// it from M = e^log_scale p: ln max |lambda|, the half trace of p, and the modulus scale of p's
/// multipliers (max of |tr p| / 2, sqrt |disc|, sqrt det p).
fn verdict_parts(m: &ScaledMonodromy, x0: f64) -> (f64, f64, f64) {
    let p = &m.p;
    let half = 0.5 * (p[0] + p[3]);
    let skew = 0.5 * (p[0] - p[3]);
    let disc = skew * skew + p[1] * p[2];
    // sqrt(det p), det p = det M e^(-2 log_scale) = e^(-2 pi x0 - 2 log_scale) (Abel).
    let root_det = (-PI * x0 - m.log_scale).exp();
    let log_max = if disc < 0.0 {
        -PI * x0
    } else {
        m.log_scale + (half.abs() + disc.sqrt()).ln()
    };
    (
        log_max,
        half,
        half.abs().max(disc.abs().sqrt()).max(root_det),
    )
}

/// The predicted error of the verdict of the finer pass `fine` from its difference to the
/// coarser pass `coarse` with half the steps: the change of ln max |lambda| and of the half
/// trace (relative to the multipliers' scale; it decides between a complex pair and a real
/// one), divided by 15 (a sixth-order method gains 64 per doubling; 15 leaves a factor 4).
/// Infinite when either pass is not finite.
fn doubling_error(coarse: &ScaledMonodromy, fine: &ScaledMonodromy, x0: f64) -> f64 {
    let (la, ha, _) = verdict_parts(coarse, x0);
    let (lb, hb, scale) = verdict_parts(fine, x0);
    let ha = ha * (coarse.log_scale - fine.log_scale).exp();
    let e = (lb - la).abs().max((hb - ha).abs() / scale) / 15.0;
    if e.is_nan() { f64::INFINITY } else { e }
}

/// The chart's fast path: a monodromy good for the multipliers (max |lambda| to ~1e-10) but not
/// necessarily for every entry. Without periodic damping the phase gamma only shifts time (M is
/// similar to the gamma = 0 one), so the half-period trick applies for every gamma.
/// None where its passes do not agree (see [`spectrum_within`]).
pub fn spectrum(c: &Coefficients) -> Option<ScaledMonodromy> {
    spectrum_within(c, MAX_STEPS)
}

/// [`spectrum`] within a budget of `max_steps` Magnus steps in all; None when the point is beyond
/// what the budget resolves.
///
/// Where the a-priori step count (BASE_DENSITY steps per unit tau per unit sqrt(w + 1)) is at
/// most `A_PRIORI_MAX`, the calibrated first pass and one refinement, within the budget. Beyond
/// it the a-priori count overestimates the work by far where the large part of w is constant
/// (strong mean damping, |delta| >> epsilon): exp(Omega) is exact for constant coefficients,
/// so the Magnus error comes from the periodic terms only (measured at xi0 = 400: 1e-11 with
/// 512 steps where the a-priori count is 2513 plus a refinement to 4096). There the passes of
/// 64, 128, 256, ... steps (at least w + 1 / `MAX_STEP_SCALE`^2 per step) are compared: with
/// the difference d of the entries of two consecutive passes, d / 15 (a sixth-order method
/// gains 64 per doubling; 15 leaves a factor 4) bounds the error of the finer one. The first
/// pass whose max |lambda| is then within `TARGET` is returned; when the budget ends first, the
/// last pass if within `CHART_TOLERANCE`, else None.
pub fn spectrum_within(c: &Coefficients, max_steps: usize) -> Option<ScaledMonodromy> {
    let (c, half, w, length) = spectrum_setup(c);
    let c = &c;
    if steps_for(w, length, BASE_DENSITY) <= A_PRIORI_MAX {
        let method = if half {
            Method::HalfPeriod
        } else {
            Method::FullPeriod
        };
        return monodromy_density(c, method, BASE_DENSITY, max_steps, true).map(|r| r.0);
    }
    spectrum_doubling(c, half, w, length, max_steps)
}

/// What [`spectrum_within`] integrates: the coefficients with tiny values flushed to zero (and
/// the phase dropped without periodic damping), whether the half-period method applies, and the
/// frequency scale and length of the interval integrated.
pub(super) fn spectrum_setup(c: &Coefficients) -> (Coefficients, bool, f64, f64) {
    // Coefficients below 1e-200 change nothing a chart shows, but their products with the step
    // tables are subnormal numbers, about 100 times slower (a chart with epsilon <= 1e-300 took
    // 230 us a point): they are dropped.
    let flush = |x: f64| if x.abs() < 1e-200 { 0.0 } else { x };
    let c = &Coefficients {
        delta: flush(c.delta),
        ec: flush(c.ec),
        es: flush(c.es),
        x0: flush(c.x0),
        xc: flush(c.xc),
        xs: flush(c.xs),
    };
    let c = if c.xc == 0.0 && c.xs == 0.0 {
        Coefficients {
            ec: c.ec.hypot(c.es),
            es: 0.0,
            ..*c
        }
    } else {
        *c
    };
    let method = best_method(&c);
    let half = method == Method::HalfPeriod;
    let (w, length) = if half {
        let mathieu = Coefficients {
            delta: c.delta - 0.25 * c.x0 * c.x0,
            ec: c.ec,
            ..Coefficients::default()
        };
        (mathieu.frequency_scale(), PI)
    } else {
        (c.frequency_scale(), TAU)
    };
    (c, half, w, length)
}

/// The doubling passes of [`spectrum_within`] (points beyond `A_PRIORI_MAX`), on coefficients
/// from [`spectrum_setup`].
pub(super) fn spectrum_doubling(
    c: &Coefficients,
    half: bool,
    w: f64,
    length: f64,
    max_steps: usize,
) -> Option<ScaledMonodromy> {
    // Doubling passes from the smallest count whose steps stay within MAX_STEP_SCALE.
    let least = length * (w + 1.0).sqrt() / MAX_STEP_SCALE;
    if least.is_nan() || least > max_steps as f64 {
        return None;
    }
    let mut n = DOUBLING_START;
    while (n as f64) < least {
        n *= 2;
    }
    if 3 * n > max_steps {
        return None;
    }
    let mut prev = chart_pass(c, half, n);
    let mut spent = n;
    let mut last = None;
    while spent + 2 * n <= max_steps {
        n *= 2;
        spent += n;
        let m = chart_pass(c, half, n);
        let err = doubling_error(&prev, &m, c.x0);
        if err <= TARGET {
            return Some(m);
        }
        last = Some((m, err));
        prev = m;
    }
    last.filter(|&(_, err)| err <= CHART_TOLERANCE)
        .map(|(m, _)| m)
}

/// Right-hand side of the forced equation `eq:non_hom_lin`: (psi, psi') -> (psi', psi'').
#[inline]
fn forced_rhs(eq: &HillEquation, tau: f64, y: [f64; 2], forced: bool) -> [f64; 2] {
    let c = if forced { eq.forcing.at(tau) } else { 0.0 };
    [y[1], c - eq.damping(tau) * y[1] - eq.stiffness(tau) * y[0]]
}

/// Largest classical RK4 step (in tau) for the forced/homogeneous time series: h sqrt(w + 1)
/// <= 0.08 keeps the relative error per period near 1e-6.
pub fn rk4_step_bound(eq: &HillEquation) -> f64 {
    0.08 / (Coefficients::of(eq).frequency_scale() + 1.0).sqrt()
}

/// Classical RK4 for `eq:non_hom_lin` (`forced`: with C(tau); otherwise the homogeneous
/// `eq:hom_lin`) from (tau0, y0) over `steps` steps of size h; `visit(tau, y)` sees every step
/// end. Returns the final state.
pub fn rk4_forced(
    eq: &HillEquation,
    forced: bool,
    tau0: f64,
    y0: [f64; 2],
    h: f64,
    steps: usize,
    mut visit: impl FnMut(f64, [f64; 2]),
) -> [f64; 2] {
    let mut y = y0;
    for k in 0..steps {
        let t = tau0 + k as f64 * h;
        let f = |t: f64, y: [f64; 2]| forced_rhs(eq, t, y, forced);
        let k1 = f(t, y);
        let k2 = f(
            t + 0.5 * h,
            [y[0] + 0.5 * h * k1[0], y[1] + 0.5 * h * k1[1]],
        );
        let k3 = f(
            t + 0.5 * h,
            [y[0] + 0.5 * h * k2[0], y[1] + 0.5 * h * k2[1]],
        );
        let k4 = f(t + h, [y[0] + h * k3[0], y[1] + h * k3[1]]);
        y = [
            y[0] + h / 6.0 * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0]),
            y[1] + h / 6.0 * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1]),
        ];
        visit(t + h, y);
    }
    y
}
