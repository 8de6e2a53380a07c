//! Nanoseconds per call of the generated regressors against the `f64` generic path, and
//! of the generated gradients against the values and against central differences,
//! measured in the same run (`cargo bench -p figaroh-benches --bench kernels`;
//! `-- derivatives` for the gradients alone).
//!
//! 64 precomputed random states per robot (inside the joint limits, `v`, `a` uniform in
//! `[-2, 2]`), cycled through, as in the reference Pinocchio measurements.

use criterion::{criterion_group, criterion_main, Criterion};
use figaroh_codegen::params::ParamLayout;
use figaroh_codegen::sampling::{random_configuration, random_vector, Rng};
use figaroh_runtime::model::{NumericModel, RobotModel};
use figaroh_tests::Fixture;
use std::hint::black_box;

struct States {
    q: Vec<Vec<f64>>,
    v: Vec<Vec<f64>>,
    a: Vec<Vec<f64>>,
}

fn states(fx: &Fixture) -> States {
    let mut rng = Rng::new(2024);
    let m = &fx.model;
    let mut s = States {
        q: vec![],
        v: vec![],
        a: vec![],
    };
    for _ in 0..64 {
        s.q.push(random_configuration(m, &mut rng));
        s.v.push(random_vector(m.nv, 2.0, &mut rng));
        s.a.push(random_vector(m.nv, 2.0, &mut rng));
    }
    s
}

/// The states as the generated module's arrays.
macro_rules! arrays {
    ($st:expr, $g:ident) => {{
        let qs: Vec<[f64; $g::NQ]> = $st
            .q
            .iter()
            .map(|q| q.as_slice().try_into().unwrap())
            .collect();
        let vs: Vec<[f64; $g::NV]> = $st
            .v
            .iter()
            .map(|v| v.as_slice().try_into().unwrap())
            .collect();
        let as_: Vec<[f64; $g::NV]> = $st
            .a
            .iter()
            .map(|a| a.as_slice().try_into().unwrap())
            .collect();
        (qs, vs, as_)
    }};
}

macro_rules! bench_robot {
    ($c:expr, $fixture:literal, $label:literal, $($m:ident)::+) => {{
        use $($m)::+ as g;
        let fx = Fixture::load($fixture);
        let st = states(&fx);
        let (qs, vs, as_) = arrays!(st, g);
        let layout = ParamLayout::pinocchio(&fx.model);
        let mut num = NumericModel::new(fx.model.clone(), layout, vec![0.0; g::N_PARAMS]);
        let mut group = $c.benchmark_group($label);
        let mut y = Box::new([[0.0; g::N_PARAMS]; g::NV]);
        let mut k = 0;
        group.bench_function("generated regressor", |b| b.iter(|| {
            k = (k + 1) & 63;
            g::regressor(black_box(&qs[k]), black_box(&vs[k]), black_box(&as_[k]), &mut y);
            black_box(&y);
        }));
        let mut yb = Box::new([[0.0; g::N_BASE]; g::NV]);
        group.bench_function("generated base_regressor", |b| b.iter(|| {
            k = (k + 1) & 63;
            g::base_regressor(black_box(&qs[k]), black_box(&vs[k]), black_box(&as_[k]), &mut yb);
            black_box(&yb);
        }));
        let mut tau = [0.0; g::NV];
        group.bench_function("generated torques", |b| b.iter(|| {
            k = (k + 1) & 63;
            g::torques(black_box(&qs[k]), black_box(&vs[k]), black_box(&as_[k]), &g::NOMINAL_PARAMS, &mut tau);
            black_box(&tau);
        }));
        let mut yf = vec![0.0; g::NV * g::N_PARAMS];
        group.bench_function("f64 path regressor", |b| b.iter(|| {
            k = (k + 1) & 63;
            num.regressor(black_box(&st.q[k]), black_box(&st.v[k]), black_box(&st.a[k]), &mut yf);
            black_box(&yf);
        }));
        let mut ybf = vec![0.0; g::NV * g::N_BASE];
        group.bench_function("f64 path base_regressor", |b| b.iter(|| {
            k = (k + 1) & 63;
            num.base_regressor(black_box(&st.q[k]), black_box(&st.v[k]), black_box(&st.a[k]), &mut ybf);
            black_box(&ybf);
        }));
        let nominal = g::NOMINAL_PARAMS.to_vec();
        let mut tf = vec![0.0; g::NV];
        group.bench_function("f64 path torques", |b| b.iter(|| {
            k = (k + 1) & 63;
            num.torques(black_box(&st.q[k]), black_box(&st.v[k]), black_box(&st.a[k]), &nominal, &mut tf);
            black_box(&tf);
        }));
        group.finish();
    }};
}

