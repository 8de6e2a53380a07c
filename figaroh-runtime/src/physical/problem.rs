//! The convex program and its solution.

use super::inertia::{min_pseudo_inertia_eigenvalue, PSEUDO_COEFF};
use super::psd::{packed_index, packed_len, packed_scale};
use super::PhysicalError;
use crate::solve::{LsProblem, Validation};
use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};
use figaroh_codegen::base_params::BaseParams;
use figaroh_codegen::model::Inertia;
use figaroh_codegen::model::StdParams as Params;
use figaroh_codegen::params::{Column, JointParam, ParamLayout, StdParam};
use figaroh_codegen::sampling::Rng;
use figaroh_codegen::Model;
use nalgebra::{DMatrix, DVector, Matrix4};
use std::time::Instant;

/// How each body is kept physical.
#[derive(Debug, Clone, PartialEq)]
pub enum Formulation {
    /// The exact condition: every body's 4x4 pseudo-inertia is positive semidefinite
    /// (a linear matrix inequality, clarabel's PSD cone).
    PseudoInertia,
    /// FIGAROH's formulation (paper eq. 11, `calculate_standard_parameters`):
    /// `v^T I v >= epsilon` for `directions` random unit vectors `v` (`I` the
    /// rotational inertia about the joint origin) and `m >= 0`, for the bodies whose
    /// reference mass is not zero (FIGAROH leaves massless bodies unconstrained). A
    /// quadratic program: necessary, not sufficient, for a physical body. (FIGAROH's
    /// code writes `v^T I v >= -epsilon` with `epsilon = 0.001`, the paper `> epsilon`;
    /// here the paper's sign.)
    Sampled {
        /// Number of random unit directions per body (FIGAROH: 2000).
        directions: usize,
        /// Lower bound of `v^T I v` (kg m^2).
        epsilon: f64,
        /// Seed of the directions.
        seed: u64,
    },
}

/// What decides the directions the data do not: the prior around the reference
/// (nominal, URDF) parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum Prior {
    /// `weight * sum_b D(J_b || J_b,ref)` over the bodies, `D` the log-det (entropic,
    /// Bregman) divergence of the pseudo-inertias, `-log det(J_ref^-1 J) +
    /// tr(J_ref^-1 J) - 4` (Lee & Wensing, "Geometric robot dynamic identification: a
    /// convex programming approach", T-RO 2020): invariant to the body's frame and
    /// units, infinite on the boundary of the physical set, so every body stays
    /// strictly inside it (no rods, plates or point masses). The columns of no body
    /// (friction, rotor inertias, offsets) keep the Euclidean pull `alpha`. With
    /// [`Formulation::Sampled`] it is not available (the Euclidean pull is used).
    Entropic {
        /// `gamma` (> 0), per body, against the WLS-weighted data term (a chi-square).
        weight: f64,
    },
    /// `alpha ||phi - phi_ref||^2` on every column (the pull of the first version).
    Euclidean,
}

/// Options of [`solve_physical`].
#[derive(Debug, Clone)]
pub struct PhysicalOptions {
    /// The body constraints.
    pub formulation: Formulation,
    /// The prior (default: entropic, weight [`DEFAULT_ENTROPIC_WEIGHT`]).
    pub prior: Prior,
    /// Per body (index = joint), the ellipsoid its mass must lie in
    /// (`tr(J Q) >= 0`, [`super::Ellipsoid`]); `None` or missing: none.
    pub ellipsoids: Vec<Option<super::Ellipsoid>>,
    /// Weight of the prior `alpha ||phi - phi_ref||^2` (> 0). With WLS row weights
    /// (torques divided by each joint's noise level) the data term is a chi-square and
    /// `alpha = 1 / s^2` is a Gaussian prior of standard deviation `s` (in each
    /// parameter's unit) around the reference: it decides the directions the data do
    /// not determine and should be small against the data for the others.
    pub alpha: f64,
    /// One weight per joint for its rows (WLS: `1 / sigma_j`); `None`: all 1.
    pub weights: Option<Vec<f64>>,
    /// Per body (index = joint), `Some((lo, hi))`: `lo <= m <= hi` (kg). Empty or
    /// shorter than the number of bodies: no bound for the others.
    pub mass_bounds: Vec<Option<(f64, f64)>>,
    /// The total mass of the bodies of the layout, when known (kg).
    pub total_mass: Option<f64>,
    /// Pairs of bodies (indices = joints) of equal mass (mirrored segments).
    pub equal_masses: Vec<(usize, usize)>,
    /// Per body, `Some((lo, hi))`: `lo <= c <= hi` componentwise for the centre of mass
    /// `c = h / m` in the joint frame (m), written `m lo <= h <= m hi`.
    pub com_bounds: Vec<Option<([f64; 3], [f64; 3])>>,
    /// `Ia >= 0`, `fv >= 0`, `fs >= 0` for every such column of the layout (coupled
    /// motors' too).
    pub nonneg_joint_params: bool,
    /// A constraint is reported active when its slack is below this (in the units of
    /// the constraint, rows normalised to unit coefficient norm), or for a
    /// pseudo-inertia, its smallest eigenvalue below this times its largest.
    pub active_tolerance: f64,
}

impl Default for PhysicalOptions {
    fn default() -> Self {
        PhysicalOptions {
            formulation: Formulation::PseudoInertia,
            prior: Prior::Entropic {
                weight: DEFAULT_ENTROPIC_WEIGHT,
            },
            ellipsoids: Vec::new(),
            alpha: 1e-4,
            weights: None,
            mass_bounds: Vec::new(),
            total_mass: None,
            equal_masses: Vec::new(),
            com_bounds: Vec::new(),
            nonneg_joint_params: true,
            active_tolerance: 1e-6,
        }
    }
}

/// The default weight of the entropic prior (see [`Prior::Entropic`]).
pub const DEFAULT_ENTROPIC_WEIGHT: f64 = 0.1;

/// A body is reported plausible when its mass is at least this times the URDF's, its
/// largest principal moment at least this times `m r^2` (`r` the smallest semi-axis of
/// its ellipsoid), its smallest principal moment at least this times its largest and
/// `I1 + I2 >= (1 + PLAUSIBLE_MARGIN) I3` for its principal moments (and its centre of
/// mass is inside its ellipsoid).
pub const PLAUSIBLE_MARGIN: f64 = 1e-3;

/// The outcome of the solve.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum PhysicalStatus {
    /// Solved to full accuracy (clarabel's gap and residuals below `1e-10`).
    Solved,
    /// Solved to a reduced accuracy (relative gap and residuals below `1e-8` instead
    /// of `1e-10`); `phi` is still physical (read off the PSD slack).
    AlmostSolved,
    /// The constraints admit no parameter vector (e.g. a total mass outside the sum of
    /// the mass bounds).
    Infeasible,
    /// clarabel stopped without a solution (iterations, numerical trouble); `phi` is
    /// its last iterate.
    Failed,
}

/// One constraint of the program at the solution.
#[derive(Debug, Clone, PartialEq)]
pub struct ConstraintReport {
    /// What it is, e.g. `mass_lower[joint2]`, `com_x_upper[joint3]`, `fv1 >= 0`,
    /// `pseudo_inertia[joint4] psd`, `inertia_direction[joint5]`.
    pub name: String,
    /// Slack (`>= 0` when satisfied): for a linear row normalised to unit coefficient
    /// norm, `h - g phi`; for a pseudo-inertia, its smallest eigenvalue; 0 for an
    /// equality.
    pub slack: f64,
    /// clarabel's dual variable (Lagrange multiplier; for a PSD cone, the largest
    /// eigenvalue of the dual matrix).
    pub dual: f64,
    /// At its bound (see [`PhysicalOptions::active_tolerance`]); equalities always.
    pub active: bool,
}

