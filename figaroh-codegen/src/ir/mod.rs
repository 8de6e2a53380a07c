//! The symbolic scalar and its expression graph.
//!
//! A [`Graph`] is a flat, hash-consed arena of [`Node`]s in which every node's operands
//! come before it (so the arena order is a topological order). [`Expr`] is the handle
//! the rigid-body algorithms compute with: it implements [`Scalar`], so running
//! `algo::*` over `Expr` *traces* the robot. An `Expr` is either a constant (never
//! stored until it meets a symbol) or a node of one graph.
//!
//! # Rewrites applied while the graph is built
//!
//! Every operation goes through a smart constructor that, in this order:
//!
//! 1. folds constants: `c1 op c2 -> c3` (IEEE `f64` arithmetic, `sin`/`cos`/`sqrt` of
//!    constants by `std`);
//! 2. snaps folded constants: a constant with `|c| < ZERO_SNAP` (`1e-14`) becomes `0`,
//!    and one within 4 ulp of `±1` becomes `±1`. These come from URDF round-off
//!    (`cos(pi/2) = 6.1e-17`, rotation entries `0.9999999999999999`); no physical
//!    length, angle or gravity in a URDF is that small, so the rule only removes noise.
//!    It is also why the traced code and the `f64` path differ by ~1e-15, not 0;
//! 3. applies the identities `x + 0 = x`, `x - 0 = x`, `0 - x = -x`, `x - x = 0`,
//!    `x * 0 = 0`, `x * 1 = x`, `x * -1 = -x`, `x / 1 = x`, `0 / x = 0`, `-(-x) = x`,
//!    `x + (-y) = x - y`, `x - (-y) = x + y`, `(-x) * y = -(x y)`, `-(x - y) = y - x`,
//!    `c1 * (c2 * x) = (c1 c2) * x`.
//!    `x * 0 = 0` is not IEEE-exact when `x` is NaN or infinite: the generated code
//!    assumes finite inputs (documented on every generated function);
//! 4. orders the operands of `+` and `*` canonically (by node id), so `a + b` and
//!    `b + a` are one node;
//! 5. looks the node up in the memo: identical subterms are stored once (CSE by
//!    construction).
//!
//! Counters ([`Stats`]) record how many operations the tracer asked for and how many
//! nodes they became, so the effect of folding and CSE is visible.

mod grad;
mod interp;
mod text;

pub use grad::vjp;
pub use interp::eval;
pub use text::VerifierError;

use crate::scalar::Scalar;
use std::cell::RefCell;
use std::collections::HashMap;
use std::ops::{Add, Div, Mul, Neg, Sub};

/// Constants below this magnitude are zero (see the module doc, rule 2).
pub const ZERO_SNAP: f64 = 1e-14;

/// Index of a node in its [`Graph`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct NodeId(pub u32);

/// A node of the graph. Constants are stored as bit patterns so nodes are `Eq + Hash`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Node {
    /// A constant (`f64::to_bits`).
    Const(u64),
    /// Input number `i` (see [`Graph::input_name`]).
    Input(u32),
    /// `a + b`.
    Add(NodeId, NodeId),
    /// `a - b`.
    Sub(NodeId, NodeId),
    /// `a * b`.
    Mul(NodeId, NodeId),
    /// `a / b`.
    Div(NodeId, NodeId),
    /// `-a`.
    Neg(NodeId),
    /// `sin a`.
    Sin(NodeId),
    /// `cos a`.
    Cos(NodeId),
    /// `sqrt a`.
    Sqrt(NodeId),
    /// `sign a` (NumPy's: -1, 0, 1).
    Sign(NodeId),
}

impl Node {
    /// The operands of this node.
    pub fn operands(&self) -> impl Iterator<Item = NodeId> {
        let (a, b) = match *self {
            Node::Const(_) | Node::Input(_) => (None, None),
            Node::Add(a, b) | Node::Sub(a, b) | Node::Mul(a, b) | Node::Div(a, b) => {
                (Some(a), Some(b))
            }
            Node::Neg(a) | Node::Sin(a) | Node::Cos(a) | Node::Sqrt(a) | Node::Sign(a) => {
                (Some(a), None)
            }
        };
        a.into_iter().chain(b)
    }
}

/// What the tracer asked for and what became of it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Stats {
    /// Operations on symbolic values the tracer performed (`+ - * / neg sin cos sqrt
    /// sign`), before any rewrite. Operations on two constants are not counted: they
    /// are done at trace time.
    pub requested: u64,
    /// Operation nodes created (after folding, before CSE would have duplicated them).
    pub created: u64,
    /// Times an operation found an identical node already in the graph (CSE).
    pub shared: u64,
    /// Operations on constants only, done at trace time, on this thread since the
    /// graph was created (a constant carries no graph, so these are counted per
    /// thread; while two graphs trace at once on one thread, each counts both).
    pub constants: u64,
}

