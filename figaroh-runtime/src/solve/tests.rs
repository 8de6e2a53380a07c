//! Tests of the solvers: known-truth simulations with seeded noise, literals computed
//! with numpy/scipy, and one test per invalid input.

use super::*;
use figaroh_codegen::sampling::Rng;
use nalgebra::{DMatrix, DVector};

fn mat(rows: &[[f64; 3]]) -> DMatrix<f64> {
    DMatrix::from_fn(rows.len(), 3, |i, j| rows[i][j])
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * b.abs().max(1e-300)
}

fn assert_vec(what: &str, got: &DVector<f64>, want: &[f64], tol: f64) {
    assert_eq!(got.len(), want.len(), "{what}: length");
    for (i, (g, w)) in got.iter().zip(want).enumerate() {
        assert!(close(*g, *w, tol), "{what}[{i}]: got {g}, want {w}");
    }
}

// ---------------------------------------------------------------------------------
// Cross-check against numpy/scipy on one fixed small problem.
//
// Produced by this Python (numpy 2.4, scipy 1.17), values printed with repr():
//
//   import numpy as np, scipy.linalg as sl
//   i = np.arange(12.0)
//   W = np.round(np.c_[np.sin(1.3*i+0.2), np.cos(0.7*i)*2.0, 0.5+0.1*i], 3)
//   tau = np.round(W @ np.array([1.5, -0.8, 2.0])
//                  + 0.05*np.sin(5.1*i+1.0)*np.where(i<7,1.0,4.0), 3)
//   blocks = [slice(0,7), slice(7,12)]            # joint-major, 7 and 5 rows
//   m, p = W.shape
//   phi, *_ = sl.lstsq(W, tau); r = tau - W @ phi
//   s2 = r @ r / (m - p); C = s2 * np.linalg.inv(W.T @ W)
//   std = np.sqrt(np.diag(C)); rel = 100*std/np.abs(phi)
//   rmse = np.sqrt(np.mean(r**2)); per joint: np.sqrt(np.mean(r[b]**2))
//   corr = np.corrcoef(tau, W @ phi)[0,1]; cond = np.linalg.cond(W)
//   # WLS, Figaroh: sig2_j = r[b] @ r[b] / n_j (global OLS residual)
//   # WLS, Gautier: xj = lstsq(W[b], tau[b]); rj = tau[b] - W[b] @ xj
//   #               sig2_j = rj @ rj / (n_j - np.linalg.matrix_rank(W[b]))
//   Sinv = np.diag(np.r_[np.full(7, 1/sig2[0]), np.full(5, 1/sig2[1])])
//   Cw = np.linalg.inv(W.T @ Sinv @ W); pw = Cw @ W.T @ Sinv @ tau
//   sw = np.sqrt(np.diag(Cw)); relw = 100*sw/np.abs(pw)   # weights 1/sqrt(sig2)
//   Wv = np.round(np.c_[np.sin(0.9*i+0.5), np.cos(1.1*i)*2.0, 0.3+0.2*i], 3)
//   tv = np.round(Wv @ np.array([1.5, -0.8, 2.0]) + 0.07*np.cos(3.3*i), 3)
//   rv = tv - Wv @ phi   # validation rmse, per joint, np.corrcoef(tv, Wv @ phi)
// ---------------------------------------------------------------------------------

const W_FIX: [[f64; 3]; 12] = [
    [0.199, 2.0, 0.5],
    [0.997, 1.53, 0.6],
    [0.335, 0.34, 0.7],
    [-0.818, -1.01, 0.8],
    [-0.773, -1.884, 0.9],
    [0.405, -1.873, 1.0],
    [0.989, -0.981, 1.1],
    [0.124, 0.373, 1.2],
    [-0.923, 1.551, 1.3],
    [-0.618, 2.0, 1.4],
    [0.592, 1.508, 1.5],
    [0.935, 0.307, 1.6],
];
const TAU_FIX: [f64; 12] = [
    -0.259, 1.462, 1.582, 1.153, 2.176, 4.155, 4.477, 2.119, -0.189, 0.317, 2.879, 4.462,
];

fn fixed_problem() -> LsProblem {
    let rows = JointRows::per_joint(&[7, 5]).unwrap();
    LsProblem::new(&mat(&W_FIX), &DVector::from_row_slice(&TAU_FIX), rows).unwrap()
}

#[test]
fn ols_matches_numpy() {
    let f = fixed_problem().ols();
    assert_eq!(f.status, Status::Solved);
    assert_eq!(f.rank, 3);
    let t = 1e-12;
    assert_vec(
        "phi",
        &f.phi,
        &[1.55382387897677, -0.8024084050657044, 2.005620553339665],
        t,
    );
    assert!(close(f.sigma2, 0.010768380119968177, t));
    assert_vec(
        "std",
        &f.std,
        &[
            0.04291283048044449,
            0.02172341051117822,
            0.028288522206572964,
        ],
        t,
    );
    assert_vec(
        "rel_std",
        &f.rel_std,
        &[2.7617564037375724, 2.7072760422293207, 1.410462320974336],
        t,
    );
    assert!(close(f.rmse, 0.08986815392549317, t));
    assert!(close(f.rmse_per_joint[0], 0.04895325056084177, t));
    assert!(close(f.rmse_per_joint[1], 0.12660211364460366, t));
    assert!(close(f.correlation, 0.998486655364926, t));
    assert!(close(f.condition_number, 2.1439781146709387, 1e-10));
}

