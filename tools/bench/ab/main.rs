//! Two versions of one generated module (`--controller`), A and B, timed in one program:
//! for each function, 400 pairs of batches of 64 states, the order swapped every pair, the
//! ratio B / A of each pair, median; three repeats. Built by `tools/bench/ab.sh`, which
//! copies the modules in with every public function `#[inline(never)]`, as a library's
//! functions are to their callers (inlined into the timing loop, one copy's and not the
//! other's, a function measured up to 2x apart from itself).
use std::hint::black_box;
use std::time::Instant;
#[allow(dead_code, unused)]
#[path = "a.rs"]
mod a;
#[allow(dead_code, unused)]
#[path = "b.rs"]
mod b;

const NS: usize = 64;

struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((self.0 >> 11) as f64) / ((1u64 << 53) as f64) * 4.0 - 2.0
    }
}

/// Median over 400 pairs of `time(fb) / time(fa)` for a batch of `NS` states.
fn ratio(mut fa: impl FnMut(usize), mut fb: impl FnMut(usize)) -> f64 {
    for s in 0..NS * 5 {
        fa(s % NS);
        fb(s % NS);
    }
    let mut r = Vec::with_capacity(400);
    for k in 0..400 {
        let mut t = |f: &mut dyn FnMut(usize)| {
            let t0 = Instant::now();
            for s in 0..NS {
                f(s);
            }
            t0.elapsed().as_nanos() as f64
        };
        let (ta, tb) = if k % 2 == 0 {
            let x = t(&mut fa);
            (x, t(&mut fb))
        } else {
            let y = t(&mut fb);
            (t(&mut fa), y)
        };
        r.push(tb / ta);
    }
    r.sort_by(|x, y| x.total_cmp(y));
    r[200]
}

macro_rules! cmp {
    ($name:literal, |$m:ident, $q:ident, $v:ident, $a:ident, $o:ident| $call:expr, $out:expr, $qs:ident, $vs:ident, $as:ident) => {{
        let mut rs = Vec::new();
        for _ in 0..3 {
            let (mut oa, mut ob) = ($out, $out);
            rs.push(ratio(
                |s| {
                    let ($q, $v, $a) = (&$qs[s], &$vs[s], &$as[s]);
                    use a as $m;
                    let $o = &mut oa;
                    $call;
                    black_box(&mut oa);
                },
                |s| {
                    let ($q, $v, $a) = (&$qs[s], &$vs[s], &$as[s]);
                    use b as $m;
                    let $o = &mut ob;
                    $call;
                    black_box(&mut ob);
                },
            ));
        }
        println!("{:20} B/A {:.3} {:.3} {:.3}", $name, rs[0], rs[1], rs[2]);
    }};
}

fn main() {
    assert_eq!(
        (a::NQ, a::NV, a::N_PARAMS),
        (b::NQ, b::NV, b::N_PARAMS),
        "two robots"
    );
    let mut rng = Lcg(7);
    let mut qs = vec![[0.0f64; a::NQ]; NS];
    let mut vs = vec![[0.0f64; a::NV]; NS];
    let mut as_ = vec![[0.0f64; a::NV]; NS];
    for s in 0..NS {
        for i in 0..a::NQ {
            qs[s][i] = 1.5 * rng.next();
        }
        for i in 0..a::NV {
            vs[s][i] = rng.next();
            as_[s][i] = rng.next();
        }
    }
    let p = a::NOMINAL_PARAMS;
    cmp!(
        "regressor_nonzeros",
        |m, q, v, a, o| m::regressor_nonzeros(q, v, a, o),
        [0.0f64; a::REGRESSOR_NNZ],
        qs,
        vs,
        as_
    );
    cmp!(
        "regressor",
        |m, q, v, a, o| m::regressor(q, v, a, o),
        [[0.0f64; a::N_PARAMS]; a::NV],
        qs,
        vs,
        as_
    );
    cmp!(
        "base_regressor",
        |m, q, v, a, o| m::base_regressor(q, v, a, o),
        [[0.0f64; a::N_BASE]; a::NV],
        qs,
        vs,
        as_
    );
    cmp!(
        "inverse_dynamics",
        |m, q, v, a, o| m::inverse_dynamics(q, v, a, o),
        [0.0f64; a::NV],
        qs,
        vs,
        as_
    );
    cmp!(
        "torques",
        |m, q, v, a, o| m::torques(q, v, a, &p, o),
        [0.0f64; a::NV],
        qs,
        vs,
        as_
    );
    cmp!(
        "nonlinear_effects",
        |m, q, v, a, o| m::nonlinear_effects(q, v, o),
        [0.0f64; a::NV],
        qs,
        vs,
        as_
    );
    cmp!(
        "gravity",
        |m, q, v, a, o| m::gravity(q, o),
        [0.0f64; a::NV],
        qs,
        vs,
        as_
    );
    cmp!(
        "mass_matrix",
        |m, q, v, a, o| m::mass_matrix(q, o),
        [[0.0f64; a::NV]; a::NV],
        qs,
        vs,
        as_
    );
    cmp!(
        "coriolis_matrix",
        |m, q, v, a, o| m::coriolis_matrix(q, v, o),
        [[0.0f64; a::NV]; a::NV],
        qs,
        vs,
        as_
    );
    cmp!(
        "forward_dynamics",
        |m, q, v, a, o| m::forward_dynamics(q, v, a, o),
        [0.0f64; a::NV],
        qs,
        vs,
        as_
    );
}
