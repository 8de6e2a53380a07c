//! Property tests over random robots: identities that must hold for any kinematic
//! tree, joint kinds, origins, axes and physically consistent inertias, not only for
//! the shipped robots (`identities.rs`, `calibration_regressor.rs`).
//!
//! Every robot is written as URDF text and loaded with `Model::from_urdf_str`, the
//! public front door, so the loader is part of what is tested and the tests do not
//! depend on internal constructors. A failure prints the URDF of the smallest robot
//! proptest shrank it to (see `impl Debug for Robot`).
//!
//! The runs are reproducible: a fixed seed unless `PROPTEST_RNG_SEED` is set, 64
//! robots per property unless `PROPTEST_CASES` is set, no regression files. Each
//! property prints its worst observed error, and its ratio to the tolerance, once
//! (`cargo test -p figaroh-tests --test it random_robots -- --nocapture`).

use figaroh_codegen::algo::{
    forward_kinematics, frame_kinematic_regressor, frame_placements, joint_torque_regressor_into,
    relative_kinematic_regressor_into, rnea_into, Workspace, GRAVITY,
};
use figaroh_codegen::base_params::{
    stacked_regressor, BaseParamOptions, BaseParams, RegressorKind,
};
use figaroh_codegen::model::{Inertia, JointKind};
use figaroh_codegen::params::{
    regressor_into, torques_into, Column, CoupledMotor, Extras, JointParam, MotorParam,
    ParamLayout, RegressorWorkspace,
};
use figaroh_codegen::sampling::{random_configuration, random_vector, Rng};
use figaroh_codegen::scalar::sign_f64;
use figaroh_codegen::spatial::{rpy_to_matrix, Mat3, Se3, Vec3};
use figaroh_codegen::{LoadOptions, Model};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed, TestCaseError, TestRunner};
use std::cell::Cell;
use std::f64::consts::PI;
use std::fmt::{self, Write as _};

const EPS: f64 = f64::EPSILON;

// ---------------------------------------------------------------------------------
// Random robots.

/// A URDF joint type.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Kind {
    Revolute,
    Continuous,
    Prismatic,
    /// Merges its child link into the parent's body.
    Fixed,
}

/// A physically consistent rigid body: positive mass, centre of mass `com`, principal
/// moments about it obeying the (strict) triangle inequality, principal axes rotated by
/// `axes_rpy` in the `<inertial>` frame, itself rotated by `frame_rpy`.
#[derive(Clone, Debug)]
struct Body {
    mass: f64,
    com: [f64; 3],
    moments: [f64; 3],
    axes_rpy: [f64; 3],
    frame_rpy: [f64; 3],
}

impl Body {
    /// The rotational inertia about the centre of mass in the `<inertial>` frame:
    /// `R diag(moments) R^T`.
    fn inertia_com(&self) -> [[f64; 3]; 3] {
        let r = Mat3(rpy_to_matrix(self.axes_rpy));
        let [a, b, c] = self.moments;
        let d = Mat3([[a, 0.0, 0.0], [0.0, b, 0.0], [0.0, 0.0, c]]);
        (r * d * r.transpose()).0
    }

    /// The same body as an [`Inertia`] in the link frame (for random parameters).
    fn inertia(&self) -> Inertia {
        let r = Mat3(rpy_to_matrix(self.frame_rpy));
        Inertia {
            mass: self.mass,
            com: self.com,
            inertia_com: (r * Mat3(self.inertia_com()) * r.transpose()).0,
        }
    }
}

/// The joint from link `parent` (taken modulo the links before it, so that any value
/// is a tree and shrinking a robot keeps it one) to the next link.
#[derive(Clone, Debug)]
struct JointSpec {
    parent: usize,
    kind: Kind,
    xyz: [f64; 3],
    rpy: [f64; 3],
    axis: [f64; 3],
}

/// A random robot: links `l0` (the root) to `lN`, joint `ji` from its parent to link
/// `l(i+1)`; optionally a free flyer; `seed` draws its states.
#[derive(Clone)]
struct Robot {
    root: Body,
    joints: Vec<(JointSpec, Body)>,
    free_flyer: bool,
    seed: u64,
}

/// A perturbation of a URDF joint's origin on the right, `origin * exp6(h e_k)`
/// (`k < 3`: a translation along the origin's axis `k`; else a rotation about axis
/// `k - 3`).
#[derive(Clone, Copy)]
struct Perturb {
    joint: usize,
    k: usize,
    h: f64,
}

fn v3(x: [f64; 3]) -> String {
    format!("{} {} {}", x[0], x[1], x[2])
}

