//! Derivatives (issue 13, item 1): the compiler's reverse mode (`ir::vjp`, interpreted,
//! and the generated `*_vjp` functions) and the `f64` path's forward mode
//! (`params::regressor_vjp` / `torques_vjp`, dual numbers) against central finite
//! differences of the `f64` regressor and torques, on every robot of the fixtures.

use figaroh_codegen::algo::GRAVITY;
use figaroh_codegen::ir::{eval, vjp, Expr, Graph};
use figaroh_codegen::params::{
    regressor_into, regressor_vjp, torques_into, torques_vjp, Extras, ParamLayout,
    RegressorWorkspace,
};
use figaroh_codegen::sampling::{random_configuration, random_vector, Rng};
use figaroh_codegen::{Model, Scalar};
use figaroh_tests::{fixture_names, Fixture};

/// Relative error of `got` against `want`: the largest entry difference over the
/// largest entry of `want` (norm-wise, so that entries that are zero by structure do
/// not divide by zero).
fn rel(got: &[f64], want: &[f64]) -> f64 {
    let scale = want.iter().fold(0.0f64, |m, x| m.max(x.abs())).max(1e-300);
    got.iter()
        .zip(want)
        .fold(0.0f64, |m, (g, w)| m.max((g - w).abs()))
        / scale
}

/// Central differences of `f` over `x` (step `1e-6 max(1, |x_k|)`).
fn central(x: &[f64], f: impl Fn(&[f64]) -> f64) -> Vec<f64> {
    (0..x.len())
        .map(|k| {
            let h = 1e-6 * x[k].abs().max(1.0);
            let (mut p, mut m) = (x.to_vec(), x.to_vec());
            p[k] += h;
            m[k] -= h;
            (f(&p) - f(&m)) / (2.0 * h)
        })
        .collect()
}

/// `sum ybar . Y(q, v, a)` and `taubar . tau(q, v, a)` on the `f64` path, with the
/// state packed as `[q; v; a]`.
struct Scalars<'a> {
    m: &'a Model,
    layout: &'a ParamLayout,
    params: &'a [f64],
}

impl Scalars<'_> {
    fn split<'x>(&self, x: &'x [f64]) -> (&'x [f64], &'x [f64], &'x [f64]) {
        let (nq, nv) = (self.m.nq, self.m.nv);
        (&x[..nq], &x[nq..nq + nv], &x[nq + nv..])
    }
    fn y_dot(&self, x: &[f64], ybar: &[f64]) -> f64 {
        let (q, v, a) = self.split(x);
        let mut rws = RegressorWorkspace::<f64>::new(self.m);
        let mut y = vec![0.0; self.m.nv * self.layout.len()];
        regressor_into(self.m, self.layout, &mut rws, q, v, a, GRAVITY, &mut y);
        y.iter().zip(ybar).map(|(a, b)| a * b).sum()
    }
    fn tau_dot(&self, x: &[f64], taubar: &[f64]) -> f64 {
        let (q, v, a) = self.split(x);
        let mut rws = RegressorWorkspace::<f64>::new(self.m);
        let mut t = vec![0.0; self.m.nv];
        torques_into(
            self.m,
            self.layout,
            &mut rws,
            self.params,
            q,
            v,
            a,
            GRAVITY,
            &mut t,
        );
        t.iter().zip(taubar).map(|(a, b)| a * b).sum()
    }
}

