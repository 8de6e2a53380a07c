//! Physically consistent identification (issue 6) on known truth: torques simulated
//! from a URDF whose every body was perturbed by up to 30% (and kept physical), with
//! noise; the standard parameters must be physical, reproduce held-out torques within
//! the noise level, and give back the plain WLS base parameters within their sigma.

use figaroh_codegen::algo::GRAVITY;
use figaroh_codegen::base_params::BaseParams;
use figaroh_codegen::model::{Inertia, JointKind};
use figaroh_codegen::params::{
    regressor_into, Column, Extras, JointParam, ParamLayout, RegressorWorkspace,
};
use figaroh_codegen::sampling::{sampling_range, Rng};
use figaroh_codegen::{LoadOptions, Model};
use figaroh_runtime::physical::{
    min_pseudo_inertia_eigenvalue, solve_physical, solve_physical_base, Formulation,
    PhysicalOptions, PhysicalStatus, Prior,
};
use figaroh_runtime::solve::{Covariance, JointRows, JointVariance, LsProblem};
use nalgebra::{DMatrix, DVector, Matrix3, SymmetricEigen};
use std::path::PathBuf;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn load(rel: &str) -> Model {
    Model::from_urdf_file(root().join(rel), &LoadOptions::default()).unwrap()
}

/// The body with mass, centre-of-mass components and principal moments each scaled by
/// `1 + u`, `u` uniform in `[-0.3, 0.3]`, principal axes kept; redrawn until the
/// moments obey the triangle inequality. A massless body stays massless.
fn perturb(b: &Inertia, rng: &mut Rng) -> Inertia {
    perturb_by(b, rng, 0.3)
}

/// [`perturb`] with `u` uniform in `[-frac, frac]`.
pub(crate) fn perturb_by(b: &Inertia, rng: &mut Rng, frac: f64) -> Inertia {
    if b.mass == 0.0 {
        return *b;
    }
    let ic = Matrix3::from_fn(|r, c| b.inertia_com[r][c]);
    let e = SymmetricEigen::new(ic);
    loop {
        let mut s = |x: f64| x * (1.0 + rng.range(-frac, frac));
        let mass = s(b.mass);
        let com = [s(b.com[0]), s(b.com[1]), s(b.com[2])];
        let d: Vec<f64> = e.eigenvalues.iter().map(|&l| s(l.max(0.0))).collect();
        let mut sorted = d.clone();
        sorted.sort_by(|a, b| a.total_cmp(b));
        if sorted[0] + sorted[1] < sorted[2] {
            continue;
        }
        let dm = Matrix3::from_diagonal(&nalgebra::Vector3::new(d[0], d[1], d[2]));
        let i = e.eigenvectors * dm * e.eigenvectors.transpose();
        return Inertia {
            mass,
            com,
            inertia_com: std::array::from_fn(|r| std::array::from_fn(|c| i[(r, c)])),
        };
    }
}

/// A joint's motion: centre, scale, (amplitude, phase) of each harmonic.
type Harmonics = (f64, f64, Vec<(f64, f64)>);

/// A robot, the joints that move (and whose torques are measured), its layout and the
/// true parameter values.
struct Sim {
    model: Model,
    layout: ParamLayout,
    moving: Vec<usize>,
    truth: Vec<f64>,
    nominal: Vec<f64>,
}

impl Sim {
    fn new(rel: &str, moving: Vec<usize>, extras: Extras, seed: u64) -> Sim {
        let model = load(rel);
        let layout = ParamLayout::figaroh(&model, extras);
        let mut rng = Rng::new(seed);
        let bodies: Vec<Inertia> = model
            .joints
            .iter()
            .map(|j| perturb(&j.body, &mut rng))
            .collect();
        let mut truth_model = model.clone();
        for (j, b) in truth_model.joints.iter_mut().zip(&bodies) {
            j.body = *b;
        }
        let truth = layout.nominal(&truth_model, |j, p| {
            let k = j as f64;
            match p {
                JointParam::Ia => 0.05 + 0.01 * k,
                JointParam::Fv => 1.0 + 0.3 * k,
                JointParam::Fs => 0.8 + 0.2 * k,
                JointParam::Off => 0.1 - 0.05 * k,
            }
        });
        // The reference: the URDF's bodies, friction unknown (0).
        let nominal = layout.nominal(&model, |_, _| 0.0);
        Sim {
            model,
            layout,
            moving,
            truth,
            nominal,
        }
    }

