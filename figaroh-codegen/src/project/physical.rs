//! The `identification.physical` block as written (the runtime's
//! `figaroh_runtime::physical::config` turns it into solver options):
//!
//! ```yaml
//! physical:
//!   alpha: 1.0e-4            # prior weight (default 1e-4)
//!   formulation: lmi         # lmi (exact, default) | sampled (FIGAROH's)
//!   directions: 2000         # sampled only
//!   epsilon: 0.0             # sampled only: v^T I v >= epsilon
//!   seed: 1                  # sampled only
//!   mass_ratio: [0.7, 1.3]   # every body with a URDF mass: m in [0.7, 1.3] x URDF mass
//!   massless_max: 0.1        # every body without a URDF mass: m <= 0.1 kg
//!   mass_pairs: left_right   # equal masses: every left_X with right_X, or [[a, b], ...]
//!   mass_bounds:             # absolute, per joint (overrides mass_ratio)
//!     joint_2: [2.0, 6.0]
//!   total_mass: urdf         # a number (kg), or `urdf` (the URDF's moving mass)
//!   com_margin: 0.05         # centre of mass within +-0.05 m of the URDF's, per axis
//!   com_bounds:              # absolute, per joint (overrides com_margin)
//!     joint_3: {lo: [-0.1, -0.1, 0.0], hi: [0.1, 0.1, 0.3]}
//!   nonneg_friction: true    # Ia, fv, fs >= 0 (default true)
//!   prior: entropic          # entropic (log-det divergence, default) | euclidean
//!   entropic_weight: auto    # weight of the entropic prior per body: a number, or
//!                            # `auto` (default): chosen on the held-out part
//!   bounding_ellipsoids: true  # every body's mass in its ellipsoid (default true)
//!   ellipsoids:              # per joint, over the URDF's (collision or kinematic)
//!     joint_3: {center: [0, 0, 0.1], semi_axes: [0.1, 0.1, 0.3], rpy: [0, 0, 0]}
//!   write_unsolved: false    # write the identified URDF when the solve is not `Solved`
//! ```

use serde::Deserialize;
use std::collections::BTreeMap;

/// A total mass: a value in kg, or the URDF's.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(untagged)]
pub enum TotalMass {
    /// kg.
    Value(f64),
    /// `urdf`: the URDF's moving mass.
    Named(String),
}

/// The entropic prior's weight: a value, or `auto` (chosen on the held-out part).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(untagged)]
pub enum EntropicWeight {
    /// The weight per body.
    Value(f64),
    /// `auto`.
    Named(String),
}

/// `physical.mass_pairs`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(untagged)]
pub enum MassPairs {
    /// `left_right`.
    Named(String),
    /// Pairs of joint names.
    Pairs(Vec<[String; 2]>),
}

/// An absolute centre-of-mass box (m, joint frame).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ComBox {
    /// Lower corner.
    pub lo: [f64; 3],
    /// Upper corner.
    pub hi: [f64; 3],
}

/// A bounding ellipsoid in a joint frame (m, rad).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EllipsoidSpec {
    /// Centre.
    pub center: [f64; 3],
    /// Semi-axes (> 0), along the axes rotated by `rpy`.
    pub semi_axes: [f64; 3],
    /// Roll, pitch, yaw of the axes (default none).
    #[serde(default)]
    pub rpy: [f64; 3],
}

/// The `physical` block (see the module docs); every key is optional.
#[derive(Debug, Clone, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PhysicalConfig {
    /// Prior weight.
    pub alpha: Option<f64>,
    /// `lmi` or `sampled`.
    pub formulation: Option<String>,
    /// Sampled directions per body.
    pub directions: Option<usize>,
    /// Sampled lower bound of `v^T I v`.
    pub epsilon: Option<f64>,
    /// Seed of the sampled directions.
    pub seed: Option<u64>,
    /// Mass bounds as ratios of the URDF mass.
    pub mass_ratio: Option<[f64; 2]>,
    /// Upper bound of the mass of every body without a URDF mass (kg).
    pub massless_max: Option<f64>,
    /// Bodies of equal mass: `left_right` (every joint `left_X` with its `right_X`), or
    /// pairs of joint names.
    pub mass_pairs: Option<MassPairs>,
    /// Absolute mass bounds per joint name.
    pub mass_bounds: Option<BTreeMap<String, [f64; 2]>>,
    /// Total mass.
    pub total_mass: Option<TotalMass>,
    /// Centre-of-mass box half-width around the URDF's (m).
    pub com_margin: Option<f64>,
    /// Absolute centre-of-mass boxes per joint name.
    pub com_bounds: Option<BTreeMap<String, ComBox>>,
    /// `Ia, fv, fs >= 0`.
    pub nonneg_friction: Option<bool>,
    /// `entropic` or `euclidean`.
    pub prior: Option<String>,
    /// Weight of the entropic prior.
    pub entropic_weight: Option<EntropicWeight>,
    /// Bound every body's mass by its ellipsoid.
    pub bounding_ellipsoids: Option<bool>,
    /// Ellipsoids per joint name.
    pub ellipsoids: Option<BTreeMap<String, EllipsoidSpec>>,
    /// Write the identified URDF from a solve that is not `Solved`.
    pub write_unsolved: Option<bool>,
}
