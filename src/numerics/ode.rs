//! ODE integrators for y' = f(t, y), y in R^N (const generic):
//! adaptive Dormand-Prince 5(4) with Hairer's continuous extension (dense output of order 4)
//! sampled at requested times, and fixed-step classical RK4.

use std::sync::atomic::{AtomicBool, Ordering};

/// Why an integration failed.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum OdeError {
    /// Bad arguments (interval, tolerances, sample times).
    #[error("invalid integration input: {0}")]
    Input(&'static str),
    /// The state or the right-hand side became NaN or infinite.
    #[error("solution not finite at t = {t}")]
    NotFinite {
        /// Time reached.
        t: f64,
    },
    /// The step size fell below 1e-14 |t| (a singularity or extreme stiffness).
    #[error("step size underflow at t = {t}")]
    StepTooSmall {
        /// Time reached.
        t: f64,
    },
    /// More than `max_steps` accepted + rejected steps.
    #[error("more than {max_steps} steps (stopped at t = {t})")]
    TooManySteps {
        /// The limit.
        max_steps: usize,
        /// Time reached.
        t: f64,
    },
    /// Stopped by its caller's cancel flag ([`dopri5_cancellable`]).
    #[error("cancelled at t = {t}")]
    Cancelled {
        /// Time reached.
        t: f64,
    },
}

/// [`dopri5_cancellable`] reads its flag once per this many steps (each six evaluations of
/// the right-hand side: microseconds for the models here).
pub const CANCEL_CHECK_STEPS: usize = 64;

/// Options of [`dopri5`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dopri5Options {
    /// Relative tolerance per component.
    pub rtol: f64,
    /// Absolute tolerance per component.
    pub atol: f64,
    /// Initial step (0: chosen automatically).
    pub h0: f64,
    /// Largest step (infinite: no limit).
    pub h_max: f64,
    /// Bound on the number of steps (accepted + rejected).
    pub max_steps: usize,
}

impl Default for Dopri5Options {
    fn default() -> Self {
        Self {
            rtol: 1e-9,
            atol: 1e-12,
            h0: 0.0,
            h_max: f64::INFINITY,
            max_steps: 1_000_000,
        }
    }
}

// Dormand & Prince (1980) coefficients; dense output from Hairer, Norsett & Wanner (DOPRI5).
const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const A71: f64 = 35.0 / 384.0;
const A73: f64 = 500.0 / 1113.0;
const A74: f64 = 125.0 / 192.0;
const A75: f64 = -2187.0 / 6784.0;
const A76: f64 = 11.0 / 84.0;
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;
const D1: f64 = -12715105075.0 / 11282082432.0;
const D3: f64 = 87487479700.0 / 32700410799.0;
const D4: f64 = -10690763975.0 / 1880347072.0;
const D5: f64 = 701980252875.0 / 199316789632.0;
const D6: f64 = -1453857185.0 / 822651844.0;
const D7: f64 = 69997945.0 / 29380423.0;

#[inline]
fn comb<const N: usize>(y: &[f64; N], h: f64, terms: &[(f64, &[f64; N])]) -> [f64; N] {
    let mut out = *y;
    for (i, o) in out.iter_mut().enumerate() {
        let mut s = 0.0;
        for (c, k) in terms {
            s += c * k[i];
        }
        *o += h * s;
    }
    out
}

fn finite<const N: usize>(y: &[f64; N]) -> bool {
    y.iter().all(|v| v.is_finite())
}

/// Integrate y' = f(t, y) from (t0, y0) to t_end > t0 with adaptive Dormand-Prince 5(4),
/// returning the solution at each of `sample_times` (ascending, inside [t0, t_end]) from the
/// 4th-order dense output (exact node values where a sample falls on a step end).
pub fn dopri5<const N: usize, F: FnMut(f64, &[f64; N]) -> [f64; N]>(
    f: F,
    t0: f64,
    y0: [f64; N],
    t_end: f64,
    opts: &Dopri5Options,
    sample_times: &[f64],
) -> Result<Vec<[f64; N]>, OdeError> {
    dopri5_cancellable(
        f,
        t0,
        y0,
        t_end,
        opts,
        sample_times,
        &AtomicBool::new(false),
    )
}

