//! FIGAROH users' projects as shipped (issue 14): TIAGo's identification reproduces
//! FIGAROH 1.0.2's figures, and the joints whose fit is worse than a constant are named.

use figaroh_runtime::identification::{identify, IdentificationConfig};
use std::path::PathBuf;

fn models() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../models")
}

/// FIGAROH 1.0.2 on the same record and settings (`tests/fixtures/figaroh_reference/README.md`): 73 base
/// parameters, OLS RMSE 0.7331 over the stacked joints.
const FIGAROH_TIAGO_RMSE: f64 = 0.7331;

#[test]
fn tiago_identification_reproduces_figaroh_and_flags_the_wrist() {
    let cfg = IdentificationConfig::load(&models().join("tiago/identification.yaml")).unwrap();
    let r = identify(&cfg, 2, &()).unwrap();
    assert_eq!(r.model.n_base(), 73);
    let rmse = r.fit().rmse;
    assert!(
        (rmse / FIGAROH_TIAGO_RMSE - 1.0).abs() < 0.01,
        "RMSE {rmse} against FIGAROH's {FIGAROH_TIAGO_RMSE}"
    );
    // arm_5..7: efforts mostly exact zeros in FIGAROH's record; their fit is worse than
    // their mean torque, and the run says so. The other joints are fitted (R² > 0.8).
    let names: Vec<&str> = r
        .model
        .active
        .iter()
        .map(|&j| r.model.model.joints[j].name.as_str())
        .collect();
    for (name, r2) in names.iter().zip(&r.r2_per_joint) {
        let flagged = r
            .warnings
            .iter()
            .any(|w| w.starts_with(&format!("joint {name}: R²")));
        if ["arm_5_joint", "arm_6_joint", "arm_7_joint"].contains(name) {
            assert!(*r2 < 0.0 && flagged, "{name}: R² {r2}, warned {flagged}");
        } else {
            assert!(*r2 > 0.8 && !flagged, "{name}: R² {r2}, warned {flagged}");
        }
    }
}

#[test]
fn tx40_joints_are_all_well_fitted() {
    let cfg =
        IdentificationConfig::load(&models().join("staubli_tx40/identification.yaml")).unwrap();
    let r = identify(&cfg, 2, &()).unwrap();
    assert!(
        r.r2_per_joint.iter().all(|r2| *r2 > 0.98),
        "{:?}",
        r.r2_per_joint
    );
    assert!(
        !r.warnings.iter().any(|w| w.contains(": R²")),
        "{:?}",
        r.warnings
    );
}