/// The gradients (generated `*_vjp`, reverse mode) against the values they differentiate
/// and against the central differences an optimiser would otherwise take
/// (`2 N_STATE` calls of the generated base regressor), in the same group.
macro_rules! bench_vjp {
    ($c:expr, $fixture:literal, $label:literal, $($m:ident)::+) => {{
        use $($m)::+ as g;
        let fx = Fixture::load($fixture);
        let st = states(&fx);
        let (qs, vs, as_) = arrays!(st, g);
        let ybar = [0.5; g::N_BASE_ENTRIES];
        let taubar = [0.5; g::NV];
        let mut group = $c.benchmark_group($label);
        let mut yb = Box::new([[0.0; g::N_BASE]; g::NV]);
        let mut k = 0;
        group.bench_function("generated base_regressor", |b| b.iter(|| {
            k = (k + 1) & 63;
            g::base_regressor(black_box(&qs[k]), black_box(&vs[k]), black_box(&as_[k]), &mut yb);
            black_box(&yb);
        }));
        let mut grad = [0.0; g::N_STATE];
        group.bench_function("generated base_regressor_vjp", |b| b.iter(|| {
            k = (k + 1) & 63;
            g::base_regressor_vjp(black_box(&qs[k]), black_box(&vs[k]), black_box(&as_[k]), black_box(&ybar), &mut grad);
            black_box(&grad);
        }));
        group.bench_function("central differences of base_regressor", |b| b.iter(|| {
            k = (k + 1) & 63;
            let (q, v, a) = (qs[k], vs[k], as_[k]);
            for i in 0..g::N_STATE {
                let mut f = |d: f64| {
                    let (mut q, mut v, mut a) = (q, v, a);
                    if i < g::NQ {
                        q[i] += d;
                    } else if i < g::NQ + g::NV {
                        v[i - g::NQ] += d;
                    } else {
                        a[i - g::NQ - g::NV] += d;
                    }
                    g::base_regressor(&q, &v, &a, &mut yb);
                    yb.iter().flatten().zip(&ybar).map(|(y, w)| y * w).sum::<f64>()
                };
                grad[i] = (f(1e-6) - f(-1e-6)) / 2e-6;
            }
            black_box(&grad);
        }));
        let mut tau = [0.0; g::NV];
        group.bench_function("generated torques", |b| b.iter(|| {
            k = (k + 1) & 63;
            g::torques(black_box(&qs[k]), black_box(&vs[k]), black_box(&as_[k]), &g::NOMINAL_PARAMS, &mut tau);
            black_box(&tau);
        }));
        group.bench_function("generated torques_vjp", |b| b.iter(|| {
            k = (k + 1) & 63;
            g::torques_vjp(black_box(&qs[k]), black_box(&vs[k]), black_box(&as_[k]), &g::NOMINAL_PARAMS, black_box(&taubar), &mut grad);
            black_box(&grad);
        }));
        group.finish();
    }};
}

fn derivatives(c: &mut Criterion) {
    bench_vjp!(c, "ur10", "ur10 derivatives", figaroh_generated::ur10);
    bench_vjp!(
        c,
        "staubli_tx40",
        "staubli_tx40 derivatives",
        figaroh_generated::staubli_tx40
    );
    bench_vjp!(c, "tiago", "tiago derivatives", figaroh_generated::tiago);
}

fn kernels(c: &mut Criterion) {
    bench_robot!(c, "ur10", "ur10", figaroh_generated::ur10);
    bench_robot!(
        c,
        "staubli_tx40",
        "staubli_tx40",
        figaroh_generated::staubli_tx40
    );
    bench_robot!(
        c,
        "talos_full_v2",
        "talos_full_v2",
        figaroh_generated::talos_full_v2
    );
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(40).measurement_time(std::time::Duration::from_secs(2)).warm_up_time(std::time::Duration::from_millis(500));
    targets = kernels, derivatives
}
criterion_main!(benches);
