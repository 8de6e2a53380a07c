//! FIGAROH 1.0's unified configuration format, turned into our schema.
//!
//! A project file is *unified* when it has a top-level `_metadata`, `tasks` or
//! `extends` key, else it is FIGAROH's legacy layout (or ours). [`convert`] turns a
//! unified document into the document the legacy path reads (`robot`,
//! `identification: {robot_params: [..], problem_params: [..], ..}`, `calibration`),
//! so that [`super::Project::read`] hands every command the same [`super::ProjectFile`].
//!
//! - `extends: PATH` names a parent file, relative to **the file that names it** (a
//!   parent's own `extends` is relative to the parent's folder; FIGAROH 1.0.2 resolves
//!   nested ones from the first file's folder, which finds the wrong file or none).
//!   Parent and child are merged key by key, the child winning; a list (or any value
//!   that is not a map) replaces the parent's whole. A cycle is an error naming the chain.
//! - `tasks.identification`, `tasks.calibration` and `robot.properties` map to our
//!   keys by the table [`ROOT`] (documented row by row in `docs/figaroh.md`).
//!   `null`, `""` and `[]` (FIGAROH's template placeholders) are unset values.
//!   A task with `enabled: false` is not converted; a calibration task without a
//!   `kinematics.tool_frame` neither (FIGAROH refuses it too), each with a warning.
//! - FIGAROH keys without meaning here (`custom`, `variants`, `environment`,
//!   `optimal_configuration`, marker names, ...) are accepted and listed in one warning;
//!   keys that are not FIGAROH's are one error listing every one with its line.
//! - Our own keys may be written beside the unified ones, in our schema: `robot.urdf`,
//!   `robot.mimic`, and top-level `identification:`, `calibration:`, `codegen:`
//!   sections. They are merged over what the unified keys give (ours win; lists
//!   replace), so a FIGAROH file gains its data files without losing its own keys.

use crate::Error;
use serde_yaml::{Mapping, Value};
use std::path::{Path, PathBuf};

