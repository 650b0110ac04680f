//! An independent reference for the periodic orbits of `eq:full`: Newton shooting on the
//! period map of the adaptive Dormand-Prince 5(4) integrator (tight tolerances) with the
//! monodromy from the variational equations integrated by the same adaptive run, and max |psi|
//! located by Brent's method on psidot = 0, each evaluation a fresh adaptive run. A different
//! method from the program's fixed-step order-8 shooting.
#![allow(dead_code)]

use nalgebra::Matrix4;
use sleigh_roll::analysis::floquet::Complex;
use sleigh_roll::model::body::Body;
use sleigh_roll::model::full::{self, State};
use sleigh_roll::model::limit_cycle::Gait;
use sleigh_roll::numerics::ode::{Dopri5Options, dopri5};
use sleigh_roll::numerics::roots::brent;
use std::f64::consts::TAU;

fn opts() -> Dopri5Options {
    Dopri5Options {
        rtol: 1e-13,
        atol: 1e-15,
        ..Dopri5Options::default()
    }
}

/// y(t) from y(0) = y0 (adaptive run to t itself).
pub fn state_at(body: &Body, gait: Gait, y0: &State, t: f64) -> State {
    if t <= 0.0 {
        return *y0;
    }
    let f = |tt: f64, y: &State| full::field(body, gait, tt, y);
    dopri5(f, 0.0, *y0, t, &opts(), &[t]).unwrap()[0]
}

/// y(T) and Phi(T) from y0.
pub fn period(body: &Body, gait: Gait, y0: &State) -> (State, [[f64; 4]; 4]) {
    let t = TAU / gait.omega;
    let f = |tt: f64, z: &[f64; 20]| {
        let y = [z[0], z[1], z[2], z[3]];
        let (fy, j) = full::field_and_jacobian(body, gait, tt, &y);
        let mut out = [0.0; 20];
        out[..4].copy_from_slice(&fy);
        for r in 0..4 {
            for c in 0..4 {
                out[4 + 4 * r + c] = (0..4).map(|k| j[r][k] * z[4 + 4 * k + c]).sum();
            }
        }
        out
    };
    let mut z0 = [0.0; 20];
    z0[..4].copy_from_slice(y0);
    for i in 0..4 {
        z0[4 + 5 * i] = 1.0;
    }
    let z = dopri5(f, 0.0, z0, t, &opts(), &[t]).unwrap()[0];
    let mut m = [[0.0; 4]; 4];
    for r in 0..4 {
        for c in 0..4 {
            m[r][c] = z[4 + 4 * r + c];
        }
    }
    ([z[0], z[1], z[2], z[3]], m)
}

/// The reference orbit near `start`: y0, multipliers (larger modulus first), max |psi|.
pub struct Reference {
    pub y0: State,
    pub residual: f64,
    pub multipliers: [Complex<f64>; 4],
    pub max_abs: f64,
    pub max_abs_psi: f64,
}

pub fn orbit(body: &Body, gait: Gait, start: State) -> Reference {
    let mut y = start;
    let (mut end, mut m) = period(body, gait, &y);
    for _ in 0..8 {
        let r = (0..4).fold(0.0f64, |a, i| a.max((end[i] - y[i]).abs()));
        if r < 1e-13 {
            break;
        }
        let j = Matrix4::from_fn(|i, k| m[i][k] - if i == k { 1.0 } else { 0.0 });
        let rhs = nalgebra::Vector4::from_fn(|i, _| y[i] - end[i]);
        let dy = j.lu().solve(&rhs).unwrap();
        for i in 0..4 {
            y[i] += dy[i];
        }
        (end, m) = period(body, gait, &y);
    }
    let residual = (0..4).fold(0.0f64, |a, i| a.max((end[i] - y[i]).abs()));
    let ev = Matrix4::from_fn(|i, k| m[i][k]).complex_eigenvalues();
    let mut l: [Complex<f64>; 4] = std::array::from_fn(|i| ev[i]);
    l.sort_by(|a, b| b.norm().total_cmp(&a.norm()));
    Reference {
        y0: y,
        residual,
        max_abs: l[0].norm(),
        multipliers: l,
        max_abs_psi: max_abs_psi(body, gait, &y),
    }
}

/// max |psi| over one period: every local maximum of |psi| among 512 samples within 0.1 % of
/// the largest, refined by Brent on psidot = 0 between its neighbours.
pub fn max_abs_psi(body: &Body, gait: Gait, y0: &State) -> f64 {
    let t = TAU / gait.omega;
    let n = 512;
    let times: Vec<f64> = (0..=n).map(|k| t * k as f64 / n as f64).collect();
    let f = |tt: f64, y: &State| full::field(body, gait, tt, y);
    let ys = dopri5(f, 0.0, *y0, t, &opts(), &times).unwrap();
    let a = |k: usize| ys[k % n][3].abs();
    let m = (0..n).map(a).fold(0.0f64, f64::max);
    let shift = |s: f64| {
        if s < 0.0 {
            s + t
        } else if s > t {
            s - t
        } else {
            s
        }
    };
    let pd = |s: f64| state_at(body, gait, y0, shift(s))[2];
    let mut best = m;
    for (k, tk) in times[..n].iter().enumerate() {
        if a(k) < a(k + n - 1) || a(k) < a(k + 1) || a(k) < m * (1.0 - 1e-3) {
            continue;
        }
        let (lo, hi) = (tk - t / n as f64, tk + t / n as f64);
        if pd(lo) * pd(hi) >= 0.0 {
            continue;
        }
        let ts = brent(pd, lo, hi, 1e-14).unwrap();
        best = best.max(state_at(body, gait, y0, shift(ts))[3].abs());
    }
    best
}
