//! Fixed-step explicit Runge-Kutta of order 8: the 12 stages and the 8th-order weights of
//! Dormand & Prince's DOP853 (Hairer, Norsett & Wanner, "Solving ODEs I", section II.10), used
//! with a constant step and without its embedded error estimators, so that one step is a smooth
//! deterministic map whose exact derivative the same stages give for the variational equations.

// The published coefficients, to 30 digits (more than f64 holds: rounded once, at compile time).
#![allow(clippy::excessive_precision)]

/// Stages per step.
pub const STAGES: usize = 12;

/// Nodes c_i (the stage times are t + c_i dt).
pub const C: [f64; STAGES] = [
    0.0,
    0.526001519587677318785587544488e-1,
    0.789002279381515978178381316732e-1,
    0.118350341907227396726757197510,
    0.281649658092772603273242802490,
    0.333333333333333333333333333333,
    0.25,
    0.307692307692307692307692307692,
    0.651282051282051282051282051282,
    0.6,
    0.857142857142857142857142857142,
    1.0,
];

/// The coupling coefficients a_ij (row i, j < i).
const A: [[f64; STAGES - 1]; STAGES] = {
    let mut a = [[0.0; STAGES - 1]; STAGES];
    a[1][0] = 5.26001519587677318785587544488e-2;
    a[2][0] = 1.97250569845378994544595329183e-2;
    a[2][1] = 5.91751709536136983633785987549e-2;
    a[3][0] = 2.95875854768068491816892993775e-2;
    a[3][2] = 8.87627564304205475450678981324e-2;
    a[4][0] = 2.41365134159266685502369798665e-1;
    a[4][2] = -8.84549479328286085344864962717e-1;
    a[4][3] = 9.24834003261792003115737966543e-1;
    a[5][0] = 3.7037037037037037037037037037e-2;
    a[5][3] = 1.70828608729473871279604482173e-1;
    a[5][4] = 1.25467687566822425016691814123e-1;
    a[6][0] = 3.7109375e-2;
    a[6][3] = 1.70252211019544039314978060272e-1;
    a[6][4] = 6.02165389804559606850219397283e-2;
    a[6][5] = -1.7578125e-2;
    a[7][0] = 3.70920001185047927108779319836e-2;
    a[7][3] = 1.70383925712239993810214054705e-1;
    a[7][4] = 1.07262030446373284651809199168e-1;
    a[7][5] = -1.53194377486244017527936158236e-2;
    a[7][6] = 8.27378916381402288758473766002e-3;
    a[8][0] = 6.24110958716075717114429577812e-1;
    a[8][3] = -3.36089262944694129406857109825;
    a[8][4] = -8.68219346841726006818189891453e-1;
    a[8][5] = 2.75920996994467083049415600797e1;
    a[8][6] = 2.01540675504778934086186788979e1;
    a[8][7] = -4.34898841810699588477366255144e1;
    a[9][0] = 4.77662536438264365890433908527e-1;
    a[9][3] = -2.48811461997166764192642586468;
    a[9][4] = -5.90290826836842996371446475743e-1;
    a[9][5] = 2.12300514481811942347288949897e1;
    a[9][6] = 1.52792336328824235832596922938e1;
    a[9][7] = -3.32882109689848629194453265587e1;
    a[9][8] = -2.03312017085086261358222928593e-2;
    a[10][0] = -9.3714243008598732571704021658e-1;
    a[10][3] = 5.18637242884406370830023853209;
    a[10][4] = 1.09143734899672957818500254654;
    a[10][5] = -8.14978701074692612513997267357;
    a[10][6] = -1.85200656599969598641566180701e1;
    a[10][7] = 2.27394870993505042818970056734e1;
    a[10][8] = 2.49360555267965238987089396762;
    a[10][9] = -3.0467644718982195003823669022;
    a[11][0] = 2.27331014751653820792359768449;
    a[11][3] = -1.05344954667372501984066689879e1;
    a[11][4] = -2.00087205822486249909675718444;
    a[11][5] = -1.79589318631187989172765950534e1;
    a[11][6] = 2.79488845294199600508499808837e1;
    a[11][7] = -2.85899827713502369474065508674;
    a[11][8] = -8.87285693353062954433549289258;
    a[11][9] = 1.23605671757943030647266201528e1;
    a[11][10] = 6.43392746015763530355970484046e-1;
    a
};

/// The 8th-order weights b_i (b_2 = b_3 = b_4 = b_5 = 0).
const B: [f64; STAGES] = [
    5.42937341165687622380535766363e-2,
    0.0,
    0.0,
    0.0,
    0.0,
    4.45031289275240888144113950566,
    1.89151789931450038304281599044,
    -5.8012039600105847814672114227,
    3.1116436695781989440891606237e-1,
    -1.52160949662516078556178806805e-1,
    2.01365400804030348374776537501e-1,
    4.47106157277725905176885569043e-2,
];

