//! Stiffness added where the fit leaves none: the self-motion stiffness `P^T K_n P`
//! (issue 16 sec. 5) and the free-arm stiffness used when the contact is lost (sec. 4).

use nalgebra::DMatrix;

use crate::dense::{copy_into, mul_into, reshape, symmetrize, tr_mul_into};
use crate::linalg::symmetric_eigen_into;
use crate::problem::mean_target_joint_stiffness;
use crate::{Arms, Error, Problem, Workspace};

/// Scratch of [`self_motion_stiffness_with`] and [`free_arm_stiffness_with`].
#[derive(Debug, Clone, Default)]
pub(crate) struct StiffenScratch {
    /// `M`'s decomposition: a Cholesky that certifies full rank skips the eigenvectors.
    pub sym: crate::linalg::Symmetric,
    pub m: DMatrix<f64>,
    pub kk: DMatrix<f64>,
    pub work: DMatrix<f64>,
    pub values: Vec<f64>,
    pub vectors: DMatrix<f64>,
}

impl StiffenScratch {
    pub(crate) fn reserve(&mut self, d: usize) {
        for m in [&mut self.m, &mut self.kk, &mut self.work, &mut self.vectors] {
            crate::dense::grow(m, d * d);
        }
        self.values.reserve(d);
        self.sym.reserve(d);
    }
}

/// Largest entry magnitude.
fn max_abs(m: &DMatrix<f64>) -> f64 {
    m.iter().fold(0.0_f64, |a, x| a.max(x.abs()))
}

/// Adds the self-motion stiffness to `k_j` (m x m) in place: `k_j += k_n P`, `P = N N^T`
/// the orthogonal projector onto the joint directions `N` that move no point (`A N = 0`,
/// `A` the r x m stack of the points' Jacobians, [`Arms::a`]) and that `k_j` leaves
/// without stiffness (`K_j N = 0`). Returns `dim N`.
///
/// `N` is the null space of `M = A^T A / |A^T A|_max + K_j^2 / |K_j^2|_max` (both terms
/// PSD, so `M v = 0` iff `A v = 0` and `K_j v = 0`): the eigenvectors of `M` whose
/// eigenvalue is `<= rank_tolerance * lambda_max(M)` (none when a Cholesky of `M`
/// certifies `cond(M) < 1 / rank_tolerance`, which skips the eigenvectors). `M` holds squares, so this is a
/// relative singular value of `A` and of `K_j` below `sqrt(rank_tolerance)` (3.2e-5 at the
/// default tolerance).
///
/// Since `K_j N = 0` and `A N = 0`, the stiffness splits into the blocks `range(N)` and its
/// complement, and every point's compliance `A K_theta^+ A^T` (with
/// `K_theta = K_j + J_m^T K_o J_m`, `J_m` a block of `A`) is unchanged: only the
/// self-motion, which no point feels, gains `k_n` [N m/rad]. `k_n = None`: the default of
/// [`Method::Exact`](crate::Method::Exact)'s null-space stiffness, `tr(A^T K* A) / m`.
/// Allocates nothing once `ws` has served a problem of this size.
///
/// # Errors
/// [`Error::NonFinite`] for a non-finite `k_j` or `k_n`, [`Error::NoConvergence`] if the
/// eigen-decomposition fails.
///
/// # Examples
/// ```
/// use nalgebra::DMatrix;
/// use solver::{Arms, Options, Problem, Target, Workspace};
/// // Two joints, one 1-D point moved by joint 1 only; K_j stiffens joint 1 alone.
/// let t = Target::with_unit_weights(DMatrix::from_element(1, 1, 0.01))?;
/// let p = Problem::new(2, 1, &[t], &[0], None, Options::default())?;
/// let a = DMatrix::from_row_slice(1, 2, &[1.0, 0.0]);
/// let (j0, j1) = (DMatrix::from_row_slice(1, 3, &[1.0, 0.0, 0.0]), DMatrix::zeros(1, 3));
/// let arms = Arms { j0: &j0, j1: &j1, a: &a, jm: &a };
/// let mut k = DMatrix::from_row_slice(2, 2, &[100.0, 0.0, 0.0, 0.0]);
/// let added = solver::self_motion_stiffness_with(&p, &arms, &mut k, Some(5.0), &mut Workspace::new())?;
/// assert_eq!(added, 1);
/// approx::assert_relative_eq!(k, DMatrix::from_row_slice(2, 2, &[100.0, 0.0, 0.0, 5.0]), epsilon = 1e-12);
/// # Ok::<(), solver::Error>(())
/// ```
pub fn self_motion_stiffness_with(
    problem: &Problem,
    arms: &Arms<'_>,
    k_j: &mut DMatrix<f64>,
    k_n: Option<f64>,
    ws: &mut Workspace,
) -> Result<usize, Error> {
    arms.check(problem)?;
    let m = problem.dof();
    if k_j.shape() != (m, m) {
        return Err(Error::Dimension {
            what: "joint_stiffness",
            axis: crate::Axis::Rows,
            expected: m,
            got: k_j.nrows(),
        });
    }
    if !crate::dense::is_finite(k_j) || k_n.is_some_and(|k| !k.is_finite()) {
        return Err(Error::NonFinite {
            what: "joint_stiffness",
        });
    }
    let tol = problem.options().rank_tolerance;
    let s = &mut ws.s;
    let st = &mut s.stiffen;
    tr_mul_into(&mut st.m, arms.a, arms.a);
    let scale = max_abs(&st.m);
    if scale > 0.0 {
        st.m /= scale;
    }
    mul_into(&mut st.kk, k_j, k_j);
    let scale = max_abs(&st.kk);
    if scale > 0.0 {
        crate::dense::axpy(st.m.as_mut_slice(), 1.0 / scale, st.kk.as_slice());
    }
    // A Cholesky certifying full rank under the tolerance (the usual case: the points
    // pin every joint) skips the eigen-decomposition.
    st.sym.compute(&st.m, tol, "self_motion")?;
    if st.sym.positive_definite {
        return Ok(0);
    }
    let lambda_max = st.sym.values.iter().fold(0.0_f64, |a, v| a.max(*v));
    let threshold = tol * lambda_max;
    let null = st.sym.values.iter().filter(|v| **v <= threshold).count();
    if null == 0 {
        return Ok(0);
    }
    let k_n = match k_n {
        Some(k) => k,
        None => mean_target_joint_stiffness(problem, arms.a, &mut s.tmp, &mut s.tmp2),
    };
    let st = &mut s.stiffen;
    let vd = st.sym.vectors.as_slice();
    let kd = k_j.as_mut_slice();
    for (i, _) in st
        .sym
        .values
        .iter()
        .enumerate()
        .filter(|(_, v)| **v <= threshold)
    {
        let v = &vd[i * m..(i + 1) * m];
        for (c, col) in kd.chunks_exact_mut(m).enumerate() {
            let f = k_n * v[c];
            for (x, vi) in col.iter_mut().zip(v) {
                *x += f * vi;
            }
        }
    }
    symmetrize(k_j);
    Ok(null)
}

