//! The project file of `figaroh calibrate`: FIGAROH's `calibration:` section as it is,
//! plus a `robot:` section naming the URDF and a few optional keys of ours.
//!
//! Unknown keys and wrong types are errors naming the key, the file and the line
//! (`serde(deny_unknown_fields)`). FIGAROH's `identification:` section and the
//! compiler's `codegen:` section may be present (one project file serves all
//! commands); `calibrate` does not read them.

use crate::Error;
pub use figaroh_codegen::project::calibration::{
    CalibLevel, MarkerConfig, MeasurementKind, SolverKind,
};
use figaroh_codegen::project::Project;
use std::path::{Path, PathBuf};

/// A parsed, checked project.
#[derive(Clone, Debug)]
pub struct CalibrationConfig {
    /// The project file.
    pub path: PathBuf,
    /// The URDF (resolved against the project file's folder).
    pub urdf: PathBuf,
    /// `calib_level`.
    pub level: CalibLevel,
    /// `base_frame` (the chain's start; `universe` = the robot's root).
    pub base_frame: String,
    /// `tool_frame` (the frame the markers ride on).
    pub tool_frame: String,
    /// `markers`.
    pub markers: Vec<MarkerConfig>,
    /// `free_flyer`: load the URDF with a free-flyer root (its joint is never part of
    /// the chain: the base pose parameters play that role).
    pub free_flyer: bool,
    /// `robot.mimic: independent`: `<mimic>` joints are independent joints (as
    /// Pinocchio); default: an error, as for identification.
    pub mimic_independent: bool,
    /// `nb_sample` as written (informative: every row of `data_file` is used).
    pub nb_sample: Option<usize>,
    /// `base_pose`: starting value of the base-frame parameters `[x y z r p y]`, used
    /// when no closed-form estimate is available.
    pub base_pose: [f64; 6],
    /// `tip_pose`: starting value of every marker's tip parameters.
    pub tip_pose: [f64; 6],
    /// `coeff_regularize`: weight of the `sqrt(c) * theta` rows on the joint
    /// parameters (not on base, tip or plane parameters).
    pub coeff_regularize: f64,
    /// `outlier_eps` [m]: postures whose position error exceeds it after a fit are
    /// excluded and the fit repeated (at most `outlier_rounds` times).
    pub outlier_eps: Option<f64>,
    /// `data_file` (resolved; empty when read by [`CalibrationConfig::for_design`]
    /// from a project that has none).
    pub data_file: PathBuf,
    /// `sample_configs_file` (resolved), FIGAROH's candidate postures.
    pub sample_configs_file: Option<PathBuf>,
    /// Pose or plane-contact measurements.
    pub measurement: MeasurementKind,
    /// LM or ILS.
    pub solver: SolverKind,
    /// Iteration cap of the solver.
    pub max_iterations: usize,
    /// Outlier-rejection rounds (refits) after the first fit.
    pub outlier_rounds: usize,
    /// Standard deviation of a position measurement [m] (row weight `1/std`).
    pub position_std: f64,
    /// Standard deviation of an orientation measurement [rad].
    pub orientation_std: f64,
    /// Hold out every k-th posture (index `k-1`, `2k-1`, ...); 0 = none.
    pub holdout_every: usize,
    /// Held-out postures in a separate file, same columns as `data_file`.
    pub validation_data_file: Option<PathBuf>,
    /// Relative tolerance of the identifiability QR (unit-norm columns).
    pub identifiable_tolerance: f64,
    /// What reading the project file left aside (a unified file's ignored keys):
    /// reported with the results.
    pub project_warnings: Vec<String>,
}

fn none_str(s: Option<String>) -> Option<String> {
    s.filter(|s| !s.is_empty() && s != "None" && s != "null")
}

impl CalibrationConfig {
    /// Reads and checks `path`. `urdf_override` replaces `robot.urdf` (needed for
    /// FIGAROH files, which do not name the URDF).
    pub fn load(path: &Path, urdf_override: Option<&Path>) -> Result<Self, Error> {
        Self::from_project(&Project::read(path)?, urdf_override)
    }

