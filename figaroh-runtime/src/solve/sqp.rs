//! A sequential quadratic programming solver for small dense nonlinear programs
//! (`figaroh excite motion`; pure Rust, its QPs solved by clarabel):
//!
//! `min f(x)  s.t.  g(x) <= 0,  lb <= x <= ub`
//!
//! - Each iteration solves the QP of the quadratic model with a BFGS approximation of
//!   the Lagrangian's Hessian (Powell's damping keeps it positive definite) and the
//!   linearised constraints, inside a box trust region `|d_k| <= radius (ub_k - lb_k)`,
//!   in its *elastic* form: one slack `t >= 0` relaxes every linearised constraint
//!   (`g_i + J_i d <= t`) at a cost `rho t`, so the QP is always feasible, also from an
//!   infeasible start (Fletcher's Sl1QP, with the l-infinity norm).
//! - Steps are accepted on the l-infinity exact penalty `f + rho max(0, max_i g_i)` by
//!   the ratio of the actual to the predicted reduction; `rho` grows above the sum of
//!   the QP's multipliers (the exactness threshold of that penalty).
//! - A constraint enters the QP only when it can reach 0 within the trust region in its
//!   linearisation (`g_i + sum_k |J_ik| radius_k >= 0`): with thousands of samples most
//!   are far from active.
//!
//! The result is the best point found: the feasible one (largest violation at most
//! `feasibility`) of lowest `f`, else the one of smallest violation, with its status.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};

/// What the problem gives at a point.
#[derive(Clone, Debug, Default)]
pub struct Evaluation {
    /// The objective.
    pub f: f64,
    /// The constraints (`<= 0` is feasible), scaled to order 1.
    pub g: Vec<f64>,
    /// The objective's gradient (with derivatives; else empty).
    pub grad: Vec<f64>,
    /// The constraints' Jacobian, row-major `g.len() x n` (with derivatives; else empty).
    pub jac: Vec<f64>,
}

/// A nonlinear program for [`solve`].
pub trait Problem {
    /// Number of variables.
    fn n(&self) -> usize;
    /// Lower and upper bounds of the variables (finite).
    fn bounds(&self) -> (Vec<f64>, Vec<f64>);
    /// The objective and constraints at `x`; their derivatives too if `derivatives`.
    fn evaluate(&mut self, x: &[f64], derivatives: bool) -> Evaluation;
}

/// Options of [`solve`].
#[derive(Clone, Copy, Debug)]
pub struct SqpOptions {
    /// Most iterations (QPs solved).
    pub max_iterations: usize,
    /// Largest constraint value of a feasible point.
    pub feasibility: f64,
    /// Converged when the predicted reduction of the penalty falls below this (relative
    /// to `1 + |f|`) at a feasible point.
    pub tolerance: f64,
    /// Starting trust radius, as a fraction of each variable's range.
    pub radius: f64,
}

impl Default for SqpOptions {
    fn default() -> Self {
        SqpOptions {
            max_iterations: 100,
            feasibility: 1e-6,
            tolerance: 1e-7,
            radius: 0.1,
        }
    }
}

/// How [`solve`] ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum SqpStatus {
    /// The model predicts no further reduction at a feasible point.
    Converged,
    /// The iteration limit was reached first.
    MaxIterations,
    /// The trust region shrank to nothing without an acceptable step (a point the
    /// linearisation cannot improve: a local optimum of the penalty, or a kink).
    Stalled,
    /// A QP could not be solved (clarabel's status is kept).
    QpFailed(SolverStatus),
    /// Solved by IPOPT instead (feature `ipopt`): its `ApplicationReturnStatus` (0
    /// solved, 1 solved to an acceptable level, -1 the iteration limit, ...).
    Ipopt(i32),
}

impl SqpStatus {
    /// A short name for reports.
    pub fn name(self) -> &'static str {
        match self {
            SqpStatus::Converged => "converged",
            SqpStatus::MaxIterations => "max_iterations",
            SqpStatus::Stalled => "stalled",
            SqpStatus::QpFailed(_) => "qp_failed",
            SqpStatus::Ipopt(0 | 1) => "ipopt_solved",
            SqpStatus::Ipopt(-1) => "ipopt_max_iterations",
            SqpStatus::Ipopt(_) => "ipopt_failed",
        }
    }
}

/// One accepted iterate.
#[derive(Clone, Copy, Debug)]
pub struct Iterate {
    /// The objective.
    pub f: f64,
    /// Largest constraint value (0 when all hold).
    pub violation: f64,
}

