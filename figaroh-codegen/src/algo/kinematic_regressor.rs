//! The kinematic (geometric-calibration) regressor: how a frame's placement moves
//! when the joint placements are perturbed.
//!
//! Pinocchio's `computeFrameKinematicRegressor(model, data, frame, LOCAL)`: perturb
//! each joint's placement in its parent on the right,
//! `placement[j] <- placement[j] * exp6(delta_j)` with `delta_j = [dp; dtheta]` in the
//! joint's (unrotated) frame; then to first order
//!
//! `log6(o_m_f(q)^-1 * o_m_f,perturbed(q)) = K [delta_1; ...; delta_n]`.
//!
//! Column block `j` is the action matrix of `f_m_p = o_m_f^-1 * o_m_parent(j) *
//! placement[j]` for every joint `j` supporting the frame, zero for the others: a
//! perturbation `delta` at `p` is `Ad(f_m_p) delta` seen from `f`.
//!
//! [`relative_kinematic_regressor_into`] does the same for the placement of one frame
//! in another (`b_m_t = o_m_b^-1 o_m_t`), as needed when a calibration chain starts at
//! a frame other than the world: joints supporting only `t` give `+Ad(t_m_p)`, joints
//! supporting only `b` give `-Ad(t_m_p)`, shared joints cancel.

use super::{check_frame, check_len, check_workspace, Workspace};
use crate::model::Model;
use crate::scalar::Scalar;
use crate::spatial::Se3;

/// The 6x6 action matrix of `m` on motion vectors `[lin; ang]`:
/// `[[R, [t]x R], [0, R]]` (row-major).
///
/// # Arguments
/// - `m`: a placement `a_m_b`; the matrix maps a motion in `b` to the same motion in
///   `a`.
pub fn action_matrix<S: Scalar>(m: &Se3<S>) -> [[S; 6]; 6] {
    let r = &m.rot.0;
    let t = &m.trans.0;
    let mut a = [[S::zero(); 6]; 6];
    // [t]x R, row i: t x (column of R) gives column; compute entry-wise.
    for i in 0..3 {
        for j in 0..3 {
            a[i][j] = r[i][j];
            a[i + 3][j + 3] = r[i][j];
        }
    }
    for j in 0..3 {
        // column j of [t]x R = t x R[:, j]
        let c = [r[0][j], r[1][j], r[2][j]];
        a[0][j + 3] = t[1] * c[2] - t[2] * c[1];
        a[1][j + 3] = t[2] * c[0] - t[0] * c[2];
        a[2][j + 3] = t[0] * c[1] - t[1] * c[0];
    }
    a
}

/// Placement in the world of joint `j`'s frame *before* its motion, i.e. of the
/// frame its `placement` defines: `o_m_parent(j) * placement[j]`.
fn joint_origin<S: Scalar>(model: &Model, ws: &Workspace<S>, j: usize) -> Se3<S> {
    let local = Se3::from_f64(&model.joints[j].placement);
    match model.joints[j].parent {
        Some(p) => ws.o_m_i[p] * local,
        None => local,
    }
}

fn frame_support(model: &Model, frame: usize) -> Vec<usize> {
    match model.frames[frame].parent_joint {
        Some(j) => model.support(j),
        None => Vec::new(),
    }
}

fn write_block<S: Scalar>(out: &mut [S], ncols: usize, j: usize, a: &[[S; 6]; 6], negate: bool) {
    for (r, row) in a.iter().enumerate() {
        for (c, &x) in row.iter().enumerate() {
            out[r * ncols + 6 * j + c] = if negate { -x } else { x };
        }
    }
}

/// Fills `out` with the LOCAL kinematic regressor of `frame`: the regressor of its
/// placement in the world, `log6(o_m_f^-1 o_m_f,perturbed) = K delta`. Reads the joint
/// placements of the last [`forward_kinematics`](super::forward_kinematics) call.
///
/// # Arguments
/// - `model`: the robot.
/// - `ws`: a [`Workspace`] of `model`, after forward kinematics (read only).
/// - `frame`: an index into `model.frames` (`< model.frames.len()`).
/// - `out`: the regressor, row-major, 6 rows x `6 * model.joints.len()` columns (dim
///   `36 * model.joints.len()`), fully overwritten; column block `j` is joint `j`'s
///   `delta_j = [dp; dtheta]`.
///
/// # Panics
/// If `out.len() != 36 * model.joints.len()`, `frame >= model.frames.len()`, or `ws`
/// was made for a model with another number of joints.
pub fn frame_kinematic_regressor_into<S: Scalar>(
    model: &Model,
    ws: &Workspace<S>,
    frame: usize,
    out: &mut [S],
) {
    const F: &str = "frame_kinematic_regressor_into";
    check_kinematic_args(F, model, ws, ("frame", frame), out.len());
    kinematic_regressor(model, ws, None, frame, out);
}

