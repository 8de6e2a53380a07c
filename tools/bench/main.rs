// figaroh-rs's timing program for the anchors' comparison (`tools/bench/compare.sh`): the
// shared anchors' `generated/main.rs` (the same method as their bench_generated.c and
// bench.cpp: NSTATES states cycled per batch, NBATCH batches, median ns per call, warm
// cache), extended with the controller functions of the modules generated with
// `--controller` (issue 17), under the keys Pinocchio's bench.cpp prints: crba_ns
// (mass_matrix), gravity_ns, nle_ns, coriolis_ns, frame_jacobian_ns, regressor_nonzeros_ns
// (the regressor's structurally non-zero entries only, issue 16), and
// inverse_dynamics_ns (the URDF's parameters folded in; Pinocchio's rnea_ns is the same
// function), aba_ns (forward_dynamics, with the states' accelerations as torques).
use figaroh_generated as g;
use std::hint::black_box;
use std::time::Instant;

const NSTATES: usize = 64;
const NBATCH: usize = 400;

fn median_ns(mut f: impl FnMut(usize)) -> f64 {
    for s in 0..NSTATES * 20 { f(s % NSTATES); }
    let mut t: Vec<f64> = (0..NBATCH).map(|_| {
        let t0 = Instant::now();
        for s in 0..NSTATES { f(s); }
        t0.elapsed().as_nanos() as f64 / NSTATES as f64
    }).collect();
    t.sort_by(|a, b| a.total_cmp(b));
    t[NBATCH / 2]
}

struct Lcg(u64);
impl Lcg { fn next(&mut self) -> f64 { self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407); ((self.0 >> 11) as f64) / ((1u64 << 53) as f64) * 4.0 - 2.0 } }

macro_rules! robot {
    ($m:ident, $name:expr, $ff:expr) => { robot!($m, $name, $ff, none) };
    (@extra $m:ident, none, $qs:ident, $vs:ident, $as:ident) => { String::new() };
    (@extra $m:ident, controller, $qs:ident, $vs:ident, $as:ident) => {{
        use g::$m as r;
        let mut tau = [0.0f64; r::NV];
        let t_id = median_ns(|s| { r::inverse_dynamics(&$qs[s], &$vs[s], &$as[s], &mut tau); black_box(&mut tau); });
        let t_g = median_ns(|s| { r::gravity(&$qs[s], &mut tau); black_box(&mut tau); });
        let t_h = median_ns(|s| { r::nonlinear_effects(&$qs[s], &$vs[s], &mut tau); black_box(&mut tau); });
        let mut m = [[0.0f64; r::NV]; r::NV];
        let t_m = median_ns(|s| { r::mass_matrix(&$qs[s], &mut m); black_box(&mut m); });
        let t_c = median_ns(|s| { r::coriolis_matrix(&$qs[s], &$vs[s], &mut m); black_box(&mut m); });
        let mut j = [[0.0f64; r::NV]; 6];
        let t_j = median_ns(|s| { r::frame_jacobian(&$qs[s], &mut j); black_box(&mut j); });
        let t_a = median_ns(|s| { r::forward_dynamics(&$qs[s], &$vs[s], &$as[s], &mut tau); black_box(&mut tau); });
        format!(",\"inverse_dynamics_ns\":{t_id:.1},\"gravity_ns\":{t_g:.1},\"nle_ns\":{t_h:.1},\"crba_ns\":{t_m:.1},\"coriolis_ns\":{t_c:.1},\"frame_jacobian_ns\":{t_j:.1},\"aba_ns\":{t_a:.1}")
    }};
    ($m:ident, $name:expr, $ff:expr, $kind:ident) => {{
        use g::$m as r;
        let mut rng = Lcg(7);
        let mut qs = vec![[0.0f64; r::NQ]; NSTATES];
        let mut vs = vec![[0.0f64; r::NV]; NSTATES];
        let mut as_ = vec![[0.0f64; r::NV]; NSTATES];
        for s in 0..NSTATES {
            for i in 0..r::NQ { qs[s][i] = 0.7 * rng.next(); }
            if $ff { // free flyer: unit quaternion at q[3..7]
                let n = (qs[s][3]*qs[s][3]+qs[s][4]*qs[s][4]+qs[s][5]*qs[s][5]+qs[s][6]*qs[s][6]).sqrt();
                for i in 3..7 { qs[s][i] /= n; }
            }
            for i in 0..r::NV { vs[s][i] = rng.next(); as_[s][i] = rng.next(); }
        }
        let mut y = Box::new([[0.0f64; r::N_PARAMS]; r::NV]);
        let t_reg = median_ns(|s| { r::regressor(&qs[s], &vs[s], &as_[s], &mut y); black_box(&mut y); });
        let mut nz = Box::new([0.0f64; r::REGRESSOR_NNZ]);
        let t_nz = median_ns(|s| { r::regressor_nonzeros(&qs[s], &vs[s], &as_[s], &mut nz); black_box(&mut nz); });
        let mut yb = Box::new([[0.0f64; r::N_BASE]; r::NV]);
        let t_base = median_ns(|s| { r::base_regressor(&qs[s], &vs[s], &as_[s], &mut yb); black_box(&mut yb); });
        let p = r::NOMINAL_PARAMS;
        let mut tau = [0.0f64; r::NV];
        let t_tau = median_ns(|s| { r::torques(&qs[s], &vs[s], &as_[s], &p, &mut tau); black_box(&mut tau); });
        let extra = robot!(@extra $m, $kind, qs, vs, as_);
        println!("{{\"impl\":\"figaroh-rs\",\"robot\":\"{}\",\"nv\":{},\"regressor_ns\":{:.1},\"regressor_nonzeros_ns\":{:.1},\"base_regressor_ns\":{:.1},\"rnea_ns\":{:.1}{}}}", $name, r::NV, t_reg, t_nz, t_base, t_tau, extra);
    }};
}

fn main() {
    robot!(ur10, "ur10", false, controller);
    robot!(staubli_tx40, "staubli_tx40", false, controller);
    robot!(panda, "panda", false, controller);
    robot!(tiago, "tiago_no_hand", false, controller);
    robot!(talos_full_v2, "talos_full_v2", true, controller);
}
