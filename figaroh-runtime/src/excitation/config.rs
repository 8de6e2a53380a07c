//! The project file of `figaroh excite postures`: the calibration project (the file
//! `figaroh calibrate` takes; its `data_file` may be absent) plus an `excitation:`
//! section (syntax in `figaroh_codegen::project::excitation`, checked here).

use crate::calibration::config::CalibrationConfig;
use crate::Error;
use figaroh_codegen::project::excitation::WorkspaceBox;
use figaroh_codegen::project::Project;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Where the candidate postures come from.
#[derive(Clone, Debug, PartialEq)]
pub enum CandidateSource {
    /// A file: FIGAROH's YAML (`calibration_joint_names`,
    /// `calibration_joint_configurations`) or a CSV with a header of joint names.
    File(PathBuf),
    /// `n` seeded random postures, uniform within the joint limits minus `margin`.
    Random {
        /// How many.
        n: usize,
        /// Seed (SplitMix64).
        seed: u64,
        /// Distance kept from each limit [rad or m].
        margin: f64,
    },
}

/// A checked `excitation:` section with the calibration project it designs for.
#[derive(Clone, Debug)]
pub struct ExcitationConfig {
    /// The calibration project (its `position_std`, `orientation_std` replaced by
    /// `excitation.noise_std` when given).
    pub calibration: CalibrationConfig,
    /// The candidates.
    pub source: CandidateSource,
    /// Values of the joints the candidates do not give (default 0, the neutral
    /// configuration).
    pub fixed_joints: BTreeMap<String, f64>,
    /// Box the tool frame's origin must be in (base frame, m).
    pub workspace: Option<WorkspaceBox>,
    /// The plateau rule: k is the smallest k whose `O1_k` reaches this fraction of the
    /// curve's peak.
    pub plateau: f64,
    /// Largest k of the curve (default: min(candidates, 100)).
    pub max_postures: Option<usize>,
    /// Certificate tolerance: the weights are optimal when
    /// `max_i tr(M^-1 X_i) / n - 1 <= tolerance`.
    pub tolerance: f64,
    /// Iteration cap of the weight solver.
    pub max_iterations: usize,
    /// The self-collision filter (`excitation.collision`), if asked for.
    pub collision: Option<crate::collision::CollisionOptions>,
}

impl ExcitationConfig {
    /// Reads and checks `path`.
    pub fn load(path: &Path) -> Result<Self, Error> {
        Self::from_project(&Project::read(path)?)
    }

