//! Excitation design II (`figaroh excite motion`): the shipped TIAGo, UR10 and TX40
//! designs are feasible everywhere (samples and whole splines), better than where they
//! started and than a random motion under the same limits; the written trajectory is
//! consistent (velocities and accelerations against differences of the positions, the
//! torques against the full standard model's); and the loop closed: a record simulated
//! along the designed motion identifies the base parameters with smaller relative
//! standard deviations than one along a random motion of the same shape.

use figaroh_codegen::algo::GRAVITY;
use figaroh_codegen::params::{torques_into, Extras, JointParam, ParamLayout, RegressorWorkspace};
use figaroh_codegen::sampling::Rng;
use figaroh_codegen::{LoadOptions, MimicPolicy, Model};
use figaroh_runtime::commands::excite::{excite_motion_command, MotionOutcome};
use figaroh_runtime::excitation::motion::MotionConfig;
use figaroh_runtime::excitation::motion::SplineBasis;
use figaroh_runtime::excitation::motion::{random_motion, TrajectorySample};
use figaroh_runtime::identification::{identify, IdentificationConfig};
use figaroh_tests::models_dir;
use serde_json::Value;
use std::path::PathBuf;
use std::sync::OnceLock;

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("figaroh-motion-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn run(robot: &str) -> MotionOutcome {
    let project = models_dir().join(robot).join("optimal_motion.yaml");
    excite_motion_command(&project, &tmp(robot), false, &()).unwrap()
}

fn tiago() -> &'static MotionOutcome {
    static D: OnceLock<MotionOutcome> = OnceLock::new();
    D.get_or_init(|| run("tiago"))
}

/// Every margin of `m` (an object of kind -> margin or null) is >= 0.
fn margins_hold(m: &Value, what: &str) {
    for (k, v) in m.as_object().unwrap() {
        if let Some(x) = v.as_f64() {
            assert!(x >= 0.0, "{what}: {k} margin {x}");
        }
    }
}

