//! Each routine against the identity it must satisfy, on random matrices stored with
//! a leading dimension larger than the row count (as LAPACK allows).

use crate::blas::*;
use crate::lapack::*;
use core::ffi::{c_char, c_int};
use nalgebra::DMatrix;

struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((self.0 >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }
    fn mat(&mut self, r: usize, c: usize) -> DMatrix<f64> {
        DMatrix::from_fn(r, c, |_, _| self.next())
    }
}

/// Column-major storage of `m` with leading dimension `ld >= rows` (padding NaN, so
/// reading it would show).
fn store(m: &DMatrix<f64>, ld: usize) -> Vec<f64> {
    let mut v = vec![f64::NAN; ld * m.ncols().max(1)];
    for j in 0..m.ncols() {
        for i in 0..m.nrows() {
            v[i + j * ld] = m[(i, j)];
        }
    }
    v
}

fn load(v: &[f64], r: usize, c: usize, ld: usize) -> DMatrix<f64> {
    DMatrix::from_fn(r, c, |i, j| v[i + j * ld])
}

fn c(x: u8) -> c_char {
    x as c_char
}

fn close(a: &DMatrix<f64>, b: &DMatrix<f64>, tol: f64) {
    assert_eq!(a.shape(), b.shape());
    let d = (a - b).amax();
    assert!(d < tol, "max diff {d}\n{a}\n{b}");
}

#[test]
fn gemm_all_transposes() {
    let mut g = Lcg(1);
    let (m, n, k) = (4, 3, 5);
    for (ta, tb) in [(b'N', b'N'), (b'T', b'N'), (b'N', b'T'), (b'T', b'T')] {
        let a = if ta == b'N' { g.mat(m, k) } else { g.mat(k, m) };
        let b = if tb == b'N' { g.mat(k, n) } else { g.mat(n, k) };
        let c0 = g.mat(m, n);
        let (lda, ldb, ldc) = (a.nrows() + 2, b.nrows() + 1, m + 3);
        let (av, bv, mut cv) = (store(&a, lda), store(&b, ldb), store(&c0, ldc));
        let (alpha, beta) = (0.7, -1.3);
        unsafe {
            dgemm_(
                &c(ta),
                &c(tb),
                &(m as c_int),
                &(n as c_int),
                &(k as c_int),
                &alpha,
                av.as_ptr(),
                &(lda as c_int),
                bv.as_ptr(),
                &(ldb as c_int),
                &beta,
                cv.as_mut_ptr(),
                &(ldc as c_int),
            );
        }
        let opa = if ta == b'N' { a.clone() } else { a.transpose() };
        let opb = if tb == b'N' { b.clone() } else { b.transpose() };
        close(
            &load(&cv, m, n, ldc),
            &(opa * opb * alpha + c0 * beta),
            1e-13,
        );
    }
    // beta = 0 does not read C (NaN stays out).
    let a = g.mat(2, 2);
    let av = store(&a, 2);
    let mut cv = vec![f64::NAN; 4];
    unsafe {
        dgemm_(
            &c(b'N'),
            &c(b'N'),
            &2,
            &2,
            &2,
            &1.0,
            av.as_ptr(),
            &2,
            av.as_ptr(),
            &2,
            &0.0,
            cv.as_mut_ptr(),
            &2,
        )
    };
    close(&load(&cv, 2, 2, 2), &(&a * &a), 1e-14);
}

