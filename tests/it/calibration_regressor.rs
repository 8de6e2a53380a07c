//! The kinematic (calibration) regressor against Pinocchio 4.1.0's
//! `computeFrameKinematicRegressor(..., LOCAL)` (fixtures) and against finite
//! differences of our own forward kinematics with perturbed joint placements.

use figaroh_codegen::algo::{
    forward_kinematics, frame_kinematic_regressor, frame_placement,
    relative_kinematic_regressor_into, Workspace,
};
use figaroh_codegen::model::Model;
use figaroh_codegen::spatial::{Mat3, Se3, Vec3};
use figaroh_tests::{fixture_names, matf, Fixture, Worst};

#[test]
fn kinematic_regressor_matches_pinocchio_for_every_fixture() {
    let names = fixture_names();
    assert!(names.len() >= 6);
    for n in names {
        let fx = Fixture::load(&n);
        let m = &fx.model;
        let tip = fx.frame(fx.json["tip_frame"]["index"].as_u64().unwrap() as usize);
        // Column block of each of our joints in the fixture's layout.
        let block: Vec<usize> = m
            .joints
            .iter()
            .map(|j| {
                fx.json["joints"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .position(|jf| jf["name"] == j.name.as_str())
                    .unwrap()
            })
            .collect();
        let ncols = 6 * m.joints.len();
        let mut ws = Workspace::<f64>::new(m);
        let mut worst = Worst::default();
        for (si, (q, _, _, s)) in fx.states().iter().enumerate() {
            forward_kinematics(m, &mut ws, q);
            let k = frame_kinematic_regressor(m, &ws, tip);
            let kf = matf(&s["tip_frame_kinematic_regressor_local"]);
            assert_eq!(kf.len(), 6);
            assert_eq!(kf[0].len(), ncols, "{n}");
            for r in 0..6 {
                for (j, &b) in block.iter().enumerate() {
                    for c in 0..6 {
                        let got = k[r * ncols + 6 * j + c];
                        let want = kf[r][6 * b + c];
                        worst.see((got - want).abs(), || format!("state {si} ({r},{j},{c})"));
                    }
                }
            }
        }
        println!(
            "{n}: worst |K - K_pinocchio| = {:.2e} at {}",
            worst.err, worst.at
        );
        assert!(worst.err < 1e-12, "{n}: {worst:?}");
    }
}

/// `exp6([v; w])` (Pinocchio's convention: `v` is the linear part of the twist).
fn exp6(x: [f64; 6]) -> Se3<f64> {
    let w = Vec3([x[3], x[4], x[5]]);
    let v = Vec3([x[0], x[1], x[2]]);
    let th = w.dot(&w).sqrt();
    let k = |w: &Vec3<f64>| {
        Mat3([
            [0.0, -w.0[2], w.0[1]],
            [w.0[2], 0.0, -w.0[0]],
            [-w.0[1], w.0[0], 0.0],
        ])
    };
    let wx = k(&w);
    let wx2 = wx * wx;
    let (a, b, c) = if th < 1e-8 {
        (1.0, 0.5, 1.0 / 6.0)
    } else {
        (
            th.sin() / th,
            (1.0 - th.cos()) / (th * th),
            (th - th.sin()) / (th * th * th),
        )
    };
    let add = |p: Mat3<f64>, q: Mat3<f64>, s: f64, t: f64| {
        let mut o = [[0.0; 3]; 3];
        for i in 0..3 {
            for j in 0..3 {
                o[i][j] = s * p.0[i][j] + t * q.0[i][j] + if i == j { 1.0 } else { 0.0 };
            }
        }
        Mat3(o)
    };
    let rot = add(wx, wx2, a, b);
    let vmat = add(wx, wx2, b, c);
    Se3 {
        rot,
        trans: vmat.mul_vec(&v),
    }
}

/// `log6` to first order is enough for a central difference of a small step: use the
/// exact SO(3) log for the rotation and `V^-1 t` for the translation.
fn log6(m: &Se3<f64>) -> [f64; 6] {
    let r = &m.rot.0;
    let tr = r[0][0] + r[1][1] + r[2][2];
    let th = ((tr - 1.0) / 2.0).clamp(-1.0, 1.0).acos();
    let s = if th < 1e-10 {
        0.5
    } else {
        th / (2.0 * th.sin())
    };
    let w = [
        s * (r[2][1] - r[1][2]),
        s * (r[0][2] - r[2][0]),
        s * (r[1][0] - r[0][1]),
    ];
    // For the tiny steps used here V^-1 = I - [w]x / 2 + O(|w|^2).
    let t = m.trans.0;
    let wxt = [
        w[1] * t[2] - w[2] * t[1],
        w[2] * t[0] - w[0] * t[2],
        w[0] * t[1] - w[1] * t[0],
    ];
    [
        t[0] - 0.5 * wxt[0],
        t[1] - 0.5 * wxt[1],
        t[2] - 0.5 * wxt[2],
        w[0],
        w[1],
        w[2],
    ]
}

fn relative(model: &Model, base: Option<usize>, tip: usize, q: &[f64]) -> Se3<f64> {
    let mut ws = Workspace::<f64>::new(model);
    forward_kinematics(model, &mut ws, q);
    let t = frame_placement(model, &ws, tip);
    match base {
        Some(b) => frame_placement(model, &ws, b).inverse() * t,
        None => t,
    }
}

/// Central differences of `log6(M^-1 M(placement[j] exp6(h e_k)))`, for a tip frame in
/// the world and for a frame relative to a frame on another branch (TIAGo: the hand in
/// the head camera's frame), against the analytic regressor.
#[test]
fn kinematic_regressor_matches_finite_differences_also_between_two_frames() {
    for (name, base, tip) in [
        ("ur10", None, "tool0"),
        ("tiago", Some("xtion_rgb_optical_frame"), "arm_tool_link"),
        (
            "talos_full_v2",
            Some("torso_2_link"),
            "gripper_left_base_link",
        ),
    ] {
        let fx = Fixture::load(name);
        let m = &fx.model;
        let tip = m.frame_index(tip).unwrap();
        let base = base.map(|b| m.frame_index(b).unwrap_or_else(|| panic!("{b}")));
        let (q, _, _, _) = &fx.states()[0];
        let mut ws = Workspace::<f64>::new(m);
        forward_kinematics(m, &mut ws, q);
        let ncols = 6 * m.joints.len();
        let mut k = vec![0.0; 6 * ncols];
        relative_kinematic_regressor_into(m, &ws, base, tip, &mut k);
        let m0 = relative(m, base, tip, q);
        let h = 1e-6;
        let mut worst = Worst::default();
        let mut nonzero = 0;
        for j in 0..m.joints.len() {
            for c in 0..6 {
                let mut d = [[0.0; 6]; 2];
                for (si, sgn) in [1.0, -1.0].iter().enumerate() {
                    let mut mp = m.clone();
                    let mut x = [0.0; 6];
                    x[c] = sgn * h;
                    mp.joints[j].placement = mp.joints[j].placement * exp6(x);
                    d[si] = log6(&(m0.inverse() * relative(&mp, base, tip, q)));
                }
                for r in 0..6 {
                    let fd = (d[0][r] - d[1][r]) / (2.0 * h);
                    let an = k[r * ncols + 6 * j + c];
                    if an.abs() > 1e-9 {
                        nonzero += 1;
                    }
                    worst.see((fd - an).abs(), || format!("joint {j} col {c} row {r}"));
                }
            }
        }
        println!("{name}: worst |K - FD| = {:.2e} at {}", worst.err, worst.at);
        assert!(nonzero > 30, "{name}: regressor nearly empty");
        // Central differences with h = 1e-6: truncation ~h^2, round-off ~1e-16/h.
        assert!(worst.err < 1e-8, "{name}: {worst:?}");
    }
}
