//! D-optimal weights over candidate postures, solved to a certified optimum.
//!
//! Candidate `i` contributes the rows `R_i` (rows x n: the measured components of its
//! markers, each divided by its noise standard deviation; columns the identifiable
//! parameters) of the calibration Jacobian at the nominal parameters, hence the
//! information matrix `X_i = R_i^T R_i` (FIGAROH paper, sec. II.D, eq. 12). A design
//! is a weight vector `w >= 0`, `sum w = 1`, with the information `M(w) = sum w_i X_i`;
//! the D-optimal design maximises `log det M(w)`, a concave function on the simplex.
//!
//! **The certificate** (Kiefer-Wolfowitz equivalence theorem): `w` is D-optimal if and
//! only if `d_i(w) = tr(M(w)^-1 X_i) <= n` for every candidate `i` (always
//! `sum w_i d_i = n`). Hence the gap `max_i d_i / n - 1 >= 0` is zero at the optimum,
//! and bounds the distance to it: the D-efficiency of `w`, `(det M(w) / det M*)^(1/n)`,
//! is at least `1 / (1 + gap)`. The solver stops when the gap over **every** candidate
//! is at most the tolerance (1e-6 by default); `d_i = ||L^-1 R_i^T||_F^2` with `M = L
//! L^T` (Cholesky), one triangular solve for all candidates at once.
//!
//! **The solver** ([`d_optimal`]): a few multiplicative iterations from uniform weights
//! (`w_i <- w_i d_i / n`, Titterington's algorithm) find the candidates worth keeping;
//! then a fully corrective loop: Newton's method for the weights on the kept set `S`
//! (gradient `d_i`, Hessian `-tr(M^-1 X_i M^-1 X_j)`, the constraint `sum w = 1` in the
//! KKT system, a weight that reaches zero leaves `S`), and after each Newton solve the
//! candidates outside `S` that violate the certificate join it. Newton converges
//! quadratically on `S`, so the loop ends with a gap near rounding error once `S`
//! holds the support.

use nalgebra::{Cholesky, DMatrix, DVector, Dyn};

/// The design criteria of an information matrix `M` (n x n): FIGAROH's `O1`, `O2`,
/// `O3` on `M`'s eigenvalues (its singular values).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Criteria {
    /// `log det M` (`-inf` when singular).
    pub log_det: f64,
    /// `O1 = det(M)^(1/n)`, the geometric mean of the eigenvalues.
    pub o1: f64,
    /// `O2`: the condition number (largest / smallest eigenvalue; `inf` when singular).
    pub o2: f64,
    /// `O3`: the smallest eigenvalue.
    pub o3: f64,
}

impl Criteria {
    /// The criteria of the symmetric matrix `m`.
    pub fn of(m: &DMatrix<f64>) -> Criteria {
        let n = m.nrows();
        let ev = m.clone().symmetric_eigenvalues();
        let (lo, hi) = ev
            .iter()
            .fold((f64::INFINITY, 0.0f64), |(a, b), &x| (a.min(x), b.max(x)));
        let log_det = if lo > 0.0 {
            ev.iter().map(|x| x.ln()).sum()
        } else {
            f64::NEG_INFINITY
        };
        Criteria {
            log_det,
            o1: (log_det / n as f64).exp(),
            o2: if lo > 0.0 { hi / lo } else { f64::INFINITY },
            o3: lo.max(0.0),
        }
    }
}

/// The candidates' rows, stacked for the kernels.
#[derive(Clone, Debug)]
pub struct Information {
    /// Parameters (columns).
    pub n: usize,
    /// Rows per candidate.
    pub rows: usize,
    /// `[R_0^T R_1^T ...]`: n x (candidates * rows).
    pub rt: DMatrix<f64>,
}

impl Information {
    /// From every candidate's rows `r[i]` (rows x n, all of the same shape).
    pub fn new(r: &[DMatrix<f64>]) -> Self {
        let n = r.first().map_or(0, |m| m.ncols());
        let rows = r.first().map_or(0, |m| m.nrows());
        let mut rt = DMatrix::zeros(n, rows * r.len());
        for (i, ri) in r.iter().enumerate() {
            rt.columns_mut(i * rows, rows).copy_from(&ri.transpose());
        }
        Information { n, rows, rt }
    }

