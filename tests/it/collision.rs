//! The self-collision model on the shipped robots (`figaroh_runtime::collision`).

use figaroh_codegen::{LoadOptions, MimicPolicy, Model};
use figaroh_runtime::collision::segment_segment;
use figaroh_runtime::collision::{CollisionModel, CollisionOptions, GeometrySource, SrdfSource};
use figaroh_tests::models_dir;
use proptest::prelude::*;

fn load(robot: &str, file: &str) -> (Model, String) {
    let path = models_dir().join(robot).join(file);
    let opts = LoadOptions {
        mimic: MimicPolicy::Independent,
        ..LoadOptions::default()
    };
    let model = Model::from_urdf_file(&path, &opts).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    (model, text)
}

fn set(model: &Model, q: &mut [f64], joint: &str, value: f64) {
    let j = model
        .joint_index(joint)
        .unwrap_or_else(|| panic!("no joint {joint}"));
    q[model.joints[j].idx_q] = value;
}

fn pair(a: &str, b: &str) -> Option<(String, String)> {
    Some((a.to_string(), b.to_string()))
}

/// UR10: the skeleton capsules of radius 7 cm (the arm's tubes), the wrist_2 housing
/// beside the forearm's end disabled by an SRDF (its capsule is 0.12 m from the
/// forearm's whatever the posture). At zero the arm is stretched over its table: no
/// collision; the elbow folded onto itself brings wrist_1 onto the upper arm; bent
/// halfway down, the forearm goes through the table (`support_link`, a world box).
#[test]
fn ur10_zero_folded_and_table() {
    let (model, text) = load("ur10", "ur10_robot.urdf");
    let srdf = r#"<robot name="ur10">
  <disable_collisions link1="forearm_link" link2="wrist_2_link" reason="Never"/>
</robot>"#;
    let opts = CollisionOptions {
        default_radius: 0.07,
        srdf: Some(SrdfSource::Text {
            name: "ur10.srdf".into(),
            text: srdf.into(),
        }),
        ..CollisionOptions::default()
    };
    let c = CollisionModel::from_urdf(&model, &text, &opts).unwrap();
    let sources: Vec<(&str, GeometrySource)> = c.geometry_sources().collect();
    assert!(sources.contains(&("support_link", GeometrySource::Primitives)));
    assert!(sources.contains(&("upper_arm_link", GeometrySource::Kinematic)));
    let has = |a: &str, b: &str| c.pairs().iter().any(|p| p == &(a.into(), b.into()));
    assert!(has("upper_arm_link", "wrist_1_link"));
    // Adjacent bodies and the SRDF's pair are not tested.
    assert!(!has("upper_arm_link", "forearm_link") && !has("forearm_link", "upper_arm_link"));
    assert!(!has("forearm_link", "wrist_2_link"));
    // The world (the table, the wall) against the shoulder, its child: not tested.
    assert!(!has("support_link", "shoulder_link"));

    let q0 = model.neutral();
    let (d, p) = c.min_distance(&q0);
    assert!(d > 0.0 && !c.collides(&q0), "{d} {p:?}");
    for elbow in [3.1, -3.1] {
        let mut q = model.neutral();
        set(&model, &mut q, "elbow_joint", elbow);
        let (d, p) = c.min_distance(&q);
        eprintln!("UR10 elbow {elbow}: {d:.4} m between {p:?}");
        assert!(d < 0.0 && c.collides(&q), "{d}");
        assert_eq!(p, pair("upper_arm_link", "wrist_1_link"));
    }
    let mut q = model.neutral();
    set(&model, &mut q, "elbow_joint", 2.5);
    let (d, p) = c.min_distance(&q);
    assert!(d < 0.0, "{d}");
    assert_eq!(p, pair("support_link", "forearm_link"));
    // A margin larger than the zero posture's clearance makes it collide.
    let wide = CollisionModel::from_urdf(
        &model,
        &text,
        &CollisionOptions {
            margin: d.abs() + c.min_distance(&q0).0 + 0.01,
            ..opts.clone()
        },
    )
    .unwrap();
    assert!(wide.collides(&q0));
}

/// TIAGo's postures from `calibration_joint_names` / `calibration_joint_configurations`,
/// the other joints at neutral.
fn tiago_postures(model: &Model) -> Vec<Vec<f64>> {
    let path = models_dir().join("tiago/tiago_calibration_joint_configurations_500_pmb2_hey5.yaml");
    let yaml: serde_yaml::Value =
        serde_yaml::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let names: Vec<String> =
        serde_yaml::from_value(yaml["calibration_joint_names"].clone()).unwrap();
    let configs: Vec<Vec<f64>> =
        serde_yaml::from_value(yaml["calibration_joint_configurations"].clone()).unwrap();
    assert_eq!((names.len(), configs.len()), (9, 500));
    configs
        .iter()
        .map(|values| {
            let mut q = model.neutral();
            for (n, v) in names.iter().zip(values) {
                set(model, &mut q, n, *v);
            }
            q
        })
        .collect()
}

