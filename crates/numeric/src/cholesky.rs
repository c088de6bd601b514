//! The Cholesky factorisation `A = L L^T` of a symmetric positive definite matrix and its
//! solve, in place and allocation-free.

use nalgebra::DMatrix;

use crate::kernels::{axpy, dot};

/// Overwrites the symmetric n × n `a` (its lower triangle is read) with its lower Cholesky
/// factor `L`, `a = L L^T`, the upper triangle zeroed.
///
/// Left-looking, column by column: column `j` of `L` is `(a[j.., j] - Σ_{k<j} l_jk
/// L[j.., k]) / sqrt(d_j)` with the pivot `d_j = a_jj - Σ_{k<j} l_jk²`; n³/3 flops.
///
/// # Errors
/// `Err(j)` for the first column whose pivot `d_j` is not `> tolerance` or not finite (not
/// numerically positive definite at that tolerance; `tolerance = 0` accepts any positive
/// pivot). Then `a[(j, j)]` holds `d_j` (before the square root), the columns before `j`
/// hold their factor and the rest of `a` is unspecified.
pub fn cholesky_in_place(a: &mut DMatrix<f64>, tolerance: f64) -> Result<(), usize> {
    let n = a.nrows();
    debug_assert_eq!(n, a.ncols(), "cholesky_in_place: a square matrix");
    let d = a.as_mut_slice();
    for j in 0..n {
        // Column j, rows j.., minus the contributions of columns 0..j (left-looking).
        let (done, rest) = d.split_at_mut(j * n);
        let col = &mut rest[j..n];
        for k in 0..j {
            let ljk = done[k * n + j];
            if ljk != 0.0 {
                axpy(col, -ljk, &done[k * n + j..(k + 1) * n]);
            }
        }
        let pivot = col[0];
        if !(pivot > tolerance && pivot.is_finite()) {
            return Err(j);
        }
        let s = pivot.sqrt();
        for x in col.iter_mut() {
            *x /= s;
        }
    }
    for j in 1..n {
        d[j * n..j * n + j].fill(0.0);
    }
    Ok(())
}

/// Solves `L L^T X = B` in place for the factor `l` of [`cholesky_in_place`]: `b` holds the
/// columns of B one after the other (column-major, each of `l.nrows()` entries: a
/// `DVector`'s or a `DMatrix`'s slice) on entry and those of X on return. Forward
/// substitution by columns of L, then backward by dots with them.
pub fn cholesky_solve_in_place(l: &DMatrix<f64>, b: &mut [f64]) {
    let n = l.nrows();
    debug_assert!(
        n == 0 || b.len().is_multiple_of(n),
        "cholesky_solve_in_place: whole columns"
    );
    let ld = l.as_slice();
    for col in b.chunks_exact_mut(n.max(1)) {
        // L y = b (column-oriented forward substitution).
        for k in 0..n {
            col[k] /= ld[k * n + k];
            let yk = col[k];
            if yk != 0.0 {
                axpy(&mut col[k + 1..], -yk, &ld[k * n + k + 1..(k + 1) * n]);
            }
        }
        // L^T x = y (backward, dots with the columns of L below the diagonal).
        for i in (0..n).rev() {
            let s = dot(&ld[i * n + i + 1..(i + 1) * n], &col[i + 1..]);
            col[i] = (col[i] - s) / ld[i * n + i];
        }
    }
}
