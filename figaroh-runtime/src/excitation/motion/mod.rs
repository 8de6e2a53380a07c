//! Excitation design II: optimal exciting motions for dynamic identification
//! (`figaroh excite motion`; FIGAROH paper sec. II.D, eqs. 13-14).
//!
//! Pipeline ([`design_motion`]): [`config`] (an identification project plus
//! `excitation.motion`) -> step 1, static postures for the gravity parameters
//! ([`problem::PostureProblem`]: the static base regressor's D-criterion, stacked on
//! the postures before, under torque limits, collisions and the workspace box), added
//! one at a time until the criterion stops improving or `segments + 1` are designed ->
//! step 2, one cubic spline segment ([`spline`]) between consecutive postures, at rest
//! at both ends, its inner waypoints free ([`problem::SegmentProblem`]: the dynamic
//! base regressor's D-criterion stacked on the segments before, under position,
//! velocity and torque limits at every sample, collisions, the box) -> the whole
//! splines checked (exact position and speed extremes, collisions at four times the
//! sampling) -> [`export`].
//!
//! Every program is solved by [`crate::solve::sqp`] from `starts` seeded starting
//! points; the best feasible result is kept (else the least infeasible, and the run
//! says so). The criterion is `log det(W^T W + delta I)` of the stacked base regressor
//! `W` (unweighted, as FIGAROH's), the condition number of `W` is reported beside it.

pub(crate) mod config;
pub(crate) mod export;
#[cfg(feature = "plots")]
pub(crate) mod plots;
/// Plots are not built (the `plots` feature is off): none is listed or written.
#[cfg(not(feature = "plots"))]
pub(crate) mod plots {
    use super::MotionDesign;
    use crate::Error;
    use std::path::{Path, PathBuf};
    /// No plot stems.
    pub(crate) fn plot_stems() -> Vec<&'static str> {
        Vec::new()
    }
    /// Writes nothing.
    pub(crate) fn write_plots(_: &MotionDesign, _: &Path) -> Result<Vec<PathBuf>, Error> {
        Ok(Vec::new())
    }
}
pub(crate) mod problem;
pub(crate) mod spline;

pub use config::{Criterion, MotionConfig, NlpSolver};
pub use problem::{Kind, Limits};
pub use spline::SplineBasis;

use crate::collision::CollisionModel;
use crate::identification::model::IdentModel;
use crate::progress::Progress;
use crate::solve::sqp::{self, SqpOptions, SqpStatus};
use crate::Error;
use figaroh_codegen::model::JointKind;
use figaroh_codegen::sampling::Rng;
use nalgebra::DMatrix;
use problem::{BaseRows, Buffers, Evaluator, Geometry, Margins, PostureProblem, SegmentProblem};
use std::time::Instant;

/// A static posture of step 1 dropped as not improving the criterion enough: the
/// geometric mean of the information's eigenvalues grew by less than this fraction.
pub const POSTURE_GAIN: f64 = 0.05;

/// The smallest margin of each constraint kind (`None`: the kind is not constrained).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct KindMargins(pub Vec<(Kind, Option<f64>)>);

impl KindMargins {
    fn of(m: &Margins) -> Self {
        KindMargins(Kind::ALL.iter().map(|&k| (k, m.min(k))).collect())
    }

    /// The margin of `kind`.
    pub fn get(&self, kind: Kind) -> Option<f64> {
        self.0
            .iter()
            .find(|(k, _)| *k == kind)
            .and_then(|(_, m)| *m)
    }

    /// Whether every margin is at least `-tol` (scaled by the kind's unit).
    pub fn holds(&self, tol: f64) -> bool {
        self.0.iter().all(|(_, m)| m.is_none_or(|m| m >= -tol))
    }
}

/// How one posture or segment was solved.
#[derive(Clone, Debug)]
pub struct Solve {
    /// Starts tried.
    pub starts: usize,
    /// The kept start (index).
    pub kept: usize,
    /// How many starts ended feasible.
    pub feasible_starts: usize,
    /// The SQP status of the kept start.
    pub status: SqpStatus,
    /// Its iterations.
    pub iterations: usize,
    /// Iterations of all starts, and evaluations (with derivatives, values only).
    pub total: (usize, usize, usize),
    /// Per start: status, largest violation (scaled), criterion.
    pub per_start: Vec<(SqpStatus, f64, f64)>,
    /// The criterion `log det` after each accepted iterate of the kept start.
    pub history: Vec<f64>,
    /// Seconds.
    pub seconds: f64,
}

