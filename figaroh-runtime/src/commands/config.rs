//! `figaroh config PROJECT.yaml [--print]`: what a project file was understood as.
//! FIGAROH's unified files are converted to our schema first
//! (`figaroh_codegen::project`'s `unified` reader); the report names the format, the files of
//! the `extends` chain, the warnings, and what `identify` and `calibrate` say of their
//! section; `--print` adds the document in our schema (YAML, the report as comments).

use crate::calibration::config::CalibrationConfig;
use crate::identification::IdentificationConfig;
use crate::Error;
use figaroh_codegen::project::Project;
use std::fmt::Write;
use std::path::Path;

/// The report of `figaroh config`: an error only when the file cannot be read at all.
pub fn config_report(path: &Path, print: bool) -> Result<String, Error> {
    let project = Project::read(path)?;
    let mut s = String::new();
    let format = if project.unified {
        "FIGAROH's unified format, converted to ours"
    } else {
        "our schema (FIGAROH's legacy layout plus our keys)"
    };
    let _ = writeln!(s, "# {}: {format}", path.display());
    if project.files.len() > 1 {
        let chain: Vec<String> = project
            .files
            .iter()
            .map(|f| f.display().to_string())
            .collect();
        let _ = writeln!(s, "# extends: {}", chain.join(" -> "));
    }
    for w in &project.warnings {
        let _ = writeln!(s, "# warning: {w}");
    }
    let f = &project.file;
    if f.identification.is_some() {
        let check = IdentificationConfig::from_project(&project, None).map(|_| ());
        let _ = writeln!(s, "# identification: {}", verdict(check));
    }
    if f.calibration.is_some() {
        let check = CalibrationConfig::from_project(&project, None).map(|_| ());
        let _ = writeln!(s, "# calibration: {}", verdict(check));
    }
    if f.tpose.is_some() {
        let check =
            crate::calibration::tpose::TposeConfig::from_project(&project, None).map(|_| ());
        let _ = writeln!(s, "# tpose (human calibration): {}", verdict(check));
    }
    if f.identification.is_none() && f.calibration.is_none() && f.tpose.is_none() {
        let _ = writeln!(s, "# no identification or calibration section");
    }
    if print {
        let doc = serde_yaml::to_string(&project.document)
            .map_err(|e| Error::in_file(path, format!("cannot print the document: {e}")))?;
        s.push_str(&doc);
    }
    Ok(s)
}

fn verdict(check: Result<(), Error>) -> String {
    match check {
        Ok(()) => "ready".into(),
        Err(e) => format!("not ready: {}", e.to_string().replace('\n', " ")),
    }
}
