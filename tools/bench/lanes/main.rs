//! How much of a humanoid's traced arithmetic pairs up across its mirrored limbs: the
//! measurement behind docs/benchmarks.md's "Mirrored limbs as two vector lanes".
//!
//! Traces TALOS's joint torque regressor, mass matrix and Coriolis matrix over the
//! compiler's symbolic scalar (the same algorithms `figaroh-codegen` emits, through its
//! public API), then pairs the graph's live operations: every operation that depends on
//! a left limb's joints (and on shared values) is matched with an operation of the
//! right limb that does the same thing to the counterparts of its operands, so that
//! both could be one two-lane vector operation. Bottom-up and greedy:
//!
//! - a joint's `q`, `v`, `a` are partnered with its mirror joint's (names with `left`
//!   and `right` swapped);
//! - negations are looked through (`-x` is `x` with its sign flipped, and so is `y - x`
//!   where the graph also has `x - y`), and `+`/`-` are one signed sum, so `a + b` pairs
//!   with `a' - b'`; a pair whose terms' signs disagree is kept, counted as a *lane fix*
//!   (one sign flip of one lane);
//! - constants and shared values (the free flyer's, the torso's) may differ between
//!   the lanes (they would be packed);
//! - among several candidates, one whose whole computation hashes alike (mirrored
//!   inputs alike, constants by magnitude), then one with no lane fix;
//! - *with aliases*, further rounds: a right operation `u' + t` (or `u' - t`) whose `u'`
//!   is paired and whose `t` is not (one side's extra term, such as the 1e-11 constants
//!   of a near right angle the other side has exactly) stands for `u'`'s twin too, so
//!   that what uses it can pair (one lane then does an addition the other does not).
//!
//! A development tool: `bash tools/bench/lanes.sh` builds and runs it.
use figaroh_codegen::algo::{coriolis_matrix_into, mass_matrix_into, Workspace, GRAVITY};
use figaroh_codegen::ir::{liveness, Expr, Graph, Node, NodeId};
use figaroh_codegen::params::{regressor_into, ParamLayout, RegressorWorkspace};
use figaroh_codegen::{LoadOptions, MimicPolicy, Model};
use std::collections::HashMap;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Side {
    Shared,
    Left,
    Right,
    Mixed,
}

fn join(a: Side, b: Side) -> Side {
    match (a, b) {
        (Side::Shared, x) | (x, Side::Shared) => x,
        (x, y) if x == y => x,
        _ => Side::Mixed,
    }
}

/// A key operand: any constant or shared value, or a node.
#[derive(Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
enum Operand {
    Free,
    Node(u32),
}

/// A term of an operation: its operand (not a negation), and whether it is negated.
type Term = (Option<u32>, bool);

/// What a pairing found.
#[derive(Default)]
struct Counts {
    by_side: [usize; 4],
    paired: usize,
    fixes: usize,
}

