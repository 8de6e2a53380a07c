//! The validated robot model: a tree of moving joints, each carrying the rigid body
//! it moves (all links fixed to it merged), plus every named frame.
//!
//! A [`Model`] is immutable once built. It is read from a URDF by
//! [`Model::from_urdf_file`] / [`Model::from_urdf_str`] (see the `urdf` module's table
//! for what is accepted and how every URDF construct is treated). Algorithms take it by reference
//! together with their own workspace, as Pinocchio's `algo(model, data, ...)`.
//!
//! Indices: joint `j` of `model.joints` is Pinocchio's joint `j + 1` (Pinocchio's
//! index 0 is the universe). Joints are in Pinocchio's order: a depth-first walk of
//! the URDF tree from the root, children visited in the byte order of their joint
//! names (urdfdom keeps joints in a `std::map`). A parent always precedes its children.

mod error;
mod inertia;
mod joint;
mod urdf;

pub use error::ModelErrorKind;
pub use inertia::{Inertia, StdParams};
pub use joint::{project, Axis, JointKind};
pub use urdf::{
    collision_geometry, xml_document, CollisionGeometry, CollisionPrimitive, LoadOptions,
    MimicPolicy, Shape,
};

use crate::spatial::Se3;

/// Position, velocity and effort limits of a joint (URDF `<limit>`).
///
/// For a free flyer, and for the `[cos, sin]` coordinates of a continuous joint, the
/// position bounds are those Pinocchio writes: `±f64::MAX` and `±1.01`.
#[derive(Clone, Debug, PartialEq)]
pub struct Limits {
    /// Lower position bounds (length `nq`).
    pub lower: Vec<f64>,
    /// Upper position bounds (length `nq`).
    pub upper: Vec<f64>,
    /// Velocity bounds (length `nv`).
    pub velocity: Vec<f64>,
    /// Effort bounds (length `nv`).
    pub effort: Vec<f64>,
}

/// A moving joint and the body it carries.
#[derive(Clone, Debug)]
pub struct Joint {
    /// The URDF joint name (`root_joint` for the free flyer).
    pub name: String,
    /// What the joint does.
    pub kind: JointKind,
    /// The parent joint (`None`: attached to the world).
    pub parent: Option<usize>,
    /// Placement of this joint's frame in the parent joint's frame at `q = 0`
    /// (the URDF `<origin>`, with every intermediate fixed joint composed in).
    pub placement: Se3<f64>,
    /// Offset of this joint's coordinates in `q`.
    pub idx_q: usize,
    /// Offset of this joint's coordinates in `v`, `a` and `tau`.
    pub idx_v: usize,
    /// Limits from the URDF.
    pub limits: Limits,
    /// The merged body moved by this joint, expressed in the joint frame.
    pub body: Inertia,
    /// The URDF link whose frame is this joint's frame.
    pub link: String,
    /// URDF `<dynamics damping friction>` if given (viscous, Coulomb).
    pub dynamics: Option<(f64, f64)>,
}

impl Joint {
    /// Length of this joint's configuration.
    pub fn nq(&self) -> usize {
        self.kind.nq()
    }
    /// Length of this joint's velocity.
    pub fn nv(&self) -> usize {
        self.kind.nv()
    }
}

/// What a frame stands for, as Pinocchio's `FrameType`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FrameKind {
    /// A URDF link.
    Body,
    /// A moving joint.
    Joint,
    /// A URDF fixed joint (and the universe, frame 0).
    FixedJoint,
}

/// A named frame rigidly attached to a joint (or to the world).
#[derive(Clone, Debug)]
pub struct Frame {
    /// Link or joint name.
    pub name: String,
    /// What it stands for.
    pub kind: FrameKind,
    /// The joint it moves with (`None`: the world).
    pub parent_joint: Option<usize>,
    /// Its constant placement in that joint's frame.
    pub placement: Se3<f64>,
}

