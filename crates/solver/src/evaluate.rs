//! [`evaluate_into`]: what the closed chain really does with a joint stiffness (METHOD.md
//! sec. 5).

use nalgebra::DMatrix;

use crate::dense::{
    axpy, copy_into, is_finite, mul_into, mul_tr_into, norm, reshape, reshape_zeros, symmetrize,
    transpose_into,
};
use crate::problem::SYMMETRY_TOLERANCE;
use crate::split::Certified;
use crate::workspace::Scratch;
use crate::{Arms, Error, Evaluation, Problem};
use numeric::is_symmetric;

/// `bounded` threshold [-]: `||(I - K_theta K_theta^+) A^T||_F / ||A||_F` above this means a
/// point's force has a component `K_theta` cannot resist (DESIGN.md "Conventions"). Rounding
/// in a well-posed `K_theta^+` leaves ~1e-12; a genuinely unrestrained direction leaves O(1).
pub const BOUNDED_TOLERANCE: f64 = 1e-6;

/// Evaluates `k_j` (m x m, checked by the caller) on the true closed chain into `out`:
/// `K_theta = K_j + J_m^T K_o J_m`, `bounded` and `stable`; with `full` also
/// `C_true = A K_theta^+ A^T` (when bounded), its relative error against `C*` and
/// `free_arm_stable` (without `full` those three are left `None` / false). With
/// `low_rank`, `k_j = P X P^T` for the fit's `P` (`s.p`, m x k) and `X` (`s.xfit.x`), so
/// the decompositions of `K_theta` and `K_j` work in k dimensions.
pub(crate) fn evaluate_into(
    problem: &Problem,
    arms: &Arms<'_>,
    k_j: &DMatrix<f64>,
    low_rank: bool,
    full: bool,
    s: &mut Scratch,
    out: &mut Evaluation,
) -> Result<(), Error> {
    let tol = problem.options().rank_tolerance;
    let m = problem.dof();
    let a = arms.a;
    problem.object_joint_stiffness_into(arms.jm, &mut s.object_joint, &mut s.tmp);
    copy_into(&mut out.closed_chain_stiffness, k_j);
    out.closed_chain_stiffness += &s.object_joint;
    let k_theta = &out.closed_chain_stiffness;
    let what = "closed_chain_stiffness";
    // K_theta = [P | J_m^T] blockdiag(X, K_o) [P | J_m^T]^T when K_j = P X P^T is known:
    // only worth it when thin (fewer columns than joints).
    let k = if low_rank { s.p.ncols() } else { m };
    let extra = problem.object_stiffness().map_or(0, |_| problem.task_dim());
    let mut split_leak = None;
    let symmetric = if low_rank && k + extra < m {
        reshape(&mut s.low_b, m, k + extra);
        reshape_zeros(&mut s.low_d, k + extra, k + extra);
        s.low_b.columns_mut(0, k).copy_from(&s.p);
        s.low_d.view_mut((0, 0), (k, k)).copy_from(&s.xfit.x);
        if let Some(k_o) = problem.object_stiffness() {
            for c in 0..extra {
                for j in 0..m {
                    s.low_b[(j, k + c)] = arms.jm[(c, j)];
                }
            }
            s.low_d.view_mut((k, k), (extra, extra)).copy_from(k_o);
        }
        s.sym.compute_low_rank(&s.low_b, &s.low_d, tol, what)?;
        true
    } else if is_symmetric(k_theta, SYMMETRY_TOLERANCE) {
        if full {
            s.sym.compute(k_theta, tol, what)?;
        } else {
            // The boundedness test alone (a controller's tick): only the decision is read.
            // A positive definite K_theta, or a singular one whose spectrum splits cleanly,
            // is decided by its pivoted Cholesky factor (crate::split); otherwise the sweeps
            // start from the last tick's eigenvectors. After a positive definite tick the
            // plain Cholesky certificate goes first (cheaper when it holds: no pivoting, no
            // bound of lambda_max).
            // (The certificate checks K_theta's entries are finite, as the split needs.)
            let certified = if s.definite_last {
                s.sym.certify_definite(k_theta, tol, what)?
            } else if is_finite(k_theta) {
                false
            } else {
                return Err(Error::NonFinite { what });
            };
            let decision = if certified {
                Some(Certified::Definite)
            } else {
                s.split.leak(k_theta, a, tol, bounded_threshold(a))
            };
            // (When the split refuses, Symmetric's certificate fails too: the split ran it
            // on a complete factorisation, and an incomplete one means an eigenvalue below
            // `tol tr K`.)
            if decision.is_none() {
                s.sym.eigen_from_last(k_theta, what)?;
            }
            s.definite_last = decision == Some(Certified::Definite);
            split_leak = decision.map(Certified::leak);
        }
        true
    } else {
        false
    };
    let mut c_true = out
        .true_compliance
        .take()
        .unwrap_or_else(|| std::mem::take(&mut s.spare_compliance));
    // The split certifies positive semidefiniteness with the leak (crate::split).
    let (stable, leak) = match split_leak {
        Some(leak) => (true, leak),
        None => compliance_into(a, k_theta, symmetric, full, tol, s, &mut c_true)?,
    };
    let bounded = is_bounded(leak, a);
    out.bounded = bounded;
    out.stable = stable;
    out.min_eigenvalue = (full && !s.sym.positive_definite).then(|| s.sym.min());
    out.compliance_error = None;
    if full && bounded {
        let c_star = problem.target_compliance();
        let difference: f64 = c_true
            .as_slice()
            .iter()
            .zip(c_star.as_slice())
            .map(|(x, y)| (x - y) * (x - y))
            .sum();
        let error = difference.sqrt() / norm(c_star);
        out.compliance_error = Some(error);
        out.true_compliance = Some(c_true);
    } else {
        s.spare_compliance = c_true;
    }
    out.free_arm_stable = false;
    if full {
        // sym(K_j) alone.
        if low_rank && k < m {
            s.sym_j
                .compute_low_rank(&s.p, &s.xfit.x, tol, "joint_stiffness")?;
        } else {
            copy_into(&mut s.tmp2, k_j);
            symmetrize(&mut s.tmp2);
            s.sym_j.compute(&s.tmp2, tol, "joint_stiffness")?;
        }
        out.free_arm_stable = s.sym_j.is_positive_semidefinite(tol);
    }
    Ok(())
}

