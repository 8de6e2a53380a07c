//! What `figaroh excite motion` writes: `trajectory.csv` (t, then q, v, a and the
//! nominal torque of every active joint, at `ts`: what a controller plays),
//! `waypoints.yaml` (the segments' waypoints and the static postures), `summary.json`.

use super::problem::Kind;
use super::{KindMargins, MotionDesign, Solve};
use serde_json::{json, Value};

fn num(x: f64) -> String {
    format!("{x:.10e}")
}

fn margins_json(m: &KindMargins) -> Value {
    let mut o = serde_json::Map::new();
    for (k, v) in &m.0 {
        o.insert(k.name().into(), v.map_or(Value::Null, |x| json!(x)));
    }
    Value::Object(o)
}

fn finite(x: f64) -> Value {
    if x.is_finite() {
        json!(x)
    } else {
        Value::Null
    }
}

fn solve_json(s: &Solve) -> Value {
    json!({
        "starts": s.starts,
        "feasible_starts": s.feasible_starts,
        "kept_start": s.kept,
        "per_start": s.per_start.iter().map(|(st, v, c)| json!({"status": st.name(), "violation": v, "criterion": finite(*c)})).collect::<Vec<_>>(),
        "status": s.status.name(),
        "iterations": s.iterations,
        "all_starts": {"iterations": s.total.0, "evaluations_with_derivatives": s.total.1, "evaluations_values_only": s.total.2},
        "seconds": s.seconds,
        "criterion_per_iteration": s.history,
    })
}

impl MotionDesign {
    /// `trajectory.csv`.
    pub fn trajectory_csv(&self) -> String {
        let mut head = vec!["t".to_string()];
        for p in ["q", "v", "a", "tau"] {
            head.extend(self.joints.iter().map(|j| format!("{p}_{j}")));
        }
        let mut s = head.join(",") + "\n";
        for (t, q, v, a, tau) in &self.trajectory {
            let mut row = vec![format!("{t:.6}")];
            for x in [q, v, a, tau] {
                row.extend(x.iter().map(|&x| num(x)));
            }
            s += &(row.join(",") + "\n");
        }
        s
    }

    /// `waypoints.yaml`.
    pub fn waypoints_yaml(&self) -> String {
        let list = |v: &[f64]| {
            format!(
                "[{}]",
                v.iter().map(|&x| num(x)).collect::<Vec<_>>().join(", ")
            )
        };
        let mut s = String::from(
            "# figaroh excite motion: cubic splines at rest at both ends of every segment,\n\
             # through these waypoints (active joints' values, rad or m)\n",
        );
        s += &format!("joints: [{}]\n", self.joints.join(", "));
        s += &format!("spacing: {}\nts: {}\n", self.spacing, self.ts);
        s += "segments:\n";
        for seg in &self.segments {
            s += "  - waypoints:\n";
            for w in &seg.waypoints {
                s += &format!("      - {}\n", list(w));
            }
        }
        s += "postures:\n";
        for p in &self.postures {
            s += &format!("  - {}\n", list(&p.theta));
        }
        if self.postures.is_empty() {
            s.truncate(s.len() - "postures:\n".len());
            s += "postures: []\n";
        }
        s
    }