#[test]
fn wls_matches_numpy() {
    let p = fixed_problem();
    let t = 1e-11;
    let f = p.wls(JointVariance::Figaroh);
    assert_eq!(f.status, Status::Solved);
    assert!(close(f.weights[0], 20.42765267971624, t) && close(f.weights[1], 7.898762281388059, t));
    assert_vec(
        "phi",
        &f.phi,
        &[1.5169801153154299, -0.8051577705679794, 2.0047463340926286],
        t,
    );
    assert_vec(
        "std",
        &f.std,
        &[
            0.027189529066764105,
            0.013050969039764082,
            0.02106817821102235,
        ],
        t,
    );
    assert_vec(
        "rel",
        &f.rel_std,
        &[1.7923457791080217, 1.6209207085659232, 1.0509149139089486],
        t,
    );
    assert!(close(f.rmse, 0.09383034908099894, t));
    assert!(close(f.correlation, 0.9984222561366237, t));

    let f = p.wls(JointVariance::Gautier);
    assert_eq!(f.status, Status::Solved);
    assert!(
        close(f.weights[0], 22.752156211025486, t) && close(f.weights[1], 13.852452017380731, t)
    );
    assert_vec(
        "phi",
        &f.phi,
        &[1.5299029250694804, -0.8049890923843461, 2.0053880934123542],
        t,
    );
    assert_vec(
        "std",
        &f.std,
        &[
            0.02183740110117512,
            0.010431118300809937,
            0.015504753583614146,
        ],
        t,
    );
    assert_vec(
        "rel",
        &f.rel_std,
        &[1.427371681126982, 1.2958086512592828, 0.7731547641350242],
        t,
    );
    assert!(close(f.rmse, 0.09160291604343972, t));
    assert!(close(f.correlation, 0.9984605350665414, t));
}

#[test]
fn validation_matches_numpy() {
    let wv: [[f64; 3]; 12] = [
        [0.479, 2.0, 0.3],
        [0.985, 0.907, 0.5],
        [0.746, -1.177, 0.7],
        [-0.058, -1.975, 0.9],
        [-0.818, -0.615, 1.1],
        [-0.959, 1.417, 1.3],
        [-0.374, 1.9, 1.5],
        [0.494, 0.307, 1.7],
        [0.988, -1.622, 1.9],
        [0.734, -1.778, 2.1],
        [-0.075, 0.009, 2.3],
        [-0.828, 1.786, 2.5],
    ];
    let tv = [
        -0.212, 1.683, 3.527, 3.231, 1.521, -0.021, 0.96, 3.864, 6.601, 6.713, 4.479, 2.341,
    ];
    let f = fixed_problem().ols();
    let rows = JointRows::per_joint(&[7, 5]).unwrap();
    let v = f
        .validate(&mat(&wv), &DVector::from_row_slice(&tv), &rows)
        .unwrap();
    let t = 1e-12;
    assert!(close(v.rmse, 0.0628267865474802, t));
    assert!(close(v.rmse_per_joint[0], 0.06981876268445612, t));
    assert!(close(v.rmse_per_joint[1], 0.0514661907179322, t));
    assert!(close(v.correlation, 0.999698335649215, t));
}

// ---------------------------------------------------------------------------------
// Known truth with seeded noise.
// ---------------------------------------------------------------------------------

const SIGMAS: [f64; 3] = [0.05, 0.5, 2.0];
const NS: usize = 300;
const P: usize = 6;

/// A random well-conditioned joint-major regressor (entries N(0,1)), and the true phi.
fn truth() -> (DMatrix<f64>, DVector<f64>) {
    let mut rng = Rng::new(42);
    let w = DMatrix::from_fn(SIGMAS.len() * NS, P, |_, _| rng.normal());
    let phi = DVector::from_fn(P, |i, _| 1.0 + i as f64 * 0.5);
    (w, phi)
}

fn noisy(w: &DMatrix<f64>, phi: &DVector<f64>, seed: u64) -> DVector<f64> {
    let mut rng = Rng::new(seed);
    let mut tau = w * phi;
    for (i, t) in tau.iter_mut().enumerate() {
        *t += SIGMAS[i / NS] * rng.normal();
    }
    tau
}