/// URDF roll-pitch-yaw of a rotation (inverse of `rpy_to_matrix` away from
/// `pitch = +-pi/2`, which the generator avoids).
fn matrix_to_rpy(r: &[[f64; 3]; 3]) -> [f64; 3] {
    [
        r[2][1].atan2(r[2][2]),
        (-r[2][0]).atan2(r[0][0].hypot(r[1][0])),
        r[1][0].atan2(r[0][0]),
    ]
}

/// Rotation by `t` about coordinate axis `k`.
fn axis_rotation(k: usize, t: f64) -> Mat3<f64> {
    let (s, c) = t.sin_cos();
    Mat3(match k {
        0 => [[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]],
        1 => [[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]],
        _ => [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]],
    })
}

impl Robot {
    fn parent_of(&self, i: usize) -> usize {
        self.joints[i].0.parent % (i + 1)
    }

    fn options(&self) -> LoadOptions {
        LoadOptions {
            free_flyer: self.free_flyer,
            ..LoadOptions::default()
        }
    }

    /// The URDF text, with joint `p.joint`'s origin perturbed if `p` is given.
    fn urdf(&self, p: Option<Perturb>) -> String {
        let mut s = String::from("<robot name=\"random\">\n");
        let bodies = std::iter::once(&self.root).chain(self.joints.iter().map(|(_, b)| b));
        for (l, b) in bodies.enumerate() {
            let i = b.inertia_com();
            writeln!(
                s,
                "  <link name=\"l{l}\"><inertial><origin xyz=\"{}\" rpy=\"{}\"/>\
                 <mass value=\"{}\"/><inertia ixx=\"{}\" ixy=\"{}\" ixz=\"{}\" iyy=\"{}\" \
                 iyz=\"{}\" izz=\"{}\"/></inertial></link>",
                v3(b.com),
                v3(b.frame_rpy),
                b.mass,
                i[0][0],
                i[0][1],
                i[0][2],
                i[1][1],
                i[1][2],
                i[2][2]
            )
            .unwrap();
        }
        for (ji, (j, _)) in self.joints.iter().enumerate() {
            let (mut xyz, mut rpy) = (j.xyz, j.rpy);
            if let Some(p) = p.filter(|p| p.joint == ji) {
                let r = Mat3(rpy_to_matrix(rpy));
                if p.k < 3 {
                    let d = r.col(p.k).scale(p.h);
                    xyz = (Vec3(xyz) + d).0;
                } else {
                    rpy = matrix_to_rpy(&(r * axis_rotation(p.k - 3, p.h)).0);
                }
            }
            let (ty, limit) = match j.kind {
                Kind::Revolute => (
                    "revolute",
                    "<limit lower=\"-2.5\" upper=\"2.5\" effort=\"10\" velocity=\"3\"/>",
                ),
                Kind::Continuous => ("continuous", "<limit effort=\"10\" velocity=\"3\"/>"),
                Kind::Prismatic => (
                    "prismatic",
                    "<limit lower=\"-0.4\" upper=\"0.4\" effort=\"10\" velocity=\"1\"/>",
                ),
                Kind::Fixed => ("fixed", ""),
            };
            let axis = if j.kind == Kind::Fixed {
                String::new()
            } else {
                format!("<axis xyz=\"{}\"/>", v3(j.axis))
            };
            writeln!(
                s,
                "  <joint name=\"j{ji}\" type=\"{ty}\"><parent link=\"l{}\"/>\
                 <child link=\"l{}\"/><origin xyz=\"{}\" rpy=\"{}\"/>{axis}{limit}</joint>",
                self.parent_of(ji),
                ji + 1,
                v3(xyz),
                v3(rpy)
            )
            .unwrap();
        }
        s.push_str("</robot>\n");
        s
    }

    fn load(&self, p: Option<Perturb>) -> Result<Model, TestCaseError> {
        Model::from_urdf_str(&self.urdf(p), "random.urdf", &self.options())
            .map_err(|e| TestCaseError::fail(format!("the loader refused the robot: {e}")))
    }

    /// Whether link `l` is welded to the world (fixed base, only fixed joints to it).
    fn in_world(&self, mut l: usize) -> bool {
        if self.free_flyer {
            return false;
        }
        while l > 0 {
            if self.joints[l - 1].0.kind != Kind::Fixed {
                return false;
            }
            l = self.parent_of(l - 1);
        }
        true
    }
}

/// A failing case prints as the URDF to paste into a file, with the loader option
/// and the seed of its states.
impl fmt::Debug for Robot {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "free_flyer = {}, seed = {}, URDF:\n{}",
            self.free_flyer,
            self.seed,
            self.urdf(None)
        )
    }
}

