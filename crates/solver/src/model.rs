//! The paper's model stiffness (25), its residual (26), and the common tail of every method.

use nalgebra::{DMatrix, DVector};

use crate::evaluate::evaluate_prepared;
use crate::linalg::{Factors, Symmetric, mul, tr_mul};
use crate::problem::{Prepared, symmetrized};
use crate::{Error, Method, Problem, Solution};

/// The map `K_j -> K = J_j^T K_j J_j + J_o^T K_o J_o` of eq. (25).
#[derive(Debug, Clone)]
pub(crate) struct ModelMap {
    /// `J_j` (m x r).
    pub jj: DMatrix<f64>,
    /// `J_o^T K_o J_o` (r x r); `None` without an object.
    pub object_term: Option<DMatrix<f64>>,
}

impl ModelMap {
    /// Eq. (23)-(24): `J = J_0^+ + J_1^+`, `J_j` its first m rows, `J_o` the last l.
    pub fn paper(problem: &Problem, prepared: &Prepared) -> Result<Self, Error> {
        let tol = problem.options.rank_tolerance;
        let m = problem.dof();
        let l = problem.task_dim();
        let j = pseudo_inverse_nonzero_columns(&problem.j0, tol, "j0")?
            + pseudo_inverse_nonzero_columns(&problem.j1, tol, "j1")?;
        let jj = j.rows(0, m).into_owned();
        let jo = j.rows(m, l).into_owned();
        let object_term = symmetrized(tr_mul(&jo, &mul(&prepared.object_stiffness, &jo)));
        Ok(Self {
            jj,
            object_term: Some(object_term),
        })
    }

    /// Without an object (`paper` is `free-end`): `J_j = A^+`, no object term.
    pub fn free_end(a: &Factors) -> Self {
        Self {
            jj: a.pseudo_inverse(),
            object_term: None,
        }
    }

    /// The model a method reports at its own `K_j`: the paper's with an object, the
    /// free end's without.
    pub fn for_problem(problem: &Problem, prepared: &Prepared, a: &Factors) -> Result<Self, Error> {
        if problem.object_stiffness.is_some() {
            Self::paper(problem, prepared)
        } else {
            Ok(Self::free_end(a))
        }
    }

    /// `D = K* - J_o^T K_o J_o`: the stiffness the arm must supply.
    pub fn arm_target(&self, target_stiffness: &DMatrix<f64>) -> DMatrix<f64> {
        match &self.object_term {
            Some(t) => target_stiffness - t,
            None => target_stiffness.clone(),
        }
    }

    /// Eq. (25) at `K_j`.
    pub fn stiffness(&self, joint_stiffness: &DMatrix<f64>) -> DMatrix<f64> {
        let k = symmetrized(tr_mul(&self.jj, &mul(joint_stiffness, &self.jj)));
        match &self.object_term {
            Some(t) => k + t,
            None => k,
        }
    }
}

/// `M^+` through the columns of `M` that are not exactly zero: with `M = N S^T` (S selects
/// the nonzero columns, orthonormally) `M^+ = S N^+`, and N has the same singular values,
/// so the rank decision is the same, for a smaller decomposition. METHOD.md's virtual arms
/// are full of such columns: `J_0 = [A' | 0]` has none in the object arm, `J_1` none for
/// the joints proximal to every virtual point. (Exact zeros of the input, not computed
/// values; a NaN counts as nonzero and is reported by the factorisation.)
fn pseudo_inverse_nonzero_columns(
    m: &DMatrix<f64>,
    tol: f64,
    what: &'static str,
) -> Result<DMatrix<f64>, Error> {
    let (r, n) = m.shape();
    let nonzero: Vec<usize> = (0..n)
        .filter(|&j| m.column(j).iter().any(|x| *x != 0.0))
        .collect();
    if nonzero.len() == n {
        return Ok(Factors::new(m, tol, what)?.pseudo_inverse());
    }
    let reduced = Factors::new(&m.select_columns(nonzero.iter()), tol, what)?.pseudo_inverse();
    let mut p = DMatrix::zeros(n, r);
    for (i, &j) in nonzero.iter().enumerate() {
        p.row_mut(j).copy_from(&reduced.row(i));
    }
    Ok(p)
}

