//! The `identification:` section as written: FIGAROH's `robot_params`,
//! `problem_params`, `processing_params`, `tls_params` (each a list of one map, as
//! FIGAROH writes them) with FIGAROH's defaults, and our keys (`data`,
//! `payload_data`, `validation`, `transmission`, `processing`, `solver`, `physical`,
//! `output`). Fields mirror the keys (documented in `docs/identification.md`); values
//! that FIGAROH may write as `None` are kept as YAML values and checked by the runtime
//! (`figaroh_runtime::identification::config`), which turns this section into checked
//! settings. FIGAROH's defaults live here only: the compiler and the runtime both read
//! [`ProblemParams`].
#![allow(missing_docs)]

use serde::Deserialize;
use serde_yaml::Value;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IdentificationSection {
    #[serde(default)]
    pub robot_params: Vec<RobotParams>,
    #[serde(default)]
    pub problem_params: Vec<ProblemParams>,
    #[serde(default)]
    pub processing_params: Vec<ProcessingParams>,
    #[serde(default)]
    pub tls_params: Vec<TlsParams>,
    // --- ours ---
    pub data: Option<DataSpec>,
    pub payload_data: Option<DataSpec>,
    pub validation: Option<ValidationSpec>,
    pub transmission: Option<TransmissionSpec>,
    pub processing: Option<ProcessingSpec>,
    pub solver: Option<SolverKind>,
    /// The physically consistent solver's options (`solver: physical`).
    pub physical: Option<super::physical::PhysicalConfig>,
    pub output: Option<String>,
    /// Identification from a force plate (`is_external_wrench: True`).
    pub external_wrench: Option<ExternalWrenchSpec>,
}

/// `identification.external_wrench`: the force plate of a floating-base record; every
/// key optional.
#[derive(Debug, Clone, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExternalWrenchSpec {
    /// The plate's origin in the world [m] (default 0).
    pub plate_xyz: Option<[f64; 3]>,
    /// The plate's axes in the world, roll-pitch-yaw [rad] (default 0).
    pub plate_rpy: Option<[f64; 3]>,
    /// Cut-off of the measured wrench's zero-phase filter [Hz] (default: the
    /// configuration's, `cut_off_frequency_butterworth`); `0`: not filtered.
    pub wrench_cutoff: Option<f64>,
    /// The body's total mass [kg], or `plate` (default): the mean vertical force over
    /// the record divided by g.
    pub total_mass: Option<super::physical::TotalMass>,
}

/// FIGAROH's `robot_params` (values that may be `None` are read as YAML values and
/// checked afterwards, so that `None` is accepted).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotParams {
    pub q_lim_def: Option<Value>,
    pub dq_lim_def: Option<Value>,
    pub ddq_lim_def: Option<Value>,
    pub tau_lim_def: Option<Value>,
    pub fv: Option<Value>,
    pub fs: Option<Value>,
    #[serde(rename = "Ia")]
    pub ia: Option<Value>,
    pub offset: Option<Value>,
    #[serde(rename = "Iam6")]
    pub iam6: Option<Value>,
    pub fvm6: Option<Value>,
    pub fsm6: Option<Value>,
    /// `N` in FIGAROH's older configs.
    #[serde(alias = "N")]
    pub reduction_ratio: Option<Value>,
    pub ratio_essential: Option<Value>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProblemParams {
    #[serde(default)]
    pub is_external_wrench: bool,
    #[serde(default = "yes")]
    pub is_joint_torques: bool,
    /// FIGAROH's force/torque sensor selection (external wrenches): not used.
    #[allow(dead_code)]
    pub force_torque: Option<Value>,
    #[serde(default)]
    pub external_wrench_offsets: bool,
    #[serde(default)]
    pub has_friction: bool,
    #[serde(default)]
    pub has_joint_offset: bool,
    #[serde(default)]
    pub has_actuator_inertia: bool,
    #[serde(default)]
    pub has_coupled_wrist: bool,
    #[serde(default = "yes")]
    pub is_static_regressor: bool,
    #[serde(default = "yes")]
    pub is_inertia_regressor: bool,
    #[serde(default)]
    pub embedded_forces: bool,
    pub active_joints: Option<Vec<String>>,
}

