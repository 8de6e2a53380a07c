//! The identification equations `tau = W_b phi_b` over a trajectory: the base
//! regressor at every sample (the `f64` path, one workspace per thread, no allocation
//! per sample), then, per joint, the same anti-aliasing decimation of the torques and
//! of every regressor column (Gautier's parallel decimation: filtering both sides of a
//! linear equation by one linear filter keeps it exact), then the rows where the joint
//! barely moves removed from that joint's equations.

use super::model::IdentModel;
use super::process::Trajectory;
use crate::signal::{decimation_filter, SignalError, Sos};
use crate::Error;
use figaroh_codegen::algo::GRAVITY;
use figaroh_codegen::params::{entries_from_standard, regressor_entries_into, RegressorWorkspace};
use nalgebra::{DMatrix, DVector};

/// Signals filtered together (independent recursions interleaved).
const LANES: usize = 4;

/// `scipy.signal.decimate(x, q)` of up to [`LANES`] signals of one length at once:
/// the same operations, in the same order, as [`crate::signal::filtfilt`] (odd
/// extension, steady-state start, forward then backward pass) on each, so the results
/// are bitwise those of [`crate::signal::decimate`]; interleaving the recursions of
/// several signals runs them faster than one after the other (1.5 times on the TX40 record).
fn decimate_lanes(
    sos: &Sos,
    q: usize,
    xs: &mut [Vec<f64>],
    ws: &mut Vec<[f64; LANES]>,
) -> Result<(), SignalError> {
    let n = xs.first().map_or(0, Vec::len);
    let edge = sos.padlen();
    if n <= edge {
        return Err(SignalError::FiltfiltTooShort {
            len: n,
            padlen: edge,
        });
    }
    let lane = |i: usize, l: usize| xs.get(l).map_or(0.0, |x| x[i]);
    ws.clear();
    ws.reserve(n + 2 * edge);
    for i in (1..=edge).rev() {
        ws.push(std::array::from_fn(|l| 2.0 * lane(0, l) - lane(i, l)));
    }
    for i in 0..n {
        ws.push(std::array::from_fn(|l| lane(i, l)));
    }
    for i in 0..edge {
        ws.push(std::array::from_fn(|l| {
            2.0 * lane(n - 1, l) - lane(n - 2 - i, l)
        }));
    }
    let sections = sos.sections();
    let zi = sos.steady_state();
    run_lanes::<4>(sections, &zi, ws);
    for (l, x) in xs.iter_mut().enumerate() {
        x.clear();
        x.extend((0..n).step_by(q).map(|i| ws[edge + i][l]));
    }
    Ok(())
}

