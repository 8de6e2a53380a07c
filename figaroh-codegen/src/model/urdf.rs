//! URDF to [`Model`]: the document is read with `roxmltree` alone (well-formedness,
//! then every element and attribute the model reads, each error with its line), then
//! turned into a validated semantic model.
//!
//! No URDF crate: urdf-rs (used until now) brought RustyXML, serde-xml-rs (xml-rs),
//! quick-xml and regex, about 48 s of the 254 s of CPU of a cold release build of the
//! `figaroh` command, and its errors named no line. The model reads only links
//! (name, inertial) and joints (name, type, origin, parent, child, axis, limit,
//! dynamics, mimic); the defaults below are those urdf-rs 0.10 applied, the URDF
//! specification's but for a `revolute` or `prismatic` joint without `<limit>`,
//! which urdf-rs (and so this reader) accepts and urdfdom refuses.
//!
//! # How each URDF construct is treated
//!
//! | construct | treatment |
//! |---|---|
//! | `revolute`, `continuous`, `prismatic` joints | moving joints (`continuous`: `q = [cos, sin]`) |
//! | `fixed` joints | not joints: the child link is merged into the parent's body; the joint and link stay frames |
//! | `floating`, `planar`, `spherical`, other types | error naming the joint (use [`LoadOptions::free_flyer`] for a floating base) |
//! | `<mimic>` | [`MimicPolicy::Reject`] (default): error; [`MimicPolicy::Independent`]: an independent joint, as Pinocchio, with a warning |
//! | no `<inertial>`, or zero mass | a massless link (contributes nothing) |
//! | negative mass, NaN/inf anywhere | error naming the link or joint |
//! | inertia not physical (negative principal moment, triangle inequality broken) | loaded as is with a warning (as Pinocchio); an error with [`LoadOptions::strict_inertia`] |
//! | several root links, a link with two parents, a cycle, a missing parent/child link | error naming the links |
//! | links attached to the root by fixed joints (fixed base) | belong to the world: not part of any body |
//! | no `<origin>` (joint or inertial); no `xyz` or `rpy` in it | the identity; zero |
//! | `<origin quat_xyzw>` | URDF 1.1 and later (`<robot version>`; missing or malformed is 1.0): the rotation, normalised (a zero quaternion is the identity), an error with `rpy` too; before 1.1, ignored (as urdfdom) |
//! | an `rpy` angle within 1e-9 rad of a multiple of pi/2 (`1.57079632679`, `3.14159265359`) | as written, as Pinocchio, counted in [`Model::near_right_angles`] (a note in the compiler's report and `figaroh inspect`); with [`LoadOptions::snap_right_angles`] (`figaroh-codegen --snap-right-angles`) exactly that multiple (sine and cosine 0 and +-1: an exact axis permutation), with one warning giving the farthest moved when one is moved by more than rounding |
//! | no `<axis>` | `(1, 0, 0)`; an `<axis>` without `xyz` is an error |
//! | `<limit>` | kept as [`super::Limits`]; none at all (even on a `revolute` or `prismatic` joint): all zero |
//! | `<limit>` without `lower`, `upper` or `effort` | before URDF 1.2: 0; from 1.2: no limit (`-inf`, `inf`, `inf`), and `upper < lower` is an error. In every version a NaN or a negative `effort` or `velocity` is an error; from 1.2 also a negative `acceleration`, `deceleration` or `jerk`. `velocity` is always required |
//! | `<dynamics>` | kept as `(damping, friction)`, 0 for a missing attribute |
//! | `<collision>` | not read by the loader; [`collision_geometry`] reads its primitives apart (its table says what each geometry gives) |
//! | `<visual>`, `<gazebo>`, `<transmission>`, `<material>`, `<calibration>`, `<safety_controller>` | ignored (visuals and top-level blocks other than links and joints are not read at all: a texture without a file name or an unknown geometry does not stop the load); `<calibration>` and `<safety_controller>` are still checked (numbers, `k_velocity` required) |
//! | a child element given twice (`<origin>`, `<axis>`, `<mass>`, ...), a required one missing (`<parent>`, `<mass>`, `<inertia>`), a required attribute missing (`name`, `link`, `value`, `ixx`.., `xyz` of `<axis>`, `joint` of `<mimic>`), a number or vector that does not parse | error with the line and the element |

mod collision;

pub use collision::{
    collision_geometry, xml_document, CollisionGeometry, CollisionPrimitive, Shape,
};