/// One step of size `dt` from (t, y).
#[inline]
pub fn rk8_step<const N: usize, F: FnMut(f64, &[f64; N]) -> [f64; N]>(
    f: &mut F,
    t: f64,
    y: &[f64; N],
    dt: f64,
) -> [f64; N] {
    rk8_step_staged(&mut |_, t, y: &[f64; N]| f(t, y), t, y, dt)
}

/// [`rk8_step`] with the stage index i passed to the field, `f(i, t + c_i dt, z_i)`, stages in
/// order 0..[`STAGES`] (so a field can reuse per-step work done at stage 0). The closure is
/// inlined at each of the 12 stages of [`rk8_step_with`]: keep it small.
#[inline(always)]
pub fn rk8_step_staged<const N: usize, F: FnMut(usize, f64, &[f64; N]) -> [f64; N]>(
    f: &mut F,
    t: f64,
    y: &[f64; N],
    dt: f64,
) -> [f64; N] {
    rk8_step_with(&mut Closure(f), t, y, dt, &mut [[0.0; N]; STAGES])
}

/// A field evaluated stage by stage: `eval(i, t + c_i dt, z_i, k_i)` writes f(t + c_i dt, z_i)
/// into `k_i`, for the stages i = 0..[`STAGES`] of a step in order.
pub trait Stages<const N: usize> {
    /// The field at stage `stage`, time `t`, state `z`, into `k`.
    fn eval(&mut self, stage: usize, t: f64, z: &[f64; N], k: &mut [f64; N]);
}

struct Closure<'a, F>(&'a mut F);

impl<const N: usize, F: FnMut(usize, f64, &[f64; N]) -> [f64; N]> Stages<N> for Closure<'_, F> {
    #[inline(always)]
    fn eval(&mut self, stage: usize, t: f64, z: &[f64; N], k: &mut [f64; N]) {
        *k = (self.0)(stage, t, z);
    }
}

/// One step of size `dt` from (t, y) with the field `s`, the stage values k_i kept in `k`
/// (scratch: every k_i is written before it is read, so a loop passes the same array to every
/// step instead of clearing one per step). The sums are formed in the tableau's order
/// (z_i = y + sum over j of (dt a_ij) k_j, j ascending, zero coefficients skipped). The
/// stages are unrolled: with constant coefficients the zero ones cost nothing and the step
/// has no branches, so the processor overlaps one stage's roll-angle work (sin psi, the mass
/// matrix) with the previous stage's (a period of the state alone took 1.6 times as long
/// with the stage loop), and a large field, such as the variational equations, is inlined.
#[inline(always)]
pub fn rk8_step_with<const N: usize, S: Stages<N>>(
    s: &mut S,
    t: f64,
    y: &[f64; N],
    dt: f64,
    k: &mut [[f64; N]; STAGES],
) -> [f64; N] {
    s.eval(0, t + C[0] * dt, y, &mut k[0]);
    macro_rules! stage {
        ($($i:literal)*) => {$({
            let mut z = *y;
            for j in 0..$i {
                let a = A[$i][j];
                if a != 0.0 {
                    let c = dt * a;
                    for (zn, kn) in z.iter_mut().zip(&k[j]) {
                        *zn += c * kn;
                    }
                }
            }
            s.eval($i, t + C[$i] * dt, &z, &mut k[$i]);
        })*};
    }
    stage!(1 2 3 4 5 6 7 8 9 10 11);
    let mut out = *y;
    for (b, ki) in B.iter().zip(k.iter()) {
        if *b != 0.0 {
            let c = dt * b;
            for (o, kn) in out.iter_mut().zip(ki) {
                *o += c * kn;
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Row sums of A equal the nodes, the weights sum to 1.
    #[test]
    fn tableau_is_consistent() {
        for i in 0..STAGES {
            let s: f64 = A[i].iter().sum();
            assert!((s - C[i]).abs() < 1e-14, "row {i}: {s} vs {}", C[i]);
        }
        assert!((B.iter().sum::<f64>() - 1.0).abs() < 1e-14);
    }

    /// y' = y cos t, y(0) = 1: y = exp(sin t). Halving the step divides the error by ~2^8.
    #[test]
    fn order_eight_on_a_nonautonomous_scalar_problem() {
        let err = |n: usize| {
            let dt = 2.0 / n as f64;
            let mut f = |t: f64, y: &[f64; 1]| [y[0] * t.cos()];
            let mut y = [1.0];
            for k in 0..n {
                y = rk8_step(&mut f, k as f64 * dt, &y, dt);
            }
            (y[0] - 2.0f64.sin().exp()).abs()
        };
        let (e1, e2) = (err(8), err(16));
        let order = (e1 / e2).log2();
        assert!(
            order > 7.5 && order < 9.5,
            "observed order {order} ({e1:e}, {e2:e})"
        );
    }
}
