//! The exact closed-chain variant (METHOD.md sec. 5).

use nalgebra::DMatrix;

use crate::band::band_top;
use crate::dense::{congruence_into, mul_into, symmetrize, tr_congruence_into};
use crate::fit::fit_x;
use crate::model::finish;
use crate::problem::mean_target_joint_stiffness;
use crate::workspace::{FitInfo, Scratch};
use crate::{Arms, Error, Method, Problem, Solution, Workspace};

/// Joint stiffness that makes the *true* closed-chain compliance meet the target
/// (METHOD.md sec. 5): `C_theta` minimises `||W (C* - A C_theta A^T) W^T||_F` by the
/// least squares of eq. (27)-(28) with `A^T` in the role of `J_j`; then
/// `K_theta = C_theta^+ + k_null (I - A^+ A)` and `K_j = K_theta - J_m^T K_o J_m`.
/// `C_theta^+` takes the smooth rank decision ([`rank_weight`](crate::rank_weight)): an
/// eigenvalue of `C_theta` in the band `(1, RANK_BAND] * rank_tolerance` of the largest
/// enters with a weight between 0 and 1, so `K_j` does not jump where the rank of
/// `C_theta` changes (outside the band: the hard cut's pseudo-inverse, unchanged).
/// `k_null` = [`Options::null_space_stiffness`](crate::Options), default
/// `mean(diag(A^T K* A))`, gives the self-motion a positive stiffness.
///
/// When `A` has full row rank (`rank A = r`) the closed chain shows `C_true = C*` exactly.
/// Reports eq. (25)/(26) at this `K_j` (the free-end model without an object) and
/// `rank = rank A`.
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
/// // Two joints, one 1-D contact with a 100 N/m object, target 1/300 m/N.
/// let contact = Target::with_unit_weights(DMatrix::from_element(1, 1, 1.0 / 300.0))?;
/// let k_o = DMatrix::from_element(1, 1, 100.0);
/// let p = Problem::new(2, 1, &[contact], &[0], Some(&k_o), Options::default())?;
/// let jm = DMatrix::from_row_slice(1, 2, &[1.0, 1.0]);
/// let (j0, j1) = (DMatrix::from_row_slice(1, 3, &[1.0, 1.0, 0.0]), DMatrix::from_row_slice(1, 3, &[0.0, 0.0, 1.0]));
/// let s = solver::exact(&p, &Arms { j0: &j0, j1: &j1, a: &jm, jm: &jm }, &mut Workspace::new())?;
/// approx::assert_relative_eq!(s.evaluation.true_compliance.unwrap()[(0, 0)], 1.0 / 300.0, epsilon = 1e-12);
/// assert!(s.evaluation.stable);
/// # Ok::<(), solver::Error>(())
/// ```
pub fn exact(problem: &Problem, arms: &Arms<'_>, ws: &mut Workspace) -> Result<Solution, Error> {
    arms.check(problem)?;
    let info = fit_exact(problem, arms, &mut ws.s, &mut ws.joint_stiffness)?;
    finish(problem, arms, info, ws)
}

/// The `K_j` of [`exact`] into `k_j`.
pub(crate) fn fit_exact(
    problem: &Problem,
    arms: &Arms<'_>,
    s: &mut Scratch,
    k_j: &mut DMatrix<f64>,
) -> Result<FitInfo, Error> {
    let tol = problem.options().rank_tolerance;
    let m = problem.dof();
    s.fa.compute(arms.a, tol, "a")?;
    // A = T U, so J_j = A^T = U^T T^T factors as T' = U^T, U' = T^T:
    // P = (T'^T)^+ = U^+, V = U'^T = T.
    fit_x(
        &s.fa.t,
        problem.weights(),
        problem.target_compliance(),
        &mut s.xfit,
    )?;
    let k_null = match problem.options().null_space_stiffness {
        Some(k) => k,
        None => mean_target_joint_stiffness(problem, arms.a, &mut s.tmp, &mut s.tmp2),
    };
    // Null space of A: k_null (I - A^+ A) = k_null (I - U^+ U).
    mul_into(k_j, &s.fa.u_pinv, &s.fa.u);
    for (i, x) in k_j.as_mut_slice().iter_mut().enumerate() {
        let diagonal = if i % (m + 1) == 0 { 1.0 } else { 0.0 };
        *x = k_null * (diagonal - *x);
    }
    if s.fa.u_orthonormal {
        // C_theta = U^T X U with orthonormal rows U: C_theta^+ = U^T X^+ U, and the singular
        // values of C_theta are those of X (same tolerance).
        s.sym
            .compute(&s.xfit.x, band_top(tol), "closed_chain_compliance")?;
        s.sym.smooth_pseudo_inverse_into(&mut s.tmp2, tol);
        tr_congruence_into(&mut s.c_theta_pinv, &s.fa.u, &s.tmp2, &mut s.tmp);
    } else {
        congruence_into(&mut s.tmp2, &s.fa.u_pinv, &s.xfit.x, &mut s.tmp);
        s.sym
            .compute(&s.tmp2, band_top(tol), "closed_chain_compliance")?;
        s.sym.smooth_pseudo_inverse_into(&mut s.c_theta_pinv, tol);
    }
    *k_j += &s.c_theta_pinv;
    if problem.object_stiffness().is_some() {
        problem.object_joint_stiffness_into(arms.jm, &mut s.object_joint, &mut s.tmp);
        *k_j -= &s.object_joint;
    }
    symmetrize(k_j);
    Ok(FitInfo {
        method: Method::Exact,
        rank: s.fa.rank(),
        fitted_rows: problem.target_rows(),
        low_rank: false,
    })
}
