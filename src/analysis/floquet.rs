//! Floquet analysis of the homogeneous Hill equation `eq:hom_lin` (with the `-xi` of ERRATA 4):
//! the monodromy matrix over one period 2 pi, its multipliers and the stability class.

pub use nalgebra::Complex;

use super::determinant::{self, LANES};
use super::hill::{HillEquation, HillError};
use super::hill_determinant::{self, Thetas};
use super::integrate::{self, Coefficients, ScaledMonodromy};

/// Stability class of the upright roll at one point.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Class {
    /// Both |lambda| < 1: asymptotically stable.
    Stable,
    /// Undamped, |lambda| = 1 and semisimple: bounded (Lyapunov stable).
    Bounded,
    /// A real multiplier > 1: grows with a T-periodic pattern.
    UnstableT,
    /// A real multiplier < -1: grows with a 2T-periodic pattern.
    UnstableTwoT,
    /// A complex pair outside the unit circle (only with negative mean damping).
    UnstableComplex,
    /// Sleigh mode only: no physical (A, Omega) maps to this (delta, epsilon).
    Unreachable,
    /// max |lambda| is beyond the f64 range (about 1.8e308; strong negative mean damping):
    /// unstable, but the multipliers cannot be printed as numbers (the exponents still can).
    Overflow,
    /// Charts only: the point needs more integration steps than a chart point's work budget
    /// ([`integrate::CHART_MAX_STEPS`] in all: see there for the mean damping it reaches, about
    /// 4800 without periodic damping and less with it, or where its passes do not agree to
    /// [`integrate::CHART_TOLERANCE`]): not classified (`floquet` at the point still is).
    Unresolved,
}

impl Class {
    /// The contract spelling used in CSV and JSON output.
    pub fn as_str(self) -> &'static str {
        match self {
            Class::Stable => "stable",
            Class::Bounded => "bounded",
            Class::UnstableT => "unstable-T",
            Class::UnstableTwoT => "unstable-2T",
            Class::UnstableComplex => "unstable-complex",
            Class::Unreachable => "unreachable",
            Class::Overflow => "overflow",
            Class::Unresolved => "unresolved",
        }
    }

    /// True for the three unstable classes and `Overflow`.
    pub fn is_unstable(self) -> bool {
        matches!(
            self,
            Class::UnstableT | Class::UnstableTwoT | Class::UnstableComplex | Class::Overflow
        )
    }
}

impl std::fmt::Display for Class {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// Everything Floquet theory says about one Hill equation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FloquetResult {
    /// Monodromy matrix M = Phi(2 pi); columns are the solutions from (1, 0) and (0, 1):
    /// `monodromy[row][col]`.
    pub monodromy: [[f64; 2]; 2],
    /// The two Floquet multipliers (eigenvalues of M), larger modulus first.
    pub multipliers: [Complex<f64>; 2],
    /// Floquet exponents mu = ln(lambda) / (2 pi) (principal branch), same order.
    pub exponents: [Complex<f64>; 2],
    /// max |lambda|.
    pub max_abs: f64,
    /// tr M.
    pub trace: f64,
    /// det M (Abel: exp(-2 pi xi0)).
    pub det: f64,
    /// Stability class.
    pub class: Class,
}

impl FloquetResult {
    /// det M from the monodromy's entries, M11 M22 - M12 M21 (scaled by the largest entry so
    /// it overflows only with det M itself): an independent check of [`FloquetResult::det`],
    /// which is set from Abel's identity det M = exp(-2 pi xi0) (`eq:hom_lin`). It loses digits
    /// once |M_ij|^2 >> |det M| (cancellation), which is why `det` does not use it.
    pub fn det_from_entries(&self) -> f64 {
        let [[a, b], [c, d]] = self.monodromy;
        let s = [a, b, c, d].iter().fold(0.0f64, |m, x| m.max(x.abs()));
        if s == 0.0 || !s.is_finite() {
            return a * d - b * c;
        }
        ((a / s) * (d / s) - (b / s) * (c / s)) * s * s
    }
}

