//! The JSON objects of the headless commands (`limit-cycle`, `inverse`, `floquet`, and
//! `floquet --model full`): one pretty-printed object on stdout, non-finite values as `null`.

use crate::analysis::floquet::{Complex, FloquetResult};
use crate::analysis::hill::HillEquation;
use crate::app::scenario::Mode;
use crate::model::limit_cycle::{Gait, LimitCycle};
use crate::model::roll::RollCoefficients;
use anyhow::{Context, Result};
use serde::Serialize;
use std::io::Write;

fn mode_str(m: Mode) -> &'static str {
    match m {
        Mode::Sleigh => "sleigh",
        Mode::Hill => "hill",
    }
}

/// One JSON object, pretty-printed, on stdout.
pub(super) fn print_json<T: Serialize>(v: &T) -> Result<()> {
    let mut out = std::io::stdout().lock();
    serde_json::to_writer_pretty(&mut out, v)?;
    writeln!(out).context("writing to stdout")?;
    Ok(())
}

/// The gait, limit cycle and roll coefficients of a physical point (the `limit-cycle` and `inverse` keys).
#[derive(Serialize)]
pub(super) struct PhysicalJson {
    /// Torque amplitude A, N m.
    amplitude: f64,
    /// Torque frequency Omega, rad/s.
    omega: f64,
    /// Roll damping C_psi, kg m^2/s (solved when the mean damping is held).
    c_psi: f64,
    u_c: f64,
    alpha_s: f64,
    alpha_c: f64,
    beta_s: f64,
    beta_c: f64,
    delta: f64,
    epsilon: f64,
    #[serde(flatten)]
    coefficients: CoefficientsJson,
}

impl PhysicalJson {
    pub(super) fn new(gait: Gait, c_psi: f64, lc: &LimitCycle, r: &RollCoefficients) -> Self {
        Self {
            amplitude: gait.amplitude,
            omega: gait.omega,
            c_psi,
            u_c: lc.u_c,
            alpha_s: lc.alpha_s,
            alpha_c: lc.alpha_c,
            beta_s: lc.beta_s,
            beta_c: lc.beta_c,
            delta: r.delta,
            epsilon: r.epsilon,
            coefficients: CoefficientsJson::new(&HillEquation::from_roll(r)),
        }
    }
}

/// The Hill equation's coefficients after delta and epsilon, shared by the `limit-cycle`,
/// `inverse` and `floquet` output.
#[derive(Serialize)]
pub(super) struct CoefficientsJson {
    gamma: f64,
    xi0: f64,
    xi_cos: f64,
    xi_sin: f64,
    xi_bar: f64,
    c1: f64,
    s1: f64,
    c3: f64,
    s3: f64,
}

impl CoefficientsJson {
    pub(super) fn new(eq: &HillEquation) -> Self {
        Self {
            gamma: eq.gamma,
            xi0: eq.xi0,
            xi_cos: eq.xi_cos,
            xi_sin: eq.xi_sin,
            xi_bar: eq.xi_bar(),
            c1: eq.forcing.c1,
            s1: eq.forcing.s1,
            c3: eq.forcing.c3,
            s3: eq.forcing.s3,
        }
    }
}

/// A complex number as `{"re": .., "im": ..}`.
#[derive(Serialize)]
pub(super) struct ComplexJson {
    re: f64,
    im: f64,
}

impl From<Complex<f64>> for ComplexJson {
    fn from(z: Complex<f64>) -> Self {
        Self { re: z.re, im: z.im }
    }
}

/// `floquet` output: the point, the Floquet keys, the equation's
/// coefficients and, in sleigh mode, the physical point.
#[derive(Serialize)]
/// With class `overflow` the values beyond the f64 range (monodromy, multipliers, max_abs,
/// trace, det) are `null`; the exponents stay exact.
pub(super) struct FloquetJson {
    mode: &'static str,
    delta: f64,
    epsilon: f64,
    monodromy: Option<[[f64; 2]; 2]>,
    multipliers: Option<[ComplexJson; 2]>,
    exponents: [ComplexJson; 2],
    max_abs: Option<f64>,
    trace: Option<f64>,
    det: Option<f64>,
    class: &'static str,
    #[serde(flatten)]
    coefficients: CoefficientsJson,
    #[serde(skip_serializing_if = "Option::is_none")]
    amplitude: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    omega: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    c_psi: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    u_c: Option<f64>,
}

impl FloquetJson {
    pub(super) fn new(
        mode: Mode,
        eq: &HillEquation,
        f: &FloquetResult,
        gait: Option<(Gait, f64, f64)>,
    ) -> Self {
        Self {
            mode: mode_str(mode),
            delta: eq.delta,
            epsilon: eq.epsilon,
            monodromy: f
                .monodromy
                .iter()
                .flatten()
                .all(|x| x.is_finite())
                .then_some(f.monodromy),
            multipliers: f
                .multipliers
                .iter()
                .all(|z| z.re.is_finite() && z.im.is_finite())
                .then(|| f.multipliers.map(ComplexJson::from)),
            exponents: f.exponents.map(ComplexJson::from),
            max_abs: finite(f.max_abs),
            trace: finite(f.trace),
            det: finite(f.det),
            class: f.class.as_str(),
            coefficients: CoefficientsJson::new(eq),
            amplitude: gait.map(|g| g.0.amplitude),
            omega: gait.map(|g| g.0.omega),
            c_psi: gait.map(|g| g.1),
            u_c: gait.map(|g| g.2),
        }
    }
}

/// Some(v) for a finite v.
fn finite(v: f64) -> Option<f64> {
    v.is_finite().then_some(v)
}
