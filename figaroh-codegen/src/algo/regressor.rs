//! The joint torque regressor: `tau = Y(q, v, a) phi`, linear in the standard
//! inertial parameters `phi` (10 per body, Pinocchio order).
//!
//! With the body regressor `A_i(v_i, a_i)` (6 x 10: the net spatial force on body
//! `i` as a linear map of its parameters) and the local Jacobian `J_i` of body `i`
//! (the motion-subspace columns of its supporting joints, in frame `i`):
//!
//! `Y[:, block i] = J_i^T A_i`, i.e. `Y[k, 10 i + c] = s_k^(i) . A_i[:, c]`
//!
//! for every velocity index `k` supporting body `i` (zero elsewhere). `s_k^(i)` is
//! transported down the tree with one motion transform per joint, so the cost is one
//! 6-vector pairing per (supporting dof, body, parameter).

use super::{
    check_len, check_state, check_workspace, classical_pass, forward_pass, support_columns,
    Workspace,
};
use crate::model::Model;
use crate::scalar::Scalar;
use crate::spatial::{Force, Motion, Vec3};

/// The unit vector `e_k`.
fn unit<S: Scalar>(k: usize) -> Vec3<S> {
    let mut x = [S::zero(); 3];
    x[k] = S::one();
    Vec3(x)
}

/// Column `c` of `L(x)`, where `I x = L(x) theta` for `theta = [Ixx, Ixy, Iyy, Ixz, Iyz,
/// Izz]`.
fn inertia_column<S: Scalar>(x: &Vec3<S>, c: usize) -> Vec3<S> {
    let [x0, x1, x2] = x.0;
    let o = S::zero();
    match c {
        0 => Vec3([x0, o, o]),
        1 => Vec3([x1, x0, o]),
        2 => Vec3([o, x1, o]),
        3 => Vec3([x2, o, x0]),
        4 => Vec3([o, x2, x1]),
        _ => Vec3([o, o, x2]),
    }
}

/// The body regressor `A(v, a)`: column `c` is the net spatial force `I a + v x* I v`
/// on a body with unit parameter `c` (Pinocchio order) and all others zero.
///
/// With `a' = a_lin + w x v_lin`:
/// - `m`:   `[a'; 0]`
/// - `h_k`: `[alpha x e_k + w x (w x e_k); e_k x a']`
/// - `I_kl`: `[0; L(alpha) + w x L(w)]`, where `I x = L(x) theta`.
///
/// # Arguments
/// - `v`: the body's spatial velocity, in its frame.
/// - `a`: the body's spatial acceleration (gravity folded in), in its frame.
pub fn body_regressor<S: Scalar>(v: &Motion<S>, a: &Motion<S>) -> [Force<S>; 10] {
    let w = v.ang;
    let alpha = a.ang;
    let ap = a.lin + w.cross(&v.lin);
    let z = Vec3::zero();
    let h_col = |k: usize| {
        let ek = unit(k);
        Force {
            lin: alpha.cross(&ek) + w.cross(&w.cross(&ek)),
            ang: ek.cross(&ap),
        }
    };
    let i_col = |c: usize| Force {
        lin: z,
        ang: inertia_column(&alpha, c) + w.cross(&inertia_column(&w, c)),
    };
    [
        Force { lin: ap, ang: z },
        h_col(0),
        h_col(1),
        h_col(2),
        i_col(0),
        i_col(1),
        i_col(2),
        i_col(3),
        i_col(4),
        i_col(5),
    ]
}

/// The Slotine-Li body regressor: column `c` is `I_c acc + (v x* I_c v_r + v_r x* I_c v)
/// / 2` for the spatial inertia `I_c` of unit parameter `c` (Pinocchio order), with `v =
/// (v_l, w)` the body's velocity, `v_r = (r_l, w_r)` its reference velocity, `a_r` its
/// reference acceleration and `acc = a_r - v x v_r / 2`, all in the body's frame. In closed
/// form (the terms that cancel left out, by `a x (b x c) = b (a . c) - c (a . b)`):
/// - `m`:   `[acc_l + (w x r_l + w_r x v_l) / 2; 0]`
/// - `h_k`: `[acc_w x e_k - (w . w_r) e_k + (w_r w_k + w w_rk) / 2;
///           e_k x acc_l + (w_r v_lk + w r_lk - r_l w_k - v_l w_rk) / 2]`
/// - `I_kl`: `[0; L(acc_w) + (w x L(w_r) + w_r x L(w)) / 2]`, where `I x = L(x) theta`.
///
/// At `v_r = v` it is [`body_regressor`] of `(v, a_r)`.
fn slotine_li_body_regressor<S: Scalar>(
    v: &Motion<S>,
    vr: &Motion<S>,
    ar: &Motion<S>,
) -> [Force<S>; 10] {
    let half = S::from_f64(0.5);
    let (vl, w) = (&v.lin, &v.ang);
    let (rl, wr) = (&vr.lin, &vr.ang);
    let (wh, wrh) = (w.scale(half), wr.scale(half));
    let (vlh, rlh) = (vl.scale(half), rl.scale(half));
    let acc = *ar - Motion { lin: vlh, ang: wh }.cross_motion(vr);
    let (al, aw) = (&acc.lin, &acc.ang);
    let wwr = w.dot(wr);
    let z = Vec3::zero();
    let h_col = |k: usize| {
        let ek = unit(k);
        Force {
            lin: aw.cross(&ek) - ek.scale(wwr) + (wr.scale(wh.0[k]) + w.scale(wrh.0[k])),
            ang: ek.cross(al)
                + ((wr.scale(vlh.0[k]) + w.scale(rlh.0[k]))
                    - (rl.scale(wh.0[k]) + vl.scale(wrh.0[k]))),
        }
    };
    let i_col = |c: usize| Force {
        lin: z,
        ang: inertia_column(aw, c)
            + (wh.cross(&inertia_column(wr, c)) + wrh.cross(&inertia_column(w, c))),
    };
    [
        Force {
            lin: *al + (w.cross(rl) + wr.cross(vl)).scale(half),
            ang: z,
        },
        h_col(0),
        h_col(1),
        h_col(2),
        i_col(0),
        i_col(1),
        i_col(2),
        i_col(3),
        i_col(4),
        i_col(5),
    ]
}

