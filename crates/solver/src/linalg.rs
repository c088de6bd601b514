//! Rank-revealing decompositions with the explicit relative tolerance of DESIGN.md
//! ("`rank_tolerance` is relative to the largest singular value and serves every
//! pseudo-inverse, rank and full-rank factorisation").
//!
//! Every decomposition is a reusable value: its buffers are sized by the first call and
//! reused by later ones, so a control loop that keeps them decomposes without allocating.

use nalgebra::DMatrix;

use crate::Error;
use crate::dense::{
    axpy, copy_into, dot, grow, is_finite, mul_into, norm, reshape, reshape_zeros, symmetrize,
    transpose_into,
};
use crate::gauss_jordan::SquareInverse;

/// One-sided Jacobi: a pair of columns of length p counts as orthogonal once
/// `|x_i . x_j| <= p * JACOBI_TOLERANCE * |x_i| |x_j|`: the rounding error of a dot product
/// of length p is up to p machine epsilons relative, so a tighter test may never be met.
const JACOBI_TOLERANCE: f64 = f64::EPSILON;

/// Jacobi sweeps allowed (one-sided for the SVD, two-sided for symmetric eigenproblems):
/// both converge quadratically, in 2 to 10 sweeps at the sizes here, so more than this
/// means the input is not what it should be (it is finite: that is checked first).
const MAX_SWEEPS: usize = 60;

/// Rows of a pivoted-QR `R` whose diagonal is below `DROP_TOLERANCE * |X|_F` are dropped
/// before the Jacobi sweeps: column pivoting makes every entry of those rows at most that
/// diagonal, so dropping them perturbs X at rounding level only.
const DROP_TOLERANCE: f64 = f64::EPSILON;

/// A downdated partial column norm below this fraction of its last exact value has lost
/// most of its digits to cancellation and is recomputed (squared-norm form of LAPACK's
/// `sqrt(eps)` test in xLAQP2).
const NORM_RECOMPUTE: f64 = 1e-6;

/// Hestenes' one-sided Jacobi: rotates the columns of `x` (p x q, column-major) pairwise
/// until they are mutually orthogonal, applying the same rotations to `v` (q x q), so that
/// on return `x_in V = x_out` with orthogonal columns. `norms` is scratch. `None` if it
/// does not converge.
fn hestenes(x: &mut [f64], p: usize, q: usize, v: &mut [f64], norms: &mut Vec<f64>) -> Option<()> {
    let tol = p as f64 * JACOBI_TOLERANCE;
    // Columns below rounding level of the whole matrix (squared norm < (eps |x|_F)^2) are
    // zero for any rank tolerance; rotating them only churns rounding noise.
    let negligible = (f64::EPSILON * f64::EPSILON) * x.iter().map(|e| e * e).sum::<f64>();
    norms.clear();
    norms.resize(q, 0.0);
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
                let g = dot(xi, xj);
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

/// `(x, y) <- (c x - s y, s x + c y)`.
#[inline]
fn rotate(x: &mut [f64], y: &mut [f64], c: f64, s: f64) {
    for (xk, yk) in x.iter_mut().zip(y.iter_mut()) {
        let (a, b) = (*xk, *yk);
        *xk = c * a - s * b;
        *yk = s * a + c * b;
    }
}

/// `out = R^-1` of an upper-triangular `r` by back substitution, column by column
/// (n^3 / 6 multiplications). `false` if a diagonal entry is zero.
pub(crate) fn upper_triangular_inverse_into(r: &DMatrix<f64>, out: &mut DMatrix<f64>) -> bool {
    let n = r.nrows();
    let rd = r.as_slice();
    if (0..n).any(|i| rd[i * n + i] == 0.0) {
        return false;
    }
    reshape_zeros(out, n, n);
    let id = out.as_mut_slice();
    // Column j of R^-1 solves R x = e_j (x is zero below row j), by back substitution
    // along the columns of R (contiguous): x_k /= r_kk, then x[..k] -= x_k R[..k, k].
    for j in 0..n {
        let col = &mut id[j * n..(j + 1) * n];
        col[j] = 1.0;
        for k in (0..=j).rev() {
            col[k] /= rd[k * n + k];
            let xk = col[k];
            axpy(&mut col[..k], -xk, &rd[k * n..k * n + k]);
        }
    }
    true
}

/// Householder QR with column pivoting (largest remaining column norm first) of a p x q
/// matrix X, p >= q: `X[:, perm[j]] = (Q R)[:, j]`, Q p x q with orthonormal columns, R q x q
/// upper triangular with non-increasing |diagonal|.
#[derive(Debug, Clone, Default)]
pub(crate) struct PivotedQr {
    /// X, overwritten: R in the upper triangle, the Householder vectors' tails below it.
    work: DMatrix<f64>,
    /// Leading entries of the Householder vectors.
    heads: Vec<f64>,
    /// `2 / |v_k|^2` (0: no reflection).
    betas: Vec<f64>,
    /// Squared norms of each column's remaining rows, and their value when last exact.
    partial: Vec<f64>,
    full: Vec<f64>,
    /// `Q` (p x q).
    pub q: DMatrix<f64>,
    /// `R` (q x q).
    pub r: DMatrix<f64>,
    /// The column permutation.
    pub perm: Vec<usize>,
    /// `|X|_F`.
    pub norm: f64,
}

impl PivotedQr {
    /// Room for a d x d input without allocating.
    pub fn reserve(&mut self, d: usize) {
        for m in [&mut self.work, &mut self.q, &mut self.r] {
            grow(m, d * d);
        }
        for v in [
            &mut self.heads,
            &mut self.betas,
            &mut self.partial,
            &mut self.full,
        ] {
            v.reserve(d);
        }
        self.perm.reserve(d);
    }

    /// Decomposes `src` (tall), or `src^T` when `transposed`.
    pub fn compute(&mut self, src: &DMatrix<f64>, transposed: bool) {
        if transposed {
            transpose_into(&mut self.work, src);
        } else {
            copy_into(&mut self.work, src);
        }
        let (p, q) = self.work.shape();
        debug_assert!(p >= q, "PivotedQr takes a tall matrix");
        self.norm = norm(&self.work);
        self.perm.clear();
        self.perm.extend(0..q);
        self.partial.clear();
        self.partial.extend(
            self.work
                .as_slice()
                .chunks_exact(p.max(1))
                .take(q)
                .map(|c| c.iter().map(|e| e * e).sum::<f64>()),
        );
        self.full.clear();
        self.full.extend_from_slice(&self.partial);
        self.heads.clear();
        self.heads.resize(q, 0.0);
        self.betas.clear();
        self.betas.resize(q, 0.0);
        let data = self.work.as_mut_slice();
        for k in 0..q {
            // Pivot: the remaining column of largest (partial) norm.
            let (mut best, mut best_norm2) = (k, -1.0);
            for (j, &n2) in self.partial.iter().enumerate().skip(k) {
                if n2 > best_norm2 {
                    (best, best_norm2) = (j, n2);
                }
            }
            if best != k {
                let (head, tail) = data.split_at_mut(best * p);
                head[k * p..(k + 1) * p].swap_with_slice(&mut tail[..p]);
                self.perm.swap(k, best);
                self.partial.swap(k, best);
                self.full.swap(k, best);
            }
            // The pivot's norm exactly (the downdated value only chose it): the reflection
            // must map this column onto alpha e_k.
            let col_norm = data[k * p + k..(k + 1) * p]
                .iter()
                .map(|e| e * e)
                .sum::<f64>()
                .sqrt();
            if col_norm == 0.0 {
                continue; // all remaining columns are zero: R's trailing block is zero
            }
            let xkk = data[k * p + k];
            let alpha = if xkk >= 0.0 { -col_norm } else { col_norm };
            let head = xkk - alpha;
            let (before, after) = data.split_at_mut((k + 1) * p);
            let tail = &before[k * p + k + 1..];
            let beta = 2.0 / (head * head + tail.iter().map(|e| e * e).sum::<f64>());
            // Apply H = I - beta v v^T to the remaining columns.
            for col in after.chunks_exact_mut(p) {
                let x = &mut col[k..];
                let f = beta * (head * x[0] + dot(tail, &x[1..]));
                x[0] -= f * head;
                axpy(&mut x[1..], -f, tail);
            }
            before[k * p + k] = alpha;
            self.heads[k] = head;
            self.betas[k] = beta;
            // Downdate the partial norms of rows k+1.. (LAPACK's xGEQP3 recipe): exact after
            // removing row k's entry, recomputed when cancellation has eaten the digits.
            for j in k + 1..q {
                let e = data[j * p + k];
                self.partial[j] -= e * e;
                if self.partial[j] <= NORM_RECOMPUTE * self.full[j] {
                    let col = &data[j * p + k + 1..(j + 1) * p];
                    self.partial[j] = col.iter().map(|v| v * v).sum();
                    self.full[j] = self.partial[j];
                }
            }
        }
        // Q = H_0 ... H_{q-1} [I; 0], accumulated backwards.
        reshape_zeros(&mut self.q, p, q);
        let qd = self.q.as_mut_slice();
        for k in 0..q {
            qd[k * p + k] = 1.0;
        }
        let data = self.work.as_slice();
        for k in (0..q).rev() {
            let beta = self.betas[k];
            if beta == 0.0 {
                continue;
            }
            let head = self.heads[k];
            let tail = &data[k * p + k + 1..(k + 1) * p];
            for col in qd.chunks_exact_mut(p).skip(k) {
                let x = &mut col[k..];
                let f = beta * (head * x[0] + dot(tail, &x[1..]));
                x[0] -= f * head;
                axpy(&mut x[1..], -f, tail);
            }
        }
        reshape_zeros(&mut self.r, q, q);
        let rd = self.r.as_mut_slice();
        for j in 0..q {
            rd[j * q..j * q + j + 1].copy_from_slice(&data[j * p..j * p + j + 1]);
        }
    }
}

/// A full-rank factorisation `M = T U` (T: rows x s, U: s x cols, s = rank M under the
/// relative tolerance) with both pseudo-inverses, so that `M^+ = U^+ T^+`.
///
/// Fast path: a Householder QR of `M` (tall) or `M^T` (wide), used only when it *certifies*
/// full rank: `sigma_min / sigma_max >= 1 / (|R|_F |R^-1|_F) > rank_tolerance`, so the rank
/// decision is exactly the SVD's. A rank-deficient `M` whose trailing `R22` is below the
/// tolerance is certified the same way through a complete orthogonal decomposition.
/// Anything else goes through the one-sided Jacobi SVD.
#[derive(Debug, Clone, Default)]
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
    /// A lower bound on the smallest nonzero singular value of the last matrix when its QR
    /// certified full rank (`1 / |R^-1|_F`); the smallest kept singular value when it went
    /// through the SVD; 0 otherwise.
    pub sigma_min: f64,
    scratch: FactorScratch,
}

