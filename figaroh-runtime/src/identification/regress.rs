//! The identification equations `tau = W_b phi_b` over a trajectory: the base
//! regressor at every sample (the `f64` path, one workspace per block and thread, no
//! allocation per sample), then, per joint, the same anti-aliasing decimation of the
//! torques and of every regressor column (Gautier's parallel decimation: filtering
//! both sides of a linear equation by one linear filter keeps it exact), then the rows
//! where the joint barely moves removed from that joint's equations.
//!
//! Long records in bounded memory: the regressor columns are never held at full rate.
//! They are computed block by block, as the zero-phase decimation filters need them
//! ([`decimate_blocks`]: filter states kept at the block boundaries, blocks recomputed
//! for each pass), and only the decimated signals are kept; the results are bitwise
//! those of decimating each whole column.

use super::model::IdentModel;
use super::process::Trajectory;
use crate::compiled::{CompiledModel, X4_LANES};
use crate::signal::{decimation_filter, SignalError, Sos};
use crate::Error;
use figaroh_codegen::algo::GRAVITY;
use figaroh_codegen::params::{
    entries_from_standard, regressor_entries_into, Column, RegressorWorkspace,
};
use nalgebra::{DMatrix, DVector};

/// Signals filtered together (independent recursions interleaved).
const LANES: usize = 4;

/// Sections of a decimation filter (scipy's order-8 Chebyshev I, as
/// [`decimation_filter`] designs it for every factor).
const SECTIONS: usize = 4;

/// Samples of a block at full rate, about: the record is processed block by block, so
/// that memory is set by the block and the number of signals, not by the record.
const BLOCK: usize = 4096;

/// The filter state of one group of [`LANES`] signals.
type State = [[[f64; LANES]; 2]; SECTIONS];

/// Signals in groups of [`LANES`], any range of samples on demand and in any order
/// (recomputed each time: nothing is stored at full rate).
trait Source: Sync {
    /// Groups of signals.
    fn groups(&self) -> usize;
    /// Samples of every signal.
    fn samples(&self) -> usize;
    /// Samples `a .. b` of every group into `out` (`out[g][i]`: group `g`, sample
    /// `a + i`).
    fn fill(&self, a: usize, b: usize, out: &mut [&mut [[f64; LANES]]]);
}

/// One `scipy.signal.decimate` stage of [`decimate_blocks`]: its filter and, per
/// block of its input, the forward filter state where the block starts and the
/// backward state where it ends; with them, any block of the zero-phase output can be
/// computed alone, bitwise as over the whole signal.
struct Stage {
    q: usize,
    sections: [[f64; 6]; SECTIONS],
    zi: [[f64; 2]; SECTIONS],
    forward: Vec<Vec<State>>,
    backward: Vec<Vec<State>>,
    /// The stage's output, block by block (group-major), when it fits in [`CACHE`]:
    /// the next stages then read it instead of recomputing it.
    output: Option<Vec<Vec<[f64; LANES]>>>,
}

/// Bytes an intermediate stage may keep of its output (64 MB: a TX40 record up to
/// about 8 times the shipped one with its 160 signals decimated by 10): the next stage
/// reads its input twice, so keeping it saves two computations of the source and two
/// passes of the first filter at full rate; beyond it, memory stays bounded and the
/// blocks are recomputed.
const CACHE: usize = 64 << 20;

