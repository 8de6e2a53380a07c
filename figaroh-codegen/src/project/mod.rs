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
//!
//! FIGAROH 1.0's unified format (`_metadata`, `tasks`, `extends` at the top level) is
//! read too: the `unified` module resolves its `extends` chain and turns it into this schema
//! first, so a command cannot tell the two apart; [`Project::document`] is what was
//! understood and [`Project::warnings`] what was ignored (`figaroh config` prints both).

pub mod calibration;
pub mod codegen;
pub mod excitation;
pub mod identification;
pub mod physical;
pub mod tpose;
mod unified;

use crate::Error;
use serde::Deserialize;
use serde_yaml::Value;
use std::path::{Path, PathBuf};

pub use calibration::CalibrationSection;
pub use codegen::CodegenSection;
pub use excitation::ExcitationSection;
pub use identification::{IdentificationSection, ProblemParams};
pub use physical::PhysicalConfig;
pub use tpose::TposeSection;
pub use unified::Origin;

/// The whole file, as written.
#[derive(Debug, Default, Deserialize)]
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
    /// `tpose:` (ours: `figaroh calibrate` of a human from a static T-pose).
    pub tpose: Option<TposeSection>,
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
    /// The document in our schema (the file itself, or a unified file converted).
    pub document: Value,
    /// What reading it left aside (a unified file's ignored keys, tasks not converted).
    pub warnings: Vec<String>,
    /// A unified file's converted keys: where each came from.
    pub origins: Vec<unified::Origin>,
    /// The files read: this one, then its `extends` chain.
    pub files: Vec<PathBuf>,
    /// Whether the file is in FIGAROH's unified format (converted).
    pub unified: bool,
}