pub(crate) fn yes() -> bool {
    true
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProcessingParams {
    pub cut_off_frequency_butterworth: f64,
    pub ts: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TlsParams {
    pub mass_load: Option<Value>,
    pub which_body_loaded: Option<Value>,
    /// FIGAROH's flag for synchronised joint motion in TLS: not used.
    #[allow(dead_code)]
    pub sync_joint_motion: Option<Value>,
}

/// Where the recorded signals are (ours).
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DataSpec {
    /// Joint or motor positions.
    pub positions: PositionsSpec,
    /// Measured velocities (optional: otherwise differentiated from the positions).
    pub velocities: Option<VelocitiesSpec>,
    /// Joint torques, motor torques or motor currents.
    pub efforts: EffortsSpec,
    /// Only the data rows `[first, end)` (0-based, header excluded).
    pub rows: Option<[usize; 2]>,
}

impl DataSpec {
    /// A record that names no file and no column (designing an experiment needs none).
    pub fn none() -> Self {
        DataSpec {
            positions: PositionsSpec {
                file: String::new(),
                columns: Vec::new(),
                unit: AngleUnit::Rad,
                side: Side::Joint,
                offsets: None,
            },
            velocities: None,
            efforts: EffortsSpec {
                file: String::new(),
                columns: Vec::new(),
                kind: EffortKind::JointTorque,
                added: None,
            },
            rows: None,
        }
    }

    /// Whether this is [`DataSpec::none`]: a design's, naming no record.
    pub fn is_none(&self) -> bool {
        self.positions.file.is_empty() && self.positions.columns.is_empty()
    }
}

/// Positions in a CSV file.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PositionsSpec {
    /// CSV file (relative to the project file).
    pub file: String,
    /// One column name per active joint (motor), in the joints' order.
    pub columns: Vec<String>,
    /// `rad` (default) or `deg` (`m` for prismatic joints is `rad`'s "no conversion").
    #[serde(default)]
    pub unit: AngleUnit,
    /// `joint` (default) or `motor`: motor-side positions are turned into joint
    /// positions by the transmission (`q = K^-1 q_motor`).
    #[serde(default)]
    pub side: Side,
    /// Added to the joint positions after conversion (the encoders' zero in the URDF's
    /// convention), one per joint, in radians.
    pub offsets: Option<Vec<f64>>,
}

/// Velocities in a CSV file.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VelocitiesSpec {
    /// CSV file.
    pub file: String,
    /// One column per joint.
    pub columns: Vec<String>,
    /// `rad` (rad/s, default) or `deg` (deg/s).
    #[serde(default)]
    pub unit: AngleUnit,
    /// `joint` (default) or `motor`.
    #[serde(default)]
    pub side: Side,
}

/// Efforts in a CSV file.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EffortsSpec {
    /// CSV file.
    pub file: String,
    /// One column per joint (motor).
    pub columns: Vec<String>,
    /// What the values are (default `joint_torque`).
    #[serde(default)]
    pub kind: EffortKind,
    /// Known torques [N m, or N for a prismatic joint] added to each joint's torque
    /// after conversion, one per joint (FIGAROH's TIAGo script adds 9.81 x the mass the
    /// torso lifts to the torso's force).
    pub added: Option<Vec<f64>>,
}

/// Angle unit of positions (and of velocities, per second).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum AngleUnit {
    /// Radians (or metres for a prismatic joint): no conversion.
    #[default]
    Rad,
    /// Degrees, converted to radians.
    Deg,
}

/// Which side of the transmission a signal is measured on.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Side {
    /// Joint side.
    #[default]
    Joint,
    /// Motor side (through the reduction and coupling matrix `K`).
    Motor,
}

/// What the effort columns are.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum EffortKind {
    /// Joint torques [N·m] (forces [N] for prismatic joints).
    #[default]
    JointTorque,
    /// Motor torques: joint torques are `K^T tau_motor`.
    MotorTorque,
    /// Motor currents: joint torques are `K^T (g ∘ i)` with the drive gains `g`.
    MotorCurrent,
}

