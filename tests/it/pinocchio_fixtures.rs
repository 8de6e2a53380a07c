//! Our `f64` path against Pinocchio 4.1.0, for every robot in `fixtures/`.
//!
//! Tolerance: `1e-9` on [`scaled_err`]: absolute for values up to 1, relative above
//! (TALOS torques reach hundreds of N m, where 1e-9 absolute is below f64 round-off
//! of the sums involved). Each test prints the worst error per robot.

use figaroh_codegen::algo::{
    forward_kinematics, frame_placement, joint_torque_regressor, joint_torque_regressor_pass_into,
    rnea, rnea_into, ForwardPass, Workspace,
};
use figaroh_codegen::base_params::{BaseParamOptions, BaseParams};
use figaroh_codegen::model::FrameKind;
use figaroh_codegen::params::{NameStyle, ParamLayout};
use figaroh_tests::{fixture_names, matf, scaled_err, se3, se3_diff, vecf, Fixture, Worst};

const TOL: f64 = 1e-9;

fn each_fixture(f: impl Fn(&Fixture)) {
    let names = fixture_names();
    assert!(names.len() >= 6, "fixtures missing: {names:?}");
    for n in names {
        f(&Fixture::load(&n));
    }
}

#[test]
fn joints_are_in_pinocchio_order_with_the_same_placements() {
    each_fixture(|fx| {
        let m = &fx.model;
        let js = fx.json["joints"].as_array().unwrap();
        assert_eq!(m.joints.len(), js.len(), "{}", fx.name);
        assert_eq!(m.nq, fx.json["nq"].as_u64().unwrap() as usize);
        assert_eq!(m.nv, fx.json["nv"].as_u64().unwrap() as usize);
        let mut worst = Worst::default();
        for (j, jf) in m.joints.iter().zip(js) {
            assert_eq!(
                j.name,
                jf["name"].as_str().unwrap(),
                "{}: joint order",
                fx.name
            );
            let parent = jf["parent"].as_u64().unwrap() as usize;
            assert_eq!(
                j.parent.map(|p| p + 1).unwrap_or(0),
                parent,
                "{}: parent of {}",
                fx.name,
                j.name
            );
            assert_eq!(j.idx_q, jf["idx_q"].as_u64().unwrap() as usize);
            assert_eq!(j.idx_v, jf["idx_v"].as_u64().unwrap() as usize);
            worst.see(
                se3_diff(&j.placement, &se3(&jf["placement_in_parent"])),
                || j.name.clone(),
            );
            let sub = matf(&jf["motion_subspace_at_q0"]);
            for d in 0..j.nv() {
                let col = j.kind.subspace_column(d).to_array();
                for r in 0..6 {
                    assert_eq!(col[r], sub[r][d], "{}: S of {}", fx.name, j.name);
                }
            }
            // Limits as Pinocchio reads them.
            let lo = vecf(&fx.json["lower_position_limit"]);
            let hi = vecf(&fx.json["upper_position_limit"]);
            let vel = vecf(&fx.json["velocity_limit"]);
            let eff = vecf(&fx.json["effort_limit"]);
            for k in 0..j.nq() {
                assert_eq!(
                    j.limits.lower[k],
                    lo[j.idx_q + k],
                    "{}: lower limit of {}",
                    fx.name,
                    j.name
                );
                assert_eq!(
                    j.limits.upper[k],
                    hi[j.idx_q + k],
                    "{}: upper limit of {}",
                    fx.name,
                    j.name
                );
            }
            for k in 0..j.nv() {
                assert_eq!(j.limits.velocity[k], vel[j.idx_v + k]);
                assert_eq!(j.limits.effort[k], eff[j.idx_v + k]);
            }
        }
        eprintln!(
            "{:>16}: placements max err {:.1e} ({})",
            fx.name, worst.err, worst.at
        );
        assert!(worst.err < TOL);
    });
}

#[test]
fn merged_body_parameters_match() {
    each_fixture(|fx| {
        let ours = fx.model.std_params();
        let want = vecf(&fx.json["params"]);
        let names = ParamLayout::pinocchio(&fx.model).names(&fx.model, NameStyle::Pinocchio);
        let want_names: Vec<String> = fx.json["param_names"]
            .as_array()
            .unwrap()
            .iter()
            .map(|s| s.as_str().unwrap().to_string())
            .collect();
        assert_eq!(names, want_names, "{}: param names", fx.name);
        let mut worst = Worst::default();
        for k in 0..want.len() {
            worst.see(scaled_err(ours[k], want[k]), || names[k].clone());
        }
        eprintln!(
            "{:>16}: params max err {:.1e} ({})",
            fx.name, worst.err, worst.at
        );
        assert!(worst.err < TOL, "{}: {:?}", fx.name, worst);
        let tm = fx.json["total_mass"].as_f64().unwrap();
        assert!(scaled_err(fx.model.total_mass(), tm) < TOL);
    });
}