/// | |lambda| - 1 | below which an equation with zero mean damping (det M = 1 by Abel's
/// identity) is classified `Bounded`: the integrator's accuracy, with margin.
pub const BOUNDED_TOLERANCE: f64 = 1e-9;

/// The Floquet analysis of `eq` (the forcing is ignored: stability is a property of the
/// homogeneous equation `eq:hom_lin`). Accurate to about 1e-10 relative in max |lambda| over
/// delta in [-0.5, 6.5], epsilon in [0, 2], |xi0|, |xi_cos|, |xi_sin| <= 1.
///
/// Overflow-safe: with very strong negative damping (|lambda| beyond 1.8e308) `max_abs`,
/// `trace`, `det` and the monodromy saturate at +-inf, while `exponents` stay exact and the
/// class is [`Class::Overflow`].
/// Coefficients must be finite (see [`HillEquation::validate`]); otherwise the result holds NaN.
pub fn floquet(eq: &HillEquation) -> FloquetResult {
    from_scaled_abel(
        &integrate::monodromy_scaled(&Coefficients::of(eq)),
        eq.xi0,
        zero_mean_damping(eq),
    )
}

/// Why [`try_floquet`] has no result.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FloquetError {
    /// A coefficient is NaN or infinite.
    #[error(transparent)]
    NotFinite(#[from] HillError),
    /// The integration broke down (coefficients far outside the range the integrator is built
    /// for, e.g. |delta| ~ 1e300).
    #[error(
        "the Hill equation is out of the integrable range (|delta| + |epsilon| + xi^2 = {scale:e}): the monodromy is not finite"
    )]
    OutOfRange {
        /// |delta| + |epsilon| + (|xi0| + |xi_cos| + |xi_sin|)^2.
        scale: f64,
    },
}

/// [`floquet`] that reports non-finite input and integration breakdown as typed errors instead
/// of NaN values.
pub fn try_floquet(eq: &HillEquation) -> Result<FloquetResult, FloquetError> {
    eq.validate()?;
    let r = floquet(eq);
    let bad = r.exponents.iter().any(|z| z.re.is_nan() || z.im.is_nan()) || r.max_abs.is_nan();
    if bad {
        let xi = eq.xi0.abs() + eq.xi_cos.abs() + eq.xi_sin.abs();
        return Err(FloquetError::OutOfRange {
            scale: eq.delta.abs() + eq.epsilon.abs() + xi * xi,
        });
    }
    Ok(r)
}

/// |xi0| below which the mean damping counts as zero (det M = 1 up to rounding), so that a pair
/// on the unit circle is `Bounded` rather than a coin toss between `Stable` and
/// `UnstableComplex` (a held xi_bar = 0 comes out of the inverse map as +-1e-17).
pub const ZERO_DAMPING: f64 = 1e-12;

fn zero_mean_damping(eq: &HillEquation) -> bool {
    eq.xi0.abs() < ZERO_DAMPING
}

/// Multiplies, keeping exact zeros (0 * inf would be NaN).
fn scale_complex(z: Complex<f64>, f: f64) -> Complex<f64> {
    let m = |x: f64| if x == 0.0 { 0.0 } else { x * f };
    Complex::new(m(z.re), m(z.im))
}

/// Multipliers, exponents and class of M = exp(log_scale) p. `zero_mean_damping`: the equation
/// has xi0 = 0 exactly, so det M = 1 and multipliers on the unit circle (within
/// [`BOUNDED_TOLERANCE`]) mean `Bounded`. det p is computed from the entries of p.
pub fn from_scaled(m: &ScaledMonodromy, zero_mean_damping: bool) -> FloquetResult {
    let p = m.p;
    let det_p = p[0] * p[3] - p[1] * p[2];
    from_parts(
        m,
        det_p,
        det_p.abs().ln() + 2.0 * m.log_scale,
        zero_mean_damping,
    )
}