fn check_design(robot: &str, out: &MotionOutcome) {
    let s = &out.summary;
    assert_eq!(s["feasible"], true, "{robot}: {:#}", s["warnings"]);
    let segs = s["segments"].as_array().unwrap();
    assert_eq!(segs.len(), 2, "{robot}");
    for (i, g) in segs.iter().enumerate() {
        let what = format!("{robot} segment {}", i + 1);
        assert_eq!(g["feasible"], true, "{what}");
        margins_hold(&g["min_margin"], &what);
        margins_hold(
            &g["whole_spline_min_margin"],
            &format!("{what} (whole spline)"),
        );
        // Velocity and torque are limited at every sample: their margins exist.
        for k in ["position", "velocity", "torque"] {
            assert!(g["min_margin"][k].is_f64(), "{what}: no {k} margin");
        }
        let (a, b) = (
            g["criterion_start"].as_f64().unwrap(),
            g["criterion_end"].as_f64().unwrap(),
        );
        assert!(b > a, "{what}: criterion {a} -> {b}");
    }
    let (a, b) = (
        s["stack"]["criterion_start"].as_f64().unwrap(),
        s["stack"]["criterion_end"].as_f64().unwrap(),
    );
    assert!(b > a, "{robot}: stacked criterion {a} -> {b}");
    let random = s["random_baseline"]["log_det"].as_f64().unwrap();
    assert!(b > random, "{robot}: designed {b} vs random {random}");
    // The files: a CSV row per sample.
    let csv = std::fs::read_to_string(tmp_path(out, "trajectory.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + out.design.trajectory.len());
}

fn tmp_path(out: &MotionOutcome, name: &str) -> PathBuf {
    out.files
        .iter()
        .find(|f| f.ends_with(name))
        .unwrap()
        .clone()
}

#[test]
fn tiago_design_is_feasible_and_beats_its_start_and_random() {
    let out = tiago();
    check_design("tiago", out);
    // FIGAROH's example settings: 8 joints, 2 segments of 3 waypoints 1.5 s apart, 50 Hz.
    assert_eq!(out.design.joints.len(), 8);
    assert_eq!(out.design.trajectory.len(), 301);
    for f in [
        "trajectory.csv",
        "waypoints.yaml",
        "summary.json",
        "joint_trajectories.png",
        "joint_trajectories.svg",
        "criterion_per_iteration.png",
    ] {
        assert!(out.files.iter().any(|p| p.ends_with(f)), "{f} not written");
    }
}

#[test]
fn ur10_and_tx40_designs_are_feasible() {
    for robot in ["ur10", "staubli_tx40"] {
        check_design(robot, &run(robot));
    }
}

/// The trajectory's columns against independent computations: velocities and
/// accelerations against central differences of the positions (a cubic's central
/// difference is exact but for its third derivative's jump at a knot), torques against
/// the full standard model with the nominal parameters (not the base parameters the
/// design uses).
#[test]
fn the_written_trajectory_is_consistent() {
    let out = tiago();
    let traj = &out.design.trajectory;
    let ts = out.design.ts;
    let nj = out.design.joints.len();
    let knot_every = (out.design.spacing / ts).round() as usize;
    let mut worst = (0.0f64, 0.0f64);
    for s in 1..traj.len() - 1 {
        if s % knot_every == 0 {
            continue;
        }
        for j in 0..nj {
            let dq = (traj[s + 1].1[j] - traj[s - 1].1[j]) / (2.0 * ts);
            let dv = (traj[s + 1].2[j] - traj[s - 1].2[j]) / (2.0 * ts);
            // The cubic's central difference: v + j ts^2 / 6 (j the constant jerk),
            // a exactly.
            worst.0 = worst.0.max((dq - traj[s].2[j]).abs());
            worst.1 = worst.1.max((dv - traj[s].3[j]).abs());
        }
    }
    assert!(worst.0 < 1e-3 && worst.1 < 1e-9, "{worst:?}");
    // Torques: the full model, every joint of the URDF, inactive ones at 0.
    let (model, _) = tiago_model();
    let extras = Extras {
        actuator_inertia: true,
        viscous_friction: true,
        coulomb_friction: true,
        offset: true,
    };
    let layout = ParamLayout::figaroh(&model, extras);
    let phi = layout.nominal(&model, |_, _| 0.0);
    let idx: Vec<usize> = out
        .design
        .joints
        .iter()
        .map(|n| model.joint_index(n).unwrap())
        .collect();
    let mut rws = RegressorWorkspace::<f64>::new(&model);
    let mut tau = vec![0.0; model.nv];
    let mut worst = 0.0f64;
    for (_, q, v, a, t) in traj {
        let (qf, vf, af) = full_state(&model, &idx, q, v, a);
        torques_into(
            &model, &layout, &mut rws, &phi, &qf, &vf, &af, GRAVITY, &mut tau,
        );
        for (i, &j) in idx.iter().enumerate() {
            let r = model.joints[j].idx_v;
            worst = worst.max((tau[r] - t[i]).abs() / tau[r].abs().max(1.0));
        }
    }
    assert!(
        worst < 1e-9,
        "nominal torques: worst relative difference {worst:.2e}"
    );
}

/// TIAGo's model (the gripper's mimic joint independent, as the projects read it).
fn tiago_model() -> (Model, PathBuf) {
    let urdf = models_dir().join("tiago/tiago_48_schunk.urdf");
    let opts = LoadOptions {
        mimic: MimicPolicy::Independent,
        ..LoadOptions::default()
    };
    (Model::from_urdf_file(&urdf, &opts).unwrap(), urdf)
}

fn full_state(
    model: &Model,
    idx: &[usize],
    q: &[f64],
    v: &[f64],
    a: &[f64],
) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let mut qf = model.neutral();
    let mut vf = vec![0.0; model.nv];
    let mut af = vec![0.0; model.nv];
    for (i, &j) in idx.iter().enumerate() {
        let jt = &model.joints[j];
        qf[jt.idx_q] = q[i];
        vf[jt.idx_v] = v[i];
        af[jt.idx_v] = a[i];
    }
    (qf, vf, af)
}

/// Friction, offsets and rotor inertias of the simulated robot (torso, arm_1..7).
const FV: [f64; 8] = [20.0, 0.8, 0.8, 0.5, 0.5, 0.2, 0.2, 0.2];
const FS: [f64; 8] = [15.0, 1.0, 1.0, 0.6, 0.6, 0.3, 0.3, 0.3];
const OFF: [f64; 8] = [180.0, 0.1, -0.1, 0.05, 0.0, 0.02, -0.02, 0.0];
/// Rotor inertias [kg m^2] (torso: [kg]).
const IA: [f64; 8] = [0.5, 0.05, 0.05, 0.03, 0.03, 0.01, 0.01, 0.01];
/// Torque noise [N m or N]: TIAGo's real residual is 0.73 N m (identification.yaml).
const NOISE: [f64; 8] = [0.5; 8];

/// Samples of the spline segments through `waypoints` (at rest at every segment's end).
fn sampled(waypoints: &[Vec<Vec<f64>>], spacing: f64, ts: f64) -> Vec<TrajectorySample> {
    let mut out = Vec::new();
    for (k, w) in waypoints.iter().enumerate() {
        let b = SplineBasis::new(w.len(), spacing, ts);
        let nj = w[0].len();
        for s in usize::from(k > 0)..b.len() {
            let comb = |row: &[f64]| -> Vec<f64> {
                (0..nj)
                    .map(|j| (0..w.len()).map(|i| row[i] * w[i][j]).sum())
                    .collect()
            };
            let t = k as f64 * b.duration() + b.times[s];
            out.push((t, comb(&b.q[s]), comb(&b.v[s]), comb(&b.a[s]), Vec::new()));
        }
    }
    out
}

/// What an identification from a simulated record gives.
struct Identified {
    /// Median relative standard deviation of the OLS base parameters [%].
    median_rel_std: f64,
    /// Their quartiles [%].
    quartiles: (f64, f64),
    /// Geometric mean of their standard deviations (what the D-criterion lowers:
    /// `sum log std_i = -log det(W^T W) / 2 + const`).
    geo_mean_std: f64,
}

/// Identifies the OLS base parameters from a record simulated along `traj` (TIAGo's
/// URDF bodies plus friction and offsets, noise `NOISE`, seed `seed`) with `figaroh
/// identify`'s pipeline.
fn identify_along(traj: &[TrajectorySample], ts: f64, seed: u64, name: &str) -> Identified {
    let (model, urdf) = tiago_model();
    let joints = [
        "torso_lift_joint",
        "arm_1_joint",
        "arm_2_joint",
        "arm_3_joint",
        "arm_4_joint",
        "arm_5_joint",
        "arm_6_joint",
        "arm_7_joint",
    ];
    let idx: Vec<usize> = joints
        .iter()
        .map(|n| model.joint_index(n).unwrap())
        .collect();
    let extras = Extras {
        actuator_inertia: true,
        viscous_friction: true,
        coulomb_friction: true,
        offset: true,
    };
    let layout = ParamLayout::figaroh(&model, extras);
    let phi = layout.nominal(&model, |j, p| {
        let Some(i) = idx.iter().position(|&k| k == j) else {
            return 0.0;
        };
        match p {
            JointParam::Fv => FV[i],
            JointParam::Fs => FS[i],
            JointParam::Off => OFF[i],
            JointParam::Ia => IA[i],
        }
    });
    let mut rng = Rng::new(seed);
    let mut rws = RegressorWorkspace::<f64>::new(&model);
    let mut tau = vec![0.0; model.nv];
    let head = |p: &str| {
        joints
            .iter()
            .map(|j| format!("{p}_{j}"))
            .collect::<Vec<_>>()
            .join(",")
    };
    let (mut qs, mut vs, mut ts_) = (
        format!("t,{}\n", head("q")),
        format!("t,{}\n", head("v")),
        format!("t,{}\n", head("tau")),
    );
    for (t, q, v, a, _) in traj {
        let (qf, vf, af) = full_state(&model, &idx, q, v, a);
        torques_into(
            &model, &layout, &mut rws, &phi, &qf, &vf, &af, GRAVITY, &mut tau,
        );
        let row = |x: &mut String, vals: Vec<f64>| {
            *x += &format!(
                "{t:.6},{}\n",
                vals.iter()
                    .map(|v| format!("{v:.12e}"))
                    .collect::<Vec<_>>()
                    .join(",")
            );
        };
        row(&mut qs, q.clone());
        row(&mut vs, v.clone());
        let noisy: Vec<f64> = idx
            .iter()
            .enumerate()
            .map(|(i, &j)| tau[model.joints[j].idx_v] + NOISE[i] * rng.normal())
            .collect();
        row(&mut ts_, noisy);
    }
    let dir = tmp(name);
    std::fs::write(dir.join("q.csv"), qs).unwrap();
    std::fs::write(dir.join("v.csv"), vs).unwrap();
    std::fs::write(dir.join("tau.csv"), ts_).unwrap();
    let list = |p: &str| {
        format!(
            "[{}]",
            joints
                .iter()
                .map(|j| format!("{p}_{j}"))
                .collect::<Vec<_>>()
                .join(", ")
        )
    };
    // The motion is exact (no filter needed): a filter far above its content, no trim
    // beyond the filter's edge, no decimation; velocities given, accelerations
    // differentiated (five-point).
    let text = format!(
        "robot:\n  urdf: {}\n  mimic: independent\nidentification:\n  robot_params:\n    - q_lim_def: 1.57\n      fv : None\n      fs : None\n      Ia : None\n      offset : None\n      reduction_ratio : None\n      ratio_essential : None\n  problem_params:\n    - has_friction: True\n      has_joint_offset: True\n      has_actuator_inertia: True\n      is_static_regressor: True\n      is_inertia_regressor: True\n      active_joints: [{}]\n  processing_params:\n    - cut_off_frequency_butterworth: 10.0\n      ts: {ts}\n  tls_params:\n    - mass_load : None\n      which_body_loaded : None\n  data:\n    positions: {{file: q.csv, columns: {}}}\n    velocities: {{file: v.csv, columns: {}}}\n    efforts: {{file: tau.csv, columns: {}}}\n  solver: ols\n",
        urdf.display(),
        joints.join(", "),
        list("q"),
        list("v"),
        list("tau"),
    );
    let p = dir.join("project.yaml");
    std::fs::write(&p, text).unwrap();
    let cfg = IdentificationConfig::load(&p).unwrap();
    let r = identify(&cfg, 1, &()).unwrap();
    let mut rel: Vec<f64> = r.ols.rel_std.iter().copied().collect();
    rel.sort_by(f64::total_cmp);
    let n = rel.len();
    let geo = (r.ols.std.iter().map(|s| s.ln()).sum::<f64>() / r.ols.std.len() as f64).exp();
    Identified {
        median_rel_std: rel[n / 2],
        quartiles: (rel[n / 4], rel[3 * n / 4]),
        geo_mean_std: geo,
    }
}

/// The TIAGo project's design with `criterion: marginal`.
fn tiago_marginal() -> &'static MotionOutcome {
    static D: OnceLock<MotionOutcome> = OnceLock::new();
    D.get_or_init(|| {
        let text = figaroh_tests::shipped_project_text("tiago", "optimal_motion.yaml").replace(
            "    starts: 4\n",
            "    starts: 4\n    criterion: marginal\n",
        );
        assert!(text.contains("criterion: marginal"));
        let dir = tmp("tiago-marginal-project");
        let p = dir.join("optimal_motion.yaml");
        std::fs::write(&p, text).unwrap();
        excite_motion_command(&p, &tmp("tiago-marginal"), false, &()).unwrap()
    })
}

