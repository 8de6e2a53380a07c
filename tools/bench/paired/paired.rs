// Paired timing of the generated code against the speed anchors (tools/bench/paired.sh): each
// of our functions and its anchor (Pinocchio 4.1, CasADi-generated C) linked into this one
// program and timed in alternating batches, 64 states a batch, 400 batches each, the order
// swapped every batch. The two batches of a pair run microseconds apart, so both meet the
// machine in the same state (the reason for this program: on the shared 2-core VM the same
// binary measures up to 2x apart from one minute to the next, and compare.sh's rounds, whole
// programs one after the other, can catch the implementations in different states). Printed
// per function: both medians, the median of the pairs' ratios (anchor / ours), and the
// largest difference of the two results over the states relative to max(1, the largest entry
// of the anchor's) (a check, not a timing). A development tool: nothing at build or test
// time compiles it.
use figaroh_generated as g;
use std::ffi::{c_char, c_int, c_void, CString};
use std::hint::black_box;
use std::time::Instant;
#[path = "states.rs"]
mod states;

const NSTATES: usize = 64;
const NBATCH: usize = 400;

type CasadiFn = unsafe extern "C" fn(*const *const f64, *mut *mut f64, *mut i64, *mut f64, c_int) -> c_int;
type PinFn = unsafe extern "C" fn(*mut c_void, *const f64, *const f64, *const f64) -> f64;

extern "C" {
    fn fa_casadi_lookup(robot: *const c_char, f: *mut Option<CasadiFn>, sz_iw: *mut i64, sz_w: *mut i64, nrow: *mut i64, ncol: *mut i64, dense: *mut c_int) -> c_int;
    fn fa_pin_new(urdf: *const c_char, ff: c_int, nq: *mut c_int, nv: *mut c_int) -> *mut c_void;
    fn fa_pin_result(h: *mut c_void, what: c_int, out: *mut f64, cap: usize) -> usize;
    fn fa_pin_rnea(h: *mut c_void, q: *const f64, v: *const f64, x: *const f64) -> f64;
    fn fa_pin_regressor(h: *mut c_void, q: *const f64, v: *const f64, x: *const f64) -> f64;
    fn fa_pin_crba(h: *mut c_void, q: *const f64, v: *const f64, x: *const f64) -> f64;
    fn fa_pin_gravity(h: *mut c_void, q: *const f64, v: *const f64, x: *const f64) -> f64;
    fn fa_pin_nle(h: *mut c_void, q: *const f64, v: *const f64, x: *const f64) -> f64;
    fn fa_pin_coriolis(h: *mut c_void, q: *const f64, v: *const f64, x: *const f64) -> f64;
    fn fa_pin_aba(h: *mut c_void, q: *const f64, v: *const f64, x: *const f64) -> f64;
    fn fa_pin_frame_jacobian(h: *mut c_void, q: *const f64, v: *const f64, x: *const f64) -> f64;
}

fn batch(f: &mut impl FnMut(usize)) -> f64 {
    let t0 = Instant::now();
    for s in 0..NSTATES { f(s); }
    t0.elapsed().as_nanos() as f64 / NSTATES as f64
}

fn quantile(mut x: Vec<f64>, p: f64) -> f64 {
    x.sort_by(|a, b| a.total_cmp(b));
    x[((x.len() - 1) as f64 * p).round() as usize]
}

/// Timings of one function and its anchor, ns per call.
struct Paired {
    ours: f64,
    anchor: f64,
    /// The median over the pairs of anchor / ours.
    ratio: f64,
}

fn paired(mut ours: impl FnMut(usize), mut anchor: impl FnMut(usize)) -> Paired {
    for s in 0..NSTATES * 20 { ours(s % NSTATES); anchor(s % NSTATES); }
    let (mut to, mut ta) = (Vec::with_capacity(NBATCH), Vec::with_capacity(NBATCH));
    for b in 0..NBATCH {
        if b % 2 == 0 { to.push(batch(&mut ours)); ta.push(batch(&mut anchor)); }
        else { ta.push(batch(&mut anchor)); to.push(batch(&mut ours)); }
    }
    let ratios = to.iter().zip(&ta).map(|(o, a)| a / o).collect();
    Paired { ours: quantile(to, 0.5), anchor: quantile(ta, 0.5), ratio: quantile(ratios, 0.5) }
}

