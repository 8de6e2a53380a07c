//! figaroh-codegen: URDF -> robot model -> rigid-body algorithms (generic over a
//! [`Scalar`](scalar::Scalar)) -> base parameters -> (traced) specialised Rust source.
//!
//! The `f64` instantiation of the algorithms is the reference numeric path used by the
//! runtime; the symbolic instantiation is what the compiler traces.

#![forbid(unsafe_code)]
#![warn(missing_docs)]
#![warn(unreachable_pub, unnameable_types)]

pub mod algo;
pub mod base_params;
#[cfg(feature = "compiler")]
mod compile;
#[cfg(feature = "compiler")]
mod emit;
mod error;
#[cfg(feature = "compiler")]
mod identified;
#[cfg(feature = "compiler")]
pub mod ir;
pub mod model;
pub mod params;
pub mod project;
// `rt.rs` is also copied verbatim into every generated module, where its helpers are
// `pub` to that module: they keep `pub` here. The `f64` path uses only `sign`; the
// others serve the interpreter (`ir::eval`) of the compiler.
#[allow(unreachable_pub)]
#[cfg_attr(not(feature = "compiler"), allow(dead_code))]
mod rt;
#[cfg(test)]
mod rt_tests;
pub mod sampling;
pub mod scalar;
pub mod spatial;

#[cfg(feature = "compiler")]
pub use compile::{Config, Generated};
#[cfg(feature = "compiler")]
pub use emit::OpCounts;
pub use error::{Error, ErrorKind};
pub use model::{LoadOptions, MimicPolicy, Model, ModelErrorKind};
pub use scalar::Scalar;
