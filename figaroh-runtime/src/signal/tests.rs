//! Tests of the signal module: signals whose answer is known in closed form, and
//! cross-checks against scipy 1.17.1 / numpy 2.4.6 on fixed inputs.
//!
//! The reference literals were printed by Python 3.11 with these helpers (floats
//! printed with `repr`, which round-trips exactly):
//!
//! ```python
//! import numpy as np
//! from scipy import signal
//! def x_ref(n): return np.array([((i * 7919) % 101) / 50.0 - 1.0 for i in range(n)])
//! def t_ref(n): return np.array([i * 0.01 + ((i * 37) % 11) * 1e-4 for i in range(n)])
//! ```
//!
//! `x_ref`/`t_ref` are rebuilt below with the same exactly-rounded operations, so both
//! sides see bit-identical inputs.
//!
//! Tolerance of the cross-checks: 1e-12 on values of order 1 (relative 1e-12 for
//! filter coefficients). Filter design goes through `sin`, `cos`, `tan`, `sinh`,
//! `asinh`, `pow` and complex division; libm and numpy may round these differently
//! by an ulp (~1e-16), and a filter with poles near the unit circle amplifies a
//! coefficient change by its sensitivity (up to ~1e3 for the designs here). 1e-12
//! leaves that margin while catching any real mistake (a wrong pairing, padding or
//! initial state changes values at 1e-3 or more). The measured differences are far
//! smaller (most are exactly 0; see each assertion's message).

use super::*;
use std::f64::consts::PI;

fn x_ref(n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| ((i * 7919) % 101) as f64 / 50.0 - 1.0)
        .collect()
}

fn t_ref(n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| i as f64 * 0.01 + ((i * 37) % 11) as f64 * 1e-4)
        .collect()
}

/// Largest |got - want|, after checking the lengths.
fn max_diff(got: &[f64], want: &[f64]) -> f64 {
    assert_eq!(got.len(), want.len(), "lengths differ");
    got.iter()
        .zip(want)
        .map(|(g, w)| (g - w).abs())
        .fold(0.0, f64::max)
}

fn assert_close(what: &str, got: &[f64], want: &[f64], tol: f64) {
    let d = max_diff(got, want);
    assert!(
        d <= tol,
        "{what}: max |diff| = {d:e} > {tol:e}\n got  {got:?}\n want {want:?}"
    );
}

/// Coefficient by coefficient, relative to the larger magnitude (exact zeros must
/// stay zero).
fn assert_sos(what: &str, got: &Sos, want: &[[f64; 6]]) {
    assert_eq!(got.sections().len(), want.len(), "{what}: section count");
    for (i, (g, w)) in got.sections().iter().zip(want).enumerate() {
        for k in 0..6 {
            let scale = g[k].abs().max(w[k].abs());
            let d = (g[k] - w[k]).abs();
            assert!(
                d <= 1e-12 * scale,
                "{what}: section {i} coefficient {k}: got {}, scipy {}",
                g[k],
                w[k]
            );
        }
    }
}

// ---------------------------------------------------------------- known answers

/// Amplitude and phase (of `a·sin(ωi + φ)`) of `y` over `periods` whole periods of
/// `samples_per_period` starting at `start`, by projection on sin and cos.
fn sine_fit(y: &[f64], start: usize, samples_per_period: usize, periods: usize) -> (f64, f64) {
    let n = samples_per_period * periods;
    let w = 2.0 * PI / samples_per_period as f64;
    let (mut s, mut c) = (0.0, 0.0);
    for i in start..start + n {
        s += y[i] * (w * i as f64).sin();
        c += y[i] * (w * i as f64).cos();
    }
    let (s, c) = (2.0 * s / n as f64, 2.0 * c / n as f64);
    (s.hypot(c), c.atan2(s))
}

/// The Butterworth magnitude squared with pre-warping, which is what filtfilt gives:
/// `1 / (1 + (tan(π f / fs) / tan(π fc / fs))^(2N))`.
fn butterworth_gain2(order: usize, f: f64, fc: f64, fs: f64) -> f64 {
    let r = (PI * f / fs).tan() / (PI * fc / fs).tan();
    1.0 / (1.0 + r.powi(2 * order as i32))
}

#[test]
fn butterworth_response_is_one_over_sqrt2_at_cutoff() {
    for (order, fc, fs) in [(1, 10.0, 100.0), (4, 100.0, 5000.0), (5, 700.0, 2000.0)] {
        let sos = butterworth_lowpass(order, fc, fs).unwrap();
        let (re, im) = sos.response(fc, fs);
        assert!(
            (re.hypot(im) - 0.5f64.sqrt()).abs() < 1e-12,
            "order {order}: |H(fc)| = {}",
            re.hypot(im)
        );
        let (re, im) = sos.response(0.0, fs);
        assert!(
            (re - 1.0).abs() < 1e-12 && im.abs() < 1e-12,
            "DC gain {re} {im}"
        );
    }
}

#[test]
fn filtfilt_sine_at_cutoff_is_halved_with_zero_phase() {
    // 100 Hz at 5 kHz: 50 samples per period; 4th-order Butterworth at 100 Hz.
    let (fs, fc) = (5000.0, 100.0);
    let sos = butterworth_lowpass(4, fc, fs).unwrap();
    let x: Vec<f64> = (0..20_000)
        .map(|i| (2.0 * PI * i as f64 / 50.0).sin())
        .collect();
    let y = filtfilt(&sos, &x).unwrap();
    // Middle 200 periods, far from the edge transients.
    let (amp, phase) = sine_fit(&y, 5000, 50, 200);
    // |H(fc)|² = (1/√2)² = 1/2, i.e. -6 dB: filtfilt doubles the -3 dB.
    assert!((amp - 0.5).abs() < 1e-9, "amplitude at cut-off {amp}");
    assert!(phase.abs() < 1e-9, "phase at cut-off {phase}");
    // Above and below the cut-off, the closed form of the Butterworth response.
    for (spp, periods) in [(100, 100), (25, 400)] {
        let f = fs / spp as f64;
        let x: Vec<f64> = (0..20_000)
            .map(|i| (2.0 * PI * i as f64 / spp as f64).sin())
            .collect();
        let y = filtfilt(&sos, &x).unwrap();
        let (amp, phase) = sine_fit(&y, 5000, spp, periods);
        let want = butterworth_gain2(4, f, fc, fs);
        assert!(
            (amp - want).abs() < 1e-9,
            "{f} Hz: amplitude {amp}, expected {want}"
        );
        assert!(phase.abs() < 1e-9, "{f} Hz: phase {phase}");
    }
}

#[test]
fn filtfilt_passes_a_slow_sine_without_lag() {
    // 5 Hz through the TX40 filter (100 Hz at 5 kHz): gain 1 - 4e-11.
    let sos = butterworth_lowpass(4, 100.0, 5000.0).unwrap();
    let x: Vec<f64> = (0..10_000)
        .map(|i| (2.0 * PI * 5.0 * i as f64 / 5000.0).sin())
        .collect();
    let y = filtfilt(&sos, &x).unwrap();
    // Sample by sample, once the edge transients have died out (the steady state of
    // a constant is not that of a sloped signal: ~0.04 at the last sample, < 1e-6
    // after ~200 samples, as in scipy): a lag of one sample would leave 6e-3.
    let d = max_diff(&y[400..9600], &x[400..9600]);
    assert!(d < 1e-9, "slow sine changed by {d:e}");
}

