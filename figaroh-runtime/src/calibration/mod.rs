//! Geometric calibration: from postures and marker measurements (or plane contacts)
//! to corrected joint placements, a calibrated URDF and a report.
//!
//! Pipeline ([`calibrate`]): `config` (the project file) -> `data` (postures) ->
//! [`model::CalibModel`] (measured poses as functions of the parameters, analytic
//! Jacobian) -> `init` (closed-form base/tip frames) -> `identify` (the
//! identifiable parameters, greedy QR) -> `solve` (LM or ILS, regularisation,
//! outliers) -> `results` (RMSE before/after, per posture, held-out; sigma%) ->
//! `export` (`parameters.yaml`, calibrated URDF re-checked by reloading it) and
//! `plots`.
//!
//! The stage modules are private: what a caller uses is re-exported here.

pub(crate) mod config;
pub(crate) mod data;
pub(crate) mod export;
pub(crate) mod identify;
pub(crate) mod init;
pub(crate) mod lie;
pub(crate) mod model;
#[cfg(feature = "plots")]
pub(crate) mod plots;
/// Plots are not built (the `plots` feature is off): none is listed or written.
#[cfg(not(feature = "plots"))]
pub(crate) mod plots {
    use super::config::CalibrationConfig;
    use super::results::CalibrationResult;
    use crate::Error;
    use std::path::{Path, PathBuf};
    /// No plot stems.
    pub(crate) fn plot_stems(_: &CalibrationConfig) -> Vec<&'static str> {
        Vec::new()
    }
    /// Writes nothing.
    pub(crate) fn write_plots(_: &CalibrationResult, _: &Path) -> Result<Vec<PathBuf>, Error> {
        Ok(Vec::new())
    }
    /// No plot stems.
    pub(crate) fn tpose_plot_stems() -> Vec<&'static str> {
        Vec::new()
    }
    /// Writes nothing.
    pub(crate) fn write_tpose_plots(
        _: &super::tpose::TposeResult,
        _: &Path,
    ) -> Result<Vec<PathBuf>, Error> {
        Ok(Vec::new())
    }
}
pub(crate) mod results;
pub(crate) mod solve;
pub mod tpose;

pub use config::{CalibLevel, CalibrationConfig, MarkerConfig, MeasurementKind, SolverKind};
pub use data::Posture;
pub use identify::identifiable;
// The rpy and SO(3) conventions the measurement model reads poses in: public so that a
// caller (and the tests' simulated measurements) writes poses the same way.
pub use lie::{exp3, matrix_to_rpy, xyz_rpy_of};
pub use model::{CalibData, CalibModel, Evaluation, Group, Param};
pub use results::{CalibrationResult, ErrorStats, ParamResult};
pub use solve::{fit, FitReport, FitStatus};

use crate::Error;
use data::read_postures;
use figaroh_codegen::Model;

/// Loads the URDF of `cfg`.
pub fn load_model(cfg: &CalibrationConfig) -> Result<Model, Error> {
    crate::commands::load_model(&cfg.urdf, cfg.free_flyer, cfg.mimic_independent)
}

/// Command-line overrides of the project file.
#[derive(Clone, Debug, Default)]
pub struct Overrides {
    /// Replaces `holdout_every`.
    pub holdout_every: Option<usize>,
    /// Replaces `solver`.
    pub solver: Option<config::SolverKind>,
    /// `--mimic-independent`: `<mimic>` joints are independent joints, whatever the
    /// project's `robot.mimic` says.
    pub mimic_independent: bool,
}

