//! The paper's method, eq. (22)-(31).

use crate::fit::{congruence, fit_x};
use crate::free_end::fit_free_end;
use crate::linalg::Factors;
use crate::model::{Fitted, ModelMap, finish};
use crate::problem::Prepared;
use crate::{Error, Method, Problem, Solution, Workspace};

/// The paper's joint stiffness (eq. 22-31): `J = J_0^+ + J_1^+` (23) split into `J_j` (first m
/// rows) and `J_o` (last l) (24), then the weighted least squares (27)-(28) of
/// `G = ||W (K* - J_o^T K_o J_o - J_j^T K_j J_j) W^T||_F` (26) through the rank-revealing
/// full-rank factorisation `J_j = T U` (a QR when it certifies full rank, else the SVD),
/// with `rank_tolerance`. When
/// `rank J_j = r` this is eq. (30) and `G = 0` (`realizable`). `C_j = K_j^+` (31).
///
/// Reports `rank = rank J_j`. Without an object (`object_stiffness: None`) this is
/// [`free_end`](crate::free_end) (DESIGN.md), reported as [`Method::Paper`].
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
/// // One joint pushing a 1-D object of 100 N/m; target contact stiffness 300 N/m.
/// let jm = DMatrix::from_element(1, 1, 1.0);
/// let p = Problem::new(
///     DMatrix::from_row_slice(1, 2, &[1.0, 0.0]), DMatrix::from_row_slice(1, 2, &[0.0, 1.0]),
///     jm.clone(), jm, Some(DMatrix::from_element(1, 1, 100.0)),
///     DMatrix::from_element(1, 1, 1.0 / 300.0), DVector::from_element(1, 1.0),
///     0..1, vec![0], Options::default(),
/// ).unwrap();
/// let s = solver::paper(&p, &mut Workspace::new()).unwrap();
/// // K_j = J_m^T (K*_c - K_o) J_m = 200; the closed chain then shows C*.
/// approx::assert_relative_eq!(s.joint_stiffness[(0, 0)], 200.0, epsilon = 1e-9);
/// approx::assert_relative_eq!(s.evaluation.true_compliance.unwrap()[(0, 0)], 1.0 / 300.0, epsilon = 1e-12);
/// ```
pub fn paper(problem: &Problem, ws: &mut Workspace) -> Result<Solution, Error> {
    let prepared = ws.prepare(problem)?;
    let (fitted, map) = fit_paper(problem, &prepared, ws)?;
    let solution = finish(problem, &prepared, &map, fitted);
    ws.restore(prepared);
    solution
}

/// The fit of [`paper`] and the model map it used.
pub(crate) fn fit_paper(
    problem: &Problem,
    prepared: &Prepared,
    ws: &mut Workspace,
) -> Result<(Fitted, ModelMap), Error> {
    if problem.object_stiffness.is_none() {
        return fit_free_end(problem, prepared, Method::Paper, ws);
    }
    let tol = problem.options.rank_tolerance;
    let map = ModelMap::paper(problem, prepared)?;
    // J_j = T U: P = (T^T)^+ = (T^+)^T, V = U^T.
    let f = Factors::new(&map.jj, tol, "j_j")?;
    let d = map.arm_target(&prepared.target_stiffness);
    let p = f.t_pinv.transpose();
    let x = fit_x(&f.u.transpose(), &problem.weights, &d)?;
    let joint_stiffness = congruence(&p, &x);
    let fitted = Fitted {
        method: Method::Paper,
        joint_stiffness,
        rank: f.rank(),
        fitted_rows: problem.target_rows(),
        low_rank: Some((p, x)),
    };
    Ok((fitted, map))
}
