//! The worked controller (issue 17): identify, compile with the result, control.
//!
//! 1. `figaroh identify models/staubli_tx40/identification.yaml -o tx40_results` wrote
//!    `parameters.yaml` (shipped as `models/staubli_tx40/results/parameters.yaml`).
//! 2. `robot_model!(.., parameters = "..")` compiles the TX40 with those values folded in.
//! 3. A computed-torque loop at 1 kHz, `tau = M(q) (a_d + Kp e + Kd de) + h(q, v)`, tracks a
//!    trajectory on a simulated TX40.
//!
//! The simulated robot is the identified one (rigid bodies, rotor inertias, the coupled
//! wrist, viscous and Coulomb friction, offsets): `a = M^-1 (tau - h)` from the generated
//! `mass_matrix` and `nonlinear_effects` (a fixed-size Cholesky here; no generated ABA
//! yet), integrated by semi-implicit Euler at 10 kHz. The same loop runs with the model of
//! the URDF alone (`controller` without parameters: nominal bodies, no friction, no rotor
//! inertia) to show what the identification buys.
//!
//! `cargo test --release -p figaroh-tests --test example_tx40_controller` runs 20 000
//! control steps and checks the tracking; `-- --steps 1000000` times the control step
//! (max and 99.99th percentile over that many steps). The step allocates nothing (a
//! counting allocator checks it) and has no panic path: fixed-size arrays, every index a
//! loop counter over `0..NV` of `[f64; NV]` arrays, no `unwrap`.

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

figaroh_macros::robot_model!(
    "../models/staubli_tx40/tx40_mdh_modified.urdf",
    name = identified,
    parameters = "../models/staubli_tx40/results/parameters.yaml"
);
figaroh_macros::robot_model!(
    "../models/staubli_tx40/tx40_mdh_modified.urdf",
    name = nominal,
    controller
);

struct Counting;
static ALLOCS: AtomicUsize = AtomicUsize::new(0);
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        ALLOCS.fetch_add(1, Ordering::SeqCst);
        unsafe { System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        unsafe { System.dealloc(p, l) }
    }
}
#[global_allocator]
static A: Counting = Counting;

const N: usize = identified::NV;
type V = [f64; N];
type M = [[f64; N]; N];

/// The reference: `q_d = q0 + A sin(w t + phi)` per joint, with its derivatives.
fn reference(t: f64) -> (V, V, V) {
    let (mut q, mut v, mut a) = ([0.0; N], [0.0; N], [0.0; N]);
    for i in 0..N {
        let (amp, w, phi) = (0.5, 1.5 + 0.4 * i as f64, 0.7 * i as f64);
        let q0 = [0.0, 0.3, 1.2, 0.0, 0.6, 0.0][i];
        q[i] = q0 + amp * (w * t + phi).sin();
        v[i] = amp * w * (w * t + phi).cos();
        a[i] = -amp * w * w * (w * t + phi).sin();
    }
    (q, v, a)
}

/// A controller's model: `M(q)` and `h(q, v)`.
type Model = (fn(&V, &mut M), fn(&V, &V, &mut V));

/// One computed-torque step: `tau = M(q) (a_d + Kp (q_d - q) + Kd (v_d - v)) + h(q, v)`.
#[inline(never)]
fn control(model: &Model, q: &V, v: &V, (qd, vd, ad): (&V, &V, &V), tau: &mut V) {
    let (kp, kd) = (400.0, 40.0);
    let (mut m, mut h) = ([[0.0; N]; N], [0.0; N]);
    (model.0)(q, &mut m);
    (model.1)(q, v, &mut h);
    let mut acc = [0.0; N];
    for i in 0..N {
        acc[i] = ad[i] + kp * (qd[i] - q[i]) + kd * (vd[i] - v[i]);
    }
    for i in 0..N {
        let mut s = h[i];
        for j in 0..N {
            s += m[i][j] * acc[j];
        }
        tau[i] = s;
    }
}

/// `M^-1 b` by Cholesky, or `None` when `M` is not positive definite.
fn solve(m: &M, b: &V) -> Option<V> {
    let mut l = [[0.0; N]; N];
    for i in 0..N {
        for j in 0..=i {
            let mut s = m[i][j];
            for k in 0..j {
                s -= l[i][k] * l[j][k];
            }
            if i == j {
                if s <= 0.0 {
                    return None;
                }
                l[i][i] = s.sqrt();
            } else {
                l[i][j] = s / l[j][j];
            }
        }
    }
    let mut y = [0.0; N];
    for i in 0..N {
        let mut s = b[i];
        for k in 0..i {
            s -= l[i][k] * y[k];
        }
        y[i] = s / l[i][i];
    }
    let mut x = [0.0; N];
    for i in (0..N).rev() {
        let mut s = y[i];
        for k in i + 1..N {
            s -= l[k][i] * x[k];
        }
        x[i] = s / l[i][i];
    }
    Some(x)
}

