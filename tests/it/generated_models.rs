//! The generated code against the `f64` path (same algorithms, `1e-12`) and against
//! Pinocchio (the fixtures, `1e-9`), for every generated robot.

use figaroh_codegen::params::ParamLayout;
use figaroh_runtime::model::{NumericModel, RobotModel};
use figaroh_tests::{matf, scaled_err, se3, vecf, Fixture, Worst};

figaroh_runtime::generated_model!(struct DoublePendulum => figaroh_generated::double_pendulum);
figaroh_runtime::generated_model!(struct Ur10 => figaroh_generated::ur10);
figaroh_runtime::generated_model!(struct Tx40 => figaroh_generated::staubli_tx40);
figaroh_runtime::generated_model!(struct Panda => figaroh_generated::panda);
figaroh_runtime::generated_model!(struct Tiago => figaroh_generated::tiago);
figaroh_runtime::generated_model!(struct Talos => figaroh_generated::talos_full_v2);

/// Per-module functions the trait does not cover.
struct Extra {
    frames: &'static [&'static str],
    frame_placements: fn(&[f64], &mut Vec<[[f64; 4]; 3]>),
    static_cols: &'static [usize],
    static_nominal: &'static [f64],
    static_regressor: fn(&[f64], &mut Vec<f64>),
    kinematic_frame: &'static str,
    kinematic_regressor: fn(&[f64], &mut Vec<f64>),
}

macro_rules! extra {
    ($($m:ident)::+) => {{
        use $($m)::+ as g;
        Extra {
            frames: &g::FRAME_NAMES,
            frame_placements: |q, out| {
                let mut o = [[[0.0; 4]; 3]; g::N_FRAMES];
                g::frame_placements(q.try_into().unwrap(), &mut o);
                *out = o.to_vec();
            },
            static_cols: &g::STATIC_BASE_COLUMNS,
            static_nominal: &g::NOMINAL_STATIC_BASE_PARAMS,
            static_regressor: |q, out| {
                let mut o = [[0.0; g::N_BASE_STATIC]; g::NV];
                g::static_base_regressor(q.try_into().unwrap(), &mut o);
                *out = o.iter().flatten().copied().collect();
            },
            kinematic_frame: g::KINEMATIC_FRAME,
            kinematic_regressor: |q, out| {
                let mut o = [[0.0; g::N_KINEMATIC_PARAMS]; 6];
                g::kinematic_regressor(q.try_into().unwrap(), &mut o);
                *out = o.iter().flatten().copied().collect();
            },
        }
    }};
}

fn models() -> Vec<(&'static str, Box<dyn RobotModel>, Extra)> {
    vec![
        (
            "double_pendulum",
            Box::new(DoublePendulum),
            extra!(figaroh_generated::double_pendulum),
        ),
        ("ur10", Box::new(Ur10), extra!(figaroh_generated::ur10)),
        (
            "staubli_tx40",
            Box::new(Tx40),
            extra!(figaroh_generated::staubli_tx40),
        ),
        ("panda", Box::new(Panda), extra!(figaroh_generated::panda)),
        ("tiago", Box::new(Tiago), extra!(figaroh_generated::tiago)),
        (
            "talos_full_v2",
            Box::new(Talos),
            extra!(figaroh_generated::talos_full_v2),
        ),
    ]
}

