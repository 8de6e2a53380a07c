//! The TX40 record (`models/staubli_tx40/`, Gautier et al.'s data shipped with FIGAROH's
//! example) identified by the shipped project `models/staubli_tx40/identification.yaml`
//! against the published reference.
//!
//! References, pasted below as literals:
//! - `TX40_ep_5.csv` and `TX40_bp_5.csv`: the essential (25) and base (60) parameters
//!   of the FIGAROH run that reproduced the published values (github.com/thanhndv212/
//!   figaroh-plus, examples/staubli_TX40/results, commit 48aa1dbb, 2023-01-25); columns
//!   expression, OLS value, OLS sigma%, WLS value, WLS sigma%;
//! - `TX40_config.yaml`'s `robot_params` (the published friction, rotor-inertia and
//!   coupled-wrist values; also in `models/staubli_tx40/TX40_config.yaml`).

use figaroh_runtime::identification::{
    identify, identify_using, IdentificationConfig, IdentificationResult,
};
use std::path::PathBuf;
use std::sync::OnceLock;

/// `TX40_ep_5.csv`: expression, OLS value, OLS sigma%, WLS value, WLS sigma%.
const EP5: [(&str, f64, f64, f64, f64); 25] = [
    ("Izz1 + 1.0*Ia1 + 1.0*Iyy2 + 1.0*Iyy3 + 0.07*mz3 + 0.05185*m3 + 0.05185*m4 + 0.05185*m5 + 0.05185*m6", 1.274538, 0.38, 1.276673, 0.48),
    ("fv1", 8.027789, 0.5, 8.027866, 0.65),
    ("fs1", 7.231843, 1.6, 7.231751, 2.08),
    ("Ixx2 - 1.0*Iyy2 - 0.050625*m3 - 0.050625*m4 - 0.050625*m5 - 0.050625*m6", -0.491046, 1.46, -0.489071, 1.89),
    ("Ixz2 - 0.225*mz3 - 0.007875*m3 - 0.007875*m4 - 0.007875*m5 - 0.007875*m6", -0.162819, 2.78, -0.161304, 3.58),
    ("Izz2 + 1.0*Ia2 + 0.050625*m3 + 0.050625*m4 + 0.050625*m5 + 0.050625*m6", 1.070218, 0.44, 1.07001, 0.55),
    ("mx2 + 0.225*m3 + 0.225*m4 + 0.225*m5 + 0.225*m6", 2.173868, 0.4, 2.173702, 0.5),
    ("fv2", 5.520149, 0.83, 5.518406, 1.04),
    ("fs2", 8.250505, 1.34, 8.253987, 1.7),
    ("Ixx3 - 1.0*Iyy3 + 1.0*Iyy4 + 0.45*mz4 + 0.050625*m4 + 0.050625*m5 + 0.050625*m6", 0.105539, 7.43, 0.095721, 9.49),
    ("Izz3 + 1.0*Iyy4 + 0.45*mz4 + 0.050625*m4 + 0.050625*m5 + 0.050625*m6", 0.127875, 3.65, 0.127811, 3.94),
    ("my3 - 1.0*mz4 - 0.225*m4 - 0.225*m5 - 0.225*m6", -0.590299, 1.38, -0.593324, 1.5),
    ("Ia3", 0.079004, 4.71, 0.079044, 4.52),
    ("fv3", 1.996299, 1.68, 1.996059, 1.52),
    ("fs3", 6.287724, 1.78, 6.289599, 1.61),
    ("Ia4", 0.031652, 9.3, 0.031659, 3.99),
    ("fv4", 1.108709, 2.99, 1.108522, 1.29),
    ("fs4", 2.51445, 4.86, 2.515549, 2.1),
    ("my5 - 1.0*mz6", -0.034355, 10.1, -0.033948, 9.12),
    ("Ia5", 0.047088, 7.94, 0.04708, 7.02),
    ("fv5", 1.845313, 2.29, 1.856071, 2.01),
    ("fs5", 3.049281, 3.66, 3.018672, 3.25),
    ("fv6", 0.669334, 2.62, 0.670531, 1.5),
    ("fvm6", 0.590868, 2.61, 0.60856, 1.65),
    ("fsm6", 2.113854, 3.64, 2.108124, 2.3),
];

