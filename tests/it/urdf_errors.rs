//! Bad URDFs give a one-line error naming the problem, never a panic.

use figaroh_codegen::model::{
    Axis, JointKind, Limits, LoadOptions, MimicPolicy, Model, ModelErrorKind,
};
use figaroh_codegen::spatial::Se3;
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

// The approximate values of pi/2 and pi are what this test is about.
#[allow(clippy::approx_constant)]
#[test]
fn right_angles_are_exact_when_asked_with_a_warning() {
    // The UR10 writes pi/2 as 1.57079632679 (4.9e-12 rad short) and pi as 3.14159265359.
    let t = ur10_text();
    let written = Model::from_urdf_str(&t, "ur10.urdf", &LoadOptions::default()).unwrap();
    assert!(
        !written.warnings.iter().any(|w| w.contains("pi/2")),
        "{:?}",
        written.warnings
    );
    // As written, a note says that the option exists (the compiler and inspect print it).
    assert_eq!(written.near_right_angles, 5);
    assert!(written
        .right_angles_note()
        .is_some_and(|n| n.starts_with("5 <origin>s") && n.contains("--snap-right-angles")));
    let snap = LoadOptions {
        snap_right_angles: true,
        ..LoadOptions::default()
    };
    let m = Model::from_urdf_str(&t, "ur10.urdf", &snap).unwrap();
    let w: Vec<_> = m.warnings.iter().filter(|w| w.contains("pi/2")).collect();
    assert_eq!(w.len(), 1, "{:?}", m.warnings);
    assert!(m.near_right_angles == 0 && m.right_angles_note().is_none());
    assert!(
        w[0].starts_with("5 <origin>s")
            && w[0].contains("4.9e-12 rad")
            && w[0].contains(
                "joint 'base_link-base_fixed_joint' <origin> rpy [0.0, 0.0, -3.14159265359]"
            ),
        "{}",
        w[0]
    );
    // shoulder_lift's origin, rpy (0, 1.57079632679, 0): as written by default (cos =
    // 4.9e-12), an exact axis permutation when asked; every rotation otherwise equal.
    let j = m
        .joints
        .iter()
        .position(|j| j.name == "shoulder_lift_joint")
        .unwrap();
    let (snapped, as_written) = (
        m.joints[j].placement.rot.0,
        written.joints[j].placement.rot.0,
    );
    assert_eq!(
        snapped.map(|r| r.map(|x| x + 0.0)),
        [[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]]
    );
    assert!(as_written[0][0] == 1.57079632679f64.cos() && as_written[0][0] > 4e-12);
    for (a, b) in m.joints.iter().zip(&written.joints) {
        for (ra, rb) in a.placement.rot.0.iter().zip(&b.placement.rot.0) {
            for (x, y) in ra.iter().zip(rb) {
                assert!((x - y).abs() < 1e-11, "{}: {x} {y}", a.name);
            }
        }
    }
    // The nearest double to pi/2 is exact too, without a warning; 1.5708 stays as written.
    let one = |rpy: &str| {
        let t = TWO_LINKS.replace(
            "<axis xyz=\"AXIS\"/>",
            &format!("<origin rpy=\"{rpy}\"/><axis xyz=\"0 0 1\"/>"),
        );
        Model::from_urdf_str(&t, "x.urdf", &snap).unwrap()
    };
    let m = one("1.5707963267948966 0 0");
    assert!(m.warnings.is_empty(), "{:?}", m.warnings);
    assert_eq!(m.joints[0].placement.rot.0[1][1] + 0.0, 0.0);
    let m = one("1.5708 0 0");
    assert!(m.warnings.is_empty(), "{:?}", m.warnings);
    assert_eq!(m.joints[0].placement.rot.0[1][1], 1.5708f64.cos());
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
    // What urdf-rs (the reader until roxmltree alone) refused, in places the dynamics
    // never look at: a texture without a file name (as in example-robot-data's iCub),
    // an unknown geometry, a malformed Gazebo block. The model is the same as without
    // them.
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

/// A robot of one revolute joint `j` from `a` to `b`, `joint` the rest of the joint
/// (on lines 6 and after) and `robot` more attributes of `<robot>` (a `version`).
fn one_joint(robot: &str, joint: &str) -> String {
    format!(
        r#"<robot name="r"{robot}>
  <link name="a"/>
  <link name="b"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
  <joint name="j" type="revolute">
    <parent link="a"/><child link="b"/>
{joint}
  </joint>
</robot>"#
    )
}

fn load(text: &str) -> Model {
    let opts = LoadOptions {
        mimic: MimicPolicy::Independent,
        ..LoadOptions::default()
    };
    Model::from_urdf_str(text, "good.urdf", &opts).unwrap()
}

/// The error of `text` (mimic joints allowed): it names line `line` and `element`,
/// and says `what`.
fn assert_err_at(text: &str, line: usize, element: &str, what: &str) {
    let opts = LoadOptions {
        mimic: MimicPolicy::Independent,
        ..LoadOptions::default()
    };
    let e = Model::from_urdf_str(text, "bad.urdf", &opts).unwrap_err();
    let msg = e.to_string();
    assert!(!msg.contains('\n'), "one line: {msg}");
    assert!(msg.starts_with(&format!("bad.urdf:{line}:")), "{msg}");
    assert!(msg.contains(element), "names {element}: {msg}");
    assert!(msg.contains(what), "says {what}: {msg}");
}

#[test]
fn what_a_joint_leaves_out_has_the_urdf_defaults() {
    // No <origin>, <axis> or <limit>, a <dynamics> without friction: the identity,
    // (1, 0, 0), zero limits (urdf-rs accepts a revolute joint without <limit>).
    let m = load(&one_joint("", r#"<dynamics damping="0.5"/>"#));
    let j = &m.joints[0];
    assert_eq!(
        format!("{:?}", j.placement),
        format!("{:?}", Se3::<f64>::identity())
    );
    assert_eq!(
        j.kind,
        JointKind::Revolute(Axis::from_xyz([1.0, 0.0, 0.0]).unwrap())
    );
    assert_eq!(
        j.limits,
        Limits {
            lower: vec![0.0],
            upper: vec![0.0],
            velocity: vec![0.0],
            effort: vec![0.0],
        }
    );
    assert_eq!(j.dynamics, Some((0.5, 0.0)));
    // A <limit> with only its velocity: lower, upper and effort 0 before URDF 1.2 (and
    // the attributes 1.2 added are not read), no limit from 1.2 on.
    let limit = r#"<limit velocity="2" jerk="not read before 1.2"/>"#;
    for version in [
        "",
        r#" version="1.0""#,
        r#" version="1.1""#,
        r#" version="x""#,
    ] {
        let j = &load(&one_joint(version, limit)).joints[0];
        assert_eq!(
            (j.limits.lower[0], j.limits.upper[0], j.limits.effort[0]),
            (0.0, 0.0, 0.0),
            "{version}"
        );
        assert_eq!(j.limits.velocity, vec![2.0], "{version}");
    }
    for version in [r#" version="1.2""#, r#" version="2.0""#] {
        let text = one_joint(version, r#"<limit velocity="2" acceleration="1"/>"#);
        let j = &load(&text).joints[0];
        let inf = f64::INFINITY;
        assert_eq!(
            (j.limits.lower[0], j.limits.upper[0], j.limits.effort[0]),
            (-inf, inf, inf),
            "{version}"
        );
    }
}

#[test]
fn bad_limits_are_named_with_their_line() {
    let v12 = r#" version="1.2""#;
    for (limit, what) in [
        (
            r#"<limit effort="-1" velocity="2"/>"#,
            "effort=-1 is negative",
        ),
        (r#"<limit velocity="-2"/>"#, "velocity=-2 is negative"),
        (r#"<limit velocity="2" jerk="-1"/>"#, "jerk=-1 is negative"),
        (r#"<limit lower="nan" velocity="2"/>"#, "lower is NaN"),
        (
            r#"<limit lower="1" upper="0" velocity="2"/>"#,
            "upper=0 is below lower=1",
        ),
        (
            r#"<limit velocity="2" deceleration="x"/>"#,
            "deceleration=\"x\" (expected a number)",
        ),
    ] {
        let text = one_joint(v12, &format!("\n{limit}"));
        assert_err_at(&text, 7, "<limit> of 'j'", what);
        // Before 1.2 the order of lower and upper is not checked (urdf-rs's rule) and
        // jerk and deceleration do not exist; a NaN, a negative effort or velocity is an
        // error in every version (issue 18: they reached the generated limit constants).
        if what.starts_with("upper=")
            || what.starts_with("jerk")
            || what.starts_with("deceleration")
        {
            load(&one_joint("", limit));
        } else {
            assert_err_at(
                &one_joint("", &format!("\n{limit}")),
                7,
                "<limit> of 'j'",
                what,
            );
        }
    }
}

#[test]
fn quat_xyzw_is_read_from_urdf_1_1() {
    // A quarter turn about z, as a quaternion and as roll-pitch-yaw, on the joint and
    // on the inertial: the same model.
    let h = std::f64::consts::FRAC_1_SQRT_2;
    let with = |version: &str, rotation: &str| {
        let text = one_joint(version, &format!(r#"<origin xyz="0 0 1" {rotation}/>"#)).replace(
            "<inertial>",
            &format!(r#"<inertial><origin xyz="1 0 0" {rotation}/>"#),
        );
        let text = text.replace(r#"ixy="0""#, r#"ixy="0.1""#);
        load(&text)
    };
    let quat = with(r#" version="1.1""#, &format!(r#"quat_xyzw="0 0 {h} {h}""#));
    let rpy = with("", r#"rpy="0 0 1.5707963267948966""#);
    let close = |a: &Se3<f64>, b: &Se3<f64>| {
        let (a, b) = (a.rot.0.iter().flatten(), b.rot.0.iter().flatten());
        a.zip(b).all(|(x, y)| (x - y).abs() < 1e-15)
    };
    assert!(close(&quat.joints[0].placement, &rpy.joints[0].placement));
    assert_eq!(quat.joints[0].placement.trans.0, [0.0, 0.0, 1.0]);
    let (qb, rb) = (&quat.joints[0].body, &rpy.joints[0].body);
    assert_eq!(qb.com, rb.com);
    let (qi, ri) = (
        qb.inertia_com.iter().flatten(),
        rb.inertia_com.iter().flatten(),
    );
    assert!(qi.zip(ri).all(|(x, y)| (x - y).abs() < 1e-15));
    assert_ne!(qb.inertia_com[0][1], 0.1, "the inertial is turned");
    // Not normalised in the file, or zero (the identity, as urdfdom).
    let scaled = with(r#" version="1.1""#, r#"quat_xyzw="0 0 3 3""#);
    assert!(close(&scaled.joints[0].placement, &rpy.joints[0].placement));
    let zero = with(r#" version="1.1""#, r#"quat_xyzw="0 0 0 0""#);
    assert_eq!(zero.joints[0].placement.rot.0, Se3::<f64>::identity().rot.0);
    // Before 1.1 it is ignored.
    let old = with(r#" version="1.0""#, r#"quat_xyzw="0 0 1 1""#);
    assert_eq!(old.joints[0].placement.rot.0, Se3::<f64>::identity().rot.0);
    // Both orientations, or a quaternion of three numbers: the line of the <origin>.
    let v11 = r#" version="1.1""#;
    let both = one_joint(v11, "\n<origin rpy=\"0 0 1\" quat_xyzw=\"0 0 0 1\"/>");
    assert_err_at(&both, 7, "<origin> of 'j'", "both rpy and quat_xyzw");
    let three = one_joint(v11, "\n<origin quat_xyzw=\"0 0 1\"/>");
    assert_err_at(&three, 7, "<origin> of 'j'", "(expected 4 numbers)");
    let nan = one_joint(v11, "<origin quat_xyzw=\"0 0 nan 1\"/>");
    let (msg, kind) = load_err(&nan);
    assert!(matches!(kind, ModelErrorKind::NonFinite { .. }), "{msg}");
    assert!(msg.starts_with("bad.urdf:4:"), "the joint's line: {msg}");
}

#[test]
fn attributes_the_urdf_requires_are_named_with_their_line() {
    for (element, tag) in [
        ("\n<axis/>", "<axis> of 'j' has no attribute xyz"),
        (
            "\n<mimic multiplier=\"2\"/>",
            "<mimic> of 'j' has no attribute joint",
        ),
        (
            "\n<safety_controller k_position=\"1\"/>",
            "<safety_controller> of 'j' has no attribute k_velocity",
        ),
        (
            "\n<limit effort=\"1\"/>",
            "<limit> of 'j' has no attribute velocity",
        ),
    ] {
        assert_err_at(&one_joint("", element), 7, tag, "(required)");
    }
    // What is given is checked, though not used.
    let calibration = one_joint("", "\n<calibration rising=\"x\"/>");
    assert_err_at(&calibration, 7, "<calibration> of 'j'", "expected a number");
    load(&one_joint(
        "",
        r#"<calibration rising="0.1"/><safety_controller k_velocity="1"/>"#,
    ));
}

/// A NaN or infinite axis is named as such, not as an axis of zero length (issue 18).
#[test]
fn a_non_finite_axis_is_named_as_such() {
    for xyz in ["nan 0 1", "0 inf 0"] {
        let text = one_joint("", &format!(r#"<axis xyz="{xyz}"/><limit velocity="1"/>"#));
        // Line 4: the joint's own line.
        assert_err_at(
            &text,
            4,
            "joint 'j'",
            "is not finite (expected a direction)",
        );
    }
    let text = one_joint("", r#"<axis xyz="0 0 0"/><limit velocity="1"/>"#);
    assert_err_at(&text, 4, "joint 'j'", "has zero length");
}
