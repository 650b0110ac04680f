//! Hill's determinant of the general Hill equation w'' + q(tau) w = 0 with q a trigonometric
//! polynomial of degree 2, q = sum_{|n| <= 2} theta_n e^(i n tau), theta_{-n} = conj theta_n:
//! the trace of its monodromy without integrating it (Magnus & Winkler, "Hill's equation",
//! section 2.3).
//!
//! `eq:hom_lin` with periodic damping xi = xi0 + xi_cos cos tau + xi_sin sin tau becomes such
//! an equation under psi = exp(-1/2 int_0^tau xi) w: q = delta + epsilon cos(tau - gamma) -
//! xi^2 / 4 - xi' / 2 ([`Thetas::of`]), and the multipliers of psi are exp(-pi xi0) times
//! those of w (det M_w = 1, h = tr M_w / 2: the roots of lambda^2 - 2 h lambda + 1).
//!
//! With the Floquet solutions e^(i sigma tau) sum c_n e^(i n tau) and row n of the infinite
//! pentadiagonal matrix divided by -(n + sigma)^2 (the row of mode 0 of the periodic family
//! kept), 1 - h = 2 pi^2 D(0) and 1 + h = 2 D(1/2), as in [`super::determinant`] (here complex:
//! q is not even, so there is no cosine/sine split). Each family is eliminated exactly over
//! |n + sigma| <= T (banded Schur elimination from the top row down to |n + sigma| <= 2, the
//! bottom half by the mirror symmetry A(-m, -m') = conj A(m, m'), the centre by LU with partial
//! pivoting); the rows beyond enter through ln det = sum ln d_m - |theta_1|^2 S_1 - |theta_2|^2
//! S_2 - 2 Re(conj(theta_1)^2 theta_2) S_3 - |theta_1|^4 W_1 (the closed walks of length 2
//! and 3 of the off-diagonal part that leave the block, and those of length 4 over single
//! steps), whose sums are power series in theta_0 tabulated once (about 0.1 ms). With T = 40
//! the neglected terms (length 4 with theta_2, length 5 and more, the block's inverse at its
//! edge) are below about 1e-11 relative within the box of [`Thetas::in_box`]: with
//! theta_2 = 0 the result matches [`super::determinant`] to 4.5e-14, and the chart's verdicts
//! match the integrated monodromy to 2.4e-11 on sleigh grids (tests/analysis_determinant.rs).

use std::sync::OnceLock;

use nalgebra::Complex;

use super::determinant::{LANES, V, lanes, poly};

/// The exact block: |n + sigma| <= T.
const T: usize = 40;

/// Largest theta_0 of the box (the lowest eliminated pivot 1 - theta_0 / 2.5^2 stays >= 0.36).
pub const THETA0_MAX: f64 = 4.0;
/// Smallest theta_0 of the box (the tail series converge to rounding in 16 terms).
pub const THETA0_MIN: f64 = -70.0;
/// Largest |theta_1| of the box (the neglected tail terms stay below about 1e-11 relative).
pub const THETA1_MAX: f64 = 2.0;
/// Largest |theta_2| of the box.
pub const THETA2_MAX: f64 = 0.5;

/// Terms of the tail series in theta_0.
const J: usize = 16;

/// The Fourier coefficients theta_0, theta_1, theta_2 of q.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Thetas {
    /// theta_0 (real).
    pub t0: f64,
    /// theta_1.
    pub t1: Complex<f64>,
    /// theta_2.
    pub t2: Complex<f64>,
}

