//! The free-end multi-point variant: the paper's least squares with `J_j = A^+`.

use nalgebra::DMatrix;

use crate::dense::{copy_into, transpose_into};
use crate::fit::fit_x;
use crate::model::{finish, joint_stiffness_from_fit};
use crate::workspace::{FitInfo, Scratch};
use crate::{Arms, Error, Method, Problem, Solution, Workspace};

/// Multi-point stiffness with no object arm: `J_j = A^+` (m x r), model
/// `K = J_j^T K_j J_j`, and `K_j` from the weighted least squares (27)-(28) of
/// `||W (K* - K) W^T||_F`. The object, if any, is ignored in the fit (but not in the
/// evaluation). With `A` of full row rank this is `K_j = A^T K* A`.
///
/// Reports `rank = rank A^+`, model and residual of the free end.
///
/// # Errors
///
/// [`Arms::check`]'s errors; [`Error::NoConvergence`] if a decomposition fails.
///
/// # Examples
///
/// ```
/// use nalgebra::{DMatrix, DVector};
/// use solver::{Arms, Options, Problem, Target, Workspace};
/// // Contact only, J_m = [1, 1]: K_j = A^T K* A = 4 [[1, 1], [1, 1]].
/// let contact = Target::with_unit_weights(DMatrix::from_element(1, 1, 0.25))?;
/// let p = Problem::new(2, 1, &[contact], &[0], None, Options::default())?;
/// let jm = DMatrix::from_row_slice(1, 2, &[1.0, 1.0]);
/// let (j0, j1) = (DMatrix::from_row_slice(1, 3, &[1.0, 1.0, 0.0]), DMatrix::from_row_slice(1, 3, &[0.0, 0.0, 1.0]));
/// let s = solver::free_end(&p, &Arms { j0: &j0, j1: &j1, a: &jm, jm: &jm }, &mut Workspace::new())?;
/// approx::assert_relative_eq!(s.joint_stiffness, DMatrix::from_element(2, 2, 4.0), epsilon = 1e-12);
/// assert!(s.realizable && s.residual < 1e-12);
/// # Ok::<(), solver::Error>(())
/// ```
pub fn free_end(problem: &Problem, arms: &Arms<'_>, ws: &mut Workspace) -> Result<Solution, Error> {
    arms.check(problem)?;
    let info = fit_free_end(
        problem,
        arms,
        &mut ws.s,
        &mut ws.joint_stiffness,
        Method::FreeEnd,
    )?;
    finish(problem, arms, info, ws)
}

/// The fit of [`free_end`], reported under `method`: `K_j` into `k_j`, `P`, `X` left in
/// `s`.
pub(crate) fn fit_free_end(
    problem: &Problem,
    arms: &Arms<'_>,
    s: &mut Scratch,
    k_j: &mut DMatrix<f64>,
    method: Method,
) -> Result<FitInfo, Error> {
    let tol = problem.options().rank_tolerance;
    let r = problem.target_rows();
    let rank = s.fa.rank_of(arms.a, tol, "a")?;
    if rank == r {
        // A of full row rank r: J_j = A^+ has full column rank and K_j = A^T K* A;
        // P = A^T, X = K*.
        transpose_into(&mut s.p, arms.a);
        copy_into(&mut s.xfit.x, problem.target_stiffness());
    } else {
        // A = T U, so J_j = A^+ = U^+ T^+ factors as T' = U^+, U' = T^+:
        // P = (T'^T)^+ = U^T (U has full row rank), V = U'^T = (T^+)^T.
        s.fa.compute(arms.a, tol, "a")?;
        transpose_into(&mut s.p, &s.fa.u);
        transpose_into(&mut s.v, &s.fa.t_pinv);
        fit_x(
            &s.v,
            problem.weights(),
            problem.target_stiffness(),
            &mut s.xfit,
        )?;
    }
    joint_stiffness_from_fit(s, k_j);
    Ok(FitInfo {
        method,
        rank,
        fitted_rows: r,
        low_rank: true,
    })
}