use super::{Axis, Frame, FrameKind, Inertia, Joint, JointKind, Limits, Model, ModelErrorKind};
use crate::spatial::{
    quat_to_matrix, rpy_to_matrix, rpy_to_matrix_snapped, Mat3, Se3, Vec3, RIGHT_ANGLE_SNAP,
};
use crate::Error;
use std::cell::RefCell;
use std::collections::{BTreeMap, HashMap};
use std::path::Path;

/// What to do with `<mimic>` joints.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum MimicPolicy {
    /// A mimic joint is an error (the identification model would silently be wrong).
    #[default]
    Reject,
    /// A mimic joint is an independent joint with its own coordinate, as Pinocchio's
    /// URDF parser does; a warning is recorded.
    Independent,
}

/// How to load a URDF.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct LoadOptions {
    /// Put a 6-DoF free-flyer joint (`root_joint`) between the world and the root link.
    pub free_flyer: bool,
    /// What to do with `<mimic>` joints.
    pub mimic: MimicPolicy,
    /// Reject links whose inertia is not physically realisable instead of warning.
    pub strict_inertia: bool,
    /// Take an `rpy` angle within [`RIGHT_ANGLE_SNAP`] (1e-9 rad) of a multiple of pi/2
    /// as that multiple exactly, with a warning when that moves it by more than rounding
    /// (a `1.57079632679`, pi/2 written with twelve digits, is 4.9e-12 rad short). The
    /// rotation is then an exact axis permutation, as its author meant, and the
    /// generated code drops every product with its zeros (TX40: 18-57% less time per
    /// function, docs/benchmarks.md). Off by default: Pinocchio keeps the angles as
    /// written, and a badly conditioned model amplifies the difference (the
    /// forward dynamics of TIAGo then differ from Pinocchio's by 5e-8).
    pub snap_right_angles: bool,
}

impl Model {
    /// Reads a URDF file.
    pub fn from_urdf_file(path: impl AsRef<Path>, opts: &LoadOptions) -> Result<Model, Error> {
        let path = path.as_ref();
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path)
            .map_err(|e| Error::model(file.clone(), None, ModelErrorKind::Io(e.to_string())))?;
        Model::from_urdf_str(&text, &file, opts)
    }

    /// Reads a URDF held in a string; `file` names it in errors.
    pub fn from_urdf_str(text: &str, file: &str, opts: &LoadOptions) -> Result<Model, Error> {
        Loader::new(text, file, opts)?.load()
    }
}

struct Loader<'a> {
    file: &'a str,
    opts: &'a LoadOptions,
    /// `<robot name>`.
    name: String,
    /// The top-level `<link>`s and `<joint>`s, in the file's order.
    links: Vec<UrdfLink>,
    joints: Vec<UrdfJoint>,
    link_lines: HashMap<String, u32>,
    joint_lines: HashMap<String, u32>,
    /// The `<origin>`s whose `rpy` has an angle within [`RIGHT_ANGLE_SNAP`] of a right
    /// angle but not at it, and how far the farthest is (with `snap_right_angles` one
    /// warning names them, without they are counted in [`Model::near_right_angles`]).
    near_right_angles: RefCell<Vec<(String, f64)>>,
}

/// A URDF version, `(major, minor)`.
type Version = (u32, u32);

/// From this version on, an `<origin>` may give its rotation as `quat_xyzw` (before, the
/// attribute is ignored, as urdfdom does).
const QUAT_XYZW_SINCE: Version = (1, 1);

/// From this version on, a `<limit>` attribute left out means no limit (infinite), and
/// a NaN, negative effort, velocity, acceleration, deceleration or jerk, or an upper
/// limit below the lower one is an error (before, left out is 0 and nothing is checked).
const LIMITS_SINCE: Version = (1, 2);

/// The version of `<robot version="major.minor">`: 1.0 when missing (as urdfdom) or
/// malformed (as urdf-rs).
fn urdf_version(robot: Node<'_, '_>) -> Version {
    robot
        .attribute("version")
        .and_then(|v| {
            let (major, minor) = v.trim().split_once('.')?;
            Some((major.parse().ok()?, minor.parse().ok()?))
        })
        .unwrap_or((1, 0))
}

type Node<'a, 'input> = roxmltree::Node<'a, 'input>;

/// What is wrong in the document, and on which line.
type XmlError = (u32, String);

/// A link as the file gives it.
struct UrdfLink {
    name: String,
    inertial: Option<UrdfInertial>,
}

/// An `<inertial>`: its frame, mass and inertia about the centre of mass
/// (`[ixx, ixy, ixz, iyy, iyz, izz]`).
struct UrdfInertial {
    origin: Pose,
    mass: f64,
    inertia: [f64; 6],
}