thread_local! {
    static CONST_OPS: std::cell::Cell<u64> = const { std::cell::Cell::new(0) };
}

/// Operations performed on constants only by this thread so far (never reset: a
/// [`Graph`] counts from its creation, see [`Stats::constants`]).
fn constant_operations() -> u64 {
    CONST_OPS.with(|c| c.get())
}

/// A hash-consed expression arena (see the module doc).
#[derive(Debug)]
pub struct Graph {
    inner: RefCell<Inner>,
    /// [`constant_operations`] when the graph was created.
    constants_at_creation: u64,
}

impl Default for Graph {
    fn default() -> Self {
        Graph::new()
    }
}

#[derive(Debug, Default)]
struct Inner {
    nodes: Vec<Node>,
    memo: HashMap<Node, NodeId>,
    inputs: Vec<String>,
    stats: Stats,
}

/// A symbolic scalar: a constant, or a node of a graph.
#[derive(Clone, Copy)]
pub enum Expr<'g> {
    /// A constant not (yet) in any graph.
    Const(f64),
    /// A node of `graph`.
    Node(&'g Graph, NodeId),
}

impl std::fmt::Debug for Expr<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Expr::Const(c) => write!(f, "{c:?}"),
            Expr::Node(_, id) => write!(f, "x{}", id.0),
        }
    }
}

fn snap(c: f64) -> f64 {
    if c.abs() < ZERO_SNAP {
        0.0
    } else if (c - 1.0).abs() <= 4.0 * f64::EPSILON {
        1.0
    } else if (c + 1.0).abs() <= 4.0 * f64::EPSILON {
        -1.0
    } else {
        c
    }
}

impl Graph {
    /// An empty graph.
    pub fn new() -> Self {
        Graph {
            inner: RefCell::new(Inner::default()),
            constants_at_creation: constant_operations(),
        }
    }

    /// A new input called `name` (e.g. `q[3]`).
    pub fn input(&self, name: impl Into<String>) -> Expr<'_> {
        let mut g = self.inner.borrow_mut();
        let k = g.inputs.len() as u32;
        g.inputs.push(name.into());
        let id = g.push(Node::Input(k));
        Expr::Node(self, id)
    }

    /// The name of input `k`.
    pub fn input_name(&self, k: u32) -> String {
        self.inner.borrow().inputs[k as usize].clone()
    }

    /// Node `id`.
    pub fn node(&self, id: NodeId) -> Node {
        self.inner.borrow().nodes[id.0 as usize]
    }

    /// All nodes, in arena (topological) order.
    pub fn nodes(&self) -> Vec<Node> {
        self.inner.borrow().nodes.clone()
    }

    /// Number of nodes.
    pub fn len(&self) -> usize {
        self.inner.borrow().nodes.len()
    }

    /// No nodes.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The counters.
    pub fn stats(&self) -> Stats {
        Stats {
            constants: constant_operations() - self.constants_at_creation,
            ..self.inner.borrow().stats
        }
    }

    /// The value of a constant node, if it is one.
    pub fn const_value(&self, id: NodeId) -> Option<f64> {
        match self.node(id) {
            Node::Const(b) => Some(f64::from_bits(b)),
            _ => None,
        }
    }

    fn id_of(&self, e: Expr<'_>) -> NodeId {
        match e {
            Expr::Node(g, id) => {
                debug_assert!(std::ptr::eq(g, self), "expressions of two graphs mixed");
                id
            }
            Expr::Const(c) => self.inner.borrow_mut().intern(Node::Const(c.to_bits())),
        }
    }

    fn graph_of<'g>(a: Expr<'g>, b: Expr<'g>) -> Option<&'g Graph> {
        match (a, b) {
            (Expr::Node(g, _), _) | (_, Expr::Node(g, _)) => Some(g),
            _ => None,
        }
    }

    fn make<'g>(&'g self, n: Node) -> Expr<'g> {
        let mut g = self.inner.borrow_mut();
        let before = g.nodes.len();
        let id = g.intern(n);
        if g.nodes.len() > before {
            g.stats.created += 1;
        } else {
            g.stats.shared += 1;
        }
        Expr::Node(self, id)
    }

    /// The node behind a node expression (`None` for constants).
    fn peek(&self, e: Expr<'_>) -> Option<Node> {
        match e {
            Expr::Node(_, id) => Some(self.node(id)),
            Expr::Const(_) => None,
        }
    }

    /// A constant value of an expression, looking through constant nodes.
    fn value(&self, e: Expr<'_>) -> Option<f64> {
        match e {
            Expr::Const(c) => Some(c),
            Expr::Node(_, id) => self.const_value(id),
        }
    }
}

