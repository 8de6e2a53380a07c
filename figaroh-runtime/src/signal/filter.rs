//! Applying a [`Sos`] filter: causal (`sosfilt`) and zero-phase (`filtfilt`, as
//! `scipy.signal.sosfiltfilt` with its default odd padding).

use super::{check_finite, for_each_column, SignalError, Sos};

/// Causal filtering from rest (zero initial state), as `scipy.signal.sosfilt(sos, x)`.
/// Returns a signal of the same length.
pub fn sosfilt(sos: &Sos, x: &[f64]) -> Result<Vec<f64>, SignalError> {
    check_finite(x)?;
    let mut y = x.to_vec();
    let mut state = vec![[0.0; 2]; sos.sections().len()];
    run_forward(sos.sections(), &mut y, &mut state);
    Ok(y)
}

/// Zero-phase filtering, as `scipy.signal.sosfiltfilt(sos, x)` (`padtype='odd'`,
/// default `padlen`): `x` is extended at each end by [`Sos::padlen`] samples of its
/// point reflection (`2·x[0] - x[i]`), filtered forward from the steady state of its
/// first sample ([`Sos::steady_state`]), then backward from the steady state of the
/// last output, and the extension is cut off. The magnitude response is `|H|²` (twice
/// the attenuation in dB) and the phase is zero.
///
/// Near the ends, the steady state of a constant is not that of a moving signal, so a
/// sloped signal shows a transient as in scipy: with the TX40 filter (order 4,
/// 100 Hz at 5 kHz) a 5 Hz unit sine is off by 0.04 at the last sample, by 1e-3 up
/// to ~60 samples in and 1e-6 up to ~200. Trim the ends if that matters
/// ([`Sos::zero_phase_settling`] says by how much).
///
/// Errors: `x` not longer than the padding (the message says how many samples are
/// needed), a non-finite sample.
pub fn filtfilt(sos: &Sos, x: &[f64]) -> Result<Vec<f64>, SignalError> {
    let mut out = vec![0.0; x.len()];
    let mut ws = Vec::new();
    filtfilt_into(sos, x, &mut ws, &mut out)?;
    Ok(out)
}

/// [`filtfilt`] of every column of a column-major matrix of `n_rows` rows
/// (column `j` is `data[j·n_rows .. (j+1)·n_rows]`, e.g. one joint): the result has the
/// same layout. One scratch buffer serves all columns. Errors name the column.
pub fn filtfilt_columns(sos: &Sos, data: &[f64], n_rows: usize) -> Result<Vec<f64>, SignalError> {
    let mut out = vec![0.0; data.len()];
    let mut ws = Vec::new();
    for_each_column(data, n_rows, &mut out, |x, y| {
        filtfilt_into(sos, x, &mut ws, y)
    })?;
    Ok(out)
}

/// [`filtfilt`] writing into `out` (`x.len()` values), with `ws` as scratch space
/// (grown to `x.len() + 2·padlen` once and reused across calls).
pub fn filtfilt_into(
    sos: &Sos,
    x: &[f64],
    ws: &mut Vec<f64>,
    out: &mut [f64],
) -> Result<(), SignalError> {
    let n = x.len();
    let edge = sos.padlen();
    if n <= edge {
        return Err(SignalError::FiltfiltTooShort {
            len: n,
            padlen: edge,
        });
    }
    if out.len() != n {
        return Err(SignalError::LengthMismatch {
            what: "output buffer",
            expected: n,
            got: out.len(),
        });
    }
    check_finite(x)?;
    // Odd extension (scipy's odd_ext).
    ws.clear();
    ws.reserve(n + 2 * edge);
    let (first, last) = (x[0], x[n - 1]);
    ws.extend((1..=edge).rev().map(|i| 2.0 * first - x[i]));
    ws.extend_from_slice(x);
    ws.extend((0..edge).map(|i| 2.0 * last - x[n - 2 - i]));

    let sections = sos.sections();
    let zi = sos.steady_state();
    let mut state = zi.clone();
    scale_state(&zi, ws[0], &mut state);
    run_forward(sections, ws, &mut state);
    let tail = ws[ws.len() - 1];
    scale_state(&zi, tail, &mut state);
    run_backward(sections, ws, &mut state);
    out.copy_from_slice(&ws[edge..edge + n]);
    Ok(())
}

