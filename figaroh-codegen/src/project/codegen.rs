//! The `codegen:` section as written: what `figaroh-codegen --config` and
//! `robot_model!(..., config = ...)` read beyond FIGAROH's `problem_params`.

use serde::Deserialize;

/// `codegen:`.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CodegenSection {
    /// The frames whose placements are generated (default: every link frame).
    pub frames: Option<Vec<String>>,
    /// The frame of `kinematic_regressor` (default: `calibration.tool_frame`, else the
    /// last frame attached to the last joint).
    pub kinematic_frame: Option<String>,
    /// Also emit the derivatives: `base_regressor_vjp`, `static_base_regressor_vjp`,
    /// `torques_vjp` (default false: they roughly triple the module).
    pub derivatives: Option<bool>,
}