    /// Number of candidates.
    pub fn len(&self) -> usize {
        self.rt.ncols().checked_div(self.rows).unwrap_or(0)
    }

    /// True with no candidate.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Candidate `i`'s `R_i^T` (n x rows).
    pub fn rt_of(&self, i: usize) -> nalgebra::DMatrixView<'_, f64> {
        self.rt.columns(i * self.rows, self.rows)
    }

    /// `M = sum_i w_i X_i` over the candidates `(i, w_i)`.
    pub fn matrix(&self, weights: impl IntoIterator<Item = (usize, f64)>) -> DMatrix<f64> {
        let mut m = DMatrix::zeros(self.n, self.n);
        for (i, w) in weights {
            if w != 0.0 {
                let r = self.rt_of(i);
                m.gemm(w, &r, &r.transpose(), 1.0);
            }
        }
        m
    }

    /// `[L^-1 R_i^T ...]` for the candidates `which` (n x rows * which), `M = L L^T`.
    pub fn whitened(&self, l: &Cholesky<f64, Dyn>, which: &[usize]) -> DMatrix<f64> {
        let r = self.rows;
        let mut b = DMatrix::zeros(self.n, r * which.len());
        for (c, &i) in which.iter().enumerate() {
            b.columns_mut(c * r, r).copy_from(&self.rt_of(i));
        }
        l.l_dirty()
            .solve_lower_triangular(&b)
            .expect("Cholesky factor has a non-zero diagonal")
    }

    /// `tr(M^-1 X_i)` for the candidates `which`, `M = L L^T`.
    pub fn variances(&self, l: &Cholesky<f64, Dyn>, which: &[usize]) -> Vec<f64> {
        let r = self.rows;
        let y = self.whitened(l, which);
        (0..which.len())
            .map(|c| y.columns(c * r, r).norm_squared())
            .collect()
    }

    /// `tr(M^-1 X_i)` for every candidate.
    pub fn all_variances(&self, l: &Cholesky<f64, Dyn>) -> Vec<f64> {
        let r = self.rows;
        let y = l
            .l_dirty()
            .solve_lower_triangular(&self.rt)
            .expect("Cholesky factor has a non-zero diagonal");
        (0..self.len())
            .map(|c| y.columns(c * r, r).norm_squared())
            .collect()
    }
}

/// The D-optimal weights and how they were reached.
#[derive(Clone, Debug)]
pub struct WeightSolution {
    /// One weight per candidate (sum 1).
    pub weights: Vec<f64>,
    /// `max_i tr(M^-1 X_i) / n - 1` over every candidate, at `weights`.
    pub gap: f64,
    /// `gap <= tolerance`: the weights are optimal to that tolerance.
    pub certified: bool,
    /// Multiplicative plus Newton iterations.
    pub iterations: usize,
    /// The criteria of `M(weights)`.
    pub criteria: Criteria,
}

/// `log det m` and the Cholesky factor of `m` (`None` unless positive definite).
/// Multiplicative iterations before the Newton loop.
const MULTIPLICATIVE: usize = 50;

pub(crate) fn log_det(m: &DMatrix<f64>) -> Option<(f64, Cholesky<f64, Dyn>)> {
    let c = Cholesky::new(m.clone())?;
    let ld = 2.0 * c.l_dirty().diagonal().iter().map(|x| x.ln()).sum::<f64>();
    ld.is_finite().then_some((ld, c))
}