/// [`from_scaled`] for a monodromy of the Hill equation with mean damping xi0, whose
/// determinant is known exactly (Abel, `eq:hom_lin`): det M = exp(-2 pi xi0). Computing it from
/// the entries instead cancels catastrophically once M grows (|M_ij|^2 >> det M).
pub fn from_scaled_abel(m: &ScaledMonodromy, xi0: f64, zero_mean_damping: bool) -> FloquetResult {
    let log_det = -std::f64::consts::TAU * xi0;
    from_parts(
        m,
        (log_det - 2.0 * m.log_scale).exp(),
        log_det,
        zero_mean_damping,
    )
}

/// det_p = det p (possibly underflowed), log_det = ln |det M| (exact where known).
fn from_parts(
    m: &ScaledMonodromy,
    det_p: f64,
    log_det: f64,
    zero_mean_damping: bool,
) -> FloquetResult {
    let p = m.p;
    let tr_p = p[0] + p[3];
    let (lp, max_p) = multipliers_of(&p, det_p);
    let f = m.log_scale.exp();
    let log_max = m.log_scale + max_p.ln();
    let tau = std::f64::consts::TAU;
    let mut exponents =
        lp.map(|l| Complex::new(m.log_scale + l.norm().ln(), l.im.atan2(l.re)) / tau);
    let mut multipliers = lp.map(|l| scale_complex(l, f));
    if lp[0].im == 0.0 && lp[0].re != 0.0 && log_det.is_finite() {
        // Real pair: |lambda_2| = |det M| / |lambda_1| in logarithms (lambda_2 = det_p / l1
        // underflows or loses all digits when lambda_1 is huge).
        let ln2 = log_det - log_max;
        let sign = (det_p.signum() * lp[0].re.signum()).signum();
        exponents[1] = Complex::new(
            ln2,
            if sign < 0.0 {
                std::f64::consts::PI
            } else {
                0.0
            },
        ) / tau;
        multipliers[1] = Complex::new(sign * ln2.exp(), 0.0);
    }
    let mm = m.matrix();
    FloquetResult {
        monodromy: [[mm[0], mm[1]], [mm[2], mm[3]]],
        multipliers,
        exponents,
        max_abs: log_max.exp(),
        trace: if tr_p == 0.0 { 0.0 } else { tr_p * f },
        det: if det_p == 0.0 && !log_det.is_finite() {
            0.0
        } else {
            log_det.exp() * det_p.signum()
        },
        class: classify_parts(&lp, log_max, zero_mean_damping),
    }
}

/// Multipliers, exponents and class of a monodromy matrix (scaled internally by its largest
/// entry, so det M cannot overflow).
pub fn from_monodromy(monodromy: [[f64; 2]; 2], zero_mean_damping: bool) -> FloquetResult {
    let [[a, b], [c, d]] = monodromy;
    let big = [a, b, c, d].iter().fold(0.0f64, |s, x| s.max(x.abs()));
    let s = if big > 0.0 && big.is_finite() {
        big
    } else {
        1.0
    };
    let mut r = from_scaled(
        &ScaledMonodromy {
            p: [a / s, b / s, c / s, d / s],
            log_scale: s.ln(),
        },
        zero_mean_damping,
    );
    r.monodromy = monodromy;
    r
}

/// The roots of lambda^2 - trace lambda + det = 0, larger modulus first, and max |lambda|.
/// Real roots use the cancellation-free pair lambda1 = tr/2 + sign(tr) sqrt(disc),
/// lambda2 = det / lambda1; a complex pair has modulus sqrt(det).
pub fn multipliers(trace: f64, det: f64) -> ([Complex<f64>; 2], f64) {
    let half = 0.5 * trace;
    roots(half, half * half - det, det)
}