/// What a unified key becomes.
#[derive(Clone, Copy)]
enum Rule {
    /// Our key (dot-separated path in our schema).
    To(&'static str),
    /// A sampling frequency in Hz: our key gets its inverse (`ts`).
    Period(&'static str),
    /// A map of unified keys.
    Node(&'static [(&'static str, Rule)]),
    /// The marker list (`measurements.markers`).
    Markers,
    /// `tasks.<task>.enabled`.
    Enabled(Task),
    /// Accepted, with no meaning for us: listed in the warning.
    Ignore,
    /// Only this value (or unset) is accepted; another is refused with the reason.
    Only(&'static str, &'static str),
    /// Only `false` (or unset) is accepted.
    NotTrue(&'static str),
    /// One of our own sections, merged over the converted document.
    Ours,
}

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Task {
    Identification,
    Calibration,
}

use Rule::*;

const PROBLEM: &[(&str, Rule)] = &[
    (
        "include_external_forces",
        To("identification.problem_params.is_external_wrench"),
    ),
    (
        "use_joint_torques",
        To("identification.problem_params.is_joint_torques"),
    ),
    (
        "force_torque_sensors",
        To("identification.problem_params.force_torque"),
    ),
    (
        "external_force_offsets",
        To("identification.problem_params.external_wrench_offsets"),
    ),
    (
        "external_wrench_offsets",
        To("identification.problem_params.external_wrench_offsets"),
    ),
    (
        "model_components",
        Node(&[
            ("friction", To("identification.problem_params.has_friction")),
            (
                "joint_offset",
                To("identification.problem_params.has_joint_offset"),
            ),
            (
                "actuator_inertia",
                To("identification.problem_params.has_actuator_inertia"),
            ),
            (
                "static_regressor",
                To("identification.problem_params.is_static_regressor"),
            ),
            (
                "inertia_regressor",
                To("identification.problem_params.is_inertia_regressor"),
            ),
            (
                "embedded_forces",
                To("identification.problem_params.embedded_forces"),
            ),
        ]),
    ),
];

const IDENTIFICATION: &[(&str, Rule)] = &[
    ("enabled", Enabled(Task::Identification)),
    (
        "type",
        Only("dynamic_identification", "the identification task's type"),
    ),
    ("problem", Node(PROBLEM)),
    (
        "signal_processing",
        Node(&[
            (
                "sampling_frequency",
                Period("identification.processing_params.ts"),
            ),
            (
                "cutoff_frequency",
                To("identification.processing_params.cut_off_frequency_butterworth"),
            ),
            (
                "filter_type",
                Only(
                    "butterworth",
                    "the only low-pass filter (zero-phase Butterworth)",
                ),
            ),
            ("filter_order", To("identification.processing.filter_order")),
        ]),
    ),
    (
        "load_configuration",
        Node(&[
            ("additional_mass", To("identification.tls_params.mass_load")),
            (
                "loaded_body_index",
                To("identification.tls_params.which_body_loaded"),
            ),
            (
                "synchronize_joint_motion",
                To("identification.tls_params.sync_joint_motion"),
            ),
        ]),
    ),
    ("inherits_from", Ignore),
];

const CALIBRATION: &[(&str, Rule)] = &[
    ("enabled", Enabled(Task::Calibration)),
    ("type", Only("kinematic_calibration", "the calibration task's type")),
    (
        "parameters",
        Node(&[
            ("calibration_level", To("calibration.calib_level")),
            ("include_non_geometric", To("calibration.non_geom")),
            ("regularization_coefficient", To("calibration.coeff_regularize")),
            ("outlier_threshold", To("calibration.outlier_eps")),
            ("free_flyer", To("calibration.free_flyer")),
            ("max_iterations", To("calibration.max_iterations")),
            ("tolerance", Ignore),
            ("number_of_samples", To("calibration.nb_sample")),
        ]),
    ),
    (
        "kinematics",
        Node(&[
            ("base_frame", To("calibration.base_frame")),
            ("tool_frame", To("calibration.tool_frame")),
            ("free_flying_base", To("calibration.free_flyer")),
        ]),
    ),
    (
        "measurements",
        Node(&[
            ("markers", Markers),
            (
                "poses",
                Node(&[
                    ("base_pose", To("calibration.base_pose")),
                    ("tool_pose", To("calibration.tip_pose")),
                ]),
            ),
        ]),
    ),
    (
        "data",
        Node(&[
            ("source_file", To("calibration.data_file")),
            ("validation_data_file", To("calibration.validation_data_file")),
            ("sample_configurations_file", To("calibration.sample_configs_file")),
            ("number_of_samples", To("calibration.nb_sample")),
            ("outlier_threshold", To("calibration.outlier_eps")),
        ]),
    ),
    (
        "eye_hand",
        Node(&[
            (
                "enabled",
                NotTrue("eye-hand calibration (FIGAROH's camera_frame / reference_frame, legacy base_to_ref_frame / ref_frame) is not supported"),
            ),
            ("camera_frame", Ignore),
            ("reference_frame", Ignore),
        ]),
    ),
];

const MARKER: &[(&str, Rule)] = &[
    ("reference_joint", To("ref_joint")),
    ("measurable_dof", To("measure")),
    ("name", Ignore),
    ("sensor_type", Ignore),
];

const PROPERTIES: &[(&str, Rule)] = &[
    (
        "joints",
        Node(&[
            (
                "active_joints",
                To("identification.problem_params.active_joints"),
            ),
            (
                "joint_limits",
                Node(&[
                    ("position", To("identification.robot_params.q_lim_def")),
                    ("velocity", To("identification.robot_params.dq_lim_def")),
                    (
                        "acceleration",
                        To("identification.robot_params.ddq_lim_def"),
                    ),
                    ("torque", To("identification.robot_params.tau_lim_def")),
                ]),
            ),
        ]),
    ),
    (
        "mechanics",
        Node(&[
            (
                "reduction_ratios",
                To("identification.robot_params.reduction_ratio"),
            ),
            (
                "ratio_essential",
                To("identification.robot_params.ratio_essential"),
            ),
            (
                "friction_coefficients",
                Node(&[
                    ("viscous", To("identification.robot_params.fv")),
                    ("static", To("identification.robot_params.fs")),
                ]),
            ),
            ("actuator_inertias", To("identification.robot_params.Ia")),
            ("joint_offsets", To("identification.robot_params.offset")),
        ]),
    ),
    (
        "coupling",
        Node(&[
            (
                "has_coupled_wrist",
                To("identification.problem_params.has_coupled_wrist"),
            ),
            ("coupled_joints", Ignore),
            ("Iam6", To("identification.robot_params.Iam6")),
            ("fvm6", To("identification.robot_params.fvm6")),
            ("fsm6", To("identification.robot_params.fsm6")),
        ]),
    ),
    ("mobility", Ignore),
    ("sensors", Ignore),
];

/// The whole unified document (after `extends` is resolved).
const ROOT: &[(&str, Rule)] = &[
    ("_metadata", Ignore),
    ("meta", Ignore),
    (
        "robot",
        Node(&[
            ("name", Ignore),
            ("description", Ignore),
            ("properties", Node(PROPERTIES)),
            // ours
            ("urdf", To("robot.urdf")),
            ("mimic", To("robot.mimic")),
        ]),
    ),
    (
        "tasks",
        Node(&[
            ("identification", Node(IDENTIFICATION)),
            ("calibration", Node(CALIBRATION)),
            ("optimal_configuration", Ignore),
            ("optimal_trajectory", Ignore),
        ]),
    ),
    ("custom", Ignore),
    ("variants", Ignore),
    ("environment", Ignore),
    ("variables", Ignore),
    // ours
    ("identification", Ours),
    ("calibration", Ours),
    ("codegen", Ours),
];

/// Our keys whose FIGAROH value is a list of one map.
const LISTS_OF_ONE: [&str; 4] = [
    "robot_params",
    "problem_params",
    "processing_params",
    "tls_params",
];

/// One file of an `extends` chain.
#[derive(Debug, Clone)]
pub(super) struct Layer {
    /// Where it was read from.
    pub path: PathBuf,
    /// Its text.
    pub text: String,
    /// Its document, as written (without `extends`).
    pub doc: Value,
}

/// Where a key of our schema came from.
#[derive(Debug, Clone)]
pub struct Origin {
    /// Our key path (`identification.processing_params.ts`).
    pub ours: Vec<String>,
    /// The unified key it was read from (`tasks.identification.signal_processing.sampling_frequency`).
    pub unified: String,
    /// The file of the chain that gave the value.
    pub file: PathBuf,
    /// Its line there.
    pub line: Option<u32>,
}

/// A unified document in our schema.
#[derive(Debug, Clone)]
pub(super) struct Converted {
    /// The document in our schema.
    pub doc: Value,
    /// Warnings (ignored keys, tasks not converted).
    pub warnings: Vec<String>,
    /// Where each converted key came from.
    pub origins: Vec<Origin>,
    /// The `extends` chain, the named file first.
    pub layers: Vec<Layer>,
}

/// Whether `doc` is in FIGAROH's unified format (a top-level `_metadata`, `tasks` or
/// `extends` key).
pub(super) fn is_unified(doc: &Value) -> bool {
    ["_metadata", "tasks", "extends"]
        .iter()
        .any(|k| doc.get(*k).is_some())
}

/// Converts the unified document `doc` read from `path` (text `text`): resolves its
/// `extends` chain, then maps its keys to ours.
pub(super) fn convert(path: &Path, text: &str, doc: Value) -> Result<Converted, Error> {
    let mut layers = Vec::new();
    let mut chain = Vec::new();
    let merged = resolve(path, text.to_string(), doc, &mut chain, &mut layers)?;
    let mut cx = Cx {
        layers: &layers,
        out: Mapping::new(),
        ours: Vec::new(),
        origins: Vec::new(),
        ignored: Vec::new(),
        unknown: Vec::new(),
        enabled: Vec::new(),
        id_task: merged
            .get("tasks")
            .and_then(|t| t.get("identification"))
            .is_some(),
    };
    let mut at = Vec::new();
    cx.walk(&merged, ROOT, &mut at)?;
    if !cx.unknown.is_empty() {
        let list: Vec<String> = cx.unknown.iter().map(|k| cx.describe(k)).collect();
        let first = cx.where_is(&cx.unknown[0]);
        let mut e = Error::in_file(
            &first.0,
            format!(
                "{} unknown key(s) in FIGAROH's unified format: {} (docs/figaroh.md lists the keys)",
                list.len(),
                list.join(", ")
            ),
        );
        if let Some(l) = first.1 {
            e = e.with_line(l);
        }
        return Err(e);
    }
    Ok(cx.finish())
}

/// Reads the chain of `doc` (read from `path`): `chain` holds the files being resolved
/// (for cycles), `layers` receives every file, children first.
fn resolve(
    path: &Path,
    text: String,
    doc: Value,
    chain: &mut Vec<PathBuf>,
    layers: &mut Vec<Layer>,
) -> Result<Value, Error> {
    let Value::Mapping(mut map) = doc else {
        return Err(Error::in_file(
            path,
            "expected a map of sections at the top level",
        ));
    };
    let me = std::fs::canonicalize(path).unwrap_or_else(|_| path.to_path_buf());
    let parent = map.remove("extends");
    layers.push(Layer {
        path: path.to_path_buf(),
        text: text.clone(),
        doc: Value::Mapping(map.clone()),
    });
    let Some(parent) = parent else {
        return Ok(Value::Mapping(map));
    };
    let at_extends = |msg: String| {
        let e = Error::in_file(path, msg).with_element("extends");
        match super::locate(&text, &["extends"]) {
            Some(l) => e.with_line(l),
            None => e,
        }
    };
    let Value::String(rel) = parent else {
        return Err(at_extends("expected a file name (string)".into()));
    };
    // Relative to the file that names it.
    let ppath = path.parent().unwrap_or(Path::new("")).join(&rel);
    let canonical = std::fs::canonicalize(&ppath).unwrap_or_else(|_| ppath.clone());
    chain.push(me);
    if let Some(i) = chain.iter().position(|p| *p == canonical) {
        let names: Vec<String> = chain[i..]
            .iter()
            .chain(std::iter::once(&canonical))
            .map(|p| p.display().to_string())
            .collect();
        return Err(at_extends(format!(
            "`extends` cycle: {}",
            names.join(" -> ")
        )));
    }
    let ptext = std::fs::read_to_string(&ppath)
        .map_err(|e| at_extends(format!("cannot read `{rel}` ({}): {e}", ppath.display())))?;
    let pdoc: Value = serde_yaml::from_str(&ptext).map_err(|e| Error::yaml(&ppath, &e))?;
    let base = resolve(&ppath, ptext, pdoc, chain, layers)?;
    chain.pop();
    Ok(merge(base, Value::Mapping(map)))
}

/// `over` merged over `base`: maps key by key (recursively), anything else replaced.
pub(super) fn merge(base: Value, over: Value) -> Value {
    match (base, over) {
        (Value::Mapping(mut b), Value::Mapping(o)) => {
            for (k, v) in o {
                let merged = match b.remove(&k) {
                    Some(old) => merge(old, v),
                    None => v,
                };
                b.insert(k, merged);
            }
            Value::Mapping(b)
        }
        (_, o) => o,
    }
}

/// The conversion's state.
struct Cx<'a> {
    layers: &'a [Layer],
    out: Mapping,
    /// Our own sections (merged last).
    ours: Vec<(String, Value)>,
    origins: Vec<Origin>,
    ignored: Vec<Vec<String>>,
    unknown: Vec<Vec<String>>,
    enabled: Vec<(Task, bool)>,
    /// Whether the document has `tasks.identification`.
    id_task: bool,
}