#[test]
fn generated_code_matches_pinocchio_and_the_f64_path() {
    for (name, mut gm, ex) in models() {
        let fx = Fixture::load(name);
        let m = &fx.model;
        let layout = ParamLayout::pinocchio(m);
        let mut num = NumericModel::new(m.clone(), layout.clone(), layout.nominal(m, |_, _| 0.0));
        assert_eq!(gm.param_names(), num.param_names(), "{name}");
        assert_eq!(gm.base_columns(), num.base_columns(), "{name}");
        let (nv, np, nb) = (m.nv, gm.n_params(), gm.n_base());
        let vmap = fx.v_map();
        let (mut y_g, mut y_n) = (vec![0.0; nv * np], vec![0.0; nv * np]);
        let (mut b_g, mut b_n) = (vec![0.0; nv * nb], vec![0.0; nv * nb]);
        let (mut t_g, mut t_n) = (vec![0.0; nv], vec![0.0; nv]);
        let nominal = gm.nominal_params();
        let base_nominal = num.base.base_values(&nominal);
        let (mut w_f64, mut w_pin) = (Worst::default(), Worst::default());
        let frames = fx.json["frames"].as_array().unwrap();
        assert_eq!(
            ex.kinematic_frame, fx.json["tip_frame"]["name"],
            "{name}: default kinematic frame"
        );
        for (si, (q, v, a, s)) in fx.states().into_iter().enumerate() {
            gm.regressor(&q, &v, &a, &mut y_g);
            num.regressor(&q, &v, &a, &mut y_n);
            gm.base_regressor(&q, &v, &a, &mut b_g);
            num.base_regressor(&q, &v, &a, &mut b_n);
            gm.torques(&q, &v, &a, &nominal, &mut t_g);
            num.torques(&q, &v, &a, &nominal, &mut t_n);
            for k in 0..y_g.len() {
                w_f64.see(scaled_err(y_g[k], y_n[k]), || {
                    format!("regressor state {si} entry {k}")
                });
            }
            for k in 0..b_g.len() {
                w_f64.see(scaled_err(b_g[k], b_n[k]), || {
                    format!("base regressor state {si} entry {k}")
                });
            }
            for k in 0..nv {
                w_f64.see(scaled_err(t_g[k], t_n[k]), || {
                    format!("torques state {si} row {k}")
                });
            }
            // Against Pinocchio: regressor, torques, base regressor x base parameters,
            // static base regressor x static base parameters, frame placements.
            let y_f = matf(&s["regressor"]);
            let tau_f = vecf(&s["tau"]);
            let g_f = vecf(&s["gravity_torque"]);
            let mut ys = Vec::new();
            (ex.static_regressor)(&q, &mut ys);
            let ns = ex.static_cols.len();
            for r in 0..nv {
                for c in 0..np {
                    w_pin.see(scaled_err(y_g[r * np + c], y_f[vmap[r]][c]), || {
                        format!("regressor state {si} ({r},{c})")
                    });
                }
                w_pin.see(scaled_err(t_g[r], tau_f[vmap[r]]), || {
                    format!("tau state {si} row {r}")
                });
                let tb: f64 = (0..nb).map(|c| b_g[r * nb + c] * base_nominal[c]).sum();
                w_pin.see(scaled_err(tb, tau_f[vmap[r]]), || {
                    format!("base regressor tau state {si} row {r}")
                });
                let tg: f64 = (0..ns).map(|c| ys[r * ns + c] * ex.static_nominal[c]).sum();
                w_pin.see(scaled_err(tg, g_f[vmap[r]]), || {
                    format!("static regressor gravity state {si} row {r}")
                });
            }
            // Kinematic regressor: column blocks are joints (same order as the fixture).
            let mut k = Vec::new();
            (ex.kinematic_regressor)(&q, &mut k);
            let k_f = matf(&s["tip_frame_kinematic_regressor_local"]);
            let nk = k.len() / 6;
            for r in 0..6 {
                for c in 0..nk {
                    w_pin.see((k[r * nk + c] - k_f[r][c]).abs(), || {
                        format!("kinematic regressor state {si} ({r},{c})")
                    });
                }
            }
            let mut pl = Vec::new();
            (ex.frame_placements)(&q, &mut pl);
            for (k, fname) in ex.frames.iter().enumerate() {
                let fi = frames
                    .iter()
                    .position(|f| f["name"] == *fname && f["type"] == "BODY")
                    .unwrap_or_else(|| panic!("{name}: frame {fname}"));
                let want = se3(&s["frame_placements_world"][fi]);
                for r in 0..3 {
                    for c in 0..3 {
                        w_pin.see((pl[k][r][c] - want.rot.0[r][c]).abs(), || {
                            format!("frame {fname} R state {si}")
                        });
                    }
                    w_pin.see((pl[k][r][3] - want.trans.0[r]).abs(), || {
                        format!("frame {fname} t state {si}")
                    });
                }
            }
        }
        eprintln!(
            "{name:>16}: generated vs f64 path {:.1e} ({}), vs Pinocchio {:.1e} ({})",
            w_f64.err, w_f64.at, w_pin.err, w_pin.at
        );
        assert!(w_f64.err < 1e-12, "{name}: {w_f64:?}");
        assert!(w_pin.err < 1e-9, "{name}: {w_pin:?}");
    }
}