#[test]
fn filtfilt_keeps_a_ramp_away_from_the_ends() {
    // |H|² is real and even in ω with H(0) = 1, so a zero-phase low-pass maps a ramp
    // to itself (no lag, no offset) once the edge transients have decayed.
    let sos = butterworth_lowpass(3, 40.0, 1000.0).unwrap();
    let x: Vec<f64> = (0..2000).map(|i| 0.5 + 0.01 * i as f64).collect();
    let y = filtfilt(&sos, &x).unwrap();
    assert_close("ramp through filtfilt", &y[500..1500], &x[500..1500], 1e-10);
}

#[test]
fn gradient_of_polynomials() {
    let dt = 0.01;
    let t: Vec<f64> = (0..50).map(|i| 0.3 + i as f64 * dt).collect();
    // Quadratic: central differences are exact inside; the one-sided ends are exact
    // for the secant, f'(t0) + c·dt at the start and f'(t_end) - c·dt at the end.
    let (a, b, c) = (1.5, -2.0, 3.0);
    let f: Vec<f64> = t.iter().map(|t| a + b * t + c * t * t).collect();
    let d = gradient(&f, dt).unwrap();
    let n = t.len();
    for i in 1..n - 1 {
        let exact = b + 2.0 * c * t[i];
        assert!((d[i] - exact).abs() < 1e-10, "row {i}: {} vs {exact}", d[i]);
    }
    assert!((d[0] - (b + 2.0 * c * t[0] + c * dt)).abs() < 1e-10);
    assert!((d[n - 1] - (b + 2.0 * c * t[n - 1] - c * dt)).abs() < 1e-10);
    // Twice: velocity then acceleration; 2c inside (away from the ends' influence).
    let dd = gradient(&d, dt).unwrap();
    for (i, v) in dd.iter().enumerate().take(n - 2).skip(2) {
        assert!((v - 2.0 * c).abs() < 1e-8, "row {i}: {v}");
    }
    // Cubic t³: central difference = 3t² + dt² exactly (the truncation term f'''dt²/6).
    let f: Vec<f64> = t.iter().map(|t| t * t * t).collect();
    let d = gradient(&f, dt).unwrap();
    for i in 1..n - 1 {
        let exact = 3.0 * t[i] * t[i] + dt * dt;
        assert!((d[i] - exact).abs() < 1e-10, "row {i}: {} vs {exact}", d[i]);
    }
}

#[test]
fn five_point_is_exact_for_a_quartic_and_fourth_order_on_a_sine() {
    let dt = 0.01;
    let t: Vec<f64> = (0..60).map(|i| 0.3 + i as f64 * dt).collect();
    let n = t.len();
    // Quartic: the five-point stencil is exact from the third to the third-to-last
    // sample; the second and second-to-last are three-point differences, the ends
    // numpy's one-sided differences (both as `gradient`).
    let p = |t: f64| 0.5 - 1.2 * t + 0.8 * t * t - 2.0 * t.powi(3) + 1.5 * t.powi(4);
    let dp = |t: f64| -1.2 + 1.6 * t - 6.0 * t * t + 6.0 * t.powi(3);
    let f: Vec<f64> = t.iter().map(|&t| p(t)).collect();
    let d = five_point(&f, dt).unwrap();
    for i in 2..n - 2 {
        assert!(
            (d[i] - dp(t[i])).abs() < 1e-10,
            "row {i}: {} vs {}",
            d[i],
            dp(t[i])
        );
    }
    let g = gradient(&f, dt).unwrap();
    for i in [0, 1, n - 2, n - 1] {
        assert_eq!(d[i], g[i], "row {i}");
    }
    // A sine of angular frequency w: relative error (w dt)^4 / 30, against
    // (w dt)^2 / 6 for numpy's gradient.
    let (w, dt) = (2.0 * PI * 2.0, 0.002);
    let x: Vec<f64> = (0..2000).map(|i| (w * i as f64 * dt).sin()).collect();
    let exact = |i: usize| w * (w * i as f64 * dt).cos();
    let worst = |d: &[f64]| {
        (10..d.len() - 10)
            .map(|i| (d[i] - exact(i)).abs() / w)
            .fold(0.0f64, f64::max)
    };
    let e4 = worst(&five_point(&x, dt).unwrap());
    let e2 = worst(&gradient(&x, dt).unwrap());
    let wh = w * dt;
    assert!((e4 / (wh.powi(4) / 30.0) - 1.0).abs() < 0.01, "{e4:e}");
    assert!((e2 / (wh * wh / 6.0) - 1.0).abs() < 0.01, "{e2:e}");
    // The errors of `gradient`: too short, a bad step, a non-finite sample.
    assert!(five_point(&[1.0], dt).is_err());
    assert!(five_point(&x, 0.0).is_err());
    assert!(five_point(&[0.0, f64::NAN, 1.0], dt).is_err());
    // Columns: each column as alone.
    let two: Vec<f64> = f.iter().chain(&x[..n]).copied().collect();
    let c = five_point_columns(&two, n, 0.01).unwrap();
    assert_eq!(&c[..n], &d[..]);
    assert_eq!(&c[n..], &five_point(&x[..n], 0.01).unwrap()[..]);
}

#[test]
fn gradient_nonuniform_is_exact_for_a_quadratic() {
    let t = t_ref(30);
    let (b, c) = (0.7, -4.0);
    let f: Vec<f64> = t.iter().map(|t| 2.0 + b * t + c * t * t).collect();
    let d = gradient_nonuniform(&f, &t).unwrap();
    for i in 1..t.len() - 1 {
        let exact = b + 2.0 * c * t[i];
        assert!((d[i] - exact).abs() < 1e-9, "row {i}: {} vs {exact}", d[i]);
    }
    // Evenly spaced stamps reduce to `gradient` bit for bit, as in numpy.
    let t: Vec<f64> = (0..10).map(|i| i as f64 * 0.25).collect();
    let x = x_ref(10);
    assert_eq!(
        gradient_nonuniform(&x, &t).unwrap(),
        gradient(&x, 0.25).unwrap()
    );
}

/// Chebyshev I magnitude squared: `1 / (1 + ε² T_N(r)²)`, `r = tan(πf/fs)/tan(πfc/fs)`.
fn cheby1_gain2(order: usize, ripple_db: f64, r: f64) -> f64 {
    let eps2 = 10f64.powf(0.1 * ripple_db) - 1.0;
    let t = (order as f64 * r.acos()).cos();
    1.0 / (1.0 + eps2 * t * t)
}