/// The buffers of [`Factors::compute`].
#[derive(Debug, Clone, Default)]
struct FactorScratch {
    qr: PivotedQr,
    cod: PivotedQr,
    /// The square full-rank fast path of [`Factors::pseudo_inverse_of`].
    square: SquareInverse,
    r_inv: DMatrix<f64>,
    r_top: DMatrix<f64>,
    qk_p2: DMatrix<f64>,
    p_z: DMatrix<f64>,
    y: DMatrix<f64>,
    v_y: DMatrix<f64>,
    norms: Vec<f64>,
    order: Vec<usize>,
    left: DMatrix<f64>,
    right: DMatrix<f64>,
    /// One row of a pseudo-inverse being built.
    row: Vec<f64>,
}

impl Factors {
    /// Room for a d x d input without allocating.
    pub fn reserve(&mut self, d: usize) {
        let s = &mut self.scratch;
        for m in [
            &mut self.t,
            &mut self.u,
            &mut self.t_pinv,
            &mut self.u_pinv,
            &mut s.r_inv,
            &mut s.r_top,
            &mut s.qk_p2,
            &mut s.p_z,
            &mut s.y,
            &mut s.v_y,
            &mut s.left,
            &mut s.right,
        ] {
            grow(m, d * d);
        }
        s.qr.reserve(d);
        s.cod.reserve(d);
        s.square.reserve(d);
        s.norms.reserve(d);
        s.order.reserve(d);
        s.row.reserve(d);
    }

    /// Factors `m` under `rank_tolerance`.
    ///
    /// A pivoted Householder QR first; when it does not certify the rank, one-sided Jacobi
    /// (Hestenes) on `R^T` rather than nalgebra's Golub-Kahan SVD: nalgebra 0.35 returns
    /// factors that do not multiply back to the matrix for some rank-deficient input
    /// (dimforge/nalgebra#1172; pinned by `tests/nalgebra_svd.rs`), and rank-deficient
    /// input is the rule here (`J_0 = [A | 0]`, `J_1` with few distal joints). The QR makes
    /// the Jacobi sweeps few and short (Drmac and Veselic's preconditioning).
    pub fn compute(
        &mut self,
        m: &DMatrix<f64>,
        rank_tolerance: f64,
        what: &'static str,
    ) -> Result<(), Error> {
        self.compute_with(m, rank_tolerance, what, true)
    }

    /// As [`Factors::compute`], always through the SVD when `shortcuts` is false:
    /// `T = U_s diag(sigma)`, `U = V_s^T` with orthonormal rows.
    pub fn compute_with(
        &mut self,
        m: &DMatrix<f64>,
        rank_tolerance: f64,
        what: &'static str,
        shortcuts: bool,
    ) -> Result<(), Error> {
        let (rows, cols) = m.shape();
        if rows == 0 || cols == 0 {
            self.set_empty(rows, cols);
            return Ok(());
        }
        if !is_finite(m) {
            return Err(Error::NonFinite { what });
        }
        let transposed = cols > rows;
        self.scratch.qr.compute(m, transposed);
        if shortcuts
            && (self.certified(transposed, rank_tolerance)
                || self.certified_deficient(transposed, rank_tolerance))
        {
            return Ok(());
        }
        self.compute_svd(rows, cols, transposed, rank_tolerance, what)
    }

