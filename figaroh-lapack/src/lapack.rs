//! LAPACK: `dpotrf`, `dpotrs`, `dgesv`, `dgesdd`, `dgesvd`, `dsyevr`.

use crate::{ch, int, View};
use core::ffi::{c_char, c_int};
use nalgebra::DMatrix;

/// Cholesky factorisation of the symmetric positive-definite matrix in the `uplo`
/// triangle: `A = L L^T` (`L`, written to the lower triangle) or `A = U^T U` (`U`, to
/// the upper). `info = k > 0`: the leading minor of order `k` is not positive.
#[no_mangle]
pub unsafe extern "C" fn dpotrf_(
    uplo: *const c_char,
    n: *const c_int,
    a: *mut f64,
    lda: *const c_int,
    info: *mut c_int,
) {
    unsafe {
        let upper = ch(uplo) == b'U';
        let av = View::new(a, int(n), int(n), int(lda));
        let n = av.rows;
        // Work on L (lower) in both cases; for `U` read and write the transpose.
        let get = |i: usize, j: usize| if upper { av.get(j, i) } else { av.get(i, j) };
        let set = |i: usize, j: usize, x: f64| {
            if upper {
                av.set(j, i, x)
            } else {
                av.set(i, j, x)
            }
        };
        for j in 0..n {
            let mut d = get(j, j);
            for k in 0..j {
                d -= get(j, k) * get(j, k);
            }
            if d.is_nan() || d <= 0.0 {
                *info = j as c_int + 1;
                return;
            }
            let d = d.sqrt();
            set(j, j, d);
            for i in j + 1..n {
                let mut s = get(i, j);
                for k in 0..j {
                    s -= get(i, k) * get(j, k);
                }
                set(i, j, s / d);
            }
        }
        *info = 0;
    }
}

/// Solves `A X = B` with the factor of [`dpotrf_`]; `B` (`n x nrhs`) is overwritten.
#[no_mangle]
pub unsafe extern "C" fn dpotrs_(
    uplo: *const c_char,
    n: *const c_int,
    nrhs: *const c_int,
    a: *const f64,
    lda: *const c_int,
    b: *mut f64,
    ldb: *const c_int,
    info: *mut c_int,
) {
    unsafe {
        let upper = ch(uplo) == b'U';
        let av = View::new(a, int(n), int(n), int(lda));
        let bv = View::new(b, int(n), int(nrhs), int(ldb));
        let n = av.rows;
        let l = |i: usize, j: usize| if upper { av.get(j, i) } else { av.get(i, j) };
        for c in 0..bv.cols {
            // L y = b, then L^T x = y.
            for i in 0..n {
                let mut s = bv.get(i, c);
                for k in 0..i {
                    s -= l(i, k) * bv.get(k, c);
                }
                bv.set(i, c, s / l(i, i));
            }
            for i in (0..n).rev() {
                let mut s = bv.get(i, c);
                for k in i + 1..n {
                    s -= l(k, i) * bv.get(k, c);
                }
                bv.set(i, c, s / l(i, i));
            }
        }
        *info = 0;
    }
}