/// A static posture of step 1.
#[derive(Clone, Debug)]
pub struct Posture {
    /// The active joints' values.
    pub theta: Vec<f64>,
    /// Whether every constraint holds.
    pub feasible: bool,
    /// Smallest margins.
    pub margins: KindMargins,
    /// The static criterion of the postures up to this one.
    pub criterion: f64,
    /// How it was solved.
    pub solve: Solve,
}

/// A segment of step 2.
#[derive(Clone, Debug)]
pub struct Segment {
    /// Its waypoints (`waypoints x nj`), both ends included.
    pub waypoints: Vec<Vec<f64>>,
    /// Whether every constraint holds at the samples and on the whole spline.
    pub feasible: bool,
    /// Smallest margins at the samples (softened limits).
    pub margins: KindMargins,
    /// Smallest margins on the whole spline: exact position and speed extremes,
    /// collisions at four times the sampling (softened limits).
    pub whole_spline: KindMargins,
    /// The stacked criterion before this segment's design (at its kept start) and after.
    pub criterion_start: f64,
    /// After.
    pub criterion_end: f64,
    /// The stacked condition number at the start and at the end.
    pub condition_number_start: f64,
    /// At the end.
    pub condition_number_end: f64,
    /// How it was solved.
    pub solve: Solve,
}

/// A sample of the played trajectory: `(t, q, v, a, tau)` (nominal torques).
pub type TrajectorySample = (f64, Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>);

/// A designed motion.
#[derive(Clone, Debug)]
pub struct MotionDesign {
    /// The active joints' names.
    pub joints: Vec<String>,
    /// Their softened limits.
    pub limits: Limits,
    /// Sample period [s].
    pub ts: f64,
    /// Time between waypoints [s].
    pub spacing: f64,
    /// Step 1's postures (empty when step 1 is off).
    pub postures: Vec<Posture>,
    /// Why step 1 stopped adding postures.
    pub postures_reason: String,
    /// Step 2's segments.
    pub segments: Vec<Segment>,
    /// The played trajectory: per sample `(t, q, v, a, tau)` (nominal torques).
    pub trajectory: Vec<TrajectorySample>,
    /// The stacked criterion of every segment's starting point, and of the design.
    pub stack_criterion: (f64, f64),
    /// The stacked condition numbers (starts, design).
    pub stack_condition: (f64, f64),
    /// Base parameters of the dynamic and of the static model.
    pub n_base: (usize, usize),
    /// Seconds of the design.
    pub wall_time_s: f64,
    /// Warnings (an infeasible segment, a start that failed).
    pub warnings: Vec<String>,
    /// The criterion optimised.
    pub criterion: Criterion,
}

impl MotionDesign {
    /// Whether every posture and segment is feasible.
    pub fn feasible(&self) -> bool {
        self.postures.iter().all(|p| p.feasible) && self.segments.iter().all(|s| s.feasible)
    }
}

/// The `log det(info + delta I)` and the condition number `sqrt(l_max / l_min)` of the
/// stacked regressor whose information is `info`.
pub fn criteria(info: &DMatrix<f64>, delta: f64) -> (f64, f64) {
    let n = info.nrows();
    let eig = info.clone().symmetric_eigenvalues();
    let ld = eig.iter().map(|l| (l.max(0.0) + delta).ln()).sum::<f64>();
    let (lo, hi) = eig.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), &l| {
        (lo.min(l), hi.max(l))
    });
    let cond = if n == 0 || lo <= 0.0 {
        f64::INFINITY
    } else {
        (hi / lo).sqrt()
    };
    (ld, cond)
}

