//! The rigid-body algorithms, written once over any [`Scalar`](crate::Scalar).
//!
//! Free functions `algo(&model, &mut ws, inputs..., outputs...)` as Pinocchio's; the
//! [`Workspace`] holds the per-joint intermediate values (Pinocchio's `Data`, reduced
//! to what these algorithms need) and is overwritten by every call.
//!
//! Inputs follow Pinocchio's conventions (see [`crate::model`]): `q` has length
//! `model.nq`, `v` and `a` length `model.nv`. Gravity is `9.81 m/s^2` along `-z` of
//! the world unless an algorithm takes it as an argument.
//!
//! Every public algorithm documents the dimension of each argument and checks them
//! once at its top: a wrong size is a broken invariant of the caller (the runtime and
//! the compiler size everything from the model), so it panics with a message naming
//! the function, the argument and the expected size (`rnea: q has 5 values, expected
//! model.nq = 6`) instead of indexing out of bounds deep inside, or silently reading
//! too few values. The checks compare lengths only, never a `Scalar`, so they cost
//! nothing per joint and trace to nothing.

mod dynamics;
mod fk;
mod kinematic_regressor;
mod regressor;
mod rnea;

pub use dynamics::{
    aba_into, coriolis_matrix_into, forward_dynamics, frame_jacobian_into, gravity_into,
    mass_matrix_into, nonlinear_effects_into,
};
pub use fk::{forward_kinematics, frame_placement, frame_placements};
pub use kinematic_regressor::{
    action_matrix, frame_kinematic_regressor, frame_kinematic_regressor_into,
    relative_kinematic_regressor_into,
};
pub use regressor::{
    body_regressor, joint_torque_regressor, joint_torque_regressor_into,
    joint_torque_regressor_pass_into, slotine_li_regressor_into, ForwardPass,
};
pub use rnea::{rnea, rnea_into};

use crate::model::Model;
use crate::scalar::Scalar;
use crate::spatial::{Force, Motion, Se3, Vec3};

/// Standard gravity along `-z` of the world (m/s^2), as in FIGAROH and the fixtures.
pub const GRAVITY: [f64; 3] = [0.0, 0.0, -9.81];

/// Per-joint intermediate values of the algorithms. Create once per model with
/// [`Workspace::new`]; every algorithm overwrites what it uses.
#[derive(Clone, Debug)]
pub struct Workspace<S> {
    /// `li_m_i[j]`: joint `j`'s frame in its parent joint's frame, at `q`.
    pub li_m_i: Vec<Se3<S>>,
    /// `x_j[j]`: joint `j`'s own motion at `q` (`li_m_i[j] = placement * x_j[j]`).
    pub x_j: Vec<Se3<S>>,
    /// `o_m_i[j]`: joint `j`'s frame in the world, at `q` (forward kinematics only).
    pub o_m_i: Vec<Se3<S>>,
    /// Spatial velocity of body `j`, in its own frame (after the classical pass, of the
    /// Newton-Euler torques or of `ForwardPass::Classical`: `[0; w]`, its angular
    /// velocity only).
    pub v: Vec<Motion<S>>,
    /// Spatial acceleration of body `j` minus gravity, in its own frame (after the
    /// classical pass: `[a'; alpha]`, the origin's linear acceleration).
    pub a: Vec<Motion<S>>,
    /// Net spatial force on body `j` (then on its subtree), in its own frame.
    pub f: Vec<Force<S>>,
    /// Local Jacobian of body `j`: the motion-subspace columns of every supporting
    /// joint, expressed in body `j`'s frame, with their velocity index.
    pub jac: Vec<Vec<(usize, Motion<S>)>>,
}

impl<S: Scalar> Workspace<S> {
    /// A workspace sized for `model`.
    pub fn new(model: &Model) -> Self {
        let n = model.joints.len();
        let jac = (0..n)
            .map(|j| {
                model
                    .support(j)
                    .iter()
                    .flat_map(|&k| {
                        let jk = &model.joints[k];
                        (0..jk.nv()).map(move |d| (jk.idx_v + d, Motion::zero()))
                    })
                    .collect()
            })
            .collect();
        Workspace {
            li_m_i: vec![Se3::identity(); n],
            x_j: vec![Se3::identity(); n],
            o_m_i: vec![Se3::identity(); n],
            v: vec![Motion::zero(); n],
            a: vec![Motion::zero(); n],
            f: vec![Force::zero(); n],
            jac,
        }
    }
}