    fn set_empty(&mut self, rows: usize, cols: usize) {
        self.sigma_min = 0.0;
        reshape(&mut self.t, rows, 0);
        reshape(&mut self.u, 0, cols);
        reshape(&mut self.t_pinv, 0, rows);
        reshape(&mut self.u_pinv, cols, 0);
        self.u_orthonormal = true;
    }

    /// Whether R of `X P = Q R` certifies full rank, `1 / (|R|_F |R^-1|_F) > tol` (leaves
    /// `R^-1` in the scratch).
    fn certify(&mut self, rank_tolerance: f64) -> bool {
        let s = &mut self.scratch;
        if !upper_triangular_inverse_into(&s.qr.r, &mut s.r_inv) {
            return false;
        }
        let r_inv_norm = norm(&s.r_inv);
        let bound = norm(&s.qr.r) * r_inv_norm * rank_tolerance;
        // `is_finite` also rejects a NaN or infinity from a near-singular R.
        let certified = bound.is_finite() && bound < 1.0;
        // sigma_min = 1 / |R^-1|_2 >= 1 / |R^-1|_F.
        self.sigma_min = if certified { 1.0 / r_inv_norm } else { 0.0 };
        certified
    }

    /// The factors straight from `X P = Q R` when R certifies full rank.
    fn certified(&mut self, transposed: bool, rank_tolerance: f64) -> bool {
        if !self.certify(rank_tolerance) {
            return false;
        }
        let s = &self.scratch;
        let qr = &s.qr;
        let n = qr.r.ncols();
        let (r, r_inv, perm) = (&qr.r, &s.r_inv, &qr.perm);
        if transposed {
            // M^T P = Q R, so M = P R^T Q^T: T = P R^T, U = Q^T.
            reshape(&mut self.t, n, n);
            reshape(&mut self.t_pinv, n, n);
            for (j, &pj) in perm.iter().enumerate() {
                for c in 0..n {
                    self.t[(pj, c)] = r[(c, j)];
                    self.t_pinv[(c, pj)] = r_inv[(j, c)];
                }
            }
            transpose_into(&mut self.u, &qr.q);
            copy_into(&mut self.u_pinv, &qr.q);
            self.u_orthonormal = true;
        } else {
            // M P = Q R, so M = Q (R P^T): T = Q, U = R P^T.
            reshape(&mut self.u, n, n);
            reshape(&mut self.u_pinv, n, n);
            for (j, &pj) in perm.iter().enumerate() {
                for c in 0..n {
                    self.u[(c, pj)] = r[(c, j)];
                    self.u_pinv[(pj, c)] = r_inv[(j, c)];
                }
            }
            copy_into(&mut self.t, &qr.q);
            transpose_into(&mut self.t_pinv, &qr.q);
            self.u_orthonormal = false;
        }
        true
    }

    /// The rank of `m` (`m` itself is not kept): the certified QR's `min(rows, cols)` when
    /// it certifies full rank, else [`Factors::compute`]'s (which then holds the factors).
    ///
    /// # Errors
    /// As [`Factors::compute`].
    pub fn rank_of(
        &mut self,
        m: &DMatrix<f64>,
        rank_tolerance: f64,
        what: &'static str,
    ) -> Result<usize, Error> {
        let (rows, cols) = m.shape();
        if rows > 0 && cols > 0 && is_finite(m) {
            self.scratch.qr.compute(m, cols > rows);
            if self.certify(rank_tolerance) {
                return Ok(rows.min(cols));
            }
        }
        self.compute(m, rank_tolerance, what)?;
        Ok(self.rank())
    }

    /// `out = m^+` and the rank, as [`Factors::compute`] then
    /// [`Factors::pseudo_inverse_into`] would give, but when the QR certifies full rank
    /// straight from `Q` and `R^-1` (`M^+ = P R^-1 Q^T`, or `Q R^-T P^T` for a wide M)
    /// without forming the factors; a square M whose Gauss-Jordan inverse passes the same
    /// certificate (`|M|_F |M^-1|_F rank_tolerance < 1`) is inverted without the QR. The
    /// factors are left unset: use [`Factors::compute`] when they are needed.
    ///
    /// # Errors
    /// As [`Factors::compute`].
    pub fn pseudo_inverse_of(
        &mut self,
        m: &DMatrix<f64>,
        rank_tolerance: f64,
        what: &'static str,
        out: &mut DMatrix<f64>,
    ) -> Result<usize, Error> {
        let (rows, cols) = m.shape();
        if rows == 0 || cols == 0 {
            self.set_empty(rows, cols);
            reshape_zeros(out, cols, rows);
            return Ok(0);
        }
        if !is_finite(m) {
            return Err(Error::NonFinite { what });
        }
        // Square and certified regular: M^+ = M^-1 by Gauss-Jordan, with the QR's criterion.
        if rows == cols
            && let Some(sigma_min) = self.scratch.square.compute(m, rank_tolerance, out)
        {
            self.sigma_min = sigma_min;
            return Ok(rows);
        }
        let transposed = cols > rows;
        self.scratch.qr.compute(m, transposed);
        {
            if self.certify(rank_tolerance) {
                let s = &mut self.scratch;
                let (q, r_inv, perm, row) = (&s.qr.q, &s.r_inv, &s.qr.perm, &mut s.row);
                let (p, n) = q.shape();
                reshape(out, cols, rows);
                let qd = q.as_slice();
                let rd = r_inv.as_slice();
                let od = out.as_mut_slice();
                if transposed {
                    // M^+ = Q R^-T P^T (p x n): its column perm[j] is Q (R^-1 row j)^T,
                    // R^-1 upper triangular.
                    for (j, &pj) in perm.iter().enumerate() {
                        let col = &mut od[pj * p..(pj + 1) * p];
                        col.fill(0.0);
                        for k in j..n {
                            axpy(col, rd[k * n + j], &qd[k * p..(k + 1) * p]);
                        }
                    }
                } else {
                    // M^+ = P R^-1 Q^T (n x p): its row perm[j] is
                    // sum_{k >= j} R^-1[j, k] Q[:, k]^T, built contiguous, then scattered.
                    row.clear();
                    row.resize(p, 0.0);
                    for (j, &pj) in perm.iter().enumerate() {
                        row.fill(0.0);
                        for k in j..n {
                            axpy(row, rd[k * n + j], &qd[k * p..(k + 1) * p]);
                        }
                        for (c, &v) in row.iter().enumerate() {
                            od[c * n + pj] = v;
                        }
                    }
                }
                return Ok(n);
            }
        }
        if !self.certified_deficient(transposed, rank_tolerance) {
            self.compute_svd(rows, cols, transposed, rank_tolerance, what)?;
        }
        self.pseudo_inverse_into(out);
        Ok(self.rank())
    }

