//! `floquet --model full`: the upright branch of periodic orbits of `eq:full`, its 4
//! multipliers over T, where the motion from the upright gait settles, every coexisting orbit
//! found, and the reduced Hill verdict, as JSON.

use super::json::{ComplexJson, print_json};
use crate::analysis::full_floquet::{FullOptions, analyse};
use crate::analysis::orbit::{OrbitError, PeriodicOrbit};
use crate::analysis::orbit_set::FoundOrbit;
use crate::analysis::source::PointEquation;
use crate::app::scenario::Scenario;
use anyhow::{Result, bail};
use serde::Serialize;

/// A finite value, else JSON null.
fn num(v: f64) -> Option<f64> {
    v.is_finite().then_some(v)
}

#[derive(Serialize)]
struct OrbitJson {
    /// y(0) = [u, theta_dot, psi_dot, psi] at t = 0 (SI units).
    y0: [f64; 4],
    residual: f64,
    max_abs_psi: Option<f64>,
    mean_u: Option<f64>,
}

impl OrbitJson {
    fn of(o: &PeriodicOrbit) -> Self {
        Self {
            y0: o.y0,
            residual: o.residual,
            max_abs_psi: num(o.max_abs_psi),
            mean_u: num(o.mean_u),
        }
    }
}

/// One entry of `orbits`.
#[derive(Serialize)]
struct SetOrbitJson {
    y0: [f64; 4],
    residual: f64,
    multipliers: Vec<ComplexJson>,
    max_abs: Option<f64>,
    class: &'static str,
    max_abs_psi: Option<f64>,
    upright: bool,
    branch: bool,
    reached: bool,
    /// The start it was first found from (`branch`, `settled`, `harmonic`, `mirror`).
    start: &'static str,
}

impl SetOrbitJson {
    fn of(f: &FoundOrbit) -> Self {
        let o = &f.orbit;
        Self {
            y0: o.y0,
            residual: o.residual,
            multipliers: multipliers(o),
            max_abs: num(o.max_abs),
            class: o.class.as_str(),
            max_abs_psi: num(o.max_abs_psi),
            upright: f.upright,
            branch: f.branch,
            reached: f.reached,
            start: f.start.as_str(),
        }
    }
}

fn multipliers(o: &PeriodicOrbit) -> Vec<ComplexJson> {
    o.multipliers
        .iter()
        .map(|z| ComplexJson::from(*z))
        .collect()
}

#[derive(Serialize)]
struct SettledJson {
    class: &'static str,
    max_abs_psi: Option<f64>,
    same_orbit: bool,
}

#[derive(Serialize)]
struct ReducedJson {
    max_abs: Option<f64>,
    class: &'static str,
}

#[derive(Serialize)]
struct FullJson {
    model: &'static str,
    amplitude: f64,
    omega: f64,
    period: f64,
    /// The upright branch (null where there is none).
    orbit: Option<OrbitJson>,
    multipliers: Vec<ComplexJson>,
    max_abs: Option<f64>,
    /// The branch's class (`no-orbit` where there is none).
    class: &'static str,
    settled: SettledJson,
    reduced: ReducedJson,
    agreement: &'static str,
    orbits: Vec<SetOrbitJson>,
    /// Why there is no upright branch (only where `orbit` is null).
    #[serde(skip_serializing_if = "Option::is_none")]
    no_branch: Option<NoBranchJson>,
}

/// Where the continuation of the upright branch stopped.
#[derive(Serialize)]
struct NoBranchJson {
    /// The fraction s of the gait's torque amplitude the continuation reached.
    reached: Option<f64>,
    /// `budget`, `fold`, `singular`, `refinement` or `newton` ([`crate::analysis::orbit::Stop`]).
    stop: &'static str,
    /// The best residual at the gait's amplitude (SI units; null where none was finite).
    residual: Option<f64>,
}

impl NoBranchJson {
    fn of(e: &OrbitError) -> Option<Self> {
        match e {
            OrbitError::NoConvergence {
                amplitude,
                reached,
                residual,
                stop,
                ..
            } => Some(Self {
                reached: num(if *amplitude > 0.0 {
                    reached / amplitude
                } else {
                    0.0
                }),
                stop: stop.as_str(),
                residual: num(*residual),
            }),
            OrbitError::Input { .. } => None,
        }
    }
}

/// Analyse the physical point `p` with the full model and print the JSON. A failed request
/// (exit 1) only where no periodic orbit at all was found.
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
    let Some(a) = analyse(&body, p, &opts) else {
        bail!("--model full needs a physical point");
    };
    let set = a.orbits.unwrap_or_default();
    let (branch, no_branch) = match a.orbit {
        Ok(o) => (Some(o), None),
        Err(e) if set.is_empty() => return Err(e.into()),
        Err(e) => (None, NoBranchJson::of(&e)),
    };
    let settled = a.settled.expect("settling was requested");
    print_json(&FullJson {
        model: "full",
        amplitude: ph.gait.amplitude,
        omega: ph.gait.omega,
        period: std::f64::consts::TAU / ph.gait.omega,
        orbit: branch.as_ref().map(OrbitJson::of),
        multipliers: branch.as_ref().map(multipliers).unwrap_or_default(),
        max_abs: branch.as_ref().and_then(|o| num(o.max_abs)),
        class: branch.as_ref().map_or("no-orbit", |o| o.class.as_str()),
        settled: SettledJson {
            class: settled.class.as_str(),
            max_abs_psi: num(settled.max_abs_psi),
            same_orbit: settled.same_orbit,
        },
        reduced: ReducedJson {
            max_abs: num(a.reduced.max_abs),
            class: a.reduced.class.as_str(),
        },
        agreement: a.agreement.map(|g| g.as_str()).unwrap_or(""),
        orbits: set.orbits.iter().map(SetOrbitJson::of).collect(),
        no_branch,
    })
}
