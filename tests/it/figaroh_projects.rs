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
