//! The states the timing programs of `tools/bench/` call the generated functions at, the
//! ones of `tools/bench/main.rs` (the same generator, seed and order): per state, `q`
//! uniform in [-1.4, 1.4] (a free flyer's quaternion `q[3..7]` normalised), then `v` and
//! `a` interleaved, uniform in [-2, 2]. `ab.sh`, `paired.sh` and `l2.sh` copy this file
//! beside their program; `main.rs` keeps its own copy, in step by hand, because the
//! anchors' `generated/run.sh` copies that one file alone.

struct Lcg(u64);

impl Lcg {
    /// Uniform in [-2, 2).
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((self.0 >> 11) as f64) / ((1u64 << 53) as f64) * 4.0 - 2.0
    }
}

/// `n` states `(q, v, a)` of a robot of `NQ` coordinates and `NV` velocities, a free flyer
/// at `q[0..7]` if `ff`.
pub fn states<const NQ: usize, const NV: usize>(
    n: usize,
    ff: bool,
) -> (Vec<[f64; NQ]>, Vec<[f64; NV]>, Vec<[f64; NV]>) {
    let mut rng = Lcg(7);
    let mut qs = vec![[0.0f64; NQ]; n];
    let mut vs = vec![[0.0f64; NV]; n];
    let mut as_ = vec![[0.0f64; NV]; n];
    for s in 0..n {
        for i in 0..NQ {
            qs[s][i] = 0.7 * rng.next();
        }
        if ff {
            let norm = qs[s][3..7].iter().map(|x| x * x).sum::<f64>().sqrt();
            qs[s][3..7].iter_mut().for_each(|x| *x /= norm);
        }
        for i in 0..NV {
            vs[s][i] = rng.next();
            as_[s][i] = rng.next();
        }
    }
    (qs, vs, as_)
}
