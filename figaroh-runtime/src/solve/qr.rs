//! The one expensive pass: the triangular factor `R` of a tall matrix, by Householder
//! reflections applied chunk by chunk (a flat "tall-skinny QR").
//!
//! Rows are absorbed `CHUNK` at a time into an `n x n` upper-triangular `R`: each chunk
//! `C` is annihilated against `R` (the QR of `[R; C]`, whose reflectors only touch row
//! `k` of `R` and the chunk), so the working set (`R` and one chunk) stays in cache
//! whatever the number of rows, and `Q` is never formed. The result is the `R` of a
//! Householder QR of all rows (up to the signs of its rows), with the same backward
//! stability; `R^T R = A^T A` without ever forming `A^T A`.
//!
//! The inner loops are dot products and axpys over contiguous chunk columns. On x86-64
//! they are compiled a second time with AVX2 and FMA enabled and that copy is chosen at
//! run time when the CPU has them (the crate is built for baseline x86-64).

use nalgebra::DMatrix;

/// Rows per chunk: `CHUNK x n` doubles stay in L1/L2 for the `n` (<= a few hundred) of
/// identification problems.
const CHUNK: usize = 128;

/// Accumulates rows into the upper-triangular factor of their Householder QR.
pub(crate) struct TriAccumulator {
    n: usize,
    /// `n x n`, column-major, upper triangular.
    r: Vec<f64>,
    /// `CHUNK x n`, column-major.
    buf: Vec<f64>,
    /// `CHUNK x NB`: a block of reflectors, interleaved.
    ur: Vec<f64>,
}

impl TriAccumulator {
    /// An accumulator for rows of `n` columns (no rows yet: `R = 0`).
    pub(crate) fn new(n: usize) -> Self {
        TriAccumulator {
            n,
            r: vec![0.0; n * n],
            buf: vec![0.0; CHUNK * n],
            ur: vec![0.0; CHUNK * NB],
        }
    }

    /// Absorbs a block of `len` rows. `fill(col, row0, out)` writes rows
    /// `row0 .. row0 + out.len()` of column `col` of the block into `out`.
    pub(crate) fn push_rows(&mut self, len: usize, mut fill: impl FnMut(usize, usize, &mut [f64])) {
        let n = self.n;
        let mut row0 = 0;
        while row0 < len {
            let b = CHUNK.min(len - row0);
            for col in 0..n {
                fill(col, row0, &mut self.buf[col * b..(col + 1) * b]);
            }
            absorb(&mut self.r, n, &mut self.buf[..b * n], b, &mut self.ur);
            row0 += b;
        }
    }

    /// The `n x n` upper-triangular factor.
    pub(crate) fn finish(self) -> DMatrix<f64> {
        DMatrix::from_vec(self.n, self.n, self.r)
    }
}

/// QR of `[R; C]` into `R`: `r` is `n x n` upper triangular (column-major), `c` is
/// `b x n` (column-major) and is destroyed.
fn absorb(r: &mut [f64], n: usize, c: &mut [f64], b: usize, ur: &mut [f64]) {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
        {
            // SAFETY: the CPU supports AVX2 and FMA, checked just above; that is the only
            // requirement of a `#[target_feature(enable = "avx2,fma")]` function. (The
            // crate denies `unsafe` everywhere else.)
            #[allow(unsafe_code)]
            unsafe {
                absorb_avx2_fma(r, n, c, b, ur)
            };
            return;
        }
    }
    absorb_generic::<false>(r, n, c, b, ur);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
#[allow(unsafe_code)]
unsafe fn absorb_avx2_fma(r: &mut [f64], n: usize, c: &mut [f64], b: usize, ur: &mut [f64]) {
    absorb_generic::<true>(r, n, c, b, ur);
}

/// Reflectors per block: the trailing columns are updated once per block of `NB`
/// reflectors (compact WY, `I - V T V^T`) instead of once per reflector, so each chunk
/// column is read and written once per block.
const NB: usize = 8;

