//! The identification model (FIGAROH paper, Table I): which columns the regressor has
//! for the chosen options, their names, nominal values and base parameters.
//!
//! - rigid bodies: the 10 standard parameters of every body (FIGAROH order);
//! - per active joint, as configured: rotor inertia `Ia` (column `ddq_j`), viscous
//!   `fv` (`dq_j`) and Coulomb `fs` (`sign(dq_j)`) friction, torque offset `off` (`1`);
//! - coupled motors (`has_coupled_wrist`): every motor whose row of the transmission
//!   matrix `K` has entries off the diagonal turns with several joints; its `Iam`,
//!   `fvm`, `fsm` columns are those of [`figaroh_codegen::params::CoupledMotor`]
//!   (for the TX40: `ddq6`/`dq6` in row 5, `ddq5`/`dq5` in row 6, `sign(dq5 + dq6)` in
//!   both). Nothing here is special to one robot: the matrix says which motor turns
//!   with which joints;
//! - the static model (gravity only, static postures): standard parameters and
//!   offsets only, `dq = ddq = 0`.
//!
//! Base parameters come from the foundation's greedy QR
//! ([`figaroh_codegen::base_params`]) on random states of the active joints.

use super::config::{IdentificationConfig, RobotValues};
use crate::compiled::CompiledModel;
use crate::Error;
use figaroh_codegen::base_params::{
    stacked_regressor_active, BaseParamOptions, BaseParams, RegressorKind,
};
use figaroh_codegen::model::JointKind;
use figaroh_codegen::params::{
    Column, CoupledMotor, Extras, JointParam, MotorParam, NameStyle, ParamLayout, StdParam,
};
use figaroh_codegen::Model;
use nalgebra::DMatrix;

/// The model of an identification project.
#[derive(Clone, Debug)]
pub struct IdentModel {
    /// The robot.
    pub model: Model,
    /// The regressor's columns.
    pub layout: ParamLayout,
    /// FIGAROH names of the columns (`Izz1`, `fv2`, `Iam6`).
    pub names: Vec<String>,
    /// Nominal values (URDF bodies; extras from the configuration, else the URDF's
    /// `<dynamics>`, else 0).
    pub nominal: Vec<f64>,
    /// Base parameters of the layout.
    pub base: BaseParams,
    /// Readable expressions of the base parameters.
    pub expressions: Vec<String>,
    /// The active joints (model joint indices), in the data columns' order.
    pub active: Vec<usize>,
    /// Regressor rows (velocity indices) of the active joints, same order.
    pub rows: Vec<usize>,
    /// For each active joint `i`, the base columns that can be non-zero in its row.
    pub row_columns: Vec<Vec<usize>>,
    /// Transmission matrix `K` over the active joints (motors x joints), if given.
    pub k: Option<DMatrix<f64>>,
    /// Gravity only.
    pub static_only: bool,
    /// The generated code that computes the standard regressor, if any (else the
    /// `f64` path).
    pub compiled: Option<CompiledModel>,
}

impl IdentModel {
    /// Builds the model of `cfg` for `model`, computed by the first of `compiled` (then
    /// of the shipped generated models) that computes it, unless the project turns
    /// generated code off (`processing.compiled: false`).
    pub fn new(
        model: Model,
        cfg: &IdentificationConfig,
        compiled: &[CompiledModel],
    ) -> Result<Self, Error> {
        let active = active_joints(&model, cfg)?;
        check_per_joint(cfg, active.len())?;
        let k = transmission(cfg, active.len())?;
        let layout = layout(&model, cfg, k.as_ref(), &active)?;
        let names = layout.names(&model, NameStyle::Figaroh);
        let nominal = nominal_values(&model, &layout, &cfg.robot, &active);
        let rows: Vec<usize> = active.iter().map(|&j| model.joints[j].idx_v).collect();
        let (base, row_columns) = base_params(&model, &layout, &active, cfg)?;
        let expressions = base.expressions(&names);
        let compiled = if cfg.processing.compiled {
            crate::compiled::find(&model, compiled)
        } else {
            None
        };
        Ok(IdentModel {
            model,
            layout,
            names,
            nominal,
            base,
            expressions,
            active,
            rows,
            row_columns,
            k,
            static_only: cfg.model.static_only,
            compiled,
        })
    }

