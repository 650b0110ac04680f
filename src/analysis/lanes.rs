//! The chart's kernel for many points at once: the Magnus passes of [`super::integrate`] run on
//! `LANES` grid points side by side (struct of arrays), so that the compiler issues one SIMD
//! instruction for the same operation of every lane.
//!
//! Every lane performs exactly the floating-point operations of the one-point kernels
//! (`propagate_mathieu_log`, `propagate_log`) in the same order, with the same step counts and
//! tables: [`spectrum_batch`] gives bit for bit what [`integrate::spectrum_within`] gives point
//! by point (tests/analysis_lanes.rs checks this), so the chart's accuracy is that of the
//! one-point path. Vector instructions round like scalar ones and no multiply-add is fused, so
//! the AVX2 build of the kernel (chosen at run time where the CPU has it) gives the same bits as
//! the portable one.

use super::integrate::{
    self, A_PRIORI_MAX, BASE_DENSITY, CHART_MAX_STEPS, Coefficients, IDENTITY, Mat2, R3, R12, R15,
    R30, R60, R240, ScaledMonodromy, TauTable, ch_sh, refined_steps, renormalise, shared_table,
    steps_for, table_steps, unfold_half_scaled, unshear,
};
use std::f64::consts::PI;

/// Points integrated side by side.
pub const LANES: usize = 4;

type V = [f64; LANES];

#[inline(always)]
fn lanes(f: impl FnMut(usize) -> f64) -> V {
    std::array::from_fn(f)
}

/// The series of [`ch_sh`] of degree `deg` (6 or 10) per lane, in its order of operations.
#[inline(always)]
fn horner_lanes(q: &V, deg: usize) -> (V, V) {
    use super::integrate::{CH_COEFFS as C, SH_COEFFS as S};
    let mut c = [C[deg]; LANES];
    let mut s = [S[deg]; LANES];
    for k in (0..deg).rev() {
        c = lanes(|l| c[l] * q[l] + C[k]);
        s = lanes(|l| s[l] * q[l] + S[k]);
    }
    (c, s)
}

/// (cosh sqrt q, sinh sqrt q / sqrt q) per lane where |q| <= 1, exactly as [`ch_sh`] gives
/// them (its degree-6 series up to |q| = 1/16, its degree-10 series beyond: both are evaluated
/// and one is chosen per lane, without branches). Lanes with |q| > 1 (or NaN) set `beyond`;
/// the caller redoes them with [`ch_sh`].
#[inline(always)]
fn ch_sh_lanes(q: &V, beyond: &mut V) -> (V, V) {
    let (c6, s6) = horner_lanes(q, 6);
    let (c10, s10) = horner_lanes(q, 10);
    let a = lanes(|l| q[l].abs());
    *beyond = lanes(|l| if a[l] <= 1.0 { beyond[l] } else { 1.0 });
    (
        lanes(|l| if a[l] <= 0.0625 { c6[l] } else { c10[l] }),
        lanes(|l| if a[l] <= 0.0625 { s6[l] } else { s10[l] }),
    )
}

/// Steps whose exponentials are formed before they are applied: the one-point kernels'
/// renormalisation period.
const BLOCK: usize = 16;

/// exp(N) = ch(q) I + sh(q) N of `integrate::step` per lane, N = [[n11, n12], [n21, -n11]],
/// as its four entries (row-major); `beyond` as in [`ch_sh_lanes`].
#[inline(always)]
fn exp_lanes(n: &[V; 3], beyond: &mut V) -> [V; 4] {
    let [n11, n12, n21] = n;
    let q = lanes(|l| n11[l] * n11[l] + n12[l] * n21[l]);
    let (chq, shq) = ch_sh_lanes(&q, beyond);
    [
        lanes(|l| chq[l] + shq[l] * n11[l]),
        lanes(|l| shq[l] * n12[l]),
        lanes(|l| shq[l] * n21[l]),
        lanes(|l| chq[l] - shq[l] * n11[l]),
    ]
}