    /// Checks `project`.
    pub fn from_project(project: &Project) -> Result<Self, Error> {
        let mut calibration = CalibrationConfig::for_design(project, None)?;
        let e = project.file.excitation.clone().unwrap_or_default();
        let at = |keys: &[&str], m: String| {
            let mut k = vec!["excitation"];
            k.extend_from_slice(keys);
            project.error_at(&k, m)
        };
        let source = match (&e.candidates, &e.random, &calibration.sample_configs_file) {
            (Some(_), Some(_), _) => {
                return Err(at(
                    &["random"],
                    "give `candidates` (a file) or `random`, not both".into(),
                ))
            }
            (Some(f), None, _) => CandidateSource::File(project.resolve(f)),
            (None, Some(r), _) => {
                let margin = r.margin.unwrap_or(0.05);
                if !(margin.is_finite() && margin >= 0.0) {
                    return Err(at(
                        &["random", "margin"],
                        format!("expected a number >= 0 [rad or m], got {margin}"),
                    ));
                }
                if r.n == 0 {
                    return Err(at(&["random", "n"], "expected at least 1 posture".into()));
                }
                CandidateSource::Random {
                    n: r.n,
                    seed: r.seed.unwrap_or(1),
                    margin,
                }
            }
            (None, None, Some(f)) => CandidateSource::File(f.clone()),
            (None, None, None) => {
                return Err(project.error_at(
                    &["excitation"],
                    "no candidate postures: give `excitation.candidates` (a file), \
                     `excitation.random: {n, seed, margin}` or `calibration.sample_configs_file`",
                ))
            }
        };
        if let Some([p, o]) = e.noise_std {
            for (v, what) in [(p, "position [m]"), (o, "orientation [rad]")] {
                if !(v.is_finite() && v > 0.0) {
                    return Err(at(
                        &["noise_std"],
                        format!(
                            "expected [position m, orientation rad] > 0, got {v} for the {what}"
                        ),
                    ));
                }
            }
            calibration.position_std = p;
            calibration.orientation_std = o;
        }
        if let Some(w) = &e.workspace {
            if (0..3).any(|i| !(w.lo[i].is_finite() && w.hi[i].is_finite() && w.lo[i] < w.hi[i])) {
                return Err(at(
                    &["workspace"],
                    format!(
                        "expected lo < hi on every axis, got lo {:?} hi {:?}",
                        w.lo, w.hi
                    ),
                ));
            }
        }
        let plateau = e.plateau.unwrap_or(0.999);
        if !(plateau > 0.0 && plateau <= 1.0) {
            return Err(at(
                &["plateau"],
                format!("expected a fraction of the peak O1 in (0, 1], got {plateau}"),
            ));
        }
        let tolerance = e.tolerance.unwrap_or(1e-6);
        if !(tolerance.is_finite() && tolerance > 0.0) {
            return Err(at(
                &["tolerance"],
                format!("expected a positive number, got {tolerance}"),
            ));
        }
        if e.max_postures == Some(0) {
            return Err(at(&["max_postures"], "expected at least 1".into()));
        }
        if let Some(v) = e
            .fixed_joints
            .iter()
            .flatten()
            .find(|(_, v)| !v.is_finite())
        {
            return Err(at(
                &["fixed_joints", v.0],
                format!("expected a finite value, got {}", v.1),
            ));
        }
        let collision = collision_options(project, &e)?;
        Ok(ExcitationConfig {
            collision,
            calibration,
            source,
            fixed_joints: e.fixed_joints.unwrap_or_default(),
            workspace: e.workspace,
            plateau,
            max_postures: e.max_postures,
            tolerance,
            max_iterations: e.max_iterations.unwrap_or(1000),
        })
    }

    /// The project file.
    pub fn path(&self) -> &Path {
        &self.calibration.path
    }
}

/// The collision model's options of `excitation.collision` (`None`: not given), for
/// `figaroh excite postures` and `figaroh excite motion`.
pub(crate) fn collision_options(
    project: &Project,
    e: &figaroh_codegen::project::ExcitationSection,
) -> Result<Option<crate::collision::CollisionOptions>, Error> {
    let at = |keys: &[&str], m: String| {
        let mut k = vec!["excitation"];
        k.extend_from_slice(keys);
        project.error_at(&k, m)
    };
    Ok(match &e.collision {
        None => None,
        Some(c) => {
            let d = crate::collision::CollisionOptions::default();
            let radius = c.radius.unwrap_or(d.default_radius);
            if !(radius.is_finite() && radius > 0.0) {
                return Err(at(
                    &["collision", "radius"],
                    format!("expected a radius > 0 [m], got {radius}"),
                ));
            }
            let margin = c.margin.unwrap_or(d.margin);
            if !margin.is_finite() {
                return Err(at(
                    &["collision", "margin"],
                    format!("expected a distance [m], got {margin}"),
                ));
            }
            Some(crate::collision::CollisionOptions {
                default_radius: radius,
                margin,
                srdf: c
                    .srdf
                    .as_ref()
                    .map(|f| crate::collision::SrdfSource::File(project.resolve(f))),
                excluded_pairs: c
                    .excluded_pairs
                    .iter()
                    .flatten()
                    .map(|[a, b]| (a.clone(), b.clone()))
                    .collect(),
                exclude_colliding_at_neutral: c.exclude_colliding_at_neutral.unwrap_or(false),
                only_pairs: c
                    .pairs
                    .iter()
                    .flatten()
                    .map(|[a, b]| (a.clone(), b.clone()))
                    .collect(),
            })
        }
    })
}