/// FIGAROH's 500 candidate postures of TIAGo (Hey5 hand) for its calibration
/// (`optimal_config.py`): they were its feasible ones, so few collide. The pairs
/// already touching at the neutral configuration are left out (the hand's fingers,
/// 1-2 cm apart, with capsules of 5 cm; the base's suspensions; the first arm link in
/// the torso's column), as a MoveIt SRDF of TIAGo disables them.
#[test]
fn tiago_candidate_postures() {
    let (model, text) = load("tiago", "tiago_48_hey5.urdf");
    let opts = CollisionOptions {
        exclude_colliding_at_neutral: true,
        ..CollisionOptions::default()
    };
    let c = CollisionModel::from_urdf(&model, &text, &opts).unwrap();
    let q0 = model.neutral();
    assert!(!c.collides(&q0));
    let left_out = |a: &str, b: &str| {
        c.excluded_at_neutral()
            .iter()
            .any(|p| p == &(a.into(), b.into()))
    };
    assert!(left_out(
        "hand_index_flex_1_link",
        "hand_middle_flex_1_link"
    ));
    assert!(left_out("suspension_left_link", "suspension_right_link"));
    // The arm against the torso's base and column is tested.
    let tested = |a: &str, b: &str| c.pairs().iter().any(|p| p == &(a.into(), b.into()));
    assert!(
        tested("torso_fixed_column_link", "arm_4_link") && tested("torso_fixed_link", "arm_3_link")
    );

    let postures = tiago_postures(&model);
    let mut ws = c.workspace();
    let count = |c: &CollisionModel,
                 ws: &mut _|
     -> (
        Vec<usize>,
        std::collections::BTreeMap<(String, String), usize>,
    ) {
        let mut hits = Vec::new();
        let mut pairs = std::collections::BTreeMap::new();
        for (k, q) in postures.iter().enumerate() {
            let hit = c.collides_in(ws, q);
            let (d, p) = c.min_distance_in(ws, q);
            assert_eq!(hit, d < c.margin(), "posture {k}: {d}");
            if hit {
                hits.push(k);
                *pairs.entry(c.pairs()[p.unwrap()].clone()).or_insert(0) += 1;
            }
        }
        (hits, pairs)
    };
    let (hits, pairs) = count(&c, &mut ws);
    eprintln!(
        "TIAGo: {} of 500 candidate postures collide ({} pairs tested, {} left out at neutral) {pairs:?}",
        hits.len(),
        c.pairs().len(),
        c.excluded_at_neutral().len()
    );
    assert!(hits.len() <= 10, "{hits:?}");
    // With a safety margin of 2 cm, a few more, and every one of the first.
    let wide = CollisionModel::from_urdf(
        &model,
        &text,
        &CollisionOptions {
            margin: 0.02,
            ..opts
        },
    )
    .unwrap();
    let (wide_hits, wide_pairs) = count(&wide, &mut wide.workspace());
    eprintln!(
        "TIAGo, margin 2 cm: {} of 500 collide {wide_pairs:?}",
        wide_hits.len()
    );
    assert!(
        wide_hits.len() <= 50 && hits.iter().all(|k| wide_hits.contains(k)),
        "{wide_hits:?}"
    );
    // Folding the arm into the torso does collide.
    let mut q = q0.clone();
    set(&model, &mut q, "arm_1_joint", 0.0);
    set(&model, &mut q, "arm_2_joint", -1.5);
    set(&model, &mut q, "arm_4_joint", 2.3);
    assert!(c.collides(&q), "{:?}", c.min_distance(&q));
}

/// TIAGo (Schunk gripper) and TALOS load, and their neutral configuration is clear
/// once the pairs touching there are left out.
#[test]
fn tiago_schunk_and_talos_load() {
    for (robot, file) in [
        ("tiago", "tiago_48_schunk.urdf"),
        ("talos", "talos_full_v2.urdf"),
    ] {
        let (model, text) = load(robot, file);
        let raw = CollisionModel::from_urdf(&model, &text, &CollisionOptions::default()).unwrap();
        let opts = CollisionOptions {
            exclude_colliding_at_neutral: true,
            ..CollisionOptions::default()
        };
        let c = CollisionModel::from_urdf(&model, &text, &opts).unwrap();
        assert_eq!(
            c.pairs().len() + c.excluded_at_neutral().len(),
            raw.pairs().len()
        );
        assert!(raw.collides(&model.neutral()) && !c.collides(&model.neutral()));
        assert!(c.pairs().len() > 100, "{file}: {}", c.pairs().len());
    }
}