#[test]
fn decimation_of_a_slow_sine_keeps_it() {
    // 2 Hz at 1 kHz, decimated by 10: the output is the sine at every 10th sample,
    // scaled by the anti-aliasing filter's |H|² (Chebyshev pass band: ≈ -0.1 dB).
    let (fs, f, q) = (1000.0, 2.0, 10);
    let x: Vec<f64> = (0..5000)
        .map(|i| (2.0 * PI * f * i as f64 / fs).sin())
        .collect();
    let y = decimate(&x, q).unwrap();
    assert_eq!(y.len(), 500);
    let r = (PI * f / fs).tan() / (PI * 0.8 / q as f64 / 2.0).tan();
    let g = cheby1_gain2(8, 0.05, r);
    // Inside the pass band's ripple, doubled by the zero-phase pass: [-0.1 dB, 0 dB].
    assert!((0.98855..=1.0).contains(&g), "expected gain {g}");
    // Away from the ends: this filter's slowest pole (|p| = 0.982) needs ~1500
    // samples for the edge transient to fall below 1e-9.
    for k in 150..350 {
        let want = g * x[k * q];
        assert!((y[k] - want).abs() < 1e-9, "sample {k}: {} vs {want}", y[k]);
    }
    // A sine above the new Nyquist (60 Hz, new Nyquist 50 Hz) is removed, not aliased.
    let x: Vec<f64> = (0..5000)
        .map(|i| (2.0 * PI * 60.0 * i as f64 / fs).sin())
        .collect();
    let y = decimate(&x, q).unwrap();
    let worst = y[150..350].iter().fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(worst < 1e-3, "60 Hz leaks {worst}");
}

#[test]
fn chebyshev_response_matches_closed_form() {
    let sos = decimation_filter(10).unwrap();
    for f in [0.0, 0.01, 0.02, 0.035, 0.039] {
        // Frequencies as fractions of fs = 1; cut-off 0.04 (0.08 of Nyquist).
        let (re, im) = sos.response(f, 1.0);
        let r = (PI * f).tan() / (PI * 0.04).tan();
        let want = cheby1_gain2(8, 0.05, r).sqrt();
        assert!(
            (re.hypot(im) - want).abs() < 1e-10,
            "f = {f}: {} vs {want}",
            re.hypot(im)
        );
    }
}

#[test]
fn medfilt_removes_a_spike_and_keeps_a_step() {
    let mut x = vec![1.0; 20];
    for v in &mut x[10..] {
        *v = 3.0;
    }
    x[5] = 50.0;
    let y = medfilt(&x, 5).unwrap();
    // Zero padding pulls the first two samples down (median of 0, 0, 1, 1, 1 = 1;
    // of 0, 0, 3, 3, 3 at the end = 3: the data dominates), the spike is gone and the
    // step stays sharp.
    let want = [
        1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 3.0, 3.0, 3.0, 3.0, 3.0, 3.0, 3.0, 3.0,
        3.0, 3.0,
    ];
    assert_eq!(y, want);
    // A kernel of 1 is the identity.
    assert_eq!(medfilt(&x, 1).unwrap(), x);
}

#[test]
fn moving_mask_per_joint_and_all_joints() {
    // Two joints, 6 rows, column-major.
    let dq = [
        0.0, 0.2, -0.3, 0.05, -0.1, 0.5, // joint 0
        1.0, -1.0, 0.01, 2.0, -2.0, 0.0, // joint 1
    ];
    let m = moving_mask(&dq, 6, &[0.1, 0.5]).unwrap();
    assert_eq!((m.n_rows(), m.n_joints()), (6, 2));
    // |dq| = 0.1 exactly is not above the threshold.
    assert_eq!(m.rows(0).unwrap(), vec![1, 2, 5]);
    assert_eq!(m.rows(1).unwrap(), vec![0, 1, 3, 4]);
    assert_eq!(m.joint(1).unwrap(), &[true, true, false, true, true, false]);
    assert_eq!(
        m.all_joints(),
        vec![false, true, false, false, false, false]
    );
    assert_eq!(m.rows_all_joints(), vec![1]);
    assert_eq!(m.joint(2), None);
    assert_eq!(m.rows(2), None);
}

#[test]
fn keep_every_and_column_variants() {
    let x: Vec<usize> = (0..10).collect();
    assert_eq!(keep_every(&x, 3).unwrap(), vec![0, 3, 6, 9]);
    assert_eq!(keep_every(&x, 1).unwrap(), x);
    assert_eq!(keep_every(&x, 20).unwrap(), vec![0]);

    // Column variants agree with the 1-D functions column by column.
    let n = 100;
    let a = x_ref(n);
    let b: Vec<f64> = a.iter().map(|v| 2.0 * v + 0.3).collect();
    let data: Vec<f64> = a.iter().chain(&b).copied().collect();
    let sos = butterworth_lowpass(4, 0.2, 2.0).unwrap();
    let cols = filtfilt_columns(&sos, &data, n).unwrap();
    assert_eq!(cols[..n], filtfilt(&sos, &a).unwrap()[..]);
    assert_eq!(cols[n..], filtfilt(&sos, &b).unwrap()[..]);
    let cols = medfilt_columns(&data, n, 5).unwrap();
    assert_eq!(cols[n..], medfilt(&b, 5).unwrap()[..]);
    let cols = gradient_columns(&data, n, 0.1).unwrap();
    assert_eq!(cols[n..], gradient(&b, 0.1).unwrap()[..]);
    let cols = decimate_columns(&data, n, 3).unwrap();
    assert_eq!(cols.len(), 2 * 34);
    assert_eq!(cols[..34], decimate(&a, 3).unwrap()[..]);
    assert_eq!(cols[34..], decimate(&b, 3).unwrap()[..]);
}

// ------------------------------------------------------- cross-checks vs scipy

