//! The nonlinear programs of `figaroh excite motion`: one static posture (step 1) or
//! one spline segment (step 2), their D-criterion stacked on what came before, and
//! their constraints at every sample, with derivatives.
//!
//! - Criterion: `f = -log det(A0 + sum_s Y_s^T Y_s + delta I)` with `Y_s` the base
//!   regressor rows of the active joints at sample `s` (the static model's for step 1),
//!   `A0` the information of the postures or segments already designed. Its gradient is
//!   `-2 sum_s <Y_s M^-1, dY_s/dx>`, with `dY_s/dx` by dual numbers (one forward pass per
//!   variable that moves sample `s`: the spline makes `(q, v, a)` of a sample linear in
//!   the waypoints, so the seed of a waypoint is its basis weights).
//! - Torques with the nominal parameters `tau_s = Y_s beta` (beta: the nominal base
//!   values; `Y_b beta = Y phi` for every standard `phi` with those base values), from
//!   the same passes.
//! - Positions and velocities: linear in the waypoints (basis rows).
//! - Collision distances and the tool frame's position in its box: central differences
//!   in the joint angles (hand-written geometry, piecewise smooth), only at samples
//!   within 0.2 m of their bound.
//!
//! Every constraint is scaled to order one (`<= 0` feasible); [`Kind`] says which is
//! which, for the margins the summary reports in physical units.

use super::spline::SplineBasis;
use crate::collision::{CollisionModel, CollisionWorkspace};
use crate::identification::model::IdentModel;
use crate::solve::sqp::{Evaluation, Problem};
use figaroh_codegen::algo::{forward_kinematics, frame_placement, Workspace, GRAVITY};
use figaroh_codegen::model::JointKind;
use figaroh_codegen::params::{regressor_entries_into, RegressorWorkspace};
use figaroh_codegen::scalar::{Dual, Scalar};
use nalgebra::DMatrix;

/// Scale of distance constraints [m].
const DISTANCE_SCALE: f64 = 0.1;
/// Geometric constraints farther than this from their bound get no derivative [m].
const ACTIVE_DISTANCE: f64 = 0.2;
/// Step of the central differences of geometric constraints [rad or m].
const FD_STEP: f64 = 1e-6;
/// The solver holds every limit this much inside (relative to the range or the limit),
/// so that the margins reported against the limits are positive, not `-1e-12`.
pub(crate) const LIMIT_CUSHION: f64 = 1e-4;
/// The same for distances, in units of `DISTANCE_SCALE` (2 mm): the whole spline is
/// checked at four times the sampling, where an active distance dips between samples
/// (at its minimum, by about `|d''| (ts/2)^2 / 2`, 0.5 mm at 10 m/s^2 and 50 Hz).
const GEOMETRIC_CUSHION: f64 = 2e-2;

/// A constraint's kind.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// A joint position limit.
    Position,
    /// A joint velocity limit.
    Velocity,
    /// A joint torque limit (nominal parameters).
    Torque,
    /// The smallest distance of a collision pair.
    Collision,
    /// The tool frame's box.
    Workspace,
}

impl Kind {
    /// All kinds, in report order.
    pub const ALL: [Kind; 5] = [
        Kind::Position,
        Kind::Velocity,
        Kind::Torque,
        Kind::Collision,
        Kind::Workspace,
    ];

    /// The name in reports.
    pub fn name(self) -> &'static str {
        match self {
            Kind::Position => "position",
            Kind::Velocity => "velocity",
            Kind::Torque => "torque",
            Kind::Collision => "collision",
            Kind::Workspace => "workspace",
        }
    }
}

/// The (softened) limits of the active joints.
#[derive(Clone, Debug)]
pub struct Limits {
    /// Lower positions.
    pub lower: Vec<f64>,
    /// Upper positions.
    pub upper: Vec<f64>,
    /// Largest speeds (`None`: not limited).
    pub velocity: Option<Vec<f64>>,
    /// Largest torques (`None`: not limited).
    pub torque: Option<Vec<f64>>,
}

/// The base regressor of a model, as entries.
#[derive(Clone, Debug)]
pub(crate) struct BaseRows {
    /// The identification model.
    pub model: IdentModel,
    /// Nominal base values.
    pub beta: Vec<f64>,
    /// Regressor entries `(velocity row, layout column)` computed per sample.
    entries: Vec<(usize, usize)>,
    /// Where each entry goes in `Y_s`: `(active joint, base column)`.
    pos: Vec<(usize, usize)>,
}