/// What [`solve`] returns.
#[derive(Clone, Debug)]
pub struct SqpResult {
    /// The best point (see the module docs).
    pub x: Vec<f64>,
    /// Its evaluation (values only).
    pub eval: Evaluation,
    /// Its largest constraint value, 0 if none is positive.
    pub violation: f64,
    /// Whether `violation <= feasibility`.
    pub feasible: bool,
    /// How the iteration ended.
    pub status: SqpStatus,
    /// QPs solved.
    pub iterations: usize,
    /// Evaluations with derivatives, and values only.
    pub evaluations: (usize, usize),
    /// The accepted iterates, the start first.
    pub history: Vec<Iterate>,
}

fn violation(g: &[f64]) -> f64 {
    g.iter().fold(0.0f64, |m, &x| m.max(x))
}

/// Solves `problem` from `x0` (clipped to the bounds). `on_iteration` is called after
/// every QP with the iteration number and the current best objective.
pub fn solve(
    problem: &mut dyn Problem,
    x0: &[f64],
    opts: &SqpOptions,
    on_iteration: &mut dyn FnMut(usize, f64),
) -> SqpResult {
    let n = problem.n();
    let (lb, ub) = problem.bounds();
    let range: Vec<f64> = (0..n).map(|k| (ub[k] - lb[k]).max(1e-12)).collect();
    let mut x: Vec<f64> = (0..n).map(|k| x0[k].clamp(lb[k], ub[k])).collect();
    let mut ev = problem.evaluate(&x, true);
    let mut counts = (1usize, 0usize);
    let mut h = nalgebra::DMatrix::<f64>::identity(n, n);
    let mut first_update = true;
    let mut radius = opts.radius;
    let gmax = ev.grad.iter().fold(0.0f64, |m, g| m.max(g.abs()));
    let mut rho = 10.0 * (1.0 + gmax);
    let mut history = vec![Iterate {
        f: ev.f,
        violation: violation(&ev.g),
    }];
    let mut best = (x.clone(), ev.clone());
    let better = |a: &Evaluation, b: &Evaluation| {
        let (va, vb) = (violation(&a.g), violation(&b.g));
        let (fa, fb) = (va <= opts.feasibility, vb <= opts.feasibility);
        match (fa, fb) {
            (true, true) => a.f < b.f,
            (true, false) => true,
            (false, true) => false,
            (false, false) => va < vb,
        }
    };
    let mut status = SqpStatus::MaxIterations;
    let mut iterations = 0;
    let mut failures = 0;
    while iterations < opts.max_iterations {
        iterations += 1;
        let delta: Vec<f64> = range.iter().map(|r| radius * r).collect();
        let qp = match step_qp(&ev, &h, &x, &lb, &ub, &delta, rho) {
            Ok(qp) => qp,
            Err(s) => {
                failures += 1;
                radius *= 0.25;
                if failures >= 3 || radius < 1e-10 {
                    status = SqpStatus::QpFailed(s);
                    break;
                }
                continue;
            }
        };
        failures = 0;
        // Steering (Byrd, Nocedal, Waltz): when the linearised constraints cannot all
        // hold in the trust region, the step must still remove a tenth of the
        // infeasibility the best feasibility step (the QP without objective) removes;
        // else rho was too small for the objective's pull.
        let mut qp = qp;
        let v0 = violation(&ev.g);
        if qp.slack > 1e-9 {
            let flat = Evaluation {
                grad: vec![0.0; n],
                ..ev.clone()
            };
            let tiny = nalgebra::DMatrix::<f64>::identity(n, n) * 1e-8;
            if let Ok(best) = step_qp(&flat, &tiny, &x, &lb, &ub, &delta, 1.0) {
                while v0 - qp.slack < 0.1 * (v0 - best.slack) && rho < 1e10 {
                    rho *= 10.0;
                    match step_qp(&ev, &h, &x, &lb, &ub, &delta, rho) {
                        Ok(q) => qp = q,
                        Err(_) => break,
                    }
                }
            }
        }
        let phi = ev.f + rho * violation(&ev.g);
        let pred = -qp.objective + rho * violation(&ev.g);
        let feasible = violation(&ev.g) <= opts.feasibility;
        if pred <= opts.tolerance * (1.0 + ev.f.abs()) {
            if feasible {
                status = SqpStatus::Converged;
                break;
            }
            // Infeasible and no predicted progress: a larger penalty may still help.
            rho *= 10.0;
            if rho > 1e12 {
                status = SqpStatus::Stalled;
                break;
            }
            continue;
        }
        let merit = |e: &Evaluation| {
            if e.f.is_finite() {
                e.f + rho * violation(&e.g)
            } else {
                f64::INFINITY
            }
        };
        let mut xt: Vec<f64> = (0..n)
            .map(|k| (x[k] + qp.d[k]).clamp(lb[k], ub[k]))
            .collect();
        let trial = problem.evaluate(&xt, false);
        counts.1 += 1;
        let mut ratio = (phi - merit(&trial)) / pred;
        if std::env::var_os("FIGAROH_SQP_DEBUG").is_some() {
            let arg = (0..ev.g.len()).max_by(|&a, &b| ev.g[a].total_cmp(&ev.g[b]));
            eprintln!(
                "sqp {iterations}: f {:.6} viol {:.3e} (row {arg:?}) pred {pred:.3e} ratio {ratio:.3} radius {radius:.2e} rho {rho:.2e} slack {:.2e}",
                ev.f,
                violation(&ev.g),
                qp.slack
            );
        }
        if ratio < 0.1 && trial.f.is_finite() {
            // Second-order correction (the Maratos effect: a step along curved
            // constraints raises their violation to second order): the QP again with
            // the constraints' values at the trial point, less their linear change.
            let mut soc = ev.clone();
            for (i, gi) in soc.g.iter_mut().enumerate() {
                let jd: f64 = (0..n).map(|k| ev.jac[i * n + k] * qp.d[k]).sum();
                *gi = trial.g[i] - jd;
            }
            if let Ok(qp2) = step_qp(&soc, &h, &x, &lb, &ub, &delta, rho) {
                let x2: Vec<f64> = (0..n)
                    .map(|k| (x[k] + qp2.d[k]).clamp(lb[k], ub[k]))
                    .collect();
                let t2 = problem.evaluate(&x2, false);
                counts.1 += 1;
                let r2 = (phi - merit(&t2)) / pred;
                if r2 >= 0.1 {
                    xt = x2;
                    ratio = r2;
                }
            }
        }
        if ratio >= 0.1 {
            let new = problem.evaluate(&xt, true);
            counts.0 += 1;
            bfgs_update(
                &mut h,
                &mut first_update,
                &x,
                &xt,
                &ev,
                &new,
                &qp.multipliers,
            );
            let dmax = (0..n)
                .map(|k| (qp.d[k] / range[k]).abs())
                .fold(0.0f64, f64::max);
            if ratio > 0.75 && dmax >= 0.9 * radius {
                radius = (2.0 * radius).min(0.5);
            }
            x = xt;
            ev = new;
            history.push(Iterate {
                f: ev.f,
                violation: violation(&ev.g),
            });
            if better(&ev, &best.1) {
                best = (x.clone(), ev.clone());
            }
        } else {
            radius *= 0.25;
            if radius < 1e-9 {
                status = if feasible {
                    SqpStatus::Converged
                } else {
                    SqpStatus::Stalled
                };
                break;
            }
        }
        // The multipliers bound the exact penalty's threshold only when the linearised
        // constraints hold in the QP (t = 0: else they sum to rho by construction).
        let lambda_sum: f64 = qp.multipliers.iter().map(|(_, l)| l).sum();
        if qp.slack <= 1e-12 && rho < 1.5 * lambda_sum {
            rho = 2.0 * lambda_sum;
        }
        on_iteration(iterations, best.1.f);
    }
    let mut eval = best.1;
    eval.grad.clear();
    eval.jac.clear();
    let v = violation(&eval.g);
    SqpResult {
        x: best.0,
        violation: v,
        feasible: v <= opts.feasibility,
        eval,
        status,
        iterations,
        evaluations: counts,
        history,
    }
}

