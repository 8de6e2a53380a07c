//! clarabel's packing of a symmetric matrix into a vector (`PSDTriangleConeT`): the
//! upper triangle, column by column, off-diagonal entries multiplied by `sqrt 2`.
//!
//! For an `n x n` symmetric `X` the packed vector has `n (n + 1) / 2` entries
//! `[X00, s X01, X11, s X02, s X12, X22, ...]` (`s = sqrt 2`), so that the Euclidean
//! inner product of two packed vectors is the trace inner product `tr(X Y)` of the
//! matrices — the property that makes the cone self-dual in this representation. Every
//! use of the PSD cone in this crate goes through this module.

use nalgebra::DMatrix;

/// Length of the packed vector of an `n x n` matrix.
pub(crate) fn packed_len(n: usize) -> usize {
    n * (n + 1) / 2
}

/// Position of entry `(i, j)` (either order) of an `n x n` matrix in its packed vector.
pub(crate) fn packed_index(i: usize, j: usize) -> usize {
    let (i, j) = if i <= j { (i, j) } else { (j, i) };
    j * (j + 1) / 2 + i
}

/// The factor entry `(i, j)` is multiplied by when packed: 1 on the diagonal,
/// `sqrt 2` off it.
pub(crate) fn packed_scale(i: usize, j: usize) -> f64 {
    if i == j {
        1.0
    } else {
        std::f64::consts::SQRT_2
    }
}

/// The symmetric `n x n` matrix of a packed vector.
pub(crate) fn unpack(v: &[f64], n: usize) -> DMatrix<f64> {
    assert_eq!(v.len(), packed_len(n), "unpack: wrong packed length");
    let mut x = DMatrix::zeros(n, n);
    for j in 0..n {
        for i in 0..=j {
            let e = v[packed_index(i, j)] / packed_scale(i, j);
            x[(i, j)] = e;
            x[(j, i)] = e;
        }
    }
    x
}

#[cfg(test)]
mod tests {
    use super::*;
    use clarabel::algebra::CscMatrix;
    use clarabel::solver::{
        DefaultSettings, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
    };

    /// Packs the upper triangle of the square matrix `x` (its lower triangle is not read).
    fn pack(x: &DMatrix<f64>) -> Vec<f64> {
        let n = x.nrows();
        assert_eq!(x.ncols(), n, "pack: the matrix must be square");
        let mut v = vec![0.0; packed_len(n)];
        for j in 0..n {
            for i in 0..=j {
                v[packed_index(i, j)] = packed_scale(i, j) * x[(i, j)];
            }
        }
        v
    }

    fn sym(n: usize, seed: u64) -> DMatrix<f64> {
        let mut rng = figaroh_codegen::sampling::Rng::new(seed);
        let a = DMatrix::from_fn(n, n, |_, _| rng.normal());
        &a + a.transpose()
    }

    #[test]
    fn layout_is_upper_triangle_column_wise() {
        // The order clarabel documents: (0,0) (0,1) (1,1) (0,2) (1,2) (2,2) (0,3) ...
        let order: Vec<(usize, usize)> =
            (0..4).flat_map(|j| (0..=j).map(move |i| (i, j))).collect();
        for (k, &(i, j)) in order.iter().enumerate() {
            assert_eq!(packed_index(i, j), k);
            assert_eq!(packed_index(j, i), k);
        }
        assert_eq!(packed_len(4), 10);
    }

    #[test]
    fn inner_product_is_trace_and_round_trip() {
        for n in 1..6 {
            let (x, y) = (sym(n, 3 + n as u64), sym(n, 40 + n as u64));
            let (px, py) = (pack(&x), pack(&y));
            let dot: f64 = px.iter().zip(&py).map(|(a, b)| a * b).sum();
            let tr = (&x * &y).trace();
            assert!((dot - tr).abs() < 1e-12 * (1.0 + tr.abs()), "n={n}");
            assert!((unpack(&px, n) - &x).norm() < 1e-14);
        }
    }

    /// clarabel, given a packed slack, enforces that the unpacked matrix is PSD:
    /// `min tr(C X)` over `X >= 0`, `tr X = 1` is the smallest eigenvalue of `C`, and
    /// `X` is the projector on its eigenvector. `C = [[2, 1, 0], [1, 2, 0], [0, 0, 3]]`
    /// has eigenvalues 1, 3, 3 (by hand: the 2x2 block has 2 -+ 1), eigenvector of 1:
    /// `(1, -1, 0) / sqrt 2`, so `X = [[.5, -.5, 0], [-.5, .5, 0], [0, 0, 0]]`.
    #[test]
    fn clarabel_psd_cone_with_this_packing() {
        let n = 3;
        let c = DMatrix::from_row_slice(3, 3, &[2.0, 1.0, 0.0, 1.0, 2.0, 0.0, 0.0, 0.0, 3.0]);
        let nv = packed_len(n);
        // Variables: the packed X itself; cost tr(C X) = pack(C) . pack(X).
        let q = pack(&c);
        let p = CscMatrix::<f64>::zeros((nv, nv));
        // s = b - A x: rows 0..nv give s = x (PSD cone); last row: tr X = 1 (zero cone).
        let mut a = DMatrix::<f64>::zeros(nv + 1, nv);
        for k in 0..nv {
            a[(k, k)] = -1.0;
        }
        let eye = pack(&DMatrix::identity(n, n));
        for k in 0..nv {
            a[(nv, k)] = eye[k];
        }
        let mut b = vec![0.0; nv];
        b.push(1.0);
        let a = dense_to_csc(&a);
        let cones = [
            SupportedConeT::PSDTriangleConeT(n),
            SupportedConeT::ZeroConeT(1),
        ];
        let settings = DefaultSettings {
            verbose: false,
            ..DefaultSettings::default()
        };
        #[cfg(feature = "lapack")]
        figaroh_lapack::ensure_linked();
        let mut s = DefaultSolver::new(&p, &q, &a, &b, &cones, settings).unwrap();
        s.solve();
        assert_eq!(s.solution.status, SolverStatus::Solved);
        assert!((s.solution.obj_val - 1.0).abs() < 1e-7);
        let x = unpack(&s.solution.x, n);
        let want = DMatrix::from_row_slice(3, 3, &[0.5, -0.5, 0.0, -0.5, 0.5, 0.0, 0.0, 0.0, 0.0]);
        assert!((x - want).norm() < 1e-6);
    }

    fn dense_to_csc(a: &DMatrix<f64>) -> CscMatrix<f64> {
        super::super::problem::csc(a)
    }
}
