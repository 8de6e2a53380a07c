//! Generated functions allocate nothing: a counting global allocator around the calls.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicUsize, Ordering};

struct Counting;

static ALLOCS: AtomicUsize = AtomicUsize::new(0);

thread_local! {
    // Only this thread's allocations count (the test harness allocates on its own).
    static COUNTING: Cell<bool> = const { Cell::new(false) };
}

fn count() {
    if COUNTING.with(|c| c.get()) {
        ALLOCS.fetch_add(1, Ordering::SeqCst);
    }
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        count();
        unsafe { System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        unsafe { System.dealloc(p, l) }
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, n: usize) -> *mut u8 {
        count();
        unsafe { System.realloc(p, l, n) }
    }
}

#[global_allocator]
static A: Counting = Counting;

macro_rules! calls {
    ($($m:ident)::+) => {{
        use $($m)::+ as g;
        // Outputs live in a Box allocated before counting (TALOS's are large).
        let mut y = Box::new([[0.0; g::N_PARAMS]; g::NV]);
        let mut yb = Box::new([[0.0; g::N_BASE]; g::NV]);
        let mut ys = Box::new([[0.0; g::N_BASE_STATIC]; g::NV]);
        let mut fp = Box::new([[[0.0; 4]; 3]; g::N_FRAMES]);
        let mut tau = [0.0; g::NV];
        let mut q = [0.1; g::NQ];
        for k in 0..g::N_JOINTS {
            // A valid configuration: unit quaternion for a free flyer, [cos, sin] for continuous joints.
            let (iq, nq) = (g::JOINT_IDX_Q[k], if k + 1 < g::N_JOINTS { g::JOINT_IDX_Q[k + 1] - g::JOINT_IDX_Q[k] } else { g::NQ - g::JOINT_IDX_Q[k] });
            if nq == 7 { q[iq + 3..iq + 7].copy_from_slice(&[0.0, 0.0, 0.0, 1.0]); }
            if nq == 2 { q[iq] = 1.0; q[iq + 1] = 0.0; }
        }
        let (v, a) = ([0.3; g::NV], [-0.2; g::NV]);
        let before = ALLOCS.load(Ordering::SeqCst);
        for _ in 0..10 {
            g::regressor(&q, &v, &a, &mut y);
            g::base_regressor(&q, &v, &a, &mut yb);
            g::static_base_regressor(&q, &mut ys);
            g::torques(&q, &v, &a, &g::NOMINAL_PARAMS, &mut tau);
            g::frame_placements(&q, &mut fp);
        }
        let n = ALLOCS.load(Ordering::SeqCst) - before;
        assert!(y[0].iter().chain(tau.iter()).all(|x| x.is_finite()));
        (g::ROBOT, n)
    }};
}

/// The derivatives of a module generated with them, called 10 times each.
macro_rules! vjp_calls {
    ($($m:ident)::+) => {{
        use $($m)::+ as g;
        let (q, v, a) = ([0.1; g::NQ], [0.3; g::NV], [-0.2; g::NV]);
        let ybar = Box::new([0.5; g::N_BASE_ENTRIES]);
        let ys = Box::new([0.5; g::N_BASE_STATIC_ENTRIES]);
        let (mut out, mut outq) = ([0.0; g::N_STATE], [0.0; g::NQ]);
        let before = ALLOCS.load(Ordering::SeqCst);
        for _ in 0..10 {
            g::base_regressor_vjp(&q, &v, &a, &ybar, &mut out);
            g::static_base_regressor_vjp(&q, &ys, &mut outq);
            g::torques_vjp(&q, &v, &a, &g::NOMINAL_PARAMS, &[0.5; g::NV], &mut out);
        }
        let n = ALLOCS.load(Ordering::SeqCst) - before;
        assert!(out.iter().chain(outq.iter()).all(|x| x.is_finite()));
        (g::ROBOT, n)
    }};
}

