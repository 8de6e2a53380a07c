//! Ordinary and weighted least squares on a stacked regressor, and the statistics of a
//! solution.

use super::qr::TriAccumulator;
use super::{check_finite, JointRows, SolveError};
use nalgebra::{DMatrix, DVector};

/// The outcome of a least-squares solve.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Status {
    /// Full column rank and more rows than columns: `phi`, its covariance and every
    /// statistic are valid.
    Solved,
    /// The numerical rank of the (weighted) regressor is below its number of columns
    /// ([`Fit::rank`]): `phi` is not unique, and it and its statistics are NaN.
    RankDeficient,
    /// As many rows as columns: `phi` fits exactly, but with no degree of freedom left
    /// the residual variance, the covariance and `sigma%` are NaN.
    NoDegreesOfFreedom,
    /// WLS only: the variance of some joint's OLS residual is zero or undefined (e.g. an
    /// exact fit of that joint, or fewer rows than its degrees of freedom), so its
    /// weight `1/sigma_j` is not finite; `phi` and its statistics are NaN and
    /// [`Fit::weights`] holds the per-joint variances that failed (NaN or 0).
    JointVarianceUndefined,
}

/// How WLS estimates the noise variance `sigma_j^2` of joint `j` (its `n_j` rows).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointVariance {
    /// `||r_j||^2 / n_j` with `r_j` joint `j`'s rows of the residual of the global OLS
    /// fit: what FIGAROH's WLS does (the TX40 example that produced the published TX40
    /// tables, and figaroh-examples' `_calculate_joint_variances`). No degrees-of-freedom
    /// correction, and `r_j` also carries the OLS parameter error, which the noisier
    /// joints dominate: the variance of a quiet joint is over-estimated when the OLS
    /// error is not small against its noise (negligible with tens of thousands of rows).
    Figaroh,
    /// Gautier's definition (Gautier 1997; Gautier & Poignet 2001):
    /// `||tau_j - W_j X_j||^2 / (n_j - c_j)`, the residual of the OLS fit of joint `j`'s
    /// rows alone (`X_j`), with `c_j` the numerical rank of `W_j` (the parameters that
    /// joint `j`'s equation involves). Unbiased, and independent of the other joints.
    Gautier,
}

/// How the covariance of a (weighted) least-squares solution is scaled. `W_w` is the
/// regressor with the rows of joint `j` multiplied by its weight.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Covariance {
    /// `sigma^2 (W_w^T W_w)^-1` with `sigma^2 = ||r_w||^2 / (rows - cols)`: the noise
    /// level is estimated from the residual (OLS, weights 1).
    Estimated,
    /// `(W_w^T W_w)^-1`: the weights are `1 / sigma_j` of a known noise (FIGAROH's WLS,
    /// `C = (W^T S^-1 W)^-1`).
    FromWeights,
}

/// A least-squares problem: a stacked regressor and its measurements, compressed.
///
/// [`LsProblem::new`] reads `W` once: for each joint it keeps the `(p+1) x (p+1)`
/// triangular factor of the Householder QR of `[W_j  tau_j]` (rows of joint `j`;
/// columns that are zero in those rows are skipped). All
/// solves, weightings and column subsets are then computed from these factors
/// (`W_j = Q_j R_j` whatever the columns kept), never from `W^T W`.
#[derive(Debug, Clone)]
pub struct LsProblem {
    rows: JointRows,
    n: usize,
    /// Per joint, `k_j x (n+1)`: `F_j` with `[W_j tau_j] = Q_j F_j` (`Q_j` with
    /// orthonormal columns): the R of the QR of the joint's non-zero columns and its
    /// torque, spread back to their column indices (so not triangular when some columns
    /// are zero in that joint's rows); trailing zero rows dropped (so `k_j <= rows`).
    factors: Vec<DMatrix<f64>>,
    /// `1^T W`, for the mean of the estimated torque.
    col_sums: Vec<f64>,
    /// `1^T tau`.
    tau_sum: f64,
}