/// The softened limits of the active joints of `model`.
fn limits(cfg: &MotionConfig, model: &IdentModel) -> Result<Limits, Error> {
    let nj = model.active.len();
    let mut l = Limits {
        lower: vec![0.0; nj],
        upper: vec![0.0; nj],
        velocity: cfg.velocity.then(|| vec![0.0; nj]),
        torque: cfg.torque.then(|| vec![0.0; nj]),
    };
    let s = cfg.soften;
    for (i, &j) in model.active.iter().enumerate() {
        let jt = &model.model.joints[j];
        let over = cfg.limits.get(&jt.name);
        let (mut lo, mut hi) = match jt.kind {
            JointKind::RevoluteUnbounded(_) => (-std::f64::consts::PI, std::f64::consts::PI),
            _ => (jt.limits.lower[0], jt.limits.upper[0]),
        };
        if let Some([a, b]) = over.and_then(|o| o.position) {
            (lo, hi) = (a, b);
        }
        if !(lo.is_finite() && hi.is_finite() && lo < hi) {
            return Err(Error::in_file(
                cfg.path(),
                format!(
                    "joint '{}' has no position range in the URDF ([{lo}, {hi}]): give \
                     excitation.motion.limits.{}.position",
                    jt.name, jt.name
                ),
            ));
        }
        let shrink = 0.5 * s * (hi - lo);
        l.lower[i] = lo + shrink;
        l.upper[i] = hi - shrink;
        for (what, v, urdf, key) in [
            (
                "velocity",
                l.velocity.as_mut(),
                jt.limits.velocity[0],
                over.and_then(|o| o.velocity),
            ),
            (
                "torque",
                l.torque.as_mut(),
                jt.limits.effort[0],
                over.and_then(|o| o.torque),
            ),
        ] {
            if let Some(v) = v {
                let x = key.unwrap_or(urdf);
                if !(x.is_finite() && x > 0.0) {
                    return Err(Error::in_file(
                        cfg.path(),
                        format!(
                            "joint '{}' has no {what} limit in the URDF ({x}): give \
                             excitation.motion.limits.{}.{what}, or excitation.motion.{what}: false",
                            jt.name, jt.name
                        ),
                    ));
                }
                v[i] = x * (1.0 - s);
            }
        }
    }
    Ok(l)
}

/// The geometric constraints of the project.
fn geometry(cfg: &MotionConfig, model: &IdentModel) -> Result<Geometry, Error> {
    let collision = match &cfg.collision {
        None => None,
        Some((opts, dmin)) => Some((
            CollisionModel::from_urdf_file(&model.model, &cfg.identification.urdf, opts)
                .map_err(|e| e.context("excitation.collision"))?,
            *dmin,
        )),
    };
    let workspace = match &cfg.workspace {
        None => None,
        Some((frame, lo, hi)) => {
            let f = model.model.frame_index(frame).ok_or_else(|| {
                Error::in_file(
                    cfg.path(),
                    format!("excitation.motion.frame: the robot has no frame '{frame}'"),
                )
            })?;
            Some((f, *lo, *hi))
        }
    };
    Ok(Geometry {
        collision,
        workspace,
    })
}

