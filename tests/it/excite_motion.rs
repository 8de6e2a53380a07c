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

/// Samples the robot holds still before and after the motion, as a recording does:
/// longer than the identification's default trim (the filter's edge transient, 53
/// samples at 10 Hz and 50 Hz), so that the trim cuts rest and not the motion.
const REST_SAMPLES: usize = 60;

/// `traj` with `REST_SAMPLES` at rest at its first posture before it and at its last
/// after it (times shifted to start at 0).
fn with_rest(traj: &[TrajectorySample], ts: f64) -> Vec<TrajectorySample> {
    let (first, last) = (&traj[0], &traj[traj.len() - 1]);
    let still = |q: &Vec<f64>, t: f64| {
        (
            t,
            q.clone(),
            vec![0.0; q.len()],
            vec![0.0; q.len()],
            Vec::new(),
        )
    };
    let mut out: Vec<TrajectorySample> = (0..REST_SAMPLES)
        .map(|k| still(&first.1, k as f64 * ts))
        .collect();
    let t0 = REST_SAMPLES as f64 * ts - first.0;
    out.extend(
        traj.iter()
            .map(|(t, q, v, a, tau)| (t + t0, q.clone(), v.clone(), a.clone(), tau.clone())),
    );
    let t1 = out[out.len() - 1].0;
    out.extend((1..=REST_SAMPLES).map(|k| still(&last.1, t1 + k as f64 * ts)));
    out
}

/// Median and quartiles of `x` (sorted in place).
fn spread(x: &mut [f64]) -> Spread {
    x.sort_by(f64::total_cmp);
    let n = x.len();
    Spread {
        median: x[n / 2],
        quartiles: (x[n / 4], x[3 * n / 4]),
    }
}

/// A distribution's median and quartiles.
struct Spread {
    median: f64,
    quartiles: (f64, f64),
}

impl std::fmt::Display for Spread {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        write!(
            f,
            "{:.1} (quartiles {:.1} / {:.1})",
            self.median, self.quartiles.0, self.quartiles.1
        )
    }
}

