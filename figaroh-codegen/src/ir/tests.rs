//! Rewrites, written as "input => expected" cases on the text form.

use super::*;
use crate::scalar::Scalar;

fn check(build: impl for<'g> Fn(&'g Graph) -> Vec<Expr<'g>>, expected: &str) {
    let g = Graph::new();
    let _ = build(&g);
    assert_eq!(g.to_string().trim(), expected.trim(), "graph:\n{g}");
    g.verify().unwrap();
}

#[test]
fn constants_fold_without_a_graph() {
    let c = Expr::Const(2.0) * Expr::Const(3.5) + Expr::from_f64(1.0);
    assert_eq!(c.as_const(), Some(8.0));
    let tiny = Expr::from_f64((core::f64::consts::FRAC_PI_2).cos());
    assert_eq!(tiny.as_const(), Some(0.0), "cos(pi/2) snaps to 0");
    assert_eq!(Expr::from_f64(1.0 - f64::EPSILON).as_const(), Some(1.0));
    assert_eq!(
        Expr::from_f64(1e-9).as_const(),
        Some(1e-9),
        "real small numbers stay"
    );
}

#[test]
fn identities_need_no_node() {
    let g = Graph::new();
    let x = g.input("q[0]");
    let (z, o) = (Expr::zero(), Expr::one());
    for e in [x * o, x + z, z + x, x - z, x / o] {
        assert_eq!(e.id_in(&g), x.id_in(&g));
    }
    for e in [x * z, z * x, x - x, z / x] {
        assert_eq!(e.as_const(), Some(0.0));
    }
    assert_eq!(g.len(), 1, "no node but the input:\n{g}");
    // -(-x) is x again (the inner negation stays as a dead node).
    assert_eq!((-(-x)).id_in(&g), x.id_in(&g));
}

#[test]
fn identical_subterms_are_stored_once() {
    check(
        |g| {
            let (x, y) = (g.input("q[0]"), g.input("q[1]"));
            vec![x * y, y * x, x * y + Expr::Const(0.0), (x * y) + (y * x)]
        },
        "x0 = input q[0]\nx1 = input q[1]\nx2 = mul x0 x1\nx3 = add x2 x2",
    );
}

#[test]
fn negations_move_outwards() {
    check(
        |g| {
            let (x, y) = (g.input("a"), g.input("b"));
            let ny = -y;
            vec![x + ny, x - ny, (-x) * y, x * Expr::Const(-1.0)]
        },
        // x2 is the -b built by the caller (dead once folded into x3 and x4).
        "x0 = input a\nx1 = input b\nx2 = neg x1\nx3 = sub x0 x1\nx4 = add x0 x1\nx5 = neg x0\nx6 = mul x0 x1\nx7 = neg x6",
    );
}

#[test]
fn constant_factors_combine() {
    check(
        |g| {
            let x = g.input("a");
            vec![Expr::Const(2.0) * (Expr::Const(3.0) * x)]
        },
        "x0 = input a\nx1 = const 3.0\nx2 = mul x0 x1\nx3 = const 6.0\nx4 = mul x0 x3",
    );
}

#[test]
fn stats_count_requests_and_nodes() {
    let g = Graph::new();
    let x = g.input("a");
    let _ = x * Expr::zero(); // folded
    let y = x * x; // created
    let _ = x * x; // shared
    let _ = y.sin();
    let s = g.stats();
    assert_eq!(s.requested, 4);
    assert_eq!(s.created, 2);
    assert_eq!(s.shared, 1);
}

#[test]
fn the_interpreter_evaluates_in_order() {
    let g = Graph::new();
    let (x, y) = (g.input("a"), g.input("b"));
    let e = (x * y - x.sin()) / y + (-x).sign();
    let vals = eval(&g, &[0.7, -2.0]);
    let Expr::Node(_, id) = e else { panic!() };
    let want = (0.7 * -2.0 - 0.7f64.sin()) / -2.0 - 1.0;
    assert!((vals[id.0 as usize] - want).abs() < 1e-15);
}

/// The reverse-mode adjoints of a small function with every operation, evaluated by the
/// interpreter, against the derivatives by hand.
#[test]
fn vjp_matches_derivatives_by_hand() {
    let g = Graph::new();
    let (x, y) = (g.input("x"), g.input("y"));
    let f1 = x.sin() * y + x.sqrt() / y - y.cos() + (-x) * x.sign();
    let f2 = x * y - y;
    let (s1, s2) = (g.input("s1"), g.input("s2"));
    let grad = vjp(&g, &[f1, f2, Expr::from_f64(3.0)], &[s1, s2, s1], &[x, y]);
    let (xv, yv, s1v, s2v) = (0.8, -1.3, 0.7, -2.0);
    let vals = eval(&g, &[xv, yv, s1v, s2v]);
    let at = |e: Expr<'_>| match e {
        Expr::Const(c) => c,
        Expr::Node(_, id) => vals[id.0 as usize],
    };
    // d f1/dx = cos x y + 1/(2 sqrt x y) - sign x; d f1/dy = sin x - sqrt x / y^2 + sin y.
    let dx = s1v * (xv.cos() * yv + 0.5 / (xv.sqrt() * yv) - 1.0) + s2v * yv;
    let dy = s1v * (xv.sin() - xv.sqrt() / (yv * yv) + yv.sin()) + s2v * (xv - 1.0);
    assert!((at(grad[0]) - dx).abs() < 1e-14, "{} vs {dx}", at(grad[0]));
    assert!((at(grad[1]) - dy).abs() < 1e-14, "{} vs {dy}", at(grad[1]));
    g.verify().unwrap();
}
