//! Total least squares with a known payload: base parameters and drive gains from two
//! experiments, without and with a known mass on a known body (Gautier & Briot's
//! global identification of drive gains; FIGAROH's `build_total_regressor_current`).
//!
//! With motor signals `y` (currents) instead of torques, `tau_j = K_j y_j` with unknown
//! drive gains `K_j`: the model `W phi = K y` is homogeneous, and only the known
//! payload mass fixes its scale. Rows of both experiments are stacked (unloaded first,
//! each joint-major) into
//!
//! ```text
//!     A = [ -W_u   Y_u    0     0   ]     x = [ phi ; K ; phi_p ; m ]
//!         [ -W_l   Y_l  -W_p  -w_m  ]
//! ```
//!
//! where `Y` has one column per joint holding that joint's signal in its own rows (zero
//! elsewhere), `W_p` are the loaded experiment's regressor columns of the payload's
//! unknown parameters (first moments, inertia: an increment on the loaded body's
//! standard parameters) and `w_m` its mass column. `x` is the right singular vector of
//! the smallest singular value of `A` (the direction minimising `||A x|| / ||x||`),
//! scaled so that its last entry, the payload mass, equals the known mass. Columns are
//! not scaled by [`TlsProblem::new`] (as FIGAROH): the result then depends on the units
//! of the columns; [`TlsProblem::equilibrated`] scales them to unit norm.

use super::qr::TriAccumulator;
use super::{check_finite, JointRows, SolveError};
use nalgebra::{DMatrix, DVector};

/// The two experiments of a drive-gain identification.
#[derive(Debug, Clone, Copy)]
pub struct TlsInput<'a> {
    /// Base regressor of the experiment without payload (joint-major rows).
    pub w_unloaded: &'a DMatrix<f64>,
    /// Its measured motor signal (e.g. currents), same rows.
    pub y_unloaded: &'a DVector<f64>,
    /// Its row layout.
    pub rows_unloaded: &'a JointRows,
    /// Base regressor of the experiment with the payload (same base columns).
    pub w_loaded: &'a DMatrix<f64>,
    /// Its measured motor signal.
    pub y_loaded: &'a DVector<f64>,
    /// Its row layout (same number of joints).
    pub rows_loaded: &'a JointRows,
    /// Loaded experiment: regressor columns of the payload's unknown parameters (e.g.
    /// the loaded body's `Ixx..Izz, mx, my, mz` columns of the full regressor); may
    /// have no column.
    pub payload: &'a DMatrix<f64>,
    /// Loaded experiment: the regressor column of the loaded body's mass.
    pub mass_column: &'a DVector<f64>,
    /// The known payload mass (kg, > 0).
    pub mass: f64,
}

/// The outcome of a TLS solve.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TlsStatus {
    /// The smallest singular value is isolated (the second smallest is above the rank
    /// tolerance): the solution is unique and scaled by the known mass.
    Solved,
    /// At least two singular values are below the rank tolerance
    /// (`max(rows, cols) * eps * s_max`): the solution is not unique (e.g. a payload
    /// parameter that the loaded trajectory does not excite); the results are NaN.
    NotUnique,
    /// The mass entry of the singular vector is (numerically) zero, so the known mass
    /// cannot fix the scale; the results are NaN.
    MassNotObservable,
}

/// A TLS problem, compressed to the triangular factor of `A`.
#[derive(Debug, Clone)]
pub struct TlsProblem {
    r: DMatrix<f64>,
    /// The unknowns' scales: column `k` of `A` was divided by `scale[k]` (ones unless
    /// [`TlsProblem::equilibrated`]).
    scale: DVector<f64>,
    n_base: usize,
    n_joints: usize,
    n_payload: usize,
    mass: f64,
    n_rows: usize,
}

