//! Issue 17 (first part): the controller quantities of `figaroh_codegen::algo` (mass
//! matrix, gravity, nonlinear effects, forward dynamics, all from RNEA) against
//! Pinocchio 4.1's `crba`, `computeGeneralizedGravity`, `nonLinearEffects` and `aba`
//! (`tools/pinocchio_dynamics.py`, `tests/fixtures/dynamics/`), at every state of every
//! robot fixture. Tolerance 1e-9 on `scaled_err` (absolute up to 1, relative above).

use figaroh_codegen::algo::{
    coriolis_matrix_into, forward_dynamics, frame_jacobian_into, gravity_into, mass_matrix_into,
    nonlinear_effects_into, Workspace,
};
use figaroh_tests::{fixture_names, matf, scaled_err, vecf, Fixture, Worst};

#[test]
fn mass_matrix_gravity_nle_and_aba_match_pinocchio() {
    let names = fixture_names();
    assert!(names.len() >= 6, "{names:?}");
    for name in names {
        let fx = Fixture::load(&name);
        let dynj = fx.dynamics();
        let m = &fx.model;
        let n = m.nv;
        let params = m.std_params();
        let vmap = fx.v_map();
        let mut ws = Workspace::<f64>::new(m);
        let (mut wm, mut wg, mut wh, mut wa) = (
            Worst::default(),
            Worst::default(),
            Worst::default(),
            Worst::default(),
        );
        let refs = dynj["states"].as_array().unwrap();
        for (si, ((q, v, _a, s), r)) in fx.states().into_iter().zip(refs).enumerate() {
            let mut mm = vec![0.0; n * n];
            mass_matrix_into(m, &mut ws, &params, &q, &mut mm);
            let mref = matf(&r["mass_matrix"]);
            let mut g = vec![0.0; n];
            gravity_into(m, &mut ws, &params, &q, &mut g);
            let mut h = vec![0.0; n];
            nonlinear_effects_into(m, &mut ws, &params, &q, &v, &mut h);
            let (gref, href) = (vecf(&r["gravity"]), vecf(&r["nonlinear_effects"]));
            let tau = fx.v_ours(&vecf(&s["tau"]));
            let acc = forward_dynamics(m, &mut ws, &params, &q, &v, &tau);
            // Pinocchio's aba is NaN (null) where M is singular (a moving body without
            // inertia, the TX40's link_6): ours says None there.
            let (acc, aref) = match (acc, r["aba"].is_null()) {
                (None, true) => (vec![0.0; n], vec![0.0; n]),
                (Some(a), false) => (a, vecf(&r["aba"])),
                (a, _) => panic!("{name} state {si}: ours {a:?}, Pinocchio {}", r["aba"]),
            };
            for i in 0..n {
                for j in 0..n {
                    wm.see(scaled_err(mm[i * n + j], mref[vmap[i]][vmap[j]]), || {
                        format!("state {si} M({i},{j})")
                    });
                }
                wg.see(scaled_err(g[i], gref[vmap[i]]), || {
                    format!("state {si} g[{i}]")
                });
                wh.see(scaled_err(h[i], href[vmap[i]]), || {
                    format!("state {si} h[{i}]")
                });
                wa.see(scaled_err(acc[i], aref[vmap[i]]), || {
                    format!("state {si} aba[{i}]")
                });
            }
        }
        eprintln!(
            "{name}: worst M {:.1e}, g {:.1e}, h {:.1e}, aba {:.1e}",
            wm.err, wg.err, wh.err, wa.err
        );
        assert!(
            wm.err < 1e-9 && wg.err < 1e-9 && wh.err < 1e-9 && wa.err < 1e-9,
            "{name}: {wm:?} {wg:?} {wh:?} {wa:?}"
        );
    }
}