/// One body of the solution.
#[derive(Debug, Clone, PartialEq)]
pub struct BodyReport {
    /// The body (= joint index).
    pub body: usize,
    /// The joint's name.
    pub joint: String,
    /// The 10 standard parameters (Pinocchio order, about the joint origin).
    pub params: Params,
    /// Smallest eigenvalue of the pseudo-inertia.
    pub min_pseudo_inertia_eigenvalue: f64,
    /// Why the body is not physical, if it is not (negative mass, pseudo-inertia not
    /// PSD, a negative principal moment, a broken triangle inequality, inertia without
    /// mass).
    pub defect: Option<String>,
    /// The reference (nominal) parameters.
    pub nominal: Params,
    /// Principal moments about the centre of mass, ascending (kg m^2).
    pub principal_moments: [f64; 3],
    /// The same of the nominal body.
    pub nominal_principal_moments: [f64; 3],
    /// Smallest principal moment over the largest (0 for a rod or a point).
    pub moment_ratio: f64,
    /// `(I1 + I2) / I3 - 1` for the two smallest and the largest principal moment
    /// (0: a flat body, on the triangle inequality).
    pub triangle_margin: f64,
    /// The body's ellipsoid and where its mass is in it, if it has one.
    pub ellipsoid: Option<EllipsoidReport>,
    /// Log-det divergence from the nominal pseudo-inertia (`None` when the nominal
    /// one is not positive definite).
    pub entropic_distance: Option<f64>,
}

/// A body's mass in its bounding ellipsoid.
#[derive(Debug, Clone, PartialEq)]
pub struct EllipsoidReport {
    /// The ellipsoid.
    pub ellipsoid: super::Ellipsoid,
    /// `tr(J Q) / m`: the mean of `1 - level` over the mass, in `[0, 1]` inside (1: all
    /// the mass at the centre).
    pub margin: f64,
    /// `(c - c0)^T S^-1 (c - c0)` of the centre of mass (at most 1 inside).
    pub com_level: f64,
}

impl BodyReport {
    fn new(
        model: &Model,
        bc: &BodyColumns,
        params: Params,
        phi_ref: &[f64],
        ellipsoid: Option<&super::Ellipsoid>,
    ) -> BodyReport {
        let nominal: Params = std::array::from_fn(|k| phi_ref[bc.cols[k]]);
        let moments = |p: &Params| Inertia::from_params(p).principal_moments();
        let pm = moments(&params);
        let j = super::inertia::pseudo_inertia(&params);
        let j0 = super::inertia::pseudo_inertia(&nominal);
        let j0_pd = j0.symmetric_eigenvalues().min() > 0.0;
        BodyReport {
            body: bc.body,
            joint: model.joints[bc.body].name.clone(),
            params,
            min_pseudo_inertia_eigenvalue: min_pseudo_inertia_eigenvalue(&params),
            defect: body_defect(&params),
            nominal,
            principal_moments: pm,
            nominal_principal_moments: moments(&nominal),
            moment_ratio: if pm[2] > 0.0 { pm[0] / pm[2] } else { 0.0 },
            triangle_margin: if pm[2] > 0.0 {
                (pm[0] + pm[1]) / pm[2] - 1.0
            } else {
                0.0
            },
            ellipsoid: ellipsoid.map(|e| {
                let m = params[0];
                EllipsoidReport {
                    ellipsoid: e.clone(),
                    margin: if m > 0.0 {
                        (j * e.q_matrix()).trace() / m
                    } else {
                        0.0
                    },
                    com_level: if m > 0.0 {
                        e.level([params[1] / m, params[2] / m, params[3] / m])
                    } else {
                        f64::INFINITY
                    },
                }
            }),
            entropic_distance: j0_pd.then(|| entropic_divergence(&j, &j0)),
        }
    }

    /// The body in `summary.json` and `parameters.yaml`: mass, centre of mass,
    /// principal moments, the margins to each constraint (pseudo-inertia eigenvalue,
    /// ellipsoid, principal-moment ratio, triangle inequality), the nominal values
    /// beside them, the divergence from the nominal body, plausible or why not.
    pub fn summary_json(&self) -> serde_json::Value {
        use serde_json::json;
        let v3 = |v: [f64; 3]| v.iter().map(|&x| fin(x)).collect::<Vec<_>>();
        let i = Inertia::from_params(&self.params);
        let i0 = Inertia::from_params(&self.nominal);
        json!({
            "joint": self.joint,
            "mass": fin(i.mass),
            "nominal_mass": fin(i0.mass),
            "com": v3(i.com),
            "nominal_com": v3(i0.com),
            "principal_moments": v3(self.principal_moments),
            "nominal_principal_moments": v3(self.nominal_principal_moments),
            "min_pseudo_inertia_eigenvalue": fin(self.min_pseudo_inertia_eigenvalue),
            "moment_ratio": fin(self.moment_ratio),
            "triangle_margin": fin(self.triangle_margin),
            "ellipsoid": self.ellipsoid.as_ref().map(|e| json!({
                "source": e.ellipsoid.source.name(),
                "center": v3(e.ellipsoid.center),
                "semi_axes": v3(e.ellipsoid.semi_axes),
                "axes": e.ellipsoid.axes.iter().map(|r| v3(*r)).collect::<Vec<_>>(),
                "margin": fin(e.margin),
                "com_level": fin(e.com_level),
            })),
            "entropic_distance_to_nominal": self.entropic_distance.map(fin),
            "physical": self.defect.is_none(),
            "defect": self.defect,
            "plausible": self.implausible().is_none(),
            "implausible": self.implausible(),
        })
    }

    /// Why the body is not plausible, if it is not: not physical, a mass below
    /// [`PLAUSIBLE_MARGIN`] of the URDF's (a ghost body), a largest principal moment below
    /// [`PLAUSIBLE_MARGIN`] `m r^2` (`r` the smallest semi-axis of its ellipsoid: a point
    /// mass), a principal moment
    /// below [`PLAUSIBLE_MARGIN`] of the largest (a rod or a point), the triangle
    /// inequality within that margin (a plate), the centre of mass outside its
    /// ellipsoid. (MuJoCo refuses the non-physical bodies and the rods, points and plates.) A massless body is plausible
    /// when it has no inertia either.
    pub fn implausible(&self) -> Option<String> {
        if let Some(d) = &self.defect {
            return Some(d.clone());
        }
        if self.params[0] == 0.0 && self.params.iter().all(|v| *v == 0.0) {
            return None;
        }
        let [a, b, c] = self.principal_moments;
        let (m, m0) = (self.params[0], self.nominal[0]);
        if m0 > 0.0 && m < PLAUSIBLE_MARGIN * m0 {
            return Some(format!(
                "mass {m:.3e} kg, {:.1e} of the URDF's {m0:.3} kg (a body that is not there)",
                m / m0
            ));
        }
        // A point mass: spread over its ellipsoid (smallest semi-axis `r`), a body of
        // mass `m` has its largest principal moment of the order of `m r^2 / 5`.
        if let Some(e) = &self.ellipsoid {
            let r = e
                .ellipsoid
                .semi_axes
                .iter()
                .fold(f64::INFINITY, |a, &x| a.min(x));
            if m > 0.0 && c < PLAUSIBLE_MARGIN * m * r * r {
                return Some(format!(
                    "principal moments {a:.3e} {b:.3e} {c:.3e} kg m^2 for {m:.3} kg: a point mass \
                     (spread over its {} ellipsoid it would have about {:.1e})",
                    e.ellipsoid.source.name(),
                    m * r * r / 5.0
                ));
            }
        }
        if self.moment_ratio < PLAUSIBLE_MARGIN {
            return Some(format!(
                "principal moments {a:.3e} {b:.3e} {c:.3e} kg m^2: the smallest is {:.1e} of \
                 the largest (a rod or a point mass)",
                self.moment_ratio
            ));
        }
        if self.triangle_margin < PLAUSIBLE_MARGIN {
            return Some(format!(
                "principal moments {a:.3e} {b:.3e} {c:.3e} kg m^2: {a:.3e} + {b:.3e} is only \
                 {:.1e} above {c:.3e} (a flat plate)",
                self.triangle_margin
            ));
        }
        if let Some(e) = &self.ellipsoid {
            if e.com_level > 1.0 + 1e-9 {
                return Some(format!(
                    "centre of mass outside its {} ellipsoid (level {:.3})",
                    e.ellipsoid.source.name(),
                    e.com_level
                ));
            }
        }
        None
    }
}