/// `TX40_bp_5.csv`'s expressions (60; it has no `Ia6`).
const BP5: [&str; 60] = [
    "Izz1 + 1.0*Ia1 + 1.0*Iyy2 + 1.0*Iyy3 + 0.07*mz3 + 0.05185*m3 + 0.05185*m4 + 0.05185*m5 + 0.05185*m6",
    "fv1",
    "fs1",
    "off1",
    "Ixx2 - 1.0*Iyy2 - 0.050625*m3 - 0.050625*m4 - 0.050625*m5 - 0.050625*m6",
    "Ixy2",
    "Ixz2 - 0.225*mz3 - 0.007875*m3 - 0.007875*m4 - 0.007875*m5 - 0.007875*m6",
    "Iyz2",
    "Izz2 + 1.0*Ia2 + 0.050625*m3 + 0.050625*m4 + 0.050625*m5 + 0.050625*m6",
    "mx2 + 0.225*m3 + 0.225*m4 + 0.225*m5 + 0.225*m6",
    "my2",
    "fv2",
    "fs2",
    "off2",
    "Ixx3 - 1.0*Iyy3 + 1.0*Iyy4 + 0.45*mz4 + 0.050625*m4 + 0.050625*m5 + 0.050625*m6",
    "Ixy3",
    "Ixz3",
    "Iyz3",
    "Izz3 + 1.0*Iyy4 + 0.45*mz4 + 0.050625*m4 + 0.050625*m5 + 0.050625*m6",
    "mx3",
    "my3 - 1.0*mz4 - 0.225*m4 - 0.225*m5 - 0.225*m6",
    "Ia3",
    "fv3",
    "fs3",
    "off3",
    "Ixx4 - 1.0*Iyy4 + 1.0*Iyy5",
    "Ixy4",
    "Ixz4",
    "Iyz4",
    "Izz4 + 1.0*Iyy5",
    "mx4",
    "my4 + 1.0*mz5",
    "Ia4",
    "fv4",
    "fs4",
    "off4",
    "Ixx5 - 1.0*Iyy5 + 1.0*Iyy6",
    "Ixy5",
    "Ixz5",
    "Iyz5",
    "Izz5 + 1.0*Iyy6",
    "mx5",
    "my5 - 1.0*mz6",
    "Ia5",
    "fv5",
    "fs5",
    "off5",
    "Ixx6 - 1.0*Iyy6",
    "Ixy6",
    "Ixz6",
    "Iyz6",
    "Izz6",
    "mx6",
    "my6",
    "fv6",
    "fs6",
    "off6",
    "Iam6",
    "fvm6",
    "fsm6",
];

/// `TX40_config.yaml`, robot_params: fv, fs, Ia per joint; Iam6, fvm6, fsm6.
const CFG_FV: [f64; 6] = [8.05, 5.53, 1.97, 1.11, 1.86, 0.65];
const CFG_FS: [f64; 6] = [7.14, 8.26, 6.34, 2.48, 3.03, 0.282];
const CFG_IA: [f64; 6] = [0.362, 0.362, 0.0988, 0.0313, 0.0468, 0.0105];
const CFG_M6: [(&str, f64); 3] = [("Iam6", 0.00964), ("fvm6", 0.616), ("fsm6", 1.95)];

/// FIGAROH 1.0.2 on the same record (coupling restored, WLS): torque RMSE 2.84 N·m
/// (reference run's `rmse_stacked_reported_by_figaroh`).
const FIGAROH_RMSE: f64 = 2.84;

fn project() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../models/staubli_tx40/identification.yaml")
}

fn result() -> &'static IdentificationResult {
    static R: OnceLock<IdentificationResult> = OnceLock::new();
    R.get_or_init(|| {
        let cfg = IdentificationConfig::load(&project()).unwrap();
        identify(&cfg, 2, &()).unwrap()
    })
}

