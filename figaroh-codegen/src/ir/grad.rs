//! Reverse-mode differentiation on the graph: the adjoint of every node, built as new
//! nodes of the same graph (so the smart constructors fold, simplify and share them
//! as they do the forward trace).

use super::{Expr, Graph, Node, NodeId};
use crate::scalar::Scalar;
use std::collections::HashMap;

/// The vector-Jacobian product: the gradient of `sum_k seeds[k] * outputs[k]` with
/// respect to each of `wrt` (inputs of `g`), as expressions of `g`.
///
/// `outputs` and `seeds` have one entry each per output (`seeds` are usually new
/// inputs, `ybar`); an output that is a constant contributes nothing. The adjoints are
/// propagated once over the nodes in reverse topological order (the arena order), so
/// the cost is a small multiple of the forward trace's (Griewank's cheap gradient).
/// `sign` has derivative zero (piecewise constant), `sqrt` `1 / (2 sqrt x)`.
///
/// # Panics
/// If `outputs` and `seeds` differ in length, or an element of `wrt` is not an input
/// node of `g` (internal callers only).
pub fn vjp<'g>(
    g: &'g Graph,
    outputs: &[Expr<'g>],
    seeds: &[Expr<'g>],
    wrt: &[Expr<'g>],
) -> Vec<Expr<'g>> {
    assert_eq!(outputs.len(), seeds.len(), "vjp: one seed per output");
    let node = |id: NodeId| Expr::Node(g, id);
    let mut adj: HashMap<NodeId, Expr<'g>> = HashMap::new();
    let add = |adj: &mut HashMap<NodeId, Expr<'g>>, id: NodeId, x: Expr<'g>| {
        if x.as_const() == Some(0.0) {
            return;
        }
        let e = adj.entry(id).or_insert(Expr::zero());
        *e = *e + x;
    };
    let mut top = None;
    for (o, s) in outputs.iter().zip(seeds) {
        if let Expr::Node(_, id) = *o {
            if matches!(g.node(id), Node::Const(_)) {
                continue;
            }
            add(&mut adj, id, *s);
            top = top.max(Some(id));
        }
    }
    let Some(top) = top else {
        return vec![Expr::zero(); wrt.len()];
    };
    // Only the nodes up to the last output: the adjoint nodes created below come after.
    for i in (0..=top.0).rev() {
        let id = NodeId(i);
        let Some(&ga) = adj.get(&id) else {
            continue;
        };
        match g.node(id) {
            Node::Const(_) | Node::Input(_) => continue,
            Node::Add(a, b) => {
                add(&mut adj, a, ga);
                add(&mut adj, b, ga);
            }
            Node::Sub(a, b) => {
                add(&mut adj, a, ga);
                add(&mut adj, b, -ga);
            }
            Node::Mul(a, b) => {
                add(&mut adj, a, ga * node(b));
                add(&mut adj, b, ga * node(a));
            }
            Node::Div(a, b) => {
                let q = ga / node(b);
                add(&mut adj, a, q);
                add(&mut adj, b, -(q * node(id)));
            }
            Node::Neg(a) => add(&mut adj, a, -ga),
            Node::Sin(a) => add(&mut adj, a, ga * node(a).cos()),
            Node::Cos(a) => add(&mut adj, a, -(ga * node(a).sin())),
            Node::Sqrt(a) => add(&mut adj, a, ga / (Expr::from_f64(2.0) * node(id))),
            Node::Sign(_) => {}
        }
        // The adjoint of an inner node is used up: inputs keep theirs.
        if !matches!(g.node(id), Node::Input(_)) {
            adj.remove(&id);
        }
    }
    wrt.iter()
        .map(|w| {
            let Expr::Node(_, id) = *w else {
                panic!("vjp: wrt must be inputs of the graph")
            };
            assert!(
                matches!(g.node(id), Node::Input(_)),
                "vjp: wrt must be inputs of the graph"
            );
            adj.get(&id).copied().unwrap_or(Expr::zero())
        })
        .collect()
}
