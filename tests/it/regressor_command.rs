//! `figaroh regressor` fed a fixture file gives back Pinocchio's numbers, field by field.

use figaroh_runtime::commands::regressor::regressor_report;
use figaroh_tests::{fixture_dir, fixture_names, matf, scaled_err, vecf, Fixture};

#[test]
fn every_fixture_round_trips_through_the_regressor_command() {
    for name in fixture_names() {
        let fx = Fixture::load(&name);
        let out = regressor_report(&fx.model, &fixture_dir().join(format!("{name}.json"))).unwrap();
        assert_eq!(out["param_names"], fx.json["param_names"], "{name}");
        assert_eq!(
            out["base_parameters"]["rank"], fx.json["base_parameters"]["rank"],
            "{name}"
        );
        // Joint names and sizes as the fixture's (same order: Pinocchio's).
        for (o, f) in out["joints"]
            .as_array()
            .unwrap()
            .iter()
            .zip(fx.json["joints"].as_array().unwrap())
        {
            assert_eq!(o["name"], f["name"]);
            assert_eq!(o["nv"], f["nv"]);
        }
        let mut worst: f64 = 0.0;
        for (o, f) in out["states"]
            .as_array()
            .unwrap()
            .iter()
            .zip(fx.json["states"].as_array().unwrap())
        {
            for (a, b) in vecf(&o["tau"]).iter().zip(vecf(&f["tau"])) {
                worst = worst.max(scaled_err(*a, b));
            }
            for (ra, rb) in matf(&o["regressor"]).iter().zip(matf(&f["regressor"])) {
                for (a, b) in ra.iter().zip(rb) {
                    worst = worst.max(scaled_err(*a, b));
                }
            }
        }
        assert!(worst < 1e-9, "{name}: {worst}");
    }
}

#[test]
fn joints_are_matched_by_name_whatever_the_file_order() {
    let fx = Fixture::load("tiago");
    let mut doc = fx.json.clone();
    // Reverse the joints and permute q, v, a accordingly (idx fields removed: the
    // reader then takes the file order, with our nq per joint).
    let joints = fx.joints();
    let order: Vec<usize> = (0..joints.len()).rev().collect();
    let new_joints: Vec<serde_json::Value> = order
        .iter()
        .map(|&k| serde_json::json!({"name": joints[k].0}))
        .collect();
    doc["joints"] = serde_json::Value::Array(new_joints);
    for s in doc["states"].as_array_mut().unwrap() {
        for (field, qv) in [("q", true), ("v", false), ("a", false)] {
            let x = vecf(&s[field]);
            let mut y = Vec::new();
            for &k in &order {
                let (_, iq, nq, iv, nv) = &joints[k];
                if qv {
                    y.extend_from_slice(&x[*iq..iq + nq]);
                } else {
                    y.extend_from_slice(&x[*iv..iv + nv]);
                }
            }
            s[field] = serde_json::json!(y);
        }
    }
    let dir = std::env::temp_dir().join(format!("figaroh-perm-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("tiago_reversed.json");
    std::fs::write(&p, serde_json::to_string(&doc).unwrap()).unwrap();
    let out = regressor_report(&fx.model, &p).unwrap();
    for (o, f) in out["states"]
        .as_array()
        .unwrap()
        .iter()
        .zip(fx.json["states"].as_array().unwrap())
    {
        for (a, b) in vecf(&o["tau"]).iter().zip(vecf(&f["tau"])) {
            assert!(scaled_err(*a, b) < 1e-9);
        }
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// `figaroh regressor --dynamics`: the mass matrix, gravity, nonlinear effects, Coriolis
/// matrix, forward dynamics and last frame's Jacobian of every state, as Pinocchio's
/// (`tests/fixtures/dynamics/`), and the forward dynamics of the state's own torques
/// gives its accelerations back.
#[test]
fn dynamics_fields_match_pinocchio() {
    use figaroh_runtime::commands::regressor::regressor_report_with;
    for name in ["ur10", "talos_full_v2", "panda"] {
        let fx = Fixture::load(name);
        let out =
            regressor_report_with(&fx.model, &fixture_dir().join(format!("{name}.json")), true)
                .unwrap();
        let refs = fx.dynamics();
        let vmap = fx.v_map();
        // Our last frame is Pinocchio's (same order of frames).
        assert_eq!(out["frame_jacobian_frame"], fx.json["last_frame"]["name"]);
        for (s, r) in out["states"]
            .as_array()
            .unwrap()
            .iter()
            .zip(refs["states"].as_array().unwrap())
        {
            let (m, mr) = (matf(&s["mass_matrix"]), matf(&r["mass_matrix"]));
            let (g, gr) = (vecf(&s["gravity"]), vecf(&r["gravity"]));
            let (h, hr) = (vecf(&s["nonlinear_effects"]), vecf(&r["nonlinear_effects"]));
            let (acc, a) = (vecf(&s["aba"]), vecf(&s["a"]));
            let (c, cr) = (matf(&s["coriolis_matrix"]), matf(&r["coriolis_matrix"]));
            let (jac, jr) = (
                matf(&s["frame_jacobian"]),
                matf(&r["last_frame_jacobian_local"]),
            );
            for i in 0..fx.model.nv {
                for row in 0..6 {
                    assert!(scaled_err(jac[row][i], jr[row][vmap[i]]) < 1e-9, "{name} J");
                }
                for j in 0..fx.model.nv {
                    assert!(scaled_err(m[i][j], mr[vmap[i]][vmap[j]]) < 1e-9, "{name} M");
                    assert!(scaled_err(c[i][j], cr[vmap[i]][vmap[j]]) < 1e-9, "{name} C");
                }
                assert!(scaled_err(g[i], gr[vmap[i]]) < 1e-9, "{name} g");
                assert!(scaled_err(h[i], hr[vmap[i]]) < 1e-9, "{name} h");
                assert!(
                    scaled_err(acc[i], a[i]) < 1e-8,
                    "{name} aba {} vs {}",
                    acc[i],
                    a[i]
                );
            }
        }
    }
}
