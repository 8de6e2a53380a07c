//! Robot states in the schema of the Pinocchio fixtures (`tests/fixtures/SCHEMA.md`):
//! `joints[].name` (optionally with `idx_q`, `nq`, `idx_v`, `nv`) and `states[]` with
//! `q`, `v`, `a` in Pinocchio's conventions (a continuous joint as `[cos, sin]`, a free
//! flyer as `[x y z qx qy qz qw]`). Joints are matched by name, so a file may list
//! them in any order; other fields are ignored.

use crate::Error;
use figaroh_codegen::Model;
use serde::Deserialize;
use std::path::Path;

#[derive(Deserialize)]
struct RawFile {
    joints: Vec<RawJoint>,
    states: Vec<RawState>,
}

#[derive(Deserialize)]
struct RawJoint {
    name: String,
    idx_q: Option<usize>,
    idx_v: Option<usize>,
}

#[derive(Deserialize)]
struct RawState {
    q: Vec<f64>,
    v: Vec<f64>,
    a: Vec<f64>,
}

/// One state, in the model's order.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct State {
    /// Configuration (`model.nq`).
    pub q: Vec<f64>,
    /// Velocity (`model.nv`).
    pub v: Vec<f64>,
    /// Acceleration (`model.nv`).
    pub a: Vec<f64>,
}

/// Reads the states of `path` for `model`, mapping joints by name.
pub(crate) fn read_states(path: &Path, model: &Model) -> Result<Vec<State>, Error> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| Error::in_file(path, format!("cannot read: {e}")))?;
    parse_states(&text, path, model)
}

/// [`read_states`] on text already read; `path` names it in errors.
pub(crate) fn parse_states(text: &str, path: &Path, model: &Model) -> Result<Vec<State>, Error> {
    let raw: RawFile = serde_json::from_str(text).map_err(|e| {
        Error::at_line(
            path,
            e.line() as u32,
            format!("not a states file ({e}); expected {{\"joints\": [{{\"name\": ...}}], \"states\": [{{\"q\", \"v\", \"a\"}}]}}"),
        )
    })?;
    // Where each model joint's coordinates sit in the file.
    let mut q_at = vec![None; model.joints.len()];
    let mut v_at = vec![None; model.joints.len()];
    let (mut iq, mut iv) = (0, 0);
    for (k, j) in raw.joints.iter().enumerate() {
        let ours = model.joint_index(&j.name).ok_or_else(|| {
            let known: Vec<&str> = model.joints.iter().map(|j| j.name.as_str()).collect();
            Error::in_file(
                path,
                format!(
                    "joints[{k}].name '{}' is not a moving joint of robot '{}' (its joints: {})",
                    j.name,
                    model.name,
                    known.join(", ")
                ),
            )
        })?;
        if q_at[ours].is_some() {
            return Err(Error::in_file(
                path,
                format!("joints[{k}].name '{}' is listed twice", j.name),
            ));
        }
        let mj = &model.joints[ours];
        q_at[ours] = Some(j.idx_q.unwrap_or(iq));
        v_at[ours] = Some(j.idx_v.unwrap_or(iv));
        iq = q_at[ours].unwrap() + mj.nq();
        iv = v_at[ours].unwrap() + mj.nv();
    }
    if let Some(missing) = q_at.iter().position(Option::is_none) {
        return Err(Error::in_file(
            path,
            format!(
                "joint '{}' of robot '{}' is missing from joints[]{}",
                model.joints[missing].name,
                model.name,
                if model.joints[missing].name == "root_joint" {
                    " (the model has a free flyer: is the file for a fixed base?)"
                } else {
                    ""
                }
            ),
        ));
    }
    // Where each joint's coordinates are in the file's q and v (checked once).
    let mut at = Vec::with_capacity(model.joints.len());
    for (j, mj) in model.joints.iter().enumerate() {
        let (fq, fv) = (q_at[j].unwrap(), v_at[j].unwrap());
        if fq + mj.nq() > model.nq || fv + mj.nv() > model.nv {
            return Err(Error::in_file(
                path,
                format!("joint '{}': idx_q/idx_v point past the end of q/v", mj.name),
            ));
        }
        at.push((fq, fv));
    }
    let mut out = Vec::with_capacity(raw.states.len());
    for (s, st) in raw.states.iter().enumerate() {
        for (field, vals, n) in [
            ("q", &st.q, model.nq),
            ("v", &st.v, model.nv),
            ("a", &st.a, model.nv),
        ] {
            if vals.len() != n {
                return Err(Error::in_file(
                    path,
                    format!(
                        "states[{s}].{field} has {} values, expected {n}",
                        vals.len()
                    ),
                ));
            }
        }
        let mut state = State {
            q: vec![0.0; model.nq],
            v: vec![0.0; model.nv],
            a: vec![0.0; model.nv],
        };
        for (mj, &(fq, fv)) in model.joints.iter().zip(&at) {
            state.q[mj.idx_q..mj.idx_q + mj.nq()].copy_from_slice(&st.q[fq..fq + mj.nq()]);
            state.v[mj.idx_v..mj.idx_v + mj.nv()].copy_from_slice(&st.v[fv..fv + mj.nv()]);
            state.a[mj.idx_v..mj.idx_v + mj.nv()].copy_from_slice(&st.a[fv..fv + mj.nv()]);
        }
        out.push(state);
    }
    Ok(out)
}