fn vec3(lo: f64, hi: f64) -> impl Strategy<Value = [f64; 3]> {
    (lo..hi, lo..hi, lo..hi).prop_map(|(a, b, c)| [a, b, c])
}

/// Roll and yaw anywhere, pitch away from the `+-pi/2` singularity of `matrix_to_rpy`.
fn rpy() -> impl Strategy<Value = [f64; 3]> {
    (-PI..PI, -1.4..1.4, -PI..PI).prop_map(|(a, b, c)| [a, b, c])
}

fn body() -> impl Strategy<Value = Body> {
    let moments = (0.01..0.2, 0.01..0.2, 0.05..0.95).prop_map(|(a, b, t): (f64, f64, f64)| {
        // c strictly between |a - b| and a + b: the triangle inequality holds with margin.
        let lo = (a - b).abs();
        [a, b, lo + t * (a + b - lo)]
    });
    (0.1..5.0, vec3(-0.3, 0.3), moments, rpy(), rpy()).prop_map(
        |(mass, com, moments, axes_rpy, frame_rpy)| Body {
            mass,
            com,
            moments,
            axes_rpy,
            frame_rpy,
        },
    )
}

/// An axis along `+-x`, `+-y`, `+-z` (kept structural by the loader), or any unit
/// vector (spherical angles: never zero).
fn axis() -> impl Strategy<Value = [f64; 3]> {
    prop_oneof![
        (0..3usize, any::<bool>()).prop_map(|(k, neg)| {
            let mut a = [0.0; 3];
            a[k] = if neg { -1.0 } else { 1.0 };
            a
        }),
        (0.0..PI, -PI..PI).prop_map(|(t, p): (f64, f64)| [
            t.sin() * p.cos(),
            t.sin() * p.sin(),
            t.cos()
        ]),
    ]
}

fn joint() -> impl Strategy<Value = JointSpec> {
    let kind = prop_oneof![
        Just(Kind::Revolute),
        Just(Kind::Continuous),
        Just(Kind::Prismatic),
        Just(Kind::Fixed),
    ];
    (0..8usize, kind, vec3(-0.5, 0.5), rpy(), axis()).prop_map(|(parent, kind, xyz, rpy, axis)| {
        JointSpec {
            parent,
            kind,
            xyz,
            rpy,
            axis,
        }
    })
}

/// 1 to 8 URDF joints, any tree (branching allowed), free flyer or fixed base.
fn robot() -> impl Strategy<Value = Robot> {
    (
        body(),
        prop::collection::vec((joint(), body()), 1..=8),
        any::<bool>(),
        any::<u64>(),
    )
        .prop_map(|(root, joints, free_flyer, seed)| Robot {
            root,
            joints,
            free_flyer,
            seed,
        })
}

/// Random physically consistent standard parameters of `model`'s bodies (Pinocchio
/// order), from the first `n_bodies` of `bodies`.
fn physical_params(model: &Model, bodies: &[Body]) -> Vec<f64> {
    assert!(bodies.len() >= model.n_bodies());
    bodies[..model.n_bodies()]
        .iter()
        .flat_map(|b| b.inertia().to_params())
        .collect()
}

/// Up to 9 bodies: one per body of any robot of [`robot`] (8 joints and a free flyer).
fn bodies() -> impl Strategy<Value = Vec<Body>> {
    prop::collection::vec(body(), 9)
}

// ---------------------------------------------------------------------------------
// Running a property and reporting its worst error.

/// 64 robots per property and a fixed seed (reproducible runs), unless
/// `PROPTEST_CASES` / `PROPTEST_RNG_SEED` say otherwise; no regression files.
fn config() -> Config {
    let d = Config::default();
    Config {
        cases: if std::env::var_os("PROPTEST_CASES").is_some() {
            d.cases
        } else {
            64
        },
        rng_seed: if std::env::var_os("PROPTEST_RNG_SEED").is_some() {
            d.rng_seed
        } else {
            RngSeed::Fixed(0x0F16_A40B)
        },
        failure_persistence: None,
        max_shrink_iters: 4096,
        ..d
    }
}

/// The worst error a property saw for one identity, and its ratio to the tolerance.
struct Observed {
    what: &'static str,
    err: Cell<f64>,
    ratio: Cell<f64>,
}

impl Observed {
    fn new(what: &'static str) -> Self {
        Observed {
            what,
            err: Cell::new(0.0),
            ratio: Cell::new(0.0),
        }
    }