impl Project {
    /// Reads and parses `path`.
    pub fn read(path: &Path) -> Result<Self, Error> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, "cannot read", &e))?;
        Self::parse(path, text)
    }

    /// Parses `text` as if read from `path`.
    pub fn parse(path: &Path, text: String) -> Result<Self, Error> {
        let document: Value = serde_yaml::from_str(&text).map_err(|e| Error::yaml(path, &e))?;
        if !unified::is_unified(&document) {
            // Parsed from the text, so that an error names its line.
            let file = read_sections(&text).map_err(|(e, unknown)| {
                // One unknown key (or none): serde's error, which lists the expected keys.
                let first_is_unknown = e.to_string().contains("unknown field");
                if unknown.is_empty() || (unknown.len() == 1 && first_is_unknown) {
                    return Error::yaml(path, &e);
                }
                let named: Vec<String> = unknown
                    .iter()
                    .map(|(keys, line, _)| format!("`{}` (line {line})", keys.join(".")))
                    .collect();
                unknown_keys_error(path, Some(unknown[0].1 as u32), &named, &unknown[0].2)
            })?;
            return Ok(Project {
                path: path.to_path_buf(),
                text,
                file,
                document,
                warnings: Vec::new(),
                origins: Vec::new(),
                files: vec![path.to_path_buf()],
                unified: false,
            });
        }
        let c = unified::convert(path, &text, document)?;
        let mut project = Project {
            path: path.to_path_buf(),
            text,
            file: ProjectFile::default(),
            document: c.doc,
            warnings: c.warnings,
            origins: c.origins,
            files: c.layers.into_iter().map(|l| l.path).collect(),
            unified: true,
        };
        project.file = project.read_converted()?;
        Ok(project)
    }

    /// The sections of a converted document; an error names the unified key (its file
    /// and line) that gave the wrong value, found through the document's text.
    fn read_converted(&self) -> Result<ProjectFile, Error> {
        let text =
            serde_yaml::to_string(&self.document).map_err(|e| Error::yaml(&self.path, &e))?;
        read_sections(&text).map_err(|(e, unknown)| {
            if unknown.is_empty() {
                let keys = e
                    .location()
                    .map(|l| key_path_at(&text, l.line()))
                    .unwrap_or_default();
                let msg = Error::yaml(&self.path, &e).kind().to_string();
                let keys: Vec<&str> = keys.iter().map(String::as_str).collect();
                return self.error_at(&keys, msg);
            }
            // Only our own sections can hold them (the converter writes known keys):
            // their lines are in the file given.
            let lines: Vec<Option<u32>> = unknown
                .iter()
                .map(|(keys, _, _)| {
                    let keys: Vec<&str> = keys.iter().map(String::as_str).collect();
                    self.locate(&keys)
                })
                .collect();
            let named: Vec<String> = unknown
                .iter()
                .zip(&lines)
                .map(|((keys, _, _), line)| match line {
                    Some(l) => format!("`{}` (line {l})", keys.join(".")),
                    None => format!("`{}`", keys.join(".")),
                })
                .collect();
            unknown_keys_error(&self.path, lines[0], &named, &unknown[0].2)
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
    /// In a converted unified file, the key is named as written there (its file of
    /// the `extends` chain, its line) beside ours.
    pub fn error_at(&self, keys: &[&str], message: impl Into<String>) -> Error {
        let ours = keys.join(".");
        let (file, line, element) = match self.origin_of(keys) {
            Some(o) => (
                o.file.as_path(),
                o.line,
                format!("{} (our {ours})", o.unified),
            ),
            None => (self.path.as_path(), self.locate(keys), ours),
        };
        let e = Error::in_file(file, message).with_element(element);
        match line {
            Some(l) => e.with_line(l),
            None => e,
        }
    }

    /// The unified key that gave our key `keys` (or the nearest one: a key under it,
    /// or the section above it).
    fn origin_of(&self, keys: &[&str]) -> Option<&unified::Origin> {
        let is_prefix =
            |a: &[String], b: &[&str]| a.len() <= b.len() && a.iter().zip(b).all(|(x, y)| x == y);
        self.origins
            .iter()
            .filter(|o| is_prefix(&o.ours, keys))
            .max_by_key(|o| o.ours.len())
            .or_else(|| {
                self.origins.iter().find(|o| {
                    keys.len() < o.ours.len() && keys.iter().zip(&o.ours).all(|(x, y)| x == y)
                })
            })
    }
}

/// One error naming every unknown key (`named`: each with its line), then serde's
/// message about the first (`detail`: the keys expected there).
fn unknown_keys_error(path: &Path, line: Option<u32>, named: &[String], detail: &str) -> Error {
    let e = Error::in_file(
        path,
        format!(
            "{} unknown key(s): {}; the first: {detail}",
            named.len(),
            named.join(", ")
        ),
    );
    match line {
        Some(l) => e.with_line(l),
        None => e,
    }
}

/// An unknown key: its path, its 1-based line and serde's message (which lists the
/// expected keys).
type UnknownKey = (Vec<String>, usize, String);

/// The sections of `text`. On an error, every unknown key is found (its line, and the
/// block under it, blanked and the text read again), so that one error can list them
/// all: the first error and the unknown keys (key path, 1-based line).
#[allow(clippy::result_large_err)]
fn read_sections(text: &str) -> Result<ProjectFile, (serde_yaml::Error, Vec<UnknownKey>)> {
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    let mut unknown = Vec::new();
    let mut first = None;
    // Each round removes one key: bounded by the number of lines.
    for _ in 0..=lines.len() {
        let t = lines.join("\n");
        let e = match serde_yaml::from_str::<ProjectFile>(&t) {
            Ok(f) if first.is_none() => return Ok(f),
            Ok(_) => break,
            Err(e) => e,
        };
        let msg = e.to_string();
        let line = e
            .location()
            .map(|l| l.line())
            .filter(|&l| l >= 1 && l <= lines.len());
        let Some(line) = line else {
            first.get_or_insert(e);
            break;
        };
        if !msg.contains("unknown field `") {
            // Another error (kept if it is the first): skip its top-level section, so
            // that the unknown keys of the next ones are found too.
            first.get_or_insert(e);
            match (0..line)
                .rev()
                .find(|&i| !lines[i].is_empty() && !lines[i].starts_with([' ', '#', '-']))
            {
                Some(top) => blank_key(&mut lines, top),
                None => break,
            }
            continue;
        }
        // The field from serde's message; in a flow map (`a: {b: 1}`) the line's key
        // path ends at the map, so the field is appended.
        let mut keys = key_path_at(&t, line);
        if let Some(field) = msg.split('`').nth(1) {
            if keys.last().map(String::as_str) != Some(field) {
                keys.push(field.to_string());
            }
        }
        let detail = match msg.rfind(" at line ") {
            Some(i) => msg[..i].to_string(),
            None => msg.clone(),
        };
        unknown.push((keys, line, detail));
        blank_key(&mut lines, line - 1);
        first.get_or_insert(e);
    }
    Err((first.expect("an error was seen"), unknown))
}

/// Removes the key at `lines[i]` and the block under it (a list item keeps its `-`).
fn blank_key(lines: &mut [String], i: usize) {
    let l = &lines[i];
    let body = l.trim_start();
    let indent = l.len() - body.len();
    let mut column = indent;
    let mut t = body;
    while let Some(rest) = t.strip_prefix("- ") {
        column += 2;
        t = rest;
    }
    lines[i] = if column > indent {
        format!("{}-", " ".repeat(indent))
    } else {
        String::new()
    };
    for l in lines.iter_mut().skip(i + 1) {
        let body = l.trim_start();
        if !body.is_empty() && !body.starts_with('#') && l.len() - body.len() <= column {
            break;
        }
        l.clear();
    }
}

/// The key path of the 1-based `line` of `text`, a YAML document in block style (as
/// serde_yaml writes it): each key is the nearest line above with less indentation.
fn key_path_at(text: &str, line: usize) -> Vec<String> {
    let mut stack: Vec<(usize, String)> = Vec::new();
    for l in text.lines().take(line) {
        let body = l.trim_start();
        let mut indent = l.len() - body.len();
        let mut t = body;
        while let Some(rest) = t.strip_prefix("- ") {
            indent += 2;
            t = rest;
        }
        let Some((key, _)) = t.split_once(':') else {
            continue;
        };
        while stack.last().is_some_and(|(i, _)| *i >= indent) {
            stack.pop();
        }
        stack.push((indent, key.trim().trim_matches('\'').to_string()));
    }
    stack.into_iter().map(|(_, k)| k).collect()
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
        // Every unknown key at once, with its line, a list item's too.
        let text = "robot: {urdf: r.urdf}\ncalibration:\n  calib_levl: x\n  markers:\n    - ref_jont: a\n      measure: [true, true, true, false, false, false]\n  sub:\n    deep: 1\ncodegen:\n  framez: [a]\n";
        let e = Project::parse(Path::new("p.yaml"), text.into()).unwrap_err();
        let s = e.to_string();
        assert!(s.contains("4 unknown key(s)"), "{s}");
        for k in [
            "`calibration.calib_levl` (line 3)",
            "`calibration.markers.ref_jont` (line 5)",
            "`calibration.sub` (line 7)",
            "`codegen.framez` (line 10)",
        ] {
            assert!(s.contains(k), "{k}: {s}");
        }
        assert_eq!(e.line(), Some(3));
    }
}