/// The reference value of a friction / rotor-inertia / coupling parameter: the
/// essential table when it has it, else the configuration's published value.
fn reference(name: &str) -> Option<(f64, &'static str)> {
    let kind = ["fv", "fs", "Ia"].iter().any(|k| {
        name.strip_prefix(k)
            .is_some_and(|d| d == "m6" || d.parse::<usize>().is_ok())
    });
    if !kind {
        return None;
    }
    if let Some(r) = EP5.iter().find(|r| r.0 == name) {
        return Some((r.3, "TX40_ep_5.csv (WLS)"));
    }
    let j = |s: &str| {
        name.strip_prefix(s)
            .and_then(|d| d.parse::<usize>().ok())
            .filter(|&k| (1..=6).contains(&k))
    };
    if let Some((_, v)) = CFG_M6.iter().find(|(n, _)| *n == name) {
        return Some((*v, "TX40_config.yaml"));
    }
    if let Some(k) = j("fv") {
        return Some((CFG_FV[k - 1], "TX40_config.yaml"));
    }
    if let Some(k) = j("fs") {
        return Some((CFG_FS[k - 1], "TX40_config.yaml"));
    }
    if let Some(k) = j("Ia") {
        return Some((CFG_IA[k - 1], "TX40_config.yaml"));
    }
    None
}

#[test]
fn tx40_base_parameters_are_figaroh_s() {
    let r = result();
    // The shipped project's URDF is the one of figaroh-generated's TX40 module: the
    // regressor comes from the generated code (tests/examples/identify_generated.rs
    // compares it with the f64 path).
    assert_eq!(r.model.compiled_name(), Some("staubli_tx40"));
    assert_eq!(r.model.n_base(), 61);
    for e in BP5 {
        assert!(
            r.model.expressions.iter().any(|x| x == e),
            "base parameter `{e}` missing"
        );
    }
    let extra: Vec<&String> = r
        .model
        .expressions
        .iter()
        .filter(|x| !BP5.contains(&x.as_str()))
        .collect();
    assert_eq!(extra, ["Ia6"]);
    for (e, ..) in EP5 {
        assert!(
            r.model.expressions.iter().any(|x| x == e),
            "essential parameter `{e}` is not a base parameter"
        );
    }
}

/// The shipped TX40 module is taken with its four-state non-zeros
/// (`compiled_model!(.., x4)`); the same module's one-state non-zeros (what a module
/// generated without `--x4` gives) must identify bitwise the same: the same entries,
/// in lanes. (Both against the dense function: `generated_models.rs` and `x4.rs`
/// check the non-zeros bitwise against it; against the `f64` path:
/// `tests/examples/identify_generated.rs`.)
#[test]
fn tx40_four_states_a_call_identify_as_one() {
    let r = result();
    let shipped = figaroh_runtime::compiled::shipped();
    assert!(shipped
        .iter()
        .any(|c| c.name == "staubli_tx40" && c.regressor_nonzeros_x4.is_some()));
    let one = [figaroh_runtime::compiled_model!(
        figaroh_generated::staubli_tx40
    )];
    assert!(one[0].regressor_nonzeros_x4.is_none());
    let cfg = IdentificationConfig::load(&project()).unwrap();
    let r1 = identify_using(&cfg, 2, &(), &one).unwrap();
    assert_eq!(r1.model.compiled_name(), Some("staubli_tx40"));
    let (a, b) = (r.fit(), r1.fit());
    assert_eq!(a.phi.len(), b.phi.len());
    for k in 0..a.phi.len() {
        assert_eq!(a.phi[k].to_bits(), b.phi[k].to_bits(), "base parameter {k}");
        assert_eq!(a.std[k].to_bits(), b.std[k].to_bits(), "sigma {k}");
    }
    assert_eq!(a.rmse.to_bits(), b.rmse.to_bits());
}