/// Maximises `log det M(w)` over the simplex (see the module docs) until the gap is
/// at most `tolerance` or `max_iterations` are spent. `None` when the uniform design
/// is singular (the candidates do not determine the parameters).
pub(crate) fn d_optimal(
    info: &Information,
    tolerance: f64,
    max_iterations: usize,
) -> Option<WeightSolution> {
    let nc = info.len();
    let n = info.n as f64;
    let mut w = vec![1.0 / nc as f64; nc];
    let mut iterations = 0;
    let (_, mut chol) = log_det(&info.matrix(w.iter().copied().enumerate()))?;
    // Multiplicative iterations.
    for _ in 0..MULTIPLICATIVE.min(max_iterations / 2) {
        let d = info.all_variances(&chol);
        if d.iter().fold(0.0f64, |a, &b| a.max(b)) / n - 1.0 <= tolerance {
            break;
        }
        for (wi, di) in w.iter_mut().zip(&d) {
            *wi *= di / n;
        }
        let s: f64 = w.iter().sum();
        w.iter_mut().for_each(|x| *x /= s);
        iterations += 1;
        chol = log_det(&info.matrix(w.iter().copied().enumerate()))?.1;
    }
    // The kept set: the largest weights (at most 4n of them), which must determine
    // the parameters; the others join later if they violate the certificate.
    let mut order: Vec<usize> = (0..nc).collect();
    order.sort_by(|&a, &b| w[b].total_cmp(&w[a]));
    let wmax = w[order[0]];
    let mut set: Vec<usize> = order
        .iter()
        .copied()
        .take_while(|&i| w[i] > 1e-2 * wmax)
        .take(4 * info.n)
        .collect();
    if log_det(&info.matrix(set.iter().map(|&i| (i, w[i])))).is_none() {
        set = (0..nc).collect();
    }
    let total: f64 = set.iter().map(|&i| w[i]).sum();
    let mut ws: Vec<f64> = set.iter().map(|&i| w[i] / total).collect();
    let gap = loop {
        iterations += newton(
            info,
            &mut set,
            &mut ws,
            max_iterations.saturating_sub(iterations),
        );
        let m = info.matrix(set.iter().copied().zip(ws.iter().copied()));
        let (_, chol) = log_det(&m)?;
        let d = info.all_variances(&chol);
        let gap = d.iter().fold(0.0f64, |a, &b| a.max(b)) / n - 1.0;
        if gap <= tolerance || iterations >= max_iterations {
            break gap;
        }
        // Violators join the kept set (at weight 0: Newton gives them their weight).
        let mut out: Vec<usize> = (0..nc)
            .filter(|i| !set.contains(i) && d[*i] > n * (1.0 + tolerance))
            .collect();
        if out.is_empty() {
            // Only members violate: Newton has not converged on the set.
            iterations += 1;
            continue;
        }
        out.sort_by(|a, b| d[*b].total_cmp(&d[*a]));
        for &i in out.iter().take(10) {
            set.push(i);
            ws.push(0.0);
        }
    };
    let mut weights = vec![0.0; nc];
    for (&i, &x) in set.iter().zip(&ws) {
        weights[i] = x;
    }
    let criteria = Criteria::of(&info.matrix(weights.iter().copied().enumerate()));
    Some(WeightSolution {
        weights,
        gap,
        certified: gap <= tolerance,
        iterations,
        criteria,
    })
}

