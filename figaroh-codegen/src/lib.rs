//! figaroh-codegen: URDF -> robot model -> rigid-body algorithms (generic over a
//! [`Scalar`](scalar::Scalar)) -> base parameters -> (traced) specialised Rust source.
//!
//! The `f64` instantiation of the algorithms is the reference numeric path used by the
//! runtime; the symbolic instantiation is what the compiler traces.

#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod algo;
pub mod base_params;
#[cfg(feature = "compiler")]
pub mod compile;
#[cfg(feature = "compiler")]
pub mod emit;
pub mod error;
#[cfg(feature = "compiler")]
pub mod ir;
pub mod model;
pub mod params;
pub mod project;
pub mod rt;
#[cfg(test)]
mod rt_tests;
pub mod sampling;
pub mod scalar;
pub mod spatial;

#[cfg(feature = "compiler")]
pub use compile::{Config, Generated};
pub use error::{Error, ErrorKind};
pub use model::{LoadOptions, MimicPolicy, Model, ModelErrorKind};
pub use scalar::Scalar;
