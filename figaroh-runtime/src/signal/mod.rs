//! Data processing for identification: the steps FIGAROH applies to recorded joint
//! signals, each a pure function on `&[f64]` (one signal) or on column-major data
//! (`n_rows` samples per column, column `j` = `data[j·n_rows .. (j+1)·n_rows]`, one
//! column per joint; an `nalgebra::DMatrix` is column-major: pass `m.as_slice()` and
//! `m.nrows()`).
//!
//! | step | function | matches |
//! |---|---|---|
//! | Butterworth low-pass design | [`butterworth_lowpass`] | `scipy.signal.butter(..., fs=..., output='sos')` |
//! | Chebyshev I low-pass design | [`chebyshev1_lowpass`] | `scipy.signal.cheby1(..., output='sos')` |
//! | zero-phase filtering | [`filtfilt`], [`filtfilt_columns`] | `scipy.signal.sosfiltfilt` (odd padding, default `padlen`) |
//! | causal filtering | [`sosfilt`] | `scipy.signal.sosfilt` from rest |
//! | median filter | [`medfilt`], [`medfilt_columns`] | `scipy.signal.medfilt` (zero-padded edges) |
//! | differentiation | [`gradient`], [`gradient_columns`], [`gradient_nonuniform`] | `numpy.gradient` (`edge_order=1`) |
//! | differentiation, fourth order | [`five_point`], [`five_point_columns`] | the five-point central stencil (`numpy.gradient` at the ends) |
//! | decimation | [`decimate`], [`decimate_columns`] | `scipy.signal.decimate(x, q)` (IIR, zero phase) |
//! | sub-sampling | [`keep_every`] | `x[::n]` |
//! | near-zero-velocity rows | [`moving_mask`] | per joint `abs(dq_j) > thr_j` |
//!
//! Every function checks its input and returns a [`SignalError`] (never panics on
//! data): non-finite samples are reported by index, not propagated.
//!
//! # Example: the TX40 position pipeline
//! ```
//! use figaroh_runtime::signal::{butterworth_lowpass, filtfilt, gradient, medfilt};
//! let ts = 2e-4; // 5 kHz
//! let q: Vec<f64> = (0..5000).map(|i| (2.0 * std::f64::consts::PI * (i as f64 * ts)).sin()).collect();
//! let sos = butterworth_lowpass(4, 100.0, 1.0 / ts)?;
//! let q_f = filtfilt(&sos, &medfilt(&q, 5)?)?;
//! let dq = gradient(&q_f, ts)?;
//! let ddq = gradient(&dq, ts)?;
//! assert!((dq[2500] - 2.0 * std::f64::consts::PI * (2.0 * std::f64::consts::PI * 0.5).cos()).abs() < 1e-3);
//! # let _ = ddq;
//! # Ok::<(), figaroh_runtime::signal::SignalError>(())
//! ```

mod complex;
mod design;
mod diff;
mod filter;
mod median;
mod motion;
mod resample;
#[cfg(test)]
mod tests;

pub use design::{butterworth_lowpass, chebyshev1_lowpass, Sos, MAX_ORDER};
pub(crate) use diff::{common_step, Stencil};
pub use diff::{five_point, five_point_columns, gradient, gradient_columns, gradient_nonuniform};
pub use filter::{filtfilt, filtfilt_columns, filtfilt_into, sosfilt};
pub use median::{medfilt, medfilt_columns};
pub use motion::{moving_mask, MovingMask};
pub use resample::{decimate, decimate_columns, decimation_filter, keep_every};

