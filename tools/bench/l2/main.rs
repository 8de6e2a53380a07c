//! TALOS's regressors against half of TALOS (`tools/bench/l2.sh`): the times of
//! `regressor_nonzeros` and the dense `regressor` of both in one program (the states of
//! `tools/bench/states.rs`, 64 cycled, 400 batches, the median), and with an argument
//! (`nz`, `dense`, `half-nz`, `half-dense`) NCALLS calls of that one function only, for
//! cachegrind (the count printed, for the script to divide by).
use std::hint::black_box;
use std::time::Instant;
#[allow(dead_code, unused)]
#[path = "full.rs"]
mod full;
#[allow(dead_code, unused)]
#[path = "half.rs"]
mod half;
#[path = "states.rs"]
mod states;

const NSTATES: usize = 64;
const NBATCH: usize = 400;
/// Calls of one function under cachegrind.
const NCALLS: usize = 2000;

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
    let (q, v, a) = states::states::<{ full::NQ }, { full::NV }>(NSTATES, true);
    let head = |x: &[f64]| -> [f64; half::NV] { x[..half::NV].try_into().unwrap() };
    let hq: Vec<[f64; half::NQ]> = q
        .iter()
        .map(|x| x[..half::NQ].try_into().unwrap())
        .collect();
    let hv: Vec<[f64; half::NV]> = v.iter().map(|x| head(x)).collect();
    let ha: Vec<[f64; half::NV]> = a.iter().map(|x| head(x)).collect();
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
        "half-nz" => half::regressor_nonzeros(
            black_box(&hq[s]),
            black_box(&hv[s]),
            black_box(&ha[s]),
            &mut hnz,
        ),
        "half-dense" => half::regressor(
            black_box(&hq[s]),
            black_box(&hv[s]),
            black_box(&ha[s]),
            &mut hdense,
        ),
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
