//! Excitation design I: optimal exciting postures for geometric calibration
//! (`figaroh excite postures`; FIGAROH paper sec. II.D).
//!
//! Pipeline ([`design_postures`]): `config` (the calibration project plus its
//! `excitation:` section) -> `candidates` (from a file or seeded random, filtered
//! by a [`CandidateFilter`]) -> the calibration Jacobian of every candidate at the
//! nominal parameters ([`CalibModel::evaluate`]), restricted to the identifiable
//! parameters ([`identifiable`]) -> `design::d_optimal` (weights with a
//! Kiefer-Wolfowitz certificate) -> `subset` (the curve over k, the plateau rule,
//! the exchange) -> `export` (`postures.yaml`, `postures.csv`, `summary.json`) and
//! `plots`.
//!
//! The nominal parameters are the calibration's starting values: joints at zero,
//! the base frame at `base_pose`, every marker at `tip_pose` (pose measurements), or
//! the plane fitted to the candidates' nominal points (plane contacts). The rows of a
//! candidate are those a measurement at that posture would give (the components the
//! markers' `measure` masks select), each divided by its noise standard deviation:
//! `excitation.noise_std` `[m, rad]`, else the calibration's `position_std` and
//! `orientation_std` (defaults 1e-3 m, 2e-3 rad), the weights `figaroh calibrate`
//! gives the same rows.
//!
//! The stage modules are private: what a caller uses is re-exported here.

pub(crate) mod candidates;
pub(crate) mod config;
pub(crate) mod design;
pub(crate) mod export;
pub mod motion;
#[cfg(feature = "plots")]
pub(crate) mod plots;
/// Plots are not built (the `plots` feature is off): none is listed or written.
#[cfg(not(feature = "plots"))]
pub(crate) mod plots {
    use super::PostureDesign;
    use crate::Error;
    use std::path::{Path, PathBuf};
    /// No plot stems.
    pub(crate) fn plot_stems() -> Vec<&'static str> {
        Vec::new()
    }
    /// Writes nothing.
    pub(crate) fn write_plots(_: &PostureDesign, _: &Path) -> Result<Vec<PathBuf>, Error> {
        Ok(Vec::new())
    }
}
pub(crate) mod subset;

use crate::calibration::config::MeasurementKind;
use crate::calibration::data::Posture;
use crate::calibration::identify::identifiable;
use crate::calibration::lie::xyz_rpy_of;
use crate::calibration::model::{CalibModel, Group};
use crate::calibration::{init, load_model};
use crate::progress::Progress;
use crate::Error;
pub use candidates::{read_candidates, CandidateFilter, Candidates, Feasibility};
pub use config::{CandidateSource, ExcitationConfig};
pub use design::{Criteria, Information, WeightSolution};
use figaroh_codegen::algo::{forward_kinematics, frame_placement, Workspace};
use nalgebra::DMatrix;
use std::time::Instant;
// The criterion of a subset and the exchange that improves one: public so that a
// caller can score or refine its own postures (the tests check the design with them).
pub use subset::{exchange, subset_log_det, CurvePoint, Exchanged, KRule};

/// Weights above this count as the optimum's support (FIGAROH's threshold).
pub const SUPPORT_WEIGHT: f64 = 1e-5;

/// How many candidates the filter kept and why the others were dropped.
#[derive(Clone, Debug)]
pub struct Filtered {
    /// Indices (into the candidates) of the kept ones, in order.
    pub feasible: Vec<usize>,
    /// Dropped: the tool frame outside the workspace box.
    pub outside_workspace: usize,
    /// Dropped by the feasibility predicate.
    pub infeasible: usize,
}

/// The chosen postures.
#[derive(Clone, Debug)]
pub struct Chosen {
    /// How many.
    pub k: usize,
    /// Which rule gave k.
    pub rule: KRule,
    /// The candidates (indices into [`PostureDesign::candidates`]) after the exchange.
    pub indices: Vec<usize>,
    /// Their criteria (equal weights).
    pub criteria: Criteria,
    /// The exchange (on positions into the feasible candidates).
    pub exchange: Exchanged,
}

