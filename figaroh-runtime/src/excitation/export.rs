//! What `figaroh excite postures` writes: the chosen postures in FIGAROH's format
//! (`postures.yaml`, which `figaroh excite` and FIGAROH read back as candidates) and
//! as CSV, and `summary.json`; and the design file `--evaluate` reads.

use super::design::Criteria;
use super::subset::KRule;
use super::PostureDesign;
use crate::Error;
use serde::Deserialize;
use serde_json::{json, Value};
use std::path::Path;

/// A design to evaluate (`--evaluate DESIGN.yaml`).
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct DesignFile {
    /// Candidate indices (0-based, into the candidates as listed or drawn).
    pub candidate_indices: Vec<usize>,
    /// Their weights (default equal; normalised to sum 1).
    pub weights: Option<Vec<f64>>,
}

/// Reads a design file.
pub(crate) fn read_design(path: &Path) -> Result<(DesignFile, String), Error> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, "cannot read", &e))?;
    let d = serde_yaml::from_str(&text).map_err(|e| Error::yaml(path, &e))?;
    Ok((d, text))
}

/// The error of a design file about `key` (`candidate_indices`, `weights`), at its
/// line when found.
pub(crate) fn design_error(path: &Path, text: &str, message: String) -> Error {
    let key = if message.starts_with("weights") {
        "weights"
    } else {
        "candidate_indices"
    };
    let e = Error::in_file(path, message);
    match figaroh_codegen::project::locate(text, &[key]) {
        Some(l) => e.with_line(l),
        None => e,
    }
}

/// A float as the shortest text that reads back to the same value.
fn num(x: f64) -> String {
    format!("{x:?}")
}

impl PostureDesign {
    /// The chosen postures' joint values (columns [`Candidates::names`](super::Candidates)).
    fn chosen_rows(&self) -> Vec<&Vec<f64>> {
        self.chosen
            .indices
            .iter()
            .map(|&i| &self.candidates.values[i])
            .collect()
    }