/// Held-out data for cross-validation (ours): the last `fraction` of the record, or a
/// second record.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ValidationSpec {
    pub fraction: Option<f64>,
    pub data: Option<DataSpec>,
}

/// The transmission (ours): motor positions are `q_motor = K q`, joint torques
/// `tau = K^T tau_motor`. `K` is `diag(reduction_ratio)` plus the `coupling` entries,
/// or the full `matrix`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TransmissionSpec {
    pub matrix: Option<Vec<Vec<f64>>>,
    #[serde(default)]
    pub coupling: Vec<CouplingEntry>,
    pub drive_gains: Option<Vec<f64>>,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CouplingEntry {
    /// 1-based motor.
    pub motor: usize,
    /// 1-based joint.
    pub joint: usize,
    /// `K[motor][joint]`.
    pub ratio: f64,
}

/// Processing choices (ours).
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProcessingSpec {
    pub filter_order: Option<usize>,
    pub median_kernel: Option<usize>,
    pub trim: Option<usize>,
    pub differentiation: Option<Differentiation>,
    pub decimation: Option<Value>,
    pub dead_band: Option<Value>,
    pub essential: Option<bool>,
    pub compiled: Option<bool>,
}

/// How velocities and accelerations are computed from the filtered positions.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Differentiation {
    /// Fourth-order central differences (the five-point stencil): relative error
    /// about `(w ts)^4 / 30` on a sine of angular frequency `w`.
    #[default]
    FivePoint,
    /// `numpy.gradient`, FIGAROH's: second-order central differences, relative error
    /// about `(w ts)^2 / 6`.
    Gradient,
    /// `numpy.gradient(x, t)` on the record's own time column (`t`, `time` or
    /// `timestamp` in the positions file): second-order differences on the real,
    /// possibly jittery, sample times (FIGAROH's TIAGo example differentiates so).
    Timestamps,
}

impl Differentiation {
    /// The name in the project file.
    pub fn name(self) -> &'static str {
        match self {
            Differentiation::FivePoint => "five_point",
            Differentiation::Gradient => "gradient",
            Differentiation::Timestamps => "timestamps",
        }
    }
}

/// Which solver gives the reported parameters.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SolverKind {
    /// Ordinary least squares.
    Ols,
    /// Weighted least squares (Gautier: rows of joint `j` weighted by the inverse of
    /// its OLS residual standard deviation).
    #[default]
    Wls,
    /// Total least squares with a known payload: drive gains (one per joint) and base
    /// parameters from the record and a second record with the payload
    /// (`payload_data`, `tls_params`), then WLS on the gain-corrected torques.
    Tls,
    /// Physically consistent standard parameters (every body's pseudo-inertia PSD,
    /// the project's `physical:` constraints) fitted to the WLS-weighted torques
    /// ([`crate::physical`]); the base statistics are WLS's.
    Physical,
}

impl SolverKind {
    /// Every solver, in the order of `--solver`'s help.
    pub const ALL: [SolverKind; 4] = [
        SolverKind::Ols,
        SolverKind::Wls,
        SolverKind::Tls,
        SolverKind::Physical,
    ];

    /// The name used in the project file, on the command line and in reports.
    pub fn name(self) -> &'static str {
        match self {
            SolverKind::Ols => "ols",
            SolverKind::Wls => "wls",
            SolverKind::Tls => "tls",
            SolverKind::Physical => "physical",
        }
    }

    /// The solver called `name` (`--solver`).
    pub fn from_name(name: &str) -> Result<Self, String> {
        Self::ALL
            .into_iter()
            .find(|s| s.name() == name)
            .ok_or_else(|| format!("`{name}`: expected ols, wls, tls or physical"))
    }

    /// Whether the reported base fit is weighted by Gautier's per-joint weights (every
    /// solver but OLS: WLS, TLS's final WLS, the physical solver's WLS statistics).
    pub fn weighted(self) -> bool {
        self != SolverKind::Ols
    }

    /// `ols` for OLS, else `wls`: the fit (or anything computed per weighting) that
    /// this solver reports.
    pub fn pick<'a, T: ?Sized>(self, ols: &'a T, wls: &'a T) -> &'a T {
        if self.weighted() {
            wls
        } else {
            ols
        }
    }
}
