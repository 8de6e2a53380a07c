//! The `excitation:` section as written (the keys of `figaroh excite postures`; the
//! runtime's `figaroh_runtime::excitation::config` checks them; `docs/excitation.md`
//! documents them):
//!
//! ```yaml
//! excitation:
//!   candidates: candidates.yaml   # FIGAROH's calibration_joint_names/_configurations, or a CSV
//!   random: {n: 500, seed: 1, margin: 0.05}   # or seeded random postures (not both)
//!   fixed_joints: {torso_lift_joint: 0.1}     # joints no candidate gives (default: 0)
//!   workspace: {lo: [-1, -1, 0], hi: [1, 1, 2]}  # tool_frame origin in base_frame [m]
//!   noise_std: [1.0e-3, 1.0e-3]   # [m, rad] (default: calibration's position_std, orientation_std)
//!   plateau: 0.999                # k: the first within this fraction of the curve's peak O1
//!   max_postures: 100             # the cap of the curve over k
//!   tolerance: 1.0e-6             # certificate gap
//!   max_iterations: 1000          # of the weight solver
//!   collision:                    # reject self-colliding candidates (figaroh_runtime::collision)
//!     radius: 0.05                # capsules of the bodies without collision primitives [m]
//!     margin: 0.0                 # a posture collides below this distance [m]
//!     srdf: robot.srdf            # its <disable_collisions> pairs are not tested
//!     excluded_pairs: [[forearm_link, wrist_2_link]]
//!     exclude_colliding_at_neutral: false
//! ```
#![allow(missing_docs)]

use serde::Deserialize;
use std::collections::BTreeMap;

/// `excitation.random`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RandomCandidates {
    /// How many postures.
    pub n: usize,
    /// Seed of the generator (default 1).
    pub seed: Option<u64>,
    /// Distance kept from each joint limit [rad or m] (default 0.05).
    pub margin: Option<f64>,
}

/// `excitation.workspace`: an axis-aligned box [m].
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WorkspaceBox {
    /// Lower corner.
    pub lo: [f64; 3],
    /// Upper corner.
    pub hi: [f64; 3],
}

/// `excitation.collision`: the self-collision filter; every key is optional.
#[derive(Debug, Clone, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CollisionSpec {
    /// Capsule radius of the bodies without collision primitives [m].
    pub radius: Option<f64>,
    /// A posture collides below this distance [m].
    pub margin: Option<f64>,
    /// An SRDF (relative to the project file).
    pub srdf: Option<String>,
    /// Pairs of link names not tested.
    pub excluded_pairs: Option<Vec<[String; 2]>>,
    /// Do not test the pairs in collision at the neutral configuration.
    pub exclude_colliding_at_neutral: Option<bool>,
    /// Test only these pairs of link names (default: every pair not excluded).
    pub pairs: Option<Vec<[String; 2]>>,
}

/// `excitation.motion`: `figaroh excite motion` (optimal exciting motions for an
/// identification project); every key is optional. `docs/excitation.md` gives the
/// defaults and what each does.
#[derive(Debug, Clone, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MotionSpec {
    /// Sample period of the designed motion [s] (default: the identification's `ts`).
    pub ts: Option<f64>,
    /// Number of spline segments (default: step 1 adds postures until its criterion
    /// stops improving, one segment between consecutive ones).
    pub segments: Option<usize>,
    /// Waypoints per segment, both ends included (default 3).
    pub waypoints: Option<usize>,
    /// Time between consecutive waypoints [s] (default 1.5).
    pub spacing: Option<f64>,
    /// Limits softened by this fraction (default 0.1).
    pub soften: Option<f64>,
    /// Per-joint overrides of the URDF's limits.
    pub limits: Option<BTreeMap<String, JointLimitSpec>>,
    /// Whether joint torques are limited (default true).
    pub torque: Option<bool>,
    /// Whether joint velocities are limited (default true).
    pub velocity: Option<bool>,
    /// Step 1: design static postures first, the segments through them (default true).
    pub postures: Option<bool>,
    /// Most postures step 1 adds when `segments` is not given (default 10).
    pub max_postures: Option<usize>,
    /// Regularisation of the D-criterion `log det(W^T W + delta I)` (default 1e-6).
    pub delta: Option<f64>,
    /// Smallest distance between tested collision pairs [m] (default: collision margin).
    pub min_distance: Option<f64>,
    /// The frame the workspace box bounds (default: the last frame of the chain).
    pub frame: Option<String>,
    /// Starting points per segment or posture (default 4).
    pub starts: Option<usize>,
    /// Seed of the starting points (default 1).
    pub seed: Option<u64>,
    /// Iterations of the NLP solver per start (default 100).
    pub max_iterations: Option<usize>,
    /// The posture the first segment starts from, per joint (default: step 1's first
    /// posture, else the middle of every range).
    pub start: Option<BTreeMap<String, f64>>,
    /// The NLP solver: `sqp` (default, built in) or `ipopt` (a build with the `ipopt`
    /// feature).
    pub solver: Option<String>,
    /// The criterion: `d_optimal` (default, `log det`) or `marginal` (the sum of the
    /// logs of the base parameters' marginal variances).
    pub criterion: Option<String>,
}

/// `excitation.motion.limits.<joint>`: every key optional (default: the URDF's).
#[derive(Debug, Clone, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointLimitSpec {
    /// `[lower, upper]` [rad or m].
    pub position: Option<[f64; 2]>,
    /// Largest speed [rad/s or m/s].
    pub velocity: Option<f64>,
    /// Largest torque [N m or N].
    pub torque: Option<f64>,
}

/// `excitation:`; every key is optional.
#[derive(Debug, Clone, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExcitationSection {
    pub candidates: Option<String>,
    pub random: Option<RandomCandidates>,
    pub fixed_joints: Option<BTreeMap<String, f64>>,
    pub workspace: Option<WorkspaceBox>,
    pub noise_std: Option<[f64; 2]>,
    pub plateau: Option<f64>,
    pub max_postures: Option<usize>,
    pub tolerance: Option<f64>,
    pub max_iterations: Option<usize>,
    pub collision: Option<CollisionSpec>,
    pub motion: Option<MotionSpec>,
}