/// The boundedness test: `leak = ||(I - K_theta K_theta^+) A^T||_F` against
/// [`BOUNDED_TOLERANCE`] `* ||A||_F`.
fn is_bounded(leak: f64, a: &DMatrix<f64>) -> bool {
    leak <= bounded_threshold(a)
}

/// The leak [`is_bounded`] allows: [`BOUNDED_TOLERANCE`] `* ||A||_F`.
fn bounded_threshold(a: &DMatrix<f64>) -> f64 {
    BOUNDED_TOLERANCE * norm(a)
}

/// From the decomposition of `K_theta` in `s.sym` (when `symmetric`; otherwise `k_theta`
/// is decomposed here): `(stable, leak)`, and with `full` `c_true = A K_theta^+ A^T`.
fn compliance_into(
    a: &DMatrix<f64>,
    k_theta: &DMatrix<f64>,
    symmetric: bool,
    full: bool,
    tol: f64,
    s: &mut Scratch,
    c_true: &mut DMatrix<f64>,
) -> Result<(bool, f64), Error> {
    let (m, r) = (k_theta.nrows(), a.nrows());
    let what = "closed_chain_stiffness";
    let result = if symmetric && s.sym.positive_definite {
        // Full rank: every force is resisted.
        if full {
            mul_into(&mut s.tmp, a, &s.sym.inverse);
            mul_tr_into(c_true, &s.tmp, a);
            symmetrize(c_true);
        }
        (true, 0.0)
    } else if symmetric {
        // Range Q_s of the kept eigenvalues: (I - Q_s Q_s^T) A^T, and
        // A K^+ A^T = (A Q_s) diag(1/lambda) (A Q_s)^T.
        s.sym.keep(tol);
        let kept = s.sym.kept.len();
        reshape(&mut s.aq, r, kept);
        for (c, &i) in s.sym.kept.iter().enumerate() {
            let v = s.sym.vectors.column(i);
            for row in 0..r {
                s.aq[(row, c)] = (0..m).map(|j| a[(row, j)] * v[j]).sum();
            }
        }
        transpose_into(&mut s.tmp2, a);
        for (c, &i) in s.sym.kept.iter().enumerate() {
            for row in 0..r {
                let f = s.aq[(row, c)];
                if f != 0.0 {
                    let col = &mut s.tmp2.as_mut_slice()[row * m..(row + 1) * m];
                    axpy(col, -f, s.sym.vectors.column(i).as_slice());
                }
            }
        }
        let leak = norm(&s.tmp2);
        if full {
            copy_into(&mut s.aq_scaled, &s.aq);
            for (c, &i) in s.sym.kept.iter().enumerate() {
                s.aq_scaled.column_mut(c).unscale_mut(s.sym.values[i]);
            }
            mul_tr_into(c_true, &s.aq_scaled, &s.aq);
            symmetrize(c_true);
        }
        (s.sym.is_positive_semidefinite(tol), leak)
    } else {
        // A non-symmetric K_theta (only from a caller's K_j: every fit's is symmetric; this
        // branch allocates): the SVD for its range and pseudo-inverse, the symmetric part
        // for stability.
        s.fa.compute_with(k_theta, tol, what, false)?;
        // T = U_s diag(sigma): T T^+ is the projector on the range.
        mul_into(&mut s.tmp, &s.fa.t_pinv, &a.transpose());
        transpose_into(&mut s.tmp2, a);
        let proj = &s.fa.t * &s.tmp;
        s.tmp2 -= proj;
        let leak = norm(&s.tmp2);
        if full {
            s.fa.pseudo_inverse_into(&mut s.c_theta_pinv);
            mul_into(&mut s.tmp, a, &s.c_theta_pinv);
            mul_tr_into(c_true, &s.tmp, a);
        }
        copy_into(&mut s.tmp2, k_theta);
        symmetrize(&mut s.tmp2);
        s.sym.compute(&s.tmp2, tol, what)?;
        (s.sym.is_positive_semidefinite(tol), leak)
    };
    Ok(result)
}

