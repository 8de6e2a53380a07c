//! The fixture-schema JSON (`figaroh regressor --states`) for the UR10.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let _ = figaroh_runtime::fuzzing::states(text, figaroh_runtime::fuzzing::ur10());
});