/// `scipy.signal.decimate` of every signal of `source` by each factor of `filters` in
/// turn, bitwise [`crate::signal::decimate`] (odd extension, steady-state start,
/// forward then backward pass, the operations of [`crate::signal::filtfilt`] in their
/// order), without holding any signal whole: per group of signals, one vector of the
/// decimated samples. Blocks of the source are computed on `threads` threads, and
/// the filters run on them group by group.
///
/// A stage needs its input twice: a forward sweep gives the forward states at the
/// block boundaries, a backward sweep the backward states; from them the next stage's
/// input is produced block by block, and the last stage's backward sweep produces the
/// output. With two stages the source is computed four times (its blocks are
/// recomputed, not kept: the cost of bounded memory), twice when the first stage's
/// output fits in `cache` bytes (it is then kept, [`CACHE`]).
///
/// Errors: a stage's input not longer than its filter's `padlen` (with the factor).
fn decimate_blocks(
    source: &dyn Source,
    filters: &[(usize, Sos)],
    threads: usize,
    cache: usize,
) -> Result<Vec<Vec<[f64; LANES]>>, (usize, SignalError)> {
    let product: usize = filters.iter().map(|(q, _)| *q).product::<usize>().max(1);
    let block = BLOCK.div_ceil(product) * product;
    let mut d = Decimation {
        source,
        threads: threads.max(1),
        cache,
        stages: Vec::new(),
        block,
        blocks: source.samples().div_ceil(block),
    };
    let Some(((q, sos), first)) = filters.split_last() else {
        let mut out = vec![Vec::with_capacity(source.samples()); source.groups()];
        let mut x = Vec::new();
        for j in 0..d.blocks {
            let m = d.fill(0, j, &mut x);
            for (o, x) in out.iter_mut().zip(x.chunks_exact(m)) {
                o.extend_from_slice(x);
            }
        }
        return Ok(out);
    };
    for (q, sos) in first {
        d.prepare(*q, sos, None)?;
    }
    let (n, _) = d.level(first.len());
    let mut out = vec![vec![[0.0; LANES]; n.div_ceil(*q)]; source.groups()];
    d.prepare(*q, sos, Some(&mut out))?;
    Ok(out)
}

/// The state of [`decimate_blocks`]: the stages prepared so far over the source.
struct Decimation<'a> {
    source: &'a dyn Source,
    threads: usize,
    /// Bytes an intermediate stage may keep of its output.
    cache: usize,
    stages: Vec<Stage>,
    /// Block length at full rate (a multiple of every stage's factor product).
    block: usize,
    blocks: usize,
}