/// LU factorisation with partial pivoting and solve: `A X = B`. `A` is overwritten by
/// `L` (unit lower) and `U`, `ipiv` gets the 1-based pivot rows, `B` the solution.
/// `info = i > 0`: `U[i, i]` is exactly zero.
#[no_mangle]
pub unsafe extern "C" fn dgesv_(
    n: *const c_int,
    nrhs: *const c_int,
    a: *mut f64,
    lda: *const c_int,
    ipiv: *mut c_int,
    b: *mut f64,
    ldb: *const c_int,
    info: *mut c_int,
) {
    unsafe {
        let av = View::new(a, int(n), int(n), int(lda));
        let bv = View::new(b, int(n), int(nrhs), int(ldb));
        let n = av.rows;
        *info = 0;
        for k in 0..n {
            let p = (k..n)
                .max_by(|&x, &y| av.get(x, k).abs().total_cmp(&av.get(y, k).abs()))
                .unwrap_or(k);
            *ipiv.add(k) = p as c_int + 1;
            if av.get(p, k) == 0.0 {
                if *info == 0 {
                    *info = k as c_int + 1;
                }
                continue;
            }
            if p != k {
                for j in 0..n {
                    let t = av.get(k, j);
                    av.set(k, j, av.get(p, j));
                    av.set(p, j, t);
                }
                for j in 0..bv.cols {
                    let t = bv.get(k, j);
                    bv.set(k, j, bv.get(p, j));
                    bv.set(p, j, t);
                }
            }
            let d = av.get(k, k);
            for i in k + 1..n {
                let f = av.get(i, k) / d;
                av.set(i, k, f);
                for j in k + 1..n {
                    av.set(i, j, av.get(i, j) - f * av.get(k, j));
                }
            }
        }
        if *info != 0 {
            return;
        }
        for c in 0..bv.cols {
            for i in 0..n {
                let mut s = bv.get(i, c);
                for k in 0..i {
                    s -= av.get(i, k) * bv.get(k, c);
                }
                bv.set(i, c, s);
            }
            for i in (0..n).rev() {
                let mut s = bv.get(i, c);
                for k in i + 1..n {
                    s -= av.get(i, k) * bv.get(k, c);
                }
                bv.set(i, c, s / av.get(i, i));
            }
        }
    }
}

/// The SVD of `a` (`m x n`) with singular values in descending order:
/// `(s, U (m x r), Vt (r x n))`, `r = min(m, n)`. Sorted here with `total_cmp`:
/// nalgebra's own sort (`svd`) panics on a NaN, which must not cross the C ABI.
fn svd_sorted(a: DMatrix<f64>) -> (Vec<f64>, DMatrix<f64>, DMatrix<f64>) {
    let (m, n) = a.shape();
    let r = m.min(n);
    let svd = a.svd_unordered(true, true);
    let (u, vt) = (svd.u.expect("u requested"), svd.v_t.expect("v_t requested"));
    let mut order: Vec<usize> = (0..r).collect();
    order.sort_by(|&x, &y| svd.singular_values[y].total_cmp(&svd.singular_values[x]));
    let s = order.iter().map(|&k| svd.singular_values[k]).collect();
    let us = DMatrix::from_fn(m, r, |i, j| u[(i, order[j])]);
    let vts = DMatrix::from_fn(r, n, |i, j| vt[(order[i], j)]);
    (s, us, vts)
}

/// Shared body of `dgesdd` / `dgesvd` for `job` `S`, `N`, or `A` on a square matrix.
unsafe fn svd_common(
    job_u: u8,
    job_vt: u8,
    m: c_int,
    n: c_int,
    a: *mut f64,
    lda: c_int,
    s: *mut f64,
    u: *mut f64,
    ldu: c_int,
    vt: *mut f64,
    ldvt: c_int,
    work: *mut f64,
    lwork: c_int,
    info: *mut c_int,
) {
    unsafe {
        let ok = |j: u8| j == b'S' || j == b'N' || (j == b'A' && m == n);
        if !ok(job_u) {
            *info = -1;
            return;
        }
        if !ok(job_vt) {
            *info = -2;
            return;
        }
        if lwork == -1 {
            *work = 1.0;
            *info = 0;
            return;
        }
        let av = View::new(a, m, n, lda);
        let r = av.rows.min(av.cols);
        let (sv, um, vtm) = svd_sorted(av.to_matrix());
        for (k, x) in sv.iter().enumerate() {
            *s.add(k) = *x;
        }
        if job_u != b'N' {
            View::new(u, m, r as c_int, ldu).store(&um);
        }
        if job_vt != b'N' {
            View::new(vt, r as c_int, n, ldvt).store(&vtm);
        }
        *info = 0;
    }
}