/// [`frame_kinematic_regressor_into`] into a new buffer (dim `36 *
/// model.joints.len()`, row-major 6 x `6 * model.joints.len()`).
///
/// # Arguments
/// - `model`: the robot.
/// - `ws`: a [`Workspace`] of `model`, after forward kinematics (read only).
/// - `frame`: an index into `model.frames` (`< model.frames.len()`).
///
/// # Panics
/// If `frame >= model.frames.len()`, or `ws` was made for a model with another number
/// of joints.
pub fn frame_kinematic_regressor<S: Scalar>(
    model: &Model,
    ws: &Workspace<S>,
    frame: usize,
) -> Vec<S> {
    let mut out = vec![S::zero(); 36 * model.joints.len()];
    check_kinematic_args(
        "frame_kinematic_regressor",
        model,
        ws,
        ("frame", frame),
        out.len(),
    );
    kinematic_regressor(model, ws, None, frame, &mut out);
    out
}

/// Fills `out` with the LOCAL kinematic regressor of the placement of frame `tip` in
/// frame `base` (`None`: the world, which is [`frame_kinematic_regressor_into`]):
/// `log6(b_m_t^-1 b_m_t,perturbed) = K delta`. Reads the joint placements of the last
/// forward kinematics.
///
/// # Arguments
/// - `model`: the robot.
/// - `ws`: a [`Workspace`] of `model`, after forward kinematics (read only).
/// - `base`: `None` (the world) or an index into `model.frames`.
/// - `tip`: an index into `model.frames` (`< model.frames.len()`).
/// - `out`: the regressor, row-major, 6 rows x `6 * model.joints.len()` columns (dim
///   `36 * model.joints.len()`), fully overwritten.
///
/// # Panics
/// If `out.len() != 36 * model.joints.len()`, `tip` or `base` is not below
/// `model.frames.len()`, or `ws` was made for a model with another number of joints.
pub fn relative_kinematic_regressor_into<S: Scalar>(
    model: &Model,
    ws: &Workspace<S>,
    base: Option<usize>,
    tip: usize,
    out: &mut [S],
) {
    const F: &str = "relative_kinematic_regressor_into";
    check_kinematic_args(F, model, ws, ("tip", tip), out.len());
    if let Some(b) = base {
        check_frame(F, "base", model, b);
    }
    kinematic_regressor(model, ws, base, tip, out);
}

/// The checks of the kinematic regressors: `ws`, the (tip) frame and the length of the
/// output.
#[track_caller]
fn check_kinematic_args<S>(
    func: &str,
    model: &Model,
    ws: &Workspace<S>,
    (tip_arg, tip): (&str, usize),
    out: usize,
) {
    check_workspace(func, model, ws);
    check_frame(func, tip_arg, model, tip);
    check_len(
        func,
        "out",
        out,
        "36 * model.joints.len()",
        36 * model.joints.len(),
    );
}

/// [`relative_kinematic_regressor_into`] without the checks (its callers make them).
fn kinematic_regressor<S: Scalar>(
    model: &Model,
    ws: &Workspace<S>,
    base: Option<usize>,
    tip: usize,
    out: &mut [S],
) {
    let ncols = 6 * model.joints.len();
    out.iter_mut().for_each(|x| *x = S::zero());
    let o_m_t = super::fk::placement_of(model, ws, tip);
    let t_m_o = o_m_t.inverse();
    let tip_support = frame_support(model, tip);
    let base_support = base.map(|b| frame_support(model, b)).unwrap_or_default();
    for &j in &tip_support {
        if base_support.contains(&j) {
            continue;
        }
        let a = action_matrix(&(t_m_o * joint_origin(model, ws, j)));
        write_block(out, ncols, j, &a, false);
    }
    for &j in &base_support {
        if tip_support.contains(&j) {
            continue;
        }
        let a = action_matrix(&(t_m_o * joint_origin(model, ws, j)));
        write_block(out, ncols, j, &a, true);
    }
}