/// Everything `figaroh excite postures` found.
#[derive(Clone, Debug)]
pub struct PostureDesign {
    /// The checked project.
    pub config: ExcitationConfig,
    /// The calibration model.
    pub cm: CalibModel,
    /// The nominal parameters (every parameter of `cm`).
    pub theta0: Vec<f64>,
    /// The identifiable parameters (indices into `cm.params`).
    pub selected: Vec<usize>,
    /// Every candidate.
    pub candidates: Candidates,
    /// Joints of the chain that neither the candidates nor `fixed_joints` give (at 0).
    pub defaulted_joints: Vec<String>,
    /// The filter's outcome.
    pub filtered: Filtered,
    /// The feasible candidates as postures (measured = the nominal model's poses).
    pub postures: Vec<Posture>,
    /// Their rows.
    pub info: Information,
    /// The D-optimal weights (one per feasible candidate).
    pub optimum: WeightSolution,
    /// FIGAROH's minimum number of postures, `floor(n / rows) + 1`.
    pub k_min: usize,
    /// The curve over k.
    pub curve: Vec<CurvePoint>,
    /// The chosen subset.
    pub chosen: Chosen,
    /// Seconds per stage, in order.
    pub timings: Vec<(&'static str, f64)>,
}

impl PostureDesign {
    /// Number of identifiable parameters.
    pub fn n_params(&self) -> usize {
        self.selected.len()
    }

    /// The identifiable parameters' names.
    pub fn param_names(&self) -> Vec<String> {
        self.selected
            .iter()
            .map(|&i| self.cm.params[i].name.clone())
            .collect()
    }

    /// Candidates with optimal weight above [`SUPPORT_WEIGHT`].
    pub fn support(&self) -> usize {
        self.optimum
            .weights
            .iter()
            .filter(|&&w| w > SUPPORT_WEIGHT)
            .count()
    }

    /// Position among the feasible candidates of candidate `index`.
    pub fn feasible_position(&self, index: usize) -> Option<usize> {
        self.filtered.feasible.binary_search(&index).ok()
    }

