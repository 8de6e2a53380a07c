//! The `<collision>` primitives of a URDF's links: the one reader of URDF collision
//! geometry (self-collision models, bounding ellipsoids of the bodies).
//!
//! The model's loader does not read `<collision>` at all (a mesh without a file name
//! does not stop a load); [`collision_geometry`] reads them apart, with the same
//! `<origin>` rules (`rpy`, or `quat_xyzw` from URDF 1.1).

use super::{child, line_of, numbers, read_origin, urdf_version, what, Node};
use crate::spatial::{Mat3, Se3, Vec3};
use crate::Error;

/// A collision primitive's shape, centred on its frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Shape {
    /// A box of full side lengths `size` along x, y, z.
    Box {
        /// Side lengths (m).
        size: [f64; 3],
    },
    /// A cylinder along z.
    Cylinder {
        /// Radius (m).
        radius: f64,
        /// Length (m).
        length: f64,
    },
    /// A ball.
    Sphere {
        /// Radius (m).
        radius: f64,
    },
    /// A capsule along z: the segment of `length` swept by a ball of `radius`.
    Capsule {
        /// Radius (m).
        radius: f64,
        /// Distance between the two end-sphere centres (m).
        length: f64,
    },
}

/// A collision primitive of a link.
#[derive(Clone, Debug, PartialEq)]
pub struct CollisionPrimitive {
    /// The link it belongs to.
    pub link: String,
    /// Its frame in the link's frame (the `<origin>` of the `<collision>`).
    pub origin: Se3<f64>,
    /// Its shape.
    pub shape: Shape,
    /// The line of its `<collision>` element.
    pub line: u32,
}

/// `text` parsed as XML whose root element is `<root>` (`file` names it in errors:
/// not XML, at the parser's line; another root, at its line, `what` after the
/// expected root, e.g. ` (an SRDF)`). The one parse of the files that go with a URDF.
pub fn xml_document<'i>(
    text: &'i str,
    file: &str,
    root: &str,
    what: &str,
) -> Result<roxmltree::Document<'i>, Error> {
    let doc = roxmltree::Document::parse(text).map_err(|e| {
        Error::new(crate::ErrorKind::Syntax(e.to_string()))
            .with_file(file)
            .with_line(e.pos().row)
    })?;
    let r = doc.root_element();
    if !r.has_tag_name(root) {
        return Err(Error::at_line(
            file,
            line_of(r),
            format!(
                "the root element is <{}>, expected <{root}>{what}",
                r.tag_name().name()
            ),
        ));
    }
    Ok(doc)
}

/// Everything the `<collision>` elements of a URDF give.
#[derive(Clone, Debug, Default)]
pub struct CollisionGeometry {
    /// The primitives, in the file's order.
    pub primitives: Vec<CollisionPrimitive>,
    /// Links with a `<collision>` that gives no primitive (a mesh, an unknown
    /// geometry), with its line.
    pub meshes: Vec<(String, u32)>,
    /// `<collision>` elements whose primitive is malformed: each error names the file,
    /// the line and the element.
    pub invalid: Vec<Error>,
}

/// What each geometry gives:
///
/// | geometry | treatment |
/// |---|---|
/// | `<box size>`, `<cylinder radius length>` (along z), `<sphere radius>` | a [`Shape`] |
/// | `<capsule radius length>` (not URDF, but some files carry it; `length` between the centres of the end spheres, along z) | [`Shape::Capsule`] |
/// | `<mesh>` | in [`CollisionGeometry::meshes`]: never read |
/// | another element, or a `<geometry>` without one | in [`CollisionGeometry::meshes`] too (nothing usable) |
/// | a size that does not parse, is missing, negative, NaN or infinite (a radius must be > 0) | an error in [`CollisionGeometry::invalid`], naming the file, line and element |
///
/// Reads the `<collision>` elements of the top-level `<link>`s of a URDF; `file` names
/// it in errors. Only a document that is not XML, or whose root is not `<robot>`, is an
/// error; a malformed primitive is recorded in [`CollisionGeometry::invalid`].
pub fn collision_geometry(text: &str, file: &str) -> Result<CollisionGeometry, Error> {
    let doc = xml_document(text, file, "robot", "")?;
    let root = doc.root_element();
    let version = urdf_version(root);
    let mut out = CollisionGeometry::default();
    for link in root.children().filter(|n| n.has_tag_name("link")) {
        let Some(name) = link.attribute("name") else {
            continue;
        };
        for col in link.children().filter(|n| n.has_tag_name("collision")) {
            let line = line_of(col);
            match read_primitive(col, version) {
                Ok(Some((origin, shape))) => out.primitives.push(CollisionPrimitive {
                    link: name.to_string(),
                    origin,
                    shape,
                    line,
                }),
                Ok(None) => out.meshes.push((name.to_string(), line)),
                Err((l, msg)) => out.invalid.push(Error::at_line(file, l, msg)),
            }
        }
    }
    Ok(out)
}