/// Runs the whole calibration of `cfg` (nothing written: see `export`).
pub fn calibrate(
    cfg: &CalibrationConfig,
    progress: &dyn crate::progress::Progress,
) -> Result<CalibrationResult, Error> {
    let model = load_model(cfg)?;
    let mut cm = CalibModel::new(model, cfg)?;
    // Plane contacts have no measured columns: one all-NaN measurement per marker.
    let masks: Vec<[bool; 6]> = match cfg.measurement {
        MeasurementKind::Pose => cm.masks.clone(),
        MeasurementKind::Plane => vec![[false; 6]; cm.masks.len()],
    };
    let read = |path: &std::path::Path| read_postures(path, &cm.model, &cm.chain, &masks);
    let all = read(&cfg.data_file)?;
    let (train, mut heldout): (Vec<Posture>, Vec<Posture>) = if cfg.holdout_every > 0 {
        let k = cfg.holdout_every;
        let (h, t): (Vec<_>, Vec<_>) = all
            .iter()
            .cloned()
            .enumerate()
            .partition(|(i, _)| i % k == k - 1);
        (
            t.into_iter().map(|(_, p)| p).collect(),
            h.into_iter().map(|(_, p)| p).collect(),
        )
    } else {
        (all.clone(), Vec::new())
    };
    if let Some(v) = &cfg.validation_data_file {
        heldout.extend(read(v)?);
    }
    let heldout_source = match (cfg.holdout_every, &cfg.validation_data_file) {
        (0, None) => None,
        (k, None) => Some(format!("every {k}th posture of data_file")),
        (0, Some(v)) => Some(format!("{}", v.display())),
        (k, Some(v)) => Some(format!("every {k}th posture and {}", v.display())),
    };

    // Starting values and identifiable parameters.
    let np = cm.n_params();
    let mut theta0 = vec![0.0; np];
    let init_note = init::initial_guess(&mut cm, &train, cfg.base_pose, cfg.tip_pose, &mut theta0);
    let ev0 = cm.evaluate(&theta0, &train, true);
    let w = ev0.jacobian.as_ref().expect("jacobian");
    let base = identify::identifiable(w, cfg.identifiable_tolerance);
    let selected = base.independent.clone();
    let structural = match cfg.measurement {
        MeasurementKind::Pose => {
            structural_rank(&cm, &theta0, train.len(), cfg.identifiable_tolerance)
        }
        MeasurementKind::Plane => 0,
    };
    let rows = train.len() * cm.rows_per_posture();
    if rows <= selected.len() {
        return Err(Error::in_file(
            &cfg.data_file,
            format!(
                "{} calibration postures give {rows} residual rows for {} identifiable \
                 parameters: more postures are needed",
                train.len(),
                selected.len()
            ),
        ));
    }

    // Poses only: contact points on a plane lose a direction by the contact itself.
    let mut warnings = Vec::new();
    if cfg.measurement == MeasurementKind::Pose && selected.len() < structural {
        warnings.push(format!(
            "the {} postures identify only {} of the {structural} parameters that as many \
             differing postures of this robot identify: they do not differ enough (identical \
             or nearly, or joints that never move); the others stay at their nominal values",
            train.len(),
            selected.len()
        ));
    }

    // "Before": nominal joints, frames (base, tips, plane) fitted alone.
    let frames: Vec<usize> = selected
        .iter()
        .copied()
        .filter(|&i| !matches!(cm.params[i].group, Group::Joint(_)))
        .collect();
    let nominal = solve::fit(
        &cm,
        &train,
        &theta0,
        &frames,
        0.0,
        cfg.solver,
        cfg.max_iterations,
        None,
        0,
    );

    progress.step(&format!("fitting {} parameters", selected.len()), None);
    let fit = solve::fit(
        &cm,
        &train,
        &nominal.theta,
        &selected,
        cfg.coeff_regularize,
        cfg.solver,
        cfg.max_iterations,
        cfg.outlier_eps,
        cfg.outlier_rounds,
    );

    let before_train = cm.evaluate(&nominal.theta, &train, false);
    let after_train = cm.evaluate(&fit.theta, &train, false);
    let (before_held, after_held) = if heldout.is_empty() {
        (None, None)
    } else {
        (
            Some(cm.evaluate(&nominal.theta, &heldout, false)),
            Some(cm.evaluate(&fit.theta, &heldout, false)),
        )
    };
    let identity_frames: Vec<f64> = vec![0.0; np];
    let identity_before = match cfg.measurement {
        MeasurementKind::Pose => Some(ErrorStats::of(&cm.evaluate(
            &identity_frames,
            &train,
            false,
        ))),
        MeasurementKind::Plane => None,
    };

    let names: Vec<String> = cm.params.iter().map(|p| p.name.clone()).collect();
    let expressions = base.expressions(&names);
    let params: Vec<ParamResult> = selected
        .iter()
        .enumerate()
        .map(|(k, &i)| {
            let v = fit.theta[i];
            let s = fit.std[i];
            ParamResult {
                name: names[i].clone(),
                value: v,
                std: s,
                std_percent: 100.0 * s / v.abs(),
                expression: expressions[k].clone(),
            }
        })
        .collect();
    let absorbed: Vec<String> = base.dependent.iter().map(|&i| names[i].clone()).collect();
    Ok(CalibrationResult {
        config: cfg.clone(),
        cm,
        train,
        heldout,
        heldout_source,
        init_note,
        selected,
        fit,
        params,
        absorbed,
        warnings,
        before_train: ErrorStats::of(&before_train),
        after_train: ErrorStats::of(&after_train),
        before_heldout: before_held.as_ref().map(ErrorStats::of),
        after_heldout: after_held.as_ref().map(ErrorStats::of),
        identity_before,
    })
}

/// How many parameters `n` postures of the robot identify when they differ: the rank of
/// the calibration Jacobian at `theta` over `n` seeded random configurations (every
/// joint within its limits), at the same tolerance as the record's.
fn structural_rank(cm: &CalibModel, theta: &[f64], n: usize, tolerance: f64) -> usize {
    let mut rng = figaroh_codegen::sampling::Rng::new(0x5eed);
    let postures: Vec<Posture> = (0..n)
        .map(|i| Posture {
            line: i as u32 + 1,
            q: figaroh_codegen::sampling::random_configuration(&cm.model, &mut rng),
            measured: vec![[0.0; 6]; cm.masks.len()],
        })
        .collect();
    let ev = cm.evaluate(theta, &postures, true);
    let w = ev.jacobian.as_ref().expect("jacobian");
    identify::identifiable(w, tolerance).independent.len()
}
