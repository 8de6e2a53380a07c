//! Calibration data: one CSV row per posture, FIGAROH's layout. Columns are found by
//! name: for marker `k` (1-based) the measured components `x<k> y<k> z<k> phix<k>
//! phiy<k> phiz<k>` ([m], roll-pitch-yaw [rad] as Pinocchio's `rpy`), and one column
//! per joint of the chain, named as the URDF joint ([rad] or [m]). Other columns are
//! ignored.

use crate::Error;
use figaroh_codegen::model::{JointKind, Model};
use std::path::Path;

/// One posture.
#[derive(Clone, Debug)]
pub struct Posture {
    /// 1-based line in its file.
    pub line: u32,
    /// The configuration (length `model.nq`): chain joints from the file, the others
    /// at the neutral configuration.
    pub q: Vec<f64>,
    /// Per marker, the 6 components `[x y z phix phiy phiz]` (NaN where not measured).
    pub measured: Vec<[f64; 6]>,
}

/// The measured components of a marker, as their CSV columns are named (`x1`, `phiz2`).
pub(crate) const COMPONENTS: [&str; 6] = ["x", "y", "z", "phix", "phiy", "phiz"];

/// Reads `path`: `chain` joints (indices into `model.joints`) and, for each marker,
/// the components its `mask` measures (`masks` empty: no measurement columns). The
/// CSV reading (columns by name, errors naming file, line and column) is
/// [`crate::csv::read_table`]'s.
pub(crate) fn read_postures(
    path: &Path,
    model: &Model,
    chain: &[usize],
    masks: &[[bool; 6]],
) -> Result<Vec<Posture>, Error> {
    let mut names: Vec<String> = chain
        .iter()
        .map(|&j| model.joints[j].name.clone())
        .collect();
    // Column of each measured component, per marker.
    let mut meas_cols: Vec<[Option<usize>; 6]> = Vec::new();
    for (k, mask) in masks.iter().enumerate() {
        let mut m = [None; 6];
        for c in 0..6 {
            if mask[c] {
                m[c] = Some(names.len());
                names.push(format!("{}{}", COMPONENTS[c], k + 1));
            }
        }
        meas_cols.push(m);
    }
    let table = crate::csv::read_table(path, &names)?;
    let neutral = model.neutral();
    let postures = (0..table.lines.len())
        .map(|row| {
            let mut q = neutral.clone();
            for (i, &j) in chain.iter().enumerate() {
                set_coordinate(model, j, table.columns[i][row], &mut q);
            }
            let measured = meas_cols
                .iter()
                .map(|m| m.map(|c| c.map_or(f64::NAN, |c| table.columns[c][row])))
                .collect();
            Posture {
                line: table.lines[row],
                q,
                measured,
            }
        })
        .collect();
    Ok(postures)
}

/// Writes joint `joint`'s coordinate `x` ([rad] or [m]) into the configuration `q`
/// (length `model.nq`): a continuous joint's angle as `[cos, sin]`.
pub(crate) fn set_coordinate(model: &Model, joint: usize, x: f64, q: &mut [f64]) {
    let joint = &model.joints[joint];
    match joint.kind {
        JointKind::RevoluteUnbounded(_) => {
            q[joint.idx_q] = x.cos();
            q[joint.idx_q + 1] = x.sin();
        }
        _ => q[joint.idx_q] = x,
    }
}
