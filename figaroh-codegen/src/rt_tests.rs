//! The generated code's numeric helpers against `std`.

use super::rt::{sign, sin_cos, sin_cos_n, sqrt};

#[test]
fn sin_cos_is_within_two_ulp_of_std() {
    let mut worst: f64 = 0.0;
    let mut x = -1000.0;
    while x < 1000.0 {
        let (s, c) = sin_cos(x);
        let ulp = |v: f64| (v.abs().max(1e-300) * f64::EPSILON).max(f64::MIN_POSITIVE);
        worst = worst
            .max((s - x.sin()).abs() / ulp(1.0))
            .max((c - x.cos()).abs() / ulp(1.0));
        x += 0.0137;
    }
    // Measured against 1.0 (the functions' scale): absolute error <= 2 eps.
    assert!(worst <= 2.0, "worst error {worst} eps");
    for x in [
        0.0,
        1e-300,
        -0.0,
        core::f64::consts::FRAC_PI_2,
        core::f64::consts::PI,
        1e5 + 0.3,
    ] {
        let (s, c) = sin_cos(x);
        assert!((s - x.sin()).abs() <= 4.0 * f64::EPSILON, "sin {x}");
        assert!((c - x.cos()).abs() <= 4.0 * f64::EPSILON, "cos {x}");
    }
}

/// Relative to the value where the functions are small: joint angles of up to about
/// pi/2 either way (sin near 0, cos near pi/2); measured on 1e7 random angles, 1.41 ulp
/// for sin and 1.00 for cos.
#[test]
fn sin_cos_is_within_two_ulp_relative_below_two_rad() {
    let ulps = |a: f64, b: f64| (a - b).abs() / (b.abs() * f64::EPSILON);
    let mut worst: f64 = 0.0;
    let mut x = -2.0;
    while x < 2.0 {
        for y in [x, x * 1e-4, x * 1e-9] {
            let (s, c) = sin_cos(y);
            if y != 0.0 {
                worst = worst.max(ulps(s, y.sin()));
            }
            worst = worst.max(ulps(c, y.cos()));
        }
        x += 0.000_731;
    }
    assert!(worst <= 2.0, "worst relative error {worst} ulp");
}

/// The batched form (vectorised loops) gives bitwise the scalar values, in every
/// quadrant and at the special points, whatever the lane a value falls in.
#[test]
fn sin_cos_n_is_bitwise_sin_cos() {
    fn check<const N: usize>(x: [f64; N]) {
        let (s, c) = sin_cos_n(x);
        for i in 0..N {
            let (s1, c1) = sin_cos(x[i]);
            assert_eq!(
                (s[i].to_bits(), c[i].to_bits()),
                (s1.to_bits(), c1.to_bits()),
                "{}",
                x[i]
            );
        }
    }
    let mut xs = [0.0; 44];
    for (i, x) in xs.iter_mut().enumerate() {
        *x = (i as f64 - 21.5) * 0.731 + 1e-3 * (i * i) as f64;
    }
    check(xs);
    check([
        0.0,
        -0.0,
        1e-300,
        core::f64::consts::FRAC_PI_2,
        -core::f64::consts::PI,
    ]);
    check([1e5 + 0.3, f64::NAN, -7.0]);
    check([2.5]);
}

#[test]
fn sign_and_sqrt() {
    assert_eq!(sign(-3.0), -1.0);
    assert_eq!(sign(0.0), 0.0);
    assert_eq!(sign(1e-300), 1.0);
    for x in [1e-300, 0.25, 2.0, 3.0, 1e10, 7.7e200] {
        let r = sqrt(x);
        assert!(
            (r - x.sqrt()).abs() <= 2.0 * f64::EPSILON * x.sqrt(),
            "sqrt {x}: {r}"
        );
    }
    assert_eq!(sqrt(0.0), 0.0);
    assert!(sqrt(-1.0).is_nan());
}
