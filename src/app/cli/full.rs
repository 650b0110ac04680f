//! `floquet --model full`: the periodic orbit of `eq:full`, its 4 multipliers over T, where the
//! motion from the upright gait settles, and the reduced Hill verdict, as JSON (keys of issue 11).

use super::commands::{ComplexJson, print_json};
use crate::analysis::full_floquet::{FullOptions, analyse};
use crate::analysis::source::PointEquation;
use crate::app::scenario::Scenario;
use anyhow::{Result, bail};
use serde::Serialize;

#[derive(Serialize)]
struct OrbitJson {
    /// y(0) = [u, theta_dot, psi_dot, psi] at t = 0 (SI units).
    y0: [f64; 4],
    residual: f64,
    max_abs_psi: f64,
    mean_u: f64,
}

#[derive(Serialize)]
struct SettledJson {
    class: &'static str,
    max_abs_psi: f64,
    same_orbit: bool,
}

#[derive(Serialize)]
struct ReducedJson {
    max_abs: f64,
    class: &'static str,
}

#[derive(Serialize)]
struct FullJson {
    model: &'static str,
    amplitude: f64,
    omega: f64,
    period: f64,
    orbit: OrbitJson,
    multipliers: Vec<ComplexJson>,
    max_abs: f64,
    class: &'static str,
    settled: SettledJson,
    reduced: ReducedJson,
    agreement: &'static str,
}

/// Analyse the physical point `p` with the full model and print the JSON.
pub fn floquet(s: &Scenario, p: &PointEquation) -> Result<()> {
    let Some(ph) = p.physical.as_ref() else {
        bail!("--model full analyses the physical sleigh: sleigh mode only (drop --mode hill)");
    };
    let body = s.body()?;
    let opts = FullOptions {
        psi0: s.trajectory.psi0,
        psidot0: s.trajectory.psidot0,
        ..FullOptions::default()
    };
    let Some(a) = analyse(&body, p, None, &opts) else {
        bail!("--model full needs a physical point");
    };
    let o = a.orbit.map_err(anyhow::Error::from)?;
    let settled = a.settled.expect("settling was requested");
    let finite = o
        .multipliers
        .iter()
        .all(|z| z.re.is_finite() && z.im.is_finite())
        && o.max_abs.is_finite()
        && settled.max_abs_psi.is_finite();
    if !finite || !a.reduced.max_abs.is_finite() {
        bail!(
            "the full-model analysis at A = {}, Omega = {} gave a non-finite value; not reporting it as a number",
            ph.gait.amplitude,
            ph.gait.omega
        );
    }
    print_json(&FullJson {
        model: "full",
        amplitude: ph.gait.amplitude,
        omega: ph.gait.omega,
        period: o.period,
        orbit: OrbitJson {
            y0: o.y0,
            residual: o.residual,
            max_abs_psi: o.max_abs_psi,
            mean_u: o.mean_u,
        },
        multipliers: o
            .multipliers
            .iter()
            .map(|z| ComplexJson::from(*z))
            .collect(),
        max_abs: o.max_abs,
        class: o.class.as_str(),
        settled: SettledJson {
            class: settled.class.as_str(),
            max_abs_psi: settled.max_abs_psi,
            same_orbit: settled.same_orbit,
        },
        reduced: ReducedJson {
            max_abs: a.reduced.max_abs,
            class: a.reduced.class.as_str(),
        },
        agreement: a.agreement.map(|g| g.as_str()).unwrap_or(""),
    })
}
