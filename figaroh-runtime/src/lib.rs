//! figaroh-runtime: what runs on recorded data. Solvers, data processing, statistics
//! and export, driven by the `figaroh` command (`identify`, `calibrate`, `excite`,
//! `inspect`, `regressor`). The rigid-body model and algorithms come from `figaroh-codegen`
//! (its `f64` path) or from code it generated.

#![deny(unsafe_code)]
#![warn(missing_docs)]

pub mod calibration;
pub mod collision;
pub mod commands;
pub mod compiled;
pub mod csv;
pub mod error;
pub mod excitation;
pub mod identification;
pub mod model;
pub mod output;
pub mod physical;
#[cfg(feature = "plots")]
mod plot_font;
pub mod progress;
pub mod signal;
pub mod solve;
pub mod states;

pub use error::{Error, ErrorKind};