#[inline(always)]
fn absorb_generic<const FMA: bool>(
    r: &mut [f64],
    n: usize,
    c: &mut [f64],
    b: usize,
    ur: &mut [f64],
) {
    let mut kb = 0;
    while kb < n {
        let nbk = NB.min(n - kb);
        let mut taus = [0.0f64; NB];
        // Panel: reflectors kb .. kb + nbk, applied to the panel's own columns only.
        {
            let panel = &mut c[kb * b..(kb + nbk) * b];
            for l in 0..nbk {
                let k = kb + l;
                let (left, right) = panel.split_at_mut((l + 1) * b);
                let ck = &mut left[l * b..];
                taus[l] = reflector::<FMA>(r, n, k, ck);
                if taus[l] == 0.0 {
                    continue;
                }
                for (jj, cj) in right.chunks_exact_mut(b).enumerate() {
                    let j = k + 1 + jj;
                    let rkj = r[k + j * n];
                    let w = taus[l] * (rkj + dot::<FMA>(ck, cj));
                    r[k + j * n] = rkj - w;
                    axpy::<FMA>(-w, ck, cj);
                }
            }
        }
        if kb + nbk == n {
            break;
        }
        // T of H_0 ... H_{nbk-1} = I - V T V^T, V = [e_{kb+l}; u_l] (LAPACK dlarft,
        // forward, columnwise): T[.., l] = -tau_l T[.., ..l] (V[.., ..l]^T v_l), and
        // V[.., i]^T v_l = u_i . u_l for i != l.
        let (panel, trailing) = c.split_at_mut((kb + nbk) * b);
        let u: Vec<&[f64]> = panel[kb * b..].chunks_exact(b).collect();
        let full = nbk == NB;
        if full {
            for (l, ul) in u.iter().enumerate() {
                for (i, v) in ul.iter().enumerate() {
                    ur[i * NB + l] = *v;
                }
            }
        }
        let mut t = [[0.0f64; NB]; NB]; // t[row][col], upper triangular
        for l in 0..nbk {
            t[l][l] = taus[l];
            let mut g = [0.0f64; NB];
            for i in 0..l {
                g[i] = dot::<FMA>(u[i], u[l]);
            }
            for i in 0..l {
                let mut s = 0.0;
                for q in i..l {
                    s += t[i][q] * g[q];
                }
                t[i][l] = -taus[l] * s;
            }
        }
        // Trailing columns: b_j <- (I - V T^T V^T) b_j (that is H_{nbk-1} ... H_0 b_j).
        for (jj, cj) in trailing.chunks_exact_mut(b).enumerate() {
            let j = kb + nbk + jj;
            let mut s = if full {
                multi_dot::<FMA>(ur, cj)
            } else {
                core::array::from_fn(|l| if l < nbk { dot::<FMA>(u[l], cj) } else { 0.0 })
            };
            for l in 0..nbk {
                s[l] += r[kb + l + j * n];
            }
            let mut y = [0.0f64; NB];
            for l in 0..nbk {
                let mut v = 0.0;
                for i in 0..=l {
                    v += t[i][l] * s[i];
                }
                y[l] = v;
            }
            for l in 0..nbk {
                r[kb + l + j * n] -= y[l];
            }
            multi_axpy::<FMA>(&u, &y, cj);
        }
        kb += nbk;
    }
}

/// Householder reflector annihilating `ck` against `R[k, k]` (LAPACK dlarfg): sets
/// `R[k, k] = beta`, overwrites `ck` with `u` (`v = [1; u]`) and returns `tau`
/// (`H = I - tau v v^T`), 0 when `ck` is already zero.
#[inline(always)]
fn reflector<const FMA: bool>(r: &mut [f64], n: usize, k: usize, ck: &mut [f64]) -> f64 {
    let sq = dot::<FMA>(ck, ck);
    if sq == 0.0 {
        return 0.0;
    }
    let x0 = r[k + k * n];
    let norm = x0.hypot(sq.sqrt());
    let beta = if x0 >= 0.0 { -norm } else { norm };
    let v0 = x0 - beta;
    let inv = 1.0 / v0;
    for e in ck.iter_mut() {
        *e *= inv;
    }
    r[k + k * n] = beta;
    -v0 / beta
}

/// `s[l] = u[l] . c` for every `l`, reading `c` once. `ur` holds the `NB` vectors
/// interleaved (`ur[i * NB + l] = u[l][i]`), so that the sum runs over rows with the
/// `NB` lanes side by side (no horizontal reduction).
#[inline(always)]
fn multi_dot<const FMA: bool>(ur: &[f64], c: &[f64]) -> [f64; NB] {
    let b = c.len();
    let ur = &ur[..b * NB];
    let mut acc = [[0.0f64; NB]; 4];
    let mut rows = ur.chunks_exact(4 * NB).zip(c.chunks_exact(4));
    for (u4, c4) in &mut rows {
        for p in 0..4 {
            let cp = c4[p];
            let up = &u4[p * NB..(p + 1) * NB];
            for l in 0..NB {
                acc[p][l] = madd::<FMA>(up[l], cp, acc[p][l]);
            }
        }
    }
    let done = b - b % 4;
    for i in done..b {
        let up = &ur[i * NB..(i + 1) * NB];
        for l in 0..NB {
            acc[0][l] = madd::<FMA>(up[l], c[i], acc[0][l]);
        }
    }
    core::array::from_fn(|l| (acc[0][l] + acc[2][l]) + (acc[1][l] + acc[3][l]))
}