/// Over 200 noise draws: |phi_hat - phi| < 3 std for ~99.7% of the parameters, the
/// reported std agrees with the spread of phi_hat over the draws (within 20%; the
/// sample std of 200 draws is itself uncertain by ~5%), and WLS beats OLS.
///
/// With i.i.d. random rows the OLS covariance formula (which assumes one noise level)
/// still matches the true sandwich covariance: E[W_j^T W_j] = n_j I for every joint.
#[test]
fn ols_and_wls_recover_known_truth() {
    let (w, phi) = truth();
    let rows = JointRows::uniform(3, NS).unwrap();
    let seeds = 200;
    let (mut in3_ols, mut in3_wls) = (0, 0);
    let mut ols_est = vec![Vec::new(); P];
    let mut wls_est = vec![Vec::new(); P];
    let (mut ols_std, mut wls_std) = (vec![0.0; P], vec![0.0; P]);
    let mut figaroh_w0 = 0.0;
    let mut fig_est = vec![Vec::new(); P];
    let mut fig_std = [0.0; P];
    for s in 0..seeds {
        let tau = noisy(&w, &phi, 1000 + s);
        let pb = LsProblem::new(&w, &tau, rows.clone()).unwrap();
        let o = pb.ols();
        let g = pb.wls(JointVariance::Gautier);
        assert_eq!((o.status, g.status), (Status::Solved, Status::Solved));
        for i in 0..P {
            in3_ols += ((o.phi[i] - phi[i]).abs() < 3.0 * o.std[i]) as usize;
            in3_wls += ((g.phi[i] - phi[i]).abs() < 3.0 * g.std[i]) as usize;
            ols_est[i].push(o.phi[i]);
            wls_est[i].push(g.phi[i]);
            ols_std[i] += o.std[i] / seeds as f64;
            wls_std[i] += g.std[i] / seeds as f64;
        }
        // Gautier's weights follow the per-joint noise: 1/sigma_j within 15% (300 rows).
        for j in 0..3 {
            assert!(
                close(g.weights[j], 1.0 / SIGMAS[j], 0.15),
                "weight {j}: {}",
                g.weights[j]
            );
        }
        let fg = pb.wls(JointVariance::Figaroh);
        figaroh_w0 += fg.weights[0] / seeds as f64;
        for i in 0..P {
            fig_est[i].push(fg.phi[i]);
            fig_std[i] += fg.std[i] / seeds as f64;
        }
    }
    let total = (seeds as usize * P) as f64;
    assert!(
        in3_ols as f64 / total >= 0.98,
        "OLS within 3 std: {in3_ols}/{total}"
    );
    assert!(
        in3_wls as f64 / total >= 0.98,
        "WLS within 3 std: {in3_wls}/{total}"
    );
    let spread = |v: &Vec<f64>, truth: f64| {
        (v.iter().map(|x| (x - truth).powi(2)).sum::<f64>() / v.len() as f64).sqrt()
    };
    for i in 0..P {
        let (so, sw) = (spread(&ols_est[i], phi[i]), spread(&wls_est[i], phi[i]));
        assert!(
            close(ols_std[i], so, 0.2),
            "OLS std {i}: reported {} empirical {so}",
            ols_std[i]
        );
        assert!(
            close(wls_std[i], sw, 0.2),
            "WLS std {i}: reported {} empirical {sw}",
            wls_std[i]
        );
        // With sigma = 0.05 / 0.5 / 2, WLS is far more precise than OLS.
        assert!(
            sw < 0.5 * so,
            "WLS spread {sw} not below half the OLS spread {so}"
        );
    }
    // FIGAROH's rule (global OLS residual) over-estimates the quiet joint's variance
    // here: its residual carries the OLS error (~ sqrt(p * mean sigma^2 / rows) per row
    // = 0.1), larger than its noise 0.05, so its weight falls well below 1/0.05 = 20,
    // and the std it reports is about twice the actual spread (measured: 1.85-2.15).
    assert!(figaroh_w0 < 15.0, "FIGAROH weight of joint 0: {figaroh_w0}");
    for i in 0..P {
        let ratio = fig_std[i] / spread(&fig_est[i], phi[i]);
        assert!(ratio > 1.5, "FIGAROH std / spread {i}: {ratio}");
    }
}

/// Gautier's variance with joint blocks that do not involve every parameter (as in a
/// serial robot: joint j's torque has no term of the bodies before it): joint 1's rows
/// have zero columns 0-1, joint 2's rows only columns 4 and 5 = 2 * column 4. The rank
/// of each block, its degrees of freedom and the weights come out right.
#[test]
fn gautier_variance_with_partial_joint_blocks() {
    let (mut w, phi) = truth();
    for r in NS..2 * NS {
        w[(r, 0)] = 0.0;
        w[(r, 1)] = 0.0;
    }
    for r in 2 * NS..3 * NS {
        for c in 0..4 {
            w[(r, c)] = 0.0;
        }
        w[(r, 5)] = 2.0 * w[(r, 4)];
    }
    let tau = noisy(&w, &phi, 99);
    let pb = LsProblem::new(&w, &tau, JointRows::uniform(3, NS).unwrap()).unwrap();
    let all: Vec<usize> = (0..P).collect();
    let ranks: Vec<usize> = (0..3).map(|j| pb.own_residual(j, &all).1).collect();
    assert_eq!(ranks, vec![6, 4, 1]);
    let f = pb.wls(JointVariance::Gautier);
    assert_eq!(f.status, Status::Solved);
    for j in 0..3 {
        assert!(
            close(f.weights[j], 1.0 / SIGMAS[j], 0.15),
            "weight {j}: {}",
            f.weights[j]
        );
    }
}

#[test]
fn cross_validation_rmse_is_the_noise_level() {
    let (w, phi) = truth();
    let rows = JointRows::uniform(3, NS).unwrap();
    let f = LsProblem::new(&w, &noisy(&w, &phi, 7), rows.clone())
        .unwrap()
        .wls(JointVariance::Gautier);
    let v = f.validate(&w, &noisy(&w, &phi, 8), &rows).unwrap();
    // Each joint's held-out RMSE is its noise level (300 rows: within 15%).
    for j in 0..3 {
        assert!(
            close(v.rmse_per_joint[j], SIGMAS[j], 0.15),
            "joint {j}: {}",
            v.rmse_per_joint[j]
        );
    }
    let overall = (SIGMAS.iter().map(|s| s * s).sum::<f64>() / 3.0).sqrt();
    assert!(close(v.rmse, overall, 0.15));
}

#[test]
fn rank_deficient_regressor_is_a_status() {
    let (mut w, phi) = truth();
    let c = w.column(1).into_owned();
    w.set_column(4, &(c * 2.0));
    let rows = JointRows::uniform(3, NS).unwrap();
    let pb = LsProblem::new(&w, &noisy(&w, &phi, 1), rows).unwrap();
    let f = pb.ols();
    assert_eq!(f.status, Status::RankDeficient);
    assert_eq!(f.rank, P - 1);
    assert!(f.condition_number > 1e12, "cond {}", f.condition_number);
    assert!(f.phi.iter().all(|x| x.is_nan()));
    assert_eq!(pb.wls(JointVariance::Figaroh).status, Status::RankDeficient);
    let e = pb
        .essential(&EssentialOptions::new(StopRule::StdRatio(30.0)).unwrap())
        .unwrap();
    assert_eq!(e.status, EssentialStatus::BaseFitFailed);
}