/// [`exp_lanes`] where every lane has |q| <= 1/16: [`ch_sh`]'s degree-6 series.
#[inline(always)]
fn exp_small(n: &[V; 3]) -> [V; 4] {
    let [n11, n12, n21] = n;
    let q = lanes(|l| n11[l] * n11[l] + n12[l] * n21[l]);
    let (chq, shq) = horner_lanes(&q, 6);
    [
        lanes(|l| chq[l] + shq[l] * n11[l]),
        lanes(|l| shq[l] * n12[l]),
        lanes(|l| shq[l] * n21[l]),
        lanes(|l| chq[l] - shq[l] * n11[l]),
    ]
}

/// exp(N) of one lane with [`ch_sh`] itself (the lanes beyond the series).
fn exp_one(n11: f64, n12: f64, n21: f64) -> ([f64; 4], bool) {
    let q = n11 * n11 + n12 * n21;
    let (chq, shq) = ch_sh(q);
    (
        [chq + shq * n11, shq * n12, shq * n21, chq - shq * n11],
        q.abs() <= 1.0,
    )
}

/// Left-multiply m (entries by lane) by e = exp(N): the product of `integrate::step`.
#[inline(always)]
fn apply(m: &[V; 4], e: &[V; 4]) -> [V; 4] {
    [
        lanes(|l| e[0][l] * m[0][l] + e[1][l] * m[2][l]),
        lanes(|l| e[0][l] * m[1][l] + e[1][l] * m[3][l]),
        lanes(|l| e[2][l] * m[0][l] + e[3][l] * m[2][l]),
        lanes(|l| e[2][l] * m[1][l] + e[3][l] * m[3][l]),
    ]
}

/// Renormalise every lane as [`renormalise`] does.
#[inline(always)]
fn renormalise_lanes(m: &mut [V; 4], log: &mut V) {
    for l in 0..LANES {
        let mut one: Mat2 = [m[0][l], m[1][l], m[2][l], m[3][l]];
        renormalise(&mut one, &mut log[l]);
        for (i, x) in one.iter().enumerate() {
            m[i][l] = *x;
        }
    }
}

/// The traceless matrices N_k of the Magnus steps, (n11, n12, n21) per lane.
trait StepMatrices {
    fn at(&self, k: usize) -> [V; 3];
}

/// The propagators e^log m over `steps` steps whose traceless matrices N_k `n` gives
/// ((n11, n12, n21) per lane): the exponentials of a block of steps first (they do not depend
/// on the product, so they vectorise), then their product, renormalised after every
/// [`BLOCK`] steps like the one-point kernels.
#[inline(always)]
fn product(steps: usize, n: &impl StepMatrices) -> [(Mat2, f64); LANES] {
    let mut log = [0.0; LANES];
    let mut m: [V; 4] = std::array::from_fn(|i| [IDENTITY[i]; LANES]);
    let mut e = [[[0.0; LANES]; 4]; BLOCK];
    let mut ns = [[[0.0; LANES]; 3]; BLOCK];
    let mut k0 = 0;
    while k0 < steps {
        let len = BLOCK.min(steps - k0);
        let mut beyond = [0.0; LANES];
        // All lanes of the whole block within the degree-6 series (the refinement passes,
        // h sqrt(w + 1) <= 1/4): that series alone; otherwise both, chosen per lane.
        let mut small = [1.0; LANES];
        for (b, nb) in ns.iter_mut().enumerate().take(len) {
            *nb = n.at(k0 + b);
            let [n11, n12, n21] = &*nb;
            let q = lanes(|l| n11[l] * n11[l] + n12[l] * n21[l]);
            small = lanes(|l| if q[l].abs() <= 0.0625 { small[l] } else { 0.0 });
        }
        let pairs = e.iter_mut().zip(&ns).take(len);
        if small.iter().all(|&x| x != 0.0) {
            for (eb, nb) in pairs {
                *eb = exp_small(nb);
            }
        } else {
            for (eb, nb) in pairs {
                *eb = exp_lanes(nb, &mut beyond);
            }
        }
        if beyond.iter().any(|&x| x != 0.0) {
            for (eb, nb) in e.iter_mut().zip(&ns).take(len) {
                for l in 0..LANES {
                    let (one, series) = exp_one(nb[0][l], nb[1][l], nb[2][l]);
                    if !series {
                        for (i, x) in one.iter().enumerate() {
                            eb[i][l] = *x;
                        }
                    }
                }
            }
        }
        for eb in e.iter().take(len) {
            m = apply(&m, eb);
        }
        if len == BLOCK {
            renormalise_lanes(&mut m, &mut log);
        }
        k0 += len;
    }
    std::array::from_fn(|l| ([m[0][l], m[1][l], m[2][l], m[3][l]], log[l]))
}

