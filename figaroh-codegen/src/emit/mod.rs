//! Emission: live graph nodes -> straight-line Rust (`quote` tokens).
//!
//! A traced [`Function`] is a list of fixed-size `f64` array arguments (whose elements
//! are the graph's inputs, in order) and one output array. The emitter keeps the nodes
//! reachable from the outputs, in arena order (a topological order), binds each
//! operation to a `let`, pairs `sin`/`cos` of one argument into one `rt::sin_cos`
//! call, and stores each output entry right after the operation that makes it (so the
//! value need not stay live to the end of its function).
//!
//! Large functions are split into parts of at most `max_ops` operations, each an
//! `#[inline(never)]` function; values computed in one part and used in a later one
//! go through a stack array `t`, whose slots are reused once the parts reading them
//! are done (TALOS regressor: 827 slots instead of 1753). This keeps every function
//! `rustc` sees small.
//!
//! A function of one part stores every output entry exactly once (its structural
//! zeros as explicit `0.0` stores: measured 9% faster than clearing the array first
//! for the UR10 base regressor); a split function clears its output first, unless
//! every entry is stored. A large dense function can share the parts of the function
//! of its non-zero entries (`emit_function`'s twin: the large regressors).
//!
//! The emitter only reads the IR; it never changes it. Its output is deterministic:
//! it iterates the arena, never a hash map.

use crate::ir::{Expr, Graph, Node, NodeId};
use proc_macro2::{Ident, Literal, Span, TokenStream};
use quote::{format_ident, quote};

/// An argument of a generated function: `name: &[f64; len]`.
#[derive(Clone, Debug)]
pub(crate) struct Arg {
    /// Parameter name (`q`, `v`, `a`, `params`).
    pub name: &'static str,
    /// Array length.
    pub len: usize,
    /// The constant that names the length in the generated module (`NQ`).
    pub len_const: &'static str,
}

/// The output of a generated function: `name: &mut ty` with row-major `values`.
#[derive(Clone, Debug)]
pub(crate) struct Output<'g> {
    /// Parameter name.
    pub name: &'static str,
    /// Array dimensions (outermost first), and the constants naming them.
    pub dims: Vec<(usize, &'static str)>,
    /// One expression per element, row-major.
    pub values: Vec<Expr<'g>>,
}

/// A traced function to emit.
#[derive(Clone, Debug)]
pub(crate) struct Function<'g> {
    /// Name of the public function.
    pub name: String,
    /// Doc lines.
    pub doc: Vec<String>,
    /// Inputs, in the order their elements were created as graph inputs.
    pub args: Vec<Arg>,
    /// The output.
    pub out: Output<'g>,
}

/// Operations of an emitted function, by kind.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct OpCounts {
    /// Additions.
    pub add: usize,
    /// Subtractions.
    pub sub: usize,
    /// Multiplications.
    pub mul: usize,
    /// Divisions.
    pub div: usize,
    /// Negations.
    pub neg: usize,
    /// `sin_cos` calls (one per argument, whether one or both are used).
    pub sin_cos: usize,
    /// `sign` calls.
    pub sign: usize,
    /// `sqrt` calls.
    pub sqrt: usize,
    /// Non-zero outputs.
    pub nonzero_outputs: usize,
    /// Parts the function was split into.
    pub parts: usize,
    /// The longest chain of dependent operations from an input to an output (the
    /// critical path: a bound on the speed however wide the processor), each
    /// operation counted once, a `sin_cos` as one.
    pub depth: usize,
}

impl OpCounts {
    /// Floating-point operations (`+ - * / neg`), not counting function calls.
    pub fn flops(&self) -> usize {
        self.add + self.sub + self.mul + self.div + self.neg
    }
}

impl std::fmt::Display for OpCounts {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} flops ({} add, {} sub, {} mul, {} div, {} neg), {} sin_cos, {} sign, {} non-zero outputs, {} part(s), depth {}",
            self.flops(),
            self.add,
            self.sub,
            self.mul,
            self.div,
            self.neg,
            self.sin_cos,
            self.sign,
            self.nonzero_outputs,
            self.parts,
            self.depth
        )
    }
}

/// Where a node's value lives.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Home {
    /// Not needed.
    Dead,
    /// An operation bound in part `p` (and stored in slot `s` of `t` if used later).
    Op { part: usize, slot: Option<usize> },
}

struct Emitter<'a> {
    nodes: Vec<Node>,
    args: &'a [Arg],
    home: Vec<Home>,
    /// For a `Sin`/`Cos` node, its partner of the same argument if live.
    partner: Vec<Option<NodeId>>,
    /// The live operations in the order they are emitted (see [`schedule`]).
    order: Vec<NodeId>,
    /// For a split function with a dense twin: the trait its parts write through
    /// (`out.put(k, x)`), so that they serve both outputs.
    sink: Option<Ident>,
    /// The function over [`LANES`] states at once (see [`emit_x4`]): every input,
    /// slot of `t` and output entry indexed by the lane `l` of the loop around each
    /// part's body.
    lanes: bool,
}

