//! The free-end multi-point variant: the paper's least squares with `J_j = A^+`.

use crate::fit::{congruence, fit_x};
use crate::linalg::Factors;
use crate::model::{Fitted, ModelMap, finish};
use crate::problem::Prepared;
use crate::{Error, Method, Problem, Solution, Workspace};

/// Multi-point stiffness with no object arm: `J_j = A^+` (m x r), model
/// `K = J_j^T K_j J_j`, and `K_j` from the weighted least squares (27)-(28) of
/// `||W (K* - K) W^T||_F`. The object, if any, is ignored in the fit (but not in the
/// evaluation). With `A` of full row rank this is `K_j = A^T K* A`.
///
/// Reports `rank = rank A^+`, model and residual of the free end.
///
/// # Errors
///
/// Everything [`Problem::validate`] reports; [`Error::NoConvergence`] if a decomposition
/// fails.
///
/// # Examples
///
/// ```
/// use nalgebra::{DMatrix, DVector};
/// use solver::{Options, Problem, Workspace};
/// // Contact only, J_m = [1, 1]: K_j = A^T K* A = 4 [[1, 1], [1, 1]].
/// let jm = DMatrix::from_row_slice(1, 2, &[1.0, 1.0]);
/// let p = Problem::new(
///     DMatrix::from_row_slice(1, 3, &[1.0, 1.0, 0.0]), DMatrix::from_row_slice(1, 3, &[0.0, 0.0, 1.0]),
///     jm.clone(), jm, None, DMatrix::from_element(1, 1, 0.25), DVector::from_element(1, 1.0),
///     0..1, vec![0], Options::default(),
/// ).unwrap();
/// let s = solver::free_end(&p, &mut Workspace::new()).unwrap();
/// approx::assert_relative_eq!(s.joint_stiffness, DMatrix::from_element(2, 2, 4.0), epsilon = 1e-12);
/// assert!(s.realizable && s.residual < 1e-12);
/// ```
pub fn free_end(problem: &Problem, ws: &mut Workspace) -> Result<Solution, Error> {
    let prepared = ws.prepare(problem)?;
    let (fitted, map) = fit_free_end(problem, &prepared, Method::FreeEnd, ws)?;
    let solution = finish(problem, &prepared, &map, fitted);
    ws.restore(prepared);
    solution
}

/// The fit of [`free_end`], reported under `method`, and its model map.
pub(crate) fn fit_free_end(
    problem: &Problem,
    prepared: &Prepared,
    method: Method,
    _ws: &mut Workspace,
) -> Result<(Fitted, ModelMap), Error> {
    let tol = problem.options.rank_tolerance;
    let a = Factors::new(&problem.a, tol, "a")?;
    // A = T U, so J_j = A^+ = U^+ T^+ factors as T' = U^+, U' = T^+:
    // P = (T'^T)^+ = U^T (U has full row rank), V = U'^T = (T^+)^T.
    let p = a.u.transpose();
    let x = fit_x(
        &a.t_pinv.transpose(),
        &problem.weights,
        &prepared.target_stiffness,
    )?;
    let joint_stiffness = congruence(&p, &x);
    let map = ModelMap::free_end(&a);
    let fitted = Fitted {
        method,
        joint_stiffness,
        rank: a.rank(),
        fitted_rows: problem.target_rows(),
        low_rank: Some((p, x)),
    };
    Ok((fitted, map))
}