#[test]
fn butterworth_designs_match_scipy() {
    // signal.butter(N, c, fs=fs, output='sos') for (N, c, fs) as listed; the cases
    // cover even and odd orders and the three pole-zero pairings scipy produces
    // (real pole with zeros {-1,-1} or {-1,0}; high cut-offs).
    type Case = (usize, f64, f64, &'static [[f64; 6]]);
    let cases: &[Case] = &[
        (
            4,
            100.0,
            5000.0,
            &[
                [
                    1.32937288987529e-05,
                    2.65874577975058e-05,
                    1.32937288987529e-05,
                    1.0,
                    -1.778313488139435,
                    0.7924474718329468,
                ],
                [1.0, 2.0, 1.0, 1.0, -1.8934156010225003, 0.9084644129492953],
            ],
        ),
        (
            1,
            0.1,
            2.0,
            &[[
                0.13672873599731955,
                0.13672873599731955,
                0.0,
                1.0,
                -0.726542528005361,
                0.0,
            ]],
        ),
        (
            2,
            25.0,
            5000.0,
            &[[
                0.00024135904904198078,
                0.00048271809808396156,
                0.00024135904904198078,
                1.0,
                -1.9555782403150352,
                0.9565436765112031,
            ]],
        ),
        (
            3,
            0.1,
            2.0,
            &[
                [
                    0.00289819463372143,
                    0.00579638926744286,
                    0.00289819463372143,
                    1.0,
                    -0.726542528005361,
                    0.0,
                ],
                [1.0, 1.0, 0.0, 1.0, -1.647552215703991, 0.7323389172728038],
            ],
        ),
        (
            3,
            0.95,
            2.0,
            &[
                [
                    0.8544972316025422,
                    0.8544972316025422,
                    0.0,
                    1.0,
                    0.8540806854634665,
                    0.0,
                ],
                [1.0, 2.0, 1.0, 1.0, 1.8320767110846767, 0.854913777741618],
            ],
        ),
        (
            5,
            0.7,
            2.0,
            &[
                [
                    0.20188501386988636,
                    0.4037700277397727,
                    0.20188501386988636,
                    1.0,
                    0.3249196962329063,
                    0.0,
                ],
                [1.0, 2.0, 1.0, 1.0, 0.7105255165406027, 0.20881821000002898],
                [1.0, 1.0, 0.0, 1.0, 0.9404564036679569, 0.6],
            ],
        ),
        (
            6,
            0.25,
            2.0,
            &[
                [
                    0.0010516467963076104,
                    0.002103293592615221,
                    0.0010516467963076104,
                    1.0,
                    -0.8402869216513267,
                    0.18834516088404457,
                ],
                [1.0, 2.0, 1.0, 1.0, -0.9428090415820632, 0.3333333333333332],
                [1.0, 2.0, 1.0, 1.0, -1.195433962890738, 0.6905989232414966],
            ],
        ),
        (
            7,
            0.97,
            2.0,
            &[
                [
                    0.8090668623586003,
                    0.8090668623586003,
                    0.0,
                    1.0,
                    0.9099299881777374,
                    0.0,
                ],
                [1.0, 2.0, 1.0, 1.0, 1.8354947850105765, 0.843677089192905],
                [1.0, 2.0, 1.0, 1.0, 1.88076874428097, 0.889152871595303],
                [1.0, 2.0, 1.0, 1.0, 1.950282918532683, 0.9589769274785825],
            ],
        ),
        (
            5,
            1000.0,
            2200.0,
            &[
                [
                    0.6287234496359005,
                    0.6287234496359005,
                    0.0,
                    1.0,
                    0.7485906232880384,
                    0.0,
                ],
                [1.0, 2.0, 1.0, 1.0, 1.5627857712353448, 0.6287620797765602],
                [1.0, 2.0, 1.0, 1.0, 1.7652987747535247, 0.8398245983016256],
            ],
        ),
    ];
    for &(order, c, fs, want) in cases {
        let sos = butterworth_lowpass(order, c, fs).unwrap();
        assert_sos(&format!("butter({order}, {c}, fs={fs})"), &sos, want);
    }
}

#[test]
fn chebyshev_designs_match_scipy() {
    // signal.cheby1(N, rp, Wn, output='sos') for (N, rp, Wn) = (8, 0.05, 0.08),
    // (8, 0.05, 0.4), (8, 0.05, 0.8/3) -- the decimate filters for q = 10, 2, 3 --
    // and (5, 0.5, 0.3) for an odd order.
    type Case = (usize, f64, f64, &'static [[f64; 6]]);
    let cases: &[Case] = &[
        (
            8,
            0.05,
            0.08,
            &[
                [
                    3.5863243209995223e-09,
                    7.172648641999045e-09,
                    3.5863243209995223e-09,
                    1.0,
                    -1.8204968644767618,
                    0.8308597403796137,
                ],
                [1.0, 2.0, 1.0, 1.0, -1.8289505620176847, 0.8553173710387741],
                [1.0, 2.0, 1.0, 1.0, -1.8517334482627625, 0.9015161055713813],
                [1.0, 2.0, 1.0, 1.0, -1.8965395961864169, 0.9644245584642932],
            ],
        ),
        (
            8,
            0.05,
            0.4,
            &[
                [
                    0.0006987370772841416,
                    0.0013974741545682832,
                    0.0006987370772841416,
                    1.0,
                    -1.114073993825653,
                    0.3449050495101952,
                ],
                [1.0, 2.0, 1.0, 1.0, -0.9041485111595571, 0.46493932846002783],
                [1.0, 2.0, 1.0, 1.0, -0.644955463426733, 0.6531897527032341],
                [1.0, 2.0, 1.0, 1.0, -0.495922536202865, 0.8743920302347641],
            ],
        ),
        (
            8,
            0.05,
            0.8 / 3.0,
            &[
                [
                    3.479954739908498e-05,
                    6.959909479816996e-05,
                    3.479954739908498e-05,
                    1.0,
                    -1.416907422639627,
                    0.5204552955670066,
                ],
                [1.0, 2.0, 1.0, 1.0, -1.3342748248687593, 0.594631953081447],
                [1.0, 2.0, 1.0, 1.0, -1.237675162600336, 0.7259326611233617],
                [1.0, 2.0, 1.0, 1.0, -1.2180861262950025, 0.8987833581253264],
            ],
        ),
        (
            5,
            0.5,
            0.3,
            &[
                [
                    0.0026366397170769925,
                    0.005273279434153985,
                    0.0026366397170769925,
                    1.0,
                    -0.6883178383624508,
                    0.0,
                ],
                [1.0, 2.0, 1.0, 1.0, -1.2319631383807157, 0.5800204327943559],
                [1.0, 1.0, 0.0, 1.0, -1.0572560265906805, 0.8350025545285296],
            ],
        ),
    ];
    for &(order, rp, wn, want) in cases {
        // Wn as a fraction of Nyquist = cut-off in Hz at fs = 2 Hz.
        let sos = chebyshev1_lowpass(order, rp, wn, 2.0).unwrap();
        assert_sos(&format!("cheby1({order}, {rp}, {wn})"), &sos, want);
    }
    assert_sos(
        "decimation_filter(10)",
        &decimation_filter(10).unwrap(),
        cases[0].3,
    );
    assert_sos(
        "decimation_filter(3)",
        &decimation_filter(3).unwrap(),
        cases[2].3,
    );
}

#[test]
fn steady_state_and_padlen_match_scipy() {
    // signal.sosfilt_zi(signal.butter(4, 100.0, fs=5000.0, output='sos'))
    let zi = butterworth_lowpass(4, 100.0, 5000.0)
        .unwrap()
        .steady_state();
    let want = [
        [0.0037489092527999575, -0.0029680545124707645],
        [0.9962377970183018, -0.904702209967597],
    ];
    assert_close(
        "zi butter(4)",
        zi.as_flattened(),
        want.as_flattened(),
        1e-12,
    );
    // signal.sosfilt_zi(signal.butter(3, 0.95, output='sos'))
    let zi = butterworth_lowpass(3, 0.95, 2.0).unwrap().steady_state();
    let want = [
        [0.06725039060403143, 0.0],
        [0.0782523777934263, 0.06683384446495565],
    ];
    assert_close(
        "zi butter(3)",
        zi.as_flattened(),
        want.as_flattened(),
        1e-12,
    );
    // sosfiltfilt's default padlen 3*ntaps: 15 for 2 full sections, 12 for butter(3)
    // (one first-order section), 6 for butter(1), 27 for the decimation filter.
    assert_eq!(butterworth_lowpass(4, 0.2, 2.0).unwrap().padlen(), 15);
    assert_eq!(butterworth_lowpass(3, 0.2, 2.0).unwrap().padlen(), 12);
    assert_eq!(butterworth_lowpass(1, 0.2, 2.0).unwrap().padlen(), 6);
    assert_eq!(decimation_filter(10).unwrap().padlen(), 27);
}

#[test]
fn filtfilt_matches_scipy() {
    let x = x_ref(48);
    // signal.sosfiltfilt(signal.butter(4, 0.2, output='sos'), x_ref(48))
    let want_4 = [
        -1.0064512425131302,
        -0.6470619643200335,
        -0.34295606755972,
        -0.1321366515001844,
        -0.02255980549703655,
        0.00409390136503612,
        -0.02024193247338016,
        -0.06324407076514361,
        -0.10050186434166028,
        -0.11849071963657921,
        -0.11430512230421945,
        -0.09336346080007762,
        -0.06518862308256498,
        -0.03833651793031241,
        -0.017043512108872345,
        -0.0013410085808381348,
        0.01051709701329826,
        0.02012909912569224,
        0.028816456694984657,
        0.03800822893374129,
        0.04859542513171107,
        0.059841888376161514,
        0.06973167622760458,
        0.07708598408207427,
        0.08339601681076617,
        0.09235696325308757,
        0.10757219635010015,
        0.1305824691169008,
        0.16023657231762856,
        0.19238190081676496,
        0.2190321498067408,
        0.22839849393576497,
        0.2080743377242019,
        0.15126543629904854,
        0.06252689892431693,
        -0.04119222370264495,
        -0.13551458329269614,
        -0.19716761368704033,
        -0.21182877488585866,
        -0.1781387809311655,
        -0.10778843388524909,
        -0.02385440860873571,
        0.04133932949486249,
        0.050479684322700086,
        -0.029844369120526626,
        -0.21646157138299155,
        -0.4988632379504482,
        -0.8375853659271191,
    ];
    // signal.sosfiltfilt(signal.butter(3, 0.95, output='sos'), x_ref(48))
    let want_3 = [
        -1.0183346772164017,
        -0.16364386905842954,
        0.6255985443293703,
        -0.5475509848372462,
        0.24950462011935834,
        -0.931438870367351,
        -0.12668964534895827,
        0.7049388605113127,
        -0.5033683433743418,
        0.32202648230742864,
        -0.8809425484406699,
        -0.05987398765722729,
        0.7604269053448134,
        -0.4407218657594571,
        0.3807550387508988,
        -0.8205065335053192,
        -5.896263293009296e-05,
        0.8209843368624811,
        -0.38230739939246117,
        0.4440482368971487,
        -0.7662013855938532,
        0.06873524435622669,
        0.8684012457255459,
        -0.3052670230167067,
        0.48191719042270553,
        -0.6783959211434731,
        0.09473633812248772,
        0.9690326832516233,
        -0.29287524243046004,
        0.5967375264406531,
        -0.6805421651158835,
        0.22419028671926788,
        0.9524286681811822,
        -0.14942171790482636,
        0.5668764418211123,
        -0.5248491634050055,
        0.18335956950301036,
        -0.9023922077439164,
        -0.1980951685086712,
        0.7381569104856275,
        -0.5778408548591732,
        0.35717058325375883,
        -0.9561333620223833,
        -0.025323842200106084,
        0.687290281517131,
        -0.40988169681539827,
        0.3132297621542933,
        -0.7974755348635796,
    ];
    // signal.sosfiltfilt(signal.butter(1, 0.3, output='sos'), x_ref(48))
    let want_1 = [
        -0.9998104242891975,
        -0.39569542435282706,
        -0.09411552404507677,
        -0.11389379858695609,
        -0.21627670545458882,
        -0.2783722265186928,
        -0.12078112605639449,
        0.03571436447350553,
        -0.03120469242152921,
        -0.14890456797154872,
        -0.21597687384719794,
        -0.060002828794253324,
        0.0959672485827249,
        0.028877474604036883,
        -0.0888778702938974,
        -0.15596819926846317,
        -1.0322253093941747e-08,
        0.15596816414593143,
        0.08887777143036357,
        -0.028877775874884964,
        -0.09596817482435285,
        0.0599999784323432,
        0.21596810143817413,
        0.14887756930614948,
        0.031121599084367936,
        -0.035970099465805955,
        0.11999405468185866,
        0.2759498699070744,
        0.20882145838996397,
        0.09094890743062534,
        0.02349841027097247,
        0.17835829584743873,
        0.3309155218712229,
        0.2533273283194937,
        0.10326287838984803,
        -0.06326409626110169,
        -0.21333025438090575,
        -0.290924260225991,
        -0.13838510294021533,
        0.016419114183235738,
        -0.05120273189663688,
        -0.16960264679294107,
        -0.23835411962693365,
        -0.08739357414959546,
        0.053196720319077156,
        -0.06121085313692065,
        -0.3245901126258026,
        -0.839863044771771,
    ];
    for (order, c, want) in [
        (4, 0.2, &want_4[..]),
        (3, 0.95, &want_3[..]),
        (1, 0.3, &want_1[..]),
    ] {
        let sos = butterworth_lowpass(order, c, 2.0).unwrap();
        assert_close(
            &format!("sosfiltfilt butter({order}, {c})"),
            &filtfilt(&sos, &x).unwrap(),
            want,
            1e-12,
        );
    }
    // The same with scipy's own coefficients, to check filtfilt apart from the design:
    // signal.butter(4, 0.2, output='sos'), each coefficient printed with repr.
    let scipy_sos = Sos::new(vec![
        [
            0.004824343357716228,
            0.009648686715432456,
            0.004824343357716228,
            1.0,
            -1.0485995763626117,
            0.2961403575616696,
        ],
        [1.0, 2.0, 1.0, 1.0, -1.3209134308194264, 0.6327387928852766],
    ])
    .unwrap();
    assert_close(
        "sosfiltfilt with scipy's sos",
        &filtfilt(&scipy_sos, &x).unwrap(),
        &want_4,
        1e-12,
    );
}

#[test]
fn sosfilt_matches_scipy() {
    // signal.sosfilt(signal.butter(4, 0.2, output='sos'), x_ref(48))
    let want = [
        -0.004824343357716228,
        -0.0315970995724747,
        -0.09303827140419993,
        -0.16728711750536232,
        -0.21284449550207765,
        -0.21368636876017916,
        -0.1917228311485052,
        -0.17678776781743868,
        -0.17000417186289107,
        -0.15059846649598863,
        -0.11359840978574674,
        -0.08114097594913608,
        -0.0755757777178874,
        -0.08753912843354072,
        -0.08689605006738943,
        -0.06282247820993489,
        -0.03559405241834968,
        -0.028782820846555833,
        -0.035811200190282305,
        -0.029450645404605524,
        -0.0009549482510311964,
        0.02849284924476774,
        0.03543547639322801,
        0.02717536490782614,
        0.03182534548637181,
        0.05884074233778305,
        0.08741551179478214,
        0.09414160330172466,
        0.08614788957205835,
        0.09128678951197129,
        0.11877946072969198,
        0.14767531910363355,
        0.1545235564820561,
        0.14648802425135027,
        0.15149440052206653,
        0.17883848025563903,
        0.20762191525252718,
        0.20467049716705776,
        0.14430729741292977,
        0.02841780084521954,
        -0.10044079083067983,
        -0.18614637388960398,
        -0.2068842269317372,
        -0.18655450086759132,
        -0.16156188511905542,
        -0.14062681820880713,
        -0.1089571040398209,
        -0.06473016341036439,
    ];
    let sos = butterworth_lowpass(4, 0.2, 2.0).unwrap();
    assert_close("sosfilt", &sosfilt(&sos, &x_ref(48)).unwrap(), &want, 1e-12);
}

#[test]
fn medfilt_matches_scipy() {
    // signal.medfilt(x_ref(20), 5)
    let want_5 = [
        0.0,
        -0.18000000000000005,
        -0.18000000000000005,
        -0.18000000000000005,
        -0.12,
        -0.12,
        -0.12,
        -0.12,
        -0.12,
        -0.06000000000000005,
        -0.06000000000000005,
        -0.06000000000000005,
        -0.06000000000000005,
        -0.06000000000000005,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
    ];
    // signal.medfilt(x_ref(20), 3)
    let want_3 = [
        -0.18000000000000005,
        -0.18000000000000005,
        -0.18000000000000005,
        0.26,
        -0.56,
        -0.12,
        -0.12,
        -0.12,
        0.32000000000000006,
        -0.5,
        -0.06000000000000005,
        -0.06000000000000005,
        -0.06000000000000005,
        0.3799999999999999,
        -0.43999999999999995,
        0.0,
        0.0,
        0.0,
        0.43999999999999995,
        0.0,
    ];
    // A median only selects: the results are the very same numbers.
    assert_eq!(medfilt(&x_ref(20), 5).unwrap(), want_5);
    assert_eq!(medfilt(&x_ref(20), 3).unwrap(), want_3);
    // Kernel longer than the signal (scipy warns, zero-pads):
    // signal.medfilt(x_ref(4) + 2.0, 5)
    let x: Vec<f64> = x_ref(4).iter().map(|v| v + 2.0).collect();
    assert_eq!(medfilt(&x, 5).unwrap(), [1.0, 1.44, 1.44, 1.44]);
    // signal.medfilt(x_ref(4) - 3.0, 5): all negative, the padding zeros rank last.
    let x: Vec<f64> = x_ref(4).iter().map(|v| v - 3.0).collect();
    assert_eq!(
        medfilt(&x, 5).unwrap(),
        [-2.3600000000000003, -3.18, -3.18, -2.3600000000000003]
    );
    // signal.medfilt(x_ref(6), 9) is all zeros; so is any longer kernel, which costs
    // no more than the signal (the padding is counted, not stored).
    assert_eq!(medfilt(&x_ref(6), 9).unwrap(), [0.0; 6]);
    assert_eq!(medfilt(&x_ref(6), usize::MAX).unwrap(), [0.0; 6]);
    assert_eq!(medfilt(&[], 5).unwrap(), Vec::<f64>::new());
}

#[test]
fn gradient_matches_numpy() {
    // np.gradient(x_ref(12), 0.01)
    let want = [
        82.0,
        82.0,
        -19.0,
        -18.999999999999993,
        -18.999999999999993,
        -19.0,
        82.0,
        -19.0,
        -18.999999999999993,
        -19.0,
        -19.000000000000007,
        82.0,
    ];
    // Same operations in the same order: bit-identical.
    assert_eq!(gradient(&x_ref(12), 0.01).unwrap(), want);
    // np.gradient(x_ref(12), t_ref(12))
    let want = [
        78.84615384615384,
        78.84615384615384,
        -30.896764116839446,
        -30.896764116839474,
        -18.269230769230795,
        -7.923232272339816,
        83.7694658924395,
        -18.26923076923096,
        -7.923232272339806,
        -7.923232272339533,
        -7.923232272339538,
        88.17204301075279,
    ];
    assert_eq!(gradient_nonuniform(&x_ref(12), &t_ref(12)).unwrap(), want);
}

#[test]
fn decimate_matches_scipy() {
    // signal.decimate(x_ref(100), 3)
    let want_3 = [
        -0.9993494381217355,
        0.06806946326988143,
        -0.20098808178125963,
        -0.05969432512361671,
        -0.02151035071965103,
        -0.05153084721878288,
        0.08254958913957301,
        0.004425868640481502,
        0.14719871933941076,
        0.08835838917662717,
        0.19273139984025095,
        0.22854265572994728,
        -0.1901874632127996,
        -0.14922230494366884,
        -0.056772142136522756,
        -0.09415352594358267,
        0.011969524149018116,
        -0.0050219795690556795,
        0.05671025938156771,
        0.10469845477568497,
        0.08162911509816118,
        0.23417520674805578,
        0.07620406086430304,
        -0.25077817333053065,
        -0.12277411432215046,
        -0.07637396283620579,
        -0.11153387707219888,
        0.03200096859206109,
        -0.042952929406458444,
        0.08257631735919474,
        0.08891850369824292,
        0.04594493945158874,
        0.3601830213305911,
        -0.6150633375993568,
    ];
    // signal.decimate(x_ref(100), 10)
    let want_10 = [
        -1.0051828059660937,
        0.08662605957046086,
        -0.0006190504912637305,
        0.1617556633789969,
        -0.08635022347074024,
        -0.027377723379202187,
        0.19260158690280196,
        -0.16252280165492103,
        0.036589646533773654,
        0.003159019645545892,
    ];
    assert_close(
        "decimate q=3",
        &decimate(&x_ref(100), 3).unwrap(),
        &want_3,
        1e-12,
    );
    assert_close(
        "decimate q=10",
        &decimate(&x_ref(100), 10).unwrap(),
        &want_10,
        1e-12,
    );
}

// ---------------------------------------------------------------- error paths

#[test]
fn bad_designs_are_errors() {
    let e = butterworth_lowpass(4, 2500.0, 5000.0).unwrap_err();
    assert!(matches!(e, SignalError::CutoffAboveNyquist { .. }));
    assert_eq!(
        e.to_string(),
        "cut-off frequency 2500 Hz must be below the Nyquist frequency 2500 Hz (half the sample rate 5000 Hz)"
    );
    assert!(matches!(
        butterworth_lowpass(4, 3000.0, 5000.0),
        Err(SignalError::CutoffAboveNyquist { .. })
    ));
    assert_eq!(
        butterworth_lowpass(0, 100.0, 5000.0)
            .unwrap_err()
            .to_string(),
        "filter order must be between 1 and 64, got 0"
    );
    assert!(matches!(
        butterworth_lowpass(65, 100.0, 5000.0),
        Err(SignalError::BadOrder(65))
    ));
    assert_eq!(
        butterworth_lowpass(4, f64::NAN, 5000.0)
            .unwrap_err()
            .to_string(),
        "cut-off frequency must be a finite number, got NaN"
    );
    assert_eq!(
        butterworth_lowpass(4, 100.0, f64::INFINITY)
            .unwrap_err()
            .to_string(),
        "sample rate must be a finite number, got inf"
    );
    assert_eq!(
        butterworth_lowpass(4, 0.0, 5000.0).unwrap_err().to_string(),
        "cut-off frequency must be greater than 0, got 0"
    );
    assert!(matches!(
        butterworth_lowpass(4, 100.0, -5000.0),
        Err(SignalError::NotPositive {
            what: "sample rate",
            ..
        })
    ));
    assert!(matches!(
        chebyshev1_lowpass(8, -0.05, 0.1, 2.0),
        Err(SignalError::BadRipple(_))
    ));
    assert!(matches!(
        decimation_filter(0),
        Err(SignalError::ZeroFactor { .. })
    ));
    assert!(matches!(
        Sos::new(vec![[1.0, 0.0, 0.0, 2.0, 0.0, 0.0]]),
        Err(SignalError::BadSection { section: 0, .. })
    ));
    assert!(Sos::new(vec![]).is_err());
    assert!(Sos::new(vec![[1.0, 0.0, 0.0, 1.0, f64::NAN, 0.0]]).is_err());
}

#[test]
fn short_and_bad_signals_are_errors() {
    let sos = butterworth_lowpass(4, 100.0, 5000.0).unwrap();
    let e = filtfilt(&sos, &[1.0; 15]).unwrap_err();
    assert_eq!(
        e,
        SignalError::FiltfiltTooShort {
            len: 15,
            padlen: 15
        }
    );
    assert_eq!(
        e.to_string(),
        "signal has 15 samples; zero-phase filtering with this filter pads 15 samples at each end and needs at least 16 samples"
    );
    // One more sample is enough (scipy: length must be > padlen).
    assert!(filtfilt(&sos, &[1.0; 16]).is_ok());
    assert!(filtfilt(&sos, &[]).is_err());
    // Decimation filter: padlen 27.
    assert_eq!(
        decimate(&[0.0; 27], 10).unwrap_err(),
        SignalError::FiltfiltTooShort {
            len: 27,
            padlen: 27
        }
    );
    assert!(matches!(
        decimate(&[0.0; 40], 0),
        Err(SignalError::ZeroFactor { .. })
    ));
    assert!(keep_every(&[1.0], 0).is_err());

    let mut x = vec![0.0; 40];
    x[7] = f64::NAN;
    assert_eq!(
        filtfilt(&sos, &x).unwrap_err().to_string(),
        "sample 7 is NaN; samples must be finite"
    );
    let mut data = vec![0.0; 120];
    data[2 * 40 + 7] = f64::NEG_INFINITY;
    assert_eq!(
        filtfilt_columns(&sos, &data, 40).unwrap_err().to_string(),
        "column 2: sample 7 is -inf; samples must be finite"
    );
    assert_eq!(
        filtfilt_columns(&sos, &data, 50).unwrap_err(),
        SignalError::BadShape {
            len: 120,
            n_rows: 50
        }
    );
    assert!(medfilt(&x, 3).is_err());
    assert_eq!(
        medfilt(&[1.0, 2.0], 4).unwrap_err().to_string(),
        "median filter kernel size must be odd, got 4"
    );
    assert!(matches!(
        medfilt(&[1.0], 0),
        Err(SignalError::EvenKernel(0))
    ));

    assert_eq!(
        gradient(&[1.0], 0.1).unwrap_err().to_string(),
        "signal has 1 samples; numerical differentiation needs at least 2"
    );
    assert!(matches!(
        gradient(&[1.0, 2.0], 0.0),
        Err(SignalError::NotPositive { .. })
    ));
    assert!(matches!(
        gradient(&[1.0, 2.0], f64::NAN),
        Err(SignalError::NotFinite { .. })
    ));
    assert_eq!(
        gradient_nonuniform(&[1.0, 2.0, 3.0], &[0.0, 0.1, 0.1])
            .unwrap_err()
            .to_string(),
        "time stamps must increase strictly: t[2] = 0.1 follows t[1] = 0.1"
    );
    assert!(matches!(
        gradient_nonuniform(&[1.0, 2.0, 3.0], &[0.0, 0.1]),
        Err(SignalError::LengthMismatch { .. })
    ));
    assert!(matches!(
        gradient_nonuniform(&[1.0, 2.0], &[0.0, f64::NAN]),
        Err(SignalError::NonFiniteTime { index: 1, .. })
    ));

    let dq = [0.1, 0.2, 0.3, 0.4];
    assert_eq!(
        moving_mask(&dq, 2, &[0.1]).unwrap_err().to_string(),
        "expected one velocity threshold per joint (2), got 1"
    );
    assert_eq!(
        moving_mask(&dq, 2, &[0.1, -1.0]).unwrap_err().to_string(),
        "velocity threshold of joint 1 is -1; it must be finite and >= 0"
    );
    assert_eq!(
        moving_mask(&[0.1, f64::NAN], 1, &[0.1, 0.1])
            .unwrap_err()
            .to_string(),
        "column 1: sample 0 is NaN; samples must be finite"
    );
    assert!(moving_mask(&dq, 3, &[0.1]).is_err());

    // Into the runtime's error, as the CLI shows it.
    let e: crate::Error = SignalError::BadOrder(0).into();
    assert_eq!(
        e.to_string(),
        "filter order must be between 1 and 64, got 0"
    );
}

// ------------------------------------------------- the TX40 record, end to end

/// `models/staubli_tx40/pos_read_data.csv`: 45 000 rows x 6 motor positions at 5 kHz,
/// returned column-major.
fn tx40_positions() -> (Vec<f64>, usize) {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../models/staubli_tx40/pos_read_data.csv"
    );
    let text = std::fs::read_to_string(path).expect("shipped TX40 data");
    let rows: Vec<Vec<f64>> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|v| v.trim().parse().unwrap()).collect())
        .collect();
    let n = rows.len();
    let mut data = vec![0.0; n * 6];
    for (r, row) in rows.iter().enumerate() {
        for j in 0..6 {
            data[j * n + r] = row[j];
        }
    }
    (data, n)
}