/// Pairs the live operations of `nodes` (see the module doc); `mirror` lists the
/// (left, right) input numbers. The counts after the first round, and after the rounds
/// with aliases.
fn pair(nodes: &[Node], live: &[bool], mirror: &[(u32, u32)]) -> (Counts, Counts) {
    let n = nodes.len();
    let mut side = vec![Side::Shared; n];
    let mut partner: Vec<Option<u32>> = vec![None; n];
    let mut flip = vec![false; n];
    let input_node: HashMap<u32, u32> = (0..n)
        .filter_map(|i| match nodes[i] {
            Node::Input(k) => Some((k, i as u32)),
            _ => None,
        })
        .collect();
    for &(l, r) in mirror {
        if let (Some(&a), Some(&b)) = (input_node.get(&l), input_node.get(&r)) {
            side[a as usize] = Side::Left;
            side[b as usize] = Side::Right;
            partner[a as usize] = Some(b);
            partner[b as usize] = Some(a);
        }
    }
    for i in 0..n {
        if !matches!(nodes[i], Node::Const(_) | Node::Input(_)) {
            side[i] = nodes[i]
                .operands()
                .map(|o| side[o.0 as usize])
                .fold(Side::Shared, join);
        }
    }
    // Every node as (a node that is not a negation, negated?).
    // `y - x` is `-(x - y)` when the graph has both.
    let mut base: Vec<(u32, bool)> = (0..n as u32).map(|i| (i, false)).collect();
    let mut subs: HashMap<(u32, u32), u32> = HashMap::new();
    for i in 0..n {
        match nodes[i] {
            Node::Neg(a) => {
                let (m, neg) = base[a.0 as usize];
                base[i] = (m, !neg);
            }
            Node::Sub(x, y) if live[i] => {
                if let Some(&j) = subs.get(&(y.0, x.0)) {
                    let (m, neg) = base[j as usize];
                    base[i] = (m, !neg);
                } else {
                    subs.insert((x.0, y.0), i as u32);
                }
            }
            _ => {}
        }
    }
    // An operation as (tag, its two terms (operand, negated)): a signed sum (0), a
    // product (1), a quotient (2), a function (3..).
    let form = |i: usize| -> Option<(u8, [Term; 2])> {
        let b = |o: NodeId| {
            let (m, s) = base[o.0 as usize];
            (Some(m), s)
        };
        let none = (None, false);
        Some(match nodes[i] {
            Node::Add(x, y) => (0, [b(x), b(y)]),
            Node::Sub(x, y) => {
                let (m, s) = b(y);
                (0, [b(x), (m, !s)])
            }
            Node::Mul(x, y) => (1, [b(x), b(y)]),
            Node::Div(x, y) => (2, [b(x), b(y)]),
            Node::Sin(x) => (3, [b(x), none]),
            Node::Cos(x) => (4, [b(x), none]),
            Node::Sqrt(x) => (5, [b(x), none]),
            Node::Sign(x) => (6, [b(x), none]),
            _ => return None,
        })
    };
    // A hash of each node's whole computation that the mirror leaves alone: mirrored
    // inputs alike, constants by magnitude, negations looked through, a sum's or a
    // product's terms unordered.
    let mix = |a: u64, b: u64| (a ^ b.rotate_left(17)).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    let mut mirror_class: HashMap<u32, u64> = HashMap::new();
    for (k, &(l, r)) in mirror.iter().enumerate() {
        mirror_class.insert(l, 1000 + k as u64);
        mirror_class.insert(r, 1000 + k as u64);
    }
    let mut deep = vec![0u64; n];
    for i in 0..n {
        deep[i] = match nodes[i] {
            Node::Const(b) => mix(1, f64::from_bits(b).abs().to_bits()),
            Node::Input(k) => mix(2, *mirror_class.get(&k).unwrap_or(&(1 << 40 | k as u64))),
            // A negation, or `y - x` beside `x - y`.
            _ if base[i].0 as usize != i => deep[base[i].0 as usize],
            _ => {
                let (tag, [(a, _), (b, _)]) = form(i).expect("an operation");
                let h = |o: Option<u32>| o.map_or(0, |o| deep[o as usize]);
                let (x, y) = (h(a), h(b));
                let (x, y) = if tag <= 1 && y < x { (y, x) } else { (x, y) };
                mix(mix(10 + tag as u64, x), y)
            }
        };
    }
    let free = |o: u32, side: &[Side]| {
        matches!(nodes[o as usize], Node::Const(_)) || side[o as usize] == Side::Shared
    };
    let key = |tag: u8, a: Operand, b: Operand| {
        if tag <= 1 && b < a {
            (tag, b, a)
        } else {
            (tag, a, b)
        }
    };
    let mut index: HashMap<(u8, Operand, Operand), Vec<u32>> = HashMap::new();
    for i in 0..n {
        if !live[i] || side[i] != Side::Right || base[i].0 as usize != i {
            continue;
        }
        let Some((tag, [(a, _), (b, _)])) = form(i) else {
            continue;
        };
        let op = |o: Option<u32>| match o {
            Some(o) if !free(o, &side) => Operand::Node(o),
            _ => Operand::Free,
        };
        index
            .entry(key(tag, op(a), op(b)))
            .or_default()
            .push(i as u32);
    }
    let count = |partner: &[Option<u32>], fixes: usize| {
        let mut c = Counts {
            fixes,
            ..Counts::default()
        };
        for i in 0..n {
            if live[i] && !matches!(nodes[i], Node::Const(_) | Node::Input(_)) {
                c.by_side[side[i] as usize] += 1;
                if side[i] == Side::Left && base[i].0 as usize == i && partner[i].is_some() {
                    c.paired += 1;
                }
            }
        }
        c
    };
    let mut first = None;
    let mut fixes = 0;
    // Right operations that only add a right-only term to a paired value (`u' + t`, `t`
    // from the 1e-11 constants of one side): the left value's aliases, tried in a
    // second round.
    let mut alias: Vec<Vec<u32>> = vec![Vec::new(); n];
    for round in 0..4 {
        if round > 0 {
            let mut added = 0;
            for e in 0..n {
                if !live[e]
                    || side[e] != Side::Right
                    || base[e].0 as usize != e
                    || partner[e].is_some()
                {
                    continue;
                }
                let Some((0, terms)) = form(e) else { continue };
                let [(Some(x), _), (Some(y), _)] = terms else {
                    continue;
                };
                for (p_, t_) in [(x, y), (y, x)] {
                    let p_l = partner[p_ as usize];
                    if let Some(u) = p_l.filter(|_| side[p_ as usize] == Side::Right) {
                        if partner[t_ as usize].is_none()
                            && !alias[u as usize].contains(&(e as u32))
                        {
                            alias[u as usize].push(e as u32);
                            added += 1;
                        }
                    }
                }
            }
            if added == 0 {
                break;
            }
        }
        for i in 0..n {
            if !live[i] || side[i] != Side::Left || base[i].0 as usize != i || partner[i].is_some()
            {
                continue;
            }
            let Some((tag, terms)) = form(i) else {
                continue;
            };
            // The right operands a left one's twin may use: its partner, then its aliases.
            let twins = |o: u32| {
                partner[o as usize]
                    .into_iter()
                    .chain(alias[o as usize].iter().copied())
            };
            // Each term's possible right operands.
            let opts = |o: Option<u32>| -> Vec<Operand> {
                match o {
                    Some(o) if !free(o, &side) => twins(o).map(Operand::Node).collect(),
                    _ => vec![Operand::Free],
                }
            };
            let (oa, ob) = (opts(terms[0].0), opts(terms[1].0));
            let mut found = None;
            'keys: for &a in &oa {
                for &b in &ob {
                    if index.get(&key(tag, a, b)).is_some_and(|c| !c.is_empty()) {
                        found = Some(key(tag, a, b));
                        break 'keys;
                    }
                }
            }
            let Some(cands) = found.and_then(|k| index.get_mut(&k)) else {
                continue;
            };
            // The lane sign of the pair, and the lane fixes it needs, against candidate `c`.
            let sign_with = |c: u32| -> (bool, usize) {
                let Some((_, rterms)) = form(c as usize) else {
                    return (false, 0);
                };
                let (mut sigma, mut fx) = (None::<bool>, 0);
                for (k, &(o, neg_l)) in terms.iter().enumerate() {
                    let Some(o) = o.filter(|&o| !free(o, &side)) else {
                        continue;
                    };
                    let j = if twins(o).any(|t| rterms[k].0 == Some(t)) {
                        k
                    } else {
                        1 - k
                    };
                    let s = neg_l ^ flip[o as usize] ^ rterms[j].1;
                    match (tag, sigma) {
                        (0, Some(prev)) if prev != s => fx += 1,
                        (0, _) => sigma = Some(s),
                        (_, prev) => sigma = Some(prev.unwrap_or(false) ^ s),
                    }
                }
                if tag >= 3 && sigma == Some(true) {
                    return (false, 1);
                }
                (sigma.unwrap_or(false), fx)
            };
            let Some((_, _, k)) = cands
                .iter()
                .enumerate()
                .map(|(k, &c)| (deep[c as usize] != deep[i], sign_with(c).1, k))
                .min()
            else {
                continue;
            };
            let c = cands.remove(k);
            let (sg, fx) = sign_with(c);
            flip[i] = sg;
            fixes += fx;
            partner[i] = Some(c);
            partner[c as usize] = Some(i as u32);
        }
        if round == 0 {
            first = Some(count(&partner, fixes));
        }
    }
    (first.expect("the first round ran"), count(&partner, fixes))
}

