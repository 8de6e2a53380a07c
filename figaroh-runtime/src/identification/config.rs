//! The project file of `figaroh identify`: FIGAROH's `identification:` section as it
//! is (`robot_params`, `problem_params`, `processing_params`, `tls_params`, each a list
//! of one map as FIGAROH writes them), plus keys of ours for what FIGAROH kept in its
//! Python scripts (the data files and their columns and units, the transmission, the
//! processing choices, the solver, the output folder) and a top-level `robot:` section
//! naming the URDF. The schema is documented in `docs/identification.md`.
//!
//! Unknown keys and wrong types are errors naming the file, the line and the key.
//! The file is read by [`figaroh_codegen::project`] (its syntax, FIGAROH's defaults);
//! this module checks the `identification:` section and resolves its paths.
//! FIGAROH writes Python's `None` for "not given": `None`, `null` and `~` are all
//! accepted as absent.

use crate::Error;
pub use figaroh_codegen::project::identification::{
    AngleUnit, DataSpec, Differentiation, EffortKind, EffortsSpec, PositionsSpec, Side, SolverKind,
    VelocitiesSpec,
};
use figaroh_codegen::project::identification::{
    IdentificationSection, TransmissionSpec, ValidationSpec,
};
pub use figaroh_codegen::project::PhysicalConfig;
use figaroh_codegen::project::Project;
use serde_yaml::Value;
use std::path::{Path, PathBuf};

// ------------------------------------------------------------------ the checked project

/// A parsed, checked identification project.
#[derive(Clone, Debug)]
pub struct IdentificationConfig {
    /// The project file.
    pub path: PathBuf,
    /// The URDF (resolved against the project file's folder).
    pub urdf: PathBuf,
    /// `robot.mimic: independent`: `<mimic>` joints are independent joints (as
    /// Pinocchio); default: an error.
    pub mimic_independent: bool,
    /// What reading the project file left aside (a unified file's ignored keys,
    /// [`Project::warnings`]): the run's first warnings.
    pub project_warnings: Vec<String>,
    /// The model's regressor: which columns.
    pub model: ModelFlags,
    /// FIGAROH's `robot_params`, per joint where FIGAROH gives lists.
    pub robot: RobotValues,
    /// Sample period [s] (`processing_params.ts`).
    pub ts: f64,
    /// Butterworth cut-off [Hz] (`processing_params.cut_off_frequency_butterworth`),
    /// applied as a frequency in Hz (FIGAROH's own helper passes `ts·fc/2` to scipy as
    /// a fraction of Nyquist, i.e. `fc/4` Hz; the TX40 project sets the value it means).
    pub cutoff_hz: f64,
    /// Processing choices.
    pub processing: Processing,
    /// The record.
    pub data: DataSpec,
    /// Held-out data.
    pub validation: Validation,
    /// Transmission matrix `K` (motors x joints, row-major), if any was given.
    pub transmission: Option<Vec<Vec<f64>>>,
    /// Drive gains `g` (one per motor; 1 if not given).
    pub drive_gains: Option<Vec<f64>>,
    /// Solver.
    pub solver: SolverKind,
    /// Options of the physically consistent solver (`identification.physical`).
    pub physical: PhysicalConfig,
    /// Known payload for TLS (`tls_params`): mass [kg] and 1-based body.
    pub payload: Option<(f64, usize)>,
    /// The record with the payload (TLS).
    pub payload_data: Option<DataSpec>,
    /// Output folder (relative to the project file), if given.
    pub output: Option<PathBuf>,
}

/// Which parameters the model has (FIGAROH's `problem_params`).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ModelFlags {
    /// `fv`, `fs` per joint.
    pub friction: bool,
    /// `off` per joint.
    pub offset: bool,
    /// `Ia` per joint.
    pub actuator_inertia: bool,
    /// Coupled motors' `Iam`, `fvm`, `fsm` (`has_coupled_wrist`).
    pub coupled_motors: bool,
    /// Gravity only (static postures): `is_static_regressor` without
    /// `is_inertia_regressor`.
    pub static_only: bool,
    /// Joint names matched by the data columns (`active_joints`), if given.
    pub active_joints: Option<Vec<String>>,
}

