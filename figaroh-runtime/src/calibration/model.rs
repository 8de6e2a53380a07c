//! The calibration model: the measured marker poses as a function of the parameters.
//!
//! A marker `k` at posture `q` is at
//!
//! `w_m_k = B * b_m_t(q; theta) * T_k`
//!
//! where `b_m_t` is the placement of `tool_frame` in `base_frame` through the chain
//! with perturbed joint placements, `B` the (unknown) pose of `base_frame` in the
//! measurement frame and `T_k` the (unknown) pose of the marker in `tool_frame`.
//! `B` and `T_k` are absolute poses `[x y z roll pitch yaw]` (FIGAROH's
//! `cartesian_to_SE3`); a joint `j`'s placement becomes, as FIGAROH 1.0.2 and
//! Pinocchio's kinematic regressor,
//!
//! - `full_params`: `placement_j * SE3(exp3(dphi), dp)` with `[dp; dphi]` the 6
//!   parameters `d_px_j ... d_phiz_j` (translation in the joint frame, rotation
//!   vector);
//! - `joint_offset`: `placement_j * X_j(offset_j)`: the joint's own motion by the
//!   encoder offset (about / along its axis).
//!
//! Residual rows (per posture, per marker, the measured components in the order
//! `x y z phix phiy phiz`): position `p - p_measured` in the measurement frame,
//! orientation the rotation vector `log3(R_measured^T R)`; each divided by its
//! standard deviation. With plane contacts (`measurement: plane`) there is no external
//! frame: the row is the signed distance `n . p - d` of the marker point (in
//! `base_frame`) to the plane `(n, d)`, with `n = R0 normalize([a, b, 1])` and the
//! plane parameters `plane_a, plane_b, plane_d` identified with the robot's.
//!
//! The Jacobian is analytic: the tool frame's local twist from the kinematic
//! regressor (`figaroh_codegen::algo::relative_kinematic_regressor_into`), carried to
//! the marker frame, then to the rows.

use super::config::{CalibLevel, CalibrationConfig, MeasurementKind};
use super::data::Posture;
use super::lie::{
    exp3, log3, mul3, pose_from_xyz_rpy, right_jacobian, right_jacobian_inv, xyz_rpy_local_jacobian,
};
use crate::Error;
use figaroh_codegen::algo::{
    action_matrix, forward_kinematics, frame_placement, relative_kinematic_regressor_into,
    Workspace,
};
use figaroh_codegen::model::{Axis, JointKind, Model};
use figaroh_codegen::spatial::{Mat3, Se3, Vec3};
use nalgebra::DMatrix;

/// What a parameter belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Group {
    /// The base frame pose (component 0..6 of `[x y z r p y]`).
    Base,
    /// Marker `k`'s pose in the tool frame.
    Tip(usize),
    /// The contact plane.
    Plane,
    /// A joint of the chain (index into `model.joints`).
    Joint(usize),
}

/// One calibration parameter.
#[derive(Clone, Debug)]
pub struct Param {
    /// Readable name (`base_px`, `pEEx_1`, `d_phiz_elbow_joint`, `offsetRY_elbow_joint`,
    /// `plane_d`).
    pub name: String,
    /// Its group.
    pub group: Group,
    /// Component within the group.
    pub component: usize,
}

/// The calibration model of one robot and project.
#[derive(Clone, Debug)]
pub struct CalibModel {
    /// The robot as loaded (nominal placements; [`CalibModel::placements`] gives them
    /// for given parameters). Never changed by an evaluation.
    pub model: Model,
    nominal: Vec<Se3<f64>>,
    /// Joints whose placements move the tool in the base frame: the base frame's
    /// branch (from the base up) then the tool's branch (down to the tool).
    pub chain: Vec<usize>,
    /// `base_frame` (`None`: the world / `universe`).
    pub base_frame: Option<usize>,
    /// `tool_frame`.
    pub tool_frame: usize,
    /// Calibration level.
    pub level: CalibLevel,
    /// Pose or plane measurements.
    pub measurement: MeasurementKind,
    /// Per marker, the measured components.
    pub masks: Vec<[bool; 6]>,
    /// Every parameter, in the order the identifiability scan takes them: base,
    /// plane, tips, then the joints root to tip.
    pub params: Vec<Param>,
    /// Row weights: `1 / position_std`, `1 / orientation_std`.
    pub weights: [f64; 2],
    /// Rotation of the plane parameterisation (`n = R0 normalize([a, b, 1])`).
    pub plane_frame: [[f64; 3]; 3],
}