/// `x` as a Rust literal (NaN and infinities as `f64` constants).
pub(crate) fn lit(x: f64) -> TokenStream {
    if x.is_nan() {
        quote!(f64::NAN)
    } else if x.is_infinite() {
        if x > 0.0 {
            quote!(f64::INFINITY)
        } else {
            quote!(f64::NEG_INFINITY)
        }
    } else {
        let l = Literal::f64_unsuffixed(x.abs());
        if x.is_sign_negative() {
            quote!(-#l)
        } else {
            quote!(#l)
        }
    }
}

fn ident(id: NodeId) -> Ident {
    format_ident!("x{}", id.0)
}

impl Emitter<'_> {
    /// The input element behind input number `k`.
    fn input(&self, k: u32) -> TokenStream {
        let mut k = k as usize;
        for a in self.args {
            if k < a.len {
                let name = Ident::new(a.name, Span::call_site());
                let i = Literal::usize_unsuffixed(k);
                return self.at_lane(quote!(#name[#i]));
            }
            k -= a.len;
        }
        unreachable!("input beyond the arguments")
    }

    /// `place`'s lane `l` in a function over lanes (`place` itself otherwise).
    fn at_lane(&self, place: TokenStream) -> TokenStream {
        if self.lanes {
            quote!(#place[l])
        } else {
            place
        }
    }

    /// Slot `s` of `t` (its lane `l` in a function over lanes).
    fn slot(&self, s: usize) -> TokenStream {
        let s = Literal::usize_unsuffixed(s);
        self.at_lane(quote!(t[#s]))
    }

    /// How node `id` is read from within part `part`.
    fn read(&self, id: NodeId, part: usize) -> TokenStream {
        match self.nodes[id.0 as usize] {
            Node::Const(b) => lit(f64::from_bits(b)),
            Node::Input(k) => self.input(k),
            _ => match self.home[id.0 as usize] {
                Home::Op { part: p, slot } if p != part => {
                    self.slot(slot.expect("slot for a value used in a later part"))
                }
                _ => {
                    let x = ident(id);
                    quote!(#x)
                }
            },
        }
    }

    /// The `sin_cos` calls of part `part` whose argument is known when the part starts
    /// (an input, or a value of an earlier part), as one `rt::sin_cos_n` at its top,
    /// appended to `out`, if there are at least [`MIN_SIN_COS_BATCH`], or at least
    /// [`MIN_SIN_COS_BATCH_AVX2`] for a target with AVX2 (then the batch and the calls
    /// one by one are both emitted, chosen by `rt::BATCH_SIN_COS`, so that every build
    /// type-checks both). Returns each batched node's lane (a pair under
    /// its first node) and how the batch is chosen.
    fn sin_cos_batch(
        &self,
        part: usize,
        out: &mut TokenStream,
    ) -> (std::collections::BTreeMap<NodeId, usize>, Batch) {
        let mut lane = std::collections::BTreeMap::new();
        if self.lanes {
            // The loop over the states is what runs in the vector's lanes.
            return (lane, Batch::Always);
        }
        let mut args = Vec::new();
        for &id in &self.order {
            let (Node::Sin(a) | Node::Cos(a)) = self.nodes[id.0 as usize] else {
                continue;
            };
            if !matches!(self.home[id.0 as usize], Home::Op { part: p, .. } if p == part) {
                continue;
            }
            if matches!(self.partner[id.0 as usize], Some(other) if other.0 < id.0) {
                continue;
            }
            let ready = match self.nodes[a.0 as usize] {
                Node::Const(_) | Node::Input(_) => true,
                _ => matches!(self.home[a.0 as usize], Home::Op { part: p, .. } if p < part),
            };
            if ready {
                lane.insert(id, args.len());
                args.push(self.read(a, part));
            }
        }
        if args.len() >= MIN_SIN_COS_BATCH {
            out.extend(quote!(let (sin_n, cos_n) = rt::sin_cos_n([#(#args),*]);));
            (lane, Batch::Always)
        } else if args.len() >= MIN_SIN_COS_BATCH_AVX2 {
            let n = Literal::usize_unsuffixed(args.len());
            out.extend(quote!(
                let (sin_n, cos_n) = if rt::BATCH_SIN_COS {
                    rt::sin_cos_n([#(#args),*])
                } else {
                    ([0.0; #n], [0.0; #n])
                };
            ));
            (lane, Batch::Avx2)
        } else {
            (std::collections::BTreeMap::new(), Batch::Always)
        }
    }

    /// The `let` statements of part `part`, each value's output stores right after it
    /// (`stores[node]`).
    fn part_body(&self, part: usize, stores: &[TokenStream]) -> TokenStream {
        let mut out = TokenStream::new();
        let (lane, batch) = self.sin_cos_batch(part, &mut out);
        for &id in &self.order {
            let i = id.0 as usize;
            let n = &self.nodes[i];
            let Home::Op { part: p, slot } = self.home[i] else {
                continue;
            };
            if p != part {
                continue;
            }
            let x = ident(id);
            let r = |o: NodeId| self.read(o, part);
            let stmt = match *n {
                Node::Add(a, b) => {
                    let (a, b) = (r(a), r(b));
                    quote!(let #x = #a + #b;)
                }
                Node::Sub(a, b) => {
                    let (a, b) = (r(a), r(b));
                    quote!(let #x = #a - #b;)
                }
                Node::Mul(a, b) => {
                    let (a, b) = (r(a), r(b));
                    quote!(let #x = #a * #b;)
                }
                Node::Div(a, b) => {
                    let (a, b) = (r(a), r(b));
                    quote!(let #x = #a / #b;)
                }
                Node::Neg(a) => {
                    let a = r(a);
                    quote!(let #x = -#a;)
                }
                Node::Sign(a) => {
                    let a = r(a);
                    quote!(let #x = rt::sign(#a);)
                }
                Node::Sqrt(a) => {
                    let a = r(a);
                    quote!(let #x = rt::sqrt(#a);)
                }
                Node::Sin(a) | Node::Cos(a) => {
                    let is_sin = matches!(n, Node::Sin(_));
                    let batched = lane.get(&id).map(|&l| Literal::usize_unsuffixed(l));
                    match self.partner[i] {
                        // Bound with its partner (stored after it, as it).
                        Some(other) if other.0 < id.0 => continue,
                        Some(other) => {
                            let (s, c) = if is_sin {
                                (ident(id), ident(other))
                            } else {
                                (ident(other), ident(id))
                            };
                            let a = r(a);
                            let value = batch.pick(
                                batched.map(|l| quote!((sin_n[#l], cos_n[#l]))),
                                quote!(rt::sin_cos(#a)),
                            );
                            let mut st = quote!(let (#s, #c) = #value;);
                            // The partner may need its own slot and stores too.
                            if let Home::Op { slot: Some(ps), .. } = self.home[other.0 as usize] {
                                let (ps, o) = (self.slot(ps), ident(other));
                                st.extend(quote!(#ps = #o;));
                            }
                            st.extend(stores[other.0 as usize].clone());
                            st
                        }
                        None => {
                            let (lanes, field) = if is_sin {
                                (quote!(sin_n), quote!(0))
                            } else {
                                (quote!(cos_n), quote!(1))
                            };
                            let a = r(a);
                            let value = batch.pick(
                                batched.map(|l| quote!(#lanes[#l])),
                                quote!(rt::sin_cos(#a).#field),
                            );
                            quote!(let #x = #value;)
                        }
                    }
                }
                Node::Const(_) | Node::Input(_) => continue,
            };
            out.extend(stmt);
            if let Some(s) = slot {
                let s = self.slot(s);
                out.extend(quote!(#s = #x;));
            }
            out.extend(stores[i].clone());
        }
        out
    }
}

/// The fewest `sin_cos` calls of one part emitted as one vectorised `rt::sin_cos_n` on
/// every target. The calls one by one, spread over straight-line code, stay scalar;
/// batched, the compiler runs them two or four at a time, but all the sines and cosines
/// are then live from the part's top. Measured (docs/benchmarks.md): TALOS's 44 joints,
/// 0-11% faster on every controller function and regressor with the default target,
/// 6-21% built for the CPU; on the arms (5 to 12 calls) with the default target (two
/// lanes, SSE2) a median 1.01x the time over their 40 functions (0.68-1.97x).
const MIN_SIN_COS_BATCH: usize = 16;

/// The fewest `sin_cos` calls of one part batched where the code is built for AVX2 (four
/// lanes). Measured (docs/benchmarks.md, `tools/bench/ab.sh` built for the CPU): on the
/// four arms' 40 functions a median 0.94x the time of the calls one by one (0.79-1.06x;
/// the UR10's `regressor_nonzeros` 0.92x, its `inverse_dynamics` 0.80x).
const MIN_SIN_COS_BATCH_AVX2: usize = 5;

/// How a part's batch of `sin_cos` calls is chosen.
#[derive(Clone, Copy)]
enum Batch {
    /// Batched on every target (or no batch).
    Always,
    /// Batched where `rt::BATCH_SIN_COS` (built for AVX2), the calls one by one elsewhere.
    Avx2,
}

impl Batch {
    /// The expression of one `sin_cos` value: its lane of the batch (`lane`, when the
    /// call is batched) or the call itself (`scalar`), or both under `rt::BATCH_SIN_COS`.
    fn pick(self, lane: Option<TokenStream>, scalar: TokenStream) -> TokenStream {
        match (lane, self) {
            (Some(l), Batch::Always) => l,
            (Some(l), Batch::Avx2) => quote!(if rt::BATCH_SIN_COS { #l } else { #scalar }),
            (None, _) => scalar,
        }
    }
}

/// Emits `f` (a `pub fn` plus its parts). `max_ops` bounds the operations per part.
///
/// With `twin` (`f` the structurally non-zero entries of the dense function `twin.0`,
/// at its row-major positions `twin.1`, whose `(row, column)` pairs the module's
/// constant `twin.2` lists) and `f` split, the dense function is emitted too, sharing
/// `f`'s parts (see [`Emitter::dense_twin`]); the returned flag says so.
pub(crate) fn emit_function(
    g: &Graph,
    f: &Function<'_>,
    max_ops: usize,
    twin: Option<(&Function<'_>, &[usize], &str)>,
) -> (TokenStream, OpCounts, bool) {
    let (mut em, mut counts, n_slots) = Emitter::new(g, f, max_ops, false);
    let twin = twin.filter(|_| counts.parts > 1);
    em.sink = twin.map(|_| format_ident!("{}Out", camel(&f.name)));
    let sig = Signature::of(f);
    let mut stores = em.output_stores(&f.out, &sig.out_name);
    counts.nonzero_outputs = stores.nonzero;
    // The dense twin's structural zeros, spread over the parts' stores (through the
    // sink, for AVX2 builds).
    let out_name = &sig.out_name;
    let spread = twin.is_some_and(|(dense, places, _)| {
        let runs = twin_zero_runs(dense, places, ZERO_CHUNK);
        em.spread_zeros(
            &mut stores,
            &runs,
            &f.out,
            |r, c0, c1| quote!(#out_name.zeros(#r, #c0, #c1);),
        )
    });
    // A split function's own zeros, where measured faster so (instead of clearing the
    // whole output first).
    if counts.parts > 1 && SPREAD_OWN_ZEROS.contains(&f.name.as_str()) {
        if let [_, (cols, _)] = f.out.dims[..] {
            let runs = zero_runs(&stores.zero_at, cols, ZERO_CHUNK);
            let spread_own = em.spread_zeros(
                &mut stores,
                &runs,
                &f.out,
                |r, c0, c1| quote!(#out_name[#r][#c0..#c1].fill(0.0);),
            );
            if spread_own {
                stores.zeros = TokenStream::new();
            }
        }
    }
    let mut tokens = if counts.parts == 1 {
        em.single_part_fn(&sig, &stores)
    } else {
        em.split_fn(f, &sig, &stores, counts.parts, n_slots)
    };
    if let Some((dense, places, at)) = twin {
        tokens.extend(em.dense_twin(f, dense, places, at, counts.parts, n_slots, spread));
    }
    (tokens, counts, twin.is_some())
}

/// `x` as the type or value of one state's entry: `[x; LANES]` in a function over lanes
/// (`f64` -> `[f64; LANES]`, `0.0` -> `[0.0; LANES]`), `x` otherwise.
fn per_lane(lanes: bool, x: TokenStream) -> TokenStream {
    if lanes {
        quote!([#x; LANES])
    } else {
        x
    }
}

/// The states a function over lanes computes at once (`pub const LANES` of the
/// generated module): four, the `f64` lanes of an AVX2 vector (two SSE2 vectors on the
/// default target).
pub(crate) const LANES: usize = 4;

/// Emits `f` over [`LANES`] states at once, as `{name}_x4`: every argument and
/// output entry a `[f64; LANES]` (one value per state), each part's body in a loop over
/// the lanes, which the compiler vectorises (every operation the same in every lane,
/// with no shuffle), so that one instruction does the operation of two or four states.
/// The same operations as `f`'s, so bitwise its values state by state (Rust never
/// contracts `a * b + c`). No dense twin: a function over lanes is for callers of many
/// states (identification's records), which take the non-zeros or the base regressor.
pub(crate) fn emit_x4(g: &Graph, f: &Function<'_>, max_ops: usize) -> (TokenStream, OpCounts) {
    let mut doc = vec![
        format!(
            "[`{}`] of [`LANES`] states at once: lane `l` of every argument and of every",
            f.name
        ),
        format!(
            "output entry is state `l`, bitwise [`{}`]'s value at it.",
            f.name
        ),
        String::new(),
    ];
    doc.extend(f.doc.iter().cloned());
    let f = Function {
        name: format!("{}_x4", f.name),
        doc,
        ..f.clone()
    };
    let (em, mut counts, n_slots) = Emitter::new(g, &f, max_ops, true);
    let sig = Signature::with_lanes(&f, true);
    let stores = em.output_stores(&f.out, &sig.out_name);
    counts.nonzero_outputs = stores.nonzero;
    let tokens = if counts.parts == 1 {
        em.single_part_fn(&sig, &stores)
    } else {
        em.split_fn(&f, &sig, &stores, counts.parts, n_slots)
    };
    (tokens, counts)
}

impl<'a> Emitter<'a> {
    /// The emitter of `f`'s live operations in `g`, in parts of at most `max_ops`
    /// operations (see [`part_size`]), over lanes if `lanes`; with the counts and the
    /// slots of `t` the parts need.
    fn new(g: &Graph, f: &'a Function<'_>, max_ops: usize, lanes: bool) -> (Self, OpCounts, usize) {
        let nodes = g.nodes();
        let live = crate::ir::liveness(&nodes, &f.out.values);
        let partner = sin_cos_partners(&nodes, &live);
        let order = schedule(&nodes, &live, &partner, &f.name);
        let max_ops = part_size(&f.name, order.len(), max_ops);
        let slots = |home: &mut [Home], parts: usize| {
            if parts > 1 {
                assign_slots(&nodes, &order, home)
            } else {
                0
            }
        };
        let (home, mut counts, n_slots) = if lanes {
            // Parts by the places in memory their loops touch (see `LANE_LOCATIONS`),
            // and at most `max_ops` operations; the budget lowered if a part's exact
            // count (`lane_locations`) is over it.
            let mut budget = LANE_LOCATIONS;
            loop {
                let cut = places_cut(&nodes, &order, &partner, &f.out.values, budget, max_ops);
                let (mut home, counts) = assign_parts(&nodes, &order, &partner, cut);
                let n_slots = slots(&mut home, counts.parts);
                let most = lane_locations(&nodes, &order, &home, &f.out.values);
                if most <= LANE_LOCATIONS || budget <= 16 {
                    break (home, counts, n_slots);
                }
                budget -= (most - LANE_LOCATIONS).min(budget - 16);
            }
        } else {
            let cut = |_, _, in_part| in_part >= max_ops;
            let (mut home, counts) = assign_parts(&nodes, &order, &partner, cut);
            let n_slots = slots(&mut home, counts.parts);
            (home, counts, n_slots)
        };
        counts.depth = critical_path(&nodes, &live);
        let em = Emitter {
            nodes,
            args: &f.args,
            home,
            partner,
            order,
            sink: None,
            lanes,
        };
        (em, counts, n_slots)
    }
}

impl Emitter<'_> {
    /// The dense function `dense` of the split function `nz` of its structurally
    /// non-zero entries (at `dense`'s row-major positions `places`, whose `(row,
    /// column)` pairs the module's constant `at` lists), sharing `nz`'s parts: they
    /// write through the trait `self.sink` (`put(k, x)`), implemented by `nz`'s array
    /// (`out[k] = x`) and by the dense array, which puts entry `k` at its place (a
    /// constant index once inlined; the array itself, not a wrapper holding a
    /// reference to it, so that the parts' stores do not reload the reference). The
    /// parts also clear the dense output's structural zeros through the trait's
    /// `zeros(r, c0, c1)` (a no-op for `nz`'s array), spread over their stores by
    /// [`Emitter::spread_zeros`] (`spread`; otherwise the dense function fills them,
    /// one fill per run of a row, first). The dense function writes the entries that
    /// are inputs or constants, then calls the parts: no second copy of
    /// the arithmetic in the file and no copying through a buffer (TALOS: 0.83x the
    /// time of the non-zeros into a stack array scattered into the cleared output,
    /// 0.78x built for the CPU; docs/benchmarks.md). It is `#[inline]`, so the parts'
    /// dense instance is compiled in the crate that calls it, not with the module.
    #[allow(clippy::too_many_arguments)]
    fn dense_twin(
        &self,
        nz: &Function<'_>,
        dense: &Function<'_>,
        places: &[usize],
        at: &str,
        n_parts: usize,
        n_slots: usize,
        spread: bool,
    ) -> TokenStream {
        let tr = self
            .sink
            .clone()
            .expect("a dense twin writes through a sink");
        let at = Ident::new(at, Span::call_site());
        let nz_ty = Signature::of(nz).out_ty;
        let Signature {
            docs,
            name,
            arg_decls,
            arg_names,
            out_name,
            out_ty,
            ..
        } = Signature::of(dense);
        let lit_u = Literal::usize_unsuffixed;
        // Written here, whole runs, unless the parts clear them (`spread`, built for
        // AVX2: `rt::SPREAD_ZEROS`).
        let zeros: TokenStream = twin_zero_runs(dense, places, usize::MAX)
            .into_iter()
            .map(|(r, c0, c1)| {
                let (row, c0, c1) = (lit_u(r), lit_u(c0), lit_u(c1));
                quote!(#out_name[#row][#c0..#c1].fill(0.0);)
            })
            .collect();
        let zeros = if spread {
            quote!(if !rt::SPREAD_ZEROS { #zeros })
        } else {
            zeros
        };
        // The entries that are inputs or constants, at their dense places (the computed
        // ones come from the parts).
        let direct = self.output_stores(&dense.out, &out_name).direct;
        let calls = part_calls(&nz.name, &arg_names, &out_name, n_parts, n_slots, false);
        let inline_doc = "Inlined (`#[inline]`): compiled in the crate that calls it.";
        quote! {
            /// Where the parts of the non-zeros' function write.
            trait #tr {
                fn put(&mut self, k: usize, x: f64);
                /// Entries `c0..c1` of row `r` of the dense output are structural zeros.
                fn zeros(&mut self, r: usize, c0: usize, c1: usize);
            }
            impl #tr for #nz_ty {
                #[inline(always)]
                fn put(&mut self, k: usize, x: f64) {
                    self[k] = x;
                }
                #[inline(always)]
                fn zeros(&mut self, _r: usize, _c0: usize, _c1: usize) {}
            }
            /// The dense output: entry `k` of the non-zeros at its place.
            impl #tr for #out_ty {
                #[inline(always)]
                fn put(&mut self, k: usize, x: f64) {
                    let (r, c) = #at[k];
                    self[r][c] = x;
                }
                #[inline(always)]
                fn zeros(&mut self, r: usize, c0: usize, c1: usize) {
                    if rt::SPREAD_ZEROS {
                        self[r][c0..c1].fill(0.0);
                    }
                }
            }
            #docs
            #[doc = ""]
            #[doc = #inline_doc]
            #[inline]
            pub fn #name(#(#arg_decls,)* #out_name: &mut #out_ty) {
                #zeros
                #direct
                #calls
            }
        }
    }
}

/// The split functions whose zeros the parts clear, spread over their stores, instead
/// of the whole output cleared first: TALOS's mass matrix (2500 entries, 1436 zeros)
/// took 0.84x the time built for the CPU and 0.93x with the default target; its Coriolis
/// matrix (1419 zeros) 1.02-1.08x, so not it (docs/benchmarks.md).
const SPREAD_OWN_ZEROS: &[&str] = &["mass_matrix"];

/// Functions split into smaller parts than the others once they are this large:
/// `(name, at least this many operations, at most this many a part)`. TALOS's Coriolis
/// matrix (30 538 flops) in parts of 700 instead of 2000 took 0.90-0.98x the time built
/// for the CPU and 0.91-0.94x with the default target (`tools/bench/ab.sh`, four runs
/// on two days; docs/benchmarks.md). Smaller Coriolis matrices are not changed: the
/// identified TX40's (2235 flops) took 1.08x in parts of 700, and 700 for every
/// function made TX40's ABA 3.26x slower.
const SMALL_PARTS: &[(&str, usize, usize)] = &[("coriolis_matrix", 10_000, 700)];

/// The operations per part for function `name` of `n_ops` live operations, under the
/// configured `max_ops` (see [`SMALL_PARTS`]; a smaller `max_ops` wins).
fn part_size(name: &str, n_ops: usize, max_ops: usize) -> usize {
    SMALL_PARTS
        .iter()
        .find(|&&(f, at_least, _)| f == name && n_ops >= at_least)
        .map_or(max_ops, |&(_, _, size)| max_ops.min(size))
}

/// The most entries of one `zeros` call of a dense twin's parts: 16 (two cache lines),
/// measured on TALOS's dense regressor against whole runs, 32 and 8 (docs/benchmarks.md).
const ZERO_CHUNK: usize = 16;

/// The zeros of a `(rows, cols)` row-major matrix (`zero[k]` for its entry `k`):
/// `(row, c0, c1)` for entries `c0..c1` of the row, runs cut into pieces of at most
/// `chunk` entries.
fn zero_runs(zero: &[bool], cols: usize, chunk: usize) -> Vec<(usize, usize, usize)> {
    let mut runs = Vec::new();
    for (r, row) in zero.chunks(cols).enumerate() {
        // Each run `start..end` of zeros, in pieces.
        let mut start = 0;
        for (c, _) in row
            .iter()
            .enumerate()
            .filter(|(_, z)| !**z)
            .chain([(cols, &false)])
        {
            for c0 in (start..c).step_by(chunk) {
                runs.push((r, c0, c.min(c0.saturating_add(chunk))));
            }
            start = c + 1;
        }
    }
    runs
}

/// The structural zeros of the dense twin `dense` whose non-zeros are at the
/// row-major positions `places` (see [`zero_runs`]).
fn twin_zero_runs(
    dense: &Function<'_>,
    places: &[usize],
    chunk: usize,
) -> Vec<(usize, usize, usize)> {
    let [(n_rows, _), (cols, _)] = dense.out.dims[..] else {
        unreachable!("a dense twin is a matrix")
    };
    let mut zero = vec![true; n_rows * cols];
    for &p in places {
        zero[p] = false;
    }
    zero_runs(&zero, cols, chunk)
}

/// `regressor_nonzeros` -> `RegressorNonzeros`.
fn camel(name: &str) -> String {
    name.split('_')
        .map(|w| {
            let mut c = w.chars();
            c.next()
                .map(|f| f.to_ascii_uppercase().to_string() + c.as_str())
                .unwrap_or_default()
        })
        .collect()
}

/// The order the live operations of function `name` are emitted in: the arena's (the
/// tracer's, a topological order), or for the functions of [`PRESSURE_ORDER`]
/// [`pressure_order`]. Measured on the TALOS regressor, mass and Coriolis matrices and
/// articulated-body algorithm, a depth-first order from the outputs (as CasADi sorts its
/// algorithm, row- or column-major) executed 1.5-27% more instructions than the tracer's
/// order: LLVM's own scheduling within a part does better from its body-by-body order
/// (docs/benchmarks.md).
fn schedule(nodes: &[Node], live: &[bool], partner: &[Option<NodeId>], name: &str) -> Vec<NodeId> {
    if PRESSURE_ORDER.contains(&name) {
        return pressure_order(nodes, live, partner);
    }
    (0..nodes.len())
        .filter(|&i| live[i] && !matches!(nodes[i], Node::Const(_) | Node::Input(_)))
        .map(|i| NodeId(i as u32))
        .collect()
}

/// The functions emitted in [`pressure_order`]. Measured (`tools/bench/ab.sh` over five
/// placements of the code, built for the CPU, 2026-12-18; docs/benchmarks.md, "The
/// order for register pressure"): TALOS's Coriolis matrix 0.948x the time (0.908-0.972x
/// at the five placements), the UR10's base regressor 0.949x; on the others the order
/// gained nothing or lost (TALOS's `regressor_nonzeros` 1.015x).
const PRESSURE_ORDER: &[&str] = &["coriolis_matrix", "base_regressor"];

/// A list schedule for register pressure: of the operations whose operands are all
/// computed, the next is the one that ends the most values' lives (it is their last
/// reader) less one if its own value is read later, ties to the tracer's order; a
/// `sin` and `cos` of one argument (`partner`, [`sin_cos_partners`]) placed together.
/// The values are the same (each operation is the same one), only the order and so
/// what is live at once change.
fn pressure_order(nodes: &[Node], live: &[bool], partner: &[Option<NodeId>]) -> Vec<NodeId> {
    use std::cmp::Reverse;
    use std::collections::BinaryHeap;
    let n = nodes.len();
    let is_op = |i: usize| live[i] && !matches!(nodes[i], Node::Const(_) | Node::Input(_));
    // Each operation's distinct operands that are operations, and its readers.
    let mut operands: Vec<Vec<usize>> = vec![Vec::new(); n];
    let mut users: Vec<Vec<usize>> = vec![Vec::new(); n];
    // Operands not yet computed, and readers not yet placed.
    let (mut waiting, mut unread) = (vec![0usize; n], vec![0usize; n]);
    for i in (0..n).filter(|&i| is_op(i)) {
        let mut ops: Vec<usize> = nodes[i]
            .operands()
            .map(|o| o.0 as usize)
            .filter(|&o| is_op(o))
            .collect();
        ops.dedup();
        for &o in &ops {
            users[o].push(i);
            unread[o] += 1;
        }
        waiting[i] = ops.len();
        operands[i] = ops;
    }
    let score = |i: usize, unread: &[usize]| -> i64 {
        let freed = operands[i].iter().filter(|&&o| unread[o] == 1).count() as i64;
        freed - i64::from(!users[i].is_empty())
    };
    // (score, tracer's order, version): an entry is stale once its operation is placed
    // or rescored.
    let mut heap = BinaryHeap::new();
    let mut version = vec![0u32; n];
    for i in (0..n).filter(|&i| is_op(i) && waiting[i] == 0) {
        heap.push((score(i, &unread), Reverse(i), 0u32));
    }
    let mut placed = vec![false; n];
    let mut order = Vec::new();
    let push = |i: usize, unread: &[usize], heap: &mut BinaryHeap<_>, version: &mut [u32]| {
        version[i] += 1;
        heap.push((score(i, unread), Reverse(i), version[i]));
    };
    while let Some((_, Reverse(first), v)) = heap.pop() {
        if placed[first] || v != version[first] {
            continue;
        }
        let pair = partner[first].map(|p| p.0 as usize).filter(|&p| !placed[p]);
        for i in std::iter::once(first).chain(pair) {
            placed[i] = true;
            order.push(NodeId(i as u32));
            for &o in &operands[i] {
                unread[o] -= 1;
                if unread[o] == 1 {
                    // Its one reader left now ends its life: rescore it if it is ready.
                    for &u in &users[o] {
                        if !placed[u] && waiting[u] == 0 {
                            push(u, &unread, &mut heap, &mut version);
                        }
                    }
                }
            }
            for &u in &users[i] {
                waiting[u] -= 1;
                if waiting[u] == 0 {
                    push(u, &unread, &mut heap, &mut version);
                }
            }
        }
    }
    order
}

/// For each live `Sin`/`Cos` node, the live `Cos`/`Sin` of the same argument.
fn sin_cos_partners(nodes: &[Node], live: &[bool]) -> Vec<Option<NodeId>> {
    let mut partner = vec![None; nodes.len()];
    let mut sin_of = std::collections::HashMap::new();
    let mut cos_of = std::collections::HashMap::new();
    for (i, nd) in nodes.iter().enumerate() {
        if !live[i] {
            continue;
        }
        match *nd {
            Node::Sin(a) => {
                sin_of.insert(a, NodeId(i as u32));
            }
            Node::Cos(a) => {
                cos_of.insert(a, NodeId(i as u32));
            }
            _ => {}
        }
    }
    for (a, s) in &sin_of {
        if let Some(c) = cos_of.get(a) {
            partner[s.0 as usize] = Some(*c);
            partner[c.0 as usize] = Some(*s);
        }
    }
    partner
}

/// The part of every live operation (a new part where `cut(position in order, operation,
/// operations so far in the part)` says so, a `sin`/`cos` pair in its first node's part),
/// and the operations counted by kind, with the parts.
fn assign_parts(
    nodes: &[Node],
    order: &[NodeId],
    partner: &[Option<NodeId>],
    mut cut: impl FnMut(usize, NodeId, usize) -> bool,
) -> (Vec<Home>, OpCounts) {
    let mut counts = OpCounts::default();
    let mut home = vec![Home::Dead; nodes.len()];
    let (mut part, mut in_part) = (0usize, 0usize);
    for (k, &id) in order.iter().enumerate() {
        let i = id.0 as usize;
        if let Some(Home::Op { part: pp, .. }) = partner[i].map(|p| home[p.0 as usize]) {
            // Bound together with its partner, placed before it.
            home[i] = Home::Op {
                part: pp,
                slot: None,
            };
            continue;
        }
        if cut(k, id, in_part) && in_part > 0 {
            part += 1;
            in_part = 0;
        }
        home[i] = Home::Op { part, slot: None };
        in_part += 1;
        match nodes[i] {
            Node::Add(..) => counts.add += 1,
            Node::Sub(..) => counts.sub += 1,
            Node::Mul(..) => counts.mul += 1,
            Node::Div(..) => counts.div += 1,
            Node::Neg(_) => counts.neg += 1,
            Node::Sin(_) | Node::Cos(_) => counts.sin_cos += 1,
            Node::Sign(_) => counts.sign += 1,
            Node::Sqrt(_) => counts.sqrt += 1,
            _ => {}
        }
    }
    counts.parts = part + 1;
    (home, counts)
}

/// The most places in memory one loop over the lanes may touch (inputs read, slots of
/// `t` read or written, output entries stored). LLVM's alias analysis stops telling
/// places apart beyond 250 in a loop (`-alias-set-saturation-threshold`): a TALOS part
/// of 2000 operations then needs run-time checks of its pointers, which the vectoriser
/// does not emit for a loop of 4 iterations, and stays scalar (probed: vectorised up to
/// 250 places, scalar from 251). So a function over lanes is split into parts small
/// enough, with a margin.
const LANE_LOCATIONS: usize = 240;

/// The cut of a function over lanes into parts (for [`assign_parts`]): a new part
/// before the operation that would take the current part's loop past `budget` places
/// in memory, counted as [`lane_locations`] counts them once the slots are given (the
/// distinct inputs and values of earlier parts it reads, its output entries, and its
/// values still to be read after it), each operation's `sin`/`cos` partner with it, or
/// past `max_ops` operations.
fn places_cut<'n>(
    nodes: &'n [Node],
    order: &'n [NodeId],
    partner: &'n [Option<NodeId>],
    outputs: &[Expr<'_>],
    budget: usize,
    max_ops: usize,
) -> impl FnMut(usize, NodeId, usize) -> bool + 'n {
    let n = nodes.len();
    let mut stored = vec![0usize; n];
    for e in outputs {
        if let Expr::Node(_, id) = *e {
            stored[id.0 as usize] += 1;
        }
    }
    // The position of each value's last reader in `order` (0: none).
    let mut last = vec![0usize; n];
    for (k, &id) in order.iter().enumerate() {
        for o in nodes[id.0 as usize].operands() {
            last[o.0 as usize] = k;
        }
    }
    let none = usize::MAX;
    // The part each operation is in, and the part in which a value read from outside was
    // last counted.
    let (mut in_part, mut counted) = (vec![none; n], vec![none; n]);
    let (mut part, mut places) = (0usize, 0usize);
    move |k, id, ops_in_part| {
        let i = id.0 as usize;
        let mut own: Vec<usize> = vec![i];
        if let Some(p) = partner[i] {
            own.push(p.0 as usize);
        }
        let mut ops: Vec<usize> = nodes[i].operands().map(|o| o.0 as usize).collect();
        ops.dedup();
        let cost = |part: usize, in_part: &[usize], counted: &[usize]| {
            let mut add = 0;
            let mut freed = 0;
            for &o in &ops {
                match nodes[o] {
                    Node::Const(_) => {}
                    _ if in_part[o] == part => freed += usize::from(last[o] == k),
                    _ => add += usize::from(counted[o] != part),
                }
            }
            for &x in &own {
                add += stored[x] + usize::from(last[x] > k);
            }
            (add, freed)
        };
        let (add, freed) = cost(part, &in_part, &counted);
        let full = ops_in_part >= max_ops || places + add - freed.min(places + add) > budget;
        let split = ops_in_part > 0 && full;
        let (add, freed) = if split {
            part += 1;
            places = 0;
            cost(part, &in_part, &counted)
        } else {
            (add, freed)
        };
        places = places + add - freed.min(places + add);
        for &o in &ops {
            if !matches!(nodes[o], Node::Const(_)) && in_part[o] != part {
                counted[o] = part;
            }
        }
        for &x in &own {
            in_part[x] = part;
        }
        split
    }
}

/// The most places in memory one part's loop over the lanes touches (see
/// [`LANE_LOCATIONS`]): its distinct inputs, values of earlier parts and values it
/// stores in `t`, and the output entries it stores (`outputs`: the output's values).
fn lane_locations(nodes: &[Node], order: &[NodeId], home: &[Home], outputs: &[Expr<'_>]) -> usize {
    let part_of = |id: NodeId| match home[id.0 as usize] {
        Home::Op { part, .. } => Some(part),
        Home::Dead => None,
    };
    let n_parts = order
        .iter()
        .filter_map(|&id| part_of(id))
        .max()
        .map_or(1, |p| p + 1);
    let mut places = vec![0usize; n_parts];
    // Inputs and values of earlier parts, counted once per part that reads them.
    let mut seen = std::collections::HashSet::new();
    for &id in order {
        let Some(p) = part_of(id) else { continue };
        if let Home::Op { slot: Some(_), .. } = home[id.0 as usize] {
            places[p] += 1;
        }
        for o in nodes[id.0 as usize].operands() {
            let outside = match nodes[o.0 as usize] {
                Node::Input(_) => true,
                Node::Const(_) => false,
                _ => part_of(o).is_some_and(|q| q != p),
            };
            if outside && seen.insert((p, o)) {
                places[p] += 1;
            }
        }
    }
    for e in outputs {
        if let Expr::Node(_, id) = *e {
            if let Some(p) = part_of(id) {
                places[p] += 1;
            }
        }
    }
    places.into_iter().max().unwrap_or(0)
}

/// The longest chain of dependent live operations (see [`OpCounts::depth`]).
fn critical_path(nodes: &[Node], live: &[bool]) -> usize {
    let mut longest = 0;
    let mut depth = vec![0usize; nodes.len()];
    for i in 0..nodes.len() {
        if live[i] && !matches!(nodes[i], Node::Const(_) | Node::Input(_)) {
            depth[i] = 1 + nodes[i]
                .operands()
                .map(|o| depth[o.0 as usize])
                .max()
                .unwrap_or(0);
            longest = longest.max(depth[i]);
        }
    }
    longest
}

/// Gives a slot of `t` to every value read in a later part than its own; returns the
/// number of slots. A slot is reused by a value defined in a part after the last part
/// that reads the slot's previous value, so `t` stays as small as the values live
/// across a part boundary at once (and in the first-level cache).
fn assign_slots(nodes: &[Node], order: &[NodeId], home: &mut [Home]) -> usize {
    let part_of = |h: Home| match h {
        Home::Op { part, .. } => Some(part),
        Home::Dead => None,
    };
    // The last part reading each value from another part.
    let mut last_use = vec![None::<usize>; nodes.len()];
    for &id in order {
        let Some(pu) = part_of(home[id.0 as usize]) else {
            continue;
        };
        for o in nodes[id.0 as usize].operands() {
            if let Some(pd) = part_of(home[o.0 as usize]) {
                if pd != pu {
                    let l = &mut last_use[o.0 as usize];
                    *l = Some(l.map_or(pu, |l| l.max(pu)));
                }
            }
        }
    }
    let mut n_slots = 0;
    // Slots in use, with the last part reading them; free slots.
    let mut busy: Vec<(usize, usize)> = Vec::new();
    let mut free: Vec<usize> = Vec::new();
    let mut cur = 0;
    for &id in order {
        let i = id.0 as usize;
        let (Some(last), Home::Op { part, .. }) = (last_use[i], home[i]) else {
            continue;
        };
        if part != cur {
            // Parts are runs of the order: release at a part's start only.
            cur = part;
            busy.retain(|&(s, l)| {
                let keep = l >= part;
                if !keep {
                    free.push(s);
                }
                keep
            });
        }
        let s = free.pop().unwrap_or_else(|| {
            n_slots += 1;
            n_slots - 1
        });
        busy.push((s, last));
        home[i] = Home::Op {
            part,
            slot: Some(s),
        };
    }
    n_slots
}

/// The pieces of a generated function's signature.
struct Signature {
    /// The public function's doc attributes.
    docs: TokenStream,
    /// The public function's name.
    name: Ident,
    /// `q: &[f64; NQ]`, ...
    arg_decls: Vec<TokenStream>,
    /// `q`, ...
    arg_names: Vec<Ident>,
    /// The output's name.
    out_name: Ident,
    /// The output's type (`[[f64; N_PARAMS]; NV]`).
    out_ty: TokenStream,
    /// The output's zero (`[[0.0; N_PARAMS]; NV]`).
    zero: TokenStream,
}

impl Signature {
    fn of(f: &Function<'_>) -> Self {
        Self::with_lanes(f, false)
    }

    /// `f`'s signature, over [`LANES`] states if `lanes` (each `f64` of an argument or
    /// of the output becomes `[f64; LANES]`, one value per state).
    fn with_lanes(f: &Function<'_>, lanes: bool) -> Self {
        let (scalar, scalar_zero) = (per_lane(lanes, quote!(f64)), per_lane(lanes, quote!(0.0)));
        let arg_decls = f
            .args
            .iter()
            .map(|a| {
                let name = Ident::new(a.name, Span::call_site());
                let len = Ident::new(a.len_const, Span::call_site());
                quote!(#name: &[#scalar; #len])
            })
            .collect();
        let arg_names = f
            .args
            .iter()
            .map(|a| Ident::new(a.name, Span::call_site()))
            .collect();
        let mut out_ty = scalar;
        let mut zero = scalar_zero;
        for (_, c) in f.out.dims.iter().rev() {
            let c = Ident::new(c, Span::call_site());
            out_ty = quote!([#out_ty; #c]);
            zero = quote!([#zero; #c]);
        }
        Signature {
            docs: doc_attrs(f),
            name: format_ident!("{}", f.name),
            arg_decls,
            arg_names,
            out_name: Ident::new(f.out.name, Span::call_site()),
            out_ty,
            zero,
        }
    }
}

/// `[i][j]...`: the index of row-major element `flat` of an array of `dims`.
fn output_index(dims: &[(usize, &'static str)], flat: usize) -> TokenStream {
    let mut idx = Vec::new();
    let mut rem = flat;
    for (d, _) in dims.iter().rev() {
        idx.push(rem % d);
        rem /= d;
    }
    idx.reverse();
    let lits = idx.into_iter().map(Literal::usize_unsuffixed);
    quote!(#(#lits)*)
        .into_iter()
        .map(|tt| quote!([#tt]))
        .collect()
}

/// The stores of the output's elements.
struct Stores {
    /// Of computed values, per node (emitted right after the node's value).
    per_node: Vec<TokenStream>,
    /// Of constants and inputs (in the public function).
    direct: TokenStream,
    /// Of zeros, one by one (a function of one part; a split function clears its
    /// whole output first if there are any, unless its parts clear them: emptied
    /// then, see [`SPREAD_OWN_ZEROS`]).
    zeros: TokenStream,
    /// Which outputs are zeros.
    zero_at: Vec<bool>,
    /// Non-zero outputs.
    nonzero: usize,
}

impl Emitter<'_> {
    /// The stores of `out`'s elements: computed values in their part, constants and
    /// inputs in the public function.
    fn output_stores(&self, out: &Output<'_>, out_name: &Ident) -> Stores {
        let mut s = Stores {
            per_node: vec![TokenStream::new(); self.nodes.len()],
            direct: TokenStream::new(),
            zeros: TokenStream::new(),
            zero_at: vec![false; out.values.len()],
            nonzero: 0,
        };
        for (k, e) in out.values.iter().enumerate() {
            let entry = output_index(&out.dims, k);
            // A zero fills its entry's lanes at once (`entry`); the other stores are in
            // the loop over the lanes (`at`).
            let (zero, at) = (
                per_lane(self.lanes, quote!(0.0)),
                self.at_lane(entry.clone()),
            );
            match *e {
                Expr::Const(0.0) => {
                    s.zeros.extend(quote!(#out_name #entry = #zero;));
                    s.zero_at[k] = true;
                    continue;
                }
                Expr::Const(c) => {
                    let l = lit(c);
                    s.direct.extend(quote!(#out_name #at = #l;));
                }
                Expr::Node(_, id) => match self.nodes[id.0 as usize] {
                    Node::Const(b) if f64::from_bits(b) == 0.0 => {
                        s.zeros.extend(quote!(#out_name #entry = #zero;));
                        s.zero_at[k] = true;
                        continue;
                    }
                    Node::Const(_) | Node::Input(_) => {
                        let r = self.read(id, usize::MAX);
                        s.direct.extend(quote!(#out_name #at = #r;));
                    }
                    _ => {
                        let Home::Op { part: p, .. } = self.home[id.0 as usize] else {
                            unreachable!()
                        };
                        let r = self.read(id, p);
                        let st = match self.sink {
                            Some(_) => {
                                let k = Literal::usize_unsuffixed(k);
                                quote!(#out_name.put(#k, #r);)
                            }
                            None => quote!(#out_name #at = #r;),
                        };
                        s.per_node[id.0 as usize].extend(st);
                    }
                },
            }
            s.nonzero += 1;
        }
        s
    }

    /// Appends the clears `clear(row, c0, c1)` of the zeros `runs` (a dense twin's
    /// structural zeros through the sink's `zeros`, or a function's own) to the parts'
    /// output stores, spread evenly over them in the
    /// order they execute, so that the 16-entry clears overlap the arithmetic instead
    /// of running as one block of stores before it (built for AVX2, `rt::SPREAD_ZEROS`:
    /// TALOS's dense regressor 0.84x the time; docs/benchmarks.md). `false` (nothing
    /// appended) if the parts store nothing.
    fn spread_zeros(
        &self,
        stores: &mut Stores,
        runs: &[(usize, usize, usize)],
        out: &Output<'_>,
        clear: impl Fn(Literal, Literal, Literal) -> TokenStream,
    ) -> bool {
        let part_of = |id: NodeId| match self.home[id.0 as usize] {
            Home::Op { part, .. } => Some(part),
            Home::Dead => None,
        };
        let mut puts = vec![0usize; self.nodes.len()];
        for e in &out.values {
            if let Expr::Node(_, id) = *e {
                if part_of(id).is_some() {
                    puts[id.0 as usize] += 1;
                }
            }
        }
        // In the order executed: part by part, each in `order` (a stable sort).
        let mut seq: Vec<NodeId> = (self.order.iter().copied())
            .filter(|id| puts[id.0 as usize] > 0)
            .collect();
        seq.sort_by_key(|&id| part_of(id));
        let total: usize = seq.iter().map(|id| puts[id.0 as usize]).sum();
        if total == 0 || runs.is_empty() {
            return false;
        }
        let lit_u = Literal::usize_unsuffixed;
        let (mut done, mut n) = (0, 0);
        for id in seq {
            done += puts[id.0 as usize];
            // Run `n` after store number `n * total / runs.len()` (0-based).
            while n < runs.len() && n * total / runs.len() < done {
                let (r, c0, c1) = runs[n];
                stores.per_node[id.0 as usize].extend(clear(lit_u(r), lit_u(c0), lit_u(c1)));
                n += 1;
            }
        }
        true
    }

    /// `body` in the loop over the lanes, in a function over lanes (as is otherwise).
    /// Each lane is one state: the compiler runs the loop's iterations in the lanes
    /// of its vectors, two (SSE2) or four (AVX2) states an instruction.
    fn over_lanes(&self, body: TokenStream) -> TokenStream {
        if self.lanes && !body.is_empty() {
            quote!(for l in 0..LANES { #body })
        } else {
            body
        }
    }

    /// `f` in one function: every output element stored once, zeros included.
    fn single_part_fn(&self, sig: &Signature, stores: &Stores) -> TokenStream {
        let (docs, name) = (&sig.docs, &sig.name);
        let (decls, out_name, out_ty) = (&sig.arg_decls, &sig.out_name, &sig.out_ty);
        let body = self.part_body(0, &stores.per_node);
        let (zeros, direct) = (&stores.zeros, &stores.direct);
        let body = self.over_lanes(quote!(#direct #body));
        quote! {
            #docs
            #[allow(unused_variables)]
            pub fn #name(#(#decls,)* #out_name: &mut #out_ty) {
                #zeros
                #body
            }
        }
    }

    /// `f` as a public function that clears its output and calls its
    /// `#[inline(never)]` parts in turn, passing values on through `t`.
    fn split_fn(
        &self,
        f: &Function<'_>,
        sig: &Signature,
        stores: &Stores,
        n_parts: usize,
        n_slots: usize,
    ) -> TokenStream {
        let Signature {
            docs,
            name,
            arg_decls,
            arg_names,
            out_name,
            out_ty,
            zero,
        } = sig;
        let direct = self.over_lanes(stores.direct.clone());
        let n_slots_lit = Literal::usize_unsuffixed(n_slots.max(1));
        let slot_ty = per_lane(self.lanes, quote!(f64));
        let (generics, part_out_ty) = match &self.sink {
            Some(tr) => (quote!(<O: #tr>), quote!(O)),
            None => (TokenStream::new(), out_ty.clone()),
        };
        let parts: Vec<TokenStream> = (0..n_parts)
            .map(|p| {
                let pname = format_ident!("{}_part{}", f.name, p);
                let body = self.over_lanes(self.part_body(p, &stores.per_node));
                quote! {
                    #[inline(never)]
                    #[allow(unused_variables)]
                    fn #pname #generics(#(#arg_decls,)* t: &mut [#slot_ty; #n_slots_lit], #out_name: &mut #part_out_ty) {
                        #body
                    }
                }
            })
            .collect();
        let calls = part_calls(&f.name, arg_names, out_name, n_parts, n_slots, self.lanes);
        // Cleared only where a structural zero is not stored otherwise.
        let clear = (!stores.zeros.is_empty()).then(|| quote!(*#out_name = #zero;));
        quote! {
            #docs
            pub fn #name(#(#arg_decls,)* #out_name: &mut #out_ty) {
                #clear
                #direct
                #calls
            }
            #(#parts)*
        }
    }
}

/// The public function's calls of the parts `name_part0 ..` of a split function, with
/// the stack array `t` they pass values through.
fn part_calls(
    name: &str,
    arg_names: &[Ident],
    out_name: &Ident,
    n_parts: usize,
    n_slots: usize,
    lanes: bool,
) -> TokenStream {
    let n_slots = Literal::usize_unsuffixed(n_slots.max(1));
    let zero = per_lane(lanes, quote!(0.0f64));
    let calls = (0..n_parts).map(|p| {
        let pname = format_ident!("{}_part{}", name, p);
        quote!(#pname(#(#arg_names,)* &mut t, #out_name);)
    });
    quote! {
        let mut t = [#zero; #n_slots];
        #(#calls)*
    }
}

/// The doc attributes of `f`'s public function: its doc lines and the assumption on
/// the inputs.
fn doc_attrs(f: &Function<'_>) -> TokenStream {
    let docs = f.doc.iter().map(|d| quote!(#[doc = #d]));
    let assume = "All inputs must be finite (the generated arithmetic assumes `0 * x = 0`).";
    quote! {
        #(#docs)*
        #[doc = ""]
        #[doc = #assume]
    }
}

/// The helpers every generated module carries, as `mod rt` (see [`crate::rt`]).
pub(crate) fn runtime_module() -> TokenStream {
    let src: syn::File = syn::parse_str(include_str!("../rt.rs")).expect("rt.rs parses");
    let items = src.items;
    quote! {
        /// Numeric helpers (`core` only): `sin_cos`, `sign`, `sqrt`.
        #[allow(dead_code, clippy::excessive_precision, clippy::approx_constant)]
        mod rt {
            #(#items)*
        }
    }
}