/// A least-squares solution and its statistics. Fields other than `status`, `columns`,
/// `weights`, `rank` and `condition_number` are NaN unless `status` is
/// [`Status::Solved`] (with
/// [`Status::NoDegreesOfFreedom`], `phi` and the torque fit are valid).
#[derive(Debug, Clone)]
pub struct Fit {
    /// The outcome.
    pub status: Status,
    /// The columns of `W` used, in order: `phi[i]` is the parameter of column
    /// `columns[i]`.
    pub columns: Vec<usize>,
    /// Number of columns of the problem's `W` (for [`Fit::validate`]).
    pub n_columns: usize,
    /// The solution.
    pub phi: DVector<f64>,
    /// The weight of each joint's rows (`1 / sigma_j` for WLS, 1 for OLS).
    pub weights: Vec<f64>,
    /// Numerical rank of the weighted regressor: singular values above
    /// `max(rows, cols) * eps * s_max` (numpy's `matrix_rank` rule).
    pub rank: usize,
    /// 2-norm condition number of the weighted regressor, `s_max / s_min`.
    pub condition_number: f64,
    /// `||r_w||^2 / (rows - cols)`, the variance of the weighted residual (for OLS the
    /// torque residual's; for WLS it should be close to 1).
    pub sigma2: f64,
    /// Covariance of `phi` (see [`Covariance`]): `sigma^2 R^-1 R^-T` for OLS,
    /// `R_w^-1 R_w^-T` for WLS.
    pub covariance: DMatrix<f64>,
    /// Standard deviation of each parameter, `sqrt(cov_ii)`.
    pub std: DVector<f64>,
    /// Relative standard deviation in percent, `100 std_i / |phi_i|` (FIGAROH's
    /// `relative_stdev`, unrounded).
    pub rel_std: DVector<f64>,
    /// `||tau - W phi||` (unweighted).
    pub residual_norm: f64,
    /// `||tau - W phi|| / ||tau||`.
    pub relative_residual: f64,
    /// Torque RMSE over all rows, `sqrt(||r||^2 / rows)` (unweighted).
    pub rmse: f64,
    /// Torque RMSE of each joint's rows.
    pub rmse_per_joint: Vec<f64>,
    /// Pearson correlation between measured and estimated torque over all rows
    /// (FIGAROH's `np.corrcoef(tau, W phi)[0, 1]`).
    pub correlation: f64,
    /// Number of rows.
    pub n_rows: usize,
}

/// Statistics of a solution on another data set (cross-validation).
#[derive(Debug, Clone, PartialEq)]
pub struct Validation {
    /// Torque RMSE over all rows.
    pub rmse: f64,
    /// Torque RMSE of each joint.
    pub rmse_per_joint: Vec<f64>,
    /// Pearson correlation between measured and estimated torque.
    pub correlation: f64,
    /// `||tau - W phi|| / ||tau||`.
    pub relative_residual: f64,
}

impl LsProblem {
    /// Checks the shapes and compresses `W` (`rows.n_rows() x p`, joint-major) and
    /// `tau` (`rows.n_rows()`).
    ///
    /// Errors: `W` or `tau` with another number of rows than the layout, `W` with no
    /// column or fewer rows than columns, a non-finite entry.
    pub fn new(w: &DMatrix<f64>, tau: &DVector<f64>, rows: JointRows) -> Result<Self, SolveError> {
        let (m, n) = w.shape();
        if m != rows.n_rows() {
            return Err(SolveError::RowMismatch {
                what: "W",
                expected: rows.n_rows(),
                found: m,
            });
        }
        if tau.len() != m {
            return Err(SolveError::RowMismatch {
                what: "tau",
                expected: m,
                found: tau.len(),
            });
        }
        if n == 0 {
            return Err(SolveError::NoColumns { what: "W" });
        }
        if m < n {
            return Err(SolveError::TooFewRows {
                what: "W",
                rows: m,
                cols: n,
            });
        }
        check_finite("W", w.as_slice(), m)?;
        check_finite("tau", tau.as_slice(), m)?;

        let wd = w.as_slice();
        let td = tau.as_slice();
        // One factor (and the column sums) per joint block. Columns that are zero in a
        // joint's rows (parameters that joint's equation does not involve: bodies before
        // it, other joints' friction and rotor inertia) are left out of its QR and come
        // back as zero columns of its factor: [W_j tau_j] = Q_j F_j still holds, for a
        // fraction of the work on a serial robot.
        let compress = |j: usize| {
            let range = rows.range(j);
            let nz: Vec<usize> = (0..n)
                .filter(|&c| !all_zero(&wd[c * m + range.start..c * m + range.end]))
                .collect();
            let k = nz.len();
            let mut sums = vec![0.0; n];
            let mut acc = TriAccumulator::new(k + 1);
            acc.push_rows(range.len(), |col, row0, out| {
                let start = range.start + row0;
                let src = if col < k {
                    let c = nz[col];
                    &wd[c * m + start..c * m + start + out.len()]
                } else {
                    &td[start..start + out.len()]
                };
                out.copy_from_slice(src);
                if col < k {
                    sums[nz[col]] += sum(src);
                }
            });
            let small = acc.finish();
            // Trailing zero rows of the small factor (all rows past the joint's row count,
            // generically) are not kept.
            let kr = (0..k + 1)
                .rev()
                .find(|&r| small.row(r).iter().any(|v| *v != 0.0))
                .map_or(0, |r| r + 1);
            let mut f = DMatrix::zeros(kr, n + 1);
            for (sc, &c) in nz.iter().chain(std::iter::once(&n)).enumerate() {
                f.view_mut((0, c), (kr, 1))
                    .copy_from(&small.view((0, sc), (kr, 1)));
            }
            (f, sums)
        };
        let nj = rows.n_joints();
        // Joints are independent and could be compressed on several threads; on the
        // 2-core machines this runs on, shared with other work, that was slower.
        let parts: Vec<(DMatrix<f64>, Vec<f64>)> = (0..nj).map(compress).collect();
        let mut col_sums = vec![0.0; n];
        let mut factors = Vec::with_capacity(nj);
        for (f, sums) in parts {
            for (c, s) in col_sums.iter_mut().zip(&sums) {
                *c += s;
            }
            factors.push(f);
        }
        Ok(LsProblem {
            rows,
            n,
            factors,
            col_sums,
            tau_sum: sum(td),
        })
    }