/// What an evaluation overwrites: a copy of the robot whose chain placements are set
/// to the evaluated parameters, and the algorithms' workspace.
#[derive(Clone, Debug)]
pub struct CalibData {
    model: Model,
    ws: Workspace<f64>,
}

/// Residuals (and optionally the Jacobian, rows x every parameter) at some
/// parameters, with the unweighted errors per posture.
#[derive(Clone, Debug)]
pub struct Evaluation {
    /// Weighted residual rows.
    pub residuals: Vec<f64>,
    /// d residuals / d params (all parameters).
    pub jacobian: Option<DMatrix<f64>>,
    /// Per posture, per marker: position error vector [m] (NaN where unmeasured) and
    /// orientation error vector [rad] (rotation vector, NaN where unmeasured); for
    /// plane contacts the signed distance is in `pos[0]`.
    pub errors: Vec<Vec<([f64; 3], [f64; 3])>>,
    /// Per posture, per marker: the modelled pose in the measurement frame.
    pub poses: Vec<Vec<Se3<f64>>>,
}

fn axis_letter(a: &Axis) -> &'static str {
    match a {
        Axis::Aligned { index: 0, .. } => "X",
        Axis::Aligned { index: 1, .. } => "Y",
        Axis::Aligned { .. } => "Z",
        Axis::Unaligned(_) => "",
    }
}

fn frame_by_name(
    model: &Model,
    name: &str,
    cfg: &CalibrationConfig,
    key: &str,
) -> Result<usize, Error> {
    model.frame_index(name).ok_or_else(|| {
        Error::in_file(
            &cfg.path,
            format!(
                "calibration.{key}: no frame `{name}` in {} (a URDF link or joint name)",
                cfg.urdf.display()
            ),
        )
    })
}

impl CalibModel {
    /// The model of `cfg` on `model` (loaded from `cfg.urdf`).
    pub fn new(model: Model, cfg: &CalibrationConfig) -> Result<Self, Error> {
        let tool_frame = frame_by_name(&model, &cfg.tool_frame, cfg, "tool_frame")?;
        let base_frame = if cfg.base_frame == "universe" {
            None
        } else {
            Some(frame_by_name(&model, &cfg.base_frame, cfg, "base_frame")?)
        };
        let support = |f: Option<usize>| -> Vec<usize> {
            f.and_then(|f| model.frames[f].parent_joint)
                .map(|j| model.support(j))
                .unwrap_or_default()
        };
        let st = support(Some(tool_frame));
        let sb = support(base_frame);
        let is_ff = |j: usize| matches!(model.joints[j].kind, JointKind::FreeFlyer);
        let mut chain: Vec<usize> = sb
            .iter()
            .rev()
            .filter(|j| !st.contains(j) && !is_ff(**j))
            .copied()
            .collect();
        chain.extend(st.iter().filter(|j| !sb.contains(j) && !is_ff(**j)));
        if chain.is_empty() {
            return Err(Error::in_file(
                &cfg.path,
                format!(
                    "calibration: no moving joint between base_frame `{}` and tool_frame `{}`",
                    cfg.base_frame, cfg.tool_frame
                ),
            ));
        }
        let mut params = Vec::new();
        let push = |params: &mut Vec<Param>, name: String, group, component| {
            params.push(Param {
                name,
                group,
                component,
            })
        };
        const BASE: [&str; 6] = [
            "base_px",
            "base_py",
            "base_pz",
            "base_phix",
            "base_phiy",
            "base_phiz",
        ];
        const TIP: [&str; 6] = ["pEEx", "pEEy", "pEEz", "phiEEx", "phiEEy", "phiEEz"];
        const FULL: [&str; 6] = ["d_px", "d_py", "d_pz", "d_phix", "d_phiy", "d_phiz"];
        match cfg.measurement {
            MeasurementKind::Pose => {
                for (c, n) in BASE.iter().enumerate() {
                    push(&mut params, n.to_string(), Group::Base, c);
                }
            }
            MeasurementKind::Plane => {
                for (c, n) in ["plane_a", "plane_b", "plane_d"].iter().enumerate() {
                    push(&mut params, n.to_string(), Group::Plane, c);
                }
            }
        }
        let n_tip = match cfg.measurement {
            MeasurementKind::Pose => 6,
            MeasurementKind::Plane => 3,
        };
        for k in 0..cfg.markers.len() {
            for (c, n) in TIP.iter().enumerate().take(n_tip) {
                push(&mut params, format!("{n}_{}", k + 1), Group::Tip(k), c);
            }
        }
        for &j in &chain {
            let joint = &model.joints[j];
            match cfg.level {
                CalibLevel::FullParams => {
                    for (c, n) in FULL.iter().enumerate() {
                        push(
                            &mut params,
                            format!("{n}_{}", joint.name),
                            Group::Joint(j),
                            c,
                        );
                    }
                }
                CalibLevel::JointOffset => {
                    let kind = match joint.kind {
                        JointKind::Revolute(a) | JointKind::RevoluteUnbounded(a) => {
                            format!("offsetR{}", axis_letter(&a))
                        }
                        JointKind::Prismatic(a) => format!("offsetP{}", axis_letter(&a)),
                        JointKind::FreeFlyer => unreachable!("free flyer is not in the chain"),
                    };
                    push(
                        &mut params,
                        format!("{kind}_{}", joint.name),
                        Group::Joint(j),
                        0,
                    );
                }
            }
        }
        let nominal = model.joints.iter().map(|j| j.placement).collect();
        Ok(CalibModel {
            model,
            nominal,
            chain,
            base_frame,
            tool_frame,
            level: cfg.level,
            measurement: cfg.measurement,
            masks: cfg.markers.iter().map(|m| m.measure).collect(),
            params,
            weights: [1.0 / cfg.position_std, 1.0 / cfg.orientation_std],
            plane_frame: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
        })
    }