impl Sos {
    /// How many samples the edge transient of [`filtfilt`] with this filter lasts: the
    /// smallest `k` from which the forward-backward impulse response `g[k] = sum_n
    /// h[n] h[n + k]` (`h` the causal impulse response; `g` is what a unit impulse
    /// becomes after [`filtfilt`] away from the ends) stays below `fraction` of its peak
    /// `g[0]`. An error at an end (the padding's mismatch with the signal's past) reaches
    /// `k` samples in through `g`, so after `zero_phase_settling(1e-6)` samples it is a
    /// millionth of its size at the end.
    ///
    /// It depends on the cut-off relative to the sample rate, not only on the order: the
    /// order-4 Butterworth low-pass gives 142 samples at 20 Hz / 500 Hz, 282 at
    /// 100 Hz / 5 kHz (scipy: the same, from `sosfilt` of an impulse). `fraction` is
    /// clamped to `[1e-15, 1]`.
    pub fn zero_phase_settling(&self, fraction: f64) -> usize {
        // Impulse responses longer than this (cut-offs below ~1e-5 of the sample rate)
        // are cut there: the count is then a lower bound.
        const MAX_LEN: usize = 1 << 22;
        let fraction = if fraction.is_nan() {
            1.0
        } else {
            fraction.clamp(1e-15, 1.0)
        };
        let sections = self.sections();
        let zero = vec![[0.0; 2]; sections.len()];
        let mut len = 256;
        let h = loop {
            let mut h = vec![0.0; len];
            h[0] = 1.0;
            run_forward(sections, &mut h, &mut zero.clone());
            let peak = h.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let tail = h[len / 2..].iter().fold(0.0f64, |m, v| m.max(v.abs()));
            // The tail left out of g is below a thousandth of the threshold.
            if tail <= 1e-3 * fraction * peak || len >= MAX_LEN {
                break h;
            }
            len *= 2;
        };
        // g[k] = y[len - 1 - k] where y is the causal filter run over h reversed.
        let mut g: Vec<f64> = h.iter().rev().copied().collect();
        run_forward(sections, &mut g, &mut zero.clone());
        g.reverse();
        let threshold = fraction * g[0].abs();
        g.iter()
            .rposition(|v| v.abs() >= threshold)
            .map_or(0, |k| k + 1)
    }
}

fn scale_state(zi: &[[f64; 2]], c: f64, state: &mut [[f64; 2]]) {
    for (s, z) in state.iter_mut().zip(zi) {
        *s = [z[0] * c, z[1] * c];
    }
}

/// One sample through the cascade, in transposed direct form II, with the operations
/// in the order of scipy's `_sosfilt` kernel.
#[inline(always)]
fn step(sections: &[[f64; 6]], state: &mut [[f64; 2]], x: f64) -> f64 {
    let mut x_cur = x;
    for (s, z) in sections.iter().zip(state.iter_mut()) {
        let x_new = s[0] * x_cur + z[0];
        z[0] = s[1] * x_cur - s[4] * x_new + z[1];
        z[1] = s[2] * x_cur - s[5] * x_new;
        x_cur = x_new;
    }
    x_cur
}

fn run_forward(sections: &[[f64; 6]], y: &mut [f64], state: &mut [[f64; 2]]) {
    for v in y.iter_mut() {
        *v = step(sections, state, *v);
    }
}

fn run_backward(sections: &[[f64; 6]], y: &mut [f64], state: &mut [[f64; 2]]) {
    for v in y.iter_mut().rev() {
        *v = step(sections, state, *v);
    }
}
