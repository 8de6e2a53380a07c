//! Calibration records (`calibration.data_file`): the UR10's 6 joints and one marker's
//! position (`x1`, `y1`, `z1`).
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let _ = figaroh_runtime::fuzzing::calibration_record(data);
});
