//! Hill's determinant: the trace of the monodromy of the even Mathieu equation
//! phi'' + (a + epsilon cos tau) phi = 0 without integrating it (Whittaker & Watson, section
//! 19.42; Magnus & Winkler, "Hill's equation", section 2.3).
//!
//! With h = tr M / 2 (M the monodromy over 2 pi) Hill's determinant gives
//!
//! 1 - h = 2 pi^2 det E det O,    1 + h = 2 det C det S,
//!
//! where E, O, C, S are the infinite tridiagonal matrices of the cosine and sine series of the
//! 2 pi-periodic (E, O: modes cos k tau, sin k tau) and 2 pi-antiperiodic (C, S: modes
//! cos (k + 1/2) tau, sin (k + 1/2) tau) solutions, each row k divided by -m_k^2
//! (m_k = k or k + 1/2; the row of mode 0 is kept): the diagonal is d_k = 1 - a / m_k^2, the
//! off-diagonals -epsilon / (2 m_k^2). This scaling absorbs the factors sin^2 (pi sqrt a) and
//! cos^2 (pi sqrt a) of the classical formula, so nothing has a pole, and both 1 - h and
//! 1 + h come out with a small relative error: the discriminant h^2 - 1 = -(1 - h)(1 + h) of the
//! multipliers is free of the cancellation that limits an integrated M near the transition
//! curves (h = +-1).
//!
//! Each determinant is a continuant (the three-term recurrence, componentwise backward stable)
//! over the rows 0..=N+1; the rows beyond enter analytically. With gamma_k = (epsilon^2 / 4) /
//! ((m_{k-1}^2 - a)(m_k^2 - a)) (about epsilon^2 / (4 k^4)), the infinite determinant is
//! Prod_{k > N+1} d_k (u D_{N+1} + v d_{N+1} D_N), where u = 1 - sum gamma_k + (sum of
//! products of two non-adjacent gamma_k) - ... (k >= N + 3) and v = -gamma_{N+2} (1 - sum_{k >=
//! N+4} gamma_k), and ln Prod_{k > N+1} d_k = -sum_j a^j Z_j / j with Z_j = sum_{k > N+1}
//! m_k^{-2j}: power series in a whose coefficients are computed once. Truncated at third order
//! in epsilon^2 / N^4 the tail is good to about 1e-15 relative within the box of
//! [`half_traces`].

use std::sync::OnceLock;

/// Rows integrated exactly: 0..=N + 1.
const N: usize = 20;

/// The box within which the series of the tail converge to rounding (|a| / (N + 2)^2 <= 1/24).
pub const A_MAX: f64 = 20.0;

/// Largest epsilon of the box (the third-order tail term is then below 1e-15 relative).
pub const EPSILON_MAX: f64 = 3.0;

/// Terms of the power series in a of ln Prod d_k (L), sum gamma_k / epsilon^2 (U) and of the
/// second-order sum (W).
const L_TERMS: usize = 12;
const U_TERMS: usize = 8;
const W_TERMS: usize = 5;

/// Per family (periodic m_k = k, antiperiodic m_k = k + 1/2): 1 / m_k^2 of the exact rows and
/// of N + 2, N + 3, and the power series of the tail.
struct Family {
    /// 1 / m_k^2, k = 0..=N + 3 (k = 0 unused in the periodic family).
    inv_m2: [f64; N + 4],
    /// ln Prod_{k > N+1} d_k = sum_j l[j] a^(j + 1).
    l: [f64; L_TERMS],
    /// sum_{k >= N+3} g_k(a) = sum_j u[j] a^j, g_k = (1/4) / ((m_{k-1}^2 - a)(m_k^2 - a)).
    u: [f64; U_TERMS],
    /// (1/2) sum_{k >= N+3} (g_k^2 + 2 g_k g_{k+1}) = sum_j w[j] a^j.
    w: [f64; W_TERMS],
}

/// Terms summed explicitly when the tables are built; beyond them the leading terms of each
/// sum are integrated (midpoint rule with its first correction).
const TABLE_TERMS: usize = 4000;