impl Thetas {
    /// q = delta + epsilon cos(tau - gamma) - xi^2 / 4 - xi' / 2 of `eq:hom_lin` with
    /// xi = xi0 + xi_cos cos tau + xi_sin sin tau, and A cos n tau + B sin n tau = ((A - i B) / 2)
    /// e^(i n tau) + c.c.
    pub fn of(delta: f64, ec: f64, es: f64, x0: f64, xc: f64, xs: f64) -> Self {
        let t0 = delta - 0.25 * x0 * x0 - 0.125 * (xc * xc + xs * xs);
        let a1 = ec - 0.5 * x0 * xc - 0.5 * xs;
        let b1 = es - 0.5 * x0 * xs + 0.5 * xc;
        let a2 = -0.125 * (xc * xc - xs * xs);
        let b2 = -0.25 * xc * xs;
        Thetas {
            t0,
            t1: Complex::new(0.5 * a1, -0.5 * b1),
            t2: Complex::new(0.5 * a2, -0.5 * b2),
        }
    }

    /// Whether (theta_0, |theta_1|, |theta_2|) is inside the box where [`half_traces`] is
    /// exact to about 1e-11 relative.
    pub fn in_box(&self) -> bool {
        (THETA0_MIN..=THETA0_MAX).contains(&self.t0)
            && self.t1.norm() <= THETA1_MAX
            && self.t2.norm() <= THETA2_MAX
    }
}

/// One family (sigma = 0: m = k; sigma = 1/2: m = k + 1/2): 1 / m^2 of the rows and the tail
/// series.
struct Family {
    offset: f64,
    /// 1 / m_k^2, k = 0..=T (k = 0 unused in the periodic family).
    x: [f64; T + 1],
    /// sum_{m > m_T} ln(1 - a / m^2) = sum_j ld[j] a^(j + 1).
    ld: [f64; J],
    /// sum_{m >= m_T} 1 / ((m^2 - a)((m + 1)^2 - a)) = sum_j s1[j] a^j.
    s1: [f64; J],
    /// sum_{m >= m_T - 1} 1 / ((m^2 - a)((m + 2)^2 - a)).
    s2: [f64; J],
    /// sum_{m >= m_T - 1} 1 / ((m^2 - a)((m + 1)^2 - a)((m + 2)^2 - a)).
    s3: [f64; J],
    /// The walks of length 4 over one step:
    /// sum_{m >= m_T} g_m^2 / 2 + sum_{m >= m_T - 1} g_m g_{m+1}, g_m the term of `s1`.
    w1: [f64; J],
}

/// Terms of the tail sums added explicitly; beyond, the sum is its integral from M + 1/2
/// (with the midpoint rule's first correction for the slowly decaying ln d_m).
const M_EXPLICIT: usize = 1000;

/// Per power of a: the coefficients of a^j in prod_i x_i / (1 - a x_i) are
/// (prod x_i) h_j(x_1, ...), h_j the complete homogeneous polynomials.
fn coefficients(xs: &[f64], out: &mut [f64; J]) {
    // h_j over the first r variables, built variable by variable.
    let mut h = [0.0; J];
    h[0] = 1.0;
    for (r, &x) in xs.iter().enumerate() {
        if r == 0 {
            for j in 1..J {
                h[j] = h[j - 1] * x;
            }
        } else {
            for j in 1..J {
                h[j] += x * h[j - 1];
            }
        }
    }
    let p: f64 = xs.iter().product();
    for j in 0..J {
        out[j] = p * h[j];
    }
}