/// One SQP per start, the starts shared among the machine's cores (each thread with its
/// own problem from `make`); the best feasible result (else the least infeasible), and
/// the kept start's problem for what follows.
fn best_of<P: sqp::Problem + Send>(
    make: &(dyn Fn() -> P + Sync),
    starts: &[Vec<f64>],
    opts: &SqpOptions,
    solver: config::NlpSolver,
    progress: &dyn Progress,
) -> (sqp::SqpResult, Solve) {
    let t0 = Instant::now();
    // (IPOPT's linear solver, MUMPS, is not reentrant: one thread)
    let threads = if solver == config::NlpSolver::Sqp {
        std::thread::available_parallelism()
            .map_or(1, |n| n.get())
            .min(starts.len())
            .max(1)
    } else {
        1
    };
    let next = std::sync::atomic::AtomicUsize::new(0);
    let mut runs: Vec<(usize, sqp::SqpResult, Vec<f64>)> = std::thread::scope(|sc| {
        let handles: Vec<_> = (0..threads)
            .map(|_| {
                sc.spawn(|| {
                    let mut problem = make();
                    let mut out = Vec::new();
                    loop {
                        let i = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                        if i >= starts.len() {
                            break;
                        }
                        let mut history = Vec::new();
                        let mut on = |_: usize, f: f64| {
                            history.push(-f);
                            progress.inc(1);
                        };
                        let r = match solver {
                            #[cfg(feature = "ipopt")]
                            config::NlpSolver::Ipopt => crate::solve::ipopt::solve(
                                &mut problem,
                                &starts[i],
                                opts.max_iterations,
                                opts.feasibility,
                                &mut on,
                            ),
                            _ => sqp::solve(&mut problem, &starts[i], opts, &mut on),
                        };
                        out.push((i, r, history));
                    }
                    out
                })
            })
            .collect();
        handles
            .into_iter()
            .flat_map(|h| h.join().expect("an SQP thread panicked"))
            .collect()
    });
    runs.sort_by_key(|r| r.0);
    let feasible = runs.iter().filter(|r| r.1.feasible).count();
    let total = runs.iter().fold((0, 0, 0), |t, r| {
        (
            t.0 + r.1.iterations,
            t.1 + r.1.evaluations.0,
            t.2 + r.1.evaluations.1,
        )
    });
    let per_start = runs
        .iter()
        .map(|r| (r.1.status, r.1.violation, -r.1.eval.f))
        .collect();
    let mut best = 0;
    for i in 1..runs.len() {
        let (r, b) = (&runs[i].1, &runs[best].1);
        let better = match (r.feasible, b.feasible) {
            (true, false) => true,
            (false, true) => false,
            (true, true) => r.eval.f < b.eval.f,
            (false, false) => r.violation < b.violation,
        };
        if better {
            best = i;
        }
    }
    let (kept, r, history) = runs.swap_remove(best);
    let solve = Solve {
        starts: starts.len(),
        kept,
        feasible_starts: feasible,
        status: r.status,
        iterations: r.iterations,
        total,
        per_start,
        history,
        seconds: t0.elapsed().as_secs_f64(),
    };
    (r, solve)
}

/// Whether no tested pair is closer than the smallest distance at any of `thetas`.
fn collision_free(
    rows: &BaseRows,
    geo: &Geometry,
    b: &mut Buffers,
    thetas: impl Iterator<Item = Vec<f64>>,
) -> bool {
    let Some((c, _)) = &geo.collision else {
        return true;
    };
    let nc = c.pairs().len();
    let mut raw = vec![0.0; geo.len()];
    for t in thetas {
        problem::geometric_raw(rows, geo, b, &t, &mut raw);
        if raw[..nc].iter().any(|&d| d < 0.0) {
            return false;
        }
    }
    true
}

fn random_in(rng: &mut Rng, l: &Limits) -> Vec<f64> {
    l.lower
        .iter()
        .zip(&l.upper)
        .map(|(&lo, &hi)| rng.range(lo, hi))
        .collect()
}

/// The models, limits and geometry of a design.
struct Setup {
    dynamic: BaseRows,
    stat: BaseRows,
    joints: Vec<String>,
    lim: Limits,
    geo: Geometry,
}

fn setup(cfg: &MotionConfig) -> Result<Setup, Error> {
    let id = &cfg.identification;
    let model = crate::commands::load_model(&id.urdf, false, id.mimic_independent)?;
    let dynamic = BaseRows::new(IdentModel::new(model.clone(), id, &[])?);
    let mut sid = id.clone();
    sid.model.static_only = true;
    let stat = BaseRows::new(IdentModel::new(model, &sid, &[])?);
    let joints: Vec<String> = dynamic
        .model
        .active
        .iter()
        .map(|&j| dynamic.model.model.joints[j].name.clone())
        .collect();
    let lim = limits(cfg, &dynamic.model)?;
    let geo = geometry(cfg, &dynamic.model)?;
    Ok(Setup {
        dynamic,
        stat,
        joints,
        lim,
        geo,
    })
}