/// The steps of `integrate::propagate_mathieu_log` for `LANES` equations (delta, ec).
struct MathieuSteps<'a> {
    table: &'a TauTable,
    hd: V,
    ec: V,
}

impl StepMatrices for MathieuSteps<'_> {
    #[inline(always)]
    fn at(&self, k: usize) -> [V; 3] {
        let (ec, hd, h) = (&self.ec, &self.hd, self.table.h);
        let (hc, d1c, d2c) = (self.table.hc[k], self.table.d1c[k], self.table.d2c[k]);
        let p = lanes(|l| -(hd[l] + ec[l] * hc));
        let u = lanes(|l| -ec[l] * d1c);
        let w = lanes(|l| -ec[l] * d2c);
        let hu = lanes(|l| h * u[l]);
        let l21 = lanes(|l| -20.0 * p[l] - w[l]);
        let r21 = lanes(|l| u[l] - p[l] * hu[l] * R30);
        let c11 = lanes(|l| -20.0 * h * r21[l] - (h * hu[l] * R30) * l21[l]);
        let c12 = lanes(|l| h * hu[l] * hu[l] * R15 - 4.0 * h * h * w[l] * R3);
        let c21 = lanes(|l| l21[l] * (-h * w[l] * R15) - r21[l] * (2.0 * hu[l]));
        [
            lanes(|l| c11[l] * R240),
            lanes(|l| h + c12[l] * R240),
            lanes(|l| p[l] + w[l] * R12 + c21[l] * R240),
        ]
    }
}

/// `integrate::propagate_mathieu_log` for `LANES` equations (delta, ec) at once.
#[inline(always)]
fn mathieu_generic(delta: &V, ec: &V, table: &TauTable) -> [(Mat2, f64); LANES] {
    let h = table.h;
    let steps = MathieuSteps {
        table,
        hd: lanes(|l| h * delta[l]),
        ec: *ec,
    };
    product(table.steps, &steps)
}

/// `integrate::commutator` per lane.
#[inline(always)]
fn commutator_lanes(l: &[V; 4], r: &[V; 4]) -> [V; 4] {
    let d_l = lanes(|i| l[0][i] - l[3][i]);
    let d_r = lanes(|i| r[0][i] - r[3][i]);
    let c11 = lanes(|i| l[1][i] * r[2][i] - r[1][i] * l[2][i]);
    [
        c11,
        lanes(|i| r[1][i] * d_l[i] - l[1][i] * d_r[i]),
        lanes(|i| l[2][i] * d_r[i] - r[2][i] * d_l[i]),
        lanes(|i| -c11[i]),
    ]
}

/// The steps of `integrate::propagate_log` for `LANES` coefficient sets.
struct GeneralSteps<'a> {
    table: &'a TauTable,
    delta: V,
    ec: V,
    es: V,
    x0: V,
    xc: V,
    xs: V,
}

