//! The least-squares step of `figaroh identify` at the TX40's real size (its base
//! regressor with friction, rotor inertia and offsets, 58 columns, over 6 x 4496
//! random states: the 27 000 rows of the shipped run)
//! against nalgebra's dense solvers of the same system, in the same run
//! (`cargo bench -p figaroh-benches --bench solvers`).
//!
//! `LsProblem::new` compresses each joint's rows by a QR of its own block (the
//! structural zeros of a joint's rows stay out), then OLS and WLS work on 6 x 61
//! rows; the alternatives factor the whole tall matrix.

use criterion::{criterion_group, criterion_main, Criterion};
use figaroh_codegen::base_params::{stacked_regressor, BaseParamOptions, BaseParams};
use figaroh_codegen::params::{Extras, ParamLayout};
use figaroh_codegen::sampling::Rng;
use figaroh_codegen::{LoadOptions, Model};
use figaroh_runtime::solve::{JointRows, JointVariance, LsProblem, Status};
use nalgebra::{DMatrix, DVector};
use std::hint::black_box;

/// The TX40 base regressor over `ns` random states (joint-major rows, as
/// `figaroh identify` stacks them), and torques from a known parameter vector plus
/// unit noise.
fn tx40_system(ns: usize) -> (DMatrix<f64>, DVector<f64>, JointRows) {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../models/staubli_tx40/tx40_mdh_modified.urdf"
    );
    let model = Model::from_urdf_file(path, &LoadOptions::default()).unwrap();
    let layout = ParamLayout::figaroh(&model, Extras::ALL);
    let base = BaseParams::compute(&model, &layout, &BaseParamOptions::default());
    let opts = BaseParamOptions {
        n_states: ns,
        seed: 1,
        ..BaseParamOptions::default()
    };
    // Rows of `stacked_regressor`: state major, then joint.
    let full = stacked_regressor(&model, &layout, &opts);
    let nv = model.nv;
    let w = DMatrix::from_fn(nv * ns, base.rank, |r, c| {
        full[((r % ns) * nv + r / ns, base.independent[c])]
    });
    let mut rng = Rng::new(2);
    let phi = DVector::from_fn(base.rank, |i, _| 0.5 + (i % 7) as f64 * 0.25);
    let tau = &w * &phi + DVector::from_fn(w.nrows(), |_, _| rng.normal());
    (w, tau, JointRows::uniform(nv, ns).unwrap())
}

fn bench(c: &mut Criterion) {
    let (w, tau, rows) = tx40_system(4496);
    let mut g = c.benchmark_group(format!("tx40 least squares {} x {}", w.nrows(), w.ncols()));
    g.sample_size(20);
    g.bench_function("LsProblem::new + OLS with statistics", |b| {
        b.iter(|| {
            let p = LsProblem::new(black_box(&w), black_box(&tau), rows.clone()).unwrap();
            let f = p.ols();
            assert_eq!(f.status, Status::Solved);
            black_box(f)
        })
    });
    g.bench_function("LsProblem::new + WLS (Gautier) with statistics", |b| {
        b.iter(|| {
            let p = LsProblem::new(black_box(&w), black_box(&tau), rows.clone()).unwrap();
            let f = p.wls(JointVariance::Gautier);
            assert_eq!(f.status, Status::Solved);
            black_box(f)
        })
    });
    g.bench_function("nalgebra dense QR solve (estimate only)", |b| {
        b.iter(|| {
            let qr = black_box(&w).clone().qr();
            let mut qtb = black_box(&tau).clone();
            qr.q_tr_mul(&mut qtb);
            let k = w.ncols();
            black_box(
                qr.r()
                    .solve_upper_triangular(&qtb.rows(0, k).into_owned())
                    .unwrap(),
            )
        })
    });
    g.bench_function("nalgebra dense SVD solve (estimate only)", |b| {
        b.iter(|| {
            let svd = black_box(&w).clone().svd(true, true);
            black_box(svd.solve(black_box(&tau), 1e-12).unwrap())
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
