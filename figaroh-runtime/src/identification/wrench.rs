//! Identification from an external wrench (issue 15, first part): a floating-base body
//! (a human on a force plate) whose only contact is the plate.
//!
//! With no actuation at the free flyer, the wrench the plate applies is the one the
//! inverse dynamics needs at the root: the free-flyer rows of the joint-torque
//! regressor, `Y_ff(q, v, a) phi` (the root body's frame, linear then angular, as
//! Pinocchio), mapped to the world by the dual action of the root's placement
//! `(R, p)`, `f_w = R f`, `n_w = R n + p x R f`, then to the plate's frame and origin
//! (its placement in the world, identity by default). That is linear in every
//! segment's ten parameters: six equations per sample.
//!
//! Processing: the configuration is low-passed by a zero-phase Butterworth filter, its
//! quaternion renormalised; velocities are central differences on the Lie group
//! (`log6(M_{k-1}^-1 M_{k+1}) / 2 ts` for the free flyer, Pinocchio's `difference`;
//! plain differences for the joints), accelerations central differences of the
//! velocities; the measured wrench is low-passed by the same filter when asked (its
//! bandwidth matched to the accelerations'). The samples the filters' edge transients
//! reach are dropped at both ends.

use crate::signal::{butterworth_lowpass, filtfilt};
use figaroh_codegen::algo::GRAVITY;
use figaroh_codegen::model::{JointKind, Model};
use figaroh_codegen::params::{regressor_entries_into, ParamLayout, RegressorWorkspace};
use figaroh_codegen::spatial::quat_to_matrix;
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};

/// What the processing does.
#[derive(Clone, Debug, PartialEq)]
pub struct WrenchProcessing {
    /// Sample period [s].
    pub ts: f64,
    /// Butterworth order (zero-phase: applied forward and backward).
    pub order: usize,
    /// Cut-off of the configuration's filter [Hz].
    pub cutoff_q: f64,
    /// Cut-off of the measured wrench's filter [Hz] (`None`: not filtered).
    pub cutoff_wrench: Option<f64>,
    /// Samples dropped at each end (the filters' edge transients and the differences).
    pub trim: usize,
}

/// A processed record: per kept sample the configuration, velocity, acceleration and
/// the measured wrench (plate frame, about its origin: `[fx, fy, fz, mx, my, mz]`).
#[derive(Clone, Debug)]
pub struct WrenchSamples {
    /// Configurations (`nq` each).
    pub q: Vec<Vec<f64>>,
    /// Velocities (`nv` each; the free flyer's in its own frame).
    pub v: Vec<Vec<f64>>,
    /// Accelerations.
    pub a: Vec<Vec<f64>>,
    /// Measured wrenches.
    pub wrench: Vec<[f64; 6]>,
    /// Index in the record of each kept sample.
    pub index: Vec<usize>,
}

/// `log6(M0^-1 M1)` of two free-flyer configurations `[x y z qx qy qz qw]`: the
/// twist `[v; w]` (frame of `M0`) that moves `M0` to `M1` in unit time.
pub fn free_flyer_difference(q0: &[f64], q1: &[f64]) -> [f64; 6] {
    let (r0, p0) = root_pose(q0);
    let (r1, p1) = root_pose(q1);
    let r = r0.transpose() * r1;
    let p = r0.transpose() * (p1 - p0);
    let rr: [[f64; 3]; 3] = std::array::from_fn(|i| std::array::from_fn(|j| r[(i, j)]));
    let w = Vector3::from(crate::calibration::lie::log3(&rr));
    // V(w)^-1 p with V = I + (1 - cos t)/t^2 K + (t - sin t)/t^3 K^2.
    let t = w.norm();
    let k = w.cross_matrix();
    let vinv = if t < 1e-6 {
        Matrix3::identity() - 0.5 * k + k * k / 12.0
    } else {
        let (s, c) = t.sin_cos();
        Matrix3::identity() - 0.5 * k + (1.0 / (t * t)) * (1.0 - t * s / (2.0 * (1.0 - c))) * k * k
    };
    let v = vinv * p;
    [v[0], v[1], v[2], w[0], w[1], w[2]]
}

/// The root's placement `(R, p)` in the world from a free-flyer configuration.
fn root_pose(q: &[f64]) -> (Matrix3<f64>, Vector3<f64>) {
    let mut qq = [q[3], q[4], q[5], q[6]];
    let n = qq.iter().map(|x| x * x).sum::<f64>().sqrt();
    qq.iter_mut().for_each(|x| *x /= n);
    let r = quat_to_matrix::<f64>(qq).0;
    (
        Matrix3::from_fn(|i, j| r[i][j]),
        Vector3::new(q[0], q[1], q[2]),
    )
}

