//! What a calibration produced, and its figures: RMSE per posture and overall,
//! before and after, on the calibration and the held-out postures; sigma% of every
//! parameter (a percentage: `100 * std / |value|`).

use super::config::CalibrationConfig;
use super::data::Posture;
use super::model::{CalibModel, Evaluation};
use super::solve::FitReport;
use serde_json::{json, Value};

/// Error statistics of one evaluation.
#[derive(Clone, Debug)]
pub struct ErrorStats {
    /// Per posture, the position error [m] (norm of the measured position components,
    /// root mean square over the markers); for plane contacts the absolute distance to
    /// the plane. NaN without position rows.
    pub position: Vec<f64>,
    /// Per posture, the orientation error [rad] (norm of the measured rotation-vector
    /// components, RMS over the markers); NaN without orientation rows.
    pub orientation: Vec<f64>,
    /// `sqrt(mean over postures and markers of |e_p|^2)`.
    pub position_rmse: f64,
    /// Largest per-posture position error.
    pub position_max: f64,
    /// `sqrt(mean |e_o|^2)`.
    pub orientation_rmse: f64,
    /// Largest per-posture orientation error.
    pub orientation_max: f64,
}

fn norm_measured(v: &[f64; 3]) -> Option<f64> {
    let m: Vec<f64> = v.iter().copied().filter(|x| x.is_finite()).collect();
    (!m.is_empty()).then(|| m.iter().map(|x| x * x).sum::<f64>())
}

impl ErrorStats {
    /// The statistics of `ev`.
    pub fn of(ev: &Evaluation) -> ErrorStats {
        let mut position = Vec::new();
        let mut orientation = Vec::new();
        let (mut sp, mut np, mut so, mut no) = (0.0, 0usize, 0.0, 0usize);
        for per in &ev.errors {
            let ps: Vec<f64> = per.iter().filter_map(|(p, _)| norm_measured(p)).collect();
            let os: Vec<f64> = per.iter().filter_map(|(_, o)| norm_measured(o)).collect();
            sp += ps.iter().sum::<f64>();
            np += ps.len();
            so += os.iter().sum::<f64>();
            no += os.len();
            let rms = |v: &[f64]| {
                if v.is_empty() {
                    f64::NAN
                } else {
                    (v.iter().sum::<f64>() / v.len() as f64).sqrt()
                }
            };
            position.push(rms(&ps));
            orientation.push(rms(&os));
        }
        let max = |v: &[f64]| {
            v.iter()
                .copied()
                .filter(|x| x.is_finite())
                .fold(f64::NAN, f64::max)
        };
        ErrorStats {
            position_rmse: if np > 0 {
                (sp / np as f64).sqrt()
            } else {
                f64::NAN
            },
            orientation_rmse: if no > 0 {
                (so / no as f64).sqrt()
            } else {
                f64::NAN
            },
            position_max: max(&position),
            orientation_max: max(&orientation),
            position,
            orientation,
        }
    }
}

/// One identified parameter.
#[derive(Clone, Debug)]
pub struct ParamResult {
    /// Name (`d_px_shoulder_lift_joint`, ...).
    pub name: String,
    /// Value (m or rad).
    pub value: f64,
    /// Standard deviation.
    pub std: f64,
    /// `100 * std / |value|` (a percentage).
    pub std_percent: f64,
    /// The combination it stands for (itself plus what it absorbed).
    pub expression: String,
}

/// Everything a calibration produced.
#[derive(Clone, Debug)]
pub struct CalibrationResult {
    /// The project.
    pub config: CalibrationConfig,
    /// The calibration model.
    pub cm: CalibModel,
    /// Calibration postures.
    pub train: Vec<Posture>,
    /// Held-out postures.
    pub heldout: Vec<Posture>,
    /// Where the held-out postures come from.
    pub heldout_source: Option<String>,
    /// How the frames were started.
    pub init_note: String,
    /// Identified parameter indices (into `cm.params`).
    pub selected: Vec<usize>,
    /// The fit.
    pub fit: FitReport,
    /// The identified parameters.
    pub params: Vec<ParamResult>,
    /// Parameters absorbed by the identified ones (fixed at their nominal value).
    pub absorbed: Vec<String>,
    /// Warnings for the user (terminal, `summary.json`).
    pub warnings: Vec<String>,
    /// Errors on the calibration postures, nominal joints (frames fitted alone).
    pub before_train: ErrorStats,
    /// Errors on the calibration postures, calibrated.
    pub after_train: ErrorStats,
    /// Errors on the held-out postures, nominal.
    pub before_heldout: Option<ErrorStats>,
    /// Errors on the held-out postures, calibrated.
    pub after_heldout: Option<ErrorStats>,
    /// FIGAROH's "nominal" figure: every parameter zero (identity base and tip).
    pub identity_before: Option<ErrorStats>,
}

fn num(x: f64) -> Value {
    if x.is_finite() {
        json!(x)
    } else {
        Value::Null
    }
}

fn nums(v: &[f64]) -> Value {
    Value::Array(v.iter().map(|&x| num(x)).collect())
}

