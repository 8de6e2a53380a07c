//! URDF to [`Model`]: syntax first (`urdf-rs`, with `roxmltree` for well-formedness
//! and line numbers), then a validated semantic model.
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
//! | `<limit>` | kept as [`super::Limits`]; `<dynamics>` kept as `(damping, friction)` |
//! | `<visual>`, `<collision>`, `<gazebo>`, `<transmission>`, `<material>`, `<calibration>`, `<safety_controller>` | ignored (visuals, collisions and top-level blocks other than links and joints are not even parsed: a texture or mesh urdf-rs would refuse does not stop the load) |
//! | a child element given twice (`<origin>`, `<axis>`, `<mass>`, ...), a required one missing (`<parent>`, `<mass>`, `<inertia>`), a number or vector that does not parse | error with the line and the element |

use super::{Axis, Frame, FrameKind, Inertia, Joint, JointKind, Limits, Model, ModelErrorKind};
use crate::spatial::{rpy_to_matrix, Mat3, Se3, Vec3};
use crate::Error;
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
}

const KNOWN_JOINT_TYPES: [&str; 4] = ["revolute", "continuous", "prismatic", "fixed"];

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
    robot: urdf_rs::Robot,
    link_lines: HashMap<String, u32>,
    joint_lines: HashMap<String, u32>,
    /// Links that have an `<inertial>` element.
    has_inertial: HashMap<String, bool>,
}

/// The name of the link or joint a node belongs to, for messages.
fn owner_name<'a>(node: roxmltree::Node<'a, '_>) -> &'a str {
    node.ancestors()
        .find(|a| a.has_tag_name("link") || a.has_tag_name("joint"))
        .and_then(|a| a.attribute("name"))
        .unwrap_or("?")
}

/// A `<visual>` or `<collision>` of a link: geometry, which the model does not read.
fn is_geometry(n: roxmltree::Node<'_, '_>) -> bool {
    n.has_tag_name("visual") || n.has_tag_name("collision")
}

/// `text` without what the model does not read: the links' `<visual>` and
/// `<collision>`, and every top-level element other than `<link>` and `<joint>`
/// (`<material>`, `<gazebo>`, `<transmission>`, ...). So a URDF whose meshes,
/// textures or simulator blocks urdf-rs would refuse (a `<texture/>` without a file
/// name, an unknown geometry) still gives its dynamics, as it does with Pinocchio.
fn kinematics_only(text: &str, root: roxmltree::Node<'_, '_>) -> String {
    let mut drop: Vec<std::ops::Range<usize>> = Vec::new();
    for n in root.children().filter(|n| n.is_element()) {
        if n.has_tag_name("link") {
            drop.extend(n.children().filter(|c| is_geometry(*c)).map(|c| c.range()));
        } else if !n.has_tag_name("joint") {
            drop.push(n.range());
        }
    }
    let mut out = String::with_capacity(text.len());
    let mut at = 0;
    for r in drop {
        out.push_str(&text[at..r.start]);
        at = r.end;
    }
    out.push_str(&text[at..]);
    out
}