/// Panics unless `got == expected`, with a message naming the function, the argument
/// and the expected size in terms of the model, e.g. `rnea: q has 5 values, expected
/// model.nq = 6`. The algorithms call it once per argument at their top (never per
/// joint); the message is only formatted on failure, and the sizes are plain data of
/// the model, so a traced (symbolic) call records nothing for it.
#[inline]
#[track_caller]
pub(crate) fn check_len(func: &str, arg: &str, got: usize, what: &str, expected: usize) {
    assert_eq!(
        got, expected,
        "{func}: {arg} has {got} values, expected {what} = {expected}"
    );
}

/// [`check_len`] of `q` (`model.nq`), `v` and `a` (`model.nv`).
#[inline]
#[track_caller]
pub(crate) fn check_state<S>(func: &str, model: &Model, q: &[S], v: &[S], a: &[S]) {
    check_len(func, "q", q.len(), "model.nq", model.nq);
    check_len(func, "v", v.len(), "model.nv", model.nv);
    check_len(func, "a", a.len(), "model.nv", model.nv);
}

/// Panics unless `ws` was made for a model with as many joints as `model` (a
/// [`Workspace`] of another robot), naming the function.
#[inline]
#[track_caller]
pub(crate) fn check_workspace<S>(func: &str, model: &Model, ws: &Workspace<S>) {
    assert_eq!(
        ws.li_m_i.len(),
        model.joints.len(),
        "{func}: ws has {} joints, expected model.joints.len() = {} (a Workspace of another model?)",
        ws.li_m_i.len(),
        model.joints.len()
    );
}

/// Panics unless `frame` indexes `model.frames`, naming the function and the argument.
#[inline]
#[track_caller]
pub(crate) fn check_frame(func: &str, arg: &str, model: &Model, frame: usize) {
    assert!(
        frame < model.frames.len(),
        "{func}: {arg} = {frame} is not a frame, expected < model.frames.len() = {}",
        model.frames.len()
    );
}

/// The joint placements `li_m_i` at `q`, and the joints' own motions `x_j`.
fn joint_placements<S: Scalar>(model: &Model, ws: &mut Workspace<S>, q: &[S]) {
    for (j, joint) in model.joints.iter().enumerate() {
        let qj = &q[joint.idx_q..joint.idx_q + joint.nq()];
        let x_j = joint.kind.transform(qj);
        ws.li_m_i[j] = Se3::from_f64(&joint.placement) * x_j;
        ws.x_j[j] = x_j;
    }
}

/// `ws.jac[i]`: the motion-subspace columns of every joint supporting body `i`, in body
/// `i`'s frame (`iX_parent J_parent`, then joint `i`'s own columns), from `ws.li_m_i`
/// and the parent's `ws.jac` (so in topological order).
fn support_columns<S: Scalar>(model: &Model, ws: &mut Workspace<S>, i: usize) {
    let joint = &model.joints[i];
    let n_parent = match joint.parent {
        Some(p) => {
            let (before, after) = ws.jac.split_at_mut(i);
            let m = &ws.li_m_i[i];
            for (dst, src) in after[0].iter_mut().zip(&before[p]) {
                *dst = (src.0, m.act_inv_motion(&src.1));
            }
            before[p].len()
        }
        None => 0,
    };
    for d in 0..joint.nv() {
        let col = joint.kind.subspace_column(d);
        ws.jac[i][n_parent + d] = (
            joint.idx_v + d,
            Motion {
                lin: crate::spatial::Vec3::from_f64(col.lin.0),
                ang: crate::spatial::Vec3::from_f64(col.ang.0),
            },
        );
    }
}