    /// `n` samples (at 100 Hz) of a sum-of-sines motion of the moving joints: the
    /// full regressor (joint-major rows, moving joints only) and the torques of the
    /// true parameters, plus noise `noise[j]` on joint `j`'s rows.
    fn record(
        &self,
        n: usize,
        seed: u64,
        noise: &[f64],
    ) -> (DMatrix<f64>, DVector<f64>, DVector<f64>) {
        let m = &self.model;
        let p = self.layout.len();
        let nm = self.moving.len();
        let mut rng = Rng::new(seed);
        // Per moving joint: centre, and 4 harmonics of a 12.5 s period.
        let w0 = 2.0 * std::f64::consts::PI / 12.5;
        let coeffs: Vec<Harmonics> = self
            .moving
            .iter()
            .map(|&j| {
                let (lo, hi) = sampling_range(m, j);
                let (lo, hi) = (lo.max(-2.5), hi.min(2.5));
                let c = 0.5 * (lo + hi);
                let amp = 0.4 * (hi - lo);
                let h: Vec<(f64, f64)> = (0..4)
                    .map(|_| (rng.range(-1.0, 1.0), rng.range(0.0, 6.3)))
                    .collect();
                let s: f64 = h.iter().map(|x| x.0.abs()).sum();
                (c, amp / s, h)
            })
            .collect();
        let mut w = DMatrix::zeros(nm * n, p);
        let mut tau = DVector::zeros(nm * n);
        let mut rws = RegressorWorkspace::new(m);
        let mut y = vec![0.0; m.nv * p];
        for t in 0..n {
            let time = t as f64 * 0.01;
            let mut q = m.neutral();
            let mut v = vec![0.0; m.nv];
            let mut a = vec![0.0; m.nv];
            for (k, &j) in self.moving.iter().enumerate() {
                let (c, sc, h) = &coeffs[k];
                let (mut x, mut dx, mut ddx) = (*c, 0.0, 0.0);
                for (l, &(amp, ph)) in h.iter().enumerate() {
                    let wl = w0 * (l + 1) as f64;
                    x += sc * amp * (wl * time + ph).sin();
                    dx += sc * amp * wl * (wl * time + ph).cos();
                    ddx -= sc * amp * wl * wl * (wl * time + ph).sin();
                }
                let jt = &m.joints[j];
                assert!(matches!(
                    jt.kind,
                    JointKind::Revolute(_) | JointKind::Prismatic(_)
                ));
                q[jt.idx_q] = x;
                v[jt.idx_v] = dx;
                a[jt.idx_v] = ddx;
            }
            regressor_into(m, &self.layout, &mut rws, &q, &v, &a, GRAVITY, &mut y);
            for (k, &j) in self.moving.iter().enumerate() {
                let r = m.joints[j].idx_v;
                let row = k * n + t;
                for c in 0..p {
                    w[(row, c)] = y[r * p + c];
                }
            }
        }
        let clean = &w * DVector::from_column_slice(&self.truth);
        for k in 0..nm {
            for t in 0..n {
                tau[k * n + t] = clean[k * n + t] + noise[k] * rng.normal();
            }
        }
        (w, tau, clean)
    }
}

struct Outcome {
    rmse_train_phys: Vec<f64>,
    rmse_train_wls: Vec<f64>,
    rmse_val_phys: Vec<f64>,
    rmse_val_wls: Vec<f64>,
    time_compress: f64,
    time_phys: f64,
    time_wls: f64,
}