    /// Rank k < q certified from `X P = Q [R11 R12; 0 R22]`: with
    /// `|R22|_F <= tol |R_00|` (so `sigma_{k+1} <= tol sigma_max`) and, from the complete
    /// orthogonal decomposition `[R11 R12]^T P2 = Z L`, `1 / (|R|_F |L^-1|_F) > tol` (so
    /// `sigma_k > tol sigma_max`): the rank is the SVD's, and `X P = Q_k P2 L^T Z^T` up to
    /// the rounding-level `R22`.
    fn certified_deficient(&mut self, transposed: bool, rank_tolerance: f64) -> bool {
        let s = &mut self.scratch;
        let qr = &s.qr;
        let q = qr.r.ncols();
        let r00 = qr.r[(0, 0)].abs();
        if r00 == 0.0 {
            return false;
        }
        let k = (0..q)
            .take_while(|&i| qr.r[(i, i)].abs() > rank_tolerance * r00)
            .count();
        if k == q || qr.r.view((k, k), (q - k, q - k)).norm() > rank_tolerance * r00 {
            return false;
        }
        // [R11 R12]^T, q x k.
        reshape(&mut s.r_top, q, k);
        for i in 0..k {
            for j in 0..q {
                s.r_top[(j, i)] = qr.r[(i, j)];
            }
        }
        s.cod.compute(&s.r_top, false);
        if !upper_triangular_inverse_into(&s.cod.r, &mut s.r_inv) {
            return false;
        }
        let bound = norm(&qr.r) * norm(&s.r_inv) * rank_tolerance;
        if !bound.is_finite() || bound >= 1.0 {
            return false;
        }
        // Q_k P2 (columns permuted) and P Z (rows permuted).
        let p = qr.q.nrows();
        reshape(&mut s.qk_p2, p, k);
        for (j, &pj) in s.cod.perm.iter().enumerate() {
            s.qk_p2.column_mut(j).copy_from(&qr.q.column(pj));
        }
        reshape(&mut s.p_z, q, k);
        for (j, &pj) in qr.perm.iter().enumerate() {
            s.p_z.row_mut(pj).copy_from(&s.cod.q.row(j));
        }
        let (l, l_inv) = (&s.cod.r, &s.r_inv);
        // The products below are of triangular L with orthonormal-column factors.
        let (a, b) = if transposed {
            // M = (P Z) L (Q_k P2)^T: T = (P Z) L, U = (Q_k P2)^T.
            (&s.p_z, &s.qk_p2)
        } else {
            // M = (Q_k P2) L^T (P Z)^T: T = (Q_k P2) L^T, U = (P Z)^T.
            (&s.qk_p2, &s.p_z)
        };
        let rows = a.nrows();
        reshape_zeros(&mut self.t, rows, k);
        reshape_zeros(&mut self.t_pinv, k, rows);
        for c in 0..k {
            for i in 0..k {
                // T[:, c] = sum_i a[:, i] L'(i, c) with L' = L (transposed) or L^T.
                let lic = if transposed { l[(i, c)] } else { l[(c, i)] };
                if lic != 0.0 {
                    for rr in 0..rows {
                        self.t[(rr, c)] += a[(rr, i)] * lic;
                    }
                }
                // T^+ = L'^-1 a^T: T^+[c, :] = sum_i L'^-1(c, i) a[:, i]^T.
                let inv_ci = if transposed {
                    l_inv[(c, i)]
                } else {
                    l_inv[(i, c)]
                };
                if inv_ci != 0.0 {
                    for rr in 0..rows {
                        self.t_pinv[(c, rr)] += inv_ci * a[(rr, i)];
                    }
                }
            }
        }
        transpose_into(&mut self.u, b);
        copy_into(&mut self.u_pinv, b);
        self.u_orthonormal = true;
        true
    }

    /// The SVD of `X` (= M, or M^T when `transposed`) from its pivoted QR `X P = Q R`.
    fn compute_svd(
        &mut self,
        rows: usize,
        cols: usize,
        transposed: bool,
        rank_tolerance: f64,
        what: &'static str,
    ) -> Result<(), Error> {
        let s = &mut self.scratch;
        let qr = &s.qr;
        let (p, q) = qr.q.shape();
        let drop = DROP_TOLERANCE * qr.norm;
        let k = (0..q).take_while(|&i| qr.r[(i, i)].abs() > drop).count();
        if k == 0 {
            self.set_empty(rows, cols);
            return Ok(());
        }
        // Y = R_k^T (q x k); Jacobi: Y V_y = W, W = U_y S. Then R_k = V_y S U_y^T and
        // X P = Q_k R_k, so X = (Q_k V_y) S (P U_y)^T.
        reshape(&mut s.y, q, k);
        for i in 0..k {
            for j in 0..q {
                s.y[(j, i)] = qr.r[(i, j)];
            }
        }
        reshape_zeros(&mut s.v_y, k, k);
        s.v_y.fill_with_identity();
        hestenes(s.y.as_mut_slice(), q, k, s.v_y.as_mut_slice(), &mut s.norms)
            .ok_or(Error::NoConvergence { what })?;
        s.norms.clear();
        s.norms
            .extend(s.y.as_slice().chunks_exact(q).map(|c| dot(c, c).sqrt()));
        s.order.clear();
        s.order.extend(0..k);
        let norms = &s.norms;
        s.order
            .sort_unstable_by(|&i, &j| norms[j].total_cmp(&norms[i]).then(i.cmp(&j)));
        let threshold = rank_tolerance * norms[s.order[0]];
        let rank = s
            .order
            .iter()
            .take_while(|&&i| norms[i] > threshold && norms[i] > 0.0)
            .count();
        self.sigma_min = if rank > 0 {
            norms[s.order[rank - 1]]
        } else {
            0.0
        };
        // Right singular vectors of X: P U_y, row perm[j] of it = row j of U_y; left ones:
        // Q_k V_y.
        reshape(&mut s.right, q, rank);
        reshape_zeros(&mut s.left, p, rank);
        for (c, &i) in s.order[..rank].iter().enumerate() {
            let sigma = norms[i];
            for j in 0..q {
                s.right[(qr.perm[j], c)] = s.y[(j, i)] / sigma;
            }
            let qd = qr.q.as_slice();
            let left = &mut s.left.as_mut_slice()[c * p..(c + 1) * p];
            for kk in 0..k {
                let vki = s.v_y[(kk, i)];
                if vki != 0.0 {
                    axpy(left, vki, &qd[kk * p..(kk + 1) * p]);
                }
            }
        }
        let (u_m, v_m) = if transposed {
            (&s.right, &s.left)
        } else {
            (&s.left, &s.right)
        };
        // T = U_s diag(sigma), T^+ = diag(1/sigma) U_s^T, U = V_s^T, U^+ = V_s.
        copy_into(&mut self.t, u_m);
        transpose_into(&mut self.t_pinv, u_m);
        for (c, &i) in s.order[..rank].iter().enumerate() {
            let sigma = norms[i];
            self.t.column_mut(c).scale_mut(sigma);
            self.t_pinv.row_mut(c).unscale_mut(sigma);
        }
        transpose_into(&mut self.u, v_m);
        copy_into(&mut self.u_pinv, v_m);
        self.u_orthonormal = true;
        Ok(())
    }

    /// The rank s.
    pub fn rank(&self) -> usize {
        self.t.ncols()
    }

    /// `out = M^+ = U^+ T^+`.
    pub fn pseudo_inverse_into(&self, out: &mut DMatrix<f64>) {
        mul_into(out, &self.u_pinv, &self.t_pinv);
    }
}