/// FIGAROH's TIAGo config says ts 0.0002 (5000 Hz) for a 100 Hz record, and the fit
/// silently degrades (RMSE 1.30 instead of 0.73); the record's time column now refuses
/// it, with both rates.
#[test]
fn a_sampling_period_that_the_time_column_contradicts_is_an_error() {
    let text = figaroh_tests::shipped_project_text("tiago", "identification.yaml");
    assert!(text.contains("ts : 0.01\n"));
    let dir = std::env::temp_dir().join(format!("figaroh-ts-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("identification.yaml");
    std::fs::write(&p, text.replace("ts : 0.01\n", "ts : 0.0002\n")).unwrap();
    let cfg = IdentificationConfig::load(&p).unwrap();
    let e = identify(&cfg, 2, &()).expect_err("accepted").to_string();
    assert!(
        e.contains("5000") && e.contains("100.04") && e.contains("time column `t`"),
        "{e}"
    );
}

/// FIGAROH differentiates on the record's own time stamps (`np.gradient(v, t)`; the TIAGo
/// record's periods range over 7.7-12.3 ms around 10 ms): `differentiation: timestamps`
/// does the same and reproduces FIGAROH's RMSE to the digits it is given (0.7331, i.e.
/// within 0.7e-4 relative; the five-point default on the nominal period gives 0.7329).
/// A record without a time column is refused under that option.
#[test]
fn differentiation_on_the_record_timestamps_reproduces_figaroh() {
    let text = figaroh_tests::shipped_project_text("tiago", "identification.yaml");
    let dir = std::env::temp_dir().join(format!("figaroh-stamps-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("identification.yaml");
    let with = text.replace(
        "    median_kernel: 5\n",
        "    median_kernel: 5\n    differentiation: timestamps\n",
    );
    assert_ne!(with, text);
    std::fs::write(&p, &with).unwrap();
    let cfg = IdentificationConfig::load(&p).unwrap();
    let r = identify(&cfg, 2, &()).unwrap();
    let rmse = r.fit().rmse;
    assert!(
        (rmse - FIGAROH_TIAGO_RMSE).abs() <= 0.5e-4,
        "RMSE {rmse} against FIGAROH's {FIGAROH_TIAGO_RMSE}"
    );
    // The same record without its time column.
    let pos = models().join("tiago/tiago_position.csv");
    let csv = std::fs::read_to_string(&pos).unwrap();
    let stripped: String = csv
        .lines()
        .map(|l| l.split_once(',').map_or(l, |(_, rest)| rest).to_string() + "\n")
        .collect();
    assert!(
        csv.starts_with("t,"),
        "the record's first column is its time"
    );
    std::fs::write(dir.join("tiago_position.csv"), stripped).unwrap();
    let local = with.replace(
        &format!("file: {}", pos.display()),
        &format!("file: {}", dir.join("tiago_position.csv").display()),
    );
    assert_ne!(local, with);
    std::fs::write(&p, local).unwrap();
    let cfg = IdentificationConfig::load(&p).unwrap();
    let e = identify(&cfg, 2, &()).expect_err("accepted").to_string();
    assert!(
        e.contains("timestamps") && e.contains("no time column"),
        "{e}"
    );
}

/// `efforts.added`: FIGAROH's TIAGo script adds 9.81 x 18.906 N (the mass the torso
/// lifts) to the torso's force; the shipped project says so. The torso's measured and
/// fitted forces move by one constant, the other joints' not at all, and the fit's
/// residual does not change (the torso's offset column absorbs a constant). The
/// constant is 185.468 N times the DC gain of the decimation's filter (scipy's
/// `decimate`: Chebyshev I, 0.05 dB ripple, zero-phase, so 0.1 dB below 1 at DC; FIGAROH's
/// own processing), every column of the regressor passing through the same filter.
#[test]
fn a_known_constant_added_to_a_joint_moves_its_torques_only() {
    let text = figaroh_tests::shipped_project_text("tiago", "identification.yaml");
    let line = "      added: [185.468, 0, 0, 0, 0, 0, 0, 0]\n";
    assert!(text.contains(line));
    let dir = std::env::temp_dir().join(format!("figaroh-added-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("identification.yaml");
    std::fs::write(&p, text.replace(line, "")).unwrap();
    let without = identify(&IdentificationConfig::load(&p).unwrap(), 2, &()).unwrap();
    let with = identify(
        &IdentificationConfig::load(&models().join("tiago/identification.yaml")).unwrap(),
        2,
        &(),
    )
    .unwrap();
    let fitted =
        |r: &figaroh_runtime::identification::IdentificationResult| &r.equations.w * &r.fit().phi;
    let (fw, fo) = (fitted(&with), fitted(&without));
    let torso = with.equations.counts[0];
    assert_eq!(torso, without.equations.counts[0]);
    let c = with.equations.tau[0] - without.equations.tau[0];
    let gain = 10f64.powf(-0.1 / 20.0);
    assert!(
        (c / (185.468 * gain) - 1.0).abs() < 1e-3,
        "the torso moved by {c}"
    );
    for i in 0..with.equations.tau.len() {
        let shift = if i < torso { c } else { 0.0 };
        let dm = with.equations.tau[i] - without.equations.tau[i];
        let df = fw[i] - fo[i];
        assert!((dm - shift).abs() < 1e-9, "row {i}: measured moved by {dm}");
        assert!((df - shift).abs() < 1e-6, "row {i}: fitted moved by {df}");
    }
    assert!((with.fit().rmse - without.fit().rmse).abs() < 1e-9);
}

/// `--mimic-independent` on `identify` and `calibrate` (issue 14): the shipped TIAGo
/// projects without their `robot.mimic: independent` are refused, the error naming both
/// ways out; with the flag they run as shipped.
#[test]
fn mimic_independent_flag_on_identify_and_calibrate() {
    use figaroh_runtime::calibration::Overrides;
    use figaroh_runtime::commands::calibrate::calibrate_command;
    use figaroh_runtime::commands::identify::identify_command_opts;
    let dir = std::env::temp_dir().join(format!("figaroh-mimic-flag-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    for file in ["identification.yaml", "calibration.yaml"] {
        let text = figaroh_tests::shipped_project_text("tiago", file);
        let stripped = text.replace("  mimic: independent\n", "");
        assert_ne!(stripped, text, "{file}");
        std::fs::write(dir.join(file), stripped).unwrap();
    }
    let id = dir.join("identification.yaml");
    let e = identify_command_opts(&id, Some(&dir.join("a")), false, None, false, 2, &())
        .err()
        .expect("a mimic joint accepted without the flag")
        .to_string();
    assert!(e.contains("mimic") && e.contains("independent"), "{e}");
    let ok = identify_command_opts(&id, Some(&dir.join("b")), false, None, true, 2, &()).unwrap();
    assert_eq!(ok.result.model.n_base(), 73);
    let cal = dir.join("calibration.yaml");
    let mut o = Overrides {
        holdout_every: None,
        solver: None,
        mimic_independent: false,
    };
    let e = calibrate_command(&cal, None, &dir.join("c"), false, &o)
        .err()
        .expect("a mimic joint accepted without the flag")
        .to_string();
    assert!(e.contains("mimic"), "{e}");
    o.mimic_independent = true;
    calibrate_command(&cal, None, &dir.join("d"), false, &o).unwrap();
}
