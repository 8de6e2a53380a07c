//! Numeric helpers of generated code: `core` only, no allocation, no panic.
//!
//! This file is compiled (and tested) as part of figaroh-codegen *and* copied verbatim
//! into every generated module as `mod rt`, so that generated code needs neither
//! `std` nor `libm` for its transcendental functions.

/// Whether a part's 5 to 15 `sin_cos` calls go through [`sin_cos_n`]: where the code is
/// built for AVX2 (four lanes), where they were faster batched; elsewhere one by one
/// (the emitter's `MIN_SIN_COS_BATCH_AVX2`). Generated code reads it in `if` branches
/// that both type-check.
#[allow(dead_code)]
pub const BATCH_SIN_COS: bool = cfg!(target_feature = "avx2");

/// Whether a dense twin's parts clear its structural zeros, 16 entries at a time
/// spread over their stores: where the code is built for AVX2, where that was faster
/// (TALOS's dense regressor 0.84x the time, TIAGo's and Panda's 0.92-0.93x); elsewhere
/// the dense function fills them first (spread, 1.01-1.08x there). Read in `if`
/// branches that both type-check.
#[allow(dead_code)]
pub const SPREAD_ZEROS: bool = cfg!(target_feature = "avx2");

/// `2 / pi`.
const FRAC_2_PI: f64 = core::f64::consts::FRAC_2_PI;
/// `pi / 2` split in three parts (33 + 33 + 53 bits) for Cody-Waite reduction: the
/// products `k * PIO2_HI` and `k * PIO2_MID` are exact for `|k| < 2^20`.
const PIO2_HI: f64 = 1.5707963267341256;
const PIO2_MID: f64 = 6.077100506303966e-11;
const PIO2_LO: f64 = 2.0222662487959506e-21;

/// `1.5 * 2^52`: adding it rounds a double of magnitude below `2^51` to the nearest
/// integer, which is then in the low bits of the sum's mantissa.
const ROUND_MAGIC: f64 = 6755399441055744.0;

/// `(sin x, cos x)`, for `|x| < 1e6` rad (beyond it, finite but less accurate;
/// never a panic). The argument is reduced to `r` in `[-pi/4, pi/4]` by the nearest
/// multiple `k` of `pi/2`, then both functions are Taylor polynomials of `r` (to
/// `r^17` and `r^16`: truncation error below `3e-18`), evaluated by Estrin's scheme
/// (powers `r^2, r^4, r^8` and independent pairs) so that the dependency chain is 6
/// operations deep instead of Horner's 18; the quadrant `k mod 4` swaps and negates
/// by bit operations, without a branch (joint angles are not predictable). Error
/// about 1 ulp.
#[inline]
pub fn sin_cos(x: f64) -> (f64, f64) {
    let (r, k) = reduce(x);
    let (s, c) = kernel(r);
    quadrant(k, s, c)
}

/// [`sin_cos`] of every element of `x` (bitwise the same values): the three steps
/// each a loop over the array, which the compiler vectorises (two or four lanes)
/// where the calls one by one, spread over straight-line code, stay scalar. Only
/// generated code calls it (the `f64` path evaluates one node at a time).
#[allow(dead_code)]
#[inline]
pub fn sin_cos_n<const N: usize>(x: [f64; N]) -> ([f64; N], [f64; N]) {
    let mut r = [0.0; N];
    let mut k = [0u64; N];
    for i in 0..N {
        (r[i], k[i]) = reduce(x[i]);
    }
    let mut s = [0.0; N];
    let mut c = [0.0; N];
    for i in 0..N {
        (s[i], c[i]) = kernel(r[i]);
    }
    for i in 0..N {
        (s[i], c[i]) = quadrant(k[i], s[i], c[i]);
    }
    (s, c)
}

/// `x = r + k pi/2` with `r` in `[-pi/4, pi/4]`; `k` in the low bits (two's
/// complement: `2^51 = 0 mod 4`).
#[inline]
fn reduce(x: f64) -> (f64, u64) {
    let t = x * FRAC_2_PI + ROUND_MAGIC;
    let kf = t - ROUND_MAGIC;
    let r = ((x - kf * PIO2_HI) - kf * PIO2_MID) - kf * PIO2_LO;
    (r, t.to_bits())
}

/// `(sin r, cos r)` for `|r| <= pi/4`.
#[inline]
fn kernel(r: f64) -> (f64, f64) {
    let r2 = r * r;
    let r4 = r2 * r2;
    let r8 = r4 * r4;
    // sin r = r + r^3 (S0 + S1 r^2 + ... + S7 r^14), S_i = (-1)^(i+1) / (2i+3)!.
    let s01 = -0.16666666666666666 + 0.008333333333333333 * r2;
    let s23 = -0.0001984126984126984 + 2.7557319223985893e-06 * r2;
    let s45 = -2.505210838544172e-08 + 1.6059043836821613e-10 * r2;
    let s67 = -7.647163731819816e-13 + 2.8114572543455206e-15 * r2;
    let sp = (s01 + s23 * r4) + (s45 + s67 * r4) * r8;
    let s = r + (r * r2) * sp;
    // cos r = 1 + r^2 (C0 + C1 r^2 + ... + C7 r^14), C_i = (-1)^(i+1) / (2i+2)!.
    let c01 = -0.5 + 0.041666666666666664 * r2;
    let c23 = -0.001388888888888889 + 2.48015873015873e-05 * r2;
    let c45 = -2.755731922398589e-07 + 2.08767569878681e-09 * r2;
    let c67 = -1.1470745597729725e-11 + 4.779477332387385e-14 * r2;
    let cp = (c01 + c23 * r4) + (c45 + c67 * r4) * r8;
    (s, 1.0 + r2 * cp)
}

/// `(sin, cos)` of `r + k pi/2` from those of `r`: odd `k` swaps them; sin is negated
/// for `k = 2, 3` and cos for `k = 1, 2` (bit 1 of `k`, resp. of `k + 1`, moved to
/// the sign bit).
#[inline]
fn quadrant(k: u64, s: f64, c: f64) -> (f64, f64) {
    let swap = (k & 1).wrapping_neg();
    let (sb, cb) = (s.to_bits(), c.to_bits());
    let sin = (sb & !swap) | (cb & swap);
    let cos = (cb & !swap) | (sb & swap);
    (
        f64::from_bits(sin ^ ((k & 2) << 62)),
        f64::from_bits(cos ^ ((k.wrapping_add(1) & 2) << 62)),
    )
}

/// NumPy's sign: `-1`, `0` or `1` (and NaN for NaN).
#[inline]
pub fn sign(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        x
    }
}

/// Square root for `x >= 0` (NaN below): a bit-level first guess refined by Newton's
/// iteration, correct to about 1 ulp.
#[inline]
pub fn sqrt(x: f64) -> f64 {
    if x <= 0.0 {
        return if x == 0.0 { 0.0 } else { f64::NAN };
    }
    if x == f64::INFINITY {
        return x;
    }
    let mut y = f64::from_bits((x.to_bits() >> 1) + 0x1FF8_0000_0000_0000);
    let mut i = 0;
    while i < 6 {
        y = 0.5 * (y + x / y);
        i += 1;
    }
    y
}
