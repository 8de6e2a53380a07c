//! The `calibration:` section as written: FIGAROH's keys (`calib_level`,
//! `base_frame`, `tool_frame`, `markers`, ...) and a few optional keys of ours
//! (`measurement`, `solver`, `max_iterations`, ...). Fields mirror the keys (the README's
//! calibration table documents them); `figaroh_runtime::calibration::config` checks
//! them.
#![allow(missing_docs)]

use serde::Deserialize;

/// Calibration level (`calib_level`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CalibLevel {
    /// One encoder offset per joint of the chain (about / along its axis).
    JointOffset,
    /// Six pose-offset parameters per joint placement.
    FullParams,
}

/// What the measurements are.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MeasurementKind {
    /// Marker poses (or their position / orientation rows) in an external frame:
    /// motion capture, laser tracker, camera.
    Pose,
    /// Marker points in contact with one unknown plane: no external measurement,
    /// the residual is the point's distance to the plane, whose parameters are
    /// identified with the robot's.
    Plane,
}

/// Which solver.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SolverKind {
    /// Levenberg-Marquardt (MINPACK's, via the `levenberg-marquardt` crate).
    Lm,
    /// Iterated linearised least squares (Gauss-Newton steps).
    Ils,
}

/// One marker (FIGAROH `markers:` item).
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MarkerConfig {
    /// FIGAROH's reference joint; informative (the marker rides on `tool_frame`).
    pub ref_joint: Option<String>,
    /// `[x, y, z, phix, phiy, phiz]`: which components are measured.
    pub measure: [bool; 6],
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CalibrationSection {
    pub calib_level: CalibLevel,
    #[serde(default)]
    pub non_geom: bool,
    #[serde(default = "universe")]
    pub base_frame: String,
    pub tool_frame: String,
    pub markers: Vec<MarkerConfig>,
    #[serde(default)]
    pub free_flyer: bool,
    pub nb_sample: Option<usize>,
    pub base_pose: Option<[f64; 6]>,
    pub tip_pose: Option<[f64; 6]>,
    #[serde(default)]
    pub coeff_regularize: f64,
    pub outlier_eps: Option<f64>,
    /// The measurements (required by `figaroh calibrate`; `figaroh excite` reads none).
    pub data_file: Option<String>,
    /// FIGAROH's candidate postures for optimal-posture selection: the default
    /// candidates of `figaroh excite postures` (`excitation.candidates` replaces it).
    pub sample_configs_file: Option<String>,
    /// FIGAROH's camera frames (`base_to_ref_frame`, `ref_frame` of its TIAGo example):
    /// accepted, informative (the chain is `base_frame` to `tool_frame`).
    pub base_to_ref_frame: Option<String>,
    pub ref_frame: Option<String>,
    // --- keys of ours (all optional) ---
    pub measurement: Option<MeasurementKind>,
    pub solver: Option<SolverKind>,
    pub max_iterations: Option<usize>,
    pub outlier_rounds: Option<usize>,
    pub position_std: Option<f64>,
    pub orientation_std: Option<f64>,
    pub holdout_every: Option<usize>,
    pub validation_data_file: Option<String>,
    pub identifiable_tolerance: Option<f64>,
}

pub(crate) fn universe() -> String {
    "universe".into()
}
