//! Issue 11: identified bodies a simulator accepts, and honest outcomes.
//!
//! MuJoCo's rule, checked here without Python (`tools/mujoco_check.py` runs MuJoCo
//! itself): every link's inertia has its principal moments at least 1e-14 kg m^2 and
//! the triangle inequality `A + B >= C` (no tolerance); a moving body has mass and
//! inertia above 1e-15 (MuJoCo 4.1.0's `mjuu_fullInertia`, `mjCBody::Compile`).

use figaroh_runtime::commands::identify::identify_command;
use figaroh_runtime::identification::{ALPHA_GRID, HELD_OUT_TOLERANCE, WEIGHT_GRID};
use figaroh_runtime::physical::{PhysicalStatus, PLAUSIBLE_MARGIN};
use std::path::{Path, PathBuf};

fn models() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../models")
}

fn out_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("figaroh-plausible-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// The links of `urdf` whose `<inertial>` MuJoCo refuses, with why.
fn mujoco_refusals(urdf: &Path, skip: &[&str]) -> Vec<String> {
    let text = std::fs::read_to_string(urdf).unwrap();
    let doc = roxmltree::Document::parse(&text).unwrap();
    let mut out = Vec::new();
    for link in doc
        .root_element()
        .children()
        .filter(|n| n.has_tag_name("link"))
    {
        let name = link.attribute("name").unwrap();
        let Some(inertial) = link.children().find(|n| n.has_tag_name("inertial")) else {
            continue;
        };
        if skip.contains(&name) {
            continue;
        }
        let i = inertial
            .children()
            .find(|n| n.has_tag_name("inertia"))
            .unwrap();
        let a = |k: &str| i.attribute(k).unwrap().parse::<f64>().unwrap();
        let m = nalgebra::Matrix3::new(
            a("ixx"),
            a("ixy"),
            a("ixz"),
            a("ixy"),
            a("iyy"),
            a("iyz"),
            a("ixz"),
            a("iyz"),
            a("izz"),
        );
        let mut e: Vec<f64> = m.symmetric_eigenvalues().iter().copied().collect();
        e.sort_by(f64::total_cmp);
        let all_zero = m.iter().all(|v| *v == 0.0);
        if all_zero {
            continue;
        }
        if e[0] < 1e-14 {
            out.push(format!("{name}: eigenvalues {e:?} (MuJoCo: >= 1e-14)"));
        } else if e[0] + e[1] < e[2] {
            out.push(format!(
                "{name}: {} + {} < {} (A + B >= C)",
                e[0], e[1], e[2]
            ));
        }
    }
    out
}

/// Every body of the physical solution plausible with the issue's margins, `Solved`,
/// the identified URDF written and acceptable to MuJoCo (but for `skip`: links outside
/// every identified body that the source URDF already has wrong).
fn check_project(project: &Path, name: &str, skip: &[&str]) {
    let out = out_dir(name);
    let o = identify_command(project, Some(&out), false, 2, &()).unwrap();
    let ps = &o.result.physical;
    assert_eq!(ps.status, PhysicalStatus::Solved, "{name}");
    for b in &ps.bodies {
        if b.params.iter().all(|v| *v == 0.0) {
            continue;
        }
        assert!(
            b.implausible().is_none(),
            "{name}: {}: {:?}",
            b.joint,
            b.implausible()
        );
        let [i1, i2, i3] = b.principal_moments;
        // Not a ghost: the record keeps at least a thousandth of the URDF's mass.
        assert!(
            b.params[0] >= PLAUSIBLE_MARGIN * b.nominal[0],
            "{name}: {} mass {} of {}",
            b.joint,
            b.params[0],
            b.nominal[0]
        );
        assert!(i1 >= PLAUSIBLE_MARGIN * i3, "{name}: {}", b.joint);
        assert!(
            i1 + i2 >= (1.0 + PLAUSIBLE_MARGIN) * i3,
            "{name}: {}",
            b.joint
        );
        let e = b.ellipsoid.as_ref().expect("every body has an ellipsoid");
        // Inside, to the solver's tolerance (many bodies sit on their ellipsoid).
        assert!(
            e.com_level <= 1.0 + 1e-9 && e.margin >= -1e-9,
            "{name}: {} level {} margin {}",
            b.joint,
            e.com_level,
            e.margin
        );
        eprintln!(
            "{name} {:<22} mass {:>8.4} (nominal {:>8.4}) moments {:.3e} {:.3e} {:.3e} (nominal {:.3e} {:.3e} {:.3e}) ellipsoid {} margin {:.3}",
            b.joint,
            b.params[0],
            b.nominal[0],
            i1,
            i2,
            i3,
            b.nominal_principal_moments[0],
            b.nominal_principal_moments[1],
            b.nominal_principal_moments[2],
            e.ellipsoid.source.name(),
            e.margin
        );
    }
    let urdf = o
        .files
        .iter()
        .find(|f| f.extension().is_some_and(|x| x == "urdf"))
        .expect("the identified URDF is written");
    let refused = mujoco_refusals(urdf, skip);
    assert!(refused.is_empty(), "{name}: {refused:?}");
    let text = std::fs::read_to_string(urdf).unwrap();
    assert!(text.contains("physical solve Solved"), "{}", &text[..200]);
    // The prior (`auto`): the rule, checked on the priors tried. Accepted: solved on
    // the training part, every body plausible, held-out RMSE within 2% of WLS's; the
    // chosen one is the strongest accepted (largest weight, then largest alpha) whose
    // whole-record solve ended Solved (the stronger accepted ones did not); with none
    // accepted, a warning.
    let w = o.result.physical_weight.as_ref().expect("auto by default");
    let wls = w.wls_held_out_rmse.expect("a held-out part");
    let accepted: Vec<(f64, f64)> = w
        .tried
        .iter()
        .filter(|t| {
            t.status == PhysicalStatus::Solved
                && t.plausible.0 == t.plausible.1
                && t.held_out_rmse <= (1.0 + HELD_OUT_TOLERANCE) * wls
        })
        .map(|t| (t.weight, t.alpha))
        .collect();
    assert!(w.alpha_chosen, "{name}: the project sets no alpha");
    assert_eq!(w.tried.len(), WEIGHT_GRID.len() * ALPHA_GRID.len());
    let chosen = (w.chosen, w.alpha);
    if accepted.is_empty() {
        assert!(w.warning.is_some(), "{name}");
        assert!(o
            .result
            .warnings
            .iter()
            .any(|x| x.starts_with("physical prior: no prior")));
    } else {
        assert!(w.warning.is_none() && accepted.contains(&chosen), "{name}");
        let stronger = accepted.iter().filter(|&&a| a > chosen).count();
        assert!(
            stronger == 0 || w.rule.contains("on the whole record weight"),
            "{name}: {}",
            w.rule
        );
        let t = w
            .tried
            .iter()
            .find(|t| (t.weight, t.alpha) == chosen)
            .unwrap();
        eprintln!(
            "{name}: held-out RMSE {:.4} against WLS's {wls:.4} ({:+.2}%)",
            t.held_out_rmse,
            100.0 * (t.held_out_rmse / wls - 1.0)
        );
    }
    assert_eq!(
        o.summary["physical"]["weight_selection"]["chosen"].as_f64(),
        Some(w.chosen)
    );
    eprintln!("{name}: prior weight {}: {}", w.chosen, w.rule);
    // The summary has every body's report.
    let bodies = o.summary["physical"]["bodies"].as_array().unwrap();
    assert_eq!(bodies.len(), ps.bodies.len());
    assert!(
        bodies[0]["principal_moments"].is_array() && bodies[0]["ellipsoid"]["margin"].is_number()
    );
    std::fs::remove_dir_all(&out).ok();
}

#[test]
fn tx40_identified_bodies_are_plausible() {
    check_project(
        &models().join("staubli_tx40/identification.yaml"),
        "tx40",
        &[],
    );
}

#[test]
fn tiago_identified_bodies_are_plausible() {
    // The two antenna links are fixed to the base (no identified body) and are not
    // physical in the URDF itself (ixy > ixx): MuJoCo refuses the source URDF for them;
    // the identified URDF has them made physical, with a warning and a comment.
    check_project(&models().join("tiago/identification.yaml"), "tiago", &[]);
}

#[test]
fn the_rule_refuses_rods_and_plates() {
    let d = out_dir("rule");
    std::fs::create_dir_all(&d).unwrap();
    let p = d.join("r.urdf");
    std::fs::write(
        &p,
        r#"<robot name="r">
  <link name="ok"><inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
  <link name="rod"><inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="1e-16"/></inertial></link>
  <link name="plate"><inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.5"/></inertial></link>
</robot>"#,
    )
    .unwrap();
    let r = mujoco_refusals(&p, &[]);
    assert_eq!(r.len(), 2, "{r:?}");
    assert!(
        r[0].starts_with("rod") && r[1].starts_with("plate"),
        "{r:?}"
    );
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn a_record_with_still_joints_names_them_and_writes_nothing() {
    let out = out_dir("ur10");
    let e = identify_command(
        &models().join("ur10/identification.yaml"),
        Some(&out),
        false,
        2,
        &(),
    )
    .err()
    .expect("rank deficient")
    .to_string();
    assert_eq!(e.lines().count(), 1, "{e}");
    assert!(
        e.contains("rank 32 of 36")
            && e.contains("joints that never move in the record: shoulder_lift_joint, wrist_1_joint, wrist_3_joint"),
        "{e}"
    );
    assert!(!out.exists(), "nothing is written");
}

/// Every body of the shipped URDFs sits inside its default ellipsoid at most as tightly
/// as a uniform solid filling it (mean level of its mass <= 3/5): the prior's
/// reference is never outside the constraint. Four of the UR10's were outside
/// before the ellipsoids were grown to hold them.
#[test]
fn nominal_bodies_lie_inside_their_ellipsoids() {
    use figaroh_runtime::physical::{body_ellipsoids, collision_points};
    for rel in [
        "ur10/ur10_robot.urdf",
        "staubli_tx40/tx40_mdh_modified.urdf",
        "tiago/tiago_48_schunk.urdf",
    ] {
        let path = models().join(rel);
        let text = std::fs::read_to_string(&path).unwrap();
        let model = figaroh_codegen::Model::from_urdf_file(
            &path,
            &figaroh_codegen::model::LoadOptions {
                mimic: figaroh_codegen::model::MimicPolicy::Independent,
                ..Default::default()
            },
        )
        .unwrap();
        let ells = body_ellipsoids(&model, &collision_points(&text));
        let mut n = 0;
        for (j, e) in model.joints.iter().zip(&ells) {
            let Some(l) = e.mean_level(&j.body.to_params()) else {
                continue;
            };
            assert!(l <= 0.6 + 1e-12, "{rel}: {}: mean level {l}", j.name);
            n += 1;
        }
        assert!(n >= 6, "{rel}: {n} bodies with mass");
    }
}