/// A robot: moving joints with their bodies, and frames.
#[derive(Clone, Debug)]
pub struct Model {
    /// The URDF robot name.
    pub name: String,
    /// Moving joints in Pinocchio order (parents first).
    pub joints: Vec<Joint>,
    /// Every frame, in Pinocchio order; frame 0 is `universe`.
    pub frames: Vec<Frame>,
    /// Configuration size.
    pub nq: usize,
    /// Velocity size.
    pub nv: usize,
    /// Mass of the links fixed to the world (not part of any moving body).
    pub world_mass: f64,
    /// Things accepted but worth knowing (a non-physical inertia, an ignored mimic tag).
    pub warnings: Vec<String>,
    /// The `<origin>`s kept as written whose `rpy` has an angle within 1e-9 rad of a
    /// multiple of pi/2 but not at it (a `1.57079632679`), which
    /// `LoadOptions::snap_right_angles` would take exactly (0 when it did).
    pub near_right_angles: usize,
}

impl Model {
    /// A hint for [`Model::near_right_angles`], if there are any.
    pub fn right_angles_note(&self) -> Option<String> {
        (self.near_right_angles > 0).then(|| {
            format!(
                "{} <origin>s have rpy angles within {:e} rad of a multiple of pi/2 (such as \
                 1.57079632679), kept as written as Pinocchio does; figaroh-codegen \
                 --snap-right-angles takes them exactly, for fewer operations (README, \"The \
                 compiler\")",
                self.near_right_angles,
                crate::spatial::RIGHT_ANGLE_SNAP
            )
        })
    }

    /// The joint called `name`.
    pub fn joint_index(&self, name: &str) -> Option<usize> {
        self.joints.iter().position(|j| j.name == name)
    }

    /// The first frame called `name` (frames of links come after the frame of the
    /// joint above them, so a link and a joint of the same name resolve to the joint).
    pub fn frame_index(&self, name: &str) -> Option<usize> {
        self.frames.iter().position(|f| f.name == name)
    }

    /// Number of moving bodies (one per joint).
    pub fn n_bodies(&self) -> usize {
        self.joints.len()
    }

    /// Standard inertial parameters of every body, concatenated (`10 * n_bodies`,
    /// Pinocchio order per body, see [`StdParams`]).
    pub fn std_params(&self) -> Vec<f64> {
        self.joints
            .iter()
            .flat_map(|j| j.body.to_params())
            .collect()
    }

    /// Total mass of the moving bodies.
    pub fn total_mass(&self) -> f64 {
        self.joints.iter().map(|j| j.body.mass).sum()
    }

    /// The chain of joints from the root to `j` (inclusive), root first.
    pub fn support(&self, j: usize) -> Vec<usize> {
        let mut s = vec![j];
        let mut k = j;
        while let Some(p) = self.joints[k].parent {
            s.push(p);
            k = p;
        }
        s.reverse();
        s
    }

    /// A 64-bit fingerprint of everything the algorithms read (names, joint kinds,
    /// axes, placements, bodies, frames, sizes; not the warnings): two models with the
    /// same fingerprint give the same results. A generated module carries the
    /// fingerprint of the model it was traced from (`MODEL_FINGERPRINT`), so that the
    /// runtime can tell which generated code computes a model it loaded.
    pub fn fingerprint(&self) -> u64 {
        let text = format!(
            "{:?}|{:?}|{:?}|{}|{}",
            self.name, self.joints, self.frames, self.nq, self.nv
        );
        fnv1a(&[text.as_bytes()])
    }

    /// The configuration at rest: zero angles, identity quaternion, `[1, 0]` for
    /// continuous joints.
    pub fn neutral(&self) -> Vec<f64> {
        let mut q = vec![0.0; self.nq];
        for j in &self.joints {
            match j.kind {
                JointKind::RevoluteUnbounded(_) => q[j.idx_q] = 1.0,
                JointKind::FreeFlyer => q[j.idx_q + 6] = 1.0,
                _ => {}
            }
        }
        q
    }
}

/// FNV-1a (64 bits) over `parts`, each followed by a separator byte.
pub(crate) fn fnv1a(parts: &[&[u8]]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for p in parts {
        for b in *p {
            h ^= *b as u64;
            h = h.wrapping_mul(0x0100_0000_01b3);
        }
        h ^= 0xff;
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    h
}