    /// The generated model that computes the regressor (`None`: the `f64` path).
    pub fn compiled_name(&self) -> Option<&'static str> {
        self.compiled.map(|c| c.name)
    }

    /// The layout columns of body `body`'s `[Ixx, Ixy, Ixz, Iyy, Iyz, Izz, mx, my, mz]`
    /// (a payload's unknowns) and of its mass, if the layout has them.
    pub fn payload_columns(&self, body: usize) -> Option<(Vec<usize>, usize)> {
        let col = |p: StdParam| {
            self.layout
                .columns
                .iter()
                .position(|c| *c == Column::Std { body, param: p })
        };
        let inertial: Option<Vec<usize>> = StdParam::FIGAROH[..9].iter().map(|&p| col(p)).collect();
        Some((inertial?, col(StdParam::M)?))
    }

    /// Number of base parameters.
    pub fn n_base(&self) -> usize {
        self.base.rank
    }

    /// The name of base parameter `i` (its independent column's).
    pub fn base_name(&self, i: usize) -> &str {
        &self.names[self.base.independent[i]]
    }

    /// Writes the full configuration for the active joints' angles `theta` (inactive
    /// joints at 0; a continuous joint as `[cos, sin]`).
    pub fn fill_q(&self, theta: &[f64], q: &mut [f64]) {
        for (i, &j) in self.active.iter().enumerate() {
            let jt = &self.model.joints[j];
            match jt.kind {
                JointKind::RevoluteUnbounded(_) => {
                    q[jt.idx_q] = theta[i].cos();
                    q[jt.idx_q + 1] = theta[i].sin();
                }
                _ => q[jt.idx_q] = theta[i],
            }
        }
    }
}

/// The active joints (`active_joints`, else every joint), in the data columns' order:
/// one column each, each with one degree of freedom, on a fixed base.
fn active_joints(model: &Model, cfg: &IdentificationConfig) -> Result<Vec<usize>, Error> {
    let file = cfg.path.as_path();
    if model.joints.iter().any(|j| j.kind == JointKind::FreeFlyer) {
        return Err(Error::in_file(
            file,
            "identification of a floating-base robot is not supported",
        ));
    }
    let active: Vec<usize> = match &cfg.model.active_joints {
        Some(names) => names
            .iter()
            .map(|n| {
                model.joint_index(n).ok_or_else(|| {
                    Error::in_file(
                        file,
                        format!(
                            "identification.problem_params.active_joints: no joint '{n}' in {} (its joints: {})",
                            cfg.urdf.display(),
                            model.joints.iter().map(|j| j.name.as_str()).collect::<Vec<_>>().join(", ")
                        ),
                    )
                })
            })
            .collect::<Result<_, _>>()?,
        None => (0..model.joints.len()).collect(),
    };
    let n = active.len();
    let ncols = cfg.data.positions.columns.len();
    if ncols != n && !cfg.data.is_none() {
        return Err(Error::in_file(
            file,
            format!(
                "identification.data.positions.columns: {ncols} columns for {n} {} joints",
                if cfg.model.active_joints.is_some() {
                    "active"
                } else {
                    "robot"
                }
            ),
        ));
    }
    for &j in &active {
        if model.joints[j].nv() != 1 {
            return Err(Error::in_file(
                file,
                format!(
                    "joint '{}' has {} degrees of freedom; only 1-DoF joints can be identified",
                    model.joints[j].name,
                    model.joints[j].nv()
                ),
            ));
        }
    }
    Ok(active)
}

/// The per-joint `robot_params` have one value per active joint (`dq_lim_def` may
/// have one for all).
fn check_per_joint(cfg: &IdentificationConfig, n: usize) -> Result<(), Error> {
    let per_joint = |key: &str, v: &Option<Vec<f64>>| -> Result<(), Error> {
        match v {
            Some(x) if x.len() != n && !(x.len() == 1 && key == "dq_lim_def") => {
                Err(Error::in_file(
                    &cfg.path,
                    format!(
                        "identification.robot_params.{key}: {} values for {n} joints",
                        x.len()
                    ),
                ))
            }
            _ => Ok(()),
        }
    };
    let rv = &cfg.robot;
    per_joint("fv", &rv.fv)?;
    per_joint("fs", &rv.fs)?;
    per_joint("Ia", &rv.ia)?;
    per_joint("offset", &rv.offset)?;
    per_joint("reduction_ratio", &rv.reduction_ratio)?;
    per_joint("dq_lim_def", &rv.dq_lim_def)
}

/// The transmission matrix `K` over the `n` active joints, if given (square and
/// invertible), after checking there is one drive gain per motor.
fn transmission(cfg: &IdentificationConfig, n: usize) -> Result<Option<DMatrix<f64>>, Error> {
    let file = cfg.path.as_path();
    let k = match &cfg.transmission {
        None => None,
        Some(rows) => {
            if rows.len() != n {
                return Err(Error::in_file(
                    file,
                    format!(
                        "identification.transmission: a {m} x {m} matrix for {n} joints",
                        m = rows.len()
                    ),
                ));
            }
            Some(DMatrix::from_fn(n, n, |r, c| rows[r][c]))
        }
    };
    if let Some(k) = &k {
        if k.clone().try_inverse().is_none() {
            return Err(Error::in_file(
                file,
                "identification.transmission: the matrix K is singular",
            ));
        }
    }
    if let Some(g) = &cfg.drive_gains {
        if g.len() != n {
            return Err(Error::in_file(
                file,
                format!(
                    "identification.transmission.drive_gains: {} values for {n} motors",
                    g.len()
                ),
            ));
        }
    }
    Ok(k)
}

