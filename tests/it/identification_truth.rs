//! Known truth: torques simulated from the UR10's URDF parameters plus friction along
//! an exciting motion, with 1% noise, written as CSV files with a project file, are
//! identified back by `figaroh identify`'s pipeline.
//!
//! The truth of each base parameter is `phi_b = phi1 + beta phi2` of the simulated
//! standard parameters. The motion is fixed; only the noise changes with the seed, so
//! over the seeds the errors `z = (phi_hat - phi_b) / sigma_hat` test the reported
//! standard deviations: they must look like draws of a standard normal.

use figaroh_codegen::algo::GRAVITY;
use figaroh_codegen::params::{torques_into, Extras, JointParam, ParamLayout, RegressorWorkspace};
use figaroh_codegen::sampling::Rng;
use figaroh_codegen::{LoadOptions, Model};
use figaroh_runtime::identification::{identify, IdentificationConfig};
use std::path::{Path, PathBuf};

const TS: f64 = 0.01; // 100 Hz
const N: usize = 3000; // 30 s
const NOISE: f64 = 0.01; // 1% of each joint's torque RMS
const NOISE_TLS: f64 = 0.005; // TLS test: 0.5% of each current's RMS
const FV: [f64; 6] = [2.0, 2.5, 1.5, 0.6, 0.5, 0.3];
const FS: [f64; 6] = [3.0, 4.0, 2.0, 1.0, 0.8, 0.5];

fn ur10() -> (Model, PathBuf) {
    let p = figaroh_tests::fixture_dir().join("urdf/ur10_robot.urdf");
    (
        Model::from_urdf_file(&p, &LoadOptions::default()).unwrap(),
        p,
    )
}

/// A fixed exciting motion: per joint, a 5-harmonic Fourier series (base frequency
/// 0.1 Hz) with coefficients drawn once; positions, velocities, accelerations.
fn motion() -> [Vec<[f64; 6]>; 3] {
    let mut rng = Rng::new(2024);
    let wf = 2.0 * std::f64::consts::PI * 0.1;
    let coef: Vec<[(f64, f64); 5]> = (0..6)
        .map(|_| std::array::from_fn(|_| (rng.range(-0.5, 0.5), rng.range(-0.5, 0.5))))
        .collect();
    let q0: [f64; 6] = std::array::from_fn(|_| rng.range(-1.0, 1.0));
    let mut out = [Vec::new(), Vec::new(), Vec::new()];
    for i in 0..N {
        let t = i as f64 * TS;
        let mut s = [[0.0; 6]; 3];
        for j in 0..6 {
            s[0][j] = q0[j];
            for (k, &(a, b)) in coef[j].iter().enumerate() {
                let w = wf * (k + 1) as f64;
                let (sn, cs) = (w * t).sin_cos();
                s[0][j] += a / w * sn - b / w * cs;
                s[1][j] += a * cs + b * sn;
                s[2][j] += -a * w * sn + b * w * cs;
            }
        }
        for k in 0..3 {
            out[k].push(s[k]);
        }
    }
    out
}

/// Simulated torques (URDF bodies, friction FV/FS) and the truth vector of the layout.
fn simulate(model: &Model, m: &[Vec<[f64; 6]>; 3]) -> (Vec<[f64; 6]>, Vec<f64>, ParamLayout) {
    let extras = Extras {
        viscous_friction: true,
        coulomb_friction: true,
        ..Extras::default()
    };
    let layout = ParamLayout::figaroh(model, extras);
    let phi = layout.nominal(model, |j, p| match p {
        JointParam::Fv => FV[j],
        JointParam::Fs => FS[j],
        _ => 0.0,
    });
    let mut rws = RegressorWorkspace::<f64>::new(model);
    let mut tau = Vec::with_capacity(N);
    let mut t = [0.0; 6];
    for i in 0..N {
        torques_into(
            model, &layout, &mut rws, &phi, &m[0][i], &m[1][i], &m[2][i], GRAVITY, &mut t,
        );
        tau.push(t);
    }
    (tau, phi, layout)
}

fn write_csv(path: &Path, prefix: &str, rows: &[[f64; 6]]) {
    let mut s: String = (1..=6)
        .map(|j| format!("{prefix}{j}"))
        .collect::<Vec<_>>()
        .join(",");
    s.push('\n');
    for r in rows {
        s.push_str(
            &r.iter()
                .map(|x| format!("{x:e}"))
                .collect::<Vec<_>>()
                .join(","),
        );
        s.push('\n');
    }
    std::fs::write(path, s).unwrap();
}

