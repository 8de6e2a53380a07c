//! Candidate postures: read from a file or drawn at random, then filtered.
//!
//! A file is FIGAROH's YAML (`calibration_joint_names: [...]`,
//! `calibration_joint_configurations: [[...], ...]`, one list per posture in the order
//! of the names) or a CSV whose header names the joints (one line per posture). A CSV
//! may be a calibration record itself: its columns `t`, `time` and the measurement
//! columns `x<k> y<k> z<k> phix<k> phiy<k> phiz<k>` are skipped. Every other name must
//! be a moving joint of the URDF, given once, and every value within that joint's
//! limits (a continuous joint has none). Joints of the model that the file does not
//! give take the value of `excitation.fixed_joints`, else 0 (the neutral
//! configuration).
//!
//! Random candidates (`excitation.random: {n, seed, margin}`): each joint of the
//! calibration chain uniform in `[lower + margin, upper - margin]` (a joint without
//! finite limits in `[-pi, pi]` rad or `[-0.5, 0.5]` m), SplitMix64 seeded by `seed`,
//! so that a seed gives the same candidates on every machine.
//!
//! A [`CandidateFilter`] then keeps the candidates whose tool frame lies in the
//! workspace box and that a feasibility predicate accepts (the hook for a
//! self-collision model: any `Fn(&[f64]) -> bool` of the model configuration).

use crate::calibration::data::{set_coordinate, COMPONENTS};
use crate::Error;
use figaroh_codegen::model::{JointKind, Model};
use figaroh_codegen::project::excitation::WorkspaceBox;
use figaroh_codegen::sampling::{sampling_range, Rng};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::Path;

/// The candidate postures.
#[derive(Clone, Debug)]
pub struct Candidates {
    /// The joints the candidates give (indices into `model.joints`), in the source's
    /// order: the columns of the written postures.
    pub joints: Vec<usize>,
    /// Their names.
    pub names: Vec<String>,
    /// Per candidate, the values of `joints` ([rad] or [m]; an angle for a continuous
    /// joint).
    pub values: Vec<Vec<f64>>,
    /// Per candidate, the model configuration (length `model.nq`).
    pub q: Vec<Vec<f64>>,
    /// What they are (`file.yaml`, `500 random postures (seed 1, margin 0.05)`).
    pub source: String,
}

/// A feasibility predicate on the model configuration (length `model.nq`).
pub type Feasibility<'a> = &'a dyn Fn(&[f64]) -> bool;

/// Which candidates are kept: the tool frame's origin inside `workspace` (in the
/// calibration's base frame, m) and `feasible(q)` true. `feasible` is where a
/// self-collision model plugs in; [`CandidateFilter::workspace_only`] accepts every
/// configuration.
pub struct CandidateFilter<'a> {
    /// The box, if any.
    pub workspace: Option<WorkspaceBox>,
    /// The feasibility predicate on the model configuration (length `model.nq`).
    pub feasible: Feasibility<'a>,
}

fn every_configuration(_: &[f64]) -> bool {
    true
}

impl CandidateFilter<'static> {
    /// The workspace box alone: every configuration is feasible.
    pub fn workspace_only(workspace: Option<WorkspaceBox>) -> Self {
        CandidateFilter {
            workspace,
            feasible: &every_configuration,
        }
    }
}

/// FIGAROH's candidate file.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FigarohCandidates {
    calibration_joint_names: Vec<String>,
    calibration_joint_configurations: Vec<Vec<f64>>,
}

fn moving_joint(model: &Model, name: &str) -> Option<usize> {
    model
        .joint_index(name)
        .filter(|&j| !matches!(model.joints[j].kind, JointKind::FreeFlyer))
}

/// The configuration with `fixed` joints set, the others at 0 (neutral).
fn base_configuration(model: &Model, fixed: &BTreeMap<String, f64>) -> Vec<f64> {
    let mut q = model.neutral();
    for (name, &x) in fixed {
        if let Some(j) = moving_joint(model, name) {
            set_coordinate(model, j, x, &mut q);
        }
    }
    q
}

/// Checks joint names against the model: the joint indices, or an error from `err`.
fn resolve_names(
    model: &Model,
    names: &[String],
    urdf: &Path,
    err: &dyn Fn(String) -> Error,
) -> Result<Vec<usize>, Error> {
    let mut joints = Vec::with_capacity(names.len());
    for (c, name) in names.iter().enumerate() {
        let j = moving_joint(model, name).ok_or_else(|| {
            err(format!(
                "`{name}` is not a moving joint of {}",
                urdf.display()
            ))
        })?;
        if names[..c].contains(name) {
            return Err(err(format!("joint `{name}` is given twice")));
        }
        joints.push(j);
    }
    Ok(joints)
}