#[test]
fn tx40_pipeline_matches_scipy() {
    // FIGAROH's TX40 position processing on the shipped record, against:
    //   d = np.loadtxt('models/staubli_tx40/pos_read_data.csv', delimiter=',', skiprows=1)
    //   sos = signal.butter(4, 100, fs=5000, output='sos')
    //   m = np.column_stack([signal.medfilt(d[:, j], 5) for j in range(6)])
    //   f = signal.sosfiltfilt(sos, m, axis=0)
    //   v = np.gradient(f, 0.0002, axis=0); a = np.gradient(v, 0.0002, axis=0)
    //   dec = signal.decimate(a, 10, axis=0)
    // at rows [0, 1, 2, 1000, 22500, 44997, 44998, 44999] of columns 0 and 4
    // (dec: rows [0, 1, 2250, 4499]).
    let (data, n) = tx40_positions();
    assert_eq!(n, 45_000);
    let ts = 0.0002;
    let sos = butterworth_lowpass(4, 100.0, 1.0 / ts).unwrap();
    let m = medfilt_columns(&data, n, 5).unwrap();
    let f = filtfilt_columns(&sos, &m, n).unwrap();
    let v = gradient_columns(&f, n, ts).unwrap();
    let a = gradient_columns(&v, n, ts).unwrap();
    let dec = decimate_columns(&a, n, 10).unwrap();
    assert_eq!(dec.len(), 4500 * 6);

    let rows = [0, 1, 2, 1000, 22500, 44997, 44998, 44999];
    type Want = [[f64; 8]; 2];
    let med: Want = [
        [
            3.1958e-05,
            3.1958e-05,
            3.1958e-05,
            5.9872,
            25.786,
            -9.5874e-05,
            -9.5874e-05,
            -9.5874e-05,
        ],
        [
            0.0, 0.0, 0.0, -6.3476, 27.097, 0.00019175, 0.00019175, 0.00019175,
        ],
    ];
    let filt: Want = [
        [
            3.1957975230507555e-05,
            3.1957974519855165e-05,
            3.1957974159679816e-05,
            5.987180913004528,
            25.785765891709747,
            -9.587399999915073e-05,
            -9.587399999915839e-05,
            -9.587399999916583e-05,
        ],
        [
            3.189945448475806e-08,
            3.4688772993427584e-08,
            3.7184570741381165e-08,
            -6.348049095964498,
            27.09739819888514,
            0.00019174999999999173,
            0.00019174999999999168,
            0.00019174999999999162,
        ],
    ];
    let vel: Want = [
        [
            -3.5532619462865997e-09,
            -2.677069347721984e-09,
            -8.214843837453783e-10,
            95.20057179569274,
            56.38832935296101,
            -3.787931340121231e-14,
            -3.774378812965162e-14,
            -3.720168704340887e-14,
        ],
        [
            1.3946592543347622e-05,
            1.3212790641557761e-05,
            1.1567885655084267e-05,
            -97.25250026597631,
            -92.69440677700302,
            -3.3881317890172014e-16,
            -2.710505431213761e-16,
            -2.710505431213761e-16,
        ],
    ];
    let acc: Want = [
        [
            4.380962992823079e-06,
            6.8294439063530535e-06,
            9.779360066086338e-06,
            786.3242603489695,
            -799.0691633263936,
            -4.912791094074942e-12,
            1.6940658945086007e-12,
            2.710505431213761e-12,
        ],
        [
            -0.003669009508949302,
            -0.005946767220658386,
            -0.00911797111584671,
            -669.5054799832434,
            1269.7746794021468,
            1.6940658945086007e-13,
            1.6940658945086007e-13,
            0.0,
        ],
    ];
    let dec_want = [
        [
            -6.268088546913724e-05,
            0.0001418934687907569,
            -790.1055721949319,
            -4.358988422684358e-07,
        ],
        [
            -0.004468354123370776,
            -0.018667868540239482,
            1255.4918005537295,
            -1.83964090829035e-07,
        ],
    ];
    let pick = |x: &[f64], col: usize, rows: &[usize], n: usize| -> Vec<f64> {
        rows.iter().map(|&r| x[col * n + r]).collect()
    };
    for (k, col) in [0, 4].into_iter().enumerate() {
        let what = |s: &str| format!("TX40 column {col} {s}");
        // Positions up to ~70 rad; each differentiation multiplies by 1/ts = 5000.
        // Tolerances are 1e-12 relative to the column's scale (max |x| about 70, 160,
        // 1000 and 3500 for positions, velocities, accelerations, decimated
        // accelerations), which is 1e-12 of the largest value, for the same reason
        // as above (ulp-level differences amplified by the filter).
        assert_close(&what("medfilt"), &pick(&m, col, &rows, n), &med[k], 0.0);
        assert_close(
            &what("filtfilt"),
            &pick(&f, col, &rows, n),
            &filt[k],
            1e-12 * 70.0,
        );
        assert_close(
            &what("velocity"),
            &pick(&v, col, &rows, n),
            &vel[k],
            1e-12 * 500.0,
        );
        assert_close(
            &what("acceleration"),
            &pick(&a, col, &rows, n),
            &acc[k],
            1e-12 * 5000.0,
        );
        assert_close(
            &what("decimated acceleration"),
            &pick(&dec, col, &[0, 1, 2250, 4499], 4500),
            &dec_want[k],
            1e-12 * 5000.0,
        );
    }
}