/// Which forward pass gives the bodies' motions to the regressor. Both give the same
/// regressor, to rounding: [`body_regressor`] reads the angular velocity `w`, the angular
/// acceleration `alpha` and `a' = a_lin + w x v_lin` only, which the classical pass
/// computes without the spatial velocity's linear part.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ForwardPass {
    /// The spatial pass (Featherstone's `v`, `a`): the `f64` path's, and the traced
    /// `regressor`'s.
    Spatial,
    /// The classical pass (`w`, `alpha`, `a'`): fewer operations once traced (UR10
    /// base regressor 803 -> 733), the traced `base_regressor`'s.
    Classical,
}

/// Fills `y` with the joint torque regressor at `q`, `v`, `a` under `gravity`.
/// Overwrites `ws.li_m_i`, `ws.v`, `ws.a`, `ws.jac`.
///
/// # Arguments
/// - `model`: the robot.
/// - `ws`: a [`Workspace`] of `model`.
/// - `q`: the configuration (dim `model.nq`).
/// - `v`: the velocity (dim `model.nv`).
/// - `a`: the acceleration (dim `model.nv`).
/// - `gravity`: the gravity acceleration in the world (m/s^2).
/// - `y`: the regressor, row-major, `model.nv` rows x `10 * model.n_bodies()` columns
///   (dim `model.nv * 10 * model.n_bodies()`), fully overwritten.
///
/// # Panics
/// If `q.len() != model.nq`, `v.len() != model.nv`, `a.len() != model.nv`,
/// `y.len() != model.nv * 10 * model.n_bodies()`, or `ws` was made for a model with
/// another number of joints.
pub fn joint_torque_regressor_into<S: Scalar>(
    model: &Model,
    ws: &mut Workspace<S>,
    q: &[S],
    v: &[S],
    a: &[S],
    gravity: [f64; 3],
    y: &mut [S],
) {
    joint_torque_regressor_pass_into(model, ws, q, v, a, gravity, ForwardPass::Spatial, y);
}

/// [`joint_torque_regressor_into`] with the body motions from `pass` (with
/// [`ForwardPass::Classical`], `ws.v` and `ws.a` are left as the classical pass writes
/// them: `[0; w]` and `[a'; alpha]`).
///
/// # Panics
/// As [`joint_torque_regressor_into`].
#[allow(clippy::too_many_arguments)]
pub fn joint_torque_regressor_pass_into<S: Scalar>(
    model: &Model,
    ws: &mut Workspace<S>,
    q: &[S],
    v: &[S],
    a: &[S],
    gravity: [f64; 3],
    pass: ForwardPass,
    y: &mut [S],
) {
    const F: &str = "joint_torque_regressor_into";
    check_workspace(F, model, ws);
    check_state(F, model, q, v, a);
    let ncols = 10 * model.joints.len();
    check_len(
        F,
        "y",
        y.len(),
        "model.nv * 10 * model.n_bodies()",
        model.nv * ncols,
    );
    y.iter_mut().for_each(|x| *x = S::zero());
    match pass {
        ForwardPass::Spatial => forward_pass(model, ws, q, v, a, gravity),
        ForwardPass::Classical => classical_pass(model, ws, q, v, a, gravity),
    }
    for i in 0..model.joints.len() {
        // J_i = [iX_parent J_parent, S_i].
        support_columns(model, ws, i);
        let a_i = body_regressor(&ws.v[i], &ws.a[i]);
        for (k, s) in &ws.jac[i] {
            let row = &mut y[k * ncols + 10 * i..k * ncols + 10 * i + 10];
            for c in 0..10 {
                row[c] = s.dot(&a_i[c]);
            }
        }
    }
}