#[test]
fn gemv_and_symv() {
    let mut g = Lcg(2);
    let a = g.mat(4, 3);
    let av = store(&a, 6);
    for t in [b'N', b'T'] {
        let (rows, cols) = if t == b'N' { (4, 3) } else { (3, 4) };
        let x = g.mat(cols, 1);
        let y0 = g.mat(rows, 1);
        // Stride 2 for y.
        let mut yv = vec![0.0; 2 * rows];
        for i in 0..rows {
            yv[2 * i] = y0[i];
        }
        unsafe {
            dgemv_(
                &c(t),
                &4,
                &3,
                &2.0,
                av.as_ptr(),
                &6,
                x.as_ptr(),
                &1,
                &0.5,
                yv.as_mut_ptr(),
                &2,
            )
        };
        let opa = if t == b'N' { a.clone() } else { a.transpose() };
        let want = opa * &x * 2.0 + &y0 * 0.5;
        for i in 0..rows {
            assert!((yv[2 * i] - want[i]).abs() < 1e-13);
        }
    }
    let s = {
        let b = g.mat(4, 4);
        &b + b.transpose()
    };
    for uplo in [b'U', b'L'] {
        // Only the uplo triangle is meaningful: poison the other.
        let mut sv = store(&s, 5);
        for j in 0..4 {
            for i in 0..4 {
                if (uplo == b'U' && i > j) || (uplo == b'L' && i < j) {
                    sv[i + 5 * j] = f64::NAN;
                }
            }
        }
        let x = g.mat(4, 1);
        let mut y = vec![0.0; 4];
        unsafe {
            dsymv_(
                &c(uplo),
                &4,
                &1.5,
                sv.as_ptr(),
                &5,
                x.as_ptr(),
                &1,
                &0.0,
                y.as_mut_ptr(),
                &1,
            )
        };
        close(
            &DMatrix::from_column_slice(4, 1, &y),
            &(&s * &x * 1.5),
            1e-13,
        );
    }
}

#[test]
fn syrk_and_syr2k_write_one_triangle() {
    let mut g = Lcg(3);
    for (uplo, t) in [(b'U', b'N'), (b'L', b'N'), (b'U', b'T'), (b'L', b'T')] {
        let a = if t == b'N' { g.mat(4, 3) } else { g.mat(3, 4) };
        let b = if t == b'N' { g.mat(4, 3) } else { g.mat(3, 4) };
        let c0 = g.mat(4, 4);
        let lda = a.nrows() + 1;
        let (av, bv) = (store(&a, lda), store(&b, lda));
        let mut cv = store(&c0, 4);
        let mut cv2 = store(&c0, 4);
        unsafe {
            dsyrk_(
                &c(uplo),
                &c(t),
                &4,
                &3,
                &0.5,
                av.as_ptr(),
                &(lda as c_int),
                &2.0,
                cv.as_mut_ptr(),
                &4,
            );
            dsyr2k_(
                &c(uplo),
                &c(t),
                &4,
                &3,
                &0.5,
                av.as_ptr(),
                &(lda as c_int),
                bv.as_ptr(),
                &(lda as c_int),
                &2.0,
                cv2.as_mut_ptr(),
                &4,
            );
        }
        let (opa, opb) = if t == b'N' {
            (a.clone(), b.clone())
        } else {
            (a.transpose(), b.transpose())
        };
        let want = &opa * opa.transpose() * 0.5 + &c0 * 2.0;
        let want2 = (&opa * opb.transpose() + &opb * opa.transpose()) * 0.5 + &c0 * 2.0;
        let got = load(&cv, 4, 4, 4);
        let got2 = load(&cv2, 4, 4, 4);
        for j in 0..4 {
            for i in 0..4 {
                let in_tri = if uplo == b'U' { i <= j } else { i >= j };
                let (w, w2) = if in_tri {
                    (want[(i, j)], want2[(i, j)])
                } else {
                    (c0[(i, j)], c0[(i, j)])
                };
                assert!(
                    (got[(i, j)] - w).abs() < 1e-13 && (got2[(i, j)] - w2).abs() < 1e-13,
                    "{uplo} {t} ({i},{j})"
                );
            }
        }
    }
}