impl StepMatrices for GeneralSteps<'_> {
    #[inline(always)]
    fn at(&self, k: usize) -> [V; 3] {
        let h = self.table.h;
        let (hc, hs) = (self.table.hc[k], self.table.hs[k]);
        let (d1c, d1s, d2c, d2s) = (
            self.table.d1c[k],
            self.table.d1s[k],
            self.table.d2c[k],
            self.table.d2s[k],
        );
        let p = lanes(|l| -(h * self.delta[l] + self.ec[l] * hc + self.es[l] * hs));
        let r = lanes(|l| -(h * self.x0[l] + self.xc[l] * hc + self.xs[l] * hs));
        let u = lanes(|l| -(self.ec[l] * d1c + self.es[l] * d1s));
        let v = lanes(|l| -(self.xc[l] * d1c + self.xs[l] * d1s));
        let w = lanes(|l| -(self.ec[l] * d2c + self.es[l] * d2s));
        let z = lanes(|l| -(self.xc[l] * d2c + self.xs[l] * d2s));
        let a1 = [[0.0; LANES], [h; LANES], p, r];
        let c1 = [
            lanes(|l| h * u[l]),
            lanes(|l| h * v[l]),
            lanes(|l| r[l] * u[l] - p[l] * v[l]),
            lanes(|l| -h * u[l]),
        ];
        let g = [
            c1[0],
            c1[1],
            lanes(|l| 2.0 * w[l] + c1[2][l]),
            lanes(|l| 2.0 * z[l] + c1[3][l]),
        ];
        let cg = commutator_lanes(&a1, &g);
        let c2: [V; 4] = std::array::from_fn(|i| lanes(|l| -cg[i][l] * R60));
        let left = [
            c1[0],
            lanes(|l| -20.0 * h + c1[1][l]),
            lanes(|l| -20.0 * p[l] - w[l] + c1[2][l]),
            lanes(|l| -20.0 * r[l] - z[l] + c1[3][l]),
        ];
        let right = [
            c2[0],
            c2[1],
            lanes(|l| u[l] + c2[2][l]),
            lanes(|l| v[l] + c2[3][l]),
        ];
        let lr = commutator_lanes(&left, &right);
        let o0 = lanes(|l| lr[0][l] * R240);
        let o1 = lanes(|l| h + lr[1][l] * R240);
        let o2 = lanes(|l| p[l] + w[l] * R12 + lr[2][l] * R240);
        let o3 = lanes(|l| r[l] + z[l] * R12 + lr[3][l] * R240);
        let t = lanes(|l| 0.5 * (o0[l] + o3[l]));
        [lanes(|l| o0[l] - t[l]), o1, o2]
    }
}

