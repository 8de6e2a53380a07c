//! The compiler's one core, behind three thin front doors (the `figaroh-codegen`
//! binary, the `robot_model!` macro, and tests): a [`Config`] builder in the style of
//! prost-build, whose [`Config::generate`] traces the robot and emits its module.

use crate::algo::{forward_kinematics, frame_placement, ForwardPass, Workspace, GRAVITY};
use crate::base_params::{BaseParamOptions, BaseParams, RegressorKind};
use crate::emit::{emit_function, emit_x4, runtime_module, Arg, Function, OpCounts, Output, LANES};
use crate::identified::Identified;
use crate::ir::{Expr, Graph, Stats};
use crate::model::{FrameKind, LoadOptions, MimicPolicy, Model};
use crate::params::{
    regressor_into, regressor_pass_into, torques_into, Column, Extras, JointParam, MotorParam,
    NameStyle, ParamLayout, RegressorWorkspace,
};
use crate::project::Project;
use crate::scalar::Scalar;
use crate::{Error, ErrorKind};
use proc_macro2::{Ident, Literal, Span, TokenStream};
use quote::quote;
use std::path::{Path, PathBuf};

/// What to generate, and from what.
#[derive(Clone, Debug)]
pub struct Config {
    urdf: Option<PathBuf>,
    urdf_text: Option<(String, String)>,
    project: Option<PathBuf>,
    load: LoadOptions,
    module_name: Option<String>,
    extras: Option<Extras>,
    frames: Option<Vec<String>>,
    tip: Option<String>,
    derivatives: Option<bool>,
    controller: bool,
    base_wrench: bool,
    x4: bool,
    parameters: Option<PathBuf>,
    max_ops: usize,
}

/// What the generated module contains beyond the defaults.
struct Selection<'a> {
    extras: Extras,
    frames: Option<&'a [String]>,
    tip: Option<&'a str>,
    derivatives: bool,
    controller: bool,
    base_wrench: bool,
    x4: bool,
    identified: Option<&'a Identified>,
}

impl Default for Config {
    fn default() -> Self {
        Config {
            urdf: None,
            urdf_text: None,
            project: None,
            load: LoadOptions {
                mimic: MimicPolicy::Independent,
                ..LoadOptions::default()
            },
            module_name: None,
            extras: None,
            frames: None,
            tip: None,
            derivatives: None,
            controller: false,
            base_wrench: false,
            x4: false,
            parameters: None,
            max_ops: 2000,
        }
    }
}

impl Config {
    /// A configuration with defaults: no extra columns, every link frame, mimic joints
    /// independent (as Pinocchio), parts of at most 2000 operations.
    pub fn new() -> Self {
        Config::default()
    }
    /// The robot's URDF file.
    pub fn urdf(mut self, path: impl Into<PathBuf>) -> Self {
        self.urdf = Some(path.into());
        self
    }
    /// The robot's URDF as text, named `name` in errors and in the header.
    pub fn urdf_text(mut self, name: impl Into<String>, text: impl Into<String>) -> Self {
        self.urdf_text = Some((name.into(), text.into()));
        self
    }
    /// A project YAML: `identification.problem_params.has_friction` (adds `fv`, `fs`),
    /// `has_actuator_inertia` (`Ia`), `has_joint_offset` (`off`) select the extra
    /// columns; `codegen.frames` lists the frames of interest.
    pub fn project_yaml(mut self, path: impl Into<PathBuf>) -> Self {
        self.project = Some(path.into());
        self
    }
    /// Put a free flyer under the root link.
    pub fn free_flyer(mut self, yes: bool) -> Self {
        self.load.free_flyer = yes;
        self
    }
    /// Take a URDF `rpy` angle within 1e-9 rad of a multiple of pi/2 as exactly that
    /// multiple ([`crate::model::LoadOptions::snap_right_angles`]; off by default).
    pub fn snap_right_angles(mut self, yes: bool) -> Self {
        self.load.snap_right_angles = yes;
        self
    }
    /// What to do with `<mimic>` joints.
    pub fn mimic(mut self, policy: MimicPolicy) -> Self {
        self.load.mimic = policy;
        self
    }
    /// The module name (default: the URDF robot name, made an identifier).
    pub fn module_name(mut self, name: impl Into<String>) -> Self {
        self.module_name = Some(name.into());
        self
    }
    /// The extra columns (overrides the project file).
    pub fn extras(mut self, extras: Extras) -> Self {
        self.extras = Some(extras);
        self
    }
    /// The frames whose placements are generated (overrides the project file).
    pub fn frames(mut self, frames: Vec<String>) -> Self {
        self.frames = Some(frames);
        self
    }
    /// The frame of `kinematic_regressor` (overrides the project file's
    /// `codegen.kinematic_frame` / `calibration.tool_frame`; default: the last frame
    /// attached to the last joint).
    pub fn kinematic_frame(mut self, frame: impl Into<String>) -> Self {
        self.tip = Some(frame.into());
        self
    }
    /// Also emit the vector-Jacobian products `base_regressor_vjp`,
    /// `static_base_regressor_vjp` and `torques_vjp` (reverse mode on the traced graph;
    /// overrides the project file's `codegen.derivatives`; default: no).
    pub fn derivatives(mut self, yes: bool) -> Self {
        self.derivatives = Some(yes);
        self
    }

    /// Also emit the controller functions (`inverse_dynamics`, `mass_matrix`, `gravity`,
    /// `nonlinear_effects`, `coriolis_matrix`, `frame_jacobian` of the kinematic frame)
    /// with the URDF's inertial parameters folded in as constants (default: no).
    pub fn controller(mut self, yes: bool) -> Self {
        self.controller = yes;
        self
    }

    /// Also emit `regressor_nonzeros_x4` and `base_regressor_x4`: the regressors of
    /// [`LANES`] (four) states a call, bitwise those of each state, for callers with
    /// many states (identification records, candidate postures), which the compiler
    /// runs two (SSE2) or four (AVX2) states an instruction (default: no; they double
    /// the regressors' code, and TALOS's file would take over 60 s to build).
    pub fn x4(mut self, yes: bool) -> Self {
        self.x4 = yes;
        self
    }

    /// Also emit `base_wrench_regressor` (a free flyer's six regressor rows in the
    /// world frame, about the world origin: what a force plate measures). Needs
    /// [`Config::free_flyer`].
    pub fn base_wrench(mut self, yes: bool) -> Self {
        self.base_wrench = yes;
        self
    }

    /// Fold the results of an identification (`figaroh identify`'s `parameters.yaml`)
    /// into the controller functions (which this turns on): `inverse_dynamics` from the
    /// identified base parameters (friction, rotor inertia, offsets, coupled motors as
    /// identified), the other functions from the physically consistent standard
    /// parameters. The file's layout must be the one this URDF gives.
    pub fn parameters(mut self, path: impl Into<PathBuf>) -> Self {
        self.parameters = Some(path.into());
        self
    }
    /// Upper bound on the operations per emitted function.
    pub fn max_ops_per_function(mut self, n: usize) -> Self {
        self.max_ops = n.max(1);
        self
    }