/// An `<origin>`: translation and rotation (from `rpy`, or `quat_xyzw`).
struct Pose {
    xyz: [f64; 3],
    /// The rotation as written.
    rot: [[f64; 3]; 3],
    /// The `rpy` it was made from (none for `quat_xyzw` or no `<origin>`).
    rpy: Option<[f64; 3]>,
}

impl Pose {
    /// A missing `<origin>`.
    const IDENTITY: Pose = Pose {
        xyz: [0.0; 3],
        rot: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
        rpy: None,
    };
}

/// The joint types the model reads.
#[derive(Clone, Copy)]
enum JointType {
    Fixed,
    /// A moving joint, made from its axis.
    Moving(fn(Axis) -> JointKind),
}

impl JointType {
    fn parse(ty: &str) -> Option<JointType> {
        Some(match ty {
            "fixed" => JointType::Fixed,
            "revolute" => JointType::Moving(JointKind::Revolute),
            "continuous" => JointType::Moving(JointKind::RevoluteUnbounded),
            "prismatic" => JointType::Moving(JointKind::Prismatic),
            _ => return None,
        })
    }
}

/// A joint as the file gives it, with the defaults of the module's table for what it
/// leaves out.
struct UrdfJoint {
    name: String,
    joint_type: JointType,
    origin: Pose,
    parent: String,
    child: String,
    axis: [f64; 3],
    limit: UrdfLimit,
    /// `(damping, friction)`.
    dynamics: Option<(f64, f64)>,
    /// The joint it mimics.
    mimic: Option<String>,
}

/// A `<limit>`; all zero when the joint has none.
#[derive(Default)]
struct UrdfLimit {
    lower: f64,
    upper: f64,
    effort: f64,
    velocity: f64,
}

/// The line an element starts on.
fn line_of(n: Node<'_, '_>) -> u32 {
    n.document().text_pos_at(n.range().start).row
}

/// An element for messages: `<origin> of 'shoulder_pan_joint'`.
fn what(n: Node<'_, '_>) -> String {
    format!("<{}> of '{}'", n.tag_name().name(), owner_name(n))
}

/// The name of the link or joint a node belongs to, for messages.
fn owner_name<'a>(node: Node<'a, '_>) -> &'a str {
    node.ancestors()
        .find(|a| a.has_tag_name("link") || a.has_tag_name("joint"))
        .and_then(|a| a.attribute("name"))
        .unwrap_or("?")
}

/// A `<visual>` or `<collision>` of a link: geometry, which the model does not read.
fn is_geometry(n: Node<'_, '_>) -> bool {
    n.has_tag_name("visual") || n.has_tag_name("collision")
}

/// The first child element `<tag>` of `node`.
fn child<'a, 'i>(node: Node<'a, 'i>, tag: &str) -> Option<Node<'a, 'i>> {
    node.children().find(|c| c.has_tag_name(tag))
}

fn required_child<'a, 'i>(node: Node<'a, 'i>, tag: &str) -> Result<Node<'a, 'i>, XmlError> {
    child(node, tag).ok_or_else(|| {
        (
            line_of(node),
            format!("{} has no <{tag}> (required)", what(node)),
        )
    })
}

fn required_attr<'a>(node: Node<'a, '_>, name: &str) -> Result<&'a str, XmlError> {
    node.attribute(name).ok_or_else(|| {
        (
            line_of(node),
            format!("{} has no attribute {name} (required)", what(node)),
        )
    })
}

/// Attribute `name="value"` of `node` as `N` numbers separated by white space.
fn parse_numbers<const N: usize>(
    node: Node<'_, '_>,
    name: &str,
    value: &str,
) -> Result<[f64; N], XmlError> {
    let parsed: Option<Vec<f64>> = value.split_whitespace().map(|p| p.parse().ok()).collect();
    parsed
        .and_then(|v| <[f64; N]>::try_from(v).ok())
        .ok_or_else(|| {
            let expected = if N == 1 {
                "a number".to_string()
            } else {
                format!("{N} numbers")
            };
            (
                line_of(node),
                format!("{}: {name}=\"{value}\" (expected {expected})", what(node)),
            )
        })
}

/// Attribute `name` of `node` as `N` numbers, if it has one.
fn numbers<const N: usize>(node: Node<'_, '_>, name: &str) -> Result<Option<[f64; N]>, XmlError> {
    node.attribute(name)
        .map(|v| parse_numbers(node, name, v))
        .transpose()
}

/// Attribute `name` of `node` as a number, if it has one.
fn number(node: Node<'_, '_>, name: &str) -> Result<Option<f64>, XmlError> {
    Ok(numbers::<1>(node, name)?.map(|[x]| x))
}

