//! Writing identified bodies back into a URDF.
//!
//! A body of the model is the link of its joint plus every link fixed to it, merged
//! and expressed in the joint frame (which is that link's frame). The identified body
//! replaces the `<inertial>` of the joint's link (centre of mass as `<origin xyz>`,
//! `rpy` zero, the inertia about the centre of mass in the link axes), and the links
//! fixed to it lose theirs (their mass is in the identified body). Viscous and Coulomb
//! friction, when given, become the joint's `<dynamics damping friction>`. Everything
//! else of the text is kept byte for byte.

use crate::Error;
use figaroh_codegen::model::StdParams as Params;
use figaroh_codegen::model::{FrameKind, Inertia};
use figaroh_codegen::Model;
use std::collections::HashMap;

/// One joint's identified values for the URDF.
#[derive(Debug, Clone, PartialEq)]
pub struct UrdfBody {
    /// The joint (index in the model).
    pub joint: usize,
    /// Its body's 10 standard parameters (Pinocchio order, about the joint origin).
    pub params: Params,
    /// `(fv, fs)` for `<dynamics damping friction>`, if identified.
    pub friction: Option<(f64, f64)>,
}

fn inertial_xml(p: &Params, indent: &str) -> String {
    let b = Inertia::from_params(p);
    let i = &b.inertia_com;
    let c = b.com;
    format!(
        "<inertial>\n{indent}  <origin xyz=\"{} {} {}\" rpy=\"0 0 0\"/>\n{indent}  <mass value=\"{}\"/>\n{indent}  <inertia ixx=\"{}\" ixy=\"{}\" ixz=\"{}\" iyy=\"{}\" iyz=\"{}\" izz=\"{}\"/>\n{indent}</inertial>",
        c[0], c[1], c[2], b.mass, i[0][0], i[0][1], i[0][2], i[1][1], i[1][2], i[2][2]
    )
}

