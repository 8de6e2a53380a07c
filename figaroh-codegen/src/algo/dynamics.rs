//! The quantities a controller calls, from the recursive Newton-Euler algorithm itself
//! (issue 17, first part; no second hand-written algorithm): gravity `g(q) = rnea(q, 0,
//! 0)`, the nonlinear effects `h(q, v) = rnea(q, v, 0)` (Coriolis, centrifugal and
//! gravity), the joint-space inertia matrix `M(q)` column by column, `M e_j = rnea(q, 0,
//! e_j)` without gravity (`nv` passes: O(n^2) like CRBA, exact), and forward dynamics
//! `a = M^-1 (tau - h)` (Cholesky). The Coriolis matrix and the frame Jacobian come from
//! the same forward pass and support columns as the regressor. Generic over [`Scalar`]
//! like the rest of `algo`, so that they can be traced; the Cholesky solve is `f64` only.

use super::rnea::inertia_mul;
use super::{
    check_frame, check_len, check_workspace, forward_pass, joint_placements, rnea_into,
    support_columns, Workspace,
};
use crate::model::Model;
use crate::scalar::Scalar;
use crate::spatial::Motion;

/// `g(q)`: the torques that hold the robot still at `q` under standard gravity (dim
/// `model.nv`, overwritten). `params`: every body's 10 standard parameters.
pub fn gravity_into<S: Scalar>(
    model: &Model,
    ws: &mut Workspace<S>,
    params: &[S],
    q: &[S],
    out: &mut [S],
) {
    nonlinear_effects_into(model, ws, params, q, &vec![S::zero(); model.nv], out);
}

/// `h(q, v) = C(q, v) v + g(q)` (dim `model.nv`, overwritten).
pub fn nonlinear_effects_into<S: Scalar>(
    model: &Model,
    ws: &mut Workspace<S>,
    params: &[S],
    q: &[S],
    v: &[S],
    out: &mut [S],
) {
    let z = vec![S::zero(); model.nv];
    rnea_into(model, ws, params, q, v, &z, super::GRAVITY, out);
}

/// `M(q)`, row-major `nv x nv` into `out` (overwritten); symmetric.
pub fn mass_matrix_into<S: Scalar>(
    model: &Model,
    ws: &mut Workspace<S>,
    params: &[S],
    q: &[S],
    out: &mut [S],
) {
    let n = model.nv;
    assert_eq!(
        out.len(),
        n * n,
        "mass_matrix_into: out has {} values, nv^2 = {}",
        out.len(),
        n * n
    );
    let z = vec![S::zero(); n];
    let mut e = vec![S::zero(); n];
    let mut col = vec![S::zero(); n];
    for j in 0..n {
        e[j] = S::one();
        rnea_into(model, ws, params, q, &z, &e, [0.0; 3], &mut col);
        e[j] = S::zero();
        for i in 0..n {
            out[i * n + j] = col[i];
        }
    }
}

/// Forward dynamics: the accelerations `a` with `M(q) a + h(q, v) = tau` (dim
/// `model.nv`), or `None` when `M` is not positive definite (a body without inertia on a
/// moving joint).
pub fn forward_dynamics(
    model: &Model,
    ws: &mut Workspace<f64>,
    params: &[f64],
    q: &[f64],
    v: &[f64],
    tau: &[f64],
) -> Option<Vec<f64>> {
    let n = model.nv;
    let mut m = vec![0.0; n * n];
    mass_matrix_into(model, ws, params, q, &mut m);
    let mut h = vec![0.0; n];
    nonlinear_effects_into(model, ws, params, q, v, &mut h);
    let mm = nalgebra::DMatrix::from_row_slice(n, n, &m);
    let rhs = nalgebra::DVector::from_iterator(n, tau.iter().zip(&h).map(|(t, h)| t - h));
    let chol = nalgebra::Cholesky::new(mm)?;
    Some(chol.solve(&rhs).iter().copied().collect())
}

