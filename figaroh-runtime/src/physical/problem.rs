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
use nalgebra::{DMatrix, DVector};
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

/// Options of [`solve_physical`].
#[derive(Debug, Clone)]
pub struct PhysicalOptions {
    /// The body constraints.
    pub formulation: Formulation,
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
            alpha: 1e-4,
            weights: None,
            mass_bounds: Vec::new(),
            total_mass: None,
            com_bounds: Vec::new(),
            nonneg_joint_params: true,
            active_tolerance: 1e-6,
        }
    }
}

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
}

/// The physically consistent standard parameters and how they were found.
#[derive(Debug, Clone)]
pub struct PhysicalSolution {
    /// The outcome.
    pub status: PhysicalStatus,
    /// clarabel's own status (the value; [`PhysicalSolution::status`] is ours).
    pub solver_status: SolverStatus,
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
        let fin = |x: f64| {
            if x.is_finite() {
                json!(x)
            } else {
                serde_json::Value::Null
            }
        };
        json!({
            "status": format!("{:?}", self.status),
            "solver_status": format!("{:?}", self.solver_status),
            "solve_time_s": self.solve_time,
            "iterations": self.iterations,
            "data_term": fin(self.data_term),
            "prior_term": fin(self.prior_term),
            "rmse": fin(self.fit.rmse),
            "rmse_per_joint": self.fit.rmse_per_joint.iter().map(|&x| fin(x)).collect::<Vec<_>>(),
            "correlation": fin(self.fit.correlation),
            "min_pseudo_inertia_eigenvalue": fin(self.min_eigenvalue()),
            "bodies": self.bodies.iter().map(|b| {
                let i = Inertia::from_params(&b.params);
                json!({
                    "joint": b.joint,
                    "mass": fin(i.mass),
                    "com": i.com.iter().map(|&x| fin(x)).collect::<Vec<_>>(),
                    "min_pseudo_inertia_eigenvalue": fin(b.min_pseudo_inertia_eigenvalue),
                    "physical": b.defect.is_none(),
                    "defect": b.defect,
                })
            }).collect::<Vec<_>>(),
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

/// The solve, with `ls`'s unknowns `x = map phi` (`None`: `x = phi`).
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
    let nj = ls.rows().n_joints();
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
    let weights = opts.weights.clone().unwrap_or_else(|| vec![1.0; nj]);
    let bodies = body_columns(model, layout)?;
    let name = |b: usize| model.joints[b].name.clone();

    // Linear constraints.
    let mut ineq: Vec<Linear> = Vec::new();
    let mut eq: Vec<Linear> = Vec::new();
    for bc in &bodies {
        let b = bc.body;
        let m = bc.cols[0];
        if let Some(Some((lo, hi))) = opts.mass_bounds.get(b) {
            if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
                return Err(PhysicalError::Option(format!(
                    "mass bounds of joint `{}`: [{lo}, {hi}] is not an interval",
                    name(b)
                )));
            }
            ineq.push(Linear {
                name: format!("mass_lower[{}]", name(b)),
                g: vec![(m, -1.0)],
                h: -lo,
            });
            ineq.push(Linear {
                name: format!("mass_upper[{}]", name(b)),
                g: vec![(m, 1.0)],
                h: *hi,
            });
        }
        if let Some(Some((lo, hi))) = opts.com_bounds.get(b) {
            for k in 0..3 {
                if !(lo[k].is_finite() && hi[k].is_finite() && lo[k] <= hi[k]) {
                    return Err(PhysicalError::Option(format!(
                        "centre-of-mass bounds of joint `{}`, axis {}: [{}, {}] is not an interval",
                        name(b),
                        ["x", "y", "z"][k],
                        lo[k],
                        hi[k]
                    )));
                }
                let h = bc.cols[1 + k];
                let axis = ["x", "y", "z"][k];
                // h_k <= hi_k m  and  lo_k m <= h_k.
                ineq.push(Linear {
                    name: format!("com_{axis}_upper[{}]", name(b)),
                    g: vec![(h, 1.0), (m, -hi[k])],
                    h: 0.0,
                });
                ineq.push(Linear {
                    name: format!("com_{axis}_lower[{}]", name(b)),
                    g: vec![(h, -1.0), (m, lo[k])],
                    h: 0.0,
                });
            }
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
    let names = layout.names(model, figaroh_codegen::params::NameStyle::Figaroh);
    if opts.nonneg_joint_params {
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
    // Sampled directions (paper formulation): one group per body.
    let mut sampled_groups: Vec<(String, std::ops::Range<usize>)> = Vec::new();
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
        for bc in &bodies {
            if model.joints[bc.body].body.mass == 0.0 {
                continue;
            }
            let b = bc.body;
            ineq.push(Linear {
                name: format!("mass_positive[{}]", name(b)),
                g: vec![(bc.cols[0], -1.0)],
                h: 0.0,
            });
            let s = ineq.len();
            for _ in 0..directions {
                let mut v = [rng.normal(), rng.normal(), rng.normal()];
                let nv = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
                for x in &mut v {
                    *x /= nv;
                }
                // -(v^T I v) <= -epsilon; I entries Ixx Ixy Iyy Ixz Iyz Izz = cols 4..10.
                let c = &bc.cols;
                ineq.push(Linear {
                    name: format!("inertia_direction[{}]", name(b)),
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
            sampled_groups.push((format!("inertia_direction[{}]", name(b)), s..ineq.len()));
        }
    }
    let ineq: Vec<Linear> = ineq.into_iter().map(Linear::normalised).collect();
    let eq: Vec<Linear> = eq.into_iter().map(Linear::normalised).collect();
    let lmi = matches!(opts.formulation, Formulation::PseudoInertia);

    // The compressed data term, in the standard parameters: R (x = map phi).
    let all: Vec<usize> = (0..ls.n_columns()).collect();
    let (r, z, rho2) = ls
        .weighted_factor(&all, &weights)
        .map_err(PhysicalError::Solve)?;
    let r = match map {
        Some(m) => &r * m,
        None => r,
    };
    // Drop the rows of R that are exactly zero (columns never excited).
    let rows_r: Vec<usize> = (0..r.nrows())
        .filter(|&i| r.row(i).iter().any(|v| *v != 0.0) || z[i] != 0.0)
        .collect();
    let pr = rows_r.len();
    // Not rescaled: clarabel's objective is then the excess `||R phi - z||^2` over
    // the unconstrained least squares (plus the prior), which its absolute gap
    // tolerance resolves; dividing by the torques' norm made it stop early in the
    // directions only the prior decides.

    // clarabel: variables x = [phi; y] with y = R phi - z (the compressed residual),
    // minimise ||y||^2 + alpha ||phi - phi_ref||^2 (a diagonal quadratic: R^T R is
    // never formed), s = b - A x in Zero(pr + eq) x Nonneg(ineq) x PSD(4) per body.
    let nx = n + pr;
    let n_psd = if lmi { bodies.len() * packed_len(4) } else { 0 };
    let n_zero = pr + eq.len();
    let m_rows = n_zero + ineq.len() + n_psd;
    let mut trip_i = Vec::new();
    let mut trip_j = Vec::new();
    let mut trip_v = Vec::new();
    let mut b = vec![0.0; m_rows];
    let mut push = |i: usize, j: usize, v: f64| {
        if v != 0.0 {
            trip_i.push(i);
            trip_j.push(j);
            trip_v.push(v);
        }
    };
    let mut row = 0;
    for (k, &i) in rows_r.iter().enumerate() {
        for j in 0..n {
            push(row, j, r[(i, j)]);
        }
        push(row, n + k, -1.0);
        b[row] = z[i];
        row += 1;
    }
    for l in eq.iter().chain(&ineq) {
        for &(c, v) in &l.g {
            push(row, c, v);
        }
        b[row] = l.h;
        row += 1;
    }
    let psd0 = row;
    if lmi {
        for bc in &bodies {
            for cc in 0..4 {
                for rr in 0..=cc {
                    let k = row + packed_index(rr, cc);
                    let s = packed_scale(rr, cc);
                    for (p, &col) in bc.cols.iter().enumerate() {
                        push(k, col, -s * PSEUDO_COEFF[rr][cc][p]);
                    }
                }
            }
            row += packed_len(4);
        }
    }
    debug_assert_eq!(row, m_rows);
    let a = CscMatrix::new_from_triplets(m_rows, nx, trip_i, trip_j, trip_v);
    let pdiag: Vec<f64> = (0..nx)
        .map(|i| if i < n { 2.0 * opts.alpha } else { 2.0 })
        .collect();
    let p = CscMatrix::new_from_triplets(nx, nx, (0..nx).collect(), (0..nx).collect(), pdiag);
    let q: Vec<f64> = (0..nx)
        .map(|i| {
            if i < n {
                -2.0 * opts.alpha * phi_ref[i]
            } else {
                0.0
            }
        })
        .collect();
    let mut cones = Vec::new();
    if n_zero > 0 {
        cones.push(SupportedConeT::ZeroConeT(n_zero));
    }
    if !ineq.is_empty() {
        cones.push(SupportedConeT::NonnegativeConeT(ineq.len()));
    }
    if lmi {
        for _ in &bodies {
            cones.push(SupportedConeT::PSDTriangleConeT(4));
        }
    }
    let settings = DefaultSettings {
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
    };
    // The BLAS/LAPACK routines of the PSD cone come from figaroh-lapack.
    #[cfg(feature = "lapack")]
    figaroh_lapack::ensure_linked();
    let mut solver =
        DefaultSolver::new(&p, &q, &a, &b, &cones, settings).map_err(PhysicalError::Solver)?;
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
    let mut phi = DVector::from_column_slice(&sol.x[..n]);
    // With the LMI, each body's parameters are read off clarabel's PSD slack rather
    // than its `x`: the map from the 10 parameters to the pseudo-inertia is one to one,
    // the interior-point iterates keep the slack strictly inside the cone, and the two
    // differ only by the primal residual (reported). A body at the boundary (a flat or
    // thin body) then stays physical instead of missing it by the solver's tolerance.
    let mut primal_residual: f64 = 0.0;
    if lmi {
        for (i, bc) in bodies.iter().enumerate() {
            let sb = &sol.s[psd0 + i * 10..psd0 + (i + 1) * 10];
            let params = params_of_pseudo_inertia(&super::psd::unpack(sb, 4));
            for (k, &c) in bc.cols.iter().enumerate() {
                primal_residual = primal_residual.max((phi[c] - params[k]).abs());
                phi[c] = params[k];
            }
        }
    }

    // Reports.
    let pv = phi.as_slice();
    let mut constraints = Vec::new();
    let tol = opts.active_tolerance;
    for (k, l) in eq.iter().enumerate() {
        constraints.push(ConstraintReport {
            name: l.name.clone(),
            slack: l.h - l.value(pv),
            dual: sol.z[pr + k],
            active: true,
        });
    }
    let in_group = |k: usize| sampled_groups.iter().position(|(_, r)| r.contains(&k));
    for (k, l) in ineq.iter().enumerate() {
        if in_group(k).is_some() {
            continue;
        }
        let slack = l.h - l.value(pv);
        constraints.push(ConstraintReport {
            name: l.name.clone(),
            slack,
            dual: sol.z[pr + eq.len() + k],
            active: slack <= tol,
        });
    }
    for (gname, range) in &sampled_groups {
        let (mut slack, mut dual) = (f64::INFINITY, 0.0f64);
        for k in range.clone() {
            slack = slack.min(ineq[k].h - ineq[k].value(pv));
            dual = dual.max(sol.z[pr + eq.len() + k]);
        }
        constraints.push(ConstraintReport {
            name: gname.clone(),
            slack,
            dual,
            active: slack <= tol,
        });
    }
    let mut body_reports = Vec::new();
    for (i, bc) in bodies.iter().enumerate() {
        let params: Params = std::array::from_fn(|k| pv[bc.cols[k]]);
        let lam = min_pseudo_inertia_eigenvalue(&params);
        if lmi {
            let j = super::inertia::pseudo_inertia(&params);
            let lmax = j.symmetric_eigenvalues().max();
            let zk = &sol.z[psd0 + i * 10..psd0 + (i + 1) * 10];
            let zm = super::psd::unpack(zk, 4);
            let dual = zm.symmetric_eigenvalues().max();
            constraints.push(ConstraintReport {
                name: format!("pseudo_inertia[{}] psd", name(bc.body)),
                slack: lam,
                dual,
                active: lam <= tol * lmax.abs().max(f64::MIN_POSITIVE),
            });
        }
        body_reports.push(BodyReport {
            body: bc.body,
            joint: name(bc.body),
            params,
            min_pseudo_inertia_eigenvalue: lam,
            defect: body_defect(&params),
        });
    }
    let resid = &r * &phi - &z;
    let data_term = resid.norm_squared() + rho2;
    let dref = &phi - DVector::from_column_slice(phi_ref);
    let prior_term = opts.alpha * dref.norm_squared();
    let x = match map {
        Some(m) => m * &phi,
        None => phi.clone(),
    };
    let fit = ls.evaluate(&all, &x).map_err(PhysicalError::Solve)?;
    Ok(PhysicalSolution {
        status,
        solver_status: sol.status,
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