fn report(robot: &str, function: &str, anchor: &str, t: Paired, diff: Option<f64>) {
    let d = diff.map_or("-".to_string(), |d| format!("{d:.1e}"));
    println!("{robot:15} {function:34} {:9.1} {anchor:10} {:9.1} {:7.2}x   {d}", t.ours, t.anchor, t.ratio);
    eprintln!("{{\"robot\":\"{robot}\",\"function\":\"{function}\",\"anchor\":\"{anchor}\",\"ours_ns\":{:.1},\"anchor_ns\":{:.1},\"paired_ratio\":{:.3},\"max_rel_diff\":{}}}",
              t.ours, t.anchor, t.ratio, diff.map_or("null".to_string(), |d| format!("{d:e}")));
}

/// The largest |a - b| relative to max(1, the largest |b|); NaN when either has a NaN (the
/// TX40's massless link makes both forward dynamics NaN: not a match).
fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    if a.iter().chain(b).any(|x| x.is_nan()) { return f64::NAN; }
    let scale = b.iter().fold(1.0f64, |m, x| m.max(x.abs()));
    a.iter().zip(b).fold(0.0f64, |m, (x, y)| m.max((x - y).abs())) / scale
}

/// The worse of two [`max_diff`]s, NaN if either is.
fn worst(d: f64, e: f64) -> f64 {
    if d.is_nan() || e.is_nan() { f64::NAN } else { d.max(e) }
}