#[test]
fn cholesky_factor_and_solve() {
    let mut g = Lcg(4);
    let b = g.mat(4, 4);
    let a = &b * b.transpose() + DMatrix::identity(4, 4);
    for uplo in [b'L', b'U'] {
        let mut av = store(&a, 6);
        let mut info = -7;
        unsafe { dpotrf_(&c(uplo), &4, av.as_mut_ptr(), &6, &mut info) };
        assert_eq!(info, 0);
        let f = load(&av, 4, 4, 6);
        let l = if uplo == b'L' {
            f.lower_triangle()
        } else {
            f.upper_triangle().transpose()
        };
        close(&(&l * l.transpose()), &a, 1e-12);
        let rhs = g.mat(4, 2);
        let mut bv = store(&rhs, 5);
        unsafe {
            dpotrs_(
                &c(uplo),
                &4,
                &2,
                av.as_ptr(),
                &6,
                bv.as_mut_ptr(),
                &5,
                &mut info,
            )
        };
        close(&(&a * load(&bv, 4, 2, 5)), &rhs, 1e-12);
    }
    let mut not_pd = store(&(-DMatrix::<f64>::identity(3, 3)), 3);
    let mut info = 0;
    unsafe { dpotrf_(&c(b'U'), &3, not_pd.as_mut_ptr(), &3, &mut info) };
    assert_eq!(info, 1);
}

#[test]
fn lu_solve() {
    let mut g = Lcg(5);
    let a = g.mat(5, 5);
    let rhs = g.mat(5, 2);
    let mut av = store(&a, 5);
    let mut bv = store(&rhs, 7);
    let mut ipiv = [0 as c_int; 5];
    let mut info = -1;
    unsafe {
        dgesv_(
            &5,
            &2,
            av.as_mut_ptr(),
            &5,
            ipiv.as_mut_ptr(),
            bv.as_mut_ptr(),
            &7,
            &mut info,
        )
    };
    assert_eq!(info, 0);
    close(&(&a * load(&bv, 5, 2, 7)), &rhs, 1e-11);
    assert!(ipiv.iter().all(|&p| (1..=5).contains(&p)));
}

#[test]
fn svd_is_sorted_and_reconstructs() {
    let mut g = Lcg(6);
    for (m, n) in [(4, 4), (5, 3), (3, 5)] {
        let a = g.mat(m, n);
        let r = m.min(n);
        let mut av = store(&a, m + 1);
        let (mut s, mut u, mut vt) = (vec![0.0; r], vec![0.0; m * r], vec![0.0; r * n]);
        let mut work = vec![0.0; 1];
        let mut iwork = vec![0; 8 * r];
        let mut info = -1;
        for pass in 0..2 {
            let lwork: c_int = if pass == 0 { -1 } else { work.len() as c_int };
            unsafe {
                dgesdd_(
                    &c(b'S'),
                    &(m as c_int),
                    &(n as c_int),
                    av.as_mut_ptr(),
                    &(m as c_int + 1),
                    s.as_mut_ptr(),
                    u.as_mut_ptr(),
                    &(m as c_int),
                    vt.as_mut_ptr(),
                    &(r as c_int),
                    work.as_mut_ptr(),
                    &lwork,
                    iwork.as_mut_ptr(),
                    &mut info,
                );
            }
            assert_eq!(info, 0);
            if pass == 0 {
                work.resize(work[0] as usize, 0.0);
            }
        }
        assert!(s.windows(2).all(|w| w[0] >= w[1]), "descending");
        let (um, vtm) = (load(&u, m, r, m), load(&vt, r, n, r));
        let sm = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(s.clone()));
        close(&(&um * sm * &vtm), &a, 1e-12);
        close(&(um.transpose() * &um), &DMatrix::identity(r, r), 1e-12);
        // dgesvd gives the same singular values.
        let mut av2 = store(&a, m);
        let mut s2 = vec![0.0; r];
        unsafe {
            dgesvd_(
                &c(b'N'),
                &c(b'N'),
                &(m as c_int),
                &(n as c_int),
                av2.as_mut_ptr(),
                &(m as c_int),
                s2.as_mut_ptr(),
                u.as_mut_ptr(),
                &1,
                vt.as_mut_ptr(),
                &1,
                work.as_mut_ptr(),
                &(work.len() as c_int),
                &mut info,
            );
        }
        assert_eq!(info, 0);
        for k in 0..r {
            assert!((s[k] - s2[k]).abs() < 1e-12);
        }
    }
    let mut info = 0;
    let mut x = [0.0; 6];
    unsafe {
        dgesdd_(
            &c(b'A'),
            &2,
            &3,
            x.as_mut_ptr(),
            &2,
            x.as_mut_ptr(),
            x.as_mut_ptr(),
            &2,
            x.as_mut_ptr(),
            &3,
            x.as_mut_ptr(),
            &1,
            core::ptr::null_mut(),
            &mut info,
        )
    };
    assert_eq!(
        info, -1,
        "full U of a non-square matrix is not supported: an error, not a panic"
    );
}

