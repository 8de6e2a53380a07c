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
    check_period(dt)?;
    check_len(x.len())?;
    check_finite(x)?;
    Stencil::FivePoint(dt).apply(x, out);
    Ok(())
}

fn gradient_into(x: &[f64], dt: f64, out: &mut [f64]) -> Result<(), SignalError> {
    check_period(dt)?;
    check_len(x.len())?;
    check_finite(x)?;
    Stencil::Gradient(dt).apply(x, out);
    Ok(())
}

fn check_period(dt: f64) -> Result<(), SignalError> {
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
    let mut out = vec![0.0; x.len()];
    Stencil::Timestamps(t, common_step(t)).apply(x, &mut out);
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

/// The derivative formulas, sample by sample: [`five_point`], [`gradient`] and
/// [`gradient_nonuniform`] are their checks and then [`Stencil::apply`], so one sample
/// computed alone ([`Stencil::at`]) is bitwise the whole signal's: what lets the
/// identification recompute velocities and accelerations block by block from the
/// positions instead of keeping them for the whole record. Nothing is checked here.
#[derive(Clone, Copy, Debug)]
pub(crate) enum Stencil<'a> {
    /// [`five_point`] with this sample period.
    FivePoint(f64),
    /// [`gradient`] with this sample period.
    Gradient(f64),
    /// [`gradient_nonuniform`] at these time stamps (one per sample of the signal),
    /// with their [`common_step`] if they have one ([`gradient`]'s formula with it,
    /// as numpy).
    Timestamps(&'a [f64], Option<f64>),
}

/// The step of time stamps `t` (at least 2) whose steps are all bitwise equal, as
/// [`gradient_nonuniform`] tests it; `None` for uneven stamps.
pub(crate) fn common_step(t: &[f64]) -> Option<f64> {
    let d0 = t[1] - t[0];
    (1..t.len()).all(|i| t[i] - t[i - 1] == d0).then_some(d0)
}

impl Stencil<'_> {
    /// Samples each side of a sample its derivative reads.
    pub(crate) const REACH: usize = 2;

    /// The derivative of every sample of `x` into `out` (same length, at least 2).
    fn apply(&self, x: &[f64], out: &mut [f64]) {
        for (i, o) in out.iter_mut().enumerate() {
            *o = self.at(x, 0, x.len(), i);
        }
    }

    /// The derivative at sample `i` of a signal of `n` samples (`n >= 2`) of which `x`
    /// holds samples `off .. off + x.len()`; these must include
    /// `i - REACH ..= i + REACH` (within the signal).
    pub(crate) fn at(&self, x: &[f64], off: usize, n: usize, i: usize) -> f64 {
        let v = |k: usize| x[k - off];
        let gradient = |dt: f64| {
            if i == 0 {
                (v(1) - v(0)) / dt
            } else if i == n - 1 {
                (v(n - 1) - v(n - 2)) / dt
            } else {
                (v(i + 1) - v(i - 1)) / (2.0 * dt)
            }
        };
        match *self {
            Stencil::FivePoint(dt) if i >= 2 && i + 2 < n => {
                ((v(i - 2) - v(i + 2)) + 8.0 * (v(i + 1) - v(i - 1))) / (12.0 * dt)
            }
            Stencil::FivePoint(dt) | Stencil::Gradient(dt) => gradient(dt),
            Stencil::Timestamps(_, Some(step)) => gradient(step),
            Stencil::Timestamps(t, None) => {
                if i == 0 {
                    (v(1) - v(0)) / (t[1] - t[0])
                } else if i == n - 1 {
                    (v(n - 1) - v(n - 2)) / (t[n - 1] - t[n - 2])
                } else {
                    let dx1 = t[i] - t[i - 1];
                    let dx2 = t[i + 1] - t[i];
                    let a = -dx2 / (dx1 * (dx1 + dx2));
                    let b = (dx2 - dx1) / (dx1 * dx2);
                    let c = dx1 / (dx2 * (dx1 + dx2));
                    a * v(i - 1) + b * v(i) + c * v(i + 1)
                }
            }
        }
    }
}