/// Identifies `sim` from `n` noisy samples, checks the criteria, and returns
/// the figures.
fn known_truth(sim: &Sim, n: usize, noise: &[f64], opts: PhysicalOptions) -> Outcome {
    let nm = sim.moving.len();
    let rows = JointRows::uniform(nm, n).unwrap();
    let (w, tau, _) = sim.record(n, 11, noise);
    let (wv, tauv, cleanv) = sim.record(n, 12, noise);

    // The base parameters of this excitation (only some joints may move).
    let base = BaseParams::from_stacked(&w, 1e-8);
    let ind = &base.independent;
    // Plain WLS on the base columns (Gautier's joint variances).
    let t0 = std::time::Instant::now();
    let ls = LsProblem::new(&w, &tau, rows.clone()).unwrap();
    let time_compress = t0.elapsed().as_secs_f64();
    let ols = ls.fit(ind, &vec![1.0; nm], Covariance::Estimated).unwrap();
    let weights = ls.wls_weights(&ols, JointVariance::Gautier).unwrap();
    let wls = ls.fit(ind, &weights, Covariance::FromWeights).unwrap();
    let time_wls = t0.elapsed().as_secs_f64() - time_compress;

    let sol = solve_physical(
        &ls,
        &sim.model,
        &sim.layout,
        &sim.nominal,
        &PhysicalOptions {
            weights: Some(weights.clone()),
            ..opts.clone()
        },
    )
    .unwrap();
    assert!(
        matches!(
            sol.status,
            PhysicalStatus::Solved | PhysicalStatus::AlmostSolved
        ),
        "{:?}",
        sol.solver_status
    );

    // The same from the base regressor (W_b and beta instead of W).
    let wb = DMatrix::from_fn(w.nrows(), ind.len(), |r, c| w[(r, ind[c])]);
    let lsb = LsProblem::new(&wb, &tau, rows.clone()).unwrap();
    let solb = solve_physical_base(
        &lsb,
        &base,
        &sim.model,
        &sim.layout,
        &sim.nominal,
        &PhysicalOptions {
            weights: Some(weights.clone()),
            ..opts.clone()
        },
    )
    .unwrap();
    let d_torque = (&w * (&solb.phi - &sol.phi)).norm() / (&w * &sol.phi).norm();
    let d_obj = (solb.data_term + solb.prior_term) / (sol.data_term + sol.prior_term) - 1.0;
    eprintln!("base-regressor solve: torques differ by {d_torque:.1e}, objective by {d_obj:.1e}");
    assert!(d_torque < 1e-7 && d_obj.abs() < 1e-9, "{d_torque} {d_obj}");

    // Every body physical: pseudo-inertia PSD, triangle inequalities.
    for b in &sol.bodies {
        assert!(
            b.min_pseudo_inertia_eigenvalue >= -1e-9,
            "{}: {}",
            b.joint,
            b.min_pseudo_inertia_eigenvalue
        );
        assert_eq!(
            min_pseudo_inertia_eigenvalue(&b.params),
            b.min_pseudo_inertia_eigenvalue
        );
        assert!(b.defect.is_none(), "{}: {:?}", b.joint, b.defect);
    }

    // Held-out motion: within the noise level.
    let lsv = LsProblem::new(&wv, &tauv, rows.clone()).unwrap();
    let all: Vec<usize> = (0..sim.layout.len()).collect();
    let val = lsv.evaluate(&all, &sol.phi).unwrap();
    let wls_val = wls.validate(&wv, &tauv, &rows).unwrap();
    let pred = &wv * &sol.phi - &cleanv;
    for k in 0..nm {
        let e = pred.rows_range(rows.range(k)).norm() / (n as f64).sqrt();
        // The prediction error against the noiseless torques is small against the
        // noise, and the RMSE against the measured ones is the noise level.
        assert!(
            e < 0.2 * noise[k],
            "joint {k}: error {e} vs noise {}",
            noise[k]
        );
        assert!(
            val.rmse_per_joint[k] < 1.05 * noise[k],
            "joint {k}: {} vs noise {}",
            val.rmse_per_joint[k],
            noise[k]
        );
    }

    // Base parameters of the physical solution vs plain WLS, within its sigma.
    let phys_base = base.base_values(sol.phi.as_slice());
    let true_base = base.base_values(&sim.truth);
    let names = sim
        .layout
        .names(&sim.model, figaroh_codegen::params::NameStyle::Figaroh);
    let expr = base.expressions(&names);
    // Within their sigma. In base-parameter coordinates the data term is the
    // Mahalanobis distance to the WLS estimate w, `(b - w)^T M (b - w)` with
    // `M = cov^-1`, so the physical base parameters p are (but for the tiny prior) the
    // M-projection of w on the physically realisable set, which is convex and holds the
    // truth t. Hence d(p, w) <= d(t, w) (p moved less than the noise did) and
    // d(p, t) <= d(w, t) (the constraints only bring the estimate nearer the truth);
    // d(t, w)^2 is a chi-square with one degree per base parameter. Per parameter, the
    // departures in units of WLS's sigma have an RMS below 1 and none reaches 2.
    let mut worst: f64 = 0.0;
    let mut ss = 0.0;
    for (i, pb) in phys_base.iter().enumerate() {
        let z = (pb - wls.phi[i]) / wls.std[i];
        worst = worst.max(z.abs());
        ss += z * z;
        if z.abs() > 1.0 {
            eprintln!(
                "  {:<50} phys-wls {z:+.2} wls-true {:+.2} phys-true {:+.2} (sigma {:.2e})",
                expr[i].chars().take(50).collect::<String>(),
                (wls.phi[i] - true_base[i]) / wls.std[i],
                (pb - true_base[i]) / wls.std[i],
                wls.std[i]
            );
        }
    }
    let chol = wls.covariance.clone().cholesky().unwrap();
    let pv = DVector::from_vec(phys_base.clone());
    let tv = DVector::from_vec(true_base.clone());
    let dist = |a: &DVector<f64>, b: &DVector<f64>| {
        let d = a - b;
        d.dot(&chol.solve(&d)).sqrt()
    };
    let (d_pw, d_tw, d_pt) = (dist(&pv, &wls.phi), dist(&tv, &wls.phi), dist(&pv, &tv));
    eprintln!(
        "{}: Mahalanobis d(phys, wls) {d_pw:.2}, d(true, wls) {d_tw:.2}, d(phys, true) {d_pt:.2}",
        sim.model.name
    );
    assert!(d_pw <= d_tw && d_pt <= d_tw, "{d_pw} {d_pt} {d_tw}");
    let rms = (ss / phys_base.len() as f64).sqrt();
    eprintln!(
        "{}: {} base parameters; active {:?}; solve {:.3} s ({} iterations), min eigenvalue \
         {:.3e}, primal residual {:.1e}",
        sim.model.name,
        phys_base.len(),
        sol.active_constraints(),
        sol.solve_time,
        sol.iterations,
        sol.min_eigenvalue(),
        sol.primal_residual
    );
    eprintln!(
        "{}: |phys - wls| / sigma: RMS {rms:.3}, worst {worst:.3}",
        sim.model.name
    );
    assert!(rms < 1.0 && worst < 2.0, "rms {rms}, worst {worst}");

    Outcome {
        rmse_train_phys: sol.fit.rmse_per_joint.clone(),
        rmse_train_wls: wls.rmse_per_joint.clone(),
        rmse_val_phys: val.rmse_per_joint.clone(),
        rmse_val_wls: wls_val.rmse_per_joint.clone(),
        time_compress,
        time_phys: sol.solve_time,
        time_wls,
    }
}