#[test]
fn torques_regressors_and_placements_match() {
    each_fixture(|fx| {
        let m = &fx.model;
        let params = m.std_params();
        let vmap = fx.v_map();
        let mut ws = Workspace::<f64>::new(m);
        let (mut wt, mut wy, mut wyc, mut wg, mut wj, mut wf) = (
            Worst::default(),
            Worst::default(),
            Worst::default(),
            Worst::default(),
            Worst::default(),
            Worst::default(),
        );
        let frames = fx.json["frames"].as_array().unwrap();
        for (si, (q, v, a, s)) in fx.states().into_iter().enumerate() {
            let tau = rnea(m, &mut ws, &params, &q, &v, &a);
            let tau_f = vecf(&s["tau"]);
            let y = joint_torque_regressor(m, &mut ws, &q, &v, &a);
            let y_f = matf(&s["regressor"]);
            let ncols = 10 * m.n_bodies();
            // The classical forward pass (what the compiler traces `base_regressor` with).
            let mut yc = vec![f64::NAN; m.nv * ncols];
            let g0 = figaroh_codegen::algo::GRAVITY;
            joint_torque_regressor_pass_into(
                m,
                &mut ws,
                &q,
                &v,
                &a,
                g0,
                ForwardPass::Classical,
                &mut yc,
            );
            for r in 0..m.nv {
                wt.see(scaled_err(tau[r], tau_f[vmap[r]]), || {
                    format!("state {si} row {r}")
                });
                for c in 0..ncols {
                    wy.see(scaled_err(y[r * ncols + c], y_f[vmap[r]][c]), || {
                        format!("state {si} ({r},{c})")
                    });
                    wyc.see(scaled_err(yc[r * ncols + c], y_f[vmap[r]][c]), || {
                        format!("state {si} ({r},{c})")
                    });
                }
            }
            let zeros = vec![0.0; m.nv];
            let mut g = vec![0.0; m.nv];
            rnea_into(
                m,
                &mut ws,
                &params,
                &q,
                &zeros,
                &zeros,
                figaroh_codegen::algo::GRAVITY,
                &mut g,
            );
            let g_f = vecf(&s["gravity_torque"]);
            for r in 0..m.nv {
                wg.see(scaled_err(g[r], g_f[vmap[r]]), || {
                    format!("state {si} row {r}")
                });
            }
            forward_kinematics(m, &mut ws, &q);
            for (j, p) in s["joint_placements_world"]
                .as_array()
                .unwrap()
                .iter()
                .enumerate()
            {
                let name = fx.json["joints"][j]["name"].as_str().unwrap();
                let ours = m.joint_index(name).unwrap();
                wj.see(se3_diff(&ws.o_m_i[ours], &se3(p)), || {
                    format!("state {si} {name}")
                });
            }
            for (k, p) in s["frame_placements_world"]
                .as_array()
                .unwrap()
                .iter()
                .enumerate()
            {
                let name = frames[k]["name"].as_str().unwrap();
                let kind = match frames[k]["type"].as_str().unwrap() {
                    "BODY" => FrameKind::Body,
                    "JOINT" => FrameKind::Joint,
                    _ => FrameKind::FixedJoint,
                };
                let ours = m
                    .frames
                    .iter()
                    .position(|f| f.name == name && f.kind == kind)
                    .unwrap_or_else(|| panic!("{}: frame {name} {kind:?}", fx.name));
                wf.see(se3_diff(&frame_placement(m, &ws, ours), &se3(p)), || {
                    format!("state {si} {name}")
                });
            }
        }
        eprintln!(
            "{:>16}: tau {:.1e}, regressor {:.1e} (classical pass {:.1e}), gravity {:.1e}, joint placements {:.1e}, frames {:.1e} ({} frames)",
            fx.name,
            wt.err,
            wy.err,
            wyc.err,
            wg.err,
            wj.err,
            wf.err,
            frames.len()
        );
        for (what, w) in [
            ("tau", &wt),
            ("regressor", &wy),
            ("regressor, classical pass", &wyc),
            ("gravity", &wg),
            ("joints", &wj),
            ("frames", &wf),
        ] {
            assert!(w.err < TOL, "{}: {what} {:?}", fx.name, w);
        }
        assert_eq!(m.frames.len(), frames.len(), "{}: frame count", fx.name);
    });
}

#[test]
fn base_parameter_count_equals_the_fixture_rank() {
    each_fixture(|fx| {
        let layout = ParamLayout::pinocchio(&fx.model);
        let b = BaseParams::compute(&fx.model, &layout, &BaseParamOptions::default());
        let want = fx.json["base_parameters"]["rank"].as_u64().unwrap() as usize;
        eprintln!(
            "{:>16}: base parameters {} (pivoted QR {}), fixture rank {want}; {} structurally zero columns",
            fx.name,
            b.rank,
            b.rank_pivoted,
            b.zero_columns.len()
        );
        assert_eq!(b.rank, want, "{}", fx.name);
        assert_eq!(b.rank_pivoted, want, "{}", fx.name);
        // Identity W_b phi_b == W phi on the fixture's own states (independent data).
        let phi = fx.model.std_params();
        let pb = b.base_values(&phi);
        let ncols = layout.len();
        let mut worst = Worst::default();
        for (si, (_, _, _, s)) in fx.states().into_iter().enumerate() {
            let y = matf(&s["regressor"]);
            let tau = vecf(&s["tau"]);
            for r in 0..fx.model.nv {
                let base: f64 = b
                    .independent
                    .iter()
                    .zip(&pb)
                    .map(|(&c, p)| y[r][c] * p)
                    .sum();
                worst.see(scaled_err(base, tau[r]), || format!("state {si} row {r}"));
            }
            assert_eq!(y[0].len(), ncols);
        }
        eprintln!(
            "{:>16}: W_b phi_b vs Pinocchio tau {:.1e}",
            fx.name, worst.err
        );
        assert!(worst.err < 1e-7, "{}: {:?}", fx.name, worst);
    });
}