/// The Coriolis matrix `C(q, v)` (row-major `nv x nv` into `out`, overwritten) with
/// `C(q, v) v + g(q) = h(q, v)` and `dM/dt - 2 C` skew-symmetric, as Pinocchio's
/// `computeCoriolisMatrix`:
///
/// `C = sum_i J_i^T (I_i dJ_i/dt + B_i J_i)`, `B_i s = 1/2 (v_i x* I_i s - I_i (v_i x s)
/// + s x* I_i v_i)`,
///
/// with `J_i` the support columns of body `i` and their time derivatives (`v_i x S` for
/// its own joint's columns, carried down the tree like `J_i`), everything in body `i`'s
/// frame. `B_i v_i = v_i x* I_i v_i` gives `C v` the Coriolis and centrifugal torques of
/// RNEA; the last term of `B_i` is skew in its two motion arguments, which makes
/// `dM/dt - 2C` skew. Overwrites `ws.li_m_i`, `ws.v`, `ws.a`, `ws.jac`.
///
/// # Arguments
/// - `params`: every body's 10 standard parameters (dim `10 * model.n_bodies()`).
/// - `q` (dim `model.nq`), `v` (dim `model.nv`).
/// - `out`: dim `model.nv^2`.
///
/// # Panics
/// On a wrong dimension, or `ws` made for another model.
pub fn coriolis_matrix_into<S: Scalar>(
    model: &Model,
    ws: &mut Workspace<S>,
    params: &[S],
    q: &[S],
    v: &[S],
    out: &mut [S],
) {
    const F: &str = "coriolis_matrix_into";
    let n = model.nv;
    check_workspace(F, model, ws);
    check_len(
        F,
        "params",
        params.len(),
        "10 * model.n_bodies()",
        10 * model.n_bodies(),
    );
    check_len(F, "q", q.len(), "model.nq", model.nq);
    check_len(F, "v", v.len(), "model.nv", n);
    check_len(F, "out", out.len(), "model.nv^2", n * n);
    out.iter_mut().for_each(|x| *x = S::zero());
    forward_pass(model, ws, q, v, &vec![S::zero(); n], [0.0; 3]);
    // dJ_i/dt, in body i's frame, beside ws.jac[i].
    let mut djac: Vec<Vec<Motion<S>>> = ws
        .jac
        .iter()
        .map(|c| vec![Motion::zero(); c.len()])
        .collect();
    let half = S::from_f64(0.5);
    for i in 0..model.joints.len() {
        support_columns(model, ws, i);
        let joint = &model.joints[i];
        let n_parent = ws.jac[i].len() - joint.nv();
        if let Some(p) = joint.parent {
            let (before, after) = djac.split_at_mut(i);
            let m = &ws.li_m_i[i];
            for (dst, src) in after[0].iter_mut().zip(&before[p]) {
                *dst = m.act_inv_motion(src);
            }
        }
        let vi = ws.v[i];
        for d in 0..joint.nv() {
            djac[i][n_parent + d] = vi.cross_motion(&ws.jac[i][n_parent + d].1);
        }
        let p = &params[10 * i..10 * i + 10];
        let iv = inertia_mul(p, &vi);
        let vh = vi.scale(half);
        for (c, (k, s)) in ws.jac[i].iter().enumerate() {
            // I dS + B S = I (dS - 1/2 v x S) + 1/2 (v x* I S + S x* I v).
            let f = inertia_mul(p, &(djac[i][c] - vh.cross_motion(s)))
                + vh.cross_force(&inertia_mul(p, s))
                + s.scale(half).cross_force(&iv);
            for (j, sj) in &ws.jac[i] {
                out[j * n + k] = out[j * n + k] + sj.dot(&f);
            }
        }
    }
}

/// The frame Jacobian of `frame` in its own (LOCAL) frame: the spatial velocity `[v;
/// w]` of the frame, expressed in it, is `J(q) v` (row-major `6 x nv` into `out`,
/// overwritten), as Pinocchio's `computeFrameJacobian(..., LOCAL)`. Columns of joints
/// that do not support the frame are zero. Overwrites `ws.li_m_i`, `ws.jac`.
///
/// # Arguments
/// - `q` (dim `model.nq`); `frame` an index into `model.frames`.
/// - `out`: dim `6 * model.nv`.
///
/// # Panics
/// On a wrong dimension or frame, or `ws` made for another model.
pub fn frame_jacobian_into<S: Scalar>(
    model: &Model,
    ws: &mut Workspace<S>,
    q: &[S],
    frame: usize,
    out: &mut [S],
) {
    const F: &str = "frame_jacobian_into";
    let n = model.nv;
    check_workspace(F, model, ws);
    check_frame(F, "frame", model, frame);
    check_len(F, "q", q.len(), "model.nq", model.nq);
    check_len(F, "out", out.len(), "6 * model.nv", 6 * n);
    out.iter_mut().for_each(|x| *x = S::zero());
    let f = &model.frames[frame];
    let Some(j) = f.parent_joint else {
        return; // fixed to the world
    };
    joint_placements(model, ws, q);
    // Only the chain to the frame's joint.
    for i in model.support(j) {
        support_columns(model, ws, i);
    }
    let placement = crate::spatial::Se3::from_f64(&f.placement);
    for (k, s) in &ws.jac[j] {
        let c = placement.act_inv_motion(s).to_array();
        for (r, x) in c.into_iter().enumerate() {
            out[r * n + k] = x;
        }
    }
}
