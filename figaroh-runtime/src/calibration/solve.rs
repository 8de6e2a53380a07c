//! The solvers: Levenberg-Marquardt and iterated linearised least squares, with
//! Tikhonov regularisation of the joint parameters and outlier rejection.
//!
//! LM is MINPACK's `lmder` as ported by the `levenberg-marquardt` crate (the method
//! FIGAROH uses through `scipy.optimize.least_squares(method="lm")`), fed our analytic
//! Jacobian. ILS is Gauss-Newton: at each iteration the linearised problem is solved by
//! SVD least squares and the full step taken; it stops when the step or the relative
//! cost change is below `1e-10`.
//!
//! Regularisation (`coeff_regularize = c`): the rows `sqrt(c) * theta_j` for every
//! selected joint parameter (not the base, tip or plane ones), as FIGAROH's examples.

use super::config::SolverKind;
use super::data::Posture;
use super::model::{CalibData, CalibModel, Group};
use levenberg_marquardt::{LeastSquaresProblem, LevenbergMarquardt, TerminationReason};
use nalgebra::{DMatrix, DVector, Dyn, VecStorage, U1};
use std::cell::RefCell;

/// How a calibration solve ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum FitStatus {
    /// The solver's convergence test passed (LM: MINPACK's `ftol`/`xtol`/`gtol`, or
    /// zero residuals; ILS: step or relative cost change below tolerance).
    Converged,
    /// The iteration cap (`max_iterations`) was reached first.
    MaxIterations,
    /// The solver could not go on (non-finite residuals, a failed SVD, a degenerate
    /// problem): the parameters are not a solution.
    Failed,
}

impl FitStatus {
    /// The word used in `summary.json` and the report.
    pub fn as_str(self) -> &'static str {
        match self {
            FitStatus::Converged => "converged",
            FitStatus::MaxIterations => "max_iterations",
            FitStatus::Failed => "failed",
        }
    }
}

impl std::fmt::Display for FitStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// How a fit ended.
#[derive(Clone, Debug)]
pub struct FitReport {
    /// How the (last) solve ended.
    pub status: FitStatus,
    /// The solver's own words.
    pub message: String,
    /// Jacobian evaluations (LM) / linearisations (ILS), over all outlier rounds.
    pub iterations: usize,
    /// Residual evaluations.
    pub evaluations: usize,
    /// Every parameter after the fit (the unselected ones at their starting value).
    pub theta: Vec<f64>,
    /// Standard deviation of every parameter (NaN for unselected ones).
    pub std: Vec<f64>,
    /// Posture indices (into the calibration set) excluded as outliers.
    pub excluded: Vec<usize>,
    /// Weighted residual norm squared / (rows - parameters).
    pub sigma2: f64,
}

/// Residuals, and the Jacobian if computed.
type Evaluated = (Vec<f64>, Option<DMatrix<f64>>);

struct Problem<'a> {
    cm: &'a CalibModel,
    /// The evaluations' working state (the model itself is never changed).
    data: RefCell<CalibData>,
    postures: &'a [Posture],
    selected: &'a [usize],
    reg: Vec<bool>,
    sqrt_c: f64,
    theta: Vec<f64>,
    /// Residuals at the current parameters, and the Jacobian once asked for (LM
    /// evaluates many trial points whose Jacobian it never needs).
    cache: RefCell<Option<Evaluated>>,
    evals: RefCell<usize>,
    jacs: RefCell<usize>,
}

impl Problem<'_> {
    fn full(&self, x: &[f64]) -> Vec<f64> {
        let mut t = self.theta.clone();
        for (k, &i) in self.selected.iter().enumerate() {
            t[i] = x[k];
        }
        t
    }

    /// Residuals (with the regularisation rows) at `x`, and their Jacobian if asked.
    fn eval_with(&self, x: &[f64], jacobian: bool) -> Evaluated {
        let t = self.full(x);
        let ev = self
            .cm
            .evaluate_with(&mut self.data.borrow_mut(), &t, self.postures, jacobian);
        let nreg = self.reg.iter().filter(|&&b| b).count();
        let m = ev.residuals.len();
        let mut r = ev.residuals;
        let mut j = ev.jacobian.map(|jfull| {
            let mut j = DMatrix::zeros(m + nreg, self.selected.len());
            for (k, &i) in self.selected.iter().enumerate() {
                j.view_mut((0, k), (m, 1)).copy_from(&jfull.column(i));
            }
            j
        });
        let mut row = m;
        for (k, &is_reg) in self.reg.iter().enumerate() {
            if is_reg {
                r.push(self.sqrt_c * x[k]);
                if let Some(j) = &mut j {
                    j[(row, k)] = self.sqrt_c;
                }
                row += 1;
            }
        }
        (r, j)
    }

    /// Residuals and Jacobian at `x` (one evaluation).
    fn eval(&self, x: &[f64]) -> (Vec<f64>, DMatrix<f64>) {
        *self.evals.borrow_mut() += 1;
        let (r, j) = self.eval_with(x, true);
        (r, j.expect("Jacobian requested"))
    }

    fn x0(&self) -> Vec<f64> {
        self.selected.iter().map(|&i| self.theta[i]).collect()
    }
}