/// A TLS solution.
#[derive(Debug, Clone)]
pub struct TlsSolution {
    /// The outcome.
    pub status: TlsStatus,
    /// Base parameters (the columns of `W`).
    pub phi: DVector<f64>,
    /// Drive gains, one per joint: `tau_j = gains[j] * y_j`.
    pub gains: DVector<f64>,
    /// The payload's unknown parameters (the columns of `payload`).
    pub payload: DVector<f64>,
    /// The payload mass (the known one).
    pub mass: f64,
    /// Singular values of `A`, largest first.
    pub singular_values: DVector<f64>,
    /// `||A x||` for the returned (scaled) `x`: the torque-equation residual norm.
    pub residual_norm: f64,
}

impl TlsProblem {
    /// Checks the shapes and compresses `A` (one pass over the data).
    ///
    /// Errors: a regressor, signal or payload whose rows do not match its layout, the
    /// two regressors with different columns, layouts with different numbers of joints,
    /// no base column, fewer rows than unknowns, a non-finite entry, a mass that is not
    /// finite and positive.
    pub fn new(input: &TlsInput<'_>) -> Result<Self, SolveError> {
        let i = input;
        let nb = i.w_unloaded.ncols();
        if nb == 0 {
            return Err(SolveError::NoColumns { what: "w_unloaded" });
        }
        if i.w_loaded.ncols() != nb {
            return Err(SolveError::ColumnMismatch {
                what: "w_loaded",
                expected: nb,
                found: i.w_loaded.ncols(),
            });
        }
        let nj = i.rows_unloaded.n_joints();
        if i.rows_loaded.n_joints() != nj {
            return Err(SolveError::RowMismatch {
                what: "rows_loaded (joints)",
                expected: nj,
                found: i.rows_loaded.n_joints(),
            });
        }
        let mu = i.rows_unloaded.n_rows();
        let ml = i.rows_loaded.n_rows();
        let checks: [(&'static str, usize, usize); 6] = [
            ("w_unloaded", mu, i.w_unloaded.nrows()),
            ("y_unloaded", mu, i.y_unloaded.len()),
            ("w_loaded", ml, i.w_loaded.nrows()),
            ("y_loaded", ml, i.y_loaded.len()),
            ("payload", ml, i.payload.nrows()),
            ("mass_column", ml, i.mass_column.len()),
        ];
        for (what, expected, found) in checks {
            if expected != found {
                return Err(SolveError::RowMismatch {
                    what,
                    expected,
                    found,
                });
            }
        }
        if !(i.mass.is_finite() && i.mass > 0.0) {
            return Err(SolveError::BadOption {
                what: "mass",
                value: i.mass,
                expected: "a finite positive mass",
            });
        }
        let k = i.payload.ncols();
        let nc = nb + nj + k + 1;
        if mu + ml < nc {
            return Err(SolveError::TooFewRows {
                what: "the two experiments",
                rows: mu + ml,
                cols: nc,
            });
        }
        check_finite("w_unloaded", i.w_unloaded.as_slice(), mu)?;
        check_finite("y_unloaded", i.y_unloaded.as_slice(), mu)?;
        check_finite("w_loaded", i.w_loaded.as_slice(), ml)?;
        check_finite("y_loaded", i.y_loaded.as_slice(), ml)?;
        check_finite("payload", i.payload.as_slice(), ml)?;
        check_finite("mass_column", i.mass_column.as_slice(), ml)?;

        let mut acc = TriAccumulator::new(nc);
        for loaded in [false, true] {
            let (w, y, rows) = if loaded {
                (i.w_loaded, i.y_loaded, i.rows_loaded)
            } else {
                (i.w_unloaded, i.y_unloaded, i.rows_unloaded)
            };
            let m = rows.n_rows();
            let (wd, yd, pd, cd) = (
                w.as_slice(),
                y.as_slice(),
                i.payload.as_slice(),
                i.mass_column.as_slice(),
            );
            for j in 0..nj {
                let range = rows.range(j);
                acc.push_rows(range.len(), |col, row0, out| {
                    let s = range.start + row0;
                    let len = out.len();
                    if col < nb {
                        for (o, v) in out.iter_mut().zip(&wd[col * m + s..col * m + s + len]) {
                            *o = -v;
                        }
                    } else if col < nb + nj {
                        if col - nb == j {
                            out.copy_from_slice(&yd[s..s + len]);
                        } else {
                            out.fill(0.0);
                        }
                    } else if !loaded {
                        out.fill(0.0);
                    } else if col < nb + nj + k {
                        let c = col - nb - nj;
                        for (o, v) in out.iter_mut().zip(&pd[c * m + s..c * m + s + len]) {
                            *o = -v;
                        }
                    } else {
                        for (o, v) in out.iter_mut().zip(&cd[s..s + len]) {
                            *o = -v;
                        }
                    }
                });
            }
        }
        Ok(TlsProblem {
            r: acc.finish(),
            scale: DVector::from_element(nc, 1.0),
            n_base: nb,
            n_joints: nj,
            n_payload: k,
            mass: i.mass,
            n_rows: mu + ml,
        })
    }

    /// The problem with the columns of `A` scaled to unit norm (`A' = A S^-1`, the
    /// unknowns `x' = S x`; [`TlsProblem::solve`] gives `x`). The TLS answer depends on
    /// the columns' units (FIGAROH does not scale): equilibrated, a current in A and a
    /// torque in N m weigh alike. The column norms of `A` are those of its compressed
    /// factor `R` (`A = Q R`, `Q` orthonormal), so no pass over the data is needed.
    pub fn equilibrated(mut self) -> Self {
        for k in 0..self.r.ncols() {
            let s = self.r.column(k).norm().max(f64::MIN_POSITIVE);
            self.r.column_mut(k).unscale_mut(s);
            self.scale[k] *= s;
        }
        self
    }

    /// The TLS solution scaled by the known mass.
    pub fn solve(&self) -> TlsSolution {
        let nc = self.r.ncols();
        // Unordered, then sorted with `total_cmp`: nalgebra's sort panics on a NaN.
        let svd = self.r.clone().svd_unordered(false, true);
        let v_t = svd.v_t.expect("V^T was requested");
        let mut order: Vec<usize> = (0..nc).collect();
        order.sort_by(|&a, &b| svd.singular_values[b].total_cmp(&svd.singular_values[a]));
        let sv = DVector::from_iterator(nc, order.iter().map(|&i| svd.singular_values[i]));
        let s_max = sv[0];
        let tol = self.n_rows.max(nc) as f64 * f64::EPSILON * s_max;
        let v = v_t.row(order[nc - 1]).transpose();
        let nan = |n| DVector::from_element(n, f64::NAN);
        let mut status = TlsStatus::Solved;
        if nc >= 2 && sv[nc - 2] <= tol {
            status = TlsStatus::NotUnique;
        } else if v[nc - 1].abs() <= 1e-12 {
            status = TlsStatus::MassNotObservable;
        }
        if status != TlsStatus::Solved {
            return TlsSolution {
                status,
                phi: nan(self.n_base),
                gains: nan(self.n_joints),
                payload: nan(self.n_payload),
                mass: f64::NAN,
                singular_values: sv,
                residual_norm: f64::NAN,
            };
        }
        // x' = v scaled so that the mass unknown x'_last / scale_last is the mass.
        let xs = &v * (self.mass * self.scale[nc - 1] / v[nc - 1]);
        let x = xs.component_div(&self.scale);
        let (nb, nj, k) = (self.n_base, self.n_joints, self.n_payload);
        TlsSolution {
            status,
            phi: x.rows(0, nb).into_owned(),
            gains: x.rows(nb, nj).into_owned(),
            payload: x.rows(nb + nj, k).into_owned(),
            mass: self.mass,
            residual_norm: (&self.r * &xs).norm(),
            singular_values: sv,
        }
    }
}