fn key_name(k: &Value) -> String {
    match k {
        Value::String(s) => s.clone(),
        other => serde_yaml::to_string(other)
            .unwrap_or_default()
            .trim()
            .to_string(),
    }
}

/// `null`, `""`, `[]` and FIGAROH's `None` written as a string in a flag: unset.
fn unset(v: &Value) -> bool {
    match v {
        Value::Null => true,
        Value::String(s) => s.is_empty(),
        Value::Sequence(s) => s.is_empty(),
        _ => false,
    }
}

impl Cx<'_> {
    /// The file and line of the unified key `at`: the first file of the chain (child
    /// first) whose document has it.
    fn where_is(&self, at: &[String]) -> (PathBuf, Option<u32>) {
        let keys: Vec<&str> = at.iter().map(String::as_str).collect();
        for l in self.layers {
            let mut v = Some(&l.doc);
            for k in &keys {
                v = v.and_then(|v| v.get(*k));
            }
            if v.is_some() {
                // A key in a flow map (`{a: 1}`) is at the line of the nearest key above.
                let line = (1..=keys.len())
                    .rev()
                    .find_map(|n| super::locate(&l.text, &keys[..n]));
                return (l.path.clone(), line);
            }
        }
        (self.layers[0].path.clone(), None)
    }

    /// `a.b.c (file:line)`.
    fn describe(&self, at: &[String]) -> String {
        let (file, line) = self.where_is(at);
        let name = at.join(".");
        let same = file == self.layers[0].path;
        match (line, same) {
            (Some(l), true) => format!("`{name}` (line {l})"),
            (Some(l), false) => format!("`{name}` ({}:{l})", file.display()),
            (None, _) => format!("`{name}`"),
        }
    }

    fn error(&self, at: &[String], msg: String) -> Error {
        let (file, line) = self.where_is(at);
        let e = Error::in_file(file, msg).with_element(at.join("."));
        match line {
            Some(l) => e.with_line(l),
            None => e,
        }
    }

    fn walk(
        &mut self,
        v: &Value,
        rules: &[(&str, Rule)],
        at: &mut Vec<String>,
    ) -> Result<(), Error> {
        let Value::Mapping(m) = v else {
            return Err(self.error(at, "expected a map".into()));
        };
        for (k, v) in m {
            let name = key_name(k);
            at.push(name.clone());
            match rules.iter().find(|(n, _)| *n == name) {
                None => self.unknown.push(at.clone()),
                Some((_, rule)) => self.apply(*rule, v, at)?,
            }
            at.pop();
        }
        Ok(())
    }

    fn apply(&mut self, rule: Rule, v: &Value, at: &mut Vec<String>) -> Result<(), Error> {
        match rule {
            Ignore => self.ignored.push(at.clone()),
            Ours => self.ours.push((at[0].clone(), v.clone())),
            Node(rules) if !v.is_null() => self.walk(v, rules, at)?,
            Node(_) => {}
            _ if unset(v) => {}
            To(ours) => self.set(ours, v.clone(), at),
            Period(ours) => match v.as_f64() {
                Some(f) if f > 0.0 && f.is_finite() => self.set(ours, Value::from(1.0 / f), at),
                _ => {
                    return Err(self.error(
                        at,
                        "expected a sampling frequency in Hz (a number > 0)".into(),
                    ))
                }
            },
            Enabled(task) => match v.as_bool() {
                Some(b) => self.enabled.push((task, b)),
                None => return Err(self.error(at, "expected true or false".into())),
            },
            Only(value, what) => {
                if v.as_str() != Some(value) {
                    return Err(self.error(
                        at,
                        format!("expected `{value}` ({what}), found {}", show(v)),
                    ));
                }
                self.ignored.push(at.clone());
            }
            NotTrue(why) => match v.as_bool() {
                Some(false) => self.ignored.push(at.clone()),
                Some(true) => return Err(self.error(at, format!("`true`: {why}"))),
                None => return Err(self.error(at, "expected true or false".into())),
            },
            Markers => self.markers(v, at)?,
        }
        Ok(())
    }

    fn markers(&mut self, v: &Value, at: &mut Vec<String>) -> Result<(), Error> {
        let Value::Sequence(items) = v else {
            return Err(self.error(at, "expected a list of markers".into()));
        };
        let mut out = Vec::new();
        for (i, item) in items.iter().enumerate() {
            at.push(i.to_string());
            let Value::Mapping(m) = item else {
                return Err(self.error(at, "expected a marker (a map)".into()));
            };
            let mut marker = Mapping::new();
            for (k, v) in m {
                let name = key_name(k);
                at.push(name.clone());
                match MARKER.iter().find(|(n, _)| *n == name) {
                    Some((_, To(ours))) if !v.is_null() => {
                        marker.insert(Value::from(*ours), v.clone());
                    }
                    Some((_, To(_))) => {}
                    Some(_) => self.ignored.push(at.clone()),
                    None => self.unknown.push(at.clone()),
                }
                at.pop();
            }
            at.pop();
            out.push(Value::Mapping(marker));
        }
        self.set("calibration.markers", Value::Sequence(out), at);
        Ok(())
    }

    /// Sets our key `ours` (dot-separated) to `v`, read from the unified key `at`.
    fn set(&mut self, ours: &str, v: Value, at: &[String]) {
        let keys: Vec<&str> = ours.split('.').collect();
        let (last, parents) = keys.split_last().expect("a key");
        let mut m = &mut self.out;
        for k in parents {
            let entry = m
                .entry(Value::from(*k))
                .or_insert_with(|| Value::Mapping(Mapping::new()));
            m = match entry {
                Value::Mapping(inner) => inner,
                _ => unreachable!("our paths only nest maps"),
            };
        }
        m.insert(Value::from(*last), v);
        let (file, line) = self.where_is(at);
        self.origins.push(Origin {
            ours: keys.iter().map(|s| s.to_string()).collect(),
            unified: at.join("."),
            file,
            line,
        });
    }

    fn finish(mut self) -> Converted {
        let mut warnings = Vec::new();
        for (task, name) in [
            (Task::Identification, "identification"),
            (Task::Calibration, "calibration"),
        ] {
            let enabled = self
                .enabled
                .iter()
                .rev()
                .find(|(t, _)| *t == task)
                .map(|e| e.1);
            if enabled == Some(false) && self.out.remove(name).is_some() {
                warnings.push(format!("tasks.{name}: `enabled: false`, not converted"));
            }
        }
        // A calibration task without a tool frame (FIGAROH's template, a migrated file
        // without a calibration section) is not one.
        if let Some(Value::Mapping(c)) = self.out.get("calibration") {
            if !c.contains_key("tool_frame") {
                self.out.remove("calibration");
                warnings.push(
                    "tasks.calibration: no `kinematics.tool_frame`, not converted (FIGAROH refuses it too)"
                        .into(),
                );
            }
        }
        // Robot properties without an identification task mean nothing to us.
        if !self.id_task {
            self.out.remove("identification");
        }
        if let Some(Value::Mapping(id)) = self.out.get_mut("identification") {
            for k in LISTS_OF_ONE {
                if let Some(v) = id.remove(k) {
                    id.insert(Value::from(k), Value::Sequence(vec![v]));
                }
            }
        }
        let origins = self.origins.iter().map(|o| {
            let mut o = o.clone();
            if o.ours.len() > 2
                && o.ours[0] == "identification"
                && LISTS_OF_ONE.contains(&o.ours[1].as_str())
            {
                // error_at names FIGAROH's lists without their index.
                o.ours.truncate(3);
            }
            o
        });
        let mut origins: Vec<Origin> = origins.collect();
        let mut doc = Value::Mapping(self.out);
        for (k, v) in std::mem::take(&mut self.ours) {
            let mut m = Mapping::new();
            m.insert(Value::from(k), v);
            let over = Value::Mapping(m);
            // A key of ours replaces the unified one: its errors are at our line.
            origins.retain(|o| !covered(&over, &o.ours));
            doc = merge(doc, over);
        }
        if !self.ignored.is_empty() {
            let names: Vec<String> = self.ignored.iter().map(|k| k.join(".")).collect();
            warnings.insert(
                0,
                format!(
                    "ignored keys (FIGAROH's, no meaning here): {}",
                    names.join(", ")
                ),
            );
        }
        Converted {
            doc,
            warnings,
            origins,
            layers: self.layers.to_vec(),
        }
    }
}

