//! Bad URDFs give a one-line error naming the problem, never a panic.

use figaroh_codegen::model::{LoadOptions, MimicPolicy, Model, ModelErrorKind};
use figaroh_tests::fixture_dir;

fn ur10_text() -> String {
    std::fs::read_to_string(fixture_dir().join("urdf/ur10_robot.urdf")).unwrap()
}

fn load_err(text: &str) -> (String, ModelErrorKind) {
    let e = Model::from_urdf_str(text, "bad.urdf", &LoadOptions::default()).unwrap_err();
    let msg = e.to_string();
    assert!(!msg.contains('\n'), "one line: {msg}");
    assert!(msg.starts_with("bad.urdf:"), "names the file: {msg}");
    let kind = e.model_kind().expect("a URDF error").clone();
    (msg, kind)
}

#[test]
fn a_truncated_file_names_the_line() {
    let t = ur10_text();
    let (msg, kind) = load_err(&t[..3000]);
    assert!(matches!(kind, ModelErrorKind::Xml(_)), "{msg}");
    // roxmltree reports where the document ended unexpectedly.
    assert!(msg.starts_with("bad.urdf:"), "{msg}");
    assert!(
        msg.chars().nth(9).unwrap().is_ascii_digit(),
        "has a line number: {msg}"
    );
}

#[test]
fn a_missing_parent_link_is_named() {
    let t = ur10_text().replacen("<parent link=\"base_link\"/>", "<parent link=\"nope\"/>", 1);
    let (msg, kind) = load_err(&t);
    assert!(matches!(kind, ModelErrorKind::MissingLink { .. }), "{msg}");
    assert!(msg.contains("parent link 'nope' does not exist"), "{msg}");
    assert!(msg.contains("joint '"), "{msg}");
}

#[test]
fn a_negative_mass_is_named_with_its_line() {
    let t = ur10_text().replacen("<mass value=\"7.778\"/>", "<mass value=\"-7.778\"/>", 1);
    let (msg, kind) = load_err(&t);
    assert!(matches!(kind, ModelErrorKind::NegativeMass { .. }), "{msg}");
    assert!(
        msg.contains("link 'shoulder_link': negative mass -7.778 kg"),
        "{msg}"
    );
    let line: u32 = msg.split(':').nth(1).unwrap().parse().unwrap();
    let link_line = ur10_text()
        .lines()
        .position(|l| l.contains("<link name=\"shoulder_link\""))
        .unwrap()
        + 1;
    assert_eq!(line as usize, link_line);
}

#[test]
fn a_mimic_joint_is_rejected_unless_asked() {
    let path = fixture_dir().join("urdf/panda.urdf");
    let e = Model::from_urdf_file(&path, &LoadOptions::default()).unwrap_err();
    let msg = e.to_string();
    assert!(
        matches!(e.model_kind(), Some(ModelErrorKind::Mimic { .. })),
        "{msg}"
    );
    assert!(
        msg.contains("joint 'panda_finger_joint2' mimics 'panda_finger_joint1'"),
        "{msg}"
    );
    assert!(!msg.contains('\n'));
    let opts = LoadOptions {
        mimic: MimicPolicy::Independent,
        ..LoadOptions::default()
    };
    let m = Model::from_urdf_file(&path, &opts).unwrap();
    assert_eq!(m.nv, 9);
    assert!(m.warnings.iter().any(|w| w.contains("panda_finger_joint2")));
}

#[test]
fn unsupported_joint_types_are_named() {
    let t = ur10_text().replacen("type=\"revolute\"", "type=\"planar\"", 1);
    let (msg, _) = load_err(&t);
    assert!(
        msg.contains("joint 'shoulder_pan_joint' has type 'planar'"),
        "{msg}"
    );
    let t = ur10_text().replacen("type=\"revolute\"", "type=\"floating\"", 1);
    let (msg, _) = load_err(&t);
    assert!(msg.contains("free-flyer"), "suggests the free flyer: {msg}");
    let t = ur10_text().replacen("type=\"revolute\"", "type=\"hinge\"", 1);
    let (msg, _) = load_err(&t);
    assert!(msg.contains("'hinge'"), "{msg}");
}

const TWO_LINKS: &str = r#"<robot name="r">
  <link name="a"/>
  <link name="b"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
  <joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="AXIS"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>"#;

#[test]
fn a_zero_axis_and_non_finite_numbers_are_named() {
    let (msg, _) = load_err(&TWO_LINKS.replace("AXIS", "0 0 0"));
    assert!(
        msg.contains("joint 'j': <axis xyz> has zero length"),
        "{msg}"
    );
    let (msg, _) = load_err(
        &TWO_LINKS
            .replace("AXIS", "0 0 1")
            .replace("ixx=\"1\"", "ixx=\"nan\""),
    );
    assert!(
        msg.contains("link 'b' <inertial>: a value is NaN or infinite"),
        "{msg}"
    );
}

#[test]
fn several_roots_and_cycles_are_named() {
    let t = TWO_LINKS
        .replace("AXIS", "0 0 1")
        .replace("<link name=\"a\"/>", "<link name=\"a\"/><link name=\"c\"/>");
    let (msg, kind) = load_err(&t);
    assert!(matches!(kind, ModelErrorKind::SeveralRoots(_)), "{msg}");
    assert!(msg.contains("a, c"), "{msg}");
    let t = TWO_LINKS.replace("AXIS", "0 0 1").replace(
        "</robot>",
        r#"<joint name="k" type="fixed"><parent link="b"/><child link="a"/></joint></robot>"#,
    );
    let (msg, kind) = load_err(&t);
    assert!(matches!(kind, ModelErrorKind::Cycle(_)), "{msg}");
    let t = TWO_LINKS.replace("AXIS", "0 0 1").replace(
        "</robot>",
        r#"<link name="c"/><joint name="k" type="fixed"><parent link="c"/><child link="b"/></joint></robot>"#,
    );
    let (msg, kind) = load_err(&t);
    assert!(matches!(kind, ModelErrorKind::TwoParents { .. }), "{msg}");
}