/// The physically consistent standard parameters and how they were found.
#[derive(Debug, Clone)]
pub struct PhysicalSolution {
    /// The outcome.
    pub status: PhysicalStatus,
    /// clarabel's own status (the value; [`PhysicalSolution::status`] is ours).
    pub solver_status: SolverStatus,
    /// The prior used (the entropic one falls back to the Euclidean pull with the
    /// sampled formulation).
    pub prior: Prior,
    /// One value per column of the regressor.
    pub phi: DVector<f64>,
    /// Every standard-parameter body of the layout.
    pub bodies: Vec<BodyReport>,
    /// Every constraint (the sampled directions grouped per body: the smallest slack).
    pub constraints: Vec<ConstraintReport>,
    /// `sum_j w_j^2 ||tau_j - W_j phi||^2`.
    pub data_term: f64,
    /// `alpha ||phi - phi_ref||^2`.
    pub prior_term: f64,
    /// Torque fit on the training data (unweighted).
    pub fit: Validation,
    /// Wall time of the whole solve (compression, assembly, clarabel), seconds.
    pub solve_time: f64,
    /// clarabel's iterations.
    pub iterations: u32,
    /// With the LMI: the largest difference between a body parameter of clarabel's
    /// variables and the one read off its PSD slack (which is what `phi` holds).
    pub primal_residual: f64,
}

impl PhysicalSolution {
    /// The names of the active constraints.
    pub fn active_constraints(&self) -> Vec<String> {
        self.constraints
            .iter()
            .filter(|c| c.active)
            .map(|c| c.name.clone())
            .collect()
    }

    /// What `summary.json` reports of the solve: status, time, iterations, the fit,
    /// per body the mass, centre of mass, smallest pseudo-inertia eigenvalue and defect,
    /// and the active constraints with their slack and multiplier.
    pub fn summary_json(&self) -> serde_json::Value {
        use serde_json::json;
        json!({
            "status": format!("{:?}", self.status),
            "solver_status": format!("{:?}", self.solver_status),
            "prior": match self.prior {
                Prior::Entropic { weight } => json!({"kind": "entropic", "weight": weight}),
                _ => json!({"kind": "euclidean"}),
            },
            "solve_time_s": self.solve_time,
            "iterations": self.iterations,
            "data_term": fin(self.data_term),
            "prior_term": fin(self.prior_term),
            "rmse": fin(self.fit.rmse),
            "rmse_per_joint": self.fit.rmse_per_joint.iter().map(|&x| fin(x)).collect::<Vec<_>>(),
            "correlation": fin(self.fit.correlation),
            "min_pseudo_inertia_eigenvalue": fin(self.min_eigenvalue()),
            "bodies": self.bodies.iter().map(|b| b.summary_json()).collect::<Vec<_>>(),
            "implausible_bodies": self.bodies.iter().filter(|b| b.implausible().is_some()).count(),
            "active_constraints": self.constraints.iter().filter(|c| c.active).map(|c| json!({
                "name": c.name,
                "slack": fin(c.slack),
                "multiplier": fin(c.dual),
            })).collect::<Vec<_>>(),
        })
    }

    /// The smallest pseudo-inertia eigenvalue over the bodies.
    pub fn min_eigenvalue(&self) -> f64 {
        self.bodies
            .iter()
            .map(|b| b.min_pseudo_inertia_eigenvalue)
            .fold(f64::INFINITY, f64::min)
    }
}

/// The layout columns of one body's 10 standard parameters (Pinocchio order).
#[derive(Debug, Clone)]
pub(crate) struct BodyColumns {
    pub body: usize,
    pub cols: [usize; 10],
}

/// The bodies of a layout: every body with a standard-parameter column must have all
/// ten.
pub(crate) fn body_columns(
    model: &Model,
    layout: &ParamLayout,
) -> Result<Vec<BodyColumns>, PhysicalError> {
    let nb = model.n_bodies();
    let mut cols = vec![[usize::MAX; 10]; nb];
    for (c, col) in layout.columns.iter().enumerate() {
        if let Column::Std { body, param } = *col {
            if body >= nb {
                return Err(PhysicalError::Layout(format!(
                    "column {c} is a parameter of body {body}, the model has {nb} bodies"
                )));
            }
            cols[body][param.pinocchio_index()] = c;
        }
    }
    let mut out = Vec::new();
    for (body, cs) in cols.into_iter().enumerate() {
        let n = cs.iter().filter(|&&c| c != usize::MAX).count();
        if n == 0 {
            continue;
        }
        if n < 10 {
            let missing: Vec<&str> = StdParam::PINOCCHIO
                .iter()
                .zip(&cs)
                .filter(|(_, &c)| c == usize::MAX)
                .map(|(p, _)| p.figaroh_name())
                .collect();
            return Err(PhysicalError::Layout(format!(
                "body of joint `{}` has {n} of its 10 standard parameters (missing {}): \
                 physical consistency needs all ten",
                model.joints[body].name,
                missing.join(", ")
            )));
        }
        out.push(BodyColumns { body, cols: cs });
    }
    Ok(out)
}

/// A linear constraint `g phi <= h` (or `= h`), `g` sparse.
struct Linear {
    name: String,
    g: Vec<(usize, f64)>,
    h: f64,
}

impl Linear {
    /// Scaled to unit coefficient norm (so that slacks compare across rows).
    fn normalised(mut self) -> Linear {
        let n = self.g.iter().map(|(_, v)| v * v).sum::<f64>().sqrt();
        if n > 0.0 {
            for (_, v) in &mut self.g {
                *v /= n;
            }
            self.h /= n;
        }
        self
    }
    fn value(&self, phi: &[f64]) -> f64 {
        self.g.iter().map(|&(c, v)| v * phi[c]).sum()
    }
}

/// Physically consistent identification: the standard parameters `phi` (one per
/// column of `ls`'s regressor, which must be the *full* regressor: the layout's columns
/// first, in layout order, then any others) minimising
/// `sum_j w_j^2 ||tau_j - W_j phi||^2 + alpha ||phi - phi_ref||^2` under the body
/// constraints of `opts.formulation` and the linear constraints of `opts`.
///
/// The data term is compressed first ([`LsProblem::weighted_factor`]: `||R phi - z||^2`
/// plus a constant, `R` square), then clarabel minimises `||y||^2 + alpha ||phi -
/// phi_ref||^2` over `(phi, y)` with `y = R phi - z`, the linear rows and one 4x4 PSD
/// cone per body.
///
/// Errors: inconsistent sizes, `alpha <= 0`, a body with some but not all standard
/// columns, bounds that are not finite or not ordered, a non-finite reference.
pub fn solve_physical(
    ls: &LsProblem,
    model: &Model,
    layout: &ParamLayout,
    phi_ref: &[f64],
    opts: &PhysicalOptions,
) -> Result<PhysicalSolution, PhysicalError> {
    solve_mapped(ls, None, model, layout, phi_ref, opts)
}

