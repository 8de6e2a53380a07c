//! figaroh-codegen: URDF -> robot model -> rigid-body algorithms (generic over a
//! [`Scalar`](scalar::Scalar)) -> base parameters -> (traced) specialised Rust source.
//!
//! The `f64` instantiation of the algorithms is the reference numeric path used by the
//! runtime; the symbolic instantiation is what the compiler traces.

#![warn(missing_docs)]

pub mod algo;
pub mod base_params;
pub mod compile;
pub mod emit;
pub mod ir;
pub mod model;
pub mod params;
pub mod rt;
#[cfg(test)]
mod rt_tests;
pub mod sampling;
pub mod scalar;
pub mod spatial;

pub use compile::{CodegenError, Config, Generated};
pub use model::{LoadOptions, MimicPolicy, Model, ModelError};
pub use scalar::Scalar;
