//! An interpreter for the graph: the third leg of the equivalence tests
//! (`f64` path == interpreted graph == generated code).

use super::{Graph, Node};
use crate::rt;

/// Values of every node for the given input values (indexed by input number).
/// Functions are evaluated by the generated code's own helpers (`rt`: `sin_cos`,
/// `sqrt`, NumPy's `sign`).
pub fn eval(g: &Graph, inputs: &[f64]) -> Vec<f64> {
    let nodes = g.nodes();
    let mut val = vec![0.0; nodes.len()];
    for (i, n) in nodes.iter().enumerate() {
        let v = |id: super::NodeId| val[id.0 as usize];
        val[i] = match *n {
            Node::Const(b) => f64::from_bits(b),
            Node::Input(k) => inputs[k as usize],
            Node::Add(a, b) => v(a) + v(b),
            Node::Sub(a, b) => v(a) - v(b),
            Node::Mul(a, b) => v(a) * v(b),
            Node::Div(a, b) => v(a) / v(b),
            Node::Neg(a) => -v(a),
            Node::Sin(a) => rt::sin_cos(v(a)).0,
            Node::Cos(a) => rt::sin_cos(v(a)).1,
            Node::Sqrt(a) => rt::sqrt(v(a)),
            Node::Sign(a) => rt::sign(v(a)),
        };
    }
    val
}