/// [`solve_physical`] from the *base* regressor: `ls`'s columns are the base
/// parameters of `base` (the columns `base.independent` of the layout's regressor, in
/// that order), so `W phi = W_b (phi_ind + beta phi_dep)` and the data term is
/// `||R B phi - z||^2` with `B` the map from standard to base parameters
/// ([`BaseParams::base_values`]). The result is the same as from the full regressor
/// (the dependent columns are exact combinations of the independent ones), without
/// building it. `phi_ref` and the solution have one value per layout column.
///
/// Errors: as [`solve_physical`], and `ls` without one column per base parameter.
pub fn solve_physical_base(
    ls: &LsProblem,
    base: &BaseParams,
    model: &Model,
    layout: &ParamLayout,
    phi_ref: &[f64],
    opts: &PhysicalOptions,
) -> Result<PhysicalSolution, PhysicalError> {
    let n = layout.len();
    if ls.n_columns() != base.rank || base.independent.len() != base.rank {
        return Err(PhysicalError::Layout(format!(
            "the regressor has {} columns, the base parameters are {}",
            ls.n_columns(),
            base.rank
        )));
    }
    if let Some(&c) = base
        .independent
        .iter()
        .chain(&base.dependent)
        .find(|&&c| c >= n)
    {
        return Err(PhysicalError::Layout(format!(
            "base parameter column {c} is beyond the layout's {n} columns"
        )));
    }
    let mut map = DMatrix::zeros(base.rank, n);
    for (i, &c) in base.independent.iter().enumerate() {
        map[(i, c)] = 1.0;
        for (d, &cd) in base.dependent.iter().enumerate() {
            map[(i, cd)] = base.beta[(i, d)];
        }
    }
    solve_mapped(ls, Some(&map), model, layout, phi_ref, opts)
}

/// The solve, with `ls`'s unknowns `x = map phi` (`None`: `x = phi`), in named steps:
/// check the inputs, the linear constraints, the compressed data term, the conic
/// program, clarabel, the solution read off its cones, the reports.
fn solve_mapped(
    ls: &LsProblem,
    map: Option<&DMatrix<f64>>,
    model: &Model,
    layout: &ParamLayout,
    phi_ref: &[f64],
    opts: &PhysicalOptions,
) -> Result<PhysicalSolution, PhysicalError> {
    let start = Instant::now();
    let n = map.map_or(ls.n_columns(), |m| m.ncols());
    check_inputs(n, layout, phi_ref, opts)?;
    let weights = opts
        .weights
        .clone()
        .unwrap_or_else(|| vec![1.0; ls.rows().n_joints()]);
    let bodies = body_columns(model, layout)?;
    let cons = Constraints::new(model, layout, &bodies, opts)?;
    let data = DataTerm::new(ls, map, &weights)?;
    let refs = if entropic(opts) {
        reference_pseudo_inertias(&bodies, phi_ref, opts)
    } else {
        Vec::new()
    };
    let program = Program::new(n, &data, &cons, &bodies, &refs, phi_ref, opts);
    // The BLAS/LAPACK routines of the PSD cone come from figaroh-lapack.
    #[cfg(feature = "lapack")]
    figaroh_lapack::ensure_linked();
    let mut solver = DefaultSolver::new(
        &program.p,
        &program.q,
        &program.a,
        &program.b,
        &program.cones,
        clarabel_settings(),
    )
    .map_err(PhysicalError::Solver)?;
    solver.solve();
    let sol = &solver.solution;
    let status = match sol.status {
        SolverStatus::Solved => PhysicalStatus::Solved,
        SolverStatus::AlmostSolved => PhysicalStatus::AlmostSolved,
        SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => {
            PhysicalStatus::Infeasible
        }
        _ => PhysicalStatus::Failed,
    };
    let (phi, primal_residual) = program.read_phi(&sol.x, &sol.s, &bodies);
    let pv = phi.as_slice();
    let mut constraints = cons.reports(pv, &sol.z, data.rows.len(), opts.active_tolerance);
    let mut body_reports = Vec::new();
    for (i, bc) in bodies.iter().enumerate() {
        let params: Params = std::array::from_fn(|k| pv[bc.cols[k]]);
        if let Some(z) = program.psd_dual(&sol.z, i) {
            let lam = min_pseudo_inertia_eigenvalue(&params);
            let lmax = super::inertia::pseudo_inertia(&params)
                .symmetric_eigenvalues()
                .max();
            constraints.push(ConstraintReport {
                name: format!("pseudo_inertia[{}] psd", model.joints[bc.body].name),
                slack: lam,
                dual: z,
                active: lam <= opts.active_tolerance * lmax.abs().max(f64::MIN_POSITIVE),
            });
        }
        body_reports.push(BodyReport::new(
            model,
            bc,
            params,
            phi_ref,
            opts.ellipsoids.get(bc.body).and_then(|e| e.as_ref()),
        ));
    }
    let resid = &data.r * &phi - &data.z;
    let data_term = resid.norm_squared() + data.rho2;
    let prior_term = prior_value(&phi, phi_ref, &bodies, &refs, opts);
    let x = match map {
        Some(m) => m * &phi,
        None => phi.clone(),
    };
    let all: Vec<usize> = (0..ls.n_columns()).collect();
    let fit = ls.evaluate(&all, &x).map_err(PhysicalError::Solve)?;
    Ok(PhysicalSolution {
        status,
        solver_status: sol.status,
        prior: if entropic(opts) {
            opts.prior
        } else {
            Prior::Euclidean
        },
        phi,
        bodies: body_reports,
        constraints,
        data_term,
        prior_term,
        fit,
        solve_time: start.elapsed().as_secs_f64(),
        iterations: sol.iterations,
        primal_residual,
    })
}

fn check_inputs(
    n: usize,
    layout: &ParamLayout,
    phi_ref: &[f64],
    opts: &PhysicalOptions,
) -> Result<(), PhysicalError> {
    if layout.len() > n {
        return Err(PhysicalError::Layout(format!(
            "the layout has {} columns, the regressor only {n}",
            layout.len()
        )));
    }
    if phi_ref.len() != n {
        return Err(PhysicalError::Option(format!(
            "phi_ref has {} values, the regressor {n} columns",
            phi_ref.len()
        )));
    }
    if let Some(i) = phi_ref.iter().position(|v| !v.is_finite()) {
        return Err(PhysicalError::Option(format!(
            "phi_ref[{i}] = {} is not finite",
            phi_ref[i]
        )));
    }
    if !(opts.alpha > 0.0 && opts.alpha.is_finite()) {
        return Err(PhysicalError::Option(format!(
            "alpha = {}: expected a finite number > 0 (the data alone do not determine \
             the standard parameters)",
            opts.alpha
        )));
    }
    if let Prior::Entropic { weight } = opts.prior {
        if !(weight > 0.0 && weight.is_finite()) {
            return Err(PhysicalError::Option(format!(
                "entropic prior weight = {weight}: expected a finite number > 0"
            )));
        }
    }
    for (b, e) in opts.ellipsoids.iter().enumerate() {
        if let Some(e) = e {
            if !e.semi_axes.iter().all(|s| *s > 0.0 && s.is_finite())
                || !e.center.iter().all(|c| c.is_finite())
            {
                return Err(PhysicalError::Option(format!(
                    "bounding ellipsoid of body {b}: semi-axes {:?} (expected > 0), centre {:?}",
                    e.semi_axes, e.center
                )));
            }
        }
    }
    Ok(())
}

