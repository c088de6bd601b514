//! The candidates of issue 8, item 4, behind one interface each, plus the matrices they are
//! compared on.
//!
//! - **ours**: `solver::pseudo_inverse` (pivoted-QR certified fast path, certified complete
//!   orthogonal decomposition, else QR-preconditioned one-sided Jacobi) and
//!   `solver::full_rank_factorization` (the Jacobi SVD), as the solver ships them;
//! - **nalgebra**: `SVD::new` with the same relative tolerance (what the solver used before
//!   it had its own SVD), and `SymmetricEigen`;
//! - **faer** 0.24: its SVD (`linalg::svd::svd`, bidiagonalisation + divide and conquer),
//!   its column-pivoted QR (`linalg::qr::col_pivoting`) with the same full-rank certificate
//!   as ours, and its self-adjoint eigensolver, each both through the allocating
//!   convenience API (`MatRef::thin_svd`, `ColPivQr::new`, `SelfAdjointEigen::new`) and
//!   through the low-level functions over scratch allocated once ([`FaerPinv`],
//!   [`FaerEigen`]).
//!
//! Every rank decision uses the solver's rule: singular values `<= TOL * sigma_max` are
//! zero.

use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::linalg::qr::col_pivoting::factor as cpqr;
use faer::linalg::svd::ComputeSvdVectors;
use faer::{ColMut, ColRef, Conj, MatMut, MatRef, Par, Side};
use nalgebra::{DMatrix, DVector, SVD, SymmetricEigen};

/// The inputs on which nalgebra's SVD is wrong: the solver's regression test's own file.
pub use testkit::pinned;

/// The solver's default relative rank tolerance (`Options::rank_tolerance`).
pub const TOL: f64 = 1e-9;

/// SplitMix64 (`testkit::SplitMix64`, as the solver's tests), so that a seed fixes every
/// matrix.
#[derive(Debug, Clone)]
pub struct Rng(testkit::SplitMix64);

impl Rng {
    /// A generator from a seed.
    pub fn new(seed: u64) -> Self {
        Self(testkit::SplitMix64::new(seed))
    }
    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0.next_u64()
    }
    /// Uniform in [lo, hi).
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0.uniform(lo, hi)
    }
    /// Uniform in lo..hi.
    pub fn index(&mut self, lo: usize, hi: usize) -> usize {
        self.0.index(lo, hi)
    }
    /// A rows x cols matrix of uniform [-1, 1) entries.
    pub fn matrix(&mut self, rows: usize, cols: usize) -> DMatrix<f64> {
        DMatrix::from_fn(rows, cols, |_, _| self.uniform(-1.0, 1.0))
    }
    /// An n x n orthogonal matrix (the Householder Q of a random matrix).
    pub fn orthogonal(&mut self, n: usize) -> DMatrix<f64> {
        self.matrix(n, n).qr().q()
    }
    /// `U diag(s) V^T` with random orthogonal U (rows x rows), V (cols x cols);
    /// `s.len() <= min(rows, cols)`.
    pub fn with_spectrum(&mut self, rows: usize, cols: usize, s: &[f64]) -> DMatrix<f64> {
        let u = self.orthogonal(rows);
        let v = self.orthogonal(cols);
        let mut d = DMatrix::zeros(rows, cols);
        for (i, x) in s.iter().enumerate() {
            d[(i, i)] = *x;
        }
        u * d * v.transpose()
    }
    /// A random rows x cols matrix of rank `rank` (a product of two random factors).
    pub fn low_rank(&mut self, rows: usize, cols: usize, rank: usize) -> DMatrix<f64> {
        self.matrix(rows, rank) * self.matrix(rank, cols)
    }
}

/// The solver's shapes: iiwa with two points (7 x 13 and its transpose), 9 x 15, the
/// 128-joint chain with four points (30 x 134), one 6-D point on the iiwa (6 x 7).
pub const SHAPES: [(usize, usize); 5] = [(7, 13), (13, 7), (9, 15), (30, 134), (6, 7)];

