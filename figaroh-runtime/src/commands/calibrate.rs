//! `figaroh calibrate PROJECT.yaml [-o DIR]`: geometric calibration from a project
//! file (FIGAROH's `calibration:` section plus `robot: {urdf}`), writing
//! `summary.json`, `parameters.yaml`, the calibrated URDF and residual plots.

use crate::calibration::config::{CalibrationConfig, SolverKind};
use crate::calibration::results::CalibrationResult;
use crate::calibration::solve::FitStatus;
use crate::calibration::{calibrate, plots, Overrides};
use crate::output::{refuse_existing, write_new, Staging};
use crate::progress::Progress;
use crate::Error;
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// What `figaroh calibrate` did.
pub struct CalibrateOutcome {
    /// The calibration.
    pub result: CalibrationResult,
    /// `summary.json`'s content.
    pub summary: Value,
    /// Files written.
    pub files: Vec<PathBuf>,
}

/// Every file `figaroh calibrate` writes for `cfg`: `parameters.yaml`, the calibrated
/// URDF, `summary.json`, then the plots.
pub fn output_files(cfg: &CalibrationConfig) -> Vec<String> {
    let stem = cfg
        .urdf
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "robot".into());
    let mut v = vec![
        "parameters.yaml".to_string(),
        format!("{stem}_calibrated.urdf"),
        "summary.json".to_string(),
    ];
    for f in plots::plot_stems(cfg) {
        v.extend(["png", "svg"].map(|ext| format!("{f}.{ext}")));
    }
    v
}

/// Runs the calibration of `project` and writes its outputs into `out_dir`
/// (refusing to replace files unless `force`).
pub fn calibrate_command(
    project: &Path,
    urdf: Option<&Path>,
    out_dir: &Path,
    force: bool,
    overrides: &Overrides,
) -> Result<CalibrateOutcome, Error> {
    calibrate_command_with(project, urdf, out_dir, force, overrides, &())
}

/// [`calibrate_command`], reporting progress to `progress`.
pub fn calibrate_command_with(
    project: &Path,
    urdf: Option<&Path>,
    out_dir: &Path,
    force: bool,
    overrides: &Overrides,
    progress: &dyn Progress,
) -> Result<CalibrateOutcome, Error> {
    let t0 = Instant::now();
    let mut cfg = CalibrationConfig::load(project, urdf)?;
    cfg.mimic_independent |= overrides.mimic_independent;
    if let Some(k) = overrides.holdout_every {
        cfg.holdout_every = k;
    }
    if let Some(s) = overrides.solver {
        cfg.solver = s;
    }
    // Nothing is written if any output would replace a file (unless `force`).
    let names = output_files(&cfg);
    refuse_existing(out_dir, &names, force)?;
    let result = calibrate(&cfg, progress)?;
    refuse_failed(&cfg, &result)?;
    let urdf_text = result.calibrated_urdf()?;
    let check = result.check_calibrated_urdf(&urdf_text)?;
    // Everything is written into a staging folder, then moved into place.
    let stage = Staging::new(out_dir)?;
    let tmp = stage.path().to_path_buf();
    let mut files = Vec::new();
    let params_path = tmp.join(&names[0]);
    write_new(&params_path, result.parameters_yaml().as_bytes(), true)?;
    files.push(params_path);
    let urdf_path = tmp.join(&names[1]);
    write_new(&urdf_path, urdf_text.as_bytes(), true)?;
    files.push(urdf_path);
    files.extend(plots::write_plots(&result, &tmp)?);
    let summary = result.summary(t0.elapsed().as_secs_f64(), Some(check));
    let summary_path = tmp.join(&names[2]);
    let text =
        serde_json::to_string_pretty(&summary).map_err(|e| Error::msg(e.to_string()))? + "\n";
    write_new(&summary_path, text.as_bytes(), true)?;
    files.push(summary_path);
    let files = stage.commit(&files, force)?;
    Ok(CalibrateOutcome {
        result,
        summary,
        files,
    })
}