/// `out = L^-1` of a lower-triangular L with a nonzero diagonal.
fn lower_triangular_inverse_into(l: &DMatrix<f64>, out: &mut DMatrix<f64>) {
    leading_lower_triangular_inverse_into(l, l.nrows(), out);
}

/// `out = L_11^-1` (r x r) of the leading r x r block `L_11` of the square `l`, lower
/// triangular with a nonzero diagonal (the rest of `l` is not read), column by column by
/// forward substitution.
pub(crate) fn leading_lower_triangular_inverse_into(
    l: &DMatrix<f64>,
    r: usize,
    out: &mut DMatrix<f64>,
) {
    let n = l.nrows();
    reshape_zeros(out, r, r);
    let ld = l.as_slice();
    for (j, col) in out.as_mut_slice().chunks_exact_mut(r.max(1)).enumerate() {
        col[j] = 1.0;
        for k in j..r {
            col[k] /= ld[k * n + k];
            let xk = col[k];
            if xk != 0.0 {
                axpy(&mut col[k + 1..], -xk, &ld[k * n + k + 1..k * n + r]);
            }
        }
    }
}

/// The positive definite certificate of a Cholesky factor L of K (`K = L L^T`, any
/// symmetric pivoting): `sigma_max <= tr K` and `1 / sigma_min <= tr K^-1 = ||L^-1||_F^2`,
/// so `tr K tr K^-1 tol < 1` certifies `sigma_min / sigma_max > tol`: full rank under the
/// rank tolerance.
pub(crate) fn certifies_definite(trace: f64, trace_inverse: f64, rank_tolerance: f64) -> bool {
    trace * trace_inverse * rank_tolerance < 1.0
}

/// Cyclic two-sided Jacobi for the symmetric `a` (its symmetric part): `values` and the
/// orthonormal `vectors` (one per column) with `a = V diag(values) V^T`. A rotation is
/// skipped when `|a_pq| <= eps sqrt(|a_pp a_qq|)` or `<= eps |A|_F` (then it is at rounding
/// level of both its diagonal entries or of the whole matrix); the sweeps stop when none is
/// left. `None` if that takes more than [`MAX_SWEEPS`]. Jacobi is the most accurate
/// symmetric eigensolver there is (Demmel and Veselic) and, at the sizes of a solve, no
/// slower than tridiagonal QR.
pub(crate) fn symmetric_eigen_into(
    a: &DMatrix<f64>,
    work: &mut DMatrix<f64>,
    values: &mut Vec<f64>,
    vectors: &mut DMatrix<f64>,
) -> Option<()> {
    let n = a.nrows();
    copy_into(work, a);
    symmetrize(work);
    reshape_zeros(vectors, n, n);
    vectors.fill_with_identity();
    jacobi_sweeps(n, work, values, vectors)
}

/// [`symmetric_eigen_into`] started from the orthonormal basis `start` (n x n) instead of
/// the identity: the sweeps run on `start^T a start`, and `vectors = start J_1 J_2 ...`.
/// The same decomposition (the same stopping rule, so every eigenpair to the same
/// accuracy), in far fewer sweeps when `start` nearly diagonalises `a`: the eigenvectors
/// of a matrix close to `a` (the last integrator step's). `tmp` is scratch.
pub(crate) fn symmetric_eigen_from_into(
    a: &DMatrix<f64>,
    start: &DMatrix<f64>,
    work: &mut DMatrix<f64>,
    tmp: &mut DMatrix<f64>,
    values: &mut Vec<f64>,
    vectors: &mut DMatrix<f64>,
) -> Option<()> {
    let n = a.nrows();
    debug_assert_eq!(start.shape(), (n, n), "a square start basis of a's size");
    mul_into(tmp, a, start);
    crate::dense::tr_mul_into(work, start, tmp);
    symmetrize(work);
    copy_into(vectors, start);
    jacobi_sweeps(n, work, values, vectors)
}

/// The sweeps of [`symmetric_eigen_into`] on the symmetric `work` (n x n, overwritten),
/// accumulating the rotations into `vectors` (n x n, orthonormal on entry).
fn jacobi_sweeps(
    n: usize,
    work: &mut DMatrix<f64>,
    values: &mut Vec<f64>,
    vectors: &mut DMatrix<f64>,
) -> Option<()> {
    let frob = norm(work);
    let w = work.as_mut_slice();
    let v = vectors.as_mut_slice();
    let mut converged = false;
    for _ in 0..MAX_SWEEPS {
        let mut rotated = false;
        for p in 0..n {
            for q in p + 1..n {
                let apq = w[q * n + p];
                let (app, aqq) = (w[p * n + p], w[q * n + q]);
                if apq.abs() <= f64::EPSILON * (app.abs().sqrt() * aqq.abs().sqrt())
                    || apq.abs() <= f64::EPSILON * frob
                {
                    continue;
                }
                rotated = true;
                let theta = (aqq - app) / (2.0 * apq);
                let sign = if theta >= 0.0 { 1.0 } else { -1.0 };
                let t = sign / (theta.abs() + (1.0 + theta * theta).sqrt());
                let c = 1.0 / (1.0 + t * t).sqrt();
                let s = t * c;
                // A <- J^T A J with J the rotation in the (p, q) plane: columns, then rows.
                let (head, tail) = w.split_at_mut(q * n);
                rotate(&mut head[p * n..(p + 1) * n], &mut tail[..n], c, s);
                for k in 0..n {
                    let (apk, aqk) = (w[k * n + p], w[k * n + q]);
                    w[k * n + p] = c * apk - s * aqk;
                    w[k * n + q] = s * apk + c * aqk;
                }
                // Exact values where the rotation was aimed (rounding would leave noise).
                w[p * n + p] = app - t * apq;
                w[q * n + q] = aqq + t * apq;
                w[q * n + p] = 0.0;
                w[p * n + q] = 0.0;
                let (head, tail) = v.split_at_mut(q * n);
                rotate(&mut head[p * n..(p + 1) * n], &mut tail[..n], c, s);
            }
        }
        if !rotated {
            converged = true;
            break;
        }
    }
    if !converged {
        return None;
    }
    values.clear();
    values.extend((0..n).map(|i| w[i * n + i]));
    Some(())
}

/// A symmetric matrix, decomposed: either certified positive definite (Cholesky, with its
/// inverse) or eigen-decomposed (possibly thin: `vectors` n x k with the other n - k
/// eigenvalues zero). Reusable: its buffers are kept between calls.
#[derive(Debug, Clone, Default)]
pub(crate) struct Symmetric {
    /// Positive definite with `sigma_min / sigma_max >= 1 / (tr K tr K^-1) > rank_tolerance`:
    /// full rank under the tolerance, `K^+ = K^-1 =` [`Symmetric::inverse`].
    pub positive_definite: bool,
    /// `K^-1` (when positive definite).
    pub inverse: DMatrix<f64>,
    /// Eigenvalues (unordered; when not positive definite).
    pub values: Vec<f64>,
    /// Orthonormal eigenvectors, one per column (n x k, k <= n).
    pub vectors: DMatrix<f64>,
    /// Indices of the eigenvalues kept by the rank tolerance (see [`Symmetric::keep`]).
    pub kept: Vec<usize>,
    n: usize,
    chol: DMatrix<f64>,
    l_inv: DMatrix<f64>,
    work: DMatrix<f64>,
    qr: PivotedQr,
    small: DMatrix<f64>,
    tmp: DMatrix<f64>,
    small_vectors: DMatrix<f64>,
    /// The start basis of [`Symmetric::eigen_from_last`]: the eigenvectors it found last
    /// (empty before).
    start: DMatrix<f64>,
    /// Decompositions [`Symmetric::eigen_from_last`] started from `start` since it last
    /// started from the identity.
    warm_runs: u32,
}