    /// Number of columns (parameters) of `W`.
    pub fn n_columns(&self) -> usize {
        self.n
    }

    /// The row layout.
    pub fn rows(&self) -> &JointRows {
        &self.rows
    }

    /// Ordinary least squares on all columns.
    pub fn ols(&self) -> Fit {
        let cols: Vec<usize> = (0..self.n).collect();
        self.solve(
            &cols,
            &vec![1.0; self.rows.n_joints()],
            Covariance::Estimated,
        )
    }

    /// Weighted least squares (Gautier's weighting) on all columns: an OLS pass, one
    /// weight `1 / sigma_j` per joint from its residual ([`JointVariance`]), then least
    /// squares on the weighted rows with covariance `(W^T S^-1 W)^-1`
    /// ([`Covariance::FromWeights`]), as FIGAROH.
    pub fn wls(&self, variance: JointVariance) -> Fit {
        self.wls_from(&self.ols(), variance)
    }

    /// [`LsProblem::wls`] from its OLS pass `ols` (this problem's [`LsProblem::ols`]),
    /// for callers that already have it.
    pub fn wls_from(&self, ols: &Fit, variance: JointVariance) -> Fit {
        let cols: Vec<usize> = (0..self.n).collect();
        match self.wls_weights(ols, variance) {
            Ok(w) => self.solve(&cols, &w, Covariance::FromWeights),
            Err(bad) => Fit::failed(
                if ols.status == Status::Solved {
                    Status::JointVarianceUndefined
                } else {
                    ols.status
                },
                cols,
                self.n,
                bad,
                ols.rank,
                self.rows.n_rows(),
                self.rows.n_joints(),
            ),
        }
    }

    /// The WLS weights `1 / sigma_j` for the columns of the OLS fit `ols` of this
    /// problem, or (when a variance is zero or undefined, or `ols` did not solve) the
    /// variances.
    pub fn wls_weights(&self, ols: &Fit, variance: JointVariance) -> Result<Vec<f64>, Vec<f64>> {
        let nj = self.rows.n_joints();
        if !matches!(ols.status, Status::Solved) {
            return Err(vec![f64::NAN; nj]);
        }
        let var: Vec<f64> = (0..nj)
            .map(|j| {
                let nr = self.rows.count(j);
                let (ss, dof) = match variance {
                    JointVariance::Figaroh => (ols.rmse_per_joint[j].powi(2) * nr as f64, nr),
                    JointVariance::Gautier => {
                        let (ss, rank) = self.own_residual(j, &ols.columns);
                        (ss, nr.saturating_sub(rank))
                    }
                };
                if dof > 0 {
                    ss / dof as f64
                } else {
                    f64::NAN
                }
            })
            .collect();
        if var.iter().all(|v| v.is_finite() && *v > 0.0) {
            Ok(var.iter().map(|v| 1.0 / v.sqrt()).collect())
        } else {
            Err(var)
        }
    }