/// Reverse mode on the traced graph (interpreted), forward mode on the `f64` path, and
/// central differences agree, for the regressor (every column, friction and motor
/// columns included) and the torques, on every fixture robot.
#[test]
fn reverse_mode_forward_mode_and_finite_differences_agree() {
    for name in fixture_names() {
        let fx = Fixture::load(&name);
        let m = &fx.model;
        let layout = ParamLayout::figaroh(m, Extras::ALL);
        let (nq, nv, np) = (m.nq, m.nv, layout.len());
        let g = Graph::new();
        let q: Vec<Expr> = (0..nq).map(|i| g.input(format!("q[{i}]"))).collect();
        let v: Vec<Expr> = (0..nv).map(|i| g.input(format!("v[{i}]"))).collect();
        let a: Vec<Expr> = (0..nv).map(|i| g.input(format!("a[{i}]"))).collect();
        let p: Vec<Expr> = (0..np).map(|i| g.input(format!("p[{i}]"))).collect();
        let mut rws = RegressorWorkspace::<Expr>::new(m);
        let mut y = vec![Expr::zero(); nv * np];
        regressor_into(m, &layout, &mut rws, &q, &v, &a, GRAVITY, &mut y);
        let mut tau = vec![Expr::zero(); nv];
        torques_into(m, &layout, &mut rws, &p, &q, &v, &a, GRAVITY, &mut tau);
        let forward_nodes = g.len();
        let ybar: Vec<Expr> = (0..y.len())
            .map(|i| g.input(format!("ybar[{i}]")))
            .collect();
        let taubar: Vec<Expr> = (0..nv).map(|i| g.input(format!("taubar[{i}]"))).collect();
        let wrt: Vec<Expr> = q.iter().chain(&v).chain(&a).copied().collect();
        let gy = vjp(&g, &y, &ybar, &wrt);
        let gt = vjp(&g, &tau, &taubar, &wrt);
        g.verify()
            .unwrap_or_else(|e| panic!("{name}: {:?}", &e[..e.len().min(3)]));

        let mut rng = Rng::new(7);
        let (mut w_rev, mut w_fwd, mut w_fwd_rev): (f64, f64, f64) = (0.0, 0.0, 0.0);
        for _ in 0..2 {
            let qs = random_configuration(m, &mut rng);
            let vs = random_vector(nv, 2.0, &mut rng);
            let as_ = random_vector(nv, 2.0, &mut rng);
            let ps: Vec<f64> = (0..np).map(|_| rng.range(-1.0, 1.0)).collect();
            let yb: Vec<f64> = (0..nv * np).map(|_| rng.range(-1.0, 1.0)).collect();
            let tb: Vec<f64> = (0..nv).map(|_| rng.range(-1.0, 1.0)).collect();
            let x: Vec<f64> = qs.iter().chain(&vs).chain(&as_).copied().collect();
            let inputs: Vec<f64> = x.iter().chain(&ps).chain(&yb).chain(&tb).copied().collect();
            let vals = eval(&g, &inputs);
            let value = |e: &Expr| match e {
                Expr::Const(c) => *c,
                Expr::Node(_, id) => vals[id.0 as usize],
            };
            let rev_y: Vec<f64> = gy.iter().map(value).collect();
            let rev_t: Vec<f64> = gt.iter().map(value).collect();
            let s = Scalars {
                m,
                layout: &layout,
                params: &ps,
            };
            let fd_y = central(&x, |x| s.y_dot(x, &yb));
            let fd_t = central(&x, |x| s.tau_dot(x, &tb));
            let all: Vec<usize> = (0..np).collect();
            let mut fwd_y = vec![0.0; nq + 2 * nv];
            regressor_vjp(m, &layout, &all, &qs, &vs, &as_, GRAVITY, &yb, &mut fwd_y);
            let mut fwd_t = vec![0.0; nq + 2 * nv];
            torques_vjp(m, &layout, &ps, &qs, &vs, &as_, GRAVITY, &tb, &mut fwd_t);
            w_rev = w_rev.max(rel(&rev_y, &fd_y)).max(rel(&rev_t, &fd_t));
            w_fwd = w_fwd.max(rel(&fwd_y, &fd_y)).max(rel(&fwd_t, &fd_t));
            w_fwd_rev = w_fwd_rev.max(rel(&rev_y, &fwd_y)).max(rel(&rev_t, &fwd_t));
        }
        eprintln!(
            "{name:>16}: reverse vs central differences {w_rev:.1e}, forward vs central {w_fwd:.1e}, \
             reverse vs forward {w_fwd_rev:.1e} ({forward_nodes} nodes traced, {} with both adjoints)",
            g.len()
        );
        // The bound against central differences (their own error is ~1e-9 here);
        // the two exact methods agree to rounding.
        assert!(w_rev <= 1e-6, "{name}: reverse mode vs differences {w_rev}");
        assert!(w_fwd <= 1e-6, "{name}: forward mode vs differences {w_fwd}");
        assert!(w_fwd_rev <= 1e-11, "{name}: reverse vs forward {w_fwd_rev}");
    }
}