impl BaseRows {
    /// The entries of `model`'s base regressor.
    pub(crate) fn new(model: IdentModel) -> Self {
        let beta = model.base.base_values(&model.nominal);
        let mut entries = Vec::new();
        let mut pos = Vec::new();
        for (i, cols) in model.row_columns.iter().enumerate() {
            for &k in cols {
                entries.push((model.rows[i], model.base.independent[k]));
                pos.push((i, k));
            }
        }
        BaseRows {
            model,
            beta,
            entries,
            pos,
        }
    }

    /// Number of base parameters.
    pub(crate) fn n_base(&self) -> usize {
        self.model.n_base()
    }

    /// Active joints.
    pub(crate) fn nj(&self) -> usize {
        self.model.active.len()
    }
}

/// The geometric constraints: collisions and the tool frame's box.
pub(crate) struct Geometry {
    /// The collision model and the smallest distance allowed [m].
    pub collision: Option<(CollisionModel, f64)>,
    /// The frame and its box `[lo, hi]` [m], in the world frame.
    pub workspace: Option<(usize, [f64; 3], [f64; 3])>,
}

impl Geometry {
    /// Constraints per sample.
    pub(crate) fn len(&self) -> usize {
        self.collision.as_ref().map_or(0, |(c, _)| c.pairs().len())
            + if self.workspace.is_some() { 6 } else { 0 }
    }

    /// Whether there is none.
    pub(crate) fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// Per-evaluation buffers.
pub(crate) struct Buffers {
    rws: RegressorWorkspace<f64>,
    rwd: RegressorWorkspace<Dual>,
    q: Vec<f64>,
    qd: Vec<Dual>,
    fk: Workspace<f64>,
    col: Option<CollisionWorkspace>,
    /// Velocities and accelerations of every joint (inactive ones stay 0).
    v: Vec<f64>,
    a: Vec<f64>,
    vd: Vec<Dual>,
    ad: Vec<Dual>,
    /// The active joints' seeded values.
    thd: Vec<Dual>,
    /// One sample's regressor entries.
    entries: Vec<f64>,
}

impl Buffers {
    /// Sized for `rows` and `geometry`.
    pub(crate) fn new(rows: &BaseRows, geometry: &Geometry) -> Self {
        let m = &rows.model.model;
        Buffers {
            rws: RegressorWorkspace::new(m),
            rwd: RegressorWorkspace::new(m),
            q: m.neutral(),
            qd: m.neutral().into_iter().map(Dual::from_f64).collect(),
            fk: Workspace::new(m),
            col: geometry.collision.as_ref().map(|(c, _)| c.workspace()),
            v: vec![0.0; m.nv],
            a: vec![0.0; m.nv],
            vd: vec![Dual::default(); m.nv],
            ad: vec![Dual::default(); m.nv],
            thd: vec![Dual::default(); rows.nj()],
            entries: vec![0.0; rows.entries.len()],
        }
    }
}

/// One sample's state and how the variables move it: `(variable, joint, dq, dv, da)`.
struct Sample<'a> {
    theta: &'a [f64],
    v: &'a [f64],
    a: &'a [f64],
    seeds: Vec<(usize, usize, f64, f64, f64)>,
}

/// Writes the configuration of the active joints' values into `q` (others untouched).
fn fill_q<S: Scalar>(model: &IdentModel, theta: &[S], q: &mut [S]) {
    for (i, &j) in model.active.iter().enumerate() {
        let jt = &model.model.joints[j];
        match jt.kind {
            JointKind::RevoluteUnbounded(_) => {
                let (s, c) = theta[i].sin_cos();
                q[jt.idx_q] = c;
                q[jt.idx_q + 1] = s;
            }
            _ => q[jt.idx_q] = theta[i],
        }
    }
}

/// `Y_s` (active joints x base parameters, dense) at a state.
pub(crate) fn dense_rows(
    rows: &BaseRows,
    b: &mut Buffers,
    theta: &[f64],
    v: &[f64],
    a: &[f64],
) -> DMatrix<f64> {
    let m = &rows.model;
    fill_q(m, theta, &mut b.q);
    for (i, &r) in m.rows.iter().enumerate() {
        b.v[r] = v[i];
        b.a[r] = a[i];
    }
    // (the f64 path, as the derivatives: a compiled standard regressor would only
    // speed up the value passes)
    regressor_entries_into(
        &m.model,
        &m.layout,
        &mut b.rws,
        &b.q,
        &b.v,
        &b.a,
        GRAVITY,
        &rows.entries,
        &mut b.entries,
    );
    let mut y = DMatrix::zeros(rows.nj(), rows.n_base());
    for (e, &(i, k)) in rows.pos.iter().enumerate() {
        y[(i, k)] = b.entries[e];
    }
    y
}