impl Inner {
    fn push(&mut self, n: Node) -> NodeId {
        let id = NodeId(self.nodes.len() as u32);
        self.nodes.push(n);
        id
    }

    fn intern(&mut self, n: Node) -> NodeId {
        if let Some(&id) = self.memo.get(&n) {
            return id;
        }
        let id = self.push(n);
        self.memo.insert(n, id);
        id
    }
}

impl<'g> Expr<'g> {
    /// The constant value, if this is a constant (or a constant node).
    pub fn as_const(&self) -> Option<f64> {
        match *self {
            Expr::Const(c) => Some(c),
            Expr::Node(g, _) => g.value(*self),
        }
    }

    /// The node id in `g` (constants are interned).
    pub fn id_in(&self, g: &Graph) -> NodeId {
        g.id_of(*self)
    }

    /// A public operation: counted once, then simplified.
    fn counted(self, o: Option<Self>, f: impl FnOnce() -> Self) -> Self {
        match Graph::graph_of(self, o.unwrap_or(self)) {
            Some(g) => g.inner.borrow_mut().stats.requested += 1,
            None => CONST_OPS.with(|c| c.set(c.get() + 1)),
        }
        f()
    }

    fn bin(a: Self, b: Self, op: Op) -> Self {
        let Some(g) = Graph::graph_of(a, b) else {
            // Constants only: fold without a graph.
            return Expr::Const(snap(op.fold(a.as_const().unwrap(), b.as_const().unwrap())));
        };
        let (ca, cb) = (g.value(a), g.value(b));
        if let (Some(x), Some(y)) = (ca, cb) {
            return Expr::Const(snap(op.fold(x, y)));
        }
        let same = matches!((a, b), (Expr::Node(_, x), Expr::Node(_, y)) if x == y);
        let (na, nb) = (g.peek(a), g.peek(b));
        let node = |e: NodeId| Expr::Node(g, e);
        match op {
            Op::Add => {
                if ca == Some(0.0) {
                    return b;
                }
                if cb == Some(0.0) {
                    return a;
                }
                if let Some(Node::Neg(y)) = nb {
                    return Expr::bin(a, node(y), Op::Sub);
                }
                if let Some(Node::Neg(x)) = na {
                    return Expr::bin(b, node(x), Op::Sub);
                }
                g.make_commutative(op, a, b)
            }
            Op::Sub => {
                if cb == Some(0.0) {
                    return a;
                }
                if ca == Some(0.0) {
                    return Expr::un(b, UOp::Neg);
                }
                if same {
                    return Expr::Const(0.0);
                }
                if let Some(Node::Neg(y)) = nb {
                    return Expr::bin(a, node(y), Op::Add);
                }
                let (x, y) = (g.id_of(a), g.id_of(b));
                g.make(Node::Sub(x, y))
            }
            Op::Mul => {
                if ca == Some(0.0) || cb == Some(0.0) {
                    return Expr::Const(0.0);
                }
                if ca == Some(1.0) {
                    return b;
                }
                if cb == Some(1.0) {
                    return a;
                }
                if ca == Some(-1.0) {
                    return Expr::un(b, UOp::Neg);
                }
                if cb == Some(-1.0) {
                    return Expr::un(a, UOp::Neg);
                }
                if let Some(Node::Neg(x)) = na {
                    return Expr::un(Expr::bin(node(x), b, Op::Mul), UOp::Neg);
                }
                if let Some(Node::Neg(y)) = nb {
                    return Expr::un(Expr::bin(a, node(y), Op::Mul), UOp::Neg);
                }
                // c1 * (c2 * x) = (c1 c2) * x
                for (c, other) in [(ca, nb), (cb, na)] {
                    if let (Some(c1), Some(Node::Mul(x, y))) = (c, other) {
                        if let Some(c2) = g.const_value(x) {
                            return Expr::bin(Expr::Const(snap(c1 * c2)), node(y), Op::Mul);
                        }
                        if let Some(c2) = g.const_value(y) {
                            return Expr::bin(Expr::Const(snap(c1 * c2)), node(x), Op::Mul);
                        }
                    }
                }
                g.make_commutative(op, a, b)
            }
            Op::Div => {
                if cb == Some(1.0) {
                    return a;
                }
                if ca == Some(0.0) {
                    return Expr::Const(0.0);
                }
                let (x, y) = (g.id_of(a), g.id_of(b));
                g.make(Node::Div(x, y))
            }
        }
    }