/// The loop closed: the designed TIAGo motions (the shipped project's D-optimal one, and
/// the same project with `criterion: marginal`) against random motions of the same shape
/// under the same limits (5 seeds), each simulated and identified with the same
/// processing and noise. The geometric mean of the parameters' standard deviations is
/// what the marginal criterion lowers (`sum log std_i = sum log (M^-1)_ii / 2 +
/// const`); the D-criterion lowers the volume of their confidence ellipsoid, at most
/// that sum (Hadamard). Both designs must have a smaller geometric mean than every
/// random motion, the marginal one smaller than the D one. The median relative
/// standard deviations are printed against the target (half the random
/// motions'): neither criterion is a monotone function of that median.
#[test]
fn designed_motion_identifies_better_than_random() {
    let out = tiago();
    let d = &out.design;
    let designed = identify_along(&d.trajectory, d.ts, 11, "loop-designed");
    let dm = &tiago_marginal().design;
    assert_eq!(dm.trajectory.len(), d.trajectory.len());
    let marginal = identify_along(&dm.trajectory, dm.ts, 11, "loop-marginal");
    let cfg = MotionConfig::load(&models_dir().join("tiago/optimal_motion.yaml")).unwrap();
    let mut randoms = Vec::new();
    for seed in 1..=5u64 {
        let r = random_motion(&cfg, d.segments.len(), seed + 100, 500)
            .unwrap()
            .expect("a feasible random motion");
        let traj = sampled(&r.waypoints, d.spacing, d.ts);
        assert_eq!(traj.len(), d.trajectory.len());
        randoms.push((
            r.log_det,
            identify_along(&traj, d.ts, 11, &format!("loop-random-{seed}")),
        ));
    }
    for (what, ld, x) in [
        ("designed (d_optimal)", d.stack_criterion.1, &designed),
        ("designed (marginal)", dm.stack_criterion.1, &marginal),
    ] {
        eprintln!(
            "{what}: log det {ld:.2}, geometric mean std {:.4e}, median sigma% {:.2} (quartiles {:.2} / {:.2})",
            x.geo_mean_std, x.median_rel_std, x.quartiles.0, x.quartiles.1
        );
    }
    for (ld, r) in &randoms {
        eprintln!(
            "random:   log det {ld:.2}, geometric mean std {:.4e}, median sigma% {:.2} (quartiles {:.2} / {:.2})",
            r.geo_mean_std, r.median_rel_std, r.quartiles.0, r.quartiles.1
        );
        for x in [&designed, &marginal] {
            assert!(
                x.geo_mean_std < r.geo_mean_std,
                "designed {:.4e} vs random {:.4e}",
                x.geo_mean_std,
                r.geo_mean_std
            );
        }
    }
    let mut medians: Vec<f64> = randoms.iter().map(|(_, r)| r.median_rel_std).collect();
    medians.sort_by(f64::total_cmp);
    let random_median = medians[medians.len() / 2];
    eprintln!(
        "median sigma%: d_optimal {:.2}, marginal {:.2}, random (median of 5) {random_median:.2}: \
         ratios {:.3} / {:.3}",
        designed.median_rel_std,
        marginal.median_rel_std,
        designed.median_rel_std / random_median,
        marginal.median_rel_std / random_median
    );
    // What the marginal criterion targets: the smaller geometric mean of the standard
    // deviations (so of the sigma%, the values being the same).
    assert!(
        marginal.geo_mean_std < designed.geo_mean_std,
        "marginal {:.4e} vs d_optimal {:.4e}",
        marginal.geo_mean_std,
        designed.geo_mean_std
    );
}

/// A wrong `criterion` or `solver` is an error naming the file, the key and the
/// choices; `criterion: marginal` is read.
#[test]
fn motion_keys_are_checked() {
    let text = figaroh_tests::shipped_project_text("tiago", "optimal_motion.yaml");
    let dir = tmp("keys");
    for (extra, want) in [
        (
            "    criterion: volume\n",
            Some("expected d_optimal or marginal, got 'volume'"),
        ),
        (
            "    solver: newton\n",
            Some("expected sqp or ipopt, got 'newton'"),
        ),
        ("    criterion: marginal\n", None),
    ] {
        let p = dir.join("p.yaml");
        std::fs::write(
            &p,
            text.replace("    starts: 4\n", &format!("    starts: 4\n{extra}")),
        )
        .unwrap();
        match (MotionConfig::load(&p), want) {
            (Ok(c), None) => assert_eq!(c.criterion.name(), "marginal"),
            (Err(e), Some(w)) => {
                let e = e.to_string();
                assert!(e.contains(w) && e.contains("p.yaml"), "{e}");
            }
            (r, w) => panic!("{extra}: {:?} / {w:?}", r.map(|c| c.criterion)),
        }
    }
}