/// The classical motion of every body, each in its own frame: the angular velocity
/// `w`, the angular acceleration `alpha` and the linear acceleration of the frame's
/// origin `a'` (`a' = a_lin + w x v_lin` of the spatial pass, gravity folded in: the
/// world's origin accelerates by `-g`), written as `ws.v[j] = [0; w]` and `ws.a[j] =
/// [a'; alpha]`. A body's Newton-Euler force `I a + v x* I v` is the same from these as
/// from the spatial pass's `v`, `a`, and the spatial velocity's linear part is never
/// formed: with `R`, `t` the joint frame's rotation and origin in the parent's, `v_J`,
/// `a_J` the joint's motion (`S qd`, `S qdd`) and `w_p' = R^T w_p`,
/// `w = w_p' + v_J.ang`, `alpha = R^T alpha_p + a_J.ang + w_p' x v_J.ang`,
/// `a' = R^T (a'_p + alpha_p x t + w_p x (w_p x t)) + 2 w_p' x v_J.lin + a_J.lin +
/// v_J.ang x v_J.lin` (the transport, Coriolis and joint terms). Sets `ws.li_m_i`,
/// `ws.v`, `ws.a`.
fn classical_pass<S: Scalar>(
    model: &Model,
    ws: &mut Workspace<S>,
    q: &[S],
    v: &[S],
    a: &[S],
    gravity: [f64; 3],
) {
    joint_placements(model, ws, q);
    for (j, joint) in model.joints.iter().enumerate() {
        let r = joint.idx_v..joint.idx_v + joint.nv();
        let v_j = joint.kind.motion(&v[r.clone()]);
        let a_j = joint.kind.motion(&a[r]);
        let m = &ws.li_m_i[j];
        let (w_p, al_p, ap_p) = match joint.parent {
            Some(p) => (ws.v[p].ang, ws.a[p].ang, ws.a[p].lin),
            None => (
                Vec3::zero(),
                Vec3::zero(),
                Vec3::from_f64(gravity.map(|g| -g)),
            ),
        };
        let t = &m.trans;
        let transport = ap_p + al_p.cross(t) + w_p.cross(&w_p.cross(t));
        let w_pl = m.rot.tr_mul_vec(&w_p);
        let w = w_pl + v_j.ang;
        let alpha = m.rot.tr_mul_vec(&al_p) + a_j.ang + w_pl.cross(&v_j.ang);
        let ap = m.rot.tr_mul_vec(&transport)
            + w_pl.cross(&v_j.lin).scale(S::from_f64(2.0))
            + a_j.lin
            + v_j.ang.cross(&v_j.lin);
        ws.v[j] = Motion {
            lin: Vec3::zero(),
            ang: w,
        };
        ws.a[j] = Motion {
            lin: ap,
            ang: alpha,
        };
    }
}

/// Forward pass of the recursive Newton-Euler algorithm: `li_m_i`, `v`, `a` of every
/// body, with the gravity folded into the acceleration of the world (`a_0 = -g`).
fn forward_pass<S: Scalar>(
    model: &Model,
    ws: &mut Workspace<S>,
    q: &[S],
    v: &[S],
    a: &[S],
    gravity: [f64; 3],
) {
    joint_placements(model, ws, q);
    let a0 = Motion {
        lin: crate::spatial::Vec3::from_f64(gravity.map(|g| -g)),
        ang: crate::spatial::Vec3::zero(),
    };
    for (j, joint) in model.joints.iter().enumerate() {
        let r = joint.idx_v..joint.idx_v + joint.nv();
        let v_j = joint.kind.motion(&v[r.clone()]);
        let a_j = joint.kind.motion(&a[r]);
        let m = &ws.li_m_i[j];
        let (v_parent, a_parent) = match joint.parent {
            Some(p) => (m.act_inv_motion(&ws.v[p]), m.act_inv_motion(&ws.a[p])),
            None => (Motion::zero(), m.act_inv_motion(&a0)),
        };
        let vi = v_parent + v_j;
        ws.a[j] = a_parent + a_j + vi.cross_motion(&v_j);
        ws.v[j] = vi;
    }
}