    /// Joint `j`'s rows alone, columns `columns`: the residual sum of squares of their
    /// least-squares fit and the numerical rank of `W_j`, by a column-pivoted
    /// (rank-revealing) QR of the small factor, so that parameters absent from joint
    /// `j`'s equation (zero or dependent columns of `W_j`) are handled.
    pub(crate) fn own_residual(&self, j: usize, columns: &[usize]) -> (f64, usize) {
        let f = &self.factors[j];
        let k = f.nrows();
        let a = DMatrix::from_fn(k, columns.len(), |r, c| f[(r, columns[c])]);
        let t = f.view((0, self.n), (k, 1)).column(0).into_owned();
        let qr = a.col_piv_qr();
        let (q, r) = (qr.q(), qr.r());
        let d = r.nrows().min(r.ncols());
        let r00 = if d > 0 { r[(0, 0)].abs() } else { 0.0 };
        let tol = self.rows.count(j).max(columns.len()) as f64 * f64::EPSILON * r00;
        let rank = (0..d).take_while(|&i| r[(i, i)].abs() > tol).count();
        let mut resid = t;
        for i in 0..rank {
            let qi = q.column(i);
            let c = qi.dot(&resid);
            resid.axpy(-c, &qi, 1.0);
        }
        (resid.norm_squared(), rank)
    }

    /// Least squares on the columns `columns` of `W` (in that order) with the rows of
    /// joint `j` multiplied by `weights[j]`.
    ///
    /// Errors: a column out of range or repeated, no column, `weights` not one per
    /// joint, a weight not finite and positive, fewer rows than columns.
    pub fn fit(
        &self,
        columns: &[usize],
        weights: &[f64],
        covariance: Covariance,
    ) -> Result<Fit, SolveError> {
        self.check_columns(columns)?;
        self.check_weights(weights)?;
        Ok(self.solve(columns, weights, covariance))
    }

    /// The least-squares problem on columns `columns` with the rows of joint `j`
    /// multiplied by `weights[j]`, compressed: `(R, z, rho2)` with `R` upper triangular
    /// (`p x p`, `p = columns.len()`) such that for every `x`
    /// `sum_j weights[j]^2 ||tau_j - W_j[:, columns] x||^2 = ||R x - z||^2 + rho2`.
    /// Computed from the per-joint factors (no pass over `W`). For solvers of other
    /// objectives on the same data (e.g. the physically consistent fit).
    ///
    /// Errors: as [`LsProblem::fit`] (columns, weights), except that fewer rows than
    /// columns is accepted.
    pub fn weighted_factor(
        &self,
        columns: &[usize],
        weights: &[f64],
    ) -> Result<(DMatrix<f64>, DVector<f64>, f64), SolveError> {
        self.check_columns(columns)?;
        self.check_weights(weights)?;
        Ok(self.factor(columns, weights))
    }

    /// [`LsProblem::weighted_factor`] of valid `columns` and `weights`.
    fn factor(&self, columns: &[usize], weights: &[f64]) -> (DMatrix<f64>, DVector<f64>, f64) {
        let p = columns.len();
        let n = self.n;
        let mut acc = TriAccumulator::new(p + 1);
        for (j, f) in self.factors.iter().enumerate() {
            let d = weights[j];
            acc.push_rows(f.nrows(), |col, row0, out| {
                let src = if col < p { columns[col] } else { n };
                for (i, o) in out.iter_mut().enumerate() {
                    *o = d * f[(row0 + i, src)];
                }
            });
        }
        let ra = acc.finish();
        (
            ra.view((0, 0), (p, p)).into_owned(),
            ra.view((0, p), (p, 1)).column(0).into_owned(),
            ra[(p, p)] * ra[(p, p)],
        )
    }

    /// The torque fit of given parameter values `phi` on columns `columns` (unweighted):
    /// RMSE over all rows and per joint, correlation, relative residual — the
    /// statistics of [`Fit`], for values that did not come from a least-squares solve.
    ///
    /// Errors: a column out of range or repeated, `phi` not one value per column or
    /// not finite.
    pub fn evaluate(
        &self,
        columns: &[usize],
        phi: &DVector<f64>,
    ) -> Result<Validation, SolveError> {
        self.check_columns(columns)?;
        if phi.len() != columns.len() {
            return Err(SolveError::RowMismatch {
                what: "phi (one value per column)",
                expected: columns.len(),
                found: phi.len(),
            });
        }
        check_finite("phi", phi.as_slice(), phi.len())?;
        Ok(self.stats(columns, phi))
    }

