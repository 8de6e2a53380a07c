//! Self-collision of a robot: the smallest signed distance between its bodies at a
//! configuration, to filter candidate postures (experiment design) and, later,
//! trajectories.
//!
//! # Geometry
//!
//! Each link's URDF `<collision>` primitives (read by
//! `figaroh_codegen::model::collision_geometry`; meshes are never read), placed
//! in the frame of the model's body that carries the link (links merged into a body
//! by fixed joints keep their placement: the model's frames give it; links fixed to
//! the world form the world's body, at its origin), as [`Solid`]s:
//!
//! | URDF | solid |
//! |---|---|
//! | `<sphere>` | a ball (exact) |
//! | `<capsule>` (not URDF; some files carry it) | a capsule (exact) |
//! | `<cylinder>` | the capsule of its axis and radius: it contains the cylinder, reaching beyond each cap by up to the radius |
//! | `<box>` | a box (exact, but box-box distances are bounded, see `distance`) |
//! | a body none of whose links has a primitive (meshes only, or no `<collision>`) | the body's kinematic extent: capsules of radius [`CollisionOptions::default_radius`] (default 0.05 m) from its joint origin to its nominal centre of mass (when it has mass), and from there to each origin of its child joints and of its frames; a ball of that radius at the origin if all are there |
//!
//! A body with primitives on some of its links and only meshes on others is covered by
//! its primitives alone (the mesh links are not bounded).
//!
//! # Pairs
//!
//! Geometry is grouped by link (a kinematic capsule stands for all the links of its
//! body). Every pair of groups is tested but those of the same body, of adjacent
//! bodies (parent and child in the kinematic tree; the world is the parent of the root
//! joints' bodies), those an SRDF disables (`<disable_collisions link1 link2>`),
//! [`CollisionOptions::excluded_pairs`], and, if asked
//! ([`CollisionOptions::exclude_colliding_at_neutral`]), those already in collision at
//! the neutral configuration.
//!
//! # Distances, and why not parry3d
//!
//! The distances are hand-written (`distance`): exact for balls and capsules
//! (segment-segment distance), exact for capsule-box (to 1e-9 m), a lower bound for
//! box-box. Every value is a lower bound of the true distance between the solids, and
//! the solids contain the URDF's primitives, so [`CollisionModel::collides`] can only
//! over-report collisions (never miss one between the primitives), and the kinematic
//! capsules are a model of the mesh, not a bound of it.
//!
//! parry3d (dimforge), the well-kept alternative, is not used: its current release
//! (parry3d-f64 0.31.1) no longer uses nalgebra (so no second nalgebra, but a second
//! linear-algebra stack: glam, glamx, simba 0.10 and wide 1.8 beside nalgebra 0.34's
//! simba 0.9 and wide 0.7; 37 crates), and it costs about 50 s of CPU more in a cold
//! release build (parry3d-f64 alone 31 s, wide 1.8 7 s) for the four primitive pairs
//! needed here, with meshes never read.
//!
//! # Cost
//!
//! One forward kinematics, one placement per solid, then per tested pair of groups
//! (skipped when the balls enclosing the two groups are farther apart than the bound
//! below) every pair of their solids, skipped when their bounding balls are farther
//! apart than the best distance so far ([`CollisionModel::min_distance`]) or than the margin
//! ([`CollisionModel::collides`], which stops at the first colliding pair), and
//! capsule-box pairs first by the box's bounding ball. The `_in` methods work in a
//! caller's [`CollisionWorkspace`] and allocate nothing. Measured (release, one core of
//! the development machine, the 500 candidate postures of TIAGo with the Hey5 hand:
//! 65 link groups, 1674 tested pairs): `collides_in` about 20 us, `min_distance_in`
//! about 25 us per posture, of which the forward kinematics of its 58 moving joints
//! and the placement of the solids take about a quarter.

pub(crate) mod distance;
pub(crate) mod srdf;