/// The geometric margins [m] at `theta` (collision pairs less the smallest distance,
/// then the box's six faces) into `raw`.
pub(crate) fn geometric_raw(
    rows: &BaseRows,
    geometry: &Geometry,
    b: &mut Buffers,
    theta: &[f64],
    raw: &mut [f64],
) {
    let mut out = vec![0.0; raw.len()];
    geometric(rows, geometry, b, theta, &mut out, raw);
}

/// `dY_s` along one seed, as entries (same order as `rows.pos`).
#[allow(clippy::too_many_arguments)]
fn base_rows_du(
    rows: &BaseRows,
    b: &mut Buffers,
    s: &Sample,
    joint: usize,
    dq: f64,
    dv: f64,
    da: f64,
    out: &mut [Dual],
) {
    let m = &rows.model;
    let seed = |i: usize, x: f64, d: f64| Dual::new(x, if i == joint { d } else { 0.0 });
    for (i, t) in b.thd.iter_mut().enumerate() {
        *t = seed(i, s.theta[i], dq);
    }
    fill_q(m, &b.thd, &mut b.qd);
    for (i, &r) in m.rows.iter().enumerate() {
        b.vd[r] = seed(i, s.v[i], dv);
        b.ad[r] = seed(i, s.a[i], da);
    }
    regressor_entries_into(
        &m.model,
        &m.layout,
        &mut b.rwd,
        &b.qd,
        &b.vd,
        &b.ad,
        GRAVITY,
        &rows.entries,
        out,
    );
}

/// The geometric constraint values at `theta` (scaled, `<= 0` feasible) into `out`,
/// and the raw margins [m] into `raw`.
fn geometric(
    rows: &BaseRows,
    geometry: &Geometry,
    b: &mut Buffers,
    theta: &[f64],
    out: &mut [f64],
    raw: &mut [f64],
) {
    fill_q(&rows.model, theta, &mut b.q);
    let mut k = 0;
    if let (Some((c, dmin)), Some(ws)) = (&geometry.collision, b.col.as_mut()) {
        let n = c.pairs().len();
        c.pair_distances_in(ws, &b.q, &mut raw[..n]);
        for p in 0..n {
            // (an untested pair's infinity stays far from its bound)
            raw[p] -= dmin;
            out[p] = (-raw[p] / DISTANCE_SCALE).max(-1e3) + GEOMETRIC_CUSHION;
        }
        k = n;
    }
    if let Some((frame, lo, hi)) = &geometry.workspace {
        forward_kinematics(&rows.model.model, &mut b.fk, &b.q);
        let p = frame_placement(&rows.model.model, &b.fk, *frame).trans.0;
        for ax in 0..3 {
            raw[k + 2 * ax] = p[ax] - lo[ax];
            raw[k + 2 * ax + 1] = hi[ax] - p[ax];
        }
        for i in k..k + 6 {
            out[i] = -raw[i] / DISTANCE_SCALE + GEOMETRIC_CUSHION;
        }
    }
}

/// The criterion and constraints of a set of samples.
pub(crate) struct Evaluator<'a> {
    /// The base regressor.
    pub rows: &'a BaseRows,
    /// Limits.
    pub limits: &'a Limits,
    /// Collisions and box.
    pub geometry: &'a Geometry,
    /// The information already designed (`nb x nb`).
    pub a0: &'a DMatrix<f64>,
    /// `delta` of the criterion.
    pub delta: f64,
    /// Whether position rows are constraints (step 2; step 1 has bounds).
    pub positions: bool,
    /// The criterion.
    pub criterion: super::config::Criterion,
}

/// The kinds of an evaluation's constraints, in order, and their raw margins.
#[derive(Clone, Debug, Default)]
pub(crate) struct Margins {
    /// Per constraint, its kind.
    pub kinds: Vec<Kind>,
    /// Per constraint, its margin in physical units (>= 0 holds).
    pub raw: Vec<f64>,
}

impl Margins {
    /// The smallest margin of `kind` (`None`: no such constraint).
    pub(crate) fn min(&self, kind: Kind) -> Option<f64> {
        self.kinds
            .iter()
            .zip(&self.raw)
            .filter(|(k, _)| **k == kind)
            .map(|(_, r)| *r)
            .fold(None, |m: Option<f64>, r| Some(m.map_or(r, |m| m.min(r))))
    }
}

impl<'a> Evaluator<'a> {
    /// The evaluator of `rows` under `limits` and `geometry`, stacked on `a0`.
    pub(crate) fn new(
        rows: &'a BaseRows,
        limits: &'a Limits,
        geometry: &'a Geometry,
        a0: &'a DMatrix<f64>,
        delta: f64,
        positions: bool,
        criterion: super::config::Criterion,
    ) -> Self {
        Evaluator {
            rows,
            limits,
            geometry,
            a0,
            delta,
            positions,
            criterion,
        }
    }