    /// Number of parameters.
    pub fn n_params(&self) -> usize {
        self.params.len()
    }

    /// Residual rows per posture.
    pub fn rows_per_posture(&self) -> usize {
        match self.measurement {
            MeasurementKind::Pose => self
                .masks
                .iter()
                .map(|m| m.iter().filter(|&&b| b).count())
                .sum(),
            MeasurementKind::Plane => self.masks.len(),
        }
    }

    /// Index of the first parameter of `group`.
    pub fn group_start(&self, group: Group) -> Option<usize> {
        self.params.iter().position(|p| p.group == group)
    }

    /// The values of `group`'s parameters in `theta` (zeros if absent).
    fn group_values<const N: usize>(&self, theta: &[f64], group: Group) -> [f64; N] {
        let mut v = [0.0; N];
        if let Some(s) = self.group_start(group) {
            for (c, x) in v.iter_mut().enumerate() {
                if s + c < self.params.len() && self.params[s + c].group == group {
                    *x = theta[s + c];
                }
            }
        }
        v
    }

    /// The placement of every joint for the parameters `theta` (nominal outside the
    /// chain).
    pub fn placements(&self, theta: &[f64]) -> Vec<Se3<f64>> {
        let mut p = self.nominal.clone();
        for &j in &self.chain {
            p[j] = self.nominal[j] * self.joint_delta(theta, j);
        }
        p
    }

    /// The correction of chain joint `j`'s placement for the parameters `theta`.
    pub(crate) fn joint_delta(&self, theta: &[f64], j: usize) -> Se3<f64> {
        let s = self.group_start(Group::Joint(j)).expect("chain joint");
        match self.level {
            CalibLevel::FullParams => {
                let x = &theta[s..s + 6];
                Se3 {
                    rot: Mat3(exp3([x[3], x[4], x[5]])),
                    trans: Vec3([x[0], x[1], x[2]]),
                }
            }
            CalibLevel::JointOffset => {
                let d = theta[s];
                match self.model.joints[j].kind {
                    JointKind::RevoluteUnbounded(_) => {
                        self.model.joints[j].kind.transform(&[d.cos(), d.sin()])
                    }
                    k => k.transform(&[d]),
                }
            }
        }
    }

    /// `d(local twist of the joint's placement) / d(its parameters)`: 6 x (6 or 1).
    fn joint_param_jacobian(&self, theta: &[f64], j: usize) -> Vec<[f64; 6]> {
        let s = self.group_start(Group::Joint(j)).expect("chain joint");
        match self.level {
            CalibLevel::FullParams => {
                let x = &theta[s..s + 6];
                let r = exp3([x[3], x[4], x[5]]);
                let jr = right_jacobian([x[3], x[4], x[5]]);
                (0..6)
                    .map(|c| {
                        let mut col = [0.0; 6];
                        if c < 3 {
                            col[..3].copy_from_slice(&r[c]); // R^T e_c
                        } else {
                            for i in 0..3 {
                                col[3 + i] = jr[i][c - 3];
                            }
                        }
                        col
                    })
                    .collect()
            }
            CalibLevel::JointOffset => {
                vec![self.model.joints[j].kind.subspace_column(0).to_array()]
            }
        }
    }