/// The URDF text `text` (of `file`, for messages; the URDF `model` was loaded from)
/// with the inertials of `bodies` (and their friction) replaced, as the module says,
/// and warnings naming the links left untouched (not part of any identified body, e.g.
/// fixed to the world) whose `<inertial>` is not physical.
///
/// Errors: text that is not XML, a joint or link of the model absent from the text.
pub fn urdf_with_bodies(
    text: &str,
    file: &str,
    model: &Model,
    bodies: &[UrdfBody],
) -> Result<(String, Vec<String>), Error> {
    let doc = roxmltree::Document::parse(text)
        .map_err(|e| Error::in_file(file, format!("not XML: {e}")))?;
    let robot = doc.root_element();
    let links: HashMap<&str, roxmltree::Node> = robot
        .children()
        .filter(|n| n.has_tag_name("link"))
        .filter_map(|n| n.attribute("name").map(|a| (a, n)))
        .collect();
    let joints: HashMap<&str, roxmltree::Node> = robot
        .children()
        .filter(|n| n.has_tag_name("joint"))
        .filter_map(|n| n.attribute("name").map(|a| (a, n)))
        .collect();
    let mut edits: Vec<(std::ops::Range<usize>, String)> = Vec::new();
    let mut touched: Vec<&str> = Vec::new();
    let line_indent = |pos: usize| -> String {
        let start = text[..pos].rfind('\n').map_or(0, |i| i + 1);
        text[start..pos]
            .chars()
            .take_while(|c| c.is_whitespace())
            .collect()
    };
    for ub in bodies {
        let joint = model.joints.get(ub.joint).ok_or_else(|| {
            Error::in_file(
                file,
                format!("joint index {} is not in the model", ub.joint),
            )
        })?;
        let link = links.get(joint.link.as_str()).ok_or_else(|| {
            Error::in_file(
                file,
                format!(
                    "link `{}` (of joint `{}`) not found",
                    joint.link, joint.name
                ),
            )
        })?;
        touched.push(joint.link.as_str());
        // The joint's own link: replace (or add) its inertial.
        match link.children().find(|n| n.has_tag_name("inertial")) {
            Some(inl) => {
                let ind = line_indent(inl.range().start);
                edits.push((inl.range(), inertial_xml(&ub.params, &ind)));
            }
            None => {
                let r = link.range();
                let ind = line_indent(r.start);
                let body = format!("{ind}  {}", inertial_xml(&ub.params, &format!("{ind}  ")));
                if text[..r.end].ends_with("/>") {
                    // <link name="x"/> -> <link name="x"> ... </link>
                    let open = &text[r.start..r.end - 2];
                    edits.push((r, format!("{open}>\n{body}\n{ind}</link>")));
                } else {
                    let close = text[..r.end].rfind("</").unwrap_or(r.end);
                    edits.push((close..close, format!("  {}\n{ind}", body.trim_start())));
                }
            }
        }
        // Links fixed below it (the model's other link frames of this body): their mass
        // is in the identified body.
        let fixed_below = model.frames.iter().filter(|f| {
            f.kind == FrameKind::Body && f.parent_joint == Some(ub.joint) && f.name != joint.link
        });
        for f in fixed_below {
            let l = f.name.as_str();
            touched.push(l);
            if let Some(n) = links.get(l) {
                if let Some(inl) = n.children().find(|c| c.has_tag_name("inertial")) {
                    edits.push((
                        inl.range(),
                        format!("<!-- inertial merged into `{}` by figaroh -->", joint.link),
                    ));
                }
            }
        }
        if let Some((fv, fs)) = ub.friction {
            let jn = joints
                .get(joint.name.as_str())
                .ok_or_else(|| Error::in_file(file, format!("joint `{}` not found", joint.name)))?;
            let tag = format!("<dynamics damping=\"{fv}\" friction=\"{fs}\"/>");
            match jn.children().find(|n| n.has_tag_name("dynamics")) {
                Some(d) => edits.push((d.range(), tag)),
                None => {
                    let r = jn.range();
                    let ind = line_indent(r.start);
                    let close = text[..r.end].rfind("</").unwrap_or(r.end);
                    edits.push((close..close, format!("  {tag}\n{ind}")));
                }
            }
        }
    }
    let mut warnings = Vec::new();
    let mut names: Vec<&&str> = links.keys().collect();
    names.sort();
    for name in names {
        if touched.contains(name) {
            continue;
        }
        let Some(inl) = links[*name].children().find(|n| n.has_tag_name("inertial")) else {
            continue;
        };
        let Some(b) = inertial_of(&inl) else {
            continue;
        };
        let Some(reason) = b.physical_defect() else {
            continue;
        };
        // A link no identified body holds (fixed to the world, or outside the record's
        // joints): the data say nothing of it, and a simulator refuses the file for it.
        // Its inertia (not its mass or origin) is written made physical, the source's
        // values in a comment beside it.
        match (inl.children().find(|n| n.has_tag_name("inertia")), repaired(&b)) {
            (Some(el), Some(i)) => {
                let src = &text[el.range()];
                edits.push((
                    el.range(),
                    format!(
                        "<!-- figaroh: the source's inertia was not physical ({reason}); \
                         made physical for this file: {} -->\n{}<inertia ixx=\"{}\" ixy=\"{}\" \
                         ixz=\"{}\" iyy=\"{}\" iyz=\"{}\" izz=\"{}\"/>",
                        src.replace("--", "- -"),
                        line_indent(el.range().start),
                        i[0][0],
                        i[0][1],
                        i[0][2],
                        i[1][1],
                        i[1][2],
                        i[2][2]
                    ),
                ));
                warnings.push(format!(
                    "link `{name}` is not part of an identified body and its inertia is not \
                     physical ({reason}): written made physical in the identified URDF (principal \
                     moments raised to positive values that satisfy the triangle inequality with \
                     a margin of 1e-3), the source's values in a comment beside it"
                ));
            }
            _ => warnings.push(format!(
                "link `{name}` is not part of an identified body and keeps its non-physical inertial: {reason}"
            )),
        }
    }
    edits.sort_by_key(|e| std::cmp::Reverse(e.0.start));
    let mut out = text.to_string();
    for (r, s) in edits {
        out.replace_range(r, &s);
    }
    Ok((out, warnings))
}

