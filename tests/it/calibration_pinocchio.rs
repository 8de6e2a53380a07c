//! Known truth for `figaroh calibrate` from an independent simulator: UR10 records of
//! `tools/simulate_calibration.py` (Pinocchio's forward kinematics, a camera frame, a
//! marker and joint offsets; `tests/fixtures/calibration_truth/`, truth, noise and
//! seeds in `ur10_joint_offset.json`), calibrated at `calib_level: joint_offset`.

use figaroh_runtime::calibration::Overrides;
use figaroh_runtime::commands::calibrate::calibrate_command;
use serde_json::Value;
use std::path::PathBuf;

fn fixture(name: &str) -> PathBuf {
    figaroh_tests::fixture_dir()
        .join("calibration_truth")
        .join(name)
}

/// Calibrates record `k` (0: noise-free) and returns its summary.
fn calibrate(k: usize, meta: &Value) -> Value {
    let dir = std::env::temp_dir().join(format!("figaroh-calib-pin-{}-{k}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let urdf = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .join(meta["urdf"].as_str().unwrap());
    let yaml = format!(
        "robot:\n  urdf: {}\ncalibration:\n  calib_level: joint_offset\n  non_geom: False\n  base_frame: universe\n  tool_frame: {}\n  markers:\n    - ref_joint: wrist_3_joint\n      measure: [True, True, True, True, True, True]\n  free_flyer: False\n  coeff_regularize: 0.0\n  outlier_eps: 0.05\n  data_file: {}\n  position_std: {}\n  orientation_std: {}\n",
        urdf.display(),
        meta["tool_frame"].as_str().unwrap(),
        fixture(&format!("ur10_joint_offset_{k}.csv")).display(),
        meta["position_std"],
        meta["orientation_std"],
    );
    let p = dir.join("project.yaml");
    std::fs::write(&p, yaml).unwrap();
    let o = Overrides {
        holdout_every: Some(0),
        solver: None,
        mimic_independent: false,
    };
    let s = calibrate_command(&p, None, &dir.join("out"), true, &o)
        .unwrap()
        .summary;
    std::fs::remove_dir_all(&dir).ok();
    s
}

#[test]
fn pinocchio_ur10_camera_joint_offsets_and_frames() {
    let meta: Value =
        serde_json::from_str(&std::fs::read_to_string(fixture("ur10_joint_offset.json")).unwrap())
            .unwrap();
    let truth = meta["truth"].as_object().unwrap();
    let want = |name: &str| -> f64 {
        truth
            .get(name)
            .unwrap_or_else(|| panic!("{name} is not simulated"))
            .as_f64()
            .unwrap()
    };
    // Noise-free: every identified parameter is the truth.
    let s = calibrate(0, &meta);
    assert_eq!(s["status"], "converged");
    let params = s["parameters"].as_array().unwrap();
    // The camera frame (6), the marker (6) and the offsets of joints 2..5 (joint 1's
    // is a rotation of the camera frame, joint 6's of the marker).
    assert_eq!(params.len(), 16);
    let mut worst: f64 = 0.0;
    for p in params {
        let name = p["name"].as_str().unwrap();
        worst = worst.max((p["value"].as_f64().unwrap() - want(name)).abs());
    }
    eprintln!(
        "ur10 calibration noise-free: worst |error| {worst:.2e}, position rmse {:.2e} m",
        s["position_rmse_after_m"].as_f64().unwrap()
    );
    // Metres and radians of size 1 solved to MINPACK's tolerances.
    assert!(worst < 1e-9, "noise-free worst error {worst}");
    // Noisy records: the errors over 5 seeds are standard normal.
    let mut zs = Vec::new();
    for k in 1..=5 {
        let s = calibrate(k, &meta);
        assert_eq!(s["status"], "converged");
        let mut w = (0.0f64, String::new());
        for p in s["parameters"].as_array().unwrap() {
            let name = p["name"].as_str().unwrap();
            let z = (p["value"].as_f64().unwrap() - want(name)) / p["std"].as_f64().unwrap();
            if z.abs() > w.0 {
                w = (z.abs(), name.to_string());
            }
            zs.push(z);
        }
        eprintln!("ur10 calibration seed {k}: max |z| {:.2} ({})", w.0, w.1);
        assert!(w.0 < 3.0, "seed {k}: {} is {:.2} sigma off", w.1, w.0);
    }
    // 80 values: the RMS of z has a relative spread of 1/sqrt(160) = 8%; 0.8..1.2 is
    // 2.5 of those.
    let rms = (zs.iter().map(|z| z * z).sum::<f64>() / zs.len() as f64).sqrt();
    eprintln!(
        "ur10 calibration: rms of z over {} values {rms:.3}",
        zs.len()
    );
    assert!((0.8..1.2).contains(&rms), "rms of z {rms}");
}
