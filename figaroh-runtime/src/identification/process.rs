//! From CSV columns to joint trajectories: units, transmission, offsets, zero-phase
//! low-pass filtering of the positions, numerical differentiation, trimming.
//!
//! Every signal is trimmed by the same samples at both ends, so positions, velocities,
//! accelerations and torques stay aligned sample for sample (FIGAROH 1.0.2's TX40
//! example trims the torques at both ends and the positions at one end only, a 4 ms
//! lag).

use super::config::Differentiation;
use super::config::{AngleUnit, DataSpec, EffortKind, IdentificationConfig, Side};
use super::model::IdentModel;
use crate::csv::{parse_columns, read_columns};
use crate::signal::{
    butterworth_lowpass, common_step, filtfilt_into, five_point, gradient, gradient_nonuniform,
    medfilt, Stencil,
};
use crate::Error;
use nalgebra::{DMatrix, DVector};
use std::path::Path;

/// The fraction of its peak the zero-phase filter's impulse response has fallen below
/// after the default trim ([`default_trim`]).
pub(crate) const TRIM_FRACTION: f64 = 1e-9;

/// The default `processing.trim`: the samples at each end that the edge transients of
/// the processing reach, for the filter actually applied (order, cut-off, sample
/// period): [`Sos::zero_phase_settling`](crate::signal::Sos::zero_phase_settling) at
/// [`TRIM_FRACTION`], plus half the median kernel (the median filter's zero-padded
/// edges are the first error the low-pass spreads). 211 samples for the order-4
/// 20 Hz low-pass at 500 Hz, 422 for the TX40's 100 Hz at 5 kHz (5 x the order, the
/// earlier default, is 20: there the transient is still ~1e-3 of its size at the
/// end). Why 1e-9 and not 1e-6 (142 and 282 samples): the accelerations are the
/// positions differentiated twice, which multiplies what is left of a transient by
/// about `(2 pi fc)^2` (1.6e4 at 20 Hz); at 1e-6 the noise-free known-truth records of
/// `tests/fixtures/identification_truth` still gave base parameters off by 1e-5
/// relative (2e-9 absolute), at 1e-9 by under 1e-6. The cost is 0.6% of a 45 000-sample
/// record. A filter that cannot be designed gives `5 * filter_order` (the design error
/// is reported when a record is processed).
pub(crate) fn default_trim(
    filter_order: usize,
    median_kernel: usize,
    cutoff_hz: f64,
    ts: f64,
) -> usize {
    match butterworth_lowpass(filter_order, cutoff_hz, 1.0 / ts) {
        Ok(sos) => median_kernel / 2 + sos.zero_phase_settling(TRIM_FRACTION),
        Err(_) => 5 * filter_order,
    }
}

/// Aligned joint signals after processing, column-major: the filtered positions and
/// the torques of every sample (and the filtered velocities when the record has them);
/// the velocities and accelerations are derived from them where the regressor needs
/// them ([`Trajectory::kinematics`]), so a record costs 2 doubles per joint and sample
/// (3 with measured velocities), not 4. The trim is an offset: the kept samples are
/// `start .. start + n` of the processed ones (the derivatives near the kept ends read
/// the samples just outside, as when they were computed over the whole record).
#[derive(Clone, Debug, Default)]
pub(crate) struct Trajectory {
    /// Samples per joint (after the trim).
    pub n: usize,
    /// Samples per joint before the trim (of `q`, `dq` and `tau`).
    len: usize,
    /// The first sample kept.
    start: usize,
    /// Joint positions.
    q: Vec<f64>,
    /// Measured joint velocities, filtered as the positions.
    dq: Option<Vec<f64>>,
    /// Joint torques.
    tau: Vec<f64>,
    /// How the velocities (unless measured) and the accelerations are derived; `None`
    /// for static postures (both zero).
    derivation: Option<Derivation>,
}

/// `processing.differentiation`, with what it needs.
#[derive(Clone, Debug)]
enum Derivation {
    FivePoint(f64),
    Gradient(f64),
    /// The record's time stamps (one per processed sample) and their common step, if
    /// they have one.
    Timestamps(Vec<f64>, Option<f64>),
}

impl Trajectory {
    /// Number of joints.
    pub(crate) fn n_joints(&self) -> usize {
        self.q.len().checked_div(self.len).unwrap_or(0)
    }

    /// The kept positions of joint `j`.
    pub(crate) fn positions(&self, j: usize) -> &[f64] {
        &self.q[j * self.len + self.start..][..self.n]
    }

