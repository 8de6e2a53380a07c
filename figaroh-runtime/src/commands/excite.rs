//! `figaroh excite postures PROJECT.yaml [-o DIR] [--force] [--evaluate DESIGN.yaml]`:
//! optimal exciting postures for the calibration of a project (its `calibration:`
//! section plus `excitation:`), writing `postures.yaml`, `postures.csv`,
//! `summary.json` and the criterion-over-k plot.

use crate::collision::CollisionModel;
use crate::excitation::config::ExcitationConfig;
use crate::excitation::design::Criteria;
use crate::excitation::export::{design_error, read_design};
use crate::excitation::Feasibility;
use crate::excitation::{design_postures, plots, CandidateFilter, PostureDesign};
use crate::output::{refuse_existing, write_new, Staging};
use crate::progress::Progress;
use crate::Error;
use serde_json::Value;
use std::cell::RefCell;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// What `figaroh excite postures` did.
pub struct ExciteOutcome {
    /// The design.
    pub design: PostureDesign,
    /// The `--evaluate` design's criteria.
    pub evaluated: Option<Criteria>,
    /// `summary.json`'s content.
    pub summary: Value,
    /// Files written.
    pub files: Vec<PathBuf>,
}

impl ExciteOutcome {
    /// False when the weights stopped on the iteration cap (a warning: the outputs
    /// are written, `summary.json` says `"status": "not certified"`).
    pub fn certified(&self) -> bool {
        self.design.optimum.certified
    }
}

/// Every file `figaroh excite postures` writes, in order.
pub fn output_files() -> Vec<String> {
    let mut v = vec![
        "postures.yaml".to_string(),
        "postures.csv".to_string(),
        "summary.json".to_string(),
    ];
    for f in plots::plot_stems() {
        v.extend(["png", "svg"].map(|ext| format!("{f}.{ext}")));
    }
    v
}

/// Runs the design of `project` with every candidate feasible (no collision model;
/// see [`excite_command_with`]) and writes its outputs into `out_dir`.
pub fn excite_command(
    project: &Path,
    out_dir: &Path,
    force: bool,
    evaluate: Option<&Path>,
) -> Result<ExciteOutcome, Error> {
    excite_command_with(project, out_dir, force, evaluate, None, &())
}

/// [`excite_command`] with a feasibility predicate on the model configuration
/// (`None`: every candidate is feasible) and progress reports.
pub fn excite_command_with(
    project: &Path,
    out_dir: &Path,
    force: bool,
    evaluate: Option<&Path>,
    feasible: Option<Feasibility<'_>>,
    progress: &dyn Progress,
) -> Result<ExciteOutcome, Error> {
    let t0 = Instant::now();
    let cfg = ExcitationConfig::load(project)?;
    let names = output_files();
    refuse_existing(out_dir, &names, force)?;
    let design_file = evaluate
        .map(|p| read_design(p).map(|d| (p, d)))
        .transpose()?;
    let mut filter = CandidateFilter::workspace_only(cfg.workspace.clone());
    // `excitation.collision`: the robot's own self-collision model rejects candidates
    // (unless the caller gives its own predicate).
    let collision = match (&cfg.collision, &feasible) {
        (Some(opts), None) => {
            let model = crate::calibration::load_model(&cfg.calibration)?;
            let cm = CollisionModel::from_urdf_file(&model, &cfg.calibration.urdf, opts)
                .map_err(|e| e.context("excitation.collision"))?;
            let ws = RefCell::new(cm.workspace());
            Some((cm, ws))
        }
        _ => None,
    };
    let collision_free = |q: &[f64]| match &collision {
        Some((cm, ws)) => !cm.collides_in(&mut ws.borrow_mut(), q),
        None => true,
    };
    if let Some(f) = feasible {
        filter.feasible = f;
    } else if collision.is_some() {
        filter.feasible = &collision_free;
    }
    let design = design_postures(&cfg, &filter, progress)?;
    let evaluated = match &design_file {
        Some((path, (d, text))) => Some(design.evaluate(
            &d.candidate_indices,
            d.weights.as_deref(),
            &|m| design_error(path, text, m),
        )?),
        None => None,
    };
    let summary = design.summary(evaluated.as_ref(), t0.elapsed().as_secs_f64());
    let texts = [design.postures_yaml(), design.postures_csv()];
    let files = write_staged(out_dir, &names, &texts, &summary, force, &|dir| {
        plots::write_plots(&design, dir)
    })?;
    Ok(ExciteOutcome {
        design,
        evaluated,
        summary,
        files,
    })
}