impl Decimation<'_> {
    /// Samples and block length of level `k` (0: the source, `k`: after `k` stages).
    fn level(&self, k: usize) -> (usize, usize) {
        self.stages[..k]
            .iter()
            .fold((self.source.samples(), self.block), |(n, b), s| {
                (n.div_ceil(s.q), b / s.q)
            })
    }

    /// Block `j` of level `k` into `out`, group-major; its length returned.
    fn fill(&self, k: usize, j: usize, out: &mut Vec<[f64; LANES]>) -> usize {
        let (n, b) = self.level(k);
        let (a, e) = (j * b, ((j + 1) * b).min(n));
        if k == 0 {
            let len = e - a;
            out.clear();
            out.resize(self.source.groups() * len, [0.0; LANES]);
            // Thread t computes samples [a + t c, a + (t + 1) c) of every group.
            let c = len.div_ceil(self.threads).max(1);
            let mut views: Vec<Vec<&mut [[f64; LANES]]>> = Vec::new();
            for grp in out.chunks_exact_mut(len) {
                for (t, part) in grp.chunks_mut(c).enumerate() {
                    if views.len() <= t {
                        views.push(Vec::new());
                    }
                    views[t].push(part);
                }
            }
            let source = self.source;
            if views.len() == 1 {
                source.fill(a, e, &mut views[0]);
            } else {
                std::thread::scope(|s| {
                    for (t, mut v) in views.into_iter().enumerate() {
                        let (a0, e0) = (a + t * c, (a + (t + 1) * c).min(e));
                        s.spawn(move || source.fill(a0, e0, &mut v));
                    }
                });
            }
            return len;
        }
        let s = &self.stages[k - 1];
        if let Some(kept) = &s.output {
            out.clear();
            out.extend_from_slice(&kept[j]);
            return e - a;
        }
        let mut x = Vec::new();
        let m = self.fill(k - 1, j, &mut x);
        let mut bwd = s.backward[j].clone();
        s.run(&s.forward[j], &mut bwd, m, &mut x, self.threads);
        out.clear();
        for grp in x.chunks_exact(m) {
            out.extend(grp.iter().step_by(s.q));
        }
        e - a
    }

    /// Samples `a .. b` of level `k`, group-major (`b - a` per group).
    fn range(&self, k: usize, a: usize, b: usize) -> Vec<[f64; LANES]> {
        let (_, bl) = self.level(k);
        let mut out = vec![[0.0; LANES]; self.source.groups() * (b - a)];
        let mut x = Vec::new();
        for j in a / bl..b.div_ceil(bl) {
            let m = self.fill(k, j, &mut x);
            let (lo, hi) = ((j * bl).max(a), (j * bl + m).min(b));
            for (o, x) in out.chunks_exact_mut(b - a).zip(x.chunks_exact(m)) {
                o[lo - a..hi - a].copy_from_slice(&x[lo - j * bl..hi - j * bl]);
            }
        }
        out
    }

    /// Adds the stage `(q, sos)` after the present ones: its forward and backward
    /// states, from a forward and a backward sweep over its input; with `out`, the
    /// stage's decimated output (per group) from the backward sweep.
    fn prepare(
        &mut self,
        q: usize,
        sos: &Sos,
        mut out: Option<&mut Vec<Vec<[f64; LANES]>>>,
    ) -> Result<(), (usize, SignalError)> {
        let k = self.stages.len();
        let (n, block) = self.level(k);
        let edge = sos.padlen();
        if n <= edge {
            return Err((
                q,
                SignalError::FiltfiltTooShort {
                    len: n,
                    padlen: edge,
                },
            ));
        }
        let g = self.source.groups();
        let zi = sos.steady_state();
        let mut stage = Stage {
            q,
            sections: std::array::from_fn(|s| sos.sections()[s]),
            zi: std::array::from_fn(|s| zi[s]),
            forward: Vec::with_capacity(self.blocks),
            backward: vec![Vec::new(); self.blocks],
            output: None,
        };
        // The odd extension: 2 x[0] - x[edge - i] before the signal, 2 x[n-1] - x[n-2-i]
        // after it.
        let head = self.range(k, 0, edge + 1);
        let tail = self.range(k, n - 1 - edge, n);
        let ext = |x: &[[f64; LANES]], grp: usize, c: usize, i: usize| -> [f64; LANES] {
            let (c, v) = (x[grp * (edge + 1) + c], x[grp * (edge + 1) + i]);
            std::array::from_fn(|l| 2.0 * c[l] - v[l])
        };
        // Forward: the extension before the signal, the blocks, the extension after
        // it (its outputs kept: the backward pass starts there). `last`: the latest
        // forward output, the backward pass's first sample.
        let mut st: Vec<(State, [f64; LANES])> = (0..g)
            .map(|grp| {
                let mut z = stage.scaled(ext(&head, grp, 0, edge));
                let mut last = [0.0; LANES];
                for i in (1..=edge).rev() {
                    last = step_lanes(&stage.sections, &mut z, ext(&head, grp, 0, i));
                }
                (z, last)
            })
            .collect();
        let mut x = Vec::new();
        for j in 0..self.blocks {
            stage.forward.push(st.iter().map(|(z, _)| *z).collect());
            let m = self.fill(k, j, &mut x);
            let sections = &stage.sections;
            par_groups(self.threads, m, &mut x, &mut st, |_, xs, st| {
                for (xs, (z, last)) in xs.chunks_exact(m).zip(st) {
                    for v in xs {
                        *last = step_lanes(sections, z, *v);
                    }
                }
            });
        }
        let mut after = vec![[0.0; LANES]; g * edge];
        for (grp, (z, last)) in st.iter_mut().enumerate() {
            for i in 0..edge {
                *last = step_lanes(&stage.sections, z, ext(&tail, grp, edge, edge - 1 - i));
                after[grp * edge + i] = *last;
            }
        }
        // Backward: from the end of the extension, over it, then block after block.
        let mut st: Vec<State> = st.iter().map(|(_, last)| stage.scaled(*last)).collect();
        for (grp, z) in st.iter_mut().enumerate() {
            for v in after[grp * edge..(grp + 1) * edge].iter().rev() {
                step_lanes(&stage.sections, z, *v);
            }
        }
        let b_out = block / q;
        let keep = out.is_none() && fits(n.div_ceil(q), g, self.cache);
        let mut kept = vec![Vec::new(); if keep { self.blocks } else { 0 }];
        for j in (0..self.blocks).rev() {
            stage.backward[j] = st.clone();
            let m = self.fill(k, j, &mut x);
            stage.run(&stage.forward[j], &mut st, m, &mut x, self.threads);
            if let Some(out) = out.as_deref_mut() {
                for (o, x) in out.iter_mut().zip(x.chunks_exact(m)) {
                    for (d, v) in o[j * b_out..].iter_mut().zip(x.iter().step_by(q)) {
                        *d = *v;
                    }
                }
            } else if keep {
                kept[j] = x
                    .chunks_exact(m)
                    .flat_map(|x| x.iter().step_by(q))
                    .copied()
                    .collect();
            }
        }
        stage.output = keep.then_some(kept);
        self.stages.push(stage);
        Ok(())
    }
}