/// Whether merging `over` replaces the key `path`: `over` has it, or has a value that
/// is not a map on its way.
fn covered(over: &Value, path: &[String]) -> bool {
    let mut v = over;
    for k in path {
        match v.get(k.as_str()) {
            Some(inner @ Value::Mapping(_)) => v = inner,
            Some(_) => return true,
            None => return false,
        }
    }
    true
}

fn show(v: &Value) -> String {
    serde_yaml::to_string(v)
        .map(|s| format!("`{}`", s.trim()))
        .unwrap_or_else(|_| "another value".into())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn conv(text: &str) -> Result<Converted, Error> {
        let doc: Value = serde_yaml::from_str(text).unwrap();
        convert(Path::new("/nowhere/p.yaml"), text, doc)
    }

    #[test]
    fn merge_is_deep_for_maps_and_replaces_lists() {
        let a: Value = serde_yaml::from_str("a: {b: 1, c: [1, 2]}\nd: 1\n").unwrap();
        let b: Value = serde_yaml::from_str("a: {c: [3]}\ne: 2\n").unwrap();
        let m = merge(a, b);
        assert_eq!(m["a"]["b"], Value::from(1));
        assert_eq!(m["a"]["c"], serde_yaml::from_str::<Value>("[3]").unwrap());
        assert_eq!(m["d"], Value::from(1));
        assert_eq!(m["e"], Value::from(2));
    }

    #[test]
    fn frequencies_become_periods_and_flags_land_in_problem_params() {
        let c = conv(
            "tasks:\n  identification:\n    enabled: true\n    problem:\n      model_components: {friction: true}\n    signal_processing: {sampling_frequency: 200.0, cutoff_frequency: 5}\n",
        )
        .unwrap();
        let id = &c.doc["identification"];
        assert_eq!(id["processing_params"][0]["ts"].as_f64(), Some(0.005));
        assert_eq!(id["problem_params"][0]["has_friction"], Value::from(true));
        let o = c
            .origins
            .iter()
            .find(|o| o.ours.last().unwrap() == "ts")
            .unwrap();
        assert_eq!(o.line, Some(6));
        assert!(c.warnings.is_empty(), "{:?}", c.warnings);
    }

    #[test]
    fn unknown_keys_are_one_error_and_ignored_keys_one_warning() {
        let e = conv("tasks:\n  identification:\n    problm: {}\n    signal_processing: {cutof: 1}\ncustom: {a: 1}\n")
            .unwrap_err();
        let s = e.to_string();
        assert!(
            s.contains("2 unknown")
                && s.contains("problm` (line 3)")
                && s.contains("cutof` (line 4)"),
            "{s}"
        );
        let c = conv("tasks: {}\ncustom: {a: 1}\nvariants: {}\n").unwrap();
        assert_eq!(c.warnings.len(), 1, "{:?}", c.warnings);
        assert!(
            c.warnings[0].contains("custom, variants"),
            "{:?}",
            c.warnings
        );
    }

    #[test]
    fn refused_values_name_their_key() {
        let e = conv("tasks:\n  calibration:\n    eye_hand: {enabled: true}\n").unwrap_err();
        assert_eq!(e.line(), Some(3), "{e}");
        assert!(e.to_string().contains("eye-hand"), "{e}");
        let e = conv("tasks:\n  identification:\n    signal_processing: {sampling_frequency: 0}\n")
            .unwrap_err();
        assert!(e.to_string().contains("sampling frequency"), "{e}");
    }
}