    /// Evaluates samples; `n` variables.
    fn run(
        &self,
        b: &mut Buffers,
        samples: &[Sample],
        n: usize,
        derivatives: bool,
        margins: Option<&mut Margins>,
    ) -> Evaluation {
        let nj = self.rows.nj();
        let nb = self.rows.n_base();
        let ng = self.geometry.len();
        let ys: Vec<DMatrix<f64>> = samples
            .iter()
            .map(|s| dense_rows(self.rows, b, s.theta, s.v, s.a))
            .collect();
        let mut m = self.a0.clone();
        for y in &ys {
            m += y.transpose() * y;
        }
        for i in 0..nb {
            m[(i, i)] += self.delta;
        }
        let chol = nalgebra::Cholesky::new(m);
        // The criterion and the matrix `G` of its gradient `-2 sum_s <Y_s G, dY_s/dx>`:
        // `-log det M`: `G = M^-1`; `sum_i log (M^-1)_ii`: `G = M^-1 diag(1 / (M^-1)_ii) M^-1`.
        let (f, minv) = match (&chol, self.criterion) {
            (None, _) => (f64::INFINITY, None),
            (Some(c), super::config::Criterion::DOptimal) => (
                -2.0 * c.l().diagonal().iter().map(|d| d.ln()).sum::<f64>(),
                derivatives.then(|| c.inverse()),
            ),
            (Some(c), super::config::Criterion::Marginal) => {
                let inv = c.inverse();
                let f = (0..nb).map(|i| inv[(i, i)].ln()).sum::<f64>();
                let g = derivatives.then(|| {
                    let d = nalgebra::DVector::from_fn(nb, |i, _| 1.0 / inv[(i, i)]);
                    &inv * DMatrix::from_diagonal(&d) * &inv
                });
                (f, g)
            }
        };
        // Constraints.
        let per_sample = if self.positions { 2 * nj } else { 0 }
            + self.limits.velocity.as_ref().map_or(0, |_| 2 * nj)
            + self.limits.torque.as_ref().map_or(0, |_| 2 * nj)
            + ng;
        let mc = per_sample * samples.len();
        let mut g = vec![0.0; mc];
        let mut raw = vec![0.0; mc];
        let mut kinds = Vec::with_capacity(mc);
        let mut jac = if derivatives {
            vec![0.0; mc * n]
        } else {
            Vec::new()
        };
        let mut grad = if derivatives {
            vec![0.0; n]
        } else {
            Vec::new()
        };
        let mut du = vec![Dual::default(); self.rows.entries.len()];
        let mut gbuf = vec![0.0; ng];
        let mut graw = vec![0.0; ng];
        let mut gp = vec![0.0; ng];
        let mut gm = vec![0.0; ng];
        for (si, s) in samples.iter().enumerate() {
            let r0 = si * per_sample;
            let mut r = r0;
            let tau = &ys[si] * nalgebra::DVector::from_column_slice(&self.rows.beta);
            let lim = self.limits;
            // positions
            if self.positions {
                for j in 0..nj {
                    let range = (lim.upper[j] - lim.lower[j]).max(1e-9);
                    g[r] = (lim.lower[j] - s.theta[j]) / range + LIMIT_CUSHION;
                    raw[r] = s.theta[j] - lim.lower[j];
                    g[r + 1] = (s.theta[j] - lim.upper[j]) / range + LIMIT_CUSHION;
                    raw[r + 1] = lim.upper[j] - s.theta[j];
                    kinds.extend([Kind::Position; 2]);
                    if derivatives {
                        for &(k, jj, cq, _, _) in &s.seeds {
                            if jj == j {
                                jac[r * n + k] = -cq / range;
                                jac[(r + 1) * n + k] = cq / range;
                            }
                        }
                    }
                    r += 2;
                }
            }
            if let Some(vmax) = &lim.velocity {
                for j in 0..nj {
                    g[r] = s.v[j] / vmax[j] - 1.0 + LIMIT_CUSHION;
                    g[r + 1] = -s.v[j] / vmax[j] - 1.0 + LIMIT_CUSHION;
                    raw[r] = vmax[j] - s.v[j];
                    raw[r + 1] = vmax[j] + s.v[j];
                    kinds.extend([Kind::Velocity; 2]);
                    if derivatives {
                        for &(k, jj, _, cv, _) in &s.seeds {
                            if jj == j {
                                jac[r * n + k] = cv / vmax[j];
                                jac[(r + 1) * n + k] = -cv / vmax[j];
                            }
                        }
                    }
                    r += 2;
                }
            }
            let rt = r;
            if let Some(tmax) = &lim.torque {
                for j in 0..nj {
                    g[r] = tau[j] / tmax[j] - 1.0 + LIMIT_CUSHION;
                    g[r + 1] = -tau[j] / tmax[j] - 1.0 + LIMIT_CUSHION;
                    raw[r] = tmax[j] - tau[j];
                    raw[r + 1] = tmax[j] + tau[j];
                    kinds.extend([Kind::Torque; 2]);
                    r += 2;
                }
            }
            let rg = r;
            if ng > 0 {
                geometric(self.rows, self.geometry, b, s.theta, &mut gbuf, &mut graw);
                g[rg..rg + ng].copy_from_slice(&gbuf);
                raw[rg..rg + ng].copy_from_slice(&graw);
                if let Some((c, _)) = &self.geometry.collision {
                    kinds.extend(std::iter::repeat_n(Kind::Collision, c.pairs().len()));
                }
                if self.geometry.workspace.is_some() {
                    kinds.extend([Kind::Workspace; 6]);
                }
            }
            if !derivatives {
                continue;
            }
            // Criterion and torques: one dual pass per seed.
            if let Some(minv) = &minv {
                let gs = &ys[si] * minv;
                let mut dtau = vec![0.0; nj];
                for &(k, j, cq, cv, ca) in &s.seeds {
                    base_rows_du(self.rows, b, s, j, cq, cv, ca, &mut du);
                    dtau.iter_mut().for_each(|x| *x = 0.0);
                    let mut acc = 0.0;
                    for (e, &(i, col)) in self.rows.pos.iter().enumerate() {
                        acc += gs[(i, col)] * du[e].du;
                        dtau[i] += du[e].du * self.rows.beta[col];
                    }
                    grad[k] += -2.0 * acc;
                    if let Some(tmax) = &lim.torque {
                        for i in 0..nj {
                            jac[(rt + 2 * i) * n + k] = dtau[i] / tmax[i];
                            jac[(rt + 2 * i + 1) * n + k] = -dtau[i] / tmax[i];
                        }
                    }
                }
            }
            // Geometry: central differences in the joints, near the bounds only.
            if ng > 0 && graw.iter().any(|&x| x < ACTIVE_DISTANCE) {
                let mut th = s.theta.to_vec();
                for j in 0..nj {
                    if !s
                        .seeds
                        .iter()
                        .any(|&(_, jj, cq, _, _)| jj == j && cq != 0.0)
                    {
                        continue;
                    }
                    th[j] = s.theta[j] + FD_STEP;
                    geometric(self.rows, self.geometry, b, &th, &mut gp, &mut graw);
                    th[j] = s.theta[j] - FD_STEP;
                    geometric(self.rows, self.geometry, b, &th, &mut gm, &mut graw);
                    th[j] = s.theta[j];
                    for p in 0..ng {
                        let d = (gp[p] - gm[p]) / (2.0 * FD_STEP);
                        if !d.is_finite() {
                            continue;
                        }
                        for &(k, jj, cq, _, _) in &s.seeds {
                            if jj == j {
                                jac[(rg + p) * n + k] += cq * d;
                            }
                        }
                    }
                }
            }
        }
        if let Some(mg) = margins {
            mg.kinds = kinds;
            mg.raw = raw;
        }
        Evaluation { f, g, grad, jac }
    }