/// [`multipliers`] of a 2x2 matrix p (row-major) with determinant det_p. The discriminant is
/// taken from the entries as ((p11 - p22)/2)^2 + p12 p21, which is free of the cancellation of
/// tr^2/4 - det near a double multiplier (M close to +-I at the tongue vertices), while det_p
/// (exact where Abel's identity gives it) fixes the modulus of a complex pair and the smaller
/// real multiplier.
fn multipliers_of(p: &[f64; 4], det_p: f64) -> ([Complex<f64>; 2], f64) {
    let half = 0.5 * (p[0] + p[3]);
    let skew = 0.5 * (p[0] - p[3]);
    roots(half, skew * skew + p[1] * p[2], det_p)
}

/// The roots half +- sqrt(disc) of lambda^2 - 2 half lambda + det = 0 (disc = half^2 - det,
/// however computed), larger modulus first, and max |lambda|: see [`multipliers`].
#[inline]
fn roots(half: f64, disc: f64, det: f64) -> ([Complex<f64>; 2], f64) {
    if disc >= 0.0 {
        let l1 = half + half.signum() * disc.sqrt();
        let l2 = if l1 != 0.0 { det / l1 } else { 0.0 };
        ([Complex::new(l1, 0.0), Complex::new(l2, 0.0)], l1.abs())
    } else {
        let im = (-disc).sqrt();
        (
            [Complex::new(half, im), Complex::new(half, -im)],
            det.max(0.0).sqrt(),
        )
    }
}

fn classify_parts(lambda: &[Complex<f64>; 2], log_max: f64, zero_mean_damping: bool) -> Class {
    if zero_mean_damping && (log_max.exp() - 1.0).abs() < BOUNDED_TOLERANCE {
        return Class::Bounded;
    }
    if log_max < 0.0 {
        return Class::Stable;
    }
    if log_max >= f64::MAX.ln() {
        return Class::Overflow;
    }
    if lambda[0].im != 0.0 {
        Class::UnstableComplex
    } else if lambda[0].re > 0.0 {
        Class::UnstableT
    } else {
        Class::UnstableTwoT
    }
}

/// The stability class from tr M and det M (see [`Class`]).
pub fn classify(trace: f64, det: f64, zero_mean_damping: bool) -> Class {
    let (lambda, max_abs) = multipliers(trace, det);
    classify_parts(&lambda, max_abs.ln(), zero_mean_damping)
}

/// max |lambda| and class only (the chart's hot path): the phase gamma is dropped when there is
/// no periodic damping, since it only shifts time. max |lambda| saturates at +inf beyond the f64
/// range, with class [`Class::Overflow`] (never NaN for finite coefficients).
///
/// Bounded work: at most [`integrate::CHART_MAX_STEPS`] steps in all (see
/// [`integrate::spectrum_within`]). Where max |lambda| >= sqrt(det M) = exp(-pi xi0) already
/// overflows, the class is `Overflow` without integrating; a point beyond the budget is
/// `(NaN, Unresolved)`.
pub fn stability(eq: &HillEquation) -> (f64, Class) {
    let s = chart_stability(eq);
    (s.max_abs, s.class)
}

/// The chart's verdict at one point: [`stability`] with the two multipliers.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChartStability {
    /// max |lambda| (+inf with `Overflow`, NaN with `Unresolved`).
    pub max_abs: f64,
    /// The class.
    pub class: Class,
    /// The two multipliers, larger modulus first (None with `Overflow` and `Unresolved`;
    /// entries may be +-inf when the larger one overflows f64).
    pub multipliers: Option<[Complex<f64>; 2]>,
}