#[test]
fn square_system_has_no_degrees_of_freedom() {
    let w = DMatrix::from_row_slice(3, 3, &[2.0, 1.0, 0.0, 0.0, 1.0, 1.0, 1.0, 0.0, 3.0]);
    let tau = DVector::from_row_slice(&[3.0, 2.0, 4.0]);
    let f = LsProblem::new(&w, &tau, JointRows::uniform(1, 3).unwrap())
        .unwrap()
        .ols();
    assert_eq!(f.status, Status::NoDegreesOfFreedom);
    assert_vec("phi", &f.phi, &[1.0, 1.0, 1.0], 1e-14);
    assert!(f.std.iter().all(|x| x.is_nan()));
}

#[test]
fn wls_with_an_exactly_fitted_joint_is_a_status() {
    let (mut w, phi) = truth();
    let mut tau = noisy(&w, &phi, 3);
    // Joint 0 has all-zero rows and zero torque: its residual is exactly zero.
    for r in 0..NS {
        w.row_mut(r).fill(0.0);
        tau[r] = 0.0;
    }
    let pb = LsProblem::new(&w, &tau, JointRows::uniform(3, NS).unwrap()).unwrap();
    assert_eq!(pb.ols().status, Status::Solved);
    let f = pb.wls(JointVariance::Figaroh);
    assert_eq!(f.status, Status::JointVarianceUndefined);
    assert_eq!(f.weights[0], 0.0);
}

#[test]
fn column_subset_equals_the_fit_of_the_submatrix() {
    let (w, phi) = truth();
    let rows = JointRows::uniform(3, NS).unwrap();
    let tau = noisy(&w, &phi, 5);
    let pb = LsProblem::new(&w, &tau, rows.clone()).unwrap();
    let cols = [4, 0, 2];
    let weights = [3.0, 1.0, 0.25];
    let f = pb.fit(&cols, &weights, Covariance::Estimated).unwrap();
    let sub = DMatrix::from_fn(w.nrows(), 3, |i, j| w[(i, cols[j])] * weights[i / NS]);
    let direct = LsProblem::new(
        &sub,
        &DVector::from_fn(w.nrows(), |i, _| tau[i] * weights[i / NS]),
        rows,
    )
    .unwrap()
    .ols();
    for i in 0..3 {
        assert!(close(f.phi[i], direct.phi[i], 1e-12));
        assert!(close(f.std[i], direct.std[i], 1e-10));
    }
}

/// The Staubli TX40's base regressor (FIGAROH layout with Ia, fv, fs, off; base columns
/// by `BaseParams`) over `ns` random states, stacked joint-major: a realistic structure
/// (joint j's rows are zero in the columns of the bodies before it and of the other
/// joints' extras) and conditioning.
fn tx40_base_regressor(ns: usize, seed: u64) -> (DMatrix<f64>, JointRows) {
    use figaroh_codegen::base_params::{stacked_regressor, BaseParamOptions, BaseParams};
    use figaroh_codegen::params::{Extras, ParamLayout};
    use figaroh_codegen::{LoadOptions, Model};
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../models/staubli_tx40/tx40_mdh_modified.urdf"
    );
    let model = Model::from_urdf_file(path, &LoadOptions::default()).unwrap();
    let layout = ParamLayout::figaroh(&model, Extras::ALL);
    let base = BaseParams::compute(&model, &layout, &BaseParamOptions::default());
    let opts = BaseParamOptions {
        n_states: ns,
        seed,
        velocity_range: 2.0,
        ..BaseParamOptions::default()
    };
    // `stacked_regressor` rows are state major; reorder joint major.
    let full = stacked_regressor(&model, &layout, &opts);
    let nv = model.nv;
    let w = DMatrix::from_fn(nv * ns, base.rank, |r, c| {
        full[((r % ns) * nv + r / ns, base.independent[c])]
    });
    (w, JointRows::uniform(nv, ns).unwrap())
}

/// On the TX40's base regressor (structural zero columns per joint, cond ~ 1e2-1e3) the
/// compressed OLS equals a dense SVD solve of the whole W (nalgebra), and the WLS
/// recovers the truth within its reported std.
#[test]
fn tx40_structure_matches_dense_svd_solve() {
    let (w, rows) = tx40_base_regressor(400, 5);
    let nb = w.ncols();
    let phi = DVector::from_fn(nb, |i, _| 0.5 + (i % 7) as f64 * 0.25);
    let mut rng = Rng::new(6);
    let sig = [2.0, 1.5, 1.0, 0.3, 0.2, 0.1];
    let mut tau = &w * &phi;
    for (i, t) in tau.iter_mut().enumerate() {
        *t += sig[i / 400] * rng.normal();
    }
    let pb = LsProblem::new(&w, &tau, rows).unwrap();
    let f = pb.ols();
    assert_eq!(f.status, Status::Solved);
    assert!(f.condition_number > 10.0, "cond {}", f.condition_number);
    let dense = w.clone().svd(true, true).solve(&tau, 1e-12).unwrap();
    let err = (&f.phi - &dense).norm() / dense.norm();
    assert!(err < 1e-10, "compressed vs dense: {err}");
    let g = pb.wls(JointVariance::Gautier);
    let inside = (0..nb)
        .filter(|&i| (g.phi[i] - phi[i]).abs() < 4.0 * g.std[i])
        .count();
    assert_eq!(inside, nb, "WLS within 4 std: {inside}/{nb}");
}

