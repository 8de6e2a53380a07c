//! `figaroh regressor ROBOT.urdf --states STATES.json`: our torques and regressors at
//! given states, in the fixtures' schema, so another library's numbers can be
//! compared field by field.

use crate::states::read_states;
use crate::Error;
use figaroh_codegen::algo::{
    coriolis_matrix_into, forward_dynamics, frame_jacobian_into, gravity_into,
    joint_torque_regressor, mass_matrix_into, nonlinear_effects_into, rnea, Workspace,
};
use figaroh_codegen::base_params::{BaseParamOptions, BaseParams};
use figaroh_codegen::params::{NameStyle, ParamLayout};
use figaroh_codegen::Model;
use serde_json::{json, Value};
use std::path::Path;

/// The output document for `model` at the states of `states_path`.
pub fn regressor_report(model: &Model, states_path: &Path) -> Result<Value, Error> {
    regressor_report_with(model, states_path, false)
}

/// [`regressor_report`], with `dynamics` (`--dynamics`) adding per state the
/// joint-space inertia matrix `mass_matrix` (rows), `gravity`, `nonlinear_effects`
/// (Coriolis, centrifugal and gravity torques at `v`) and `aba` (the accelerations for
/// the state's torques `tau` computed here; `null` where the mass matrix is singular),
/// `coriolis_matrix` (rows; `C v + g = h`, `dM/dt - 2C` skew) and `frame_jacobian`
/// (6 rows `[v; w]`, LOCAL, of the model's last frame, named by the document's
/// `frame_jacobian_frame`), from the URDF's bodies: the quantities of Pinocchio's `crba`,
/// `computeGeneralizedGravity`, `nonLinearEffects`, `aba`, `computeCoriolisMatrix` and
/// `computeFrameJacobian(..., LOCAL)`.
pub fn regressor_report_with(
    model: &Model,
    states_path: &Path,
    dynamics: bool,
) -> Result<Value, Error> {
    let states = read_states(states_path, model)?;
    let layout = ParamLayout::pinocchio(model);
    let names = layout.names(model, NameStyle::Pinocchio);
    let params = model.std_params();
    let mut ws = Workspace::<f64>::new(model);
    let ncols = layout.len();
    // Frame 0 is the world, so every model has a last frame.
    let last_frame = model.frames.len() - 1;
    let out_states: Vec<Value> = states
        .iter()
        .map(|s| {
            let tau = rnea(model, &mut ws, &params, &s.q, &s.v, &s.a);
            let y = joint_torque_regressor(model, &mut ws, &s.q, &s.v, &s.a);
            let rows: Vec<&[f64]> = y.chunks(ncols).collect();
            let mut st = json!({ "q": s.q, "v": s.v, "a": s.a, "tau": tau, "regressor": rows });
            if dynamics {
                let n = model.nv;
                let mut mm = vec![0.0; n * n];
                mass_matrix_into(model, &mut ws, &params, &s.q, &mut mm);
                let mut g = vec![0.0; n];
                gravity_into(model, &mut ws, &params, &s.q, &mut g);
                let mut h = vec![0.0; n];
                nonlinear_effects_into(model, &mut ws, &params, &s.q, &s.v, &mut h);
                let acc = forward_dynamics(model, &mut ws, &params, &s.q, &s.v, &tau);
                st["mass_matrix"] = json!(mm.chunks(n).collect::<Vec<_>>());
                st["gravity"] = json!(g);
                st["nonlinear_effects"] = json!(h);
                st["aba"] = json!(acc);
                let mut c = vec![0.0; n * n];
                coriolis_matrix_into(model, &mut ws, &params, &s.q, &s.v, &mut c);
                st["coriolis_matrix"] = json!(c.chunks(n).collect::<Vec<_>>());
                let mut jac = vec![0.0; 6 * n];
                frame_jacobian_into(model, &mut ws, &s.q, last_frame, &mut jac);
                st["frame_jacobian"] = json!(jac.chunks(n).collect::<Vec<_>>());
            }
            st
        })
        .collect();
    let base = BaseParams::compute(model, &layout, &BaseParamOptions::default());
    let mut doc = json!({
        "robot": model.name,
        "nq": model.nq,
        "nv": model.nv,
        "n_bodies": model.n_bodies(),
        "n_params": ncols,
        "joints": model.joints.iter().map(|j| json!({
            "name": j.name, "kind": j.kind.label(),
            "idx_q": j.idx_q, "nq": j.nq(), "idx_v": j.idx_v, "nv": j.nv(),
        })).collect::<Vec<_>>(),
        "param_names": names,
        "params": params,
        "states": out_states,
        "base_parameters": {
            "rank": base.rank,
            "independent_columns": base.independent,
            "beta_names": base.independent.iter().map(|&c| names[c].clone()).collect::<Vec<_>>(),
            "beta": base.base_values(&params),
            "expressions": base.expressions(&names),
        },
    });
    if dynamics {
        doc["frame_jacobian_frame"] = json!(model.frames[last_frame].name);
    }
    Ok(doc)
}
