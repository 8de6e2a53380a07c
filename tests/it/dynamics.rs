//! Issue 17 (first part): the controller quantities of `figaroh_codegen::algo` (mass
//! matrix, gravity, nonlinear effects, forward dynamics, all from RNEA) against
//! Pinocchio 4.1's `crba`, `computeGeneralizedGravity`, `nonLinearEffects` and `aba`
//! (`tools/pinocchio_dynamics.py`, `tests/fixtures/dynamics/`), at every state of every
//! robot fixture. Tolerance 1e-9 on `scaled_err` (absolute up to 1, relative above).

use figaroh_codegen::algo::{
    forward_dynamics, gravity_into, mass_matrix_into, nonlinear_effects_into, Workspace,
};
use figaroh_tests::{fixture_dir, fixture_names, matf, scaled_err, vecf, Fixture, Worst};

#[test]
fn mass_matrix_gravity_nle_and_aba_match_pinocchio() {
    let names = fixture_names();
    assert!(names.len() >= 6, "{names:?}");
    for name in names {
        let fx = Fixture::load(&name);
        let dynj: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(fixture_dir().join(format!("dynamics/{name}.json")))
                .unwrap_or_else(|e| panic!("{name}: no dynamics fixture ({e})")),
        )
        .unwrap();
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
