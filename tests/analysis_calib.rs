use sleigh_roll::analysis::integrate::*;
#[test]
#[ignore]
fn calib_mathieu_const() {
    let mut s: u64 = 4242;
    let mut rnd = || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut worst: f64 = 0.0;
    for _ in 0..3000 {
        let d = -0.5 + 7.0 * rnd();
        let e = 2.0 * rnd();
        let r = mathieu_half_steps(d, e, 2000);
        let big = r.iter().fold(0f64, |a, x| a.max(x.abs()));
        let w = d.abs() + e;
        for n in [16usize, 24, 32] {
            let a = mathieu_half_steps(d, e, n);
            let err = ((a[0] + a[3]) - (r[0] + r[3])).abs() / big;
            let x = std::f64::consts::PI / n as f64 * (w + 1.0).sqrt();
            worst = worst.max(err / x.powi(6));
        }
    }
    println!("mathieu worst K {worst:e}");
}