fn required_number(node: Node<'_, '_>, name: &str) -> Result<f64, XmlError> {
    let [x] = parse_numbers(node, name, required_attr(node, name)?)?;
    Ok(x)
}

const INERTIA: [&str; 6] = ["ixx", "ixy", "ixz", "iyy", "iyz", "izz"];

/// What the URDF specification requires, checked over every element the model reads
/// (also those it then ignores, as `<calibration>`), in document order, so that the
/// error has a line: a child element given twice where one is allowed, a required
/// element or attribute missing, a number that does not parse, a vector without
/// its 3 numbers.
fn check_elements(root: Node<'_, '_>) -> Result<(), XmlError> {
    // Only what the model reads: the top-level links and joints without their
    // <visual> and <collision>.
    let nodes = root
        .children()
        .filter(|n| n.has_tag_name("link") || n.has_tag_name("joint"))
        .flat_map(|n| n.descendants())
        .filter(|n| n.is_element() && !n.ancestors().any(is_geometry));
    for node in nodes {
        let tag = node.tag_name().name();
        let top = node.parent_element() == Some(root);
        let in_joint = node
            .parent_element()
            .is_some_and(|p| p.has_tag_name("joint") && p.parent_element() == Some(root));
        let unique: &[&str] = match tag {
            "link" if top => &["inertial"],
            "inertial" => &["origin", "mass", "inertia"],
            "joint" if top => &[
                "origin",
                "parent",
                "child",
                "axis",
                "limit",
                "dynamics",
                "mimic",
                "calibration",
                "safety_controller",
            ],
            _ => &[],
        };
        for u in unique {
            if let Some(second) = node.children().filter(|c| c.has_tag_name(*u)).nth(1) {
                return Err((
                    line_of(second),
                    format!("{} has a second <{u}> (at most one is allowed)", what(node)),
                ));
            }
        }
        let required: &[&str] = match tag {
            "inertial" => &["mass", "inertia"],
            "joint" if top => &["parent", "child"],
            _ => &[],
        };
        for r in required {
            required_child(node, r)?;
        }
        let attrs: &[&str] = match tag {
            "link" | "joint" if top => &["name"],
            "mass" => &["value"],
            "inertia" => &INERTIA,
            "parent" | "child" if in_joint => &["link"],
            "axis" if in_joint => &["xyz"],
            "limit" if in_joint => &["velocity"],
            "mimic" if in_joint => &["joint"],
            "safety_controller" if in_joint => &["k_velocity"],
            _ => &[],
        };
        for a in attrs {
            required_attr(node, a)?;
        }
        for at in node.attributes() {
            let (name, value) = (at.name(), at.value());
            match name {
                "xyz" | "rpy" | "size" | "scale" => {
                    parse_numbers::<3>(node, name, value)?;
                }
                "value" if tag == "mass" => {
                    parse_numbers::<1>(node, name, value)?;
                }
                "ixx" | "ixy" | "ixz" | "iyy" | "iyz" | "izz" | "radius" | "length" | "lower"
                | "upper" | "effort" | "velocity" | "damping" | "friction" | "multiplier"
                | "offset" | "rising" | "falling" | "k_position" | "k_velocity"
                | "soft_lower_limit" | "soft_upper_limit" => {
                    parse_numbers::<1>(node, name, value)?;
                }
                _ => {}
            }
        }
    }
    Ok(())
}

/// The `<origin>` child of `parent`; the identity if it has none, and a missing `xyz`
/// or `rpy` is zero.
fn read_origin(parent: Node<'_, '_>, version: Version) -> Result<Pose, XmlError> {
    let Some(o) = child(parent, "origin") else {
        return Ok(Pose::IDENTITY);
    };
    let xyz = numbers(o, "xyz")?.unwrap_or([0.0; 3]);
    let quat = if version >= QUAT_XYZW_SINCE {
        numbers::<4>(o, "quat_xyzw")?
    } else {
        None
    };
    let (rot, rpy) = match quat {
        Some(_) if o.attribute("rpy").is_some() => {
            return Err((
                line_of(o),
                format!("{} has both rpy and quat_xyzw (give one)", what(o)),
            ))
        }
        Some(q) => (quat_rotation(q), None),
        None => {
            let rpy = numbers(o, "rpy")?.unwrap_or([0.0; 3]);
            (rpy_to_matrix(rpy), Some(rpy))
        }
    };
    Ok(Pose { xyz, rot, rpy })
}

