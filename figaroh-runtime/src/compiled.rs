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
//! It calls the module's structurally non-zero entries (`regressor_nonzeros`, four
//! states a call with `regressor_nonzeros_x4` where the module has it), not the dense
//! function: bitwise the same values, and the entries it needs are read from them.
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

/// States a call of [`CompiledModel::regressor_nonzeros_x4`] takes (the generated
/// modules' `LANES`).
pub const X4_LANES: usize = 4;

/// The structurally non-zero entries of the standard regressor at [`X4_LANES`] states:
/// `(q, v, a, out)`, lane `l` of each value is state `l`, see
/// [`CompiledModel::regressor_nonzeros_x4`].
pub type NonzerosX4Fn =
    fn(&[[f64; X4_LANES]], &[[f64; X4_LANES]], &[[f64; X4_LANES]], &mut [[f64; X4_LANES]]);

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
    /// `(row, column)` in [`Self::regressor`]'s output of each entry of
    /// [`Self::regressor_nonzeros`]'s (the module's `REGRESSOR_NZ`); every other entry is
    /// zero at every state.
    pub nonzeros: &'static [(usize, usize)],
    /// The structurally non-zero entries of the regressor at `(q, v, a)` into `out`
    /// (length `nonzeros.len()`), bitwise [`Self::regressor`]'s values there and faster:
    /// no zeros written. Panics on other lengths.
    pub regressor_nonzeros: RegressorFn,
    /// [`Self::regressor_nonzeros`] at [`X4_LANES`] states a call (`q`: `nq` values,
    /// `v`, `a`: `nv`, `out`: `nonzeros.len()`, each a lane per state), bitwise the
    /// same values; a module generated with `--x4` (or the macro's `x4`) has it,
    /// `compiled_model!(path, x4)` takes it. Panics on other lengths.
    pub regressor_nonzeros_x4: Option<NonzerosX4Fn>,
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
/// `compiled_model!(figaroh_generated::ur10)`; `compiled_model!(path, x4)` for a module
/// generated with `--x4` (the macro's `x4`), whose four-state non-zeros
/// `figaroh identify` then calls.
#[macro_export]
macro_rules! compiled_model {
    ($($m:ident)::+, x4) => {{
        fn x4(
            q: &[[f64; $crate::compiled::X4_LANES]],
            v: &[[f64; $crate::compiled::X4_LANES]],
            a: &[[f64; $crate::compiled::X4_LANES]],
            out: &mut [[f64; $crate::compiled::X4_LANES]],
        ) {
            use $($m)::+ as g;
            const _: () = assert!(g::LANES == $crate::compiled::X4_LANES);
            g::regressor_nonzeros_x4(
                q.try_into().expect("q has NQ values"),
                v.try_into().expect("v has NV values"),
                a.try_into().expect("a has NV values"),
                out.try_into().expect("out has REGRESSOR_NNZ values"),
            );
        }
        $crate::compiled::CompiledModel {
            regressor_nonzeros_x4: Some(x4),
            ..$crate::compiled_model!($($m)::+)
        }
    }};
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
        fn nonzeros(q: &[f64], v: &[f64], a: &[f64], out: &mut [f64]) {
            use $($m)::+ as g;
            g::regressor_nonzeros(
                q.try_into().expect("q has NQ values"),
                v.try_into().expect("v has NV values"),
                a.try_into().expect("a has NV values"),
                out.try_into().expect("out has REGRESSOR_NNZ values"),
            );
        }
        $crate::compiled::CompiledModel {
            name: $crate::compiled::last_segment(stringify!($($m)::+)),
            fingerprint: $($m)::+::MODEL_FINGERPRINT,
            nq: $($m)::+::NQ,
            nv: $($m)::+::NV,
            param_names: &$($m)::+::PARAM_NAMES,
            regressor,
            nonzeros: &$($m)::+::REGRESSOR_NZ,
            regressor_nonzeros: nonzeros,
            regressor_nonzeros_x4: None,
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
        compiled_model!(figaroh_generated::staubli_tx40, x4),
        compiled_model!(figaroh_generated::ur10, x4),
    ];
    &SHIPPED
}

/// The generated models this build of the runtime carries: none (feature `generated`
/// off).
#[cfg(not(feature = "generated"))]
pub fn shipped() -> &'static [CompiledModel] {
    &[]
}