// `segment_segment` is the exact primitive under every capsule distance: public for the
// property test of the tests package (tests/it/collision.rs, where proptest is).
pub use distance::{segment_segment, Solid};

use crate::Error;
use distance::{bounding_ball, P3};
use figaroh_codegen::algo::{forward_kinematics, Workspace};
use figaroh_codegen::model::{collision_geometry, Shape};
use figaroh_codegen::model::{FrameKind, Model};
use figaroh_codegen::spatial::{Se3, Vec3};
use std::collections::HashSet;
use std::path::PathBuf;

/// Where an SRDF comes from.
#[derive(Clone, Debug, PartialEq)]
pub enum SrdfSource {
    /// A file, read by [`CollisionModel::from_urdf`].
    File(PathBuf),
    /// The text of one; `name` names it in errors.
    Text {
        /// The name in errors.
        name: String,
        /// The SRDF.
        text: String,
    },
}

/// How to build a [`CollisionModel`].
#[derive(Clone, Debug, PartialEq)]
pub struct CollisionOptions {
    /// Radius of the capsules along the kinematic extent of the bodies without
    /// collision primitives (m, finite, > 0). Default 0.05.
    pub default_radius: f64,
    /// A configuration collides when the smallest distance is below this (m, finite;
    /// negative tolerates overlap). Default 0.
    pub margin: f64,
    /// An SRDF whose `<disable_collisions>` pairs are not tested.
    pub srdf: Option<SrdfSource>,
    /// Further pairs of link names not tested.
    pub excluded_pairs: Vec<(String, String)>,
    /// Do not test the pairs closer than the margin at the model's neutral
    /// configuration (as MoveIt's setup assistant disables the pairs "in collision by
    /// default"): the kinematic capsules of bodies whose joints share an origin (a hip,
    /// a wrist, fingers, a suspension) overlap whatever the posture. Default false.
    pub exclude_colliding_at_neutral: bool,
    /// Test only these pairs of link names (a kinematic capsule stands for every link
    /// of its body); empty: every pair not excluded. Default empty.
    pub only_pairs: Vec<(String, String)>,
}

impl Default for CollisionOptions {
    fn default() -> Self {
        CollisionOptions {
            default_radius: 0.05,
            margin: 0.0,
            srdf: None,
            excluded_pairs: Vec::new(),
            exclude_colliding_at_neutral: false,
            only_pairs: Vec::new(),
        }
    }
}

/// A solid in the frame of its body.
#[derive(Clone, Copy, Debug)]
enum Local {
    Capsule { a: P3, b: P3, radius: f64 },
    Box { place: Se3<f64>, half: P3 },
}

/// The geometry of one link (or, for a kinematic capsule, of a whole body).
#[derive(Clone, Debug)]
struct Group {
    /// The name in pairs: the link, or the body's link.
    name: String,
    /// The body (`None`: the world).
    body: Option<usize>,
    /// The links it stands for (in exclusions).
    links: Vec<String>,
    /// Its solids: a range of `CollisionModel::solids`.
    solids: std::ops::Range<usize>,
}

/// Where a group's geometry comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum GeometrySource {
    /// The link's collision primitives.
    Primitives,
    /// Capsules along its body's kinematic extent (the body has no primitive).
    Kinematic,
}

/// The self-collision model of a robot (see the module docs).
#[derive(Clone, Debug)]
pub struct CollisionModel {
    model: Model,
    solids: Vec<(Option<usize>, Local)>,
    groups: Vec<Group>,
    sources: Vec<GeometrySource>,
    /// Tested pairs, as group indices.
    tested: Vec<(usize, usize)>,
    names: Vec<(String, String)>,
    excluded_at_neutral: Vec<(String, String)>,
    margin: f64,
}

