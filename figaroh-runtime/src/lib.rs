//! figaroh-runtime: what runs on recorded data. Solvers, data processing, statistics
//! and export, driven by the `figaroh` command (`identify`, `calibrate`, `excite`,
//! `inspect`, `regressor`). The rigid-body model and algorithms come from `figaroh-codegen`
//! (its `f64` path) or from code it generated.

// `unsafe` is forbidden in every module but `solve::qr`, whose one `unsafe` call enters
// its AVX2+FMA kernel after checking the CPU has both (`#[target_feature]`), and the
// optional IPOPT interface (`solve::ipopt`, feature `ipopt`: FFI); `deny` here so that
// those can allow it, `forbid` on every other module below.
#![deny(unsafe_code)]
#![warn(missing_docs)]
#![warn(unreachable_pub, unnameable_types)]

#[forbid(unsafe_code)]
pub mod calibration;
#[forbid(unsafe_code)]
pub mod collision;
#[forbid(unsafe_code)]
pub mod commands;
#[forbid(unsafe_code)]
pub mod compiled;
#[forbid(unsafe_code)]
pub(crate) mod csv;
#[forbid(unsafe_code)]
pub(crate) mod error;
#[forbid(unsafe_code)]
pub mod excitation;
/// The crate-private readers for the fuzz targets (`fuzz/`; only under `cargo fuzz`).
#[cfg(fuzzing)]
#[doc(hidden)]
#[forbid(unsafe_code)]
pub mod fuzzing;
#[forbid(unsafe_code)]
pub mod identification;
#[forbid(unsafe_code)]
pub mod model;
#[forbid(unsafe_code)]
pub mod output;
#[forbid(unsafe_code)]
pub mod physical;
#[cfg(feature = "plots")]
#[forbid(unsafe_code)]
mod plot_font;
#[forbid(unsafe_code)]
pub mod progress;
#[forbid(unsafe_code)]
pub mod signal;
pub mod solve;
#[forbid(unsafe_code)]
pub(crate) mod states;

pub use error::{Error, ErrorKind};
