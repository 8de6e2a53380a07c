//! Two versions of one generated module (`--controller`), A and B, timed in one program by
//! `tools/bench/paired/paired.rs`'s method: for each function, NBATCH pairs of batches of
//! NSTATES states (the states of `tools/bench/main.rs`, the same generator and seed), the
//! order swapped every pair, at 64 layouts of the stack and the output (see [`ratio`]):
//! B's time over A's, each summed over the layouts; three repeats. Built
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
const NBATCH: usize = 640;

/// The start of `buf` as an `R x C` array.
fn view<const R: usize, const C: usize>(buf: &mut [f64]) -> &mut [[f64; C]; R] {
    buf.as_chunks_mut::<C>()
        .0
        .first_chunk_mut::<R>()
        .expect("an output of at most 2^16 entries")
}

fn batch(f: &mut impl FnMut(usize, usize), off: usize) -> f64 {
    let t0 = Instant::now();
    for s in 0..NSTATES {
        f(s, off);
    }
    t0.elapsed().as_nanos() as f64
}

/// `f` called `depth` frames deeper (each at least 64 bytes of stack), so that the
/// stack frame of the function it times, where its spills go, sits at another offset
/// from the output and the states.
#[inline(never)]
fn padded(depth: usize, f: &mut dyn FnMut()) {
    let pad = [0u8; 48];
    black_box(&pad);
    if depth == 0 {
        f()
    } else {
        padded(depth - 1, f)
    }
}

/// `time(fb) / time(fa)` over NBATCH pairs of batches. `fa` and `fb` take the state and
/// the output's offset in `buf` (in `f64`s). Pair `k` runs at layout `k mod layouts`
/// (`AB_LAYOUTS`, default 64): a stack depth (see [`padded`]) and an output offset,
/// both stepped by 64 bytes over 4 KB, so that the function's spills, its output and
/// the states meet at other offsets modulo 4 KB. A function's own time moved 1.02-1.14x
/// over them, the ratios a few percent (docs/benchmarks.md, "Where a function sits").
/// Returns the ratio of the sums over the layouts of each one's median time, the median
/// of the pairs' ratios, the range of the layouts' ratios and A's spread over them.
fn ratio(mut fa: impl FnMut(usize, usize), mut fb: impl FnMut(usize, usize)) -> Layouts {
    let layouts: usize = std::env::var("AB_LAYOUTS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(64)
        .max(1);
    for s in 0..NSTATES * 20 {
        fa(s % NSTATES, 0);
        fb(s % NSTATES, 0);
    }
    // Per layout, the times of A and B.
    let mut at: Vec<(Vec<f64>, Vec<f64>)> = vec![(Vec::new(), Vec::new()); layouts];
    let mut pairs: Vec<f64> = Vec::new();
    for k in 0..NBATCH {
        let l = k % layouts;
        let (depth, off) = ((l * 37) % layouts, ((l * 11) % layouts) * 8);
        let (mut ta, mut tb) = (0.0, 0.0);
        padded(depth, &mut || {
            if k % 2 == 0 {
                ta = batch(&mut fa, off);
                tb = batch(&mut fb, off);
            } else {
                tb = batch(&mut fb, off);
                ta = batch(&mut fa, off);
            }
        });
        at[l].0.push(ta);
        at[l].1.push(tb);
        pairs.push(tb / ta);
    }
    let med = |mut v: Vec<f64>| {
        v.sort_by(|x, y| x.total_cmp(y));
        v[v.len() / 2]
    };
    let per: Vec<(f64, f64)> = at.into_iter().map(|(a, b)| (med(a), med(b))).collect();
    let (sa, sb) = per.iter().fold((0.0, 0.0), |(x, y), (a, b)| (x + a, y + b));
    let lr: Vec<f64> = per.iter().map(|(a, b)| b / a).collect();
    let la: Vec<f64> = per.iter().map(|(a, _)| *a).collect();
    let fold = |v: &[f64], f: fn(f64, f64) -> f64, z: f64| v.iter().copied().fold(z, f);
    Layouts {
        mean: sb / sa,
        pairs: med(pairs),
        lo: fold(&lr, f64::min, f64::INFINITY),
        hi: fold(&lr, f64::max, 0.0),
        a_spread: fold(&la, f64::max, 0.0) / fold(&la, f64::min, f64::INFINITY),
    }
}

/// One comparison over the layouts (see [`ratio`]).
struct Layouts {
    /// B's time over A's, each the sum over the layouts of its median time there.
    mean: f64,
    /// The median of the pairs' ratios.
    pairs: f64,
    /// The smallest and largest ratio of one layout's medians.
    lo: f64,
    hi: f64,
    /// A's slowest layout over its fastest.
    a_spread: f64,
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
    let buf = std::cell::RefCell::new(vec![0.0f64; (1 << 16) + 4096]);
    macro_rules! cmp {
        ($name:literal, |$m:ident, $q:ident, $v:ident, $x:ident, $o:ident| [$r:expr, $c:expr] $call:expr) => {{
            let mut rs = Vec::new();
            for _ in 0..3 {
                rs.push(ratio(
                    |s, off| {
                        let ($q, $v, $x) = (&qs[s], &vs[s], &as_[s]);
                        use a as $m;
                        let mut guard = buf.borrow_mut();
                        let $o = view::<{ $r }, { $c }>(&mut guard[off..]);
                        $call;
                        black_box($o);
                    },
                    |s, off| {
                        let ($q, $v, $x) = (&qs[s], &vs[s], &as_[s]);
                        use b as $m;
                        let mut guard = buf.borrow_mut();
                        let $o = view::<{ $r }, { $c }>(&mut guard[off..]);
                        $call;
                        black_box($o);
                    },
                ));
            }
            let m: Vec<String> = rs.iter().map(|r: &Layouts| format!("{:.3}", r.mean)).collect();
            let r = &rs[0];
            println!(
                "{:20} B/A {}  (pairs' median {:.3}; layouts {:.3}-{:.3}; A over layouts {:.2}x)",
                $name,
                m.join(" "),
                r.pairs,
                r.lo,
                r.hi,
                r.a_spread
            );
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