    /// Fails unless `err <= tol` (a NaN fails); `at` says where, for the message.
    fn check(&self, err: f64, tol: f64, at: impl Fn() -> String) -> Result<(), TestCaseError> {
        let ratio = if tol > 0.0 {
            err / tol
        } else if err == 0.0 {
            0.0
        } else {
            f64::INFINITY
        };
        if err.is_nan() || ratio.is_nan() || err > tol {
            return Err(TestCaseError::fail(format!(
                "{}: error {err:e} above tolerance {tol:e} at {}",
                self.what,
                at()
            )));
        }
        self.err.set(self.err.get().max(err));
        if ratio.is_finite() {
            self.ratio.set(self.ratio.get().max(ratio));
        }
        Ok(())
    }
}

/// Runs `test` on the values of `strategy`; panics with proptest's report (the
/// shrunk robot's URDF) on failure, else prints every identity's worst error.
fn run<S: Strategy>(
    name: &str,
    strategy: S,
    observed: &[&Observed],
    test: impl Fn(S::Value) -> Result<(), TestCaseError>,
) {
    let mut runner = TestRunner::new(config());
    if let Err(e) = runner.run(&strategy, test) {
        panic!("{name}: {e}");
    }
    for o in observed {
        eprintln!(
            "{name}: {}: worst {:.2e} (worst ratio to its tolerance {:.1e})",
            o.what,
            o.err.get(),
            o.ratio.get()
        );
    }
}

/// `(Y x)_r` for a row-major `rows x x.len()` matrix `y`, with `sum_c |Y_rc x_c|`, the
/// scale of the rounding error of any computation of it.
fn mat_vec(y: &[f64], x: &[f64], r: usize) -> (f64, f64) {
    let n = x.len();
    y[r * n..(r + 1) * n]
        .iter()
        .zip(x)
        .fold((0.0, 0.0), |(s, a), (yv, xv)| {
            (s + yv * xv, a + (yv * xv).abs())
        })
}

/// A few random states of `model` from `rng`: `q` inside the limits, `v`, `a` in
/// `[-2, 2]`.
fn states(model: &Model, rng: &mut Rng, n: usize) -> Vec<(Vec<f64>, Vec<f64>, Vec<f64>)> {
    (0..n)
        .map(|_| {
            let q = random_configuration(model, rng);
            let v = random_vector(model.nv, 2.0, rng);
            let a = random_vector(model.nv, 2.0, rng);
            (q, v, a)
        })
        .collect()
}

// ---------------------------------------------------------------------------------
// (0) The loader: every robot loads, without warnings, with the expected sizes and mass.

#[test]
fn random_robots_load_with_the_expected_sizes_and_mass() {
    let mass = Observed::new("total mass (moving + world) vs the links'");
    run("load", robot(), &[&mass], |r| {
        let m = r.load(None)?;
        prop_assert!(m.warnings.is_empty(), "warnings: {:?}", m.warnings);
        let moving = |k: Kind| r.joints.iter().filter(|(j, _)| j.kind == k).count();
        let ff = usize::from(r.free_flyer);
        let one_dof = moving(Kind::Revolute) + moving(Kind::Prismatic);
        prop_assert_eq!(m.joints.len(), ff + one_dof + moving(Kind::Continuous));
        prop_assert_eq!(m.nv, 6 * ff + one_dof + moving(Kind::Continuous));
        prop_assert_eq!(m.nq, 7 * ff + one_dof + 2 * moving(Kind::Continuous));
        // Every link is in exactly one body or in the world (fixed joints merge).
        let masses = std::iter::once(&r.root).chain(r.joints.iter().map(|(_, b)| b));
        let (mut world, mut all) = (0.0, 0.0);
        for (l, b) in masses.enumerate() {
            all += b.mass;
            if r.in_world(l) {
                world += b.mass;
            }
        }
        // Sums of at most 9 masses below 5 kg: a few ulps of the total.
        let tol = 16.0 * EPS * all;
        mass.check((m.total_mass() + m.world_mass - all).abs(), tol, || {
            "total".into()
        })?;
        mass.check((m.world_mass - world).abs(), tol, || "world".into())?;
        Ok(())
    });
}

// ---------------------------------------------------------------------------------
// (a) Y(q, v, a) phi == rnea(q, v, a; phi), and linearity in phi.

/// Rounding tolerance of the torque identities, relative to `sum_c |Y_rc phi_c|` (plus
/// `|tau_r|`): both sides are sums of per-body terms each computed through at most 9
/// joint transforms (a few dozen roundings each), so their difference is a modest
/// multiple of `eps` times that sum of magnitudes. Observed: below ~10 eps over the
/// 64 robots of a run, ~160 eps over 512 robots of another seed; `1e3 eps` keeps a
/// margin over that, and a wrong or missing term (an error of the size of the term,
/// not of its rounding) is still some 1e12 times above it.
const TORQUE_TOL: f64 = 1e3 * EPS;