/// Builds the candidates from rows of values, checking every value against its
/// joint's limits (`err(row, message)` makes the error).
fn from_rows(
    model: &Model,
    joints: Vec<usize>,
    names: Vec<String>,
    values: Vec<Vec<f64>>,
    fixed: &BTreeMap<String, f64>,
    source: String,
    err: &dyn Fn(usize, String) -> Error,
) -> Result<Candidates, Error> {
    let base = base_configuration(model, fixed);
    let mut q = Vec::with_capacity(values.len());
    for (i, row) in values.iter().enumerate() {
        if row.len() != joints.len() {
            return Err(err(
                i,
                format!("{} values for {} joint names", row.len(), joints.len()),
            ));
        }
        let mut qi = base.clone();
        for (c, (&j, &x)) in joints.iter().zip(row).enumerate() {
            let joint = &model.joints[j];
            let (lo, hi) = (joint.limits.lower[0], joint.limits.upper[0]);
            let bounded = !matches!(joint.kind, JointKind::RevoluteUnbounded(_));
            let slack = 1e-9 * (1.0 + x.abs());
            if !x.is_finite() || (bounded && (x < lo - slack || x > hi + slack)) {
                return Err(err(
                    i,
                    format!(
                        "{} = {x} is outside its joint limits [{lo}, {hi}]",
                        names[c]
                    ),
                ));
            }
            set_coordinate(model, j, x, &mut qi);
        }
        q.push(qi);
    }
    Ok(Candidates {
        joints,
        names,
        values,
        q,
        source,
    })
}

/// Reads the candidate file `path` (FIGAROH's YAML, or CSV when its name ends in
/// `.csv`) for `model` (loaded from `urdf`).
pub fn read_candidates(
    path: &Path,
    model: &Model,
    urdf: &Path,
    fixed: &BTreeMap<String, f64>,
) -> Result<Candidates, Error> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, "cannot read", &e))?;
    let source = path.display().to_string();
    let is_csv = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("csv"));
    if is_csv {
        return parse_csv(path, &text, model, urdf, fixed, source);
    }
    let file: FigarohCandidates = serde_yaml::from_str(&text).map_err(|e| Error::yaml(path, &e))?;
    let line_of = |key: &str| figaroh_codegen::project::locate(&text, &[key]);
    let at = |key: &str, m: String| {
        let e = Error::in_file(path, m).with_element(key.to_string());
        match line_of(key) {
            Some(l) => e.with_line(l),
            None => e,
        }
    };
    let joints = resolve_names(model, &file.calibration_joint_names, urdf, &|m| {
        at("calibration_joint_names", m)
    })?;
    from_rows(
        model,
        joints,
        file.calibration_joint_names,
        file.calibration_joint_configurations,
        fixed,
        source,
        &|i, m| {
            at(
                "calibration_joint_configurations",
                format!("posture {i} (0-based): {m}"),
            )
        },
    )
}

/// True for the columns of a calibration record that are not joints.
fn is_record_column(name: &str) -> bool {
    if name == "t" || name == "time" {
        return true;
    }
    COMPONENTS.iter().any(|c| {
        name.strip_prefix(c)
            .is_some_and(|k| !k.is_empty() && k.bytes().all(|b| b.is_ascii_digit()))
    })
}

fn parse_csv(
    path: &Path,
    text: &str,
    model: &Model,
    urdf: &Path,
    fixed: &BTreeMap<String, f64>,
    source: String,
) -> Result<Candidates, Error> {
    let (header_line, header) = text
        .lines()
        .enumerate()
        .find(|(_, l)| !l.trim().is_empty())
        .ok_or_else(|| Error::in_file(path, "empty file: expected a header of joint names"))?;
    let names: Vec<String> = header
        .trim_start_matches('\u{feff}')
        .split(',')
        .map(|s| s.trim().trim_matches('"').to_string())
        .filter(|s| !is_record_column(s))
        .collect();
    let joints = resolve_names(model, &names, urdf, &|m| {
        Error::at_line(path, header_line as u32 + 1, format!("header: {m}"))
    })?;
    let table = crate::csv::parse_table(path, text, &names)?;
    let values: Vec<Vec<f64>> = (0..table.lines.len())
        .map(|r| table.columns.iter().map(|c| c[r]).collect())
        .collect();
    from_rows(model, joints, names, values, fixed, source, &|i, m| {
        Error::at_line(path, table.lines[i], m)
    })
}

/// `n` random postures of the `chain` joints, within their limits minus `margin`
/// (see the module docs); `fixed` joints as given, the others at 0.
pub(crate) fn random_candidates(
    model: &Model,
    chain: &[usize],
    n: usize,
    seed: u64,
    margin: f64,
    fixed: &BTreeMap<String, f64>,
    project: &Path,
) -> Result<Candidates, Error> {
    let mut joints = chain.to_vec();
    joints.sort_unstable();
    let ranges: Vec<(f64, f64)> = joints
        .iter()
        .map(|&j| {
            let (lo, hi) = sampling_range(model, j);
            if lo + margin >= hi - margin {
                Err(Error::in_file(
                    project,
                    format!(
                        "excitation.random.margin: {margin} leaves nothing of the range [{lo}, {hi}] of joint `{}`",
                        model.joints[j].name
                    ),
                ))
            } else {
                Ok((lo + margin, hi - margin))
            }
        })
        .collect::<Result<_, _>>()?;
    let mut rng = Rng::new(seed);
    let values: Vec<Vec<f64>> = (0..n)
        .map(|_| ranges.iter().map(|&(lo, hi)| rng.range(lo, hi)).collect())
        .collect();
    let names = joints
        .iter()
        .map(|&j| model.joints[j].name.clone())
        .collect();
    from_rows(
        model,
        joints,
        names,
        values,
        fixed,
        format!("{n} random postures (seed {seed}, margin {margin})"),
        &|i, m| Error::in_file(project, format!("random posture {i}: {m}")),
    )
}