/// Joints with fewer rows than columns (and an exact zero inside the data) still give
/// the OLS of the whole stack: compared with a dense SVD solve.
#[test]
fn short_joint_blocks_match_dense_svd_solve() {
    let mut rng = Rng::new(77);
    let counts = [2usize, 9, 1, 5];
    let rows = JointRows::per_joint(&counts).unwrap();
    let mut w = DMatrix::from_fn(rows.n_rows(), 5, |_, _| rng.normal());
    w[(0, 0)] = 0.0; // joint 0: first column [0, x], a skipped-then-filled pattern
    w[(11, 2)] = 0.0;
    let tau = DVector::from_fn(rows.n_rows(), |_, _| rng.normal());
    let f = LsProblem::new(&w, &tau, rows).unwrap().ols();
    assert_eq!(f.status, Status::Solved);
    let dense = w.clone().svd(true, true).solve(&tau, 1e-14).unwrap();
    assert!((&f.phi - &dense).norm() < 1e-12 * dense.norm());
}

// ---------------------------------------------------------------------------------
// Essential parameters.
// ---------------------------------------------------------------------------------

/// Column 3 is irrelevant: true value 0 and a tiny column. It is the one dropped, and
/// the FIGAROH ratio rule then holds (the others have similar sigma%).
#[test]
fn essential_drops_the_irrelevant_parameter() {
    let (mut w, mut phi) = truth();
    w.column_mut(3).scale_mut(1e-3);
    phi[3] = 0.0;
    let rows = JointRows::uniform(3, NS).unwrap();
    let pb = LsProblem::new(&w, &noisy(&w, &phi, 11), rows).unwrap();
    for opts in [
        EssentialOptions::new(StopRule::StdRatio(30.0)).unwrap(),
        EssentialOptions {
            ranking: Ranking::Ols,
            ..EssentialOptions::new(StopRule::MaxRelStd(50.0)).unwrap()
        },
        EssentialOptions {
            refit_weights: true,
            ..EssentialOptions::new(StopRule::StdRatio(30.0)).unwrap()
        },
    ] {
        let e = pb.essential(&opts).unwrap();
        assert_eq!(e.status, EssentialStatus::RuleMet, "{opts:?}");
        assert_eq!(e.kept, vec![0, 1, 2, 4, 5], "{opts:?}");
        assert_eq!(e.history.len(), 2);
        assert_eq!(e.history[1].dropped, Some(3));
        // At the base fit the irrelevant parameter had the largest sigma% and the rule
        // did not hold; after its removal it does.
        assert_eq!(e.history[1].dropped_rel_std, e.history[0].max_rel_std);
        assert!(e.history[0].max_rel_std > 30.0 * e.history[0].min_rel_std);
        assert_eq!(e.ols.columns, e.kept);
        for (k, &c) in e.kept.iter().enumerate() {
            assert!((e.ols.phi[k] - phi[c]).abs() < 4.0 * e.ols.std[k]);
        }
    }
}

/// The residual rule keeps removing while the fit stays within tolerance: dropping the
/// irrelevant column costs nothing, dropping any real one costs far more than 1%.
#[test]
fn essential_residual_rule_stops_before_degrading_the_fit() {
    let (mut w, mut phi) = truth();
    w.column_mut(3).scale_mut(1e-3);
    phi[3] = 0.0;
    let rows = JointRows::uniform(3, NS).unwrap();
    let pb = LsProblem::new(&w, &noisy(&w, &phi, 12), rows).unwrap();
    let e = pb
        .essential(&EssentialOptions::new(StopRule::ResidualIncrease(0.01)).unwrap())
        .unwrap();
    assert_eq!(e.status, EssentialStatus::RuleMet);
    assert_eq!(e.kept, vec![0, 1, 2, 4, 5]);
    let base = e.history[0].relative_residual;
    assert!(e.history[1].relative_residual <= 1.01 * base);
    // min_params stops the FIGAROH rule early when it cannot be met.
    let opts = EssentialOptions {
        min_params: 6,
        ..EssentialOptions::new(StopRule::StdRatio(30.0)).unwrap()
    };
    let e = pb.essential(&opts).unwrap();
    assert_eq!((e.status, e.kept.len()), (EssentialStatus::MinParams, 6));
}

// ---------------------------------------------------------------------------------
// TLS with a known payload.
// ---------------------------------------------------------------------------------

struct TlsCase {
    wu: DMatrix<f64>,
    wl: DMatrix<f64>,
    p: DMatrix<f64>,
    c: DVector<f64>,
    yu: DVector<f64>,
    yl: DVector<f64>,
    rows: JointRows,
    phi: DVector<f64>,
    php: DVector<f64>,
    gains: Vec<f64>,
    mass: f64,
}

fn tls_case(noise: f64, seed: u64) -> TlsCase {
    let (nj, ns, nb, k) = (3, 400, 5, 2);
    let mut rng = Rng::new(seed);
    let wu = DMatrix::from_fn(nj * ns, nb, |_, _| rng.normal());
    let wl = DMatrix::from_fn(nj * ns, nb, |_, _| rng.normal());
    let p = DMatrix::from_fn(nj * ns, k, |_, _| rng.normal());
    let c = DVector::from_fn(nj * ns, |_, _| rng.normal());
    let phi = DVector::from_fn(nb, |i, _| 0.5 + 0.3 * i as f64);
    let php = DVector::from_row_slice(&[0.2, -0.4]);
    let gains = vec![2.0, 0.5, 8.0];
    let mass = 1.5;
    let tu = &wu * &phi;
    let tl = &wl * &phi + &p * &php + &c * mass;
    let yu = DVector::from_fn(nj * ns, |i, _| tu[i] / gains[i / ns] + noise * rng.normal());
    let yl = DVector::from_fn(nj * ns, |i, _| tl[i] / gains[i / ns] + noise * rng.normal());
    TlsCase {
        wu,
        wl,
        p,
        c,
        yu,
        yl,
        rows: JointRows::uniform(nj, ns).unwrap(),
        phi,
        php,
        gains,
        mass,
    }
}