/// Whether `n` samples of `groups` groups fit in `cache` bytes.
fn fits(n: usize, groups: usize, cache: usize) -> bool {
    n.saturating_mul(groups)
        .saturating_mul(std::mem::size_of::<[f64; LANES]>())
        <= cache
}

/// How many times [`decimate_blocks`] computes each sample of a source of `len`
/// samples and `groups` groups, with stages of these factors and `cache` bytes for an
/// intermediate output (the head and tail of each stage's input aside).
fn source_reads(len: usize, groups: usize, factors: &[usize], cache: usize) -> usize {
    let mut n = len;
    for (k, q) in factors.iter().enumerate() {
        n = n.div_ceil(*q);
        if k + 1 < factors.len() && fits(n, groups, cache) {
            return 2 * (k + 1);
        }
    }
    (2 * factors.len()).max(1)
}

/// `f(first group, samples of the groups, their states)` for contiguous runs of the
/// groups of `x` (`m` samples each) and their states `st`, on up to `threads` threads.
fn par_groups<T: Send>(
    threads: usize,
    m: usize,
    x: &mut [[f64; LANES]],
    st: &mut [T],
    f: impl Fn(usize, &mut [[f64; LANES]], &mut [T]) + Sync,
) {
    let per = st.len().div_ceil(threads.max(1)).max(1);
    if per >= st.len() {
        f(0, x, st);
        return;
    }
    std::thread::scope(|s| {
        for (t, (xs, ss)) in x.chunks_mut(per * m).zip(st.chunks_mut(per)).enumerate() {
            let f = &f;
            s.spawn(move || f(t * per, xs, ss));
        }
    });
}

impl Stage {
    /// The steady state scaled by the first sample `c` (scipy's `zi * x[0]`).
    fn scaled(&self, c: [f64; LANES]) -> State {
        std::array::from_fn(|k| {
            [
                std::array::from_fn(|l| self.zi[k][0] * c[l]),
                std::array::from_fn(|l| self.zi[k][1] * c[l]),
            ]
        })
    }

    /// Both passes over block `x` (`m` samples per group), in place: forward from the
    /// states `fwd`, backward from `bwd` (left as they are where the block begins).
    fn run(
        &self,
        fwd: &[State],
        bwd: &mut [State],
        m: usize,
        x: &mut [[f64; LANES]],
        threads: usize,
    ) {
        par_groups(threads, m, x, bwd, |g0, xs, bwd| {
            for (grp, (xs, z)) in xs.chunks_exact_mut(m).zip(bwd).enumerate() {
                let mut f = fwd[g0 + grp];
                for v in xs.iter_mut() {
                    *v = step_lanes(&self.sections, &mut f, *v);
                }
                for v in xs.iter_mut().rev() {
                    *v = step_lanes(&self.sections, z, *v);
                }
            }
        });
    }
}

/// One sample of every lane through the cascade (transposed direct form II, the
/// operations of scipy's `_sosfilt` kernel, in its order).
#[inline(always)]
fn step_lanes<const S: usize>(
    sections: &[[f64; 6]; S],
    state: &mut [[[f64; LANES]; 2]; S],
    x: [f64; LANES],
) -> [f64; LANES] {
    let mut xc = x;
    for k in 0..S {
        let s = &sections[k];
        let z = &mut state[k];
        let mut xn = [0.0; LANES];
        for l in 0..LANES {
            xn[l] = s[0] * xc[l] + z[0][l];
        }
        for l in 0..LANES {
            z[0][l] = s[1] * xc[l] - s[4] * xn[l] + z[1][l];
            z[1][l] = s[2] * xc[l] - s[5] * xn[l];
        }
        xc = xn;
    }
    xc
}

/// Stacked equations, rows joint-major (all rows of joint 1, then joint 2, ...).
#[derive(Clone, Debug)]
pub struct Equations {
    /// Base regressor.
    pub w: DMatrix<f64>,
    /// Measured torques.
    pub tau: DVector<f64>,
    /// Rows per joint.
    pub counts: Vec<usize>,
    /// Per joint: the (decimated) sample of each of its rows.
    pub kept: Vec<Vec<usize>>,
    /// Extra layout columns asked of `joint_blocks` (e.g. a payload's), same rows.
    pub extra: DMatrix<f64>,
}