    /// Parses project text `text` as if read from `path`.
    pub fn parse(text: &str, path: &Path, urdf_override: Option<&Path>) -> Result<Self, Error> {
        Self::from_project(&Project::parse(path, text.to_string())?, urdf_override)
    }

    /// Checks the `calibration:` section of `project`.
    pub fn from_project(project: &Project, urdf_override: Option<&Path>) -> Result<Self, Error> {
        Self::check(project, urdf_override, true)
    }

    /// [`CalibrationConfig::from_project`] for a design of experiments (`figaroh
    /// excite`), which reads no measurements: `data_file` may be absent.
    pub fn for_design(project: &Project, urdf_override: Option<&Path>) -> Result<Self, Error> {
        Self::check(project, urdf_override, false)
    }

    fn check(
        project: &Project,
        urdf_override: Option<&Path>,
        need_data: bool,
    ) -> Result<Self, Error> {
        let path = project.path.as_path();
        let c = project
            .file
            .calibration
            .as_ref()
            .ok_or_else(|| Error::in_file(path, "no `calibration:` section"))?;
        let urdf = match (urdf_override, &project.file.robot) {
            (Some(u), _) => u.to_path_buf(),
            (None, Some(r)) => project.resolve(&r.urdf),
            (None, None) => {
                return Err(Error::in_file(
                    path,
                    "no `robot: { urdf: ... }` section naming the URDF (or pass --urdf)",
                ))
            }
        };
        if c.non_geom {
            return Err(Error::in_file(
                path,
                "calibration.non_geom: true (joint elasticity) is not supported; set it to false",
            ));
        }
        if c.markers.is_empty() {
            return Err(Error::in_file(
                path,
                "calibration.markers: at least one marker is needed",
            ));
        }
        let measurement = c.measurement.unwrap_or(MeasurementKind::Pose);
        for (k, m) in c.markers.iter().enumerate() {
            if !m.measure.iter().any(|&b| b) {
                return Err(Error::in_file(
                    path,
                    format!(
                        "calibration.markers[{k}].measure: all six components are false; \
                         at least one of [x, y, z, phix, phiy, phiz] must be measured"
                    ),
                ));
            }
            if measurement == MeasurementKind::Plane
                && m.measure != [true, true, true, false, false, false]
            {
                return Err(Error::in_file(
                    path,
                    format!(
                        "calibration.markers[{k}].measure: a plane contact is a point: \
                         expected [True, True, True, False, False, False]"
                    ),
                ));
            }
        }
        let pos = |name: &str, v: Option<f64>, default: f64| -> Result<f64, Error> {
            let x = v.unwrap_or(default);
            if !(x.is_finite() && x > 0.0) {
                return Err(Error::in_file(
                    path,
                    format!("calibration.{name}: expected a positive number, got {x}"),
                ));
            }
            Ok(x)
        };
        if !(c.coeff_regularize.is_finite() && c.coeff_regularize >= 0.0) {
            return Err(Error::in_file(
                path,
                format!(
                    "calibration.coeff_regularize: expected a number >= 0, got {}",
                    c.coeff_regularize
                ),
            ));
        }
        if let Some(e) = c.outlier_eps {
            pos("outlier_eps", Some(e), 1.0)?;
        }
        let data_file = match (none_str(c.data_file.clone()), need_data) {
            (Some(f), _) => project.resolve(&f),
            (None, false) => PathBuf::new(),
            (None, true) => {
                return Err(project.error_at(
                    &["calibration"],
                    "no `data_file:` naming the measurements (a CSV file, relative to the project file)",
                ))
            }
        };
        Ok(CalibrationConfig {
            path: path.to_path_buf(),
            urdf,
            level: c.calib_level,
            base_frame: c.base_frame.clone(),
            tool_frame: c.tool_frame.clone(),
            markers: c.markers.clone(),
            free_flyer: c.free_flyer,
            mimic_independent: project.mimic_independent()?,
            nb_sample: c.nb_sample,
            base_pose: c.base_pose.unwrap_or([0.0; 6]),
            tip_pose: c.tip_pose.unwrap_or([0.0; 6]),
            coeff_regularize: c.coeff_regularize,
            outlier_eps: c.outlier_eps,
            data_file,
            sample_configs_file: none_str(c.sample_configs_file.clone())
                .map(|f| project.resolve(&f)),
            measurement,
            solver: c.solver.unwrap_or(SolverKind::Lm),
            max_iterations: c.max_iterations.unwrap_or(100),
            outlier_rounds: c.outlier_rounds.unwrap_or(2),
            position_std: pos("position_std", c.position_std, 1e-3)?,
            // FIGAROH's UR10 example weighs a radian 0.5 against a metre: std 2 mrad
            // against 1 mm gives the same relative weight.
            orientation_std: pos("orientation_std", c.orientation_std, 2e-3)?,
            holdout_every: c.holdout_every.unwrap_or(0),
            validation_data_file: none_str(c.validation_data_file.clone())
                .map(|f| project.resolve(&f)),
            identifiable_tolerance: pos("identifiable_tolerance", c.identifiable_tolerance, 1e-4)?,
            project_warnings: project.warnings.clone(),
        })
    }

