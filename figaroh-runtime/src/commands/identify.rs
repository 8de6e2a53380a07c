//! `figaroh identify PROJECT.yaml [-o DIR] [--force]`: dynamic identification from a
//! project file, writing `summary.json`, `parameters.yaml`, the identified URDF and
//! plots into the results folder.

use crate::identification::config::SolverKind;
use crate::identification::export;
use crate::identification::{identify, IdentificationConfig, IdentificationResult, Progress};
use crate::output::{write_new, Staging};
use crate::Error;
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// What `figaroh identify` did.
pub struct IdentifyOutcome {
    /// The identification.
    pub result: IdentificationResult,
    /// `summary.json`'s content.
    pub summary: Value,
    /// Files written.
    pub files: Vec<PathBuf>,
    /// The summary table for standard output.
    pub report: String,
}

/// The results folder: `out` if given, else the project's `output`, else
/// `identification_results` next to the project file.
pub(crate) fn results_dir(cfg: &IdentificationConfig, out: Option<&Path>) -> PathBuf {
    match (out, &cfg.output) {
        (Some(o), _) => o.to_path_buf(),
        (None, Some(o)) => o.clone(),
        (None, None) => cfg.resolve("identification_results"),
    }
}

/// Runs the identification of `project` and writes its outputs into the results
/// folder: `out` if given, else the project's `output`, else `identification_results`
/// next to the project file. Nothing is written if any output file exists and `force`
/// is not set (checked before the identification runs).
pub fn identify_command(
    project: &Path,
    out: Option<&Path>,
    force: bool,
    threads: usize,
    progress: &dyn Progress,
) -> Result<IdentifyOutcome, Error> {
    identify_command_with(project, out, force, None, threads, progress)
}

/// Parses a `--solver` value of `figaroh identify`.
pub fn parse_solver(s: &str) -> Result<SolverKind, String> {
    SolverKind::from_name(s)
}

/// [`identify_command`] with the project's solver replaced by `solver` if given
/// (`--solver`).
pub fn identify_command_with(
    project: &Path,
    out: Option<&Path>,
    force: bool,
    solver: Option<SolverKind>,
    threads: usize,
    progress: &dyn Progress,
) -> Result<IdentifyOutcome, Error> {
    identify_command_opts(project, out, force, solver, false, threads, progress)
}

/// [`identify_command_with`], `mimic_independent` (`--mimic-independent`) making the
/// URDF's `<mimic>` joints independent whatever the project's `robot.mimic` says.
#[allow(clippy::too_many_arguments)]
pub fn identify_command_opts(
    project: &Path,
    out: Option<&Path>,
    force: bool,
    solver: Option<SolverKind>,
    mimic_independent: bool,
    threads: usize,
    progress: &dyn Progress,
) -> Result<IdentifyOutcome, Error> {
    let t0 = Instant::now();
    let mut cfg = IdentificationConfig::load_with_solver(project, solver)?;
    cfg.mimic_independent |= mimic_independent;
    let dir = results_dir(&cfg, out);
    let names = export::output_files(&cfg);
    crate::output::refuse_existing(&dir, &names, force)?;
    let result = identify(&cfg, threads, progress)?;
    progress.step("writing the results", None);
    // Everything is written into a staging folder, then moved into place.
    let stage = Staging::new(&dir)?;
    let tmp = stage.path().to_path_buf();
    let outputs = export::render(&result, &tmp)?;
    let mut files = Vec::new();
    for (name, bytes) in &outputs.files {
        let p = tmp.join(name);
        write_new(&p, bytes, true)?;
        files.push(p);
    }
    files.extend(outputs.plots.iter().map(|f| tmp.join(f)));
    let summary = export::summary(&result, t0.elapsed().as_secs_f64(), &outputs);
    let text =
        serde_json::to_string_pretty(&summary).map_err(|e| Error::msg(e.to_string()))? + "\n";
    let p = tmp.join("summary.json");
    write_new(&p, text.as_bytes(), true)?;
    files.push(p);
    let files = stage.commit(&files, force)?;
    let report = export::report_text(&result, &outputs);
    Ok(IdentifyOutcome {
        result,
        summary,
        files,
        report,
    })
}