/// A fit that failed, or whose error after the fit is not a number, is an error:
/// nothing is written (a script must not take it for a calibration).
fn refuse_failed(cfg: &CalibrationConfig, r: &CalibrationResult) -> Result<(), Error> {
    let (p, o) = (r.after_train.position_rmse, r.after_train.orientation_rmse);
    // NaN alone means "not measured"; both NaN, or an infinite one, is no result.
    let no_number = p.is_infinite() || o.is_infinite() || (p.is_nan() && o.is_nan());
    if r.fit.status == FitStatus::Failed || no_number {
        return Err(Error::in_file(
            &cfg.path,
            format!(
                "the calibration did not solve ({}: {}; position RMSE after the fit {p} m, \
                 orientation {o} rad); nothing was written",
                r.fit.status, r.fit.message
            ),
        ));
    }
    Ok(())
}

/// Parses a `--solver` value.
pub fn parse_solver(s: &str) -> Result<SolverKind, String> {
    match s {
        "lm" => Ok(SolverKind::Lm),
        "ils" => Ok(SolverKind::Ils),
        _ => Err(format!("`{s}`: expected lm or ils")),
    }
}

/// Whether the project at `path` is a T-pose calibration (a `tpose:` section);
/// `false` when it cannot be read (the calibration reader then says why).
pub fn is_tpose_project(path: &Path) -> bool {
    figaroh_codegen::project::Project::read(path)
        .map(|p| p.file.tpose.is_some())
        .unwrap_or(false)
}

/// What `figaroh calibrate` did on a T-pose project.
pub struct TposeOutcome {
    /// The calibration ([`crate::calibration::tpose::TposeResult::text_report`] is the
    /// terminal's report, `warnings` what it must not hide).
    pub result: crate::calibration::tpose::TposeResult,
    /// `summary.json`'s content.
    pub summary: Value,
    /// Files written.
    pub files: Vec<PathBuf>,
}

/// `figaroh calibrate` on a `tpose:` project: the human's segments scaled to the joint
/// centres of the fit frames' markers, the origins adjusted, the markers located, the
/// calibrated, lengths-only and table's models evaluated on the fit and held-out
/// frames; writes the scaled URDF (re-checked by reloading it), `summary.json` and the
/// plots into `out_dir` (refusing to replace files unless `force`). `overrides` of a
/// joint-offset calibration are refused.
pub fn tpose_command(
    project: &Path,
    urdf: Option<&Path>,
    out_dir: &Path,
    force: bool,
    overrides: &Overrides,
) -> Result<TposeOutcome, Error> {
    use crate::calibration::tpose::{calibrate_tpose, TposeConfig};
    let t0 = Instant::now();
    if overrides.holdout_every.is_some() || overrides.solver.is_some() {
        return Err(Error::in_file(
            project,
            "--holdout-every and --solver are for joint and frame calibrations; a T-pose project \
             names its held-out frames in tpose.heldout",
        ));
    }
    let cfg = TposeConfig::from_project(&figaroh_codegen::project::Project::read(project)?, urdf)?;
    let stem = cfg
        .urdf
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "human".into());
    let mut names = vec![format!("{stem}_scaled.urdf"), "summary.json".to_string()];
    for f in plots::tpose_plot_stems() {
        names.extend(["png", "svg"].map(|ext| format!("{f}.{ext}")));
    }
    refuse_existing(out_dir, &names, force)?;
    let result = calibrate_tpose(&cfg)?;
    let urdf_text = result.scaled_urdf()?;
    let check = result.check_scaled_urdf(&urdf_text)?;
    if check.0 > 1e-9 || check.1.abs() > 1e-6 {
        return Err(Error::msg(format!(
            "internal error: the scaled URDF reloads with markers {:.3e} m from the model's and \
             a total mass {:+.3e} kg from the subject's; nothing was written",
            check.0, check.1
        )));
    }
    let summary = result.summary(t0.elapsed().as_secs_f64(), check);
    let stage = Staging::new(out_dir)?;
    let tmp = stage.path().to_path_buf();
    let urdf_out = tmp.join(&names[0]);
    write_new(&urdf_out, urdf_text.as_bytes(), true)?;
    let summary_out = tmp.join(&names[1]);
    let text =
        serde_json::to_string_pretty(&summary).map_err(|e| Error::msg(e.to_string()))? + "\n";
    write_new(&summary_out, text.as_bytes(), true)?;
    let mut written = vec![urdf_out, summary_out];
    written.extend(plots::write_tpose_plots(&result, &tmp)?);
    let files = stage.commit(&written, force)?;
    Ok(TposeOutcome {
        result,
        summary,
        files,
    })
}