    /// The unit plane normal and its derivatives with respect to `plane_a`, `plane_b`.
    pub(crate) fn plane_normal(&self, theta: &[f64]) -> ([f64; 3], [[f64; 3]; 2], f64) {
        let [a, b, d] = self.group_values::<3>(theta, Group::Plane);
        let u = [a, b, 1.0];
        let nu = (a * a + b * b + 1.0).sqrt();
        let uh = u.map(|x| x / nu);
        let dn = |e: usize| {
            // (I - uh uh^T) e / |u|
            let mut v = [0.0; 3];
            for i in 0..3 {
                v[i] = ((if i == e { 1.0 } else { 0.0 }) - uh[i] * uh[e]) / nu;
            }
            mul3(&self.plane_frame, &v)
        };
        (mul3(&self.plane_frame, &uh), [dn(0), dn(1)], d)
    }

    /// The working state of [`CalibModel::evaluate_with`] (Pinocchio's model/data
    /// split: the model stays as built, every evaluation writes only into this).
    pub fn data(&self) -> CalibData {
        CalibData {
            model: self.model.clone(),
            ws: Workspace::new(&self.model),
        }
    }

    /// Residuals (and Jacobian) at `theta` for `postures`, with a fresh working state.
    pub fn evaluate(&self, theta: &[f64], postures: &[Posture], jacobian: bool) -> Evaluation {
        self.evaluate_with(&mut self.data(), theta, postures, jacobian)
    }