#[test]
fn svd_of_a_nan_matrix_does_not_panic() {
    // nalgebra's sorted SVD panics on a NaN singular value; this ABI must not.
    let mut a = [1.0, f64::NAN, 0.5, 2.0];
    let (mut s, mut u, mut vt) = ([0.0; 2], [0.0; 4], [0.0; 4]);
    let mut work = [0.0; 64];
    let mut info = 0;
    let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| unsafe {
        dgesvd_(
            &c(b'S'),
            &c(b'S'),
            &2,
            &2,
            a.as_mut_ptr(),
            &2,
            s.as_mut_ptr(),
            u.as_mut_ptr(),
            &2,
            vt.as_mut_ptr(),
            &2,
            work.as_mut_ptr(),
            &64,
            &mut info,
        )
    }));
    assert!(r.is_ok(), "dgesvd_ panicked on a NaN");
}

#[test]
fn symmetric_eigen_ascending() {
    let mut g = Lcg(7);
    let b = g.mat(4, 4);
    let a = &b + b.transpose();
    for uplo in [b'U', b'L'] {
        let mut av = store(&a, 4);
        let (mut w, mut z) = (vec![0.0; 4], vec![0.0; 16]);
        let mut isuppz = vec![0; 8];
        let (mut work, mut iwork) = (vec![0.0; 1], vec![0; 1]);
        let (mut m, mut info) = (0, -1);
        for pass in 0..2 {
            let (lw, liw): (c_int, c_int) = if pass == 0 {
                (-1, -1)
            } else {
                (work.len() as c_int, iwork.len() as c_int)
            };
            unsafe {
                dsyevr_(
                    &c(b'V'),
                    &c(b'A'),
                    &c(uplo),
                    &4,
                    av.as_mut_ptr(),
                    &4,
                    &0.0,
                    &0.0,
                    &0,
                    &0,
                    &-1.0,
                    &mut m,
                    w.as_mut_ptr(),
                    z.as_mut_ptr(),
                    &4,
                    isuppz.as_mut_ptr(),
                    work.as_mut_ptr(),
                    &lw,
                    iwork.as_mut_ptr(),
                    &liw,
                    &mut info,
                );
            }
            assert_eq!(info, 0);
            if pass == 0 {
                work.resize(work[0] as usize, 0.0);
                iwork.resize(iwork[0] as usize, 0);
            }
        }
        assert_eq!(m, 4);
        assert!(w.windows(2).all(|p| p[0] <= p[1]), "ascending");
        let zm = load(&z, 4, 4, 4);
        let wm = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(w.clone()));
        close(&(&a * &zm), &(&zm * wm), 1e-12);
    }
    let mut info = 0;
    let mut x = [0.0; 4];
    let mut i = [0; 4];
    let mut m = 0;
    unsafe {
        dsyevr_(
            &c(b'N'),
            &c(b'I'),
            &c(b'U'),
            &2,
            x.as_mut_ptr(),
            &2,
            &0.0,
            &0.0,
            &1,
            &1,
            &0.0,
            &mut m,
            x.as_mut_ptr(),
            x.as_mut_ptr(),
            &1,
            i.as_mut_ptr(),
            x.as_mut_ptr(),
            &4,
            i.as_mut_ptr(),
            &4,
            &mut info,
        )
    };
    assert_eq!(info, -2);
}

#[test]
fn every_routine_is_referenced() {
    assert_eq!(crate::ensure_linked(), 11);
}
