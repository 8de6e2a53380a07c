//! The compile errors of `robot_model!`, checked by trybuild (`tests/ui.rs`). No code.
