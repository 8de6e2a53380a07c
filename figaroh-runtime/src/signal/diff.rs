//! Numerical differentiation of evenly sampled signals: [`gradient`] as
//! `numpy.gradient` (`edge_order=1`, FIGAROH's), second-order central differences
//! inside; [`five_point`], fourth-order central differences inside. Both use
//! first-order one-sided differences at both ends.

use super::{check_finite, for_each_column, SignalError};

/// Derivative of `x` sampled every `dt` seconds, as `numpy.gradient(x, dt)`:
/// `(x[i+1] - x[i-1]) / (2·dt)` inside (exact for a quadratic),
/// `(x[1] - x[0]) / dt` and `(x[n-1] - x[n-2]) / dt` at the ends (exact for a line).
/// Apply it to filtered positions for velocities, and again for accelerations.
///
/// Errors: fewer than 2 samples, `dt` not finite and positive, a non-finite sample.
pub fn gradient(x: &[f64], dt: f64) -> Result<Vec<f64>, SignalError> {
    let mut out = vec![0.0; x.len()];
    gradient_into(x, dt, &mut out)?;
    Ok(out)
}

/// [`gradient`] of every column of a column-major matrix of `n_rows` rows (same
/// layout out). Errors name the column.
pub fn gradient_columns(data: &[f64], n_rows: usize, dt: f64) -> Result<Vec<f64>, SignalError> {
    let mut out = vec![0.0; data.len()];
    for_each_column(data, n_rows, &mut out, |x, y| gradient_into(x, dt, y))?;
    Ok(out)
}

/// Derivative of `x` sampled every `dt` seconds by the fourth-order central
/// difference `(x[i-2] - 8 x[i-1] + 8 x[i+1] - x[i+2]) / (12·dt)` (exact for a quartic;
/// on a sine of angular frequency `w` its relative error is about `(w dt)^4 / 30`,
/// against `(w dt)^2 / 6` for [`gradient`]); the three-point central difference at the
/// second and the second-to-last samples, [`gradient`]'s one-sided differences at the
/// ends.
///
/// Errors: those of [`gradient`].
pub fn five_point(x: &[f64], dt: f64) -> Result<Vec<f64>, SignalError> {
    let mut out = vec![0.0; x.len()];
    five_point_into(x, dt, &mut out)?;
    Ok(out)
}

/// [`five_point`] of every column of a column-major matrix of `n_rows` rows (same
/// layout out). Errors name the column.
pub fn five_point_columns(data: &[f64], n_rows: usize, dt: f64) -> Result<Vec<f64>, SignalError> {
    let mut out = vec![0.0; data.len()];
    for_each_column(data, n_rows, &mut out, |x, y| five_point_into(x, dt, y))?;
    Ok(out)
}

fn five_point_into(x: &[f64], dt: f64, out: &mut [f64]) -> Result<(), SignalError> {
    gradient_into(x, dt, out)?;
    let twelve_dt = 12.0 * dt;
    for i in 2..x.len().saturating_sub(2) {
        out[i] = ((x[i - 2] - x[i + 2]) + 8.0 * (x[i + 1] - x[i - 1])) / twelve_dt;
    }
    Ok(())
}

fn gradient_into(x: &[f64], dt: f64, out: &mut [f64]) -> Result<(), SignalError> {
    if !dt.is_finite() {
        return Err(SignalError::NotFinite {
            what: "sample period",
            value: dt,
        });
    }
    if dt <= 0.0 {
        return Err(SignalError::NotPositive {
            what: "sample period",
            value: dt,
        });
    }
    check_len(x.len())?;
    check_finite(x)?;
    let n = x.len();
    let two_dt = 2.0 * dt;
    for i in 1..n - 1 {
        out[i] = (x[i + 1] - x[i - 1]) / two_dt;
    }
    out[0] = (x[1] - x[0]) / dt;
    out[n - 1] = (x[n - 1] - x[n - 2]) / dt;
    Ok(())
}

/// Derivative of `x` sampled at the time stamps `t` (strictly increasing, one per
/// sample), as `numpy.gradient(x, t)`: the second-order three-point formula for
/// uneven steps inside (exact for a quadratic), one-sided differences at the ends.
/// When all steps are bitwise equal, numpy (and this function) use the formula of
/// [`gradient`] with that step.
///
/// Errors: fewer than 2 samples, `t` of another length, not finite or not strictly
/// increasing (the message gives the index), a non-finite sample.
pub fn gradient_nonuniform(x: &[f64], t: &[f64]) -> Result<Vec<f64>, SignalError> {
    check_len(x.len())?;
    if t.len() != x.len() {
        return Err(SignalError::LengthMismatch {
            what: "time stamps",
            expected: x.len(),
            got: t.len(),
        });
    }
    if let Some((index, &value)) = t.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(SignalError::NonFiniteTime { index, value });
    }
    if let Some(i) = (1..t.len()).find(|&i| t[i] <= t[i - 1]) {
        return Err(SignalError::NotIncreasing {
            index: i,
            prev: t[i - 1],
            next: t[i],
        });
    }
    check_finite(x)?;
    let d0 = t[1] - t[0];
    if (1..t.len()).all(|i| t[i] - t[i - 1] == d0) {
        return gradient(x, d0);
    }
    let n = x.len();
    let mut out = vec![0.0; n];
    for i in 1..n - 1 {
        let dx1 = t[i] - t[i - 1];
        let dx2 = t[i + 1] - t[i];
        let a = -dx2 / (dx1 * (dx1 + dx2));
        let b = (dx2 - dx1) / (dx1 * dx2);
        let c = dx1 / (dx2 * (dx1 + dx2));
        out[i] = a * x[i - 1] + b * x[i] + c * x[i + 1];
    }
    out[0] = (x[1] - x[0]) / d0;
    out[n - 1] = (x[n - 1] - x[n - 2]) / (t[n - 1] - t[n - 2]);
    Ok(out)
}

fn check_len(len: usize) -> Result<(), SignalError> {
    if len < 2 {
        return Err(SignalError::TooShort {
            what: "numerical differentiation",
            len,
            needed: 2,
        });
    }
    Ok(())
}