/// What urdf-rs would reject without saying where, checked first so that the error
/// has a line: a child element given twice where one is allowed, a required
/// element or attribute missing, a number that does not parse, a vector without
/// its 3 numbers, an unknown geometry.
fn check_elements(
    doc: &roxmltree::Document<'_>,
    root: roxmltree::Node<'_, '_>,
) -> Result<(), (u32, String)> {
    let line = |n: roxmltree::Node<'_, '_>| doc.text_pos_at(n.range().start).row;
    // Only what the model reads: the top-level links and joints without their
    // <visual> and <collision> (see `kinematics_only`).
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
        let what = |n: roxmltree::Node<'_, '_>| {
            format!("<{}> of '{}'", n.tag_name().name(), owner_name(n))
        };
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
                    line(second),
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
            if !node.children().any(|c| c.has_tag_name(*r)) {
                return Err((
                    line(node),
                    format!("{} has no <{r}> (required)", what(node)),
                ));
            }
        }
        let attrs: &[&str] = match tag {
            "link" | "joint" if top => &["name"],
            "mass" => &["value"],
            "inertia" => &["ixx", "ixy", "ixz", "iyy", "iyz", "izz"],
            "parent" | "child" if in_joint => &["link"],
            "limit" if in_joint => &["velocity"],
            _ => &[],
        };
        for a in attrs {
            if node.attribute(*a).is_none() {
                return Err((
                    line(node),
                    format!("{} has no attribute {a} (required)", what(node)),
                ));
            }
        }
        for at in node.attributes() {
            let (name, value) = (at.name(), at.value());
            let count = match name {
                "xyz" | "rpy" | "size" | "scale" => 3,
                "value" if tag == "mass" => 1,
                "ixx" | "ixy" | "ixz" | "iyy" | "iyz" | "izz" | "radius" | "length" | "lower"
                | "upper" | "effort" | "velocity" | "damping" | "friction" | "multiplier"
                | "offset" | "rising" | "falling" | "k_position" | "k_velocity"
                | "soft_lower_limit" | "soft_upper_limit" => 1,
                _ => continue,
            };
            let parts: Vec<&str> = value.split_whitespace().collect();
            let numbers = parts.iter().all(|p| p.parse::<f64>().is_ok());
            if parts.len() != count || !numbers {
                let expected = if count == 3 { "3 numbers" } else { "a number" };
                return Err((
                    line(node),
                    format!("{}: {name}=\"{value}\" (expected {expected})", what(node)),
                ));
            }
        }
    }
    Ok(())
}

impl<'a> Loader<'a> {
    fn new(text: &'a str, file: &'a str, opts: &'a LoadOptions) -> Result<Self, Error> {
        let err = |line, kind| Error::model(file, line, kind);
        let doc = roxmltree::Document::parse(text).map_err(|e| {
            let pos = e.pos();
            err(Some(pos.row), ModelErrorKind::Xml(e.to_string()))
        })?;
        let root = doc.root_element();
        if root.tag_name().name() != "robot" {
            let line = doc.text_pos_at(root.range().start).row;
            return Err(err(
                Some(line),
                ModelErrorKind::Urdf(format!(
                    "the root element is <{}>, expected <robot>",
                    root.tag_name().name()
                )),
            ));
        }
        check_elements(&doc, root)
            .map_err(|(line, msg)| err(Some(line), ModelErrorKind::Urdf(msg)))?;
        let mut link_lines = HashMap::new();
        let mut joint_lines = HashMap::new();
        let mut has_inertial = HashMap::new();
        for node in root.children().filter(|n| n.is_element()) {
            let line = doc.text_pos_at(node.range().start).row;
            let name = node.attribute("name").unwrap_or("").to_string();
            match node.tag_name().name() {
                "link" => {
                    if link_lines.insert(name.clone(), line).is_some() {
                        return Err(err(
                            Some(line),
                            ModelErrorKind::DuplicateName {
                                element: "link",
                                name,
                            },
                        ));
                    }
                    let inertial = node.children().any(|c| c.has_tag_name("inertial"));
                    has_inertial.insert(name, inertial);
                }
                "joint" => {
                    let ty = node.attribute("type").unwrap_or("");
                    if !KNOWN_JOINT_TYPES.contains(&ty) {
                        return Err(err(
                            Some(line),
                            ModelErrorKind::UnsupportedJoint {
                                joint: name,
                                joint_type: ty.to_string(),
                            },
                        ));
                    }
                    if let Some(m) = node.children().find(|c| c.has_tag_name("mimic")) {
                        if opts.mimic == MimicPolicy::Reject {
                            return Err(err(
                                Some(doc.text_pos_at(m.range().start).row),
                                ModelErrorKind::Mimic {
                                    joint: name,
                                    leader: m.attribute("joint").unwrap_or("?").to_string(),
                                },
                            ));
                        }
                    }
                    if joint_lines.insert(name.clone(), line).is_some() {
                        return Err(err(
                            Some(line),
                            ModelErrorKind::DuplicateName {
                                element: "joint",
                                name,
                            },
                        ));
                    }
                }
                _ => {}
            }
        }
        let robot = urdf_rs::read_from_string(&kinematics_only(text, root))
            .map_err(|e| err(None, ModelErrorKind::Urdf(e.to_string())))?;
        Ok(Loader {
            file,
            opts,
            robot,
            link_lines,
            joint_lines,
            has_inertial,
        })
    }

