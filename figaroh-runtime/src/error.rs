//! The runtime's error is figaroh-rs's one error type ([`figaroh_codegen::Error`]):
//! file, line, element or key, and a [`ErrorKind`].

pub use figaroh_codegen::{Error, ErrorKind};
