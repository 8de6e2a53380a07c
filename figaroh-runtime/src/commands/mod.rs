//! The subcommands of `figaroh`, as library functions (the binary only parses flags).

pub mod calibrate;
pub mod config;
pub mod excite;
pub mod identify;
pub mod inspect;
pub mod regressor;

use crate::Error;
use figaroh_codegen::{LoadOptions, MimicPolicy, Model};
use std::path::Path;

/// Loads a URDF with the command line's options.
pub fn load_model(urdf: &Path, free_flyer: bool, mimic_independent: bool) -> Result<Model, Error> {
    let opts = LoadOptions {
        free_flyer,
        mimic: if mimic_independent {
            MimicPolicy::Independent
        } else {
            MimicPolicy::Reject
        },
        strict_inertia: false,
        ..LoadOptions::default()
    };
    Model::from_urdf_file(urdf, &opts)
}
