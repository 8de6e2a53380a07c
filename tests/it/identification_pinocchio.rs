//! Known truth from an independent simulator: records of `tools/simulate_identification.py`
//! (Pinocchio's RNEA plus friction, rotor inertia, offsets and the TX40's coupled motor;
//! `tests/fixtures/identification_truth/`, generating parameters in each record's JSON)
//! identified by `figaroh identify`'s pipeline with the default (derived) trim.
//!
//! The truth of each base parameter is `phi1 + beta phi2` of the simulated standard
//! parameters (Pinocchio's, from the record's JSON) through the project's own
//! base-parameter map. Noise-free, the fit must be exact up to the numerical
//! differentiation; with 1% noise added here (seeded, to the committed torques or motor
//! efforts), the errors over the seeds must look like draws of a standard normal.

use figaroh_codegen::params::{Column, JointParam, MotorParam};
use figaroh_codegen::sampling::Rng;
use figaroh_runtime::identification::{identify, IdentificationConfig, IdentificationResult};
use serde_json::Value;
use std::path::{Path, PathBuf};

const NOISE: f64 = 0.01; // 1% of each effort column's RMS
const SEEDS: [u64; 5] = [1, 2, 3, 4, 5];

fn dir() -> PathBuf {
    figaroh_tests::fixture_dir().join("identification_truth")
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("figaroh-pin-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// One simulated record: its JSON and its effort columns.
struct Record {
    name: &'static str,
    json: Value,
    header: String,
    efforts: Vec<Vec<f64>>,
}

impl Record {
    fn load(name: &'static str) -> Record {
        let json: Value = serde_json::from_str(
            &std::fs::read_to_string(dir().join(format!("{name}.json"))).unwrap(),
        )
        .unwrap();
        let text = std::fs::read_to_string(dir().join(format!("{name}_tau.csv"))).unwrap();
        let mut lines = text.lines();
        let header = lines.next().unwrap().to_string();
        let efforts = lines
            .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
            .collect();
        Record {
            name,
            json,
            header,
            efforts,
        }
    }

    fn values(&self, key: &str) -> Vec<f64> {
        self.json[key]
            .as_array()
            .unwrap_or_else(|| panic!("{}: no {key}", self.name))
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect()
    }

    fn joints(&self) -> Vec<String> {
        self.json["joints"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_str().unwrap().to_string())
            .collect()
    }

    /// The efforts with `NOISE` times each column's RMS of seeded Gaussian noise, as
    /// a CSV in `dir`.
    fn noisy_efforts(&self, seed: u64, dir: &Path) -> PathBuf {
        let nc = self.efforts[0].len();
        let n = self.efforts.len() as f64;
        let rms: Vec<f64> = (0..nc)
            .map(|j| (self.efforts.iter().map(|r| r[j] * r[j]).sum::<f64>() / n).sqrt())
            .collect();
        let mut rng = Rng::new(seed);
        let mut s = self.header.clone();
        s.push('\n');
        for r in &self.efforts {
            let row: Vec<String> = (0..nc)
                .map(|j| format!("{:e}", r[j] + NOISE * rms[j] * rng.normal()))
                .collect();
            s.push_str(&row.join(","));
            s.push('\n');
        }
        let p = dir.join(format!("{}_tau_{seed}.csv", self.name));
        std::fs::write(&p, s).unwrap();
        p
    }

    /// The project of this record (efforts from `efforts`): the TX40 project's FIGAROH
    /// settings at the record's rate, 20 Hz cut-off, no decimation, the dead band of
    /// `dq_lim_def`, WLS, no held-out part (`held_out`: the last 20%, on which the
    /// physical prior's weight is chosen); the coupled wrist is the shipped project's
    /// transmission unchanged.
    fn project(&self, efforts: &Path, dir: &Path, held_out: bool) -> PathBuf {
        let q = dir_file(&format!("{}_q.csv", self.name));
        let ts = self.json["ts"].as_f64().unwrap();
        let text = if self.name == "tx40_coupled" {
            let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../models/staubli_tx40");
            std::fs::read_to_string(root.join("identification.yaml"))
                .unwrap()
                .replace(
                    "urdf: tx40_mdh_modified.urdf",
                    &format!("urdf: {}", root.join("tx40_mdh_modified.urdf").display()),
                )
                .replace("file: pos_read_data.csv", &format!("file: {}", q.display()))
                .replace(
                    "file: curr_data.csv",
                    &format!("file: {}", efforts.display()),
                )
                .replace(
                    "cut_off_frequency_butterworth: 100.0",
                    "cut_off_frequency_butterworth: 20.0",
                )
                .replace("ts : 0.0002", &format!("ts : {ts}"))
                .replace("ratio_essential : 30.0", "ratio_essential : None")
                .replace("decimation: [10, 10]", "decimation: []")
                .replace("  validation:\n    fraction: 0.2\n", "")
        } else {
            let joints = self.joints();
            let cols = joints.join(", ");
            let urdf = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
                .join("..")
                .join(self.json["urdf"].as_str().unwrap());
            // Dead band: 5% of each joint's peak speed in the record (the TX40's
            // dq_lim_def are 0.05-0.12 rad/s, about that).
            let band: Vec<String> = self.json["motion"]
                .as_array()
                .unwrap()
                .iter()
                .map(|m| {
                    let a = m["amplitudes"].as_array().unwrap();
                    let f = m["frequencies_hz"].as_array().unwrap();
                    let peak: f64 = a
                        .iter()
                        .zip(f)
                        .map(|(a, f)| {
                            a.as_f64().unwrap() * 2.0 * std::f64::consts::PI * f.as_f64().unwrap()
                        })
                        .sum();
                    format!("{:.4}", 0.05 * peak)
                })
                .collect();
            format!(
                "robot:\n  urdf: {}\nidentification:\n  robot_params:\n    - q_lim_def: 1.57\n      fv : None\n      fs : None\n      Ia : None\n      offset : None\n      reduction_ratio : None\n      ratio_essential : None\n      dq_lim_def : [{}]\n  problem_params:\n    - is_external_wrench : False\n      is_joint_torques : True\n      has_friction : True\n      has_joint_offset : True\n      has_actuator_inertia : True\n      is_static_regressor : True\n      is_inertia_regressor : True\n      has_coupled_wrist : False\n      active_joints : [{cols}]\n  processing_params:\n    - cut_off_frequency_butterworth: 20.0\n      ts : {ts}\n  tls_params:\n    - mass_load : None\n      which_body_loaded : None\n  data:\n    positions: {{file: {}, columns: [{cols}]}}\n    efforts: {{file: {}, columns: [{cols}]}}\n  processing:\n    dead_band: dq_lim_def\n  solver: wls\n",
                urdf.display(),
                band.join(", "),
                q.display(),
                efforts.display(),
            )
        };
        let mut text = text;
        if held_out {
            text.push_str("  validation:\n    fraction: 0.2\n");
        }
        let p = dir.join(format!("{}.yaml", self.name));
        std::fs::write(&p, text).unwrap();
        p
    }

    /// The simulated parameters in the layout of `r`: Pinocchio's bodies, the joints'
    /// `Ia`, `fv`, `fs`, `off`, and the coupled motor, whose diagonal terms the
    /// layout's `Ia_r`, `fv_r` carry (`c_r^2 Iam`, `c_r^2 fvm`).
    fn truth(&self, r: &IdentificationResult) -> Vec<f64> {
        let m = &r.model;
        let bodies = self.json["bodies"].as_array().unwrap();
        let joints = self.joints();
        let joint_value = |joint: usize, key: &str| -> f64 {
            let name = &m.model.joints[joint].name;
            match joints.iter().position(|n| n == name) {
                Some(k) => self.values(key)[k],
                None => 0.0,
            }
        };
        let motor = |param: MotorParam| -> f64 {
            let key = format!("{}6", param.name());
            self.json[&key].as_f64().unwrap_or(0.0)
        };
        m.layout
            .columns
            .iter()
            .map(|c| match *c {
                Column::Std { body, param } => {
                    let name = &m.model.joints[body].name;
                    let b = bodies
                        .iter()
                        .find(|b| b["joint"].as_str() == Some(name))
                        .unwrap_or_else(|| panic!("{}: no body of {name}", self.name));
                    b["params"][param.pinocchio_index()].as_f64().unwrap()
                }
                Column::Joint { joint, param } => {
                    let own = match param {
                        JointParam::Ia => joint_value(joint, "Ia"),
                        JointParam::Fv => joint_value(joint, "fv"),
                        JointParam::Fs => joint_value(joint, "fs"),
                        JointParam::Off => joint_value(joint, "offset"),
                    };
                    let diag = |p: MotorParam| -> f64 {
                        m.layout
                            .motors
                            .iter()
                            .flat_map(|mo| mo.joints.iter())
                            .filter(|(k, _)| *k == joint)
                            .map(|(_, c)| c * c * motor(p))
                            .sum()
                    };
                    own + match param {
                        JointParam::Ia => diag(MotorParam::Ia),
                        JointParam::Fv => diag(MotorParam::Fv),
                        _ => 0.0,
                    }
                }
                Column::Motor { param, .. } => motor(param),
            })
            .collect()
    }
}

/// The index and absolute value of the largest `|x|`.
fn largest(x: impl IntoIterator<Item = f64>) -> (usize, f64) {
    x.into_iter()
        .map(f64::abs)
        .enumerate()
        .fold((0, 0.0), |m, (k, a)| if a > m.1 { (k, a) } else { m })
}

/// `z = (phi_hat - truth) / sigma` of every base parameter of `r`'s fit, and the
/// largest `|z|` with its parameter.
pub(crate) fn z_scores(r: &IdentificationResult, truth: &[f64]) -> (Vec<f64>, (f64, String)) {
    let fit = r.fit();
    let z: Vec<f64> = (0..truth.len())
        .map(|i| (fit.phi[i] - truth[i]) / fit.std[i])
        .collect();
    let (k, m) = largest(z.iter().copied());
    (z, (m, r.model.expressions[k].clone()))
}

fn dir_file(name: &str) -> PathBuf {
    dir().join(name)
}

fn run(project: &Path) -> IdentificationResult {
    identify(&IdentificationConfig::load(project).unwrap(), 2, &()).unwrap()
}

/// Noise-free: torque RMSE against the truth; returns each base parameter's error.
fn noise_free(rec: &Record, n_base: Option<usize>) -> Vec<f64> {
    let d = tmp(&format!("{}-exact", rec.name));
    let p = rec.project(&dir_file(&format!("{}_tau.csv", rec.name)), &d, false);
    let r = run(&p);
    assert!(
        !r.config.processing.trim_given,
        "the default trim is derived"
    );
    // The derived trim for the order-4 20 Hz low-pass at 500 Hz (scipy's sosfilt of an
    // impulse: the forward-backward response stays below 1e-9 of its peak from 211).
    assert_eq!(r.config.processing.trim, 211, "{}", rec.name);
    if let Some(n) = n_base {
        assert_eq!(r.model.n_base(), n, "{}", rec.name);
    }
    let truth = r.model.base.base_values(&rec.truth(&r));
    // The standard parameters of the project's URDF reader are Pinocchio's.
    let phi = rec.truth(&r);
    let nominal = &r.model.nominal;
    for (k, c) in r.model.layout.columns.iter().enumerate() {
        if let Column::Std { .. } = c {
            assert!(
                (phi[k] - nominal[k]).abs() <= 1e-12 * (1.0 + nominal[k].abs()),
                "{}: {} {} vs {}",
                rec.name,
                r.model.names[k],
                phi[k],
                nominal[k]
            );
        }
    }
    let fit = r.fit();
    let tau = &r.equations.tau;
    let scale = (tau.iter().map(|x| x * x).sum::<f64>() / tau.len() as f64).sqrt();
    let mut worst = (0.0f64, String::new(), 0.0, 0.0);
    let mut outside = 0;
    for i in 0..truth.len() {
        let err = (fit.phi[i] - truth[i]).abs();
        let rel = if err <= 1e-9 {
            0.0
        } else {
            err / truth[i].abs()
        };
        if rel > 1e-6 {
            outside += 1;
        }
        if rel > worst.0 {
            worst = (rel, r.model.expressions[i].clone(), fit.phi[i], truth[i]);
        }
    }
    eprintln!(
        "{}: {outside} of {} base parameters off by more than 1e-6 relative and 1e-9 absolute",
        rec.name,
        truth.len()
    );
    eprintln!(
        "{} noise-free: trim {}, rmse {:.3e} (relative {:.3e}), worst base parameter {} {:.6e} vs {:.6e} (relative {:.2e})",
        rec.name,
        r.config.processing.trim,
        fit.rmse,
        fit.rmse / scale,
        worst.1,
        worst.2,
        worst.3,
        worst.0
    );
    assert!(
        fit.rmse <= 1e-6 * scale,
        "{}: rmse {} of {scale}",
        rec.name,
        fit.rmse
    );
    // Issue 19's criterion: every base parameter within 1e-6 relative or 1e-9
    // absolute (with the five-point derivatives and the 1e-9 trim; numpy's gradient
    // or the 1e-6 trim leave up to 7 of them at 1e-5 relative, 2e-9 absolute).
    assert_eq!(
        outside, 0,
        "{}: worst {} {} vs {}",
        rec.name, worst.1, worst.2, worst.3
    );
    std::fs::remove_dir_all(&d).ok();
    (0..truth.len()).map(|i| fit.phi[i] - truth[i]).collect()
}

/// Noisy records over `SEEDS`: the normalised errors `z = (value - truth) / sigma` as
/// standard normal values (at most 4 of ~300 beyond 3 sigma, none beyond 4, their RMS
/// between 0.8 and 1.2), and the noise-free errors `bias` a negligible part of each
/// sigma. (Every one of ~300 normal values within 3 sigma has a chance of 45%: the
/// test asks what the noise allows, and that the bias is not part of it.)
fn noisy(rec: &Record, bias: &[f64]) {
    let d = tmp(&format!("{}-noisy", rec.name));
    let mut zs = Vec::new();
    for seed in SEEDS {
        let e = rec.noisy_efforts(seed, &d);
        let r = run(&rec.project(&e, &d, false));
        let truth = r.model.base.base_values(&rec.truth(&r));
        let fit = r.fit();
        if seed == SEEDS[0] {
            let (k, b) = largest(bias.iter().zip(&fit.std).map(|(b, s)| b / s));
            eprintln!(
                "{}: largest noise-free error {:.2e} sigma ({})",
                rec.name, b, r.model.expressions[k]
            );
            // The processing's bias is 1e-8 sigma here (1e-5 with numpy's gradient
            // and the 1e-6 trim): nothing of the z below is bias.
            assert!(
                b < 1e-6,
                "{}: {} is off by {b} sigma without noise",
                rec.name,
                r.model.expressions[k]
            );
        }
        let (z, worst) = z_scores(&r, &truth);
        zs.extend(z);
        eprintln!(
            "{} seed {seed}: max |z| {:.2} ({})",
            rec.name, worst.0, worst.1
        );
        // Over ~300 standard normal values a |z| above 4 has a chance of 2%.
        assert!(
            worst.0 < 4.0,
            "{} seed {seed}: {} is {:.2} sigma off",
            rec.name,
            worst.1,
            worst.0
        );
    }
    // Beyond 3 sigma: 0.27% of standard normal values, about 0.8 of 300 expected; 5 or
    // more has a chance of 0.2% (Poisson).
    let beyond = zs.iter().filter(|z| z.abs() > 3.0).count();
    eprintln!("{}: {beyond} of {} beyond 3 sigma", rec.name, zs.len());
    assert!(beyond <= 4, "{}: {beyond} values beyond 3 sigma", rec.name);
    // With 5 x ~60 values the RMS of z has a relative spread of about
    // 1/sqrt(2 * 300) = 4%: 0.8..1.2 is 5 of those.
    let rms = (zs.iter().map(|z| z * z).sum::<f64>() / zs.len() as f64).sqrt();
    eprintln!("{}: rms of z over {} values {rms:.3}", rec.name, zs.len());
    assert!((0.8..1.2).contains(&rms), "{}: rms of z {rms}", rec.name);
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn pinocchio_tx40_with_friction_rotor_inertia_and_offsets() {
    let rec = Record::load("tx40");
    // 58: the rank of Pinocchio's regressor with the extras' columns on this record
    // (numpy's pivoted QR).
    let bias = noise_free(&rec, Some(58));
    noisy(&rec, &bias);
}

#[test]
fn pinocchio_tx40_coupled_wrist_from_motor_signals() {
    let rec = Record::load("tx40_coupled");
    // FIGAROH's 60 of TX40_bp_5.csv plus Ia6 (README).
    let bias = noise_free(&rec, Some(61));
    noisy(&rec, &bias);
}

#[test]
fn pinocchio_tiago_arm() {
    let rec = Record::load("tiago");
    let bias = noise_free(&rec, None);
    noisy(&rec, &bias);
}

/// Issue 11's known truth: bodies perturbed 30% from the URDF (still plausible),
/// identified from the noisy record with the URDF's nominal bodies as the prior. Every
/// identified body is plausible (what MuJoCo accepts, with a margin), the physical
/// solve is `Solved`, and the bodies are closer to the truth than the nominal ones in
/// the entropic distance summed over the bodies (each body's distance, mass and
/// centre-of-mass errors are printed for the note), in both orders of the divergence.
fn perturbed(name: &'static str) {
    use figaroh_codegen::model::Inertia;
    use figaroh_runtime::physical::{entropic_divergence, pseudo_inertia, PhysicalStatus};
    let rec = Record::load(name);
    let d = tmp(&format!("{name}-perturbed"));
    let e = rec.noisy_efforts(SEEDS[0], &d);
    let r = run(&rec.project(&e, &d, true));
    let ps = &r.physical;
    assert_eq!(
        ps.status,
        PhysicalStatus::Solved,
        "{name}: {:?}",
        ps.solver_status
    );
    // The base parameters are the truth's within their sigma (the record is what the
    // model says): the bodies' errors below are the prior's choice in the directions
    // the data do not see.
    let truth_b = r.model.base.base_values(&rec.truth(&r));
    let (z, worst) = z_scores(&r, &truth_b);
    let rms = (z.iter().map(|z| z * z).sum::<f64>() / z.len() as f64).sqrt();
    eprintln!(
        "{name}: base parameters' z: rms {rms:.3}, max {:.2} ({})",
        worst.0, worst.1
    );
    assert!(
        worst.0 < 4.5 && (0.6..1.5).contains(&rms),
        "{name}: {rms} {worst:?}"
    );
    let bodies = rec.json["bodies"].as_array().unwrap();
    let params = |v: &Value| -> [f64; 10] { std::array::from_fn(|k| v[k].as_f64().unwrap()) };
    let (mut d_id, mut d_nom, mut r_id, mut r_nom) = (0.0, 0.0, 0.0, 0.0);
    let w = r.physical_weight.as_ref().expect("entropic_weight: auto");
    eprintln!("{name}: prior weight {}: {}", w.chosen, w.rule);
    eprintln!("{name}: body, entropic distances D(body || truth) and D(truth || body) (identified / nominal), mass error (kg), centre-of-mass error (mm)");
    for b in &ps.bodies {
        assert!(
            b.implausible().is_none(),
            "{name}: {}: {}",
            b.joint,
            b.implausible().unwrap()
        );
        let t = bodies
            .iter()
            .find(|x| x["joint"].as_str() == Some(b.joint.as_str()))
            .unwrap_or_else(|| panic!("{name}: no truth for {}", b.joint));
        let truth = params(&t["params"]);
        let jt = pseudo_inertia(&truth);
        let di = entropic_divergence(&pseudo_inertia(&b.params), &jt);
        let dn = entropic_divergence(&pseudo_inertia(&b.nominal), &jt);
        // The other order, D(truth || .): the one of the Pythagorean inequality of
        // the prior's Bregman projection (closer for exact base parameters).
        let ri = entropic_divergence(&jt, &pseudo_inertia(&b.params));
        let rn = entropic_divergence(&jt, &pseudo_inertia(&b.nominal));
        let (it, ii, i0) = (
            Inertia::from_params(&truth),
            Inertia::from_params(&b.params),
            Inertia::from_params(&b.nominal),
        );
        let dist = |a: [f64; 3], c: [f64; 3]| {
            1e3 * ((a[0] - c[0]).powi(2) + (a[1] - c[1]).powi(2) + (a[2] - c[2]).powi(2)).sqrt()
        };
        eprintln!(
            "  {:<20} D {:>9.4} / {:>9.4}   D' {:>9.4} / {:>9.4}   mass {:>+8.3} / {:>+8.3}   com {:>7.1} / {:>7.1}",
            b.joint,
            di,
            dn,
            ri,
            rn,
            ii.mass - it.mass,
            i0.mass - it.mass,
            dist(ii.com, it.com),
            dist(i0.com, it.com)
        );
        d_id += di;
        d_nom += dn;
        r_id += ri;
        r_nom += rn;
    }
    eprintln!(
        "{name}: summed entropic distance identified {d_id:.4}, nominal {d_nom:.4}; \
         D(truth || .) identified {r_id:.4}, nominal {r_nom:.4}"
    );
    assert!(d_id < d_nom, "{name}: {d_id} >= {d_nom}");
    assert!(r_id < r_nom, "{name}: {r_id} >= {r_nom}");
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn pinocchio_ur10_perturbed_bodies() {
    // Before the ellipsoids held the URDF's own bodies and the weight was chosen on
    // the held-out part, the UR10's were farther from the truth than the URDF's (17.9
    // against 2.6): four of its URDF bodies lay outside their kinematic ellipsoids.
    perturbed("ur10_perturbed");
}

#[test]
fn pinocchio_tiago_perturbed_bodies() {
    perturbed("tiago_perturbed");
}