/// Both passes of `filtfilt` over the extended signals `ws`, with `S` sections (a
/// constant, so that the state stays in registers).
fn run_lanes<const S: usize>(sections: &[[f64; 6]], zi: &[[f64; 2]], ws: &mut [[f64; LANES]]) {
    let sec: [[f64; 6]; S] = std::array::from_fn(|k| sections[k]);
    let z0: [[f64; 2]; S] = std::array::from_fn(|k| zi[k]);
    let scaled = |c: [f64; LANES]| -> [[[f64; LANES]; 2]; S] {
        std::array::from_fn(|k| {
            [
                std::array::from_fn(|l| z0[k][0] * c[l]),
                std::array::from_fn(|l| z0[k][1] * c[l]),
            ]
        })
    };
    let mut st = scaled(ws[0]);
    for v in ws.iter_mut() {
        *v = step_lanes(&sec, &mut st, *v);
    }
    let mut st = scaled(ws[ws.len() - 1]);
    for v in ws.iter_mut().rev() {
        *v = step_lanes(&sec, &mut st, *v);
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

/// The base regressor of `traj` (and the layout columns `extra`, in every active
/// row), decimated by `stages` (each a `scipy.signal.decimate` factor), with `threads`
/// threads.
///
/// Memory: one buffer per signal (each joint's torque, velocity and the base columns
/// that can be non-zero in its row), `n` samples each, filled in place by the
/// regressor threads (each owns a range of samples of every buffer) and decimated in
/// place.
pub(crate) fn joint_blocks(
    model: &IdentModel,
    traj: &Trajectory,
    stages: &[usize],
    extra: &[usize],
    threads: usize,
    progress: &dyn crate::progress::Progress,
) -> Result<JointBlocks, Error> {
    let n = traj.n;
    let nj = model.active.len();
    let threads = threads.clamp(1, 8).min(n.max(1));
    let chunk = n.div_ceil(threads).max(1);
    let filters: Vec<(usize, Sos)> = stages
        .iter()
        .map(|&q| decimation_filter(q).map(|f| (q, f)))
        .collect::<Result<_, _>>()
        .map_err(|e| Error::msg(e.to_string()))?;
    let n_out = stages.iter().fold(n, |m, &q| m.div_ceil(q));

    // Signals, per joint: torque, velocity, then its base columns.
    let mut bufs: Vec<Vec<f64>> = Vec::new();
    for i in 0..nj {
        bufs.push(traj.tau[i * n..(i + 1) * n].to_vec());
        bufs.push(traj.dq[i * n..(i + 1) * n].to_vec());
        for _ in 0..model.row_columns[i].len() + extra.len() {
            bufs.push(vec![0.0; n]);
        }
    }
    // The regressor: thread t fills samples [t chunk, (t+1) chunk) of every column.
    std::thread::scope(|s| {
        let mut per_thread: Vec<Vec<&mut [f64]>> = (0..threads).map(|_| Vec::new()).collect();
        let mut it = bufs.iter_mut();
        for i in 0..nj {
            it.next();
            it.next();
            for _ in 0..model.row_columns[i].len() + extra.len() {
                let buf = it.next().expect("a buffer per column");
                for (t, c) in buf.chunks_mut(chunk).enumerate() {
                    per_thread[t].push(c);
                }
            }
        }
        for (t, mut cols) in per_thread.into_iter().enumerate() {
            let a = t * chunk;
            if a >= n {
                continue;
            }
            let b = (a + chunk).min(n);
            s.spawn(move || regressor_chunk(model, traj, a, b, extra, &mut cols, progress));
        }
    });
    // Decimation, LANES signals at a time, batches shared out between the threads.
    if !filters.is_empty() {
        let mut batches: Vec<&mut [Vec<f64>]> = bufs.chunks_mut(LANES).collect();
        let per = batches.len().div_ceil(threads).max(1);
        std::thread::scope(|s| -> Result<(), Error> {
            let handles: Vec<_> = batches
                .chunks_mut(per)
                .map(|group| {
                    let filters = &filters;
                    s.spawn(move || -> Result<(), Error> {
                        let mut ws = Vec::new();
                        for xs in group.iter_mut() {
                            for (q, sos) in filters {
                                decimate_lanes(sos, *q, xs, &mut ws).map_err(|e| {
                                    Error::msg(format!(
                                        "decimation by {q}: {e} (the record is too short for identification.processing.decimation)"
                                    ))
                                })?;
                            }
                        }
                        Ok(())
                    })
                })
                .collect();
            for h in handles {
                h.join().expect("decimation thread")?;
            }
            Ok(())
        })?;
    }
    let mut blocks = JointBlocks {
        n: n_out,
        cols: vec![Vec::new(); nj],
        tau: vec![Vec::new(); nj],
        dq: vec![Vec::new(); nj],
        extra: vec![Vec::new(); nj],
    };
    let mut it = bufs.into_iter();
    for i in 0..nj {
        blocks.tau[i] = it.next().expect("torque");
        blocks.dq[i] = it.next().expect("velocity");
        for &k in &model.row_columns[i] {
            blocks.cols[i].push((k, it.next().expect("column")));
        }
        for _ in extra {
            blocks.extra[i].push(it.next().expect("extra column"));
        }
    }
    Ok(blocks)
}

/// Base regressor rows of the active joints for samples `[a, b)`, written into `cols`
/// (per active joint: its `row_columns`, then the layout columns `extra`; `b - a`
/// samples each).
fn regressor_chunk(
    model: &IdentModel,
    traj: &Trajectory,
    a: usize,
    b: usize,
    extra: &[usize],
    cols: &mut [&mut [f64]],
    progress: &dyn crate::progress::Progress,
) {
    let m = &model.model;
    let layout = &model.layout;
    let n = traj.n;
    let nj = model.active.len();
    let mut rws = RegressorWorkspace::<f64>::new(m);
    // The entries needed: (row, layout column) of each active joint's base columns.
    let entries: Vec<(usize, usize)> = (0..nj)
        .flat_map(|i| {
            model.row_columns[i]
                .iter()
                .map(move |&k| (model.rows[i], model.base.independent[k]))
                .chain(extra.iter().map(move |&c| (model.rows[i], c)))
        })
        .collect();
    // Rows of BLOCK samples are computed into `e` (sample-major), then copied into the
    // column buffers one run at a time (writing every column sample by sample would
    // touch a new cache line per value).
    const BLOCK: usize = 256;
    let ne = entries.len();
    let mut e = vec![0.0; ne * BLOCK];
    let mut q = m.neutral();
    let mut v = vec![0.0; m.nv];
    let mut acc = vec![0.0; m.nv];
    let mut theta = vec![0.0; nj];
    let mut t0 = a;
    while t0 < b {
        let t1 = (t0 + BLOCK).min(b);
        for t in t0..t1 {
            for i in 0..nj {
                theta[i] = traj.q[i * n + t];
                v[model.rows[i]] = traj.dq[i * n + t];
                acc[model.rows[i]] = traj.ddq[i * n + t];
            }
            model.fill_q(&theta, &mut q);
            let row = &mut e[(t - t0) * ne..(t - t0 + 1) * ne];
            match &model.compiled {
                Some(c) => {
                    (c.regressor)(&q, &v, &acc, &mut rws.std);
                    entries_from_standard(m, layout, &rws.std, &v, &acc, &entries, row);
                }
                None => regressor_entries_into(
                    m, layout, &mut rws, &q, &v, &acc, GRAVITY, &entries, row,
                ),
            }
        }
        for (k, col) in cols.iter_mut().enumerate() {
            let dst = &mut col[t0 - a..t1 - a];
            for (d, s) in dst.iter_mut().zip(e.iter().skip(k).step_by(ne)) {
                *d = *s;
            }
        }
        progress.inc((t1 - t0) as u64);
        t0 = t1;
    }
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

    #[test]
    fn lanes_are_bitwise_the_scalar_decimation() {
        // Three signals (one lane left empty), two stages: exactly crate::signal::decimate.
        let n = 3001;
        let sig = |k: f64| -> Vec<f64> {
            (0..n)
                .map(|i| (i as f64 * 0.01 * k).sin() + 0.1 * (i as f64 * 0.37 * k).cos() + k)
                .collect()
        };
        let mut xs = vec![sig(1.0), sig(2.3), sig(-0.7)];
        let want: Vec<Vec<f64>> = xs
            .iter()
            .map(|x| {
                let y = crate::signal::decimate(x, 10).unwrap();
                crate::signal::decimate(&y, 3).unwrap()
            })
            .collect();
        let mut ws = Vec::new();
        for q in [10, 3] {
            decimate_lanes(&decimation_filter(q).unwrap(), q, &mut xs, &mut ws).unwrap();
        }
        assert_eq!(xs, want);
        let mut short = vec![vec![1.0; 20]];
        assert!(decimate_lanes(&decimation_filter(10).unwrap(), 10, &mut short, &mut ws).is_err());
    }
}
