//! Dynamic identification (`figaroh identify`): from a project file (FIGAROH's
//! `identification:` section plus our keys, see `config`) and a record of joint
//! positions and torques (or motor currents) to base and essential inertial, friction
//! and actuator parameters with their statistics, an identified URDF and plots.
//!
//! | step | module |
//! |---|---|
//! | project file | `config` |
//! | CSV columns | `crate::csv` |
//! | regressor columns, base parameters (Table I of the FIGAROH paper) | `model` |
//! | units, transmission, filtering, differentiation | `process` |
//! | regressor over samples, decimation, dead band | `regress` |
//! | solvers, statistics, cross-validation | `pipeline` (on [`crate::solve`]) |
//! | physically consistent standard parameters (the URDF's) | [`crate::physical`] |
//! | `parameters.yaml`, `summary.json`, identified URDF | `export` |
//! | plots | `plots` |
//!
//! The stage modules are private: what a caller uses is re-exported here.

pub(crate) mod config;
pub(crate) mod export;
pub(crate) mod model;
pub(crate) mod pipeline;
#[cfg(feature = "plots")]
pub(crate) mod plots;
/// Plots are not built (the `plots` feature is off): none is listed or written, and
/// the report says so.
#[cfg(not(feature = "plots"))]
pub(crate) mod plots {
    use super::IdentificationResult;
    use crate::Error;
    use std::path::Path;
    /// No plot files.
    pub(crate) fn plot_files() -> Vec<String> {
        Vec::new()
    }
    /// Writes nothing.
    pub(crate) fn write_plots(_: &IdentificationResult, _: &Path) -> Result<Vec<String>, Error> {
        Ok(Vec::new())
    }
    /// Writes nothing.
    pub(crate) fn write_wrench_plots(
        _: &Path,
        _: &[f64],
        _: &[Vec<f64>; 6],
        _: &[Vec<f64>; 6],
        _: &[Vec<f64>; 6],
    ) -> Result<Vec<String>, Error> {
        Ok(Vec::new())
    }
}
pub(crate) mod process;
pub(crate) mod regress;
pub(crate) mod wrench;

pub use crate::progress::Progress;
pub use config::{
    AngleUnit, DataSpec, DeadBand, Differentiation, EffortKind, EffortsSpec, IdentificationConfig,
    ModelFlags, PhysicalConfig, PositionsSpec, Processing, RobotValues, Side, SolverKind,
    Validation, VelocitiesSpec,
};
pub use model::IdentModel;
pub use pipeline::{
    identify, identify_using, IdentificationResult, WeightSelection, WeightTrial, ALPHA_GRID,
    HELD_OUT_TOLERANCE, WEIGHT_GRID,
};
pub use regress::Equations;
pub use wrench::{
    axis_rmse, free_flyer_difference, identify_wrench_command, is_external_wrench_project,
    process as process_wrench_record, stacked as stacked_wrench_rows, wrench_rows, WrenchOutcome,
    WrenchProcessing, WrenchSamples,
};