/// The regressor's columns: FIGAROH's layout for the problem's flags, plus the
/// coupled motors' columns (`has_coupled_wrist`, not static).
fn layout(
    model: &Model,
    cfg: &IdentificationConfig,
    k: Option<&DMatrix<f64>>,
    active: &[usize],
) -> Result<ParamLayout, Error> {
    let flags = &cfg.model;
    let extras = Extras::from_problem(
        flags.friction,
        flags.actuator_inertia,
        flags.offset,
        flags.static_only,
    );
    let layout = ParamLayout::figaroh(model, extras);
    if !flags.coupled_motors || flags.static_only {
        return Ok(layout);
    }
    let k = k.ok_or_else(|| {
        Error::in_file(
            &cfg.path,
            "identification.problem_params.has_coupled_wrist is True but no transmission is given \
             (identification.transmission.coupling, or robot_params.reduction_ratio with it)",
        )
    })?;
    let motors = coupled_motors(k, active, cfg)?;
    let params: Vec<MotorParam> = MotorParam::ALL
        .into_iter()
        .filter(|p| match p {
            MotorParam::Ia => flags.actuator_inertia,
            MotorParam::Fv | MotorParam::Fs => flags.friction,
        })
        .collect();
    Ok(layout.with_coupled_motors(motors, &params))
}

/// The motors whose row of `k` has entries off the diagonal, with the joints each
/// turns with (and the ratios to its own joint's).
fn coupled_motors(
    k: &DMatrix<f64>,
    active: &[usize],
    cfg: &IdentificationConfig,
) -> Result<Vec<CoupledMotor>, Error> {
    let n = active.len();
    let motors: Vec<CoupledMotor> = (0..n)
        .filter(|&m| (0..n).any(|c| c != m && k[(m, c)] != 0.0))
        .map(|m| CoupledMotor {
            number: active[m] + 1,
            joints: (0..n)
                .filter(|&c| k[(m, c)] != 0.0)
                .map(|c| (active[c], k[(m, c)] / k[(m, m)]))
                .collect(),
        })
        .collect();
    if motors.is_empty() {
        return Err(Error::in_file(
            &cfg.path,
            "identification.problem_params.has_coupled_wrist is True but no motor of the transmission \
             turns with more than one joint (add identification.transmission.coupling)",
        ));
    }
    Ok(motors)
}

/// Nominal values of the columns: the URDF's bodies; the joints' extras from the
/// configuration, else the URDF's `<dynamics>`, else 0; FIGAROH's coupled-motor keys.
fn nominal_values(
    model: &Model,
    layout: &ParamLayout,
    rv: &RobotValues,
    active: &[usize],
) -> Vec<f64> {
    let slot = |j: usize| active.iter().position(|&a| a == j);
    let nominal_extra = |j: usize, p: JointParam| -> f64 {
        let from_cfg = |v: &Option<Vec<f64>>| slot(j).and_then(|i| v.as_ref().map(|x| x[i]));
        let urdf = model.joints[j].dynamics;
        match p {
            JointParam::Ia => from_cfg(&rv.ia).unwrap_or(0.0),
            JointParam::Fv => from_cfg(&rv.fv).or(urdf.map(|d| d.0)).unwrap_or(0.0),
            JointParam::Fs => from_cfg(&rv.fs).or(urdf.map(|d| d.1)).unwrap_or(0.0),
            JointParam::Off => from_cfg(&rv.offset).unwrap_or(0.0),
        }
    };
    let mut nominal = layout.nominal(model, nominal_extra);
    for (c, col) in layout.columns.iter().enumerate() {
        if let Column::Motor { param, .. } = col {
            // FIGAROH's keys exist for one coupled motor (the TX40's 6th).
            nominal[c] = match param {
                MotorParam::Ia => rv.iam6,
                MotorParam::Fv => rv.fvm6,
                MotorParam::Fs => rv.fsm6,
            }
            .unwrap_or(0.0);
        }
    }
    nominal
}

/// The base parameters of `layout` (greedy QR on random states of the active joints),
/// and for each active joint the base columns that can be non-zero in its row.
fn base_params(
    model: &Model,
    layout: &ParamLayout,
    active: &[usize],
    cfg: &IdentificationConfig,
) -> Result<(BaseParams, Vec<Vec<usize>>), Error> {
    let kind = if cfg.model.static_only {
        RegressorKind::Static
    } else {
        RegressorKind::Dynamic
    };
    let opts = BaseParamOptions {
        kind,
        ..BaseParamOptions::default()
    };
    let stacked = stacked_regressor_active(model, layout, &opts, active);
    let base = BaseParams::from_stacked(&stacked, opts.tolerance);
    if base.rank == 0 {
        return Err(Error::in_file(
            &cfg.path,
            "the model has no identifiable parameter",
        ));
    }
    // Which base columns can be non-zero in each active joint's row.
    let nj = active.len();
    let row_columns: Vec<Vec<usize>> = (0..nj)
        .map(|i| {
            (0..base.rank)
                .filter(|&k| {
                    let c = base.independent[k];
                    (0..opts.n_states).any(|s| stacked[(s * nj + i, c)] != 0.0)
                })
                .collect()
        })
        .collect();
    Ok((base, row_columns))
}
