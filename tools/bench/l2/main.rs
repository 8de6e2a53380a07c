//! TALOS's regressors against half of TALOS (`tools/bench/l2.sh`): the times of
//! `regressor_nonzeros` and the dense `regressor` of both in one program (the states of
//! `tools/bench/main.rs`: q in [-1.4, 1.4], the quaternion normalised, v and a in [-2, 2];
//! 64 states cycled, 400 batches, the median), and with an argument (`nz`, `dense`,
//! `half-nz`, `half-dense`) 2000 calls of that one function only, for cachegrind.
use std::hint::black_box;
use std::time::Instant;
#[allow(dead_code, unused)]
#[path = "full.rs"]
mod full;
#[allow(dead_code, unused)]
#[path = "half.rs"]
mod half;

const NSTATES: usize = 64;
const NBATCH: usize = 400;
/// Calls of one function under cachegrind.
const NCALLS: usize = 2000;

struct Lcg(u64);
impl Lcg {
    /// Uniform in [-1, 1).
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((self.0 >> 11) as f64) / ((1u64 << 53) as f64) * 2.0 - 1.0
    }
}

/// The median over NBATCH batches of the ns per call of `f` over the states.
fn median_ns(mut f: impl FnMut(usize)) -> f64 {
    for s in 0..NSTATES * 20 {
        f(s % NSTATES);
    }
    let mut t: Vec<f64> = (0..NBATCH)
        .map(|_| {
            let t0 = Instant::now();
            for s in 0..NSTATES {
                f(s);
            }
            t0.elapsed().as_nanos() as f64 / NSTATES as f64
        })
        .collect();
    t.sort_by(|a, b| a.total_cmp(b));
    t[NBATCH / 2]
}

fn main() {
    // The half robot's coordinates are the first ones of the whole robot's (the free
    // flyer, then its joints in the same order, the right limbs removed).
    assert!(half::NQ <= full::NQ && half::NV <= full::NV);
    let mut rng = Lcg(7);
    let q: Vec<[f64; full::NQ]> = (0..NSTATES)
        .map(|_| {
            let mut q = [0.0; full::NQ];
            q.iter_mut().for_each(|x| *x = 1.4 * rng.next());
            let n = q[3..7].iter().map(|x| x * x).sum::<f64>().sqrt();
            q[3..7].iter_mut().for_each(|x| *x /= n);
            q
        })
        .collect();
    let mut va = || -> Vec<[f64; full::NV]> {
        (0..NSTATES)
            .map(|_| std::array::from_fn(|_| 2.0 * rng.next()))
            .collect()
    };
    let (v, a) = (va(), va());
    let hq = |s: usize| -> &[f64; half::NQ] { q[s][..half::NQ].try_into().unwrap() };
    let hv = |x: &[[f64; full::NV]], s: usize| -> [f64; half::NV] {
        x[s][..half::NV].try_into().unwrap()
    };
    let mut nz = Box::new([0.0; full::REGRESSOR_NNZ]);
    let mut dense = Box::new([[0.0; full::N_PARAMS]; full::NV]);
    let mut hnz = Box::new([0.0; half::REGRESSOR_NNZ]);
    let mut hdense = Box::new([[0.0; half::N_PARAMS]; half::NV]);
    let mut run = |which: &str, s: usize| match which {
        "nz" => full::regressor_nonzeros(
            black_box(&q[s]),
            black_box(&v[s]),
            black_box(&a[s]),
            &mut nz,
        ),
        "dense" => full::regressor(
            black_box(&q[s]),
            black_box(&v[s]),
            black_box(&a[s]),
            &mut dense,
        ),
        "half-nz" => half::regressor_nonzeros(black_box(hq(s)), &hv(&v, s), &hv(&a, s), &mut hnz),
        "half-dense" => half::regressor(black_box(hq(s)), &hv(&v, s), &hv(&a, s), &mut hdense),
        _ => panic!("expected nz, dense, half-nz or half-dense"),
    };
    if let Some(which) = std::env::args().nth(1) {
        for k in 0..NCALLS {
            run(&which, k % NSTATES);
        }
        println!("{which}: {NCALLS} calls");
        return;
    }
    println!(
        "TALOS: {} joints, {} non-zeros; half: {} joints, {} non-zeros",
        full::N_JOINTS,
        full::REGRESSOR_NNZ,
        half::N_JOINTS,
        half::REGRESSOR_NNZ
    );
    for rep in 0..3 {
        let t: Vec<String> = ["nz", "dense", "half-nz", "half-dense"]
            .iter()
            .map(|w| format!("{w} {:.0} ns", median_ns(|s| run(w, s))))
            .collect();
        println!("repeat {rep}: {}", t.join(", "));
    }
}