#[test]
fn bad_options_and_inputs() {
    let (model, text) = load("ur10", "ur10_robot.urdf");
    let err = |opts: CollisionOptions| {
        CollisionModel::from_urdf(&model, &text, &opts)
            .unwrap_err()
            .to_string()
    };
    let e = err(CollisionOptions {
        default_radius: 0.0,
        ..Default::default()
    });
    assert!(e.contains("default_radius = 0"), "{e}");
    let e = err(CollisionOptions {
        margin: f64::NAN,
        ..Default::default()
    });
    assert!(e.contains("margin = NaN"), "{e}");
    let e = err(CollisionOptions {
        excluded_pairs: vec![("base_link".into(), "elbow".into())],
        ..Default::default()
    });
    assert!(e.contains("has no link 'elbow'"), "{e}");
    let srdf =
        "<robot>\n\n<disable_collisions link1=\"forearm_link\" link2=\"gripper\"/>\n</robot>";
    let e = err(CollisionOptions {
        srdf: Some(SrdfSource::Text {
            name: "u.srdf".into(),
            text: srdf.into(),
        }),
        ..Default::default()
    });
    assert!(
        e.starts_with("u.srdf:3: ") && e.contains("no link 'gripper'"),
        "{e}"
    );
    let e = err(CollisionOptions {
        srdf: Some(SrdfSource::File("/nonexistent/u.srdf".into())),
        ..Default::default()
    });
    assert!(
        e.starts_with("/nonexistent/u.srdf: reading the SRDF"),
        "{e}"
    );
    // A malformed primitive names its line; a URDF of another robot is refused.
    let bad = text.replacen("<box size=\"0.1 3 3\"/>", "<box size=\"0.1 3\"/>", 1);
    assert_ne!(bad, text);
    let e = CollisionModel::from_urdf(&model, &bad, &CollisionOptions::default()).unwrap_err();
    assert!(
        e.line().is_some() && e.to_string().contains("<box> of 'wall_link'"),
        "{e}"
    );
    let (tiago, _) = load("tiago", "tiago_48_schunk.urdf");
    let e = CollisionModel::from_urdf(&tiago, &text, &CollisionOptions::default()).unwrap_err();
    assert!(e.to_string().contains("has no link 'wall_link'"), "{e}");
}

#[test]
#[should_panic(expected = "CollisionModel::collides_in: q has 5 values, expected model.nq = 6")]
fn wrong_q_length_panics() {
    let (model, text) = load("ur10", "ur10_robot.urdf");
    let c = CollisionModel::from_urdf(&model, &text, &CollisionOptions::default()).unwrap();
    c.collides(&[0.0; 5]);
}

fn point() -> impl Strategy<Value = [f64; 3]> {
    prop::array::uniform3(-1.0..1.0f64)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]
    /// Segment-segment distance against dense sampling of both segments (and of
    /// near-parallel pairs): never above the sampled minimum, and not below it by more
    /// than the sampling step can hide; the closest points are on the segments.
    #[test]
    fn segment_distance_matches_sampling(p1 in point(), q1 in point(), p2 in point(), q2 in point(), nearly in 0.0..1.0f64, parallel in any::<bool>()) {
        // Half of the cases: the second segment nearly parallel to the first.
        let (p2, q2) = if parallel {
            let d: [f64; 3] = std::array::from_fn(|k| q1[k] - p1[k]);
            (p2, std::array::from_fn(|k| p2[k] + nearly * d[k] + 1e-7 * q2[k]))
        } else {
            (p2, q2)
        };
        let (d2, s, t) = segment_segment(p1, q1, p2, q2);
        prop_assert!((0.0..=1.0).contains(&s) && (0.0..=1.0).contains(&t));
        let at = |a: [f64; 3], b: [f64; 3], u: f64| -> [f64; 3] { std::array::from_fn(|k| a[k] + u * (b[k] - a[k])) };
        let dist = |x: [f64; 3], y: [f64; 3]| (0..3).map(|k| (x[k] - y[k]).powi(2)).sum::<f64>().sqrt();
        let d = d2.sqrt();
        prop_assert!((dist(at(p1, q1, s), at(p2, q2, t)) - d).abs() < 1e-12);
        let n = 200;
        let mut sampled = f64::INFINITY;
        for i in 0..=n {
            let x = at(p1, q1, i as f64 / n as f64);
            // The closest point of the other segment to x, exactly (point-segment).
            let (e2, _, _) = segment_segment(x, x, p2, q2);
            sampled = sampled.min(e2.sqrt());
        }
        let len1 = dist(p1, q1);
        prop_assert!(d <= sampled + 1e-12, "{d} > {sampled}");
        prop_assert!(d >= sampled - len1 / n as f64 - 1e-12, "{d} << {sampled}");
        // Brute force over both segments (no point-segment routine).
        let mut brute = f64::INFINITY;
        for i in 0..=60 {
            for j in 0..=60 {
                brute = brute.min(dist(at(p1, q1, i as f64 / 60.0), at(p2, q2, j as f64 / 60.0)));
            }
        }
        prop_assert!(d <= brute + 1e-12);
        prop_assert!(d >= brute - (len1 + dist(p2, q2)) / 60.0 - 1e-12);
    }
}