/// The rotation of `quat_xyzw`, normalised; the identity for a zero quaternion (as
/// urdfdom). A NaN or infinite one gives NaN, which the model then refuses.
fn quat_rotation(q: [f64; 4]) -> [[f64; 3]; 3] {
    let norm = q.iter().map(|x| x * x).sum::<f64>().sqrt();
    if norm == 0.0 {
        return Pose::IDENTITY.rot;
    }
    quat_to_matrix(q.map(|x| x / norm)).0
}

fn read_link(node: Node<'_, '_>, version: Version) -> Result<UrdfLink, XmlError> {
    let inertial = match child(node, "inertial") {
        None => None,
        Some(i) => {
            let t = required_child(i, "inertia")?;
            let mut inertia = [0.0; 6];
            for (v, a) in inertia.iter_mut().zip(INERTIA) {
                *v = required_number(t, a)?;
            }
            Some(UrdfInertial {
                origin: read_origin(i, version)?,
                mass: required_number(required_child(i, "mass")?, "value")?,
                inertia,
            })
        }
    };
    Ok(UrdfLink {
        name: required_attr(node, "name")?.to_string(),
        inertial,
    })
}

fn read_joint(
    node: Node<'_, '_>,
    joint_type: JointType,
    version: Version,
) -> Result<UrdfJoint, XmlError> {
    let link = |role| required_attr(required_child(node, role)?, "link");
    let axis = match child(node, "axis") {
        Some(a) => parse_numbers(a, "xyz", required_attr(a, "xyz")?)?,
        None => [1.0, 0.0, 0.0],
    };
    let dynamics = match child(node, "dynamics") {
        Some(d) => Some((
            number(d, "damping")?.unwrap_or(0.0),
            number(d, "friction")?.unwrap_or(0.0),
        )),
        None => None,
    };
    let mimic = match child(node, "mimic") {
        Some(m) => Some(required_attr(m, "joint")?.to_string()),
        None => None,
    };
    Ok(UrdfJoint {
        name: required_attr(node, "name")?.to_string(),
        joint_type,
        origin: read_origin(node, version)?,
        parent: link("parent")?.to_string(),
        child: link("child")?.to_string(),
        axis,
        limit: read_limit(node, version)?,
        dynamics,
        mimic,
    })
}

/// The `<limit>` of a joint: all zero without one (as urdf-rs, also for a revolute or
/// prismatic joint); see [`LIMITS_SINCE`] for the attributes left out.
fn read_limit(joint: Node<'_, '_>, version: Version) -> Result<UrdfLimit, XmlError> {
    let Some(l) = child(joint, "limit") else {
        return Ok(UrdfLimit::default());
    };
    let checked = version >= LIMITS_SINCE;
    let err = |msg: String| (line_of(l), format!("{}: {msg}", what(l)));
    // In every version: a NaN limit, or a negative effort or velocity, means nothing a
    // robot can have (URDF 1.2 says so; before, urdf-rs let them through into the limits
    // a design or a controller reads). `acceleration`, `deceleration` and `jerk` exist
    // from 1.2 only.
    let rates: &[&str] = if checked {
        &["acceleration", "deceleration", "jerk"]
    } else {
        &[]
    };
    for &a in ["lower", "upper", "effort", "velocity"].iter().chain(rates) {
        let Some(x) = number(l, a)? else { continue };
        if x.is_nan() {
            return Err(err(format!("{a} is NaN")));
        }
        if x < 0.0 && a != "lower" && a != "upper" {
            return Err(err(format!("{a}={x} is negative (expected >= 0)")));
        }
    }
    let (lower, upper, effort) = if checked {
        (f64::NEG_INFINITY, f64::INFINITY, f64::INFINITY)
    } else {
        (0.0, 0.0, 0.0)
    };
    let limit = UrdfLimit {
        lower: number(l, "lower")?.unwrap_or(lower),
        upper: number(l, "upper")?.unwrap_or(upper),
        effort: number(l, "effort")?.unwrap_or(effort),
        velocity: required_number(l, "velocity")?,
    };
    if checked && limit.upper < limit.lower {
        return Err(err(format!(
            "upper={} is below lower={} (URDF 1.2)",
            limit.upper, limit.lower
        )));
    }
    Ok(limit)
}