/// Warm starts of [`Symmetric::eigen_from_last`] in a row before one from the identity:
/// each adds the rotations' rounding (about eps per rotation) to the start basis's
/// orthonormality, so the basis is renewed before that drift could reach 1e-13.
const WARM_RUNS: u32 = 64;

impl Symmetric {
    /// Room for a d x d input without allocating.
    pub fn reserve(&mut self, d: usize) {
        for m in [
            &mut self.inverse,
            &mut self.vectors,
            &mut self.chol,
            &mut self.l_inv,
            &mut self.work,
            &mut self.small,
            &mut self.tmp,
            &mut self.small_vectors,
            &mut self.start,
        ] {
            grow(m, d * d);
        }
        self.values.reserve(d);
        self.kept.reserve(d);
        self.qr.reserve(d);
    }

    /// Decomposes the symmetric matrix `m`.
    pub fn compute(
        &mut self,
        m: &DMatrix<f64>,
        rank_tolerance: f64,
        what: &'static str,
    ) -> Result<(), Error> {
        self.compute_with(m, rank_tolerance, what, true)
    }

    /// [`Symmetric::compute`] for a caller that needs only the certificate or the
    /// eigenpairs: a certified positive definite `m` leaves [`Symmetric::inverse`] unfilled
    /// (stale), which saves the `L^-T L^-1` product (about 2 000 instructions at 7 x 7).
    pub fn certify_or_decompose(
        &mut self,
        m: &DMatrix<f64>,
        rank_tolerance: f64,
        what: &'static str,
    ) -> Result<(), Error> {
        self.compute_with(m, rank_tolerance, what, false)
    }

    /// The Cholesky certificate of [`Symmetric::compute`] alone: `true` (and
    /// [`Symmetric::positive_definite`]) when `m` is certified positive definite, leaving
    /// [`Symmetric::inverse`] unfilled as [`Symmetric::certify_or_decompose`] does; `false`
    /// otherwise.
    pub fn certify_definite(
        &mut self,
        m: &DMatrix<f64>,
        rank_tolerance: f64,
        what: &'static str,
    ) -> Result<bool, Error> {
        self.certify(m, rank_tolerance, what, false)
    }

    /// The eigen-decomposition of [`Symmetric::compute`] (without its certificate: the
    /// caller has one, `crate::split`'s) for a caller that decomposes a slowly changing
    /// matrix (the boundedness test at every step of a simulation): the Jacobi sweeps
    /// start from the eigenvectors this decomposition found last (every [`WARM_RUNS`]-th
    /// time from the identity), which nearly diagonalise `m`, so they stop after two or
    /// three sweeps instead of seven or eight.
    /// The same stopping rule, so the same accuracy; the eigenvalues and vectors differ
    /// from [`Symmetric::compute`]'s at rounding level (and the vectors' order and signs
    /// may differ), so callers that report them use [`Symmetric::compute`].
    pub fn eigen_from_last(&mut self, m: &DMatrix<f64>, what: &'static str) -> Result<(), Error> {
        let n = m.nrows();
        self.n = n;
        self.positive_definite = false;
        let warm = self.start.shape() == (n, n) && self.warm_runs < WARM_RUNS;
        let found = warm
            && symmetric_eigen_from_into(
                m,
                &self.start,
                &mut self.work,
                &mut self.tmp,
                &mut self.values,
                &mut self.vectors,
            )
            .is_some();
        if found {
            self.warm_runs += 1;
        } else {
            symmetric_eigen_into(m, &mut self.work, &mut self.values, &mut self.vectors)
                .ok_or(Error::NoConvergence { what })?;
            self.warm_runs = 0;
        }
        copy_into(&mut self.start, &self.vectors);
        Ok(())
    }

    fn compute_with(
        &mut self,
        m: &DMatrix<f64>,
        rank_tolerance: f64,
        what: &'static str,
        inverse: bool,
    ) -> Result<(), Error> {
        if self.certify(m, rank_tolerance, what, inverse)? {
            return Ok(());
        }
        symmetric_eigen_into(m, &mut self.work, &mut self.values, &mut self.vectors)
            .ok_or(Error::NoConvergence { what })
    }

    /// The Cholesky certificate of [`Symmetric::compute`]: `true` (and `positive_definite`,
    /// with [`Symmetric::inverse`] if `inverse`) when it holds; `false` when `m` needs the
    /// eigen-decomposition.
    fn certify(
        &mut self,
        m: &DMatrix<f64>,
        rank_tolerance: f64,
        what: &'static str,
        inverse: bool,
    ) -> Result<bool, Error> {
        let n = m.nrows();
        self.n = n;
        if !is_finite(m) {
            return Err(Error::NonFinite { what });
        }
        if n > 0 {
            copy_into(&mut self.chol, m);
            if numeric::cholesky_in_place(&mut self.chol, 0.0).is_ok() {
                lower_triangular_inverse_into(&self.chol, &mut self.l_inv);
                let trace_inverse = dot(self.l_inv.as_slice(), self.l_inv.as_slice());
                if certifies_definite(m.trace(), trace_inverse, rank_tolerance) {
                    if inverse {
                        crate::dense::tr_mul_into(&mut self.inverse, &self.l_inv, &self.l_inv);
                        symmetrize(&mut self.inverse);
                    }
                    self.positive_definite = true;
                    return Ok(true);
                }
            }
        }
        self.positive_definite = false;
        Ok(false)
    }