    /// The information `sum_s Y_s^T Y_s` of samples (no `delta`, no `A0`).
    pub(crate) fn information(
        &self,
        b: &mut Buffers,
        states: &[(Vec<f64>, Vec<f64>, Vec<f64>)],
    ) -> DMatrix<f64> {
        let nb = self.rows.n_base();
        let mut m = DMatrix::zeros(nb, nb);
        for (t, v, a) in states {
            let y = dense_rows(self.rows, b, t, v, a);
            m += y.transpose() * y;
        }
        m
    }
}

/// Step 1: one static posture (the active joints' values), stacked on `a0`.
pub(crate) struct PostureProblem<'a> {
    /// The evaluator (static base regressor).
    pub eval: Evaluator<'a>,
    /// Buffers.
    pub buffers: Buffers,
    /// The variables' bounds: the position limits, narrowed to what a segment from the
    /// previous posture can reach at rest-to-rest speeds within the velocity limits.
    pub bounds: (Vec<f64>, Vec<f64>),
}

impl Problem for PostureProblem<'_> {
    fn n(&self) -> usize {
        self.eval.rows.nj()
    }
    fn bounds(&self) -> (Vec<f64>, Vec<f64>) {
        self.bounds.clone()
    }
    fn evaluate(&mut self, x: &[f64], derivatives: bool) -> Evaluation {
        let nj = x.len();
        let zeros = vec![0.0; nj];
        let s = Sample {
            theta: x,
            v: &zeros,
            a: &zeros,
            seeds: (0..nj).map(|j| (j, j, 1.0, 0.0, 0.0)).collect(),
        };
        self.eval
            .run(&mut self.buffers, &[s], nj, derivatives, None)
    }
}

