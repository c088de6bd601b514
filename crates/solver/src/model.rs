//! The paper's model stiffness (25), its residual (26), and the tail every method's
//! [`Solution`] shares.

use nalgebra::{DMatrix, DVector};

use crate::dense::{congruence_into, reshape, reshape_zeros, tr_congruence_into};
use crate::evaluate::evaluate_into;
use crate::linalg::Factors;
use crate::workspace::{FitInfo, Scratch};
use crate::{Arms, Error, Method, Problem, Solution, Workspace};

/// `out = M^+` through the columns of `M` that are not exactly zero: with `M = N S^T` (S
/// selects the nonzero columns, orthonormally) `M^+ = S N^+`, and N has the same singular
/// values, so the rank decision is the same, for a smaller decomposition. METHOD.md's
/// virtual arms are full of such columns: `J_0 = [A' | 0]` has none in the object arm,
/// `J_1` none for the joints proximal to every virtual point. (Exact zeros of the input,
/// not computed values; a NaN counts as nonzero and is reported by the factorisation.)
#[allow(
    clippy::too_many_arguments,
    reason = "the matrix, its output and the three buffers it reuses"
)]
fn pseudo_inverse_nonzero_columns(
    m: &DMatrix<f64>,
    tol: f64,
    what: &'static str,
    f: &mut Factors,
    nonzero: &mut Vec<usize>,
    reduced: &mut DMatrix<f64>,
    reduced_pinv: &mut DMatrix<f64>,
    out: &mut DMatrix<f64>,
) -> Result<(), Error> {
    let (r, n) = m.shape();
    nonzero.clear();
    nonzero.extend((0..n).filter(|&j| m.column(j).iter().any(|x| *x != 0.0)));
    if nonzero.len() == n {
        f.compute(m, tol, what)?;
        f.pseudo_inverse_into(out);
        return Ok(());
    }
    reshape(reduced, r, nonzero.len());
    for (i, &j) in nonzero.iter().enumerate() {
        reduced.column_mut(i).copy_from(&m.column(j));
    }
    f.compute(reduced, tol, what)?;
    f.pseudo_inverse_into(reduced_pinv);
    reshape_zeros(out, n, r);
    for (i, &j) in nonzero.iter().enumerate() {
        for c in 0..r {
            out[(j, c)] = reduced_pinv[(i, c)];
        }
    }
    Ok(())
}

/// Eq. (23)-(24) and the object's part of (25): `J = J_0^+ + J_1^+`, `J_j` (its first m
/// rows, into `s.jj`), `J_o` (the last l, `s.jo`) and `J_o^T K_o J_o` (`s.object_term`).
pub(crate) fn paper_map(problem: &Problem, arms: &Arms<'_>, s: &mut Scratch) -> Result<(), Error> {
    let tol = problem.options().rank_tolerance;
    let (m, l, r) = (problem.dof(), problem.task_dim(), problem.target_rows());
    pseudo_inverse_nonzero_columns(
        arms.j0,
        tol,
        "j0",
        &mut s.f0,
        &mut s.nonzero,
        &mut s.reduced,
        &mut s.reduced_pinv,
        &mut s.j,
    )?;
    pseudo_inverse_nonzero_columns(
        arms.j1,
        tol,
        "j1",
        &mut s.f1,
        &mut s.nonzero,
        &mut s.reduced,
        &mut s.reduced_pinv,
        &mut s.tmp,
    )?;
    s.j += &s.tmp;
    reshape(&mut s.jj, m, r);
    reshape(&mut s.jo, l, r);
    for c in 0..r {
        let col = &s.j.as_slice()[c * (m + l)..(c + 1) * (m + l)];
        s.jj.as_mut_slice()[c * m..(c + 1) * m].copy_from_slice(&col[..m]);
        s.jo.as_mut_slice()[c * l..(c + 1) * l].copy_from_slice(&col[m..]);
    }
    match problem.object_stiffness() {
        Some(k_o) => tr_congruence_into(&mut s.object_term, &s.jo, k_o, &mut s.tmp),
        None => reshape_zeros(&mut s.object_term, r, r),
    }
    Ok(())
}

/// The map `K_j -> K` a method reports: eq. (25) (`J_j^T K_j J_j + J_o^T K_o J_o`) with an
/// object; without one, and always for `free-end`, `J_j = A^+` and no object term (without
/// an object `paper` is `free-end`). Leaves `J_j` in `s.jj` and the object term in
/// `s.object_term`.
pub(crate) fn model_map(
    problem: &Problem,
    arms: &Arms<'_>,
    method: Method,
    s: &mut Scratch,
) -> Result<(), Error> {
    if problem.object_stiffness().is_some() && method != Method::FreeEnd {
        return paper_map(problem, arms, s);
    }
    let r = problem.target_rows();
    s.fa.compute(arms.a, problem.options().rank_tolerance, "a")?;
    s.fa.pseudo_inverse_into(&mut s.jj);
    reshape_zeros(&mut s.object_term, r, r);
    Ok(())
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

/// The whole [`Solution`] of the fit just made (its `K_j` in `ws.joint_stiffness`, `info`):
/// `C_j` (31), the model (25) at `K_j` with the method's map, `G` (26) and the evaluation.
pub(crate) fn finish(
    problem: &Problem,
    arms: &Arms<'_>,
    info: FitInfo,
    ws: &mut Workspace,
) -> Result<Solution, Error> {
    let tol = problem.options().rank_tolerance;
    ws.fit = info;
    evaluate_into(
        problem,
        arms,
        &ws.joint_stiffness,
        info.low_rank,
        true,
        &mut ws.s,
        &mut ws.evaluation,
    )?;
    let evaluation = ws.evaluation.clone();
    let s = &mut ws.s;
    // C_j = K_j^+ from the decomposition of sym(K_j) the evaluation made.
    let mut joint_compliance = DMatrix::zeros(0, 0);
    s.sym_j.pseudo_inverse_into(&mut joint_compliance, tol);
    let k_j = ws.joint_stiffness.clone();
    // The model's map (the paper's with an object, the free end's without) at K_j.
    model_map(problem, arms, info.method, s)?;
    let mut model_stiffness = DMatrix::zeros(0, 0);
    tr_congruence_into(&mut model_stiffness, &s.jj, &k_j, &mut s.tmp);
    model_stiffness += &s.object_term;
    let residual = residual(
        problem.weights(),
        problem.target_stiffness(),
        &model_stiffness,
    );
    Ok(Solution {
        method: info.method,
        joint_stiffness: k_j,
        joint_compliance,
        target_stiffness: problem.target_stiffness().clone(),
        model_stiffness,
        residual,
        rank: info.rank,
        realizable: info.rank == info.fitted_rows,
        evaluation,
    })
}

/// `out = P X P^T` from the fit's `s.p` and `s.xfit.x`.
pub(crate) fn joint_stiffness_from_fit(s: &mut Scratch, out: &mut DMatrix<f64>) {
    congruence_into(out, &s.p, &s.xfit.x, &mut s.tmp);
}