    /// Loads, traces and emits.
    pub fn generate(&self) -> Result<Generated, Error> {
        let (name, text) = match (&self.urdf, &self.urdf_text) {
            (_, Some((n, t))) => (n.clone(), t.clone()),
            (Some(p), None) => {
                let t = std::fs::read_to_string(p)
                    .map_err(|e| Error::io(p, "cannot read the URDF", &e))?;
                (p.display().to_string(), t)
            }
            (None, None) => return Err(Error::msg("no URDF given").with_file("<config>")),
        };
        let model = Model::from_urdf_str(&text, &name, &self.load)?;
        let identified = match &self.parameters {
            Some(p) => Some(Identified::read(p, &model)?),
            None => None,
        };
        let mut extras = Extras::default();
        let mut frames = None;
        let mut tip = None;
        let mut derivatives = false;
        let mut project_text = String::new();
        let mut project_files = Vec::new();
        if let Some(p) = &self.project {
            let project = Project::read(p)?;
            let view = ProjectView::of(&project);
            // A unified file's `extends` parents count: the resolved document is hashed.
            project_text = if project.unified {
                serde_yaml::to_string(&project.document).unwrap_or(project.text)
            } else {
                project.text
            };
            project_files = project.files;
            extras = view.extras;
            frames = view.frames;
            tip = view.tip;
            derivatives = view.derivatives;
        }
        if let Some(d) = self.derivatives {
            derivatives = d;
        }
        if let Some(e) = self.extras {
            extras = e;
        }
        if let Some(f) = &self.frames {
            frames = Some(f.clone());
        }
        if let Some(t) = &self.tip {
            tip = Some(t.clone());
        }
        let file_name = file_name_of(Path::new(&name));
        let module_name = self
            .module_name
            .clone()
            .unwrap_or_else(|| identifier(&model.name));
        let options = format!("{extras:?}{frames:?}{tip:?}{}", self.load.free_flyer);
        let mut parts: Vec<&[u8]> =
            vec![text.as_bytes(), project_text.as_bytes(), options.as_bytes()];
        // Only when on, so that the modules without derivatives keep their hash.
        if derivatives {
            parts.push(b"derivatives");
        }
        if self.load.snap_right_angles {
            parts.push(b"snap_right_angles");
        }
        let controller = self.controller || identified.is_some();
        if controller {
            parts.push(b"controller");
        }
        if let Some(id) = &identified {
            parts.push(id.text.as_bytes());
        }
        if self.base_wrench {
            if !self.load.free_flyer {
                return Err(Error::new(ErrorKind::Invalid(
                    "the base wrench regressor (--base-wrench, base_wrench) needs a free flyer \
                     (--free-flyer, free_flyer)"
                        .into(),
                )));
            }
            parts.push(b"base_wrench");
        }
        if self.x4 {
            parts.push(b"x4");
        }
        let hash = crate::model::fnv1a(&parts);
        let sel = Selection {
            extras,
            frames: frames.as_deref(),
            tip: tip.as_deref(),
            derivatives,
            controller,
            base_wrench: self.base_wrench,
            x4: self.x4,
            identified: identified.as_ref(),
        };
        let mut g = generate_module(
            &model,
            &file_name,
            &module_name,
            &sel,
            self.max_ops,
            header_line(&file_name, hash, &self.command_line_flags()),
            &name,
        )?;
        g.project_files = project_files;
        Ok(g)
    }

    /// The `figaroh-codegen` options that make this module (files by their names), for
    /// the generated header's "Regenerate with" line; settings the command line has no
    /// flag for (`extras`, `frames`, `tip`, `derivatives(false)` over a project file's
    /// `true`) are said to be there.
    fn command_line_flags(&self) -> String {
        let mut f = Vec::new();
        if let Some(p) = &self.project {
            f.push(format!("--config {}", file_name_of(p)));
        }
        for (on, flag) in [
            (self.load.free_flyer, "--free-flyer"),
            (self.load.mimic == MimicPolicy::Reject, "--reject-mimic"),
            (self.load.snap_right_angles, "--snap-right-angles"),
            (self.derivatives == Some(true), "--derivatives"),
            (self.controller && self.parameters.is_none(), "--controller"),
            (self.base_wrench, "--base-wrench"),
            (self.x4, "--x4"),
        ] {
            if on {
                f.push(flag.to_string());
            }
        }
        if let Some(p) = &self.parameters {
            f.push(format!("--parameters {}", file_name_of(p)));
        }
        if let Some(m) = &self.module_name {
            f.push(format!("--module-name {m}"));
        }
        if self.max_ops != Config::default().max_ops {
            f.push(format!("--max-ops {}", self.max_ops));
        }
        if self.extras.is_some()
            || self.frames.is_some()
            || self.tip.is_some()
            || (self.derivatives == Some(false) && self.project.is_some())
        {
            f.push("(and library settings without a flag)".to_string());
        }
        f.iter().map(|x| format!(" {x}")).collect()
    }
}

/// What the compiler reads from a project file.
struct ProjectView {
    extras: Extras,
    frames: Option<Vec<String>>,
    tip: Option<String>,
    derivatives: bool,
}

impl ProjectView {
    /// FIGAROH's `identification.problem_params` (with FIGAROH's defaults, read by
    /// [`crate::project`] as for `figaroh identify`), `codegen.frames`, and the
    /// kinematic frame (`codegen.kinematic_frame`, else `calibration.tool_frame`).
    fn of(project: &Project) -> Self {
        let f = &project.file;
        // The same columns as `figaroh identify` builds from these flags, except the
        // coupled motors of `has_coupled_wrist`: they need the transmission
        // (`identification.transmission`), which only the runtime reads. Static
        // (gravity-only): `is_static_regressor` without `is_inertia_regressor`.
        let extras = f
            .identification
            .as_ref()
            .and_then(|id| id.problem_params.first())
            .map_or(Extras::default(), |pp| {
                Extras::from_problem(
                    pp.has_friction,
                    pp.has_actuator_inertia,
                    pp.has_joint_offset,
                    pp.is_static_regressor && !pp.is_inertia_regressor,
                )
            });
        let codegen = f.codegen.clone().unwrap_or_default();
        let tip = codegen
            .kinematic_frame
            .or_else(|| f.calibration.as_ref().map(|c| c.tool_frame.clone()));
        ProjectView {
            extras,
            frames: codegen.frames,
            tip,
            derivatives: codegen.derivatives.unwrap_or(false),
        }
    }
}

/// A generated module.
#[derive(Clone, Debug)]
pub struct Generated {
    /// The module's name.
    pub module_name: String,
    /// The module's items (no header, no inner attributes).
    pub items: TokenStream,
    /// Operation counts of every generated function.
    pub functions: Vec<(String, OpCounts)>,
    /// Tracing counters of every generated function.
    pub trace_stats: Vec<(String, Stats)>,
    /// The header line (`@generated ...`).
    pub header: String,
    /// The model it was generated from.
    pub model: Model,
    /// The layout of the regressor.
    pub layout: ParamLayout,
    /// The dynamic base parameters.
    pub base: BaseParams,
    /// The project files read: the one given, then its `extends` chain (for a build
    /// to track).
    pub project_files: Vec<PathBuf>,
}

impl Generated {
    /// The module as a file: header, inner attributes, items, formatted by prettyplease.
    pub fn to_file_string(&self) -> String {
        let items = &self.items;
        let tokens = quote! {
            #![allow(clippy::all, clippy::pedantic, unused_parens)]
            #![forbid(unsafe_code)]
            #items
        };
        let file: syn::File = syn::parse2(tokens).expect("generated tokens parse");
        format!("{}\n{}", self.header, prettyplease::unparse(&file))
    }

    /// The module as `pub mod <name> { ... }` tokens (for the proc macro).
    pub fn to_module_tokens(&self) -> TokenStream {
        let name = Ident::new(&self.module_name, Span::call_site());
        let items = &self.items;
        let doc = &self.header;
        quote! {
            #[doc = #doc]
            #[allow(clippy::all, clippy::pedantic, unused_parens)]
            pub mod #name {
                #![forbid(unsafe_code)]
                #items
            }
        }
    }

    /// A summary of the operation counts, one line per function.
    pub fn report(&self) -> String {
        let mut s = String::new();
        for w in &self.model.warnings {
            s.push_str(&format!("warning: {w}\n"));
        }
        if let Some(n) = self.model.right_angles_note() {
            s.push_str(&format!("note: {n}\n"));
        }
        for ((name, c), (_, t)) in self.functions.iter().zip(&self.trace_stats) {
            s.push_str(&format!(
                "{name}: {c}; the f64 path does {} operations: {} folded at trace time (constants), {} symbolic -> {} nodes ({} reuses by CSE)\n",
                t.requested + t.constants,
                t.constants,
                t.requested,
                t.created,
                t.shared
            ));
        }
        s
    }
}

fn identifier(s: &str) -> String {
    let mut out: String = s
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() {
                c.to_ascii_lowercase()
            } else {
                '_'
            }
        })
        .collect();
    if out.is_empty() || out.starts_with(|c: char| c.is_ascii_digit()) {
        out.insert(0, 'r');
    }
    out
}