    /// Residuals (and Jacobian) at `theta` for `postures`, in the working state `data`
    /// (from [`CalibModel::data`]; overwritten).
    pub fn evaluate_with(
        &self,
        data: &mut CalibData,
        theta: &[f64],
        postures: &[Posture],
        jacobian: bool,
    ) -> Evaluation {
        assert_eq!(theta.len(), self.params.len());
        let placements = self.placements(theta);
        for (j, p) in placements.iter().enumerate() {
            data.model.joints[j].placement = *p;
        }
        let nj = self.model.joints.len();
        let rows_pp = self.rows_per_posture();
        let nrows = rows_pp * postures.len();
        let np = self.params.len();
        let mut res = vec![0.0; nrows];
        let mut jac = jacobian.then(|| DMatrix::zeros(nrows, np));
        let mut errors = Vec::with_capacity(postures.len());
        let mut poses = Vec::with_capacity(postures.len());
        let mut kreg = vec![0.0; 36 * nj];
        let jparam: Vec<(usize, usize, Vec<[f64; 6]>)> = if jacobian {
            self.chain
                .iter()
                .map(|&j| {
                    (
                        j,
                        self.group_start(Group::Joint(j)).unwrap(),
                        self.joint_param_jacobian(theta, j),
                    )
                })
                .collect()
        } else {
            Vec::new()
        };
        let base_x = self.group_values::<6>(theta, Group::Base);
        let base = match self.measurement {
            MeasurementKind::Pose => pose_from_xyz_rpy(&base_x),
            MeasurementKind::Plane => Se3::identity(),
        };
        let base_j = xyz_rpy_local_jacobian(&base_x);
        let (normal, dnormal, plane_d) = self.plane_normal(theta);
        let tips: Vec<([f64; 6], Se3<f64>)> = (0..self.masks.len())
            .map(|k| {
                let x = self.group_values::<6>(theta, Group::Tip(k));
                let x = match self.measurement {
                    MeasurementKind::Pose => x,
                    MeasurementKind::Plane => [x[0], x[1], x[2], 0.0, 0.0, 0.0],
                };
                (x, pose_from_xyz_rpy(&x))
            })
            .collect();
        for (i, posture) in postures.iter().enumerate() {
            forward_kinematics(&data.model, &mut data.ws, &posture.q);
            let o_m_t = frame_placement(&data.model, &data.ws, self.tool_frame);
            let b_m_t = match self.base_frame {
                Some(b) => frame_placement(&data.model, &data.ws, b).inverse() * o_m_t,
                None => o_m_t,
            };
            if jacobian {
                relative_kinematic_regressor_into(
                    &data.model,
                    &data.ws,
                    self.base_frame,
                    self.tool_frame,
                    &mut kreg,
                );
            }
            let mut row = i * rows_pp;
            let mut perr = Vec::new();
            let mut ppose = Vec::new();
            for (k, mask) in self.masks.iter().enumerate() {
                let (tip_x, tip) = &tips[k];
                let m = base * b_m_t * *tip;
                ppose.push(m);
                // Local-twist -> residual-row maps: position rows R_m v, orientation
                // rows Jr^-1(e) w, plane row n^T R_m v (n in the base frame).
                let meas = &posture.measured;
                let mut pos_err = [f64::NAN; 3];
                let mut ori_err = [f64::NAN; 3];
                let mut row_maps: Vec<(usize, [f64; 6], f64)> = Vec::new(); // (row, d/dxi, residual)
                match self.measurement {
                    MeasurementKind::Pose => {
                        let mv = meas[k];
                        let r_err = if mask[3..].iter().any(|&b| b) {
                            let rm = pose_from_xyz_rpy(&[0.0, 0.0, 0.0, mv[3], mv[4], mv[5]]).rot;
                            log3(&(rm.transpose() * m.rot).0)
                        } else {
                            [0.0; 3]
                        };
                        let jri = right_jacobian_inv(r_err);
                        for c in 0..6 {
                            if !mask[c] {
                                continue;
                            }
                            let mut d = [0.0; 6];
                            let r = if c < 3 {
                                let e = m.trans.0[c] - mv[c];
                                pos_err[c] = e;
                                for a in 0..3 {
                                    d[a] = m.rot.0[c][a] * self.weights[0];
                                }
                                e * self.weights[0]
                            } else {
                                let e = r_err[c - 3];
                                ori_err[c - 3] = e;
                                for a in 0..3 {
                                    d[3 + a] = jri[c - 3][a] * self.weights[1];
                                }
                                e * self.weights[1]
                            };
                            row_maps.push((row, d, r));
                            row += 1;
                        }
                    }
                    MeasurementKind::Plane => {
                        let p = m.trans.0;
                        let dist = normal[0] * p[0] + normal[1] * p[1] + normal[2] * p[2] - plane_d;
                        pos_err[0] = dist;
                        let mut d = [0.0; 6];
                        for a in 0..3 {
                            d[a] = (0..3).map(|c| normal[c] * m.rot.0[c][a]).sum::<f64>()
                                * self.weights[0];
                        }
                        row_maps.push((row, d, dist * self.weights[0]));
                        if let Some(jm) = jac.as_mut() {
                            let s = self.group_start(Group::Plane).unwrap();
                            for e in 0..2 {
                                jm[(row, s + e)] =
                                    (0..3).map(|c| dnormal[e][c] * p[c]).sum::<f64>()
                                        * self.weights[0];
                            }
                            jm[(row, s + 2)] = -self.weights[0];
                        }
                        row += 1;
                    }
                }
                for &(r, _, v) in &row_maps {
                    res[r] = v;
                }
                perr.push((pos_err, ori_err));
                let Some(jm) = jac.as_mut() else { continue };
                // Marker twist from: tip parameters (local), tool twist Ad(tip^-1),
                // base twist Ad((b_m_t tip)^-1).
                let ad_tip_inv = action_matrix(&tip.inverse());
                let ad_bt_inv = action_matrix(&(b_m_t * *tip).inverse());
                let tip_j = xyz_rpy_local_jacobian(tip_x);
                let put = |jm: &mut DMatrix<f64>, col: usize, xi: &[f64; 6]| {
                    for &(r, d, _) in &row_maps {
                        jm[(r, col)] += (0..6).map(|a| d[a] * xi[a]).sum::<f64>();
                    }
                };
                if let Some(s) = self.group_start(Group::Tip(k)) {
                    let n = if self.measurement == MeasurementKind::Pose {
                        6
                    } else {
                        3
                    };
                    for c in 0..n {
                        let xi: [f64; 6] = std::array::from_fn(|a| tip_j[a][c]);
                        put(jm, s + c, &xi);
                    }
                }
                if self.measurement == MeasurementKind::Pose {
                    let s = self.group_start(Group::Base).unwrap();
                    for c in 0..6 {
                        let xb: [f64; 6] = std::array::from_fn(|a| base_j[a][c]);
                        let xi = super::lie::mul6(&ad_bt_inv, &xb);
                        put(jm, s + c, &xi);
                    }
                }
                let ncols = 6 * nj;
                for (j, s, cols) in &jparam {
                    for (c, dj) in cols.iter().enumerate() {
                        // tool twist = K[:, block j] dj
                        let mut xt = [0.0; 6];
                        for a in 0..6 {
                            xt[a] = (0..6).map(|b| kreg[a * ncols + 6 * j + b] * dj[b]).sum();
                        }
                        let xi = super::lie::mul6(&ad_tip_inv, &xt);
                        put(jm, s + c, &xi);
                    }
                }
            }
            errors.push(perr);
            poses.push(ppose);
        }
        Evaluation {
            residuals: res,
            jacobian: jac,
            errors,
            poses,
        }
    }
}