#[test]
fn regressor_times_parameters_is_inverse_dynamics() {
    let nominal = Observed::new("|Y phi_urdf - rnea(phi_urdf)|");
    let random = Observed::new("|Y phi_random - rnea(phi_random)|");
    let linear = Observed::new("|rnea(al phi1 + be phi2) - al tau1 - be tau2|");
    run(
        "Y phi == rnea",
        (robot(), bodies()),
        &[&nominal, &random, &linear],
        |(r, bodies)| {
            let m = r.load(None)?;
            let phis = [m.std_params(), physical_params(&m, &bodies)];
            let n = 10 * m.n_bodies();
            let mut ws = Workspace::<f64>::new(&m);
            let mut rng = Rng::new(r.seed);
            let mut y = vec![0.0; m.nv * n];
            let mut taus = [vec![0.0; m.nv], vec![0.0; m.nv], vec![0.0; m.nv]];
            for (s, (q, v, a)) in states(&m, &mut rng, 4).into_iter().enumerate() {
                // Any gravity: the regressor and RNEA take it as an argument.
                let g = [0, 1, 2].map(|_| rng.range(-10.0, 10.0));
                joint_torque_regressor_into(&m, &mut ws, &q, &v, &a, g, &mut y);
                for (phi, tau) in phis.iter().zip(&mut taus) {
                    rnea_into(&m, &mut ws, phi, &q, &v, &a, g, tau);
                }
                let (al, be) = (rng.range(-2.0, 2.0), rng.range(-2.0, 2.0));
                let comb: Vec<f64> = (0..n).map(|c| al * phis[0][c] + be * phis[1][c]).collect();
                rnea_into(&m, &mut ws, &comb, &q, &v, &a, g, &mut taus[2]);
                for row in 0..m.nv {
                    let at = || format!("state {s}, row {row}");
                    for (k, o) in [&nominal, &random].into_iter().enumerate() {
                        let (yp, abs) = mat_vec(&y, &phis[k], row);
                        let t = taus[k][row];
                        o.check((yp - t).abs(), TORQUE_TOL * (abs + t.abs()), at)?;
                    }
                    let want = al * taus[0][row] + be * taus[1][row];
                    let (_, abs) = mat_vec(&y, &comb, row);
                    let scale = abs + (al * taus[0][row]).abs() + (be * taus[1][row]).abs();
                    linear.check((taus[2][row] - want).abs(), TORQUE_TOL * scale, at)?;
                }
            }
            Ok(())
        },
    );
}

// ---------------------------------------------------------------------------------
// (b) Base parameters: W_b phi_b == W phi, and the rank of W.

/// Which regressor the base parameters are of.
#[derive(Clone, Copy, Debug)]
enum Problem {
    /// The standard parameters, Pinocchio order.
    Pinocchio,
    /// FIGAROH's layout with the extras of `problem_params` (friction, actuator
    /// inertia, offset, static).
    Figaroh(bool, bool, bool, bool),
}

impl Problem {
    fn layout_and_kind(self, m: &Model) -> (ParamLayout, RegressorKind) {
        match self {
            Problem::Pinocchio => (ParamLayout::pinocchio(m), RegressorKind::Dynamic),
            Problem::Figaroh(friction, ia, off, static_only) => (
                ParamLayout::figaroh(m, Extras::from_problem(friction, ia, off, static_only)),
                if static_only {
                    RegressorKind::Static
                } else {
                    RegressorKind::Dynamic
                },
            ),
        }
    }
}

fn problem() -> impl Strategy<Value = Problem> {
    prop_oneof![
        Just(Problem::Pinocchio),
        (any::<bool>(), any::<bool>(), any::<bool>(), any::<bool>())
            .prop_map(|(f, i, o, s)| Problem::Figaroh(f, i, o, s)),
    ]
}

/// The singular values of `w`, largest first (none for an empty matrix: a robot
/// without moving joints has an empty regressor).
fn singular_values(w: &nalgebra::DMatrix<f64>) -> Vec<f64> {
    if w.is_empty() {
        return Vec::new();
    }
    let mut sv: Vec<f64> = w
        .clone()
        .svd(false, false)
        .singular_values
        .iter()
        .copied()
        .collect();
    sv.sort_by(|a, b| b.total_cmp(a));
    sv
}

