//! The weighted least-squares fit at the heart of every method, eq. (27), (28), (30).

use nalgebra::{DMatrix, DVector};

use crate::Error;
use crate::dense::{copy_into, mul_into, reshape, symmetrize, tr_mul_into, transpose_into};
use crate::linalg::Factors;
use crate::workspace::XFit;
use numeric::{cholesky_in_place, cholesky_solve_in_place};

/// `X = (W V)^# W D W^T ((W V)^#)^T` with `(W V)^#` of eq. (28), into `xf.x` (V: r x s of
/// full column rank s, so `(W V)^T (W V)` is positive definite; D: r x r).
///
/// `X` minimises `||W (D - V X V^T) W^T||_F` over all s x s matrices, and since `T^T K T`
/// ranges over all of them as `K` does, `K = P X P^T` with `P = (T^T)^+` minimises
/// `||W (D - J_j^T K J_j) W^T||_F` for the factorisation `J_j = T U`, `V = U^T` (eq. 27).
///
/// # Errors
/// [`Error::NotFullRank`] (`"u"`) when `(W V)^T (W V)` has no Cholesky factorisation.
pub(crate) fn fit_x(
    v: &DMatrix<f64>,
    weights: &DVector<f64>,
    d: &DMatrix<f64>,
    xf: &mut XFit,
) -> Result<(), Error> {
    let (r, s) = v.shape();
    if s == 0 {
        reshape(&mut xf.x, 0, 0);
        return Ok(());
    }
    // W V and W D W^T (W diagonal).
    let w = weights.as_slice();
    copy_into(&mut xf.wv, v);
    for col in xf.wv.as_mut_slice().chunks_exact_mut(r) {
        for (x, wi) in col.iter_mut().zip(w) {
            *x *= wi;
        }
    }
    copy_into(&mut xf.wdw, d);
    for (col, wj) in xf.wdw.as_mut_slice().chunks_exact_mut(r).zip(w) {
        for (x, wi) in col.iter_mut().zip(w) {
            *x *= wi * wj;
        }
    }
    // M = (WV)^T WV; B = (WV)^T WDW (WV); X = M^-1 B M^-1 (both symmetric).
    tr_mul_into(&mut xf.gram, &xf.wv, &xf.wv);
    if cholesky_in_place(&mut xf.gram, 0.0).is_err() {
        return Err(Error::NotFullRank {
            what: "u",
            expected: s,
        });
    }
    mul_into(&mut xf.tmp, &xf.wdw, &xf.wv);
    tr_mul_into(&mut xf.b, &xf.wv, &xf.tmp);
    cholesky_solve_in_place(&xf.gram, xf.b.as_mut_slice());
    transpose_into(&mut xf.x, &xf.b);
    cholesky_solve_in_place(&xf.gram, xf.x.as_mut_slice());
    symmetrize(&mut xf.x);
    Ok(())
}