/// Singular value decomposition (divide and conquer in LAPACK; here nalgebra's).
#[no_mangle]
pub unsafe extern "C" fn dgesdd_(
    jobz: *const c_char,
    m: *const c_int,
    n: *const c_int,
    a: *mut f64,
    lda: *const c_int,
    s: *mut f64,
    u: *mut f64,
    ldu: *const c_int,
    vt: *mut f64,
    ldvt: *const c_int,
    work: *mut f64,
    lwork: *const c_int,
    _iwork: *mut c_int,
    info: *mut c_int,
) {
    unsafe {
        let j = ch(jobz);
        svd_common(
            j,
            j,
            int(m),
            int(n),
            a,
            int(lda),
            s,
            u,
            int(ldu),
            vt,
            int(ldvt),
            work,
            int(lwork),
            info,
        );
    }
}

/// Singular value decomposition (QR iteration in LAPACK; here nalgebra's).
#[no_mangle]
pub unsafe extern "C" fn dgesvd_(
    jobu: *const c_char,
    jobvt: *const c_char,
    m: *const c_int,
    n: *const c_int,
    a: *mut f64,
    lda: *const c_int,
    s: *mut f64,
    u: *mut f64,
    ldu: *const c_int,
    vt: *mut f64,
    ldvt: *const c_int,
    work: *mut f64,
    lwork: *const c_int,
    info: *mut c_int,
) {
    unsafe {
        svd_common(
            ch(jobu),
            ch(jobvt),
            int(m),
            int(n),
            a,
            int(lda),
            s,
            u,
            int(ldu),
            vt,
            int(ldvt),
            work,
            int(lwork),
            info,
        );
    }
}

/// All eigenvalues (ascending, into `w`) and, for `jobz = 'V'`, the orthonormal
/// eigenvectors (columns of `z`) of the symmetric matrix in the `uplo` triangle.
/// Only `range = 'A'` is supported (`info = -2` otherwise).
#[no_mangle]
pub unsafe extern "C" fn dsyevr_(
    jobz: *const c_char,
    range: *const c_char,
    uplo: *const c_char,
    n: *const c_int,
    a: *mut f64,
    lda: *const c_int,
    _vl: *const f64,
    _vu: *const f64,
    _il: *const c_int,
    _iu: *const c_int,
    _abstol: *const f64,
    m: *mut c_int,
    w: *mut f64,
    z: *mut f64,
    ldz: *const c_int,
    isuppz: *mut c_int,
    work: *mut f64,
    lwork: *const c_int,
    iwork: *mut c_int,
    liwork: *const c_int,
    info: *mut c_int,
) {
    unsafe {
        let vectors = ch(jobz) == b'V';
        if ch(range) != b'A' {
            *info = -2;
            return;
        }
        let nn = int(n).max(0);
        if int(lwork) == -1 || int(liwork) == -1 {
            *work = (26 * nn).max(1) as f64;
            *iwork = (10 * nn).max(1);
            *info = 0;
            return;
        }
        let upper = ch(uplo) == b'U';
        let av = View::new(a, nn, nn, int(lda));
        let k = av.rows;
        let sym = DMatrix::from_fn(k, k, |i, j| {
            let (r, c) = if (i <= j) == upper { (i, j) } else { (j, i) };
            av.get(r, c)
        });
        let eig = sym.symmetric_eigen();
        let mut order: Vec<usize> = (0..k).collect();
        order.sort_by(|&x, &y| eig.eigenvalues[x].total_cmp(&eig.eigenvalues[y]));
        for (i, &o) in order.iter().enumerate() {
            *w.add(i) = eig.eigenvalues[o];
        }
        *m = k as c_int;
        if vectors {
            let zv = View::new(z, nn, nn, int(ldz));
            for (j, &o) in order.iter().enumerate() {
                for i in 0..k {
                    zv.set(i, j, eig.eigenvectors[(i, o)]);
                }
                *isuppz.add(2 * j) = 1;
                *isuppz.add(2 * j + 1) = nn;
            }
        }
        *info = 0;
    }
}