/// The primitive of one `<collision>`: `None` for a mesh or an unknown geometry.
fn read_primitive(
    col: Node<'_, '_>,
    version: super::Version,
) -> Result<Option<(Se3<f64>, Shape)>, super::XmlError> {
    let Some(g) = child(col, "geometry").and_then(|g| g.children().find(|n| n.is_element())) else {
        return Ok(None);
    };
    let size = |attr: &str, positive: bool| -> Result<f64, super::XmlError> {
        let [x] = numbers::<1>(g, attr)?.ok_or_else(|| {
            (
                line_of(g),
                format!("{} has no attribute {attr} (required)", what(g)),
            )
        })?;
        if !x.is_finite() || x < 0.0 || (positive && x <= 0.0) {
            let expected = if positive { "> 0" } else { ">= 0" };
            return Err((
                line_of(g),
                format!(
                    "{}: {attr}={x} (expected a finite number {expected})",
                    what(g)
                ),
            ));
        }
        Ok(x)
    };
    let shape = match g.tag_name().name() {
        "box" => {
            let s = numbers::<3>(g, "size")?.ok_or_else(|| {
                (
                    line_of(g),
                    format!("{} has no attribute size (required)", what(g)),
                )
            })?;
            if s.iter().any(|x| !x.is_finite() || *x < 0.0) {
                return Err((
                    line_of(g),
                    format!("{}: size={s:?} (expected 3 finite numbers >= 0)", what(g)),
                ));
            }
            Shape::Box { size: s }
        }
        "cylinder" => Shape::Cylinder {
            radius: size("radius", true)?,
            length: size("length", false)?,
        },
        "sphere" => Shape::Sphere {
            radius: size("radius", true)?,
        },
        "capsule" => Shape::Capsule {
            radius: size("radius", true)?,
            length: size("length", false)?,
        },
        _ => return Ok(None),
    };
    let pose = read_origin(col, version)?;
    if pose
        .xyz
        .iter()
        .chain(pose.rot.iter().flatten())
        .any(|x| !x.is_finite())
    {
        return Err((
            line_of(col),
            format!("{}: <origin> is not finite", what(col)),
        ));
    }
    Ok(Some((
        Se3 {
            rot: Mat3(pose.rot),
            trans: Vec3(pose.xyz),
        },
        shape,
    )))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn primitives_meshes_and_errors() {
        let urdf = r#"<robot name="r" version="1.1">
          <link name="a">
            <collision><origin xyz="0 0 0.5"/><geometry><box size="0.2 0.4 1.0"/></geometry></collision>
            <collision><geometry><mesh filename="x.stl"/></geometry></collision>
          </link>
          <link name="b"><collision><origin quat_xyzw="0 0 1 0"/><geometry><cylinder radius="0.1" length="0.3"/></geometry></collision></link>
          <link name="c"><collision><geometry><sphere radius="0.2"/></geometry></collision>
                         <collision><geometry><capsule radius="0.05" length="0.4"/></geometry></collision></link>
          <link name="d"><collision><geometry><sphere radius="-1"/></geometry></collision>
                         <collision><geometry><cylinder radius="0.1"/></geometry></collision>
                         <collision><geometry><box size="1 x 2"/></geometry></collision></link>
        </robot>"#;
        let g = collision_geometry(urdf, "r.urdf").unwrap();
        let shapes: Vec<(&str, Shape)> = g
            .primitives
            .iter()
            .map(|p| (p.link.as_str(), p.shape))
            .collect();
        assert_eq!(
            shapes,
            [
                (
                    "a",
                    Shape::Box {
                        size: [0.2, 0.4, 1.0]
                    }
                ),
                (
                    "b",
                    Shape::Cylinder {
                        radius: 0.1,
                        length: 0.3
                    }
                ),
                ("c", Shape::Sphere { radius: 0.2 }),
                (
                    "c",
                    Shape::Capsule {
                        radius: 0.05,
                        length: 0.4
                    }
                ),
            ]
        );
        assert_eq!(g.primitives[0].origin.trans.0, [0.0, 0.0, 0.5]);
        assert_eq!(g.primitives[0].line, 3);
        // Half a turn about z.
        assert!((g.primitives[1].origin.rot.0[0][0] + 1.0).abs() < 1e-15);
        assert_eq!(g.meshes, [("a".to_string(), 4)]);
        let msgs: Vec<String> = g.invalid.iter().map(|e| e.to_string()).collect();
        assert_eq!(msgs.len(), 3, "{msgs:?}");
        assert!(
            msgs[0].starts_with("r.urdf:9: <sphere> of 'd': radius=-1"),
            "{}",
            msgs[0]
        );
        assert!(
            msgs[1].starts_with("r.urdf:10: <cylinder> of 'd' has no attribute length"),
            "{}",
            msgs[1]
        );
        assert!(
            msgs[2].starts_with("r.urdf:11: <box> of 'd': size=\"1 x 2\""),
            "{}",
            msgs[2]
        );
        let e = collision_geometry("<robot><link", "bad.urdf").unwrap_err();
        assert_eq!(e.file(), Some("bad.urdf"));
        assert!(e.line().is_some());
        let e = collision_geometry("<sdf/>", "s.sdf").unwrap_err();
        assert!(e.to_string().contains("expected <robot>"), "{e}");
    }
}
