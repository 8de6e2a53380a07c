//! Two versions of one generated module (`--controller`), A and B, timed in one program by
//! `tools/bench/paired/paired.rs`'s method: for each function, NBATCH pairs of batches of
//! NSTATES states (the states of `tools/bench/main.rs`, the same generator and seed), the
//! order swapped every pair, the median of the pairs' ratios B / A; three repeats. Built
//! by `tools/bench/ab.sh`, which copies the modules in with every public function
//! `#[inline(never)]`, as a library's functions are to their callers (inlined into the
//! timing loop, one copy's and not the other's, a function measured up to 2x apart from
//! itself). The states come from `tools/bench/states.rs`; the pairing is kept in step with
//! `paired.rs` by hand.
use std::hint::black_box;
use std::time::Instant;
#[allow(dead_code, unused)]
#[path = "a.rs"]
mod a;
#[allow(dead_code, unused)]
#[path = "b.rs"]
mod b;
#[path = "states.rs"]
mod states;

const NSTATES: usize = 64;
const NBATCH: usize = 400;

/// The start of `buf` as an `R x C` array.
fn view<const R: usize, const C: usize>(buf: &mut [f64]) -> &mut [[f64; C]; R] {
    buf.as_chunks_mut::<C>()
        .0
        .first_chunk_mut::<R>()
        .expect("an output of at most 2^16 entries")
}

fn batch(f: &mut impl FnMut(usize)) -> f64 {
    let t0 = Instant::now();
    for s in 0..NSTATES {
        f(s);
    }
    t0.elapsed().as_nanos() as f64
}

/// The median over NBATCH pairs of batches of `time(fb) / time(fa)`.
fn ratio(mut fa: impl FnMut(usize), mut fb: impl FnMut(usize)) -> f64 {
    for s in 0..NSTATES * 20 {
        fa(s % NSTATES);
        fb(s % NSTATES);
    }
    let mut r: Vec<f64> = (0..NBATCH)
        .map(|k| {
            if k % 2 == 0 {
                let ta = batch(&mut fa);
                batch(&mut fb) / ta
            } else {
                let tb = batch(&mut fb);
                tb / batch(&mut fa)
            }
        })
        .collect();
    r.sort_by(|x, y| x.total_cmp(y));
    r[NBATCH / 2]
}

#[allow(unused_variables)] // not every function reads every state
fn main() {
    assert_eq!(
        (a::NQ, a::NV, a::N_PARAMS),
        (b::NQ, b::NV, b::N_PARAMS),
        "two robots"
    );
    let (qs, vs, as_) = states::states::<{ a::NQ }, { a::NV }>(NSTATES, a::NQ == a::NV + 1);
    let p = a::NOMINAL_PARAMS;
    // `m` is the module, `o` its output (`view` of `buf` at the shape `$shape`, the
    // module's own, so that A and B may differ in size), the states `q`, `v`, `x` (the
    // accelerations). One buffer for both: two arrays at different addresses measured the
    // same function up to 1.28x apart from itself (their offsets against the callee's
    // stack frame, presumably 4K aliasing).
    let buf = std::cell::RefCell::new(vec![0.0f64; 1 << 16]);
    macro_rules! cmp {
        ($name:literal, |$m:ident, $q:ident, $v:ident, $x:ident, $o:ident| [$r:expr, $c:expr] $call:expr) => {{
            let mut rs = Vec::new();
            for _ in 0..3 {
                rs.push(ratio(
                    |s| {
                        let ($q, $v, $x) = (&qs[s], &vs[s], &as_[s]);
                        use a as $m;
                        let mut guard = buf.borrow_mut();
                        let $o = view::<{ $r }, { $c }>(&mut guard);
                        $call;
                        black_box($o);
                    },
                    |s| {
                        let ($q, $v, $x) = (&qs[s], &vs[s], &as_[s]);
                        use b as $m;
                        let mut guard = buf.borrow_mut();
                        let $o = view::<{ $r }, { $c }>(&mut guard);
                        $call;
                        black_box($o);
                    },
                ));
            }
            println!("{:20} B/A {:.3} {:.3} {:.3}", $name, rs[0], rs[1], rs[2]);
        }};
    }
    // Flat outputs as one row.
    cmp!("regressor_nonzeros", |m, q, v, x, o| [1, m::REGRESSOR_NNZ] m::regressor_nonzeros(q, v, x, &mut o[0]));
    cmp!("regressor", |m, q, v, x, o| [m::NV, m::N_PARAMS] m::regressor(q, v, x, o));
    cmp!("base_regressor", |m, q, v, x, o| [m::NV, m::N_BASE] m::base_regressor(q, v, x, o));
    cmp!("inverse_dynamics", |m, q, v, x, o| [1, m::NV] m::inverse_dynamics(q, v, x, &mut o[0]));
    cmp!("torques", |m, q, v, x, o| [1, m::NV] m::torques(q, v, x, &p, &mut o[0]));
    cmp!("nonlinear_effects", |m, q, v, x, o| [1, m::NV] m::nonlinear_effects(q, v, &mut o[0]));
    cmp!("gravity", |m, q, v, x, o| [1, m::NV] m::gravity(q, &mut o[0]));
    cmp!("mass_matrix", |m, q, v, x, o| [m::NV, m::NV] m::mass_matrix(q, o));
    cmp!("coriolis_matrix", |m, q, v, x, o| [m::NV, m::NV] m::coriolis_matrix(q, v, o));
    cmp!("forward_dynamics", |m, q, v, x, o| [1, m::NV] m::forward_dynamics(q, v, x, &mut o[0]));
    // v_ref = v, a_ref = the state's acceleration: the regressor's own values. (Modules
    // with `--config` extra columns have no Slotine-Li regressor: drop this line for them.)
    cmp!("slotine_li_regressor", |m, q, v, x, o| [m::NV, m::N_PARAMS] m::slotine_li_regressor(q, v, v, x, o));
}
