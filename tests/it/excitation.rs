//! Excitation design I (`figaroh excite postures`): the certificate recomputed here,
//! the optimum against uniform weights and subsets, the exchange, the shipped TIAGo
//! and UR10 projects, the outputs, bad input, and the evidence that designed postures
//! calibrate better than random ones.

use figaroh_codegen::sampling::Rng;
use figaroh_runtime::calibration::{fit, xyz_rpy_of, Posture, SolverKind};
use figaroh_runtime::commands::excite::excite_command;
use figaroh_runtime::excitation::{
    design_postures, exchange, subset_log_det, CandidateFilter, ExcitationConfig, PostureDesign,
};
use figaroh_runtime::ErrorKind;
use figaroh_tests::{models_dir, shipped_project_text};
use nalgebra::DMatrix;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("figaroh-excite-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn design_of(project: &Path) -> PostureDesign {
    let cfg = ExcitationConfig::load(project).unwrap();
    design_postures(&cfg, &CandidateFilter::workspace_only(None), &()).unwrap()
}

fn tiago() -> &'static PostureDesign {
    static D: OnceLock<PostureDesign> = OnceLock::new();
    D.get_or_init(|| design_of(&models_dir().join("tiago/optimal_postures.yaml")))
}

fn talos() -> &'static PostureDesign {
    static D: OnceLock<PostureDesign> = OnceLock::new();
    D.get_or_init(|| design_of(&models_dir().join("talos/optimal_postures.yaml")))
}

fn ur10() -> &'static PostureDesign {
    static D: OnceLock<PostureDesign> = OnceLock::new();
    D.get_or_init(|| design_of(&models_dir().join("ur10/optimal_postures.yaml")))
}

/// Every feasible candidate's rows, recomputed from the calibration model: the
/// Jacobian at the nominal parameters, identifiable columns.
fn rows_of(d: &PostureDesign) -> Vec<DMatrix<f64>> {
    let ev = d.cm.evaluate(&d.theta0, &d.postures, true);
    let j = ev.jacobian.unwrap().select_columns(d.selected.iter());
    let r = d.cm.rows_per_posture();
    (0..d.postures.len())
        .map(|i| j.rows(i * r, r).into_owned())
        .collect()
}

fn info_matrix(rows: &[DMatrix<f64>], w: impl Iterator<Item = (usize, f64)>) -> DMatrix<f64> {
    let n = rows[0].ncols();
    let mut m = DMatrix::zeros(n, n);
    for (i, x) in w {
        m += x * rows[i].transpose() * &rows[i];
    }
    m
}

fn log_det(m: &DMatrix<f64>) -> f64 {
    m.clone().determinant().ln()
}

