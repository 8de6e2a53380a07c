//! Inverse dynamics by the recursive Newton-Euler algorithm.
//!
//! `tau = M(q) a + C(q, v) v + g(q)`, with the standard inertial parameters of every
//! body given (so the same code gives the nominal torques and, traced with symbolic
//! parameters, the generated `torques` function).

use super::{check_len, check_state, check_workspace, classical_pass, Workspace};
use crate::model::{project, Model};
use crate::scalar::Scalar;
use crate::spatial::{Force, Motion, Vec3};

/// `I v` for the spatial inertia of standard parameters `p`
/// (`[m, mx, my, mz, Ixx, Ixy, Iyy, Ixz, Iyz, Izz]`, about the frame origin).
pub(super) fn inertia_mul<S: Scalar>(p: &[S], v: &Motion<S>) -> Force<S> {
    let m = p[0];
    let h = Vec3([p[1], p[2], p[3]]);
    let (w, l) = (&v.ang.0, &v.lin);
    let iw = Vec3([
        p[4] * w[0] + p[5] * w[1] + p[7] * w[2],
        p[5] * w[0] + p[6] * w[1] + p[8] * w[2],
        p[7] * w[0] + p[8] * w[1] + p[9] * w[2],
    ]);
    Force {
        lin: l.scale(m) - h.cross(&v.ang),
        ang: h.cross(l) + iw,
    }
}

/// Joint torques `tau` for `q`, `v`, `a`, standard parameters `params` and `gravity`.
/// Overwrites `ws.li_m_i`, `ws.v`, `ws.a` (the classical pass's), `ws.f`.
///
/// # Arguments
/// - `model`: the robot.
/// - `ws`: a [`Workspace`] of `model`.
/// - `params`: the standard parameters of every body, Pinocchio order per body (dim
///   `10 * model.n_bodies()`).
/// - `q`: the configuration (dim `model.nq`).
/// - `v`: the velocity (dim `model.nv`).
/// - `a`: the acceleration (dim `model.nv`).
/// - `gravity`: the gravity acceleration in the world (m/s^2).
/// - `tau`: the joint torques (dim `model.nv`), overwritten.
///
/// # Panics
/// If `params.len() != 10 * model.n_bodies()`, `q.len() != model.nq`, `v.len()` or
/// `a.len()` or `tau.len()` `!= model.nv`, or `ws` was made for a model with another
/// number of joints.
#[allow(clippy::too_many_arguments)]
pub fn rnea_into<S: Scalar>(
    model: &Model,
    ws: &mut Workspace<S>,
    params: &[S],
    q: &[S],
    v: &[S],
    a: &[S],
    gravity: [f64; 3],
    tau: &mut [S],
) {
    const F: &str = "rnea_into";
    check_rnea_args(F, model, ws, params, q, v, a);
    check_len(F, "tau", tau.len(), "model.nv", model.nv);
    classical_pass(model, ws, q, v, a, gravity);
    for j in 0..model.joints.len() {
        let p = &params[10 * j..10 * j + 10];
        let ia = inertia_mul(p, &ws.a[j]);
        let iv = inertia_mul(p, &ws.v[j]);
        ws.f[j] = ia + ws.v[j].cross_force(&iv);
    }
    for j in (0..model.joints.len()).rev() {
        let joint = &model.joints[j];
        for d in 0..joint.nv() {
            tau[joint.idx_v + d] = project(&joint.kind.subspace_column(d), &ws.f[j]);
        }
        if let Some(p) = joint.parent {
            let up = ws.li_m_i[j].act_force(&ws.f[j]);
            ws.f[p] = ws.f[p] + up;
        }
    }
}

/// [`rnea_into`] returning a new vector (dim `model.nv`), with standard gravity.
///
/// # Arguments
/// - `model`: the robot.
/// - `ws`: a [`Workspace`] of `model`.
/// - `params`: the standard parameters of every body, Pinocchio order per body (dim
///   `10 * model.n_bodies()`).
/// - `q`: the configuration (dim `model.nq`).
/// - `v`: the velocity (dim `model.nv`).
/// - `a`: the acceleration (dim `model.nv`).
///
/// # Panics
/// If `params.len() != 10 * model.n_bodies()`, `q.len() != model.nq`, `v.len()` or
/// `a.len()` `!= model.nv`, or `ws` was made for a model with another number of joints.
pub fn rnea<S: Scalar>(
    model: &Model,
    ws: &mut Workspace<S>,
    params: &[S],
    q: &[S],
    v: &[S],
    a: &[S],
) -> Vec<S> {
    check_rnea_args("rnea", model, ws, params, q, v, a);
    let mut tau = vec![S::zero(); model.nv];
    rnea_into(model, ws, params, q, v, a, super::GRAVITY, &mut tau);
    tau
}

/// The checks shared by [`rnea`] and [`rnea_into`].
#[track_caller]
fn check_rnea_args<S>(
    func: &str,
    model: &Model,
    ws: &Workspace<S>,
    params: &[S],
    q: &[S],
    v: &[S],
    a: &[S],
) {
    check_workspace(func, model, ws);
    let n = 10 * model.n_bodies();
    check_len(func, "params", params.len(), "10 * model.n_bodies()", n);
    check_state(func, model, q, v, a);
}