impl CalibrationResult {
    /// `summary.json`.
    pub fn summary(&self, wall_time_s: f64, urdf_check: Option<f64>) -> Value {
        let orient = self.config.measures_orientation()
            && self.config.measurement == super::config::MeasurementKind::Pose;
        let mut s = json!({
            "status": self.fit.status.as_str(),
            "solver_message": self.fit.message,
            "solver": format!("{:?}", self.config.solver).to_lowercase(),
            "iterations": self.fit.iterations,
            "evaluations": self.fit.evaluations,
            "n_postures": self.train.len(),
            "n_params": self.params.len(),
            "measurement": format!("{:?}", self.config.measurement).to_lowercase(),
            "position_rmse_before_m": num(self.before_train.position_rmse),
            "position_rmse_after_m": num(self.after_train.position_rmse),
            "position_max_before_m": num(self.before_train.position_max),
            "position_max_after_m": num(self.after_train.position_max),
            "outliers_excluded": self.fit.excluded,
            "frames_start": self.init_note,
            "wall_time_s": wall_time_s,
        });
        let o = s.as_object_mut().unwrap();
        // The project's (FIGAROH keys ignored, ...), then the run's.
        let warnings: Vec<&String> = self
            .config
            .project_warnings
            .iter()
            .chain(&self.warnings)
            .collect();
        o.insert("warnings".into(), json!(warnings));
        if orient {
            o.insert(
                "orientation_rmse_before_rad".into(),
                num(self.before_train.orientation_rmse),
            );
            o.insert(
                "orientation_rmse_after_rad".into(),
                num(self.after_train.orientation_rmse),
            );
        }
        if let Some(ib) = &self.identity_before {
            o.insert(
                "position_rmse_identity_frames_m".into(),
                num(ib.position_rmse),
            );
            if orient {
                o.insert(
                    "orientation_rmse_identity_frames_rad".into(),
                    num(ib.orientation_rmse),
                );
            }
        }
        if let (Some(b), Some(a)) = (&self.before_heldout, &self.after_heldout) {
            o.insert("n_heldout".into(), json!(self.heldout.len()));
            o.insert("heldout_source".into(), json!(self.heldout_source));
            o.insert(
                "heldout_position_rmse_before_m".into(),
                num(b.position_rmse),
            );
            o.insert("heldout_position_rmse_after_m".into(), num(a.position_rmse));
            if orient {
                o.insert(
                    "heldout_orientation_rmse_before_rad".into(),
                    num(b.orientation_rmse),
                );
                o.insert(
                    "heldout_orientation_rmse_after_rad".into(),
                    num(a.orientation_rmse),
                );
            }
        }
        if let Some(e) = urdf_check {
            o.insert("calibrated_urdf_max_pose_error".into(), num(e));
        }
        let per = |st: &ErrorStats, st2: &ErrorStats, ps: &[Posture]| {
            json!({
                "line": ps.iter().map(|p| p.line).collect::<Vec<_>>(),
                "position_before_m": nums(&st.position),
                "position_after_m": nums(&st2.position),
                "orientation_before_rad": nums(&st.orientation),
                "orientation_after_rad": nums(&st2.orientation),
            })
        };
        o.insert(
            "per_posture".into(),
            per(&self.before_train, &self.after_train, &self.train),
        );
        if let (Some(b), Some(a)) = (&self.before_heldout, &self.after_heldout) {
            o.insert("per_heldout_posture".into(), per(b, a, &self.heldout));
        }
        o.insert("frames".into(), self.frames_json());
        o.insert(
            "parameters".into(),
            Value::Array(
                self.params
                    .iter()
                    .map(|p| {
                        json!({"name": p.name, "value": p.value, "std": num(p.std),
                               "std_percent": num(p.std_percent), "expression": p.expression})
                    })
                    .collect(),
            ),
        );
        s
    }

    /// A short text report for the terminal.
    pub fn text_report(&self) -> String {
        use std::fmt::Write;
        let mut t = String::new();
        let mm = |x: f64| x * 1e3;
        let _ = writeln!(
            t,
            "{}: {} postures ({} held out), {} parameters identified ({} absorbed), {} after {} iterations",
            self.config.path.display(),
            self.train.len(),
            self.heldout.len(),
            self.params.len(),
            self.absorbed.len(),
            self.fit.status,
            self.fit.iterations
        );
        for w in &self.warnings {
            let _ = writeln!(t, "warning: {w}");
        }
        let _ = writeln!(
            t,
            "position RMSE [mm]: before {:.3}, after {:.3}",
            mm(self.before_train.position_rmse),
            mm(self.after_train.position_rmse)
        );
        if self.config.measures_orientation() {
            let _ = writeln!(
                t,
                "orientation RMSE [deg]: before {:.3}, after {:.3}",
                self.before_train.orientation_rmse.to_degrees(),
                self.after_train.orientation_rmse.to_degrees()
            );
        }
        if let (Some(b), Some(a)) = (&self.before_heldout, &self.after_heldout) {
            let _ = writeln!(
                t,
                "held-out position RMSE [mm]: before {:.3}, after {:.3}",
                mm(b.position_rmse),
                mm(a.position_rmse)
            );
        }
        for w in &self.config.project_warnings {
            let _ = writeln!(t, "warning: {w}");
        }
        if !self.fit.excluded.is_empty() {
            let lines: Vec<u32> = self
                .fit
                .excluded
                .iter()
                .map(|&i| self.train[i].line)
                .collect();
            let _ = writeln!(t, "outliers excluded (data lines): {lines:?}");
        }
        let _ = writeln!(
            t,
            "{:<32} {:>14} {:>12} {:>9}",
            "parameter", "value", "std", "std%"
        );
        for p in &self.params {
            let _ = writeln!(
                t,
                "{:<32} {:>14.6e} {:>12.3e} {:>9.2}",
                p.name, p.value, p.std, p.std_percent
            );
        }
        t
    }
}