/// [`stability`] with the multipliers (what the chart's amplitude layer needs to tell a
/// resonance, lambda^2 = 1, without a second, unbudgeted Floquet analysis). Without periodic
/// damping and within its box ([`determinant::in_box`] of delta - xi0^2/4 and epsilon) the
/// trace comes from Hill's determinant ([`determinant::half_traces`], no integration); with
/// periodic damping (or outside that box) within the box of [`Thetas::in_box`] from the general
/// Hill determinant ([`hill_determinant::half_traces`]); elsewhere from the integrated fast
/// path [`integrate::spectrum_within`].
pub fn chart_stability(eq: &HillEquation) -> ChartStability {
    let none = |max_abs: f64, class: Class| ChartStability {
        max_abs,
        class,
        multipliers: None,
    };
    if overflows(eq) {
        return none(f64::INFINITY, Class::Overflow);
    }
    if let Some((a, e)) = mathieu_form(eq) {
        let (m, p) = determinant::half_traces_lanes(&[a; LANES], &[e; LANES]);
        return verdict_from_traces(eq, m[0], p[0]);
    }
    if let Some((m, p)) = hill_form(eq).and_then(|th| hill_determinant::half_traces(&th)) {
        return verdict_from_traces(eq, m, p);
    }
    verdict(
        eq,
        integrate::spectrum_within(&Coefficients::of(eq), integrate::CHART_MAX_STEPS),
    )
}

/// Where Hill's determinant gives the chart's verdict: no periodic damping, so that
/// psi = exp(-xi0 tau / 2) phi turns `eq:hom_lin` into the Mathieu equation
/// phi'' + (a + epsilon cos(tau - gamma)) phi = 0, a = delta - xi0^2 / 4 (the phase only shifts
/// time), with (a, |epsilon|) inside the determinant's box. Coefficients below 1e-200 count as
/// zero, as in the integrated path.
fn mathieu_form(eq: &HillEquation) -> Option<(f64, f64)> {
    let flush = |x: f64| if x.abs() < 1e-200 { 0.0 } else { x };
    if flush(eq.xi_cos) != 0.0 || flush(eq.xi_sin) != 0.0 {
        return None;
    }
    let x0 = flush(eq.xi0);
    let a = flush(eq.delta) - 0.25 * x0 * x0;
    let e = flush(eq.epsilon).abs();
    determinant::in_box(a, e).then_some((a, e))
}

/// Where the general Hill determinant gives the chart's verdict: the equations
/// [`mathieu_form`] leaves (periodic damping, and constant damping beyond the Mathieu box), with psi = exp(-1/2 int xi) w turning `eq:hom_lin` into
/// w'' + q w = 0 ([`Thetas::of`]) inside the determinant's box ([`Thetas::in_box`]).
/// Coefficients below 1e-200 count as zero, as in [`mathieu_form`].
fn hill_form(eq: &HillEquation) -> Option<Thetas> {
    let flush = |x: f64| if x.abs() < 1e-200 { 0.0 } else { x };
    let c = Coefficients::of(eq);
    let th = Thetas::of(
        flush(c.delta),
        flush(c.ec),
        flush(c.es),
        flush(c.x0),
        flush(c.xc),
        flush(c.xs),
    );
    th.in_box().then_some(th)
}

/// The verdict from (1 - h, 1 + h) of the Mathieu equation of [`mathieu_form`] or the Hill
/// equation of [`hill_form`]: the multipliers of psi are exp(-pi xi0) times those of phi, the roots of lambda^2 - 2 h lambda + 1, whose
/// discriminant h^2 - 1 = -(1 - h)(1 + h) keeps its digits near the transition curves. Formed
/// as [`verdict`] forms it from a monodromy, with the matrix [[h, 1], [h^2 - 1, h]] (same trace,
/// discriminant and determinant) in place of M e^(pi xi0).
fn verdict_from_traces(eq: &HillEquation, one_minus: f64, one_plus: f64) -> ChartStability {
    let h = 0.5 * (one_plus - one_minus);
    let disc = -(one_minus * one_plus);
    if !(h.is_finite() && disc.is_finite()) {
        return verdict(eq, None);
    }
    if eq.xi0 == 0.0 {
        // Undamped (the hill preset's charts): M e^(pi xi0) = M and det M = 1, so the scale
        // factors of `verdict` are all 1 and its logarithms are not needed.
        let (lp, max_p) = roots(h, disc, 1.0);
        let class = if (max_p - 1.0).abs() < BOUNDED_TOLERANCE {
            Class::Bounded
        } else {
            classify_parts(&lp, max_p.ln(), false)
        };
        return ChartStability {
            max_abs: max_p,
            class,
            multipliers: Some(lp),
        };
    }
    verdict(
        eq,
        Some(ScaledMonodromy {
            p: [h, 1.0, disc, h],
            log_scale: -std::f64::consts::PI * eq.xi0,
        }),
    )
}