/// The buffers of one evaluation: create with [`CollisionModel::workspace`].
#[derive(Clone, Debug)]
pub struct CollisionWorkspace {
    fk: Workspace<f64>,
    solids: Vec<Solid>,
    balls: Vec<(P3, f64)>,
    /// A ball enclosing each group's solids.
    group_balls: Vec<(P3, f64)>,
}

fn dist(a: &P3, b: &P3) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

/// Whether two balls are at least `bound` apart (then so is what they enclose).
fn apart((ca, ra): (P3, f64), (cb, rb): (P3, f64), bound: f64) -> bool {
    let reach = bound + ra + rb;
    let d2 = (ca[0] - cb[0]).powi(2) + (ca[1] - cb[1]).powi(2) + (ca[2] - cb[2]).powi(2);
    reach < 0.0 || d2 >= reach * reach
}

fn point(m: &Se3<f64>, p: P3) -> P3 {
    m.act_point(&Vec3(p)).0
}

impl CollisionModel {
    /// The collision model of `model` from the text of its URDF (`urdf_text`, named
    /// `<urdf>` in errors; [`CollisionModel::from_urdf_file`] names the file).
    ///
    /// # Errors
    /// Options out of range; a URDF that is not XML or whose collision primitives are
    /// malformed (file, line, element); a primitive on a link the model does not have
    /// (a URDF other than the model's); an SRDF that cannot be read or is malformed
    /// (file, line); an SRDF or excluded pair naming a link the model does not have.
    pub fn from_urdf(
        model: &Model,
        urdf_text: &str,
        options: &CollisionOptions,
    ) -> Result<Self, Error> {
        Self::build(model, urdf_text, "<urdf>", options)
    }

    /// [`CollisionModel::from_urdf`] from a file.
    pub fn from_urdf_file(
        model: &Model,
        path: impl AsRef<std::path::Path>,
        options: &CollisionOptions,
    ) -> Result<Self, Error> {
        let path = path.as_ref();
        let text =
            std::fs::read_to_string(path).map_err(|e| Error::io(path, "reading the URDF", &e))?;
        Self::build(model, &text, &path.display().to_string(), options)
    }

    /// The steps of [`CollisionModel::from_urdf`].
    fn build(
        model: &Model,
        text: &str,
        file: &str,
        options: &CollisionOptions,
    ) -> Result<Self, Error> {
        check_options(options)?;
        let mut geometry = Geometry::default();
        geometry.add_primitives(model, text, file)?;
        geometry.add_kinematic(model, options.default_radius);
        let excluded = excluded_pairs(model, options)?;
        let mut tested = tested_pairs(model, &geometry.groups, &excluded);
        if !options.only_pairs.is_empty() {
            let only = named_pairs(model, &options.only_pairs, "only_pairs")?;
            let groups = &geometry.groups;
            tested.retain(|&(i, k)| {
                groups[i].links.iter().any(|a| {
                    groups[k]
                        .links
                        .iter()
                        .any(|b| only.contains(&(a.clone(), b.clone())))
                })
            });
        }
        let names = tested
            .iter()
            .map(|&(i, k)| {
                (
                    geometry.groups[i].name.clone(),
                    geometry.groups[k].name.clone(),
                )
            })
            .collect();
        let mut c = CollisionModel {
            model: model.clone(),
            solids: geometry.solids,
            groups: geometry.groups,
            sources: geometry.sources,
            tested,
            names,
            excluded_at_neutral: Vec::new(),
            margin: options.margin,
        };
        if options.exclude_colliding_at_neutral {
            c.exclude_colliding_at_neutral();
        }
        Ok(c)
    }

    /// Moves the pairs closer than the margin at the neutral configuration from the
    /// tested ones to `excluded_at_neutral`.
    fn exclude_colliding_at_neutral(&mut self) {
        let mut d = vec![0.0; self.tested.len()];
        self.pair_distances_in(&mut self.workspace(), &self.model.neutral(), &mut d);
        let keep: Vec<bool> = d.iter().map(|&x| x >= self.margin).collect();
        let mut k = keep.iter();
        self.tested.retain(|_| *k.next().unwrap_or(&true));
        let names = std::mem::take(&mut self.names);
        for (n, keep) in names.into_iter().zip(keep) {
            if keep {
                self.names.push(n);
            } else {
                self.excluded_at_neutral.push(n);
            }
        }
    }