fn report(name: &str, o: &Outcome) {
    eprintln!("{name} RMSE per joint [N m or N]:");
    eprintln!("  train phys {:?}", o.rmse_train_phys);
    eprintln!("  train wls  {:?}", o.rmse_train_wls);
    eprintln!("  val   phys {:?}", o.rmse_val_phys);
    eprintln!("  val   wls  {:?}", o.rmse_val_wls);
    eprintln!(
        "  time: QR compression (shared) {:.3} s, then WLS {:.4} s, physical {:.4} s",
        o.time_compress, o.time_wls, o.time_phys
    );
}

#[test]
fn tx40_known_truth() {
    let sim = Sim::new(
        "models/staubli_tx40/tx40_mdh_modified.urdf",
        (0..6).collect(),
        Extras::ALL,
        7,
    );
    let noise = [0.5, 0.5, 0.3, 0.05, 0.05, 0.02];
    let o = known_truth(&sim, 3000, &noise, PhysicalOptions::default());
    report("TX40", &o);
}

#[test]
fn tiago_arm_known_truth() {
    let model = load("tests/fixtures/urdf/tiago_no_hand.urdf");
    let arm: Vec<usize> = (0..8).collect();
    assert_eq!(model.joints[7].name, "arm_7_joint");
    let extras = Extras {
        actuator_inertia: true,
        viscous_friction: true,
        coulomb_friction: true,
        offset: false,
    };
    let sim = Sim::new("tests/fixtures/urdf/tiago_no_hand.urdf", arm, extras, 9);
    let noise = [1.0, 0.2, 0.2, 0.1, 0.1, 0.02, 0.02, 0.01];
    let o = known_truth(&sim, 3000, &noise, PhysicalOptions::default());
    report("TIAGo", &o);
}

/// The columns of the layout are the standard ones plus extras.
#[test]
fn layout_has_bodies() {
    let m = load("models/staubli_tx40/tx40_mdh_modified.urdf");
    let l = ParamLayout::figaroh(&m, Extras::ALL);
    assert_eq!(
        l.columns
            .iter()
            .filter(|c| matches!(c, Column::Std { .. }))
            .count(),
        60
    );
    let _ = Formulation::PseudoInertia;
}

/// A small problem where constraints bind: UR10, 40 random states, strong noise,
/// mass bounds, centre-of-mass boxes, the total mass, friction >= 0 (joint 1's true
/// viscous friction is 0), and a reference far from the truth.
struct Small {
    model: Model,
    layout: ParamLayout,
    w: DMatrix<f64>,
    tau: DVector<f64>,
    rows: JointRows,
    phi_ref: Vec<f64>,
    opts: PhysicalOptions,
}

fn small_problem() -> Small {
    use figaroh_codegen::sampling::{random_configuration, random_vector};
    let model = load("tests/fixtures/urdf/ur10_robot.urdf");
    let extras = Extras {
        actuator_inertia: false,
        viscous_friction: true,
        coulomb_friction: true,
        offset: false,
    };
    let layout = ParamLayout::figaroh(&model, extras);
    let mut rng = Rng::new(5);
    let mut truth_model = model.clone();
    for j in truth_model.joints.iter_mut() {
        j.body = perturb(&j.body, &mut rng);
    }
    let truth = layout.nominal(&truth_model, |j, p| match (j, p) {
        (0, JointParam::Fv) => 0.0,
        (_, JointParam::Fv) => 2.0,
        _ => 1.0,
    });
    let n = 40;
    let nv = model.nv;
    let p = layout.len();
    let mut w = DMatrix::zeros(nv * n, p);
    let mut rws = RegressorWorkspace::new(&model);
    let mut y = vec![0.0; nv * p];
    for t in 0..n {
        let q = random_configuration(&model, &mut rng);
        let v = random_vector(nv, 1.0, &mut rng);
        let a = random_vector(nv, 2.0, &mut rng);
        regressor_into(&model, &layout, &mut rws, &q, &v, &a, GRAVITY, &mut y);
        for r in 0..nv {
            for c in 0..p {
                w[(r * n + t, c)] = y[r * p + c];
            }
        }
    }
    let mut tau = &w * DVector::from_column_slice(&truth);
    for x in tau.iter_mut() {
        *x += 2.0 * rng.normal();
    }
    // Reference: the URDF with every mass halved (not the truth), friction 0.
    let mut ref_model = model.clone();
    for j in ref_model.joints.iter_mut() {
        j.body.mass *= 0.5;
    }
    let phi_ref = layout.nominal(&ref_model, |_, _| 0.0);
    let nb = model.n_bodies();
    let opts = PhysicalOptions {
        alpha: 1e-2,
        mass_bounds: (0..nb)
            .map(|b| {
                let m = model.joints[b].body.mass;
                Some((0.8 * m, 1.2 * m))
            })
            .collect(),
        com_bounds: (0..nb)
            .map(|b| {
                let c = model.joints[b].body.com;
                Some((c.map(|x| x - 0.02), c.map(|x| x + 0.02)))
            })
            .collect(),
        total_mass: Some(truth_model.total_mass()),
        // The program SCS solved (tools/): the Euclidean pull.
        prior: Prior::Euclidean,
        ..PhysicalOptions::default()
    };
    Small {
        model,
        layout,
        w,
        tau,
        rows: JointRows::uniform(nv, n).unwrap(),
        phi_ref,
        opts,
    }
}

