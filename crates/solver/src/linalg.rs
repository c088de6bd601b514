//! Rank-revealing decompositions with the explicit relative tolerance of DESIGN.md
//! ("`rank_tolerance` is relative to the largest singular value and serves every
//! pseudo-inverse, rank and full-rank factorisation").

use nalgebra::{Cholesky, DMatrix, DVector, SymmetricEigen};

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

/// One-sided Jacobi sweeps allowed; after a pivoted QR convergence takes 2 to 6 sweeps for
/// the sizes here, so more than this means something is wrong.
const MAX_SWEEPS: usize = 60;

/// Rows of a pivoted-QR `R` whose diagonal is below `DROP_TOLERANCE * |X|_F` are dropped
/// before the Jacobi sweeps: column pivoting makes every entry of those rows at most that
/// diagonal, so dropping them perturbs X at rounding level only.
const DROP_TOLERANCE: f64 = f64::EPSILON;

/// Hestenes' one-sided Jacobi: rotates the columns of `x` (p x q, column-major) pairwise
/// until they are mutually orthogonal, applying the same rotations to `v` (q x q), so that
/// on return `x_in V = x_out` with orthogonal columns. `None` if it does not converge.
fn hestenes(x: &mut [f64], p: usize, q: usize, v: &mut [f64]) -> Option<()> {
    let tol = p as f64 * JACOBI_TOLERANCE;
    // Columns below rounding level of the whole matrix (squared norm < (eps |x|_F)^2) are
    // zero for any rank tolerance; rotating them only churns rounding noise.
    let negligible = (f64::EPSILON * f64::EPSILON) * x.iter().map(|e| e * e).sum::<f64>();
    let mut norms = vec![0.0; q];
    for _ in 0..MAX_SWEEPS {
        // Squared column norms, exact at the start of each sweep and updated by the
        // rotations within it (a' = a - t g, b' = b + t g).
        for (k, n) in norms.iter_mut().enumerate() {
            *n = x[k * p..(k + 1) * p].iter().map(|e| e * e).sum();
        }
        let mut rotated = false;
        for i in 0..q {
            for j in i + 1..q {
                let (a, b) = (norms[i], norms[j]);
                if a <= negligible || b <= negligible {
                    continue;
                }
                let (head, tail) = x.split_at_mut(j * p);
                let xi = &mut head[i * p..(i + 1) * p];
                let xj = &mut tail[..p];
                let g: f64 = xi.iter().zip(xj.iter()).map(|(s, t)| s * t).sum();
                if g.abs() <= tol * (a * b).sqrt() {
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
                norms[i] = a - t * g;
                norms[j] = b + t * g;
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

/// `R^-1` of an upper-triangular R by back substitution (n^3 / 6 multiplications; nalgebra's
/// general triangular solve against the identity costs several times more at these sizes).
/// `None` if a diagonal entry is zero.
fn upper_triangular_inverse(r: &DMatrix<f64>) -> Option<DMatrix<f64>> {
    let n = r.nrows();
    let rd = r.as_slice();
    if (0..n).any(|i| rd[i * n + i] == 0.0) {
        return None;
    }
    let mut inv = DMatrix::zeros(n, n);
    let id = inv.as_mut_slice();
    // Column j of R^-1 solves R x = e_j; x is zero below row j.
    for j in 0..n {
        let col = &mut id[j * n..(j + 1) * n];
        col[j] = 1.0 / rd[j * n + j];
        for i in (0..j).rev() {
            let s: f64 = (i + 1..=j).map(|k| rd[k * n + i] * col[k]).sum();
            col[i] = -s / rd[i * n + i];
        }
    }
    Some(inv)
}

/// `x <- (I - beta v v^T) x`.
fn reflect(x: &mut [f64], v: &[f64], beta: f64) {
    let dot: f64 = x.iter().zip(v).map(|(a, b)| a * b).sum();
    let f = beta * dot;
    for (xi, vi) in x.iter_mut().zip(v) {
        *xi -= f * vi;
    }
}

/// `(x, y) <- (c x - s y, s x + c y)`.
fn rotate(x: &mut [f64], y: &mut [f64], c: f64, s: f64) {
    for (xk, yk) in x.iter_mut().zip(y.iter_mut()) {
        let (a, b) = (*xk, *yk);
        *xk = c * a - s * b;
        *yk = s * a + c * b;
    }
}

/// A downdated partial column norm below this fraction of its last exact value has lost
/// most of its digits to cancellation and is recomputed (squared-norm form of LAPACK's
/// `sqrt(eps)` test in xLAQP2).
const NORM_RECOMPUTE: f64 = 1e-6;

/// Householder QR with column pivoting (largest remaining column norm first) of a p x q
/// matrix, p >= q: `X[:, perm[j]] = (Q R)[:, j]`, Q p x q with orthonormal columns, R q x q
/// upper triangular with non-increasing |diagonal|.
#[derive(Debug, Clone)]
pub(crate) struct PivotedQr {
    q: DMatrix<f64>,
    r: DMatrix<f64>,
    perm: Vec<usize>,
    /// `|X|_F`.
    norm: f64,
}

impl PivotedQr {
    fn new(mut x: DMatrix<f64>) -> Self {
        let (p, q) = x.shape();
        debug_assert!(p >= q, "PivotedQr takes a tall matrix");
        let norm = x.norm();
        let mut perm: Vec<usize> = (0..q).collect();
        // Squared norms of each column's remaining rows, and their value when last exact.
        let mut partial: Vec<f64> = x
            .as_slice()
            .chunks_exact(p)
            .map(|c| c.iter().map(|e| e * e).sum())
            .collect();
        let mut full = partial.clone();
        // Householder vectors v_k (length p - k, stored full length) and their 2 / |v|^2.
        let mut vs = vec![0.0; p * q];
        let mut betas = vec![0.0; q];
        for k in 0..q {
            // Pivot: the remaining column of largest (partial) norm.
            let (mut best, mut best_norm2) = (k, -1.0);
            for (j, &n2) in partial.iter().enumerate().skip(k) {
                if n2 > best_norm2 {
                    (best, best_norm2) = (j, n2);
                }
            }
            if best != k {
                x.swap_columns(k, best);
                perm.swap(k, best);
                partial.swap(k, best);
                full.swap(k, best);
            }
            // The pivot's norm exactly (the downdated value only chose it): the reflection
            // must map this column onto alpha e_k.
            let col_norm = x.as_slice()[k * p + k..(k + 1) * p]
                .iter()
                .map(|e| e * e)
                .sum::<f64>()
                .sqrt();
            if col_norm == 0.0 {
                continue; // all remaining columns are zero: R's trailing block is zero
            }
            let alpha = if x[(k, k)] >= 0.0 {
                -col_norm
            } else {
                col_norm
            };
            let data = x.as_mut_slice();
            let vk = &mut vs[k * p + k..(k + 1) * p];
            vk.copy_from_slice(&data[k * p + k..(k + 1) * p]);
            vk[0] -= alpha;
            let beta = 2.0 / vk.iter().map(|e| e * e).sum::<f64>();
            let vk = &vs[k * p + k..(k + 1) * p];
            // Apply H = I - beta v v^T to the remaining columns.
            for j in k + 1..q {
                reflect(&mut data[j * p + k..(j + 1) * p], vk, beta);
            }
            data[k * p + k] = alpha;
            data[k * p + k + 1..(k + 1) * p].fill(0.0);
            betas[k] = beta;
            // Downdate the partial norms of rows k+1.. (LAPACK's xGEQP3 recipe): exact after
            // removing row k's entry, recomputed when cancellation has eaten the digits.
            for j in k + 1..q {
                let e = data[j * p + k];
                partial[j] -= e * e;
                if partial[j] <= NORM_RECOMPUTE * full[j] {
                    let col = &data[j * p + k + 1..(j + 1) * p];
                    partial[j] = col.iter().map(|v| v * v).sum();
                    full[j] = partial[j];
                }
            }
        }
        // Q = H_0 ... H_{q-1} [I; 0], accumulated backwards.
        let mut qm = DMatrix::identity(p, q);
        let qd = qm.as_mut_slice();
        for k in (0..q).rev() {
            if betas[k] == 0.0 {
                continue;
            }
            let v = &vs[k * p + k..(k + 1) * p];
            for j in k..q {
                reflect(&mut qd[j * p + k..(j + 1) * p], v, betas[k]);
            }
        }
        let r = x.rows(0, q).upper_triangle();
        Self {
            q: qm,
            r,
            perm,
            norm,
        }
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

/// `m` or `m^T`, whichever is tall, and its pivoted QR.
fn tall_qr(m: &DMatrix<f64>) -> (PivotedQr, bool) {
    let transposed = m.ncols() > m.nrows();
    let x = if transposed { m.transpose() } else { m.clone() };
    (PivotedQr::new(x), transposed)
}

impl TruncatedSvd {
    /// Decomposes `m`, keeping singular values `> rank_tolerance * sigma_max`.
    ///
    /// A pivoted Householder QR followed by one-sided Jacobi (Hestenes) on `R^T`, rather than
    /// nalgebra's Golub-Kahan SVD: nalgebra 0.35 returns factors that do not multiply back to
    /// the matrix for some rank-deficient input (dimforge/nalgebra#1172; e.g. a random 9 x 5
    /// matrix of rank 3 recomposes with a 10 % error), and rank-deficient input is the rule
    /// here (`J_0 = [A | 0]`, `J_1` with few distal joints). The QR makes the Jacobi sweeps
    /// few and short (Drmac and Veselic's preconditioning).
    pub fn new(m: &DMatrix<f64>, rank_tolerance: f64, what: &'static str) -> Result<Self, Error> {
        let (rows, cols) = m.shape();
        if rows == 0 || cols == 0 {
            return Ok(Self::empty(rows, cols));
        }
        if m.as_slice().iter().any(|x| !x.is_finite()) {
            return Err(Error::NonFinite { what });
        }
        let (qr, transposed) = tall_qr(m);
        Self::from_qr(&qr, transposed, rank_tolerance, what)
    }

    /// The SVD of `X` (= m, or m^T when `transposed`) from its pivoted QR `X P = Q R`.
    fn from_qr(
        qr: &PivotedQr,
        transposed: bool,
        rank_tolerance: f64,
        what: &'static str,
    ) -> Result<Self, Error> {
        let (p, q) = qr.q.shape();
        let drop = DROP_TOLERANCE * qr.norm;
        let k = (0..q).take_while(|&i| qr.r[(i, i)].abs() > drop).count();
        if k == 0 {
            let (rows, cols) = if transposed { (q, p) } else { (p, q) };
            return Ok(Self::empty(rows, cols));
        }
        // Y = R_k^T (q x k); Jacobi: Y V_y = W, W = U_y S. Then R_k = V_y S U_y^T and
        // X P = Q_k R_k, so X = (Q_k V_y) S (P U_y)^T.
        let mut y = qr.r.rows(0, k).transpose();
        let mut v_y = DMatrix::identity(k, k);
        hestenes(y.as_mut_slice(), q, k, v_y.as_mut_slice())
            .ok_or(Error::NoConvergence { what })?;
        let norms: Vec<f64> = y.column_iter().map(|c| c.norm()).collect();
        let mut order: Vec<usize> = (0..k).collect();
        order.sort_by(|&i, &j| norms[j].total_cmp(&norms[i]));
        let threshold = rank_tolerance * norms[order[0]];
        let rank = order
            .iter()
            .take_while(|&&i| norms[i] > threshold && norms[i] > 0.0)
            .count();
        let kept = &order[..rank];
        let sigma = DVector::from_iterator(rank, kept.iter().map(|&i| norms[i]));
        // Right singular vectors of X: P U_y, row perm[j] of it = row j of U_y.
        let mut right = DMatrix::zeros(q, rank);
        for (c, &i) in kept.iter().enumerate() {
            let s = norms[i];
            for j in 0..q {
                right[(qr.perm[j], c)] = y[(j, i)] / s;
            }
        }
        let left = mul(
            &qr.q.columns(0, k).into_owned(),
            &v_y.select_columns(kept.iter()),
        );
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
        mul_tr(&v_scaled, &self.u)
    }
}

/// A full-rank factorisation `M = T U` (T: rows x s, U: s x cols, s = rank M under the
/// relative tolerance) with both pseudo-inverses, so that `M^+ = U^+ T^+`.
///
/// Fast path: a Householder QR of `M` (tall) or `M^T` (wide), used only when it *certifies*
/// full rank: `sigma_min / sigma_max >= 1 / (|R|_F |R^-1|_F) > rank_tolerance`, so the rank
/// decision is exactly the SVD's. Anything else (rank deficient, or too ill-conditioned for
/// the bound) goes through the one-sided Jacobi SVD.
#[derive(Debug, Clone)]
pub(crate) struct Factors {
    /// `T` (rows x s).
    pub t: DMatrix<f64>,
    /// `U` (s x cols).
    pub u: DMatrix<f64>,
    /// `T^+` (s x rows).
    pub t_pinv: DMatrix<f64>,
    /// `U^+` (cols x s).
    pub u_pinv: DMatrix<f64>,
    /// `U` has orthonormal rows (`U^+ = U^T`).
    pub u_orthonormal: bool,
}

impl Factors {
    /// Factors `m` under `rank_tolerance`.
    pub fn new(m: &DMatrix<f64>, rank_tolerance: f64, what: &'static str) -> Result<Self, Error> {
        let (rows, cols) = m.shape();
        if rows == 0 || cols == 0 {
            return Ok(Self::from_svd(TruncatedSvd::empty(rows, cols)));
        }
        if m.as_slice().iter().any(|x| !x.is_finite()) {
            return Err(Error::NonFinite { what });
        }
        let (qr, transposed) = tall_qr(m);
        if let Some(f) = Self::certified(&qr, transposed, rank_tolerance) {
            return Ok(f);
        }
        if let Some(f) = Self::certified_deficient(&qr, transposed, rank_tolerance) {
            return Ok(f);
        }
        Ok(Self::from_svd(TruncatedSvd::from_qr(
            &qr,
            transposed,
            rank_tolerance,
            what,
        )?))
    }

    /// The factors straight from `X P = Q R` when R certifies full rank.
    fn certified(qr: &PivotedQr, transposed: bool, rank_tolerance: f64) -> Option<Self> {
        let n = qr.r.ncols();
        let r_inv = upper_triangular_inverse(&qr.r)?;
        let bound = qr.r.norm() * r_inv.norm() * rank_tolerance;
        // `is_finite` also rejects a NaN or infinity from a near-singular R.
        if !bound.is_finite() || bound >= 1.0 {
            return None;
        }
        let perm = &qr.perm;
        Some(if transposed {
            // M^T P = Q R, so M = P R^T Q^T: T = P R^T, U = Q^T.
            let mut t = DMatrix::zeros(n, n);
            let mut t_pinv = DMatrix::zeros(n, n);
            for (j, &pj) in perm.iter().enumerate() {
                t.row_mut(pj).copy_from(&qr.r.column(j).transpose());
                t_pinv.column_mut(pj).copy_from(&r_inv.row(j).transpose());
            }
            Self {
                t,
                t_pinv,
                u: qr.q.transpose(),
                u_pinv: qr.q.clone(),
                u_orthonormal: true,
            }
        } else {
            // M P = Q R, so M = Q (R P^T): T = Q, U = R P^T.
            let mut u = DMatrix::zeros(n, n);
            let mut u_pinv = DMatrix::zeros(n, n);
            for (j, &pj) in perm.iter().enumerate() {
                u.column_mut(pj).copy_from(&qr.r.column(j));
                u_pinv.row_mut(pj).copy_from(&r_inv.row(j));
            }
            Self {
                t_pinv: qr.q.transpose(),
                t: qr.q.clone(),
                u,
                u_pinv,
                u_orthonormal: false,
            }
        })
    }

    /// Rank k < q certified from `X P = Q [R11 R12; 0 R22]`: with
    /// `|R22|_F <= tol |R_00|` (so `sigma_{k+1} <= tol sigma_max`) and, from the complete
    /// orthogonal decomposition `[R11 R12]^T P2 = Z L`, `1 / (|R|_F |L^-1|_F) > tol` (so
    /// `sigma_k > tol sigma_max`): the rank is the SVD's, and `X P = Q_k P2 L^T Z^T` up to
    /// the rounding-level `R22`.
    fn certified_deficient(qr: &PivotedQr, transposed: bool, rank_tolerance: f64) -> Option<Self> {
        let q = qr.r.ncols();
        let r00 = qr.r[(0, 0)].abs();
        if r00 == 0.0 {
            return None;
        }
        let k = (0..q)
            .take_while(|&i| qr.r[(i, i)].abs() > rank_tolerance * r00)
            .count();
        if k == q || qr.r.view((k, k), (q - k, q - k)).norm() > rank_tolerance * r00 {
            return None;
        }
        let cod = PivotedQr::new(qr.r.rows(0, k).transpose());
        let l_inv = upper_triangular_inverse(&cod.r)?;
        let bound = qr.r.norm() * l_inv.norm() * rank_tolerance;
        if !bound.is_finite() || bound >= 1.0 {
            return None;
        }
        // Q_k P2 (columns permuted) and P Z (rows permuted).
        let p = qr.q.nrows();
        let mut qk_p2 = DMatrix::zeros(p, k);
        for (j, &pj) in cod.perm.iter().enumerate() {
            qk_p2.column_mut(j).copy_from(&qr.q.column(pj));
        }
        let mut p_z = DMatrix::zeros(q, k);
        for (j, &pj) in qr.perm.iter().enumerate() {
            p_z.row_mut(pj).copy_from(&cod.q.row(j));
        }
        let l = &cod.r;
        Some(if transposed {
            // M = (P Z) L (Q_k P2)^T.
            Self {
                t: mul(&p_z, l),
                t_pinv: l_inv * p_z.transpose(),
                u: qk_p2.transpose(),
                u_pinv: qk_p2,
                u_orthonormal: true,
            }
        } else {
            // M = (Q_k P2 L^T) (P Z)^T.
            Self {
                t: mul_tr(&qk_p2, l),
                t_pinv: l_inv.transpose() * qk_p2.transpose(),
                u: p_z.transpose(),
                u_pinv: p_z,
                u_orthonormal: true,
            }
        })
    }

    fn from_svd(svd: TruncatedSvd) -> Self {
        let mut t = svd.u.clone();
        let mut t_pinv = svd.u.transpose();
        for (k, s) in svd.sigma.iter().enumerate() {
            t.column_mut(k).scale_mut(*s);
            t_pinv.row_mut(k).unscale_mut(*s);
        }
        Self {
            t,
            u: svd.v.transpose(),
            t_pinv,
            u_pinv: svd.v,
            u_orthonormal: true,
        }
    }

    /// The rank s.
    pub fn rank(&self) -> usize {
        self.t.ncols()
    }

    /// `M^+ = U^+ T^+`.
    pub fn pseudo_inverse(&self) -> DMatrix<f64> {
        mul(&self.u_pinv, &self.t_pinv)
    }
}

/// A symmetric matrix, either certified positive definite (Cholesky, with its inverse) or
/// eigen-decomposed.
#[derive(Debug, Clone)]
pub(crate) enum Symmetric {
    /// Positive definite with `sigma_min / sigma_max >= 1 / (tr K tr K^-1) > rank_tolerance`:
    /// full rank under the tolerance, and `K^+ = K^-1`.
    PositiveDefinite {
        /// `K^-1`.
        inverse: DMatrix<f64>,
    },
    /// Anything else.
    General(SymmetricDecomposition),
}

impl Symmetric {
    /// Decomposes the symmetric matrix `m` (its lower triangle is read).
    pub fn new(m: &DMatrix<f64>, rank_tolerance: f64, what: &'static str) -> Result<Self, Error> {
        if m.nrows() > 0
            && let Some(chol) = Cholesky::new(m.clone())
        {
            let inverse = chol.inverse();
            // For K positive definite sigma_max <= tr K and 1 / sigma_min <= tr K^-1.
            if m.trace() * inverse.trace() * rank_tolerance < 1.0 {
                return Ok(Self::PositiveDefinite { inverse });
            }
        }
        Ok(Self::General(SymmetricDecomposition::new(m, what)?))
    }

    /// `K = B D B^T` (B: n x k, D: k x k symmetric), through the thin decomposition when
    /// k < n.
    pub fn low_rank(
        b: &DMatrix<f64>,
        d: &DMatrix<f64>,
        rank_tolerance: f64,
        what: &'static str,
    ) -> Result<Self, Error> {
        if b.ncols() < b.nrows() {
            Ok(Self::General(SymmetricDecomposition::low_rank(b, d, what)?))
        } else {
            let k = mul_tr(&mul(b, d), b);
            Self::new(&((&k + k.transpose()) * 0.5), rank_tolerance, what)
        }
    }

    /// Positive semidefinite in the sense of [`SymmetricDecomposition::is_positive_semidefinite`].
    pub fn is_positive_semidefinite(&self, rank_tolerance: f64) -> bool {
        match self {
            Self::PositiveDefinite { .. } => true,
            Self::General(eig) => eig.is_positive_semidefinite(rank_tolerance),
        }
    }

    /// `K^+` with the relative tolerance.
    pub fn pseudo_inverse(&self, rank_tolerance: f64) -> DMatrix<f64> {
        match self {
            Self::PositiveDefinite { inverse } => inverse.clone(),
            Self::General(eig) => eig.pseudo_inverse(rank_tolerance),
        }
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
        if m.as_slice().iter().any(|x| !x.is_finite()) {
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

    /// Smallest eigenvalue (`+inf` for an empty matrix); a thin decomposition (fewer
    /// eigenvectors than rows) has zero for the unlisted eigenvalues.
    pub fn min(&self) -> f64 {
        let listed = self.values.iter().fold(f64::INFINITY, |a, v| a.min(*v));
        if self.vectors.ncols() < self.vectors.nrows() {
            listed.min(0.0)
        } else {
            listed
        }
    }

    /// The thin decomposition of `K = B D B^T` (B: n x k with k < n, D: k x k symmetric):
    /// with `B P = Q R`, `K = Q (R P^T D P R^T) Q^T`, so the k x k eigenproblem gives every
    /// nonzero eigenpair and the other n - k eigenvalues are zero. O(n k^2) instead of O(n^3).
    pub fn low_rank(b: &DMatrix<f64>, d: &DMatrix<f64>, what: &'static str) -> Result<Self, Error> {
        debug_assert!(b.ncols() < b.nrows(), "low_rank takes a tall B");
        let qr = PivotedQr::new(b.clone());
        let k = b.ncols();
        let d_p = DMatrix::from_fn(k, k, |i, j| d[(qr.perm[i], qr.perm[j])]);
        let small = mul_tr(&mul(&qr.r, &d_p), &qr.r);
        let small = (&small + small.transpose()) * 0.5;
        let eig = Self::new(&small, what)?;
        Ok(Self {
            values: eig.values,
            vectors: mul(&qr.q, &eig.vectors),
        })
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
        mul_tr(&q_scaled, &q)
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
    match Factors::new(m, rank_tolerance, "matrix") {
        Ok(f) => (f.pseudo_inverse(), f.rank()),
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

/// `a * b`. The product helpers are one place to tune small products (nalgebra's `*` on
/// dynamic matrices goes through matrixmultiply above 5 x 5; hand-written kernels measured
/// no faster for the 7..30-sized matrices of a solve).
pub(crate) fn mul(a: &DMatrix<f64>, b: &DMatrix<f64>) -> DMatrix<f64> {
    a * b
}

/// `a^T * b`.
pub(crate) fn tr_mul(a: &DMatrix<f64>, b: &DMatrix<f64>) -> DMatrix<f64> {
    a.tr_mul(b)
}

/// `a * b^T`.
pub(crate) fn mul_tr(a: &DMatrix<f64>, b: &DMatrix<f64>) -> DMatrix<f64> {
    a * b.transpose()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn upper_triangular_inverse_inverts() {
        let r = DMatrix::from_fn(5, 5, |i, j| {
            if j >= i {
                1.0 + (i * 5 + j) as f64 * 0.1
            } else {
                0.0
            }
        });
        let inv = upper_triangular_inverse(&r).unwrap();
        approx::assert_relative_eq!(&r * &inv, DMatrix::identity(5, 5), epsilon = 1e-12);
        let mut singular = r.clone();
        singular[(3, 3)] = 0.0;
        assert!(upper_triangular_inverse(&singular).is_none());
    }

    #[test]
    fn small_products_match_nalgebra() {
        let a = DMatrix::from_fn(5, 3, |i, j| (i * 3 + j) as f64 - 4.0);
        let b = DMatrix::from_fn(3, 4, |i, j| (i + 2 * j) as f64 * 0.5);
        let c = DMatrix::from_fn(5, 4, |i, j| (i as f64 - j as f64) * 0.25);
        approx::assert_relative_eq!(mul(&a, &b), &a * &b, epsilon = 1e-12);
        approx::assert_relative_eq!(tr_mul(&a, &c), a.transpose() * &c, epsilon = 1e-12);
        let d = DMatrix::from_fn(6, 3, |i, j| (i * j) as f64 - 1.5);
        approx::assert_relative_eq!(mul_tr(&a, &d), &a * d.transpose(), epsilon = 1e-12);
        let empty = DMatrix::<f64>::zeros(0, 3);
        assert_eq!(mul(&empty, &b).shape(), (0, 4));
    }
}