#[test]
fn base_parameters_reproduce_the_torques_and_the_rank() {
    let torques = Observed::new("|W_b phi_b - W phi| (over new states)");
    let gap = Observed::new("sigma_(rank+1) / sigma_1 of W over new states (the gap)");
    let kept = Observed::new("sigma_1 / sigma_rank of W[:, independent] (its condition)");
    run(
        "base parameters",
        (robot(), problem()),
        &[&torques, &gap, &kept],
        |(r, problem)| {
            let m = r.load(None)?;
            let (layout, kind) = problem.layout_and_kind(&m);
            let opts = BaseParamOptions {
                kind,
                ..BaseParamOptions::default()
            };
            let b = BaseParams::compute(&m, &layout, &opts);
            let n = layout.len();
            prop_assert_eq!(b.independent.len() + b.dependent.len(), n);
            prop_assert_eq!(b.rank_pivoted, b.rank, "greedy and pivoted QR disagree");
            // W over other states than those the base parameters were found with.
            let other = BaseParamOptions {
                n_states: 60,
                seed: r.seed,
                ..opts
            };
            let w = stacked_regressor(&m, &layout, &other);
            // The rank: the singular values of W split into `rank` clearly nonzero ones
            // and the others at rounding level. Ratios to sigma_1, so units do not
            // matter: structurally dependent columns leave ~1e-15 sigma_1, and `1e-10`
            // is far above that and far below the independent ones.
            let sv = singular_values(&w);
            let s1 = sv.first().copied().unwrap_or(0.0);
            let rank_svd = sv.iter().filter(|&&s| s > 1e-10 * s1).count();
            prop_assert_eq!(rank_svd, b.rank, "rank of W over new states: {:?}", sv);
            let dropped = sv.get(b.rank).map_or(0.0, |s| s / s1);
            gap.check(dropped, 1e-12, || format!("singular values {sv:?}"))?;
            // The kept columns are well conditioned enough for beta to mean something.
            let w1 = w.select_columns(b.independent.iter());
            let sv1 = singular_values(&w1);
            let cond = match (sv1.first(), sv1.last()) {
                (Some(hi), Some(lo)) => hi / lo,
                _ => 1.0,
            };
            kept.check(cond, 1e8, || "cond".into())?;
            // Random parameters (any values: the identity is linear algebra).
            let mut rng = Rng::new(r.seed ^ 0x5EED);
            let phi: Vec<f64> = (0..n).map(|_| rng.range(-1.0, 1.0)).collect();
            let pb = b.base_values(&phi);
            for row in 0..w.nrows() {
                let wr: Vec<f64> = (0..n).map(|c| w[(row, c)]).collect();
                let (full, abs_full) = mat_vec(&wr, &phi, 0);
                let wb: Vec<f64> = b.independent.iter().map(|&c| w[(row, c)]).collect();
                let (yb, abs_base) = mat_vec(&wb, &pb, 0);
                // beta is a least-squares solution with W1: its error, and so that of
                // phi_b, is ~cond(W1) eps relative, on top of the rounding of the two
                // products; 1e3 eps cond of their magnitudes bounds both.
                let tol = 1e3 * EPS * cond * (abs_full + abs_base);
                torques.check((yb - full).abs(), tol, || format!("row {row}"))?;
            }
            Ok(())
        },
    );
}

// ---------------------------------------------------------------------------------
// (c) The kinematic regressor against central differences of frame placements.

/// The placement of frame `tip` in frame `base` (`None`: the world) at `q` (from
/// every frame's placement: `frame_placements` is exercised too).
fn relative(m: &Model, base: Option<usize>, tip: usize, q: &[f64]) -> Se3<f64> {
    let mut ws = Workspace::<f64>::new(m);
    forward_kinematics(m, &mut ws, q);
    let o = frame_placements(m, &ws);
    base.map_or(o[tip], |b| o[b].inverse() * o[tip])
}

/// The free flyer's configuration after its placement (the identity) is perturbed on
/// the right by `exp6(h e_k)`: `X(q') = exp6(h e_k) X(q)`.
fn perturbed_free_flyer(q: &[f64], k: usize, h: f64) -> Vec<f64> {
    let mut q = q.to_vec();
    if k < 3 {
        q[k] += h;
    } else {
        let r = axis_rotation(k - 3, h);
        let p = r.mul_vec(&Vec3([q[0], q[1], q[2]])).0;
        q[..3].copy_from_slice(&p);
        // Quaternion of the rotation, [x y z w], times the free flyer's (Hamilton).
        let (s, c) = (h / 2.0).sin_cos();
        let mut d = [0.0, 0.0, 0.0, c];
        d[k - 3] = s;
        let [x, y, z, w] = [q[3], q[4], q[5], q[6]];
        let [a, b, cc, dw] = d;
        q[3..7].copy_from_slice(&[
            dw * x + a * w + b * z - cc * y,
            dw * y - a * z + b * w + cc * x,
            dw * z + a * y - b * x + cc * w,
            dw * w - a * x - b * y - cc * z,
        ]);
    }
    q
}