    /// The tested pairs, by link name (a kinematic capsule is named by its body's link),
    /// in the order [`CollisionModel::min_distance_in`] indexes them.
    pub fn pairs(&self) -> &[(String, String)] {
        &self.names
    }

    /// The pairs left out because they are closer than the margin at the neutral
    /// configuration ([`CollisionOptions::exclude_colliding_at_neutral`]).
    pub fn excluded_at_neutral(&self) -> &[(String, String)] {
        &self.excluded_at_neutral
    }

    /// The links (or bodies' links) that carry geometry, and where it comes from.
    pub fn geometry_sources(&self) -> impl Iterator<Item = (&str, GeometrySource)> {
        self.groups
            .iter()
            .zip(&self.sources)
            .map(|(g, s)| (g.name.as_str(), *s))
    }

    /// The margin of [`CollisionModel::collides`] (m).
    pub fn margin(&self) -> f64 {
        self.margin
    }

    /// Buffers for the `_in` methods.
    pub fn workspace(&self) -> CollisionWorkspace {
        let dummy = Solid::Capsule {
            a: [0.0; 3],
            b: [0.0; 3],
            radius: 0.0,
        };
        CollisionWorkspace {
            fk: Workspace::new(&self.model),
            solids: vec![dummy; self.solids.len()],
            balls: vec![([0.0; 3], 0.0); self.solids.len()],
            group_balls: vec![([0.0; 3], 0.0); self.groups.len()],
        }
    }

    /// Places every solid at `q`.
    fn place(&self, ws: &mut CollisionWorkspace, q: &[f64], func: &str) {
        assert_eq!(
            q.len(),
            self.model.nq,
            "CollisionModel::{func}: q has {} values, expected model.nq = {}",
            q.len(),
            self.model.nq
        );
        assert_eq!(
            ws.solids.len(),
            self.solids.len(),
            "CollisionModel::{func}: a CollisionWorkspace of another model"
        );
        forward_kinematics(&self.model, &mut ws.fk, q);
        for (k, (body, local)) in self.solids.iter().enumerate() {
            let identity = Se3::identity();
            let o_m_b = match body {
                Some(j) => &ws.fk.o_m_i[*j],
                None => &identity,
            };
            let s = match local {
                Local::Capsule { a, b, radius } => Solid::Capsule {
                    a: point(o_m_b, *a),
                    b: point(o_m_b, *b),
                    radius: *radius,
                },
                Local::Box { place, half } => {
                    let m = o_m_b * place;
                    Solid::Box {
                        center: m.trans.0,
                        rot: m.rot.0,
                        half: *half,
                    }
                }
            };
            ws.balls[k] = bounding_ball(&s);
            ws.solids[k] = s;
        }
        for (g, out) in self.groups.iter().zip(ws.group_balls.iter_mut()) {
            let balls = &ws.balls[g.solids.clone()];
            let n = balls.len() as f64;
            let c: P3 = std::array::from_fn(|i| balls.iter().map(|b| b.0[i]).sum::<f64>() / n);
            let r = balls
                .iter()
                .map(|(x, rx)| dist(&c, x) + rx)
                .fold(0.0, f64::max);
            *out = (c, r);
        }
    }