/// Checks that `model` is a free flyer (joint 0, `nq` 7, `nv` 6) over one-degree joints.
fn check_model(model: &Model) -> Result<(), String> {
    match model.joints.first().map(|j| &j.kind) {
        Some(JointKind::FreeFlyer) => {}
        _ => return Err("the model's first joint is not a free flyer".into()),
    }
    if let Some(j) = model
        .joints
        .iter()
        .skip(1)
        .find(|j| !matches!(j.kind, JointKind::Revolute(_) | JointKind::Prismatic(_)))
    {
        return Err(format!(
            "joint `{}` is neither revolute nor prismatic (only those below the free flyer)",
            j.name
        ));
    }
    Ok(())
}

/// Filters, differentiates and trims a record: `q` (one configuration per sample,
/// `model.nq` values) and the measured wrenches.
pub fn process(
    model: &Model,
    q: &[Vec<f64>],
    wrench: &[[f64; 6]],
    p: &WrenchProcessing,
) -> Result<WrenchSamples, String> {
    check_model(model)?;
    let n = q.len();
    if wrench.len() != n {
        return Err(format!("{n} configurations but {} wrenches", wrench.len()));
    }
    if n < 2 * p.trim + 3 {
        return Err(format!(
            "{n} samples: fewer than the {} the filters' edges and the differences take",
            2 * p.trim + 3
        ));
    }
    if let Some(k) = q.iter().position(|x| x.len() != model.nq) {
        return Err(format!(
            "sample {k}: {} values, the model's nq is {}",
            q[k].len(),
            model.nq
        ));
    }
    let fs = 1.0 / p.ts;
    let sos = butterworth_lowpass(p.order, p.cutoff_q, fs).map_err(|e| e.to_string())?;
    let mut qf = vec![vec![0.0; model.nq]; n];
    for c in 0..model.nq {
        let col: Vec<f64> = q.iter().map(|x| x[c]).collect();
        let f = filtfilt(&sos, &col).map_err(|e| e.to_string())?;
        for (k, v) in f.into_iter().enumerate() {
            qf[k][c] = v;
        }
    }
    for x in &mut qf {
        let nrm = x[3..7].iter().map(|v| v * v).sum::<f64>().sqrt();
        x[3..7].iter_mut().for_each(|v| *v /= nrm);
    }
    let mut wf = wrench.to_vec();
    if let Some(fc) = p.cutoff_wrench {
        let sw = butterworth_lowpass(p.order, fc, fs).map_err(|e| e.to_string())?;
        for c in 0..6 {
            let col: Vec<f64> = wrench.iter().map(|x| x[c]).collect();
            let f = filtfilt(&sw, &col).map_err(|e| e.to_string())?;
            for (k, v) in f.into_iter().enumerate() {
                wf[k][c] = v;
            }
        }
    }
    let dt2 = 2.0 * p.ts;
    let mut v = vec![vec![0.0; model.nv]; n];
    for k in 1..n - 1 {
        let d = free_flyer_difference(&qf[k - 1], &qf[k + 1]);
        for i in 0..6 {
            v[k][i] = d[i] / dt2;
        }
        for j in &model.joints[1..] {
            v[k][j.idx_v] = (qf[k + 1][j.idx_q] - qf[k - 1][j.idx_q]) / dt2;
        }
    }
    let lo = p.trim.max(2);
    let hi = n - p.trim.max(2);
    let mut out = WrenchSamples {
        q: Vec::new(),
        v: Vec::new(),
        a: Vec::new(),
        wrench: Vec::new(),
        index: Vec::new(),
    };
    for k in lo..hi {
        let a: Vec<f64> = (0..model.nv)
            .map(|i| (v[k + 1][i] - v[k - 1][i]) / dt2)
            .collect();
        out.q.push(qf[k].clone());
        out.v.push(v[k].clone());
        out.a.push(a);
        out.wrench.push(wf[k]);
        out.index.push(k);
    }
    Ok(out)
}