    /// `postures.yaml`: FIGAROH's `calibration_joint_names` and
    /// `calibration_joint_configurations` of the chosen postures.
    pub fn postures_yaml(&self) -> String {
        let mut s = format!(
            "# {} postures chosen by `figaroh excite postures` from {} ({}).\n\
             # Candidate indices (0-based): [{}]\n",
            self.chosen.k,
            self.config.path().display(),
            self.candidates.source,
            self.chosen
                .indices
                .iter()
                .map(|i| i.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        );
        s += &format!(
            "calibration_joint_names: [{}]\ncalibration_joint_configurations:\n",
            self.candidates.names.join(", ")
        );
        for row in self.chosen_rows() {
            let v: Vec<String> = row.iter().map(|&x| num(x)).collect();
            s += &format!("  - [{}]\n", v.join(", "));
        }
        s
    }

    /// `postures.csv`: a header of joint names, one line per chosen posture.
    pub fn postures_csv(&self) -> String {
        let mut s = self.candidates.names.join(",") + "\n";
        for row in self.chosen_rows() {
            let v: Vec<String> = row.iter().map(|&x| num(x)).collect();
            s += &(v.join(",") + "\n");
        }
        s
    }

    /// Why k was chosen, in words.
    pub fn k_reason(&self) -> String {
        let range = format!(
            "of the O1 of the top-k candidates by optimal weight, equally weighted, for k from {} \
             (FIGAROH's floor(n / rows) + 1) to {}",
            self.k_min,
            self.curve.last().map_or(self.k_min, |p| p.k)
        );
        match self.chosen.rule {
            KRule::Peak => format!("the peak of the curve {range}"),
            KRule::Plateau => format!(
                "the smallest k within {} of the peak of the curve {range}",
                self.config.plateau
            ),
        }
    }

    /// `summary.json` (`evaluated`: the `--evaluate` design's criteria).
    pub fn summary(&self, evaluated: Option<&Criteria>, total_s: f64) -> Value {
        let crit = |c: &Criteria| json!({"log_det": c.log_det, "O1": c.o1, "O2": c.o2, "O3": c.o3});
        let mut optimum = crit(&self.optimum.criteria);
        optimum["certificate_gap"] = json!(self.optimum.gap);
        optimum["certified"] = json!(self.optimum.certified);
        optimum["tolerance"] = json!(self.config.tolerance);
        optimum["iterations"] = json!(self.optimum.iterations);
        optimum["d_efficiency_lower_bound"] = json!(1.0 / (1.0 + self.optimum.gap));
        optimum["support"] = json!(self.support());
        optimum["support_weight"] = json!(super::SUPPORT_WEIGHT);
        let mut chosen = crit(&self.chosen.criteria);
        let n = self.n_params() as f64;
        chosen["k"] = json!(self.chosen.k);
        chosen["indices"] = json!(self.chosen.indices);
        chosen["rule"] = json!(match self.chosen.rule {
            KRule::Plateau => "plateau",
            KRule::Peak => "peak",
        });
        chosen["why"] = json!(self.k_reason());
        chosen["d_efficiency"] =
            json!(((self.chosen.criteria.log_det - self.optimum.criteria.log_det) / n).exp());
        chosen["exchange"] = json!({
            "swaps": self.chosen.exchange.swaps,
            "log_det_before": self.chosen.exchange.log_det_before,
            "log_det_after": self.chosen.exchange.log_det_after,
        });
        let mut timings = serde_json::Map::new();
        for (k, v) in &self.timings {
            timings.insert(k.to_string(), json!(v));
        }
        timings.insert("total".into(), json!(total_s));
        let c = &self.config.calibration;
        let mut s = json!({
            "project": c.path.display().to_string(),
            "urdf": c.urdf.display().to_string(),
            "status": if self.optimum.certified { "certified" } else { "not certified" },
            "candidates": {
                "source": self.candidates.source,
                "count": self.candidates.q.len(),
                "feasible": self.filtered.feasible.len(),
                "outside_workspace": self.filtered.outside_workspace,
                "infeasible": self.filtered.infeasible,
                "joints": self.candidates.names,
                "defaulted_joints": self.defaulted_joints,
            },
            "parameters": {
                "identifiable": self.n_params(),
                "all": self.cm.n_params(),
                "names": self.param_names(),
                "rows_per_posture": self.info.rows,
                "noise_std": [c.position_std, c.orientation_std],
            },
            "optimum": optimum,
            "k_min": self.k_min,
            "plateau": self.config.plateau,
            "curve": self.curve.iter().map(|p| json!({
                "k": p.k, "log_det": p.log_det, "O1": p.o1, "d_efficiency": p.efficiency,
            })).collect::<Vec<_>>(),
            "chosen": chosen,
            "timings_s": timings,
        });
        if let Some(e) = evaluated {
            s["evaluated"] = crit(e);
        }
        s
    }

    /// The terminal report.
    pub fn text_report(&self, evaluated: Option<&Criteria>) -> String {
        let o = &self.optimum;
        let mut s = format!(
            "{} candidates ({}), {} feasible ({} outside the workspace, {} self-colliding or \
             otherwise infeasible); {} identifiable parameters, {} rows per posture\n",
            self.candidates.q.len(),
            self.candidates.source,
            self.filtered.feasible.len(),
            self.filtered.outside_workspace,
            self.filtered.infeasible,
            self.n_params(),
            self.info.rows
        );
        s += &format!(
            "optimum: log det {:.6}, O1 {:.6e}, O2 {:.4e}, O3 {:.6e}; {} postures of weight > {:e}\n",
            o.criteria.log_det,
            o.criteria.o1,
            o.criteria.o2,
            o.criteria.o3,
            self.support(),
            super::SUPPORT_WEIGHT
        );
        s += &if o.certified {
            format!(
                "certificate: certified, gap max_i tr(M^-1 X_i)/n - 1 = {:.3e} <= {:e} ({} iterations)\n",
                o.gap, self.config.tolerance, o.iterations
            )
        } else {
            format!(
                "certificate: NOT CERTIFIED: gap {:.3e} > {:e} after {} iterations (the cap)\n",
                o.gap, self.config.tolerance, o.iterations
            )
        };
        let ch = &self.chosen;
        s += &format!(
            "chosen: k = {} ({}); log det {:.6}, O1 {:.6e}, O2 {:.4e}, O3 {:.6e}; exchange: {} swaps\n",
            ch.k,
            self.k_reason(),
            ch.criteria.log_det,
            ch.criteria.o1,
            ch.criteria.o2,
            ch.criteria.o3,
            ch.exchange.swaps
        );
        if let Some(e) = evaluated {
            s += &format!(
                "evaluated: log det {:.6}, O1 {:.6e}, O2 {:.4e}, O3 {:.6e}\n",
                e.log_det, e.o1, e.o2, e.o3
            );
        }
        s
    }
}