/// Eq. (27)-(28) for a caller-chosen full-rank factorisation `J_j = T U` (`T`: m x s with
/// full column rank, `U`: s x r with full row rank): the joint stiffness `K_j` (m x m)
/// minimising `G = ||W (D - J_j^T K_j J_j) W^T||_F` with `W = diag(weights)`, where
/// `D = K* - J_o^T K_o J_o` is the stiffness left for the arm.
///
/// The result does not depend on the factorisation chosen (METHOD.md sec. 3); the solver
/// itself uses a rank-revealing one ([`full_rank_factorization`](crate::full_rank_factorization)
/// gives the SVD form).
///
/// # Errors
///
/// [`Error::Dimension`] for inconsistent sizes, [`Error::NotFullRank`] when `T` or `U` is
/// rank deficient under `rank_tolerance` (or `W U^T` is), [`Error::NonFinite`] for a NaN.
///
/// # Examples
///
/// ```
/// use nalgebra::{DMatrix, DVector};
/// // J_j = [1, 1]: r = 2 rows, rank 1, so only the common mode of D can be met.
/// let d = DMatrix::from_row_slice(2, 2, &[4.0, 0.0, 0.0, 2.0]);
/// let (t, u) = (DMatrix::from_element(1, 1, 2.0), DMatrix::from_row_slice(1, 2, &[0.5, 0.5]));
/// let k = solver::fit_factored(&t, &u, &DVector::from_element(2, 1.0), &d, 1e-9).unwrap();
/// // min over k of (4 - k)^2 + 2 k^2 + (2 - k)^2 gives k = 1.5.
/// approx::assert_relative_eq!(k[(0, 0)], 1.5, epsilon = 1e-12);
/// ```
pub fn fit_factored(
    t: &DMatrix<f64>,
    u: &DMatrix<f64>,
    weights: &DVector<f64>,
    d: &DMatrix<f64>,
    rank_tolerance: f64,
) -> Result<DMatrix<f64>, Error> {
    let s = t.ncols();
    let r = u.ncols();
    let dim = |what, axis, expected, got| Error::Dimension {
        what,
        axis,
        expected,
        got,
    };
    use crate::Axis::{Columns, Entries, Rows};
    if u.nrows() != s {
        return Err(dim("u", Rows, s, u.nrows()));
    }
    if weights.len() != r {
        return Err(dim("weights", Entries, r, weights.len()));
    }
    if d.shape() != (r, r) {
        return Err(if d.nrows() != r {
            dim("d", Rows, r, d.nrows())
        } else {
            dim("d", Columns, r, d.ncols())
        });
    }
    if d.iter().chain(weights.iter()).any(|x| !x.is_finite()) {
        return Err(Error::NonFinite { what: "d" });
    }
    let mut ft = Factors::default();
    ft.compute_with(t, rank_tolerance, "t", false)?;
    if ft.rank() != s {
        return Err(Error::NotFullRank {
            what: "t",
            expected: s,
        });
    }
    let mut fu = Factors::default();
    fu.compute_with(u, rank_tolerance, "u", false)?;
    if fu.rank() != s {
        return Err(Error::NotFullRank {
            what: "u",
            expected: s,
        });
    }
    // P = (T^T)^+ = (T^+)^T, V = U^T.
    let mut t_pinv = DMatrix::zeros(0, 0);
    ft.pseudo_inverse_into(&mut t_pinv);
    let p = t_pinv.transpose();
    let mut xf = XFit::default();
    fit_x(&u.transpose(), weights, d, &mut xf)?;
    let mut k = DMatrix::zeros(0, 0);
    crate::dense::congruence_into(&mut k, &p, &xf.x, &mut xf.tmp);
    Ok(k)
}

/// Eq. (30), the realizable case (`J_j`, m x r, of full column rank r): the minimum-norm
/// exact solution `K_j = (J_j^T)^+ D J_j^+`, for which `W` no longer matters.
///
/// (For a rank-deficient `J_j` this is still defined but is no longer the weighted
/// optimum: use [`fit_factored`].)
///
/// # Examples
///
/// ```
/// use nalgebra::DMatrix;
/// // One point with J_j = J_m^+ gives K_j = J_m^T D J_m (METHOD.md sec. 3).
/// let jm = DMatrix::from_row_slice(1, 2, &[3.0, 4.0]);
/// let (jj, _) = solver::pseudo_inverse(&jm, 1e-9);
/// let k = solver::fit_realizable(&jj, &DMatrix::from_element(1, 1, 2.0), 1e-9);
/// approx::assert_relative_eq!(k, jm.transpose() * 2.0 * &jm, epsilon = 1e-12);
/// ```
pub fn fit_realizable(jj: &DMatrix<f64>, d: &DMatrix<f64>, rank_tolerance: f64) -> DMatrix<f64> {
    let (p, _) = crate::pseudo_inverse(jj, rank_tolerance);
    p.transpose() * d * p
}