/// FIGAROH's `robot_params` values.
#[derive(Clone, Debug, Default)]
pub struct RobotValues {
    /// Viscous friction `fv` per joint (a priori values).
    pub fv: Option<Vec<f64>>,
    /// Coulomb friction `fs` per joint.
    pub fs: Option<Vec<f64>>,
    /// Rotor inertia `Ia` per joint.
    pub ia: Option<Vec<f64>>,
    /// Torque offset per joint.
    pub offset: Option<Vec<f64>>,
    /// Coupled motor values `Iam6`, `fvm6`, `fsm6`.
    pub iam6: Option<f64>,
    /// See `iam6`.
    pub fvm6: Option<f64>,
    /// See `iam6`.
    pub fsm6: Option<f64>,
    /// Reduction ratio per joint.
    pub reduction_ratio: Option<Vec<f64>>,
    /// Essential-parameter stopping ratio (`ratio_essential`).
    pub ratio_essential: Option<f64>,
    /// `dq_lim_def`: one value or one per joint.
    pub dq_lim_def: Option<Vec<f64>>,
}

/// Processing choices.
#[derive(Clone, Debug, PartialEq)]
pub struct Processing {
    /// Butterworth order (default 4).
    pub filter_order: usize,
    /// Median pre-filter kernel (odd; 0 = none, default).
    pub median_kernel: usize,
    /// Samples cut at both ends of every signal after filtering (default: the
    /// filter's edge transient, `default_trim`).
    pub trim: usize,
    /// `trim` was given in the project (not derived from the filter).
    pub trim_given: bool,
    /// How velocities (unless recorded) and accelerations are computed from the
    /// filtered positions (default: five-point differences).
    pub differentiation: Differentiation,
    /// Decimation stages (`scipy.signal.decimate` factors, applied in turn to the
    /// torques and to every regressor column); empty = none.
    pub decimation: Vec<usize>,
    /// Per-joint velocity dead band: rows where `|dq_j| <= dead_band[j]` (after
    /// decimation) leave joint `j`'s equations.
    pub dead_band: Option<DeadBand>,
    /// Compute the essential parameters (default: when `ratio_essential` is given).
    pub essential: bool,
    /// Compute the regressor with generated code when code generated for this robot
    /// is at hand ([`crate::compiled`]; default `true`); `false`: the `f64` path.
    pub compiled: bool,
}

/// Where the dead band comes from.
#[derive(Clone, Debug, PartialEq)]
pub enum DeadBand {
    /// FIGAROH's `dq_lim_def` (as FIGAROH's earlier TX40 script used it).
    FromDqLimDef,
    /// One threshold for every joint.
    All(f64),
    /// One threshold per joint.
    PerJoint(Vec<f64>),
}

/// Held-out data.
#[derive(Clone, Debug)]
pub enum Validation {
    /// None.
    None,
    /// The last `fraction` of the record (before decimation).
    Fraction(f64),
    /// A second record.
    Data(Box<DataSpec>),
}

impl IdentificationConfig {
    /// Reads and checks `path`.
    pub fn load(path: &Path) -> Result<Self, Error> {
        Self::load_with_solver(path, None)
    }

    /// Reads and checks `path`, with `identification.solver` replaced by `solver` if
    /// given (`figaroh identify --solver`): what the chosen solver needs (TLS: the
    /// payload and its record) is checked either way.
    pub fn load_with_solver(path: &Path, solver: Option<SolverKind>) -> Result<Self, Error> {
        Self::from_project(&Project::read(path)?, solver)
    }

    /// Checks the `identification:` section of `project` (relative paths in it are
    /// resolved against the project file's folder), with `identification.solver`
    /// replaced by `solver` if given.
    pub fn from_project(project: &Project, solver: Option<SolverKind>) -> Result<Self, Error> {
        Self::read(project, solver, false)
    }