fn inputs<'g>(g: &'g Graph, name: &str, k: usize) -> Vec<Expr<'g>> {
    (0..k).map(|i| g.input(format!("{name}[{i}]"))).collect()
}

fn report(name: &str, g: &Graph, outputs: &[Expr<'_>], mirror: &[(u32, u32)]) {
    let nodes = g.nodes();
    let live = liveness(&nodes, outputs);
    let (c, ca) = pair(&nodes, &live, mirror);
    let total: usize = c.by_side.iter().sum();
    let [shared, left, right, mixed] = c.by_side;
    let pct = |k: usize, of: usize| 100.0 * k as f64 / of.max(1) as f64;
    println!(
        "  {name:16} {total:6} ops: shared {shared}, left {left}, right {right}, both {mixed}; \
         {} pairs ({:.1}% of the left limbs' ops, {:.1}% of all ops in pairs), {} lane fixes; \
         with aliases {} pairs ({:.1}%, {:.1}%), {} lane fixes",
        c.paired,
        pct(c.paired, left),
        pct(2 * c.paired, total),
        c.fixes,
        ca.paired,
        pct(ca.paired, left),
        pct(2 * ca.paired, total),
        ca.fixes
    );
}

fn main() {
    let urdf = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "tests/fixtures/urdf/talos_full_v2.urdf".into());
    for snap in [false, true] {
        let opts = LoadOptions {
            free_flyer: true,
            mimic: MimicPolicy::Independent,
            snap_right_angles: snap,
            ..LoadOptions::default()
        };
        let model = match Model::from_urdf_file(&urdf, &opts) {
            Ok(m) => m,
            Err(e) => {
                eprintln!("{urdf}: {e}");
                std::process::exit(1);
            }
        };
        let (nq, nv) = (model.nq, model.nv);
        // The (left, right) q and v indices of the mirrored joints.
        let (mut qp, mut vp) = (Vec::new(), Vec::new());
        for j in &model.joints {
            let Some(r) = j
                .name
                .contains("left")
                .then(|| j.name.replace("left", "right"))
                .and_then(|rn| model.joints.iter().find(|r| r.name == rn))
            else {
                continue;
            };
            for d in 0..j.kind.nq() {
                qp.push((j.idx_q + d, r.idx_q + d));
            }
            for d in 0..j.kind.nv() {
                vp.push((j.idx_v + d, r.idx_v + d));
            }
        }
        // Inputs are numbered q, then v, then a.
        let mirror = |with_v: bool, with_a: bool| {
            let mut m: Vec<(u32, u32)> = qp.iter().map(|&(l, r)| (l as u32, r as u32)).collect();
            for (on, off) in [(with_v, nq), (with_a, nq + nv)] {
                if on {
                    m.extend(
                        vp.iter()
                            .map(|&(l, r)| ((off + l) as u32, (off + r) as u32)),
                    );
                }
            }
            m
        };
        println!(
            "{urdf} ({}; {} mirrored joints):",
            if snap {
                "--snap-right-angles"
            } else {
                "as written"
            },
            vp.len()
        );
        {
            let g = Graph::new();
            let (q, v, a) = (
                inputs(&g, "q", nq),
                inputs(&g, "v", nv),
                inputs(&g, "a", nv),
            );
            let layout = ParamLayout::pinocchio(&model);
            let mut rws = RegressorWorkspace::<Expr>::new(&model);
            let mut y = vec![Expr::Const(0.0); nv * layout.len()];
            regressor_into(&model, &layout, &mut rws, &q, &v, &a, GRAVITY, &mut y);
            report("regressor", &g, &y, &mirror(true, true));
        }
        let params: Vec<Expr> = model.std_params().into_iter().map(Expr::Const).collect();
        {
            let g = Graph::new();
            let q = inputs(&g, "q", nq);
            let mut ws = Workspace::<Expr>::new(&model);
            let mut out = vec![Expr::Const(0.0); nv * nv];
            mass_matrix_into(&model, &mut ws, &params, &q, &mut out);
            report("mass_matrix", &g, &out, &mirror(false, false));
        }
        {
            let g = Graph::new();
            let (q, v) = (inputs(&g, "q", nq), inputs(&g, "v", nv));
            let mut ws = Workspace::<Expr>::new(&model);
            let mut out = vec![Expr::Const(0.0); nv * nv];
            coriolis_matrix_into(&model, &mut ws, &params, &q, &v, &mut out);
            report("coriolis_matrix", &g, &out, &mirror(true, false));
        }
    }
}