/// The six rows of the plate's wrench (plate frame, about its origin) of one sample:
/// `rows[axis * p + column]` with `p = layout.len()`. `plate`: the plate's placement in
/// the world `(R, p)`. (The arguments are the regressor's, `regressor_entries_into`.)
#[allow(clippy::too_many_arguments)]
pub fn wrench_rows(
    model: &Model,
    layout: &ParamLayout,
    rws: &mut RegressorWorkspace<f64>,
    q: &[f64],
    v: &[f64],
    a: &[f64],
    plate: &(Matrix3<f64>, Vector3<f64>),
    rows: &mut [f64],
) {
    let mut b = RowBuffers::new(layout);
    b.rows(model, layout, rws, (q, v, a), plate, rows);
}

/// The entries asked of the regressor (its six free-flyer rows) and their values: made
/// once per record, not per sample.
struct RowBuffers {
    entries: Vec<(usize, usize)>,
    local: Vec<f64>,
}

impl RowBuffers {
    fn new(layout: &ParamLayout) -> Self {
        let np = layout.len();
        RowBuffers {
            entries: (0..6).flat_map(|r| (0..np).map(move |c| (r, c))).collect(),
            local: vec![0.0; 6 * np],
        }
    }

    /// [`wrench_rows`] of the state `(q, v, a)`.
    fn rows(
        &mut self,
        model: &Model,
        layout: &ParamLayout,
        rws: &mut RegressorWorkspace<f64>,
        (q, v, a): (&[f64], &[f64], &[f64]),
        plate: &(Matrix3<f64>, Vector3<f64>),
        rows: &mut [f64],
    ) {
        let np = layout.len();
        let local = &mut self.local;
        regressor_entries_into(model, layout, rws, q, v, a, GRAVITY, &self.entries, local);
        // In the world (the generated `base_wrench_regressor`'s arithmetic), then in the
        // plate's frame about its origin.
        figaroh_codegen::params::root_rows_to_world(q, np, local);
        let (rp, pp) = plate;
        for c in 0..np {
            let fw = Vector3::new(local[c], local[np + c], local[2 * np + c]);
            let mw = Vector3::new(local[3 * np + c], local[4 * np + c], local[5 * np + c]);
            let fp = rp.transpose() * fw;
            let mp = rp.transpose() * (mw - pp.cross(&fw));
            for i in 0..3 {
                rows[i * np + c] = fp[i];
                rows[(3 + i) * np + c] = mp[i];
            }
        }
    }
}

/// The stacked regressor (rows axis-major: every sample's `fx`, then `fy`, ...) and the
/// measured wrenches in the same order, of the samples `range`.
pub fn stacked(
    model: &Model,
    layout: &ParamLayout,
    s: &WrenchSamples,
    range: std::ops::Range<usize>,
    plate: &(Matrix3<f64>, Vector3<f64>),
) -> (DMatrix<f64>, nalgebra::DVector<f64>) {
    let np = layout.len();
    let n = range.len();
    let mut w = DMatrix::zeros(6 * n, np);
    let mut tau = nalgebra::DVector::zeros(6 * n);
    let mut rws = RegressorWorkspace::new(model);
    let mut rows = vec![0.0; 6 * np];
    let mut b = RowBuffers::new(layout);
    for (t, k) in range.enumerate() {
        b.rows(
            model,
            layout,
            &mut rws,
            (&s.q[k], &s.v[k], &s.a[k]),
            plate,
            &mut rows,
        );
        for axis in 0..6 {
            for c in 0..np {
                w[(axis * n + t, c)] = rows[axis * np + c];
            }
            tau[axis * n + t] = s.wrench[k][axis];
        }
    }
    (w, tau)
}

