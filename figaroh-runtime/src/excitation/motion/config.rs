//! `figaroh excite motion`'s project: an identification project (its model: columns,
//! active joints, friction, offsets; its record is not needed) plus `excitation.motion`
//! and, shared with `figaroh excite postures`, `excitation.collision` and
//! `excitation.workspace`. Every key and default: `docs/excitation.md`.

use crate::collision::CollisionOptions;
use crate::identification::config::IdentificationConfig;
use crate::Error;
use figaroh_codegen::project::excitation::{JointLimitSpec, MotionSpec};
use figaroh_codegen::project::Project;
use std::collections::BTreeMap;
use std::path::Path;

/// The checked project of a motion design.
#[derive(Clone, Debug)]
pub struct MotionConfig {
    /// The identification the motion is for.
    pub identification: IdentificationConfig,
    /// Sample period [s].
    pub ts: f64,
    /// Number of segments (`None`: step 1 decides).
    pub segments: Option<usize>,
    /// Waypoints per segment, both ends included.
    pub waypoints: usize,
    /// Time between waypoints [s].
    pub spacing: f64,
    /// Limits softened by this fraction.
    pub soften: f64,
    /// Per-joint limit overrides.
    pub limits: BTreeMap<String, JointLimitSpec>,
    /// Torque limits enforced.
    pub torque: bool,
    /// Velocity limits enforced.
    pub velocity: bool,
    /// Step 1 (static postures, the segments through them).
    pub postures: bool,
    /// Most postures of step 1 when it decides the count.
    pub max_postures: usize,
    /// `delta` of the criterion.
    pub delta: f64,
    /// The collision model's options and the smallest distance [m].
    pub collision: Option<(CollisionOptions, f64)>,
    /// The frame bounded by the workspace box, and the box `[lo, hi]` [m].
    pub workspace: Option<(String, [f64; 3], [f64; 3])>,
    /// Starts per posture or segment.
    pub starts: usize,
    /// Seed of the starts.
    pub seed: u64,
    /// Iterations per start.
    pub max_iterations: usize,
    /// The first posture, per joint (`None`: step 1's, else mid-range).
    pub start: Option<BTreeMap<String, f64>>,
    /// The NLP solver.
    pub solver: NlpSolver,
    /// The criterion the design optimises.
    pub criterion: Criterion,
}

/// The criterion of `figaroh excite motion` (`excitation.motion.criterion`), of the
/// information `M = W^T W + delta I` of the stacked base regressor `W`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[non_exhaustive]
pub enum Criterion {
    /// `d_optimal`: maximise `log det M` (the volume of the confidence ellipsoid).
    #[default]
    DOptimal,
    /// `marginal`: minimise `sum_i log (M^-1)_ii`, the sum of the logs of the base
    /// parameters' marginal variances: twice the log of the geometric mean of their
    /// standard deviations, and, less the logs of the parameters' values, of their
    /// relative standard deviations (`sigma%`), whatever the parameters' units. By
    /// Hadamard's inequality it is at least `-log det M`, equal when `M` is diagonal.
    Marginal,
}

impl Criterion {
    /// Its name in projects and summaries.
    pub fn name(self) -> &'static str {
        match self {
            Criterion::DOptimal => "d_optimal",
            Criterion::Marginal => "marginal",
        }
    }
}

/// The NLP solver of `figaroh excite motion` (`excitation.motion.solver`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[non_exhaustive]
pub enum NlpSolver {
    /// The built-in SQP ([`crate::solve::sqp`]).
    #[default]
    Sqp,
    /// IPOPT (feature `ipopt`).
    Ipopt,
}

impl MotionConfig {
    /// Reads and checks `path`.
    pub fn load(path: &Path) -> Result<Self, Error> {
        Self::from_project(&Project::read(path)?)
    }