/// Where max |lambda| >= sqrt(det M) = exp(-pi xi0) overflows f64: `Overflow` without
/// integrating.
fn overflows(eq: &HillEquation) -> bool {
    -std::f64::consts::PI * eq.xi0 >= f64::MAX.ln()
}

/// [`chart_stability`] of every equation of `eqs` into `out` (same length), exactly as one by
/// one: Hill's determinants [`determinant::LANES`] points at a time where they apply, the
/// monodromies of [`super::lanes::spectrum_batch`] (several points at once) elsewhere.
pub fn chart_stability_batch(eqs: &[HillEquation], out: &mut [ChartStability]) {
    assert_eq!(eqs.len(), out.len(), "one output per equation");
    let mut todo = Vec::with_capacity(eqs.len());
    let mut mathieu = Vec::with_capacity(eqs.len());
    let mut general = Vec::with_capacity(eqs.len());
    for (i, (eq, o)) in eqs.iter().zip(out.iter_mut()).enumerate() {
        *o = ChartStability {
            max_abs: f64::INFINITY,
            class: Class::Overflow,
            multipliers: None,
        };
        if overflows(eq) {
            continue;
        }
        match mathieu_form(eq) {
            Some(ae) => mathieu.push((i, ae)),
            None => match hill_form(eq) {
                Some(th) => general.push((i, th)),
                None => todo.push(i),
            },
        }
    }
    // Hill's determinant, LANES points at a time (a short group repeats its last point).
    for group in mathieu.chunks(LANES) {
        let pick = |l: usize| group[l.min(group.len() - 1)].1;
        let a = std::array::from_fn(|l| pick(l).0);
        let e = std::array::from_fn(|l| pick(l).1);
        let (m, p) = determinant::half_traces_lanes(&a, &e);
        for (l, &(i, _)) in group.iter().enumerate() {
            out[i] = verdict_from_traces(&eqs[i], m[l], p[l]);
        }
    }
    // The general Hill determinant (periodic damping), the same way.
    for group in general.chunks(LANES) {
        let th = std::array::from_fn(|l| group[l.min(group.len() - 1)].1);
        let (m, p) = hill_determinant::half_traces_lanes(&th);
        for (l, &(i, _)) in group.iter().enumerate() {
            out[i] = verdict_from_traces(&eqs[i], m[l], p[l]);
        }
    }
    if todo.is_empty() {
        return;
    }
    let cs: Vec<Coefficients> = todo.iter().map(|&i| Coefficients::of(&eqs[i])).collect();
    let mut ms = vec![None; cs.len()];
    super::lanes::spectrum_batch(&cs, &mut ms);
    for (&i, m) in todo.iter().zip(ms) {
        out[i] = verdict(&eqs[i], m);
    }
}

/// The chart's verdict from the fast-path monodromy (None: unresolved).
fn verdict(eq: &HillEquation, m: Option<ScaledMonodromy>) -> ChartStability {
    let Some(m) = m else {
        return ChartStability {
            max_abs: f64::NAN,
            class: Class::Unresolved,
            multipliers: None,
        };
    };
    let p = m.p;
    // det p from Abel (det M = exp(-2 pi xi0)), not from the entries (see `from_scaled_abel`).
    let det_p = (-std::f64::consts::TAU * eq.xi0 - 2.0 * m.log_scale).exp();
    let (lp, max_p) = multipliers_of(&p, det_p);
    let log_max = m.log_scale + max_p.ln();
    let f = m.log_scale.exp();
    ChartStability {
        max_abs: log_max.exp(),
        class: classify_parts(&lp, log_max, zero_mean_damping(eq)),
        multipliers: Some(lp.map(|l| scale_complex(l, f))),
    }
}
