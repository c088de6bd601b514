//! Stiffness added where the fit leaves none: the self-motion stiffness `P^T K_n P`
//! (issue 16 sec. 5) and the free-arm stiffness used when the contact is lost (sec. 4).

use nalgebra::DMatrix;

use crate::band::{band_top, rank_weight};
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
/// eigenvalue is `<= rank_tolerance * lambda_max(M)`. `M` holds squares, so this is a
/// relative singular value of `A` and of `K_j` below `sqrt(rank_tolerance)` (3.2e-5 at the
/// default tolerance).
///
/// The decision is smooth ([`rank_weight`]), so that `K_j(q)` does not jump where an
/// eigenvalue of `M` crosses the tolerance (a singular configuration of the points'
/// Jacobians adds a self-motion): each eigenvector `v` of `M` with `x = lambda /
/// lambda_max` gains `k_n (1 - w(x)) v v^T`, the whole `k_n` at and below the tolerance,
/// none above the band `RANK_BAND * rank_tolerance` (1e-7 at the default tolerance: a
/// relative singular value of 3.2e-4), the smoothstep between; per unit change of
/// `ln x` the added stiffness changes by at most `0.33 k_n`. A Cholesky of `M` that
/// certifies `cond(M) < 1 / band_top` skips the eigenvectors. Returns the number of
/// directions that gained any stiffness (partly, in the band, included).
///
/// Since `K_j N = 0` and `A N = 0` (exactly below the tolerance; in the band only to
/// the band's relative singular value), the stiffness splits into the blocks `range(N)` and its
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
    // A Cholesky certifying every eigenvalue above the band (the usual case: the points
    // pin every joint) skips the eigen-decomposition: every weight is 0.
    st.sym
        .certify_or_decompose(&st.m, band_top(tol), "self_motion")?;
    if st.sym.positive_definite {
        return Ok(0);
    }
    let lambda_max = st.sym.values.iter().fold(0.0_f64, |a, v| a.max(*v));
    // The weight of each eigenvector: 1 - w(lambda / lambda_max), 1 at and below the
    // tolerance (a direction without stiffness), 0 above the band.
    let weight = |v: f64| 1.0 - rank_weight(v / lambda_max, tol);
    let null = st.sym.values.iter().filter(|v| weight(**v) > 0.0).count();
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
    for (i, w) in st.sym.values.iter().map(|v| weight(*v)).enumerate() {
        if w <= 0.0 {
            continue;
        }
        let v = &vd[i * m..(i + 1) * m];
        let k = k_n * w;
        for (c, col) in kd.chunks_exact_mut(m).enumerate() {
            let f = k * v[c];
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

#[cfg(test)]
mod tests {
    use nalgebra::DMatrix;

    use crate::{Arms, Options, Problem, RANK_BAND, Target, Workspace};

    /// Two joints, one 1-D point moved by joint 1 (`A = [1 0]`), `K_j = diag(100, kappa)`:
    /// `M = diag(2, kappa^2 / 1e4)`, so joint 2 is a self-motion whose relative eigenvalue
    /// `x = kappa^2 / 2e4` crosses the band as `kappa` grows. Along a fine sweep the added
    /// stiffness `K[1][1] - kappa` goes from `k_n` (below the tolerance) to 0 (above the
    /// band) without a step larger than the module's bound `0.33 k_n |d ln x|` (plus the
    /// rounding of the eigen-decomposition), where the hard cut jumped by `k_n`.
    #[test]
    fn the_self_motion_stiffness_fades_continuously_across_the_band() {
        let t = Target::with_unit_weights(DMatrix::from_element(1, 1, 0.01)).unwrap();
        let p = Problem::new(2, 1, &[t], &[0], None, Options::default()).unwrap();
        let tol = p.options().rank_tolerance;
        let a = DMatrix::from_row_slice(1, 2, &[1.0, 0.0]);
        let (j0, j1) = (
            DMatrix::from_row_slice(1, 3, &[1.0, 0.0, 0.0]),
            DMatrix::zeros(1, 3),
        );
        let arms = Arms {
            j0: &j0,
            j1: &j1,
            a: &a,
            jm: &a,
        };
        let k_n = 5.0;
        let mut ws = Workspace::new();
        let added = |kappa: f64, ws: &mut Workspace| {
            let mut k = DMatrix::from_row_slice(2, 2, &[100.0, 0.0, 0.0, kappa]);
            let n = crate::self_motion_stiffness_with(&p, &arms, &mut k, Some(k_n), ws).unwrap();
            (k[(1, 1)] - kappa, n)
        };
        // kappa from x = tol / 10 to x = 10 RANK_BAND tol, evenly in ln kappa.
        let kappa_of = |x: f64| (x * 2e4).sqrt();
        let (lo, hi) = (
            kappa_of(0.1 * tol).ln(),
            kappa_of(10.0 * RANK_BAND * tol).ln(),
        );
        let steps = 4000;
        let h = (hi - lo) / f64::from(steps);
        let mut last = added(lo.exp(), &mut ws);
        assert!(
            (last.0 - k_n).abs() <= 1e-12 * k_n && last.1 == 1,
            "{last:?}"
        );
        let bound = 0.33 * k_n * 2.0 * h + 1e-9 * k_n;
        let mut largest: f64 = 0.0;
        for i in 1..=steps {
            let now = added((lo + h * f64::from(i)).exp(), &mut ws);
            let step = (now.0 - last.0).abs();
            largest = largest.max(step);
            assert!(step <= bound, "step {step:e} > {bound:e} at {i}");
            last = now;
        }
        assert!(last.0 == 0.0 && last.1 == 0, "{last:?}");
        // A fine sweep: the largest step is a small part of k_n, which the hard cut jumped by.
        assert!(largest <= 0.01 * k_n, "{largest:e}");
    }
}