    fn un(a: Self, op: UOp) -> Self {
        let Expr::Node(g, id) = a else {
            return Expr::Const(snap(op.fold(a.as_const().unwrap())));
        };
        if let Some(c) = g.const_value(id) {
            return Expr::Const(snap(op.fold(c)));
        }
        match (op, g.node(id)) {
            (UOp::Neg, Node::Neg(x)) => return Expr::Node(g, x),
            // -(x - y) = y - x: keeps negations out of the graph.
            (UOp::Neg, Node::Sub(x, y)) => {
                return Expr::bin(Expr::Node(g, y), Expr::Node(g, x), Op::Sub)
            }
            _ => {}
        }
        g.make(match op {
            UOp::Neg => Node::Neg(id),
            UOp::Sin => Node::Sin(id),
            UOp::Cos => Node::Cos(id),
            UOp::Sqrt => Node::Sqrt(id),
            UOp::Sign => Node::Sign(id),
        })
    }
}

impl Graph {
    fn make_commutative<'g>(&'g self, op: Op, a: Expr<'g>, b: Expr<'g>) -> Expr<'g> {
        let (mut x, mut y) = (self.id_of(a), self.id_of(b));
        if x > y {
            std::mem::swap(&mut x, &mut y);
        }
        self.make(match op {
            Op::Add => Node::Add(x, y),
            _ => Node::Mul(x, y),
        })
    }
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum Op {
    Add,
    Sub,
    Mul,
    Div,
}

impl Op {
    fn fold(self, a: f64, b: f64) -> f64 {
        match self {
            Op::Add => a + b,
            Op::Sub => a - b,
            Op::Mul => a * b,
            Op::Div => a / b,
        }
    }
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum UOp {
    Neg,
    Sin,
    Cos,
    Sqrt,
    Sign,
}

impl UOp {
    fn fold(self, a: f64) -> f64 {
        match self {
            UOp::Neg => -a,
            UOp::Sin => a.sin(),
            UOp::Cos => a.cos(),
            UOp::Sqrt => a.sqrt(),
            UOp::Sign => crate::scalar::sign_f64(a),
        }
    }
}

impl<'g> Add for Expr<'g> {
    type Output = Self;
    fn add(self, o: Self) -> Self {
        self.counted(Some(o), || Expr::bin(self, o, Op::Add))
    }
}

impl<'g> Sub for Expr<'g> {
    type Output = Self;
    fn sub(self, o: Self) -> Self {
        self.counted(Some(o), || Expr::bin(self, o, Op::Sub))
    }
}

impl<'g> Mul for Expr<'g> {
    type Output = Self;
    fn mul(self, o: Self) -> Self {
        self.counted(Some(o), || Expr::bin(self, o, Op::Mul))
    }
}

impl<'g> Div for Expr<'g> {
    type Output = Self;
    fn div(self, o: Self) -> Self {
        self.counted(Some(o), || Expr::bin(self, o, Op::Div))
    }
}

impl<'g> Neg for Expr<'g> {
    type Output = Self;
    fn neg(self) -> Self {
        self.counted(None, || Expr::un(self, UOp::Neg))
    }
}

impl<'g> Scalar for Expr<'g> {
    fn from_f64(x: f64) -> Self {
        Expr::Const(snap(x))
    }
    fn sin(self) -> Self {
        self.counted(None, || Expr::un(self, UOp::Sin))
    }
    fn cos(self) -> Self {
        self.counted(None, || Expr::un(self, UOp::Cos))
    }
    fn sqrt(self) -> Self {
        self.counted(None, || Expr::un(self, UOp::Sqrt))
    }
    fn sign(self) -> Self {
        self.counted(None, || Expr::un(self, UOp::Sign))
    }
}

/// Which of `nodes` (a graph's, in arena order: see [`Graph::nodes`]) the `outputs`
/// need, from the outputs down (the arena is topologically ordered).
pub fn liveness(nodes: &[Node], outputs: &[Expr<'_>]) -> Vec<bool> {
    let mut live = vec![false; nodes.len()];
    for e in outputs {
        if let Expr::Node(_, id) = e {
            live[id.0 as usize] = true;
        }
    }
    for i in (0..nodes.len()).rev() {
        if live[i] {
            for o in nodes[i].operands() {
                live[o.0 as usize] = true;
            }
        }
    }
    live
}

#[cfg(test)]
mod tests;
