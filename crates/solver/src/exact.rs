//! The exact closed-chain variant (METHOD.md sec. 5).

use nalgebra::DMatrix;

use crate::fit::{congruence, fit_x};
use crate::linalg::{Factors, Symmetric, mul, tr_mul};
use crate::model::{Fitted, ModelMap, finish};
use crate::problem::{Prepared, symmetrized};
use crate::{Error, Method, Problem, Solution, Workspace};

/// Joint stiffness that makes the *true* closed-chain compliance meet the target
/// (METHOD.md sec. 5): `C_theta` minimises `||W (C* - A C_theta A^T) W^T||_F` by the
/// least squares of eq. (27)-(28) with `A^T` in the role of `J_j`; then
/// `K_theta = C_theta^+ + k_null (I - A^+ A)` and `K_j = K_theta - J_m^T K_o J_m`.
/// `k_null` = [`Options::null_space_stiffness`](crate::Options), default
/// `mean(diag(A^T K* A))`, gives the self-motion a positive stiffness.
///
/// When `A` has full row rank (`rank A = r`) the closed chain shows `C_true = C*` exactly.
/// Reports eq. (25)/(26) at this `K_j` (the free-end model without an object) and
/// `rank = rank A`.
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
/// // Two joints, one 1-D contact with a 100 N/m object, target 1/300 m/N.
/// let jm = DMatrix::from_row_slice(1, 2, &[1.0, 1.0]);
/// let p = Problem::new(
///     DMatrix::from_row_slice(1, 3, &[1.0, 1.0, 0.0]), DMatrix::from_row_slice(1, 3, &[0.0, 0.0, 1.0]),
///     jm.clone(), jm, Some(DMatrix::from_element(1, 1, 100.0)),
///     DMatrix::from_element(1, 1, 1.0 / 300.0), DVector::from_element(1, 1.0),
///     0..1, vec![0], Options::default(),
/// ).unwrap();
/// let s = solver::exact(&p, &mut Workspace::new()).unwrap();
/// approx::assert_relative_eq!(s.evaluation.true_compliance.unwrap()[(0, 0)], 1.0 / 300.0, epsilon = 1e-12);
/// assert!(s.evaluation.stable);
/// ```
pub fn exact(problem: &Problem, ws: &mut Workspace) -> Result<Solution, Error> {
    let prepared = ws.prepare(problem)?;
    let solution = fit_exact(problem, &prepared).and_then(|(fitted, a)| {
        let map = ModelMap::for_problem(problem, &prepared, &a)?;
        finish(problem, &prepared, &map, fitted)
    });
    ws.restore(prepared);
    solution
}

/// The `K_j` of [`exact`] (no model) and the factors of `A` it used.
pub(crate) fn fit_exact(
    problem: &Problem,
    prepared: &Prepared,
) -> Result<(Fitted, Factors), Error> {
    let tol = problem.options.rank_tolerance;
    let m = problem.dof();
    let a = Factors::new(&problem.a, tol, "a")?;
    // A = T U, so J_j = A^T = U^T T^T factors as T' = U^T, U' = T^T:
    // P = (T'^T)^+ = U^+, V = U'^T = T.
    let x = fit_x(&a.t, &problem.weights, &problem.target_compliance)?;
    let k_null = match problem.options.null_space_stiffness {
        Some(k) => k,
        None => {
            let akt = tr_mul(&problem.a, &mul(&prepared.target_stiffness, &problem.a));
            akt.trace() / m as f64
        }
    };
    // Null space of A: I - A^+ A = I - U^+ U.
    let mut k_theta = (DMatrix::identity(m, m) - mul(&a.u_pinv, &a.u)) * k_null;
    if a.u_orthonormal {
        // C_theta = U^T X U with orthonormal rows U: C_theta^+ = U^T X^+ U, and the singular
        // values of C_theta are those of X (same tolerance).
        let x_pinv = Symmetric::new(&x, tol, "closed_chain_compliance")?.pseudo_inverse(tol);
        k_theta += congruence(&a.u.transpose(), &x_pinv);
    } else {
        let c_theta = congruence(&a.u_pinv, &x);
        k_theta += Symmetric::new(&c_theta, tol, "closed_chain_compliance")?.pseudo_inverse(tol);
    }
    let mut joint_stiffness = k_theta;
    if problem.object_stiffness.is_some() {
        let jm = &problem.jm;
        joint_stiffness -= tr_mul(jm, &mul(&prepared.object_stiffness, jm));
    }
    let joint_stiffness = symmetrized(joint_stiffness);
    let fitted = Fitted {
        method: Method::Exact,
        joint_stiffness,
        rank: a.rank(),
        fitted_rows: problem.target_rows(),
        low_rank: None,
    };
    Ok((fitted, a))
}
