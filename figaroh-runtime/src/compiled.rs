//! Generated code in the runtime: a robot's standard joint-torque regressor as code
//! compiled for it (by `figaroh-codegen`, the `robot_model!` macro, or the shipped
//! `figaroh-generated` crate), used by `figaroh identify` in place of the `f64` path
//! when it computes the model the project loads.
//!
//! A [`CompiledModel`] is matched to a loaded [`Model`] by the model's fingerprint
//! ([`Model::fingerprint`], carried by every generated module as `MODEL_FINGERPRINT`)
//! and by its parameter names, so generated code is never used for a robot it was not
//! traced from; the identification then takes every column of its layout (friction,
//! rotor inertia, coupled motors) from that standard regressor, as the `f64` path does.
//!
//! A crate with its own generated model hands it to the identification:
//!
//! ```ignore
//! figaroh_macros::robot_model!("urdf/my_arm.urdf");
//! let compiled = [figaroh_runtime::compiled_model!(my_arm)];
//! let cfg = figaroh_runtime::identification::IdentificationConfig::load(path)?;
//! let result = figaroh_runtime::identification::identify_using(&cfg, 2, &(), &compiled)?;
//! assert_eq!(result.model.compiled_name(), Some("my_arm"));
//! ```
//!
//! (a complete, tested example: `tests/examples/identify_generated.rs`).

use figaroh_codegen::params::{NameStyle, ParamLayout};
use figaroh_codegen::Model;

/// A standard regressor function: `(q, v, a, out)`, see [`CompiledModel::regressor`].
pub type RegressorFn = fn(&[f64], &[f64], &[f64], &mut [f64]);

/// The standard regressor of one robot, as compiled code.
#[derive(Clone, Copy, Debug)]
pub struct CompiledModel {
    /// The generated module's name.
    pub name: &'static str,
    /// `MODEL_FINGERPRINT` of the module: the [`Model::fingerprint`] it was traced from.
    pub fingerprint: u64,
    /// Configuration size.
    pub nq: usize,
    /// Velocity size.
    pub nv: usize,
    /// The regressor's columns (`"<joint>:<param>"`, Pinocchio order per body).
    pub param_names: &'static [&'static str],
    /// The regressor at `(q, v, a)` (lengths `nq`, `nv`, `nv`) into `out`
    /// (`nv x param_names.len()`, row-major). Panics on other lengths.
    pub regressor: RegressorFn,
}

impl CompiledModel {
    /// Whether this code computes the standard regressor of `model`: same fingerprint,
    /// sizes and columns (the standard layout, with no extra column).
    pub fn computes(&self, model: &Model) -> bool {
        self.fingerprint == model.fingerprint()
            && self.nq == model.nq
            && self.nv == model.nv
            && ParamLayout::pinocchio(model)
                .names(model, NameStyle::Pinocchio)
                .iter()
                .eq(self.param_names.iter())
    }
}

/// The first of `candidates`, then of the shipped models ([`shipped`]), that computes
/// `model`.
pub(crate) fn find(model: &Model, candidates: &[CompiledModel]) -> Option<CompiledModel> {
    candidates
        .iter()
        .chain(shipped())
        .find(|c| c.computes(model))
        .copied()
}

/// A [`CompiledModel`] of a generated module (a path to it):
/// `compiled_model!(figaroh_generated::ur10)`.
#[macro_export]
macro_rules! compiled_model {
    ($($m:ident)::+) => {{
        fn regressor(q: &[f64], v: &[f64], a: &[f64], out: &mut [f64]) {
            use $($m)::+ as g;
            let (rows, _) = out.as_chunks_mut::<{ g::N_PARAMS }>();
            g::regressor(
                q.try_into().expect("q has NQ values"),
                v.try_into().expect("v has NV values"),
                a.try_into().expect("a has NV values"),
                rows.try_into().expect("out has NV * N_PARAMS values"),
            );
        }
        $crate::compiled::CompiledModel {
            name: $crate::compiled::last_segment(stringify!($($m)::+)),
            fingerprint: $($m)::+::MODEL_FINGERPRINT,
            nq: $($m)::+::NQ,
            nv: $($m)::+::NV,
            param_names: &$($m)::+::PARAM_NAMES,
            regressor,
        }
    }};
}

/// The last segment of a path as `stringify!` writes it (`a :: b` -> `b`), for
/// [`compiled_model!`].
#[doc(hidden)]
pub const fn last_segment(path: &'static str) -> &'static str {
    let b = path.as_bytes();
    let mut i = b.len();
    while i > 0 && b[i - 1] != b':' && b[i - 1] != b' ' {
        i -= 1;
    }
    match core::str::from_utf8(b.split_at(i).1) {
        Ok(s) => s,
        Err(_) => path,
    }
}

/// The generated models this build of the runtime carries (feature `generated`): the
/// shipped robots with an identification project, the TX40 and the UR10 (the other
/// modules of `figaroh-generated` would only lengthen the build).
#[cfg(feature = "generated")]
pub fn shipped() -> &'static [CompiledModel] {
    static SHIPPED: [CompiledModel; 2] = [
        compiled_model!(figaroh_generated::staubli_tx40),
        compiled_model!(figaroh_generated::ur10),
    ];
    &SHIPPED
}

/// The generated models this build of the runtime carries: none (feature `generated`
/// off).
#[cfg(not(feature = "generated"))]
pub fn shipped() -> &'static [CompiledModel] {
    &[]
}
