//! Dense column-major kernels on nalgebra `DMatrix` buffers that never allocate once the
//! buffers have grown to their working size.
//!
//! nalgebra's `*` on dynamic matrices allocates its result, and its `gemm` (and `mul_to`,
//! which calls it) hands every product with all dimensions above 5 to `matrixmultiply`,
//! which allocates its packing buffer per call; a control tick must not allocate, so every
//! product of a solve goes through these loops. `tests/dense_vs_nalgebra.rs` pins both
//! facts (nalgebra allocates at the solver's 6..30 sizes, these kernels do not, the results
//! agree to rounding); `examples/gemm_calls.rs` times them against `gemm` and the
//! allocation-free `tr_mul_to`. Each kernel shapes its output with [`reshape`], which
//! reuses the output's storage when it is large enough.

use nalgebra::DMatrix;

/// Gives `m` the shape `rows x cols`, reusing its storage (no allocation when the storage
/// has held at least `rows * cols` entries before). The contents are unspecified.
pub(crate) fn reshape(m: &mut DMatrix<f64>, rows: usize, cols: usize) {
    if m.shape() == (rows, cols) {
        return;
    }
    let mut storage: Vec<f64> = std::mem::take(m).data.into();
    storage.resize(rows * cols, 0.0);
    *m = DMatrix::from_vec(rows, cols, storage);
}

/// A `rows x cols` matrix whose storage can later hold `capacity` entries without
/// reallocating.
pub(crate) fn with_capacity(capacity: usize) -> DMatrix<f64> {
    DMatrix::from_vec(0, 0, Vec::with_capacity(capacity))
}

/// Makes sure `m`'s storage can hold `capacity` entries (its contents are lost when it
/// grows).
pub(crate) fn grow(m: &mut DMatrix<f64>, capacity: usize) {
    if m.data.as_vec().capacity() < capacity {
        *m = with_capacity(capacity);
    }
}

/// [`reshape`], then every entry zero.
pub(crate) fn reshape_zeros(m: &mut DMatrix<f64>, rows: usize, cols: usize) {
    reshape(m, rows, cols);
    m.as_mut_slice().fill(0.0);
}

/// `out = a`.
pub(crate) fn copy_into(out: &mut DMatrix<f64>, a: &DMatrix<f64>) {
    reshape(out, a.nrows(), a.ncols());
    out.as_mut_slice().copy_from_slice(a.as_slice());
}

/// `out = a^T`.
pub(crate) fn transpose_into(out: &mut DMatrix<f64>, a: &DMatrix<f64>) {
    let (r, c) = a.shape();
    reshape(out, c, r);
    let (src, dst) = (a.as_slice(), out.as_mut_slice());
    for j in 0..c {
        for i in 0..r {
            dst[i * c + j] = src[j * r + i];
        }
    }
}

// The level-1 loops are the shared ones (also under the Cholesky).
pub(crate) use numeric::{axpy, dot};

/// `out = a b` (`a`: p x k, `b`: k x q).
pub(crate) fn mul_into(out: &mut DMatrix<f64>, a: &DMatrix<f64>, b: &DMatrix<f64>) {
    let (p, k) = a.shape();
    debug_assert_eq!(k, b.nrows(), "mul_into: inner dimensions");
    let q = b.ncols();
    reshape_zeros(out, p, q);
    if p == 0 {
        return;
    }
    let (ad, bd) = (a.as_slice(), b.as_slice());
    for (col, bcol) in out
        .as_mut_slice()
        .chunks_exact_mut(p)
        .zip(bd.chunks_exact(k.max(1)))
    {
        for (acol, &bkj) in ad.chunks_exact(p).zip(bcol) {
            if bkj != 0.0 {
                axpy(col, bkj, acol);
            }
        }
    }
}

/// `out = a^T b` (`a`: k x p, `b`: k x q).
pub(crate) fn tr_mul_into(out: &mut DMatrix<f64>, a: &DMatrix<f64>, b: &DMatrix<f64>) {
    let (k, p) = a.shape();
    debug_assert_eq!(k, b.nrows(), "tr_mul_into: inner dimensions");
    let q = b.ncols();
    reshape(out, p, q);
    if p == 0 || q == 0 {
        return;
    }
    if k == 0 {
        out.fill(0.0);
        return;
    }
    let (ad, bd) = (a.as_slice(), b.as_slice());
    for (col, bcol) in out
        .as_mut_slice()
        .chunks_exact_mut(p)
        .zip(bd.chunks_exact(k))
    {
        for (o, acol) in col.iter_mut().zip(ad.chunks_exact(k)) {
            *o = dot(acol, bcol);
        }
    }
}