    /// The unweighted torque statistics of `phi` on valid `columns`, from the per-joint
    /// factors: `tau_j - W_j phi = Q_j (F_j[:, tau] - F_j[:, cols] phi)`.
    fn stats(&self, columns: &[usize], phi: &DVector<f64>) -> Validation {
        let n = self.n;
        let m = self.rows.n_rows();
        let nj = self.rows.n_joints();
        let mut ss = vec![0.0; nj];
        let (mut stt, mut see, mut ste) = (0.0, 0.0, 0.0);
        for (j, f) in self.factors.iter().enumerate() {
            let mut est = DVector::zeros(f.nrows());
            for (&c, x) in columns.iter().zip(phi.iter()) {
                est.axpy(*x, &f.column(c), 1.0);
            }
            let t = f.column(n);
            ss[j] = (t - &est).norm_squared();
            stt += t.norm_squared();
            see += est.norm_squared();
            ste += t.dot(&est);
        }
        let se: f64 = columns
            .iter()
            .zip(phi.iter())
            .map(|(&c, x)| self.col_sums[c] * x)
            .sum();
        let ss_total: f64 = ss.iter().sum();
        Validation {
            rmse: (ss_total / m as f64).sqrt(),
            rmse_per_joint: (0..nj)
                .map(|j| (ss[j] / self.rows.count(j) as f64).sqrt())
                .collect(),
            correlation: pearson(m as f64, self.tau_sum, se, stt, see, ste),
            relative_residual: ss_total.sqrt() / stt.sqrt(),
        }
    }

    fn check_columns(&self, columns: &[usize]) -> Result<(), SolveError> {
        if columns.is_empty() {
            return Err(SolveError::NoColumns { what: "columns" });
        }
        let mut seen = vec![false; self.n];
        for &c in columns {
            if c >= self.n || seen[c] {
                return Err(SolveError::BadColumn {
                    what: "columns",
                    index: c,
                    cols: self.n,
                });
            }
            seen[c] = true;
        }
        Ok(())
    }

    fn check_weights(&self, weights: &[f64]) -> Result<(), SolveError> {
        if weights.len() != self.rows.n_joints() {
            return Err(SolveError::RowMismatch {
                what: "weights (one per joint)",
                expected: self.rows.n_joints(),
                found: weights.len(),
            });
        }
        if let Some(&bad) = weights.iter().find(|w| !(w.is_finite() && **w > 0.0)) {
            return Err(SolveError::BadOption {
                what: "weight",
                value: bad,
                expected: "a finite positive number",
            });
        }
        Ok(())
    }

    /// The solve itself; `columns` and `weights` are valid.
    pub(crate) fn solve(&self, columns: &[usize], weights: &[f64], covariance: Covariance) -> Fit {
        let p = columns.len();
        let n = self.n;
        let m = self.rows.n_rows();
        let nj = self.rows.n_joints();

        // R of the weighted, column-selected [W tau], from the per-joint factors.
        let (r, z, rr_w) = self.factor(columns, weights);

        let sv = r.singular_values();
        let s_max = sv.iter().cloned().fold(0.0, f64::max);
        let s_min = sv.iter().cloned().fold(f64::INFINITY, f64::min);
        let tol = m.max(p) as f64 * f64::EPSILON * s_max;
        let rank = sv.iter().filter(|&&s| s > tol).count();
        let failed = |status| Fit {
            condition_number: s_max / s_min,
            ..Fit::failed(status, columns.to_vec(), n, weights.to_vec(), rank, m, nj)
        };
        if rank < p {
            return failed(Status::RankDeficient);
        }
        let Some(rinv) = r.solve_upper_triangular(&DMatrix::identity(p, p)) else {
            return failed(Status::RankDeficient);
        };
        let phi = &rinv * &z;
        let cov_unit = &rinv * rinv.transpose();
        let dof = m - p;
        let sigma2 = if dof > 0 { rr_w / dof as f64 } else { f64::NAN };
        let (status, covariance) = match covariance {
            Covariance::Estimated if dof == 0 => (
                Status::NoDegreesOfFreedom,
                DMatrix::from_element(p, p, f64::NAN),
            ),
            Covariance::Estimated => (Status::Solved, cov_unit * sigma2),
            Covariance::FromWeights if dof == 0 => (Status::NoDegreesOfFreedom, cov_unit),
            Covariance::FromWeights => (Status::Solved, cov_unit),
        };
        let std = covariance.diagonal().map(|v| v.sqrt());
        let rel_std = DVector::from_fn(p, |i, _| 100.0 * std[i] / phi[i].abs());

        let v = self.stats(columns, &phi);
        Fit {
            status,
            columns: columns.to_vec(),
            n_columns: n,
            phi,
            weights: weights.to_vec(),
            rank,
            condition_number: s_max / s_min,
            sigma2,
            covariance,
            std,
            rel_std,
            residual_norm: v.rmse * (m as f64).sqrt(),
            relative_residual: v.relative_residual,
            rmse: v.rmse,
            rmse_per_joint: v.rmse_per_joint,
            correlation: v.correlation,
            n_rows: m,
        }
    }
}

