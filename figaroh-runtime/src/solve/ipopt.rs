//! IPOPT (feature `ipopt`: the system library, Debian's `coinor-libipopt-dev`) behind
//! the same [`Problem`] as [`super::sqp`], for comparison: `min f(x)` s.t. `g(x) <= 0`,
//! `lb <= x <= ub`, exact gradients and dense Jacobian from the problem, the Hessian by
//! IPOPT's limited-memory quasi-Newton (the SQP's is BFGS too). The C interface of
//! `IpStdCInterface.h` (IPOPT 3.11 to 3.14).
#![allow(unsafe_code)]

use super::sqp::{Evaluation, Iterate, Problem, SqpResult, SqpStatus};
use std::ffi::{c_char, c_int, c_void, CString};

type Number = f64;
type Index = c_int;
type Bool = c_int;
type IpoptProblem = *mut c_void;

type EvalF = extern "C" fn(Index, *mut Number, Bool, *mut Number, *mut c_void) -> Bool;
type EvalGradF = extern "C" fn(Index, *mut Number, Bool, *mut Number, *mut c_void) -> Bool;
type EvalG = extern "C" fn(Index, *mut Number, Bool, Index, *mut Number, *mut c_void) -> Bool;
type EvalJacG = extern "C" fn(
    Index,
    *mut Number,
    Bool,
    Index,
    Index,
    *mut Index,
    *mut Index,
    *mut Number,
    *mut c_void,
) -> Bool;
type EvalH = extern "C" fn(
    Index,
    *mut Number,
    Bool,
    Number,
    Index,
    *mut Number,
    Bool,
    Index,
    *mut Index,
    *mut Index,
    *mut Number,
    *mut c_void,
) -> Bool;

#[link(name = "ipopt")]
extern "C" {
    fn CreateIpoptProblem(
        n: Index,
        x_l: *mut Number,
        x_u: *mut Number,
        m: Index,
        g_l: *mut Number,
        g_u: *mut Number,
        nele_jac: Index,
        nele_hess: Index,
        index_style: Index,
        eval_f: EvalF,
        eval_g: EvalG,
        eval_grad_f: EvalGradF,
        eval_jac_g: EvalJacG,
        eval_h: EvalH,
    ) -> IpoptProblem;
    fn FreeIpoptProblem(p: IpoptProblem);
    fn AddIpoptStrOption(p: IpoptProblem, key: *mut c_char, val: *mut c_char) -> Bool;
    fn AddIpoptNumOption(p: IpoptProblem, key: *mut c_char, val: Number) -> Bool;
    fn AddIpoptIntOption(p: IpoptProblem, key: *mut c_char, val: c_int) -> Bool;
    fn IpoptSolve(
        p: IpoptProblem,
        x: *mut Number,
        g: *mut Number,
        obj_val: *mut Number,
        mult_g: *mut Number,
        mult_x_l: *mut Number,
        mult_x_u: *mut Number,
        user_data: *mut c_void,
    ) -> c_int;
}

/// The problem and the evaluation at the last point IPOPT asked for.
struct State<'a> {
    problem: &'a mut dyn Problem,
    x: Vec<f64>,
    eval: Option<Evaluation>,
    evaluations: usize,
    on_iteration: &'a mut dyn FnMut(usize, f64),
}

impl State<'_> {
    /// The evaluation at `x` (with derivatives), computed once per point.
    fn at(&mut self, n: Index, x: *mut Number, new_x: Bool) -> &Evaluation {
        // SAFETY: IPOPT passes `x` with `n` values.
        let x = unsafe { std::slice::from_raw_parts(x, n as usize) };
        if new_x != 0 || self.eval.is_none() || self.x != x {
            self.x = x.to_vec();
            self.eval = Some(self.problem.evaluate(x, true));
            self.evaluations += 1;
        }
        self.eval.as_ref().expect("evaluated")
    }
}

fn state<'a>(user: *mut c_void) -> &'a mut State<'a> {
    // SAFETY: `user` is the `State` `solve` passed to IpoptSolve, alive for the call.
    unsafe { &mut *(user as *mut State) }
}

extern "C" fn eval_f(
    n: Index,
    x: *mut Number,
    new_x: Bool,
    obj: *mut Number,
    user: *mut c_void,
) -> Bool {
    let f = state(user).at(n, x, new_x).f;
    // SAFETY: IPOPT gives room for one value.
    unsafe { *obj = f };
    Bool::from(f.is_finite())
}

extern "C" fn eval_grad_f(
    n: Index,
    x: *mut Number,
    new_x: Bool,
    grad: *mut Number,
    user: *mut c_void,
) -> Bool {
    let e = state(user).at(n, x, new_x);
    // SAFETY: IPOPT gives room for `n` values.
    let out = unsafe { std::slice::from_raw_parts_mut(grad, n as usize) };
    out.copy_from_slice(&e.grad);
    1
}

extern "C" fn eval_g(
    n: Index,
    x: *mut Number,
    new_x: Bool,
    m: Index,
    g: *mut Number,
    user: *mut c_void,
) -> Bool {
    let e = state(user).at(n, x, new_x);
    // SAFETY: IPOPT gives room for `m` values.
    let out = unsafe { std::slice::from_raw_parts_mut(g, m as usize) };
    out.copy_from_slice(&e.g);
    1
}