impl Family {
    fn new(offset: f64) -> Self {
        let m = |k: usize| k as f64 + offset;
        let mut inv_m2 = [0.0; N + 4];
        for (k, x) in inv_m2.iter_mut().enumerate() {
            if m(k) > 0.0 {
                *x = 1.0 / (m(k) * m(k));
            }
        }
        let first = N + 2;
        let last = first + TABLE_TERMS;
        // sum_{k > last} m_k^-p ~ x0^(1-p) / (p - 1) - p x0^(-p-1) / 24, x0 = m_last + 1/2.
        let x0 = m(last) + 0.5;
        let tail = |p: i32| x0.powi(1 - p) / (p - 1) as f64 - p as f64 * x0.powi(-p - 1) / 24.0;
        // L: ln Prod (1 - a / m^2) = -sum_j a^j Z_j / j, Z_j = sum_{k >= N+2} m_k^-2j.
        let mut z = [0.0; L_TERMS];
        for (j, c) in z.iter_mut().enumerate() {
            *c = tail(2 * (j as i32 + 1));
        }
        // U: g_k(a) = (1/4) x y sum_j a^j h_j(x, y), x = m_{k-1}^-2, y = m_k^-2, h_j the
        // complete homogeneous polynomial of degree j; beyond `last` its leading terms
        // (1/4) m^(-2j-4) ((j + 1) + (j + 1)(j + 2) / m).
        let mut u = [0.0; U_TERMS];
        for (j, c) in u.iter_mut().enumerate() {
            let (j1, p) = ((j + 1) as f64, 2 * j as i32 + 4);
            *c = 0.25 * (j1 * tail(p) + j1 * (j1 + 1.0) * tail(p + 1));
        }
        let mut w = [0.0; W_TERMS];
        let series = |k: usize| {
            let (x, y) = (1.0 / (m(k - 1) * m(k - 1)), 1.0 / (m(k) * m(k)));
            let mut g = [0.0; U_TERMS];
            let (mut h, mut xj) = (1.0, 1.0);
            for (j, c) in g.iter_mut().enumerate() {
                if j > 0 {
                    xj *= x;
                    h = y * h + xj;
                }
                *c = 0.25 * x * y * h;
            }
            g
        };
        let mut next = series(last + 1);
        for k in (first..=last).rev() {
            let y = 1.0 / (m(k) * m(k));
            let mut yj = 1.0;
            for c in z.iter_mut() {
                yj *= y;
                *c += yj;
            }
            if k > first {
                let g = series(k);
                for (c, x) in u.iter_mut().zip(&g) {
                    *c += x;
                }
                for (j, c) in w.iter_mut().enumerate() {
                    for i in 0..=j {
                        *c += 0.5 * g[i] * g[j - i] + g[i] * next[j - i];
                    }
                }
                next = g;
            }
        }
        let mut l = [0.0; L_TERMS];
        for (j, c) in l.iter_mut().enumerate() {
            *c = -z[j] / (j + 1) as f64;
        }
        Family { inv_m2, l, u, w }
    }
}

/// Points evaluated side by side (struct of arrays: one SIMD instruction does the same step
/// of every lane).
pub const LANES: usize = 8;

/// One value per lane.
pub(super) type V = [f64; LANES];

/// A value per lane from its index.
#[inline(always)]
pub(super) fn lanes(f: impl FnMut(usize) -> f64) -> V {
    std::array::from_fn(f)
}

/// e^x per lane for |x| <= 4 by its Taylor series at x / 4 (degree 17, remainder below
/// 1e-20), squared twice: plain arithmetic, the same bits in every lane and build.
#[inline(always)]
fn exp_lanes(x: &V) -> V {
    let y = lanes(|l| 0.25 * x[l]);
    let mut s = [EXP_COEFFS[EXP_COEFFS.len() - 1]; LANES];
    for &c in EXP_COEFFS.iter().rev().skip(1) {
        s = lanes(|l| s[l] * y[l] + c);
    }
    let s = lanes(|l| s[l] * s[l]);
    lanes(|l| s[l] * s[l])
}

/// 1 / k!, k = 0..=17.
const EXP_COEFFS: [f64; 18] = {
    let mut c = [1.0; 18];
    let mut k = 1;
    while k < 18 {
        c[k] = c[k - 1] / k as f64;
        k += 1;
    }
    c
};