impl Equations {
    /// Rows of joint `j`.
    pub fn range(&self, j: usize) -> std::ops::Range<usize> {
        let s: usize = self.counts[..j].iter().sum();
        s..s + self.counts[j]
    }
}

/// Decimated per-joint signals, before any row is removed.
#[derive(Clone, Debug)]
pub(crate) struct JointBlocks {
    /// Samples per joint after decimation.
    pub n: usize,
    /// Per joint: `(base column, values)` for every column that can be non-zero.
    pub cols: Vec<Vec<(usize, Vec<f64>)>>,
    /// Per joint: torques.
    pub tau: Vec<Vec<f64>>,
    /// Per joint: its own velocity.
    pub dq: Vec<Vec<f64>>,
    /// Per joint: the extra layout columns (in the order asked).
    pub extra: Vec<Vec<Vec<f64>>>,
}

impl JointBlocks {
    /// Decimated samples `[a, b)` only.
    pub(crate) fn slice(&self, a: usize, b: usize) -> JointBlocks {
        JointBlocks {
            n: b - a,
            cols: self
                .cols
                .iter()
                .map(|c| c.iter().map(|(k, v)| (*k, v[a..b].to_vec())).collect())
                .collect(),
            tau: self.tau.iter().map(|v| v[a..b].to_vec()).collect(),
            dq: self.dq.iter().map(|v| v[a..b].to_vec()).collect(),
            extra: self
                .extra
                .iter()
                .map(|c| c.iter().map(|v| v[a..b].to_vec()).collect())
                .collect(),
        }
    }
}

/// One signal of [`joint_blocks`].
#[derive(Clone, Copy, Debug)]
enum Signal {
    /// The torque of an active joint.
    Torque(usize),
    /// The velocity of an active joint.
    Velocity(usize),
    /// A regressor entry: (row, layout column).
    Entry(usize, usize),
}

/// The signals of [`joint_blocks`] over a trajectory, block by block: the velocities
/// and accelerations derived and the regressor evaluated (the `f64` path, one
/// workspace per block and thread) for the block's samples only.
struct Record<'a> {
    model: &'a IdentModel,
    traj: &'a Trajectory,
    signals: &'a [Signal],
    /// The `Entry` signals' (row, layout column), in order.
    entries: Vec<(usize, usize)>,
    /// How the entries come from generated code, if the model has it.
    plan: Option<EntryPlan>,
    /// How many times the decimation computes the record (the progress counts
    /// samples of the record).
    reads: usize,
    progress: &'a dyn crate::progress::Progress,
    done: std::sync::atomic::AtomicUsize,
}