/// The solution of one QP.
struct QpStep {
    d: Vec<f64>,
    /// The elastic slack `t`.
    slack: f64,
    /// `grad^T d + d^T H d / 2 + rho t`.
    objective: f64,
    /// Multipliers of the constraints in the QP: (constraint index, value >= 0).
    multipliers: Vec<(usize, f64)>,
}

/// The elastic QP of the step (see the module docs).
fn step_qp(
    ev: &Evaluation,
    h: &nalgebra::DMatrix<f64>,
    x: &[f64],
    lb: &[f64],
    ub: &[f64],
    delta: &[f64],
    rho: f64,
) -> Result<QpStep, SolverStatus> {
    let n = x.len();
    let m = ev.g.len();
    let row = |i: usize| &ev.jac[i * n..(i + 1) * n];
    let selected: Vec<usize> = (0..m)
        .filter(|&i| {
            let reach: f64 = row(i).iter().zip(delta).map(|(j, d)| j.abs() * d).sum();
            ev.g[i] + reach >= 0.0
        })
        .collect();
    let nx = n + 1;
    // P: the upper triangle of H (t has no curvature).
    let (mut pi, mut pj, mut pv) = (Vec::new(), Vec::new(), Vec::new());
    for j in 0..n {
        for i in 0..=j {
            let v = 0.5 * (h[(i, j)] + h[(j, i)]);
            if v != 0.0 {
                pi.push(i);
                pj.push(j);
                pv.push(v);
            }
        }
    }
    let p = CscMatrix::new_from_triplets(nx, nx, pi, pj, pv);
    let mut q = ev.grad.clone();
    q.push(rho);
    let (mut ai, mut aj, mut av, mut b) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let mut r = 0;
    for &i in &selected {
        for (k, &v) in row(i).iter().enumerate() {
            if v != 0.0 {
                ai.push(r);
                aj.push(k);
                av.push(v);
            }
        }
        ai.push(r);
        aj.push(n);
        av.push(-1.0);
        b.push(-ev.g[i]);
        r += 1;
    }
    // t >= 0
    ai.push(r);
    aj.push(n);
    av.push(-1.0);
    b.push(0.0);
    r += 1;
    for k in 0..n {
        ai.push(r);
        aj.push(k);
        av.push(1.0);
        b.push((ub[k] - x[k]).min(delta[k]).max(0.0));
        r += 1;
        ai.push(r);
        aj.push(k);
        av.push(-1.0);
        b.push((x[k] - lb[k]).min(delta[k]).max(0.0));
        r += 1;
    }
    let a = CscMatrix::new_from_triplets(r, nx, ai, aj, av);
    let cones = [SupportedConeT::NonnegativeConeT(r)];
    let settings = DefaultSettings {
        verbose: false,
        max_iter: 200,
        ..DefaultSettings::default()
    };
    let mut solver = DefaultSolver::new(&p, &q, &a, &b, &cones, settings)
        .map_err(|_| SolverStatus::NumericalError)?;
    solver.solve();
    let sol = &solver.solution;
    match sol.status {
        SolverStatus::Solved | SolverStatus::AlmostSolved => {}
        s => return Err(s),
    }
    let d = sol.x[..n].to_vec();
    let t = sol.x[n].max(0.0);
    let hd = h * nalgebra::DVector::from_column_slice(&d);
    let objective = ev.grad.iter().zip(&d).map(|(g, d)| g * d).sum::<f64>()
        + 0.5 * d.iter().zip(hd.iter()).map(|(a, b)| a * b).sum::<f64>()
        + rho * t;
    let multipliers = selected
        .iter()
        .enumerate()
        .map(|(r, &i)| (i, sol.z[r].max(0.0)))
        .filter(|(_, l)| *l > 0.0)
        .collect();
    Ok(QpStep {
        d,
        slack: t,
        objective,
        multipliers,
    })
}

