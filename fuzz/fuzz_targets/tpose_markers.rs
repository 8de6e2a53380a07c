//! T-pose marker files (`tpose.fit`, `tpose.heldout`): 35 Plug-in-Gait markers as
//! `NAMEx,NAMEy,NAMEz` columns; the side check and every frame's joint centres.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let _ = figaroh_runtime::fuzzing::tpose_markers(data);
});
