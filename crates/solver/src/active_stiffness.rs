//! Salisbury's active stiffness control, the paper's baseline.

use crate::linalg::{Factors, mul, tr_mul};
use crate::model::{Fitted, ModelMap, finish};
use crate::problem::{Prepared, symmetrized};
use crate::{Error, Method, Problem, Solution, Workspace};

/// Active stiffness control (Salisbury): `K_j = J_c^T K*_c J_c`, with `K*_c` the contact
/// block of `K*` and `J_c` the rows of `J_m` the contact targets (`contact_task_rows`).
/// It ignores the object and the other points, so the contact ends up stiffer than asked:
/// `(K*_c + K_o)^-1` instead of `C*_c` (METHOD.md sec. 1, 4).
///
/// Reports eq. (25)/(26) at this `K_j` (the free-end model without an object),
/// `rank = rank J_c` (= rank `J_m` when every task row is targeted) and
/// `realizable = rank == contact_rows.len()`.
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
/// let jm = DMatrix::from_element(1, 1, 2.0);
/// let p = Problem::new(
///     DMatrix::from_row_slice(1, 2, &[2.0, 0.0]), DMatrix::from_row_slice(1, 2, &[0.0, 1.0]),
///     jm.clone(), jm, Some(DMatrix::from_element(1, 1, 100.0)),
///     DMatrix::from_element(1, 1, 1.0 / 300.0), DVector::from_element(1, 1.0),
///     0..1, vec![0], Options::default(),
/// ).unwrap();
/// let s = solver::active_stiffness(&p, &mut Workspace::new()).unwrap();
/// approx::assert_relative_eq!(s.joint_stiffness[(0, 0)], 4.0 * 300.0, epsilon = 1e-9);
/// // Springs in parallel: 300 + 100 N/m.
/// approx::assert_relative_eq!(s.evaluation.true_compliance.unwrap()[(0, 0)], 1.0 / 400.0, epsilon = 1e-12);
/// ```
pub fn active_stiffness(problem: &Problem, ws: &mut Workspace) -> Result<Solution, Error> {
    let prepared = ws.prepare(problem)?;
    let solution = fit_active_stiffness(problem, &prepared).and_then(|fitted| {
        let map = if problem.object_stiffness.is_some() {
            ModelMap::paper(problem, &prepared)?
        } else {
            let tol = problem.options.rank_tolerance;
            ModelMap::free_end(&Factors::new(&problem.a, tol, "a")?)
        };
        finish(problem, &prepared, &map, fitted)
    });
    ws.restore(prepared);
    solution
}

/// The `K_j` of [`active_stiffness`] (no model).
pub(crate) fn fit_active_stiffness(
    problem: &Problem,
    prepared: &Prepared,
) -> Result<Fitted, Error> {
    let tol = problem.options.rank_tolerance;
    let rows = problem.contact_rows.clone();
    let jc = problem.jm.select_rows(problem.contact_task_rows.iter());
    let kc = prepared
        .target_stiffness
        .view((rows.start, rows.start), (rows.len(), rows.len()))
        .into_owned();
    let joint_stiffness = symmetrized(tr_mul(&jc, &mul(&kc, &jc)));
    let rank = Factors::new(&jc, tol, "jm")?.rank();
    Ok(Fitted {
        method: Method::ActiveStiffness,
        joint_stiffness,
        rank,
        fitted_rows: rows.len(),
        low_rank: Some((jc.transpose(), kc)),
    })
}