    /// The identification model of `project` for designing its experiment (`figaroh
    /// excite motion`): as [`IdentificationConfig::from_project`], but the record
    /// (`identification.data`) may be absent; then `data` names no file and no column,
    /// and nothing of the design reads it.
    pub fn for_design(project: &Project) -> Result<Self, Error> {
        Self::read(project, None, true)
    }

    fn read(project: &Project, solver: Option<SolverKind>, design: bool) -> Result<Self, Error> {
        let path = project.path.as_path();
        let file = &project.file;
        let robot = file.robot.as_ref().ok_or_else(|| {
            Error::in_file(path, "no `robot:` section (with `urdf:`, the robot's URDF)")
        })?;
        let id = file
            .identification
            .as_ref()
            .ok_or_else(|| Error::in_file(path, "no `identification:` section"))?;
        let s = Section { project, id };
        s.check_lists()?;
        let ts = id.processing_params[0].ts;
        let model = s.read_problem()?;
        let cutoff = s.read_sampling()?;
        let robot_values = s.read_robot_values()?;
        let payload = s.read_payload()?;
        let data = if design && id.data.is_none() {
            DataSpec::none()
        } else {
            s.read_data()?
        };
        let validation = if design {
            Validation::None
        } else {
            s.read_validation()?
        };
        let (transmission, drive_gains) = s.read_transmission(&robot_values.reduction_ratio)?;
        s.check_transmission(transmission.as_deref(), &data)?;
        let processing = s.read_processing(&robot_values, cutoff)?;
        let solver = solver.or(id.solver).unwrap_or_default();
        s.check_solver(solver, payload)?;
        let mimic_independent = project.mimic_independent()?;
        Ok(IdentificationConfig {
            path: path.to_path_buf(),
            urdf: project.resolve(&robot.urdf),
            mimic_independent,
            project_warnings: project.warnings.clone(),
            model,
            robot: robot_values,
            ts,
            cutoff_hz: cutoff,
            processing,
            data,
            validation,
            transmission,
            drive_gains,
            solver,
            physical: id.physical.clone().unwrap_or_default(),
            payload,
            payload_data: id.payload_data.clone(),
            output: id.output.as_ref().map(|o| project.resolve(o)),
        })
    }

    /// A path of the project, resolved against the project file's folder.
    pub fn resolve(&self, p: &str) -> PathBuf {
        self.path.parent().unwrap_or(Path::new("")).join(p)
    }
}

/// The `identification:` section of a project, read step by step; errors name the
/// file, the line and the key.
struct Section<'a> {
    project: &'a Project,
    id: &'a IdentificationSection,
}

/// The transmission matrix `K` (motors x joints, row-major).
type Matrix = Vec<Vec<f64>>;

