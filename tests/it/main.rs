//! End-to-end tests: one binary, one module per concern.

mod calibration;
mod calibration_pinocchio;
mod calibration_regressor;
mod collision;
mod derivatives;
mod excitation;
mod excite_motion;
mod figaroh_configs;
mod figaroh_projects;
mod generated_models;
mod identification_errors;
mod identification_pinocchio;
mod identification_truth;
mod identification_tx40;
mod identities;
mod interpreter;
mod no_panic;
mod physical;
mod physical_identify;
mod pinocchio_fixtures;
mod plausible_bodies;
mod random_robots;
mod regressor_command;
mod size_checks;
mod urdf_errors;
mod wrench;