/// The forward-backward impulse response's settling against scipy: with
/// `h = sosfilt(sos, impulse)`, `g = np.correlate(h, h, 'full')[n - 1:]`, the first
/// index from which `|g| < frac * g[0]` (scipy 1.17.1, n = 4000):
///
/// | order | cut-off / rate | 1e-3 | 1e-6 | 1e-9 |
/// |---|---|---|---|---|
/// | 4 | 20 Hz / 500 Hz | 64 | 142 | 211 |
/// | 4 | 100 Hz / 5 kHz | 127 | 282 | 422 |
/// | 4 | 10 Hz / 100 Hz | 29 | 57 | 89 |
/// | 2 | 20 Hz / 500 Hz | 41 | 79 | 116 |
/// | 8 | 20 Hz / 500 Hz | 122 | 263 | 403 |
#[test]
fn zero_phase_settling_matches_scipy() {
    for (order, fc, fs, want) in [
        (4, 20.0, 500.0, [64, 142, 211]),
        (4, 100.0, 5000.0, [127, 282, 422]),
        (4, 10.0, 100.0, [29, 57, 89]),
        (2, 20.0, 500.0, [41, 79, 116]),
        (8, 20.0, 500.0, [122, 263, 403]),
    ] {
        let sos = butterworth_lowpass(order, fc, fs).unwrap();
        let got = [1e-3, 1e-6, 1e-9].map(|f| sos.zero_phase_settling(f));
        assert_eq!(got, want, "order {order}, {fc} Hz at {fs} Hz");
    }
}

