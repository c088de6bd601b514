//! The paper's model stiffness (25), its residual (26), and the tail every method's
//! [`Solution`] shares.

use nalgebra::{DMatrix, DVector};

use crate::dense::{congruence_into, mul_into, norm, reshape, reshape_zeros, tr_congruence_into};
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
    nonzero.extend(
        m.as_slice()
            .chunks_exact(r.max(1))
            .enumerate()
            .filter(|(_, c)| c.iter().any(|x| *x != 0.0))
            .map(|(j, _)| j),
    );
    if nonzero.len() == n {
        f.pseudo_inverse_of(m, tol, what, out)?;
        return Ok(());
    }
    reshape(reduced, r, nonzero.len());
    for (i, &j) in nonzero.iter().enumerate() {
        reduced.as_mut_slice()[i * r..(i + 1) * r]
            .copy_from_slice(&m.as_slice()[j * r..(j + 1) * r]);
    }
    f.pseudo_inverse_of(reduced, tol, what, reduced_pinv)?;
    reshape_zeros(out, n, r);
    let (od, pd, k) = (out.as_mut_slice(), reduced_pinv.as_slice(), nonzero.len());
    for c in 0..r {
        for (i, &j) in nonzero.iter().enumerate() {
            od[c * n + j] = pd[c * k + i];
        }
    }
    Ok(())
}