impl LeastSquaresProblem<f64, Dyn, Dyn> for Problem<'_> {
    type ResidualStorage = VecStorage<f64, Dyn, U1>;
    type JacobianStorage = VecStorage<f64, Dyn, Dyn>;
    type ParameterStorage = VecStorage<f64, Dyn, U1>;

    fn set_params(&mut self, x: &DVector<f64>) {
        let xs: Vec<f64> = x.iter().copied().collect();
        *self.evals.borrow_mut() += 1;
        let (r, _) = self.eval_with(&xs, false);
        for (k, &i) in self.selected.iter().enumerate() {
            self.theta[i] = xs[k];
        }
        *self.cache.borrow_mut() = Some((r, None));
    }

    fn params(&self) -> DVector<f64> {
        DVector::from_vec(self.x0())
    }

    fn residuals(&self) -> Option<DVector<f64>> {
        let c = self.cache.borrow();
        let (r, _) = c.as_ref()?;
        r.iter()
            .all(|x| x.is_finite())
            .then(|| DVector::from_vec(r.clone()))
    }

    fn jacobian(&self) -> Option<DMatrix<f64>> {
        *self.jacs.borrow_mut() += 1;
        let mut c = self.cache.borrow_mut();
        let (_, j) = c.as_mut()?;
        if j.is_none() {
            *j = self.eval_with(&self.x0(), true).1;
        }
        j.clone()
    }
}

fn termination_words(t: &TerminationReason) -> (FitStatus, String) {
    let status = match t {
        TerminationReason::ResidualsZero
        | TerminationReason::Orthogonal
        | TerminationReason::Converged { .. } => FitStatus::Converged,
        TerminationReason::LostPatience => FitStatus::MaxIterations,
        _ => FitStatus::Failed,
    };
    let words = match t {
        // What `Problem` refuses: non-finite residuals or Jacobian.
        TerminationReason::User(what) => {
            format!("non-finite {what} (a measurement or a URDF value too large to compute with)")
        }
        other => format!("{other:?}"),
    };
    (status, words)
}

/// One fit of the `selected` parameters of `theta` on `postures`.
#[allow(clippy::too_many_arguments)]
fn fit_once(
    cm: &CalibModel,
    postures: &[Posture],
    theta: &[f64],
    selected: &[usize],
    coeff_regularize: f64,
    solver: SolverKind,
    max_iterations: usize,
) -> (Vec<f64>, FitStatus, String, usize, usize) {
    let reg: Vec<bool> = selected
        .iter()
        .map(|&i| coeff_regularize > 0.0 && matches!(cm.params[i].group, Group::Joint(_)))
        .collect();
    let reg_scale = cm.weights[0];

    let mut prob = Problem {
        cm,
        data: RefCell::new(cm.data()),
        postures,
        selected,
        reg,
        sqrt_c: coeff_regularize.sqrt() * reg_scale,
        theta: theta.to_vec(),
        cache: RefCell::new(None),
        evals: RefCell::new(0),
        jacs: RefCell::new(0),
    };
    match solver {
        SolverKind::Lm => {
            let x0 = prob.params();
            prob.set_params(&x0);
            let lm = LevenbergMarquardt::new()
                .with_ftol(1e-12)
                .with_xtol(1e-12)
                .with_gtol(1e-12)
                .with_patience(max_iterations.max(1));
            let (prob, report) = lm.minimize(prob);
            let (status, msg) = termination_words(&report.termination);
            let evals = *prob.evals.borrow();
            let jacs = *prob.jacs.borrow();
            (prob.theta.clone(), status, msg, jacs, evals)
        }
        SolverKind::Ils => {
            let mut x = prob.x0();
            let (mut r, mut j) = prob.eval(&x);
            let mut cost = r.iter().map(|v| v * v).sum::<f64>();
            let mut status = FitStatus::MaxIterations;
            let mut msg = format!("{max_iterations} linearisations without convergence");
            let mut its = 0;
            for _ in 0..max_iterations {
                // nalgebra's SVD does not end on non-finite entries (a measurement or a
                // URDF value of 1e308): stop first.
                if !(cost.is_finite() && j.iter().all(|x| x.is_finite())) {
                    status = FitStatus::Failed;
                    msg = "non-finite residuals or Jacobian (a measurement or a URDF value too large to compute with)".into();
                    break;
                }
                its += 1;
                let rv = DVector::from_vec(r.clone());
                let Ok(step) = j.clone().svd(true, true).solve(&rv, 1e-12) else {
                    status = FitStatus::Failed;
                    msg = "SVD failed".into();
                    break;
                };
                let xn: Vec<f64> = x.iter().zip(step.iter()).map(|(a, s)| a - s).collect();
                let (rn, jn) = prob.eval(&xn);
                let cn = rn.iter().map(|v| v * v).sum::<f64>();
                if !cn.is_finite() {
                    status = FitStatus::Failed;
                    msg = "non-finite residuals".into();
                    break;
                }
                let xnorm = xn.iter().map(|v| v * v).sum::<f64>().sqrt();
                let snorm = step.norm();
                let dcost = (cost - cn).abs() / cost.max(f64::MIN_POSITIVE);
                x = xn;
                r = rn;
                j = jn;
                cost = cn;
                if snorm <= 1e-10 * (xnorm + 1e-10) || dcost <= 1e-12 {
                    status = FitStatus::Converged;
                    msg = format!(
                        "step {snorm:.1e} / relative cost change {dcost:.1e} below tolerance"
                    );
                    break;
                }
            }
            let evals = *prob.evals.borrow();
            (prob.full(&x), status, msg, its, evals)
        }
    }
}

