//! [`evaluate`]: what the closed chain really does with a joint stiffness (METHOD.md sec. 5).

use nalgebra::DMatrix;

use crate::linalg::{Symmetric, SymmetricDecomposition, TruncatedSvd, mul, mul_tr, tr_mul};
use crate::problem::{Prepared, is_symmetric, symmetrized};
use crate::{Axis, Error, Evaluation, Problem};

/// `bounded` threshold [-]: `||(I - K_theta K_theta^+) A^T||_F / ||A||_F` above this means a
/// point's force has a component `K_theta` cannot resist (DESIGN.md "Conventions"). Rounding
/// in a well-posed `K_theta^+` leaves ~1e-12; a genuinely unrestrained direction leaves O(1).
pub const BOUNDED_TOLERANCE: f64 = 1e-6;

/// Evaluates a joint stiffness `K_j` (m x m) on the true closed chain: the closed-chain
/// stiffness `K_theta = K_j + J_m^T K_o J_m`, the true point compliance
/// `C_true = A K_theta^+ A^T` (r x r, each point in its own frame) when it is bounded, its
/// relative error against `C*`, and the stability of the closed chain and of the free arm
/// (see [`Evaluation`] for the exact tests).
///
/// `K_j` need not be symmetric; stability looks at its symmetric part.
///
/// # Errors
///
/// Everything [`Problem::validate`] reports; [`Error::Dimension`] / [`Error::NonFinite`]
/// for a `joint_stiffness` of the wrong size or with a NaN.
///
/// # Examples
///
/// ```
/// use nalgebra::{DMatrix, DVector};
/// use solver::{Options, Problem};
/// // Two unit joints in series along one task axis; contact at the tip, no object.
/// let jm = DMatrix::from_row_slice(1, 2, &[1.0, 1.0]);
/// let p = Problem::new(
///     DMatrix::from_row_slice(1, 3, &[1.0, 1.0, 0.0]), DMatrix::from_row_slice(1, 3, &[0.0, 0.0, 1.0]),
///     jm.clone(), jm, None, DMatrix::from_element(1, 1, 0.5), DVector::from_element(1, 1.0),
///     0..1, vec![0], Options::default(),
/// ).unwrap();
/// // Two springs of 1 N/m in series: compliance 2 m/N.
/// let e = solver::evaluate(&p, &DMatrix::identity(2, 2)).unwrap();
/// assert!(e.bounded && e.stable && e.free_arm_stable);
/// approx::assert_relative_eq!(e.true_compliance.unwrap()[(0, 0)], 2.0, epsilon = 1e-12);
/// approx::assert_relative_eq!(e.compliance_error.unwrap(), 3.0, epsilon = 1e-12);
/// ```
pub fn evaluate(problem: &Problem, joint_stiffness: &DMatrix<f64>) -> Result<Evaluation, Error> {
    let prepared = problem.prepare()?;
    let m = problem.dof();
    if joint_stiffness.nrows() != m {
        return Err(Error::Dimension {
            what: "joint_stiffness",
            axis: Axis::Rows,
            expected: m,
            got: joint_stiffness.nrows(),
        });
    }
    if joint_stiffness.ncols() != m {
        return Err(Error::Dimension {
            what: "joint_stiffness",
            axis: Axis::Columns,
            expected: m,
            got: joint_stiffness.ncols(),
        });
    }
    if joint_stiffness.as_slice().iter().any(|x| !x.is_finite()) {
        return Err(Error::NonFinite {
            what: "joint_stiffness",
        });
    }
    let kj_eig = Symmetric::new(
        &symmetrized(joint_stiffness.clone()),
        problem.options.rank_tolerance,
        "joint_stiffness",
    )?;
    evaluate_prepared(problem, &prepared, joint_stiffness, &kj_eig, None)
}