    /// `summary.json`.
    pub fn summary(&self) -> Value {
        let segments: Vec<Value> = self
            .segments
            .iter()
            .map(|s| {
                json!({
                    "feasible": s.feasible,
                    "min_margin": margins_json(&s.margins),
                    "whole_spline_min_margin": margins_json(&s.whole_spline),
                    "criterion_start": s.criterion_start,
                    "criterion_end": s.criterion_end,
                    "condition_number_start": finite(s.condition_number_start),
                    "condition_number_end": finite(s.condition_number_end),
                    "solver": solve_json(&s.solve),
                })
            })
            .collect();
        let postures: Vec<Value> = self
            .postures
            .iter()
            .map(|p| {
                json!({
                    "feasible": p.feasible,
                    "min_margin": margins_json(&p.margins),
                    "criterion": p.criterion,
                    "solver": solve_json(&p.solve),
                })
            })
            .collect();
        let lim = &self.limits;
        json!({
            "feasible": self.feasible(),
            "criterion": self.criterion.name(),
            "criterion_reported": "criterion_start/_end: log det(W^T W + delta I) of the stacked base regressor W (unweighted), whatever the criterion optimised",
            "margin_units": {"position": "rad or m", "velocity": "rad/s or m/s", "torque": "N m or N",
                             "collision": "m beyond min_distance", "workspace": "m inside the box"},
            "joints": self.joints,
            "limits": {"lower": lim.lower, "upper": lim.upper, "velocity": lim.velocity, "torque": lim.torque},
            "n_base": {"dynamic": self.n_base.0, "static": self.n_base.1},
            "ts": self.ts,
            "spacing": self.spacing,
            "samples": self.trajectory.len(),
            "duration_s": self.trajectory.last().map_or(0.0, |t| t.0),
            "postures": postures,
            "postures_reason": self.postures_reason,
            "segments": segments,
            "stack": {
                "criterion_start": self.stack_criterion.0,
                "criterion_end": self.stack_criterion.1,
                "condition_number_start": finite(self.stack_condition.0),
                "condition_number_end": finite(self.stack_condition.1),
            },
            "solver": "SQP (BFGS, elastic l-infinity QP on clarabel, trust region; figaroh_runtime::solve::sqp)",
            "gradients": "dual numbers through the f64 regressor (criterion, torques); central differences (collision, workspace)",
            "warnings": self.warnings,
            "wall_time_s": self.wall_time_s,
        })
    }

    /// The terminal report.
    pub fn text_report(&self) -> String {
        let mut s = String::new();
        s += &format!(
            "{} active joints, {} dynamic and {} static base parameters\n",
            self.joints.len(),
            self.n_base.0,
            self.n_base.1
        );
        if !self.postures.is_empty() {
            s += &format!(
                "step 1: {} static postures ({})\n",
                self.postures.len(),
                self.postures_reason
            );
        }
        let m = |x: Option<f64>| x.map_or("-".to_string(), |x| format!("{x:.3}"));
        if self.criterion != super::Criterion::DOptimal {
            s += &format!(
                "criterion optimised: {} (log det and the condition number reported)\n",
                self.criterion.name()
            );
        }
        s += "step 2: segment  feasible  log det start -> end   cond start -> end   min margin pos/vel/torque/collision  starts ok  iterations\n";
        for (i, g) in self.segments.iter().enumerate() {
            s += &format!(
                "        {:>7}  {:>8}  {:>9.2} -> {:<9.2}  {:>8.1} -> {:<8.1}  {}/{}/{}/{}  {}/{}  {}\n",
                i + 1,
                if g.feasible { "yes" } else { "NO" },
                g.criterion_start,
                g.criterion_end,
                g.condition_number_start,
                g.condition_number_end,
                m(g.margins.get(Kind::Position).zip(g.whole_spline.get(Kind::Position)).map(|(a, b)| a.min(b))),
                m(g.margins.get(Kind::Velocity)),
                m(g.margins.get(Kind::Torque)),
                m(g.whole_spline.get(Kind::Collision)),
                g.solve.feasible_starts,
                g.solve.starts,
                g.solve.iterations
            );
        }
        s += &format!(
            "stacked: log det {:.2} -> {:.2}, condition number {:.1} -> {:.1} ({} samples, {:.2} s of motion)\n",
            self.stack_criterion.0,
            self.stack_criterion.1,
            self.stack_condition.0,
            self.stack_condition.1,
            self.trajectory.len(),
            self.trajectory.last().map_or(0.0, |t| t.0)
        );
        s += &format!("designed in {:.2} s\n", self.wall_time_s);
        s
    }
}