/// `J_1^+` into `s.tmp` through the block structure eq. (10) gives `J_1`, when it has it
/// exactly and the structure certifies full row rank; `false` (nothing written) otherwise,
/// and the general route runs.
///
/// With the contact's rows last and exactly `[0 | E]` (E: the rows of `I_l` the contact
/// targets), and the columns split into the targeted object columns and the rest (`F`),
/// `J_1 = [[B', S], [0, I_k]]` up to a column permutation, B' the other points' rows in
/// the columns `F`. If B' has full row rank, `J_1^+ = [[B'^+, -B'^+ S], [0, I_k]]` (the
/// Penrose conditions hold), so only the small B' (v x |F|, v the other points' rows) is
/// decomposed instead of all of `J_1`. The rank decision is the SVD's: `J_1 J_1^T =
/// L blockdiag(B' B'^T, I) L^T` with `L = [[I, S], [0, I]]`, so
/// `sigma_min(J_1) >= min(sigma_min(B'), 1) / (1 + |S|)`, and when
/// `min(sigma_min(B'), 1) / ((1 + |S|_F) |J_1|_F) > rank_tolerance` the full row rank is
/// certified (else the general route decides).
fn structured_j1_pseudo_inverse(
    problem: &Problem,
    j1: &DMatrix<f64>,
    s: &mut Scratch,
) -> Result<bool, Error> {
    let (m, l, r) = (problem.dof(), problem.task_dim(), problem.target_rows());
    let contact = problem.contact_rows();
    let task_rows = problem.contact_task_rows();
    let (v, k) = (contact.start, contact.len());
    let n = m + l;
    let d = j1.as_slice();
    // Exactly [0 | E] on the contact's rows.
    for (i, row) in contact.clone().enumerate() {
        for c in 0..n {
            let expected = if c >= m && c - m == task_rows[i] {
                1.0
            } else {
                0.0
            };
            if d[c * r + row] != expected {
                return Ok(false);
            }
        }
    }
    // F: every joint column, then the object columns the contact does not target.
    s.nonzero.clear();
    s.nonzero.extend(0..m);
    s.nonzero
        .extend((0..l).filter(|t| !task_rows.contains(t)).map(|t| m + t));
    let free = s.nonzero.len();
    reshape_zeros(&mut s.tmp, n, r);
    if v > 0 {
        // B' (v x |F|) into s.b1, S (v x k) into s.s1.
        reshape(&mut s.b1, v, free);
        for (jj, &c) in s.nonzero.iter().enumerate() {
            s.b1.as_mut_slice()[jj * v..(jj + 1) * v].copy_from_slice(&d[c * r..c * r + v]);
        }
        reshape(&mut s.s1, v, k);
        for (i, &t) in task_rows.iter().enumerate() {
            let c = m + t;
            s.s1.as_mut_slice()[i * v..(i + 1) * v].copy_from_slice(&d[c * r..c * r + v]);
        }
        let tol = problem.options().rank_tolerance;
        let rank = s.f1.pseudo_inverse_of(&s.b1, tol, "j1", &mut s.b1_pinv)?;
        let certificate =
            s.f1.sigma_min.min(1.0) / ((1.0 + norm(&s.s1)) * norm(j1).max(f64::MIN_POSITIVE));
        // (A NaN certificate is not certified either.)
        if rank != v || certificate.partial_cmp(&tol) != Some(std::cmp::Ordering::Greater) {
            return Ok(false);
        }
        // -B'^+ S (|F| x k).
        mul_into(&mut s.b1s, &s.b1_pinv, &s.s1);
        let (bp, bs) = (s.b1_pinv.as_slice(), s.b1s.as_slice());
        let out = s.tmp.as_mut_slice();
        for (jj, &row) in s.nonzero.iter().enumerate() {
            for c in 0..v {
                out[c * n + row] = bp[c * free + jj];
            }
            for i in 0..k {
                out[(v + i) * n + row] = -bs[i * free + jj];
            }
        }
    }
    let out = s.tmp.as_mut_slice();
    for (i, &t) in task_rows.iter().enumerate() {
        out[(v + i) * n + m + t] = 1.0;
    }
    Ok(true)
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
    if !structured_j1_pseudo_inverse(problem, arms.j1, s)? {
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
    }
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Options, Target};

    /// A J_1 with eq. (10)'s contact rows `[0 | E]` (the contact targeting rows 0 and 2 of
    /// l = 3) below two rows of another point, the other entries deterministic and generic.
    fn j1(m: usize, with_point: bool) -> (Problem, DMatrix<f64>) {
        let l = 3;
        let task_rows = [0, 2];
        let v = if with_point { 2 } else { 0 };
        let r = v + task_rows.len();
        let mut j1 = DMatrix::zeros(r, m + l);
        for row in 0..v {
            for c in 0..m + l {
                // Joints proximal to the point (the first two) do not enter J_1.
                if c >= 2 {
                    j1[(row, c)] = ((row * 7 + c * 3 + 1) as f64 * 0.61).sin();
                }
            }
        }
        for (i, &t) in task_rows.iter().enumerate() {
            j1[(v + i, m + t)] = 1.0;
        }
        let mut targets = Vec::new();
        if with_point {
            targets.push(Target::with_unit_weights(DMatrix::identity(2, 2) * 0.01).unwrap());
        }
        targets.push(Target::with_unit_weights(DMatrix::identity(2, 2) * 0.02).unwrap());
        let p = Problem::new(m, l, &targets, &task_rows, None, Options::default()).unwrap();
        (p, j1)
    }

    #[test]
    fn structured_j1_pseudo_inverse_is_the_moore_penrose_inverse() {
        for (m, with_point) in [(5, true), (4, false), (7, true)] {
            let (p, j1) = j1(m, with_point);
            let mut s = Scratch::default();
            assert!(structured_j1_pseudo_inverse(&p, &j1, &mut s).unwrap());
            let (general, rank) = crate::pseudo_inverse(&j1, 1e-9);
            assert_eq!(rank, j1.nrows());
            approx::assert_relative_eq!(s.tmp, general, epsilon = 1e-13);
            // Penrose: J J^+ J = J.
            approx::assert_relative_eq!(&j1 * &s.tmp * &j1, j1, epsilon = 1e-13);
        }
        // Not the structure (a contact row touches a joint column): the general route.
        let (p, mut j1) = j1(5, true);
        j1[(3, 0)] = 1e-3;
        let mut s = Scratch::default();
        assert!(!structured_j1_pseudo_inverse(&p, &j1, &mut s).unwrap());
        // The structure, but B' rank deficient (the point's rows equal): the general route.
        let (p, mut j1) = j1_with_equal_rows();
        let mut s = Scratch::default();
        assert!(!structured_j1_pseudo_inverse(&p, &j1, &mut s).unwrap());
        j1[(0, 0)] += 1.0;
        assert!(structured_j1_pseudo_inverse(&p, &j1, &mut s).unwrap());
    }

    fn j1_with_equal_rows() -> (Problem, DMatrix<f64>) {
        let (p, mut j1) = j1(5, true);
        let first = j1.row(0).into_owned();
        j1.row_mut(1).copy_from(&first);
        (p, j1)
    }
}