/// What `figaroh excite motion` did.
pub struct MotionOutcome {
    /// The design.
    pub design: crate::excitation::motion::MotionDesign,
    /// The random baseline (`None`: no feasible draw).
    pub random: Option<crate::excitation::motion::RandomMotion>,
    /// `summary.json`'s content.
    pub summary: Value,
    /// Files written.
    pub files: Vec<PathBuf>,
}

/// Every file `figaroh excite motion` writes, in order.
pub fn motion_output_files() -> Vec<String> {
    let mut v = vec![
        "trajectory.csv".to_string(),
        "waypoints.yaml".to_string(),
        "summary.json".to_string(),
    ];
    for f in crate::excitation::motion::plots::plot_stems() {
        v.extend(["png", "svg"].map(|ext| format!("{f}.{ext}")));
    }
    v
}

/// Designs the exciting motion of the identification project `project`
/// (`excitation.motion`) and writes its outputs into `out_dir` (all or nothing). An
/// infeasible design is written too, and says so (`MotionOutcome::design.feasible()`).
pub fn excite_motion_command(
    project: &Path,
    out_dir: &Path,
    force: bool,
    progress: &dyn Progress,
) -> Result<MotionOutcome, Error> {
    use crate::excitation::motion::{config::MotionConfig, design_motion, plots, random_motion};
    let cfg = MotionConfig::load(project)?;
    let names = motion_output_files();
    refuse_existing(out_dir, &names, force)?;
    let design = design_motion(&cfg, progress)?;
    // The baseline: a random motion of the same shape under the same limits.
    let random = random_motion(&cfg, design.segments.len(), cfg.seed, 500)?;
    let mut summary = design.summary();
    summary["random_baseline"] = match &random {
        Some(r) => serde_json::json!({
            "what": "a feasible random spline motion of the same shape under the same limits \
                     (waypoints uniform within reach, drawn until every constraint holds)",
            "seed": cfg.seed,
            "log_det": r.log_det,
            "condition_number": r.condition_number,
        }),
        None => serde_json::json!({"what": "no feasible random motion in 500 draws per segment"}),
    };
    let texts = [design.trajectory_csv(), design.waypoints_yaml()];
    let files = write_staged(out_dir, &names, &texts, &summary, force, &|dir| {
        plots::write_plots(&design, dir)
    })?;
    Ok(MotionOutcome {
        design,
        random,
        summary,
        files,
    })
}

/// Writes `texts` (as `names[0..]`), the plots, and `summary` (as the next name) into a
/// staging folder, then moves them into `out_dir` together: a run that fails leaves no
/// half-written results.
fn write_staged(
    out_dir: &Path,
    names: &[String],
    texts: &[String],
    summary: &Value,
    force: bool,
    plots: &dyn Fn(&Path) -> Result<Vec<PathBuf>, Error>,
) -> Result<Vec<PathBuf>, Error> {
    let stage = Staging::new(out_dir)?;
    let tmp = stage.path().to_path_buf();
    let mut files = Vec::new();
    for (name, text) in names.iter().zip(texts) {
        let p = tmp.join(name);
        write_new(&p, text.as_bytes(), true)?;
        files.push(p);
    }
    files.extend(plots(&tmp)?);
    let p = tmp.join(&names[texts.len()]);
    let text = serde_json::to_string_pretty(summary).map_err(|e| Error::msg(e.to_string()))? + "\n";
    write_new(&p, text.as_bytes(), true)?;
    files.push(p);
    stage.commit(&files, force)
}