/// The inertia `b.inertia_com` made physical: its principal moments `l` raised by the
/// smallest common `d >= 0` that makes the smallest at least 1e-3 of the largest and
/// `l_a + l_b >= 1.001 l_c` (and the largest at least `m (1 mm)^2`), its principal axes
/// kept. `None` when it is not finite or the mass is not positive.
fn repaired(b: &Inertia) -> Option<[[f64; 3]; 3]> {
    const MARGIN: f64 = 1e-3;
    if b.mass.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater)
        || b.inertia_com.iter().flatten().any(|v| !v.is_finite())
    {
        return None;
    }
    let m = nalgebra::Matrix3::from_fn(|r, c| b.inertia_com[r][c]);
    let eig = m.symmetric_eigen();
    let mut l: Vec<f64> = eig.eigenvalues.iter().copied().collect();
    l.sort_by(f64::total_cmp);
    let (lo, mid, hi) = (l[0], l[1], l[2]);
    let d = [
        0.0,
        (MARGIN * hi - lo) / (1.0 - MARGIN),
        ((1.0 + MARGIN) * hi - lo - mid) / (1.0 - MARGIN),
        b.mass * 1e-6 - hi,
    ]
    .into_iter()
    .fold(0.0f64, f64::max);
    let d = d * (1.0 + 1e-9) + f64::MIN_POSITIVE;
    let fixed = eig.eigenvectors
        * nalgebra::Matrix3::from_diagonal(&eig.eigenvalues.map(|x| x + d))
        * eig.eigenvectors.transpose();
    Some(std::array::from_fn(|r| {
        std::array::from_fn(|c| 0.5 * (fixed[(r, c)] + fixed[(c, r)]))
    }))
}

/// The body of an `<inertial>` element (in its own `<origin>` axes: the principal
/// moments, all that the check needs), `None` when a value is missing or unreadable.
fn inertial_of(inl: &roxmltree::Node) -> Option<Inertia> {
    let num = |tag: &str, attr: &str| -> Option<f64> {
        inl.children()
            .find(|n| n.has_tag_name(tag))?
            .attribute(attr)?
            .trim()
            .parse()
            .ok()
    };
    let i =
        ["ixx", "ixy", "ixz", "iyy", "iyz", "izz"].map(|a| num("inertia", a).unwrap_or(f64::NAN));
    if i.iter().any(|v| !v.is_finite()) {
        return None;
    }
    Some(Inertia {
        mass: num("mass", "value")?,
        com: [0.0; 3],
        inertia_com: [[i[0], i[1], i[2]], [i[1], i[3], i[4]], [i[2], i[4], i[5]]],
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `repaired`: negative, rod-like and plate-like inertias come out with every
    /// principal moment at least 1e-3 of the largest and `l_a + l_b >= 1.001 l_c`,
    /// their principal axes unchanged (the matrices commute with the source).
    #[test]
    fn repaired_inertias_are_plausible_and_keep_their_axes() {
        let cases = [
            // TIAGo's antenna links: ixy > ixx.
            [
                [2.371e-8, 6.119e-8, 1.179e-8],
                [6.119e-8, 2.833e-8, 7.74e-9],
                [1.179e-8, 7.74e-9, 3.849e-8],
            ],
            // A rod and a plate.
            [[0.1, 0.0, 0.0], [0.0, 0.1, 0.0], [0.0, 0.0, 1e-16]],
            [[0.1, 0.0, 0.0], [0.0, 0.1, 0.0], [0.0, 0.0, 0.5]],
            // No inertia at all.
            [[0.0; 3]; 3],
        ];
        for (k, i) in cases.into_iter().enumerate() {
            let b = Inertia {
                mass: 0.5,
                com: [0.0; 3],
                inertia_com: i,
            };
            let r = repaired(&b).unwrap();
            let fixed = Inertia {
                inertia_com: r,
                ..b
            };
            let mut l = fixed.principal_moments();
            l.sort_by(f64::total_cmp);
            assert!(l[0] >= 1e-3 * l[2] && l[0] > 0.0, "{k}: {l:?}");
            assert!(l[0] + l[1] >= 1.001 * l[2] * (1.0 - 1e-12), "{k}: {l:?}");
            assert_eq!(fixed.physical_defect(), None, "{k}");
            let (a, c) = (
                nalgebra::Matrix3::from_fn(|x, y| i[x][y]),
                nalgebra::Matrix3::from_fn(|x, y| r[x][y]),
            );
            let comm = (a * c - c * a).amax();
            assert!(
                comm <= 1e-12 * (a.amax() * c.amax()).max(1e-300),
                "{k}: {comm}"
            );
        }
        assert_eq!(
            repaired(&Inertia {
                mass: 0.0,
                com: [0.0; 3],
                inertia_com: [[0.0; 3]; 3]
            }),
            None
        );
    }
}