/// What the settling count promises: a filtered curved signal's error beyond
/// `zero_phase_settling(1e-6)` samples from the ends is at most ~1e-6 of its error at
/// the ends (here: a sum of slow sines through the 20 Hz / 500 Hz filter; the error
/// away from the ends is the filter's in-band attenuation, ~1e-13).
#[test]
fn zero_phase_edge_transient_is_gone_after_the_settling_samples() {
    let fs = 500.0;
    let sos = butterworth_lowpass(4, 20.0, fs).unwrap();
    let x: Vec<f64> = (0..5000)
        .map(|i| {
            let t = i as f64 / fs;
            (2.0 * PI * 0.4 * t + 0.7).sin() + 0.5 * (2.0 * PI * 1.3 * t + 2.0).sin()
        })
        .collect();
    let y = filtfilt(&sos, &x).unwrap();
    let d = gradient(&y, 1.0 / fs).unwrap();
    let dx = gradient(&x, 1.0 / fs).unwrap();
    let err: Vec<f64> = d.iter().zip(&dx).map(|(a, b)| (a - b).abs()).collect();
    let k = sos.zero_phase_settling(1e-6);
    let edge = err[0].max(err[err.len() - 1]);
    let inner = err[k..err.len() - k].iter().fold(0.0f64, |m, e| m.max(*e));
    // 5 x the order, the former default trim, leaves a thousand times more.
    let old = err[20..err.len() - 20]
        .iter()
        .fold(0.0f64, |m, e| m.max(*e));
    eprintln!("velocity error: ends {edge:.2e}, beyond {k} {inner:.2e}, beyond 20 {old:.2e}");
    assert!(inner < 1e-5 * edge, "{inner} vs {edge}");
    assert!(old > 1e-3 * edge, "{old} vs {edge}");
}