#[test]
fn tx40_friction_rotor_inertia_and_coupling_match_the_published_values() {
    let r = result();
    let base = r.fit();
    let ess = r.essential.as_ref().expect("ratio_essential is set");
    let ef = r.essential_fit().expect("essential fit");
    let n_ess = ess.kept.len();
    // "about 25": 25 in TX40_ep_5.csv; 25 to 29 with the stopping rules of the
    // reference README.
    assert!((23..=29).contains(&n_ess), "{n_ess} essential parameters");
    eprintln!(
        "{:<6} {:>10} {:>8} {:>10} {:>10} {:>8}  source",
        "name", "ours", "sigma%", "ep_5 WLS", "config", "dev"
    );
    let mut checked = 0;
    for i in 0..r.model.n_base() {
        let name = r.model.expressions[i].as_str();
        let Some((want, src)) = reference(name) else {
            continue;
        };
        // The essential estimate when the parameter is essential, else the base one.
        let (v, s, which) = match ess.kept.iter().position(|&k| k == i) {
            Some(p) => (ef.phi[p], ef.std[p], "essential"),
            None => (base.phi[i], base.std[i], "base"),
        };
        let dev = (v - want) / want;
        let cfg = match name {
            n if n.starts_with("fv") && n.len() == 3 => {
                CFG_FV[n[2..].parse::<usize>().unwrap() - 1]
            }
            n if n.starts_with("fs") && n.len() == 3 => {
                CFG_FS[n[2..].parse::<usize>().unwrap() - 1]
            }
            n if n.starts_with("Ia") && n.len() == 3 => {
                CFG_IA[n[2..].parse::<usize>().unwrap() - 1]
            }
            n => CFG_M6
                .iter()
                .find(|(m, _)| *m == n)
                .map_or(f64::NAN, |x| x.1),
        };
        let ep = EP5.iter().find(|e| e.0 == name).map_or(f64::NAN, |e| e.3);
        eprintln!(
            "{name:<6} {v:>10.5} {:>8.2} {ep:>10.5} {cfg:>10.5} {:>+7.1}%  {src} ({which})",
            100.0 * s / v.abs(),
            100.0 * dev
        );
        assert!(
            dev.abs() <= 0.10 || (v - want).abs() <= 3.0 * s,
            "{name}: {v} (sigma {s}) vs {want} of {src}: {:+.1}%",
            100.0 * dev
        );
        checked += 1;
    }
    // fv1..6, fs1..6, Ia3..6, Iam6, fvm6, fsm6 (Ia1, Ia2 are grouped with Izz1, Izz2).
    assert_eq!(checked, 6 + 6 + 4 + 3);
}

#[test]
fn tx40_torque_rmse_is_below_figaroh_s() {
    let r = result();
    let f = r.fit();
    eprintln!(
        "rmse on the fit rows {:.3}, on every decimated row {:.3}, cross-validation {:.3}",
        f.rmse,
        r.all_rows_stats.as_ref().unwrap().rmse,
        r.validation.as_ref().unwrap().rmse
    );
    assert!(f.rmse < FIGAROH_RMSE);
    // Also with the rows of the dead band, and on the held-out part.
    assert!(r.all_rows_stats.as_ref().unwrap().rmse < FIGAROH_RMSE);
    assert!(r.validation.as_ref().unwrap().rmse < FIGAROH_RMSE);
    assert!(f.correlation > 0.99);
    // 45 000 samples, the default trim at each end: the order-4 100 Hz low-pass at
    // 5 kHz settles to 1e-9 in 422 samples (scipy); decimated by 10 twice.
    assert!(!r.config.processing.trim_given);
    assert_eq!(r.config.processing.trim, 422);
    assert_eq!(r.n_samples, 45_000 - 2 * 422);
    assert_eq!(r.n_decimated, r.n_samples.div_ceil(10).div_ceil(10));
}

#[test]
fn without_the_dead_band_coulomb_friction_comes_out_low_as_in_figaroh_1_0_2() {
    // FIGAROH 1.0.2 keeps the rows where a joint stands still (it reads dq_lim_def only
    // as a velocity limit): there sign(dq) of the filtered encoder jitter flips while
    // the torque has no Coulomb term, and fs comes out a third low (its run, decimated
    // by 10: fs1 4.81 to 4.89 against 7.23 in the table). The same record decimated by
    // 10 as 1.0.2, with and without our dead band:
    let run = |band: bool| {
        let mut cfg = IdentificationConfig::load(&project()).unwrap();
        cfg.processing.decimation = vec![10];
        if !band {
            cfg.processing.dead_band = None;
        }
        cfg.processing.essential = false;
        identify(&cfg, 2, &()).unwrap()
    };
    let (without, with) = (run(false), run(true));
    let fs = |r: &IdentificationResult, k: usize| {
        let i = r
            .model
            .expressions
            .iter()
            .position(|e| *e == format!("fs{k}"))
            .unwrap();
        r.fit().phi[i]
    };
    for k in 1..=5 {
        let (a, b) = (fs(&without, k), fs(&with, k));
        eprintln!("fs{k}: {a:.3} without the dead band, {b:.3} with it");
        assert!(a < 0.85 * b, "fs{k}: {a} vs {b}");
    }
}
