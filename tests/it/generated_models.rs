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

/// A function of `(q, v, a)` into a dense row-major matrix.
type StateFn = fn(&[f64], &[f64], &[f64], &mut Vec<f64>);

/// Per-module functions the trait does not cover.
struct Extra {
    frames: &'static [&'static str],
    frame_placements: fn(&[f64], &mut Vec<[[f64; 4]; 3]>),
    static_cols: &'static [usize],
    static_nominal: &'static [f64],
    static_regressor: fn(&[f64], &mut Vec<f64>),
    kinematic_frame: &'static str,
    kinematic_regressor: fn(&[f64], &mut Vec<f64>),
    /// `regressor_nonzeros` scattered by `REGRESSOR_NZ` into a dense `nv x n_params`.
    sparse_regressor: StateFn,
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
            sparse_regressor: |q, v, a, out| {
                let mut nz = vec![0.0; g::REGRESSOR_NNZ];
                g::regressor_nonzeros(
                    q.try_into().unwrap(),
                    v.try_into().unwrap(),
                    a.try_into().unwrap(),
                    (&mut nz[..]).try_into().unwrap(),
                );
                *out = vec![0.0; g::NV * g::N_PARAMS];
                for (k, &(r, c)) in g::REGRESSOR_NZ.iter().enumerate() {
                    out[r * g::N_PARAMS + c] = nz[k];
                }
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
            // Every entry written, the structural zeros included (`out` is not cleared
            // by the caller).
            y_g.fill(f64::NAN);
            gm.regressor(&q, &v, &a, &mut y_g);
            if let Some(k) = y_g.iter().position(|x| x.is_nan()) {
                panic!("{name}: regressor entry {k} not written at state {si}");
            }
            num.regressor(&q, &v, &a, &mut y_n);
            // The sparse form: bitwise the dense one, zero off its pattern.
            let mut y_s = Vec::new();
            (ex.sparse_regressor)(&q, &v, &a, &mut y_s);
            for k in 0..y_g.len() {
                assert_eq!(
                    y_s[k].to_bits(),
                    y_g[k].to_bits(),
                    "{name}: regressor_nonzeros at state {si}, entry {k} ({} x {})",
                    k / np,
                    k % np
                );
            }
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
/// (tip) frame, at every fixture state (`1e-9`), every output entry written.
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
    // Outputs start as NaN: an entry a function leaves unwritten fails the comparison.
    macro_rules! calls {
        ($($m:ident)::+) => {{
            use $($m)::+ as g;
            let c: Calls = (
                |q, v, a| {
                    let mut o = [f64::NAN; g::NV];
                    g::inverse_dynamics(q.try_into().unwrap(), v.try_into().unwrap(), a.try_into().unwrap(), &mut o);
                    o.to_vec()
                },
                |q| {
                    let mut o = [f64::NAN; g::NV];
                    g::gravity(q.try_into().unwrap(), &mut o);
                    o.to_vec()
                },
                |q, v| {
                    let mut o = [f64::NAN; g::NV];
                    g::nonlinear_effects(q.try_into().unwrap(), v.try_into().unwrap(), &mut o);
                    o.to_vec()
                },
                |q| {
                    let mut o = [[f64::NAN; g::NV]; g::NV];
                    g::mass_matrix(q.try_into().unwrap(), &mut o);
                    o.iter().flatten().copied().collect()
                },
                |q, v| {
                    let mut o = [[f64::NAN; g::NV]; g::NV];
                    g::coriolis_matrix(q.try_into().unwrap(), v.try_into().unwrap(), &mut o);
                    o.iter().flatten().copied().collect()
                },
                |q| {
                    let mut o = [[f64::NAN; g::NV]; 6];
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
        ("tiago", calls!(figaroh_generated::tiago)),
        ("talos_full_v2", calls!(figaroh_generated::talos_full_v2)),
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

/// The module generated from the shipped TX40 identification (`staubli_tx40_identified`,
/// `figaroh-codegen --parameters models/staubli_tx40/results/parameters.yaml`): the
/// shipped file is what `figaroh identify` gives on the shipped project today (its base
/// values equal this run's to 1e-9), the module's `inverse_dynamics` is that
/// identification's estimate `Y_b(q, v, a) beta` (the f64 path's base regressor times the
/// fitted values, coupled wrist, friction and offsets included) to 1e-9, and its `mass_matrix`,
/// `gravity` and `nonlinear_effects` are the identification's Newton-Euler torques with the
/// physically consistent standard parameters (`M e_j = tau(q, 0, e_j) - tau(q, 0, 0)` without
/// gravity: rotor inertias and the wrist's coupling through the layout's own columns).
#[test]
fn identified_tx40_module_reproduces_identify() {
    use figaroh_codegen::params::{regressor_into, torques_into, RegressorWorkspace};
    use figaroh_codegen::sampling::{random_configuration, random_vector, Rng};
    use figaroh_generated::staubli_tx40_identified as g;
    use figaroh_runtime::identification::{identify, IdentificationConfig};
    let dir = figaroh_tests::models_dir().join("staubli_tx40");
    let cfg = IdentificationConfig::load(&dir.join("identification.yaml")).unwrap();
    let r = identify(&cfg, 2, &()).unwrap();
    let (m, fit) = (&r.model, r.fit());
    let doc: serde_yaml::Value = serde_yaml::from_str(
        &std::fs::read_to_string(dir.join("results/parameters.yaml")).unwrap(),
    )
    .unwrap();
    let base = doc["base_parameters"].as_sequence().unwrap();
    assert_eq!(base.len(), m.n_base());
    for (i, b) in base.iter().enumerate() {
        assert_eq!(b["name"].as_str().unwrap(), m.base_name(i));
        let x = b["value"].as_f64().unwrap();
        assert!(
            scaled_err(x, fit.phi[i]) < 1e-9,
            "{}: shipped {x}, identify {}",
            m.base_name(i),
            fit.phi[i]
        );
    }
    let std: Vec<f64> = doc["standard_parameters"]["parameters"]
        .as_sequence()
        .unwrap()
        .iter()
        .map(|p| p["value"].as_f64().unwrap())
        .collect();
    let (model, layout) = (&m.model, &m.layout);
    let (n, np) = (model.nv, layout.len());
    assert_eq!((n, np), (g::NV, std.len()));
    let mut rws = RegressorWorkspace::<f64>::new(model);
    let mut rng = Rng::new(17);
    let (mut wid, mut wm, mut wgh) = (Worst::default(), Worst::default(), Worst::default());
    let tau =
        |rws: &mut RegressorWorkspace<f64>, q: &[f64], v: &[f64], a: &[f64], grav: [f64; 3]| {
            let mut t = vec![0.0; n];
            torques_into(model, layout, rws, &std, q, v, a, grav, &mut t);
            t
        };
    let z = vec![0.0; n];
    for s in 0..64 {
        let q = random_configuration(model, &mut rng);
        let (v, a) = (
            random_vector(n, 2.0, &mut rng),
            random_vector(n, 2.0, &mut rng),
        );
        let mut y = vec![0.0; n * np];
        regressor_into(
            model,
            layout,
            &mut rws,
            &q,
            &v,
            &a,
            [0.0, 0.0, -9.81],
            &mut y,
        );
        let mut ours = [0.0; g::NV];
        g::inverse_dynamics(
            q.as_slice().try_into().unwrap(),
            v.as_slice().try_into().unwrap(),
            a.as_slice().try_into().unwrap(),
            &mut ours,
        );
        for row in 0..n {
            let est: f64 = m
                .base
                .independent
                .iter()
                .zip(&fit.phi)
                .map(|(&c, b)| y[row * np + c] * b)
                .sum();
            wid.see(scaled_err(ours[row], est), || {
                format!("state {s} tau[{row}]")
            });
        }
        let mut mm = [[0.0; g::NV]; g::NV];
        g::mass_matrix(q.as_slice().try_into().unwrap(), &mut mm);
        let t0 = tau(&mut rws, &q, &z, &z, [0.0; 3]);
        for j in 0..n {
            let mut e = z.clone();
            e[j] = 1.0;
            let tj = tau(&mut rws, &q, &z, &e, [0.0; 3]);
            for i in 0..n {
                wm.see(scaled_err(mm[i][j], tj[i] - t0[i]), || {
                    format!("state {s} M({i},{j})")
                });
            }
        }
        let (mut gg, mut hh) = ([0.0; g::NV], [0.0; g::NV]);
        g::gravity(q.as_slice().try_into().unwrap(), &mut gg);
        g::nonlinear_effects(
            q.as_slice().try_into().unwrap(),
            v.as_slice().try_into().unwrap(),
            &mut hh,
        );
        let (gref, href) = (
            tau(&mut rws, &q, &z, &z, [0.0, 0.0, -9.81]),
            tau(&mut rws, &q, &v, &z, [0.0, 0.0, -9.81]),
        );
        for i in 0..n {
            wgh.see(scaled_err(gg[i], gref[i]), || format!("state {s} g[{i}]"));
            wgh.see(scaled_err(hh[i], href[i]), || format!("state {s} h[{i}]"));
        }
    }
    eprintln!(
        "staubli_tx40_identified: inverse_dynamics vs identify's Y_b beta {:.1e}, M {:.1e}, g and h {:.1e}",
        wid.err, wm.err, wgh.err
    );
    assert!(
        wid.err < 1e-9 && wm.err < 1e-9 && wgh.err < 1e-9,
        "{wid:?} {wm:?} {wgh:?}"
    );
}

/// `--parameters` refuses, naming the file and what was expected: another robot's
/// results, a fit that did not solve, columns of another layout, a missing file.
#[test]
fn parameters_file_errors_name_the_file() {
    use figaroh_codegen::Config;
    let models = figaroh_tests::models_dir();
    let shipped = models.join("staubli_tx40/results/parameters.yaml");
    let tx40 = models.join("staubli_tx40/tx40_mdh_modified.urdf");
    let text = std::fs::read_to_string(&shipped).unwrap();
    let dir = std::env::temp_dir().join(format!("figaroh-params-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let write = |name: &str, t: &str| {
        let p = dir.join(name);
        std::fs::write(&p, t).unwrap();
        p
    };
    let err = |urdf: &std::path::Path, p: &std::path::Path| {
        Config::new()
            .urdf(urdf)
            .parameters(p)
            .generate()
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default()
    };
    let e = err(&models.join("ur10/ur10_robot.urdf"), &shipped);
    assert!(
        e.contains("parameters.yaml") && e.contains("robot: staubli_tx40"),
        "{e}"
    );
    let p = write(
        "almost.yaml",
        &text.replace("\nstatus: solved", "\nstatus: almost solved"),
    );
    let e = err(&tx40, &p);
    assert!(
        e.contains("almost.yaml") && e.contains("did not solve"),
        "{e}"
    );
    let p = write(
        "columns.yaml",
        &text.replacen("name: Iam6", "name: Iam5", 1),
    );
    let e = err(&tx40, &p);
    assert!(e.contains("columns.yaml") && e.contains("column"), "{e}");
    let e = err(&tx40, &dir.join("none.yaml"));
    assert!(e.contains("none.yaml"), "{e}");
    std::fs::remove_dir_all(&dir).ok();
}

/// The generated `slotine_li_regressor` (and its base columns) against Pinocchio: `Y(q, v,
/// v_r, a_r) * NOMINAL_PARAMS = M a_r + C v_r + g` with the fixture's `crba`,
/// `computeCoriolisMatrix` and `computeGeneralizedGravity`; `Y_b * NOMINAL_BASE_PARAMS` the
/// same; and `Y(q, v, v, a)` is the module's `regressor`.
#[test]
fn generated_slotine_li_regressor_matches_pinocchio() {
    use figaroh_codegen::sampling::{random_vector, Rng};
    macro_rules! check {
        ($name:expr, $($m:ident)::+) => {{
            use $($m)::+ as g;
            let fx = Fixture::load($name);
            let dynj = fx.dynamics();
            let vmap = fx.v_map();
            let n = g::NV;
            let mut rng = Rng::new(9);
            let mut w = Worst::default();
            for (si, ((q, v, a, _), r)) in fx.states().into_iter().zip(dynj["states"].as_array().unwrap()).enumerate() {
                let (vr, ar) = (random_vector(n, 2.0, &mut rng), random_vector(n, 2.0, &mut rng));
                let q: [f64; g::NQ] = q.as_slice().try_into().unwrap();
                let v: [f64; g::NV] = v.as_slice().try_into().unwrap();
                let a: [f64; g::NV] = a.as_slice().try_into().unwrap();
                let vr: [f64; g::NV] = vr.as_slice().try_into().unwrap();
                let ar: [f64; g::NV] = ar.as_slice().try_into().unwrap();
                let mut y = Box::new([[0.0; g::N_PARAMS]; g::NV]);
                let mut yb = Box::new([[0.0; g::N_BASE]; g::NV]);
                g::slotine_li_regressor(&q, &v, &vr, &ar, &mut y);
                g::slotine_li_base_regressor(&q, &v, &vr, &ar, &mut yb);
                let (mr, cr, gr) = (matf(&r["mass_matrix"]), matf(&r["coriolis_matrix"]), vecf(&r["gravity"]));
                for i in 0..n {
                    let theirs: f64 = gr[vmap[i]]
                        + (0..n).map(|j| mr[vmap[i]][vmap[j]] * ar[j] + cr[vmap[i]][vmap[j]] * vr[j]).sum::<f64>();
                    let ours: f64 = y[i].iter().zip(&g::NOMINAL_PARAMS).map(|(y, p)| y * p).sum();
                    let base: f64 = yb[i].iter().zip(&g::NOMINAL_BASE_PARAMS).map(|(y, p)| y * p).sum();
                    w.see(scaled_err(ours, theirs), || format!("state {si} Y phi [{i}]"));
                    w.see(scaled_err(base, theirs), || format!("state {si} Y_b beta [{i}]"));
                }
                let mut yt = Box::new([[0.0; g::N_PARAMS]; g::NV]);
                g::slotine_li_regressor(&q, &v, &v, &a, &mut y);
                g::regressor(&q, &v, &a, &mut yt);
                for i in 0..n {
                    for c in 0..g::N_PARAMS {
                        w.see(scaled_err(y[i][c], yt[i][c]), || format!("state {si} Y(q, v, v, a)[{i}][{c}]"));
                    }
                }
            }
            eprintln!("{}: generated Slotine-Li regressor, worst {:.1e} ({})", $name, w.err, w.at);
            assert!(w.err < 1e-9, "{}: {w:?}", $name);
        }};
    }
    check!("ur10", figaroh_generated::ur10);
    check!("staubli_tx40", figaroh_generated::staubli_tx40);
    check!("panda", figaroh_generated::panda);
    check!("tiago", figaroh_generated::tiago);
    check!("talos_full_v2", figaroh_generated::talos_full_v2);
}

/// The generated `forward_dynamics` (articulated-body algorithm) against Pinocchio's `aba`
/// at every fixture state (the state's torques); not finite where Pinocchio's is NaN (the
/// TX40's massless link_6).
#[test]
fn generated_forward_dynamics_matches_pinocchio() {
    macro_rules! check {
        ($name:expr, $($m:ident)::+) => {{
            use $($m)::+ as g;
            let fx = Fixture::load($name);
            let dynj = fx.dynamics();
            let vmap = fx.v_map();
            let mut w = Worst::default();
            for (si, ((q, v, _, s), r)) in fx.states().into_iter().zip(dynj["states"].as_array().unwrap()).enumerate() {
                let tau = fx.v_ours(&vecf(&s["tau"]));
                let mut acc = [0.0; g::NV];
                g::forward_dynamics(
                    q.as_slice().try_into().unwrap(),
                    v.as_slice().try_into().unwrap(),
                    tau.as_slice().try_into().unwrap(),
                    &mut acc,
                );
                if r["aba"].is_null() {
                    assert!(acc.iter().any(|x| !x.is_finite()), "{} state {si}: {acc:?}", $name);
                    continue;
                }
                let aref = vecf(&r["aba"]);
                for i in 0..g::NV {
                    w.see(scaled_err(acc[i], aref[vmap[i]]), || format!("state {si} aba[{i}]"));
                }
            }
            eprintln!("{}: generated forward_dynamics against Pinocchio's aba {:.1e} ({})", $name, w.err, w.at);
            assert!(w.err < 1e-9, "{}: {w:?}", $name);
        }};
    }
    check!("ur10", figaroh_generated::ur10);
    check!("staubli_tx40", figaroh_generated::staubli_tx40);
    check!("panda", figaroh_generated::panda);
    check!("tiago", figaroh_generated::tiago);
    check!("talos_full_v2", figaroh_generated::talos_full_v2);
}

/// `figaroh-codegen --free-flyer --base-wrench` (the shipped `double_pendulum_ff`): the
/// generated `base_wrench_regressor` against the force-plate identification's `f64`
/// rows (`wrench_rows` with the plate at the world origin; they are checked against
/// Pinocchio on the human in `wrench.rs`), at random states.
#[test]
fn base_wrench_regressor_matches_the_wrench_rows() {
    use figaroh_codegen::params::{NameStyle, RegressorWorkspace};
    use figaroh_codegen::sampling::{random_configuration, random_vector, Rng};
    use figaroh_generated::double_pendulum_ff as g;
    let model = figaroh_codegen::Model::from_urdf_file(
        figaroh_tests::fixture_dir().join("urdf/double_pendulum.urdf"),
        &figaroh_codegen::LoadOptions {
            free_flyer: true,
            ..Default::default()
        },
    )
    .unwrap();
    // The generated module's columns: Pinocchio's order (no extra columns).
    let layout = ParamLayout::pinocchio(&model);
    assert_eq!(
        layout.names(&model, NameStyle::Pinocchio),
        g::PARAM_NAMES.to_vec()
    );
    let np = layout.len();
    let mut rws = RegressorWorkspace::<f64>::new(&model);
    let plate = (nalgebra::Matrix3::identity(), nalgebra::Vector3::zeros());
    let mut rng = Rng::new(5);
    let mut w = Worst::default();
    for _ in 0..20 {
        let q = random_configuration(&model, &mut rng);
        let v = random_vector(model.nv, 2.0, &mut rng);
        let a = random_vector(model.nv, 2.0, &mut rng);
        let mut want = vec![0.0; 6 * np];
        figaroh_runtime::identification::wrench_rows(
            &model, &layout, &mut rws, &q, &v, &a, &plate, &mut want,
        );
        let mut out = [[0.0; g::N_PARAMS]; g::N_WRENCH];
        g::base_wrench_regressor(
            q.as_slice().try_into().unwrap(),
            v.as_slice().try_into().unwrap(),
            a.as_slice().try_into().unwrap(),
            &mut out,
        );
        for r in 0..6 {
            for c in 0..np {
                w.see(scaled_err(out[r][c], want[r * np + c]), || {
                    format!("row {r} column {c}")
                });
            }
        }
    }
    assert!(w.err < 1e-12, "{w:?}");
}