/// `out = a b^T` (`a`: p x k, `b`: q x k).
pub(crate) fn mul_tr_into(out: &mut DMatrix<f64>, a: &DMatrix<f64>, b: &DMatrix<f64>) {
    let (p, k) = a.shape();
    debug_assert_eq!(k, b.ncols(), "mul_tr_into: inner dimensions");
    let q = b.nrows();
    reshape_zeros(out, p, q);
    if p == 0 || q == 0 {
        return;
    }
    let (ad, bd) = (a.as_slice(), b.as_slice());
    for (kk, acol) in ad.chunks_exact(p).enumerate() {
        let brow = &bd[kk * q..(kk + 1) * q];
        for (col, &bjk) in out.as_mut_slice().chunks_exact_mut(p).zip(brow) {
            if bjk != 0.0 {
                axpy(col, bjk, acol);
            }
        }
    }
}

/// `m = (m + m^T) / 2` in place (square `m`): where the exact result is symmetric and only
/// rounding is not.
pub(crate) fn symmetrize(m: &mut DMatrix<f64>) {
    let n = m.nrows();
    debug_assert_eq!(n, m.ncols(), "symmetrize: square");
    let d = m.as_mut_slice();
    for j in 0..n {
        for i in j + 1..n {
            let v = 0.5 * (d[j * n + i] + d[i * n + j]);
            d[j * n + i] = v;
            d[i * n + j] = v;
        }
    }
}

/// `out = p x p^T` (`p`: n x k, `x`: k x k symmetric), exactly symmetric: `T = p x`, then
/// the upper triangle of `T p^T` (column j: `sum_l p_jl T[..=j, l]`), mirrored. That is
/// `n k^2 + n (n + 1) k / 2` multiplications, not `n k^2 + n^2 k`. `tmp` is scratch.
pub(crate) fn congruence_into(
    out: &mut DMatrix<f64>,
    p: &DMatrix<f64>,
    x: &DMatrix<f64>,
    tmp: &mut DMatrix<f64>,
) {
    mul_into(tmp, p, x);
    let (n, k) = p.shape();
    reshape_zeros(out, n, n);
    let (td, pd) = (tmp.as_slice(), p.as_slice());
    let od = out.as_mut_slice();
    for l in 0..k {
        let (tcol, pcol) = (&td[l * n..(l + 1) * n], &pd[l * n..(l + 1) * n]);
        for (j, &pjl) in pcol.iter().enumerate() {
            if pjl != 0.0 {
                axpy(&mut od[j * n..j * n + j + 1], pjl, &tcol[..=j]);
            }
        }
    }
    mirror_upper(od, n);
}

/// The strict upper triangle of the column-major `n x n` `m` copied onto the lower.
fn mirror_upper(m: &mut [f64], n: usize) {
    for j in 0..n {
        for i in j + 1..n {
            m[j * n + i] = m[i * n + j];
        }
    }
}

/// `out = a^T x a` (`a`: k x n, `x`: k x k symmetric), exactly symmetric: `T = x a`, then
/// the dots `a_i · T_j` for `i <= j`, mirrored (`n (n + 1) k / 2` multiplications for the
/// second product, not `n^2 k`). `tmp` is scratch.
pub(crate) fn tr_congruence_into(
    out: &mut DMatrix<f64>,
    a: &DMatrix<f64>,
    x: &DMatrix<f64>,
    tmp: &mut DMatrix<f64>,
) {
    mul_into(tmp, x, a);
    let (k, n) = a.shape();
    reshape(out, n, n);
    if k == 0 {
        out.fill(0.0);
        return;
    }
    let (ad, td) = (a.as_slice(), tmp.as_slice());
    let od = out.as_mut_slice();
    for j in 0..n {
        let tcol = &td[j * k..(j + 1) * k];
        for i in 0..=j {
            od[j * n + i] = dot(&ad[i * k..(i + 1) * k], tcol);
        }
    }
    mirror_upper(od, n);
}

/// The Frobenius norm.
pub(crate) fn norm(m: &DMatrix<f64>) -> f64 {
    m.as_slice().iter().map(|x| x * x).sum::<f64>().sqrt()
}