/// [`joint_torque_regressor_into`] with standard gravity, returning a new row-major
/// `model.nv` x `10 * model.n_bodies()` buffer.
///
/// # Arguments
/// - `model`: the robot.
/// - `ws`: a [`Workspace`] of `model`.
/// - `q`: the configuration (dim `model.nq`).
/// - `v`: the velocity (dim `model.nv`).
/// - `a`: the acceleration (dim `model.nv`).
///
/// # Panics
/// If `q.len() != model.nq`, `v.len() != model.nv`, `a.len() != model.nv`, or `ws` was
/// made for a model with another number of joints.
pub fn joint_torque_regressor<S: Scalar>(
    model: &Model,
    ws: &mut Workspace<S>,
    q: &[S],
    v: &[S],
    a: &[S],
) -> Vec<S> {
    const F: &str = "joint_torque_regressor";
    check_workspace(F, model, ws);
    check_state(F, model, q, v, a);
    let mut y = vec![S::zero(); model.nv * 10 * model.joints.len()];
    joint_torque_regressor_into(model, ws, q, v, a, super::GRAVITY, &mut y);
    y
}

/// The Slotine-Li regressor (adaptive control): `Y(q, v, v_r, a_r) phi = M(q) a_r +
/// C(q, v) v_r + g(q)`, linear in the standard parameters `phi` (Pinocchio order per
/// body), with `C` the Coriolis matrix of [`coriolis_matrix_into`](super::coriolis_matrix_into)
/// (`dM/dt - 2C` skew, as Slotine and Li's proof needs). Body `i` contributes `J_i^T`
/// times the columns of `phi_i -> I_i a_i^r + B_i(v_i) v_i^r`, where `v_i^r = J_i v_r`,
/// `a_i^r = J_i a_r + dJ_i/dt v_r` (carried down the tree as RNEA carries `v`, `a`, with
/// gravity folded into `a_0^r`) and `B s = (v x* I s - I (v x s) + s x* I v) / 2`. At `v_r
/// = v`, `a_r = a` it is [`joint_torque_regressor_into`]. Overwrites `ws.li_m_i`, `ws.v`,
/// `ws.a` (here `a_i^r`), `ws.jac`.
///
/// # Arguments
/// - `q` (dim `model.nq`), `v`, `v_ref`, `a_ref` (dim `model.nv`).
/// - `y`: row-major `model.nv x 10 * model.n_bodies()`, overwritten.
///
/// # Panics
/// On a wrong dimension, or `ws` made for another model.
#[allow(clippy::too_many_arguments)]
pub fn slotine_li_regressor_into<S: Scalar>(
    model: &Model,
    ws: &mut Workspace<S>,
    q: &[S],
    v: &[S],
    v_ref: &[S],
    a_ref: &[S],
    gravity: [f64; 3],
    y: &mut [S],
) {
    const F: &str = "slotine_li_regressor_into";
    check_workspace(F, model, ws);
    check_state(F, model, q, v, a_ref);
    check_len(F, "v_ref", v_ref.len(), "model.nv", model.nv);
    let ncols = 10 * model.joints.len();
    check_len(
        F,
        "y",
        y.len(),
        "model.nv * 10 * model.n_bodies()",
        model.nv * ncols,
    );
    y.iter_mut().for_each(|x| *x = S::zero());
    super::joint_placements(model, ws, q);
    let a0 = Motion {
        lin: Vec3::from_f64(gravity.map(|g| -g)),
        ang: Vec3::zero(),
    };
    let mut vr = vec![Motion::zero(); model.joints.len()];
    for (i, joint) in model.joints.iter().enumerate() {
        let r = joint.idx_v..joint.idx_v + joint.nv();
        let (vj, vrj, arj) = (
            joint.kind.motion(&v[r.clone()]),
            joint.kind.motion(&v_ref[r.clone()]),
            joint.kind.motion(&a_ref[r]),
        );
        let m = &ws.li_m_i[i];
        let (vp, vrp, arp) = match joint.parent {
            Some(p) => (
                m.act_inv_motion(&ws.v[p]),
                m.act_inv_motion(&vr[p]),
                m.act_inv_motion(&ws.a[p]),
            ),
            None => (Motion::zero(), Motion::zero(), m.act_inv_motion(&a0)),
        };
        let vi = vp + vj;
        // dS/dt v_r for the joint's own columns: v_i x (S v_r).
        ws.a[i] = arp + arj + vi.cross_motion(&vrj);
        ws.v[i] = vi;
        vr[i] = vrp + vrj;
        support_columns(model, ws, i);
        let cols = slotine_li_body_regressor(&vi, &vr[i], &ws.a[i]);
        for (k, s) in &ws.jac[i] {
            let row = &mut y[k * ncols + 10 * i..k * ncols + 10 * i + 10];
            for c in 0..10 {
                row[c] = s.dot(&cols[c]);
            }
        }
    }
}