/// The compliance `A K_theta^+ A^T` that points whose Jacobian rows are `A` (k x m) show
/// on a closed chain of joint stiffness `K_theta` (m x m), or `None` when some row of `A`
/// is not restrained (the test of [`Evaluation::bounded`] with [`BOUNDED_TOLERANCE`], and
/// the same rank tolerance): for a plot's compliance ellipses at any point, say.
///
/// # Errors
/// [`Error::Dimension`] when `A` does not have m columns or `K_theta` is not square,
/// [`Error::NonFinite`], [`Error::NoConvergence`].
///
/// # Examples
/// ```
/// use nalgebra::DMatrix;
/// // Two unit springs in series along one axis: compliance 2; a joint without stiffness
/// // leaves the point free.
/// let a = DMatrix::from_row_slice(1, 2, &[1.0, 1.0]);
/// let c = solver::compliance(&DMatrix::identity(2, 2), &a, 1e-9)?.unwrap();
/// assert!((c[(0, 0)] - 2.0).abs() < 1e-12);
/// let soft = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, 0.0]);
/// assert!(solver::compliance(&soft, &a, 1e-9)?.is_none());
/// # Ok::<(), solver::Error>(())
/// ```
pub fn compliance(
    k_theta: &DMatrix<f64>,
    a: &DMatrix<f64>,
    rank_tolerance: f64,
) -> Result<Option<DMatrix<f64>>, Error> {
    let m = k_theta.nrows();
    for (what, axis, got) in [
        (
            "closed_chain_stiffness",
            crate::Axis::Columns,
            k_theta.ncols(),
        ),
        ("a", crate::Axis::Columns, a.ncols()),
    ] {
        if got != m {
            return Err(Error::Dimension {
                what,
                axis,
                expected: m,
                got,
            });
        }
    }
    let mut s = Scratch::default();
    let symmetric = is_symmetric(k_theta, SYMMETRY_TOLERANCE);
    if symmetric {
        s.sym
            .compute(k_theta, rank_tolerance, "closed_chain_stiffness")?;
    }
    let mut c = DMatrix::zeros(0, 0);
    let (_, leak) = compliance_into(a, k_theta, symmetric, true, rank_tolerance, &mut s, &mut c)?;
    Ok(is_bounded(leak, a).then_some(c))
}