/// Writes the small problem for `tools/physical_reference.py` (run by hand:
/// `cargo test -p figaroh-tests --test it dump_small_problem -- --ignored`).
#[test]
#[ignore]
fn dump_small_problem() {
    let s = small_problem();
    let bodies: Vec<serde_json::Value> = (0..s.model.n_bodies())
        .map(|b| {
            let cols: Vec<usize> = figaroh_codegen::params::StdParam::PINOCCHIO
                .iter()
                .map(|p| {
                    s.layout
                        .columns
                        .iter()
                        .position(|c| *c == Column::Std { body: b, param: *p })
                        .unwrap()
                })
                .collect();
            let (lo, hi) = s.opts.mass_bounds[b].unwrap();
            let (clo, chi) = s.opts.com_bounds[b].unwrap();
            serde_json::json!({"cols": cols, "mass": [lo, hi], "com_lo": clo, "com_hi": chi})
        })
        .collect();
    let nonneg: Vec<usize> = s
        .layout
        .columns
        .iter()
        .enumerate()
        .filter(|(_, c)| matches!(c, Column::Joint { .. }))
        .map(|(i, _)| i)
        .collect();
    let doc = serde_json::json!({
        "w": (0..s.w.nrows()).map(|r| s.w.row(r).iter().copied().collect::<Vec<f64>>()).collect::<Vec<_>>(),
        "tau": s.tau.as_slice(),
        "phi_ref": s.phi_ref,
        "alpha": s.opts.alpha,
        "total_mass": s.opts.total_mass,
        "bodies": bodies,
        "nonneg": nonneg,
    });
    let path = std::env::temp_dir().join("figaroh_physical_small.json");
    std::fs::write(&path, doc.to_string()).unwrap();
    eprintln!("wrote {}", path.display());
}

/// The small problem against cvxpy + SCS (a different algorithm, first-order
/// splitting, not clarabel): `tools/physical_reference.py` on the problem written by
/// `dump_small_problem` printed objective 935.3817584941795 and this solution.
#[test]
fn small_problem_matches_cvxpy_scs() {
    #[rustfmt::skip]
    const SCS_PHI: [f64; 72] = [
        0.03147431257685354, 0.0, 0.0, 0.03147431257686269,
        0.0, -1.560405858937997e-11, 0.0, 0.0,
        0.0, 6.222399999999825, 2.54281635121942e-12, 0.8808840173188622,
        1.3665723979342235, 0.01645946337234913, 0.14809345524897438, 1.4327516600279788,
        0.036979069476220976, 0.0826095880040445, -0.041054367711222076, -0.2096245889299965,
        3.416880799561459, 10.481229446507246, 0.6272902509607658, 1.8020534797658965,
        0.45877324486359894, 0.031611305355698144, -0.017947437925351382, 0.41823531374073925,
        0.07896994651970955, 0.0781626464985416, -0.04480040804528276, -0.09288000000003453,
        1.274307915740447, 4.643999999999837, 0.12656702422950913, 1.9576427146299091,
        0.13395473088752552, -0.04675660527224489, -0.005756991155153011, 0.019433897284635116,
        -0.017025028068295457, 0.14837906152711208, 0.00964035504743531, -0.047040000000755026,
        -0.032549340321822225, 2.3519999999999897, 1.697821504281155, 1.6723276004434897,
        0.15023326498901407, -0.03794849093634698, 0.01808762160431092, 0.03958444163732731,
        0.058276616660772045, 0.13434302624366004, -0.019163701907700607, -0.017288337074503293,
        0.013371941663698558, 2.10010826056066, 1.0293249526814108, 2.0109964384963144,
        0.08596247113118248, 0.015531027223981485, -0.00906954105296307, 0.026145406503469137,
        0.03755125890962667, 0.06750605074959504, 0.00484799999741735, -0.00484800000003941,
        -0.0031860504290041293, 0.24239999999974077, 2.2076253556715564, 0.7110332476422012,
    ];
    let s = small_problem();
    let ls = LsProblem::new(&s.w, &s.tau, s.rows.clone()).unwrap();
    let sol = solve_physical(&ls, &s.model, &s.layout, &s.phi_ref, &s.opts).unwrap();
    assert_eq!(sol.status, PhysicalStatus::Solved);
    let obj = sol.data_term + sol.prior_term;
    eprintln!(
        "objective {obj} vs SCS 935.3817584941795; active {:?}",
        sol.active_constraints()
    );
    let mut worst: f64 = 0.0;
    for (k, &want) in SCS_PHI.iter().enumerate() {
        let e = (sol.phi[k] - want).abs() / (1e-3 + want.abs());
        worst = worst.max(e);
    }
    eprintln!(
        "worst relative difference to SCS {worst:.2e}; primal residual {:.1e}, {} iterations",
        sol.primal_residual, sol.iterations
    );
    // The objectives agree to 1e-12 (ours is the lower); SCS itself is feasible only to
    // ~1e-11 (its pseudo-inertias have eigenvalues down to -1.1e-11).
    assert!((obj - 935.3817584941795).abs() < 1e-10 * obj);
    // summary.json's part: every body, its eigenvalue, the active constraints.
    let js = sol.summary_json();
    assert_eq!(js["bodies"].as_array().unwrap().len(), 6);
    assert!(
        js["bodies"][2]["min_pseudo_inertia_eigenvalue"]
            .as_f64()
            .unwrap()
            >= -1e-9
    );
    let active: Vec<&str> = js["active_constraints"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["name"].as_str().unwrap())
        .collect();
    assert_eq!(active, sol.active_constraints());
    assert!(active.contains(&"total_mass") && active.contains(&"fv1 >= 0"));
    // Parameters to 1e-4 (relative, 1e-3 absolute floor): the largest difference,
    // 2.8e-5, is Ixx1 = Iyy1 of the base body turning about the vertical, which no
    // torque sees: only the prior (alpha = 1e-2) and its pseudo-inertia fix it, so each
    // solver resolves it only to its objective tolerance; all others agree to 5e-6.
    assert!(worst < 1e-4, "{worst}");
}