/// Newton's method for the weights `ws` of the candidates `set` (sum 1, >= 0);
/// candidates whose weight reaches zero leave the set. Returns the iterations spent
/// (at most `budget`).
fn newton(info: &Information, set: &mut Vec<usize>, ws: &mut Vec<f64>, budget: usize) -> usize {
    let r = info.rows;
    let mut its = 0;
    while its < budget.min(100) {
        let m = info.matrix(set.iter().copied().zip(ws.iter().copied()));
        let Some((f0, chol)) = log_det(&m) else { break };
        let s = set.len();
        let p = info.whitened(&chol, set);
        let g_full = p.transpose() * &p;
        let mut h = DMatrix::zeros(s + 1, s + 1);
        let mut g = DVector::zeros(s + 1);
        for a in 0..s {
            g[a] = (0..r).map(|k| g_full[(a * r + k, a * r + k)]).sum::<f64>();
            for c in a..s {
                let v = g_full.view((a * r, c * r), (r, r)).norm_squared();
                h[(a, c)] = v;
                h[(c, a)] = v;
            }
        }
        let reg = 1e-12 * (0..s).map(|a| h[(a, a)]).fold(0.0, f64::max);
        for a in 0..s {
            h[(a, a)] += reg;
            h[(a, s)] = 1.0;
            h[(s, a)] = 1.0;
        }
        let Some(x) = h.lu().solve(&g) else { break };
        let delta: Vec<f64> = (0..s).map(|a| x[a]).collect();
        // A zero weight that would go negative leaves the set before stepping.
        let leaving: Vec<usize> = (0..s).filter(|&a| ws[a] <= 0.0 && delta[a] < 0.0).collect();
        if !leaving.is_empty() {
            for &a in leaving.iter().rev() {
                set.remove(a);
                ws.remove(a);
            }
            its += 1;
            continue;
        }
        let slope: f64 = (0..s).map(|a| g[a] * delta[a]).sum();
        if slope <= 1e-13 * info.n as f64 {
            break;
        }
        // The full step, clipped at zero (several weights may leave at once); else
        // backtracking inside the simplex.
        let clipped: Vec<f64> = (0..s).map(|a| (ws[a] + delta[a]).max(0.0)).collect();
        let mut accepted = false;
        if let Some((f1, _)) =
            log_det(&info.matrix(set.iter().copied().zip(clipped.iter().copied())))
        {
            let tot: f64 = clipped.iter().sum();
            let f1 = f1 - info.n as f64 * tot.ln();
            if f1 >= f0 + 1e-4 * slope {
                *ws = clipped;
                accepted = true;
            }
        }
        let mut alpha = 1.0f64;
        for a in 0..s {
            if delta[a] < 0.0 {
                alpha = alpha.min(-ws[a] / delta[a]);
            }
        }
        for _ in 0..40 {
            if accepted {
                break;
            }
            let trial: Vec<f64> = (0..s)
                .map(|a| (ws[a] + alpha * delta[a]).max(0.0))
                .collect();
            let mt = info.matrix(set.iter().copied().zip(trial.iter().copied()));
            if let Some((f1, _)) = log_det(&mt) {
                if f1 >= f0 + 1e-4 * alpha * slope {
                    *ws = trial;
                    accepted = true;
                    break;
                }
            }
            alpha *= 0.5;
        }
        its += 1;
        if !accepted {
            break;
        }
        // Weights the step took to zero leave the set.
        let mut a = 0;
        while a < set.len() {
            if ws[a] <= 0.0 {
                set.remove(a);
                ws.remove(a);
            } else {
                a += 1;
            }
        }
        let t: f64 = ws.iter().sum();
        ws.iter_mut().for_each(|x| *x /= t);
    }
    its
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Quadratic regression `[1, x, x^2]` on a grid of [-1, 1]: the D-optimal design
    /// is known in closed form, weight 1/3 on each of -1, 0 and 1 (Kiefer & Wolfowitz
    /// 1960), with `det M* = 4/27`.
    #[test]
    fn quadratic_regression_has_its_textbook_optimum() {
        let xs: Vec<f64> = (0..21).map(|i| -1.0 + 0.1 * i as f64).collect();
        let rows: Vec<DMatrix<f64>> = xs
            .iter()
            .map(|&x| DMatrix::from_row_slice(1, 3, &[1.0, x, x * x]))
            .collect();
        let info = Information::new(&rows);
        let s = d_optimal(&info, 1e-9, 1000).unwrap();
        assert!(s.certified && s.gap <= 1e-9, "gap {}", s.gap);
        for (i, &w) in s.weights.iter().enumerate() {
            let expected = if [0, 10, 20].contains(&i) {
                1.0 / 3.0
            } else {
                0.0
            };
            assert!((w - expected).abs() < 1e-7, "x = {}: w = {w}", xs[i]);
        }
        assert!((s.criteria.log_det - (4.0f64 / 27.0).ln()).abs() < 1e-9);
    }

    /// Two rows per candidate (multiresponse): certified, and the certificate holds
    /// when recomputed with an explicit inverse.
    #[test]
    fn multiresponse_rows_are_certified() {
        let rows: Vec<DMatrix<f64>> = (0..40)
            .map(|i| {
                let t = i as f64 * 0.157;
                DMatrix::from_row_slice(2, 3, &[t.cos(), t.sin(), 1.0, -t.sin(), t.cos(), 0.3 * t])
            })
            .collect();
        let info = Information::new(&rows);
        let s = d_optimal(&info, 1e-8, 1000).unwrap();
        assert!(s.certified);
        let m = info.matrix(s.weights.iter().copied().enumerate());
        let minv = m.clone().try_inverse().unwrap();
        let max_d = rows
            .iter()
            .map(|r| (&minv * r.transpose() * r).trace())
            .fold(0.0f64, f64::max);
        assert!(max_d / 3.0 - 1.0 <= 1e-8);
    }
}