/// The tables of both families, built once (about 0.1 ms).
fn families() -> &'static (Family, Family) {
    static F: OnceLock<(Family, Family)> = OnceLock::new();
    F.get_or_init(|| (Family::new(0.0), Family::new(0.5)))
}

/// Horner per lane.
#[inline(always)]
pub(super) fn poly(c: &[f64], a: &V) -> V {
    let mut s = [0.0; LANES];
    for &x in c.iter().rev() {
        s = lanes(|l| s[l] * a[l] + x);
    }
    s
}

/// The tail of one family at (a, epsilon^2) per lane: (Prod_{k > N+1} d_k)^2, u, v d_{N+1}.
#[inline(always)]
fn tail(f: &Family, a: &V, e2: &V) -> (V, V, V) {
    let ln = poly(&f.l, a);
    let two_l = lanes(|l| 2.0 * a[l] * ln[l]);
    let u1 = poly(&f.u, a);
    let w = poly(&f.w, a);
    let g = |k: usize| {
        let (x, y) = (f.inv_m2[k - 1], f.inv_m2[k]);
        lanes(|l| 0.25 * x * y / ((1.0 - a[l] * x) * (1.0 - a[l] * y)))
    };
    let (g2, g3) = (g(N + 2), g(N + 3));
    let u = lanes(|l| {
        let s = e2[l] * u1[l];
        let w4 = e2[l] * e2[l] * w[l];
        1.0 - s + (0.5 * s * s - w4) - s * (s * s / 6.0 - w4)
    });
    let dn1 = f.inv_m2[N + 1];
    let v = lanes(|l| -e2[l] * g2[l] * (1.0 - e2[l] * (u1[l] - g3[l])) * (1.0 - a[l] * dn1));
    (exp_lanes(&two_l), u, v)
}

/// (1 - h, 1 + h) per lane (see [`half_traces`]); every lane must be inside the box.
#[inline(always)]
fn traces_generic(a: &V, e: &V) -> (V, V) {
    let (p, q) = families();
    let (ip, iq) = (&p.inv_m2, &q.inv_m2);
    let e2 = lanes(|l| e[l] * e[l]);
    // The continuants [E, O, C, S] per lane, D_k = d_k D_{k-1} - b_k D_{k-2},
    // b_k = epsilon^2 / (4 m_{k-1}^2 m_k^2); rows 0 and 1 first.
    let dq0 = lanes(|l| 1.0 - a[l] * iq[0]);
    let (dp1, dq1) = (lanes(|l| 1.0 - a[l] * ip[1]), lanes(|l| 1.0 - a[l] * iq[1]));
    let bq1 = lanes(|l| 0.25 * e2[l] * (iq[0] * iq[1]));
    let c0 = lanes(|l| dq0[l] - 2.0 * e[l]);
    let s0 = lanes(|l| dq0[l] + 2.0 * e[l]);
    let mut d2: [V; 4] = [*a, [1.0; LANES], c0, s0];
    let mut d1: [V; 4] = [
        lanes(|l| dp1[l] * a[l] + 0.5 * e2[l]),
        dp1,
        lanes(|l| dq1[l] * c0[l] - bq1[l]),
        lanes(|l| dq1[l] * s0[l] - bq1[l]),
    ];
    for k in 2..=N + 1 {
        let (xp, xq) = (ip[k], iq[k]);
        let (bp0, bq0) = (0.25 * (ip[k - 1] * xp), 0.25 * (iq[k - 1] * xq));
        let dp = lanes(|l| 1.0 - a[l] * xp);
        let dq = lanes(|l| 1.0 - a[l] * xq);
        let bp = lanes(|l| e2[l] * bp0);
        let bq = lanes(|l| e2[l] * bq0);
        let next = [
            lanes(|l| dp[l] * d1[0][l] - bp[l] * d2[0][l]),
            lanes(|l| dp[l] * d1[1][l] - bp[l] * d2[1][l]),
            lanes(|l| dq[l] * d1[2][l] - bq[l] * d2[2][l]),
            lanes(|l| dq[l] * d1[3][l] - bq[l] * d2[3][l]),
        ];
        d2 = d1;
        d1 = next;
    }
    // d1 = D_{N+1}, d2 = D_N.
    let (tp, up, vp) = tail(p, a, &e2);
    let (tq, uq, vq) = tail(q, a, &e2);
    let inf = |i: usize, u: &V, v: &V| lanes(|l| u[l] * d1[i][l] + v[l] * d2[i][l]);
    let (de, d_o) = (inf(0, &up, &vp), inf(1, &up, &vp));
    let (dc, ds) = (inf(2, &uq, &vq), inf(3, &uq, &vq));
    let pi2 = std::f64::consts::PI * std::f64::consts::PI;
    (
        lanes(|l| 2.0 * pi2 * tp[l] * (de[l] * d_o[l])),
        lanes(|l| 2.0 * tq[l] * (dc[l] * ds[l])),
    )
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
fn traces_avx512(a: &V, e: &V) -> (V, V) {
    traces_generic(a, e)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn traces_avx2(a: &V, e: &V) -> (V, V) {
    traces_generic(a, e)
}

/// [`half_traces`] of `LANES` points at once (every lane inside the box: |a| <= [`A_MAX`],
/// |epsilon| <= [`EPSILON_MAX`]), with the widest SIMD the CPU has. Plain arithmetic without
/// fused multiply-adds: every build gives the same bits.
pub fn half_traces_lanes(a: &V, epsilon: &V) -> (V, V) {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx512f") {
            // SAFETY: the CPU has AVX-512F (checked just above), the only feature enabled.
            return unsafe { traces_avx512(a, epsilon) };
        }
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2 (checked just above), the only feature enabled.
            return unsafe { traces_avx2(a, epsilon) };
        }
    }
    traces_generic(a, epsilon)
}