#[test]
fn kinematic_regressor_is_the_derivative_of_frame_placements() {
    let fd = Observed::new("|K - central differences|");
    // Robots whose frame moves at all with its joints' placements (a frame welded to
    // the world has K = 0 and checks nothing): most of them must, or the property is
    // vacuous.
    let moving = Cell::new(0u32);
    run(
        "kinematic regressor",
        (robot(), any::<u64>(), any::<u64>()),
        &[&fd],
        |(r, tip_pick, base_pick)| {
            let m = r.load(None)?;
            let nf = m.frames.len() as u64;
            let tip = (tip_pick % nf) as usize;
            // The world half the time, else any frame (also the tip's own chain).
            let base = (base_pick % 2 == 0).then_some((base_pick / 2 % nf) as usize);
            let mut rng = Rng::new(r.seed);
            let q = random_configuration(&m, &mut rng);
            let mut ws = Workspace::<f64>::new(&m);
            forward_kinematics(&m, &mut ws, &q);
            let ncols = 6 * m.joints.len();
            let mut k = vec![f64::NAN; 6 * ncols];
            relative_kinematic_regressor_into(&m, &ws, base, tip, &mut k);
            if base.is_none() {
                prop_assert_eq!(&k, &frame_kinematic_regressor(&m, &ws, tip));
            }
            let kmax = k.iter().fold(0.0f64, |x, y| x.max(y.abs()));
            if kmax > 0.0 {
                moving.set(moving.get() + 1);
            }
            // Central differences with h = 1e-6: truncation ~h^2 |K|^3 (the lever arms are
            // below ~10 m), round-off ~eps |M| / h (with the URDF's rpy written and read
            // back) ~1e-10 (1 + |K|). sqrt(eps) (1 + max|K|) ~ 1.5e-8 (1 + max|K|) bounds
            // both with a margin and is far below any wrong entry (a unit or a lever arm).
            let h = 1e-6;
            let tol = EPS.sqrt() * (1.0 + kmax);
            let m0_inv = relative(&m, base, tip, &q).inverse();
            for (j, joint) in m.joints.iter().enumerate() {
                let urdf_joint = (0..r.joints.len()).find(|i| format!("j{i}") == joint.name);
                for c in 0..6 {
                    let mut side = Vec::new();
                    for sgn in [1.0, -1.0] {
                        let x = match (joint.kind, urdf_joint) {
                            (JointKind::FreeFlyer, _) => {
                                relative(&m, base, tip, &perturbed_free_flyer(&q, c, sgn * h))
                            }
                            (_, Some(i)) => {
                                let p = Perturb {
                                    joint: i,
                                    k: c,
                                    h: sgn * h,
                                };
                                relative(&r.load(Some(p))?, base, tip, &q)
                            }
                            (_, None) => {
                                return Err(TestCaseError::fail(format!(
                                    "joint {} is not in the URDF",
                                    joint.name
                                )))
                            }
                        };
                        side.push(m0_inv * x);
                    }
                    // (M0^-1 M(+h) - M0^-1 M(-h)) / 2h = hat(K e_c) + O(h^2).
                    let (p, n) = (&side[0], &side[1]);
                    let d = |a: f64, b: f64| (a - b) / (2.0 * h);
                    let rot = |i: usize, l: usize| d(p.rot.0[i][l], n.rot.0[i][l]);
                    let col = [
                        d(p.trans.0[0], n.trans.0[0]),
                        d(p.trans.0[1], n.trans.0[1]),
                        d(p.trans.0[2], n.trans.0[2]),
                        (rot(2, 1) - rot(1, 2)) / 2.0,
                        (rot(0, 2) - rot(2, 0)) / 2.0,
                        (rot(1, 0) - rot(0, 1)) / 2.0,
                    ];
                    for (row, want) in col.iter().enumerate() {
                        let got = k[row * ncols + 6 * j + c];
                        fd.check((got - want).abs(), tol, || {
                            format!("tip {tip}, base {base:?}, joint {j} column {c} row {row}")
                        })?;
                    }
                }
            }
            Ok(())
        },
    );
    let cases = config().cases;
    assert!(
        moving.get() >= cases / 2,
        "only {} of {cases} robots had a nonzero kinematic regressor",
        moving.get()
    );
}

// ---------------------------------------------------------------------------------
// (d) torques_into with the extra columns: the regressor times the parameters, and
// the extras as defined (Ia a + fv v + fs sign(v) + off, coupled motors).