/// [`evaluate`] on a validated problem, reusing the eigen-decomposition of `sym(K_j)`.
pub(crate) fn evaluate_prepared(
    problem: &Problem,
    prepared: &Prepared,
    joint_stiffness: &DMatrix<f64>,
    kj_eig: &Symmetric,
    kj_low_rank: Option<&(DMatrix<f64>, DMatrix<f64>)>,
) -> Result<Evaluation, Error> {
    let tol = problem.options.rank_tolerance;
    let a = &problem.a;
    let jm = &problem.jm;
    let mut k_theta = joint_stiffness.clone();
    if problem.object_stiffness.is_some() {
        k_theta += tr_mul(jm, &mul(&prepared.object_stiffness, jm));
    }
    let a_norm = a.norm();
    let m = k_theta.nrows();
    // K_theta = [B | J_m^T] blockdiag(D, K_o) [B | J_m^T]^T when K_j = B D B^T is known.
    // Only worth building when it is thin (fewer columns than joints).
    let extra = if problem.object_stiffness.is_some() {
        jm.nrows()
    } else {
        0
    };
    let low_rank = kj_low_rank
        .filter(|(b, _)| b.ncols() + extra < m)
        .map(|(b, d)| {
            if problem.object_stiffness.is_some() {
                let (k, l) = (b.ncols(), jm.nrows());
                let mut bb = DMatrix::zeros(m, k + l);
                bb.columns_mut(0, k).copy_from(b);
                bb.columns_mut(k, l).copy_from(&jm.transpose());
                let mut dd = DMatrix::zeros(k + l, k + l);
                dd.view_mut((0, 0), (k, k)).copy_from(d);
                dd.view_mut((k, k), (l, l))
                    .copy_from(&prepared.object_stiffness);
                (bb, dd)
            } else {
                (b.clone(), d.clone())
            }
        });
    let decomposition = match low_rank {
        Some((b, d)) if b.ncols() < m => {
            Some(Symmetric::low_rank(&b, &d, tol, "closed_chain_stiffness")?)
        }
        _ if is_symmetric(&k_theta) => {
            Some(Symmetric::new(&k_theta, tol, "closed_chain_stiffness")?)
        }
        _ => None,
    };
    let (stable, leak, c_true) = if let Some(Symmetric::PositiveDefinite { inverse }) =
        &decomposition
    {
        // Full rank: every force is resisted.
        (true, 0.0, symmetrized(mul_tr(&mul(a, inverse), a)))
    } else if let Some(Symmetric::General(eig)) = &decomposition {
        let (q, inv) = eig.range_and_inverse_values(tol);
        // (I - Q_s Q_s^T) A^T, and A K^+ A^T = (A Q_s) diag(1/lambda) (A Q_s)^T.
        let aq = mul(a, &q);
        let leak = (a.transpose() - &q * aq.transpose()).norm();
        let mut aq_scaled = aq.clone();
        for (mut col, s) in aq_scaled.column_iter_mut().zip(inv.iter()) {
            col *= *s;
        }
        (
            eig.is_positive_semidefinite(tol),
            leak,
            symmetrized(mul_tr(&aq_scaled, &aq)),
        )
    } else {
        let svd = TruncatedSvd::new(&k_theta, tol, "closed_chain_stiffness")?;
        let pinv = svd.pseudo_inverse();
        let leak = (a.transpose() - &svd.u * svd.u.tr_mul(&a.transpose())).norm();
        let sym =
            SymmetricDecomposition::new(&symmetrized(k_theta.clone()), "closed_chain_stiffness")?;
        (
            sym.is_positive_semidefinite(tol),
            leak,
            a * pinv * a.transpose(),
        )
    };
    let bounded = leak <= BOUNDED_TOLERANCE * a_norm;
    let (true_compliance, compliance_error) = if bounded {
        let err = (&c_true - &problem.target_compliance).norm() / problem.target_compliance.norm();
        (Some(c_true), Some(err))
    } else {
        (None, None)
    };
    Ok(Evaluation {
        closed_chain_stiffness: k_theta,
        true_compliance,
        bounded,
        stable,
        free_arm_stable: kj_eig.is_positive_semidefinite(tol),
        compliance_error,
    })
}