extern "C" fn eval_jac_g(
    n: Index,
    x: *mut Number,
    new_x: Bool,
    m: Index,
    nele: Index,
    rows: *mut Index,
    cols: *mut Index,
    values: *mut Number,
    user: *mut c_void,
) -> Bool {
    let (n, m, nele) = (n as usize, m as usize, nele as usize);
    if values.is_null() {
        // The structure: dense, row-major.
        // SAFETY: IPOPT gives room for `nele` indices each.
        let (r, c) = unsafe {
            (
                std::slice::from_raw_parts_mut(rows, nele),
                std::slice::from_raw_parts_mut(cols, nele),
            )
        };
        for i in 0..m {
            for k in 0..n {
                r[i * n + k] = i as Index;
                c[i * n + k] = k as Index;
            }
        }
        return 1;
    }
    let e = state(user).at(n as Index, x, new_x);
    // SAFETY: IPOPT gives room for `nele` values.
    let out = unsafe { std::slice::from_raw_parts_mut(values, nele) };
    out.copy_from_slice(&e.jac);
    1
}

extern "C" fn eval_h(
    _: Index,
    _: *mut Number,
    _: Bool,
    _: Number,
    _: Index,
    _: *mut Number,
    _: Bool,
    _: Index,
    _: *mut Index,
    _: *mut Index,
    _: *mut Number,
    _: *mut c_void,
) -> Bool {
    // Never called: hessian_approximation = limited-memory.
    0
}

fn violation(g: &[f64]) -> f64 {
    g.iter().fold(0.0f64, |m, &x| m.max(x))
}

/// Solves `problem` from `x0` with IPOPT (`max_iterations`, feasibility `tol` on the
/// constraints as `constr_viol_tol`). The status is [`SqpStatus::Ipopt`] with IPOPT's
/// `ApplicationReturnStatus`.
pub fn solve(
    problem: &mut dyn Problem,
    x0: &[f64],
    max_iterations: usize,
    feasibility: f64,
    on_iteration: &mut dyn FnMut(usize, f64),
) -> SqpResult {
    let n = problem.n();
    let (mut lb, mut ub) = problem.bounds();
    let first = problem.evaluate(x0, false);
    let m = first.g.len();
    let mut gl = vec![-1e20; m];
    let mut gu = vec![0.0; m];
    let mut x: Vec<f64> = (0..n).map(|k| x0[k].clamp(lb[k], ub[k])).collect();
    let mut st = State {
        problem,
        x: Vec::new(),
        eval: None,
        evaluations: 0,
        on_iteration,
    };
    let key = |s: &str| CString::new(s).expect("no NUL");
    let (mut obj, mut g) = (0.0, vec![0.0; m]);
    // SAFETY: every array has the length IPOPT is told; the callbacks get `st` back,
    // which outlives IpoptSolve; the problem is freed once.
    let code = unsafe {
        let p = CreateIpoptProblem(
            n as Index,
            lb.as_mut_ptr(),
            ub.as_mut_ptr(),
            m as Index,
            gl.as_mut_ptr(),
            gu.as_mut_ptr(),
            (m * n) as Index,
            0,
            0,
            eval_f,
            eval_g,
            eval_grad_f,
            eval_jac_g,
            eval_h,
        );
        if p.is_null() {
            -199
        } else {
            AddIpoptStrOption(
                p,
                key("hessian_approximation").into_raw(),
                key("limited-memory").into_raw(),
            );
            AddIpoptIntOption(p, key("max_iter").into_raw(), max_iterations as c_int);
            AddIpoptIntOption(p, key("print_level").into_raw(), 0);
            AddIpoptStrOption(p, key("sb").into_raw(), key("yes").into_raw());
            AddIpoptNumOption(p, key("constr_viol_tol").into_raw(), feasibility);
            AddIpoptNumOption(p, key("tol").into_raw(), 1e-7);
            let code = IpoptSolve(
                p,
                x.as_mut_ptr(),
                g.as_mut_ptr(),
                &mut obj,
                std::ptr::null_mut(),
                std::ptr::null_mut(),
                std::ptr::null_mut(),
                &mut st as *mut State as *mut c_void,
            );
            FreeIpoptProblem(p);
            code
        }
    };
    let evaluations = st.evaluations;
    (st.on_iteration)(evaluations, obj);
    let mut eval = st.problem.evaluate(&x, false);
    eval.grad.clear();
    eval.jac.clear();
    let v = violation(&eval.g);
    SqpResult {
        history: vec![
            Iterate {
                f: first.f,
                violation: violation(&first.g),
            },
            Iterate {
                f: eval.f,
                violation: v,
            },
        ],
        x,
        violation: v,
        feasible: v <= feasibility,
        eval,
        status: SqpStatus::Ipopt(code),
        iterations: evaluations,
        evaluations: (evaluations, 1),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The SQP's test problem (Hock & Schittkowski 71) through IPOPT.
    #[test]
    fn solves_hock_schittkowski_71() {
        let mut p = crate::solve::sqp::tests::Hs71;
        let r = solve(&mut p, &[1.0, 5.0, 5.0, 1.0], 200, 1e-8, &mut |_, _| {});
        assert!(
            matches!(r.status, SqpStatus::Ipopt(0 | 1)),
            "{:?}",
            r.status
        );
        assert!((r.eval.f - 17.014_017_3).abs() < 1e-5, "f {}", r.eval.f);
    }
}