struct Run {
    rms: f64,
    max: f64,
    step_ns: Vec<f64>,
    allocs: usize,
}

/// `steps` control steps at 1 kHz with `model`, the identified robot simulated at 10 kHz.
fn run(model: &Model, steps: usize, timed: bool) -> Option<Run> {
    let dt = 1e-3;
    let sub = 10;
    let (mut q, _, _) = reference(0.0);
    let mut v = reference(0.0).1;
    let mut step_ns = Vec::with_capacity(if timed { steps } else { 0 });
    let (mut sq, mut max) = (0.0, 0.0f64);
    let before = ALLOCS.load(Ordering::SeqCst);
    for k in 0..steps {
        let t = k as f64 * dt;
        let (qd, vd, ad) = reference(t);
        let mut tau = [0.0; N];
        let t0 = Instant::now();
        control(model, &q, &v, (&qd, &vd, &ad), &mut tau);
        if timed {
            step_ns.push(t0.elapsed().as_nanos() as f64);
        }
        for i in 0..N {
            let e = qd[i] - q[i];
            sq += e * e;
            max = max.max(e.abs());
        }
        for _ in 0..sub {
            let (mut m, mut h) = ([[0.0; N]; N], [0.0; N]);
            identified::mass_matrix(&q, &mut m);
            identified::nonlinear_effects(&q, &v, &mut h);
            let mut rhs = [0.0; N];
            for i in 0..N {
                rhs[i] = tau[i] - h[i];
            }
            let a = solve(&m, &rhs)?;
            let h = dt / sub as f64;
            for i in 0..N {
                v[i] += h * a[i];
                q[i] += h * v[i];
            }
        }
    }
    let allocs = ALLOCS.load(Ordering::SeqCst) - before;
    Some(Run {
        rms: (sq / (steps * N) as f64).sqrt(),
        max,
        step_ns,
        allocs,
    })
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let steps = args
        .iter()
        .position(|a| a == "--steps")
        .and_then(|i| args.get(i + 1))
        .and_then(|s| s.parse().ok())
        .unwrap_or(20_000usize);
    let id: Model = (identified::mass_matrix, identified::nonlinear_effects);
    let nom: Model = (nominal::mass_matrix, nominal::nonlinear_effects);
    let ri = run(&id, steps, true).expect("the simulated TX40's mass matrix is positive definite");
    let rn =
        run(&nom, steps, false).expect("the simulated TX40's mass matrix is positive definite");
    println!("TX40 computed-torque tracking, {steps} steps at 1 kHz (Kp 400, Kd 40):");
    println!(
        "  identified model: RMS error {:.3e} rad, max {:.3e} rad",
        ri.rms, ri.max
    );
    println!(
        "  URDF model:       RMS error {:.3e} rad, max {:.3e} rad",
        rn.rms, rn.max
    );
    let mut t = ri.step_ns.clone();
    t.sort_by(f64::total_cmp);
    let pct = |p: f64| t[((p * (t.len() - 1) as f64).round() as usize).min(t.len() - 1)];
    println!(
        "  control step (M(q), h(q, v), M a + h; Instant::now included): median {:.0} ns, 99.99th percentile {:.0} ns, max {:.0} ns; {} allocations in the loop",
        pct(0.5),
        pct(0.9999),
        t[t.len() - 1],
        ri.allocs
    );
    // The identified model's friction, rotor inertias and offsets are what the URDF's lacks:
    // the tracking error must be smaller with it, and small in itself.
    assert_eq!(ri.allocs, 0, "the control loop allocated");
    // The controller's model is the simulated robot's, so what remains is the 1 kHz
    // zero-order hold against a plant whose Coulomb friction switches within a period
    // (1.2e-3 rad RMS here; 1.3e-5 with the controller at 10 kHz, measured once): 3e-3.
    assert!(ri.rms < 3e-3, "identified-model tracking RMS {}", ri.rms);
    assert!(
        ri.rms * 5.0 < rn.rms,
        "identified {} vs URDF {}",
        ri.rms,
        rn.rms
    );
}