/// FIGAROH's formulation (2000 sampled directions) beside the LMI on the same TX40
/// data. With `epsilon = 0` its feasible set contains the LMI's (`J >= 0` implies
/// `I = tr(Sigma) 1 - Sigma >= 0` and `m >= 0`), so its optimum is no worse; every
/// sampled direction holds at its solution; and it need not be physical.
#[test]
fn sampled_formulation_beside_the_lmi() {
    let sim = Sim::new(
        "models/staubli_tx40/tx40_mdh_modified.urdf",
        (0..6).collect(),
        Extras::ALL,
        7,
    );
    let n = 3000;
    let noise = [0.5, 0.5, 0.3, 0.05, 0.05, 0.02];
    let rows = JointRows::uniform(6, n).unwrap();
    let (w, tau, _) = sim.record(n, 11, &noise);
    let ls = LsProblem::new(&w, &tau, rows).unwrap();
    let solve = |formulation| {
        solve_physical(
            &ls,
            &sim.model,
            &sim.layout,
            &sim.nominal,
            &PhysicalOptions {
                formulation,
                ..PhysicalOptions::default()
            },
        )
        .unwrap()
    };
    let lmi = solve(Formulation::PseudoInertia);
    for eps in [0.0, 1e-3] {
        let s = solve(Formulation::Sampled {
            directions: 2000,
            epsilon: eps,
            seed: 3,
        });
        assert!(matches!(
            s.status,
            PhysicalStatus::Solved | PhysicalStatus::AlmostSolved
        ));
        let groups: Vec<_> = s
            .constraints
            .iter()
            .filter(|c| c.name.starts_with("inertia_direction"))
            .collect();
        assert_eq!(groups.len(), 6);
        for g in &groups {
            assert!(g.slack >= -1e-8, "{}: {}", g.name, g.slack);
        }
        let obj = s.data_term + s.prior_term;
        let obj_lmi = lmi.data_term + lmi.prior_term;
        let bad: Vec<String> = s
            .bodies
            .iter()
            .filter(|b| b.min_pseudo_inertia_eigenvalue < -1e-9 || b.defect.is_some())
            .map(|b| format!("{} ({:.2e})", b.joint, b.min_pseudo_inertia_eigenvalue))
            .collect();
        eprintln!(
            "sampled eps {eps}: objective {obj:.6} (LMI {obj_lmi:.6}), {:.3} s, \
             non-physical bodies {bad:?}, active {:?}",
            s.solve_time,
            s.active_constraints()
        );
        if eps == 0.0 {
            assert!(obj <= obj_lmi * (1.0 + 1e-9), "{obj} > {obj_lmi}");
        }
    }
}