    /// The criteria of the design `indices` (candidate indices) with `weights`
    /// (normalised to sum 1; equal when `None`). `err` makes the error of a bad
    /// index or weight (its argument: the message).
    pub fn evaluate(
        &self,
        indices: &[usize],
        weights: Option<&[f64]>,
        err: &dyn Fn(String) -> Error,
    ) -> Result<Criteria, Error> {
        if indices.is_empty() {
            return Err(err("candidate_indices: expected at least one index".into()));
        }
        let n = self.candidates.q.len();
        let mut pos = Vec::with_capacity(indices.len());
        for (c, &i) in indices.iter().enumerate() {
            if i >= n {
                return Err(err(format!(
                    "candidate_indices[{c}] = {i}: there are {n} candidates (0-based)"
                )));
            }
            if indices[..c].contains(&i) {
                return Err(err(format!("candidate_indices[{c}] = {i} is given twice")));
            }
            pos.push(self.feasible_position(i).ok_or_else(|| {
                err(format!(
                    "candidate_indices[{c}] = {i}: that candidate was filtered out (workspace or feasibility)"
                ))
            })?);
        }
        let w: Vec<f64> = match weights {
            None => vec![1.0; pos.len()],
            Some(w) => {
                if w.len() != pos.len() {
                    return Err(err(format!(
                        "weights: {} weights for {} candidate_indices",
                        w.len(),
                        pos.len()
                    )));
                }
                if let Some(x) = w.iter().find(|x| !(x.is_finite() && **x >= 0.0)) {
                    return Err(err(format!("weights: expected numbers >= 0, got {x}")));
                }
                w.to_vec()
            }
        };
        let total: f64 = w.iter().sum();
        if total <= 0.0 {
            return Err(err("weights: they sum to 0".into()));
        }
        Ok(Criteria::of(
            &self
                .info
                .matrix(pos.iter().zip(&w).map(|(&p, &x)| (p, x / total))),
        ))
    }
}

/// The nominal parameters of `cm` (see the module docs).
fn nominal_parameters(
    cm: &mut CalibModel,
    cfg: &ExcitationConfig,
    postures: &[Posture],
) -> Vec<f64> {
    let c = &cfg.calibration;
    let mut theta = vec![0.0; cm.n_params()];
    match cm.measurement {
        MeasurementKind::Plane => {
            init::initial_guess(cm, postures, c.base_pose, c.tip_pose, &mut theta);
        }
        MeasurementKind::Pose => {
            for (t, p) in theta.iter_mut().zip(&cm.params) {
                match p.group {
                    Group::Base => *t = c.base_pose[p.component],
                    Group::Tip(_) => *t = c.tip_pose[p.component],
                    _ => {}
                }
            }
        }
    }
    theta
}

/// Applies `filter` to `candidates` (the tool frame's origin in the base frame).
fn apply_filter(cm: &CalibModel, candidates: &Candidates, filter: &CandidateFilter) -> Filtered {
    let mut ws = Workspace::new(&cm.model);
    let mut out = Filtered {
        feasible: Vec::new(),
        outside_workspace: 0,
        infeasible: 0,
    };
    for (i, q) in candidates.q.iter().enumerate() {
        if let Some(b) = &filter.workspace {
            forward_kinematics(&cm.model, &mut ws, q);
            let o_m_t = frame_placement(&cm.model, &ws, cm.tool_frame);
            let b_m_t = match cm.base_frame {
                Some(f) => frame_placement(&cm.model, &ws, f).inverse() * o_m_t,
                None => o_m_t,
            };
            let p = b_m_t.trans.0;
            if (0..3).any(|a| p[a] < b.lo[a] || p[a] > b.hi[a]) {
                out.outside_workspace += 1;
                continue;
            }
        }
        if !(filter.feasible)(q) {
            out.infeasible += 1;
            continue;
        }
        out.feasible.push(i);
    }
    out
}

/// Runs the design of `cfg` (nothing written: see `export`); the candidates are
/// filtered by `filter`, the regressor stage reports to `progress`.
pub fn design_postures(
    cfg: &ExcitationConfig,
    filter: &CandidateFilter,
    progress: &dyn Progress,
) -> Result<PostureDesign, Error> {
    let mut timings = Vec::new();
    let mut clock = Instant::now();
    let mut lap = |name: &'static str, timings: &mut Vec<(&'static str, f64)>| {
        timings.push((name, clock.elapsed().as_secs_f64()));
        clock = Instant::now();
    };
    let c = &cfg.calibration;
    let model = load_model(c)?;
    let mut cm = CalibModel::new(model, c)?;
    for name in cfg.fixed_joints.keys() {
        if cm.model.joint_index(name).is_none() {
            return Err(Error::in_file(
                cfg.path(),
                format!("`{name}` is not a joint of {}", c.urdf.display()),
            )
            .with_element(format!("excitation.fixed_joints.{name}")));
        }
    }
    let candidates = match &cfg.source {
        CandidateSource::File(f) => {
            candidates::read_candidates(f, &cm.model, &c.urdf, &cfg.fixed_joints)?
        }
        CandidateSource::Random { n, seed, margin } => candidates::random_candidates(
            &cm.model,
            &cm.chain,
            *n,
            *seed,
            *margin,
            &cfg.fixed_joints,
            cfg.path(),
        )?,
    };
    let defaulted_joints: Vec<String> = cm
        .chain
        .iter()
        .filter(|j| !candidates.joints.contains(j))
        .map(|&j| cm.model.joints[j].name.clone())
        .filter(|n| !cfg.fixed_joints.contains_key(n))
        .collect();
    let filtered = apply_filter(&cm, &candidates, filter);
    lap("candidates", &mut timings);