#[test]
fn torques_with_extras_are_the_regressor_times_the_parameters() {
    let yphi = Observed::new("|torques_into - Y phi|");
    let extras = Observed::new("|torques_into - rnea - extras by hand|");
    run(
        "torques with extras",
        (
            robot(),
            bodies(),
            (any::<bool>(), any::<bool>(), any::<bool>(), any::<bool>()),
            any::<bool>(),
        ),
        &[&yphi, &extras],
        |(r, bodies, (ia, fv, fs, off), coupled)| {
            let m = r.load(None)?;
            let x = Extras {
                actuator_inertia: ia,
                viscous_friction: fv,
                coulomb_friction: fs,
                offset: off,
            };
            let mut rng = Rng::new(r.seed);
            let one_dof: Vec<usize> = (0..m.joints.len())
                .filter(|&j| m.joints[j].nv() == 1)
                .collect();
            // A motor turning with two joints (as the TX40's wrist), when there are two.
            let motor = (coupled && one_dof.len() >= 2).then(|| CoupledMotor {
                number: 1,
                joints: vec![
                    (one_dof[0], rng.range(0.5, 2.0)),
                    (one_dof[one_dof.len() - 1], rng.range(-2.0, -0.5)),
                ],
            });
            let mut layout = ParamLayout::figaroh(&m, x);
            if let Some(motor) = &motor {
                layout = layout.with_coupled_motors(vec![motor.clone()], &MotorParam::ALL);
            }
            let std = physical_params(&m, &bodies);
            let mut phi = layout.from_pinocchio_std(&std);
            for (c, col) in layout.columns.iter().enumerate() {
                if !matches!(col, Column::Std { .. }) {
                    phi[c] = rng.range(-3.0, 3.0);
                }
            }
            prop_assert_eq!(layout.to_pinocchio_std(&m, &phi), std.clone());
            let value = |want: &Column| {
                let c = layout.columns.iter().position(|col| col == want);
                c.map_or(0.0, |c| phi[c])
            };
            let n = layout.len();
            let mut rws = RegressorWorkspace::<f64>::new(&m);
            let mut ws = Workspace::<f64>::new(&m);
            let (mut y, mut tau, mut rigid) =
                (vec![0.0; m.nv * n], vec![0.0; m.nv], vec![0.0; m.nv]);
            for (s, (q, v, a)) in states(&m, &mut rng, 4).into_iter().enumerate() {
                let g = GRAVITY;
                regressor_into(&m, &layout, &mut rws, &q, &v, &a, g, &mut y);
                torques_into(&m, &layout, &mut rws, &phi, &q, &v, &a, g, &mut tau);
                rnea_into(&m, &mut ws, &std, &q, &v, &a, g, &mut rigid);
                // The extras by their definition, row by row.
                let mut by_hand = vec![0.0; m.nv];
                let mut magnitude = vec![0.0; m.nv];
                let mut add = |row: usize, x: f64| {
                    by_hand[row] += x;
                    magnitude[row] += x.abs();
                };
                for &j in &one_dof {
                    let k = m.joints[j].idx_v;
                    let p = |param| value(&Column::Joint { joint: j, param });
                    add(k, p(JointParam::Ia) * a[k]);
                    add(k, p(JointParam::Fv) * v[k]);
                    add(k, p(JointParam::Fs) * sign_f64(v[k]));
                    add(k, p(JointParam::Off));
                }
                if let Some(motor) = &motor {
                    let p = |param| value(&Column::Motor { motor: 0, param });
                    let w: f64 = motor
                        .joints
                        .iter()
                        .map(|&(j, c)| c * v[m.joints[j].idx_v])
                        .sum();
                    for &(jr, cr) in &motor.joints {
                        let row = m.joints[jr].idx_v;
                        // The cross terms only: the diagonal ones are the joint's own Ia, fv.
                        let others = |x: &[f64]| -> f64 {
                            motor
                                .joints
                                .iter()
                                .filter(|&&(j, _)| j != jr)
                                .map(|&(j, c)| c * x[m.joints[j].idx_v])
                                .sum()
                        };
                        add(row, cr * p(MotorParam::Ia) * others(&a));
                        add(row, cr * p(MotorParam::Fv) * others(&v));
                        add(row, cr * p(MotorParam::Fs) * sign_f64(w));
                    }
                }
                for row in 0..m.nv {
                    let at = || format!("state {s}, row {row}");
                    let (yp, abs) = mat_vec(&y, &phi, row);
                    yphi.check(
                        (tau[row] - yp).abs(),
                        TORQUE_TOL * (abs + tau[row].abs()),
                        at,
                    )?;
                    let want = rigid[row] + by_hand[row];
                    let scale = abs + rigid[row].abs() + magnitude[row];
                    extras.check((tau[row] - want).abs(), TORQUE_TOL * scale, at)?;
                }
            }
            Ok(())
        },
    );
}
