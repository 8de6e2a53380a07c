//! Issue 15 (first part): identification of a human's segments from a force plate.
//! The wrench model against Pinocchio (a prototype with Pinocchio 4.1's
//! `computeJointTorqueRegressor`, `difference` and the pelvis placement's action gave
//! the nominal figures quoted below), and the estimation on the shipped record.

use figaroh_codegen::base_params::BaseParams;
use figaroh_codegen::params::{Extras, ParamLayout};
use figaroh_codegen::{LoadOptions, Model};
use figaroh_runtime::identification::{
    axis_rmse, process_wrench_record, stacked_wrench_rows, WrenchProcessing,
};
use figaroh_runtime::solve::{JointRows, LsProblem};
use figaroh_tests::models_dir;
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};

fn human() -> Model {
    Model::from_urdf_file(
        models_dir().join("human/human.urdf"),
        &LoadOptions {
            free_flyer: true,
            ..LoadOptions::default()
        },
    )
    .unwrap()
}

/// The project's processing at cut-off `fc` (both sides; the wrench unfiltered at 5 Hz,
/// the plate's own).
fn processing(fc: f64) -> WrenchProcessing {
    WrenchProcessing {
        ts: 1.0 / 30.0,
        order: 4,
        cutoff_q: fc,
        cutoff_wrench: (fc < 5.0).then_some(fc),
        trim: 20,
    }
}

/// The record: configurations (43) and plate wrenches (6) per sample.
fn record() -> (Vec<Vec<f64>>, Vec<[f64; 6]>) {
    let text =
        std::fs::read_to_string(models_dir().join("human/q_forces_30hz_filtered.csv")).unwrap();
    let mut q = Vec::new();
    let mut w = Vec::new();
    for line in text.lines().skip(1) {
        let x: Vec<f64> = line.split(',').map(|v| v.trim().parse().unwrap()).collect();
        assert_eq!(x.len(), 49);
        q.push(x[..43].to_vec());
        w.push(std::array::from_fn(|i| x[43 + i]));
    }
    (q, w)
}