    /// The smallest distance over the solids of tested pair `p`, or `None` if every
    /// pair of their solids is at least `above` apart by their bounding balls.
    fn pair_distance(&self, ws: &CollisionWorkspace, p: usize, above: f64) -> Option<f64> {
        let (i, k) = self.tested[p];
        if apart(ws.group_balls[i], ws.group_balls[k], above) {
            return None;
        }
        let mut best: Option<f64> = None;
        for a in self.groups[i].solids.clone() {
            for b in self.groups[k].solids.clone() {
                let bound = above.min(best.unwrap_or(f64::INFINITY));
                if apart(ws.balls[a], ws.balls[b], bound)
                    || distance::surely_apart(&ws.solids[a], &ws.solids[b], bound)
                {
                    continue;
                }
                let d = distance::distance(&ws.solids[a], &ws.solids[b]);
                if d < bound {
                    best = Some(d);
                }
            }
        }
        best
    }

    /// The smallest signed distance over the tested pairs at `q` (m; negative: an
    /// overlap) and which pair (an index into [`CollisionModel::pairs`]);
    /// `(f64::INFINITY, None)` when no pair is tested. Allocates nothing.
    ///
    /// # Panics
    /// If `q.len() != model.nq`, or `ws` is a workspace of another model.
    pub fn min_distance_in(&self, ws: &mut CollisionWorkspace, q: &[f64]) -> (f64, Option<usize>) {
        self.place(ws, q, "min_distance_in");
        let mut best = (f64::INFINITY, None);
        for p in 0..self.tested.len() {
            if let Some(d) = self.pair_distance(ws, p, best.0) {
                best = (d, Some(p));
            }
        }
        best
    }

    /// [`CollisionModel::min_distance_in`] with a fresh workspace, the pair by name.
    ///
    /// # Panics
    /// If `q.len() != model.nq`.
    pub fn min_distance(&self, q: &[f64]) -> (f64, Option<(String, String)>) {
        let (d, p) = self.min_distance_in(&mut self.workspace(), q);
        (d, p.map(|p| self.names[p].clone()))
    }

    /// Whether some tested pair is closer than the margin at `q`; stops at the first.
    /// Allocates nothing.
    ///
    /// # Panics
    /// If `q.len() != model.nq`, or `ws` is a workspace of another model.
    pub fn collides_in(&self, ws: &mut CollisionWorkspace, q: &[f64]) -> bool {
        self.place(ws, q, "collides_in");
        (0..self.tested.len()).any(|p| self.pair_distance(ws, p, self.margin).is_some())
    }

    /// The distance of every tested pair at `q` (m; index as [`CollisionModel::pairs`])
    /// into `out`. Allocates nothing.
    ///
    /// # Panics
    /// If `q.len() != model.nq`, `out.len() != pairs().len()`, or `ws` is a workspace
    /// of another model.
    pub fn pair_distances_in(&self, ws: &mut CollisionWorkspace, q: &[f64], out: &mut [f64]) {
        assert_eq!(
            out.len(),
            self.tested.len(),
            "CollisionModel::pair_distances_in: out has {} values, expected pairs().len() = {}",
            out.len(),
            self.tested.len()
        );
        self.place(ws, q, "pair_distances_in");
        for (p, o) in out.iter_mut().enumerate() {
            *o = self
                .pair_distance(ws, p, f64::INFINITY)
                .unwrap_or(f64::INFINITY);
        }
    }

    /// [`CollisionModel::collides_in`] with a fresh workspace.
    ///
    /// # Panics
    /// If `q.len() != model.nq`.
    pub fn collides(&self, q: &[f64]) -> bool {
        self.collides_in(&mut self.workspace(), q)
    }
}

fn check_options(options: &CollisionOptions) -> Result<(), Error> {
    let r = options.default_radius;
    if !(r.is_finite() && r > 0.0) {
        return Err(Error::msg(format!(
            "CollisionOptions::default_radius = {r} (expected a finite number > 0, in m)"
        )));
    }
    if !options.margin.is_finite() {
        return Err(Error::msg(format!(
            "CollisionOptions::margin = {} (expected a finite number, in m)",
            options.margin
        )));
    }
    Ok(())
}