/// The Coriolis matrix (Pinocchio's `computeCoriolisMatrix`) and the LOCAL Jacobians of
/// the last and the tip frame (`computeFrameJacobian`) at every fixture state; and,
/// independently of Pinocchio, `C v = h - g` and `dM/dt - 2C` skew-symmetric with `dM/dt`
/// by central differences of our mass matrix along `v` (fixed bases: the free flyer's
/// `q` is not a vector space).
#[test]
fn coriolis_matrix_and_frame_jacobians_match_pinocchio() {
    for name in fixture_names() {
        let fx = Fixture::load(&name);
        let dynj = fx.dynamics();
        let m = &fx.model;
        let n = m.nv;
        let params = m.std_params();
        let vmap = fx.v_map();
        let mut ws = Workspace::<f64>::new(m);
        let frames = [
            ("last_frame_jacobian_local", "last_frame"),
            ("tip_frame_jacobian_local", "tip_frame"),
        ]
        .map(|(k, f)| (k, fx.frame(fx.json[f]["index"].as_u64().unwrap() as usize)));
        let (mut wc, mut wj, mut wcv, mut wskew) = (
            Worst::default(),
            Worst::default(),
            Worst::default(),
            Worst::default(),
        );
        let refs = dynj["states"].as_array().unwrap();
        let fixed = fx.json["conventions"]["root"] != "free_flyer";
        for (si, ((q, v, _a, _s), r)) in fx.states().into_iter().zip(refs).enumerate() {
            let mut c = vec![0.0; n * n];
            coriolis_matrix_into(m, &mut ws, &params, &q, &v, &mut c);
            let cref = matf(&r["coriolis_matrix"]);
            for i in 0..n {
                for j in 0..n {
                    wc.see(scaled_err(c[i * n + j], cref[vmap[i]][vmap[j]]), || {
                        format!("state {si} C({i},{j})")
                    });
                }
            }
            for (key, f) in frames {
                let mut jac = vec![0.0; 6 * n];
                frame_jacobian_into(m, &mut ws, &q, f, &mut jac);
                let jref = matf(&r[key]);
                for row in 0..6 {
                    for j in 0..n {
                        wj.see(scaled_err(jac[row * n + j], jref[row][vmap[j]]), || {
                            format!("state {si} {key}({row},{j})")
                        });
                    }
                }
            }
            // C v = h - g.
            let (mut h, mut g) = (vec![0.0; n], vec![0.0; n]);
            nonlinear_effects_into(m, &mut ws, &params, &q, &v, &mut h);
            gravity_into(m, &mut ws, &params, &q, &mut g);
            for i in 0..n {
                let cv: f64 = (0..n).map(|j| c[i * n + j] * v[j]).sum();
                wcv.see(scaled_err(cv, h[i] - g[i]), || {
                    format!("state {si} (Cv)[{i}]")
                });
            }
            if fixed && m.nq == n {
                let eps = 1e-6;
                let mat = |sign: f64, ws: &mut Workspace<f64>| {
                    let qs: Vec<f64> = q.iter().zip(&v).map(|(q, v)| q + sign * eps * v).collect();
                    let mut mm = vec![0.0; n * n];
                    mass_matrix_into(m, ws, &params, &qs, &mut mm);
                    mm
                };
                let (mp, mm) = (mat(1.0, &mut ws), mat(-1.0, &mut ws));
                for i in 0..n {
                    for j in 0..n {
                        let s = |i: usize, j: usize| {
                            (mp[i * n + j] - mm[i * n + j]) / (2.0 * eps) - 2.0 * c[i * n + j]
                        };
                        wskew.see((s(i, j) + s(j, i)).abs(), || {
                            format!("state {si} skew({i},{j})")
                        });
                    }
                }
            }
        }
        eprintln!(
            "{name}: worst C {:.1e}, frame Jacobians {:.1e}, Cv - (h - g) {:.1e}, |S + S^T| of dM/dt - 2C {:.1e}",
            wc.err, wj.err, wcv.err, wskew.err
        );
        // The skew check carries the central difference's error (eps^2 |M'''| and
        // rounding 1e-16 |M| / eps: about 1e-9 on these robots), hence 1e-6.
        assert!(
            wc.err < 1e-9 && wj.err < 1e-9 && wcv.err < 1e-9 && wskew.err < 1e-6,
            "{name}: {wc:?} {wj:?} {wcv:?} {wskew:?}"
        );
    }
}