impl<'a> Loader<'a> {
    fn new(text: &'a str, file: &'a str, opts: &'a LoadOptions) -> Result<Self, Error> {
        let err = |line, kind| Error::model(file, line, kind);
        let urdf_err = |(line, msg): XmlError| err(Some(line), ModelErrorKind::Urdf(msg));
        let doc = roxmltree::Document::parse(text).map_err(|e| {
            let pos = e.pos();
            err(Some(pos.row), ModelErrorKind::Xml(e.to_string()))
        })?;
        let root = doc.root_element();
        if root.tag_name().name() != "robot" {
            return Err(err(
                Some(line_of(root)),
                ModelErrorKind::Urdf(format!(
                    "the root element is <{}>, expected <robot>",
                    root.tag_name().name()
                )),
            ));
        }
        check_elements(root).map_err(urdf_err)?;
        let version = urdf_version(root);
        let mut loader = Loader {
            file,
            opts,
            near_right_angles: RefCell::new(Vec::new()),
            name: root.attribute("name").unwrap_or("").to_string(),
            links: Vec::new(),
            joints: Vec::new(),
            link_lines: HashMap::new(),
            joint_lines: HashMap::new(),
        };
        for node in root.children().filter(|n| n.is_element()) {
            let line = line_of(node);
            match node.tag_name().name() {
                "link" => {
                    let link = read_link(node, version).map_err(urdf_err)?;
                    if loader.link_lines.insert(link.name.clone(), line).is_some() {
                        return Err(err(
                            Some(line),
                            ModelErrorKind::DuplicateName {
                                element: "link",
                                name: link.name,
                            },
                        ));
                    }
                    loader.links.push(link);
                }
                "joint" => {
                    let name = node.attribute("name").unwrap_or("").to_string();
                    let ty = node.attribute("type").unwrap_or("");
                    let Some(joint_type) = JointType::parse(ty) else {
                        return Err(err(
                            Some(line),
                            ModelErrorKind::UnsupportedJoint {
                                joint: name,
                                joint_type: ty.to_string(),
                            },
                        ));
                    };
                    if let Some(m) = child(node, "mimic") {
                        if opts.mimic == MimicPolicy::Reject {
                            return Err(err(
                                Some(line_of(m)),
                                ModelErrorKind::Mimic {
                                    joint: name,
                                    leader: m.attribute("joint").unwrap_or("?").to_string(),
                                },
                            ));
                        }
                    }
                    if loader.joint_lines.insert(name.clone(), line).is_some() {
                        return Err(err(
                            Some(line),
                            ModelErrorKind::DuplicateName {
                                element: "joint",
                                name,
                            },
                        ));
                    }
                    let joint = read_joint(node, joint_type, version).map_err(urdf_err)?;
                    loader.joints.push(joint);
                }
                _ => {}
            }
        }
        Ok(loader)
    }

    fn link_err(&self, link: &str, kind: ModelErrorKind) -> Error {
        Error::model(self.file, self.link_lines.get(link).copied(), kind)
    }

    fn joint_err(&self, joint: &str, kind: ModelErrorKind) -> Error {
        Error::model(self.file, self.joint_lines.get(joint).copied(), kind)
    }