    /// Checks `project`.
    pub fn from_project(project: &Project) -> Result<Self, Error> {
        let identification = IdentificationConfig::for_design(project)?;
        let e = project.file.excitation.clone().unwrap_or_default();
        let m: MotionSpec = e.motion.clone().unwrap_or_default();
        let at = |keys: &[&str], msg: String| {
            let mut k = vec!["excitation", "motion"];
            k.extend_from_slice(keys);
            project.error_at(&k, msg)
        };
        let positive = |v: Option<f64>, default: f64, key: &str, unit: &str| {
            let x = v.unwrap_or(default);
            if x.is_finite() && x > 0.0 {
                Ok(x)
            } else {
                Err(at(
                    &[key],
                    format!("expected a number > 0 [{unit}], got {x}"),
                ))
            }
        };
        let ts = positive(m.ts, identification.ts, "ts", "s")?;
        let spacing = positive(m.spacing, 1.5, "spacing", "s")?;
        let steps = spacing / ts;
        if (steps - steps.round()).abs() > 1e-6 * steps.max(1.0) || steps.round() < 2.0 {
            return Err(at(
                &["spacing"],
                format!(
                    "expected a multiple (at least 2) of ts = {ts} s, got {spacing} s ({steps:.4} samples)"
                ),
            ));
        }
        let waypoints = m.waypoints.unwrap_or(3);
        if waypoints < 2 {
            return Err(at(
                &["waypoints"],
                format!("expected at least 2 (both ends of a segment), got {waypoints}"),
            ));
        }
        if m.segments == Some(0) {
            return Err(at(&["segments"], "expected at least 1".into()));
        }
        let soften = m.soften.unwrap_or(0.1);
        if !(0.0..1.0).contains(&soften) {
            return Err(at(
                &["soften"],
                format!("expected a fraction in [0, 1), got {soften}"),
            ));
        }
        let delta = positive(m.delta, 1e-6, "delta", "information units")?;
        let starts = m.starts.unwrap_or(4);
        if starts == 0 {
            return Err(at(&["starts"], "expected at least 1".into()));
        }
        let max_iterations = m.max_iterations.unwrap_or(100);
        if max_iterations == 0 {
            return Err(at(&["max_iterations"], "expected at least 1".into()));
        }
        let max_postures = m.max_postures.unwrap_or(10);
        if max_postures < 2 {
            return Err(at(
                &["max_postures"],
                format!("expected at least 2 (one segment), got {max_postures}"),
            ));
        }
        for (joint, l) in m.limits.iter().flatten() {
            let bad = |key: &str, msg: String| at(&["limits", joint, key], msg);
            if let Some([lo, hi]) = l.position {
                if !(lo.is_finite() && hi.is_finite() && lo < hi) {
                    return Err(bad(
                        "position",
                        format!("expected [lower, upper] with lower < upper, got [{lo}, {hi}]"),
                    ));
                }
            }
            for (key, v) in [("velocity", l.velocity), ("torque", l.torque)] {
                if let Some(v) = v {
                    if !(v.is_finite() && v > 0.0) {
                        return Err(bad(key, format!("expected a number > 0, got {v}")));
                    }
                }
            }
        }
        let collision = match &e.collision {
            None => None,
            Some(_) => {
                // The options as `figaroh excite postures` reads them.
                let posture = super::super::config::collision_options(project, &e)?;
                let dmin = m
                    .min_distance
                    .unwrap_or(posture.as_ref().map_or(0.0, |o| o.margin));
                if !dmin.is_finite() {
                    return Err(at(
                        &["min_distance"],
                        format!("expected a distance [m], got {dmin}"),
                    ));
                }
                posture.map(|o| (o, dmin))
            }
        };
        if m.min_distance.is_some() && collision.is_none() {
            return Err(at(
                &["min_distance"],
                "needs a collision model: give `excitation.collision`".into(),
            ));
        }
        let workspace =
            match (&e.workspace, &m.frame) {
                (None, _) => None,
                (Some(_), None) => return Err(at(
                    &["frame"],
                    "`excitation.workspace` bounds a frame: name it here (e.g. the tool's link)"
                        .into(),
                )),
                (Some(w), Some(f)) => {
                    if (0..3)
                        .any(|i| !(w.lo[i].is_finite() && w.hi[i].is_finite() && w.lo[i] < w.hi[i]))
                    {
                        return Err(project.error_at(
                            &["excitation", "workspace"],
                            format!(
                                "expected lo < hi on every axis, got lo {:?} hi {:?}",
                                w.lo, w.hi
                            ),
                        ));
                    }
                    Some((f.clone(), w.lo, w.hi))
                }
            };
        if let Some((k, v)) = m.start.iter().flatten().find(|(_, v)| !v.is_finite()) {
            return Err(at(
                &["start", k],
                format!("expected a finite value, got {v}"),
            ));
        }
        let solver = match m.solver.as_deref() {
            None | Some("sqp") => NlpSolver::Sqp,
            Some("ipopt") if cfg!(feature = "ipopt") => NlpSolver::Ipopt,
            Some("ipopt") => {
                return Err(at(
                    &["solver"],
                    "ipopt: this build has no IPOPT (build with `--features ipopt`, which links \
                     the system's libipopt), use sqp"
                        .into(),
                ))
            }
            Some(o) => return Err(at(&["solver"], format!("expected sqp or ipopt, got '{o}'"))),
        };
        let criterion = match m.criterion.as_deref() {
            None | Some("d_optimal") => Criterion::DOptimal,
            Some("marginal") => Criterion::Marginal,
            Some(o) => {
                return Err(at(
                    &["criterion"],
                    format!("expected d_optimal or marginal, got '{o}'"),
                ))
            }
        };
        Ok(MotionConfig {
            solver,
            criterion,
            identification,
            ts,
            segments: m.segments,
            waypoints,
            spacing,
            soften,
            limits: m.limits.unwrap_or_default(),
            torque: m.torque.unwrap_or(true),
            velocity: m.velocity.unwrap_or(true),
            postures: m.postures.unwrap_or(true),
            max_postures,
            delta,
            collision,
            workspace,
            starts,
            seed: m.seed.unwrap_or(1),
            max_iterations,
            start: m.start,
        })
    }

    /// The project file.
    pub fn path(&self) -> &Path {
        &self.identification.path
    }
}
