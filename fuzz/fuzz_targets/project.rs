//! The project-file reader (our schema, FIGAROH's legacy layout and its unified format
//! with `extends`), then every command's reading of it: identification, calibration,
//! postures and motion design. Each gives a configuration or a clean error.
#![no_main]
use figaroh_codegen::project::Project;
use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../models/fuzz_project.yaml");
    let Ok(project) = Project::parse(&path, text.to_string()) else {
        return;
    };
    let _ = figaroh_runtime::identification::IdentificationConfig::from_project(&project, None);
    let _ = figaroh_runtime::excitation::ExcitationConfig::from_project(&project);
    let _ = figaroh_runtime::excitation::motion::MotionConfig::from_project(&project);
    let _ = figaroh_runtime::fuzzing::calibration_config(&project);
});