impl Source for Record<'_> {
    fn groups(&self) -> usize {
        self.signals.len().div_ceil(LANES)
    }

    fn samples(&self) -> usize {
        self.traj.n
    }

    fn fill(&self, a: usize, b: usize, out: &mut [&mut [[f64; LANES]]]) {
        let (model, traj) = (self.model, self.traj);
        let m = &model.model;
        let len = b - a;
        let nj = model.active.len();
        let (mut dq, mut ddq) = (vec![0.0; nj * len], vec![0.0; nj * len]);
        let mut scratch = Vec::new();
        for i in 0..nj {
            let r = i * len..(i + 1) * len;
            traj.kinematics(i, [a, b], &mut dq[r.clone()], &mut ddq[r], &mut scratch);
        }
        let mut put = |s: usize, t: usize, v: f64| out[s / LANES][t][s % LANES] = v;
        for (s, sig) in self.signals.iter().enumerate() {
            match *sig {
                Signal::Torque(i) => {
                    for (t, v) in traj.torques(i)[a..b].iter().enumerate() {
                        put(s, t, *v);
                    }
                }
                Signal::Velocity(i) => {
                    for t in 0..len {
                        put(s, t, dq[i * len + t]);
                    }
                }
                Signal::Entry(..) => {}
            }
        }
        let first = self.signals.len() - self.entries.len();
        // The state `[q, v, acc]` of sample `a + t`.
        let mut theta = vec![0.0; nj];
        let mut state_at = |t: usize, [q, v, acc]: &mut [Vec<f64>; 3]| {
            for i in 0..nj {
                theta[i] = traj.positions(i)[a + t];
                v[model.rows[i]] = dq[i * len + t];
                acc[model.rows[i]] = ddq[i * len + t];
            }
            model.fill_q(&theta, q);
        };
        let new_state = || [m.neutral(), vec![0.0; m.nv], vec![0.0; m.nv]];
        let Some(plan) = &self.plan else {
            let mut rws = RegressorWorkspace::<f64>::new(m);
            let mut e = vec![0.0; self.entries.len()];
            let mut s = new_state();
            for t in 0..len {
                state_at(t, &mut s);
                let [q, v, acc] = &s;
                regressor_entries_into(
                    m,
                    &model.layout,
                    &mut rws,
                    q,
                    v,
                    acc,
                    GRAVITY,
                    &self.entries,
                    &mut e,
                );
                for (k, x) in e.iter().enumerate() {
                    put(first + k, t, *x);
                }
            }
            self.count(len);
            return;
        };
        // Generated code: the regressor's structurally non-zero entries, four samples a
        // call where the module has the four-state function (its last call padded with
        // the block's last sample); lane `l` of `nz` is sample `t0 + l`.
        let c = &plan.compiled;
        let lanes = if c.regressor_nonzeros_x4.is_some() {
            X4_LANES
        } else {
            1
        };
        let mut rest_out = vec![0.0; plan.rest.len()];
        let mut states: Vec<[Vec<f64>; 3]> = (0..lanes).map(|_| new_state()).collect();
        let mut packed = [m.nq, m.nv, m.nv].map(|n| vec![[0.0; X4_LANES]; n]);
        let mut nz = vec![[0.0; X4_LANES]; c.nonzeros.len()];
        let mut one = vec![0.0; c.nonzeros.len()];
        for t0 in (0..len).step_by(lanes) {
            for (l, s) in states.iter_mut().enumerate() {
                state_at((t0 + l).min(len - 1), s);
            }
            match c.regressor_nonzeros_x4 {
                Some(x4) => {
                    for (l, state) in states.iter().enumerate() {
                        for (p, x) in packed.iter_mut().zip(state) {
                            for (d, &xd) in x.iter().enumerate() {
                                p[d][l] = xd;
                            }
                        }
                    }
                    let [q4, v4, a4] = &packed;
                    x4(q4, v4, a4, &mut nz);
                }
                None => {
                    let [q, v, acc] = &states[0];
                    (c.regressor_nonzeros)(q, v, acc, &mut one);
                    for (lane, &x) in nz.iter_mut().zip(&one) {
                        lane[0] = x;
                    }
                }
            }
            for (l, [_, v, acc]) in states.iter().enumerate().take(len - t0) {
                for &(k, i) in &plan.direct {
                    put(first + k, t0 + l, nz[i][l]);
                }
                if !plan.rest.is_empty() {
                    entries_from_standard(
                        m,
                        &model.layout,
                        &plan.zero_std,
                        v,
                        acc,
                        &plan.rest_entries,
                        &mut rest_out,
                    );
                    for (&k, &x) in plan.rest.iter().zip(&rest_out) {
                        put(first + k, t0 + l, x);
                    }
                }
            }
        }
        self.count(len);
    }
}

impl Record<'_> {
    /// Counts `len` samples done, for the progress.
    fn count(&self, len: usize) {
        let before = self
            .done
            .fetch_add(len, std::sync::atomic::Ordering::Relaxed);
        self.progress
            .inc(((before + len) / self.reads - before / self.reads) as u64);
    }
}

/// Where [`Record`] takes the entries it needs from generated code.
struct EntryPlan {
    /// The generated code.
    compiled: CompiledModel,
    /// `(entry, k)`: an entry of a standard column that is the module's non-zero `k`,
    /// read from it (bitwise the dense function's value).
    direct: Vec<(usize, usize)>,
    /// The other entries (friction, rotor inertia, coupled motors, structural zeros),
    /// and their (row, layout column): formed as on the dense path, from a standard
    /// regressor that is zero (`zero_std`), which is all they read of it.
    rest: Vec<usize>,
    rest_entries: Vec<(usize, usize)>,
    zero_std: Vec<f64>,
}