macro_rules! robot {
    ($m:ident, $name:expr, $urdf:expr, $ff:expr) => {{
        use g::$m as r;
        let (qs, vs, as_) = states::states::<{ r::NQ }, { r::NV }>(NSTATES, $ff);
        let urdf = CString::new(format!("{}/{}", std::env::args().nth(1).expect("usage: paired URDF_DIR"), $urdf)).unwrap();
        let (mut nq, mut nv) = (0, 0);
        let h = unsafe { fa_pin_new(urdf.as_ptr(), $ff as c_int, &mut nq, &mut nv) };
        assert!(!h.is_null(), "Pinocchio did not load {:?}", urdf);
        assert_eq!((nq as usize, nv as usize), (r::NQ, r::NV), "{}: Pinocchio's nq, nv", $name);
        let pin_call = |f: PinFn, s: usize, x: &[f64; r::NV]| unsafe { black_box(f(h, qs[s].as_ptr(), vs[s].as_ptr(), x.as_ptr())) };
        // Pinocchio's result of kind `what` at every state against ours; None when the two
        // differ in size (not the same quantity).
        let pin_diff = |f: PinFn, what: c_int, x: &Vec<[f64; r::NV]>, ours: &mut dyn FnMut(usize) -> Vec<f64>| {
            let mut d = 0.0f64;
            for s in 0..NSTATES {
                pin_call(f, s, &x[s]);
                let o = ours(s);
                let mut out = vec![0.0; o.len()];
                if unsafe { fa_pin_result(h, what, out.as_mut_ptr(), out.len()) } != o.len() { return None; }
                d = worst(d, max_diff(&o, &out));
            }
            Some(d)
        };
        macro_rules! vs_pin {
            ($fname:expr, $f:ident, $what:expr, $x:ident, $out:expr, |$s:ident, $o:ident| $call:expr) => {{
                let mut $o = $out;
                let d = pin_diff($f, $what, &$x, &mut |$s| { $call; $o.flat() });
                let t = paired(|$s| { $call; black_box(&mut $o); }, |s| { pin_call($f, s, &$x[s]); });
                report($name, $fname, "pinocchio", t, d);
            }};
        }
        let p = r::NOMINAL_PARAMS;
        vs_pin!("inverse_dynamics vs rnea", fa_pin_rnea, 0, as_, [0.0f64; r::NV], |s, o| r::inverse_dynamics(&qs[s], &vs[s], &as_[s], &mut o));
        vs_pin!("torques (parameters given) vs rnea", fa_pin_rnea, 0, as_, [0.0f64; r::NV], |s, o| r::torques(&qs[s], &vs[s], &as_[s], &p, &mut o));
        vs_pin!("regressor", fa_pin_regressor, 1, as_, Box::new([[0.0f64; r::N_PARAMS]; r::NV]), |s, o| r::regressor(&qs[s], &vs[s], &as_[s], &mut o));
        vs_pin!("gravity", fa_pin_gravity, 3, as_, [0.0f64; r::NV], |s, o| r::gravity(&qs[s], &mut o));
        vs_pin!("nonlinear_effects", fa_pin_nle, 4, as_, [0.0f64; r::NV], |s, o| r::nonlinear_effects(&qs[s], &vs[s], &mut o));
        vs_pin!("mass_matrix vs crba", fa_pin_crba, 2, as_, Box::new([[0.0f64; r::NV]; r::NV]), |s, o| r::mass_matrix(&qs[s], &mut o));
        vs_pin!("coriolis_matrix", fa_pin_coriolis, 5, as_, Box::new([[0.0f64; r::NV]; r::NV]), |s, o| r::coriolis_matrix(&qs[s], &vs[s], &mut o));
        // aba with the states' accelerations as torques, as tools/bench/main.rs times it.
        vs_pin!("forward_dynamics vs aba", fa_pin_aba, 6, as_, [0.0f64; r::NV], |s, o| r::forward_dynamics(&qs[s], &vs[s], &as_[s], &mut o));
        // Pinocchio's last frame, ours KINEMATIC_FRAME: the same frame on UR10 and TX40 only.
        vs_pin!("frame_jacobian", fa_pin_frame_jacobian, 7, as_, Box::new([[0.0f64; r::NV]; 6]), |s, o| r::frame_jacobian(&qs[s], &mut o));

        // CasADi's regressor (column-major dense output) against ours, dense and non-zeros.
        if let Some(mut c) = Casadi::of($name) {
            let (nrow, ncol) = (c.nrow, c.ncol);
            let mut y = Box::new([[0.0f64; r::N_PARAMS]; r::NV]);
            // The base regressor (its columns BASE_COLUMNS of the full one) is paired with
            // CasADi's full regressor too: no anchor has a base one (issue 16's 100 ns target
            // was set beside CasADi's 245-318 ns).
            let mut yb = Box::new([[0.0f64; r::N_BASE]; r::NV]);
            // Both checked against CasADi's entries in one pass, when the shapes agree
            // (CasADi's is column-major: entry (i, c) at c * NV + i).
            let (d, db) = if (nrow, ncol) == (r::NV as i64, r::N_PARAMS as i64) {
                // CasADi's entries at columns `cols`, row-major as ours.
                let casadi_cols = |yc: &[f64], cols: &[usize]| -> Vec<f64> {
                    (0..r::NV).flat_map(|i| cols.iter().map(move |&c| yc[c * r::NV + i])).collect()
                };
                let all: Vec<usize> = (0..r::N_PARAMS).collect();
                let (d, db) = (0..NSTATES).fold((0.0f64, 0.0f64), |(d, db), s| {
                    let yc = c.call(&qs[s], &vs[s], &as_[s]).to_vec();
                    r::regressor(&qs[s], &vs[s], &as_[s], &mut y);
                    r::base_regressor(&qs[s], &vs[s], &as_[s], &mut yb);
                    let full = casadi_cols(&yc, &all);
                    let base = casadi_cols(&yc, &r::BASE_COLUMNS);
                    (worst(d, max_diff(y.as_flattened(), &full)), worst(db, max_diff(yb.as_flattened(), &base)))
                });
                (Some(d), Some(db))
            } else {
                (None, None)
            };
            let mut casadi = |s: usize| { black_box(c.call(&qs[s], &vs[s], &as_[s])); };
            let t = paired(|s| { r::regressor(&qs[s], &vs[s], &as_[s], &mut y); black_box(&mut y); }, &mut casadi);
            report($name, "regressor", "casadi", t, d);
            let mut nz = Box::new([0.0f64; r::REGRESSOR_NNZ]);
            let t = paired(|s| { r::regressor_nonzeros(&qs[s], &vs[s], &as_[s], &mut nz); black_box(&mut nz); }, &mut casadi);
            report($name, "regressor_nonzeros", "casadi", t, None);
            let t = paired(|s| { r::base_regressor(&qs[s], &vs[s], &as_[s], &mut yb); black_box(&mut yb); }, &mut casadi);
            report($name, "base_regressor (vs full)", "casadi", t, db);
        }
    }};
}