/// `c -= sum_l y[l] u[l]`, reading and writing `c` once.
#[inline(always)]
fn multi_axpy<const FMA: bool>(u: &[&[f64]], y: &[f64; NB], c: &mut [f64]) {
    let b = c.len();
    let nb = u.len();
    if nb == NB {
        let u: [&[f64]; NB] = core::array::from_fn(|l| &u[l][..b]);
        let neg: [f64; NB] = core::array::from_fn(|l| -y[l]);
        let mut i = 0;
        while i + 16 <= b {
            let mut cv: [f64; 16] = c[i..i + 16].try_into().unwrap();
            for l in 0..NB {
                let uv: [f64; 16] = u[l][i..i + 16].try_into().unwrap();
                for q in 0..16 {
                    cv[q] = madd::<FMA>(neg[l], uv[q], cv[q]);
                }
            }
            c[i..i + 16].copy_from_slice(&cv);
            i += 16;
        }
        for q in i..b {
            let mut v = c[q];
            for l in 0..NB {
                v = madd::<FMA>(neg[l], u[l][q], v);
            }
            c[q] = v;
        }
    } else {
        for l in 0..nb {
            axpy::<FMA>(-y[l], u[l], c);
        }
    }
}

#[inline(always)]
fn madd<const FMA: bool>(a: f64, b: f64, c: f64) -> f64 {
    if FMA {
        a.mul_add(b, c)
    } else {
        a * b + c
    }
}

/// `a . b` with 16 independent partial sums, reduced as a tree (the shape the
/// vectoriser recognises: four 4-lane or two 8-lane accumulators).
#[inline(always)]
fn dot<const FMA: bool>(a: &[f64], b: &[f64]) -> f64 {
    const L: usize = 16;
    let mut s = [0.0f64; L];
    let ca = a.chunks_exact(L);
    let cb = b.chunks_exact(L);
    let (ra, rb) = (ca.remainder(), cb.remainder());
    for (x, y) in ca.zip(cb) {
        for l in 0..L {
            s[l] = madd::<FMA>(x[l], y[l], s[l]);
        }
    }
    for (l, (x, y)) in ra.iter().zip(rb).enumerate() {
        s[l] = madd::<FMA>(*x, *y, s[l]);
    }
    let mut h = L / 2;
    while h > 0 {
        for l in 0..h {
            s[l] += s[l + h];
        }
        h /= 2;
    }
    s[0]
}

/// `y += alpha x`.
#[inline(always)]
fn axpy<const FMA: bool>(alpha: f64, x: &[f64], y: &mut [f64]) {
    for (yi, xi) in y.iter_mut().zip(x) {
        *yi = madd::<FMA>(alpha, *xi, *yi);
    }
}

/// The `n x n` upper-triangular `R` of the Householder QR of the column-major matrix
/// `a` (`m x n`, slice of length `m * n`), rows `rows` only.
#[cfg(test)]
pub(crate) fn r_of(a: &DMatrix<f64>) -> DMatrix<f64> {
    let (m, n) = a.shape();
    let data = a.as_slice();
    let mut acc = TriAccumulator::new(n);
    acc.push_rows(m, |col, row0, out| {
        out.copy_from_slice(&data[col * m + row0..col * m + row0 + out.len()])
    });
    acc.finish()
}

#[cfg(test)]
mod tests {
    use super::*;
    use figaroh_codegen::sampling::Rng;

    fn random(m: usize, n: usize, seed: u64) -> DMatrix<f64> {
        let mut rng = Rng::new(seed);
        DMatrix::from_fn(m, n, |_, _| rng.normal())
    }

    /// `R^T R = A^T A` and `R` is upper triangular, over chunk boundaries (m not a
    /// multiple of CHUNK), fewer rows than columns, and zero columns.
    #[test]
    fn r_reproduces_gram_matrix() {
        for &(m, n) in &[(1000, 7), (CHUNK, 5), (3, 6), (301, 40)] {
            let mut a = random(m, n, 7 + m as u64);
            if n > 4 {
                a.column_mut(2).fill(0.0);
            }
            let r = r_of(&a);
            for i in 0..n {
                for j in 0..i {
                    assert_eq!(r[(i, j)], 0.0);
                }
            }
            let g = a.transpose() * &a;
            let err = (r.transpose() * &r - &g).norm() / g.norm();
            assert!(err < 1e-14, "m={m} n={n} err={err}");
        }
    }

    /// A skipped (zero) leading column moves the content of a one-row chunk to row 1.
    #[test]
    fn skipped_column_keeps_gram_matrix() {
        let a = DMatrix::from_row_slice(1, 3, &[0.0, 5.0, 3.0]);
        let r = r_of(&a);
        assert_eq!(r.row(0).iter().filter(|v| **v != 0.0).count(), 0);
        assert!((r.transpose() * &r - a.transpose() * &a).norm() < 1e-13);
    }

    /// Same R (up to row signs) as nalgebra's Householder QR.
    #[test]
    fn r_matches_nalgebra_qr() {
        let a = random(517, 9, 3);
        let r = r_of(&a);
        let r2 = a.clone().qr().r();
        for i in 0..9 {
            let s = (r[(i, i)] * r2[(i, i)]).signum();
            for j in 0..9 {
                assert!((r[(i, j)] - s * r2[(i, j)]).abs() < 1e-12 * r2[(0, 0)].abs());
            }
        }
    }
}
