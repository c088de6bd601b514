//! Rank-revealing decompositions with the explicit relative tolerance of DESIGN.md
//! ("`rank_tolerance` is relative to the largest singular value and serves every
//! pseudo-inverse, rank and full-rank factorisation").

use nalgebra::{DMatrix, DVector, SymmetricEigen};

use crate::Error;

/// Convergence threshold handed to nalgebra's symmetric eigen solver (5 machine epsilons,
/// nalgebra's own default for its SVD).
const CONVERGENCE_EPS: f64 = 5.0 * f64::EPSILON;

/// Iteration cap for nalgebra's symmetric eigen solver: it converges in a few iterations per
/// eigenvalue on finite input, so hitting this many means something is wrong.
const MAX_ITERATIONS: usize = 10_000;

/// One-sided Jacobi: a pair of columns of length p counts as orthogonal once
/// `|x_i . x_j| <= p * JACOBI_TOLERANCE * |x_i| |x_j|`: the rounding error of a dot product
/// of length p is up to p machine epsilons relative, so a tighter test may never be met.
const JACOBI_TOLERANCE: f64 = f64::EPSILON;

/// One-sided Jacobi sweeps allowed; convergence is quadratic and takes 5 to 10 sweeps for
/// the sizes here, so more than this means something is wrong.
const MAX_SWEEPS: usize = 60;

/// Hestenes' one-sided Jacobi: rotates the columns of `x` (p x q, column-major) pairwise
/// until they are mutually orthogonal, applying the same rotations to `v` (q x q), so that
/// on return `x_in V = x_out` with orthogonal columns. `None` if it does not converge.
fn hestenes(x: &mut [f64], p: usize, q: usize, v: &mut [f64]) -> Option<()> {
    let tol = p as f64 * JACOBI_TOLERANCE;
    // Columns below rounding level of the whole matrix (squared norm < (eps |x|_F)^2) are
    // zero for any rank tolerance; rotating them only churns rounding noise.
    let negligible = (f64::EPSILON * f64::EPSILON) * x.iter().map(|e| e * e).sum::<f64>();
    for _ in 0..MAX_SWEEPS {
        let mut rotated = false;
        for i in 0..q {
            for j in i + 1..q {
                let (head, tail) = x.split_at_mut(j * p);
                let xi = &mut head[i * p..(i + 1) * p];
                let xj = &mut tail[..p];
                let (mut a, mut b, mut g) = (0.0, 0.0, 0.0);
                for (s, t) in xi.iter().zip(xj.iter()) {
                    a += s * s;
                    b += t * t;
                    g += s * t;
                }
                if a <= negligible || b <= negligible || g.abs() <= tol * (a * b).sqrt() {
                    continue;
                }
                rotated = true;
                // Rotation angle zeroing x_i . x_j: t = tan, the smaller root of
                // t^2 + 2 zeta t - 1 = 0.
                let zeta = (b - a) / (2.0 * g);
                let t = zeta.signum() / (zeta.abs() + (1.0 + zeta * zeta).sqrt());
                let c = 1.0 / (1.0 + t * t).sqrt();
                let s = c * t;
                rotate(xi, xj, c, s);
                let (head, tail) = v.split_at_mut(j * q);
                rotate(&mut head[i * q..(i + 1) * q], &mut tail[..q], c, s);
            }
        }
        if !rotated {
            return Some(());
        }
    }
    None
}

/// `(x, y) <- (c x - s y, s x + c y)`.
fn rotate(x: &mut [f64], y: &mut [f64], c: f64, s: f64) {
    for (xk, yk) in x.iter_mut().zip(y.iter_mut()) {
        let (a, b) = (*xk, *yk);
        *xk = c * a - s * b;
        *yk = s * a + c * b;
    }
}

/// A thin SVD `M = U diag(sigma) V^T` truncated to the numerical rank, singular values
/// in descending order.
#[derive(Debug, Clone)]
pub(crate) struct TruncatedSvd {
    /// Left singular vectors, `rows x rank`.
    pub u: DMatrix<f64>,
    /// Retained singular values, descending.
    pub sigma: DVector<f64>,
    /// Right singular vectors, `cols x rank`.
    pub v: DMatrix<f64>,
}