/// The Slotine-Li regressor: `Y(q, v, v_r, a_r) phi = M a_r + C v_r + g` with Pinocchio's
/// `crba`, `computeCoriolisMatrix` and `computeGeneralizedGravity` at every fixture state
/// (random `v_r`, `a_r`), and at `v_r = v`, `a_r = a` it is the joint torque regressor.
#[test]
fn slotine_li_regressor_matches_pinocchio() {
    use figaroh_codegen::algo::{joint_torque_regressor, slotine_li_regressor_into};
    use figaroh_codegen::sampling::{random_vector, Rng};
    let mut rng = Rng::new(5);
    for name in fixture_names() {
        let fx = Fixture::load(&name);
        let dynj = fx.dynamics();
        let m = &fx.model;
        let (n, np) = (m.nv, 10 * m.n_bodies());
        let params = m.std_params();
        let vmap = fx.v_map();
        let mut ws = Workspace::<f64>::new(m);
        let (mut wp, mut wy) = (Worst::default(), Worst::default());
        let refs = dynj["states"].as_array().unwrap();
        for (si, ((q, v, a, _), r)) in fx.states().into_iter().zip(refs).enumerate() {
            let (vr, ar) = (
                random_vector(n, 2.0, &mut rng),
                random_vector(n, 2.0, &mut rng),
            );
            let mut y = vec![0.0; n * np];
            slotine_li_regressor_into(m, &mut ws, &q, &v, &vr, &ar, [0.0, 0.0, -9.81], &mut y);
            let (mr, cr, gr) = (
                matf(&r["mass_matrix"]),
                matf(&r["coriolis_matrix"]),
                vecf(&r["gravity"]),
            );
            for i in 0..n {
                let ours: f64 = (0..np).map(|c| y[i * np + c] * params[c]).sum();
                let theirs: f64 = gr[vmap[i]]
                    + (0..n)
                        .map(|j| mr[vmap[i]][vmap[j]] * ar[j] + cr[vmap[i]][vmap[j]] * vr[j])
                        .sum::<f64>();
                wp.see(scaled_err(ours, theirs), || format!("state {si} row {i}"));
            }
            slotine_li_regressor_into(m, &mut ws, &q, &v, &v, &a, [0.0, 0.0, -9.81], &mut y);
            let yt = joint_torque_regressor(m, &mut ws, &q, &v, &a);
            for (k, (x, z)) in y.iter().zip(&yt).enumerate() {
                wy.see(scaled_err(*x, *z), || format!("state {si} entry {k}"));
            }
        }
        eprintln!(
            "{name}: Slotine-Li Y phi vs Pinocchio's M a_r + C v_r + g {:.1e}; Y(q, v, v, a) vs the torque regressor {:.1e}",
            wp.err, wy.err
        );
        assert!(wp.err < 1e-9 && wy.err < 1e-12, "{name}: {wp:?} {wy:?}");
    }
}

/// The articulated-body algorithm against Pinocchio's `aba` at every fixture state (the
/// state's torques): 1e-9; where Pinocchio's is NaN (the TX40's massless link_6) ours is
/// not finite either.
#[test]
fn aba_matches_pinocchio() {
    use figaroh_codegen::algo::aba_into;
    for name in fixture_names() {
        let fx = Fixture::load(&name);
        let dynj = fx.dynamics();
        let m = &fx.model;
        let n = m.nv;
        let params = m.std_params();
        let vmap = fx.v_map();
        let mut ws = Workspace::<f64>::new(m);
        let mut w = Worst::default();
        let refs = dynj["states"].as_array().unwrap();
        for (si, ((q, v, _a, s), r)) in fx.states().into_iter().zip(refs).enumerate() {
            let tau = fx.v_ours(&vecf(&s["tau"]));
            let mut acc = vec![0.0; n];
            aba_into(m, &mut ws, &params, &q, &v, &tau, &mut acc);
            if r["aba"].is_null() {
                assert!(
                    acc.iter().any(|x| !x.is_finite()),
                    "{name} state {si}: {acc:?}"
                );
                continue;
            }
            let aref = vecf(&r["aba"]);
            for i in 0..n {
                w.see(scaled_err(acc[i], aref[vmap[i]]), || {
                    format!("state {si} aba[{i}]")
                });
            }
        }
        eprintln!(
            "{name}: ABA against Pinocchio's aba {:.1e} ({})",
            w.err, w.at
        );
        assert!(w.err < 1e-9, "{name}: {w:?}");
    }
}