/// `weighted_factor` and `evaluate` against the direct computation on `W`.
#[test]
fn compressed_objective_and_evaluation() {
    let mut rng = Rng::new(21);
    let rows = JointRows::per_joint(&[50, 70, 40]).unwrap();
    let (m, p) = (rows.n_rows(), 6);
    let w = DMatrix::from_fn(m, p, |r, c| {
        // Joint 0 does not see column 5 (a zero column in its block).
        if r < 50 && c == 5 {
            0.0
        } else {
            rng.normal()
        }
    });
    let tau = DVector::from_fn(m, |_, _| rng.normal());
    let ls = LsProblem::new(&w, &tau, rows.clone()).unwrap();
    let weights = [0.5, 2.0, 1.5];
    let cols = [0, 2, 3, 5];
    let (r, z, rho2) = ls.weighted_factor(&cols, &weights).unwrap();
    for _ in 0..5 {
        let x = DVector::from_fn(4, |_, _| rng.normal());
        let mut direct = 0.0;
        for j in 0..3 {
            for i in rows.range(j) {
                let e: f64 = tau[i]
                    - cols
                        .iter()
                        .zip(x.iter())
                        .map(|(&c, v)| w[(i, c)] * v)
                        .sum::<f64>();
                direct += (weights[j] * e).powi(2);
            }
        }
        let comp = (&r * &x - &z).norm_squared() + rho2;
        assert!((comp - direct).abs() < 1e-12 * direct, "{comp} {direct}");
    }
    // evaluate: RMSE, per joint, correlation, relative residual, as computed directly.
    let phi = DVector::from_fn(4, |_, _| rng.normal());
    let ev = ls.evaluate(&cols, &phi).unwrap();
    let mut est = DVector::zeros(m);
    for (k, &c) in cols.iter().enumerate() {
        est.axpy(phi[k], &w.column(c), 1.0);
    }
    let res = &tau - &est;
    assert!((ev.rmse - (res.norm_squared() / m as f64).sqrt()).abs() < 1e-12);
    for j in 0..3 {
        let rj = res.rows_range(rows.range(j)).norm() / (rows.count(j) as f64).sqrt();
        assert!((ev.rmse_per_joint[j] - rj).abs() < 1e-12);
    }
    let (mt, me) = (tau.mean(), est.mean());
    let cov: f64 = tau
        .iter()
        .zip(est.iter())
        .map(|(a, b)| (a - mt) * (b - me))
        .sum();
    let vt: f64 = tau.iter().map(|a| (a - mt).powi(2)).sum();
    let ve: f64 = est.iter().map(|b| (b - me).powi(2)).sum();
    assert!((ev.correlation - cov / (vt * ve).sqrt()).abs() < 1e-12);
    assert!((ev.relative_residual - res.norm() / tau.norm()).abs() < 1e-12);
    // Bad input is an error, not a panic.
    assert!(ls.weighted_factor(&[0, 0], &weights).is_err());
    assert!(ls.weighted_factor(&cols, &[1.0, 1.0]).is_err());
    assert!(ls.evaluate(&cols, &DVector::zeros(3)).is_err());
    assert!(ls.evaluate(&[9], &DVector::zeros(1)).is_err());
}

/// Invalid options are errors naming what is wrong; contradictory constraints are an
/// `Infeasible` outcome.
#[test]
fn bad_options_and_infeasible_constraints() {
    let s = small_problem();
    let ls = LsProblem::new(&s.w, &s.tau, s.rows.clone()).unwrap();
    let run = |o: PhysicalOptions| solve_physical(&ls, &s.model, &s.layout, &s.phi_ref, &o);
    let err = |o: PhysicalOptions| run(o).unwrap_err().to_string();
    assert!(err(PhysicalOptions {
        alpha: 0.0,
        ..s.opts.clone()
    })
    .contains("alpha"));
    let mut mb = s.opts.mass_bounds.clone();
    mb[2] = Some((3.0, 1.0));
    assert!(err(PhysicalOptions {
        mass_bounds: mb,
        ..s.opts.clone()
    })
    .contains("elbow_joint"));
    let e = solve_physical(&ls, &s.model, &s.layout, &s.phi_ref[..10], &s.opts).unwrap_err();
    assert!(e.to_string().contains("phi_ref has 10 values"), "{e}");
    // A layout missing one body's mass.
    let mut layout = s.layout.clone();
    let k = layout
        .columns
        .iter()
        .position(|c| matches!(c, Column::Std { body: 1, param } if *param == figaroh_codegen::params::StdParam::M))
        .unwrap();
    layout.columns.remove(k);
    let ls2 = LsProblem::new(&s.w.clone().remove_column(k), &s.tau, s.rows.clone()).unwrap();
    let mut r2 = s.phi_ref.clone();
    r2.remove(k);
    let e = solve_physical(&ls2, &s.model, &layout, &r2, &s.opts).unwrap_err();
    assert!(
        e.to_string().contains("shoulder_lift_joint") && e.to_string().contains("missing m"),
        "{e}"
    );
    // Total mass beyond the sum of the upper mass bounds.
    let hi: f64 = s.opts.mass_bounds.iter().map(|b| b.unwrap().1).sum();
    let o = run(PhysicalOptions {
        total_mass: Some(hi + 1.0),
        ..s.opts.clone()
    })
    .unwrap();
    assert_eq!(
        o.status,
        PhysicalStatus::Infeasible,
        "{:?}",
        o.solver_status
    );
}