impl Family {
    fn new(offset: f64) -> Self {
        let m = |k: f64| k + offset;
        let mut x = [0.0; T + 1];
        for (k, v) in x.iter_mut().enumerate() {
            let mk = m(k as f64);
            if mk > 0.0 {
                *v = 1.0 / (mk * mk);
            }
        }
        let mt = m(T as f64);
        let (mut ld, mut s1, mut s2, mut s3) = ([0.0; J], [0.0; J], [0.0; J], [0.0; J]);
        let mut c = [0.0; J];
        let add = |acc: &mut [f64; J], c: &[f64; J], w: f64| {
            for (a, v) in acc.iter_mut().zip(c) {
                *a += w * v;
            }
        };
        let inv2 = |m: f64| 1.0 / (m * m);
        let terms = |mm: f64, c: &mut [f64; J], s1c: &mut [f64; J], s2c: &mut [f64; J]| {
            coefficients(&[inv2(mm), inv2(mm + 1.0)], s1c);
            coefficients(&[inv2(mm), inv2(mm + 2.0)], s2c);
            coefficients(&[inv2(mm), inv2(mm + 1.0), inv2(mm + 2.0)], c);
        };
        let (mut c1, mut c2) = ([0.0; J], [0.0; J]);
        let mut w1 = [0.0; J];
        let mut cw = [0.0; J];
        let walks = |mm: f64, w1: &mut [f64; J], cw: &mut [f64; J], weight: f64| {
            let (a, b, c) = (inv2(mm), inv2(mm + 1.0), inv2(mm + 2.0));
            coefficients(&[a, b, b, c], cw);
            add(w1, cw, weight);
            if mm >= mt {
                coefficients(&[a, a, b, b], cw);
                add(w1, cw, 0.5 * weight);
            }
        };
        // Explicit part (largest m first: small terms first).
        for i in (0..M_EXPLICIT).rev() {
            let mm = mt - 1.0 + i as f64;
            terms(mm, &mut c, &mut c1, &mut c2);
            add(&mut s3, &c, 1.0);
            add(&mut s2, &c2, 1.0);
            walks(mm, &mut w1, &mut cw, 1.0);
            if mm >= mt {
                add(&mut s1, &c1, 1.0);
            }
            if mm >= mt + 1.0 {
                // ln(1 - a x) = -sum_j a^(j+1) x^(j+1) / (j + 1).
                let xm = inv2(mm);
                let mut p = xm;
                for (j, v) in ld.iter_mut().enumerate() {
                    *v -= p / (j + 1) as f64;
                    p *= xm;
                }
            }
        }
        // Remainder: the integral from m0 - 1/2 over m of the same terms, by Gauss-Legendre in
        // u = m0' / m (the integrand is a polynomial-like function of u).
        let m0 = mt - 1.0 + M_EXPLICIT as f64 - 0.5;
        for (u, w) in gauss_legendre_01() {
            let mm = m0 / u;
            let jac = w * m0 / (u * u);
            terms(mm, &mut c, &mut c1, &mut c2);
            add(&mut s3, &c, jac);
            add(&mut s2, &c2, jac);
            add(&mut s1, &c1, jac);
            walks(mm, &mut w1, &mut cw, jac);
            let xm = inv2(mm);
            let mut p = xm;
            for (j, v) in ld.iter_mut().enumerate() {
                *v -= jac * p / (j + 1) as f64;
                p *= xm;
            }
        }
        // The midpoint rule's first correction for ln(1 - a / m^2) (its remainder is not
        // small): sum_{m > M} f(m) = int_{M+1/2} f + f'(M + 1/2) / 24 + O(M^(-p-3)).
        for (j, v) in ld.iter_mut().enumerate() {
            let p = 2 * (j as i32 + 1);
            *v += p as f64 * m0.powi(-p - 1) / 24.0 / (j + 1) as f64;
        }
        Family {
            offset,
            x,
            ld,
            s1,
            s2,
            s3,
            w1,
        }
    }
}

/// 12-point Gauss-Legendre nodes and weights on [0, 1].
fn gauss_legendre_01() -> impl Iterator<Item = (f64, f64)> {
    const X: [f64; 6] = [
        0.125_233_408_511_468_9,
        0.367_831_498_998_180_2,
        0.587_317_954_286_617_4,
        0.769_902_674_194_304_7,
        0.904_117_256_370_474_9,
        0.981_560_634_246_719_3,
    ];
    const W: [f64; 6] = [
        0.249_147_045_813_402_8,
        0.233_492_536_538_354_8,
        0.203_167_426_723_065_9,
        0.160_078_328_543_346_2,
        0.106_939_325_995_318_4,
        0.047_175_336_386_511_8,
    ];
    (0..12).map(|i| {
        let (x, w) = (X[i % 6], W[i % 6]);
        let s = if i < 6 { -x } else { x };
        (0.5 * (1.0 + s), 0.5 * w)
    })
}