impl TruncatedSvd {
    /// Decomposes `m`, keeping singular values `> rank_tolerance * sigma_max`.
    ///
    /// One-sided Jacobi (Hestenes) rather than nalgebra's Golub-Kahan SVD: nalgebra 0.35
    /// returns factors that do not multiply back to the matrix for some rank-deficient input
    /// (dimforge/nalgebra#1172; e.g. a random 9 x 5 matrix of rank 3 recomposes with a 10 %
    /// error), and rank-deficient input is the rule here (`J_0 = [A | 0]`).
    pub fn new(m: &DMatrix<f64>, rank_tolerance: f64, what: &'static str) -> Result<Self, Error> {
        let (rows, cols) = m.shape();
        if rows == 0 || cols == 0 {
            return Ok(Self::empty(rows, cols));
        }
        if m.iter().any(|x| !x.is_finite()) {
            return Err(Error::NonFinite { what });
        }
        // Orthogonalise the fewer columns: work on m (rows >= cols) or on m^T.
        let transposed = cols > rows;
        let mut x = if transposed { m.transpose() } else { m.clone() };
        let (p, q) = x.shape();
        let mut v = DMatrix::identity(q, q);
        hestenes(x.as_mut_slice(), p, q, v.as_mut_slice()).ok_or(Error::NoConvergence { what })?;
        // Singular values are the column norms of x; sort them descending.
        let norms: Vec<f64> = x.column_iter().map(|c| c.norm()).collect();
        let mut order: Vec<usize> = (0..q).collect();
        order.sort_by(|&i, &j| norms[j].total_cmp(&norms[i]));
        let threshold = rank_tolerance * norms[order[0]];
        let rank = order
            .iter()
            .take_while(|&&i| norms[i] > threshold && norms[i] > 0.0)
            .count();
        let kept = &order[..rank];
        let sigma = DVector::from_iterator(rank, kept.iter().map(|&i| norms[i]));
        let mut left = x.select_columns(kept.iter());
        for (mut col, s) in left.column_iter_mut().zip(sigma.iter()) {
            col /= *s;
        }
        let right = v.select_columns(kept.iter());
        // x = m V = U S (or m^T V = U S, i.e. m = V S U^T).
        let (u, v) = if transposed {
            (right, left)
        } else {
            (left, right)
        };
        Ok(Self { u, sigma, v })
    }

    fn empty(rows: usize, cols: usize) -> Self {
        Self {
            u: DMatrix::zeros(rows, 0),
            sigma: DVector::zeros(0),
            v: DMatrix::zeros(cols, 0),
        }
    }

    /// Numerical rank.
    pub fn rank(&self) -> usize {
        self.sigma.len()
    }

    /// `M^+ = V diag(1/sigma) U^T`.
    pub fn pseudo_inverse(&self) -> DMatrix<f64> {
        let mut v_scaled = self.v.clone();
        for (mut col, s) in v_scaled.column_iter_mut().zip(self.sigma.iter()) {
            col /= *s;
        }
        v_scaled * self.u.transpose()
    }
}

/// Eigen-decomposition of a symmetric matrix, with its numerical rank.
#[derive(Debug, Clone)]
pub(crate) struct SymmetricDecomposition {
    /// Eigenvalues (unordered).
    pub values: DVector<f64>,
    /// Orthonormal eigenvectors, one per column.
    pub vectors: DMatrix<f64>,
}

impl SymmetricDecomposition {
    /// Decomposes the symmetric part of `m` (only its lower triangle is read).
    pub fn new(m: &DMatrix<f64>, what: &'static str) -> Result<Self, Error> {
        let n = m.nrows();
        if n == 0 {
            return Ok(Self {
                values: DVector::zeros(0),
                vectors: DMatrix::zeros(0, 0),
            });
        }
        if m.iter().any(|x| !x.is_finite()) {
            return Err(Error::NonFinite { what });
        }
        let eig = SymmetricEigen::try_new(m.clone(), CONVERGENCE_EPS, MAX_ITERATIONS)
            .ok_or(Error::NoConvergence { what })?;
        Ok(Self {
            values: eig.eigenvalues,
            vectors: eig.eigenvectors,
        })
    }

    /// Largest eigenvalue magnitude (= largest singular value).
    pub fn max_abs(&self) -> f64 {
        self.values.iter().fold(0.0_f64, |a, v| a.max(v.abs()))
    }

    /// Smallest eigenvalue (`+inf` for an empty matrix).
    pub fn min(&self) -> f64 {
        self.values.iter().fold(f64::INFINITY, |a, v| a.min(*v))
    }

    /// Positive semidefinite in the sense of DESIGN.md: smallest eigenvalue
    /// `>= -rank_tolerance * largest |eigenvalue|`.
    pub fn is_positive_semidefinite(&self, rank_tolerance: f64) -> bool {
        self.min() >= -rank_tolerance * self.max_abs()
    }