/// The frame of link `name` in `model`.
fn link_frame<'m>(model: &'m Model, name: &str) -> Option<&'m figaroh_codegen::model::Frame> {
    model
        .frames
        .iter()
        .find(|f| f.kind == FrameKind::Body && f.name == name)
}

/// Solids in their bodies' frames, grouped by link.
#[derive(Default)]
struct Geometry {
    solids: Vec<(Option<usize>, Local)>,
    groups: Vec<Group>,
    sources: Vec<GeometrySource>,
}

impl Geometry {
    /// The URDF's collision primitives, one group per link (a link's primitives are
    /// contiguous: the reader lists them link by link).
    fn add_primitives(&mut self, model: &Model, text: &str, file: &str) -> Result<(), Error> {
        let geometry = collision_geometry(text, file)?;
        if let Some(e) = geometry.invalid.into_iter().next() {
            return Err(e);
        }
        for p in &geometry.primitives {
            let Some(frame) = link_frame(model, &p.link) else {
                return Err(Error::at_line(
                    file,
                    p.line,
                    format!(
                        "<collision> of '{}': the model '{}' has no link '{}' (a URDF other than the model's?)",
                        p.link, model.name, p.link
                    ),
                ));
            };
            // The link's placement in its body's frame (through fixed joints).
            let place = frame.placement * p.origin;
            let local = match p.shape {
                Shape::Box { size } => Local::Box {
                    place,
                    half: size.map(|s| 0.5 * s),
                },
                Shape::Sphere { radius } => Local::Capsule {
                    a: place.trans.0,
                    b: place.trans.0,
                    radius,
                },
                Shape::Cylinder { radius, length } | Shape::Capsule { radius, length } => {
                    Local::Capsule {
                        a: point(&place, [0.0, 0.0, -0.5 * length]),
                        b: point(&place, [0.0, 0.0, 0.5 * length]),
                        radius,
                    }
                }
            };
            let n = self.solids.len();
            self.solids.push((frame.parent_joint, local));
            match self.groups.iter_mut().find(|g| g.name == p.link) {
                Some(g) => g.solids.end = n + 1,
                None => {
                    self.groups.push(Group {
                        name: p.link.clone(),
                        body: frame.parent_joint,
                        links: vec![p.link.clone()],
                        solids: n..n + 1,
                    });
                    self.sources.push(GeometrySource::Primitives);
                }
            }
        }
        Ok(())
    }

    /// Capsules of `radius` along the kinematic extent of the bodies (the world
    /// included, if it has links) none of whose links has a primitive.
    fn add_kinematic(&mut self, model: &Model, radius: f64) {
        let bodies = std::iter::once(None).chain((0..model.n_bodies()).map(Some));
        for body in bodies {
            if self.groups.iter().any(|g| g.body == body) {
                continue;
            }
            let links: Vec<String> = model
                .frames
                .iter()
                .filter(|f| f.kind == FrameKind::Body && f.parent_joint == body)
                .map(|f| f.name.clone())
                .collect();
            let name = match body {
                Some(j) => model.joints[j].link.clone(),
                // A world without links (a free-flying base): nothing to bound.
                None => match links.first() {
                    Some(l) => l.clone(),
                    None => continue,
                },
            };
            let n = self.solids.len();
            self.solids.extend(
                kinematic_segments(model, body)
                    .into_iter()
                    .map(|(a, b)| (body, Local::Capsule { a, b, radius })),
            );
            self.groups.push(Group {
                name,
                body,
                links,
                solids: n..self.solids.len(),
            });
            self.sources.push(GeometrySource::Kinematic);
        }
    }
}