/// The damped BFGS update of `h` for the step `x -> xt` with the Lagrangian's gradients
/// at the QP's multipliers (Powell's damping; the first update scales `h` first).
fn bfgs_update(
    h: &mut nalgebra::DMatrix<f64>,
    first: &mut bool,
    x: &[f64],
    xt: &[f64],
    old: &Evaluation,
    new: &Evaluation,
    multipliers: &[(usize, f64)],
) {
    let n = x.len();
    let grad_l = |e: &Evaluation| {
        let mut g = nalgebra::DVector::from_column_slice(&e.grad);
        for &(i, l) in multipliers {
            for k in 0..n {
                g[k] += l * e.jac[i * n + k];
            }
        }
        g
    };
    let s = nalgebra::DVector::from_iterator(n, (0..n).map(|k| xt[k] - x[k]));
    let mut y = grad_l(new) - grad_l(old);
    let ss = s.dot(&s);
    if ss == 0.0 || !y.iter().all(|v| v.is_finite()) {
        return;
    }
    let sy = s.dot(&y);
    if *first && sy > 0.0 {
        let scale = y.dot(&y) / sy;
        if scale.is_finite() && scale > 0.0 {
            *h = nalgebra::DMatrix::identity(n, n) * scale;
        }
        *first = false;
    }
    let hs = &*h * &s;
    let shs = s.dot(&hs);
    if shs <= 0.0 {
        return;
    }
    if sy < 0.2 * shs {
        let theta = 0.8 * shs / (shs - sy);
        y = &y * theta + &hs * (1.0 - theta);
    }
    let sy = s.dot(&y);
    if sy <= 0.0 {
        return;
    }
    *h -= &hs * hs.transpose() / shs;
    *h += &y * y.transpose() / sy;
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// Hock & Schittkowski problem 71 (IPOPT's tutorial example): min x1 x4 (x1 + x2 +
    /// x3) + x3 s.t. x1 x2 x3 x4 >= 25, sum x_i^2 = 40 (two inequalities here),
    /// 1 <= x <= 5; optimum f* = 17.0140173 at (1, 4.7429994, 3.8211503, 1.3794082).
    pub(crate) struct Hs71;

    impl Problem for Hs71 {
        fn n(&self) -> usize {
            4
        }
        fn bounds(&self) -> (Vec<f64>, Vec<f64>) {
            (vec![1.0; 4], vec![5.0; 4])
        }
        fn evaluate(&mut self, x: &[f64], derivatives: bool) -> Evaluation {
            let f = x[0] * x[3] * (x[0] + x[1] + x[2]) + x[2];
            let prod = x[0] * x[1] * x[2] * x[3];
            let sq: f64 = x.iter().map(|v| v * v).sum();
            let g = vec![(25.0 - prod) / 25.0, (sq - 40.0) / 40.0, (40.0 - sq) / 40.0];
            let mut e = Evaluation {
                f,
                g,
                ..Evaluation::default()
            };
            if derivatives {
                e.grad = vec![
                    x[3] * (2.0 * x[0] + x[1] + x[2]),
                    x[0] * x[3],
                    x[0] * x[3] + 1.0,
                    x[0] * (x[0] + x[1] + x[2]),
                ];
                let dp = [
                    x[1] * x[2] * x[3],
                    x[0] * x[2] * x[3],
                    x[0] * x[1] * x[3],
                    x[0] * x[1] * x[2],
                ];
                e.jac = dp.iter().map(|d| -d / 25.0).collect();
                e.jac.extend(x.iter().map(|v| 2.0 * v / 40.0));
                e.jac.extend(x.iter().map(|v| -2.0 * v / 40.0));
            }
            e
        }
    }

    #[test]
    fn solves_hock_schittkowski_71() {
        // (From (5, 1, 1, 5) it ends at another local minimum, f = 27.146 at
        // (1, 5, 1.449, 3.449): the problem is not convex.)
        for x0 in [
            [1.0, 5.0, 5.0, 1.0],
            [2.0, 2.0, 2.0, 2.0],
            [3.0, 3.0, 3.0, 3.0],
        ] {
            let r = solve(&mut Hs71, &x0, &SqpOptions::default(), &mut |_, _| {});
            assert!(r.feasible, "from {x0:?}: violation {}", r.violation);
            assert_eq!(r.status, SqpStatus::Converged, "from {x0:?}");
            assert!(
                (r.eval.f - 17.014_017_3).abs() < 1e-5,
                "from {x0:?}: f {} x {:?} {:?} it {}",
                r.eval.f,
                r.x,
                r.status,
                r.iterations
            );
            let xs = [1.0, 4.742_999_4, 3.821_150_3, 1.379_408_2];
            for k in 0..4 {
                // f is flat along the active constraints (from (3, 3, 3, 3): f within
                // 1e-8 of f* for x within 5e-4), so x is checked to 1e-3.
                assert!((r.x[k] - xs[k]).abs() < 1e-3, "from {x0:?}: x {:?}", r.x);
            }
        }
    }

    /// An infeasible start far outside a disc: the elastic QP still moves towards it.
    struct Disc;

    impl Problem for Disc {
        fn n(&self) -> usize {
            2
        }
        fn bounds(&self) -> (Vec<f64>, Vec<f64>) {
            (vec![-10.0; 2], vec![10.0; 2])
        }
        fn evaluate(&mut self, x: &[f64], derivatives: bool) -> Evaluation {
            // min -x0 s.t. (x0 - 3)^2 + (x1 - 3)^2 <= 1: optimum (4, 3).
            let g = vec![(x[0] - 3.0).powi(2) + (x[1] - 3.0).powi(2) - 1.0];
            let mut e = Evaluation {
                f: -x[0],
                g,
                ..Evaluation::default()
            };
            if derivatives {
                e.grad = vec![-1.0, 0.0];
                e.jac = vec![2.0 * (x[0] - 3.0), 2.0 * (x[1] - 3.0)];
            }
            e
        }
    }

    #[test]
    fn reaches_feasibility_from_an_infeasible_start() {
        let r = solve(
            &mut Disc,
            &[-9.0, -9.0],
            &SqpOptions::default(),
            &mut |_, _| {},
        );
        assert!(r.feasible, "violation {}", r.violation);
        assert!(
            (r.x[0] - 4.0).abs() < 1e-4 && (r.x[1] - 3.0).abs() < 1e-3,
            "{:?}",
            r.x
        );
        assert!(r.history.first().unwrap().violation > 100.0);
    }
}