/// The generated `*_vjp` functions (reverse mode, compiled) against the `f64` path's
/// forward mode and central differences, for the generated robots that have them.
#[test]
fn generated_vjp_functions_match() {
    macro_rules! check {
        ($name:literal, $($m:ident)::+) => {{
            use $($m)::+ as gm;
            let fx = Fixture::load($name);
            let m = &fx.model;
            let layout = ParamLayout::pinocchio(m);
            let (nq, nv) = (m.nq, m.nv);
            let mut rng = Rng::new(11);
            let mut worst: f64 = 0.0;
            for _ in 0..3 {
                let qs = random_configuration(m, &mut rng);
                let vs = random_vector(nv, 2.0, &mut rng);
                let as_ = random_vector(nv, 2.0, &mut rng);
                let x: Vec<f64> = qs.iter().chain(&vs).chain(&as_).copied().collect();
                let yb: Vec<f64> = (0..gm::N_BASE_ENTRIES).map(|_| rng.range(-1.0, 1.0)).collect();
                let mut out = [0.0; gm::N_STATE];
                gm::base_regressor_vjp(
                    qs[..].try_into().unwrap(),
                    vs[..].try_into().unwrap(),
                    as_[..].try_into().unwrap(),
                    yb[..].try_into().unwrap(),
                    &mut out,
                );
                let mut want = vec![0.0; nq + 2 * nv];
                regressor_vjp(m, &layout, &gm::BASE_COLUMNS, &qs, &vs, &as_, GRAVITY, &yb, &mut want);
                worst = worst.max(rel(&out, &want));
                // And against differences of the generated base regressor itself.
                let fd = central(&x, |x| {
                    let mut y = [[0.0; gm::N_BASE]; gm::NV];
                    gm::base_regressor(
                        x[..nq].try_into().unwrap(),
                        x[nq..nq + nv].try_into().unwrap(),
                        x[nq + nv..].try_into().unwrap(),
                        &mut y,
                    );
                    y.iter().flatten().zip(&yb).map(|(a, b)| a * b).sum()
                });
                let fd_err = rel(&out, &fd);
                assert!(fd_err <= 1e-6, "{}: base_regressor_vjp vs differences {fd_err}", $name);

                let ys: Vec<f64> = (0..gm::N_BASE_STATIC_ENTRIES).map(|_| rng.range(-1.0, 1.0)).collect();
                let mut outs = [0.0; gm::NQ];
                gm::static_base_regressor_vjp(qs[..].try_into().unwrap(), ys[..].try_into().unwrap(), &mut outs);
                let z = vec![0.0; nv];
                let mut want = vec![0.0; nq + 2 * nv];
                regressor_vjp(m, &layout, &gm::STATIC_BASE_COLUMNS, &qs, &z, &z, GRAVITY, &ys, &mut want);
                worst = worst.max(rel(&outs, &want[..nq]));

                let ps = gm::NOMINAL_PARAMS;
                let tb: Vec<f64> = (0..nv).map(|_| rng.range(-1.0, 1.0)).collect();
                let mut outt = [0.0; gm::N_STATE];
                gm::torques_vjp(
                    qs[..].try_into().unwrap(),
                    vs[..].try_into().unwrap(),
                    as_[..].try_into().unwrap(),
                    &ps,
                    tb[..].try_into().unwrap(),
                    &mut outt,
                );
                let mut want = vec![0.0; nq + 2 * nv];
                torques_vjp(m, &layout, &ps, &qs, &vs, &as_, GRAVITY, &tb, &mut want);
                worst = worst.max(rel(&outt, &want));
            }
            eprintln!("{:>16}: generated *_vjp vs the f64 path's forward mode {worst:.1e}", $name);
            assert!(worst <= 1e-11, "{}: {worst}", $name);
        }};
    }
    check!("double_pendulum", figaroh_generated::double_pendulum);
    check!("ur10", figaroh_generated::ur10);
    check!("staubli_tx40", figaroh_generated::staubli_tx40);
    check!("tiago", figaroh_generated::tiago);
}