fn families() -> &'static (Family, Family) {
    static F: OnceLock<(Family, Family)> = OnceLock::new();
    F.get_or_init(|| (Family::new(0.0), Family::new(0.5)))
}

/// A complex number per lane.
#[derive(Clone, Copy)]
struct Z {
    re: V,
    im: V,
}

impl Z {
    #[inline(always)]
    fn mul(&self, o: &Z) -> Z {
        Z {
            re: lanes(|l| self.re[l] * o.re[l] - self.im[l] * o.im[l]),
            im: lanes(|l| self.re[l] * o.im[l] + self.im[l] * o.re[l]),
        }
    }
    /// a - self * o.
    #[inline(always)]
    fn sub_mul_from(&self, a: &Z, o: &Z) -> Z {
        Z {
            re: lanes(|l| a.re[l] - (self.re[l] * o.re[l] - self.im[l] * o.im[l])),
            im: lanes(|l| a.im[l] - (self.re[l] * o.im[l] + self.im[l] * o.re[l])),
        }
    }
    #[inline(always)]
    fn scale(&self, s: f64) -> Z {
        Z {
            re: lanes(|l| self.re[l] * s),
            im: lanes(|l| self.im[l] * s),
        }
    }
    #[inline(always)]
    fn recip(&self) -> Z {
        let n = lanes(|l| 1.0 / (self.re[l] * self.re[l] + self.im[l] * self.im[l]));
        Z {
            re: lanes(|l| self.re[l] * n[l]),
            im: lanes(|l| -self.im[l] * n[l]),
        }
    }
    fn at(&self, l: usize) -> Complex<f64> {
        Complex::new(self.re[l], self.im[l])
    }
}

/// The per-lane coefficients.
struct Lanes {
    t0: V,
    t1: Z,
    /// conj theta_1.
    t1c: Z,
    t2: Z,
    t2c: Z,
}

/// Determinant of the family `f` per lane (real by the mirror symmetry); the centre (scalar
/// per lane) only for the first `used` lanes, the others 0.
#[inline(always)]
fn family_det(f: &Family, c: &Lanes, used: usize) -> V {
    let x = &f.x;
    let one_minus = |xk: f64| Z {
        re: lanes(|l| 1.0 - c.t0[l] * xk),
        im: [0.0; LANES],
    };
    // Centre: periodic k = -2..=2 (hi = 2), antiperiodic k = -2..=1 (m = -3/2..3/2, hi = 1).
    let hi = if f.offset == 0.0 { 2 } else { 1 };
    // State: the 2x2 block over rows/columns (k, k - 1) after eliminating every row above k.
    let mut s00 = one_minus(x[T]);
    let mut s01 = c.t1.scale(-x[T]);
    let mut s10 = c.t1c.scale(-x[T - 1]);
    let mut s11 = one_minus(x[T - 1]);
    let mut piv = Z {
        re: [1.0; LANES],
        im: [0.0; LANES],
    };
    for k in (hi + 1..=T).rev() {
        let (xk, x1, x2) = (x[k], x[k - 1], x[k - 2]);
        let q = s00.recip();
        piv = piv.mul(&s00);
        let r = c.t2.scale(-xk); // A[k][k-2]
        let cc = c.t2c.scale(-x2); // A[k-2][k]
        let t1 = s01.mul(&q);
        let t2 = r.mul(&q);
        let n00 = s10.sub_mul_from(&s11, &t1);
        let n01 = s10.sub_mul_from(&c.t1.scale(-x1), &t2);
        let n10 = cc.sub_mul_from(&c.t1c.scale(-x2), &t1);
        let n11 = cc.sub_mul_from(&one_minus(x2), &t2);
        (s00, s01, s10, s11) = (n00, n01, n10, n11);
    }
    // Tail: 2 (Ld - |theta_1|^2 S_1 - |theta_2|^2 S_2 - 2 Re(conj(theta_1)^2 theta_2) S_3
    // - |theta_1|^4 W_1).
    let a = &c.t0;
    let (ld, s1, s2, s3) = (
        poly(&f.ld, a),
        poly(&f.s1, a),
        poly(&f.s2, a),
        poly(&f.s3, a),
    );
    let w1 = poly(&f.w1, a);
    let cyc = c.t1c.mul(&c.t1c).mul(&c.t2);
    let ln = lanes(|l| {
        let n1 = c.t1.re[l] * c.t1.re[l] + c.t1.im[l] * c.t1.im[l];
        let n2 = c.t2.re[l] * c.t2.re[l] + c.t2.im[l] * c.t2.im[l];
        2.0 * (a[l] * ld[l] - n1 * s1[l] - n2 * s2[l] - 2.0 * cyc.re[l] * s3[l] - n1 * n1 * w1[l])
    });
    lanes(|l| {
        if l >= used {
            return 0.0;
        }
        let p = piv.at(l);
        let centre = centre_det(f, hi, c, l, [s00.at(l), s01.at(l), s10.at(l), s11.at(l)]);
        (p.norm_sqr() * centre * ln[l].exp()).re
    })
}

