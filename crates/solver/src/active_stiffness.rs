//! Salisbury's active stiffness control, the paper's baseline.

use nalgebra::DMatrix;

use crate::dense::reshape;
use crate::model::{finish, joint_stiffness_from_fit};
use crate::workspace::{FitInfo, Scratch};
use crate::{Arms, Error, Method, Problem, Solution, Workspace};

/// Active stiffness control (Salisbury): `K_j = J_c^T K*_c J_c`, with `K*_c` the contact
/// block of `K*` and `J_c` the rows of `J_m` the contact targets (`contact_task_rows`).
/// It ignores the object and the other points, so the contact ends up stiffer than asked:
/// `(K*_c + K_o)^-1` instead of `C*_c` (METHOD.md sec. 1, 4).
///
/// Reports eq. (25)/(26) at this `K_j` (the free-end model without an object),
/// `rank = rank J_c` (= rank `J_m` when every task row is targeted) and
/// `realizable = rank == contact rows`.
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
/// let contact = Target::with_unit_weights(DMatrix::from_element(1, 1, 1.0 / 300.0))?;
/// let k_o = DMatrix::from_element(1, 1, 100.0);
/// let p = Problem::new(1, 1, &[contact], &[0], Some(&k_o), Options::default())?;
/// let jm = DMatrix::from_element(1, 1, 2.0);
/// let (j0, j1) = (DMatrix::from_row_slice(1, 2, &[2.0, 0.0]), DMatrix::from_row_slice(1, 2, &[0.0, 1.0]));
/// let s = solver::active_stiffness(&p, &Arms { j0: &j0, j1: &j1, a: &jm, jm: &jm }, &mut Workspace::new())?;
/// approx::assert_relative_eq!(s.joint_stiffness[(0, 0)], 4.0 * 300.0, epsilon = 1e-9);
/// // Springs in parallel: 300 + 100 N/m.
/// approx::assert_relative_eq!(s.evaluation.true_compliance.unwrap()[(0, 0)], 1.0 / 400.0, epsilon = 1e-12);
/// # Ok::<(), solver::Error>(())
/// ```
pub fn active_stiffness(
    problem: &Problem,
    arms: &Arms<'_>,
    ws: &mut Workspace,
) -> Result<Solution, Error> {
    arms.check(problem)?;
    let info = fit_active_stiffness(problem, arms, &mut ws.s, &mut ws.joint_stiffness)?;
    finish(problem, arms, info, ws)
}

/// The fit of [`active_stiffness`]: `K_j` into `k_j`, with `P = J_c^T`, `X = K*_c` left in
/// `s`.
pub(crate) fn fit_active_stiffness(
    problem: &Problem,
    arms: &Arms<'_>,
    s: &mut Scratch,
    k_j: &mut DMatrix<f64>,
) -> Result<FitInfo, Error> {
    let tol = problem.options().rank_tolerance;
    let rows = problem.contact_rows();
    let task_rows = problem.contact_task_rows();
    let (m, k) = (problem.dof(), rows.len());
    // P = J_c^T (m x k), X = K*_c (k x k).
    reshape(&mut s.p, m, k);
    for (c, &row) in task_rows.iter().enumerate() {
        for j in 0..m {
            s.p[(j, c)] = arms.jm[(row, j)];
        }
    }
    let x = &mut s.xfit.x;
    reshape(x, k, k);
    x.copy_from(
        &problem
            .target_stiffness()
            .view((rows.start, rows.start), (k, k)),
    );
    joint_stiffness_from_fit(s, k_j);
    let rank = s.fa.rank_of(&s.p, tol, "jm")?;
    Ok(FitInfo {
        method: Method::ActiveStiffness,
        rank,
        fitted_rows: k,
        low_rank: true,
    })
}