/// The benchmark inputs of one shape: `full`, a random full-rank matrix (our certified-QR
/// fast path), and `deficient`, a random product of rank min(rows, cols) - 2 (our complete
/// orthogonal decomposition or Jacobi path).
pub fn bench_inputs(rows: usize, cols: usize) -> [(&'static str, DMatrix<f64>); 2] {
    let mut rng = Rng::new((rows * 1000 + cols) as u64);
    let k = rows.min(cols);
    [
        ("full", rng.matrix(rows, cols)),
        ("deficient", rng.low_rank(rows, cols, k - 2)),
    ]
}

/// The symmetric benchmark input, `K = B D B^T` as the solver's `K_j`: n x n of rank k.
pub fn bench_symmetric(n: usize, k: usize) -> DMatrix<f64> {
    let mut rng = Rng::new(n as u64);
    let b = rng.matrix(n, k);
    let d = DMatrix::from_diagonal(&DVector::from_fn(k, |_, _| rng.uniform(0.1, 10.0)));
    let kk = &b * d * b.transpose();
    (&kk + kk.transpose()) * 0.5
}

/// A faer view of a nalgebra matrix (both are column-major; no copy).
pub fn view(m: &DMatrix<f64>) -> MatRef<'_, f64> {
    MatRef::from_column_major_slice(m.as_slice(), m.nrows(), m.ncols())
}

/// A mutable faer view of a nalgebra matrix.
pub fn view_mut(m: &mut DMatrix<f64>) -> MatMut<'_, f64> {
    let (r, c) = m.shape();
    MatMut::from_column_major_slice_mut(m.as_mut_slice(), r, c)
}

/// A faer matrix copied into a nalgebra one.
pub fn to_nalgebra(m: MatRef<'_, f64>) -> DMatrix<f64> {
    let mut out = DMatrix::zeros(m.nrows(), m.ncols());
    view_mut(&mut out).copy_from(m);
    out
}

/// Number of `s` above `TOL * max(s)`.
pub fn rank_of(s: impl Iterator<Item = f64> + Clone, tol: f64) -> usize {
    let smax = s.clone().fold(0.0, f64::max);
    s.filter(|x| *x > tol * smax && *x > 0.0).count()
}

/// A thin SVD as plain nalgebra matrices, singular values descending.
#[derive(Debug, Clone)]
pub struct Thin {
    /// rows x k.
    pub u: DMatrix<f64>,
    /// k.
    pub s: DVector<f64>,
    /// cols x k.
    pub v: DMatrix<f64>,
}

impl Thin {
    /// `U diag(s) V^T`.
    pub fn recompose(&self) -> DMatrix<f64> {
        let mut us = self.u.clone();
        for (mut c, s) in us.column_iter_mut().zip(self.s.iter()) {
            c *= *s;
        }
        us * self.v.transpose()
    }
    /// Rank under the relative tolerance.
    pub fn rank(&self, tol: f64) -> usize {
        rank_of(self.s.iter().copied(), tol)
    }
    /// `V_k diag(1/s_k) U_k^T` over the kept singular values.
    pub fn pseudo_inverse(&self, tol: f64) -> DMatrix<f64> {
        let k = self.rank(tol);
        let mut v = self.v.columns(0, k).into_owned();
        for (mut c, s) in v.column_iter_mut().zip(self.s.iter()) {
            c /= *s;
        }
        v * self.u.columns(0, k).transpose()
    }
    /// `(T, U) = (U_k diag(s_k), V_k^T)`.
    pub fn full_rank(&self, tol: f64) -> (DMatrix<f64>, DMatrix<f64>) {
        let k = self.rank(tol);
        let mut t = self.u.columns(0, k).into_owned();
        for (mut c, s) in t.column_iter_mut().zip(self.s.iter()) {
            c *= *s;
        }
        (t, self.v.columns(0, k).transpose())
    }
}

/// nalgebra 0.35's `SVD::new` (sorted), as a thin SVD.
pub fn nalgebra_svd(m: &DMatrix<f64>) -> Thin {
    let svd = SVD::new(m.clone(), true, true);
    let (Some(u), Some(v_t)) = (svd.u, svd.v_t) else {
        unreachable!("U and V^T were asked for")
    };
    Thin {
        u,
        s: svd.singular_values,
        v: v_t.transpose(),
    }
}

/// Our singular values: the column norms of `T` from `solver::full_rank_factorization`
/// (its columns are `U_s diag(sigma_s)`, orthogonal).
pub fn our_singular_values(m: &DMatrix<f64>, tol: f64) -> Vec<f64> {
    let (t, _) = solver::full_rank_factorization(m, tol);
    t.column_iter().map(|c| c.norm()).collect()
}

/// faer's thin SVD through the allocating convenience API.
pub fn faer_svd(m: &DMatrix<f64>) -> Option<Thin> {
    let svd = view(m).thin_svd().ok()?;
    Some(Thin {
        u: to_nalgebra(svd.U()),
        s: DVector::from_iterator(
            svd.S().column_vector().nrows(),
            svd.S().column_vector().iter().copied(),
        ),
        v: to_nalgebra(svd.V()),
    })
}

