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
        let j = pseudo_inverse_j0(problem, tol)?
            + Factors::new(&problem.j1, tol, "j1")?.pseudo_inverse();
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

/// `J_0^+`. METHOD.md's `J_0 = [A' | 0]` (no object-arm columns) has
/// `J_0^+ = [A'^+; 0]`, a smaller decomposition; any other `J_0` is taken as it is.
fn pseudo_inverse_j0(problem: &Problem, tol: f64) -> Result<DMatrix<f64>, Error> {
    let j0 = &problem.j0;
    let m = problem.dof();
    let (r, n) = j0.shape();
    // Exact zeros of the input, not a computed value.
    if j0.columns(m, n - m).iter().all(|x| *x == 0.0) {
        let left = Factors::new(&j0.columns(0, m).into_owned(), tol, "j0")?;
        let mut p = DMatrix::zeros(n, r);
        p.rows_mut(0, m).copy_from(&left.pseudo_inverse());
        Ok(p)
    } else {
        Ok(Factors::new(j0, tol, "j0")?.pseudo_inverse())
    }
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