/// The skeleton of `body` in its frame: from its origin to its nominal centre of mass
/// (where its material is: the links of a UR arm run beside the line of their joints)
/// and from there to each distinct origin of its child joints and frames; a point at
/// the origin if all are there.
fn kinematic_segments(model: &Model, body: Option<usize>) -> Vec<(P3, P3)> {
    let hub = match body {
        Some(j) if model.joints[j].body.mass > 0.0 => model.joints[j].body.com,
        _ => [0.0; 3],
    };
    let tips = model
        .joints
        .iter()
        .filter(|j| j.parent == body)
        .map(|j| j.placement.trans.0)
        .chain(
            model
                .frames
                .iter()
                .filter(|f| f.parent_joint == body)
                .map(|f| f.placement.trans.0),
        );
    let mut segments: Vec<(P3, P3)> = Vec::new();
    if hub != [0.0; 3] {
        segments.push(([0.0; 3], hub));
    }
    for t in tips {
        // The origin is the start of the first segment already.
        let far = dist(&t, &hub) > 1e-6 && dist(&t, &[0.0; 3]) > 1e-6;
        let new = segments.iter().all(|(_, e)| dist(e, &t) > 1e-6);
        if far && new {
            segments.push((hub, t));
        }
    }
    if segments.is_empty() {
        segments.push(([0.0; 3], [0.0; 3]));
    }
    segments
}

/// The pairs of link names not tested (both orders): [`CollisionOptions::excluded_pairs`]
/// and the SRDF's, each link checked against the model.
/// `pairs` in both orders; errors name `what` (the option) and a link the model does
/// not have.
fn named_pairs(
    model: &Model,
    pairs: &[(String, String)],
    what: &str,
) -> Result<HashSet<(String, String)>, Error> {
    let mut set = HashSet::new();
    for (a, b) in pairs {
        if let Some(l) = [a, b].into_iter().find(|l| link_frame(model, l).is_none()) {
            return Err(Error::msg(format!(
                "CollisionOptions::{what}: ('{a}', '{b}'): the model '{}' has no link '{l}'",
                model.name
            )));
        }
        set.insert((a.clone(), b.clone()));
        set.insert((b.clone(), a.clone()));
    }
    Ok(set)
}

fn excluded_pairs(
    model: &Model,
    options: &CollisionOptions,
) -> Result<HashSet<(String, String)>, Error> {
    let mut excluded = named_pairs(model, &options.excluded_pairs, "excluded_pairs")?;
    let mut exclude = |a: &str, b: &str| {
        excluded.insert((a.to_string(), b.to_string()));
        excluded.insert((b.to_string(), a.to_string()));
    };
    if let Some(src) = &options.srdf {
        let (name, text) = match src {
            SrdfSource::File(p) => (
                p.display().to_string(),
                std::fs::read_to_string(p).map_err(|e| Error::io(p, "reading the SRDF", &e))?,
            ),
            SrdfSource::Text { name, text } => (name.clone(), text.clone()),
        };
        for p in srdf::disabled_pairs(&text, &name)? {
            let missing = [&p.link1, &p.link2]
                .into_iter()
                .find(|l| link_frame(model, l).is_none());
            if let Some(l) = missing {
                return Err(Error::at_line(
                    &name,
                    p.line,
                    format!(
                        "<disable_collisions link1=\"{}\" link2=\"{}\">: the model '{}' has no link '{l}'",
                        p.link1, p.link2, model.name
                    ),
                ));
            }
            exclude(&p.link1, &p.link2);
        }
    }
    Ok(excluded)
}

/// The pairs of groups to test: not of one body, not of adjacent bodies (the world is
/// the parent of the root joints' bodies), no pair of their links excluded.
fn tested_pairs(
    model: &Model,
    groups: &[Group],
    excluded: &HashSet<(String, String)>,
) -> Vec<(usize, usize)> {
    let parent = |b: Option<usize>| b.map(|j| model.joints[j].parent);
    let mut tested = Vec::new();
    for (i, g) in groups.iter().enumerate() {
        for (k, h) in groups.iter().enumerate().skip(i + 1) {
            let adjacent = g.body == h.body
                || parent(g.body) == Some(h.body)
                || parent(h.body) == Some(g.body);
            let disabled = g.links.iter().any(|a| {
                h.links
                    .iter()
                    .any(|b| excluded.contains(&(a.clone(), b.clone())))
            });
            if !adjacent && !disabled {
                tested.push((i, k));
            }
        }
    }
    tested
}

