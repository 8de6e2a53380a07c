//! Candidate-posture files (FIGAROH's YAML, or CSV when the input starts with a letter
//! other than `c`, the YAML's first key), for the UR10.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let csv = data
        .first()
        .is_some_and(|b| b.is_ascii_alphabetic() && *b != b'c');
    let _ = figaroh_runtime::fuzzing::candidates(data, csv);
});