/// The four-state regressors (`*_x4`, modules generated with `--x4`) of module `$x` (the
/// robot `$m` of `robot!`, or a copy of it generated with `--x4`), per state: the batch's
/// 64 states in 16 calls, timed against the one-state function of the shipped module and
/// against CasADi's regressor (when it is there, one state a call). The values are checked
/// bitwise against the one-state functions at the 64 states.
macro_rules! x4_rows {
    ($m:ident, $x:path, $name:expr, $ff:expr) => {{
        use g::$m as r;
        use $x as x;
        let (qs, vs, as_) = states::states::<{ r::NQ }, { r::NV }>(NSTATES, $ff);
        let groups: Vec<_> = (0..NSTATES / x::LANES)
            .map(|k| {
                let lane = |l: usize| k * x::LANES + l;
                let q: [[f64; x::LANES]; r::NQ] = std::array::from_fn(|i| std::array::from_fn(|l| qs[lane(l)][i]));
                let v: [[f64; x::LANES]; r::NV] = std::array::from_fn(|i| std::array::from_fn(|l| vs[lane(l)][i]));
                let a: [[f64; x::LANES]; r::NV] = std::array::from_fn(|i| std::array::from_fn(|l| as_[lane(l)][i]));
                (q, v, a)
            })
            .collect();
        let mut nz4 = Box::new([[0.0f64; x::LANES]; r::REGRESSOR_NNZ]);
        let mut b4 = Box::new([[[0.0f64; x::LANES]; r::N_BASE]; r::NV]);
        let mut nz = Box::new([0.0f64; r::REGRESSOR_NNZ]);
        let mut b = Box::new([[0.0f64; r::N_BASE]; r::NV]);
        let mut differing = 0usize;
        for (k, (q, v, a)) in groups.iter().enumerate() {
            x::regressor_nonzeros_x4(q, v, a, &mut nz4);
            x::base_regressor_x4(q, v, a, &mut b4);
            for l in 0..x::LANES {
                let s = k * x::LANES + l;
                r::regressor_nonzeros(&qs[s], &vs[s], &as_[s], &mut nz);
                r::base_regressor(&qs[s], &vs[s], &as_[s], &mut b);
                differing += (0..r::REGRESSOR_NNZ).filter(|&e| nz4[e][l].to_bits() != nz[e].to_bits()).count();
                differing += (0..r::NV * r::N_BASE).filter(|&e| b4[e / r::N_BASE][e % r::N_BASE][l].to_bits() != b[e / r::N_BASE][e % r::N_BASE].to_bits()).count();
            }
        }
        let d = Some(differing as f64);
        // Called for every state of a batch; computes the group at its first state.
        let mut nz_x4 = |s: usize| if s % x::LANES == 0 { let (q, v, a) = &groups[s / x::LANES]; x::regressor_nonzeros_x4(q, v, a, &mut nz4); black_box(&mut nz4); };
        let t = paired(&mut nz_x4, |s| { r::regressor_nonzeros(&qs[s], &vs[s], &as_[s], &mut nz); black_box(&mut nz); });
        report($name, "regressor_nonzeros_x4 (per state)", "one state", t, d);
        let mut b_x4 = |s: usize| if s % x::LANES == 0 { let (q, v, a) = &groups[s / x::LANES]; x::base_regressor_x4(q, v, a, &mut b4); black_box(&mut b4); };
        let t = paired(&mut b_x4, |s| { r::base_regressor(&qs[s], &vs[s], &as_[s], &mut b); black_box(&mut b); });
        report($name, "base_regressor_x4 (per state)", "one state", t, d);
        if let Some(mut c) = Casadi::of($name) {
            let mut casadi = |s: usize| { black_box(c.call(&qs[s], &vs[s], &as_[s])); };
            let t = paired(&mut nz_x4, &mut casadi);
            report($name, "regressor_nonzeros_x4 (per state)", "casadi", t, d);
            let t = paired(&mut b_x4, &mut casadi);
            report($name, "base_regressor_x4 (per state, vs full)", "casadi", t, d);
        }
    }};
}