/// Per axis, the RMSE of `pred - meas` (rows axis-major, `n` per axis); then the mean
/// of the force axes and of the moment axes.
pub fn axis_rmse(
    pred: &nalgebra::DVector<f64>,
    meas: &nalgebra::DVector<f64>,
    n: usize,
) -> ([f64; 6], f64, f64) {
    let per: [f64; 6] = std::array::from_fn(|axis| {
        let e = pred.rows(axis * n, n) - meas.rows(axis * n, n);
        (e.norm_squared() / n as f64).sqrt()
    });
    (
        per,
        (per[0] + per[1] + per[2]) / 3.0,
        (per[3] + per[4] + per[5]) / 3.0,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `free_flyer_difference` inverts the SE(3) exponential: a known twist applied to
    /// a pose and recovered (the exponential written out here: `R exp3(w)`, `p + R V(w) v`).
    #[test]
    fn difference_recovers_a_twist() {
        let w: Vector3<f64> = Vector3::new(0.3, -0.2, 0.5);
        let v = Vector3::new(0.1, 0.4, -0.3);
        let t = w.norm();
        let k = w.cross_matrix();
        let vm = Matrix3::identity()
            + (1.0 - t.cos()) / (t * t) * k
            + (t - t.sin()) / (t * t * t) * k * k;
        let r0 = crate::calibration::lie::exp3([0.2, 0.1, -0.4]);
        let r0 = Matrix3::from_fn(|i, j| r0[i][j]);
        let p0 = Vector3::new(1.0, 2.0, 0.5);
        let e = crate::calibration::lie::exp3([w[0], w[1], w[2]]);
        let r1 = r0 * Matrix3::from_fn(|i, j| e[i][j]);
        let p1 = p0 + r0 * vm * v;
        let quat = |r: &Matrix3<f64>| {
            let q = nalgebra::UnitQuaternion::from_matrix(r);
            [q.i, q.j, q.k, q.w]
        };
        let (a, b) = (quat(&r0), quat(&r1));
        let q0 = [p0[0], p0[1], p0[2], a[0], a[1], a[2], a[3]];
        let q1 = [p1[0], p1[1], p1[2], b[0], b[1], b[2], b[3]];
        let d = free_flyer_difference(&q0, &q1);
        for i in 0..3 {
            assert!((d[i] - v[i]).abs() < 1e-12, "{d:?}");
            assert!((d[3 + i] - w[i]).abs() < 1e-12, "{d:?}");
        }
    }
}

/// What `figaroh identify` did on a force-plate project.
#[derive(Debug)]
pub struct WrenchOutcome {
    /// `summary.json`'s content.
    pub summary: serde_json::Value,
    /// Files written.
    pub files: Vec<std::path::PathBuf>,
    /// The report for standard output.
    pub report: String,
    /// The physically consistent segments.
    pub physical: crate::physical::PhysicalSolution,
}

/// Whether the project at `path` identifies from an external wrench
/// (`problem_params.is_external_wrench: True`); `false` when it cannot be read (the
/// joint-torque reader then says why).
pub fn is_external_wrench_project(path: &std::path::Path) -> bool {
    figaroh_codegen::project::Project::read(path)
        .ok()
        .and_then(|p| p.file.identification)
        .and_then(|id| id.problem_params.first().map(|pp| pp.is_external_wrench))
        .unwrap_or(false)
}

/// The files a force-plate identification writes (besides the identified URDF).
const OUTPUTS: [&str; 2] = ["summary.json", "parameters.yaml"];

/// `figaroh identify` on a force-plate project: reads the record (the configuration
/// columns and the plate's wrench columns), processes it ([`process`]), fits the base
/// parameters of the wrench model (OLS, or WLS with per-axis variances) on the training
/// part, the physically consistent segments (the URDF's bodies as the prior, the total
/// mass the plate's), evaluates both and the URDF's bodies on the held-out part, and
/// writes `summary.json`, `parameters.yaml` and the identified URDF into `out` (else
/// `identification_results` next to the project), all or nothing.
pub fn identify_wrench_command(
    project: &std::path::Path,
    out: Option<&std::path::Path>,
    force: bool,
    progress: &dyn crate::progress::Progress,
) -> Result<WrenchOutcome, crate::Error> {
    use crate::physical::PhysicalConfigExt;
    use crate::Error;
    use figaroh_codegen::project::Project;
    use serde_json::json;
    let t0 = std::time::Instant::now();
    let mut timings: Vec<(&str, f64)> = Vec::new();
    let mut last = t0;
    let mut lap = |what: &'static str, timings: &mut Vec<(&str, f64)>| {
        let now = std::time::Instant::now();
        timings.push((what, (now - last).as_secs_f64()));
        last = now;
    };
    let proj = Project::read(project)?;
    let path = proj.path.clone();
    let err = |m: String| Error::in_file(&path, m);
    let robot = proj
        .file
        .robot
        .as_ref()
        .ok_or_else(|| err("no `robot:` section (with `urdf:`)".into()))?;
    let id = proj
        .file
        .identification
        .as_ref()
        .ok_or_else(|| err("no `identification:` section".into()))?;
    let dir_of = |rel: &str| path.parent().unwrap_or(std::path::Path::new(".")).join(rel);
    let pp = id
        .problem_params
        .first()
        .ok_or_else(|| err("identification.problem_params: missing".into()))?;
    if pp.is_joint_torques {
        return Err(err(
            "identification.problem_params.is_joint_torques: True with is_external_wrench: \
             joint torques stacked with the plate's wrench are not supported yet; set it to \
             False"
                .into(),
        ));
    }
    if pp.has_friction || pp.has_actuator_inertia || pp.has_joint_offset {
        return Err(err(
            "identification.problem_params: has_friction, has_actuator_inertia and \
             has_joint_offset must be False with is_external_wrench (the plate sees no joint \
             friction)"
                .into(),
        ));
    }
    let prm = id
        .processing_params
        .first()
        .ok_or_else(|| err("identification.processing_params: missing (ts, cut-off)".into()))?;
    let ew = id.external_wrench.clone().unwrap_or_default();
    let urdf = dir_of(&robot.urdf);
    let model = Model::from_urdf_file(
        &urdf,
        &figaroh_codegen::model::LoadOptions {
            free_flyer: true,
            ..Default::default()
        },
    )?;
    check_model(&model).map_err(|m| Error::in_file(&urdf, m))?;
    // The outputs, refused before anything is computed if one exists (without `force`).
    let dir = out
        .map(|o| o.to_path_buf())
        .or_else(|| id.output.as_ref().map(|o| dir_of(o)))
        .unwrap_or_else(|| dir_of("identification_results"));
    let stem = urdf
        .file_stem()
        .map_or("robot".into(), |s| s.to_string_lossy().into_owned());
    let urdf_name = format!("{stem}_identified.urdf");
    let mut names_out: Vec<String> = OUTPUTS.iter().map(|s| s.to_string()).collect();
    names_out.push(urdf_name.clone());
    if cfg!(feature = "plots") {
        names_out.extend(["wrench.png".to_string(), "wrench.svg".to_string()]);
    }
    crate::output::refuse_existing(&dir, &names_out, force)?;
    let data = id
        .data
        .as_ref()
        .ok_or_else(|| err("identification.data: missing (the record)".into()))?;
    if data.positions.columns.len() != model.nq {
        return Err(err(format!(
            "identification.data.positions.columns: {} names, the model (free flyer + {} \
             joints) has nq = {} (x y z qx qy qz qw, then one per joint)",
            data.positions.columns.len(),
            model.joints.len() - 1,
            model.nq
        )));
    }
    if data.efforts.columns.len() != 6 {
        return Err(err(format!(
            "identification.data.efforts.columns: {} names, expected the plate's 6 (fx fy fz \
             mx my mz)",
            data.efforts.columns.len()
        )));
    }
    progress.step("reading the record", None);
    // One read when both are columns of one file (as the human record).
    let (qcols, wcols) = if data.positions.file == data.efforts.file {
        let names: Vec<String> = data
            .positions
            .columns
            .iter()
            .chain(&data.efforts.columns)
            .cloned()
            .collect();
        let mut all = crate::csv::read_columns(&dir_of(&data.positions.file), &names)?;
        let w = all.split_off(model.nq);
        (all, w)
    } else {
        (
            crate::csv::read_columns(&dir_of(&data.positions.file), &data.positions.columns)?,
            crate::csv::read_columns(&dir_of(&data.efforts.file), &data.efforts.columns)?,
        )
    };
    let n = qcols[0].len();
    if wcols[0].len() != n {
        return Err(err(format!(
            "identification.data: {n} configuration rows but {} wrench rows",
            wcols[0].len()
        )));
    }
    let q: Vec<Vec<f64>> = (0..n)
        .map(|k| qcols.iter().map(|c| c[k]).collect())
        .collect();
    let w: Vec<[f64; 6]> = (0..n)
        .map(|k| std::array::from_fn(|i| wcols[i][k]))
        .collect();
    let order = id
        .processing
        .as_ref()
        .and_then(|p| p.filter_order)
        .unwrap_or(4);
    let cutoff_wrench = match ew.wrench_cutoff {
        None => Some(prm.cut_off_frequency_butterworth),
        Some(0.0) => None,
        Some(c) => Some(c),
    };
    let proc = WrenchProcessing {
        ts: prm.ts,
        order,
        cutoff_q: prm.cut_off_frequency_butterworth,
        cutoff_wrench,
        trim: id.processing.as_ref().and_then(|p| p.trim).unwrap_or(20),
    };
    lap("reading", &mut timings);
    progress.step("processing (filters, Lie-group differences)", None);
    let s = process(&model, &q, &w, &proc).map_err(|m| err(format!("identification: {m}")))?;
    let plate = {
        let r = figaroh_codegen::spatial::rpy_to_matrix(ew.plate_rpy.unwrap_or([0.0; 3]));
        let t = ew.plate_xyz.unwrap_or([0.0; 3]);
        (
            Matrix3::from_fn(|i, j| r[i][j]),
            Vector3::new(t[0], t[1], t[2]),
        )
    };
    let m = s.q.len();
    let fraction = id
        .validation
        .as_ref()
        .and_then(|v| v.fraction)
        .unwrap_or(0.0);
    if !(0.0..0.9).contains(&fraction) {
        return Err(err(format!(
            "identification.validation.fraction: {fraction}, expected a fraction in [0, 0.9)"
        )));
    }
    let cut = ((1.0 - fraction) * m as f64).round() as usize;
    let layout = ParamLayout::figaroh(&model, figaroh_codegen::params::Extras::default());
    let nominal = layout.nominal(&model, |_, _| 0.0);
    lap("processing", &mut timings);
    progress.step("wrench regressor", None);
    let (wt, tt) = stacked(&model, &layout, &s, 0..cut, &plate);
    let (wv, tv) = stacked(&model, &layout, &s, cut..m, &plate);
    lap("regressor", &mut timings);
    // The base parameters from the regressor's triangular factor `R` (`W = Q R`: the
    // same column dependencies, 370 rows instead of 6 per sample).
    let rows_full = crate::solve::JointRows::uniform(6, cut).map_err(|e| err(e.to_string()))?;
    let full = crate::solve::LsProblem::new(&wt, &tt, rows_full).map_err(|e| err(e.to_string()))?;
    let all: Vec<usize> = (0..layout.len()).collect();
    let (r_factor, _, _) = full
        .weighted_factor(&all, &[1.0; 6])
        .map_err(|e| err(e.to_string()))?;
    let base = figaroh_codegen::base_params::BaseParams::from_stacked(&r_factor, 1e-8);
    lap("base parameters", &mut timings);
    let ind = base.independent.clone();
    let sub = |x: &DMatrix<f64>| DMatrix::from_fn(x.nrows(), ind.len(), |r, c| x[(r, ind[c])]);
    let (wtb, wvb) = (sub(&wt), sub(&wv));
    progress.step("base fit", None);
    // On the base columns of the compressed problem above (no second compression).
    let ols = full
        .fit(&ind, &[1.0; 6], crate::solve::Covariance::Estimated)
        .map_err(|e| err(e.to_string()))?;
    let weighted = matches!(
        id.solver,
        Some(figaroh_codegen::project::identification::SolverKind::Wls)
    );
    let wls = match full.wls_weights(&ols, crate::solve::JointVariance::Gautier) {
        Ok(w) => full
            .fit(&ind, &w, crate::solve::Covariance::FromWeights)
            .map_err(|e| err(e.to_string()))?,
        Err(var) if weighted => {
            return Err(err(format!(
                "identification.solver: wls, but the axes' residual variances {var:?} are \
                 not all positive and finite"
            )))
        }
        // OLS: the physical solve then weighs every axis alike.
        Err(_) => ols.clone(),
    };
    let fit = if weighted { &wls } else { &ols };
    if fit.status != crate::solve::Status::Solved {
        return Err(err(format!(
            "the base fit of the wrench model did not solve ({:?}): the record does not \
             determine its {} base parameters",
            fit.status, base.rank
        )));
    }
    let plate_mass = w.iter().map(|x| x[2]).sum::<f64>() / n as f64 / 9.81;
    let total_mass = match &ew.total_mass {
        None => plate_mass,
        Some(crate::physical::TotalMass::Value(v)) if *v > 0.0 => *v,
        Some(crate::physical::TotalMass::Named(k)) if k == "plate" => plate_mass,
        Some(other) => {
            return Err(err(format!(
                "identification.external_wrench.total_mass: {other:?}, expected `plate` or a \
                 mass > 0 [kg]"
            )))
        }
    };
    lap("base fit", &mut timings);
    progress.step("physically consistent segments", None);
    let urdf_text =
        std::fs::read_to_string(&urdf).map_err(|e| Error::io(&urdf, "cannot read", &e))?;
    let pcfg = id.physical.clone().unwrap_or_default();
    let mut opts = pcfg
        .options(&model, Some(&urdf_text))
        .map_err(|m| err(format!("identification.{m}")))?;
    opts.total_mass = Some(total_mass);
    opts.weights = Some(wls.weights.clone());
    // On the full regressor (its compressed factor): the result does not depend on
    // which columns the base parameters keep.
    let ps = crate::physical::solve_physical(&full, &model, &layout, &nominal, &opts)
        .map_err(|e| err(format!("identification.physical: {e}")))?;
    lap("physical", &mut timings);
    let pb = DVector::from_vec(base.base_values(ps.phi.as_slice()));
    let nv = m - cut;
    let num = |x: f64| if x.is_finite() { json!(x) } else { json!(null) };
    let stats = |(per, f, mo): ([f64; 6], f64, f64)| json!({"force_N": num(f), "moment_Nm": num(mo), "per_axis": per.iter().map(|x| num(*x)).collect::<Vec<_>>()});
    let nom = DVector::from_column_slice(&nominal);
    let e_nom_t = axis_rmse(&(&wt * &nom), &tt, cut);
    let e_id_t = axis_rmse(&(&wtb * &pb), &tt, cut);
    let e_ls_t = axis_rmse(&(&wtb * &fit.phi), &tt, cut);
    let (e_nom_v, e_id_v, e_ls_v) = if nv > 0 {
        (
            Some(axis_rmse(&(&wv * &nom), &tv, nv)),
            Some(axis_rmse(&(&wvb * &pb), &tv, nv)),
            Some(axis_rmse(&(&wvb * &fit.phi), &tv, nv)),
        )
    } else {
        (None, None, None)
    };
    let id_mass: f64 = ps.bodies.iter().map(|b| b.params[0]).sum();
    let names = layout.names(&model, figaroh_codegen::params::NameStyle::Figaroh);
    let expr = base.expressions(&names);
    let plausible = ps
        .bodies
        .iter()
        .filter(|b| b.implausible().is_none())
        .count();
    let solved = ps.status == crate::physical::PhysicalStatus::Solved;
    let mut warnings = Vec::new();
    if !solved {
        warnings.push(format!(
            "physical solver: {:?} ({:?}); no identified URDF written",
            ps.status, ps.solver_status
        ));
    }
    for b in &ps.bodies {
        if let Some(why) = b.implausible() {
            warnings.push(format!("segment of joint {}: {why}", b.joint));
        }
    }
    progress.step("writing the results", None);
    let stage = crate::output::Staging::new(&dir)?;
    let tmp = stage.path().to_path_buf();
    let mut files = Vec::new();
    if solved {
        let bodies: Vec<crate::physical::UrdfBody> = ps
            .bodies
            .iter()
            .map(|b| crate::physical::UrdfBody {
                joint: b.body,
                params: b.params,
                friction: None,
            })
            .collect();
        let (text, w2) = crate::physical::urdf_with_bodies(
            &urdf_text,
            &urdf.display().to_string(),
            &model,
            &bodies,
        )?;
        warnings.extend(w2);
        let header = format!(
            "<!-- figaroh identify: segments identified from the force plate of {} (physical \
             solve Solved, total mass {total_mass:.3} kg) -->\n",
            project.display()
        );
        let text = match text.find("<robot") {
            Some(i) => format!("{}{header}{}", &text[..i], &text[i..]),
            None => format!("{header}{text}"),
        };
        let p = tmp.join(&urdf_name);
        crate::output::write_new(&p, text.as_bytes(), true)?;
        files.push(p);
    }
    // The plot: every kept sample (training, then held-out).
    let all_pred = |x: &DVector<f64>, wtr: &DMatrix<f64>, wva: &DMatrix<f64>| -> [Vec<f64>; 6] {
        let (a, b) = (wtr * x, wva * x);
        std::array::from_fn(|axis| {
            let mut v: Vec<f64> = a.rows(axis * cut, cut).iter().copied().collect();
            v.extend(b.rows(axis * nv, nv).iter().copied());
            v
        })
    };
    let measured: [Vec<f64>; 6] =
        std::array::from_fn(|axis| s.wrench.iter().map(|x| x[axis]).collect());
    let times: Vec<f64> = s.index.iter().map(|&k| k as f64 * proc.ts).collect();
    let plots = super::plots::write_wrench_plots(
        &tmp,
        &times,
        &measured,
        &all_pred(&nom, &wt, &wv),
        &all_pred(&pb, &wtb, &wvb),
    )?;
    files.extend(plots.iter().map(|f| tmp.join(f)));
    let base_rows: Vec<serde_json::Value> = (0..base.rank)
        .map(|i| {
            json!({
                "name": names[ind[i]],
                "expression": expr[i],
                "value": num(fit.phi[i]),
                "std": num(fit.std[i]),
                "rel_std_percent": num(fit.rel_std[i]),
                "nominal": num(base.base_values(&nominal)[i]),
                "physical": num(pb[i]),
            })
        })
        .collect();
    let yaml = serde_yaml::to_string(&json!({
        "base_parameters": base_rows,
        "bodies": ps.bodies.iter().map(|b| b.summary_json()).collect::<Vec<_>>(),
    }))
    .map_err(|e| Error::msg(e.to_string()))?;
    let p = tmp.join("parameters.yaml");
    crate::output::write_new(
        &p,
        format!("# figaroh identify: base parameters of the wrench model and the identified segments of {} (SI units).\n{yaml}", model.name).as_bytes(),
        true,
    )?;
    files.push(p);
    let summary = json!({
        "robot": model.name,
        "model": "external wrench (force plate): the free-flyer rows of the joint-torque regressor in the plate's frame, about its origin",
        "status": if solved && plausible == ps.bodies.len() { "solved" } else { "solved with warnings" },
        "solver": if weighted { "wls" } else { "ols" },
        "n_samples": n,
        "n_used": m,
        "n_training": cut,
        "n_held_out": nv,
        "processing": {
            "ts": proc.ts, "filter_order": proc.order, "cutoff_configuration_hz": proc.cutoff_q,
            "cutoff_wrench_hz": proc.cutoff_wrench, "trim": proc.trim,
            "differentiation": "central differences on the Lie group (free flyer: log6), accelerations central differences of the velocities",
        },
        "plate": {"xyz": ew.plate_xyz.unwrap_or([0.0; 3]), "rpy": ew.plate_rpy.unwrap_or([0.0; 3])},
        "n_standard_params": layout.len(),
        "n_base_params": base.rank,
        "wrench_rmse": {
            "nominal_training": stats(e_nom_t),
            "nominal_heldout": e_nom_v.map(stats),
            "identified_training": stats(e_id_t),
            "identified_heldout": e_id_v.map(stats),
            "base_fit_training": stats(e_ls_t),
            "base_fit_heldout": e_ls_v.map(stats),
            "identified": "the physically consistent segments",
        },
        "total_mass_kg": {"identified": num(id_mass), "plate": num(plate_mass), "nominal": num(model.total_mass()), "constraint": num(total_mass)},
        "physical": ps.summary_json(),
        "warnings": warnings,
        "timings_s": timings.iter().map(|(k, v)| json!({"step": k, "seconds": v})).collect::<Vec<_>>(),
        "wall_time_s": t0.elapsed().as_secs_f64(),
        "peak_memory_mb": crate::output::peak_memory_mb(),
    });
    let text =
        serde_json::to_string_pretty(&summary).map_err(|e| Error::msg(e.to_string()))? + "\n";
    let p = tmp.join("summary.json");
    crate::output::write_new(&p, text.as_bytes(), true)?;
    files.push(p);
    let files = stage.commit(&files, force)?;
    let line = |what: &str, e: &([f64; 6], f64, f64)| {
        format!(
            "  {what:<28} force {:7.2} N  moment {:7.2} N m  (per axis {})\n",
            e.1,
            e.2,
            e.0.iter()
                .map(|x| format!("{x:.2}"))
                .collect::<Vec<_>>()
                .join(" ")
        )
    };
    let mut report = format!(
        "identification of '{}' from the force plate ({} base parameters of {}, {} of {} samples for training): {}\n",
        model.name,
        base.rank,
        layout.len(),
        cut,
        m,
        if solved { "solved" } else { "physical solve not solved" }
    );
    report += "wrench RMSE:\n";
    report += &line("table (URDF), training", &e_nom_t);
    report += &line("identified, training", &e_id_t);
    if let (Some(a), Some(b)) = (&e_nom_v, &e_id_v) {
        report += &line("table (URDF), held-out", a);
        report += &line("identified, held-out", b);
    }
    report += &format!(
        "total mass: identified {id_mass:.3} kg, plate {plate_mass:.3} kg, URDF {:.3} kg; {plausible} of {} segments plausible; physical solve {:?}\n",
        model.total_mass(),
        ps.bodies.len(),
        ps.status
    );
    for w in &warnings {
        report += &format!("  warning: {w}\n");
    }
    Ok(WrenchOutcome {
        summary,
        files,
        report,
        physical: ps,
    })
}