/// What is wrong with a signal-processing request; the message says what was expected.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SignalError {
    /// Filter order outside `1..=MAX_ORDER`.
    #[error("filter order must be between 1 and {MAX_ORDER}, got {0}")]
    BadOrder(usize),
    /// A frequency or period that is NaN or infinite.
    #[error("{what} must be a finite number, got {value}")]
    NotFinite {
        /// Which quantity.
        what: &'static str,
        /// Its value.
        value: f64,
    },
    /// A frequency or period that is zero or negative.
    #[error("{what} must be greater than 0, got {value}")]
    NotPositive {
        /// Which quantity.
        what: &'static str,
        /// Its value.
        value: f64,
    },
    /// Low-pass cut-off at or above half the sample rate.
    #[error(
        "cut-off frequency {cutoff_hz} Hz must be below the Nyquist frequency {nyquist_hz} Hz \
         (half the sample rate {sample_rate_hz} Hz)"
    )]
    CutoffAboveNyquist {
        /// Requested cut-off.
        cutoff_hz: f64,
        /// Half the sample rate.
        nyquist_hz: f64,
        /// The sample rate.
        sample_rate_hz: f64,
    },
    /// Chebyshev pass-band ripple not finite and positive.
    #[error("pass-band ripple must be a finite number of dB greater than 0, got {0}")]
    BadRipple(f64),
    /// A second-order section given to [`Sos::new`] is unusable.
    #[error("second-order section {section}: {reason}")]
    BadSection {
        /// 0-based section index.
        section: usize,
        /// What is wrong.
        reason: String,
    },
    /// A signal too short for [`filtfilt`] with this filter.
    #[error(
        "signal has {len} samples; zero-phase filtering with this filter pads {padlen} samples \
         at each end and needs at least {} samples",
        padlen + 1
    )]
    FiltfiltTooShort {
        /// Samples given.
        len: usize,
        /// Padding per end ([`Sos::padlen`]).
        padlen: usize,
    },
    /// A signal too short for another step.
    #[error("signal has {len} samples; {what} needs at least {needed}")]
    TooShort {
        /// The step.
        what: &'static str,
        /// Samples given.
        len: usize,
        /// Samples needed.
        needed: usize,
    },
    /// A NaN or infinite sample.
    #[error("sample {index} is {value}; samples must be finite")]
    NonFiniteSample {
        /// 0-based sample index.
        index: usize,
        /// Its value.
        value: f64,
    },
    /// A NaN or infinite time stamp.
    #[error("time stamp {index} is {value}; time stamps must be finite")]
    NonFiniteTime {
        /// 0-based index.
        index: usize,
        /// Its value.
        value: f64,
    },
    /// Time stamps that do not increase strictly.
    #[error("time stamps must increase strictly: t[{index}] = {next} follows t[{}] = {prev}", index.saturating_sub(1))]
    NotIncreasing {
        /// 0-based index of the offending stamp.
        index: usize,
        /// The stamp before it.
        prev: f64,
        /// The stamp itself.
        next: f64,
    },
    /// Median kernel size even (0 included).
    #[error("median filter kernel size must be odd, got {0}")]
    EvenKernel(usize),
    /// A decimation or sub-sampling factor of 0.
    #[error("{what} must be at least 1, got 0")]
    ZeroFactor {
        /// Which factor.
        what: &'static str,
    },
    /// Two inputs whose lengths should agree.
    #[error("{what}: expected {expected} values, got {got}")]
    LengthMismatch {
        /// Which input.
        what: &'static str,
        /// Length it should have.
        expected: usize,
        /// Length it has.
        got: usize,
    },
    /// Column-major data that is not a whole number of columns.
    #[error("{len} values do not form columns of {n_rows} rows")]
    BadShape {
        /// Values given.
        len: usize,
        /// Rows per column requested.
        n_rows: usize,
    },
    /// Not one velocity threshold per joint.
    #[error("expected one velocity threshold per joint ({expected}), got {got}")]
    ThresholdCount {
        /// Joints (columns).
        expected: usize,
        /// Thresholds given.
        got: usize,
    },
    /// A velocity threshold that is negative or not finite.
    #[error("velocity threshold of joint {joint} is {value}; it must be finite and >= 0")]
    BadThreshold {
        /// 0-based joint (column).
        joint: usize,
        /// Its value.
        value: f64,
    },
    /// An error in one column of column-major data.
    #[error("column {column}: {source}")]
    InColumn {
        /// 0-based column (joint).
        column: usize,
        /// What went wrong there.
        source: Box<SignalError>,
    },
}

impl SignalError {
    /// This error, as found in column `column`.
    pub fn in_column(self, column: usize) -> SignalError {
        SignalError::InColumn {
            column,
            source: Box::new(self),
        }
    }
}

impl From<SignalError> for crate::Error {
    fn from(e: SignalError) -> Self {
        crate::Error::msg(e.to_string())
    }
}

/// Number of columns of `n_rows` rows in `data`.
pub(crate) fn columns(data: &[f64], n_rows: usize) -> Result<usize, SignalError> {
    match (data.len(), n_rows) {
        (0, _) => Ok(0),
        (len, 0) => Err(SignalError::BadShape { len, n_rows }),
        (len, n) if len % n != 0 => Err(SignalError::BadShape { len, n_rows }),
        (len, n) => Ok(len / n),
    }
}

/// Applies `f(column_in, column_out)` to each column; errors carry the column.
fn for_each_column(
    data: &[f64],
    n_rows: usize,
    out: &mut [f64],
    mut f: impl FnMut(&[f64], &mut [f64]) -> Result<(), SignalError>,
) -> Result<(), SignalError> {
    columns(data, n_rows)?;
    let n = n_rows.max(1);
    for (column, (x, y)) in data
        .chunks_exact(n)
        .zip(out.chunks_exact_mut(n))
        .enumerate()
    {
        f(x, y).map_err(|e| e.in_column(column))?;
    }
    Ok(())
}

/// The first non-finite sample, as an error.
fn check_finite(x: &[f64]) -> Result<(), SignalError> {
    match x.iter().position(|v| !v.is_finite()) {
        None => Ok(()),
        Some(index) => Err(SignalError::NonFiniteSample {
            index,
            value: x[index],
        }),
    }
}