#[cfg(test)]
mod tests {
    use super::*;
    use figaroh_codegen::LoadOptions;

    /// A ground box (world), two revolute joints, and a ball on a link fixed 2 m
    /// out along x of the second: its placement goes through the fixed joint.
    const URDF: &str = r#"<robot name="r">
  <link name="ground"><collision><origin xyz="0 0 -1"/><geometry><box size="10 10 2"/></geometry></collision></link>
  <link name="l1"><inertial><origin xyz="0 0 0.25"/><mass value="1"/><inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="l2"/>
  <link name="l3"><collision><origin xyz="0 0 0"/><geometry><sphere radius="0.1"/></geometry></collision></link>
  <joint name="j1" type="revolute"><parent link="ground"/><child link="l1"/><origin xyz="0 0 1"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/><origin xyz="0 0 0.5"/><axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="f" type="fixed"><parent link="l2"/><child link="l3"/><origin xyz="2 0 0"/></joint>
</robot>"#;

    #[test]
    fn placement_through_fixed_joints_and_pairs() {
        let model = Model::from_urdf_str(URDF, "r.urdf", &LoadOptions::default()).unwrap();
        let c = CollisionModel::from_urdf(&model, URDF, &CollisionOptions::default()).unwrap();
        // l1 is kinematic (no collision), adjacent to both: one pair.
        let sources: Vec<_> = c.geometry_sources().collect();
        assert_eq!(
            sources,
            [
                ("ground", GeometrySource::Primitives),
                ("l3", GeometrySource::Primitives),
                ("l1", GeometrySource::Kinematic)
            ]
        );
        assert_eq!(c.pairs(), [("ground".to_string(), "l3".to_string())]);
        // The ball at (2, 0, 1.5), 1.4 above the ground's top (z = 0), radius 0.1.
        let (d, p) = c.min_distance(&[0.0, 0.0]);
        assert!((d - 1.4).abs() < 1e-9, "{d}");
        assert_eq!(p, Some(("ground".into(), "l3".into())));
        // j2 about y lowers it by 2 sin(j2); j1 about z changes nothing.
        let want = 1.5 - 2.0 * 0.5f64.sin() - 0.1;
        for j1 in [0.0, 1.0] {
            let (d, _) = c.min_distance(&[j1, 0.5]);
            assert!((d - want).abs() < 1e-9, "{d} vs {want}");
        }
        // A quarter turn takes it 0.5 m into the ground; a margin of 0.5 m catches 0.5.
        let quarter = std::f64::consts::FRAC_PI_2;
        assert!(c.collides(&[0.0, quarter]) && !c.collides(&[0.0, 0.5]));
        let (d, _) = c.min_distance(&[0.0, quarter]);
        assert!((d + 0.6).abs() < 1e-9, "{d}");
        let opts = CollisionOptions {
            margin: 0.5,
            ..CollisionOptions::default()
        };
        let wide = CollisionModel::from_urdf(&model, URDF, &opts).unwrap();
        assert!(wide.collides(&[0.0, 0.5]));
        // Excluding the pair leaves nothing to test.
        let opts = CollisionOptions {
            excluded_pairs: vec![("l3".into(), "ground".into())],
            ..CollisionOptions::default()
        };
        let none = CollisionModel::from_urdf(&model, URDF, &opts).unwrap();
        assert!(none.pairs().is_empty());
        assert_eq!(none.min_distance(&[0.0, 2.0]), (f64::INFINITY, None));
        let mut out = vec![0.0; 1];
        c.pair_distances_in(&mut c.workspace(), &[0.0, 0.0], &mut out);
        assert!((out[0] - 1.4).abs() < 1e-9);
    }
}