impl PostureProblem<'_> {
    /// The margins at `x`.
    pub(crate) fn margins(&mut self, x: &[f64]) -> Margins {
        let nj = x.len();
        let zeros = vec![0.0; nj];
        let s = Sample {
            theta: x,
            v: &zeros,
            a: &zeros,
            seeds: Vec::new(),
        };
        let mut m = Margins::default();
        self.eval
            .run(&mut self.buffers, &[s], nj, false, Some(&mut m));
        m
    }
}

/// Step 2: one spline segment; its waypoints `fixed` (given values) or free (the
/// variables, waypoint-major: `x[f * nj + j]` for the `f`-th free waypoint).
pub(crate) struct SegmentProblem<'a> {
    /// The evaluator (dynamic base regressor).
    pub eval: Evaluator<'a>,
    /// Buffers.
    pub buffers: Buffers,
    /// The spline basis of a segment.
    pub basis: &'a SplineBasis,
    /// Per waypoint, its values if fixed.
    pub fixed: Vec<Option<Vec<f64>>>,
    /// The first sample in the criterion (1 after the first segment: its first sample
    /// is the previous segment's last).
    pub first_sample: usize,
}

impl<'a> SegmentProblem<'a> {
    /// The segment of `basis` with the waypoints `fixed` (`None`: free).
    pub(crate) fn new(
        eval: Evaluator<'a>,
        basis: &'a SplineBasis,
        fixed: Vec<Option<Vec<f64>>>,
        first_sample: usize,
    ) -> Self {
        SegmentProblem {
            buffers: Buffers::new(eval.rows, eval.geometry),
            eval,
            basis,
            fixed,
            first_sample,
        }
    }

    /// Indices of the free waypoints.
    fn free(&self) -> Vec<usize> {
        (0..self.fixed.len())
            .filter(|&i| self.fixed[i].is_none())
            .collect()
    }

    /// The waypoints (`knots x nj`) of the variables `x`.
    pub(crate) fn waypoints(&self, x: &[f64]) -> Vec<Vec<f64>> {
        let nj = self.eval.rows.nj();
        let mut f = 0;
        self.fixed
            .iter()
            .map(|w| match w {
                Some(w) => w.clone(),
                None => {
                    f += 1;
                    x[(f - 1) * nj..f * nj].to_vec()
                }
            })
            .collect()
    }

    /// The sampled states `(theta, v, a)` of the waypoints `w`, from sample `first`.
    pub(crate) fn states(
        &self,
        w: &[Vec<f64>],
        first: usize,
    ) -> Vec<(Vec<f64>, Vec<f64>, Vec<f64>)> {
        let nj = self.eval.rows.nj();
        let b = self.basis;
        (first..b.len())
            .map(|s| {
                let comb = |row: &[f64]| -> Vec<f64> {
                    (0..nj)
                        .map(|j| (0..b.knots).map(|i| row[i] * w[i][j]).sum())
                        .collect()
                };
                (comb(&b.q[s]), comb(&b.v[s]), comb(&b.a[s]))
            })
            .collect()
    }

    fn run(&mut self, x: &[f64], derivatives: bool, margins: Option<&mut Margins>) -> Evaluation {
        let nj = self.eval.rows.nj();
        let w = self.waypoints(x);
        let free = self.free();
        let states = self.states(&w, self.first_sample);
        let b = self.basis;
        let samples: Vec<Sample> = states
            .iter()
            .enumerate()
            .map(|(si, (t, v, a))| {
                let s = si + self.first_sample;
                let mut seeds = Vec::new();
                if derivatives {
                    for (f, &i) in free.iter().enumerate() {
                        let (cq, cv, ca) = (b.q[s][i], b.v[s][i], b.a[s][i]);
                        if cq != 0.0 || cv != 0.0 || ca != 0.0 {
                            for j in 0..nj {
                                seeds.push((f * nj + j, j, cq, cv, ca));
                            }
                        }
                    }
                }
                Sample {
                    theta: t,
                    v,
                    a,
                    seeds,
                }
            })
            .collect();
        let n = free.len() * nj;
        let mut mg = Margins::default();
        let mut ev = self.eval.run(
            &mut self.buffers,
            &samples,
            n,
            derivatives,
            margins.is_some().then_some(&mut mg),
        );
        self.extremes(&w, &free, n, derivatives, &mut ev, &mut mg);
        if let Some(m) = margins {
            *m = mg;
        }
        ev
    }