/// `x` has no non-zero entry (branch-free within blocks, so that it vectorises).
fn all_zero(x: &[f64]) -> bool {
    x.chunks(64)
        .all(|b| b.iter().fold(true, |z, v| z & (*v == 0.0)))
}

/// `sum x` with 8 partial sums (so that it vectorises).
fn sum(x: &[f64]) -> f64 {
    let mut acc = [0.0f64; 8];
    let ch = x.chunks_exact(8);
    let rest: f64 = ch.remainder().iter().sum();
    for c in ch {
        for l in 0..8 {
            acc[l] += c[l];
        }
    }
    ((acc[0] + acc[4]) + (acc[1] + acc[5])) + ((acc[2] + acc[6]) + (acc[3] + acc[7])) + rest
}

/// Pearson correlation from sums: `n`, `sum t`, `sum e`, `sum t^2`, `sum e^2`, `sum t e`.
fn pearson(n: f64, st: f64, se: f64, stt: f64, see: f64, ste: f64) -> f64 {
    let cov = ste - st * se / n;
    let vt = stt - st * st / n;
    let ve = see - se * se / n;
    cov / (vt * ve).sqrt()
}

impl Fit {
    fn failed(
        status: Status,
        columns: Vec<usize>,
        n_columns: usize,
        weights: Vec<f64>,
        rank: usize,
        n_rows: usize,
        n_joints: usize,
    ) -> Fit {
        let p = columns.len();
        let nan_v = DVector::from_element(p, f64::NAN);
        Fit {
            status,
            columns,
            n_columns,
            phi: nan_v.clone(),
            weights,
            rank,
            condition_number: f64::NAN,
            sigma2: f64::NAN,
            covariance: DMatrix::from_element(p, p, f64::NAN),
            std: nan_v.clone(),
            rel_std: nan_v,
            residual_norm: f64::NAN,
            relative_residual: f64::NAN,
            rmse: f64::NAN,
            rmse_per_joint: vec![f64::NAN; n_joints],
            correlation: f64::NAN,
            n_rows,
        }
    }

    /// Cross-validation: the statistics of this solution on another data set `w`
    /// (all `n_columns` columns, joint-major rows as `rows`) and `tau`.
    ///
    /// Errors: shapes that do not agree, a non-finite entry.
    pub fn validate(
        &self,
        w: &DMatrix<f64>,
        tau: &DVector<f64>,
        rows: &JointRows,
    ) -> Result<Validation, SolveError> {
        let (m, n) = w.shape();
        if n != self.n_columns {
            return Err(SolveError::ColumnMismatch {
                what: "W_val",
                expected: self.n_columns,
                found: n,
            });
        }
        if m != rows.n_rows() {
            return Err(SolveError::RowMismatch {
                what: "W_val",
                expected: rows.n_rows(),
                found: m,
            });
        }
        if tau.len() != m {
            return Err(SolveError::RowMismatch {
                what: "tau_val",
                expected: m,
                found: tau.len(),
            });
        }
        check_finite("W_val", w.as_slice(), m)?;
        check_finite("tau_val", tau.as_slice(), m)?;
        let mut est = DVector::zeros(m);
        for (&c, &x) in self.columns.iter().zip(self.phi.iter()) {
            est.axpy(x, &w.column(c), 1.0);
        }
        let r = tau - &est;
        let rmse_per_joint = (0..rows.n_joints())
            .map(|j| (r.rows_range(rows.range(j)).norm_squared() / rows.count(j) as f64).sqrt())
            .collect();
        Ok(Validation {
            rmse: (r.norm_squared() / m as f64).sqrt(),
            rmse_per_joint,
            correlation: pearson(
                m as f64,
                tau.sum(),
                est.sum(),
                tau.norm_squared(),
                est.norm_squared(),
                tau.dot(&est),
            ),
            relative_residual: r.norm() / tau.norm(),
        })
    }
}