/// The [`EntryPlan`] of `entries` (row, layout column) for `model`'s generated code, if
/// it has any.
fn entry_plan(model: &IdentModel, entries: &[(usize, usize)]) -> Option<EntryPlan> {
    let compiled = model.compiled?;
    let nz: std::collections::HashMap<(usize, usize), usize> = compiled
        .nonzeros
        .iter()
        .enumerate()
        .map(|(k, &rc)| (rc, k))
        .collect();
    let (mut direct, mut rest) = (Vec::new(), Vec::new());
    for (e, &(r, col)) in entries.iter().enumerate() {
        let k = match model.layout.columns[col] {
            Column::Std { body, param } => nz.get(&(r, 10 * body + param.pinocchio_index())),
            _ => None,
        };
        match k {
            Some(&k) => direct.push((e, k)),
            None => rest.push(e),
        }
    }
    let m = &model.model;
    Some(EntryPlan {
        compiled,
        direct,
        rest_entries: rest.iter().map(|&e| entries[e]).collect(),
        rest,
        zero_std: vec![0.0; m.nv * 10 * m.n_bodies()],
    })
}

/// The base regressor of `traj` (and the layout columns `extra`, in every active
/// row), decimated by `stages` (each a `scipy.signal.decimate` factor), with `threads`
/// threads.
///
/// Memory: the decimated signals (each joint's torque, velocity and the base columns
/// that can be non-zero in its row), a block of [`BLOCK`] samples of every signal and
/// the filter states at the block boundaries: nothing at full rate but the
/// trajectory (see [`decimate_blocks`]).
pub(crate) fn joint_blocks(
    model: &IdentModel,
    traj: &Trajectory,
    stages: &[usize],
    extra: &[usize],
    threads: usize,
    progress: &dyn crate::progress::Progress,
) -> Result<JointBlocks, Error> {
    let nj = model.active.len();
    let filters: Vec<(usize, Sos)> = stages
        .iter()
        .map(|&q| decimation_filter(q).map(|f| (q, f)))
        .collect::<Result<_, _>>()
        .map_err(|e| Error::msg(e.to_string()))?;
    // The signals: per joint its torque and velocity, then per joint its base columns
    // and the extra ones (the regressor entries last, in the order they are computed).
    let mut signals: Vec<Signal> = (0..nj)
        .flat_map(|i| [Signal::Torque(i), Signal::Velocity(i)])
        .collect();
    for i in 0..nj {
        let row = model.rows[i];
        for &k in &model.row_columns[i] {
            signals.push(Signal::Entry(row, model.base.independent[k]));
        }
        for &c in extra {
            signals.push(Signal::Entry(row, c));
        }
    }
    let entries: Vec<(usize, usize)> = signals
        .iter()
        .filter_map(|s| match *s {
            Signal::Entry(r, c) => Some((r, c)),
            _ => None,
        })
        .collect();
    let record = Record {
        model,
        traj,
        signals: &signals,
        plan: entry_plan(model, &entries),
        entries,
        reads: source_reads(traj.n, signals.len().div_ceil(LANES), stages, CACHE),
        progress,
        done: std::sync::atomic::AtomicUsize::new(0),
    };
    let out = decimate_blocks(&record, &filters, threads.clamp(1, 8), CACHE).map_err(|(q, e)| {
        Error::msg(format!(
            "decimation by {q}: {e} (the record is too short for identification.processing.decimation)"
        ))
    })?;
    let mut it = (0..signals.len())
        .map(|k| -> Vec<f64> { out[k / LANES].iter().map(|v| v[k % LANES]).collect() });
    let n_out = stages.iter().fold(traj.n, |m, &q| m.div_ceil(q));
    let mut blocks = JointBlocks {
        n: n_out,
        cols: vec![Vec::new(); nj],
        tau: vec![Vec::new(); nj],
        dq: vec![Vec::new(); nj],
        extra: vec![Vec::new(); nj],
    };
    for i in 0..nj {
        blocks.tau[i] = it.next().expect("torque");
        blocks.dq[i] = it.next().expect("velocity");
    }
    for i in 0..nj {
        for &k in &model.row_columns[i] {
            blocks.cols[i].push((k, it.next().expect("column")));
        }
        for _ in extra {
            blocks.extra[i].push(it.next().expect("extra column"));
        }
    }
    Ok(blocks)
}