    /// Indices of the eigenvalues kept by the rank tolerance (`|lambda| > tol * max|lambda|`).
    fn kept(&self, rank_tolerance: f64) -> impl Iterator<Item = usize> + '_ {
        let threshold = rank_tolerance * self.max_abs();
        self.values
            .iter()
            .enumerate()
            .filter(move |(_, v)| v.abs() > threshold && v.abs() > 0.0)
            .map(|(i, _)| i)
    }

    /// The retained eigenvectors `Q_s` (n x s) and reciprocal eigenvalues `1/lambda`, so that
    /// `M^+ = Q_s diag(1/lambda) Q_s^T`.
    pub fn range_and_inverse_values(&self, rank_tolerance: f64) -> (DMatrix<f64>, DVector<f64>) {
        let kept: Vec<usize> = self.kept(rank_tolerance).collect();
        let q = self.vectors.select_columns(kept.iter());
        let inv = DVector::from_iterator(kept.len(), kept.iter().map(|&i| 1.0 / self.values[i]));
        (q, inv)
    }

    /// `M^+` (for a symmetric matrix the singular values are the `|eigenvalues|`, so this is
    /// the Moore-Penrose pseudo-inverse with the same relative tolerance).
    pub fn pseudo_inverse(&self, rank_tolerance: f64) -> DMatrix<f64> {
        let (q, inv) = self.range_and_inverse_values(rank_tolerance);
        let mut q_scaled = q.clone();
        for (mut col, s) in q_scaled.column_iter_mut().zip(inv.iter()) {
            col *= *s;
        }
        q_scaled * q.transpose()
    }
}

/// Moore-Penrose pseudo-inverse of `m` (rows x cols) through a rank-revealing SVD:
/// singular values `<= rank_tolerance * sigma_max` count as zero.
///
/// Returns `(m^+, rank)`; `m^+` is cols x rows. An empty or all-zero matrix gives a zero
/// pseudo-inverse and rank 0. Input with a NaN or infinity (or, never seen in practice, an
/// SVD that does not converge) gives a pseudo-inverse full of NaN and rank 0, so the
/// failure shows instead of a plausible number.
///
/// # Examples
///
/// ```
/// use nalgebra::DMatrix;
/// // [[2, 0], [0, 1e-12]]: the second singular value is below 1e-9 * 2, so it counts as 0.
/// let m = DMatrix::from_row_slice(2, 2, &[2.0, 0.0, 0.0, 1e-12]);
/// let (p, rank) = solver::pseudo_inverse(&m, 1e-9);
/// assert_eq!(rank, 1);
/// approx::assert_relative_eq!(p, DMatrix::from_row_slice(2, 2, &[0.5, 0.0, 0.0, 0.0]), epsilon = 1e-15);
/// ```
pub fn pseudo_inverse(m: &DMatrix<f64>, rank_tolerance: f64) -> (DMatrix<f64>, usize) {
    match TruncatedSvd::new(m, rank_tolerance, "matrix") {
        Ok(svd) => (svd.pseudo_inverse(), svd.rank()),
        Err(_) => (DMatrix::from_element(m.ncols(), m.nrows(), f64::NAN), 0),
    }
}

/// Rank-revealing full-rank factorisation `m = T U` (eq. 29) through the SVD
/// `m = U_s diag(sigma_s) V_s^T`: `T = U_s diag(sigma_s)` (rows x s, orthogonal columns) and
/// `U = V_s^T` (s x cols, orthonormal rows), s = the rank under `rank_tolerance` (relative to
/// the largest singular value).
///
/// Non-finite input gives `T`, `U` with zero columns / rows (s = 0) filled as for a zero
/// matrix; check the input first if that matters.
///
/// # Examples
///
/// ```
/// use nalgebra::DMatrix;
/// // A rank-1 2x3 matrix factors into a 2x1 times a 1x3.
/// let m = DMatrix::from_row_slice(2, 3, &[1.0, 2.0, 3.0, 2.0, 4.0, 6.0]);
/// let (t, u) = solver::full_rank_factorization(&m, 1e-9);
/// assert_eq!((t.shape(), u.shape()), ((2, 1), (1, 3)));
/// approx::assert_relative_eq!(&t * &u, m, epsilon = 1e-12);
/// ```
pub fn full_rank_factorization(
    m: &DMatrix<f64>,
    rank_tolerance: f64,
) -> (DMatrix<f64>, DMatrix<f64>) {
    match TruncatedSvd::new(m, rank_tolerance, "matrix") {
        Ok(svd) => {
            let mut t = svd.u;
            for (mut col, s) in t.column_iter_mut().zip(svd.sigma.iter()) {
                col *= *s;
            }
            (t, svd.v.transpose())
        }
        Err(_) => (DMatrix::zeros(m.nrows(), 0), DMatrix::zeros(0, m.ncols())),
    }
}