/// A CasADi-generated regressor of the anchors (dense, column-major output), with its
/// work arrays.
struct Casadi {
    f: CasadiFn,
    iw: Vec<i64>,
    w: Vec<f64>,
    y: Vec<f64>,
    nrow: i64,
    ncol: i64,
}

impl Casadi {
    /// The robot's regressor, if the anchors have it with a dense output.
    fn of(robot: &str) -> Option<Casadi> {
        let cname = CString::new(robot).unwrap();
        let (mut f, mut sz_iw, mut sz_w, mut nrow, mut ncol, mut dense) = (None, 0i64, 0i64, 0i64, 0i64, 0);
        let found = unsafe { fa_casadi_lookup(cname.as_ptr(), &mut f, &mut sz_iw, &mut sz_w, &mut nrow, &mut ncol, &mut dense) } == 0;
        (found && dense == 1).then(|| Casadi {
            f: f.unwrap(),
            iw: vec![0; sz_iw as usize + 1],
            w: vec![0.0; sz_w as usize + 1],
            y: vec![0.0; (nrow * ncol) as usize],
            nrow,
            ncol,
        })
    }

    /// The regressor at one state (column-major: entry (i, c) at c * nrow + i).
    fn call(&mut self, q: &[f64], v: &[f64], a: &[f64]) -> &[f64] {
        let arg = [q.as_ptr(), v.as_ptr(), a.as_ptr()];
        let mut res = [self.y.as_mut_ptr()];
        unsafe { (self.f)(arg.as_ptr(), res.as_mut_ptr(), self.iw.as_mut_ptr(), self.w.as_mut_ptr(), 0) };
        &self.y
    }
}

/// An output's entries, row-major.
trait Flat { fn flat(&self) -> Vec<f64>; }
impl<const N: usize> Flat for [f64; N] {
    fn flat(&self) -> Vec<f64> { self.to_vec() }
}
impl<const N: usize, const M: usize> Flat for Box<[[f64; N]; M]> {
    fn flat(&self) -> Vec<f64> { self.as_flattened().to_vec() }
}

/// TALOS generated with `--x4` (paired.sh with TALOS_X4=1): the shipped module has no
/// `*_x4` functions (they would take its file's build over 60 s).
#[cfg(feature = "talos_x4")]
#[path = "talos_x4.rs"]
#[allow(dead_code, clippy::all)]
mod talos_x4;

fn main() {
    println!("{:15} {:34} {:>9} {:10} {:>9} {:>8}   largest difference (x4: values differing)", "robot", "function", "ours ns", "anchor", "anchor ns", "ratio");
    robot!(ur10, "ur10", "ur10_robot.urdf", false);
    x4_rows!(ur10, g::ur10, "ur10", false);
    robot!(staubli_tx40, "staubli_tx40", "tx40_mdh_modified.urdf", false);
    x4_rows!(staubli_tx40, g::staubli_tx40, "staubli_tx40", false);
    robot!(panda, "panda", "panda.urdf", false);
    x4_rows!(panda, g::panda, "panda", false);
    robot!(tiago, "tiago_no_hand", "tiago_no_hand.urdf", false);
    x4_rows!(tiago, g::tiago, "tiago_no_hand", false);
    robot!(talos_full_v2, "talos_full_v2", "talos_full_v2.urdf", true);
    #[cfg(feature = "talos_x4")]
    x4_rows!(talos_full_v2, talos_x4, "talos_full_v2", true);
}