/// [`dopri5`] that stops with [`OdeError::Cancelled`] once `cancel` is set (read every
/// [`CANCEL_CHECK_STEPS`] steps).
pub fn dopri5_cancellable<const N: usize, F: FnMut(f64, &[f64; N]) -> [f64; N]>(
    mut f: F,
    t0: f64,
    y0: [f64; N],
    t_end: f64,
    opts: &Dopri5Options,
    sample_times: &[f64],
    cancel: &AtomicBool,
) -> Result<Vec<[f64; N]>, OdeError> {
    if !(t0.is_finite() && t_end.is_finite() && t_end > t0) {
        return Err(OdeError::Input("need finite t0 < t_end"));
    }
    if !(opts.rtol > 0.0 && opts.atol >= 0.0 && opts.rtol.is_finite() && opts.atol.is_finite()) {
        return Err(OdeError::Input("need rtol > 0 and atol >= 0"));
    }
    if !finite(&y0) {
        return Err(OdeError::NotFinite { t: t0 });
    }
    if sample_times
        .windows(2)
        .any(|w| w[1] < w[0] || w[1].is_nan() || !w[0].is_finite())
        || sample_times.iter().any(|&s| !(s >= t0 && s <= t_end))
    {
        return Err(OdeError::Input(
            "sample times must be ascending and inside [t0, t_end]",
        ));
    }
    let mut out = Vec::with_capacity(sample_times.len());
    let mut next = 0;
    while next < sample_times.len() && sample_times[next] == t0 {
        out.push(y0);
        next += 1;
    }
    let span = t_end - t0;
    let h_max = opts.h_max.min(span);
    let sk =
        |y: &[f64; N], z: &[f64; N], i: usize| opts.atol + opts.rtol * y[i].abs().max(z[i].abs());
    let mut t = t0;
    let mut y = y0;
    let mut k1 = f(t, &y);
    if !finite(&k1) {
        return Err(OdeError::NotFinite { t });
    }
    // Initial step (Hairer's heuristic, simplified).
    let mut h = if opts.h0 > 0.0 {
        opts.h0.min(h_max)
    } else {
        let (mut d0, mut d1) = (0.0f64, 0.0f64);
        for i in 0..N {
            let s = sk(&y, &y, i);
            d0 += (y[i] / s).powi(2);
            d1 += (k1[i] / s).powi(2);
        }
        let (d0, d1) = ((d0 / N as f64).sqrt(), (d1 / N as f64).sqrt());
        let h = if d0 < 1e-5 || d1 < 1e-5 {
            1e-6
        } else {
            0.01 * d0 / d1
        };
        h.min(h_max).min(span)
    };
    let mut steps = 0usize;
    let mut fac_old = 1e-4f64;
    while t < t_end {
        steps += 1;
        if steps.is_multiple_of(CANCEL_CHECK_STEPS) && cancel.load(Ordering::Relaxed) {
            return Err(OdeError::Cancelled { t });
        }
        if steps > opts.max_steps {
            return Err(OdeError::TooManySteps {
                max_steps: opts.max_steps,
                t,
            });
        }
        if h < 1e-14 * t.abs().max(span) {
            return Err(OdeError::StepTooSmall { t });
        }
        let last = t + h >= t_end;
        if last {
            h = t_end - t;
        }
        let y2 = comb(&y, h, &[(A21, &k1)]);
        let k2 = f(t + C2 * h, &y2);
        let y3 = comb(&y, h, &[(A31, &k1), (A32, &k2)]);
        let k3 = f(t + C3 * h, &y3);
        let y4 = comb(&y, h, &[(A41, &k1), (A42, &k2), (A43, &k3)]);
        let k4 = f(t + C4 * h, &y4);
        let y5 = comb(&y, h, &[(A51, &k1), (A52, &k2), (A53, &k3), (A54, &k4)]);
        let k5 = f(t + C5 * h, &y5);
        let y6 = comb(
            &y,
            h,
            &[(A61, &k1), (A62, &k2), (A63, &k3), (A64, &k4), (A65, &k5)],
        );
        let k6 = f(t + h, &y6);
        let y_new = comb(
            &y,
            h,
            &[(A71, &k1), (A73, &k3), (A74, &k4), (A75, &k5), (A76, &k6)],
        );
        let k7 = f(t + h, &y_new);
        let mut err = 0.0;
        for i in 0..N {
            let e =
                h * (E1 * k1[i] + E3 * k3[i] + E4 * k4[i] + E5 * k5[i] + E6 * k6[i] + E7 * k7[i]);
            err += (e / sk(&y, &y_new, i)).powi(2);
        }
        let err = (err / N as f64).sqrt();
        if !err.is_finite() || !finite(&k7) {
            // Retry with a much smaller step; give up once the step underflows.
            h *= 0.1;
            continue;
        }
        if err <= 1.0 {
            // Lund-stabilised step control (beta = 0.04), as in DOPRI5.
            let fac =
                (0.9 * fac_old.powf(0.04) / err.max(1e-10).powf(0.2 - 0.04 * 0.75)).clamp(0.2, 5.0);
            fac_old = err.max(1e-4);
            let t_new = if last { t_end } else { t + h };
            // Dense output on [t, t_new].
            if next < sample_times.len() && sample_times[next] <= t_new {
                let mut r5 = [0.0; N];
                for i in 0..N {
                    r5[i] = h
                        * (D1 * k1[i]
                            + D3 * k3[i]
                            + D4 * k4[i]
                            + D5 * k5[i]
                            + D6 * k6[i]
                            + D7 * k7[i]);
                }
                while next < sample_times.len() && sample_times[next] <= t_new {
                    let s = sample_times[next];
                    if s == t_new {
                        out.push(y_new);
                    } else {
                        let th = (s - t) / h;
                        let th1 = 1.0 - th;
                        let mut v = [0.0; N];
                        for i in 0..N {
                            let dy = y_new[i] - y[i];
                            let bspl = h * k1[i] - dy;
                            let r4 = dy - h * k7[i] - bspl;
                            v[i] = y[i] + th * (dy + th1 * (bspl + th * (r4 + th1 * r5[i])));
                        }
                        out.push(v);
                    }
                    next += 1;
                }
            }
            t = t_new;
            y = y_new;
            k1 = k7;
            h = (h * fac).min(h_max);
        } else {
            h *= (0.9 / err.powf(0.2)).max(0.2);
        }
    }
    while next < sample_times.len() {
        out.push(y);
        next += 1;
    }
    Ok(out)
}