/// A random motion of the design's shape (as many segments of as many waypoints, at
/// rest at every segment's ends) under the same limits, for comparison: every waypoint
/// uniform within the softened position limits, a segment's waypoints within reach of
/// the previous one at the velocity limits; each segment drawn until every constraint
/// holds at the samples and on the whole spline (at most `tries` draws; `None` when no
/// draw of some segment was feasible). Returns the waypoints and the stacked `(log det,
/// condition number)`.
pub fn random_motion(
    cfg: &MotionConfig,
    segments: usize,
    seed: u64,
    tries: usize,
) -> Result<Option<RandomMotion>, Error> {
    let Setup {
        dynamic, lim, geo, ..
    } = setup(cfg)?;
    let nj = dynamic.nj();
    let basis = SplineBasis::new(cfg.waypoints, cfg.spacing, cfg.ts);
    let fine = SplineBasis::new(cfg.waypoints, cfg.spacing, cfg.ts / 4.0);
    let nb = dynamic.n_base();
    let mut rng = Rng::new(seed);
    let mut info = DMatrix::zeros(nb, nb);
    let mut buffers = Buffers::new(&dynamic, &geo);
    let mut out = Vec::new();
    let mut current: Option<Vec<f64>> = None;
    let step = cfg.spacing;
    for k in 0..segments {
        let mut found = None;
        for _ in 0..tries {
            let mut w: Vec<Vec<f64>> = Vec::new();
            for i in 0..cfg.waypoints {
                let prev = if i == 0 {
                    current.clone()
                } else {
                    w.last().cloned()
                };
                let x: Vec<f64> = (0..nj)
                    .map(|j| match (&prev, &lim.velocity) {
                        (Some(p), Some(v)) => {
                            let r = v[j] * step / 1.5;
                            rng.range((p[j] - r).max(lim.lower[j]), (p[j] + r).min(lim.upper[j]))
                        }
                        _ => rng.range(lim.lower[j], lim.upper[j]),
                    })
                    .collect();
                w.push(if i == 0 { prev.unwrap_or(x) } else { x });
            }
            let eval = Evaluator::new(&dynamic, &lim, &geo, &info, cfg.delta, true, cfg.criterion);
            let fixed = w.iter().cloned().map(Some).collect();
            let mut p = SegmentProblem::new(eval, &basis, fixed, usize::from(k > 0));
            let margins = KindMargins::of(&p.margins(&[]));
            let whole = whole_spline(&p, &fine, &w, &lim, &geo, &mut buffers);
            if margins.holds(0.0) && whole.holds(0.0) {
                let states = p.states(&w, p.first_sample);
                found = Some((w, p.eval.information(&mut buffers, &states)));
                break;
            }
        }
        let Some((w, i)) = found else {
            return Ok(None);
        };
        info += &i;
        current = w.last().cloned();
        out.push(w);
    }
    let (log_det, condition_number) = criteria(&info, cfg.delta);
    Ok(Some(RandomMotion {
        waypoints: out,
        log_det,
        condition_number,
    }))
}

/// A feasible random motion ([`random_motion`]).
#[derive(Clone, Debug)]
pub struct RandomMotion {
    /// Per segment, its waypoints.
    pub waypoints: Vec<Vec<Vec<f64>>>,
    /// The stacked `log det(W^T W + delta I)`.
    pub log_det: f64,
    /// The stacked condition number.
    pub condition_number: f64,
}