#[test]
fn human_wrench_model_and_fit() {
    let model = human();
    assert_eq!((model.nq, model.nv), (43, 42));
    let layout = ParamLayout::figaroh(&model, Extras::default());
    let nominal = layout.nominal(&model, |_, _| 0.0);
    let (q, w) = record();
    let plate = (Matrix3::identity(), Vector3::zeros());
    eprintln!("cut-off [Hz] | held-out nominal F / M | identified (OLS) F / M | reduction F / M");
    for fc in [5.0, 3.0] {
        let p = processing(fc);
        let s = process_wrench_record(&model, &q, &w, &p).unwrap();
        let n = s.q.len();
        let cut = (0.8 * n as f64) as usize;
        let (wt, tt) = stacked_wrench_rows(&model, &layout, &s, 0..cut, &plate);
        let (wv, tv) = stacked_wrench_rows(&model, &layout, &s, cut..n, &plate);
        let base = BaseParams::from_stacked(&wt, 1e-8);
        let ind = &base.independent;
        let wb = DMatrix::from_fn(wt.nrows(), ind.len(), |r, c| wt[(r, ind[c])]);
        let ls = LsProblem::new(&wb, &tt, JointRows::uniform(6, cut).unwrap()).unwrap();
        let ols = ls.ols();
        let wvb = DMatrix::from_fn(wv.nrows(), ind.len(), |r, c| wv[(r, ind[c])]);
        let nom_v = axis_rmse(&(&wv * DVector::from_column_slice(&nominal)), &tv, n - cut);
        let id_v = axis_rmse(&(&wvb * &ols.phi), &tv, n - cut);
        eprintln!(
            "{fc} | {:.2} / {:.2} | {:.2} / {:.2} | {:.1}% / {:.1}%  (rank {}, per axis nominal {:?}, identified {:?})",
            nom_v.1,
            nom_v.2,
            id_v.1,
            id_v.2,
            100.0 * (1.0 - id_v.1 / nom_v.1),
            100.0 * (1.0 - id_v.2 / nom_v.2),
            base.rank,
            nom_v.0.map(|x| (x * 100.0).round() / 100.0),
            id_v.0.map(|x| (x * 100.0).round() / 100.0)
        );
        if fc != 3.0 {
            continue;
        }
        // Physically consistent segments: the URDF (the anthropometric table) as the
        // entropic prior, the total mass the plate's (mean vertical force / g).
        use figaroh_runtime::physical::{solve_physical_base, PhysicalConfig, PhysicalConfigExt};
        let plate_mass = w.iter().map(|x| x[2]).sum::<f64>() / w.len() as f64 / 9.81;
        let urdf = std::fs::read_to_string(models_dir().join("human/human.urdf")).unwrap();
        let weights = ls
            .wls_weights(&ols, figaroh_runtime::solve::JointVariance::Gautier)
            .unwrap();
        for weight in [0.1, 1.0, 10.0, 100.0] {
            let mut opts = PhysicalConfig::default()
                .options(&model, Some(&urdf))
                .unwrap();
            opts.prior = figaroh_runtime::physical::Prior::Entropic { weight };
            opts.total_mass = Some(plate_mass);
            opts.weights = Some(weights.clone());
            let sol = solve_physical_base(&ls, &base, &model, &layout, &nominal, &opts).unwrap();
            let xb = DVector::from_vec(base.base_values(sol.phi.as_slice()));
            let ph_v = axis_rmse(&(&wvb * &xb), &tv, n - cut);
            let mass: f64 = sol.bodies.iter().map(|b| b.params[0]).sum();
            let plausible = sol
                .bodies
                .iter()
                .filter(|b| b.implausible().is_none())
                .count();
            eprintln!(
                "physical (entropic {weight}): {:?}, held-out F {:.2} M {:.2} ({:.1}% / {:.1}% below the table), mass {mass:.3} kg (plate {plate_mass:.3}, URDF {:.3}), {plausible} of {} plausible, {:.2} s",
                sol.status,
                ph_v.1,
                ph_v.2,
                100.0 * (1.0 - ph_v.1 / nom_v.1),
                100.0 * (1.0 - ph_v.2 / nom_v.2),
                model.total_mass(),
                sol.bodies.len(),
                sol.solve_time
            );
        }
    }
}

/// The world-frame wrench rows against Pinocchio's (`tools/human_wrench_fixture.py`):
/// the free-flyer rows of its joint-torque regressor mapped by the pelvis placement's
/// dual action, at five configurations of the record with random velocities and
/// accelerations; and the nominal wrench `Y_w phi`.
#[test]
fn wrench_rows_match_pinocchio() {
    use figaroh_codegen::params::RegressorWorkspace;
    use figaroh_runtime::identification::wrench_rows;
    let model = human();
    let layout = ParamLayout::figaroh(&model, Extras::default());
    let nominal = layout.nominal(&model, |_, _| 0.0);
    let fx: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(figaroh_tests::fixture_dir().join("human/human_wrench.json"))
            .unwrap(),
    )
    .unwrap();
    let vec = |v: &serde_json::Value| -> Vec<f64> {
        v.as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect()
    };
    let plate = (Matrix3::identity(), Vector3::zeros());
    let np = layout.len();
    assert_eq!(np, 370);
    let mut rws = RegressorWorkspace::new(&model);
    let mut rows = vec![0.0; 6 * np];
    let mut worst: f64 = 0.0;
    for s in fx["samples"].as_array().unwrap() {
        let (q, v, a) = (vec(&s["q"]), vec(&s["v"]), vec(&s["a"]));
        wrench_rows(&model, &layout, &mut rws, &q, &v, &a, &plate, &mut rows);
        let reference = s["regressor_world"].as_array().unwrap();
        let wref = vec(&s["wrench_world"]);
        for axis in 0..6 {
            let r = vec(&reference[axis]);
            let scale = r.iter().fold(1.0f64, |m, x| m.max(x.abs()));
            for (c, col) in layout.columns.iter().enumerate() {
                // Pinocchio's columns: ten per body in its order.
                let figaroh_codegen::params::Column::Std { body, param } = *col else {
                    panic!("only body columns");
                };
                let pc = 10 * body + param.pinocchio_index();
                worst = worst.max((rows[axis * np + c] - r[pc]).abs() / scale);
            }
            let wmine: f64 = (0..np).map(|c| rows[axis * np + c] * nominal[c]).sum();
            assert!(
                (wmine - wref[axis]).abs() <= 1e-9 * wref[axis].abs().max(1.0),
                "row {}: axis {axis}: {wmine} vs {}",
                s["row"],
                wref[axis]
            );
        }
    }
    eprintln!("wrench rows against Pinocchio: worst relative difference {worst:.1e}");
    assert!(worst < 1e-10, "{worst}");
}