/// The linear constraints of the options: equalities, inequalities, and the groups of
/// sampled directions (reported per body).
struct Constraints {
    eq: Vec<Linear>,
    ineq: Vec<Linear>,
    sampled_groups: Vec<(String, std::ops::Range<usize>)>,
}

impl Constraints {
    fn new(
        model: &Model,
        layout: &ParamLayout,
        bodies: &[BodyColumns],
        opts: &PhysicalOptions,
    ) -> Result<Constraints, PhysicalError> {
        let name = |b: usize| model.joints[b].name.clone();
        let mut ineq: Vec<Linear> = Vec::new();
        let mut eq: Vec<Linear> = Vec::new();
        for bc in bodies {
            ineq.extend(body_bounds(bc, &name(bc.body), opts)?);
            if let Some(Some(e)) = opts.ellipsoids.get(bc.body) {
                // tr(J Q) >= 0  <=>  -sum_p (sum_rc C[r][c][p] Q[r][c]) phi_p <= 0.
                let q = e.q_matrix();
                let g = (0..10)
                    .map(|p| {
                        let mut v = 0.0;
                        for r in 0..4 {
                            for c in 0..4 {
                                v += PSEUDO_COEFF[r][c][p] * q[(r, c)];
                            }
                        }
                        (bc.cols[p], -v)
                    })
                    .filter(|(_, v)| *v != 0.0)
                    .collect();
                ineq.push(Linear {
                    name: format!("ellipsoid[{}]", name(bc.body)),
                    g,
                    h: 0.0,
                });
            }
        }
        if let Some(total) = opts.total_mass {
            if !total.is_finite() {
                return Err(PhysicalError::Option(format!(
                    "total mass {total} is not finite"
                )));
            }
            eq.push(Linear {
                name: "total_mass".into(),
                g: bodies.iter().map(|bc| (bc.cols[0], 1.0)).collect(),
                h: total,
            });
        }
        for &(a, b) in &opts.equal_masses {
            let col = |x: usize| {
                bodies
                    .iter()
                    .find(|bc| bc.body == x)
                    .map(|bc| bc.cols[0])
                    .ok_or_else(|| {
                        PhysicalError::Option(format!(
                            "equal masses: joint `{}` has no body in the layout",
                            model.joints.get(x).map_or("?", |j| j.name.as_str())
                        ))
                    })
            };
            eq.push(Linear {
                name: format!("equal_mass[{}, {}]", name(a), name(b)),
                g: vec![(col(a)?, 1.0), (col(b)?, -1.0)],
                h: 0.0,
            });
        }
        if opts.nonneg_joint_params {
            let names = layout.names(model, figaroh_codegen::params::NameStyle::Figaroh);
            for (c, col) in layout.columns.iter().enumerate() {
                let nonneg = match col {
                    Column::Joint { param, .. } => {
                        matches!(param, JointParam::Ia | JointParam::Fv | JointParam::Fs)
                    }
                    // A coupled motor's rotor inertia and frictions.
                    Column::Motor { .. } => true,
                    Column::Std { .. } => false,
                };
                if nonneg {
                    ineq.push(Linear {
                        name: format!("{} >= 0", names[c]),
                        g: vec![(c, -1.0)],
                        h: 0.0,
                    });
                }
            }
        }
        let mut sampled_groups = Vec::new();
        if let Formulation::Sampled {
            directions,
            epsilon,
            seed,
        } = opts.formulation
        {
            if !epsilon.is_finite() {
                return Err(PhysicalError::Option(format!(
                    "epsilon = {epsilon} is not finite"
                )));
            }
            let mut rng = Rng::new(seed);
            for bc in bodies {
                if model.joints[bc.body].body.mass == 0.0 {
                    continue;
                }
                let s = ineq.len();
                ineq.extend(sampled_directions(
                    bc,
                    &name(bc.body),
                    directions,
                    epsilon,
                    &mut rng,
                ));
                sampled_groups.push((
                    format!("inertia_direction[{}]", name(bc.body)),
                    s + 1..ineq.len(),
                ));
            }
        }
        Ok(Constraints {
            eq: eq.into_iter().map(Linear::normalised).collect(),
            ineq: ineq.into_iter().map(Linear::normalised).collect(),
            sampled_groups,
        })
    }

    /// The report of every constraint at `phi` (`z`: clarabel's duals, the equalities'
    /// after the `pr` data rows).
    fn reports(&self, phi: &[f64], z: &[f64], pr: usize, tol: f64) -> Vec<ConstraintReport> {
        let mut out = Vec::new();
        for (k, l) in self.eq.iter().enumerate() {
            out.push(ConstraintReport {
                name: l.name.clone(),
                slack: l.h - l.value(phi),
                dual: z[pr + k],
                active: true,
            });
        }
        let z_ineq = &z[pr + self.eq.len()..];
        let grouped = |k: usize| self.sampled_groups.iter().any(|(_, r)| r.contains(&k));
        for (k, l) in self.ineq.iter().enumerate() {
            if grouped(k) {
                continue;
            }
            let slack = l.h - l.value(phi);
            out.push(ConstraintReport {
                name: l.name.clone(),
                slack,
                dual: z_ineq[k],
                active: slack <= tol,
            });
        }
        for (gname, range) in &self.sampled_groups {
            let (mut slack, mut dual) = (f64::INFINITY, 0.0f64);
            for k in range.clone() {
                slack = slack.min(self.ineq[k].h - self.ineq[k].value(phi));
                dual = dual.max(z_ineq[k]);
            }
            out.push(ConstraintReport {
                name: gname.clone(),
                slack,
                dual,
                active: slack <= tol,
            });
        }
        out
    }
}

/// The mass and centre-of-mass bounds of one body.
fn body_bounds(
    bc: &BodyColumns,
    name: &str,
    opts: &PhysicalOptions,
) -> Result<Vec<Linear>, PhysicalError> {
    let mut out = Vec::new();
    let m = bc.cols[0];
    if let Some(Some((lo, hi))) = opts.mass_bounds.get(bc.body) {
        if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
            return Err(PhysicalError::Option(format!(
                "mass bounds of joint `{name}`: [{lo}, {hi}] is not an interval"
            )));
        }
        out.push(Linear {
            name: format!("mass_lower[{name}]"),
            g: vec![(m, -1.0)],
            h: -lo,
        });
        out.push(Linear {
            name: format!("mass_upper[{name}]"),
            g: vec![(m, 1.0)],
            h: *hi,
        });
    }
    if let Some(Some((lo, hi))) = opts.com_bounds.get(bc.body) {
        for k in 0..3 {
            let axis = ["x", "y", "z"][k];
            if !(lo[k].is_finite() && hi[k].is_finite() && lo[k] <= hi[k]) {
                return Err(PhysicalError::Option(format!(
                    "centre-of-mass bounds of joint `{name}`, axis {axis}: [{}, {}] is not an interval",
                    lo[k], hi[k]
                )));
            }
            let h = bc.cols[1 + k];
            // h_k <= hi_k m  and  lo_k m <= h_k.
            out.push(Linear {
                name: format!("com_{axis}_upper[{name}]"),
                g: vec![(h, 1.0), (m, -hi[k])],
                h: 0.0,
            });
            out.push(Linear {
                name: format!("com_{axis}_lower[{name}]"),
                g: vec![(h, -1.0), (m, lo[k])],
                h: 0.0,
            });
        }
    }
    Ok(out)
}