/// The controller functions of the modules generated with `--controller` (URDF bodies as
/// constants) against Pinocchio's `rnea`, `computeGeneralizedGravity`, `nonLinearEffects`,
/// `crba`, `computeCoriolisMatrix` and the LOCAL `computeFrameJacobian` of the kinematic
/// (tip) frame, at every fixture state (`1e-9`).
#[test]
fn generated_controller_functions_match_pinocchio() {
    type Calls = (
        fn(&[f64], &[f64], &[f64]) -> Vec<f64>,
        fn(&[f64]) -> Vec<f64>,
        fn(&[f64], &[f64]) -> Vec<f64>,
        fn(&[f64]) -> Vec<f64>,
        fn(&[f64], &[f64]) -> Vec<f64>,
        fn(&[f64]) -> Vec<f64>,
    );
    macro_rules! calls {
        ($($m:ident)::+) => {{
            use $($m)::+ as g;
            let c: Calls = (
                |q, v, a| {
                    let mut o = [0.0; g::NV];
                    g::inverse_dynamics(q.try_into().unwrap(), v.try_into().unwrap(), a.try_into().unwrap(), &mut o);
                    o.to_vec()
                },
                |q| {
                    let mut o = [0.0; g::NV];
                    g::gravity(q.try_into().unwrap(), &mut o);
                    o.to_vec()
                },
                |q, v| {
                    let mut o = [0.0; g::NV];
                    g::nonlinear_effects(q.try_into().unwrap(), v.try_into().unwrap(), &mut o);
                    o.to_vec()
                },
                |q| {
                    let mut o = [[0.0; g::NV]; g::NV];
                    g::mass_matrix(q.try_into().unwrap(), &mut o);
                    o.iter().flatten().copied().collect()
                },
                |q, v| {
                    let mut o = [[0.0; g::NV]; g::NV];
                    g::coriolis_matrix(q.try_into().unwrap(), v.try_into().unwrap(), &mut o);
                    o.iter().flatten().copied().collect()
                },
                |q| {
                    let mut o = [[0.0; g::NV]; 6];
                    g::frame_jacobian(q.try_into().unwrap(), &mut o);
                    o.iter().flatten().copied().collect()
                },
            );
            (c, g::KINEMATIC_FRAME)
        }};
    }
    let modules = [
        ("ur10", calls!(figaroh_generated::ur10)),
        ("staubli_tx40", calls!(figaroh_generated::staubli_tx40)),
        ("panda", calls!(figaroh_generated::panda)),
    ];
    for (name, ((id, grav, nle, mass, cor, jac), frame)) in modules {
        let fx = Fixture::load(name);
        assert_eq!(frame, fx.json["tip_frame"]["name"], "{name}");
        let dynj = fx.dynamics();
        let n = fx.model.nv;
        let vmap = fx.v_map();
        let mut w = Worst::default();
        for (si, ((q, v, a, s), r)) in fx
            .states()
            .into_iter()
            .zip(dynj["states"].as_array().unwrap())
            .enumerate()
        {
            let vec_pairs = [
                ("inverse_dynamics", id(&q, &v, &a), vecf(&s["tau"])),
                ("gravity", grav(&q), vecf(&r["gravity"])),
                (
                    "nonlinear_effects",
                    nle(&q, &v),
                    vecf(&r["nonlinear_effects"]),
                ),
            ];
            for (what, ours, theirs) in vec_pairs {
                for i in 0..n {
                    w.see(scaled_err(ours[i], theirs[vmap[i]]), || {
                        format!("state {si} {what}[{i}]")
                    });
                }
            }
            let (mref, cref) = (matf(&r["mass_matrix"]), matf(&r["coriolis_matrix"]));
            let jref = matf(&r["tip_frame_jacobian_local"]);
            let (mm, cc, jj) = (mass(&q), cor(&q, &v), jac(&q));
            for i in 0..n {
                for j in 0..n {
                    w.see(scaled_err(mm[i * n + j], mref[vmap[i]][vmap[j]]), || {
                        format!("state {si} M({i},{j})")
                    });
                    w.see(scaled_err(cc[i * n + j], cref[vmap[i]][vmap[j]]), || {
                        format!("state {si} C({i},{j})")
                    });
                }
            }
            for row in 0..6 {
                for j in 0..n {
                    w.see(scaled_err(jj[row * n + j], jref[row][vmap[j]]), || {
                        format!("state {si} J({row},{j})")
                    });
                }
            }
        }
        eprintln!(
            "{name}: generated controller functions, worst against Pinocchio {:.1e} ({})",
            w.err, w.at
        );
        assert!(w.err < 1e-9, "{name}: {w:?}");
    }
}