/// Designs the motion of `cfg`.
pub fn design_motion(cfg: &MotionConfig, progress: &dyn Progress) -> Result<MotionDesign, Error> {
    let t0 = Instant::now();
    progress.step("models and base parameters", None);
    let Setup {
        dynamic,
        stat,
        joints,
        lim,
        geo,
    } = setup(cfg)?;
    let nj = dynamic.nj();
    let opts = SqpOptions {
        max_iterations: cfg.max_iterations,
        ..SqpOptions::default()
    };
    let mut rng = Rng::new(cfg.seed);
    let mut warnings = Vec::new();
    // The first posture given (or mid-range), if any.
    let given_start: Option<Vec<f64>> = cfg.start.as_ref().map(|s| {
        joints
            .iter()
            .enumerate()
            .map(|(i, n)| {
                s.get(n)
                    .copied()
                    .unwrap_or(0.5 * (lim.lower[i] + lim.upper[i]))
            })
            .collect()
    });
    if let Some(s) = &cfg.start {
        if let Some(k) = s.keys().find(|k| !joints.contains(k)) {
            return Err(Error::in_file(
                cfg.path(),
                format!(
                    "excitation.motion.start.{k}: not an active joint (active: {})",
                    joints.join(", ")
                ),
            ));
        }
    }
    let basis_duration = (cfg.waypoints - 1) as f64 * cfg.spacing;
    // Step 1.
    let mut postures: Vec<Posture> = Vec::new();
    let mut postures_reason = String::new();
    if cfg.postures {
        let target = cfg.segments.map(|s| s + 1);
        let cap = target.unwrap_or(cfg.max_postures);
        let nbs = stat.n_base();
        let mut a0 = DMatrix::zeros(nbs, nbs);
        let mut last = f64::NEG_INFINITY;
        // A static posture has no velocity.
        let lim_static = Limits {
            velocity: None,
            ..lim.clone()
        };
        let mut buffers = Buffers::new(&stat, &geo);
        while postures.len() < cap {
            let k = postures.len();
            progress.step(
                &format!("step 1: static posture {}", k + 1),
                Some((cfg.starts * cfg.max_iterations) as u64),
            );
            // A segment of duration T at rest at both ends moves a joint by at most
            // v_max T / 1.5 (a rest-to-rest cubic's peak speed is 1.5 x its mean).
            // (and the limits' cushion inside: a posture is a segment's fixed end)
            let c = |j: usize| problem::LIMIT_CUSHION * 2.0 * (lim.upper[j] - lim.lower[j]);
            let bounds: (Vec<f64>, Vec<f64>) = match (postures.last(), &lim.velocity) {
                (Some(prev), Some(vmax)) => {
                    let reach = |j: usize| vmax[j] * basis_duration / 1.5 * (1.0 - 1e-3);
                    (
                        (0..nj)
                            .map(|j| (lim.lower[j] + c(j)).max(prev.theta[j] - reach(j)))
                            .collect(),
                        (0..nj)
                            .map(|j| (lim.upper[j] - c(j)).min(prev.theta[j] + reach(j)))
                            .collect(),
                    )
                }
                _ => (
                    (0..nj).map(|j| lim.lower[j] + c(j)).collect(),
                    (0..nj).map(|j| lim.upper[j] - c(j)).collect(),
                ),
            };
            let reach = Limits {
                lower: bounds.0.clone(),
                upper: bounds.1.clone(),
                ..lim.clone()
            };
            let make = || PostureProblem {
                eval: Evaluator::new(
                    &stat,
                    &lim_static,
                    &geo,
                    &a0,
                    cfg.delta,
                    false,
                    cfg.criterion,
                ),
                buffers: Buffers::new(&stat, &geo),
                bounds: bounds.clone(),
            };
            // Starting points: random within reach, collision-free if a few draws allow
            // (inside a collision the distance of intersecting capsules' axes is flat:
            // no gradient leads out).
            let mut starts: Vec<Vec<f64>> = (0..cfg.starts)
                .map(|_| {
                    let mut x = random_in(&mut rng, &reach);
                    for _ in 0..50 {
                        if collision_free(&stat, &geo, &mut buffers, std::iter::once(x.clone())) {
                            break;
                        }
                        x = random_in(&mut rng, &reach);
                    }
                    x
                })
                .collect();
            if k == 0 {
                if let Some(s) = &given_start {
                    starts[0] = s.clone();
                }
            }
            let (r, solve) = best_of(&make, &starts, &opts, cfg.solver, progress);
            let mut p = make();
            let mut margins = KindMargins::of(&p.margins(&r.x));
            // (a posture's position limits are bounds of its variables)
            let pos = (0..nj)
                .map(|j| (r.x[j] - lim.lower[j]).min(lim.upper[j] - r.x[j]))
                .fold(f64::INFINITY, f64::min);
            margins.0[0].1 = Some(pos);
            let info = a0.clone()
                + p.eval
                    .information(&mut buffers, &[(r.x.clone(), vec![0.0; nj], vec![0.0; nj])]);
            let (ld, _) = criteria(&info, cfg.delta);
            let gain = ((ld - last) / nbs as f64).exp() - 1.0;
            if target.is_none() && k >= 2 && gain < POSTURE_GAIN {
                postures_reason = format!(
                    "posture {} raised the geometric mean of the information's eigenvalues by {:.1}% \
                     (< {:.0}%): {} postures kept",
                    k + 1,
                    100.0 * gain,
                    100.0 * POSTURE_GAIN,
                    k
                );
                break;
            }
            if !r.feasible {
                warnings.push(format!(
                    "static posture {}: no start ended feasible (largest violation {:.3e})",
                    k + 1,
                    r.violation
                ));
            }
            postures.push(Posture {
                theta: r.x.clone(),
                feasible: r.feasible && margins.holds(1e-9),
                margins,
                criterion: ld,
                solve,
            });
            a0 = info;
            last = ld;
        }
        if postures_reason.is_empty() {
            postures_reason = match target {
                Some(t) => format!("{t} postures: excitation.motion.segments + 1"),
                None => format!("excitation.motion.max_postures = {cap} reached"),
            };
        }
    }
    // Step 2.
    let n_segments = match (cfg.segments, cfg.postures) {
        (Some(s), _) => s,
        (None, true) => postures.len().saturating_sub(1).max(1),
        (None, false) => 1,
    };
    let basis = SplineBasis::new(cfg.waypoints, cfg.spacing, cfg.ts);
    let fine = SplineBasis::new(cfg.waypoints, cfg.spacing, cfg.ts / 4.0);
    let nb = dynamic.n_base();
    let mut a0 = DMatrix::zeros(nb, nb);
    let mut a0_start = DMatrix::zeros(nb, nb);
    let mut segments: Vec<Segment> = Vec::new();
    let mut trajectory = Vec::new();
    let mut current: Vec<f64> = postures
        .first()
        .map(|p| p.theta.clone())
        .or(given_start)
        .unwrap_or_else(|| {
            (0..nj)
                .map(|i| 0.5 * (lim.lower[i] + lim.upper[i]))
                .collect()
        });
    let mut buffers = Buffers::new(&dynamic, &geo);
    for k in 0..n_segments {
        progress.step(
            &format!("step 2: segment {} of {n_segments}", k + 1),
            Some((cfg.starts * cfg.max_iterations) as u64),
        );
        let end = postures.get(k + 1).map(|p| p.theta.clone());
        let mut fixed: Vec<Option<Vec<f64>>> = vec![None; cfg.waypoints];
        fixed[0] = Some(current.clone());
        if let Some(e) = &end {
            fixed[cfg.waypoints - 1] = Some(e.clone());
        }
        let first_sample = usize::from(k > 0);
        let make = || {
            let eval = Evaluator::new(&dynamic, &lim, &geo, &a0, cfg.delta, true, cfg.criterion);
            SegmentProblem::new(eval, &basis, fixed.clone(), first_sample)
        };
        let mut p = make();
        let n = sqp::Problem::n(&p);
        if n == 0 {
            return Err(Error::in_file(
                cfg.path(),
                "excitation.motion.waypoints = 2 between designed postures leaves no waypoint free: \
                 give 3 or more, or postures: false",
            ));
        }
        // Starting points: the straight line (in joint space) between the segment's ends,
        // then perturbations of it, as large as a collision-free start allows.
        let line: Vec<f64> = (0..cfg.waypoints)
            .filter(|&i| p.fixed[i].is_none())
            .flat_map(|i| {
                let e = end.as_ref().unwrap_or(&current);
                let s = i as f64 / (cfg.waypoints - 1) as f64;
                (0..nj)
                    .map(|j| current[j] + s * (e[j] - current[j]))
                    .collect::<Vec<_>>()
            })
            .collect();
        let starts: Vec<Vec<f64>> = (0..cfg.starts)
            .map(|i| {
                let mut amp = if i == 0 { 0.0 } else { 0.5 };
                let mut x = line.clone();
                for _ in 0..30 {
                    x = line
                        .iter()
                        .enumerate()
                        .map(|(k, &c)| {
                            let j = k % nj;
                            let r = lim.upper[j] - lim.lower[j];
                            (c + amp * r * rng.range(-1.0, 1.0)).clamp(lim.lower[j], lim.upper[j])
                        })
                        .collect();
                    let w = p.waypoints(&x);
                    let states = p.states(&w, 0);
                    if collision_free(
                        &dynamic,
                        &geo,
                        &mut buffers,
                        states.into_iter().map(|s| s.0),
                    ) {
                        break;
                    }
                    amp *= 0.7;
                }
                x
            })
            .collect();
        let (r, solve) = best_of(&make, &starts, &opts, cfg.solver, progress);
        let w = p.waypoints(&r.x);
        let margins = KindMargins::of(&p.margins(&r.x));
        let states = p.states(&w, first_sample);
        let info_seg = p.eval.information(&mut buffers, &states);
        // The kept start's criterion, stacked on the designed segments before.
        let chosen_start = &starts[solve.kept];
        let w0 = p.waypoints(chosen_start);
        let info_start = p
            .eval
            .information(&mut buffers, &p.states(&w0, first_sample));
        let (c_start, k_start) = criteria(&(a0.clone() + &info_start), cfg.delta);
        let (c_end, k_end) = criteria(&(a0.clone() + &info_seg), cfg.delta);
        a0_start += &info_start;
        let whole = whole_spline(&p, &fine, &w, &lim, &geo, &mut buffers);
        let feasible = r.feasible && margins.holds(1e-9) && whole.holds(1e-9);
        if !feasible {
            warnings.push(format!(
                "segment {}: infeasible (sampled margins {:?}, whole spline {:?}; {} of {} starts feasible)",
                k + 1,
                margins.0,
                whole.0,
                solve.feasible_starts,
                solve.starts
            ));
        }
        for (si, (t, v, a)) in states.into_iter().enumerate() {
            let y = problem::dense_rows(&dynamic, &mut buffers, &t, &v, &a);
            let tau: Vec<f64> = (0..nj)
                .map(|i| (0..nb).map(|c| y[(i, c)] * dynamic.beta[c]).sum())
                .collect();
            let time = k as f64 * basis.duration() + basis.times[si + first_sample];
            trajectory.push((time, t, v, a, tau));
        }
        a0 += &info_seg;
        current = w[cfg.waypoints - 1].clone();
        segments.push(Segment {
            waypoints: w,
            feasible,
            margins,
            whole_spline: whole,
            criterion_start: c_start,
            criterion_end: c_end,
            condition_number_start: k_start,
            condition_number_end: k_end,
            solve,
        });
    }
    let (s0, k0) = criteria(&a0_start, cfg.delta);
    let (s1, k1) = criteria(&a0, cfg.delta);
    Ok(MotionDesign {
        joints,
        limits: lim,
        ts: cfg.ts,
        spacing: cfg.spacing,
        postures,
        postures_reason,
        segments,
        trajectory,
        stack_criterion: (s0, s1),
        stack_condition: (k0, k1),
        n_base: (nb, stat.n_base()),
        wall_time_s: t0.elapsed().as_secs_f64(),
        warnings,
        criterion: cfg.criterion,
    })
}