    /// The kept torques of joint `j`.
    pub(crate) fn torques(&self, j: usize) -> &[f64] {
        &self.tau[j * self.len + self.start..][..self.n]
    }

    /// Per joint: whether its kept positions span at most `tol` (it never moves).
    pub(crate) fn still_joints(&self, tol: f64) -> Vec<bool> {
        (0..self.n_joints())
            .map(|j| {
                let (lo, hi) = self
                    .positions(j)
                    .iter()
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                        (a.min(x), b.max(x))
                    });
                hi - lo <= tol
            })
            .collect()
    }

    /// Velocities and accelerations of joint `j` at the kept samples `a .. b`, into
    /// `dq` and `ddq` (`b - a` values each), bitwise those the whole-record
    /// derivatives give; `scratch` holds the velocities around the block.
    pub(crate) fn kinematics(
        &self,
        j: usize,
        [a, b]: [usize; 2],
        dq: &mut [f64],
        ddq: &mut [f64],
        scratch: &mut Vec<f64>,
    ) {
        let stencil = match &self.derivation {
            None => {
                dq.fill(0.0);
                ddq.fill(0.0);
                return;
            }
            Some(Derivation::FivePoint(dt)) => Stencil::FivePoint(*dt),
            Some(Derivation::Gradient(dt)) => Stencil::Gradient(*dt),
            Some(Derivation::Timestamps(t, step)) => Stencil::Timestamps(t, *step),
        };
        let len = self.len;
        let (ga, gb) = (self.start + a, self.start + b);
        let lo = ga.saturating_sub(Stencil::REACH);
        let hi = (gb + Stencil::REACH).min(len);
        let q = &self.q[j * len..(j + 1) * len];
        scratch.clear();
        match &self.dq {
            Some(v) => scratch.extend_from_slice(&v[j * len + lo..j * len + hi]),
            None => scratch.extend((lo..hi).map(|i| stencil.at(q, 0, len, i))),
        }
        for i in ga..gb {
            dq[i - ga] = scratch[i - lo];
            ddq[i - ga] = stencil.at(scratch, lo, len, i);
        }
    }
}

/// The sampling period `ts` against the record's time column, when the positions file
/// has one (a header `t`, `time` or `timestamp`, read as seconds): the median period of
/// the rows used must be within 5% of `ts`, else an error with both rates (FIGAROH's
/// TIAGo example says 5000 Hz for a 100 Hz record, and the fit silently degrades).
/// Returns the time column of the rows used, if there is one.
fn check_time_column(
    cfg: &IdentificationConfig,
    pos_path: &std::path::Path,
    text: &str,
    rows: Option<[usize; 2]>,
) -> Result<Option<Vec<f64>>, Error> {
    let header = text
        .lines()
        .next()
        .unwrap_or("")
        .trim_start_matches('\u{feff}');
    let Some(name) = header
        .split(',')
        .map(|h| h.trim().trim_matches('"'))
        .find(|h| ["t", "time", "timestamp"].contains(&h.to_ascii_lowercase().as_str()))
    else {
        return Ok(None);
    };
    let t = parse_columns(pos_path, text, &[name.to_string()])?.remove(0);
    let (a, b) = match rows {
        Some([a, b]) => (a, b.min(t.len())),
        None => (0, t.len()),
    };
    let mut dt: Vec<f64> = t[a..b].windows(2).map(|w| w[1] - w[0]).collect();
    if dt.is_empty() {
        return Ok(Some(t[a..b].to_vec()));
    }
    dt.sort_by(f64::total_cmp);
    let median = dt[dt.len() / 2];
    if !(median > 0.0 && (median / cfg.ts - 1.0).abs() <= 0.05) {
        return Err(Error::in_file(
            &cfg.path,
            format!(
                "identification.processing_params.ts is {} s ({:.6} Hz) but the record's time \
                 column `{name}` ({}) has a median period of {median} s ({:.6} Hz): set ts to \
                 the record's period (the filter and the derivatives depend on it)",
                cfg.ts,
                1.0 / cfg.ts,
                pos_path.display(),
                1.0 / median
            ),
        ));
    }
    Ok(Some(t[a..b].to_vec()))
}