    /// Decomposes `K = B D B^T` (B: n x k, D: k x k symmetric), through the thin
    /// decomposition when k < n: with `B P = Q R`, `K = Q (R P^T D P R^T) Q^T`, so the
    /// k x k eigenproblem gives every nonzero eigenpair and the other n - k eigenvalues are
    /// zero. O(n k^2) instead of O(n^3).
    pub fn compute_low_rank(
        &mut self,
        b: &DMatrix<f64>,
        d: &DMatrix<f64>,
        rank_tolerance: f64,
        what: &'static str,
    ) -> Result<(), Error> {
        let (n, k) = b.shape();
        if k >= n {
            // B D B^T in full.
            mul_into(&mut self.tmp, b, d);
            crate::dense::mul_tr_into(&mut self.small, &self.tmp, b);
            symmetrize(&mut self.small);
            let full = std::mem::take(&mut self.small);
            let result = self.compute(&full, rank_tolerance, what);
            self.small = full;
            return result;
        }
        if !is_finite(b) || !is_finite(d) {
            return Err(Error::NonFinite { what });
        }
        self.n = n;
        self.positive_definite = false;
        self.qr.compute(b, false);
        let (r, perm) = (&self.qr.r, &self.qr.perm);
        // R P^T D P R^T with (P^T D P)_ij = D[perm i, perm j].
        reshape(&mut self.work, k, k);
        for j in 0..k {
            for i in 0..k {
                self.work[(i, j)] = d[(perm[i], perm[j])];
            }
        }
        mul_into(&mut self.tmp, r, &self.work);
        crate::dense::mul_tr_into(&mut self.small, &self.tmp, r);
        symmetrize(&mut self.small);
        let small = std::mem::take(&mut self.small);
        let converged = symmetric_eigen_into(
            &small,
            &mut self.work,
            &mut self.values,
            &mut self.small_vectors,
        );
        self.small = small;
        converged.ok_or(Error::NoConvergence { what })?;
        mul_into(&mut self.vectors, &self.qr.q, &self.small_vectors);
        Ok(())
    }

    /// Largest eigenvalue magnitude (= largest singular value; not for a positive definite
    /// decomposition, which keeps no eigenvalues).
    fn max_abs(&self) -> f64 {
        self.values.iter().fold(0.0_f64, |a, v| a.max(v.abs()))
    }

    /// Smallest eigenvalue (`+inf` for an empty matrix); a thin decomposition (fewer
    /// eigenvectors than rows) has zero for the unlisted eigenvalues.
    pub fn min(&self) -> f64 {
        let listed = self.values.iter().fold(f64::INFINITY, |a, v| a.min(*v));
        if self.vectors.ncols() < self.n {
            listed.min(0.0)
        } else {
            listed
        }
    }

    /// Positive semidefinite in the sense of DESIGN.md: smallest eigenvalue
    /// `>= -rank_tolerance * largest |eigenvalue|`.
    pub fn is_positive_semidefinite(&self, rank_tolerance: f64) -> bool {
        self.positive_definite || self.min() >= -rank_tolerance * self.max_abs()
    }

    /// Fills [`Symmetric::kept`]: the eigenvalues with `|lambda| > tol * max|lambda|` (not
    /// for a positive definite decomposition).
    pub fn keep(&mut self, rank_tolerance: f64) {
        let threshold = rank_tolerance * self.max_abs();
        self.kept.clear();
        let values = &self.values;
        self.kept
            .extend((0..values.len()).filter(|&i| values[i].abs() > threshold && values[i] != 0.0));
    }

    /// `out = K^+` with the relative tolerance (for a symmetric matrix the singular values
    /// are the `|eigenvalues|`, so this is the Moore-Penrose pseudo-inverse).
    pub fn pseudo_inverse_into(&mut self, out: &mut DMatrix<f64>, rank_tolerance: f64) {
        if self.positive_definite {
            copy_into(out, &self.inverse);
            return;
        }
        self.keep(rank_tolerance);
        let n = self.n;
        reshape_zeros(out, n, n);
        if n == 0 {
            return;
        }
        let vd = self.vectors.as_slice();
        let od = out.as_mut_slice();
        for &i in &self.kept {
            let inv = 1.0 / self.values[i];
            let vi = &vd[i * n..(i + 1) * n];
            for (j, col) in od.chunks_exact_mut(n).enumerate() {
                let f = inv * vi[j];
                if f != 0.0 {
                    axpy(col, f, vi);
                }
            }
        }
        symmetrize(out);
    }
}

impl Symmetric {
    /// `out = sum_i w(|lambda_i| / max|lambda|) / lambda_i v_i v_i^T`, the pseudo-inverse
    /// with the smooth rank decision of [`crate::rank_weight`] instead of the hard cut of
    /// [`Symmetric::pseudo_inverse_into`]: continuous in the matrix, equal to it (bit for
    /// bit) when no eigenvalue lies in the band `(tol, RANK_BAND tol) max|lambda|`. For
    /// that, decompose with [`Symmetric::compute`] under [`crate::band_top`]`(tol)`: a
    /// Cholesky it certifies has every eigenvalue above the band.
    pub fn smooth_pseudo_inverse_into(&mut self, out: &mut DMatrix<f64>, rank_tolerance: f64) {
        if self.positive_definite {
            copy_into(out, &self.inverse);
            return;
        }
        let n = self.n;
        reshape_zeros(out, n, n);
        if n == 0 {
            return;
        }
        let largest = self.max_abs();
        let vd = self.vectors.as_slice();
        let od = out.as_mut_slice();
        for (i, &lambda) in self.values.iter().enumerate() {
            if lambda == 0.0 {
                continue;
            }
            let w = crate::band::rank_weight(lambda.abs() / largest, rank_tolerance);
            if w == 0.0 {
                continue;
            }
            let inv = w / lambda;
            let vi = &vd[i * n..(i + 1) * n];
            for (j, col) in od.chunks_exact_mut(n).enumerate() {
                let f = inv * vi[j];
                if f != 0.0 {
                    axpy(col, f, vi);
                }
            }
        }
        symmetrize(out);
    }
}

