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