/// The identified URDF: every identified body written into the text, reloaded with
/// the strict inertia check (every `<inertial>` physical), gives back the identified
/// parameters and friction, and reproduces the identified torques on held-out motion.
fn urdf_round_trip(sim: &Sim, rel: &str) {
    use figaroh_codegen::algo::{rnea, Workspace};
    use figaroh_runtime::physical::{urdf_with_bodies, UrdfBody};
    let n = 1000;
    let nm = sim.moving.len();
    let noise = vec![0.05; nm];
    let rows = JointRows::uniform(nm, n).unwrap();
    let (w, tau, _) = sim.record(n, 31, &noise);
    let ls = LsProblem::new(&w, &tau, rows).unwrap();
    let sol = solve_physical(
        &ls,
        &sim.model,
        &sim.layout,
        &sim.nominal,
        &PhysicalOptions::default(),
    )
    .unwrap();
    let col = |j: usize, p: JointParam| {
        sim.layout
            .columns
            .iter()
            .position(|c| *c == Column::Joint { joint: j, param: p })
    };
    let bodies: Vec<UrdfBody> = sol
        .bodies
        .iter()
        .map(|b| UrdfBody {
            joint: b.body,
            params: b.params,
            friction: match (col(b.body, JointParam::Fv), col(b.body, JointParam::Fs)) {
                (Some(v), Some(s)) => Some((sol.phi[v], sol.phi[s])),
                _ => None,
            },
        })
        .collect();
    let text = std::fs::read_to_string(root().join(rel)).unwrap();
    let (out, warnings) = urdf_with_bodies(&text, rel, &sim.model, &bodies).unwrap();
    // The loader's strict check on every link, but for those the original already had
    // non-physical and that no identified body includes (TIAGo's antennas, fixed to
    // the world): those are reported.
    eprintln!("{}: {warnings:?}", sim.model.name);
    let strict = LoadOptions {
        strict_inertia: warnings.is_empty(),
        ..LoadOptions::default()
    };
    let m2 = Model::from_urdf_str(&out, "identified.urdf", &strict).unwrap();
    for j in &m2.joints {
        assert!(j.body.physical_defect().is_none(), "{}", j.name);
    }
    for w in &warnings {
        let link = w.split('`').nth(1).unwrap();
        assert!(
            sim.model.joints.iter().all(|j| j.link != link),
            "{link} is a joint's link"
        );
    }
    assert_eq!(m2.joints.len(), sim.model.joints.len());
    assert_eq!(m2.frames.len(), sim.model.frames.len());
    for b in &bodies {
        let got = m2.joints[b.joint].body.to_params();
        for k in 0..10 {
            let scale = b.params.iter().fold(0.0f64, |a, v| a.max(v.abs()));
            assert!(
                (got[k] - b.params[k]).abs() <= 1e-12 * scale,
                "{} {k}",
                b.joint
            );
        }
        if let Some(f) = b.friction {
            assert_eq!(m2.joints[b.joint].dynamics, Some(f));
        }
    }
    // Torques of the reloaded model (+ the extras the URDF cannot hold: Ia, offset)
    // against the identified W phi, on held-out motion.
    let mut ws = Workspace::<f64>::new(&m2);
    let std2 = m2.std_params();
    let mut rng = Rng::new(77);
    let mut worst: f64 = 0.0;
    let y_model = sim.model.clone();
    let mut rws = RegressorWorkspace::new(&y_model);
    let p = sim.layout.len();
    let mut y = vec![0.0; y_model.nv * p];
    for _ in 0..50 {
        let q = figaroh_codegen::sampling::random_configuration(&m2, &mut rng);
        let v = figaroh_codegen::sampling::random_vector(m2.nv, 1.0, &mut rng);
        let a = figaroh_codegen::sampling::random_vector(m2.nv, 2.0, &mut rng);
        let t = rnea(&m2, &mut ws, &std2, &q, &v, &a);
        regressor_into(&y_model, &sim.layout, &mut rws, &q, &v, &a, GRAVITY, &mut y);
        for r in 0..m2.nv {
            let want: f64 = (0..p).map(|c| y[r * p + c] * sol.phi[c]).sum();
            let j = m2.joints.iter().position(|j| j.idx_v == r).unwrap();
            let mut got = t[r];
            if let Some((fv, fs)) = m2.joints[j].dynamics {
                got += fv * v[r] + fs * v[r].signum();
            }
            for (pp, x) in [(JointParam::Ia, a[r]), (JointParam::Off, 1.0)] {
                if let Some(c) = col(j, pp) {
                    got += sol.phi[c] * x;
                }
            }
            worst = worst.max((got - want).abs() / (1.0 + want.abs()));
        }
    }
    eprintln!(
        "{}: identified URDF reproduces W phi to {worst:.1e}",
        sim.model.name
    );
    assert!(worst < 1e-9, "{worst}");
}

#[test]
fn identified_urdf_reloads_and_reproduces_torques() {
    let tx = "models/staubli_tx40/tx40_mdh_modified.urdf";
    urdf_round_trip(&Sim::new(tx, (0..6).collect(), Extras::ALL, 7), tx);
    let tiago = "tests/fixtures/urdf/tiago_no_hand.urdf";
    let extras = Extras {
        actuator_inertia: true,
        viscous_friction: true,
        coulomb_friction: true,
        offset: false,
    };
    urdf_round_trip(&Sim::new(tiago, (0..8).collect(), extras, 9), tiago);
}