/// Moore-Penrose pseudo-inverse of `m` (rows x cols) through a rank-revealing
/// factorisation: singular values `<= rank_tolerance * sigma_max` count as zero.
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
    let mut f = Factors::default();
    let mut p = DMatrix::zeros(0, 0);
    match f.pseudo_inverse_of(m, rank_tolerance, "matrix", &mut p) {
        Ok(rank) => (p, rank),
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
    let mut f = Factors::default();
    match f.compute_with(m, rank_tolerance, "matrix", false) {
        Ok(()) => (f.t, f.u),
        Err(_) => (DMatrix::zeros(m.nrows(), 0), DMatrix::zeros(0, m.ncols())),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Deterministic, generic entries (a sine of a linear index would have rank 2).
    fn sample(r: usize, c: usize, seed: f64) -> DMatrix<f64> {
        DMatrix::from_fn(r, c, |i, j| {
            ((i * i * 7 + j * j * 3 + i * j + 1) as f64 * 0.37 + seed).sin()
        })
    }

    /// The warm-started decomposition of a slowly changing rank-deficient matrix (as the
    /// boundedness test sees `K_theta` along a simulation): along 150 small steps (past a
    /// renewal of the start basis) it reconstructs the matrix, keeps its vectors
    /// orthonormal, and gives the cold decomposition's eigenvalues and rank decision.
    #[test]
    fn the_warm_started_decomposition_equals_the_cold_one() {
        let tol = 1e-9;
        let (mut warm, mut cold) = (Symmetric::default(), Symmetric::default());
        for step in 0..150 {
            let t = step as f64 * 1e-3;
            // K = B D B^T, 8 x 8 of rank 6, eigenvalues spread over four decades.
            let b = sample(8, 6, 0.3 + t);
            let d = DMatrix::from_diagonal(&nalgebra::DVector::from_fn(6, |i, _| {
                10f64.powi(i as i32 - 2) * (1.0 + t)
            }));
            let mut k = &b * &d * b.transpose();
            symmetrize(&mut k);
            if !warm.certify(&k, tol, "k", false).unwrap() {
                warm.eigen_from_last(&k, "k").unwrap();
            }
            cold.compute(&k, tol, "k").unwrap();
            assert!(!warm.positive_definite && !cold.positive_definite);
            let scale = norm(&k);
            let v = &warm.vectors;
            let rebuilt = v
                * DMatrix::from_diagonal(&nalgebra::DVector::from_column_slice(&warm.values))
                * v.transpose();
            approx::assert_relative_eq!(rebuilt, k, epsilon = 1e-13 * scale);
            approx::assert_relative_eq!(
                v.transpose() * v,
                DMatrix::identity(8, 8),
                epsilon = 1e-13
            );
            let sorted = |s: &Symmetric| {
                let mut x = s.values.clone();
                x.sort_by(f64::total_cmp);
                x
            };
            for (a, c) in sorted(&warm).iter().zip(sorted(&cold)) {
                assert!((a - c).abs() <= 1e-13 * scale, "{a} vs {c}");
            }
            warm.keep(tol);
            cold.keep(tol);
            assert_eq!(warm.kept.len(), 6);
            assert_eq!(cold.kept.len(), 6);
        }
    }

    #[test]
    fn upper_triangular_inverse_inverts() {
        let r = DMatrix::from_fn(5, 5, |i, j| {
            if j >= i {
                1.0 + (i * 5 + j) as f64 * 0.1
            } else {
                0.0
            }
        });
        let mut inv = DMatrix::zeros(0, 0);
        assert!(upper_triangular_inverse_into(&r, &mut inv));
        approx::assert_relative_eq!(&r * &inv, DMatrix::identity(5, 5), epsilon = 1e-12);
        let mut singular = r.clone();
        singular[(3, 3)] = 0.0;
        assert!(!upper_triangular_inverse_into(&singular, &mut inv));
    }

    #[test]
    fn pivoted_qr_reconstructs() {
        let x = sample(7, 4, 0.3);
        let mut qr = PivotedQr::default();
        qr.compute(&x, false);
        // X P = Q R, Q orthonormal columns, |R_ii| non-increasing.
        let xp = DMatrix::from_fn(7, 4, |i, j| x[(i, qr.perm[j])]);
        approx::assert_relative_eq!(&qr.q * &qr.r, xp, epsilon = 1e-13);
        approx::assert_relative_eq!(
            qr.q.transpose() * &qr.q,
            DMatrix::identity(4, 4),
            epsilon = 1e-13
        );
        for i in 1..4 {
            assert!(qr.r[(i, i)].abs() <= qr.r[(i - 1, i - 1)].abs() * (1.0 + 1e-12));
        }
        // The transposed problem.
        let w = sample(3, 8, 0.9);
        qr.compute(&w, true);
        let wtp = DMatrix::from_fn(8, 3, |i, j| w[(qr.perm[j], i)]);
        approx::assert_relative_eq!(&qr.q * &qr.r, wtp, epsilon = 1e-13);
    }

    /// The smooth pseudo-inverse of `diag(1, e)`: `w(e) / e` in the second entry, equal to
    /// the hard cut's outside the band (0 below, `1 / e` above, bit for bit), and across
    /// the band no step larger than `1.33 / e^2 |de|` (crate::band's bound) plus rounding.
    #[test]
    fn the_smooth_pseudo_inverse_is_continuous_across_the_band() {
        let tol = 1e-9;
        let mut s = Symmetric::default();
        let (mut p, mut hard) = (DMatrix::zeros(2, 2), DMatrix::zeros(2, 2));
        let at = |e: f64, s: &mut Symmetric, p: &mut DMatrix<f64>, hard: &mut DMatrix<f64>| {
            let k = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, e]);
            s.compute(&k, crate::band_top(tol), "k").unwrap();
            s.smooth_pseudo_inverse_into(p, tol);
            s.compute(&k, tol, "k").unwrap();
            s.pseudo_inverse_into(hard, tol);
            (p[(1, 1)], hard[(1, 1)])
        };
        assert_eq!(at(0.5 * tol, &mut s, &mut p, &mut hard), (0.0, 0.0));
        let (smooth, cut) = at(2.0 * crate::RANK_BAND * tol, &mut s, &mut p, &mut hard);
        assert_eq!(smooth, cut);
        let (lo, hi) = ((0.5 * tol).ln(), (2.0 * crate::RANK_BAND * tol).ln());
        let steps = 4000;
        let h = (hi - lo) / f64::from(steps);
        let mut last = (0.5 * tol, 0.0);
        for i in 1..=steps {
            let e = (lo + h * f64::from(i)).exp();
            let (v, _) = at(e, &mut s, &mut p, &mut hard);
            let de = e - last.0;
            let bound = 1.33 / (last.0 * last.0) * de * (1.0 + 2.0 * h) + 1e-6 / e;
            assert!(
                (v - last.1).abs() <= bound,
                "{e:e}: {} > {bound:e}",
                (v - last.1).abs()
            );
            assert!(v <= 1.0 / e * (1.0 + 1e-12), "never above 1 / e");
            last = (e, v);
        }
    }

    #[test]
    fn jacobi_eigen_decomposes() {
        let b = sample(6, 3, 0.4);
        // Indefinite, rank 3: B D B^T with D = diag(2, -1, 0.5).
        let d = DMatrix::from_diagonal(&nalgebra::DVector::from_row_slice(&[2.0, -1.0, 0.5]));
        let k = &b * &d * b.transpose();
        let mut s = Symmetric::default();
        s.compute(&k, 1e-9, "k").unwrap();
        assert!(!s.positive_definite);
        let v = &s.vectors;
        let lambda = DMatrix::from_diagonal(&nalgebra::DVector::from_row_slice(&s.values));
        approx::assert_relative_eq!(v * lambda * v.transpose(), k, epsilon = 1e-12);
        approx::assert_relative_eq!(v.transpose() * v, DMatrix::identity(6, 6), epsilon = 1e-13);
        assert!(!s.is_positive_semidefinite(1e-9));
        // The thin route gives the same nonzero spectrum.
        let mut thin = Symmetric::default();
        thin.compute_low_rank(&b, &d, 1e-9, "k").unwrap();
        let mut a: Vec<f64> = s
            .values
            .iter()
            .copied()
            .filter(|x| x.abs() > 1e-9)
            .collect();
        let mut t = thin.values.clone();
        a.sort_by(f64::total_cmp);
        t.sort_by(f64::total_cmp);
        assert_eq!(a.len(), 3);
        for (x, y) in a.iter().zip(&t) {
            approx::assert_relative_eq!(x, y, epsilon = 1e-12);
        }
        let mut p1 = DMatrix::zeros(0, 0);
        let mut p2 = DMatrix::zeros(0, 0);
        s.pseudo_inverse_into(&mut p1, 1e-9);
        thin.pseudo_inverse_into(&mut p2, 1e-9);
        approx::assert_relative_eq!(p1, p2, epsilon = 1e-9);
        // Moore-Penrose: K K^+ K = K.
        approx::assert_relative_eq!(&k * &p1 * &k, k, epsilon = 1e-11);
    }
}
