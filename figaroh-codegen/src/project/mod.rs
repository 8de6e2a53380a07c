//! The project file, read once for every command: one YAML file per robot serves the
//! compiler (`figaroh-codegen --config`, `robot_model!`), `figaroh identify` and
//! `figaroh calibrate`, `figaroh excite`. This module owns its syntax (the sections, FIGAROH's keys with
//! FIGAROH's defaults, and ours), as [`crate::model::urdf`] owns the URDF's: [`Project::read`]
//! parses the whole file (an unknown key anywhere, or a value of the wrong type, is an
//! error naming the file, the line and the key); each command then checks and resolves
//! its section (`figaroh_runtime::identification::config`,
//! `figaroh_runtime::calibration::config`, the compiler's `Config`).
//!
//! ```yaml
//! robot: { urdf: robot.urdf }    # ours: the URDF, relative to this file
//! identification: { ... }        # FIGAROH's section plus our keys (identification.rs)
//! calibration: { ... }           # FIGAROH's section plus our keys (calibration.rs)
//! codegen: { frames: [...] }     # the compiler's keys (codegen.rs)
//! excitation: { ... }            # ours: figaroh excite postures (excitation.rs)
//! ```

pub mod calibration;
pub mod codegen;
pub mod excitation;
pub mod identification;
pub mod physical;

use crate::Error;
use serde::Deserialize;
use std::path::{Path, PathBuf};

pub use calibration::CalibrationSection;
pub use codegen::CodegenSection;
pub use excitation::ExcitationSection;
pub use identification::{IdentificationSection, ProblemParams};
pub use physical::PhysicalConfig;

/// The whole file, as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProjectFile {
    /// `robot:` (ours).
    pub robot: Option<RobotSection>,
    /// `identification:`.
    pub identification: Option<IdentificationSection>,
    /// `calibration:`.
    pub calibration: Option<CalibrationSection>,
    /// `codegen:`.
    pub codegen: Option<CodegenSection>,
    /// `excitation:` (ours: `figaroh excite postures`).
    pub excitation: Option<ExcitationSection>,
}

/// `robot:`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotSection {
    /// The URDF, relative to the project file.
    pub urdf: String,
    /// `<mimic>` joints: `reject` (default: an error, the model would silently be
    /// wrong) or `independent` (each its own coordinate, as Pinocchio and FIGAROH).
    #[serde(default)]
    pub mimic: Option<String>,
}

/// A project file, read and parsed.
#[derive(Debug)]
pub struct Project {
    /// Where it was read from (paths in it are relative to its folder).
    pub path: PathBuf,
    /// Its text (for the line of a key, [`Project::locate`]).
    pub text: String,
    /// Its sections.
    pub file: ProjectFile,
}

impl Project {
    /// Reads and parses `path`.
    pub fn read(path: &Path) -> Result<Self, Error> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, "cannot read", &e))?;
        Self::parse(path, text)
    }

    /// Parses `text` as if read from `path`.
    pub fn parse(path: &Path, text: String) -> Result<Self, Error> {
        let file: ProjectFile = serde_yaml::from_str(&text).map_err(|e| Error::yaml(path, &e))?;
        Ok(Project {
            path: path.to_path_buf(),
            text,
            file,
        })
    }

    /// The folder of the file.
    pub fn dir(&self) -> &Path {
        self.path.parent().unwrap_or(Path::new(""))
    }

    /// `rel` resolved against the file's folder (an absolute path stays as it is).
    pub fn resolve(&self, rel: &str) -> PathBuf {
        let p = Path::new(rel);
        if p.is_absolute() {
            p.to_path_buf()
        } else {
            self.dir().join(p)
        }
    }

    /// The 1-based line of the nested key `keys` (`["identification", "data",
    /// "rows"]`), found by indentation-free scanning (each key after the previous
    /// one; FIGAROH's `- key:` list items included), if present.
    pub fn locate(&self, keys: &[&str]) -> Option<u32> {
        locate(&self.text, keys)
    }

    /// `robot.mimic`: `independent` (each `<mimic>` joint its own coordinate, as
    /// Pinocchio and FIGAROH) is `true`; `reject` or no key (the default: the model would
    /// silently be wrong) is `false`; anything else is an error at the key. One policy for
    /// every project command (identify, calibrate, excite).
    pub fn mimic_independent(&self) -> Result<bool, Error> {
        match self.file.robot.as_ref().and_then(|r| r.mimic.as_deref()) {
            None | Some("reject") => Ok(false),
            Some("independent") => Ok(true),
            Some(other) => Err(self.error_at(
                &["robot", "mimic"],
                format!("`{other}`, expected `reject` or `independent`"),
            )),
        }
    }

    /// An [`ErrorKind::Invalid`](crate::ErrorKind::Invalid) error about the key
    /// `keys`, at its line when found.
    pub fn error_at(&self, keys: &[&str], message: impl Into<String>) -> Error {
        let e = Error::in_file(&self.path, message).with_element(keys.join("."));
        match self.locate(keys) {
            Some(l) => e.with_line(l),
            None => e,
        }
    }
}

/// See [`Project::locate`].
pub fn locate(text: &str, keys: &[&str]) -> Option<u32> {
    let mut start = 0usize;
    let mut found = None;
    let lines: Vec<&str> = text.lines().collect();
    for key in keys {
        let i = (start..lines.len()).find(|&i| {
            let t = lines[i].trim_start().trim_start_matches("- ").trim_start();
            t.strip_prefix(key)
                .is_some_and(|rest| rest.trim_start().starts_with(':'))
        })?;
        found = Some(i as u32 + 1);
        start = i + 1;
    }
    found
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn locate_finds_nested_keys() {
        let t = "a:\n  b:\n    - c: 1\n      d : 2\n";
        assert_eq!(locate(t, &["a", "b", "d"]), Some(4));
        assert_eq!(locate(t, &["a", "b", "c"]), Some(3));
        assert_eq!(locate(t, &["a", "x"]), None);
    }

    #[test]
    fn one_reader_for_every_section() {
        let text = "robot: {urdf: r.urdf}\nidentification:\n  robot_params: [{}]\n  problem_params: [{has_friction: true}]\n  processing_params: [{cut_off_frequency_butterworth: 10, ts: 0.01}]\ncodegen: {frames: [tool0]}\n";
        let p = Project::parse(Path::new("/x/p.yaml"), text.into()).unwrap();
        let pp = &p.file.identification.as_ref().unwrap().problem_params[0];
        // FIGAROH's defaults, written once.
        assert!(pp.has_friction && pp.is_joint_torques && pp.is_inertia_regressor);
        assert!(pp.is_static_regressor && !pp.has_actuator_inertia);
        assert_eq!(p.resolve("r.urdf"), Path::new("/x/r.urdf"));
        let e = Project::parse(Path::new("p.yaml"), "codegen: {framez: [a]}\n".into()).unwrap_err();
        assert_eq!(e.line(), Some(1), "{e}");
        assert!(e.to_string().contains("framez"), "{e}");
    }
}
