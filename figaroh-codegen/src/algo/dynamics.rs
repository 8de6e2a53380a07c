//! The quantities a controller calls, from the recursive Newton-Euler algorithm itself
//! (issue 17, first part; no second hand-written algorithm): gravity `g(q) = rnea(q, 0,
//! 0)`, the nonlinear effects `h(q, v) = rnea(q, v, 0)` (Coriolis, centrifugal and
//! gravity), the joint-space inertia matrix `M(q)` column by column, `M e_j = rnea(q, 0,
//! e_j)` without gravity (`nv` passes: O(n^2) like CRBA, exact), and forward dynamics
//! `a = M^-1 (tau - h)` (Cholesky). Generic over [`Scalar`] like the rest of `algo`, so
//! that they can be traced; the Cholesky solve is `f64` only.

use super::{rnea_into, Workspace};
use crate::model::Model;
use crate::scalar::Scalar;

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