/// The shipped project through `figaroh identify`'s force-plate path: the issue's
/// figures on the held-out last 20% (the identified segments' averaged wrench RMSE at
/// most 20 N and 30 N m, at least 15% and 20% below the anthropometric table's), the
/// total mass the plate's within 1%, every segment physical and plausible, the
/// segment masses within the project's band (`mass_ratio: [0.5, 1.5]`), the outputs
/// written.
#[test]
fn human_project_meets_the_issue_figures() {
    use figaroh_runtime::identification::identify_wrench_command;
    let dir = std::env::temp_dir().join(format!("figaroh-human-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let o = identify_wrench_command(
        &models_dir().join("human/identification.yaml"),
        Some(&dir),
        false,
        &(),
    )
    .unwrap();
    let s = &o.summary;
    let r = &s["wrench_rmse"];
    let g = |k: &str, q: &str| r[k][q].as_f64().unwrap();
    let (nf, nm) = (
        g("nominal_heldout", "force_N"),
        g("nominal_heldout", "moment_Nm"),
    );
    let (f, m) = (
        g("identified_heldout", "force_N"),
        g("identified_heldout", "moment_Nm"),
    );
    eprintln!(
        "held-out: table {nf:.2} N / {nm:.2} N m, identified {f:.2} N / {m:.2} N m ({:.1}% / {:.1}% below)",
        100.0 * (1.0 - f / nf),
        100.0 * (1.0 - m / nm)
    );
    assert!(f <= 20.0 && m <= 30.0, "{f} {m}");
    assert!(f <= 0.85 * nf && m <= 0.80 * nm, "{f}/{nf} {m}/{nm}");
    let mass = &s["total_mass_kg"];
    let (mi, mp) = (
        mass["identified"].as_f64().unwrap(),
        mass["plate"].as_f64().unwrap(),
    );
    assert!((mi / mp - 1.0).abs() < 0.01, "{mi} {mp}");
    assert_eq!(
        o.physical.status,
        figaroh_runtime::physical::PhysicalStatus::Solved
    );
    for b in &o.physical.bodies {
        assert!(b.min_pseudo_inertia_eigenvalue >= -1e-9, "{}", b.joint);
        assert!(
            b.implausible().is_none(),
            "{}: {:?}",
            b.joint,
            b.implausible()
        );
        let (m0, m1) = (b.nominal[0], b.params[0]);
        if m0 > 0.0 {
            assert!(
                (0.5 * m0 - 1e-6..=1.5 * m0 + 1e-6).contains(&m1),
                "{}: {m1} of {m0}",
                b.joint
            );
        } else {
            assert!(m1 <= 0.1 + 1e-6, "{}: {m1}", b.joint);
        }
        eprintln!(
            "  {:<24} table {m0:>7.3} kg  identified {m1:>7.3} kg",
            b.joint
        );
    }
    let names: Vec<String> = o
        .files
        .iter()
        .map(|f| f.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    for want in ["summary.json", "parameters.yaml", "human_identified.urdf"] {
        assert!(names.iter().any(|n| n == want), "{names:?}");
    }
    // A second run without --force writes nothing and says which file is in the way.
    let e = identify_wrench_command(
        &models_dir().join("human/identification.yaml"),
        Some(&dir),
        false,
        &(),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("exists"), "{e}");
    std::fs::remove_dir_all(&dir).ok();
}

/// Known truth: the record's own motion (processed as the project does), the wrench of
/// the URDF's segments perturbed by up to 20% (still physical), Gaussian noise per axis
/// at the real fit's training residual. The WLS base parameters come back within their
/// sigma: RMS of `(estimate - truth) / sigma` in [0.8, 1.2], at most 4 of them beyond
/// 3 sigma and none beyond 4.5 (with 262 parameters, "every one within 3 sigma" fails
/// by chance half the time: 1 - 0.9973^262).
#[test]
fn human_known_truth_within_sigma() {
    use figaroh_codegen::sampling::Rng;
    let model = human();
    let layout = ParamLayout::figaroh(&model, Extras::default());
    let nominal = layout.nominal(&model, |_, _| 0.0);
    let mut truth_model = model.clone();
    let mut rng = Rng::new(20);
    for j in truth_model.joints.iter_mut() {
        j.body = crate::physical::perturb_by(&j.body, &mut rng, 0.2);
    }
    let truth = layout.nominal(&truth_model, |_, _| 0.0);
    let (q, w) = record();
    let p = processing(3.0);
    let s = process_wrench_record(&model, &q, &w, &p).unwrap();
    let n = s.q.len();
    let plate = (Matrix3::identity(), Vector3::zeros());
    let (wt, tt) = stacked_wrench_rows(&model, &layout, &s, 0..n, &plate);
    let base = BaseParams::from_stacked(&wt, 1e-8);
    let ind = &base.independent;
    let wb = DMatrix::from_fn(wt.nrows(), ind.len(), |r, c| wt[(r, ind[c])]);
    // The real fit's residual per axis sets the noise.
    let ls = LsProblem::new(&wb, &tt, JointRows::uniform(6, n).unwrap()).unwrap();
    let real = ls.ols();
    let noise: Vec<f64> = real.rmse_per_joint.clone();
    let clean = &wt * DVector::from_column_slice(&truth);
    let tau = DVector::from_fn(clean.len(), |i, _| clean[i] + noise[i / n] * rng.normal());
    let ls = LsProblem::new(&wb, &tau, JointRows::uniform(6, n).unwrap()).unwrap();
    // WLS (per-axis variances): the axes' noise differs, OLS's pooled sigma would not
    // be each parameter's.
    let fit = ls.wls_from(&ls.ols(), figaroh_runtime::solve::JointVariance::Gautier);
    let tb = base.base_values(&truth);
    let nb = base.base_values(&nominal);
    let z: Vec<f64> = (0..base.rank)
        .map(|i| (fit.phi[i] - tb[i]) / fit.std[i])
        .collect();
    let rms = (z.iter().map(|x| x * x).sum::<f64>() / z.len() as f64).sqrt();
    let beyond3 = z.iter().filter(|x| x.abs() > 3.0).count();
    let worst = z.iter().fold(0.0f64, |a, x| a.max(x.abs()));
    // How far the table is, in the same sigma (the truth is 20% away from it).
    let zn = (0..base.rank)
        .map(|i| ((nb[i] - tb[i]) / fit.std[i]).powi(2))
        .sum::<f64>()
        .sqrt()
        / (base.rank as f64).sqrt();
    eprintln!(
        "human known truth: {} base parameters, noise per axis {noise:.2?}; z RMS {rms:.3}, {beyond3} beyond 3 sigma, worst {worst:.2}; the table's RMS z {zn:.1}",
        base.rank
    );
    assert!((0.8..1.2).contains(&rms), "{rms}");
    assert!(beyond3 <= 4 && worst < 4.5, "{beyond3} {worst}");
}

/// Force-plate projects that cannot run say why, naming the key, and write nothing.
#[test]
fn human_project_errors_name_the_key() {
    use figaroh_runtime::identification::identify_wrench_command;
    let text = figaroh_tests::shipped_project_text("human", "identification.yaml");
    let dir = std::env::temp_dir().join(format!("figaroh-human-err-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    for (from, to, want) in [
        (
            ", q_42]",
            "]",
            "identification.data.positions.columns: 42 names",
        ),
        (
            "Mx, My, Mz]",
            "Mx, My]",
            "identification.data.efforts.columns: 5 names",
        ),
        (
            "is_joint_torques : False",
            "is_joint_torques : True",
            "identification.problem_params.is_joint_torques",
        ),
        (
            "total_mass: plate",
            "total_mass: scale",
            "identification.external_wrench.total_mass",
        ),
        (
            "fraction: 0.2",
            "fraction: 1.5",
            "identification.validation.fraction",
        ),
    ] {
        assert!(text.contains(from), "{from}");
        let p = dir.join("p.yaml");
        std::fs::write(&p, text.replace(from, to)).unwrap();
        let out = dir.join("out");
        let e = match identify_wrench_command(&p, Some(&out), false, &()) {
            Ok(_) => panic!("{to}: accepted"),
            Err(e) => e.to_string(),
        };
        assert!(e.contains(want) && e.contains("p.yaml"), "{to}: {e}");
        assert!(!out.exists(), "{to}: nothing written");
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// `physical.mass_pairs`: `left_right` pairs every `left_X` joint of the human with its
/// `right_X` (14 pairs: 6 leg and 8 arm joints per side), a list names them, anything
/// else is an error naming the key; the solve then gives mirrored segments one mass.
#[test]
fn mass_pairs_pair_mirrored_segments() {
    use figaroh_runtime::physical::{solve_physical, PhysicalConfig, PhysicalConfigExt};
    let model = human();
    let cfg = |y: &str| -> PhysicalConfig { serde_yaml::from_str(y).unwrap() };
    let o = cfg("mass_pairs: left_right").options(&model, None).unwrap();
    assert_eq!(o.equal_masses.len(), 14);
    for &(a, b) in &o.equal_masses {
        let (na, nb) = (&model.joints[a].name, &model.joints[b].name);
        assert_eq!(na.replacen("left_", "right_", 1), *nb);
    }
    let o2 = cfg("mass_pairs: [[left_knee, right_knee]]")
        .options(&model, None)
        .unwrap();
    assert_eq!(o2.equal_masses.len(), 1);
    let e = cfg("mass_pairs: up_down")
        .options(&model, None)
        .unwrap_err();
    assert!(
        e.contains("physical.mass_pairs") && e.contains("left_right"),
        "{e}"
    );
    let e = cfg("mass_pairs: [[left_knee, nose]]")
        .options(&model, None)
        .unwrap_err();
    assert!(
        e.contains("physical.mass_pairs") && e.contains("nose"),
        "{e}"
    );
    // The constraint holds in a solve (the record's training part, knees only).
    let layout = ParamLayout::figaroh(&model, Extras::default());
    let nominal = layout.nominal(&model, |_, _| 0.0);
    let (q, w) = record();
    let p = processing(3.0);
    let s = process_wrench_record(&model, &q[..900], &w[..900], &p).unwrap();
    let plate = (Matrix3::identity(), Vector3::zeros());
    let (wt, tt) = stacked_wrench_rows(&model, &layout, &s, 0..s.q.len(), &plate);
    let ls = LsProblem::new(&wt, &tt, JointRows::uniform(6, s.q.len()).unwrap()).unwrap();
    let sol = solve_physical(&ls, &model, &layout, &nominal, &o2).unwrap();
    let m = |n: &str| sol.bodies.iter().find(|b| b.joint == n).unwrap().params[0];
    let (l, r) = (m("left_knee"), m("right_knee"));
    eprintln!("knees: {l} {r} ({:?})", sol.status);
    assert!((l - r).abs() <= 1e-6 * l.abs().max(1.0), "{l} {r}");
}