    fn load(self) -> Result<Model, Error> {
        if self.links.is_empty() {
            return Err(Error::model(self.file, None, ModelErrorKind::NoLinks));
        }
        let link_index: HashMap<&str, usize> = self
            .links
            .iter()
            .enumerate()
            .map(|(i, l)| (l.name.as_str(), i))
            .collect();

        // Topology: parent joint of every link, child joints of every link (by name order).
        let mut parent_joint: Vec<Option<usize>> = vec![None; self.links.len()];
        let mut children: Vec<BTreeMap<&str, (usize, usize)>> =
            vec![BTreeMap::new(); self.links.len()];
        for (ji, j) in self.joints.iter().enumerate() {
            let p = *link_index.get(j.parent.as_str()).ok_or_else(|| {
                self.joint_err(
                    &j.name,
                    ModelErrorKind::MissingLink {
                        joint: j.name.clone(),
                        role: "parent",
                        link: j.parent.clone(),
                    },
                )
            })?;
            let c = *link_index.get(j.child.as_str()).ok_or_else(|| {
                self.joint_err(
                    &j.name,
                    ModelErrorKind::MissingLink {
                        joint: j.name.clone(),
                        role: "child",
                        link: j.child.clone(),
                    },
                )
            })?;
            if let Some(other) = parent_joint[c] {
                return Err(self.joint_err(
                    &j.name,
                    ModelErrorKind::TwoParents {
                        link: j.child.clone(),
                        joints: [self.joints[other].name.clone(), j.name.clone()],
                    },
                ));
            }
            parent_joint[c] = Some(ji);
            children[p].insert(j.name.as_str(), (ji, c));
        }
        let roots: Vec<usize> = (0..self.links.len())
            .filter(|&l| parent_joint[l].is_none())
            .collect();
        if roots.len() > 1 {
            let names = roots.iter().map(|&l| self.links[l].name.clone()).collect();
            return Err(self.link_err(
                &self.links[roots[1]].name,
                ModelErrorKind::SeveralRoots(names),
            ));
        }
        let Some(&root) = roots.first() else {
            let names = self.links.iter().map(|l| l.name.clone()).collect();
            return Err(self.link_err(&self.links[0].name, ModelErrorKind::Cycle(names)));
        };

        let mut b = Builder {
            model: Model {
                name: self.name.clone(),
                joints: Vec::new(),
                frames: vec![Frame {
                    name: "universe".into(),
                    kind: FrameKind::FixedJoint,
                    parent_joint: None,
                    placement: Se3::identity(),
                }],
                nq: 0,
                nv: 0,
                world_mass: 0.0,
                warnings: Vec::new(),
                near_right_angles: 0,
            },
            visited: vec![false; self.links.len()],
        };
        let mut root_parent = None;
        if self.opts.free_flyer {
            let root_link = &self.links[root].name;
            b.add_joint(
                "root_joint".into(),
                JointKind::FreeFlyer,
                None,
                Se3::identity(),
                free_flyer_limits(),
                root_link.clone(),
                None,
            );
            b.model.frames.push(Frame {
                name: "root_joint".into(),
                kind: FrameKind::Joint,
                parent_joint: Some(0),
                placement: Se3::identity(),
            });
            root_parent = Some(0);
        }
        self.visit(&mut b, root, root_parent, Se3::identity(), &children)?;

        if let Some(l) = b.visited.iter().position(|v| !v) {
            let names = (0..self.links.len())
                .filter(|&k| !b.visited[k])
                .map(|k| self.links[k].name.clone())
                .collect();
            return Err(self.link_err(&self.links[l].name, ModelErrorKind::Cycle(names)));
        }
        let near = self.near_right_angles.take();
        if !self.opts.snap_right_angles {
            b.model.near_right_angles = near.len();
        } else if let Some((first, _)) = near.first() {
            let most = near.iter().map(|s| s.1).fold(0.0, f64::max);
            b.model.warnings.push(format!(
                "{} <origin>s have rpy angles within {RIGHT_ANGLE_SNAP:e} rad of a multiple \
                 of pi/2 (the farthest {most:.1e} rad), taken as exactly that multiple \
                 (snap_right_angles; Pinocchio keeps them as written); the first: {first}",
                near.len()
            ));
        }
        Ok(b.model)
    }

    /// Visits `link`, attached rigidly to `parent` (a model joint, or the world) at
    /// `placement` (the link frame in the parent joint frame).
    fn visit(
        &self,
        b: &mut Builder,
        link: usize,
        parent: Option<usize>,
        placement: Se3<f64>,
        children: &[BTreeMap<&str, (usize, usize)>],
    ) -> Result<(), Error> {
        let l = &self.links[link];
        b.visited[link] = true;
        b.model.frames.push(Frame {
            name: l.name.clone(),
            kind: FrameKind::Body,
            parent_joint: parent,
            placement,
        });
        let (inertia, warning) = self.link_inertia(l)?;
        b.model.warnings.extend(warning);
        let in_parent = inertia.transformed(&placement);
        match parent {
            Some(j) => {
                let body = &mut b.model.joints[j].body;
                *body = body.merged(&in_parent);
            }
            None => b.model.world_mass += inertia.mass,
        }

        for &(ji, child) in children[link].values() {
            let j = &self.joints[ji];
            let origin = self.pose(&j.origin, || format!("joint '{}' <origin>", j.name))?;
            let to_joint = placement * origin;
            if b.visited[child] {
                return Err(self.link_err(
                    &j.child,
                    ModelErrorKind::Cycle(vec![l.name.clone(), j.child.clone()]),
                ));
            }
            let JointType::Moving(make) = j.joint_type else {
                b.model.frames.push(Frame {
                    name: j.name.clone(),
                    kind: FrameKind::FixedJoint,
                    parent_joint: parent,
                    placement: to_joint,
                });
                self.visit(b, child, parent, to_joint, children)?;
                continue;
            };
            if !j.axis.iter().all(|x| x.is_finite()) {
                return Err(self.joint_err(
                    &j.name,
                    ModelErrorKind::Urdf(format!(
                        "joint '{}': <axis xyz> {:?} is not finite (expected a direction)",
                        j.name, j.axis
                    )),
                ));
            }
            let axis = Axis::from_xyz(j.axis).ok_or_else(|| {
                self.joint_err(
                    &j.name,
                    ModelErrorKind::ZeroAxis {
                        joint: j.name.clone(),
                    },
                )
            })?;
            let kind = make(axis);
            if let Some(m) = &j.mimic {
                b.model.warnings.push(format!(
                    "joint '{}' mimics '{}': treated as an independent joint",
                    j.name, m
                ));
            }
            let lim = &j.limit;
            let limits = match kind {
                JointKind::RevoluteUnbounded(_) => Limits {
                    lower: vec![-1.01, -1.01],
                    upper: vec![1.01, 1.01],
                    velocity: vec![lim.velocity],
                    effort: vec![lim.effort],
                },
                _ => Limits {
                    lower: vec![lim.lower],
                    upper: vec![lim.upper],
                    velocity: vec![lim.velocity],
                    effort: vec![lim.effort],
                },
            };
            let idx = b.add_joint(
                j.name.clone(),
                kind,
                parent,
                to_joint,
                limits,
                j.child.clone(),
                j.dynamics,
            );
            b.model.frames.push(Frame {
                name: j.name.clone(),
                kind: FrameKind::Joint,
                parent_joint: Some(idx),
                placement: Se3::identity(),
            });
            self.visit(b, child, Some(idx), Se3::identity(), children)?;
        }
        Ok(())
    }