/// Stacks `blocks` into equations; rows of joint `j` where `|dq_j| <= dead_band[j]`
/// are left out (all rows are kept without a dead band). Errors: a joint left with no
/// row, unless `allow_empty`.
pub(crate) fn equations(
    model: &IdentModel,
    blocks: &JointBlocks,
    dead_band: Option<&[f64]>,
    allow_empty: bool,
) -> Result<Equations, Error> {
    let nj = model.active.len();
    let nb = model.n_base();
    let keep: Vec<Vec<usize>> = (0..nj)
        .map(|i| match dead_band {
            None => (0..blocks.n).collect(),
            Some(th) => (0..blocks.n)
                .filter(|&r| blocks.dq[i][r].abs() > th[i])
                .collect(),
        })
        .collect();
    if let Some(i) = keep
        .iter()
        .position(|k| k.is_empty())
        .filter(|_| !allow_empty)
    {
        return Err(Error::msg(format!(
            "joint '{}' never moves faster than its dead band ({} rad/s): no equation left for it",
            model.model.joints[model.active[i]].name,
            dead_band.map_or(0.0, |t| t[i])
        )));
    }
    let counts: Vec<usize> = keep.iter().map(Vec::len).collect();
    let rows: usize = counts.iter().sum();
    let ne = blocks.extra.first().map_or(0, Vec::len);
    let mut w = DMatrix::zeros(rows, nb);
    let mut tau = DVector::zeros(rows);
    let mut extra = DMatrix::zeros(rows, ne);
    let mut r0 = 0;
    for i in 0..nj {
        for (cidx, col) in &blocks.cols[i] {
            for (r, &s) in keep[i].iter().enumerate() {
                w[(r0 + r, *cidx)] = col[s];
            }
        }
        for (r, &s) in keep[i].iter().enumerate() {
            tau[r0 + r] = blocks.tau[i][s];
            for e in 0..ne {
                extra[(r0 + r, e)] = blocks.extra[i][e][s];
            }
        }
        r0 += counts[i];
    }
    Ok(Equations {
        w,
        tau,
        counts,
        kept: keep,
        extra,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Signals held whole, as a [`Source`].
    struct Held(Vec<Vec<f64>>);

    impl Source for Held {
        fn groups(&self) -> usize {
            self.0.len().div_ceil(LANES)
        }
        fn samples(&self) -> usize {
            self.0[0].len()
        }
        fn fill(&self, a: usize, _b: usize, out: &mut [&mut [[f64; LANES]]]) {
            for (g, o) in out.iter_mut().enumerate() {
                for (i, v) in o.iter_mut().enumerate() {
                    *v = std::array::from_fn(|l| {
                        self.0.get(g * LANES + l).map_or(0.0, |x| x[a + i])
                    });
                }
            }
        }
    }

    #[test]
    fn blocks_are_bitwise_the_whole_signal_decimation() {
        // Five signals (two groups, three lanes of the second empty); one block, several
        // blocks, a last block shorter than the odd extension, one and two stages:
        // exactly crate::signal::decimate.
        for (n, stages, threads) in [
            (3001, vec![10, 3], 1),
            (20000, vec![10, 3], 2),
            (2 * 4110 + 5, vec![10, 3], 3),
            (45211, vec![10, 10], 2),
            (9000, vec![7], 1),
            (5000, vec![], 2),
        ] {
            let sig = |k: f64| -> Vec<f64> {
                (0..n)
                    .map(|i| (i as f64 * 0.01 * k).sin() + 0.1 * (i as f64 * 0.37 * k).cos() + k)
                    .collect()
            };
            let held = Held(vec![sig(1.0), sig(2.3), sig(-0.7), sig(0.2), sig(5.0)]);
            let want: Vec<Vec<f64>> = held
                .0
                .iter()
                .map(|x| {
                    stages
                        .iter()
                        .fold(x.clone(), |y, &q| crate::signal::decimate(&y, q).unwrap())
                })
                .collect();
            let filters: Vec<(usize, Sos)> = stages
                .iter()
                .map(|&q| (q, decimation_filter(q).unwrap()))
                .collect();
            for cache in [0, CACHE] {
                let out = decimate_blocks(&held, &filters, threads, cache).unwrap();
                let got: Vec<Vec<f64>> = (0..5)
                    .map(|k| out[k / LANES].iter().map(|v| v[k % LANES]).collect())
                    .collect();
                assert_eq!(got, want, "{n} samples, stages {stages:?}, cache {cache}");
            }
        }
        let short = Held(vec![vec![1.0; 20]]);
        assert!(
            decimate_blocks(&short, &[(10, decimation_filter(10).unwrap())], 1, CACHE).is_err()
        );
        assert_eq!(source_reads(45000, 40, &[10, 10], CACHE), 2);
        assert_eq!(source_reads(4_500_000, 40, &[10, 10], CACHE), 4);
        assert_eq!(source_reads(45000, 40, &[], CACHE), 1);
    }
}