/// The free-arm stiffness `out` (m x m) for a contact that is lost: the stiffness the arm
/// felt in contact, `K_theta = K_j + J_m^T K_o J_m` (the object's share taken over by the
/// controller; `K_j` alone without an object), with every eigenvalue raised to at least
/// `floor` [N m/rad]: `out = V max(Lambda, floor) V^T`, symmetric positive definite, so
/// the free arm is held at `q_d` in every direction. `floor = None`:
/// `0.1 tr(A^T K* A) / m` (a tenth of the mean joint stiffness the targets ask for).
///
/// # Errors
/// As [`self_motion_stiffness_with`]; [`Error::NonFinite`] for a non-finite or negative
/// `floor`.
pub fn free_arm_stiffness_with(
    problem: &Problem,
    arms: &Arms<'_>,
    k_j: &DMatrix<f64>,
    floor: Option<f64>,
    out: &mut DMatrix<f64>,
    ws: &mut Workspace,
) -> Result<(), Error> {
    arms.check(problem)?;
    let m = problem.dof();
    if !crate::dense::is_finite(k_j) || floor.is_some_and(|f| !(f.is_finite() && f >= 0.0)) {
        return Err(Error::NonFinite {
            what: "free_arm_stiffness",
        });
    }
    let s = &mut ws.s;
    let floor = match floor {
        Some(f) => f,
        None => 0.1 * mean_target_joint_stiffness(problem, arms.a, &mut s.tmp, &mut s.tmp2),
    };
    let st = &mut s.stiffen;
    copy_into(&mut st.m, k_j);
    if problem.object_stiffness().is_some() {
        problem.object_joint_stiffness_into(arms.jm, &mut s.object_joint, &mut s.tmp);
        st.m += &s.object_joint;
    }
    symmetric_eigen_into(&st.m, &mut st.work, &mut st.values, &mut st.vectors).ok_or(
        Error::NoConvergence {
            what: "free_arm_stiffness",
        },
    )?;
    reshape(out, m, m);
    out.fill(0.0);
    let vd = st.vectors.as_slice();
    let od = out.as_mut_slice();
    for (i, lambda) in st.values.iter().enumerate() {
        let lambda = lambda.max(floor);
        let v = &vd[i * m..(i + 1) * m];
        for (c, col) in od.chunks_exact_mut(m).enumerate() {
            let f = lambda * v[c];
            for (x, vi) in col.iter_mut().zip(v) {
                *x += f * vi;
            }
        }
    }
    symmetrize(out);
    Ok(())
}