fn tls_input(t: &TlsCase) -> TlsInput<'_> {
    TlsInput {
        w_unloaded: &t.wu,
        y_unloaded: &t.yu,
        rows_unloaded: &t.rows,
        w_loaded: &t.wl,
        y_loaded: &t.yl,
        rows_loaded: &t.rows,
        payload: &t.p,
        mass_column: &t.c,
        mass: t.mass,
    }
}

#[test]
fn tls_recovers_gains_from_noise_free_data() {
    let t = tls_case(0.0, 21);
    let s = TlsProblem::new(&tls_input(&t)).unwrap().solve();
    assert_eq!(s.status, TlsStatus::Solved);
    for j in 0..3 {
        assert!(
            close(s.gains[j], t.gains[j], 1e-10),
            "gain {j}: {}",
            s.gains[j]
        );
    }
    assert_vec("phi", &s.phi, t.phi.as_slice(), 1e-10);
    assert_vec("payload", &s.payload, t.php.as_slice(), 1e-10);
    assert_eq!(s.mass, t.mass);
}

/// Equilibrated columns: the same exact answer on noise-free data, and answers that do
/// not depend on the units of a signal (a joint's signal in mA instead of A).
#[test]
fn tls_equilibrated_is_exact_and_unit_free() {
    let t = tls_case(0.0, 21);
    let s = TlsProblem::new(&tls_input(&t))
        .unwrap()
        .equilibrated()
        .solve();
    assert_eq!(s.status, TlsStatus::Solved);
    for j in 0..3 {
        assert!(
            close(s.gains[j], t.gains[j], 1e-10),
            "gain {j}: {}",
            s.gains[j]
        );
    }
    assert_vec("phi", &s.phi, t.phi.as_slice(), 1e-10);
    assert_vec("payload", &s.payload, t.php.as_slice(), 1e-10);
    let mut n = tls_case(0.01, 22);
    let a = TlsProblem::new(&tls_input(&n))
        .unwrap()
        .equilibrated()
        .solve();
    // Joint 0's signal in thousandths: its gain divides by 1000, nothing else moves.
    let r0 = n.rows.range(0);
    n.yu.rows_range_mut(r0.clone()).scale_mut(1000.0);
    n.yl.rows_range_mut(r0).scale_mut(1000.0);
    let b = TlsProblem::new(&tls_input(&n))
        .unwrap()
        .equilibrated()
        .solve();
    assert!(
        close(b.gains[0] * 1000.0, a.gains[0], 1e-9),
        "{} {}",
        b.gains[0],
        a.gains[0]
    );
    assert_vec("phi", &b.phi, a.phi.as_slice(), 1e-9);
}

/// Signal noise of 0.01 against signals of std ~1 (>= 0.1 for the joint of gain 8),
/// 1200 rows per experiment: first-order error of a gain ~ noise / (signal std *
/// sqrt(rows per joint)) < 1e-3 relative; we allow 1% (TLS adds an O(noise^2) bias).
#[test]
fn tls_recovers_gains_from_noisy_data() {
    for seed in [22, 23, 24] {
        let t = tls_case(0.01, seed);
        let s = TlsProblem::new(&tls_input(&t)).unwrap().solve();
        assert_eq!(s.status, TlsStatus::Solved);
        for j in 0..3 {
            assert!(
                close(s.gains[j], t.gains[j], 0.01),
                "seed {seed} gain {j}: {}",
                s.gains[j]
            );
        }
        assert_vec("phi", &s.phi, t.phi.as_slice(), 0.01);
    }
}

