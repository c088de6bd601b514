//! Rank-revealing decompositions with the explicit relative tolerance of DESIGN.md
//! ("`rank_tolerance` is relative to the largest singular value and serves every
//! pseudo-inverse, rank and full-rank factorisation").

use nalgebra::{DMatrix, DVector, SVD, SymmetricEigen};

use crate::Error;

/// Convergence threshold handed to nalgebra's iterative SVD / symmetric eigen solvers
/// (its own default is 5 machine epsilons for the SVD and 1 for the eigen solver).
const CONVERGENCE_EPS: f64 = 5.0 * f64::EPSILON;

/// Iteration cap for those solvers: they converge in a few sweeps per singular value on
/// finite input, so hitting this many iterations means something is wrong.
const MAX_ITERATIONS: usize = 10_000;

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
    pub fn new(m: &DMatrix<f64>, rank_tolerance: f64, what: &'static str) -> Result<Self, Error> {
        let (rows, cols) = m.shape();
        if rows == 0 || cols == 0 {
            return Ok(Self::empty(rows, cols));
        }
        if m.iter().any(|x| !x.is_finite()) {
            return Err(Error::NonFinite { what });
        }
        let svd = SVD::try_new(m.clone(), true, true, CONVERGENCE_EPS, MAX_ITERATIONS)
            .ok_or(Error::NoConvergence { what })?;
        let sigma_max = svd.singular_values.max();
        let threshold = rank_tolerance * sigma_max;
        let rank = svd
            .singular_values
            .iter()
            .take_while(|&&s| s > threshold && s > 0.0)
            .count();
        let (Some(u), Some(v_t)) = (svd.u, svd.v_t) else {
            panic!("nalgebra SVD asked for U and V^T returned none");
        };
        Ok(Self {
            u: u.columns(0, rank).into_owned(),
            sigma: svd.singular_values.rows(0, rank).into_owned(),
            v: v_t.rows(0, rank).transpose(),
        })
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