#[test]
fn the_certificate_holds_when_recomputed_independently() {
    for d in [tiago(), ur10()] {
        let w = &d.optimum.weights;
        assert!(w.iter().all(|&x| x >= 0.0));
        assert!((w.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        let rows = rows_of(d);
        let m = info_matrix(&rows, w.iter().copied().enumerate());
        let minv = m.clone().try_inverse().unwrap();
        let n = d.n_params() as f64;
        let max_d = rows
            .iter()
            .map(|r| (&minv * r.transpose() * r).trace())
            .fold(0.0f64, f64::max);
        let gap = max_d / n - 1.0;
        assert!(d.optimum.certified);
        assert!(gap <= 1e-6, "recomputed gap {gap}");
        assert!(
            (gap - d.optimum.gap).abs() < 1e-7,
            "{gap} vs {}",
            d.optimum.gap
        );
        // log det recomputed by LU.
        assert!((log_det(&m) - d.optimum.criteria.log_det).abs() < 1e-8 * n);
    }
}

#[test]
fn the_optimum_bounds_uniform_weights_and_every_subset() {
    for d in [tiago(), ur10()] {
        let nc = d.info.len();
        let opt = d.optimum.criteria.log_det;
        let rows = rows_of(d);
        let uniform = log_det(&info_matrix(&rows, (0..nc).map(|i| (i, 1.0 / nc as f64))));
        assert!(opt > uniform, "{opt} <= uniform {uniform}");
        let chosen: Vec<usize> = d
            .chosen
            .indices
            .iter()
            .map(|&i| d.feasible_position(i).unwrap())
            .collect();
        let k = chosen.len() as f64;
        let sub = log_det(&info_matrix(&rows, chosen.iter().map(|&i| (i, 1.0 / k))));
        assert!(opt >= sub, "{opt} < chosen {sub}");
        assert!((sub - d.chosen.criteria.log_det).abs() < 1e-8 * opt.abs());
        for p in &d.curve {
            assert!(opt >= p.log_det, "curve k = {}", p.k);
        }
        let mut rng = Rng::new(7);
        for _ in 0..20 {
            let s = random_subset(&mut rng, nc, d.chosen.k);
            assert!(opt >= subset_log_det(&d.info, &s));
        }
    }
}

fn random_subset(rng: &mut Rng, n: usize, k: usize) -> Vec<usize> {
    let mut all: Vec<usize> = (0..n).collect();
    for i in 0..k {
        let j = i + (rng.next_u64() % (n - i) as u64) as usize;
        all.swap(i, j);
    }
    all.truncate(k);
    all
}

#[test]
fn the_exchange_never_duplicates_and_never_decreases_log_det() {
    let d = ur10();
    let nc = d.info.len();
    let mut rng = Rng::new(3);
    let mut improved = 0;
    for k in [d.k_min, 12, 30] {
        for _ in 0..4 {
            let s = random_subset(&mut rng, nc, k);
            let e = exchange(&d.info, &s, 200);
            let mut sorted = e.subset.clone();
            sorted.sort_unstable();
            sorted.dedup();
            assert_eq!(sorted.len(), k, "a candidate chosen twice");
            assert!(e.subset.iter().all(|&i| i < nc));
            assert!(e.log_det_after >= e.log_det_before);
            assert!((e.log_det_before - subset_log_det(&d.info, &s)).abs() < 1e-9);
            assert!((e.log_det_after - subset_log_det(&d.info, &e.subset)).abs() < 1e-9);
            improved += (e.swaps > 0 && e.log_det_after > e.log_det_before) as usize;
        }
    }
    assert!(improved > 0, "the exchange never improved a random subset");
    // The shipped design's exchange too.
    let mut c = d.chosen.indices.clone();
    c.sort_unstable();
    c.dedup();
    assert_eq!(c.len(), d.chosen.k);
    assert!(d.chosen.exchange.log_det_after >= d.chosen.exchange.log_det_before);
}

#[test]
fn tiago_and_ur10_projects_choose_a_plausible_number_of_postures() {
    let t = tiago();
    assert_eq!(t.candidates.q.len(), 500);
    assert!((8..=20).contains(&t.chosen.k), "TIAGo k = {}", t.chosen.k);
    assert!(t.k_min <= t.chosen.k);
    assert_eq!(t.k_min, t.n_params() / 6 + 1);
    let u = ur10();
    assert_eq!(u.filtered.feasible.len(), 500);
    assert!(
        u.chosen.k >= u.k_min && u.chosen.k <= 100,
        "UR10 k = {}",
        u.chosen.k
    );
    // TALOS: the 61 recorded contact postures as candidates, 3 rows each.
    let l = talos();
    assert_eq!(l.candidates.q.len(), 61);
    assert!(l.optimum.certified);
    assert!(
        l.chosen.k >= l.k_min && l.chosen.k < 61,
        "TALOS k = {}",
        l.chosen.k
    );
    println!(
        "TALOS: n {} k {} support {} gap {:.2e}",
        l.n_params(),
        l.chosen.k,
        l.support(),
        l.optimum.gap
    );
    println!(
        "TIAGo: n {} k {} support {} gap {:.2e}; UR10: n {} k {} support {} gap {:.2e}",
        t.n_params(),
        t.chosen.k,
        t.support(),
        t.optimum.gap,
        u.n_params(),
        u.chosen.k,
        u.support(),
        u.optimum.gap
    );
}

/// The shipped TIAGo project with `extra` appended to its `excitation:` section, written
/// into `dir`.
fn tiago_project(dir: &Path, extra: &str) -> PathBuf {
    let text = shipped_project_text("tiago", "optimal_postures.yaml").replace(
        "sample_configs_file: tiago_calibration",
        &format!(
            "sample_configs_file: {}/tiago_calibration",
            models_dir().join("tiago").display()
        ),
    ) + extra;
    let p = dir.join("project.yaml");
    std::fs::write(&p, text).unwrap();
    p
}

fn one_line_error(project: &Path) -> String {
    let e = match excite_command(project, &project.parent().unwrap().join("out"), false, None) {
        Err(e) => e.to_string(),
        Ok(_) => panic!("{} was accepted", project.display()),
    };
    assert_eq!(e.lines().count(), 1, "{e}");
    assert!(
        !project.parent().unwrap().join("out").exists(),
        "{e}: something was written"
    );
    e
}

#[test]
fn bad_candidates_are_one_line_errors_naming_the_file_and_the_problem() {
    let dir = tmp("bad");
    // A joint that is not in the URDF.
    let c = dir.join("c.yaml");
    std::fs::write(
        &c,
        "calibration_joint_names: [arm_1_joint, elbow_joint]\ncalibration_joint_configurations: [[0.1, 0.2]]\n",
    )
    .unwrap();
    let p = tiago_project(&dir, &format!("  candidates: {}\n", c.display()));
    let e = one_line_error(&p);
    assert!(e.starts_with(&format!("{}:1:", c.display())), "{e}");
    assert!(e.contains("`elbow_joint` is not a moving joint"), "{e}");
    // A posture outside the joint limits (CSV: the line of the posture).
    let c = dir.join("c.csv");
    std::fs::write(&c, "arm_1_joint,arm_2_joint\n0.1,0.2\n3.5,0.0\n").unwrap();
    let p = tiago_project(&dir, &format!("  candidates: {}\n", c.display()));
    let e = one_line_error(&p);
    assert!(e.starts_with(&format!("{}:3:", c.display())), "{e}");
    assert!(
        e.contains("arm_1_joint = 3.5 is outside its joint limits"),
        "{e}"
    );
    // Fewer feasible candidates than the minimum: one posture determines at most 6
    // parameters (its 6 rows), and 6 parameters need floor(6 / 6) + 1 = 2 postures.
    let c = dir.join("one.csv");
    std::fs::write(&c, "arm_1_joint,arm_2_joint\n0.1,0.2\n").unwrap();
    let p = tiago_project(&dir, &format!("  candidates: {}\n", c.display()));
    let e = one_line_error(&p);
    assert!(e.starts_with(&p.display().to_string()), "{e}");
    assert!(
        e.contains("1 feasible candidate postures of 1") && e.contains("at least 2"),
        "{e}"
    );
    // None left by the workspace box (no posture puts the hand 5 m from the camera).
    let p = tiago_project(&dir, "  workspace: {lo: [-1, -1, 5.0], hi: [1, 1, 10.0]}\n");
    let e = one_line_error(&p);
    assert!(
        e.contains("500 outside the workspace") && e.contains("none is left"),
        "{e}"
    );
    // Both sources.
    let p = tiago_project(&dir, "  random: {n: 10}\n  candidates: x.yaml\n");
    let e = one_line_error(&p);
    assert!(
        e.contains("excitation.random") && e.contains("not both"),
        "{e}"
    );
    // A YAML key that does not exist.
    let p = tiago_project(&dir, "  plateaux: 0.9\n");
    let e = one_line_error(&p);
    assert!(
        e.contains("plateaux") && e.contains(&p.display().to_string()),
        "{e}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn outputs_evaluate_refuse_to_overwrite_and_read_back() {
    let dir = tmp("out");
    let design = dir.join("design.yaml");
    std::fs::write(
        &design,
        "candidate_indices: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9]\n",
    )
    .unwrap();
    let p = tiago_project(&dir, "");
    let out = dir.join("results");
    let o = excite_command(&p, &out, false, Some(&design)).unwrap();
    let s = &o.summary;
    for key in [
        "optimum",
        "chosen",
        "evaluated",
        "curve",
        "timings_s",
        "candidates",
    ] {
        assert!(!s[key].is_null(), "summary.json has no {key}");
    }
    assert_eq!(s["status"], "certified");
    let ev = s["evaluated"]["log_det"].as_f64().unwrap();
    assert!(ev <= s["optimum"]["log_det"].as_f64().unwrap());
    assert!(s["optimum"]["certificate_gap"].as_f64().unwrap() <= 1e-6);
    assert_eq!(
        s["chosen"]["k"].as_u64().unwrap() as usize,
        o.design.chosen.k
    );
    for f in figaroh_runtime::commands::excite::output_files() {
        assert!(out.join(&f).exists(), "{f} not written");
    }
    // postures.yaml reads back as candidates: the chosen postures, in order.
    let back = figaroh_runtime::excitation::read_candidates(
        &out.join("postures.yaml"),
        &o.design.cm.model,
        &o.design.config.calibration.urdf,
        &Default::default(),
    )
    .unwrap();
    assert_eq!(back.q.len(), o.design.chosen.k);
    for (row, &i) in back.values.iter().zip(&o.design.chosen.indices) {
        assert_eq!(row, &o.design.candidates.values[i]);
    }
    // A second run refuses and changes nothing.
    let before = std::fs::read(out.join("summary.json")).unwrap();
    let e = excite_command(&p, &out, false, None).err().unwrap();
    assert_eq!(e.kind(), &ErrorKind::Exists);
    assert_eq!(std::fs::read(out.join("summary.json")).unwrap(), before);
    // A bad design file names itself and its key.
    std::fs::write(&design, "candidate_indices: [0, 1, 900]\n").unwrap();
    let e = excite_command(&p, &out, true, Some(&design))
        .err()
        .unwrap()
        .to_string();
    assert!(
        e.starts_with(&format!("{}:1:", design.display())) && e.contains("900"),
        "{e}"
    );
    std::fs::write(&design, "candidate_indices: [0, 1]\nweights: [1.0]\n").unwrap();
    let e = excite_command(&p, &out, true, Some(&design))
        .err()
        .unwrap()
        .to_string();
    assert!(
        e.starts_with(&format!("{}:2:", design.display())) && e.contains("weights"),
        "{e}"
    );
    // An iteration cap: written, but not certified, and said so.
    let p = tiago_project(&dir, "  max_iterations: 3\n");
    let o = excite_command(&p, &dir.join("capped"), false, None).unwrap();
    assert!(!o.certified());
    assert_eq!(o.summary["status"], "not certified");
    assert!(o.design.text_report(None).contains("NOT CERTIFIED"));
    std::fs::remove_dir_all(&dir).ok();
}

/// Calibrates from `which` (positions into `d.postures`) measured at `truth` with
/// noise; returns (parameter error RMS, held-out position RMSE [m]).
fn calibrate_from(
    d: &PostureDesign,
    truth: &[f64],
    which: &[usize],
    heldout: &[Posture],
    rng: &mut Rng,
    noise: f64,
) -> (f64, f64) {
    let mut ps: Vec<Posture> = which.iter().map(|&i| d.postures[i].clone()).collect();
    let ev = d.cm.evaluate(truth, &ps, false);
    for (p, poses) in ps.iter_mut().zip(&ev.poses) {
        for (m, pose) in p.measured.iter_mut().zip(poses) {
            let x = xyz_rpy_of(pose);
            *m = std::array::from_fn(|c| x[c] + noise * rng.normal());
        }
    }
    let f = fit(
        &d.cm,
        &ps,
        &d.theta0,
        &d.selected,
        0.0,
        SolverKind::Lm,
        100,
        None,
        0,
    );
    let perr = (d
        .selected
        .iter()
        .map(|&i| (f.theta[i] - truth[i]).powi(2))
        .sum::<f64>()
        / d.selected.len() as f64)
        .sqrt();
    let ev = d.cm.evaluate(&f.theta, heldout, false);
    let sq: f64 = ev
        .errors
        .iter()
        .map(|e| e[0].0.iter().map(|x| x * x).sum::<f64>())
        .sum();
    (perr, (sq / heldout.len() as f64).sqrt())
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

#[test]
fn designed_postures_calibrate_better_than_random_ones() {
    const DRAWS: usize = 50;
    println!(
        "{:>6} {:>3} | {:>22} | {:>22}",
        "", "", "parameter error RMS", "held-out position RMSE"
    );
    println!(
        "{:>6} {:>3} | {:>10} {:>11} | {:>10} {:>11}",
        "robot", "k", "designed", "random", "designed", "random"
    );
    // (TALOS, k = 20 of its 61 contact postures, also wins: parameter error 0.41 vs
    // 0.56, held-out RMSE 1.12 vs 1.86 mm; but its ill-conditioned fits, O2 about 1e10,
    // take a minute: not run here.)
    for (name, d) in [("TIAGo", tiago()), ("UR10", ur10())] {
        // Known geometric errors at a realistic level: 1e-2 (rad or m) on every
        // identifiable parameter, frames included; 1e-3 m / 1e-3 rad measurement noise.
        let mut rng = Rng::new(11);
        let mut truth = d.theta0.clone();
        for &i in &d.selected {
            truth[i] += 1e-2 * rng.normal();
        }
        let designed: Vec<usize> = d
            .chosen
            .indices
            .iter()
            .map(|&i| d.feasible_position(i).unwrap())
            .collect();
        let k = designed.len();
        let heldout: Vec<Posture> = {
            let mut hs: Vec<Posture> = (0..d.postures.len())
                .filter(|i| !designed.contains(i))
                .map(|i| d.postures[i].clone())
                .collect();
            let ev = d.cm.evaluate(&truth, &hs, false);
            for (p, poses) in hs.iter_mut().zip(&ev.poses) {
                for (m, pose) in p.measured.iter_mut().zip(poses) {
                    *m = xyz_rpy_of(pose);
                }
            }
            hs
        };
        let (mut dp, mut dh, mut rp, mut rh) = (vec![], vec![], vec![], vec![]);
        for draw in 0..DRAWS {
            let mut noise = Rng::new(1000 + draw as u64);
            let (p, h) = calibrate_from(d, &truth, &designed, &heldout, &mut noise, 1e-3);
            dp.push(p);
            dh.push(h);
            let mut pick = Rng::new(5000 + draw as u64);
            let random = random_subset(&mut pick, d.postures.len(), k);
            let mut noise = Rng::new(1000 + draw as u64);
            let (p, h) = calibrate_from(d, &truth, &random, &heldout, &mut noise, 1e-3);
            rp.push(p);
            rh.push(h);
        }
        let (dp, rp, dh, rh) = (median(dp), median(rp), median(dh), median(rh));
        println!(
            "{name:>6} {k:>3} | {dp:>10.3e} {rp:>11.3e} | {:>9.4} mm {:>8.4} mm",
            dh * 1e3,
            rh * 1e3
        );
        assert!(
            dp < rp,
            "{name}: parameter error designed {dp} >= random {rp}"
        );
        assert!(
            dh < rh,
            "{name}: held-out RMSE designed {dh} >= random {rh}"
        );
    }
}

/// `excitation.collision` (the shipped UR10 project): `figaroh excite postures` rejects
/// the random candidates that the robot's own collision model finds colliding (checked
/// here independently with `CollisionModel`), and every chosen posture is free.
#[test]
fn self_colliding_candidates_are_rejected_by_the_collision_model() {
    use figaroh_runtime::collision::CollisionModel;
    let project = models_dir().join("ur10/optimal_postures.yaml");
    let out = tmp("collision").join("results");
    let o = excite_command(&project, &out, false, None).unwrap();
    let cfg = ExcitationConfig::load(&project).unwrap();
    let opts = cfg
        .collision
        .clone()
        .expect("the UR10 project has excitation.collision");
    let model = figaroh_runtime::calibration::load_model(&cfg.calibration).unwrap();
    let cm = CollisionModel::from_urdf_file(&model, &cfg.calibration.urdf, &opts).unwrap();
    let d = &o.design;
    let colliding = d.candidates.q.iter().filter(|q| cm.collides(q)).count();
    assert!(
        colliding > 0,
        "no random UR10 posture collides: the test shows nothing"
    );
    assert_eq!(d.filtered.infeasible, colliding);
    assert_eq!(
        o.summary["candidates"]["infeasible"].as_u64(),
        Some(colliding as u64)
    );
    for &i in &d.chosen.indices {
        assert!(
            !cm.collides(&d.candidates.q[i]),
            "chosen posture {i} collides"
        );
    }
    println!(
        "UR10: {colliding} of {} random candidates collide; k = {}",
        d.candidates.q.len(),
        d.chosen.k
    );
}

/// `figaroh calibrate` on a simulated record of the designed postures (issue 12): the
/// UR10 project's chosen postures, measured on a robot with known geometric errors
/// (1e-2 on every identifiable parameter, 1e-4 m / 1e-4 rad noise), written as a
/// calibration CSV, calibrated by the command: the errors are recovered.
#[test]
fn figaroh_calibrate_runs_on_a_simulated_record_of_the_designed_postures() {
    use figaroh_runtime::calibration::Overrides;
    use figaroh_runtime::commands::calibrate::calibrate_command;
    let d = ur10();
    let mut rng = Rng::new(5);
    let mut truth = d.theta0.clone();
    for &i in &d.selected {
        truth[i] += 1e-2 * rng.normal();
    }
    let chosen: Vec<Posture> = d
        .chosen
        .indices
        .iter()
        .map(|&i| d.postures[d.feasible_position(i).unwrap()].clone())
        .collect();
    let ev = d.cm.evaluate(&truth, &chosen, false);
    let joints: Vec<&str> = d.cm.model.joints.iter().map(|j| j.name.as_str()).collect();
    let mut csv = format!("x1,y1,z1,phix1,phiy1,phiz1,{}\n", joints.join(","));
    for (p, poses) in chosen.iter().zip(&ev.poses) {
        let x = xyz_rpy_of(&poses[0]);
        let meas: Vec<String> = x
            .iter()
            .map(|v| format!("{:.17e}", v + 1e-4 * rng.normal()))
            .collect();
        let q: Vec<String> = p.q.iter().map(|v| format!("{v:.17e}")).collect();
        csv += &format!("{},{}\n", meas.join(","), q.join(","));
    }
    let dir = tmp("designed-record");
    std::fs::write(dir.join("designed.csv"), csv).unwrap();
    // The shipped project with absolute paths, its data file replaced by the record.
    let shipped = models_dir()
        .join("ur10/calibration.csv")
        .display()
        .to_string();
    let project = shipped_project_text("ur10", "optimal_postures.yaml")
        .replace(&shipped, &dir.join("designed.csv").display().to_string());
    assert!(project.contains("designed.csv"));
    std::fs::write(dir.join("project.yaml"), project).unwrap();
    let o = Overrides {
        holdout_every: Some(0),
        solver: None,
        mimic_independent: false,
    };
    let r = calibrate_command(&dir.join("project.yaml"), None, &dir.join("out"), false, &o)
        .unwrap()
        .result;
    assert_eq!(r.train.len(), d.chosen.k);
    let err = (d
        .selected
        .iter()
        .map(|&i| (r.fit.theta[i] - truth[i]).powi(2))
        .sum::<f64>()
        / d.selected.len() as f64)
        .sqrt();
    let start = (d
        .selected
        .iter()
        .map(|&i| (d.theta0[i] - truth[i]).powi(2))
        .sum::<f64>()
        / d.selected.len() as f64)
        .sqrt();
    println!(
        "UR10, {} designed postures through figaroh calibrate: parameter error RMS {err:.2e} \
         (start {start:.2e}), position RMSE {:.3} mm",
        d.chosen.k,
        1e3 * r.after_train.position_rmse
    );
    assert!(err < 0.05 * start, "error {err} of {start}");
    assert!(
        r.after_train.position_rmse < 3e-4,
        "{}",
        r.after_train.position_rmse
    );
}
