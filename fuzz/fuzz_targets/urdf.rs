//! The URDF loader. Invariant beyond "no panic": a URDF that loads survives `inspect`,
//! and (small enough to trace quickly: at most 4 joints) code generation from the same
//! text succeeds.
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
        if mimic == MimicPolicy::Independent && model.joints.len() <= 4 {
            if let Err(e) = Config::new().urdf_text("fuzz.urdf", text).generate() {
                panic!("loads as a model but code generation fails: {e}");
            }
        }
    }
});
