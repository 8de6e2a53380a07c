//! The URDF loader. Invariant beyond "no panic": a URDF that loads survives `inspect`,
//! loads with its right angles exact too (`snap_right_angles`: rotations moved by at
//! most 4e-9), and (small enough to trace quickly: at most 4 joints) code generation
//! from the same text succeeds.
#![no_main]
use figaroh_codegen::{Config, LoadOptions, MimicPolicy, Model};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    for mimic in [MimicPolicy::Reject, MimicPolicy::Independent] {
        let opts = LoadOptions {
            mimic,
            ..LoadOptions::default()
        };
        let Ok(model) = Model::from_urdf_str(text, "fuzz.urdf", &opts) else {
            continue;
        };
        let report = figaroh_runtime::commands::inspect::inspect_report(&model, "fuzz.urdf");
        assert!(!report.is_empty());
        // Right angles taken exact: the same model but for rotations moved by at most
        // the three angles' 1e-9 rad each.
        let snap = LoadOptions {
            mimic,
            snap_right_angles: true,
            ..LoadOptions::default()
        };
        let snapped = match Model::from_urdf_str(text, "fuzz.urdf", &snap) {
            Ok(m) => m,
            Err(e) => panic!("loads as written but not with right angles exact: {e}"),
        };
        assert_eq!(model.joints.len(), snapped.joints.len());
        for (a, b) in model.joints.iter().zip(&snapped.joints) {
            for (ra, rb) in a.placement.rot.0.iter().zip(&b.placement.rot.0) {
                for (x, y) in ra.iter().zip(rb) {
                    assert!((x - y).abs() <= 4e-9, "{}: {x} and {y}", a.name);
                }
            }
        }
        if mimic == MimicPolicy::Independent && model.joints.len() <= 4 {
            if let Err(e) = Config::new().urdf_text("fuzz.urdf", text).generate() {
                panic!("loads as a model but code generation fails: {e}");
            }
        }
    }
});