#[test]
fn stencil_is_bitwise_the_whole_signal_derivative() {
    // Every sample of every method, from windows just wide enough: what the
    // identification's block-by-block velocities and accelerations rely on.
    use super::{common_step, Stencil};
    for n in [2usize, 3, 4, 5, 6, 40] {
        let x: Vec<f64> = (0..n)
            .map(|i| ((i * 7919) % 101) as f64 / 50.0 - 1.0)
            .collect();
        let uneven: Vec<f64> = (0..n)
            .map(|i| i as f64 * 0.01 + ((i * 37) % 11) as f64 * 1e-4)
            .collect();
        let even: Vec<f64> = (0..n).map(|i| i as f64 * 0.25).collect();
        let dt = 2e-4;
        let cases = [
            (Stencil::FivePoint(dt), five_point(&x, dt).unwrap()),
            (Stencil::Gradient(dt), gradient(&x, dt).unwrap()),
            (
                Stencil::Timestamps(&uneven, common_step(&uneven)),
                gradient_nonuniform(&x, &uneven).unwrap(),
            ),
            (
                Stencil::Timestamps(&even, common_step(&even)),
                gradient_nonuniform(&x, &even).unwrap(),
            ),
        ];
        for (stencil, want) in cases {
            for (i, w) in want.iter().enumerate() {
                let lo = i.saturating_sub(Stencil::REACH);
                let hi = (i + Stencil::REACH + 1).min(n);
                let got = stencil.at(&x[lo..hi], lo, n, i);
                assert_eq!(got.to_bits(), w.to_bits(), "{stencil:?}, n {n}, sample {i}");
            }
        }
    }
}