impl Section<'_> {
    fn at(&self, keys: &[&str], msg: String) -> Error {
        self.project.error_at(keys, msg)
    }

    /// [`check_data`] of `d`, whose keys are under `prefix`.
    fn check_data_under(&self, d: &DataSpec, prefix: &[&str]) -> Result<(), Error> {
        check_data(d, &|keys: &[&str], m: String| {
            let mut k = prefix.to_vec();
            k.extend_from_slice(keys);
            self.at(&k, m)
        })
    }

    /// FIGAROH's `robot_params`, `problem_params`, `processing_params` are lists of
    /// one map; `tls_params` has one map or none.
    fn check_lists(&self) -> Result<(), Error> {
        let id = self.id;
        let one = |n: usize, key: &str| -> Result<(), Error> {
            if n != 1 {
                return Err(self.at(
                    &["identification", key],
                    format!("expected a list of one map (FIGAROH's format), found {n} items"),
                ));
            }
            Ok(())
        };
        one(id.robot_params.len(), "robot_params")?;
        one(id.problem_params.len(), "problem_params")?;
        one(id.processing_params.len(), "processing_params")?;
        if id.tls_params.len() > 1 {
            one(id.tls_params.len(), "tls_params")?;
        }
        Ok(())
    }

    /// `problem_params`: which parameters the model has (joint torques only).
    fn read_problem(&self) -> Result<ModelFlags, Error> {
        let pp = &self.id.problem_params[0];
        if pp.is_external_wrench {
            return Err(self.at(
                &["identification", "problem_params", "is_external_wrench"],
                "identification from external wrenches (force plates) is not supported; \
                 set it to False and give joint torques"
                    .into(),
            ));
        }
        if !pp.is_joint_torques {
            return Err(self.at(
                &["identification", "problem_params", "is_joint_torques"],
                "only joint-torque identification is supported; set it to True".into(),
            ));
        }
        let _ = (pp.external_wrench_offsets, pp.embedded_forces);
        if !pp.is_static_regressor && !pp.is_inertia_regressor {
            return Err(self.at(
                &["identification", "problem_params", "is_inertia_regressor"],
                "is_static_regressor and is_inertia_regressor are both False: no parameter \
                 to identify"
                    .into(),
            ));
        }
        Ok(ModelFlags {
            friction: pp.has_friction,
            offset: pp.has_joint_offset,
            actuator_inertia: pp.has_actuator_inertia,
            coupled_motors: pp.has_coupled_wrist,
            static_only: pp.is_static_regressor && !pp.is_inertia_regressor,
            active_joints: pp.active_joints.clone(),
        })
    }

    /// `processing_params`: checks the sample period and returns the Butterworth
    /// cut-off.
    fn read_sampling(&self) -> Result<f64, Error> {
        let pr = &self.id.processing_params[0];
        let key_pp = |k: &'static str| ["identification", "processing_params", k];
        if !(pr.ts.is_finite() && pr.ts > 0.0) {
            return Err(self.at(
                &key_pp("ts"),
                format!("the sample period must be > 0 s, got {}", pr.ts),
            ));
        }
        let nyquist = 0.5 / pr.ts;
        let cutoff = pr.cut_off_frequency_butterworth;
        if !(cutoff.is_finite() && cutoff > 0.0 && cutoff < nyquist) {
            return Err(self.at(
                &key_pp("cut_off_frequency_butterworth"),
                format!(
                    "the cut-off must be between 0 and the Nyquist frequency {nyquist} Hz \
                     (ts = {} s), got {cutoff}",
                    pr.ts
                ),
            ));
        }
        Ok(cutoff)
    }

    /// `robot_params`: the values (the limits FIGAROH has but we do not use are checked
    /// only).
    fn read_robot_values(&self) -> Result<RobotValues, Error> {
        let rp = &self.id.robot_params[0];
        let key_rp = |k: &'static str| ["identification", "robot_params", k];
        let list = |k: &'static str, v: &Option<Value>| -> Result<Option<Vec<f64>>, Error> {
            numbers(v).map_err(|m| self.at(&key_rp(k), m))
        };
        let scalar = |k: &'static str, v: &Option<Value>| -> Result<Option<f64>, Error> {
            number(v).map_err(|m| self.at(&key_rp(k), m))
        };
        for (k, v) in [
            ("q_lim_def", &rp.q_lim_def),
            ("ddq_lim_def", &rp.ddq_lim_def),
            ("tau_lim_def", &rp.tau_lim_def),
        ] {
            list(k, v)?;
        }
        let robot_values = RobotValues {
            fv: list("fv", &rp.fv)?,
            fs: list("fs", &rp.fs)?,
            ia: list("Ia", &rp.ia)?,
            offset: list("offset", &rp.offset)?,
            iam6: scalar("Iam6", &rp.iam6)?,
            fvm6: scalar("fvm6", &rp.fvm6)?,
            fsm6: scalar("fsm6", &rp.fsm6)?,
            reduction_ratio: list("reduction_ratio", &rp.reduction_ratio)?,
            ratio_essential: scalar("ratio_essential", &rp.ratio_essential)?,
            dq_lim_def: list("dq_lim_def", &rp.dq_lim_def)?,
        };
        // A ratio divides the motor-side record: zero, subnormal (1e-320), infinite or NaN
        // would turn it into infinities that the reader then blames on the CSV.
        if let Some((k, r)) = robot_values
            .reduction_ratio
            .iter()
            .flatten()
            .enumerate()
            .find(|(_, r)| !r.is_normal())
        {
            return Err(self.at(
                &key_rp("reduction_ratio"),
                format!(
                    "value {} is {r:e}: expected a finite, non-zero ratio",
                    k + 1
                ),
            ));
        }
        if let Some(r) = robot_values.ratio_essential {
            if !(r.is_finite() && r > 1.0) {
                return Err(self.at(
                    &key_rp("ratio_essential"),
                    format!("expected a ratio greater than 1, got {r}"),
                ));
            }
        }
        Ok(robot_values)
    }

    /// `tls_params`: the known payload (mass and 1-based body), if a mass > 0 is given.
    fn read_payload(&self) -> Result<Option<(f64, usize)>, Error> {
        let Some(t) = self.id.tls_params.first() else {
            return Ok(None);
        };
        let key_t = |k: &'static str| ["identification", "tls_params", k];
        let mass = number(&t.mass_load).map_err(|m| self.at(&key_t("mass_load"), m))?;
        let body =
            number(&t.which_body_loaded).map_err(|m| self.at(&key_t("which_body_loaded"), m))?;
        Ok(match (mass, body) {
            (Some(m), Some(b)) if m > 0.0 => {
                if b.fract() != 0.0 || b < 1.0 {
                    return Err(self.at(
                        &key_t("which_body_loaded"),
                        format!("expected a 1-based body (joint) number, got {b}"),
                    ));
                }
                Some((m, b as usize))
            }
            _ => None,
        })
    }

    /// `data`: the record.
    fn read_data(&self) -> Result<DataSpec, Error> {
        let data = self.id.data.clone().ok_or_else(|| {
            self.at(
                &["identification"],
                "no `data:` (the record: `positions`, `efforts`, optionally `velocities`; \
                 see docs/identification.md)"
                    .into(),
            )
        })?;
        self.check_data_under(&data, &["identification", "data"])?;
        Ok(data)
    }

    /// `validation`: the end of the record, or a second record.
    fn read_validation(&self) -> Result<Validation, Error> {
        Ok(match &self.id.validation {
            None => Validation::None,
            Some(ValidationSpec {
                fraction: Some(f),
                data: None,
            }) => {
                if !(f.is_finite() && *f > 0.0 && *f < 1.0) {
                    return Err(self.at(
                        &["identification", "validation", "fraction"],
                        format!("expected a fraction of the record between 0 and 1, got {f}"),
                    ));
                }
                Validation::Fraction(*f)
            }
            Some(ValidationSpec {
                fraction: None,
                data: Some(d),
            }) => {
                self.check_data_under(d, &["identification", "validation", "data"])?;
                Validation::Data(Box::new(d.clone()))
            }
            Some(_) => {
                return Err(self.at(
                    &["identification", "validation"],
                    "expected exactly one of `fraction` (the end of the record) or `data` \
                     (a second record)"
                        .into(),
                ))
            }
        })
    }

    /// `transmission`: the matrix `K` (else `diag(reduction_ratio)`, if given) and the
    /// drive gains.
    fn read_transmission(
        &self,
        reduction_ratio: &Option<Vec<f64>>,
    ) -> Result<(Option<Matrix>, Option<Vec<f64>>), Error> {
        let Some(t) = &self.id.transmission else {
            return Ok((reduction_ratio.as_ref().map(|r| diag(r)), None));
        };
        let k = self.transmission_base(t, reduction_ratio)?;
        let k = match k {
            Some(k) => Some(self.apply_coupling(t, k)?),
            None => None,
        };
        if let Some(g) = &t.drive_gains {
            if let Some(bad) = g.iter().find(|x| !(x.is_finite() && **x != 0.0)) {
                return Err(self.at(
                    &["identification", "transmission", "drive_gains"],
                    format!("drive gains must be finite and non-zero, got {bad}"),
                ));
            }
        }
        Ok((k, t.drive_gains.clone()))
    }

    /// `K` before the coupling entries: the square `matrix`, else
    /// `diag(reduction_ratio)`.
    fn transmission_base(
        &self,
        t: &TransmissionSpec,
        reduction_ratio: &Option<Vec<f64>>,
    ) -> Result<Option<Matrix>, Error> {
        Ok(match (&t.matrix, reduction_ratio) {
            (Some(m), _) => {
                if !t.coupling.is_empty() {
                    return Err(self.at(
                        &["identification", "transmission", "coupling"],
                        "give either `matrix` or `coupling` (with robot_params.reduction_ratio), not both".into(),
                    ));
                }
                let n = m.len();
                if m.iter().any(|row| row.len() != n) {
                    return Err(self.at(
                        &["identification", "transmission", "matrix"],
                        format!(
                            "expected a square matrix (one row per motor, {n} rows of {n} values)"
                        ),
                    ));
                }
                Some(m.clone())
            }
            (None, Some(r)) => Some(diag(r)),
            (None, None) if t.coupling.is_empty() => None,
            (None, None) => {
                return Err(self.at(
                    &["identification", "transmission", "coupling"],
                    "needs identification.robot_params.reduction_ratio (the diagonal of K)".into(),
                ))
            }
        })
    }

    /// `k` with the `coupling` entries of `t` written in.
    fn apply_coupling(&self, t: &TransmissionSpec, mut k: Matrix) -> Result<Matrix, Error> {
        let n = k.len();
        for (i, c) in t.coupling.iter().enumerate() {
            if c.motor == 0 || c.motor > n || c.joint == 0 || c.joint > n {
                return Err(self.at(
                    &["identification", "transmission", "coupling"],
                    format!(
                        "entry {}: motor {} / joint {} out of 1..={n}",
                        i + 1,
                        c.motor,
                        c.joint
                    ),
                ));
            }
            if !c.ratio.is_finite() {
                return Err(self.at(
                    &["identification", "transmission", "coupling"],
                    format!("entry {}: the ratio must be a finite number", i + 1),
                ));
            }
            k[c.motor - 1][c.joint - 1] = c.ratio;
        }
        Ok(k)
    }

    /// `K`, if any, is finite with no zero on its diagonal; motor-side `data` needs it.
    fn check_transmission(&self, k: Option<&[Vec<f64>]>, data: &DataSpec) -> Result<(), Error> {
        if let Some(k) = k {
            if k.iter().flatten().any(|x| !x.is_finite()) {
                return Err(self.at(
                    &["identification", "transmission"],
                    "the transmission matrix has a non-finite entry".into(),
                ));
            }
            if let Some(i) = (0..k.len()).find(|&i| k[i][i] == 0.0) {
                return Err(self.at(
                    &["identification", "robot_params", "reduction_ratio"],
                    format!("motor {} has a zero reduction ratio (diagonal of K)", i + 1),
                ));
            }
        }
        let needs_k = data.positions.side == Side::Motor
            || data
                .velocities
                .as_ref()
                .is_some_and(|v| v.side == Side::Motor)
            || data.efforts.kind != EffortKind::JointTorque;
        if needs_k && k.is_none() {
            return Err(self.at(
                &["identification", "robot_params", "reduction_ratio"],
                "motor-side data needs the reduction ratios (or identification.transmission.matrix)".into(),
            ));
        }
        Ok(())
    }

    /// `processing`: our processing choices, with their defaults.
    fn read_processing(&self, rv: &RobotValues, cutoff: f64) -> Result<Processing, Error> {
        let sp = self.id.processing.clone().unwrap_or_default();
        let ts = self.id.processing_params[0].ts;
        let filter_order = sp.filter_order.unwrap_or(4);
        if !(1..=crate::signal::MAX_ORDER).contains(&filter_order) {
            return Err(self.at(
                &key_p("filter_order"),
                format!(
                    "expected 1..={}, got {filter_order}",
                    crate::signal::MAX_ORDER
                ),
            ));
        }
        let median_kernel = sp.median_kernel.unwrap_or(0);
        if median_kernel != 0 && median_kernel.is_multiple_of(2) {
            return Err(self.at(
                &key_p("median_kernel"),
                format!("expected an odd kernel size (or 0 for none), got {median_kernel}"),
            ));
        }
        let decimation = self.read_decimation(&sp.decimation)?;
        let dead_band = self.read_dead_band(&sp.dead_band, rv)?;
        let essential = sp.essential.unwrap_or(rv.ratio_essential.is_some());
        Ok(Processing {
            filter_order,
            median_kernel,
            trim: sp.trim.unwrap_or_else(|| {
                super::process::default_trim(filter_order, median_kernel, cutoff, ts)
            }),
            trim_given: sp.trim.is_some(),
            differentiation: sp.differentiation.unwrap_or_default(),
            decimation,
            dead_band,
            essential,
            compiled: sp.compiled.unwrap_or(true),
        })
    }

    /// `processing.decimation`: whole factors >= 1 (factors of 1 dropped).
    fn read_decimation(&self, v: &Option<Value>) -> Result<Vec<usize>, Error> {
        let Some(v) = v else {
            return Ok(Vec::new());
        };
        let d = numbers(&Some(v.clone())).map_err(|m| self.at(&key_p("decimation"), m))?;
        let d = d.unwrap_or_default();
        let mut out = Vec::new();
        for x in d {
            if x.fract() != 0.0 || x < 1.0 {
                return Err(self.at(
                    &key_p("decimation"),
                    format!("expected whole factors >= 1, got {x}"),
                ));
            }
            if x > 1.0 {
                out.push(x as usize);
            }
        }
        Ok(out)
    }

    /// `processing.dead_band`: `dq_lim_def`, one velocity, or one per joint.
    fn read_dead_band(
        &self,
        v: &Option<Value>,
        rv: &RobotValues,
    ) -> Result<Option<DeadBand>, Error> {
        Ok(match v {
            None => None,
            Some(Value::String(s)) if s == "dq_lim_def" => {
                if rv.dq_lim_def.is_none() {
                    return Err(self.at(
                        &key_p("dead_band"),
                        "is `dq_lim_def` but identification.robot_params.dq_lim_def is not given"
                            .into(),
                    ));
                }
                Some(DeadBand::FromDqLimDef)
            }
            Some(v) => match numbers(&Some(v.clone())) {
                Ok(Some(x)) if x.iter().all(|t| t.is_finite() && *t >= 0.0) => {
                    if matches!(v, Value::Number(_)) {
                        Some(DeadBand::All(x[0]))
                    } else {
                        Some(DeadBand::PerJoint(x))
                    }
                }
                Ok(None) => None,
                _ => return Err(self.at(
                    &key_p("dead_band"),
                    "expected `dq_lim_def`, a velocity [rad/s] or one velocity per joint (>= 0)"
                        .into(),
                )),
            },
        })
    }

    /// What `solver` needs: TLS, the known payload and `payload_data` (checked).
    fn check_solver(&self, solver: SolverKind, payload: Option<(f64, usize)>) -> Result<(), Error> {
        if solver != SolverKind::Tls {
            return Ok(());
        }
        if payload.is_none() {
            return Err(self.at(
                &["identification", "tls_params", "mass_load"],
                "solver tls needs the known payload: mass_load > 0 and which_body_loaded".into(),
            ));
        }
        match &self.id.payload_data {
            None => Err(self.at(
                &["identification", "solver"],
                "tls needs identification.payload_data, the record with the payload".into(),
            )),
            Some(d) => self.check_data_under(d, &["identification", "payload_data"]),
        }
    }
}