/// Pseudo-inverse and rank from faer's allocating SVD with the solver's tolerance rule.
pub fn faer_pinv_alloc(m: &DMatrix<f64>, tol: f64) -> (DMatrix<f64>, usize) {
    match faer_svd(m) {
        Some(svd) => (svd.pseudo_inverse(tol), svd.rank(tol)),
        None => (DMatrix::from_element(m.ncols(), m.nrows(), f64::NAN), 0),
    }
}

/// The pseudo-inverse through faer's allocating column-pivoted QR when `R` certifies full
/// rank (`|R|_F |R^-1|_F tol < 1`, the solver's certificate), else faer's SVD.
pub fn faer_qr_pinv_alloc(m: &DMatrix<f64>, tol: f64) -> (DMatrix<f64>, usize) {
    let wide = m.ncols() > m.nrows();
    let x = if wide { m.transpose() } else { m.clone() };
    let q = x.ncols();
    let qr = faer::linalg::solvers::ColPivQr::new(view(&x));
    let r = to_nalgebra(qr.thin_R());
    if (0..q).any(|i| r[(i, i)] == 0.0) {
        return faer_pinv_alloc(m, tol);
    }
    let mut r_inv = DMatrix::zeros(q, q);
    faer::linalg::triangular_inverse::invert_upper_triangular(
        view_mut(&mut r_inv),
        view(&r),
        Par::Seq,
    );
    let r_inv = r_inv.upper_triangle();
    let bound = r.norm() * r_inv.norm() * tol;
    if !bound.is_finite() || bound >= 1.0 {
        return faer_pinv_alloc(m, tol);
    }
    // X P = Q R, X^+ = P R^-1 Q^T: row fwd[j] of X^+ is row j of R^-1 Q^T.
    let qt = to_nalgebra(qr.compute_thin_Q().as_ref());
    let b = r_inv * qt.transpose();
    let (fwd, _) = qr.P().arrays();
    let mut x_pinv = DMatrix::zeros(q, x.nrows());
    for (j, &f) in fwd.iter().enumerate() {
        x_pinv.row_mut(f).copy_from(&b.row(j));
    }
    (if wide { x_pinv.transpose() } else { x_pinv }, q)
}

/// `(T, U)` from faer's allocating SVD.
pub fn faer_full_rank_alloc(m: &DMatrix<f64>, tol: f64) -> (DMatrix<f64>, DMatrix<f64>) {
    match faer_svd(m) {
        Some(svd) => svd.full_rank(tol),
        None => (DMatrix::zeros(m.nrows(), 0), DMatrix::zeros(0, m.ncols())),
    }
}

/// faer's self-adjoint eigen-decomposition (lower triangle read), allocating API:
/// eigenvalues ascending and eigenvectors.
pub fn faer_eigen_alloc(m: &DMatrix<f64>) -> Option<(DVector<f64>, DMatrix<f64>)> {
    let e = view(m).self_adjoint_eigen(Side::Lower).ok()?;
    let s = e.S().column_vector();
    Some((
        DVector::from_iterator(s.nrows(), s.iter().copied()),
        to_nalgebra(e.U()),
    ))
}

/// nalgebra's `SymmetricEigen` as the solver calls it.
pub fn nalgebra_eigen(m: &DMatrix<f64>) -> (DVector<f64>, DMatrix<f64>) {
    let e = SymmetricEigen::try_new(m.clone(), 5.0 * f64::EPSILON, 10_000)
        .expect("nalgebra's symmetric eigen converges");
    (e.eigenvalues, e.eigenvectors)
}

/// faer's pseudo-inverse paths over scratch allocated once for one shape: after
/// [`FaerPinv::new`], [`FaerPinv::svd`], [`FaerPinv::qr`] and [`FaerPinv::full_rank`]
/// allocate nothing (`tests/no_alloc.rs`).
pub struct FaerPinv {
    rows: usize,
    cols: usize,
    /// Singular values (min(rows, cols)).
    s: DVector<f64>,
    /// rows x min.
    u: DMatrix<f64>,
    /// cols x min.
    v: DMatrix<f64>,
    /// The result, cols x rows.
    pinv: DMatrix<f64>,
    /// The tall one of m and m^T (p x q), factored in place.
    x: DMatrix<f64>,
    /// Householder block coefficients of the QR.
    h: DMatrix<f64>,
    perm: Vec<usize>,
    perm_inv: Vec<usize>,
    /// `R` (q x q) and `R^-1`.
    r: DMatrix<f64>,
    r_inv: DMatrix<f64>,
    /// `Q [R^-T; 0]` (p x q).
    b: DMatrix<f64>,
    stack: MemBuffer,
}