/// FIGAROH's formulation for one body: `m >= 0` and `v^T I v >= epsilon` for
/// `directions` random unit vectors (the first row is the mass's).
fn sampled_directions(
    bc: &BodyColumns,
    name: &str,
    directions: usize,
    epsilon: f64,
    rng: &mut Rng,
) -> Vec<Linear> {
    let mut out = vec![Linear {
        name: format!("mass_positive[{name}]"),
        g: vec![(bc.cols[0], -1.0)],
        h: 0.0,
    }];
    for _ in 0..directions {
        let mut v = [rng.normal(), rng.normal(), rng.normal()];
        let nv = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        for x in &mut v {
            *x /= nv;
        }
        // -(v^T I v) <= -epsilon; I entries Ixx Ixy Iyy Ixz Iyz Izz = cols 4..10.
        let c = &bc.cols;
        out.push(Linear {
            name: format!("inertia_direction[{name}]"),
            g: vec![
                (c[4], -v[0] * v[0]),
                (c[5], -2.0 * v[0] * v[1]),
                (c[6], -v[1] * v[1]),
                (c[7], -2.0 * v[0] * v[2]),
                (c[8], -2.0 * v[1] * v[2]),
                (c[9], -v[2] * v[2]),
            ],
            h: -epsilon,
        });
    }
    out
}

/// The data term compressed: `||R phi - z||^2 + rho2`, `R` without its zero rows.
struct DataTerm {
    r: DMatrix<f64>,
    z: DVector<f64>,
    rho2: f64,
    /// The rows of `R` that are not zero (columns never excited give zero rows).
    rows: Vec<usize>,
}

impl DataTerm {
    fn new(
        ls: &LsProblem,
        map: Option<&DMatrix<f64>>,
        weights: &[f64],
    ) -> Result<DataTerm, PhysicalError> {
        let all: Vec<usize> = (0..ls.n_columns()).collect();
        let (r, z, rho2) = ls
            .weighted_factor(&all, weights)
            .map_err(PhysicalError::Solve)?;
        let r = match map {
            Some(m) => &r * m,
            None => r,
        };
        let rows = (0..r.nrows())
            .filter(|&i| r.row(i).iter().any(|v| *v != 0.0) || z[i] != 0.0)
            .collect();
        // Not rescaled: clarabel's objective is then the excess `||R phi - z||^2` over
        // the unconstrained least squares (plus the prior), which its absolute gap
        // tolerance resolves; dividing by the torques' norm made it stop early in the
        // directions only the prior decides.
        Ok(DataTerm { r, z, rho2, rows })
    }
}

/// Each body's reference pseudo-inertia for the entropic prior: the nominal one when it
/// is positive definite (smallest eigenvalue above `1e-9` of the largest), else a
/// uniform solid filling half its ellipsoid's semi-axes (of the nominal mass, or without
/// one a thousandth of the heaviest body's): the divergence needs a reference inside
/// the cone.
fn reference_pseudo_inertias(
    bodies: &[BodyColumns],
    phi_ref: &[f64],
    opts: &PhysicalOptions,
) -> Vec<Matrix4<f64>> {
    // A body the URDF gives no mass (a virtual link between the axes of a multi-axis
    // joint, as the ISB human model's) gets a light reference: a thousandth of the
    // heaviest body's mass, so that the prior does not pull mass into it.
    let heaviest = bodies
        .iter()
        .map(|bc| phi_ref[bc.cols[0]])
        .fold(0.0f64, f64::max);
    let light = if heaviest > 0.0 { 1e-3 * heaviest } else { 1.0 };
    bodies
        .iter()
        .map(|bc| {
            let p: Params = std::array::from_fn(|k| phi_ref[bc.cols[k]]);
            let j = super::inertia::pseudo_inertia(&p);
            let e = j.symmetric_eigenvalues();
            let (lo, hi) = (e.min(), e.max());
            if lo > 1e-9 * hi && lo > 0.0 {
                return j;
            }
            let m = if p[0] > 0.0 { p[0] } else { light };
            match opts.ellipsoids.get(bc.body).and_then(|e| e.as_ref()) {
                Some(el) => el.solid_pseudo_inertia(m, 0.5),
                None => {
                    let ball = super::ellipsoid::from_project([0.0; 3], [0.05; 3], [0.0; 3]);
                    ball.solid_pseudo_inertia(m, 1.0)
                }
            }
        })
        .collect()
}

/// The value of the prior at `phi`.
fn prior_value(
    phi: &DVector<f64>,
    phi_ref: &[f64],
    bodies: &[BodyColumns],
    refs: &[Matrix4<f64>],
    opts: &PhysicalOptions,
) -> f64 {
    let body_col = body_column_mask(phi.len(), bodies, opts);
    let mut v = 0.0;
    for i in 0..phi.len() {
        if !body_col[i] {
            v += opts.alpha * (phi[i] - phi_ref[i]).powi(2);
        }
    }
    if let (Prior::Entropic { weight }, true) = (opts.prior, entropic(opts)) {
        for (bc, j0) in bodies.iter().zip(refs) {
            let p: Params = std::array::from_fn(|k| phi[bc.cols[k]]);
            v += weight * entropic_divergence(&super::inertia::pseudo_inertia(&p), j0);
        }
    }
    v
}

/// The log-det (Bregman) divergence `-log det(J0^-1 J) + tr(J0^-1 J) - 4` (0 at
/// `J = J0`, infinite on the boundary of the cone).
pub fn entropic_divergence(j: &Matrix4<f64>, j0: &Matrix4<f64>) -> f64 {
    let Some(inv) = j0.try_inverse() else {
        return f64::INFINITY;
    };
    let m = inv * j;
    let det = m.determinant();
    if det <= 0.0 {
        return f64::INFINITY;
    }
    -det.ln() + m.trace() - 4.0
}

/// The columns the Euclidean pull leaves to the entropic prior (the bodies').
fn body_column_mask(n: usize, bodies: &[BodyColumns], opts: &PhysicalOptions) -> Vec<bool> {
    let mut mask = vec![false; n];
    if entropic(opts) {
        for bc in bodies {
            for &c in &bc.cols {
                mask[c] = true;
            }
        }
    }
    mask
}

fn clarabel_settings() -> DefaultSettings<f64> {
    DefaultSettings {
        verbose: std::env::var_os("FIGAROH_CLARABEL_VERBOSE").is_some(),
        max_iter: 500,
        tol_gap_abs: 1e-10,
        tol_gap_rel: 1e-10,
        tol_feas: 1e-10,
        tol_ktratio: 1e-8,
        // "Almost solved" still means a relative gap and residuals below 1e-8 (clarabel's
        // default reduced tolerances are 5e-5).
        reduced_tol_gap_abs: 1e-8,
        reduced_tol_gap_rel: 1e-8,
        reduced_tol_feas: 1e-8,
        iterative_refinement_max_iter: 50,
        iterative_refinement_stop_ratio: 1.0,
        ..DefaultSettings::default()
    }
}