/// The key path of `identification.processing.k`.
fn key_p(k: &'static str) -> [&'static str; 3] {
    ["identification", "processing", k]
}

fn check_data(d: &DataSpec, at: &dyn Fn(&[&str], String) -> Error) -> Result<(), Error> {
    let n = d.positions.columns.len();
    if n == 0 {
        return Err(at(
            &["positions", "columns"],
            "expected one column name per joint".into(),
        ));
    }
    if d.efforts.columns.len() != n {
        return Err(at(
            &["efforts", "columns"],
            format!(
                "expected {n} columns (as many as positions.columns), got {}",
                d.efforts.columns.len()
            ),
        ));
    }
    if let Some(v) = &d.velocities {
        if v.columns.len() != n {
            return Err(at(
                &["velocities", "columns"],
                format!(
                    "expected {n} columns (as many as positions.columns), got {}",
                    v.columns.len()
                ),
            ));
        }
    }
    for (key, list) in [
        (
            "positions",
            d.positions.offsets.as_ref().map(|o| ("offsets", o)),
        ),
        ("efforts", d.efforts.added.as_ref().map(|o| ("added", o))),
    ] {
        let Some((name, o)) = list else { continue };
        if o.len() != n {
            return Err(at(
                &[key, name],
                format!("expected {n} values (one per joint), got {}", o.len()),
            ));
        }
        if o.iter().any(|x| !x.is_finite()) {
            return Err(at(&[key, name], "expected finite numbers".into()));
        }
    }
    if let Some([a, b]) = d.rows {
        if a >= b {
            return Err(at(
                &["rows"],
                format!("expected [first, end) with first < end, got [{a}, {b}]"),
            ));
        }
    }
    Ok(())
}

