// Included by `tests/it/avx2_variant.rs` (module `m` = a shipped module, UR10 or TIAGo,
// built for the default target) and by the child program it compiles with `-C
// target-feature=+avx2` (module `m` = the same file): every public function of the
// module at a few states, each output's bits in hex, one line per function and state.

/// The outputs' bits, as text.
pub fn probe_outputs() -> String {
    let mut seed = 0x2545_f491_4f6c_dd1du64;
    let mut next = move || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((seed >> 11) as f64) / ((1u64 << 53) as f64) * 6.0 - 3.0
    };
    let mut text = String::new();
    let mut put = |name: &str, xs: &[f64]| {
        text.push_str(name);
        for x in xs {
            text.push_str(&format!(" {:016x}", x.to_bits()));
        }
        text.push('\n');
    };
    for _ in 0..8 {
        let q: [f64; m::NQ] = core::array::from_fn(|_| next());
        let v: [f64; m::NV] = core::array::from_fn(|_| next());
        let a: [f64; m::NV] = core::array::from_fn(|_| next());
        let p = m::NOMINAL_PARAMS;
        let mut nz = [0.0; m::REGRESSOR_NNZ];
        m::regressor_nonzeros(&q, &v, &a, &mut nz);
        put("regressor_nonzeros", &nz);
        // NaN first: an entry the function leaves unwritten shows.
        let mut w = [[f64::NAN; m::N_PARAMS]; m::NV];
        m::regressor(&q, &v, &a, &mut w);
        put("regressor", w.as_flattened());
        // The dense regressor is its non-zeros at `REGRESSOR_NZ` and exact zeros elsewhere
        // (1 if so), whichever path clears its structural zeros (`rt::SPREAD_ZEROS`).
        let mut dense = [[0.0f64; m::N_PARAMS]; m::NV];
        for (k, &(r, c)) in m::REGRESSOR_NZ.iter().enumerate() {
            dense[r][c] = nz[k];
        }
        let same = (w.as_flattened().iter())
            .zip(dense.as_flattened())
            .all(|(x, y)| x.to_bits() == y.to_bits());
        put("regressor_is_its_nonzeros", &[if same { 1.0 } else { 0.0 }]);
        let mut wb = [[0.0; m::N_BASE]; m::NV];
        m::base_regressor(&q, &v, &a, &mut wb);
        put("base_regressor", wb.as_flattened());
        // The four-state functions (two lanes a vector by default, four with AVX2), the
        // state shifted by 0.1 a lane.
        let q4: [[f64; m::LANES]; m::NQ] = core::array::from_fn(|i| core::array::from_fn(|l| q[i] + 0.1 * l as f64));
        let v4: [[f64; m::LANES]; m::NV] = core::array::from_fn(|i| core::array::from_fn(|l| v[i] - 0.1 * l as f64));
        let a4: [[f64; m::LANES]; m::NV] = core::array::from_fn(|i| core::array::from_fn(|l| a[i] + 0.2 * l as f64));
        let mut nz4 = [[f64::NAN; m::LANES]; m::REGRESSOR_NNZ];
        m::regressor_nonzeros_x4(&q4, &v4, &a4, &mut nz4);
        put("regressor_nonzeros_x4", nz4.as_flattened());
        let mut wb4 = [[[f64::NAN; m::LANES]; m::N_BASE]; m::NV];
        m::base_regressor_x4(&q4, &v4, &a4, &mut wb4);
        put("base_regressor_x4", wb4.as_flattened().as_flattened());
        let mut ws = [[0.0; m::N_BASE_STATIC]; m::NV];
        m::static_base_regressor(&q, &mut ws);
        put("static_base_regressor", ws.as_flattened());
        let mut k = [[0.0; m::N_KINEMATIC_PARAMS]; 6];
        m::kinematic_regressor(&q, &mut k);
        put("kinematic_regressor", k.as_flattened());
        let mut fp = [[[0.0; 4]; 3]; m::N_FRAMES];
        m::frame_placements(&q, &mut fp);
        put("frame_placements", fp.as_flattened().as_flattened());
        let mut t = [0.0; m::NV];
        m::torques(&q, &v, &a, &p, &mut t);
        put("torques", &t);
        m::inverse_dynamics(&q, &v, &a, &mut t);
        put("inverse_dynamics", &t);
        m::gravity(&q, &mut t);
        put("gravity", &t);
        m::nonlinear_effects(&q, &v, &mut t);
        put("nonlinear_effects", &t);
        m::forward_dynamics(&q, &v, &a, &mut t);
        put("forward_dynamics", &t);
        let mut mm = [[0.0; m::NV]; m::NV];
        m::mass_matrix(&q, &mut mm);
        put("mass_matrix", mm.as_flattened());
        m::coriolis_matrix(&q, &v, &mut mm);
        put("coriolis_matrix", mm.as_flattened());
        let mut j = [[0.0; m::NV]; 6];
        m::frame_jacobian(&q, &mut j);
        put("frame_jacobian", j.as_flattened());
        m::slotine_li_regressor(&q, &v, &a, &v, &mut w);
        put("slotine_li_regressor", w.as_flattened());
        m::slotine_li_base_regressor(&q, &v, &a, &v, &mut wb);
        put("slotine_li_base_regressor", wb.as_flattened());
        let ybar: [f64; m::N_BASE_ENTRIES] = core::array::from_fn(|_| next());
        let mut g = [0.0; m::N_STATE];
        m::base_regressor_vjp(&q, &v, &a, &ybar, &mut g);
        put("base_regressor_vjp", &g);
        let taubar: [f64; m::NV] = core::array::from_fn(|_| next());
        m::torques_vjp(&q, &v, &a, &p, &taubar, &mut g);
        put("torques_vjp", &g);
        let ybar: [f64; m::N_BASE_STATIC_ENTRIES] = core::array::from_fn(|_| next());
        let mut gq = [0.0; m::NQ];
        m::static_base_regressor_vjp(&q, &ybar, &mut gq);
        put("static_base_regressor_vjp", &gq);
    }
    text
}