/// What an identification from a simulated record gives.
struct Identified {
    /// The OLS base parameters' relative standard deviations as `figaroh identify`
    /// reports them (FIGAROH's `100 std_i / |beta_hat_i|`, against the estimate) [%].
    rel_std: Spread,
    /// The same standard deviations against the simulation's true base parameters,
    /// `100 std_i / |beta_i|` [%].
    rel_std_truth: Spread,
    /// Geometric mean of their standard deviations.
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
    for (t, q, v, a, _) in &with_rest(traj, ts) {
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
    // differentiated (five-point). A velocity dead band of 0.01 rad/s (or m/s), as the
    // TX40 project has: the simulated Coulomb term is `fs sign(v)` with sign(0) = 0 at
    // every rest and reversal, which no sign of a filtered velocity reproduces; without
    // it the residual of the designed motion at zero noise is 0.80 N m (0.09 with it),
    // and that modelling error, not the design, decides the standard deviations.
    let text = format!(
        "robot:\n  urdf: {}\n  mimic: independent\nidentification:\n  robot_params:\n    - q_lim_def: 1.57\n      fv : None\n      fs : None\n      Ia : None\n      offset : None\n      reduction_ratio : None\n      ratio_essential : None\n  problem_params:\n    - has_friction: True\n      has_joint_offset: True\n      has_actuator_inertia: True\n      is_static_regressor: True\n      is_inertia_regressor: True\n      active_joints: [{}]\n  processing_params:\n    - cut_off_frequency_butterworth: 10.0\n      ts: {ts}\n  tls_params:\n    - mass_load : None\n      which_body_loaded : None\n  data:\n    positions: {{file: q.csv, columns: {}}}\n    velocities: {{file: v.csv, columns: {}}}\n    efforts: {{file: tau.csv, columns: {}}}\n  processing:\n    dead_band: 0.01\n  solver: ols\n",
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
    assert_eq!(r.model.layout.columns.len(), phi.len());
    let truth = r.model.base.base_values(&phi);
    let mut against_truth: Vec<f64> = (r.ols.columns.iter().zip(r.ols.std.iter()))
        .map(|(&c, s)| 100.0 * s / truth[c].abs())
        .collect();
    let mut rel: Vec<f64> = r.ols.rel_std.iter().copied().collect();
    let geo = (r.ols.std.iter().map(|s| s.ln()).sum::<f64>() / r.ols.std.len() as f64).exp();
    Identified {
        rel_std: spread(&mut rel),
        rel_std_truth: spread(&mut against_truth),
        geo_mean_std: geo,
    }
}

/// The TIAGo project's design with `criterion: marginal`.
fn tiago_marginal() -> &'static MotionOutcome {
    static D: OnceLock<MotionOutcome> = OnceLock::new();
    D.get_or_init(|| {
        let text = figaroh_tests::shipped_project_text("tiago", "optimal_motion.yaml")
            .replace("  motion:\n", "  motion:\n    criterion: marginal\n");
        assert!(text.contains("criterion: marginal"));
        let dir = tmp("tiago-marginal-project");
        let p = dir.join("optimal_motion.yaml");
        std::fs::write(&p, text).unwrap();
        excite_motion_command(&p, &tmp("tiago-marginal"), false, &()).unwrap()
    })
}

/// The loop closed: the designed TIAGo motions (the shipped project's D-optimal one, and
/// the same project with `criterion: marginal`) against random motions of the same shape
/// under the same limits (5 seeds), each simulated (held still for `REST_SAMPLES` before
/// and after) and identified with the same processing, for three noise draws.
///
/// The base parameters' relative standard deviations are measured against the
/// simulation's true values (`100 std_i / |beta_i|`): both designs' median at most half
/// of the random motions' (the median of their five medians), for every noise draw. The
/// same standard deviations against the estimates (`100 std_i / |beta_hat_i|`, FIGAROH's
/// sigma%, what `figaroh identify` reports) are printed, not asserted: for a parameter
/// whose true value is below its standard deviation, `beta_hat` is mostly noise and that
/// ratio's distribution does not depend on the standard deviation (a median near 150%
/// whatever the design), and about half of TIAGo's 73 base parameters are such on a 6 s
/// motion; its median moves with the noise draw (0.64, 0.78 and 0.79 of the random
/// one's for the D-optimal design over these three draws, 0.995 on a fourth), the one
/// against the truth does not (0.37 on each).
#[test]
fn designed_motion_identifies_better_than_random() {
    let out = tiago();
    let d = &out.design;
    let dm = &tiago_marginal().design;
    assert_eq!(dm.trajectory.len(), d.trajectory.len());
    let cfg = MotionConfig::load(&models_dir().join("tiago/optimal_motion.yaml")).unwrap();
    let randoms: Vec<(f64, Vec<TrajectorySample>)> = (1..=5u64)
        .map(|seed| {
            let r = random_motion(&cfg, d.segments.len(), seed + 100, 500)
                .unwrap()
                .expect("a feasible random motion");
            let traj = sampled(&r.waypoints, d.spacing, d.ts);
            assert_eq!(traj.len(), d.trajectory.len());
            (r.log_det, traj)
        })
        .collect();
    let median = |mut x: Vec<f64>| spread(&mut x).median;
    for noise_seed in [11u64, 12, 13] {
        let id = |traj: &[TrajectorySample], what: &str| {
            identify_along(traj, d.ts, noise_seed, &format!("loop-{what}-{noise_seed}"))
        };
        let designed = id(&d.trajectory, "designed");
        let marginal = id(&dm.trajectory, "marginal");
        let random: Vec<(f64, Identified)> = randoms
            .iter()
            .enumerate()
            .map(|(k, (ld, t))| (*ld, id(t, &format!("random-{k}"))))
            .collect();
        eprintln!("noise draw {noise_seed}: sigma% against the truth | against the estimate");
        let show = |what: &str, ld: f64, x: &Identified| {
            eprintln!(
                "  {what:<20} log det {ld:.2}, geometric mean std {:.3e}, median sigma% {} | {}",
                x.geo_mean_std, x.rel_std_truth, x.rel_std
            )
        };
        show("designed (d_optimal)", d.stack_criterion.1, &designed);
        show("designed (marginal)", dm.stack_criterion.1, &marginal);
        for (ld, r) in &random {
            show("random", *ld, r);
        }
        let r_truth = median(random.iter().map(|(_, r)| r.rel_std_truth.median).collect());
        let r_est = median(random.iter().map(|(_, r)| r.rel_std.median).collect());
        eprintln!(
            "  ratios to the random motions' median: against the truth {:.3} (d_optimal) / {:.3} (marginal), \
             against the estimate {:.3} / {:.3}",
            designed.rel_std_truth.median / r_truth,
            marginal.rel_std_truth.median / r_truth,
            designed.rel_std.median / r_est,
            marginal.rel_std.median / r_est
        );
        for (what, x) in [("d_optimal", &designed), ("marginal", &marginal)] {
            for (_, r) in &random {
                assert!(
                    x.geo_mean_std < r.geo_mean_std,
                    "{what}: geometric mean std {:.4e} vs random {:.4e}",
                    x.geo_mean_std,
                    r.geo_mean_std
                );
            }
            assert!(
                x.rel_std_truth.median <= 0.5 * r_truth,
                "{what}, noise draw {noise_seed}: median sigma% against the truth {:.1} vs random {r_truth:.1}",
                x.rel_std_truth.median
            );
        }
    }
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