fn diag(r: &[f64]) -> Vec<Vec<f64>> {
    (0..r.len())
        .map(|i| {
            (0..r.len())
                .map(|j| if i == j { r[i] } else { 0.0 })
                .collect()
        })
        .collect()
}

/// `None`, `null`, `~` or absent.
fn is_none(v: &Value) -> bool {
    matches!(v, Value::Null) || matches!(v, Value::String(s) if s == "None")
}

fn describe(v: &Value) -> String {
    match v {
        Value::Null => "null".into(),
        Value::Bool(b) => format!("the boolean {b}"),
        Value::Number(n) => format!("the number {n}"),
        Value::String(s) => format!("the string '{s}'"),
        Value::Sequence(_) => "a list".into(),
        Value::Mapping(_) => "a map".into(),
        Value::Tagged(_) => "a tagged value".into(),
    }
}

/// A number, or a list of numbers (a single number gives a list of one).
fn numbers(v: &Option<Value>) -> Result<Option<Vec<f64>>, String> {
    let Some(v) = v else { return Ok(None) };
    if is_none(v) {
        return Ok(None);
    }
    let num = |x: &Value| -> Result<f64, String> {
        x.as_f64()
            .filter(|f| f.is_finite())
            .ok_or_else(|| format!("expected a number, found {}", describe(x)))
    };
    match v {
        Value::Sequence(s) => s
            .iter()
            .enumerate()
            .map(|(i, x)| num(x).map_err(|m| format!("item {}: {m}", i + 1)))
            .collect::<Result<Vec<_>, _>>()
            .map(Some),
        other => num(other).map(|x| Some(vec![x])).map_err(|_| {
            format!(
                "expected a number or a list of numbers (or None), found {}",
                describe(other)
            )
        }),
    }
}

/// A single number.
fn number(v: &Option<Value>) -> Result<Option<f64>, String> {
    let Some(v) = v else { return Ok(None) };
    if is_none(v) {
        return Ok(None);
    }
    v.as_f64()
        .filter(|f| f.is_finite())
        .map(Some)
        .ok_or_else(|| format!("expected a number (or None), found {}", describe(v)))
}

/// A serde_yaml error as `file:line: path: message`.
/// The 1-based line of the key path `keys` in `text` (each key searched after the
/// previous one; `- key:` list items included), if found.
#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn none_and_numbers() {
        assert_eq!(numbers(&Some(Value::String("None".into()))), Ok(None));
        assert_eq!(
            numbers(&Some(serde_yaml::from_str("5.0").unwrap())),
            Ok(Some(vec![5.0]))
        );
        assert_eq!(
            numbers(&Some(serde_yaml::from_str("[1, 2.5]").unwrap())),
            Ok(Some(vec![1.0, 2.5]))
        );
        assert!(numbers(&Some(serde_yaml::from_str("[1, x]").unwrap()))
            .unwrap_err()
            .contains("item 2"));
    }
}
