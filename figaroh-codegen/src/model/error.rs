//! Why a URDF could not become a [`Model`](super::Model): the kind of a
//! [`crate::Error`] (file and line are the error's).

use std::fmt;

/// What was wrong with a URDF.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum ModelErrorKind {
    /// The file could not be read.
    Io(String),
    /// Not well-formed XML (truncated file, bad tag, ...).
    Xml(String),
    /// Well-formed XML that is not a URDF the model can read (missing element or
    /// attribute, a number that does not parse, ...); the error has the line.
    Urdf(String),
    /// Two links or two joints share a name.
    DuplicateName {
        /// `link` or `joint`.
        element: &'static str,
        /// The name.
        name: String,
    },
    /// A joint names a link that does not exist.
    MissingLink {
        /// The joint.
        joint: String,
        /// `parent` or `child`.
        role: &'static str,
        /// The missing link.
        link: String,
    },
    /// A link is the child of two joints.
    TwoParents {
        /// The link.
        link: String,
        /// The joints.
        joints: [String; 2],
    },
    /// More than one link has no parent joint.
    SeveralRoots(Vec<String>),
    /// Some links are not reachable from the root: they form a cycle.
    Cycle(Vec<String>),
    /// No link at all.
    NoLinks,
    /// A joint type this model does not handle.
    UnsupportedJoint {
        /// The joint.
        joint: String,
        /// Its URDF type.
        joint_type: String,
    },
    /// A `<mimic>` joint while the policy is to reject them.
    Mimic {
        /// The mimicking joint.
        joint: String,
        /// The joint it follows.
        leader: String,
    },
    /// A joint axis of zero length.
    ZeroAxis {
        /// The joint.
        joint: String,
    },
    /// A link with a negative mass.
    NegativeMass {
        /// The link.
        link: String,
        /// Its mass.
        mass: f64,
    },
    /// A link whose inertia cannot be that of a real body, under the strict policy.
    NonPhysicalInertia {
        /// The link.
        link: String,
        /// Why.
        reason: String,
    },
    /// A number that is NaN or infinite where a finite one is needed.
    NonFinite {
        /// Where (`link 'x' <inertial>`, `joint 'y' <origin>`, ...).
        place: String,
    },
}

impl fmt::Display for ModelErrorKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        use ModelErrorKind::*;
        match self {
            Io(e) => write!(f, "cannot read the file: {e}"),
            Xml(e) => write!(f, "not well-formed XML: {e}"),
            Urdf(e) => write!(f, "not a valid URDF: {e}"),
            DuplicateName { element, name } => write!(f, "two {element}s are named '{name}'"),
            MissingLink { joint, role, link } => write!(
                f,
                "joint '{joint}': {role} link '{link}' does not exist (expected the name of a <link>)"
            ),
            TwoParents { link, joints } => write!(
                f,
                "link '{link}' is the child of two joints, '{}' and '{}' (a URDF is a tree)",
                joints[0], joints[1]
            ),
            SeveralRoots(r) => write!(
                f,
                "several root links ({}): expected exactly one link that is no joint's child",
                r.join(", ")
            ),
            Cycle(l) => write!(f, "links {} form a cycle (a URDF is a tree)", l.join(", ")),
            NoLinks => write!(f, "no <link> element"),
            UnsupportedJoint { joint, joint_type } => {
                let hint = match joint_type.as_str() {
                    "floating" => "; for a floating base, load the robot with the free-flyer option instead",
                    _ => "",
                };
                write!(
                    f,
                    "joint '{joint}' has type '{joint_type}': supported are revolute, continuous, prismatic and fixed{hint}"
                )
            }
            Mimic { joint, leader } => write!(
                f,
                "joint '{joint}' mimics '{leader}': mimic joints are not modelled; to treat it as an independent joint (as Pinocchio does), set `robot.mimic: independent` in the project (identify, calibrate, excite) or pass --mimic-independent (inspect, regressor, identify, calibrate)"
            ),
            ZeroAxis { joint } => write!(f, "joint '{joint}': <axis xyz> has zero length"),
            NegativeMass { link, mass } => {
                write!(f, "link '{link}': negative mass {mass} kg (expected >= 0)")
            }
            NonPhysicalInertia { link, reason } => write!(f, "link '{link}': {reason}"),
            NonFinite { place } => write!(f, "{place}: a value is NaN or infinite"),
        }
    }
}