/// Reads and processes one record (`spec`) of the project `cfg`.
pub(crate) fn load_trajectory(
    cfg: &IdentificationConfig,
    model: &IdentModel,
    spec: &DataSpec,
) -> Result<Trajectory, Error> {
    let pos_path = cfg.resolve(&spec.positions.file);
    let eff_path = cfg.resolve(&spec.efforts.file);
    // The positions file is read once: its columns and, if it has one, its time column.
    let pos_text = std::fs::read_to_string(&pos_path)
        .map_err(|e| Error::in_file(&pos_path, format!("cannot read: {e}")))?;
    let mut q = parse_columns(&pos_path, &pos_text, &spec.positions.columns)?;
    let times = check_time_column(cfg, &pos_path, &pos_text, spec.rows)?;
    // The text is freed before the efforts are read (a long record's text is larger
    // than its columns).
    drop(pos_text);
    let mut e = read_columns(&eff_path, &spec.efforts.columns)?;
    let mut v = match &spec.velocities {
        Some(vs) => Some((
            cfg.resolve(&vs.file),
            read_columns(&cfg.resolve(&vs.file), &vs.columns)?,
        )),
        None => None,
    };
    let len = q[0].len();
    if cfg.processing.differentiation == Differentiation::Timestamps && times.is_none() {
        return Err(Error::in_file(
            &cfg.path,
            format!(
                "identification.processing.differentiation is timestamps but {} has no time \
                 column (a header `t`, `time` or `timestamp`)",
                pos_path.display()
            ),
        ));
    }
    // With `rows`, every file gives the same rows [a, b) (files of other lengths are
    // fine when each has them); without, the files must be aligned.
    if let Some([a, b]) = spec.rows {
        let short = std::iter::once((&eff_path, e[0].len()))
            .chain(v.as_ref().map(|(p, vv)| (p, vv[0].len())))
            .find(|(_, l)| *l < b);
        if let Some((p, l)) = short {
            return Err(Error::in_file(
                p,
                format!("has {l} samples; identification.data.rows asks for [{a}, {b})"),
            ));
        }
    } else if e[0].len() != len {
        return Err(Error::in_file(
            &eff_path,
            format!(
                "has {} samples but the positions ({}) have {len}: the record must be aligned",
                e[0].len(),
                pos_path.display()
            ),
        ));
    }
    if let (Some((p, vv)), None) = (&v, spec.rows) {
        if vv[0].len() != len {
            return Err(Error::in_file(
                p,
                format!(
                    "has {} samples but the positions ({}) have {len}",
                    vv[0].len(),
                    pos_path.display()
                ),
            ));
        }
    }
    if let Some([a, b]) = spec.rows {
        if b > len {
            return Err(Error::in_file(
                &pos_path,
                format!("has {len} samples; identification.data.rows asks for [{a}, {b})"),
            ));
        }
        let cut = |cols: &mut Vec<Vec<f64>>| {
            for c in cols.iter_mut() {
                *c = c[a..b].to_vec();
            }
        };
        cut(&mut q);
        cut(&mut e);
        if let Some((_, vv)) = &mut v {
            cut(vv);
        }
    }
    let n = q[0].len();
    let nj = q.len();

    // Units.
    if spec.positions.unit == AngleUnit::Deg {
        q.iter_mut().flatten().for_each(|x| *x = x.to_radians());
    }
    if let (Some(vs), Some((_, vv))) = (&spec.velocities, &mut v) {
        if vs.unit == AngleUnit::Deg {
            vv.iter_mut().flatten().for_each(|x| *x = x.to_radians());
        }
    }
    // Transmission: q = K^-1 q_motor, tau = K^T (g . effort).
    let kinv = model
        .k
        .as_ref()
        .map(|k| k.clone().try_inverse().expect("checked invertible"));
    let to_joint = |cols: &mut Vec<Vec<f64>>| {
        let kinv = kinv
            .as_ref()
            .expect("checked: motor-side data has a transmission");
        apply(kinv, cols);
    };
    if spec.positions.side == Side::Motor {
        to_joint(&mut q);
    }
    if let (Some(vs), Some((_, vv))) = (&spec.velocities, &mut v) {
        if vs.side == Side::Motor {
            to_joint(vv);
        }
    }
    if let Some(off) = &spec.positions.offsets {
        for (c, o) in q.iter_mut().zip(off) {
            c.iter_mut().for_each(|x| *x += o);
        }
    }
    match spec.efforts.kind {
        EffortKind::JointTorque => {}
        kind => {
            let k = model
                .k
                .as_ref()
                .expect("checked: motor-side data has a transmission");
            if kind == EffortKind::MotorCurrent {
                if let Some(g) = &cfg.drive_gains {
                    for (c, gi) in e.iter_mut().zip(g) {
                        c.iter_mut().for_each(|x| *x *= gi);
                    }
                }
            }
            apply(&k.transpose(), &mut e);
        }
    }
    if let Some(add) = &spec.efforts.added {
        for (c, a) in e.iter_mut().zip(add) {
            c.iter_mut().for_each(|x| *x += a);
        }
    }

    // Column-major, each column freed once copied (no second copy of the record).
    let flat = |cols: Vec<Vec<f64>>| -> Vec<f64> {
        let mut out = Vec::with_capacity(n * nj);
        for c in cols {
            out.extend_from_slice(&c);
        }
        out
    };
    let mut q = flat(q);
    let tau = flat(e);
    let v = v.map(|(_, vv)| flat(vv));

    if model.static_only {
        // Static postures: no filtering, no derivatives, no trim.
        return Ok(Trajectory {
            n,
            len: n,
            start: 0,
            q,
            dq: None,
            tau,
            derivation: None,
        });
    }

    // Zero-phase low-pass of the positions (and of measured velocities).
    let p = &cfg.processing;
    let sos = butterworth_lowpass(p.filter_order, cfg.cutoff_hz, 1.0 / cfg.ts)
        .map_err(|e| Error::in_file(&cfg.path, e.to_string()))?;
    let lowpass = |x: &mut Vec<f64>, file: &Path| -> Result<(), Error> {
        let mut ws = Vec::new();
        let mut out = vec![0.0; n];
        for (j, col) in x.chunks_exact_mut(n).enumerate() {
            if p.median_kernel > 1 {
                let m = medfilt(col, p.median_kernel)
                    .map_err(|e| Error::in_file(file, e.to_string()))?;
                col.copy_from_slice(&m);
            }
            filtfilt_into(&sos, col, &mut ws, &mut out)
                .map_err(|e| Error::in_file(file, format!("column {}: {e}", j + 1)))?;
            col.copy_from_slice(&out);
        }
        Ok(())
    };
    lowpass(&mut q, &pos_path)?;
    // The derivatives of column `j`, by the whole-signal functions: computed here for
    // their checks and errors only (the sample period, the length, the time stamps, a
    // velocity that overflows); the values are recomputed block by block where they are
    // used ([`Trajectory::kinematics`]), bitwise the same. One column at a time.
    let derive = |x: &[f64], j: usize| {
        match p.differentiation {
            Differentiation::FivePoint => five_point(x, cfg.ts).map_err(|e| e.in_column(j)),
            Differentiation::Gradient => gradient(x, cfg.ts).map_err(|e| e.in_column(j)),
            Differentiation::Timestamps => {
                gradient_nonuniform(x, times.as_deref().expect("checked above"))
            }
        }
        .map_err(|e| Error::in_file(&pos_path, e.to_string()))
    };
    let dq = match v {
        Some(mut vv) => {
            let vpath = cfg.resolve(&spec.velocities.as_ref().expect("velocities given").file);
            lowpass(&mut vv, &vpath)?;
            Some(vv)
        }
        None => None,
    };
    for j in 0..nj {
        match &dq {
            Some(vv) => derive(&vv[j * n..(j + 1) * n], j)?,
            None => derive(&derive(&q[j * n..(j + 1) * n], j)?, j)?,
        };
    }
    if 2 * p.trim >= n {
        return Err(Error::in_file(
            &pos_path,
            format!(
                "has {n} samples; trimming {} at each end (identification.processing.trim{}) leaves none",
                p.trim,
                if p.trim_given { "" } else { ", by default the filter's settling" }
            ),
        ));
    }
    let derivation = match p.differentiation {
        Differentiation::FivePoint => Derivation::FivePoint(cfg.ts),
        Differentiation::Gradient => Derivation::Gradient(cfg.ts),
        Differentiation::Timestamps => {
            let t = times.expect("checked above");
            let step = common_step(&t);
            Derivation::Timestamps(t, step)
        }
    };
    Ok(Trajectory {
        n: n - 2 * p.trim,
        len: n,
        start: p.trim,
        q,
        dq,
        tau,
        derivation: Some(derivation),
    })
}

/// `cols <- M cols` sample by sample (`cols[j][t]`).
fn apply(m: &DMatrix<f64>, cols: &mut [Vec<f64>]) {
    let nj = cols.len();
    let n = cols[0].len();
    let mut x = DVector::zeros(nj);
    let mut y = DVector::zeros(nj);
    for t in 0..n {
        for j in 0..nj {
            x[j] = cols[j][t];
        }
        m.mul_to(&x, &mut y);
        for j in 0..nj {
            cols[j][t] = y[j];
        }
    }
}