/// The conic program for clarabel: variables `x = [phi; y; per body (Z, u)]` with
/// `y = R phi - z` (the compressed residual), minimise
/// `||y||^2 + alpha ||phi_nb - phi_ref||^2 + gamma sum_b (tr(J0_b^-1 J_b) - sum u_b)`,
/// `s = b - A x` in `Zero(pr + eq) x Nonneg(ineq) x` per body either `PSD(4)` (the
/// pseudo-inertia; Euclidean prior) or, entropic, `PSD(8)` of `[[J, Z], [Z^T, diag Z]]`
/// (`Z` lower triangular) and four exponential cones `(u_i, 1, Z_ii)`: together
/// `sum u_i <= log det J` (the MOSEK cookbook's log-det cone), so that the objective is
/// the divergence up to a constant. With the Euclidean prior, `alpha` pulls every
/// column (`phi_nb`: all); with the entropic one, only the columns of no body.
struct Program {
    p: CscMatrix<f64>,
    q: Vec<f64>,
    a: CscMatrix<f64>,
    b: Vec<f64>,
    cones: Vec<SupportedConeT<f64>>,
    /// Per body, `L^-1` of the cone's whitening (identity without the entropic prior).
    whiten: Vec<Matrix4<f64>>,
    n: usize,
    /// First row of the body cones.
    cone0: usize,
    /// Packed length of one body's PSD cone (10 or 36); 0 without (sampled).
    psd_len: usize,
    /// Rows per body (its PSD cone, plus its exponential cones).
    body_rows: usize,
}

/// Variables per body of the entropic prior: `Z` (10, lower triangle) and `u` (4).
const ENTROPIC_VARS: usize = 14;

impl Program {
    fn new(
        n: usize,
        data: &DataTerm,
        cons: &Constraints,
        bodies: &[BodyColumns],
        refs: &[Matrix4<f64>],
        phi_ref: &[f64],
        opts: &PhysicalOptions,
    ) -> Program {
        let lmi = matches!(opts.formulation, Formulation::PseudoInertia);
        let entropic = entropic(opts);
        let pr = data.rows.len();
        let nb = bodies.len();
        let extra0 = n + pr;
        let nx = extra0 + if entropic { nb * ENTROPIC_VARS } else { 0 };
        let psd_len = match (lmi, entropic) {
            (false, _) => 0,
            (true, false) => packed_len(4),
            (true, true) => packed_len(8),
        };
        let body_rows = psd_len + if entropic { 12 } else { 0 };
        let n_zero = pr + cons.eq.len();
        let m_rows = n_zero + cons.ineq.len() + nb * body_rows;
        // L^-1 per body (J_ref = L L^T) with the entropic prior, else the identity.
        let whiten: Vec<Matrix4<f64>> = (0..nb)
            .map(|i| {
                refs.get(i)
                    .filter(|_| entropic)
                    .and_then(|j0| j0.cholesky())
                    .and_then(|c| c.l().try_inverse())
                    .unwrap_or_else(Matrix4::identity)
            })
            .collect();
        let mut t = Triplets::default();
        let mut b = vec![0.0; m_rows];
        let mut row = 0;
        for (k, &i) in data.rows.iter().enumerate() {
            for j in 0..n {
                t.push(row, j, data.r[(i, j)]);
            }
            t.push(row, n + k, -1.0);
            b[row] = data.z[i];
            row += 1;
        }
        for l in cons.eq.iter().chain(&cons.ineq) {
            for &(c, v) in &l.g {
                t.push(row, c, v);
            }
            b[row] = l.h;
            row += 1;
        }
        let cone0 = row;
        if lmi {
            for (i, bc) in bodies.iter().enumerate() {
                // The pseudo-inertia block: s = -A phi (J is linear in phi, no constant),
                // whitened by the reference with the entropic prior: L^-1 J L^-T with
                // J_ref = L L^T, so that the cone's variables are O(1) around the
                // identity whatever the body's size (clarabel stalls otherwise).
                let linv = whiten[i];
                for cc in 0..4 {
                    for rr in 0..=cc {
                        let k = row + packed_index(rr, cc);
                        let s = packed_scale(rr, cc);
                        for (p, &col) in bc.cols.iter().enumerate() {
                            let mut v = 0.0;
                            for a in 0..4 {
                                for b in 0..4 {
                                    v += linv[(rr, a)] * PSEUDO_COEFF[a][b][p] * linv[(cc, b)];
                                }
                            }
                            t.push(k, col, -s * v);
                        }
                    }
                }
                if entropic {
                    let z0 = extra0 + i * ENTROPIC_VARS;
                    // M[r][4 + c] = Z[r][c] (r >= c), M[4 + c][4 + c] = Z[c][c].
                    for c in 0..4 {
                        for r in c..4 {
                            let v = z0 + lower_index(r, c);
                            t.push(row + packed_index(r, 4 + c), v, -packed_scale(r, 4 + c));
                        }
                        t.push(
                            row + packed_index(4 + c, 4 + c),
                            z0 + lower_index(c, c),
                            -1.0,
                        );
                    }
                    // (u_c, 1, Z_cc) in the exponential cone: Z_cc >= exp(u_c).
                    let e0 = row + psd_len;
                    for c in 0..4 {
                        t.push(e0 + 3 * c, z0 + 10 + c, -1.0);
                        b[e0 + 3 * c + 1] = 1.0;
                        t.push(e0 + 3 * c + 2, z0 + lower_index(c, c), -1.0);
                    }
                }
                row += body_rows;
            }
        }
        debug_assert_eq!(row, m_rows);
        let a = CscMatrix::new_from_triplets(m_rows, nx, t.i, t.j, t.v);
        // The quadratic part: ||y||^2 and the Euclidean pull.
        let mask = body_column_mask(n, bodies, opts);
        let pdiag: Vec<f64> = (0..nx)
            .map(|i| match i {
                _ if i < n && mask[i] => 0.0,
                _ if i < n => 2.0 * opts.alpha,
                _ if i < extra0 => 2.0,
                _ => 0.0,
            })
            .collect();
        let (pi, pv): (Vec<usize>, Vec<f64>) = pdiag
            .iter()
            .enumerate()
            .filter(|(_, v)| **v != 0.0)
            .map(|(i, v)| (i, *v))
            .unzip();
        let p = CscMatrix::new_from_triplets(nx, nx, pi.clone(), pi, pv);
        let mut q: Vec<f64> = (0..nx)
            .map(|i| {
                if i < n && !mask[i] {
                    -2.0 * opts.alpha * phi_ref[i]
                } else {
                    0.0
                }
            })
            .collect();
        if entropic {
            let Prior::Entropic { weight } = opts.prior else {
                unreachable!()
            };
            for (i, (bc, j0)) in bodies.iter().zip(refs).enumerate() {
                // gamma tr(J0^-1 J(phi)): linear in phi.
                let inv = j0.try_inverse().unwrap_or_else(Matrix4::zeros);
                for (p, &col) in bc.cols.iter().enumerate() {
                    let mut v = 0.0;
                    for r in 0..4 {
                        for c in 0..4 {
                            v += inv[(c, r)] * PSEUDO_COEFF[r][c][p];
                        }
                    }
                    q[col] += weight * v;
                }
                for c in 0..4 {
                    q[extra0 + i * ENTROPIC_VARS + 10 + c] = -weight;
                }
            }
        }
        let mut cones = Vec::new();
        if n_zero > 0 {
            cones.push(SupportedConeT::ZeroConeT(n_zero));
        }
        if !cons.ineq.is_empty() {
            cones.push(SupportedConeT::NonnegativeConeT(cons.ineq.len()));
        }
        if lmi {
            for _ in bodies {
                cones.push(SupportedConeT::PSDTriangleConeT(if entropic {
                    8
                } else {
                    4
                }));
                if entropic {
                    for _ in 0..4 {
                        cones.push(SupportedConeT::ExponentialConeT());
                    }
                }
            }
        }
        Program {
            p,
            q,
            a,
            b,
            cones,
            whiten,
            n,
            cone0,
            psd_len,
            body_rows,
        }
    }

