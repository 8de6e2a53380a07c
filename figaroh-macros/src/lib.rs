//! `robot_model!("robot.urdf")`: the model figaroh-codegen generates for a robot, as a
//! module of the calling crate, at compile time.
//!
//! ```ignore
//! figaroh_macros::robot_model!("urdf/ur10_robot.urdf", name = ur10);
//! let mut y = [[0.0; ur10::N_PARAMS]; ur10::NV];
//! ur10::regressor(&q, &v, &a, &mut y);
//! ```
//!
//! The path is relative to the calling crate's `CARGO_MANIFEST_DIR`. Options after the
//! path, comma-separated: `free_flyer` (a 6-DoF floating base), `name = ident` (the module
//! name; default: the URDF robot name), `config = "project.yaml"` (extra columns and frames,
//! as `figaroh-codegen --config`), `reject_mimic`, `derivatives` (also the vector-Jacobian
//! products `base_regressor_vjp`, `static_base_regressor_vjp`, `torques_vjp`), `controller`
//! (also `inverse_dynamics`, `gravity`, `nonlinear_effects`, `mass_matrix`, `coriolis_matrix`,
//! `frame_jacobian`, with the URDF's inertial parameters as constants), `parameters =
//! "parameters.yaml"` (an identification's results folded into those functions, as
//! `figaroh-codegen --parameters`), `base_wrench` (also `base_wrench_regressor`, the free
//! flyer's six rows in the world frame; with `free_flyer`), `snap_right_angles` (an `rpy`
//! angle within 1e-9 rad of a multiple of pi/2 taken as exactly that multiple, as
//! `figaroh-codegen --snap-right-angles`), `x4` (also `regressor_nonzeros_x4` and
//! `base_regressor_x4`, four states a call, as `figaroh-codegen --x4`). A missing file or a bad URDF is a
//! compile error on the macro call, with the reason. The expansion includes the input
//! files with `include_str!`, so Cargo rebuilds when they change.
//!
//! The macro only parses its input and calls `figaroh_codegen::Config`: no logic here.

#![forbid(unsafe_code)]

use proc_macro::TokenStream;
use quote::quote;
use std::path::PathBuf;
use syn::parse::{Parse, ParseStream};
use syn::{Ident, LitStr, Token};

struct Input {
    urdf: LitStr,
    free_flyer: bool,
    reject_mimic: bool,
    derivatives: bool,
    controller: bool,
    base_wrench: bool,
    snap_right_angles: bool,
    x4: bool,
    name: Option<Ident>,
    config: Option<LitStr>,
    parameters: Option<LitStr>,
}

impl Parse for Input {
    fn parse(input: ParseStream) -> syn::Result<Self> {
        let urdf: LitStr = input.parse()?;
        let mut out = Input {
            urdf,
            free_flyer: false,
            reject_mimic: false,
            derivatives: false,
            controller: false,
            base_wrench: false,
            snap_right_angles: false,
            x4: false,
            name: None,
            config: None,
            parameters: None,
        };
        while !input.is_empty() {
            input.parse::<Token![,]>()?;
            if input.is_empty() {
                break;
            }
            let key: Ident = input.parse()?;
            match key.to_string().as_str() {
                "free_flyer" => out.free_flyer = true,
                "reject_mimic" => out.reject_mimic = true,
                "derivatives" => out.derivatives = true,
                "controller" => out.controller = true,
                "base_wrench" => out.base_wrench = true,
                "snap_right_angles" => out.snap_right_angles = true,
                "x4" => out.x4 = true,
                "name" => {
                    input.parse::<Token![=]>()?;
                    out.name = Some(input.parse()?);
                }
                "config" => {
                    input.parse::<Token![=]>()?;
                    out.config = Some(input.parse()?);
                }
                "parameters" => {
                    input.parse::<Token![=]>()?;
                    out.parameters = Some(input.parse()?);
                }
                other => {
                    return Err(syn::Error::new(
                        key.span(),
                        format!("unknown option `{other}`: expected free_flyer, reject_mimic, derivatives, controller, base_wrench, snap_right_angles, x4, name = ident, config = \"file\", parameters = \"file\""),
                    ))
                }
            }
        }
        Ok(out)
    }
}

/// Generates the model of a robot from its URDF (see the crate documentation).
#[proc_macro]
pub fn robot_model(tokens: TokenStream) -> TokenStream {
    let input = syn::parse_macro_input!(tokens as Input);
    match expand(&input) {
        Ok(t) => t.into(),
        Err(e) => e.into_compile_error().into(),
    }
}

fn resolve(lit: &LitStr) -> syn::Result<PathBuf> {
    let dir = std::env::var("CARGO_MANIFEST_DIR").map_err(|_| {
        syn::Error::new(
            lit.span(),
            "CARGO_MANIFEST_DIR is not set: is this built by Cargo?",
        )
    })?;
    let p = PathBuf::from(dir).join(lit.value());
    if !p.is_file() {
        return Err(syn::Error::new(
            lit.span(),
            format!(
                "no file at {} (the path is relative to the crate's CARGO_MANIFEST_DIR)",
                p.display()
            ),
        ));
    }
    Ok(p)
}

fn expand(input: &Input) -> syn::Result<proc_macro2::TokenStream> {
    let urdf = resolve(&input.urdf)?;
    let mut cfg = figaroh_codegen::Config::new()
        .urdf(&urdf)
        .free_flyer(input.free_flyer)
        .mimic(if input.reject_mimic {
            figaroh_codegen::MimicPolicy::Reject
        } else {
            figaroh_codegen::MimicPolicy::Independent
        });
    if input.derivatives {
        cfg = cfg.derivatives(true);
    }
    cfg = cfg.controller(input.controller);
    cfg = cfg.base_wrench(input.base_wrench);
    cfg = cfg.snap_right_angles(input.snap_right_angles);
    cfg = cfg.x4(input.x4);
    let mut tracked = vec![urdf.display().to_string()];
    if let Some(c) = &input.config {
        cfg = cfg.project_yaml(resolve(c)?);
    }
    if let Some(n) = &input.name {
        cfg = cfg.module_name(n.to_string());
    }
    if let Some(p) = &input.parameters {
        let p = resolve(p)?;
        tracked.push(p.display().to_string());
        cfg = cfg.parameters(p);
    }
    let generated = cfg
        .generate()
        .map_err(|e| syn::Error::new(input.urdf.span(), format!("robot_model!: {e}")))?;
    // The project file and its `extends` chain (FIGAROH's unified format).
    tracked.extend(
        generated
            .project_files
            .iter()
            .map(|p| p.display().to_string()),
    );
    let module = generated.to_module_tokens();
    Ok(quote! {
        #module
        // Rebuild when the inputs change.
        const _: () = {
            #( let _ = include_str!(#tracked); )*
        };
    })
}
