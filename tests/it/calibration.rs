//! Geometric calibration end to end: the calibration Jacobian against finite
//! differences, the number of identifiable parameters against numpy, known-truth
//! simulations (UR10 camera, TIAGo motion capture, a TALOS arm touching a plane) with
//! 0.1 mm noise, the shipped examples against FIGAROH 1.0.2's figures, and bad input.

use figaroh_codegen::algo::{forward_kinematics, frame_placement, Workspace};
use figaroh_codegen::model::{LoadOptions, MimicPolicy, Model};
use figaroh_codegen::sampling::{random_configuration, Rng};
use figaroh_codegen::spatial::{rpy_to_matrix, Mat3, Se3, Vec3};
use figaroh_runtime::calibration::{
    exp3, identifiable, load_model, matrix_to_rpy, CalibModel, CalibrationConfig, Group, Overrides,
    Posture,
};
use figaroh_runtime::commands::calibrate::calibrate_command;
use serde_json::Value;
use std::path::{Path, PathBuf};

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("figaroh-calib-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

struct Robot {
    urdf: &'static str,
    tool: &'static str,
}

const UR10: Robot = Robot {
    urdf: "models/ur10/ur10_robot.urdf",
    tool: "wrist_3_link",
};
const TIAGO: Robot = Robot {
    urdf: "models/tiago/tiago_48_schunk.urdf",
    tool: "wrist_ft_tool_link",
};
const TALOS: Robot = Robot {
    urdf: "models/talos/talos_full_v2.urdf",
    tool: "gripper_left_base_link",
};

fn project_yaml(r: &Robot, level: &str, measure: &str, extra: &str, data: &str) -> String {
    format!(
        "robot:\n  urdf: {}\n  mimic: independent\ncalibration:\n  calib_level: {level}\n  base_frame: universe\n  tool_frame: {}\n  markers:\n    - ref_joint: x\n      measure: {measure}\n  data_file: {data}\n{extra}",
        repo().join(r.urdf).display(),
        r.tool
    )
}

fn config(r: &Robot, level: &str, measure: &str, extra: &str) -> CalibrationConfig {
    CalibrationConfig::parse(
        &project_yaml(r, level, measure, extra, "unused.csv"),
        Path::new("test.yaml"),
        None,
    )
    .unwrap()
}

fn postures(cm: &CalibModel, n: usize, seed: u64) -> Vec<Posture> {
    let mut rng = Rng::new(seed);
    (0..n)
        .map(|i| Posture {
            line: i as u32 + 2,
            q: random_configuration(&cm.model, &mut rng),
            measured: vec![[0.0; 6]; cm.masks.len()],
        })
        .collect()
}

/// Central differences of the weighted residuals against the analytic Jacobian, at
/// non-zero parameters (frames and joint errors of a few mm / mrad).
fn check_jacobian(r: &Robot, level: &str, measure: &str, extra: &str) {
    let cfg = config(r, level, measure, extra);
    let cm = CalibModel::new(load_model(&cfg).unwrap(), &cfg).unwrap();
    let ps = postures(&cm, 5, 7);
    let mut rng = Rng::new(3);
    let theta: Vec<f64> = cm
        .params
        .iter()
        .map(|p| match p.group {
            Group::Base | Group::Tip(_) => rng.range(-0.5, 0.5),
            Group::Plane => rng.range(-0.2, 0.2),
            Group::Joint(_) => rng.range(-0.01, 0.01),
        })
        .collect();
    // Measurements away from the model so that orientation errors are not zero.
    let mut ps = ps;
    for p in &mut ps {
        p.measured = vec![[0.3, -0.2, 0.5, 0.2, -0.4, 1.0]; cm.masks.len()];
    }
    let ev = cm.evaluate(&theta, &ps, true);
    let j = ev.jacobian.unwrap();
    let h = 1e-6;
    let mut worst: f64 = 0.0;
    for c in 0..theta.len() {
        let mut tp = theta.clone();
        tp[c] += h;
        let rp = cm.evaluate(&tp, &ps, false).residuals;
        tp[c] -= 2.0 * h;
        let rm = cm.evaluate(&tp, &ps, false).residuals;
        for row in 0..rp.len() {
            let fd = (rp[row] - rm[row]) / (2.0 * h);
            // Rows are weighted by 1/std = 1000: relative to the larger of 1 and |J|.
            worst = worst.max((fd - j[(row, c)]).abs() / j[(row, c)].abs().max(1.0));
        }
    }
    println!(
        "{}/{level}/{measure}: worst relative |J - FD| = {worst:.2e}",
        r.urdf
    );
    // Central differences with h = 1e-6 on residuals of size ~1e3: ~1e-6 round-off.
    assert!(worst < 1e-5, "{}: {worst}", r.urdf);
}

#[test]
fn calibration_jacobian_matches_finite_differences() {
    let pose6 = "[True, True, True, True, True, True]";
    let pos3 = "[True, True, True, False, False, False]";
    check_jacobian(&UR10, "full_params", pose6, "");
    check_jacobian(&UR10, "joint_offset", pose6, "");
    check_jacobian(
        &UR10,
        "full_params",
        "[True, False, True, False, True, True]",
        "",
    );
    check_jacobian(&TIAGO, "full_params", pos3, "");
    check_jacobian(&TALOS, "full_params", pos3, "  measurement: plane\n");
}

/// Identifiable parameters at 60 random postures with a generic marker offset,
/// against the rank of the same stacked matrix built by numpy + Pinocchio 4.1.0
/// (`computeFrameKinematicRegressor(LOCAL)`, base twist columns
/// `Ad(oMtool^-1)`, joint-offset columns `K_j S_j` with `S_j` from
/// `computeJointJacobian` (LOCAL), marker position `Ad(SE3(I, p)^-1)` rows, tip
/// columns, unit-norm columns, `sum(svd > 1e-8 s_max)`, 60 postures drawn uniformly
/// within the limits): UR10 full pose 30, position 27, joint offsets 16 / 13 (the
/// first offset is a base rotation, the last a tip rotation); TIAGo position 33 (36
/// full pose); TALOS torso + left arm position 39.
#[test]
fn identifiable_parameter_counts_match_numpy() {
    let pose6 = "[True, True, True, True, True, True]";
    let pos3 = "[True, True, True, False, False, False]";
    for (r, level, measure, tip, want) in [
        (&UR10, "full_params", pose6, [0.03, -0.12, 0.01], 30),
        (&UR10, "full_params", pos3, [0.03, -0.12, 0.01], 27),
        (&UR10, "joint_offset", pose6, [0.03, -0.12, 0.01], 16),
        (&UR10, "joint_offset", pos3, [0.03, -0.12, 0.01], 13),
        (&TIAGO, "full_params", pos3, [0.05, 0.0, 0.07], 33),
        (&TIAGO, "full_params", pose6, [0.05, 0.0, 0.07], 36),
        (&TALOS, "full_params", pos3, [0.0, 0.0, -0.1], 39),
    ] {
        let cfg = config(r, level, measure, "");
        let cm = CalibModel::new(load_model(&cfg).unwrap(), &cfg).unwrap();
        let ps = postures(&cm, 60, 11);
        let mut theta = vec![0.0; cm.n_params()];
        let s = cm.group_start(Group::Tip(0)).unwrap();
        theta[s..s + 3].copy_from_slice(&tip);
        let ev = cm.evaluate(&theta, &ps, true);
        let b = identifiable(ev.jacobian.as_ref().unwrap(), 1e-8);
        assert_eq!(b.rank, want, "{} {level} {measure}", r.urdf);
        assert_eq!(b.rank_pivoted, want, "{} {level} {measure}", r.urdf);
        // At most 4 per revolute joint, 2 per prismatic.
        for &j in &cm.chain {
            let n = b
                .independent
                .iter()
                .filter(|&&i| cm.params[i].group == Group::Joint(j))
                .count();
            assert!(n <= 4, "{}: {n} for {}", r.urdf, cm.model.joints[j].name);
        }
    }
}

/// A simulated robot: the nominal URDF with joint errors applied as the calibration
/// model defines them (`placement * SE3(exp3(dphi), dp)`), measured through the
/// rigid-body forward kinematics of `figaroh_codegen` (not the calibration model).
struct Truth {
    model: Model,
    base: Se3<f64>,
    tips: Vec<Se3<f64>>,
    values: Vec<(String, f64)>,
}

fn xyz_rpy(x: [f64; 6]) -> Se3<f64> {
    Se3 {
        rot: Mat3(rpy_to_matrix([x[3], x[4], x[5]])),
        trans: Vec3([x[0], x[1], x[2]]),
    }
}

impl Truth {
    fn new(urdf: &str, base: [f64; 6], tips: &[[f64; 6]], joints: &[(String, f64)]) -> Truth {
        let opts = LoadOptions {
            mimic: MimicPolicy::Independent,
            ..Default::default()
        };
        let mut model = Model::from_urdf_file(repo().join(urdf), &opts).unwrap();
        let comps = ["d_px_", "d_py_", "d_pz_", "d_phix_", "d_phiy_", "d_phiz_"];
        let mut per_joint: std::collections::BTreeMap<String, [f64; 6]> = Default::default();
        for (name, v) in joints {
            let (c, jn) = comps
                .iter()
                .enumerate()
                .find_map(|(c, p)| name.strip_prefix(p).map(|j| (c, j.to_string())))
                .unwrap();
            per_joint.entry(jn).or_default()[c] = *v;
        }
        for (jn, x) in &per_joint {
            let j = model.joint_index(jn).unwrap();
            let d = Se3 {
                rot: Mat3(exp3([x[3], x[4], x[5]])),
                trans: Vec3([x[0], x[1], x[2]]),
            };
            model.joints[j].placement = model.joints[j].placement * d;
        }
        let mut values = joints.to_vec();
        let bn = [
            "base_px",
            "base_py",
            "base_pz",
            "base_phix",
            "base_phiy",
            "base_phiz",
        ];
        values.extend(bn.iter().zip(base).map(|(n, v)| (n.to_string(), v)));
        let tn = ["pEEx", "pEEy", "pEEz", "phiEEx", "phiEEy", "phiEEz"];
        for (k, t) in tips.iter().enumerate() {
            values.extend(
                tn.iter()
                    .zip(t)
                    .map(|(n, v)| (format!("{n}_{}", k + 1), *v)),
            );
        }
        Truth {
            model,
            base: xyz_rpy(base),
            tips: tips.iter().map(|t| xyz_rpy(*t)).collect(),
            values,
        }
    }

    /// A CSV of `n` postures: chain joint angles, marker components with Gaussian
    /// noise (`noise_p` m on positions, `noise_o` rad about a random axis).
    fn csv(&self, tool: &str, chain: &[String], n: usize, seed: u64, noise: (f64, f64)) -> String {
        let m = &self.model;
        let tool = m.frame_index(tool).unwrap();
        let mut rng = Rng::new(seed);
        let mut ws = Workspace::<f64>::new(m);
        let mut s = chain.join(",");
        for k in 1..=self.tips.len() {
            s.push_str(&format!(",x{k},y{k},z{k},phix{k},phiy{k},phiz{k}"));
        }
        s.push('\n');
        for _ in 0..n {
            let q = random_configuration(m, &mut rng);
            forward_kinematics(m, &mut ws, &q);
            let o_m_t = frame_placement(m, &ws, tool);
            let mut row: Vec<String> = chain
                .iter()
                .map(|jn| q[m.joints[m.joint_index(jn).unwrap()].idx_q].to_string())
                .collect();
            for tip in &self.tips {
                let w = self.base * o_m_t * *tip;
                let dp: Vec<f64> = (0..3).map(|_| noise.0 * rng.normal()).collect();
                let dw = [0; 3].map(|_| noise.1 * rng.normal());
                let rot = (w.rot * Mat3(exp3(dw))).0;
                let rpy = matrix_to_rpy(&rot);
                for c in 0..3 {
                    row.push((w.trans.0[c] + dp[c]).to_string());
                }
                row.extend(rpy.iter().map(|x| x.to_string()));
            }
            s.push_str(&row.join(","));
            s.push('\n');
        }
        s
    }
}

fn run(dir: &Path, yaml: &str, holdout: Option<usize>) -> Value {
    let p = dir.join("project.yaml");
    std::fs::write(&p, yaml).unwrap();
    let o = Overrides {
        holdout_every: holdout,
        solver: None,
        mimic_independent: false,
    };
    calibrate_command(&p, None, &dir.join("out"), true, &o)
        .unwrap()
        .summary
}

/// Simulates `robot` with the truth, calibrates, and checks every identified
/// parameter within 3 sigma of its true value.
fn known_truth(r: &Robot, measure: &str, base: [f64; 6], tip: [f64; 6], n: usize, label: &str) {
    let dir = tmp(label);
    let extra = "  position_std: 1.0e-4\n  orientation_std: 1.0e-4\n  outlier_eps: 0.01\n";
    let yaml = project_yaml(r, "full_params", measure, extra, "data.csv");
    let cfg = CalibrationConfig::parse(&yaml, &dir.join("project.yaml"), None).unwrap();
    let cm = CalibModel::new(load_model(&cfg).unwrap(), &cfg).unwrap();
    let chain: Vec<String> = cm
        .chain
        .iter()
        .map(|&j| cm.model.joints[j].name.clone())
        .collect();
    // 1. Which joint parameters are identifiable: noise-free, nominal joints.
    let nominal = Truth::new(r.urdf, base, &[tip], &[]);
    std::fs::write(
        dir.join("data.csv"),
        nominal.csv(r.tool, &chain, n, 5, (0.0, 0.0)),
    )
    .unwrap();
    let s0 = run(&dir, &yaml, Some(0));
    let names: Vec<String> = s0["parameters"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["name"].as_str().unwrap().to_string())
        .collect();
    assert!(
        s0["position_rmse_after_m"].as_f64().unwrap() < 1e-9,
        "{label}: noise-free nominal data must fit exactly: {}",
        s0["position_rmse_after_m"]
    );
    // 2. Truth: a few mm / mrad on every identifiable joint parameter.
    let mut rng = Rng::new(99);
    let joints: Vec<(String, f64)> = names
        .iter()
        .filter(|n| n.starts_with("d_"))
        .map(|n| {
            let scale = if n.starts_with("d_phi") { 3e-3 } else { 2e-3 };
            (n.clone(), scale * rng.range(-1.0, 1.0))
        })
        .collect();
    let truth = Truth::new(r.urdf, base, &[tip], &joints);
    std::fs::write(
        dir.join("data.csv"),
        truth.csv(r.tool, &chain, n, 6, (1e-4, 1e-4)),
    )
    .unwrap();
    let s = run(&dir, &yaml, Some(0));
    assert_eq!(s["status"], "converged", "{label}");
    let got = s["parameters"].as_array().unwrap();
    assert_eq!(got.len(), names.len(), "{label}: same identifiable set");
    let mut z2 = 0.0;
    let mut worst = (0.0, String::new());
    for p in got {
        let name = p["name"].as_str().unwrap();
        let want = truth
            .values
            .iter()
            .find(|(n, _)| n == name)
            .map(|v| v.1)
            .unwrap_or(0.0);
        let z = (p["value"].as_f64().unwrap() - want) / p["std"].as_f64().unwrap();
        z2 += z * z;
        if z.abs() > worst.0 {
            worst = (z.abs(), name.to_string());
        }
    }
    let rms_z = (z2 / got.len() as f64).sqrt();
    println!(
        "{label}: {} parameters, worst |error|/sigma {:.2} ({}), rms {:.2}, RMSE {:.3} mm",
        got.len(),
        worst.0,
        worst.1,
        rms_z,
        s["position_rmse_after_m"].as_f64().unwrap() * 1e3
    );
    assert!(
        worst.0 < 3.0,
        "{label}: {} is {:.2} sigma off",
        worst.1,
        worst.0
    );
    // The sigmas are honest: the normalised errors have unit size on average.
    assert!((0.4..2.0).contains(&rms_z), "{label}: rms z {rms_z}");
    // The noise is 0.1 mm per axis: the fit reaches it (sqrt(3) * 0.1 mm per point).
    let rmse = s["position_rmse_after_m"].as_f64().unwrap();
    assert!(rmse < 2.5e-4, "{label}: {rmse}");
}

#[test]
fn known_truth_ur10_camera_full_pose() {
    known_truth(
        &UR10,
        "[True, True, True, True, True, True]",
        [0.9, 0.3, 0.05, 0.02, -0.03, 1.2],
        [-0.03, -0.12, 0.01, -0.5, 0.01, 0.02],
        60,
        "ur10",
    );
}

#[test]
fn known_truth_tiago_mocap_position() {
    known_truth(
        &TIAGO,
        "[True, True, True, False, False, False]",
        [0.02, 0.22, -0.33, 0.03, 0.004, -0.006],
        [0.05, -0.001, 0.07, 0.0, 0.0, 0.0],
        80,
        "tiago",
    );
}

/// A TALOS torso + left arm touching one unknown plane with its gripper (the
/// whole-body table-contact case, reduced to the shipped arm chain): postures are
/// random, then moved onto the (true, tilted) plane by Newton steps on the joint
/// angles; contact noise 0.1 mm along the normal. The plane's normal and offset are
/// identified with the joint and tip parameters. Contacts alone admit exact
/// degenerate fits (the arm folded so that the point no longer moves, found by LM when
/// unregularised): `coeff_regularize` keeps the corrections physical.
#[test]
fn known_truth_talos_arm_plane_contacts() {
    let dir = tmp("talos-plane");
    let r = &TALOS;
    let extra = "  measurement: plane\n  position_std: 1.0e-4\n  coeff_regularize: 1.0e-3\n  tip_pose: [0.0, 0.0, -0.1, 0.0, 0.0, 0.0]\n";
    let yaml = project_yaml(
        r,
        "full_params",
        "[True, True, True, False, False, False]",
        extra,
        "data.csv",
    );
    let cfg = CalibrationConfig::parse(&yaml, &dir.join("project.yaml"), None).unwrap();
    let cm = CalibModel::new(load_model(&cfg).unwrap(), &cfg).unwrap();
    let chain: Vec<String> = cm
        .chain
        .iter()
        .map(|&j| cm.model.joints[j].name.clone())
        .collect();
    let n_true = {
        let v = [0.08, -0.05, 1.0];
        let n: f64 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
        v.map(|x| x / n.sqrt())
    };
    let tip = [0.01, -0.005, -0.12];
    let d_true = 0.1;
    let contacts = |truth: &Truth, noise: f64, seed: u64| -> String {
        let m = &truth.model;
        let tool = m.frame_index(r.tool).unwrap();
        let idx: Vec<usize> = chain
            .iter()
            .map(|n| m.joints[m.joint_index(n).unwrap()].idx_q)
            .collect();
        let mut ws = Workspace::<f64>::new(m);
        let mut rng = Rng::new(seed);
        let point = |q: &[f64], ws: &mut Workspace<f64>| {
            forward_kinematics(m, ws, q);
            let t = frame_placement(m, ws, tool);
            let p = t.act_point(&Vec3(tip)).0;
            n_true[0] * p[0] + n_true[1] * p[1] + n_true[2] * p[2]
        };
        let mut s = chain.join(",") + "\n";
        let mut rows = 0;
        while rows < 80 {
            let mut q = random_configuration(m, &mut rng);
            let target = d_true + noise * rng.normal();
            let mut ok = false;
            for _ in 0..50 {
                let f = point(&q, &mut ws) - target;
                if f.abs() < 1e-13 {
                    ok = true;
                    break;
                }
                let g: Vec<f64> = idx
                    .iter()
                    .map(|&i| {
                        let mut qp = q.clone();
                        qp[i] += 1e-7;
                        (point(&qp, &mut ws) - target - f) / 1e-7
                    })
                    .collect();
                let g2: f64 = g.iter().map(|x| x * x).sum();
                for (k, &i) in idx.iter().enumerate() {
                    q[i] -= f * g[k] / g2;
                }
            }
            // Keep postures that converged inside the joint limits.
            let inside = idx.iter().zip(&chain).all(|(&i, n)| {
                let j = &m.joints[m.joint_index(n).unwrap()];
                q[i] >= j.limits.lower[0] && q[i] <= j.limits.upper[0]
            });
            if ok && inside {
                let row: Vec<String> = idx.iter().map(|&i| q[i].to_string()).collect();
                s.push_str(&(row.join(",") + "\n"));
                rows += 1;
            }
        }
        s
    };
    let nominal = Truth::new(
        r.urdf,
        [0.0; 6],
        &[[tip[0], tip[1], tip[2], 0.0, 0.0, 0.0]],
        &[],
    );
    std::fs::write(dir.join("data.csv"), contacts(&nominal, 0.0, 21)).unwrap();
    let s0 = run(&dir, &yaml, Some(0));
    assert!(
        s0["position_rmse_after_m"].as_f64().unwrap() < 1e-9,
        "{}",
        s0["position_rmse_after_m"]
    );
    let names: Vec<String> = s0["parameters"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["name"].as_str().unwrap().to_string())
        .collect();
    assert!(
        names.iter().any(|n| n == "plane_d") && names.iter().any(|n| n == "plane_a"),
        "{names:?}"
    );
    let mut rng = Rng::new(7);
    let joints: Vec<(String, f64)> = names
        .iter()
        .filter(|n| n.starts_with("d_"))
        .map(|n| (n.clone(), 2e-3 * rng.range(-1.0, 1.0)))
        .collect();
    let truth = Truth::new(
        r.urdf,
        [0.0; 6],
        &[[tip[0], tip[1], tip[2], 0.0, 0.0, 0.0]],
        &joints,
    );
    std::fs::write(dir.join("data.csv"), contacts(&truth, 1e-4, 22)).unwrap();
    let s = run(&dir, &yaml, Some(0));
    assert_eq!(s["status"], "converged");
    let mut worst = (0.0, String::new());
    for p in s["parameters"].as_array().unwrap() {
        let name = p["name"].as_str().unwrap();
        if name.starts_with("plane_") {
            continue; // in the fitted plane's own frame: checked below in the base frame
        }
        let want = truth
            .values
            .iter()
            .find(|(n, _)| n == name)
            .map(|v| v.1)
            .unwrap_or(0.0);
        let z = (p["value"].as_f64().unwrap() - want) / p["std"].as_f64().unwrap();
        if z.abs() > worst.0 {
            worst = (z.abs(), name.to_string());
        }
    }
    let pl = &s["frames"]["plane"];
    let n: Vec<f64> = pl["normal_in_base_frame"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    let angle = (n[0] * n_true[0] + n[1] * n_true[1] + n[2] * n_true[2])
        .clamp(-1.0, 1.0)
        .acos();
    let dd = pl["offset_m"].as_f64().unwrap() - d_true;
    println!(
        "talos plane: {} parameters, worst |error|/sigma {:.2} ({}), normal off by {:.2e} rad, offset by {:.2e} m, RMSE {:.3} mm",
        names.len(), worst.0, worst.1, angle, dd, s["position_rmse_after_m"].as_f64().unwrap() * 1e3
    );
    assert!(worst.0 < 3.0, "{} is {:.2} sigma off", worst.1, worst.0);
    assert!(
        angle < 1e-3 && dd.abs() < 1e-3,
        "plane: {angle} rad, {dd} m"
    );
    assert!(s["position_rmse_after_m"].as_f64().unwrap() < 1.5e-4);
}

/// The shipped examples from their project files, against FIGAROH 1.0.2's figures
/// (`ur10_calibration.json`, `tiago_calibration_mocap.json` of the reference runs:
/// UR10 30 parameters, 2.99 mm and 0.39 deg after; TIAGo 30 parameters, 2.46 mm),
/// on all postures as FIGAROH (its "validation" fell back to the training data).
#[test]
fn shipped_examples_are_no_worse_than_figaroh() {
    let dir = tmp("shipped");
    for (robot, n_params, pos_mm, orient_deg) in [
        ("ur10", 30, 2.99, Some(0.39)),
        ("tiago", 33, 2.46, None),
        ("talos", 39, f64::INFINITY, None),
    ] {
        let project = repo().join(format!("models/{robot}/calibration.yaml"));
        let o = Overrides {
            holdout_every: Some(0),
            solver: None,
            mimic_independent: false,
        };
        let s = calibrate_command(&project, None, &dir.join(robot), true, &o)
            .unwrap()
            .summary;
        assert_eq!(s["status"], "converged", "{robot}");
        assert_eq!(s["n_params"], n_params, "{robot}");
        let after = s["position_rmse_after_m"].as_f64().unwrap() * 1e3;
        let before = s["position_rmse_before_m"].as_f64().unwrap() * 1e3;
        println!("{robot}: position RMSE {before:.3} -> {after:.3} mm");
        assert!(after <= pos_mm && after < before, "{robot}: {after} mm");
        if let Some(o) = orient_deg {
            let a = s["orientation_rmse_after_rad"]
                .as_f64()
                .unwrap()
                .to_degrees();
            assert!(a <= o, "{robot}: {a} deg");
        }
        assert!(
            s["calibrated_urdf_max_pose_error"].as_f64().unwrap() < 1e-12,
            "{robot}"
        );
        // With the project's held-out postures.
        let s = calibrate_command(
            &project,
            None,
            &dir.join(format!("{robot}-heldout")),
            true,
            &Overrides::default(),
        )
        .unwrap()
        .summary;
        assert!(s["n_heldout"].as_u64().unwrap() > 0, "{robot}");
        assert!(s["heldout_position_rmse_after_m"]
            .as_f64()
            .unwrap()
            .is_finite());
        for f in [
            "summary.json",
            "parameters.yaml",
            "position_errors.png",
            "position_errors.svg",
        ] {
            assert!(
                dir.join(format!("{robot}-heldout")).join(f).exists(),
                "{robot}: {f}"
            );
        }
    }
}

#[test]
fn ils_and_lm_reach_the_same_fit() {
    let dir = tmp("ils");
    let project = repo().join("models/ur10/calibration.yaml");
    let lm = calibrate_command(
        &project,
        None,
        &dir.join("lm"),
        true,
        &Overrides {
            holdout_every: Some(0),
            solver: None,
            mimic_independent: false,
        },
    )
    .unwrap()
    .summary;
    let o = Overrides {
        holdout_every: Some(0),
        solver: Some(figaroh_runtime::calibration::SolverKind::Ils),
        mimic_independent: false,
    };
    let ils = calibrate_command(&project, None, &dir.join("ils"), true, &o)
        .unwrap()
        .summary;
    assert_eq!(ils["status"], "converged");
    assert_eq!(ils["solver"], "ils");
    let a = lm["position_rmse_after_m"].as_f64().unwrap();
    let b = ils["position_rmse_after_m"].as_f64().unwrap();
    assert!((a - b).abs() < 1e-9, "{a} vs {b}");
}

#[test]
fn results_are_not_replaced_without_force_and_nothing_is_half_written() {
    let dir = tmp("force");
    let project = repo().join("models/ur10/calibration.yaml");
    let out = dir.join("out");
    let o = Overrides::default();
    let first = calibrate_command(&project, None, &out, false, &o).unwrap();
    let names: Vec<_> = first
        .files
        .iter()
        .map(|f| f.file_name().unwrap().to_owned())
        .collect();
    assert_eq!(names.len(), 7, "{names:?}"); // yaml, URDF, summary, 2 plots x 2 formats
                                             // Only one plot left: a second run refuses before writing anything.
    for f in &first.files {
        if !f.ends_with("orientation_errors.svg") {
            std::fs::remove_file(f).unwrap();
        }
    }
    let e = calibrate_command(&project, None, &out, false, &o)
        .err()
        .expect("a plot would be replaced")
        .to_string();
    assert!(
        e.contains("orientation_errors.svg") && e.contains("--force"),
        "{e}"
    );
    let left: Vec<_> = std::fs::read_dir(&out).unwrap().collect();
    assert_eq!(left.len(), 1, "nothing else written");
    // With --force everything is written.
    assert_eq!(
        calibrate_command(&project, None, &out, true, &o)
            .unwrap()
            .files
            .len(),
        7
    );
}

#[test]
fn a_tool_frame_that_is_a_fixed_joint_gets_its_markers_in_the_calibrated_urdf() {
    let dir = tmp("fixed-tool");
    let text = figaroh_tests::shipped_project_text("ur10", "calibration.yaml")
        .replace("tool_frame: wrist_3_link", "tool_frame: flange-tool0");
    assert!(text.contains("flange-tool0"));
    let p = dir.join("project.yaml");
    std::fs::write(&p, text).unwrap();
    let s = calibrate_command(&p, None, &dir.join("out"), true, &Overrides::default())
        .unwrap()
        .summary;
    assert_eq!(s["status"], "converged");
    assert!(
        s["calibrated_urdf_max_pose_error"].as_f64().unwrap() < 1e-9,
        "{s}"
    );
}

fn error_of(dir: &Path, yaml: &str, csv: &str) -> String {
    std::fs::write(dir.join("data.csv"), csv).unwrap();
    let p = dir.join("project.yaml");
    std::fs::write(&p, yaml).unwrap();
    let e = calibrate_command(&p, None, &dir.join("out"), true, &Overrides::default())
        .err()
        .expect("an error")
        .to_string();
    assert_eq!(e.lines().count(), 1, "{e}");
    e
}

#[test]
fn bad_input_is_a_one_line_error_naming_it() {
    let dir = tmp("bad");
    let good = std::fs::read_to_string(repo().join("models/ur10/calibration.csv")).unwrap();
    let pose6 = "[True, True, True, True, True, True]";
    let yaml = project_yaml(&UR10, "full_params", pose6, "", "data.csv");
    // A posture row with one joint missing.
    let mut lines: Vec<String> = good.lines().map(String::from).collect();
    let cut = lines[3].rfind(',').unwrap();
    lines[3].truncate(cut);
    let e = error_of(&dir, &yaml, &(lines.join("\n") + "\n"));
    assert!(
        e.contains("data.csv:4:") && e.contains("11 values") && e.contains("12 columns"),
        "{e}"
    );
    // A joint column missing from the header.
    let e = error_of(&dir, &yaml, &good.replace("elbow_joint", "elbow"));
    assert!(
        e.contains("data.csv:1:") && e.contains("no column 'elbow_joint'"),
        "{e}"
    );
    // A frame that is not in the URDF.
    let bad = yaml.replace("tool_frame: wrist_3_link", "tool_frame: wrist_4_link");
    let e = error_of(&dir, &bad, &good);
    assert!(
        e.contains("project.yaml") && e.contains("tool_frame") && e.contains("`wrist_4_link`"),
        "{e}"
    );
    // All-false measurement mask.
    let bad = yaml.replace(pose6, "[False, False, False, False, False, False]");
    let e = error_of(&dir, &bad, &good);
    assert!(
        e.contains("project.yaml") && e.contains("markers[0].measure"),
        "{e}"
    );
    // Unknown key, wrong type.
    let e = error_of(&dir, &(yaml.clone() + "  outlier_epsilon: 0.1\n"), &good);
    assert!(
        e.contains("project.yaml:") && e.contains("outlier_epsilon"),
        "{e}"
    );
    let e = error_of(&dir, &(yaml.clone() + "  outlier_eps: [1]\n"), &good);
    assert!(
        e.contains("project.yaml:") && e.contains("outlier_eps"),
        "{e}"
    );
    // Not a number.
    let e = error_of(&dir, &yaml, &good.replacen("0.9088284523365023", "zero", 1));
    assert!(
        e.contains("data.csv:2:") && e.contains("column 'x1'") && e.contains("not a number"),
        "{e}"
    );
}

/// A value too large to compute with (issue 18: `-1e308` in a measurement hung `--solver
/// ils` inside nalgebra's SVD, and `--solver lm` wrote NaN results with exit 0; in the
/// URDF likewise): both solvers stop, the run is an error naming the cause, nothing is
/// written.
#[test]
fn a_value_too_large_to_compute_with_fails_cleanly_with_both_solvers() {
    let src = repo().join("models/ur10");
    for (what, file, line, from, to) in [
        (
            "measurement",
            "calibration.csv",
            8,
            "-0.2237907449512545",
            "-1e308",
        ),
        (
            "URDF",
            "ur10_robot.urdf",
            546,
            "xyz=\"0.0 0.0 0.90\"",
            "xyz=\"0.0 0.0 -1e308\"",
        ),
    ] {
        let dir = tmp(&format!("huge-{what}"));
        for f in ["calibration.yaml", "calibration.csv", "ur10_robot.urdf"] {
            std::fs::copy(src.join(f), dir.join(f)).unwrap();
        }
        let path = dir.join(file);
        let text = std::fs::read_to_string(&path).unwrap();
        let mut lines: Vec<String> = text.lines().map(String::from).collect();
        assert!(lines[line].contains(from), "{what}: line {}", line + 1);
        lines[line] = lines[line].replacen(from, to, 1);
        std::fs::write(&path, lines.join("\n") + "\n").unwrap();
        for solver in [
            figaroh_runtime::calibration::SolverKind::Lm,
            figaroh_runtime::calibration::SolverKind::Ils,
        ] {
            let out = dir.join(format!("out-{solver:?}"));
            let o = Overrides {
                holdout_every: None,
                solver: Some(solver),
                mimic_independent: false,
            };
            let e = calibrate_command(&dir.join("calibration.yaml"), None, &out, false, &o)
                .err()
                .unwrap_or_else(|| panic!("{what} {solver:?}: accepted"))
                .to_string();
            assert!(
                e.contains("did not solve") && e.contains("too large to compute with"),
                "{what} {solver:?}: {e}"
            );
            assert!(
                !out.exists(),
                "{what} {solver:?}: {} written",
                out.display()
            );
        }
    }
}

/// One mimic policy for every command (issue 18): `calibrate` rejects a URDF with
/// `<mimic>` joints unless the project says `robot.mimic: independent`, and the error
/// names that key, as `identify` does.
#[test]
fn calibrate_rejects_mimic_joints_unless_the_project_accepts_them() {
    let dir = tmp("mimic");
    let src = repo().join("models/tiago");
    for f in [
        "calibration.yaml",
        "tiago_48_schunk.urdf",
        "qualysis_base_hand_calibration.csv",
    ] {
        std::fs::copy(src.join(f), dir.join(f)).unwrap();
    }
    let p = dir.join("calibration.yaml");
    let text = std::fs::read_to_string(&p).unwrap();
    assert!(text.contains("  mimic: independent\n"));
    std::fs::write(&p, text.replace("  mimic: independent\n", "")).unwrap();
    let out = dir.join("out");
    let e = calibrate_command(&p, None, &out, false, &Overrides::default())
        .err()
        .expect("a <mimic> joint accepted without robot.mimic")
        .to_string();
    assert!(
        e.contains("mimics") && e.contains("robot.mimic: independent"),
        "{e}"
    );
    assert!(!out.exists());
}

/// Postures that do not differ (issue 18: every row of the UR10 record made the same
/// posture "converged" with RMSE 3e-16 and 6 parameters): a warning says how many of the
/// parameters the robot's postures identify were identified; the shipped record has none.
#[test]
fn identical_postures_are_said_to_identify_too_little() {
    let dir = tmp("identical");
    let src = repo().join("models/ur10");
    for f in ["calibration.yaml", "ur10_robot.urdf"] {
        std::fs::copy(src.join(f), dir.join(f)).unwrap();
    }
    let text = std::fs::read_to_string(src.join("calibration.csv")).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    let same: Vec<&str> = std::iter::once(lines[0])
        .chain(std::iter::repeat_n(lines[1], lines.len() - 1))
        .collect();
    std::fs::write(dir.join("calibration.csv"), same.join("\n") + "\n").unwrap();
    let o = Overrides::default();
    let r = calibrate_command(
        &dir.join("calibration.yaml"),
        None,
        &dir.join("out"),
        false,
        &o,
    )
    .unwrap();
    let w = r.summary["warnings"].as_array().unwrap();
    assert!(
        w.iter()
            .any(|w| w.as_str().unwrap().contains("do not differ enough")),
        "{w:?}"
    );
    let shipped = calibrate_command(
        &src.join("calibration.yaml"),
        None,
        &dir.join("shipped"),
        false,
        &o,
    )
    .unwrap();
    assert_eq!(shipped.summary["warnings"], serde_json::json!([]));
}