/// Fits, rejects outliers (postures whose worst position error exceeds `outlier_eps`
/// metres) and refits up to `outlier_rounds` times; then the standard deviations
/// `sigma^2 (J^T J)^-1` at the solution with `sigma^2 = |r|^2 / (rows - params)`.
#[allow(clippy::too_many_arguments)]
pub fn fit(
    cm: &CalibModel,
    postures: &[Posture],
    theta0: &[f64],
    selected: &[usize],
    coeff_regularize: f64,
    solver: SolverKind,
    max_iterations: usize,
    outlier_eps: Option<f64>,
    outlier_rounds: usize,
) -> FitReport {
    let mut excluded: Vec<usize> = Vec::new();
    let mut theta = theta0.to_vec();
    let mut iterations = 0;
    let mut evaluations = 0;
    let (mut status, mut message);
    let rows_pp = cm.rows_per_posture();
    let mut round = 0;
    loop {
        let kept: Vec<Posture> = postures
            .iter()
            .enumerate()
            .filter(|(i, _)| !excluded.contains(i))
            .map(|(_, p)| p.clone())
            .collect();
        let (t, s, m, its, ev) = fit_once(
            cm,
            &kept,
            &theta,
            selected,
            coeff_regularize,
            solver,
            max_iterations,
        );
        theta = t;
        status = s;
        message = m;
        iterations += its;
        evaluations += ev;
        let Some(eps) = outlier_eps else { break };
        if round >= outlier_rounds || status == FitStatus::Failed {
            break;
        }
        let evn = cm.evaluate(&theta, postures, false);
        let new: Vec<usize> = evn
            .errors
            .iter()
            .enumerate()
            .filter(|(i, _)| !excluded.contains(i))
            .filter(|(_, e)| {
                e.iter()
                    .map(|(p, _)| {
                        p.iter()
                            .filter(|x| x.is_finite())
                            .map(|x| x * x)
                            .sum::<f64>()
                            .sqrt()
                    })
                    .fold(0.0, f64::max)
                    > eps
            })
            .map(|(i, _)| i)
            .collect();
        let remaining = postures.len() - excluded.len() - new.len();
        if new.is_empty() || remaining * rows_pp <= selected.len() {
            break;
        }
        excluded.extend(new);
        excluded.sort_unstable();
        round += 1;
    }
    // Covariance at the solution, on the kept postures.
    let kept: Vec<Posture> = postures
        .iter()
        .enumerate()
        .filter(|(i, _)| !excluded.contains(i))
        .map(|(_, p)| p.clone())
        .collect();
    let ev = cm.evaluate(&theta, &kept, true);
    let jfull = ev.jacobian.unwrap();
    let mut j = jfull.select_columns(selected.iter());
    let mut r = ev.residuals;
    if coeff_regularize > 0.0 {
        let sc = coeff_regularize.sqrt() * cm.weights[0];
        let m = j.nrows();
        let regs: Vec<usize> = (0..selected.len())
            .filter(|&k| matches!(cm.params[selected[k]].group, Group::Joint(_)))
            .collect();
        j = j.insert_rows(m, regs.len(), 0.0);
        for (row, &k) in regs.iter().enumerate() {
            j[(m + row, k)] = sc;
            r.push(sc * theta[selected[k]]);
        }
    }
    let dof = r.len() as f64 - selected.len() as f64;
    let sigma2 = if dof > 0.0 {
        r.iter().map(|x| x * x).sum::<f64>() / dof
    } else {
        f64::NAN
    };
    let jtj = j.transpose() * &j;
    let mut std = vec![f64::NAN; theta.len()];
    if let Some(inv) = jtj.clone().try_inverse() {
        for (k, &i) in selected.iter().enumerate() {
            std[i] = (sigma2 * inv[(k, k)]).max(0.0).sqrt();
        }
    }
    FitReport {
        status,
        message,
        iterations,
        evaluations,
        theta,
        std,
        excluded,
        sigma2,
    }
}