#[test]
fn not_a_urdf_at_all() {
    let (msg, _) = load_err("<html><body/></html>");
    assert!(msg.contains("expected <robot>"), "{msg}");
    let (msg, _) = load_err("");
    assert!(msg.contains("XML"), "{msg}");
    let (msg, _) = load_err("<robot name=\"r\"></robot>");
    assert!(msg.contains("no <link>"), "{msg}");
}

#[test]
fn non_physical_inertias_warn_or_fail_when_strict() {
    let t = TWO_LINKS
        .replace("AXIS", "0 0 1")
        .replace("izz=\"1\"", "izz=\"3\"");
    let m = Model::from_urdf_str(&t, "x.urdf", &LoadOptions::default()).unwrap();
    assert!(
        m.warnings
            .iter()
            .any(|w| w.contains("link 'b'") && w.contains("triangle")),
        "{:?}",
        m.warnings
    );
    let strict = LoadOptions {
        strict_inertia: true,
        ..LoadOptions::default()
    };
    let e = Model::from_urdf_str(&t, "x.urdf", &strict).unwrap_err();
    assert!(
        matches!(
            e.model_kind(),
            Some(ModelErrorKind::NonPhysicalInertia { .. })
        ),
        "{e}"
    );
}

#[test]
fn a_repeated_child_element_is_named_with_its_line() {
    let t = ur10_text();
    // A second <origin> in the first joint.
    let i = t.find("<joint ").unwrap();
    let j = i + t[i..].find("<origin").unwrap();
    let end = j + t[j..].find("/>").unwrap() + 2;
    let bad = format!("{}{}\n{}", &t[..end], &t[j..end], &t[end..]);
    let (msg, _) = load_err(&bad);
    let line = bad[..bad[end..].find("<origin").unwrap() + end]
        .lines()
        .count();
    assert!(msg.starts_with(&format!("bad.urdf:{line}:")), "{msg}");
    assert!(msg.contains("second <origin>"), "{msg}");
}

#[test]
fn bad_numbers_and_missing_elements_are_named_with_their_line() {
    let t = ur10_text();
    let line_of =
        |text: &str, needle: &str| text[..text.find(needle).unwrap()].matches('\n').count() + 1;
    // A vector with two numbers.
    let i = t.find("xyz=\"").unwrap() + 5;
    let bad = format!(
        "{}0 0\"{}",
        &t[..i],
        &t[i + t[i..].find('"').unwrap() + 1..]
    );
    let (msg, _) = load_err(&bad);
    assert!(msg.contains("expected 3 numbers"), "{msg}");
    assert!(
        msg.starts_with(&format!("bad.urdf:{}:", line_of(&bad, "xyz=\"0 0\""))),
        "{msg}"
    );
    // A mass that is not a number.
    let bad = t.replacen("<mass value=\"", "<mass value=\"x", 1);
    let (msg, _) = load_err(&bad);
    assert!(
        msg.contains("expected a number") && msg.contains("<mass>"),
        "{msg}"
    );
    assert!(
        msg.starts_with(&format!("bad.urdf:{}:", line_of(&bad, "value=\"x"))),
        "{msg}"
    );
    // An inertial without its inertia.
    let i = t.find("<inertia ").unwrap();
    let end = i + t[i..].find("/>").unwrap() + 2;
    let bad = format!("{}{}", &t[..i], &t[end..]);
    let (msg, _) = load_err(&bad);
    assert!(msg.contains("has no <inertia>"), "{msg}");
    // A link without a name.
    let bad = t.replacen("<link name=\"", "<link nome=\"", 1);
    let (msg, _) = load_err(&bad);
    assert!(msg.contains("has no attribute name"), "{msg}");
    assert!(
        msg.starts_with(&format!("bad.urdf:{}:", line_of(&bad, "<link nome"))),
        "{msg}"
    );
}

#[test]
fn visuals_and_simulator_blocks_are_not_read() {
    // What urdf-rs alone would refuse, in places the dynamics never look at: a
    // texture without a file name (as in example-robot-data's iCub), an unknown
    // geometry, a malformed Gazebo block. The model is the same as without them.
    let t = ur10_text();
    let good = Model::from_urdf_str(&t, "good.urdf", &LoadOptions::default()).unwrap();
    let odd = t
        .replacen(
            "<mesh ",
            "<material name=\"m\"><texture/></material><mesh ",
            1,
        )
        .replacen("<geometry>", "<geometry><blob size=\"1\"/>", 1)
        .replacen(
            "</robot>",
            "<gazebo><joint name=\"x\"><parent>nowhere</parent></joint></gazebo></robot>",
            1,
        );
    assert_ne!(odd, t);
    let m = Model::from_urdf_str(&odd, "odd.urdf", &LoadOptions::default()).unwrap();
    assert_eq!(m.nv, good.nv);
    assert_eq!(format!("{:?}", m.joints), format!("{:?}", good.joints));
    assert_eq!(format!("{:?}", m.frames), format!("{:?}", good.frames));
}