    let nm = cm.masks.len();
    let mut postures: Vec<Posture> = filtered
        .feasible
        .iter()
        .map(|&i| Posture {
            line: i as u32,
            q: candidates.q[i].clone(),
            measured: vec![[f64::NAN; 6]; nm],
        })
        .collect();
    let too_few = |what: String| {
        Error::in_file(
            cfg.path(),
            format!(
                "{} feasible candidate postures of {} ({}; {} outside the workspace, {} infeasible): {what}",
                filtered.feasible.len(),
                candidates.q.len(),
                candidates.source,
                filtered.outside_workspace,
                filtered.infeasible,
            ),
        )
        .with_element("excitation")
    };
    if postures.is_empty() {
        return Err(too_few("none is left".into()));
    }
    let theta0 = nominal_parameters(&mut cm, cfg, &postures);
    // Measurements at the nominal poses: zero residuals, the Jacobian of the model.
    let ev = cm.evaluate(&theta0, &postures, false);
    for (p, poses) in postures.iter_mut().zip(&ev.poses) {
        for (m, pose) in p.measured.iter_mut().zip(poses) {
            *m = xyz_rpy_of(pose);
        }
    }
    let rows = cm.rows_per_posture();
    let np = cm.n_params();
    progress.step(
        &format!("regressor of {} candidates", postures.len()),
        Some(postures.len() as u64),
    );
    let mut jac = DMatrix::zeros(rows * postures.len(), np);
    let mut data = cm.data();
    for (c, chunk) in postures.chunks(32).enumerate() {
        let ev = cm.evaluate_with(&mut data, &theta0, chunk, true);
        let j = ev.jacobian.expect("jacobian requested");
        jac.rows_mut(c * 32 * rows, chunk.len() * rows)
            .copy_from(&j);
        progress.inc(chunk.len() as u64);
    }
    let base = identifiable(&jac, c.identifiable_tolerance);
    let selected = base.independent.clone();
    let n = selected.len();
    let k_min = n / rows + 1;
    if postures.len() < k_min {
        return Err(too_few(
            format!(
                "at least {k_min} are needed (floor({n} identifiable parameters / {rows} rows per posture) + 1)"
            ),
        ));
    }
    let r: Vec<DMatrix<f64>> = (0..postures.len())
        .map(|i| jac.rows(i * rows, rows).select_columns(selected.iter()))
        .collect();
    let info = Information::new(&r);
    lap("regressor", &mut timings);

    progress.step("D-optimal weights", None);
    let optimum = design::d_optimal(&info, cfg.tolerance, cfg.max_iterations).ok_or_else(|| {
        too_few("their information matrix is singular: they do not determine the identifiable parameters".into())
    })?;
    lap("optimum", &mut timings);

    let nc = info.len();
    let k_max = cfg.max_postures.unwrap_or(100).min(nc).max(k_min);
    let order = subset::ranked(&optimum.weights);
    let curve = subset::curve(&info, &order, k_min, k_max, optimum.criteria.log_det);
    let (k, rule) = subset::choose_k(&curve, cfg.plateau, n);
    lap("curve", &mut timings);
    let exchange = subset::exchange(&info, &order[..k], 10 * k.max(10));
    let criteria = subset::subset_criteria(&info, &exchange.subset);
    let indices = exchange
        .subset
        .iter()
        .map(|&p| filtered.feasible[p])
        .collect();
    lap("exchange", &mut timings);
    Ok(PostureDesign {
        config: cfg.clone(),
        cm,
        theta0,
        selected,
        candidates,
        defaulted_joints,
        filtered,
        postures,
        info,
        optimum,
        k_min,
        curve,
        chosen: Chosen {
            k,
            rule,
            indices,
            criteria,
            exchange,
        },
        timings,
    })
}
