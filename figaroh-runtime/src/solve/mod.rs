//! Linear identification solvers and their statistics (FIGAROH's `identification`
//! tools, issue 4): ordinary and weighted least squares on a base regressor, the
//! statistics of a solution, essential parameters, and total least squares with a known
//! payload (drive gains).
//!
//! Pure linear algebra on `nalgebra` (`DMatrix<f64>`, `DVector<f64>`). The caller gives
//! a stacked base regressor `W` whose rows are ordered **joint-major** (all samples of
//! joint 1, then joint 2, ...; see [`JointRows`]) and the measured torques `tau` in the
//! same order.
//!
//! # API
//!
//! - [`LsProblem::new`] checks the shapes (an invalid input is an `Err`) and makes the
//!   one pass over `W`: the triangular factor of a Householder QR of each joint's block
//!   `[W_j  tau_j]` (never `W^T W`, never a dense `Q`). Everything else works on these
//!   small factors: [`LsProblem::ols`], [`LsProblem::wls`], [`LsProblem::fit`] (own
//!   weights / column subset), [`LsProblem::essential`].
//! - Every solution is a [`Fit`] with a [`Status`]: rank deficiency and the like are
//!   outcomes, not errors and never panics.
//! - [`Fit::validate`] (cross-validation on a second data set), [`TlsProblem`] (drive
//!   gains from two experiments, without and with a known payload).
//!
//! # Formulas (as FIGAROH; details and sources in `notes/figaroh-solvers.md`)
//!
//! - OLS: `phi = argmin ||tau - W phi||`, `sigma^2 = ||r||^2 / (rows - cols)`,
//!   `cov = sigma^2 (W^T W)^-1 = sigma^2 R^-1 R^-T`, `std_i = sqrt(cov_ii)`,
//!   `sigma%_i = 100 std_i / |phi_i|`.
//! - WLS (Gautier): one noise variance `sigma_j^2` per joint ([`JointVariance`]:
//!   FIGAROH's `||r_j||^2 / n_j` of the global OLS residual, or Gautier's
//!   degrees-of-freedom-corrected variance of joint `j`'s own OLS fit), rows of joint
//!   `j` weighted by `1 / sigma_j`, then LS on the weighted rows;
//!   `cov = (W^T S^-1 W)^-1` with `S = diag(sigma_j^2)`.
//! - Essential parameters: drop the parameter of largest `sigma%`, refit, until a
//!   [`StopRule`] holds (FIGAROH: `max sigma% < ratio_essential * min sigma%`).
//! - TLS: the right singular vector of the smallest singular value of
//!   `[-W, diag-by-joint(y), -W_payload, -w_mass]`, scaled so that the payload mass
//!   equals the known mass.

#[forbid(unsafe_code)]
mod essential;
#[forbid(unsafe_code)]
mod fit;
#[cfg(feature = "ipopt")]
pub mod ipopt;
mod qr;
#[forbid(unsafe_code)]
mod rows;
#[forbid(unsafe_code)]
pub mod sqp;
#[forbid(unsafe_code)]
mod tls;

pub use essential::{
    Essential, EssentialOptions, EssentialStatus, EssentialStep, Ranking, StopRule,
};
pub use fit::{Covariance, Fit, JointVariance, LsProblem, Status, Validation};
pub use rows::JointRows;
pub use tls::{TlsInput, TlsProblem, TlsSolution, TlsStatus};

/// An invalid input to a solver: shapes that do not agree, values that are not
/// finite, options out of range. The message names the argument and what was expected.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SolveError {
    /// A row layout with no joint.
    #[error("the row layout has no joint: at least one joint is needed")]
    NoJoints,
    /// A joint with no rows.
    #[error("joint {joint} has no rows: every joint needs at least one row")]
    EmptyJoint {
        /// 0-based joint.
        joint: usize,
    },
    /// The row counts overflow `usize`.
    #[error("the row counts add up to more rows than can be addressed")]
    TooManyRows,
    /// A matrix or vector has the wrong number of rows.
    #[error("{what} has {found} rows, expected {expected}")]
    RowMismatch {
        /// The argument.
        what: &'static str,
        /// Rows expected (from the row layout or another argument).
        expected: usize,
        /// Rows found.
        found: usize,
    },
    /// A matrix has the wrong number of columns.
    #[error("{what} has {found} columns, expected {expected}")]
    ColumnMismatch {
        /// The argument.
        what: &'static str,
        /// Columns expected.
        expected: usize,
        /// Columns found.
        found: usize,
    },
    /// A regressor with no column.
    #[error("{what} has no column: at least one parameter is needed")]
    NoColumns {
        /// The argument.
        what: &'static str,
    },
    /// Fewer rows than unknowns: the problem cannot have a unique solution.
    #[error("{what} has {rows} rows for {cols} unknowns: at least {cols} rows are needed")]
    TooFewRows {
        /// The argument.
        what: &'static str,
        /// Rows.
        rows: usize,
        /// Unknowns.
        cols: usize,
    },
    /// A NaN or infinite entry.
    #[error("{what} has a non-finite value ({value}) at row {row}, column {col}")]
    NonFinite {
        /// The argument.
        what: &'static str,
        /// 0-based row.
        row: usize,
        /// 0-based column (0 for a vector).
        col: usize,
        /// The value.
        value: f64,
    },
    /// An option out of its range.
    #[error("{what} = {value}: expected {expected}")]
    BadOption {
        /// The option.
        what: &'static str,
        /// Its value.
        value: f64,
        /// What is accepted.
        expected: &'static str,
    },
    /// A column index out of range or repeated.
    #[error(
        "column {index} of {what} is out of range or repeated (the regressor has {cols} columns)"
    )]
    BadColumn {
        /// The argument.
        what: &'static str,
        /// The index.
        index: usize,
        /// Columns of the regressor.
        cols: usize,
    },
}

/// Checks that every entry of a column-major matrix is finite.
pub(crate) fn check_finite(
    what: &'static str,
    data: &[f64],
    nrows: usize,
) -> Result<(), SolveError> {
    // Branch-free within blocks (so that it vectorises); locate the culprit only on failure.
    let finite = data
        .chunks(256)
        .all(|b| b.iter().fold(true, |ok, v| ok & v.is_finite()));
    if finite {
        return Ok(());
    }
    let i = data
        .iter()
        .position(|v| !v.is_finite())
        .expect("a non-finite entry");
    Err(SolveError::NonFinite {
        what,
        row: i % nrows.max(1),
        col: i / nrows.max(1),
        value: data[i],
    })
}

#[cfg(test)]
#[forbid(unsafe_code)]
mod tests;