impl FaerPinv {
    /// Scratch for rows x cols input.
    pub fn new(rows: usize, cols: usize) -> Self {
        let (p, q) = (rows.max(cols), rows.min(cols));
        let k = q;
        let bs = faer::linalg::qr::no_pivoting::factor::recommended_block_size::<f64>(p, q);
        let req = StackReq::any_of(&[
            faer::linalg::svd::svd_scratch::<f64>(
                rows,
                cols,
                ComputeSvdVectors::Thin,
                ComputeSvdVectors::Thin,
                Par::Seq,
                Default::default(),
            ),
            faer::linalg::svd::pseudoinverse_from_svd_scratch::<f64>(rows, cols, Par::Seq),
            cpqr::qr_in_place_scratch::<usize, f64>(p, q, bs, Par::Seq, Default::default()),
            faer::linalg::householder::apply_block_householder_sequence_on_the_left_in_place_scratch::<f64>(p, bs, q),
        ]);
        Self {
            rows,
            cols,
            s: DVector::zeros(k),
            u: DMatrix::zeros(rows, k),
            v: DMatrix::zeros(cols, k),
            pinv: DMatrix::zeros(cols, rows),
            x: DMatrix::zeros(p, q),
            h: DMatrix::zeros(bs, q),
            perm: vec![0; q],
            perm_inv: vec![0; q],
            r: DMatrix::zeros(q, q),
            r_inv: DMatrix::zeros(q, q),
            b: DMatrix::zeros(p, q),
            stack: MemBuffer::new(req),
        }
    }

    /// The last pseudo-inverse (cols x rows).
    pub fn pinv(&self) -> &DMatrix<f64> {
        &self.pinv
    }

    /// The last SVD's singular values and factors (`U`, `s`, `V`; after
    /// [`FaerPinv::full_rank`], `U` holds `U diag(s)`).
    pub fn factors(&self) -> (&DMatrix<f64>, &DVector<f64>, &DMatrix<f64>) {
        (&self.u, &self.s, &self.v)
    }

    fn thin_svd(&mut self, m: &DMatrix<f64>) -> Option<()> {
        assert_eq!(m.shape(), (self.rows, self.cols));
        faer::linalg::svd::svd(
            view(m),
            ColMut::from_slice_mut(self.s.as_mut_slice()).as_diagonal_mut(),
            Some(view_mut(&mut self.u)),
            Some(view_mut(&mut self.v)),
            Par::Seq,
            MemStack::new(&mut self.stack),
            Default::default(),
        )
        .ok()
    }

    /// `m^+` by faer's SVD, singular values `<= tol * sigma_max` dropped; the rank, or
    /// `None` if the SVD did not converge.
    pub fn svd(&mut self, m: &DMatrix<f64>, tol: f64) -> Option<usize> {
        self.thin_svd(m)?;
        faer::linalg::svd::pseudoinverse_from_svd_with_tolerance(
            view_mut(&mut self.pinv),
            ColRef::from_slice(self.s.as_slice()).as_diagonal(),
            view(&self.u),
            view(&self.v),
            0.0,
            tol,
            Par::Seq,
            MemStack::new(&mut self.stack),
        );
        Some(rank_of(self.s.iter().copied(), tol))
    }

    /// `(T, U^T)` of the full-rank factorisation by faer's SVD, left in [`FaerPinv::factors`]
    /// (their first `rank` columns); the rank.
    pub fn full_rank(&mut self, m: &DMatrix<f64>, tol: f64) -> Option<usize> {
        self.thin_svd(m)?;
        let k = rank_of(self.s.iter().copied(), tol);
        for (j, s) in self.s.iter().take(k).enumerate() {
            self.u.column_mut(j).scale_mut(*s);
        }
        Some(k)
    }