    /// Appends the position and velocity limits at the spline's extremes between
    /// samples (a fixed number of rows: per joint and piece, two position times and one
    /// velocity time, both sides; see [`super::spline::extreme_times`]). Their
    /// derivatives are the basis weights at those times (the envelope theorem: the
    /// time of an extreme moves, its value's derivative is the spline's at that time).
    fn extremes(
        &self,
        w: &[Vec<f64>],
        free: &[usize],
        n: usize,
        derivatives: bool,
        ev: &mut Evaluation,
        mg: &mut Margins,
    ) {
        let nj = self.eval.rows.nj();
        let h = self.basis.spacing;
        let lim = self.eval.limits;
        let weights = |t: f64| self.basis.weights_at(t);
        let mut push = |g: f64, raw: f64, kind: Kind, grad: Vec<(usize, f64)>| {
            ev.g.push(g + LIMIT_CUSHION);
            mg.raw.push(raw);
            mg.kinds.push(kind);
            if derivatives {
                let r = ev.jac.len();
                ev.jac.resize(r + n, 0.0);
                for (k, d) in grad {
                    ev.jac[r + k] = d;
                }
            }
        };
        for j in 0..nj {
            let y: Vec<f64> = w.iter().map(|r| r[j]).collect();
            let m = super::spline::moments(&y, h);
            let range = (lim.upper[j] - lim.lower[j]).max(1e-9);
            for (pt, vt) in super::spline::extreme_times(&y, &m, h) {
                for t in pt {
                    let (q, _, _) = super::spline::eval_with(&y, &m, h, t);
                    let wt = weights(t);
                    let dq: Vec<(usize, f64)> = free
                        .iter()
                        .enumerate()
                        .map(|(f, &i)| (f * nj + j, wt[i].0))
                        .collect();
                    push(
                        (q - lim.upper[j]) / range,
                        lim.upper[j] - q,
                        Kind::Position,
                        dq.iter().map(|&(k, d)| (k, d / range)).collect(),
                    );
                    push(
                        (lim.lower[j] - q) / range,
                        q - lim.lower[j],
                        Kind::Position,
                        dq.iter().map(|&(k, d)| (k, -d / range)).collect(),
                    );
                }
                if let Some(vmax) = &lim.velocity {
                    let (_, v, _) = super::spline::eval_with(&y, &m, h, vt);
                    let wt = weights(vt);
                    let dv: Vec<(usize, f64)> = free
                        .iter()
                        .enumerate()
                        .map(|(f, &i)| (f * nj + j, wt[i].1 / vmax[j]))
                        .collect();
                    push(v / vmax[j] - 1.0, vmax[j] - v, Kind::Velocity, dv.clone());
                    push(
                        -v / vmax[j] - 1.0,
                        vmax[j] + v,
                        Kind::Velocity,
                        dv.iter().map(|&(k, d)| (k, -d)).collect(),
                    );
                }
            }
        }
    }

    /// The margins at `x`.
    pub(crate) fn margins(&mut self, x: &[f64]) -> Margins {
        let mut m = Margins::default();
        self.run(x, false, Some(&mut m));
        m
    }
}

impl Problem for SegmentProblem<'_> {
    fn n(&self) -> usize {
        self.free().len() * self.eval.rows.nj()
    }
    fn bounds(&self) -> (Vec<f64>, Vec<f64>) {
        let k = self.free().len();
        let l = self.eval.limits;
        (l.lower.repeat(k), l.upper.repeat(k))
    }
    fn evaluate(&mut self, x: &[f64], derivatives: bool) -> Evaluation {
        self.run(x, derivatives, None)
    }
}

#[cfg(test)]
mod tests {
    use super::super::config::MotionConfig;
    use super::super::spline::SplineBasis;
    use super::*;
    use crate::solve::sqp::Problem;

    fn ur10() -> (MotionConfig, BaseRows, BaseRows) {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../models/ur10/optimal_motion.yaml");
        let cfg = MotionConfig::load(&path).unwrap();
        let id = &cfg.identification;
        let model = crate::commands::load_model(&id.urdf, false, false).unwrap();
        let dynamic = BaseRows::new(IdentModel::new(model.clone(), id, &[]).unwrap());
        let mut sid = id.clone();
        sid.model.static_only = true;
        let stat = BaseRows::new(IdentModel::new(model, &sid, &[]).unwrap());
        (cfg, dynamic, stat)
    }

    fn limits(nj: usize) -> Limits {
        Limits {
            lower: vec![-3.0; nj],
            upper: vec![3.0; nj],
            velocity: Some(vec![2.0; nj]),
            torque: Some(vec![100.0; nj]),
        }
    }