/// `integrate::propagate_log` for `LANES` coefficient sets at once.
#[inline(always)]
fn general_generic(c: &[Coefficients; LANES], table: &TauTable) -> [(Mat2, f64); LANES] {
    let steps = GeneralSteps {
        table,
        delta: lanes(|l| c[l].delta),
        ec: lanes(|l| c[l].ec),
        es: lanes(|l| c[l].es),
        x0: lanes(|l| c[l].x0),
        xc: lanes(|l| c[l].xc),
        xs: lanes(|l| c[l].xs),
    };
    product(table.steps, &steps)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn mathieu_avx2(delta: &V, ec: &V, table: &TauTable) -> [(Mat2, f64); LANES] {
    mathieu_generic(delta, ec, table)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn general_avx2(c: &[Coefficients; LANES], table: &TauTable) -> [(Mat2, f64); LANES] {
    general_generic(c, table)
}

#[cfg(target_arch = "x86_64")]
use crate::numerics::has_avx2;

/// The half-period propagators e^log p of `LANES` Mathieu equations
/// psi'' + (delta + ec cos tau) psi = 0 over the table.
fn mathieu_lanes(delta: &V, ec: &V, table: &TauTable) -> [(Mat2, f64); LANES] {
    #[cfg(target_arch = "x86_64")]
    if has_avx2() {
        // SAFETY: the CPU has AVX2 (checked just above), the only feature the function enables.
        return unsafe { mathieu_avx2(delta, ec, table) };
    }
    mathieu_generic(delta, ec, table)
}

/// The full-period propagators e^log p of `LANES` general coefficient sets over the table.
fn general_lanes(c: &[Coefficients; LANES], table: &TauTable) -> [(Mat2, f64); LANES] {
    #[cfg(target_arch = "x86_64")]
    if has_avx2() {
        // SAFETY: the CPU has AVX2 (checked just above), the only feature the function enables.
        return unsafe { general_avx2(c, table) };
    }
    general_generic(c, table)
}

/// One point's integration job within a batch.
#[derive(Clone, Copy)]
struct Job {
    /// Index of the point in the batch.
    point: usize,
    /// Steps of the table (a ladder entry).
    steps: usize,
}

/// Run one pass of every job (grouped by step count, `LANES` at a time) and hand each result
/// (the pass's monodromy as `integrate::monodromy_density` forms it: M_phi after the unfolding
/// on the half period, p on the full period, with its log scale) to `done(point, m, log)`.
fn run_pass(
    jobs: &mut [Job],
    coefficients: &[Coefficients],
    half: bool,
    mut done: impl FnMut(usize, Mat2, f64),
) {
    jobs.sort_unstable_by_key(|j| (j.steps, j.point));
    let mut rest = &jobs[..];
    while let Some(first) = rest.first() {
        let same = rest.iter().take_while(|j| j.steps == first.steps).count();
        let (group, tail) = rest.split_at(same);
        rest = tail;
        let table = shared_table(first.steps, half).expect("chart passes stay on the ladder");
        for chunk in group.chunks(LANES) {
            // A short chunk repeats its last point in the spare lanes.
            let pick = |l: usize| coefficients[chunk[l.min(chunk.len() - 1)].point];
            let out = if half {
                let delta = lanes(|l| {
                    let c = pick(l);
                    c.delta - 0.25 * c.x0 * c.x0
                });
                let ec = lanes(|l| pick(l).ec);
                mathieu_lanes(&delta, &ec, table)
            } else {
                general_lanes(&std::array::from_fn(pick), table)
            };
            for (job, &(p, log)) in chunk.iter().zip(&out) {
                if half {
                    let (q, l) = unfold_half_scaled(&p, log);
                    done(job.point, q, l);
                } else {
                    done(job.point, p, log);
                }
            }
        }
    }
}

/// [`integrate::spectrum_within`]`(c, CHART_MAX_STEPS)` for every point of `cs`, bit for bit,
/// into `out` (same length): points within the a-priori step count run `LANES` at a time, the
/// others (strong damping, large coefficients) one by one.
pub fn spectrum_batch(cs: &[Coefficients], out: &mut [Option<ScaledMonodromy>]) {
    assert_eq!(cs.len(), out.len(), "one output per point");
    let n = cs.len();
    let mut setup = Vec::with_capacity(n);
    // Per point: the requested first-pass steps, its result (M or M_phi, log) and, for the
    // refinement, the requested steps again.
    let mut first: Vec<(usize, Mat2, f64)> = vec![(0, IDENTITY, 0.0); n];
    let mut jobs: [Vec<Job>; 2] = [Vec::with_capacity(n), Vec::with_capacity(n)];
    for (i, c) in cs.iter().enumerate() {
        let s = integrate::spectrum_setup(c);
        let (_, half, w, length) = s;
        let steps = steps_for(w, length, BASE_DENSITY);
        if steps <= A_PRIORI_MAX {
            first[i].0 = steps;
            jobs[half as usize].push(Job {
                point: i,
                steps: table_steps(steps),
            });
        } else {
            out[i] = integrate::spectrum_doubling(&s.0, half, w, length, CHART_MAX_STEPS);
        }
        setup.push(s);
    }
    let coefficients: Vec<Coefficients> = setup.iter().map(|s| s.0).collect();
    for half in [false, true] {
        let mut js = std::mem::take(&mut jobs[half as usize]);
        run_pass(&mut js, &coefficients, half, |i, m, log| {
            first[i].1 = m;
            first[i].2 = log;
        });
        // The refinement (`integrate::monodromy_density` with a total budget).
        let mut refine = Vec::new();
        for job in &js {
            let i = job.point;
            let (_, _, w, length) = setup[i];
            let steps = first[i].0;
            let cap = CHART_MAX_STEPS - steps;
            if let Some(r) = refined_steps(&first[i].1, w, length, steps)
                && cap > steps
            {
                refine.push(Job {
                    point: i,
                    steps: table_steps(r.min(cap)),
                });
            }
        }
        run_pass(&mut refine, &coefficients, half, |i, m, log| {
            first[i].1 = m;
            first[i].2 = log;
        });
        for job in &js {
            let i = job.point;
            let (c, _, _, _) = setup[i];
            let (_, m, log) = first[i];
            let log_scale = -PI * c.x0;
            out[i] = Some(if half {
                ScaledMonodromy {
                    p: unshear(&m, c.x0),
                    log_scale: log_scale + log,
                }
            } else {
                ScaledMonodromy {
                    p: m,
                    log_scale: log_scale + log,
                }
            });
        }
    }
}