    /// `m^+` by faer's column-pivoted QR when `R` certifies full rank (the solver's
    /// certificate), else by [`FaerPinv::svd`]; the rank.
    pub fn qr(&mut self, m: &DMatrix<f64>, tol: f64) -> Option<usize> {
        assert_eq!(m.shape(), (self.rows, self.cols));
        let wide = self.cols > self.rows;
        let (p, q) = self.x.shape();
        if wide {
            m.transpose_to(&mut self.x);
        } else {
            self.x.copy_from(m);
        }
        cpqr::qr_in_place(
            view_mut(&mut self.x),
            view_mut(&mut self.h),
            &mut self.perm,
            &mut self.perm_inv,
            Par::Seq,
            MemStack::new(&mut self.stack),
            Default::default(),
        );
        self.r.fill(0.0);
        for j in 0..q {
            for i in 0..=j {
                self.r[(i, j)] = self.x[(i, j)];
            }
        }
        if (0..q).any(|i| self.r[(i, i)] == 0.0) {
            return self.svd(m, tol);
        }
        self.r_inv.fill(0.0);
        faer::linalg::triangular_inverse::invert_upper_triangular(
            view_mut(&mut self.r_inv),
            view(&self.r),
            Par::Seq,
        );
        let upper_norm = |a: &DMatrix<f64>| {
            (0..q)
                .map(|j| (0..=j).map(|i| a[(i, j)] * a[(i, j)]).sum::<f64>())
                .sum::<f64>()
                .sqrt()
        };
        let bound = upper_norm(&self.r) * upper_norm(&self.r_inv) * tol;
        if !bound.is_finite() || bound >= 1.0 {
            return self.svd(m, tol);
        }
        // B = Q [R^-T; 0]: column j of B is row j of R^-1 Q^T.
        self.b.fill(0.0);
        for j in 0..q {
            for i in j..q {
                self.b[(i, j)] = self.r_inv[(j, i)];
            }
        }
        faer::linalg::householder::apply_block_householder_sequence_on_the_left_in_place_with_conj(
            view(&self.x),
            view(&self.h),
            Conj::No,
            view_mut(&mut self.b),
            Par::Seq,
            MemStack::new(&mut self.stack),
        );
        // X P = Q R: X^+ row perm[j] = B column j; m^+ = X^+ (tall) or (X^+)^T (wide).
        for (j, &f) in self.perm.iter().enumerate() {
            for i in 0..p {
                if wide {
                    self.pinv[(i, f)] = self.b[(i, j)];
                } else {
                    self.pinv[(f, i)] = self.b[(i, j)];
                }
            }
        }
        Some(q)
    }
}

/// faer's self-adjoint eigensolver over scratch allocated once for n x n input.
pub struct FaerEigen {
    values: DVector<f64>,
    vectors: DMatrix<f64>,
    stack: MemBuffer,
}

impl FaerEigen {
    /// Scratch for n x n input.
    pub fn new(n: usize) -> Self {
        Self {
            values: DVector::zeros(n),
            vectors: DMatrix::zeros(n, n),
            stack: MemBuffer::new(faer::linalg::evd::self_adjoint_evd_scratch::<f64>(
                n,
                faer::linalg::evd::ComputeEigenvectors::Yes,
                Par::Seq,
                Default::default(),
            )),
        }
    }

    /// Decomposes the symmetric m (lower triangle read); `None` if it did not converge.
    pub fn decompose(&mut self, m: &DMatrix<f64>) -> Option<(&DVector<f64>, &DMatrix<f64>)> {
        faer::linalg::evd::self_adjoint_evd(
            view(m),
            ColMut::from_slice_mut(self.values.as_mut_slice()).as_diagonal_mut(),
            Some(view_mut(&mut self.vectors)),
            Par::Seq,
            MemStack::new(&mut self.stack),
            Default::default(),
        )
        .ok()?;
        Some((&self.values, &self.vectors))
    }
}

/// The four Moore-Penrose residuals of p as a pseudo-inverse of m, each divided by its scale
/// for a backward-stable p (`|M|^2 |P|`, `|M| |P|^2`, `|M| |P|`, `|M| |P|`), so `O(n eps)`
/// when p is right and `O(1)` when it is wrong; the largest.
pub fn penrose(m: &DMatrix<f64>, p: &DMatrix<f64>) -> f64 {
    let (mn, pn) = (m.norm(), p.norm());
    if pn == 0.0 || !pn.is_finite() {
        return if m.norm() == 0.0 { 0.0 } else { f64::INFINITY };
    }
    let mp = m * p;
    let pm = p * m;
    [
        (&mp * m - m).norm() / (mn * pn * mn),
        (&pm * p - p).norm() / (pn * mn * pn),
        (&mp - mp.transpose()).norm() / (mn * pn),
        (&pm - pm.transpose()).norm() / (mn * pn),
    ]
    .into_iter()
    .fold(0.0, f64::max)
}