/// Whether (a, epsilon) is inside the box where [`half_traces`] is exact to rounding.
pub fn in_box(a: f64, epsilon: f64) -> bool {
    a.abs() <= A_MAX && epsilon.abs() <= EPSILON_MAX
}

/// (1 - h, 1 + h) of phi'' + (a + epsilon cos tau) phi = 0, h = tr M / 2 (M over 2 pi), each
/// to about 1e-14 relative (up to the conditioning of the equation itself); None outside the
/// box |a| <= [`A_MAX`], |epsilon| <= [`EPSILON_MAX`] or for non-finite input. Bit for bit one
/// lane of [`half_traces_lanes`].
pub fn half_traces(a: f64, epsilon: f64) -> Option<(f64, f64)> {
    if !in_box(a, epsilon) {
        return None;
    }
    let (m, p) = half_traces_lanes(&[a; LANES], &[epsilon; LANES]);
    Some((m[0], p[0]))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unforced_limit_is_the_cosine() {
        // epsilon = 0: h = cos(2 pi sqrt a) (cosh for a < 0).
        for &a in &[
            -7.3, -1.0, -0.01, 0.0, 0.1, 0.25, 0.7, 1.0, 2.25, 3.9, 12.0, 19.9,
        ] {
            let (m, p) = half_traces(a, 0.0).unwrap();
            let h = if a >= 0.0 {
                (std::f64::consts::TAU * a.sqrt()).cos()
            } else {
                (std::f64::consts::TAU * (-a).sqrt()).cosh()
            };
            let scale = h.abs().max(1.0);
            assert!(
                (1.0 - m - h).abs() < 1e-14 * scale,
                "a = {a}: {} vs {h}",
                1.0 - m
            );
            assert!(
                (p - 1.0 - h).abs() < 1e-14 * scale,
                "a = {a}: {} vs {h}",
                p - 1.0
            );
        }
    }

    #[test]
    fn the_two_halves_add_up_to_two() {
        // (1 - h) + (1 + h) = 2: the periodic and antiperiodic determinants are independent.
        for i in 0..40 {
            let a = -3.0 + 0.37 * i as f64;
            for j in 0..7 {
                let e = 0.45 * j as f64;
                let (m, p) = half_traces(a, e).unwrap();
                let scale = m.abs().max(p.abs()).max(1.0);
                assert!(
                    (m + p - 2.0).abs() < 1e-13 * scale,
                    "a = {a}, e = {e}: {m} + {p}"
                );
            }
        }
    }
}