fn f64_array(xs: &[f64]) -> TokenStream {
    let ls = xs.iter().map(|&x| {
        if x == f64::MAX {
            quote!(f64::MAX)
        } else if x == -f64::MAX {
            quote!(f64::MIN)
        } else {
            crate::emit::lit(x)
        }
    });
    quote!([#(#ls),*])
}

/// The columns `cols` of the row-major matrix `y` with `n` columns, row-major.
fn columns_of<T: Copy>(y: &[T], n: usize, cols: &[usize]) -> Vec<T> {
    y.chunks_exact(n)
        .flat_map(|row| cols.iter().map(move |&c| row[c]))
        .collect()
}

/// Doc-comment lines `   i. \`e\`` for base-parameter expressions.
fn numbered(exprs: &[String]) -> impl Iterator<Item = String> + '_ {
    exprs
        .iter()
        .enumerate()
        .map(|(i, e)| format!("{i:>4}. `{e}`"))
}

fn usize_array(xs: &[usize]) -> TokenStream {
    let ls = xs.iter().map(|&x| Literal::usize_unsuffixed(x));
    quote!([#(#ls),*])
}

fn str_array(xs: &[String]) -> TokenStream {
    quote!([#(#xs),*])
}

fn generate_module(
    model: &Model,
    file_name: &str,
    module_name: &str,
    sel: &Selection<'_>,
    max_ops: usize,
    header: String,
    source: &str,
) -> Result<Generated, Error> {
    let tip = kinematic_frame(model, sel.tip, source)?;
    let p = Params::of(model, sel.extras);
    let frame_ids = frame_selection(model, sel.frames, source)?;

    let mut out = Emitted::new(max_ops);
    out.regressors(model, &p, sel.base_wrench, sel.x4);
    out.static_base_regressor(model, &p);
    out.torques(model, &p.layout);
    out.frame_placements(model, &frame_ids);
    out.kinematic_regressor(model, tip);
    if sel.derivatives {
        out.base_regressor_vjp(model, &p);
        out.static_base_regressor_vjp(model, &p);
        out.torques_vjp(model, &p.layout);
    }
    if sel.controller {
        out.controller(model, tip, sel.identified);
        out.slotine_li(model, &p);
    }

    let sizes = size_constants(model, file_name, &p, frame_ids.len(), tip);
    let tables = table_constants(model, &p, &frame_ids);
    let items = &out.items;
    let rt = runtime_module();
    let all = quote! { #sizes #tables #items #rt };
    Ok(Generated {
        module_name: module_name.to_string(),
        items: all,
        functions: out.functions,
        trace_stats: out.trace_stats,
        header: match sel.identified {
            Some(id) => format!("{header}\n{}", identified_line(id)),
            None => header,
        },
        model: model.clone(),
        layout: p.layout,
        base: p.base,
        project_files: Vec::new(),
    })
}

/// A frame of the selection that the model does not have.
fn unknown_frame(f: &str, key: &str, source: &str) -> Error {
    Error::new(ErrorKind::Invalid(format!(
        "frame '{f}' (asked for in {key}) is not a link or joint of the URDF"
    )))
    .with_file(source)
}

/// The frame of `kinematic_regressor`: `tip` if given, else the last frame attached to
/// the last joint.
fn kinematic_frame(model: &Model, tip: Option<&str>, source: &str) -> Result<usize, Error> {
    Ok(match tip {
        Some(t) => model
            .frame_index(t)
            .ok_or_else(|| unknown_frame(t, "the kinematic frame", source))?,
        None => {
            let last = model.joints.len().checked_sub(1);
            (0..model.frames.len())
                .rev()
                .find(|&f| model.frames[f].parent_joint == last)
                .unwrap_or(0)
        }
    })
}

/// The frames of `frame_placements`: those of `frames` if given, else every link frame.
fn frame_selection(
    model: &Model,
    frames: Option<&[String]>,
    source: &str,
) -> Result<Vec<usize>, Error> {
    match frames {
        Some(list) => list
            .iter()
            .map(|f| {
                model
                    .frame_index(f)
                    .ok_or_else(|| unknown_frame(f, "codegen.frames", source))
            })
            .collect(),
        None => Ok((0..model.frames.len())
            .filter(|&i| model.frames[i].kind == FrameKind::Body)
            .collect()),
    }
}

/// The regressor's columns, their names and nominal values, and the dynamic and static
/// base parameters.
struct Params {
    layout: ParamLayout,
    /// Pinocchio-style names (`"<joint>:<param>"`).
    names: Vec<String>,
    /// FIGAROH's short names (`Izz1`).
    short: Vec<String>,
    nominal: Vec<f64>,
    base: BaseParams,
    base_static: BaseParams,
    base_expr: Vec<String>,
    static_expr: Vec<String>,
    base_nominal: Vec<f64>,
    static_nominal: Vec<f64>,
}

impl Params {
    fn of(model: &Model, extras: Extras) -> Self {
        let layout = if extras == Extras::default() {
            ParamLayout::pinocchio(model)
        } else {
            ParamLayout::figaroh(model, extras)
        };
        let names = layout.names(model, NameStyle::Pinocchio);
        let short = layout.names(model, NameStyle::Figaroh);
        let nominal = layout.nominal(model, |j, p| match (p, model.joints[j].dynamics) {
            (crate::params::JointParam::Fv, Some((damping, _))) => damping,
            (crate::params::JointParam::Fs, Some((_, friction))) => friction,
            _ => 0.0,
        });
        // Base parameters: the layout's order decides which columns are kept (FIGAROH's
        // rule), the expressions use the short names.
        let base = BaseParams::compute(model, &layout, &BaseParamOptions::default());
        let base_static = BaseParams::compute(
            model,
            &layout,
            &BaseParamOptions {
                kind: RegressorKind::Static,
                ..BaseParamOptions::default()
            },
        );
        Params {
            base_expr: base.expressions(&short),
            static_expr: base_static.expressions(&short),
            base_nominal: base.base_values(&nominal),
            static_nominal: base_static.base_values(&nominal),
            layout,
            names,
            short,
            nominal,
            base,
            base_static,
        }
    }
}

/// `q: &[f64; NQ]`.
fn arg_q(nq: usize) -> Arg {
    Arg {
        name: "q",
        len: nq,
        len_const: "NQ",
    }
}

/// `q`, `v`, `a`.
fn args_qva(nq: usize, nv: usize) -> Vec<Arg> {
    vec![
        arg_q(nq),
        Arg {
            name: "v",
            len: nv,
            len_const: "NV",
        },
        Arg {
            name: "a",
            len: nv,
            len_const: "NV",
        },
    ]
}

/// The regressor of `p.layout` traced in `g` over new inputs `q`, `v`, `a`, the body
/// motions from `pass`.
fn trace_regressor<'g>(g: &'g Graph, model: &Model, p: &Params, pass: ForwardPass) -> Trace<'g> {
    let (q, v, a) = inputs_qva(g, model.nq, model.nv);
    let mut rws = RegressorWorkspace::<Expr>::new(model);
    let mut y = vec![Expr::zero(); model.nv * p.layout.len()];
    regressor_pass_into(
        model, &p.layout, &mut rws, &q, &v, &a, GRAVITY, pass, &mut y,
    );
    Trace { q, v, a, out: y }
}

/// The torques of `layout` traced in `g` over new inputs `q`, `v`, `a`, `params`.
fn trace_torques<'g>(g: &'g Graph, model: &Model, layout: &ParamLayout) -> Trace<'g> {
    let (q, v, a) = inputs_qva(g, model.nq, model.nv);
    let p = inputs(g, "params", layout.len());
    let mut rws = RegressorWorkspace::<Expr>::new(model);
    let mut tau = vec![Expr::zero(); model.nv];
    torques_into(model, layout, &mut rws, &p, &q, &v, &a, GRAVITY, &mut tau);
    Trace { q, v, a, out: tau }
}

/// A traced function of the state: its inputs and its outputs.
struct Trace<'g> {
    q: Vec<Expr<'g>>,
    v: Vec<Expr<'g>>,
    a: Vec<Expr<'g>>,
    out: Vec<Expr<'g>>,
}

impl<'g> Trace<'g> {
    /// `[q; v; a]`, the inputs the derivatives are taken over.
    fn state(&self) -> Vec<Expr<'g>> {
        self.q
            .iter()
            .chain(&self.v)
            .chain(&self.a)
            .copied()
            .collect()
    }
}

/// `params: &[f64; N_PARAMS]`.
fn arg_params(np: usize) -> Arg {
    Arg {
        name: "params",
        len: np,
        len_const: "N_PARAMS",
    }
}

/// The generated functions, in the order emitted, with their counts.
struct Emitted {
    max_ops: usize,
    items: TokenStream,
    functions: Vec<(String, OpCounts)>,
    trace_stats: Vec<(String, Stats)>,
}

impl Emitted {
    fn new(max_ops: usize) -> Self {
        Emitted {
            max_ops,
            items: TokenStream::new(),
            functions: Vec::new(),
            trace_stats: Vec::new(),
        }
    }