/// det of the centre block (|m| <= 2), the rows next to the eliminated ones corrected by
/// `s` (top, and its mirror at the bottom), by LU with partial pivoting.
fn centre_det(f: &Family, hi: usize, c: &Lanes, l: usize, s: [Complex<f64>; 4]) -> Complex<f64> {
    if hi == 2 {
        centre_lu::<5>(f.offset, c, l, s)
    } else {
        centre_lu::<4>(f.offset, c, l, s)
    }
}

/// [`centre_det`] of the N x N centre (rows k = -2..N-3, m = k + offset).
#[inline(always)]
fn centre_lu<const N: usize>(
    offset: f64,
    c: &Lanes,
    l: usize,
    s: [Complex<f64>; 4],
) -> Complex<f64> {
    let zero = Complex::new(0.0, 0.0);
    // theta_{i-j} for i - j = -2..=2.
    let th = [
        c.t2c.at(l),
        c.t1c.at(l),
        Complex::new(c.t0[l], 0.0),
        c.t1.at(l),
        c.t2.at(l),
    ];
    let mut a = [[zero; N]; N];
    for (i, row) in a.iter_mut().enumerate() {
        let m = i as f64 - 2.0 + offset;
        let scale = if m == 0.0 { 1.0 } else { -1.0 / (m * m) };
        for (j, v) in row.iter_mut().enumerate() {
            let d = i as i64 - j as i64;
            if d.abs() <= 2 {
                *v = th[(d + 2) as usize] * scale;
            }
        }
        if m != 0.0 {
            row[i] += 1.0;
        }
    }
    let (top, next) = (N - 1, N - 2);
    a[top][top] = s[0];
    a[top][next] = s[1];
    a[next][top] = s[2];
    a[next][next] = s[3];
    a[0][0] = s[0].conj();
    a[0][1] = s[1].conj();
    a[1][0] = s[2].conj();
    a[1][1] = s[3].conj();
    let mut det = Complex::new(1.0, 0.0);
    for k in 0..N {
        let mut p = k;
        for i in k + 1..N {
            if a[i][k].norm_sqr() > a[p][k].norm_sqr() {
                p = i;
            }
        }
        if p != k {
            a.swap(p, k);
            det = -det;
        }
        let pv = a[k][k];
        det *= pv;
        if pv.norm_sqr() == 0.0 {
            return zero;
        }
        let inv = pv.inv();
        let pivot_row = a[k];
        for row in a.iter_mut().skip(k + 1) {
            let g = row[k] * inv;
            for (x, t) in row.iter_mut().zip(&pivot_row).skip(k) {
                *x -= g * t;
            }
        }
    }
    det
}