    /// The analytic derivatives against central differences of the values: the
    /// criterion's gradient, and the Jacobian rows of positions, velocities, torques and
    /// the spline's extremes (the collision rows are central differences themselves).
    fn check(p: &mut dyn Problem, x: &[f64], skip: &dyn Fn(usize) -> bool) {
        let n = x.len();
        let ev = p.evaluate(x, true);
        let m = ev.g.len();
        let mut worst = (0.0f64, 0.0f64);
        // Richardson-extrapolated central differences (error O(h^4)).
        let diff = |p: &mut dyn Problem, k: usize, h: f64| {
            let mut xp = x.to_vec();
            let mut xm = x.to_vec();
            xp[k] += h;
            xm[k] -= h;
            let (ep, em) = (p.evaluate(&xp, false), p.evaluate(&xm, false));
            let df = (ep.f - em.f) / (2.0 * h);
            let dg: Vec<f64> = (0..ep.g.len())
                .map(|i| (ep.g[i] - em.g[i]) / (2.0 * h))
                .collect();
            (df, dg)
        };
        for k in 0..n {
            let h = 1e-4;
            let (f1, g1) = diff(p, k, h);
            let (f2, g2) = diff(p, k, h / 2.0);
            assert_eq!(g1.len(), m);
            let fd = (4.0 * f2 - f1) / 3.0;
            let rel = (ev.grad[k] - fd).abs() / fd.abs().max(1.0);
            worst.0 = worst.0.max(rel);
            assert!(
                rel < 1e-6,
                "d f / d x{k}: {} vs {fd} (rel {rel:.2e})",
                ev.grad[k]
            );
            for i in (0..m).filter(|&i| !skip(i)) {
                let fd = (4.0 * g2[i] - g1[i]) / 3.0;
                let a = ev.jac[i * n + k];
                let err = (a - fd).abs() / fd.abs().max(1.0);
                worst.1 = worst.1.max(err);
                assert!(err < 1e-6, "d g{i} / d x{k}: {a} vs {fd} (rel {err:.2e})");
            }
        }
        eprintln!(
            "worst relative error: gradient {:.1e}, Jacobian {:.1e}",
            worst.0, worst.1
        );
    }

    fn segment_derivatives(criterion: super::super::config::Criterion) {
        let (cfg, dynamic, _) = ur10();
        let nj = dynamic.nj();
        let lim = limits(nj);
        let geo = Geometry {
            collision: None,
            workspace: None,
        };
        let basis = SplineBasis::new(4, 0.5, 0.05);
        let mut rng = figaroh_codegen::sampling::Rng::new(7);
        let start: Vec<f64> = (0..nj).map(|_| rng.range(-1.0, 1.0)).collect();
        let nb = dynamic.n_base();
        let mut a0 = DMatrix::identity(nb, nb) * 1e-3;
        a0[(0, 0)] = 10.0;
        let eval = Evaluator::new(&dynamic, &lim, &geo, &a0, cfg.delta, true, criterion);
        let mut p = SegmentProblem::new(eval, &basis, vec![Some(start), None, None, None], 1);
        let x: Vec<f64> = (0..3 * nj).map(|_| rng.range(-1.5, 1.5)).collect();
        // The extremes' rows jump where a root enters or leaves a piece; at a random
        // point none is at such an edge.
        check(&mut p, &x, &|_| false);
    }

    #[test]
    fn segment_derivatives_match_central_differences() {
        segment_derivatives(super::super::config::Criterion::DOptimal);
    }

    /// The marginal criterion's gradient (`G = M^-1 diag(1/(M^-1)_ii) M^-1`).
    #[test]
    fn marginal_criterion_derivatives_match_central_differences() {
        segment_derivatives(super::super::config::Criterion::Marginal);
    }

    #[test]
    fn posture_derivatives_match_central_differences() {
        let (cfg, _, stat) = ur10();
        let nj = stat.nj();
        let lim = Limits {
            velocity: None,
            ..limits(nj)
        };
        let model = &stat.model.model;
        let (opts, dmin) = cfg.collision.clone().unwrap();
        let geo = Geometry {
            collision: Some((
                CollisionModel::from_urdf_file(model, &cfg.identification.urdf, &opts).unwrap(),
                dmin,
            )),
            workspace: Some((model.frames.len() - 1, [-2.0; 3], [2.0; 3])),
        };
        let nb = stat.n_base();
        let a0 = DMatrix::identity(nb, nb) * 1e-2;
        let mut p = PostureProblem {
            eval: Evaluator::new(&stat, &lim, &geo, &a0, cfg.delta, false, cfg.criterion),
            buffers: Buffers::new(&stat, &geo),
            bounds: (lim.lower.clone(), lim.upper.clone()),
        };
        let x = [0.3, -1.1, 1.4, -0.7, 0.9, 0.2];
        // Torque rows are analytic (dual numbers); geometric rows (after them) are central
        // differences already, compared here with a second central difference only to
        // the same 1e-6.
        check(&mut p, &x, &|_| false);
    }
}