/// Every entry finite.
pub(crate) fn is_finite(m: &DMatrix<f64>) -> bool {
    // `x * 0` is 0 for a finite `x` and NaN for an infinite or NaN one, so the sums stay
    // 0 exactly when every entry is finite. Four independent sums and no branch per
    // entry: the per-tick checks of the virtual arms cost a quarter of `all(is_finite)`.
    let mut sums = [0.0f64; 4];
    let chunks = m.as_slice().chunks_exact(4);
    let rest = chunks.remainder();
    for c in chunks {
        for (s, x) in sums.iter_mut().zip(c) {
            *s += x * 0.0;
        }
    }
    for (s, x) in sums.iter_mut().zip(rest) {
        *s += x * 0.0;
    }
    sums.iter().all(|s| *s == 0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(r: usize, c: usize, seed: f64) -> DMatrix<f64> {
        DMatrix::from_fn(r, c, |i, j| ((i * 7 + j * 3) as f64 * 0.37 + seed).sin())
    }

    /// Every entry position (the four-lane body and the remainder) and every non-finite
    /// kind is caught; the extremes of the finite range are not flagged.
    #[test]
    fn is_finite_finds_every_non_finite_entry() {
        for (r, c) in [(0, 0), (1, 1), (3, 5), (7, 13), (6, 7)] {
            let mut m = sample(r, c, 0.5) * 1e308;
            assert!(is_finite(&m), "{r} x {c}");
            if r * c > 0 {
                m[(0, 0)] = f64::MIN_POSITIVE;
                m[(r - 1, c - 1)] = -f64::MAX;
                assert!(is_finite(&m), "{r} x {c} extremes");
            }
            for k in 0..r * c {
                for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
                    let mut n = m.clone();
                    n.as_mut_slice()[k] = bad;
                    assert!(!is_finite(&n), "{r} x {c}: {bad} at {k}");
                }
            }
        }
    }

    #[test]
    fn products_match_nalgebra() {
        let a = sample(5, 3, 0.1);
        let b = sample(3, 4, 0.2);
        let c = sample(5, 4, 0.3);
        let d = sample(6, 3, 0.4);
        let mut out = DMatrix::zeros(0, 0);
        mul_into(&mut out, &a, &b);
        approx::assert_relative_eq!(out, &a * &b, epsilon = 1e-14);
        tr_mul_into(&mut out, &a, &c);
        approx::assert_relative_eq!(out, a.transpose() * &c, epsilon = 1e-14);
        mul_tr_into(&mut out, &a, &d);
        approx::assert_relative_eq!(out, &a * d.transpose(), epsilon = 1e-14);
        transpose_into(&mut out, &a);
        assert_eq!(out, a.transpose());
        let x = {
            let s = sample(3, 3, 0.5);
            &s + s.transpose()
        };
        let mut tmp = DMatrix::zeros(0, 0);
        congruence_into(&mut out, &d, &x, &mut tmp);
        approx::assert_relative_eq!(out, &d * &x * d.transpose(), epsilon = 1e-13);
        assert_eq!(out, out.transpose(), "exactly symmetric");
        tr_congruence_into(&mut out, &a.transpose(), &x, &mut tmp);
        approx::assert_relative_eq!(out, &a * &x * a.transpose(), epsilon = 1e-13);
        assert_eq!(out, out.transpose(), "exactly symmetric");
        tr_congruence_into(
            &mut out,
            &DMatrix::zeros(0, 3),
            &DMatrix::zeros(0, 0),
            &mut tmp,
        );
        assert_eq!(out, DMatrix::zeros(3, 3));
        // Empty inner dimension: a zero product of the right shape.
        mul_into(&mut out, &DMatrix::zeros(3, 0), &DMatrix::zeros(0, 2));
        assert_eq!(out, DMatrix::zeros(3, 2));
        tr_mul_into(&mut out, &DMatrix::zeros(0, 3), &DMatrix::zeros(0, 2));
        assert_eq!(out, DMatrix::zeros(3, 2));
    }

    #[test]
    fn reshape_reuses_storage() {
        let mut m = with_capacity(64);
        reshape(&mut m, 8, 8);
        let ptr = m.as_ptr();
        reshape(&mut m, 3, 5);
        reshape(&mut m, 7, 9);
        assert_eq!(m.shape(), (7, 9));
        assert_eq!(m.as_ptr(), ptr, "no reallocation within capacity");
    }
}
