//! The weighted least-squares fit at the heart of every method, eq. (27), (28), (30).

use nalgebra::{Cholesky, DMatrix, DVector};

use crate::Error;
use crate::linalg::{TruncatedSvd, mul, mul_tr, tr_mul};
use crate::problem::symmetrized;

/// `K = P X P^T` with `X` from [`fit_x`]; this is eq. (27) for the factorisation
/// `J_j = T U` with `P = (T^T)^+` and `V = U^T`.
///
/// `X` minimises `||W (D - V X V^T) W^T||_F` over all s x s matrices, and since `T^T K T`
/// ranges over all of them as `K` does, `K` minimises `||W (D - J_j^T K J_j) W^T||_F`.
pub(crate) fn fit_core(
    p: &DMatrix<f64>,
    v: &DMatrix<f64>,
    weights: &DVector<f64>,
    d: &DMatrix<f64>,
) -> Result<DMatrix<f64>, Error> {
    Ok(congruence(p, &fit_x(v, weights, d)?))
}

/// `P X P^T`, symmetrised (exact result symmetric; only rounding is not).
pub(crate) fn congruence(p: &DMatrix<f64>, x: &DMatrix<f64>) -> DMatrix<f64> {
    symmetrized(mul_tr(&mul(p, x), p))
}

/// `X = (W V)^# W D W^T ((W V)^#)^T` with `(W V)^#` of eq. (28) (V: r x s of full column
/// rank s, so `(W V)^T (W V)` is positive definite).
pub(crate) fn fit_x(
    v: &DMatrix<f64>,
    weights: &DVector<f64>,
    d: &DMatrix<f64>,
) -> Result<DMatrix<f64>, Error> {
    let s = v.ncols();
    if s == 0 {
        return Ok(DMatrix::zeros(0, 0));
    }
    // W V and W D W^T (W diagonal).
    let w = weights.as_slice();
    let r = w.len().max(1); // chunk length (an empty V has no chunks)
    let mut wv = v.clone();
    for col in wv.as_mut_slice().chunks_exact_mut(r) {
        for (x, wi) in col.iter_mut().zip(w) {
            *x *= wi;
        }
    }
    let mut wdw = d.clone();
    for (col, wj) in wdw.as_mut_slice().chunks_exact_mut(r).zip(w) {
        for (x, wi) in col.iter_mut().zip(w) {
            *x *= wi * wj;
        }
    }
    let gram = tr_mul(&wv, &wv);
    let chol = Cholesky::new(gram).ok_or(Error::NotFullRank {
        what: "u",
        expected: s,
    })?;
    // X = M^-1 B M^-1 with M = (WV)^T WV, B = (WV)^T WDW (WV), both symmetric.
    let b = tr_mul(&wv, &mul(&wdw, &wv));
    let mb = chol.solve(&b);
    Ok(symmetrized(chol.solve(&mb.transpose())))
}

/// Eq. (27)-(28) for a caller-chosen full-rank factorisation `J_j = T U` (`T`: m x s with
/// full column rank, `U`: s x r with full row rank): the joint stiffness `K_j` (m x m)
/// minimising `G = ||W (D - J_j^T K_j J_j) W^T||_F` with `W = diag(weights)`, where
/// `D = K* - J_o^T K_o J_o` is the stiffness left for the arm.
///
/// The result does not depend on the factorisation chosen (METHOD.md sec. 3); the solver
/// itself uses the SVD one, [`full_rank_factorization`](crate::full_rank_factorization).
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
    let (m, s) = t.shape();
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
    let svd_t = TruncatedSvd::new(t, rank_tolerance, "t")?;
    if svd_t.rank() != s {
        return Err(Error::NotFullRank {
            what: "t",
            expected: s,
        });
    }
    let svd_u = TruncatedSvd::new(u, rank_tolerance, "u")?;
    if svd_u.rank() != s {
        return Err(Error::NotFullRank {
            what: "u",
            expected: s,
        });
    }
    let p = svd_t.pseudo_inverse().transpose();
    let k = fit_core(&p, &u.transpose(), weights, d)?;
    debug_assert_eq!(k.shape(), (m, m), "fit_core returns m x m");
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