    fn link_err(&self, link: &str, kind: ModelErrorKind) -> Error {
        Error::model(self.file, self.link_lines.get(link).copied(), kind)
    }

    fn joint_err(&self, joint: &str, kind: ModelErrorKind) -> Error {
        Error::model(self.file, self.joint_lines.get(joint).copied(), kind)
    }

    fn load(self) -> Result<Model, Error> {
        let robot = &self.robot;
        if robot.links.is_empty() {
            return Err(Error::model(self.file, None, ModelErrorKind::NoLinks));
        }
        let link_index: HashMap<&str, usize> = robot
            .links
            .iter()
            .enumerate()
            .map(|(i, l)| (l.name.as_str(), i))
            .collect();

        // Topology: parent joint of every link, child joints of every link (by name order).
        let mut parent_joint: Vec<Option<usize>> = vec![None; robot.links.len()];
        let mut children: Vec<BTreeMap<&str, (usize, usize)>> =
            vec![BTreeMap::new(); robot.links.len()];
        for (ji, j) in robot.joints.iter().enumerate() {
            let p = *link_index.get(j.parent.link.as_str()).ok_or_else(|| {
                self.joint_err(
                    &j.name,
                    ModelErrorKind::MissingLink {
                        joint: j.name.clone(),
                        role: "parent",
                        link: j.parent.link.clone(),
                    },
                )
            })?;
            let c = *link_index.get(j.child.link.as_str()).ok_or_else(|| {
                self.joint_err(
                    &j.name,
                    ModelErrorKind::MissingLink {
                        joint: j.name.clone(),
                        role: "child",
                        link: j.child.link.clone(),
                    },
                )
            })?;
            if let Some(other) = parent_joint[c] {
                return Err(self.joint_err(
                    &j.name,
                    ModelErrorKind::TwoParents {
                        link: j.child.link.clone(),
                        joints: [robot.joints[other].name.clone(), j.name.clone()],
                    },
                ));
            }
            parent_joint[c] = Some(ji);
            children[p].insert(j.name.as_str(), (ji, c));
        }
        let roots: Vec<usize> = (0..robot.links.len())
            .filter(|&l| parent_joint[l].is_none())
            .collect();
        if roots.len() > 1 {
            let names = roots.iter().map(|&l| robot.links[l].name.clone()).collect();
            return Err(self.link_err(
                &robot.links[roots[1]].name,
                ModelErrorKind::SeveralRoots(names),
            ));
        }
        let Some(&root) = roots.first() else {
            let names = robot.links.iter().map(|l| l.name.clone()).collect();
            return Err(self.link_err(&robot.links[0].name, ModelErrorKind::Cycle(names)));
        };

        let mut b = Builder {
            model: Model {
                name: robot.name.clone(),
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
            },
            visited: vec![false; robot.links.len()],
        };
        let mut root_parent = None;
        if self.opts.free_flyer {
            let root_link = &robot.links[root].name;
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
            let names = (0..robot.links.len())
                .filter(|&k| !b.visited[k])
                .map(|k| robot.links[k].name.clone())
                .collect();
            return Err(self.link_err(&robot.links[l].name, ModelErrorKind::Cycle(names)));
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
        let robot = &self.robot;
        let l = &robot.links[link];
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
            let j = &robot.joints[ji];
            let origin = self.pose(&j.origin, || format!("joint '{}' <origin>", j.name))?;
            let to_joint = placement * origin;
            if b.visited[child] {
                return Err(self.link_err(
                    &j.child.link,
                    ModelErrorKind::Cycle(vec![l.name.clone(), j.child.link.clone()]),
                ));
            }
            if j.joint_type == urdf_rs::JointType::Fixed {
                b.model.frames.push(Frame {
                    name: j.name.clone(),
                    kind: FrameKind::FixedJoint,
                    parent_joint: parent,
                    placement: to_joint,
                });
                self.visit(b, child, parent, to_joint, children)?;
                continue;
            }
            let axis = Axis::from_xyz(j.axis.xyz.0).ok_or_else(|| {
                self.joint_err(
                    &j.name,
                    ModelErrorKind::ZeroAxis {
                        joint: j.name.clone(),
                    },
                )
            })?;
            let kind = match j.joint_type {
                urdf_rs::JointType::Revolute => JointKind::Revolute(axis),
                urdf_rs::JointType::Continuous => JointKind::RevoluteUnbounded(axis),
                urdf_rs::JointType::Prismatic => JointKind::Prismatic(axis),
                ref other => {
                    return Err(self.joint_err(
                        &j.name,
                        ModelErrorKind::UnsupportedJoint {
                            joint: j.name.clone(),
                            joint_type: format!("{other:?}").to_lowercase(),
                        },
                    ))
                }
            };
            if let Some(m) = &j.mimic {
                b.model.warnings.push(format!(
                    "joint '{}' mimics '{}': treated as an independent joint",
                    j.name, m.joint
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
            let dynamics = j.dynamics.as_ref().map(|d| (d.damping, d.friction));
            let idx = b.add_joint(
                j.name.clone(),
                kind,
                parent,
                to_joint,
                limits,
                j.child.link.clone(),
                dynamics,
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

    fn pose(&self, p: &urdf_rs::Pose, place: impl Fn() -> String) -> Result<Se3<f64>, Error> {
        if p.xyz.0.iter().chain(p.rpy.0.iter()).any(|x| !x.is_finite()) {
            let place = place();
            let name = place.split('\'').nth(1).unwrap_or("").to_string();
            return Err(if place.starts_with("link") {
                self.link_err(&name, ModelErrorKind::NonFinite { place })
            } else {
                self.joint_err(&name, ModelErrorKind::NonFinite { place })
            });
        }
        Ok(Se3 {
            rot: Mat3(rpy_to_matrix(p.rpy.0)),
            trans: Vec3(p.xyz.0),
        })
    }

    /// The inertia of a link in its own frame, and a warning if it is not physical.
    fn link_inertia(&self, l: &urdf_rs::Link) -> Result<(Inertia, Option<String>), Error> {
        if !self.has_inertial.get(&l.name).copied().unwrap_or(false) {
            return Ok((Inertia::ZERO, None));
        }
        let i = &l.inertial;
        let origin = self.pose(&i.origin, || {
            format!("link '{}' <inertial><origin>", l.name)
        })?;
        let t = &i.inertia;
        let vals = [i.mass.value, t.ixx, t.ixy, t.ixz, t.iyy, t.iyz, t.izz];
        if vals.iter().any(|x| !x.is_finite()) {
            return Err(self.link_err(
                &l.name,
                ModelErrorKind::NonFinite {
                    place: format!("link '{}' <inertial>", l.name),
                },
            ));
        }
        if i.mass.value < 0.0 {
            return Err(self.link_err(
                &l.name,
                ModelErrorKind::NegativeMass {
                    link: l.name.clone(),
                    mass: i.mass.value,
                },
            ));
        }
        let local = Inertia {
            mass: i.mass.value,
            com: [0.0; 3],
            inertia_com: [
                [t.ixx, t.ixy, t.ixz],
                [t.ixy, t.iyy, t.iyz],
                [t.ixz, t.iyz, t.izz],
            ],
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
