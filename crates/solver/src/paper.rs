//! The paper's method, eq. (22)-(31).

use nalgebra::DMatrix;

use crate::dense::{copy_into, transpose_into};
use crate::fit::fit_x;
use crate::free_end::fit_free_end;
use crate::model::{finish, joint_stiffness_from_fit, paper_map};
use crate::workspace::{FitInfo, Scratch};
use crate::{Arms, Error, Method, Problem, Solution, Workspace};

/// The paper's joint stiffness (eq. 22-31): `J = J_0^+ + J_1^+` (23) split into `J_j` (first m
/// rows) and `J_o` (last l) (24), then the weighted least squares (27)-(28) of
/// `G = ||W (K* - J_o^T K_o J_o - J_j^T K_j J_j) W^T||_F` (26) through the rank-revealing
/// full-rank factorisation `J_j = T U` (a QR when it certifies full rank, else the SVD),
/// with `rank_tolerance`. When `rank J_j = r` this is eq. (30) and `G = 0` (`realizable`).
/// `C_j = K_j^+` (31).
///
/// Reports `rank = rank J_j`. Without an object this is [`free_end`](crate::free_end)
/// (DESIGN.md), reported as [`Method::Paper`].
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
/// // One joint pushing a 1-D object of 100 N/m; target contact stiffness 300 N/m.
/// let contact = Target::with_unit_weights(DMatrix::from_element(1, 1, 1.0 / 300.0))?;
/// let k_o = DMatrix::from_element(1, 1, 100.0);
/// let p = Problem::new(1, 1, &[contact], &[0], Some(&k_o), Options::default())?;
/// let (j0, j1) = (DMatrix::from_row_slice(1, 2, &[1.0, 0.0]), DMatrix::from_row_slice(1, 2, &[0.0, 1.0]));
/// let jm = DMatrix::from_element(1, 1, 1.0);
/// let arms = Arms { j0: &j0, j1: &j1, a: &jm, jm: &jm };
/// let s = solver::paper(&p, &arms, &mut Workspace::new())?;
/// // K_j = J_m^T (K*_c - K_o) J_m = 200; the closed chain then shows C*.
/// approx::assert_relative_eq!(s.joint_stiffness[(0, 0)], 200.0, epsilon = 1e-9);
/// approx::assert_relative_eq!(s.evaluation.true_compliance.unwrap()[(0, 0)], 1.0 / 300.0, epsilon = 1e-12);
/// # Ok::<(), solver::Error>(())
/// ```
pub fn paper(problem: &Problem, arms: &Arms<'_>, ws: &mut Workspace) -> Result<Solution, Error> {
    arms.check(problem)?;
    let info = fit_paper(problem, arms, &mut ws.s, &mut ws.joint_stiffness)?;
    finish(problem, arms, info, ws)
}

/// The fit of [`paper`]: `K_j` into `k_j`, `P`, `X` left in `s` (`K_j = P X P^T`).
pub(crate) fn fit_paper(
    problem: &Problem,
    arms: &Arms<'_>,
    s: &mut Scratch,
    k_j: &mut DMatrix<f64>,
) -> Result<FitInfo, Error> {
    if problem.object_stiffness().is_none() {
        return fit_free_end(problem, arms, s, k_j, Method::Paper);
    }
    let tol = problem.options().rank_tolerance;
    let r = problem.target_rows();
    paper_map(problem, arms, s)?;
    // D = K* - J_o^T K_o J_o, the stiffness the arm must supply.
    copy_into(&mut s.d, problem.target_stiffness());
    s.d -= &s.object_term;
    let rank = s.fj.pseudo_inverse_of(&s.jj, tol, "j_j", &mut s.v)?;
    if rank == r {
        // Realizable (J_j of full column rank r): eq. (30), K_j = (J_j^+)^T D J_j^+, the
        // weighted optimum whatever W; P = (J_j^+)^T, X = D.
        transpose_into(&mut s.p, &s.v);
        copy_into(&mut s.xfit.x, &s.d);
    } else {
        // J_j = T U: P = (T^T)^+ = (T^+)^T, V = U^T, and eq. (27)-(28).
        s.fj.compute(&s.jj, tol, "j_j")?;
        transpose_into(&mut s.p, &s.fj.t_pinv);
        transpose_into(&mut s.v, &s.fj.u);
        fit_x(&s.v, problem.weights(), &s.d, &mut s.xfit)?;
    }
    joint_stiffness_from_fit(s, k_j);
    Ok(FitInfo {
        method: Method::Paper,
        rank,
        fitted_rows: r,
        low_rank: true,
    })
}