/// The project of the simulated record, written into `dir`.
fn project(dir: &Path, urdf: &Path) -> PathBuf {
    let text = format!(
        "robot:\n  urdf: {}\nidentification:\n  robot_params:\n    - q_lim_def: 1.57\n      fv : None\n      fs : None\n      Ia : None\n      offset : None\n      reduction_ratio : None\n      ratio_essential : None\n  problem_params:\n    - is_external_wrench : False\n      is_joint_torques : True\n      has_friction : True\n      has_joint_offset : False\n      has_actuator_inertia : False\n      is_static_regressor : True\n      is_inertia_regressor : True\n      has_coupled_wrist : False\n  processing_params:\n    - cut_off_frequency_butterworth: 10.0\n      ts : {TS}\n  tls_params:\n    - mass_load : None\n      which_body_loaded : None\n  data:\n    positions: {{file: q.csv, columns: [q1, q2, q3, q4, q5, q6]}}\n    efforts: {{file: tau.csv, columns: [tau1, tau2, tau3, tau4, tau5, tau6]}}\n  processing:\n    trim: 20\n  solver: wls\n",
        urdf.display()
    );
    let p = dir.join("project.yaml");
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn ur10_parameters_are_identified_back_within_their_sigma() {
    let (model, urdf) = ur10();
    let m = motion();
    let (tau, phi, layout) = simulate(&model, &m);
    let rms: Vec<f64> = (0..6)
        .map(|j| (tau.iter().map(|t| t[j] * t[j]).sum::<f64>() / N as f64).sqrt())
        .collect();
    let seeds = [1u64, 2, 3, 4, 5, 6];
    let mut zs = Vec::new();
    let mut sigma_ratio = Vec::new();
    for &seed in &seeds {
        let dir = std::env::temp_dir().join(format!("figaroh-truth-{}-{seed}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let mut rng = Rng::new(seed);
        let noisy: Vec<[f64; 6]> = tau
            .iter()
            .map(|t| std::array::from_fn(|j| t[j] + NOISE * rms[j] * rng.normal()))
            .collect();
        write_csv(&dir.join("q.csv"), "q", &m[0]);
        write_csv(&dir.join("tau.csv"), "tau", &noisy);
        let p = project(&dir, &urdf);
        if seed == 1 {
            // Cross-validation on a second record (another noise draw, in degrees):
            // the prediction error is the noise.
            let again: Vec<[f64; 6]> = tau
                .iter()
                .map(|t| std::array::from_fn(|j| t[j] + NOISE * rms[j] * rng.normal()))
                .collect();
            let deg: Vec<[f64; 6]> = m[0].iter().map(|q| q.map(f64::to_degrees)).collect();
            write_csv(&dir.join("q_val.csv"), "q", &deg);
            write_csv(&dir.join("tau_val.csv"), "tau", &again);
            let text = std::fs::read_to_string(&p).unwrap() + "  validation:\n    data:\n      positions: {file: q_val.csv, columns: [q1, q2, q3, q4, q5, q6], unit: deg}\n      efforts: {file: tau_val.csv, columns: [tau1, tau2, tau3, tau4, tau5, tau6]}\n";
            std::fs::write(&p, text).unwrap();
        }
        let cfg = IdentificationConfig::load(&p).unwrap();
        let r = identify(&cfg, 2, &()).unwrap();
        if seed == 1 {
            let v = r
                .validation
                .as_ref()
                .expect("validated on the second record");
            for j in 0..6 {
                let ratio = v.rmse_per_joint[j] / (NOISE * rms[j]);
                eprintln!("validation joint {j}: rmse / noise {ratio:.3}");
                // The noise, plus the parameter error's share (p / n ~ 1.6%).
                assert!((0.95..1.08).contains(&ratio), "joint {j}: {ratio}");
            }
        }
        assert_eq!(
            r.model.layout, layout,
            "the project's layout is the simulated one"
        );
        let fit = r.fit();
        assert_eq!(fit.status, figaroh_runtime::solve::Status::Solved);
        let truth = r.model.base.base_values(&phi);
        // 36 rigid-body base parameters of the UR10 (as `figaroh inspect`) + fv, fs.
        assert_eq!(truth.len(), 36 + 12);
        let (z, worst) = crate::identification_pinocchio::z_scores(&r, &truth);
        zs.extend(z);
        // The residual of each joint is the injected noise.
        for j in 0..6 {
            sigma_ratio.push(fit.rmse_per_joint[j] / (NOISE * rms[j]));
        }
        eprintln!(
            "seed {seed}: max |z| {:.2} ({}), rmse {:.4}",
            worst.0, worst.1, fit.rmse
        );
        // Every base parameter within 3 sigma of the truth.
        assert!(
            worst.0 < 3.0,
            "seed {seed}: {} is {:.2} sigma off",
            worst.1,
            worst.0
        );
        std::fs::remove_dir_all(&dir).ok();
    }
    // The sigmas are those of the noise: over all seeds and parameters the errors are
    // standard normal. With 288 values the RMS of z has a relative spread of about
    // 1/sqrt(2 * 288) = 4%: 0.85..1.15 is more than 3 of those.
    let rms_z = (zs.iter().map(|z| z * z).sum::<f64>() / zs.len() as f64).sqrt();
    let mean_z = zs.iter().sum::<f64>() / zs.len() as f64;
    eprintln!(
        "z over {} values: rms {rms_z:.3}, mean {mean_z:.3}",
        zs.len()
    );
    assert!((0.85..1.15).contains(&rms_z), "rms of z {rms_z}");
    // A mean far from 0 would be a bias (e.g. from the differentiation): its standard
    // error is 1/sqrt(288) = 0.06 if the z were independent (they are correlated within
    // a seed, so allow 0.25).
    assert!(mean_z.abs() < 0.25, "mean of z {mean_z}");
    for r in &sigma_ratio {
        // rmse_j / sigma_j is sqrt(chi2_(n-p) / n) with n = 2960 rows per joint and p
        // <= 48 parameters: mean about 0.99, standard deviation 1/sqrt(2n) = 1.3%. Over
        // the 36 (joint, seed) values the extremes reach about 2.3 of those (0.96 was
        // seen); 5% is 3.8 standard deviations.
        assert!((0.95..1.05).contains(r), "residual / injected noise {r}");
    }
}

/// Drive gains by TLS: the UR10 moved twice along the motion, without and with a
/// 3 kg payload on its last body; motor currents `i_j = tau_j / g_j` with 0.5% noise.
#[test]
fn ur10_drive_gains_and_parameters_by_tls_with_a_known_payload() {
    let (model, urdf) = ur10();
    let m = motion();
    let (tau, phi, layout) = simulate(&model, &m);
    // The payload, in wrist_3's frame: 3 kg, centre (0.02, -0.01, 0.08), a 6 cm cube.
    let (pm, c) = (3.0, [0.02, -0.01, 0.08]);
    let ic = pm * 0.06 * 0.06 / 6.0;
    let cc: f64 = c.iter().map(|x| x * x).sum();
    let body = 5;
    let mut loaded = phi.clone();
    let add = |p: &mut Vec<f64>, param: figaroh_codegen::params::StdParam, v: f64| {
        let k = layout
            .columns
            .iter()
            .position(|col| *col == figaroh_codegen::params::Column::Std { body, param })
            .unwrap();
        p[k] += v;
    };
    use figaroh_codegen::params::StdParam as P;
    add(&mut loaded, P::M, pm);
    add(&mut loaded, P::Mx, pm * c[0]);
    add(&mut loaded, P::My, pm * c[1]);
    add(&mut loaded, P::Mz, pm * c[2]);
    add(&mut loaded, P::Ixx, ic + pm * (cc - c[0] * c[0]));
    add(&mut loaded, P::Iyy, ic + pm * (cc - c[1] * c[1]));
    add(&mut loaded, P::Izz, ic + pm * (cc - c[2] * c[2]));
    add(&mut loaded, P::Ixy, -pm * c[0] * c[1]);
    add(&mut loaded, P::Ixz, -pm * c[0] * c[2]);
    add(&mut loaded, P::Iyz, -pm * c[1] * c[2]);
    let mut rws = RegressorWorkspace::<f64>::new(&model);
    let mut t = [0.0; 6];
    let tau_l: Vec<[f64; 6]> = (0..N)
        .map(|i| {
            torques_into(
                &model, &layout, &mut rws, &loaded, &m[0][i], &m[1][i], &m[2][i], GRAVITY, &mut t,
            );
            t
        })
        .collect();
    let gains = [12.0, 11.0, 10.0, 5.0, 4.0, 3.0];
    let mut rng = Rng::new(77);
    let rms =
        |x: &[[f64; 6]], j: usize| (x.iter().map(|t| t[j] * t[j]).sum::<f64>() / N as f64).sqrt();
    let mut currents = |x: &[[f64; 6]]| -> Vec<[f64; 6]> {
        let s: Vec<f64> = (0..6).map(|j| NOISE_TLS * rms(x, j) / gains[j]).collect();
        x.iter()
            .map(|t| std::array::from_fn(|j| t[j] / gains[j] + s[j] * rng.normal()))
            .collect()
    };
    let (iu, il) = (currents(&tau), currents(&tau_l));
    let dir = std::env::temp_dir().join(format!("figaroh-tls-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    write_csv(&dir.join("q.csv"), "q", &m[0]);
    write_csv(&dir.join("i.csv"), "i", &iu);
    write_csv(&dir.join("i_loaded.csv"), "i", &il);
    let p = project(&dir, &urdf);
    let text = std::fs::read_to_string(&p)
        .unwrap()
        .replace("reduction_ratio : None", "reduction_ratio : [1, 1, 1, 1, 1, 1]")
        .replace("mass_load : None", "mass_load : 3.0")
        .replace("which_body_loaded : None", "which_body_loaded : 6")
        .replace(
            "efforts: {file: tau.csv, columns: [tau1, tau2, tau3, tau4, tau5, tau6]}",
            "efforts: {file: i.csv, columns: [i1, i2, i3, i4, i5, i6], kind: motor_current}",
        )
        .replace(
            "  solver: wls\n",
            "  solver: tls\n  payload_data:\n    positions: {file: q.csv, columns: [q1, q2, q3, q4, q5, q6]}\n    efforts: {file: i_loaded.csv, columns: [i1, i2, i3, i4, i5, i6], kind: motor_current}\n",
        );
    std::fs::write(&p, text).unwrap();
    let cfg = IdentificationConfig::load(&p).unwrap();
    let r = identify(&cfg, 2, &()).unwrap();
    let tls = r.tls.as_ref().expect("tls ran");
    assert_eq!(tls.status, figaroh_runtime::solve::TlsStatus::Solved);
    for j in 0..6 {
        let e = tls.gains[j] / gains[j] - 1.0;
        eprintln!(
            "gain {j}: {:.4} (truth {}, {:+.3}%)",
            tls.gains[j],
            gains[j],
            100.0 * e
        );
        // TLS treats every column of [W, Y, W_p, w_m] as noisy alike, while only the
        // currents are: with 0.5% current noise its gains are biased by up to 1.4%
        // here (columns equilibrated; 3% without). 2%.
        assert!(e.abs() < 0.02, "gain {j}: {}", tls.gains[j]);
    }
    // The payload's first moments, m c.
    for (k, want) in [(6, pm * c[0]), (7, pm * c[1]), (8, pm * c[2])] {
        let got = tls.payload[k];
        eprintln!("payload m c[{}]: {got:.5} (truth {want:.5})", k - 6);
        assert!(
            (got - want).abs() < 0.01 * pm * 0.08,
            "payload {k}: {got} vs {want}"
        );
    }
    // WLS on the gain-corrected torques: the base parameters within 3 sigma, plus the
    // part a gain error (under 2%) moves them by.
    let truth = r.model.base.base_values(&phi);
    let fit = r.fit();
    for i in 0..truth.len() {
        let err = (fit.phi[i] - truth[i]).abs();
        assert!(
            err <= 3.0 * fit.std[i] + 0.02 * truth[i].abs(),
            "{}: {} vs {} (std {})",
            r.model.expressions[i],
            fit.phi[i],
            truth[i],
            fit.std[i]
        );
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// The static model: 60 static postures of the UR10, gravity torques from its URDF
/// with 1% noise; the 10 static base parameters (as `figaroh inspect`) within 3 sigma.
#[test]
fn ur10_static_postures_identify_the_gravity_parameters() {
    let (model, urdf) = ur10();
    let layout = ParamLayout::figaroh(&model, Extras::default());
    let phi = layout.nominal(&model, |_, _| 0.0);
    let mut rng = Rng::new(31);
    let postures: Vec<[f64; 6]> = (0..60)
        .map(|_| std::array::from_fn(|_| rng.range(-3.0, 3.0)))
        .collect();
    let mut rws = RegressorWorkspace::<f64>::new(&model);
    let z = [0.0; 6];
    let mut t = [0.0; 6];
    let tau: Vec<[f64; 6]> = postures
        .iter()
        .map(|q| {
            torques_into(&model, &layout, &mut rws, &phi, q, &z, &z, GRAVITY, &mut t);
            t
        })
        .collect();
    let rms: Vec<f64> = (0..6)
        .map(|j| (tau.iter().map(|t| t[j] * t[j]).sum::<f64>() / 60.0).sqrt())
        .collect();
    // The last joint carries no gravity torque (its body's centre is on its axis):
    // 1% of its RMS would be no noise at all, and its variance zero; 1 mN·m floor.
    let noisy: Vec<[f64; 6]> = tau
        .iter()
        .map(|t| std::array::from_fn(|j| t[j] + (NOISE * rms[j] + 1e-3) * rng.normal()))
        .collect();
    let dir = std::env::temp_dir().join(format!("figaroh-static-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    write_csv(&dir.join("q.csv"), "q", &postures);
    write_csv(&dir.join("tau.csv"), "tau", &noisy);
    let p = project(&dir, &urdf);
    let text = std::fs::read_to_string(&p).unwrap().replace(
        "is_inertia_regressor : True",
        "is_inertia_regressor : False",
    );
    std::fs::write(&p, text).unwrap();
    let r = identify(&IdentificationConfig::load(&p).unwrap(), 1, &()).unwrap();
    // No filtering, differentiation or trimming of static postures.
    assert_eq!(r.n_samples, 60);
    assert_eq!(r.model.n_base(), 10);
    assert_eq!(
        r.model.layout, layout,
        "no friction columns in the static model"
    );
    let truth = r.model.base.base_values(&phi);
    let fit = r.fit();
    for i in 0..truth.len() {
        let z = (fit.phi[i] - truth[i]) / fit.std[i];
        eprintln!(
            "{:<40} {:>10.5} {:>10.5} z {z:+.2}",
            r.model.expressions[i], fit.phi[i], truth[i]
        );
        assert!(z.abs() < 3.0, "{}: {z}", r.model.expressions[i]);
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// The TX40's coupled wrist from the motor side: joint torques simulated from its URDF
/// plus the published friction, rotor inertias and coupled-motor values, turned into
/// motor efforts `K^-T tau` (1% noise) and motor positions `K (q - offsets)` with the
/// transmission of `models/staubli_tx40/identification.yaml`; the project's own
/// conversions bring them back and every base parameter, `Iam6`, `fvm6` and `fsm6`
/// included, is within 3 sigma of the truth.
#[test]
fn tx40_coupled_wrist_from_motor_signals() {
    use figaroh_codegen::params::{CoupledMotor, MotorParam};
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../models/staubli_tx40");
    let urdf = root.join("tx40_mdh_modified.urdf");
    let model = Model::from_urdf_file(&urdf, &LoadOptions::default()).unwrap();
    let layout = ParamLayout::figaroh(&model, Extras::ALL).with_coupled_motors(
        vec![CoupledMotor {
            number: 6,
            joints: vec![(4, 1.0), (5, 1.0)],
        }],
        &MotorParam::ALL,
    );
    let fv = [8.05, 5.53, 1.97, 1.11, 1.86, 0.65];
    let fs = [7.14, 8.26, 6.34, 2.48, 3.03, 0.282];
    let ia = [0.362, 0.362, 0.0988, 0.0313, 0.0468, 0.0105];
    let off = [0.392, 1.37, 0.326, -0.102, -0.0288, 0.127];
    let mut phi = layout.nominal(&model, |j, p| match p {
        JointParam::Ia => ia[j],
        JointParam::Fv => fv[j],
        JointParam::Fs => fs[j],
        JointParam::Off => off[j],
    });
    let n = phi.len();
    phi[n - 3..].copy_from_slice(&[0.00964, 0.616, 1.95]);
    // The motion (joint side) at 1 kHz.
    let (ts, ns) = (0.001, 20_000);
    let mut rng = Rng::new(99);
    let wf = 2.0 * std::f64::consts::PI * 0.1;
    let coef: Vec<[(f64, f64); 5]> = (0..6)
        .map(|_| std::array::from_fn(|_| (rng.range(-0.6, 0.6), rng.range(-0.6, 0.6))))
        .collect();
    let kin = |t: f64| -> [[f64; 6]; 3] {
        let mut s = [[0.0; 6]; 3];
        for j in 0..6 {
            for (k, &(a, b)) in coef[j].iter().enumerate() {
                let w = wf * (k + 1) as f64;
                let (sn, cs) = (w * t).sin_cos();
                s[0][j] += a / w * sn - b / w * cs;
                s[1][j] += a * cs + b * sn;
                s[2][j] += -a * w * sn + b * w * cs;
            }
        }
        s
    };
    let ratio = [32.0, 32.0, 45.0, -48.0, 45.0, 32.0];
    let offsets = [
        0.0,
        -std::f64::consts::FRAC_PI_2,
        std::f64::consts::FRAC_PI_2,
        0.0,
        0.0,
        0.0,
    ];
    // K: diag(ratio), K[5][4] = 32 (0-based).
    let k_of = |r: usize, c: usize| {
        if r == c {
            ratio[r]
        } else if (r, c) == (5, 4) {
            32.0
        } else {
            0.0
        }
    };
    let mut rws = RegressorWorkspace::<f64>::new(&model);
    let mut qm = Vec::with_capacity(ns);
    let mut tau_j = Vec::with_capacity(ns);
    let mut t6 = [0.0; 6];
    for i in 0..ns {
        let s = kin(i as f64 * ts);
        torques_into(
            &model, &layout, &mut rws, &phi, &s[0], &s[1], &s[2], GRAVITY, &mut t6,
        );
        tau_j.push(t6);
        let dq: [f64; 6] = std::array::from_fn(|c| s[0][c] - offsets[c]);
        qm.push(std::array::from_fn(|r| {
            (0..6).map(|c| k_of(r, c) * dq[c]).sum::<f64>()
        }));
    }
    // Motor efforts y with tau = K^T y: solve K^T y = tau (K^T is upper triangular
    // but for the one coupling entry: y6 first, then y5 = (tau5 - 32 y6) / 45).
    let y: Vec<[f64; 6]> = tau_j
        .iter()
        .map(|t| {
            let mut y = [0.0; 6];
            for r in 0..6 {
                y[r] = t[r] / ratio[r];
            }
            y[4] = (t[4] - 32.0 * y[5]) / ratio[4];
            y
        })
        .collect();
    let rms: Vec<f64> = (0..6)
        .map(|j| (y.iter().map(|t| t[j] * t[j]).sum::<f64>() / ns as f64).sqrt())
        .collect();
    let y_noisy: Vec<[f64; 6]> = y
        .iter()
        .map(|t| std::array::from_fn(|j| t[j] + NOISE * rms[j] * rng.normal()))
        .collect();
    let dir = std::env::temp_dir().join(format!("figaroh-coupled-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    write_csv(&dir.join("qm.csv"), "Joint_", &qm);
    write_csv(&dir.join("ym.csv"), "Joint_", &y_noisy);
    // The shipped project with this record, no decimation, no dead band (the
    // simulated Coulomb term has no encoder jitter to fear), no held-out part.
    let shipped = std::fs::read_to_string(root.join("identification.yaml")).unwrap();
    let text = shipped
        .replace(
            "urdf: tx40_mdh_modified.urdf",
            &format!("urdf: {}", urdf.display()),
        )
        .replace("file: pos_read_data.csv", "file: qm.csv")
        .replace("file: curr_data.csv", "file: ym.csv")
        .replace("ts : 0.0002", "ts : 0.001")
        .replace("decimation: [10, 10]", "decimation: []")
        .replace("dead_band: dq_lim_def", "dead_band: 0.0")
        .replace("  validation:\n    fraction: 0.2\n", "");
    let p = dir.join("project.yaml");
    std::fs::write(&p, text).unwrap();
    let r = identify(&IdentificationConfig::load(&p).unwrap(), 2, &()).unwrap();
    assert_eq!(
        r.model.layout, layout,
        "the project's transmission gives the simulated columns"
    );
    assert_eq!(r.model.n_base(), 61);
    let truth = r.model.base.base_values(&phi);
    let fit = r.fit();
    let (_, worst) = crate::identification_pinocchio::z_scores(&r, &truth);
    for name in ["Iam6", "fvm6", "fsm6", "fs1", "Ia5"] {
        let i = r.model.expressions.iter().position(|e| e == name).unwrap();
        eprintln!(
            "{name}: {:.5} (truth {:.5}, sigma {:.2}%)",
            fit.phi[i], truth[i], fit.rel_std[i]
        );
    }
    eprintln!("max |z| {:.2} ({})", worst.0, worst.1);
    assert!(worst.0 < 3.0, "{} is {:.2} sigma off", worst.1, worst.0);
    std::fs::remove_dir_all(&dir).ok();
}