/// The controller functions of a module generated with them, called 10 times each.
macro_rules! controller_calls {
    ($($m:ident)::+) => {{
        use $($m)::+ as g;
        let (q, v, a) = ([0.1; g::NQ], [0.3; g::NV], [-0.2; g::NV]);
        let (mut tau, mut gr, mut h) = ([0.0; g::NV], [0.0; g::NV], [0.0; g::NV]);
        let (mut m, mut c, mut j) = ([[0.0; g::NV]; g::NV], [[0.0; g::NV]; g::NV], [[0.0; g::NV]; 6]);
        let (mut sl, mut slb) = (Box::new([[0.0; g::N_PARAMS]; g::NV]), Box::new([[0.0; g::N_BASE]; g::NV]));
        let before = ALLOCS.load(Ordering::SeqCst);
        for _ in 0..10 {
            g::inverse_dynamics(&q, &v, &a, &mut tau);
            g::gravity(&q, &mut gr);
            g::nonlinear_effects(&q, &v, &mut h);
            g::mass_matrix(&q, &mut m);
            g::coriolis_matrix(&q, &v, &mut c);
            g::frame_jacobian(&q, &mut j);
            g::slotine_li_regressor(&q, &v, &v, &a, &mut sl);
            g::slotine_li_base_regressor(&q, &v, &v, &a, &mut slb);
        }
        let n = ALLOCS.load(Ordering::SeqCst) - before;
        assert!(tau.iter().chain(&m[0]).chain(&c[0]).chain(&j[0]).all(|x| x.is_finite()));
        (g::ROBOT, n)
    }};
}

/// The four-state regressors of a module generated with them (`--x4`), 10 calls each.
macro_rules! x4_calls {
    ($($m:ident)::+) => {{
        use $($m)::+ as g;
        let (q, v, a) = ([[0.1; g::LANES]; g::NQ], [[0.3; g::LANES]; g::NV], [[-0.2; g::LANES]; g::NV]);
        let mut nz = Box::new([[0.0; g::LANES]; g::REGRESSOR_NNZ]);
        let mut yb = Box::new([[[0.0; g::LANES]; g::N_BASE]; g::NV]);
        let before = ALLOCS.load(Ordering::SeqCst);
        for _ in 0..10 {
            g::regressor_nonzeros_x4(&q, &v, &a, &mut nz);
            g::base_regressor_x4(&q, &v, &a, &mut yb);
        }
        let n = ALLOCS.load(Ordering::SeqCst) - before;
        assert!(nz.iter().flatten().all(|x| x.is_finite()));
        (g::ROBOT, n)
    }};
}

/// `forward_dynamics` (articulated-body algorithm) of a module with the URDF's bodies.
macro_rules! aba_calls {
    ($($m:ident)::+) => {{
        use $($m)::+ as g;
        let (q, v, tau) = ([0.1; g::NQ], [0.3; g::NV], [-0.2; g::NV]);
        let mut out = [0.0; g::NV];
        let before = ALLOCS.load(Ordering::SeqCst);
        for _ in 0..10 {
            g::forward_dynamics(&q, &v, &tau, &mut out);
        }
        (g::ROBOT, ALLOCS.load(Ordering::SeqCst) - before)
    }};
}

#[test]
fn generated_functions_allocate_nothing() {
    COUNTING.with(|c| c.set(true));
    for (robot, n) in [
        calls!(figaroh_generated::double_pendulum),
        calls!(figaroh_generated::ur10),
        calls!(figaroh_generated::staubli_tx40),
        calls!(figaroh_generated::panda),
        calls!(figaroh_generated::tiago),
        calls!(figaroh_generated::talos_full_v2),
        vjp_calls!(figaroh_generated::double_pendulum),
        vjp_calls!(figaroh_generated::ur10),
        vjp_calls!(figaroh_generated::staubli_tx40),
        vjp_calls!(figaroh_generated::tiago),
        controller_calls!(figaroh_generated::ur10),
        controller_calls!(figaroh_generated::staubli_tx40),
        controller_calls!(figaroh_generated::staubli_tx40_identified),
        controller_calls!(figaroh_generated::panda),
        controller_calls!(figaroh_generated::tiago),
        controller_calls!(figaroh_generated::talos_full_v2),
        aba_calls!(figaroh_generated::ur10),
        aba_calls!(figaroh_generated::staubli_tx40),
        aba_calls!(figaroh_generated::panda),
        aba_calls!(figaroh_generated::tiago),
        aba_calls!(figaroh_generated::talos_full_v2),
        x4_calls!(figaroh_generated::ur10),
        x4_calls!(figaroh_generated::staubli_tx40),
        x4_calls!(figaroh_generated::panda),
        x4_calls!(figaroh_generated::tiago),
    ] {
        assert_eq!(
            n, 0,
            "{robot}: {n} allocations in 10 calls of each function"
        );
    }
    // The counter does count: a Vec allocates.
    let before = ALLOCS.load(Ordering::SeqCst);
    let v: Vec<u8> = Vec::with_capacity(10);
    assert!(ALLOCS.load(Ordering::SeqCst) > before && v.capacity() == 10);
}