/// Eq. (26): `G = ||W (K* - K) W^T||_F`, `W = diag(weights)`.
pub(crate) fn residual(
    weights: &DVector<f64>,
    target_stiffness: &DMatrix<f64>,
    model_stiffness: &DMatrix<f64>,
) -> f64 {
    let r = weights.len();
    let mut sum = 0.0;
    for j in 0..r {
        for i in 0..r {
            let e = weights[i] * (target_stiffness[(i, j)] - model_stiffness[(i, j)]) * weights[j];
            sum += e * e;
        }
    }
    sum.sqrt()
}

/// What a method hands to [`finish`].
pub(crate) struct Fitted {
    pub method: Method,
    pub joint_stiffness: DMatrix<f64>,
    pub rank: usize,
    pub fitted_rows: usize,
    /// `(B, D)` with `K_j = B D B^T` when the method knows it (B: m x k): lets the
    /// decompositions of `K_j` and `K_theta` work in k dimensions.
    pub low_rank: Option<(DMatrix<f64>, DMatrix<f64>)>,
}

/// `C_j` (31), the model (25), `G` (26) and the evaluation, for any method's `K_j`.
pub(crate) fn finish(
    problem: &Problem,
    prepared: &Prepared,
    map: &ModelMap,
    fitted: Fitted,
) -> Result<Solution, Error> {
    let tol = problem.options.rank_tolerance;
    let kj = fitted.joint_stiffness;
    // The thin decomposition only pays when B has fewer columns than rows; otherwise
    // decompose the (already symmetrised) K_j itself rather than rebuilding B D B^T.
    let kj_eig = match &fitted.low_rank {
        Some((b, d)) if b.ncols() < b.nrows() => Symmetric::low_rank(b, d, tol, "joint_stiffness")?,
        _ => Symmetric::new(&kj, tol, "joint_stiffness")?,
    };
    let joint_compliance = kj_eig.pseudo_inverse(tol);
    let model_stiffness = map.stiffness(&kj);
    let residual = residual(
        &problem.weights,
        &prepared.target_stiffness,
        &model_stiffness,
    );
    let evaluation = evaluate_prepared(problem, prepared, &kj, &kj_eig, fitted.low_rank.as_ref())?;
    Ok(Solution {
        method: fitted.method,
        joint_stiffness: kj,
        joint_compliance,
        target_stiffness: prepared.target_stiffness.clone(),
        model_stiffness,
        residual,
        rank: fitted.rank,
        realizable: fitted.rank == fitted.fitted_rows,
        evaluation,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dropping_zero_columns_keeps_the_pseudo_inverse() {
        // 4 x 6, rank 2, columns 0, 3 and 5 exactly zero.
        let u = DMatrix::from_row_slice(4, 2, &[1.0, 0.5, -2.0, 1.0, 0.3, 0.0, 1.0, -1.0]);
        let v = DMatrix::from_row_slice(
            2,
            6,
            &[0.0, 1.0, 2.0, 0.0, -1.0, 0.0, 0.0, 0.5, -1.0, 0.0, 3.0, 0.0],
        );
        let m = &u * &v;
        let tol = 1e-9;
        let reduced = pseudo_inverse_nonzero_columns(&m, tol, "m").unwrap();
        let full = Factors::new(&m, tol, "m").unwrap();
        assert_eq!(full.rank(), 2);
        approx::assert_relative_eq!(reduced, full.pseudo_inverse(), epsilon = 1e-12);
        for j in [0, 3, 5] {
            assert!(reduced.row(j).iter().all(|x| *x == 0.0));
        }
        // Moore-Penrose: M M^+ M = M.
        approx::assert_relative_eq!(&m * &reduced * &m, m, epsilon = 1e-12);
        // All columns zero: the zero pseudo-inverse.
        let zero = pseudo_inverse_nonzero_columns(&DMatrix::zeros(3, 2), tol, "m").unwrap();
        assert_eq!(zero, DMatrix::zeros(2, 3));
        // A NaN is not a zero: reported.
        let mut nan = m.clone();
        nan[(1, 3)] = f64::NAN;
        assert_eq!(
            pseudo_inverse_nonzero_columns(&nan, tol, "m").unwrap_err(),
            Error::NonFinite { what: "m" }
        );
    }
}