    /// Emits `f`, traced in `g`. Each trace has its own graph, which counts its
    /// operations on constants too.
    fn emit(&mut self, f: &Function<'_>, g: &Graph) {
        self.emit_with_twin(f, g, None);
    }

    /// `f` over [`LANES`] states at once (`{name}_x4`, see [`emit_x4`]).
    fn emit_x4(&mut self, f: &Function<'_>, g: &Graph) {
        let (t, c) = emit_x4(g, f, self.max_ops);
        self.items.extend(t);
        self.record(format!("{}_x4", f.name), c, g);
    }

    /// Function `name`'s counts, for the report.
    fn record(&mut self, name: String, c: OpCounts, g: &Graph) {
        self.functions.push((name.clone(), c));
        self.trace_stats.push((name, g.stats()));
    }

    /// [`Self::emit`], and `f`'s dense twin if [`emit_function`] emits it (then with
    /// `f`'s counts, the same arithmetic); returns whether it did.
    fn emit_with_twin(
        &mut self,
        f: &Function<'_>,
        g: &Graph,
        twin: Option<(&Function<'_>, &[usize], &str)>,
    ) -> bool {
        let (t, c, twinned) = emit_function(g, f, self.max_ops, twin);
        self.items.extend(t);
        let dense = twin.filter(|_| twinned).map(|(d, ..)| d);
        for name in std::iter::once(&f.name).chain(dense.map(|d| &d.name)) {
            self.record(name.clone(), c, g);
        }
        twinned
    }

    /// `regressor` (and `base_wrench_regressor` if `wrench`) from one trace, and
    /// `base_regressor` from its own (the classical forward pass); with `x4`, the
    /// non-zeros' and the base regressor over [`LANES`] states too.
    fn regressors(&mut self, model: &Model, p: &Params, wrench: bool, x4: bool) {
        let (nq, nv, np) = (model.nq, model.nv, p.layout.len());
        if x4 {
            let lanes = Literal::usize_unsuffixed(LANES);
            self.items.extend(quote! {
                /// The states each function `*_x4` computes: each `f64` of its arguments
                /// and output becomes `[f64; LANES]`, lane `l` being state `l`.
                pub const LANES: usize = #lanes;
            });
        }
        let g = Graph::new();
        let Trace { q, out: y, .. } = trace_regressor(&g, model, p, ForwardPass::Spatial);
        let f = Function {
            name: "regressor".into(),
            doc: vec![
                "The joint torque regressor `Y(q, v, a)`: `tau = Y * params`, rows = velocity"
                    .into(),
                "coordinates, columns = [`PARAM_NAMES`]. `out` is fully overwritten.".into(),
            ],
            args: args_qva(nq, nv),
            out: Output {
                name: "out",
                dims: vec![(nv, "NV"), (np, "N_PARAMS")],
                values: y.clone(),
            },
        };
        // The non-zero entries' function first: a large (split) dense regressor shares
        // its parts, a small one is emitted on its own (every entry stored once,
        // measured faster).
        if !self.regressor_nonzeros(&g, &f, x4) {
            self.emit(&f, &g);
        }
        // The base regressor from its own trace, with the classical forward pass: fewer
        // operations everywhere (UR10 803 -> 733, TALOS 23 165 -> 22 415) and, built for
        // the CPU, 0.75x the time on the UR10, 0.89x TX40, 0.94x TIAGo, 1.00-1.01x TALOS
        // and Panda (`tools/bench/ab.sh`, docs/benchmarks.md). The full regressors keep
        // the spatial pass: with the classical one the TX40's and TALOS's
        // `regressor_nonzeros` took 1.28x and 1.08x the time.
        let gb = Graph::new();
        let yb = trace_regressor(&gb, model, p, ForwardPass::Classical).out;
        let yb = columns_of(&yb, np, &p.base.independent);
        let mut doc = vec![
            "The base regressor: the columns [`BASE_COLUMNS`] of [`regressor`], so that".into(),
            "`tau = base_regressor * base_params` with the base parameters:".into(),
            String::new(),
        ];
        doc.extend(numbered(&p.base_expr));
        let fb = Function {
            name: "base_regressor".into(),
            doc,
            args: args_qva(nq, nv),
            out: Output {
                name: "out",
                dims: vec![(nv, "NV"), (p.base.rank, "N_BASE")],
                values: yb,
            },
        };
        self.emit(&fb, &gb);
        if x4 {
            self.emit_x4(&fb, &gb);
        }
        if wrench {
            let mut rows = y[..6 * np].to_vec();
            crate::params::root_rows_to_world(&q, np, &mut rows);
            self.items.extend(quote! {
                /// Rows of [`base_wrench_regressor`]: `fx fy fz nx ny nz`.
                pub const N_WRENCH: usize = 6;
            });
            let fw = Function {
                name: "base_wrench_regressor".into(),
                doc: vec![
                    "The free flyer's six rows of [`regressor`] in the world frame, about the world".into(),
                    "origin (rows `fx fy fz nx ny nz`, columns [`PARAM_NAMES`]): `w = out * params` is the".into(),
                    "wrench the root needs, with no actuation there the contacts' (what a force plate".into(),
                    "measures), the root's placement from `q[0..3]` and the unit quaternion `q[3..7]`".into(),
                    "(`[x y z w]`). The joint rows are not computed. `out` is fully overwritten.".into(),
                ],
                args: args_qva(nq, nv),
                out: Output {
                    name: "out",
                    dims: vec![(6, "N_WRENCH"), (np, "N_PARAMS")],
                    values: rows,
                },
            };
            self.emit(&fw, &g);
        }
    }

    /// `regressor_nonzeros`: the structurally non-zero entries of the dense regressor
    /// `dense` in row-major order, and their places `REGRESSOR_NZ`. The regressor of a
    /// tree is sparse (TALOS: 4595 of 22 500 entries): a caller that keeps the pattern
    /// writes a fifth of the dense output and no zeros. If the function is split,
    /// `dense` is emitted with it, sharing its parts; returns whether it was.
    fn regressor_nonzeros(&mut self, g: &Graph, dense: &Function<'_>, x4: bool) -> bool {
        let y = &dense.out.values;
        let np = dense.out.dims[1].0;
        let places: Vec<usize> = (0..y.len())
            .filter(|&k| y[k].as_const() != Some(0.0))
            .collect();
        let nnz = places.len();
        let pairs = places.iter().map(|&k| {
            let (r, c) = (
                Literal::usize_unsuffixed(k / np),
                Literal::usize_unsuffixed(k % np),
            );
            quote!((#r, #c))
        });
        let nnz_lit = Literal::usize_unsuffixed(nnz);
        self.items.extend(quote! {
            /// Structurally non-zero entries of [`regressor`] (at every state).
            pub const REGRESSOR_NNZ: usize = #nnz_lit;
            /// `(row, column)` in [`regressor`] of each entry of [`regressor_nonzeros`],
            /// row-major; every other entry of the regressor is zero at every state.
            pub const REGRESSOR_NZ: [(usize, usize); REGRESSOR_NNZ] = [#(#pairs),*];
        });
        let f = Function {
            name: "regressor_nonzeros".into(),
            doc: vec![
                "The structurally non-zero entries of [`regressor`]: `out[k]` is the entry at"
                    .into(),
                "`REGRESSOR_NZ[k]` (row, column), every other entry being zero; bitwise the same"
                    .into(),
                "values as [`regressor`]. `out` is fully overwritten.".into(),
            ],
            args: dense.args.clone(),
            out: Output {
                name: "out",
                dims: vec![(nnz, "REGRESSOR_NNZ")],
                values: places.iter().map(|&k| y[k]).collect(),
            },
        };
        let twinned = self.emit_with_twin(&f, g, Some((dense, &places, "REGRESSOR_NZ")));
        if x4 {
            self.emit_x4(&f, g);
        }
        twinned
    }

    /// `static_base_regressor`: the regressor at `v = a = 0`, static base columns.
    fn static_base_regressor(&mut self, model: &Model, p: &Params) {
        let (nq, nv, np) = (model.nq, model.nv, p.layout.len());
        let g = Graph::new();
        let q = inputs(&g, "q", nq);
        let z = vec![Expr::zero(); nv];
        let mut rws = RegressorWorkspace::<Expr>::new(model);
        let mut y = vec![Expr::zero(); nv * np];
        regressor_into(model, &p.layout, &mut rws, &q, &z, &z, GRAVITY, &mut y);
        let ys = columns_of(&y, np, &p.base_static.independent);
        let mut doc = vec![
            "The static (gravity-only) base regressor, `v = a = 0`: columns [`STATIC_BASE_COLUMNS`]".into(),
            "of [`regressor`], base parameters:".into(),
            String::new(),
        ];
        doc.extend(numbered(&p.static_expr));
        let f = Function {
            name: "static_base_regressor".into(),
            doc,
            args: vec![arg_q(nq)],
            out: Output {
                name: "out",
                dims: vec![(nv, "NV"), (p.base_static.rank, "N_BASE_STATIC")],
                values: ys,
            },
        };
        self.emit(&f, &g);
    }

    /// `torques`: inverse dynamics with the parameters as inputs.
    fn torques(&mut self, model: &Model, layout: &ParamLayout) {
        let (nq, nv, np) = (model.nq, model.nv, layout.len());
        let g = Graph::new();
        let tau = trace_torques(&g, model, layout).out;
        let mut args = args_qva(nq, nv);
        args.push(arg_params(np));
        let f = Function {
            name: "torques".into(),
            doc: vec![
                "Inverse dynamics with the given parameters (order of [`PARAM_NAMES`]): rigid bodies".into(),
                "by Newton-Euler plus the extra columns. `out` (length `NV`) is overwritten.".into(),
            ],
            args,
            out: Output { name: "out", dims: vec![(nv, "NV")], values: tau },
        };
        self.emit(&f, &g);
    }

    /// `frame_placements`: the world placements of the frames `frame_ids`.
    fn frame_placements(&mut self, model: &Model, frame_ids: &[usize]) {
        let g = Graph::new();
        let q = inputs(&g, "q", model.nq);
        let mut ws = Workspace::<Expr>::new(model);
        forward_kinematics(model, &mut ws, &q);
        let mut vals = Vec::new();
        for &fi in frame_ids {
            let m = frame_placement(model, &ws, fi);
            for r in 0..3 {
                vals.extend_from_slice(&m.rot.0[r]);
                vals.push(m.trans.0[r]);
            }
        }
        let f = Function {
            name: "frame_placements".into(),
            doc: vec![
                "World placements of the frames [`FRAME_NAMES`] at `q`: `out[k]` is `[R | t]` (3 x 4,".into(),
                "row-major), mapping frame coordinates to world coordinates: `p_world = R p + t`.".into(),
            ],
            args: vec![arg_q(model.nq)],
            out: Output { name: "out", dims: vec![(frame_ids.len(), "N_FRAMES"), (3, "THREE"), (4, "FOUR")], values: vals },
        };
        self.emit(&f, &g);
    }

    /// `kinematic_regressor`: the local kinematic regressor of frame `tip`.
    fn kinematic_regressor(&mut self, model: &Model, tip: usize) {
        let g = Graph::new();
        let q = inputs(&g, "q", model.nq);
        let mut ws = Workspace::<Expr>::new(model);
        forward_kinematics(model, &mut ws, &q);
        let mut k = vec![Expr::zero(); 36 * model.joints.len()];
        crate::algo::frame_kinematic_regressor_into(model, &ws, tip, &mut k);
        let f = Function {
            name: "kinematic_regressor".into(),
            doc: vec![
                format!(
                    "The LOCAL kinematic (calibration) regressor of frame `{}` ([`KINEMATIC_FRAME`]): with every",
                    model.frames[tip].name
                ),
                "joint placement perturbed on the right by `exp6(delta_j)`, `delta_j = [dp; dtheta]`, to first".into(),
                "order `log6(M(q)^-1 M_perturbed(q)) = K [delta_1; ...; delta_n]` (Pinocchio's".into(),
                "`computeFrameKinematicRegressor(.., LOCAL)`); rows `[linear; angular]`, column block `6 j`.".into(),
            ],
            args: vec![arg_q(model.nq)],
            out: Output {
                name: "out",
                dims: vec![(6, "SIX"), (6 * model.joints.len(), "N_KINEMATIC_PARAMS")],
                values: k,
            },
        };
        self.emit(&f, &g);
    }
}

/// An algorithm of [`crate::algo`] traced for a controller function: `(model, ws,
/// standard parameters, [q, v, a], kinematic frame, out)`.
type ControllerTrace = for<'g> fn(
    &Model,
    &mut Workspace<Expr<'g>>,
    &[Expr<'g>],
    [&[Expr<'g>]; 3],
    usize,
    &mut [Expr<'g>],
);

/// A controller function: name, doc, inputs (1: `q`, 2: `q v`, 3: `q v a`), output
/// dimensions, algorithm.
type ControllerFunction = (
    &'static str,
    Vec<String>,
    usize,
    Vec<(usize, &'static str)>,
    ControllerTrace,
);

impl Emitted {
    /// The controller functions, with the URDF's standard parameters as constants: the
    /// rigid-body `inverse_dynamics` (no friction, rotor inertia or offsets), `gravity`,
    /// `nonlinear_effects`, `mass_matrix`, `coriolis_matrix` and the LOCAL
    /// `frame_jacobian` of frame `tip`, each traced through `crate::algo`.
    fn controller(&mut self, model: &Model, tip: usize, identified: Option<&Identified>) {
        use crate::algo as a;
        let (nq, nv) = (model.nq, model.nv);
        let std = identified.map_or_else(|| model.std_params(), |id| id.bodies.clone());
        let nominal = match identified {
            None => "The URDF's inertial parameters are constants of this module.",
            Some(_) => "The identification's physically consistent rigid-body parameters are constants of this module.",
        };
        let tip_doc = format!(
            "The LOCAL Jacobian of frame `{}` ([`KINEMATIC_FRAME`]): its spatial velocity",
            model.frames[tip].name
        );
        let functions: [ControllerFunction; 6] = [
            (
                "inverse_dynamics",
                vec!["Rigid-body inverse dynamics `tau = M(q) a + C(q, v) v + g(q)` (Newton-Euler).".into(), nominal.into()],
                3,
                vec![(nv, "NV")],
                |m, ws, p, [q, v, acc], _, out| a::rnea_into(m, ws, p, q, v, acc, GRAVITY, out),
            ),
            (
                "gravity",
                vec!["The gravity torques `g(q)` (9.81 m/s^2 along -z of the world).".into(), nominal.into()],
                1,
                vec![(nv, "NV")],
                |m, ws, p, [q, _, _], _, out| a::gravity_into(m, ws, p, q, out),
            ),
            (
                "nonlinear_effects",
                vec!["`h(q, v) = C(q, v) v + g(q)`: Coriolis, centrifugal and gravity torques.".into(), nominal.into()],
                2,
                vec![(nv, "NV")],
                |m, ws, p, [q, v, _], _, out| a::nonlinear_effects_into(m, ws, p, q, v, out),
            ),
            (
                "mass_matrix",
                vec!["The joint-space inertia matrix `M(q)` (symmetric; `out[i][j]`).".into(), nominal.into()],
                1,
                vec![(nv, "NV"), (nv, "NV")],
                |m, ws, p, [q, _, _], _, out| a::mass_matrix_into(m, ws, p, q, out),
            ),
            (
                "coriolis_matrix",
                vec![
                    "The Coriolis matrix `C(q, v)`: `C v + g = h`, `dM/dt - 2 C` skew-symmetric".into(),
                    "(Pinocchio's `computeCoriolisMatrix`).".into(),
                    nominal.into(),
                ],
                2,
                vec![(nv, "NV"), (nv, "NV")],
                |m, ws, p, [q, v, _], _, out| a::coriolis_matrix_into(m, ws, p, q, v, out),
            ),
            (
                "frame_jacobian",
                vec![
                    tip_doc,
                    "`[v; w]` in its own frame is `out * v` (Pinocchio's `computeFrameJacobian(.., LOCAL)`).".into(),
                ],
                1,
                vec![(6, "SIX"), (nv, "NV")],
                |m, ws, _, [q, _, _], tip, out| a::frame_jacobian_into(m, ws, q, tip, out),
            ),
        ];
        for (name, doc, n_inputs, dims, trace) in functions {
            if let Some(id) = identified {
                if self.identified_function(model, id, name) {
                    continue;
                }
            }
            let g = Graph::new();
            let (q, v, acc) = inputs_qva(&g, nq, nv);
            let params: Vec<Expr> = std.iter().map(|&c| Expr::from_f64(c)).collect();
            let mut ws = Workspace::<Expr>::new(model);
            let mut out = vec![Expr::zero(); dims.iter().map(|d| d.0).product()];
            trace(model, &mut ws, &params, [&q, &v, &acc], tip, &mut out);
            let f = Function {
                name: name.into(),
                doc,
                args: args_qva(nq, nv)[..n_inputs].to_vec(),
                out: Output {
                    name: "out",
                    dims,
                    values: out,
                },
            };
            self.emit(&f, &g);
        }
        // The articulated-body algorithm, on the URDF's bodies only: an identification's
        // rotor inertias of coupled motors tie joints of different branches, which no
        // tree recursion carries.
        if identified.is_none() {
            let g = Graph::new();
            let q = inputs(&g, "q", nq);
            let v = inputs(&g, "v", nv);
            let tau = inputs(&g, "tau", nv);
            let params: Vec<Expr> = std.iter().map(|&c| Expr::from_f64(c)).collect();
            let mut ws = Workspace::<Expr>::new(model);
            let mut out = vec![Expr::zero(); nv];
            a::aba_into(model, &mut ws, &params, &q, &v, &tau, &mut out);
            let mut args = args_qva(nq, nv)[..2].to_vec();
            args.push(Arg {
                name: "tau",
                len: nv,
                len_const: "NV",
            });
            let f = Function {
                name: "forward_dynamics".into(),
                doc: vec![
                    "Forward dynamics by the articulated-body algorithm (Pinocchio's `aba`): the accelerations".into(),
                    "`out` with `M(q) out + h(q, v) = tau`. Not finite where `M` is singular (a moving body".into(),
                    "without inertia).".into(),
                    nominal.into(),
                ],
                args,
                out: Output { name: "out", dims: vec![(nv, "NV")], values: out },
            };
            self.emit(&f, &g);
        }
    }
}

impl Emitted {
    /// The controller functions that differ for an identified model, emitted here
    /// (`true`), else `false` (the caller traces them from the identified bodies):
    /// `inverse_dynamics` from the base parameters; `gravity` and `nonlinear_effects`
    /// through the identification's layout with its physically consistent standard
    /// parameters (offsets, friction and coupled motors included); `mass_matrix` the
    /// bodies' plus the rotor inertias (`Ia` on the diagonal, `Iam c_r c_k` between the
    /// joints of a coupled motor).
    fn identified_function(&mut self, model: &Model, id: &Identified, name: &str) -> bool {
        let (nq, nv) = (model.nq, model.nv);
        let extras_doc = "The identification's physically consistent parameters are constants of this module (rigid".to_string();
        match name {
            "inverse_dynamics" => self.identified_inverse_dynamics(model, id),
            "gravity" | "nonlinear_effects" => {
                let g = Graph::new();
                let q = inputs(&g, "q", nq);
                let v = inputs(&g, "v", nv);
                let z = vec![Expr::zero(); nv];
                let p: Vec<Expr> = id.standard.iter().map(|&c| Expr::from_f64(c)).collect();
                let mut rws = RegressorWorkspace::<Expr>::new(model);
                let mut tau = vec![Expr::zero(); nv];
                let vv = if name == "gravity" { &z } else { &v };
                torques_into(
                    model, &id.layout, &mut rws, &p, &q, vv, &z, GRAVITY, &mut tau,
                );
                let (n_in, first) = if name == "gravity" {
                    (1, "The torques that hold the identified robot still at `q`: gravity and the torque offsets.")
                } else {
                    (2, "`h(q, v)`: Coriolis, centrifugal and gravity torques, friction and offsets, as identified.")
                };
                let f = Function {
                    name: name.into(),
                    doc: vec![
                        first.into(),
                        extras_doc,
                        "bodies, friction, offsets and coupled motors).".into(),
                    ],
                    args: args_qva(nq, nv)[..n_in].to_vec(),
                    out: Output {
                        name: "out",
                        dims: vec![(nv, "NV")],
                        values: tau,
                    },
                };
                self.emit(&f, &g);
            }
            "mass_matrix" => {
                let g = Graph::new();
                let q = inputs(&g, "q", nq);
                let p: Vec<Expr> = id.bodies.iter().map(|&c| Expr::from_f64(c)).collect();
                let mut ws = Workspace::<Expr>::new(model);
                let mut m = vec![Expr::zero(); nv * nv];
                crate::algo::mass_matrix_into(model, &mut ws, &p, &q, &mut m);
                for (c, col) in id.layout.columns.iter().enumerate() {
                    let x = id.standard[c];
                    match col {
                        Column::Joint {
                            joint,
                            param: JointParam::Ia,
                        } => {
                            let r = model.joints[*joint].idx_v;
                            m[r * nv + r] = m[r * nv + r] + Expr::from_f64(x);
                        }
                        Column::Motor {
                            motor,
                            param: MotorParam::Ia,
                        } => {
                            let joints = &id.layout.motors[*motor].joints;
                            for &(jr, cr) in joints {
                                for &(jk, ck) in joints {
                                    if jr != jk {
                                        let (r, k) =
                                            (model.joints[jr].idx_v, model.joints[jk].idx_v);
                                        m[r * nv + k] = m[r * nv + k] + Expr::from_f64(x * cr * ck);
                                    }
                                }
                            }
                        }
                        _ => {}
                    }
                }
                let f = Function {
                    name: "mass_matrix".into(),
                    doc: vec![
                        "The joint-space inertia matrix `M(q)` of the identified robot (symmetric; `out[i][j]`): the".into(),
                        "bodies' (composite-rigid-body algorithm) plus the rotor inertias `Ia` on the diagonal and,".into(),
                        "between the joints of a coupled motor, `Iam c_r c_k`.".into(),
                        extras_doc,
                        "bodies, rotor inertias).".into(),
                    ],
                    args: vec![arg_q(nq)],
                    out: Output { name: "out", dims: vec![(nv, "NV"), (nv, "NV")], values: m },
                };
                self.emit(&f, &g);
            }
            _ => return false,
        }
        true
    }

    /// `inverse_dynamics` of the identified model, `Y_b beta` for its base parameters
    /// `beta`: the layout's Newton-Euler torques (linear in the parameters) with `beta`
    /// at the base columns and 0 at the others, which is `Y_b beta + Y_d 0`; cheaper than
    /// tracing the regressor and summing its columns (TX40: 728 flops, `base_regressor` alone 1067).
    fn identified_inverse_dynamics(&mut self, model: &Model, id: &Identified) {
        let (nq, nv, np) = (model.nq, model.nv, id.layout.len());
        let g = Graph::new();
        let (q, v, a) = inputs_qva(&g, nq, nv);
        let mut theta = vec![Expr::zero(); np];
        for &(c, beta) in &id.base {
            theta[c] = Expr::from_f64(beta);
        }
        let mut rws = RegressorWorkspace::<Expr>::new(model);
        let mut tau = vec![Expr::zero(); nv];
        torques_into(
            model, &id.layout, &mut rws, &theta, &q, &v, &a, GRAVITY, &mut tau,
        );
        let f = Function {
            name: "inverse_dynamics".into(),
            doc: vec![
                "Inverse dynamics of the identified robot: the identification's base regressor times its".into(),
                format!(
                    "{} base parameters (rigid bodies, and the friction, rotor inertia, offsets and coupled",
                    id.base.len()
                ),
                "motors it identified), the values folded in as constants (see the file's header).".into(),
            ],
            args: args_qva(nq, nv),
            out: Output { name: "out", dims: vec![(nv, "NV")], values: tau },
        };
        self.emit(&f, &g);
    }
}

impl Emitted {
    /// `slotine_li_regressor` and `slotine_li_base_regressor` (one trace), for a layout
    /// of rigid-body columns only (with extras nothing is emitted: their Slotine-Li form,
    /// which of `v` and `v_r` friction multiplies, is a choice not made yet).
    fn slotine_li(&mut self, model: &Model, p: &Params) {
        let (nq, nv, np) = (model.nq, model.nv, p.layout.len());
        let pin: Option<Vec<usize>> = p
            .layout
            .columns
            .iter()
            .map(|c| match c {
                Column::Std { body, param } => crate::params::StdParam::PINOCCHIO
                    .iter()
                    .position(|x| x == param)
                    .map(|k| 10 * body + k),
                _ => None,
            })
            .collect();
        let Some(pin) = pin else { return };
        let g = Graph::new();
        let q = inputs(&g, "q", nq);
        let v = inputs(&g, "v", nv);
        let vr = inputs(&g, "v_ref", nv);
        let ar = inputs(&g, "a_ref", nv);
        let mut ws = Workspace::<Expr>::new(model);
        let nstd = 10 * model.n_bodies();
        let mut y = vec![Expr::zero(); nv * nstd];
        crate::algo::slotine_li_regressor_into(model, &mut ws, &q, &v, &vr, &ar, GRAVITY, &mut y);
        let yl: Vec<Expr> = (0..nv)
            .flat_map(|r| pin.iter().map(move |&c| (r, c)))
            .map(|(r, c)| y[r * nstd + c])
            .collect();
        let arg = |name: &'static str| Arg {
            name,
            len: nv,
            len_const: "NV",
        };
        let args = vec![arg_q(nq), arg("v"), arg("v_ref"), arg("a_ref")];
        let f = Function {
            name: "slotine_li_regressor".into(),
            doc: vec![
                "The Slotine-Li regressor (adaptive control): `Y(q, v, v_ref, a_ref) * params = M(q) a_ref +".into(),
                "C(q, v) v_ref + g(q)` with [`coriolis_matrix`]'s `C` (`dM/dt - 2C` skew); columns [`PARAM_NAMES`].".into(),
                "At `v_ref = v`, `a_ref = a` it is [`regressor`].".into(),
            ],
            args: args.clone(),
            out: Output { name: "out", dims: vec![(nv, "NV"), (np, "N_PARAMS")], values: yl.clone() },
        };
        self.emit(&f, &g);
        let fb = Function {
            name: "slotine_li_base_regressor".into(),
            doc: vec![
                "The columns [`BASE_COLUMNS`] of [`slotine_li_regressor`]: `tau = Y_b * base_params`, the".into(),
                "base parameters of [`base_regressor`] (what an adaptive law estimates).".into(),
            ],
            args,
            out: Output {
                name: "out",
                dims: vec![(nv, "NV"), (p.base.rank, "N_BASE")],
                values: columns_of(&yl, np, &p.base.independent),
            },
        };
        self.emit(&fb, &g);
    }
}

/// The derivative functions' doc lines on their output.
const VJP_OUT_DOC: &str =
    "`out` (length [`N_STATE`]) is `[d/dq; d/dv; d/da]`, overwritten. Reverse mode on the traced";

impl Emitted {
    /// The derivatives' size constants (emitted once, with the first of them).
    fn derivative_constants(&mut self, model: &Model, p: &Params) {
        let ns = Literal::usize_unsuffixed(model.nq + 2 * model.nv);
        let nbe = Literal::usize_unsuffixed(model.nv * p.base.rank);
        let nse = Literal::usize_unsuffixed(model.nv * p.base_static.rank);
        self.items.extend(quote! {
            /// Length of the derivatives with respect to the state `[q; v; a]`: `NQ + 2 NV`.
            pub const N_STATE: usize = #ns;
            /// Entries of [`base_regressor`] (`NV * N_BASE`, row-major).
            pub const N_BASE_ENTRIES: usize = #nbe;
            /// Entries of [`static_base_regressor`] (`NV * N_BASE_STATIC`, row-major).
            pub const N_BASE_STATIC_ENTRIES: usize = #nse;
        });
    }

    /// `base_regressor_vjp`: the gradient of `sum ybar_ij Yb_ij` over `[q; v; a]`.
    fn base_regressor_vjp(&mut self, model: &Model, p: &Params) {
        self.derivative_constants(model, p);
        let (nq, nv, np) = (model.nq, model.nv, p.layout.len());
        let g = Graph::new();
        let t = trace_regressor(&g, model, p, ForwardPass::Spatial);
        let yb = columns_of(&t.out, np, &p.base.independent);
        let ybar = inputs(&g, "ybar", yb.len());
        let grad = crate::ir::vjp(&g, &yb, &ybar, &t.state());
        let mut args = args_qva(nq, nv);
        args.push(Arg {
            name: "ybar",
            len: yb.len(),
            len_const: "N_BASE_ENTRIES",
        });
        let f = Function {
            name: "base_regressor_vjp".into(),
            doc: vec![
                "The vector-Jacobian product of [`base_regressor`]: the gradient of".into(),
                "`sum_ij ybar[i * N_BASE + j] * base_regressor(q, v, a)[i][j]` with respect to `q`, `v`, `a`.".into(),
                VJP_OUT_DOC.into(),
                "graph (one adjoint pass), exact to rounding.".into(),
            ],
            args,
            out: Output {
                name: "out",
                dims: vec![(nq + 2 * nv, "N_STATE")],
                values: grad,
            },
        };
        self.emit(&f, &g);
    }

    /// `static_base_regressor_vjp`: the gradient over `q` of `sum ybar_ij Ys_ij`.
    fn static_base_regressor_vjp(&mut self, model: &Model, p: &Params) {
        let (nq, nv, np) = (model.nq, model.nv, p.layout.len());
        let g = Graph::new();
        let q = inputs(&g, "q", nq);
        let z = vec![Expr::zero(); nv];
        let mut rws = RegressorWorkspace::<Expr>::new(model);
        let mut y = vec![Expr::zero(); nv * np];
        regressor_into(model, &p.layout, &mut rws, &q, &z, &z, GRAVITY, &mut y);
        let ys = columns_of(&y, np, &p.base_static.independent);
        let ybar = inputs(&g, "ybar", ys.len());
        let grad = crate::ir::vjp(&g, &ys, &ybar, &q);
        let f = Function {
            name: "static_base_regressor_vjp".into(),
            doc: vec![
                "The vector-Jacobian product of [`static_base_regressor`]: the gradient over `q` of".into(),
                "`sum_ij ybar[i * N_BASE_STATIC + j] * static_base_regressor(q)[i][j]`. `out` (length `NQ`)".into(),
                "is overwritten. Reverse mode on the traced graph, exact to rounding.".into(),
            ],
            args: vec![
                arg_q(nq),
                Arg {
                    name: "ybar",
                    len: ys.len(),
                    len_const: "N_BASE_STATIC_ENTRIES",
                },
            ],
            out: Output {
                name: "out",
                dims: vec![(nq, "NQ")],
                values: grad,
            },
        };
        self.emit(&f, &g);
    }

    /// `torques_vjp`: the gradient of `taubar . torques` over `[q; v; a]`.
    fn torques_vjp(&mut self, model: &Model, layout: &ParamLayout) {
        let (nq, nv, np) = (model.nq, model.nv, layout.len());
        let g = Graph::new();
        let t = trace_torques(&g, model, layout);
        let taubar = inputs(&g, "taubar", nv);
        let grad = crate::ir::vjp(&g, &t.out, &taubar, &t.state());
        let mut args = args_qva(nq, nv);
        args.push(arg_params(np));
        args.push(Arg {
            name: "taubar",
            len: nv,
            len_const: "NV",
        });
        let f = Function {
            name: "torques_vjp".into(),
            doc: vec![
                "The vector-Jacobian product of [`torques`]: the gradient of `sum_i taubar[i] * tau[i]` with".into(),
                "respect to `q`, `v`, `a` at the given parameters (for torque limits in a motion design).".into(),
                VJP_OUT_DOC.into(),
                "graph (one adjoint pass), exact to rounding.".into(),
            ],
            args,
            out: Output {
                name: "out",
                dims: vec![(nq + 2 * nv, "N_STATE")],
                values: grad,
            },
        };
        self.emit(&f, &g);
    }
}

/// The module's doc and its size constants (`ROBOT` to `FOUR`).
fn size_constants(
    model: &Model,
    file_name: &str,
    p: &Params,
    n_frames: usize,
    tip: usize,
) -> TokenStream {
    let (nq, nv, np) = (model.nq, model.nv, p.layout.len());
    let tip_name = &model.frames[tip].name;
    let robot = &model.name;
    let (nj, nb, nbs, nf) = (
        Literal::usize_unsuffixed(model.joints.len()),
        Literal::usize_unsuffixed(p.base.rank),
        Literal::usize_unsuffixed(p.base_static.rank),
        Literal::usize_unsuffixed(n_frames),
    );
    let (nq_l, nv_l, np_l) = (
        Literal::usize_unsuffixed(nq),
        Literal::usize_unsuffixed(nv),
        Literal::usize_unsuffixed(np),
    );
    let fingerprint = Literal::u64_unsuffixed(model.fingerprint());
    let mut module_doc = format!(
        "The model of robot `{robot}`, generated from `{file_name}`: {} joints, {} bodies, {np} parameters ({} base, {} static base), {} frames.",
        model.joints.len(),
        model.n_bodies(),
        p.base.rank,
        p.base_static.rank,
        n_frames
    );
    for w in &model.warnings {
        module_doc.push_str(&format!("\n\nLoading the URDF: {w}."));
    }
    quote! {
        #![doc = #module_doc]
        /// The URDF robot name.
        pub const ROBOT: &str = #robot;
        /// The fingerprint of the model this module was traced from
        /// (`figaroh_codegen::Model::fingerprint`): the runtime uses this module for a
        /// robot it loads only when the fingerprints agree.
        pub const MODEL_FINGERPRINT: u64 = #fingerprint;
        /// Configuration size.
        pub const NQ: usize = #nq_l;
        /// Velocity size (rows of the regressors).
        pub const NV: usize = #nv_l;
        /// Number of moving joints.
        pub const N_JOINTS: usize = #nj;
        /// Number of parameters (columns of [`regressor`]).
        pub const N_PARAMS: usize = #np_l;
        /// Number of base parameters (columns of [`base_regressor`]).
        pub const N_BASE: usize = #nb;
        /// Number of static base parameters (columns of [`static_base_regressor`]).
        pub const N_BASE_STATIC: usize = #nbs;
        /// Number of frames of [`frame_placements`].
        pub const N_FRAMES: usize = #nf;
        /// Columns of [`kinematic_regressor`]: 6 per joint.
        pub const N_KINEMATIC_PARAMS: usize = 6 * N_JOINTS;
        /// The frame of [`kinematic_regressor`].
        pub const KINEMATIC_FRAME: &str = #tip_name;
        const SIX: usize = 6;
        const THREE: usize = 3;
        const FOUR: usize = 4;
    }
}

/// The joints' position, velocity and effort limits, over `q` (positions) and `v`.
fn joint_limits(model: &Model) -> [Vec<f64>; 4] {
    let mut lower = vec![0.0; model.nq];
    let mut upper = vec![0.0; model.nq];
    let mut vel = vec![0.0; model.nv];
    let mut eff = vec![0.0; model.nv];
    for j in &model.joints {
        lower[j.idx_q..j.idx_q + j.nq()].copy_from_slice(&j.limits.lower);
        upper[j.idx_q..j.idx_q + j.nq()].copy_from_slice(&j.limits.upper);
        vel[j.idx_v..j.idx_v + j.nv()].copy_from_slice(&j.limits.velocity);
        eff[j.idx_v..j.idx_v + j.nv()].copy_from_slice(&j.limits.effort);
    }
    [lower, upper, vel, eff]
}

/// The module's tables (`JOINT_NAMES` to `FRAME_NAMES`) and the `Placement` type.
fn table_constants(model: &Model, p: &Params, frame_ids: &[usize]) -> TokenStream {
    let joint_names: Vec<String> = model.joints.iter().map(|j| j.name.clone()).collect();
    let idx_q: Vec<usize> = model.joints.iter().map(|j| j.idx_q).collect();
    let idx_v: Vec<usize> = model.joints.iter().map(|j| j.idx_v).collect();
    let frame_names: Vec<String> = frame_ids
        .iter()
        .map(|&i| model.frames[i].name.clone())
        .collect();
    let (jn, iq, iv) = (
        str_array(&joint_names),
        usize_array(&idx_q),
        usize_array(&idx_v),
    );
    let [lo, up, ve, ef] = joint_limits(model).map(|l| f64_array(&l));
    let (pn, ps, pv) = (
        str_array(&p.names),
        str_array(&p.short),
        f64_array(&p.nominal),
    );
    let (bc, be, bv) = (
        usize_array(&p.base.independent),
        str_array(&p.base_expr),
        f64_array(&p.base_nominal),
    );
    let (sc, se, sv) = (
        usize_array(&p.base_static.independent),
        str_array(&p.static_expr),
        f64_array(&p.static_nominal),
    );
    let fnames = str_array(&frame_names);
    quote! {
        /// Joint names, in Pinocchio order.
        pub const JOINT_NAMES: [&str; N_JOINTS] = #jn;
        /// Offset of each joint's coordinates in `q`.
        pub const JOINT_IDX_Q: [usize; N_JOINTS] = #iq;
        /// Offset of each joint's coordinates in `v`, `a` and the regressor rows.
        pub const JOINT_IDX_V: [usize; N_JOINTS] = #iv;
        /// Lower position limits (URDF; `f64::MIN` = unbounded).
        pub const LOWER_POSITION_LIMIT: [f64; NQ] = #lo;
        /// Upper position limits (URDF; `f64::MAX` = unbounded).
        pub const UPPER_POSITION_LIMIT: [f64; NQ] = #up;
        /// Velocity limits (URDF).
        pub const VELOCITY_LIMIT: [f64; NV] = #ve;
        /// Effort limits (URDF).
        pub const EFFORT_LIMIT: [f64; NV] = #ef;
        /// Parameter names: `"<joint>:<param>"` (`m`, `mc_x`, ..., `Izz`, `Ia`, `fv`, `fs`, `off`).
        pub const PARAM_NAMES: [&str; N_PARAMS] = #pn;
        /// Short parameter names as FIGAROH writes them (`Izz1`, `fv2`, ...).
        pub const PARAM_SHORT_NAMES: [&str; N_PARAMS] = #ps;
        /// Nominal parameter values (URDF inertias; friction from `<dynamics>`, else 0).
        pub const NOMINAL_PARAMS: [f64; N_PARAMS] = #pv;
        /// The columns of [`regressor`] kept by [`base_regressor`].
        pub const BASE_COLUMNS: [usize; N_BASE] = #bc;
        /// The base parameters as combinations of the parameters (short names).
        pub const BASE_PARAM_EXPRESSIONS: [&str; N_BASE] = #be;
        /// Nominal values of the base parameters.
        pub const NOMINAL_BASE_PARAMS: [f64; N_BASE] = #bv;
        /// The columns of [`regressor`] kept by [`static_base_regressor`].
        pub const STATIC_BASE_COLUMNS: [usize; N_BASE_STATIC] = #sc;
        /// The static base parameters (short names).
        pub const STATIC_BASE_PARAM_EXPRESSIONS: [&str; N_BASE_STATIC] = #se;
        /// Nominal values of the static base parameters.
        pub const NOMINAL_STATIC_BASE_PARAMS: [f64; N_BASE_STATIC] = #sv;
        /// Frames of [`frame_placements`].
        pub const FRAME_NAMES: [&str; N_FRAMES] = #fnames;
        /// A placement `[R | t]`: 3 rows of `[r0, r1, r2, t]`.
        pub type Placement = [[f64; 4]; 3];
    }
}

/// The last component of `p` (the whole of it when it has none), as the generated
/// header names files.
fn file_name_of(p: &Path) -> String {
    p.file_name()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| p.display().to_string())
}

/// The generated file's first lines: what made it, from what (with the input hash), and
/// the command with the options (`flags`, [`Config::command_line_flags`]) that remakes it.
fn header_line(file_name: &str, hash: u64, flags: &str) -> String {
    format!(
        "// @generated by figaroh-codegen {} from {file_name} (input hash {hash:016x}) -- do not edit.\n// Regenerate with: figaroh-codegen {file_name}{flags} -o <this file> (see generated/README.md).",
        env!("CARGO_PKG_VERSION")
    )
}

/// The header's line on the identified parameters a module carries.
fn identified_line(id: &Identified) -> String {
    // The file's last three path components: enough to find it, the same on every machine.
    let parts: Vec<String> = id
        .path
        .components()
        .map(|c| c.as_os_str().to_string_lossy().into_owned())
        .collect();
    let shown = parts[parts.len().saturating_sub(3)..].join("/");
    format!(
        "// Identified parameters folded in (--parameters): {shown} (hash {:016x}; solver {}, status {}; {} base parameters, {} standard parameters).",
        crate::model::fnv1a(&[id.text.as_bytes()]),
        id.solver,
        id.status,
        id.base.len(),
        id.layout.len()
    )
}

/// `n` graph inputs named `name[i]`.
fn inputs<'g>(g: &'g Graph, name: &str, n: usize) -> Vec<Expr<'g>> {
    (0..n).map(|i| g.input(format!("{name}[{i}]"))).collect()
}

fn inputs_qva(g: &Graph, nq: usize, nv: usize) -> (Vec<Expr<'_>>, Vec<Expr<'_>>, Vec<Expr<'_>>) {
    let q = inputs(g, "q", nq);
    let v = inputs(g, "v", nv);
    let a = inputs(g, "a", nv);
    (q, v, a)
}