/// The margins of a segment's whole spline (see [`Segment::whole_spline`]).
fn whole_spline(
    p: &SegmentProblem,
    fine: &SplineBasis,
    w: &[Vec<f64>],
    lim: &Limits,
    geo: &Geometry,
    b: &mut Buffers,
) -> KindMargins {
    let nj = w[0].len();
    let mut pos = f64::INFINITY;
    let mut vel = lim.velocity.as_ref().map(|_| f64::INFINITY);
    for j in 0..nj {
        let y: Vec<f64> = w.iter().map(|r| r[j]).collect();
        let (lo, hi, vmax) = spline::extremes(&y, p.basis.spacing);
        pos = pos.min(lo - lim.lower[j]).min(lim.upper[j] - hi);
        if let (Some(v), Some(l)) = (vel.as_mut(), lim.velocity.as_ref()) {
            *v = v.min(l[j] - vmax);
        }
    }
    let mut col = None;
    let mut box_ = None;
    if !geo.is_empty() {
        let mut raw = vec![0.0; geo.len()];
        for s in 0..fine.len() {
            let theta: Vec<f64> = (0..nj)
                .map(|j| (0..fine.knots).map(|i| fine.q[s][i] * w[i][j]).sum())
                .collect();
            problem::geometric_raw(p.eval.rows, geo, b, &theta, &mut raw);
            let nc = geo.collision.as_ref().map_or(0, |(c, _)| c.pairs().len());
            if geo.collision.is_some() {
                let m = raw[..nc].iter().fold(f64::INFINITY, |m, &x| m.min(x));
                col = Some(col.map_or(m, |c: f64| c.min(m)));
            }
            if geo.workspace.is_some() {
                let m = raw[nc..].iter().fold(f64::INFINITY, |m, &x| m.min(x));
                box_ = Some(box_.map_or(m, |c: f64| c.min(m)));
            }
        }
    }
    KindMargins(vec![
        (Kind::Position, Some(pos)),
        (Kind::Velocity, vel),
        (Kind::Torque, None),
        (Kind::Collision, col),
        (Kind::Workspace, box_),
    ])
}