    /// `phi` from clarabel's solution. With the LMI, each body's parameters are read
    /// off the PSD slack rather than `x`: the map from the 10 parameters to the
    /// pseudo-inertia is one to one, the interior-point iterates keep the slack
    /// strictly inside the cone, and the two differ only by the primal residual
    /// (returned). A body at the boundary (flat or thin) then stays physical instead of
    /// missing it by the solver's tolerance.
    fn read_phi(&self, x: &[f64], s: &[f64], bodies: &[BodyColumns]) -> (DVector<f64>, f64) {
        let mut phi = DVector::from_column_slice(&x[..self.n]);
        let mut residual: f64 = 0.0;
        if self.psd_len > 0 {
            let dim = if self.psd_len == packed_len(8) { 8 } else { 4 };
            for (i, bc) in bodies.iter().enumerate() {
                let r0 = self.cone0 + i * self.body_rows;
                let m = super::psd::unpack(&s[r0..r0 + self.psd_len], dim);
                let jw = Matrix4::from_fn(|r, c| m[(r, c)]);
                let l = self.whiten[i]
                    .try_inverse()
                    .unwrap_or_else(Matrix4::identity);
                let j = l * jw * l.transpose();
                let params = params_of_pseudo_inertia(&DMatrix::from_fn(4, 4, |r, c| j[(r, c)]));
                for (k, &c) in bc.cols.iter().enumerate() {
                    residual = residual.max((phi[c] - params[k]).abs());
                    phi[c] = params[k];
                }
            }
        }
        (phi, residual)
    }

    /// The largest eigenvalue of body `i`'s PSD dual (its pseudo-inertia block), if it
    /// has a PSD cone.
    fn psd_dual(&self, z: &[f64], i: usize) -> Option<f64> {
        if self.psd_len == 0 {
            return None;
        }
        let dim = if self.psd_len == packed_len(8) { 8 } else { 4 };
        let r0 = self.cone0 + i * self.body_rows;
        let m = super::psd::unpack(&z[r0..r0 + self.psd_len], dim);
        Some(m.symmetric_eigenvalues().max())
    }
}

/// The entropic prior is in use: asked for, with the LMI formulation.
fn entropic(opts: &PhysicalOptions) -> bool {
    matches!(opts.prior, Prior::Entropic { .. })
        && matches!(opts.formulation, Formulation::PseudoInertia)
}

/// Position of `Z[r][c]` (`r >= c`) among the 10 entries of a lower-triangular 4x4.
fn lower_index(r: usize, c: usize) -> usize {
    debug_assert!(r >= c && r < 4);
    c * 4 - c * (c + 1) / 2 + r
}

#[derive(Default)]
struct Triplets {
    i: Vec<usize>,
    j: Vec<usize>,
    v: Vec<f64>,
}

impl Triplets {
    fn push(&mut self, i: usize, j: usize, v: f64) {
        if v != 0.0 {
            self.i.push(i);
            self.j.push(j);
            self.v.push(v);
        }
    }
}

/// A finite number as JSON, `null` otherwise.
fn fin(x: f64) -> serde_json::Value {
    if x.is_finite() {
        serde_json::json!(x)
    } else {
        serde_json::Value::Null
    }
}

/// Why a body is not physical, if it is not: a negative mass, a non-positive
/// semidefinite pseudo-inertia (to a relative `1e-9`), a principal moment or triangle
/// inequality broken, or (the closure of the physical set, which the LMI admits) no
/// mass but a non-zero inertia.
pub(crate) fn body_defect(p: &Params) -> Option<String> {
    let m = p[0];
    if m < 0.0 {
        return Some(format!("negative mass {m:.4e} kg"));
    }
    let j = super::inertia::pseudo_inertia(p);
    let e = j.symmetric_eigenvalues();
    let (lo, hi) = e.iter().fold((f64::INFINITY, 0.0f64), |(a, b), &v| {
        (a.min(v), b.max(v.abs()))
    });
    if lo < -1e-9 * hi.max(f64::MIN_POSITIVE) {
        return Some(format!(
            "pseudo-inertia eigenvalue {lo:.4e} < 0 (not a realisable mass distribution)"
        ));
    }
    let i_norm = p[4..].iter().fold(0.0f64, |a, v| a.max(v.abs()));
    if m == 0.0 && i_norm > 0.0 {
        return Some(format!(
            "no mass but an inertia (largest entry {i_norm:.3e} kg m^2): the limit of a \
             vanishing mass, not a body"
        ));
    }
    Inertia::from_params(p).physical_defect()
}

/// The 10 standard parameters of a pseudo-inertia `J` (the inverse of
/// [`super::pseudo_inertia`]): `m = J33`, `h = J[0..3, 3]`, `I = tr(Sigma) 1 - Sigma`.
pub(crate) fn params_of_pseudo_inertia(j: &DMatrix<f64>) -> Params {
    let tr = j[(0, 0)] + j[(1, 1)] + j[(2, 2)];
    [
        j[(3, 3)],
        j[(0, 3)],
        j[(1, 3)],
        j[(2, 3)],
        tr - j[(0, 0)],
        -j[(0, 1)],
        tr - j[(1, 1)],
        -j[(0, 2)],
        -j[(1, 2)],
        tr - j[(2, 2)],
    ]
}

/// A dense matrix as clarabel's compressed sparse column matrix (zeros dropped).
#[cfg(test)]
pub(crate) fn csc(a: &DMatrix<f64>) -> CscMatrix<f64> {
    let (m, n) = a.shape();
    let (mut ii, mut jj, mut vv) = (Vec::new(), Vec::new(), Vec::new());
    for j in 0..n {
        for i in 0..m {
            if a[(i, j)] != 0.0 {
                ii.push(i);
                jj.push(j);
                vv.push(a[(i, j)]);
            }
        }
    }
    CscMatrix::new_from_triplets(m, n, ii, jj, vv)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defects_of_bodies() {
        let solid = Inertia {
            mass: 1.0,
            com: [0.1, 0.0, 0.2],
            inertia_com: [[0.02, 0.0, 0.0], [0.0, 0.03, 0.0], [0.0, 0.0, 0.04]],
        }
        .to_params();
        assert_eq!(body_defect(&solid), None);
        let mut neg = solid;
        neg[0] = -1.0;
        assert!(body_defect(&neg).unwrap().contains("negative mass"));
        // PSD in the closure: no mass, no first moment, an inertia.
        let ghost = [0.0, 0.0, 0.0, 0.0, 0.1, 0.0, 0.1, 0.0, 0.0, 0.1];
        assert!(min_pseudo_inertia_eigenvalue(&ghost) >= 0.0);
        assert!(body_defect(&ghost).unwrap().contains("no mass"));
        assert_eq!(body_defect(&[0.0; 10]), None);
        // The first moment too large for the mass: Sigma - h h^T / m not PSD.
        let mut far = solid;
        far[1] = 5.0;
        assert!(body_defect(&far).unwrap().contains("pseudo-inertia"));
    }

    /// The inverse map of the pseudo-inertia.
    #[test]
    fn params_from_pseudo_inertia_round_trip() {
        let p = [2.0, 0.1, -0.3, 0.2, 0.5, 0.01, 0.4, -0.02, 0.03, 0.3];
        let j = super::super::pseudo_inertia(&p);
        let back = params_of_pseudo_inertia(&DMatrix::from_fn(4, 4, |r, c| j[(r, c)]));
        for k in 0..10 {
            assert!((back[k] - p[k]).abs() < 1e-15, "{k}");
        }
    }
}
