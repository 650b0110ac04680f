//! The chart CSV's number writer (app::csv::write_plain, ryu's digits) writes exactly what
//! f64's Display writes.

use sleigh_roll::app::csv::write_plain;

fn check(x: f64) {
    let mut out = Vec::new();
    write_plain(&mut out, x);
    assert_eq!(
        String::from_utf8(out).unwrap(),
        format!("{x}"),
        "bits {:#x}",
        x.to_bits()
    );
}

#[test]
fn random_bit_patterns_print_as_display() {
    // xorshift64*: every exponent, sign and mantissa pattern.
    let mut s: u64 = 0x9E37_79B9_7F4A_7C15;
    for _ in 0..300_000 {
        s ^= s >> 12;
        s ^= s << 25;
        s ^= s >> 27;
        let r = s.wrapping_mul(0x2545_F491_4F6C_DD1D);
        check(f64::from_bits(r));
        // Short mantissas (few significant bits) at every scale.
        let m = (r >> 40) as f64;
        let e = ((r >> 8) & 0x7ff) as i32 - 1074;
        check(m * 2f64.powi(e.clamp(-1074, 1000)));
        check((r >> 11) as f64 * 2f64.powi((r & 0x3f) as i32 - 40));
    }
}

#[test]
fn integers_print_as_display() {
    for x in [
        1.0,
        -1.0,
        7.0,
        10.0,
        -100.0,
        123456789.0,
        1e15,
        9007199254740991.0,
    ] {
        check(x);
        check(-x);
    }
    check(9007199254740992.0);
    check(1e16);
}

#[test]
fn chart_like_numbers_print_as_display() {
    let specials = [
        0.0,
        -0.0,
        1.0,
        -1.0,
        0.1,
        0.25,
        2.5,
        1e-7,
        1e15,
        1e16,
        1e21,
        1e22,
        1e300,
        f64::MAX,
        f64::MIN_POSITIVE,
        5e-324,
        f64::EPSILON,
        0.9999999999999999,
        123456789012345680.0,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NAN,
    ];
    for x in specials {
        check(x);
    }
    // Grid coordinates and their neighbours, every power of ten and its neighbours.
    for n in [2usize, 3, 7, 100, 200, 400, 2000] {
        for i in 0..n {
            check(-0.25 + 2.75 * (i as f64 / (n - 1) as f64));
            check(1.0 * (i as f64 / (n - 1) as f64));
        }
    }
    for e in -320..=308 {
        let p = format!("1e{e}").parse::<f64>().unwrap();
        for x in [
            p,
            f64::from_bits(p.to_bits() + 1),
            f64::from_bits(p.to_bits() - 1),
            3.7 * p,
        ] {
            check(x);
            check(-x);
        }
    }
}