    /// True when some marker measures an orientation component.
    pub fn measures_orientation(&self) -> bool {
        self.markers
            .iter()
            .any(|m| m.measure[3..].iter().any(|&b| b))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const FIGAROH_UR10: &str = "# robot: ur10\n---\ncalibration:\n  calib_level: full_params # joint_offset, full_params\n  non_geom: False\n  base_frame: universe\n  tool_frame: wrist_3_link\n  markers:\n    - ref_joint: wrist_3_joint\n      measure: [True, True, True, True, True, True]\n  free_flyer: False\n  base_pose: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]\n  tip_pose: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]\n  coeff_regularize: 0.001\n  outlier_eps: 0.02\n  data_file: data/calibration.csv\n  sample_configs_file: data/optimal_configs/ur10_optimal_configs.yaml\n  nb_sample: 29\nidentification:\n  robot_params:\n    - q_lim_def: 1.57\n      fv : None\n...\n";

    #[test]
    fn figaroh_calibration_section_loads_as_it_is() {
        let c = CalibrationConfig::parse(
            FIGAROH_UR10,
            Path::new("/p/ur10_config.yaml"),
            Some(Path::new("/p/ur10.urdf")),
        )
        .unwrap();
        assert_eq!(c.level, CalibLevel::FullParams);
        assert_eq!(c.tool_frame, "wrist_3_link");
        assert_eq!(c.markers[0].measure, [true; 6]);
        assert_eq!(c.nb_sample, Some(29));
        assert_eq!(c.coeff_regularize, 0.001);
        assert_eq!(c.data_file, Path::new("/p/data/calibration.csv"));
    }

    #[test]
    fn unknown_keys_and_wrong_types_name_the_key_and_the_file() {
        let bad = FIGAROH_UR10.replace("outlier_eps: 0.02", "outlier_epsilon: 0.02");
        let e = CalibrationConfig::parse(&bad, Path::new("p.yaml"), Some(Path::new("u")))
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("p.yaml:"), "{e}");
        assert!(e.contains("outlier_epsilon"), "{e}");
        let bad = FIGAROH_UR10.replace("coeff_regularize: 0.001", "coeff_regularize: lots");
        let e = CalibrationConfig::parse(&bad, Path::new("p.yaml"), Some(Path::new("u")))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("coeff_regularize") && e.contains("p.yaml"),
            "{e}"
        );
        let bad = FIGAROH_UR10.replace(
            "[True, True, True, True, True, True]",
            "[False, False, False, False, False, False]",
        );
        let e = CalibrationConfig::parse(&bad, Path::new("p.yaml"), Some(Path::new("u")))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("markers[0].measure") && e.contains("all six"),
            "{e}"
        );
        assert_eq!(e.lines().count(), 1);
    }
}