/// numpy on FIGAROH's formulation (`build_total_regressor_current`): 2 joints x 6
/// samples per experiment, 2 base columns, 1 payload column, noisy signals:
///
///   i = np.arange(12.0)
///   Wu = np.round(np.c_[np.sin(1.1*i), 1.0 + 0.2*np.cos(0.6*i)], 3)
///   Wl = np.round(np.c_[np.sin(0.8*i+0.3), 1.0 + 0.3*np.cos(0.9*i)], 3)
///   P = np.round(np.cos(1.7*i+0.4).reshape(-1,1), 3)
///   c = np.round(0.5 + 0.4*np.sin(0.5*i), 3)
///   phi = [1.2, 0.7]; php = [0.3]; mass = 1.5; K = np.r_[np.full(6, 2.0), np.full(6, 0.5)]
///   yu = np.round((Wu @ phi) / K + 0.002*np.sin(7.0*i), 4)
///   yl = np.round((Wl @ phi + P @ php + c*mass) / K + 0.002*np.cos(6.0*i), 4)
///   Y(y) = 12x2, y[:6] in column 0 rows 0..6, y[6:] in column 1 rows 6..12
///   A = np.block([[-Wu, Y(yu), 0, 0], [-Wl, Y(yl), -P, -c]])
///   U, S, Vh = np.linalg.svd(A, full_matrices=False); V = Vh.T
///   x = mass * V[:, -1] / V[-1, -1]
#[test]
#[allow(clippy::approx_constant)] // 0.7853 is a data value printed by numpy, not pi/4
fn tls_matches_numpy() {
    let wu = [
        [0.0, 1.2],
        [0.891, 1.165],
        [0.808, 1.072],
        [-0.158, 0.955],
        [-0.952, 0.853],
        [-0.706, 0.802],
        [0.312, 0.821],
        [0.988, 0.902],
        [0.585, 1.017],
        [-0.458, 1.127],
        [-1.0, 1.192],
        [-0.45, 1.19],
    ];
    let wl = [
        [0.296, 1.3],
        [0.891, 1.186],
        [0.946, 0.932],
        [0.427, 0.729],
        [-0.351, 0.731],
        [-0.916, 0.937],
        [-0.926, 1.19],
        [-0.374, 1.3],
        [0.405, 1.183],
        [0.938, 0.927],
        [0.902, 0.727],
        [0.319, 0.733],
    ];
    let p = [
        0.921, -0.505, -0.791, 0.709, 0.608, -0.865, -0.385, 0.965, 0.137, -1.0, 0.121, 0.969,
    ];
    let c = [
        0.5, 0.692, 0.837, 0.899, 0.864, 0.739, 0.556, 0.36, 0.197, 0.109, 0.116, 0.218,
    ];
    let yu = [
        0.42, 0.9437, 0.862, 0.2411, -0.2721, -0.1438, 1.8964, 3.6321, 2.8268, 0.4789, -0.7297,
        0.588,
    ];
    let yl = [
        1.1478, 1.3949, 1.4046, 1.2933, 0.7853, 0.2032, 0.8803, 2.5806, 3.3001, 3.2743, 3.6013,
        3.0252,
    ];
    let m2 = |a: &[[f64; 2]; 12]| DMatrix::from_fn(12, 2, |i, j| a[i][j]);
    let (wu, wl) = (m2(&wu), m2(&wl));
    let p = DMatrix::from_column_slice(12, 1, &p);
    let (c, yu, yl) = (
        DVector::from_row_slice(&c),
        DVector::from_row_slice(&yu),
        DVector::from_row_slice(&yl),
    );
    let rows = JointRows::uniform(2, 6).unwrap();
    let input = TlsInput {
        w_unloaded: &wu,
        y_unloaded: &yu,
        rows_unloaded: &rows,
        w_loaded: &wl,
        y_loaded: &yl,
        rows_loaded: &rows,
        payload: &p,
        mass_column: &c,
        mass: 1.5,
    };
    let s = TlsProblem::new(&input).unwrap().solve();
    assert_eq!(s.status, TlsStatus::Solved);
    let t = 1e-10;
    assert_vec("phi", &s.phi, &[1.2007141525562928, 0.7010380467775517], t);
    assert_vec(
        "gains",
        &s.gains,
        &[1.9985142518728582, 0.50070130252455],
        t,
    );
    assert_vec("payload", &s.payload, &[0.3002356405639785], t);
    assert_vec(
        "S",
        &s.singular_values,
        &[
            9.455560198769671,
            4.788978600223681,
            3.5472098785478456,
            2.527056379111757,
            1.5921922333849374,
            0.0013748870403461023,
        ],
        1e-10,
    );
    assert!(close(s.residual_norm, 0.004012708879900044, 1e-8));
}

#[test]
fn tls_unexcited_payload_parameter_is_a_status() {
    let mut t = tls_case(0.0, 25);
    t.p.column_mut(1).fill(0.0);
    let tl = &t.wl * &t.phi + &t.p * &t.php + &t.c * t.mass;
    t.yl = DVector::from_fn(tl.len(), |i, _| tl[i] / t.gains[i / 400]);
    let s = TlsProblem::new(&tls_input(&t)).unwrap().solve();
    assert_eq!(s.status, TlsStatus::NotUnique);
    assert!(s.gains.iter().all(|g| g.is_nan()));
}

// ---------------------------------------------------------------------------------
// Invalid inputs: one test per bad shape or option.
// ---------------------------------------------------------------------------------

fn small() -> (DMatrix<f64>, DVector<f64>) {
    (mat(&W_FIX), DVector::from_row_slice(&TAU_FIX))
}

#[test]
fn error_layout_without_joints() {
    assert_eq!(JointRows::uniform(0, 5), Err(SolveError::NoJoints));
    assert_eq!(JointRows::per_joint(&[]), Err(SolveError::NoJoints));
}

#[test]
fn error_joint_without_rows() {
    assert_eq!(
        JointRows::per_joint(&[3, 0]),
        Err(SolveError::EmptyJoint { joint: 1 })
    );
    assert_eq!(
        JointRows::uniform(2, 0),
        Err(SolveError::EmptyJoint { joint: 0 })
    );
}

#[test]
fn error_w_rows_differ_from_layout() {
    let (w, tau) = small();
    let e = LsProblem::new(&w, &tau, JointRows::uniform(2, 5).unwrap()).unwrap_err();
    assert_eq!(
        e,
        SolveError::RowMismatch {
            what: "W",
            expected: 10,
            found: 12
        }
    );
    assert_eq!(e.to_string(), "W has 12 rows, expected 10");
}

#[test]
fn error_tau_length_differs() {
    let (w, _) = small();
    let tau = DVector::zeros(11);
    let e = LsProblem::new(&w, &tau, JointRows::uniform(2, 6).unwrap()).unwrap_err();
    assert_eq!(
        e,
        SolveError::RowMismatch {
            what: "tau",
            expected: 12,
            found: 11
        }
    );
}

#[test]
fn error_w_without_columns() {
    let w = DMatrix::zeros(4, 0);
    let e = LsProblem::new(&w, &DVector::zeros(4), JointRows::uniform(1, 4).unwrap()).unwrap_err();
    assert_eq!(e, SolveError::NoColumns { what: "W" });
}