    fn pose(&self, p: &Pose, place: impl Fn() -> String) -> Result<Se3<f64>, Error> {
        let mut rot = p.rot;
        if let Some(rpy) = p.rpy {
            let (snapped, moved) = rpy_to_matrix_snapped(rpy);
            if moved > 0.0 {
                let place = format!("{} rpy {rpy:?}", place());
                self.near_right_angles.borrow_mut().push((place, moved));
            }
            if self.opts.snap_right_angles {
                rot = snapped;
            }
        }
        if p.xyz
            .iter()
            .chain(rot.iter().flatten())
            .any(|x| !x.is_finite())
        {
            let place = place();
            let name = place.split('\'').nth(1).unwrap_or("").to_string();
            return Err(if place.starts_with("link") {
                self.link_err(&name, ModelErrorKind::NonFinite { place })
            } else {
                self.joint_err(&name, ModelErrorKind::NonFinite { place })
            });
        }
        Ok(Se3 {
            rot: Mat3(rot),
            trans: Vec3(p.xyz),
        })
    }

    /// The inertia of a link in its own frame, and a warning if it is not physical.
    fn link_inertia(&self, l: &UrdfLink) -> Result<(Inertia, Option<String>), Error> {
        let Some(i) = &l.inertial else {
            return Ok((Inertia::ZERO, None));
        };
        let origin = self.pose(&i.origin, || {
            format!("link '{}' <inertial><origin>", l.name)
        })?;
        let [ixx, ixy, ixz, iyy, iyz, izz] = i.inertia;
        if !i.mass.is_finite() || i.inertia.iter().any(|x| !x.is_finite()) {
            return Err(self.link_err(
                &l.name,
                ModelErrorKind::NonFinite {
                    place: format!("link '{}' <inertial>", l.name),
                },
            ));
        }
        if i.mass < 0.0 {
            return Err(self.link_err(
                &l.name,
                ModelErrorKind::NegativeMass {
                    link: l.name.clone(),
                    mass: i.mass,
                },
            ));
        }
        let local = Inertia {
            mass: i.mass,
            com: [0.0; 3],
            inertia_com: [[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]],
        };
        let defect = local.physical_defect();
        if let Some(reason) = defect.clone() {
            if self.opts.strict_inertia {
                return Err(self.link_err(
                    &l.name,
                    ModelErrorKind::NonPhysicalInertia {
                        link: l.name.clone(),
                        reason,
                    },
                ));
            }
        }
        let warning = defect.map(|r| format!("link '{}': {r}; loaded as is", l.name));
        Ok((local.transformed(&origin), warning))
    }
}

struct Builder {
    model: Model,
    visited: Vec<bool>,
}

impl Builder {
    #[allow(clippy::too_many_arguments)]
    fn add_joint(
        &mut self,
        name: String,
        kind: JointKind,
        parent: Option<usize>,
        placement: Se3<f64>,
        limits: Limits,
        link: String,
        dynamics: Option<(f64, f64)>,
    ) -> usize {
        let m = &mut self.model;
        m.joints.push(Joint {
            name,
            kind,
            parent,
            placement,
            idx_q: m.nq,
            idx_v: m.nv,
            limits,
            body: Inertia::ZERO,
            link,
            dynamics,
        });
        m.nq += kind.nq();
        m.nv += kind.nv();
        m.joints.len() - 1
    }
}

fn free_flyer_limits() -> Limits {
    Limits {
        lower: vec![-f64::MAX; 7],
        upper: vec![f64::MAX; 7],
        velocity: vec![f64::MAX; 6],
        effort: vec![f64::MAX; 6],
    }
}