/// One classical Runge-Kutta (order 4) step of size `dt` from (t, y).
#[inline]
pub fn rk4_step<const N: usize, F: FnMut(f64, &[f64; N]) -> [f64; N]>(
    f: &mut F,
    t: f64,
    y: &[f64; N],
    dt: f64,
) -> [f64; N] {
    let k1 = f(t, y);
    let k2 = f(t + 0.5 * dt, &comb(y, 0.5 * dt, &[(1.0, &k1)]));
    let k3 = f(t + 0.5 * dt, &comb(y, 0.5 * dt, &[(1.0, &k2)]));
    let k4 = f(t + dt, &comb(y, dt, &[(1.0, &k3)]));
    comb(
        y,
        dt,
        &[
            (1.0 / 6.0, &k1),
            (1.0 / 3.0, &k2),
            (1.0 / 3.0, &k3),
            (1.0 / 6.0, &k4),
        ],
    )
}

/// Fixed-step classical Runge-Kutta (order 4): `steps` steps of size `dt` from (t0, y0).
/// Returns the `steps + 1` states y(t0), y(t0 + dt), ..., y(t0 + steps dt).
pub fn rk4<const N: usize, F: FnMut(f64, &[f64; N]) -> [f64; N]>(
    mut f: F,
    t0: f64,
    y0: [f64; N],
    dt: f64,
    steps: usize,
) -> Result<Vec<[f64; N]>, OdeError> {
    if !(dt.is_finite() && dt > 0.0 && t0.is_finite()) {
        return Err(OdeError::Input("need finite t0 and dt > 0"));
    }
    let mut out = Vec::with_capacity(steps + 1);
    let mut y = y0;
    out.push(y);
    for n in 0..steps {
        let t = t0 + n as f64 * dt;
        y = rk4_step(&mut f, t, &y, dt);
        if !finite(&y) {
            return Err(OdeError::NotFinite { t: t + dt });
        }
        out.push(y);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// y'' = -y (harmonic oscillator) and y' = y t (Gaussian growth): known solutions.
    #[test]
    fn dopri5_matches_analytic_solutions() {
        let ts: Vec<f64> = (0..=200).map(|i| i as f64 * 0.1).collect();
        let opts = Dopri5Options {
            rtol: 1e-11,
            atol: 1e-13,
            ..Default::default()
        };
        let ys = dopri5(
            |_, y: &[f64; 2]| [y[1], -y[0]],
            0.0,
            [0.0, 1.0],
            20.0,
            &opts,
            &ts,
        )
        .unwrap();
        for (t, y) in ts.iter().zip(&ys) {
            assert!(
                (y[0] - t.sin()).abs() < 2e-9,
                "t={t}: {} vs {}",
                y[0],
                t.sin()
            );
            assert!((y[1] - t.cos()).abs() < 2e-9);
        }
        let ts = [0.0, 0.37, 1.0, 1.5, 2.0];
        let ys = dopri5(|t, y: &[f64; 1]| [t * y[0]], 0.0, [1.0], 2.0, &opts, &ts).unwrap();
        for (t, y) in ts.iter().zip(&ys) {
            let exact = (0.5 * t * t).exp();
            assert!((y[0] - exact).abs() < 1e-9 * exact, "t={t}");
        }
    }

    #[test]
    fn dopri5_dense_output_is_fourth_order_between_nodes() {
        // Loose tolerance: large steps, samples fall inside steps.
        let opts = Dopri5Options {
            rtol: 1e-6,
            atol: 1e-9,
            ..Default::default()
        };
        let ts: Vec<f64> = (0..=1000).map(|i| i as f64 * 0.01).collect();
        let ys = dopri5(
            |_, y: &[f64; 2]| [y[1], -y[0]],
            0.0,
            [1.0, 0.0],
            10.0,
            &opts,
            &ts,
        )
        .unwrap();
        let max_err = ts
            .iter()
            .zip(&ys)
            .map(|(t, y)| (y[0] - t.cos()).abs())
            .fold(0.0, f64::max);
        assert!(max_err < 1e-5, "dense output error {max_err}");
    }

    #[test]
    fn dopri5_rejects_bad_input_and_reports_blow_up() {
        let o = Dopri5Options::default();
        assert!(matches!(
            dopri5(|_, y: &[f64; 1]| [y[0]], 1.0, [1.0], 0.5, &o, &[]),
            Err(OdeError::Input(_))
        ));
        assert!(matches!(
            dopri5(|_, y: &[f64; 1]| [y[0]], 0.0, [1.0], 1.0, &o, &[0.5, 0.2]),
            Err(OdeError::Input(_))
        ));
        // y' = y^2, y(0) = 1 blows up at t = 1.
        let r = dopri5(|_, y: &[f64; 1]| [y[0] * y[0]], 0.0, [1.0], 2.0, &o, &[1.5]);
        assert!(r.is_err(), "{r:?}");
    }

    #[test]
    fn rk4_converges_at_fourth_order() {
        let err = |n: usize| {
            let dt = 10.0 / n as f64;
            let ys = rk4(|_, y: &[f64; 2]| [y[1], -y[0]], 0.0, [0.0, 1.0], dt, n).unwrap();
            (ys[n][0] - 10f64.sin()).abs()
        };
        let (e1, e2) = (err(200), err(400));
        let order = (e1 / e2).log2();
        assert!((order - 4.0).abs() < 0.1, "observed order {order}");
        assert!(e2 < 1e-6);
    }
}