#[test]
fn error_fewer_rows_than_columns() {
    let w = DMatrix::zeros(2, 3);
    let e = LsProblem::new(&w, &DVector::zeros(2), JointRows::uniform(1, 2).unwrap()).unwrap_err();
    assert_eq!(
        e,
        SolveError::TooFewRows {
            what: "W",
            rows: 2,
            cols: 3
        }
    );
}

#[test]
fn error_non_finite_entries() {
    let (mut w, mut tau) = small();
    let rows = JointRows::uniform(2, 6).unwrap();
    w[(4, 2)] = f64::NAN;
    match LsProblem::new(&w, &tau, rows.clone()).unwrap_err() {
        SolveError::NonFinite {
            what: "W",
            row: 4,
            col: 2,
            ..
        } => {}
        e => panic!("{e}"),
    }
    w[(4, 2)] = 1.0;
    tau[7] = f64::INFINITY;
    match LsProblem::new(&w, &tau, rows).unwrap_err() {
        SolveError::NonFinite {
            what: "tau",
            row: 7,
            col: 0,
            ..
        } => {}
        e => panic!("{e}"),
    }
}

#[test]
fn error_bad_fit_columns_or_weights() {
    let pb = fixed_problem();
    let e = pb
        .fit(&[0, 3], &[1.0, 1.0], Covariance::Estimated)
        .unwrap_err();
    assert_eq!(
        e,
        SolveError::BadColumn {
            what: "columns",
            index: 3,
            cols: 3
        }
    );
    let e = pb
        .fit(&[1, 1], &[1.0, 1.0], Covariance::Estimated)
        .unwrap_err();
    assert_eq!(
        e,
        SolveError::BadColumn {
            what: "columns",
            index: 1,
            cols: 3
        }
    );
    assert_eq!(
        pb.fit(&[], &[1.0, 1.0], Covariance::Estimated).unwrap_err(),
        SolveError::NoColumns { what: "columns" }
    );
    let e = pb.fit(&[0], &[1.0], Covariance::Estimated).unwrap_err();
    assert!(
        matches!(
            e,
            SolveError::RowMismatch {
                expected: 2,
                found: 1,
                ..
            }
        ),
        "{e}"
    );
    let e = pb
        .fit(&[0], &[1.0, -2.0], Covariance::Estimated)
        .unwrap_err();
    assert!(
        matches!(e, SolveError::BadOption { what: "weight", .. }),
        "{e}"
    );
}

#[test]
fn error_validation_shapes() {
    let f = fixed_problem().ols();
    let rows = JointRows::uniform(2, 6).unwrap();
    let (w, tau) = small();
    let narrow = w.columns(0, 2).into_owned();
    assert_eq!(
        f.validate(&narrow, &tau, &rows).unwrap_err(),
        SolveError::ColumnMismatch {
            what: "W_val",
            expected: 3,
            found: 2
        }
    );
    assert!(matches!(
        f.validate(&w, &tau, &JointRows::uniform(2, 5).unwrap())
            .unwrap_err(),
        SolveError::RowMismatch { what: "W_val", .. }
    ));
    assert!(matches!(
        f.validate(&w, &DVector::zeros(3), &rows).unwrap_err(),
        SolveError::RowMismatch {
            what: "tau_val",
            ..
        }
    ));
}

#[test]
fn error_essential_options() {
    for rule in [
        StopRule::StdRatio(1.0),
        StopRule::StdRatio(f64::NAN),
        StopRule::MaxRelStd(0.0),
        StopRule::ResidualIncrease(-0.1),
    ] {
        assert!(
            matches!(
                EssentialOptions::new(rule),
                Err(SolveError::BadOption { .. })
            ),
            "{rule:?}"
        );
    }
    let pb = fixed_problem();
    let opts = EssentialOptions {
        min_params: 0,
        ..EssentialOptions::new(StopRule::StdRatio(30.0)).unwrap()
    };
    assert!(matches!(
        pb.essential(&opts),
        Err(SolveError::BadOption { .. })
    ));
}

#[test]
fn error_tls_shapes() {
    let t = tls_case(0.0, 30);
    let ok = tls_input(&t);
    let narrow = t.wl.columns(0, 4).into_owned();
    let e = TlsProblem::new(&TlsInput {
        w_loaded: &narrow,
        ..ok
    })
    .unwrap_err();
    assert_eq!(
        e,
        SolveError::ColumnMismatch {
            what: "w_loaded",
            expected: 5,
            found: 4
        }
    );
    let short = t.p.rows(0, 10).into_owned();
    assert!(matches!(
        TlsProblem::new(&TlsInput {
            payload: &short,
            ..ok
        })
        .unwrap_err(),
        SolveError::RowMismatch {
            what: "payload",
            ..
        }
    ));
    let c = DVector::zeros(3);
    assert!(matches!(
        TlsProblem::new(&TlsInput {
            mass_column: &c,
            ..ok
        })
        .unwrap_err(),
        SolveError::RowMismatch {
            what: "mass_column",
            ..
        }
    ));
    let y = DVector::zeros(3);
    assert!(matches!(
        TlsProblem::new(&TlsInput {
            y_unloaded: &y,
            ..ok
        })
        .unwrap_err(),
        SolveError::RowMismatch {
            what: "y_unloaded",
            ..
        }
    ));
    let two = JointRows::uniform(2, 600).unwrap();
    assert!(matches!(
        TlsProblem::new(&TlsInput {
            rows_loaded: &two,
            ..ok
        })
        .unwrap_err(),
        SolveError::RowMismatch {
            what: "rows_loaded (joints)",
            ..
        }
    ));
    assert!(matches!(
        TlsProblem::new(&TlsInput { mass: 0.0, ..ok }).unwrap_err(),
        SolveError::BadOption { what: "mass", .. }
    ));
}
