//! Forward kinematics: the world placement of every joint and frame.

use super::{check_frame, check_len, check_workspace, joint_placements, Workspace};
use crate::model::Model;
use crate::scalar::Scalar;
use crate::spatial::Se3;

/// Computes `ws.li_m_i` and `ws.o_m_i` (world placement of every joint) at `q`.
///
/// # Arguments
/// - `model`: the robot.
/// - `ws`: a [`Workspace`] of `model` (`ws.li_m_i`, `ws.o_m_i` are overwritten).
/// - `q`: the configuration (dim `model.nq`).
///
/// # Panics
/// If `q.len() != model.nq`, or `ws` was made for a model with another number of
/// joints.
pub fn forward_kinematics<S: Scalar>(model: &Model, ws: &mut Workspace<S>, q: &[S]) {
    const F: &str = "forward_kinematics";
    check_workspace(F, model, ws);
    check_len(F, "q", q.len(), "model.nq", model.nq);
    joint_placements(model, ws, q);
    for (j, joint) in model.joints.iter().enumerate() {
        ws.o_m_i[j] = match joint.parent {
            Some(p) => ws.o_m_i[p] * ws.li_m_i[j],
            None => ws.li_m_i[j],
        };
    }
}

/// World placement of frame `frame`, from the joint placements of the last
/// [`forward_kinematics`] call.
///
/// # Arguments
/// - `model`: the robot.
/// - `ws`: a [`Workspace`] of `model`, after [`forward_kinematics`] (read only).
/// - `frame`: an index into `model.frames` (`< model.frames.len()`).
///
/// # Panics
/// If `frame >= model.frames.len()`, or `ws` was made for a model with another number
/// of joints.
pub fn frame_placement<S: Scalar>(model: &Model, ws: &Workspace<S>, frame: usize) -> Se3<S> {
    const F: &str = "frame_placement";
    check_workspace(F, model, ws);
    check_frame(F, "frame", model, frame);
    placement_of(model, ws, frame)
}

/// [`frame_placement`] without the checks (the callers have made them).
pub(super) fn placement_of<S: Scalar>(model: &Model, ws: &Workspace<S>, frame: usize) -> Se3<S> {
    let f = &model.frames[frame];
    let local = Se3::from_f64(&f.placement);
    match f.parent_joint {
        Some(j) => ws.o_m_i[j] * local,
        None => local,
    }
}

/// World placements of every frame (index = frame index, `model.frames.len()` of
/// them), after [`forward_kinematics`].
///
/// # Arguments
/// - `model`: the robot.
/// - `ws`: a [`Workspace`] of `model`, after [`forward_kinematics`] (read only).
///
/// # Panics
/// If `ws` was made for a model with another number of joints.
pub fn frame_placements<S: Scalar>(model: &Model, ws: &Workspace<S>) -> Vec<Se3<S>> {
    check_workspace("frame_placements", model, ws);
    (0..model.frames.len())
        .map(|f| placement_of(model, ws, f))
        .collect()
}