#[inline(always)]
fn traces_generic(th: &[Thetas; LANES], used: usize) -> (V, V) {
    let (p, q) = families();
    let t1 = Z {
        re: lanes(|l| th[l].t1.re),
        im: lanes(|l| th[l].t1.im),
    };
    let t2 = Z {
        re: lanes(|l| th[l].t2.re),
        im: lanes(|l| th[l].t2.im),
    };
    let c = Lanes {
        t0: lanes(|l| th[l].t0),
        t1,
        t1c: Z {
            re: t1.re,
            im: lanes(|l| -t1.im[l]),
        },
        t2,
        t2c: Z {
            re: t2.re,
            im: lanes(|l| -t2.im[l]),
        },
    };
    let d0 = family_det(p, &c, used);
    let dh = family_det(q, &c, used);
    let pi2 = std::f64::consts::PI * std::f64::consts::PI;
    (lanes(|l| 2.0 * pi2 * d0[l]), lanes(|l| 2.0 * dh[l]))
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn traces_avx2(th: &[Thetas; LANES], used: usize) -> (V, V) {
    traces_generic(th, used)
}

/// [`half_traces_lanes`] of the first `used` lanes (the others 0).
fn traces(th: &[Thetas; LANES], used: usize) -> (V, V) {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2 (checked just above), the only feature enabled.
            return unsafe { traces_avx2(th, used) };
        }
    }
    traces_generic(th, used)
}

/// (1 - h, 1 + h) of w'' + q w = 0 per lane (every lane inside the box of
/// [`Thetas::in_box`]), with AVX2 where the CPU has it. Plain arithmetic without fused
/// multiply-adds: every build gives the same bits.
pub fn half_traces_lanes(th: &[Thetas; LANES]) -> (V, V) {
    debug_assert!(th.iter().all(Thetas::in_box), "every lane inside the box");
    traces(th, LANES)
}

/// (1 - h, 1 + h) of one equation (None outside the box or for non-finite input): bit for bit
/// one lane of [`half_traces_lanes`] (the lanes are independent; the others' centres are
/// skipped).
pub fn half_traces(th: &Thetas) -> Option<(f64, f64)> {
    if !th.in_box() {
        return None;
    }
    let (m, p) = traces(&[*th; LANES], 1);
    Some((m[0], p[0]))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mathieu_limit_is_the_tridiagonal_determinant() {
        // theta_2 = 0, theta_1 = epsilon / 2 real: the even Mathieu equation of
        // super::determinant (a different elimination and tail).
        let mut worst = 0.0f64;
        for i in 0..30 {
            let a = -20.0 + 0.8 * i as f64;
            if a > THETA0_MAX {
                continue;
            }
            for j in 0..5 {
                let e = 0.75 * j as f64;
                let th = Thetas {
                    t0: a,
                    t1: Complex::new(0.5 * e, 0.0),
                    t2: Complex::new(0.0, 0.0),
                };
                let (m, p) = half_traces(&th).unwrap();
                let (m0, p0) = super::super::determinant::half_traces(a, e).unwrap();
                let scale = m0.abs().max(p0.abs()).max(1.0);
                worst = worst.max((m - m0).abs().max((p - p0).abs()) / scale);
            }
        }
        eprintln!("worst {worst:e}");
        assert!(worst < 1e-11, "{worst:e}");
    }

    #[test]
    fn one_lane_equals_the_batch() {
        // half_traces (the centre of one lane) is bit for bit lane l of half_traces_lanes.
        let th: [Thetas; LANES] = std::array::from_fn(|l| Thetas {
            t0: -3.0 + 0.9 * l as f64,
            t1: Complex::new(0.2 * l as f64, -0.1),
            t2: Complex::new(0.05, 0.03 * l as f64),
        });
        let (m, p) = half_traces_lanes(&th);
        for l in 0..LANES {
            let (m1, p1) = half_traces(&th[l]).unwrap();
            assert_eq!(
                (m1.to_bits(), p1.to_bits()),
                (m[l].to_bits(), p[l].to_bits())
            );
        }
    }
}
