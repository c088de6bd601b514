//! The inverse of a square matrix by Gauss-Jordan elimination with partial pivoting,
//! certified to have full rank under the relative rank tolerance the way the pivoted QR
//! certifies it.
//!
//! Why not nalgebra: `DMatrix::try_inverse` and `LU::new` take or clone the matrix and
//! allocate their own storage, and the controller's tick allocates nothing. The test
//! `agrees_with_nalgebra` pins this inverse to nalgebra's on random matrices, and the
//! solver's `Factors::pseudo_inverse_of` takes it before its QR: a 7 x 7 inverse here
//! costs about 3.3k instructions against about 12.5k for the QR's `P R^-1 Q^T`
//! (benches/README "Issue 14's speed goal (session 9)").

use nalgebra::DMatrix;

use crate::dense::{axpy, is_finite, norm, reshape};

/// Buffers of [`SquareInverse::compute`], sized by the first call.
#[derive(Debug, Clone, Default)]
pub(crate) struct SquareInverse {
    /// The multipliers of one elimination step (a column; above [`SMALL`] rows).
    multipliers: Vec<f64>,
    /// Row `k` was swapped with row `swaps[k] >= k` at step `k` (LAPACK's `ipiv`).
    swaps: Vec<usize>,
}

impl SquareInverse {
    /// Room for a d x d input without allocating.
    pub(crate) fn reserve(&mut self, d: usize) {
        self.multipliers.reserve(d);
        self.swaps.reserve(d);
    }

    /// `out = M^-1` for a finite square `m` when the inverse certifies full rank,
    /// `|M|_F |M^-1|_F rank_tolerance < 1`; returns `1 / |M^-1|_F` then (a lower bound on
    /// `sigma_min`, as `sigma_max <= |M|_F` and `1 / sigma_min = |M^-1|_2 <= |M^-1|_F`, so
    /// `sigma_min / sigma_max > rank_tolerance`: the SVD's rank decision), and `None`
    /// otherwise (`out` is then unspecified). This is the criterion of the QR's
    /// certificate, `|R|_F |R^-1|_F`, since `|R|_F = |M|_F` and `|R^-1|_F = |M^-1|_F`.
    ///
    /// Gauss-Jordan elimination with partial pivoting in place (`n^3` multiplications,
    /// as LU and its `n` solves): at step k, with the pivot row swapped to k, `d = 1 / a_kk`
    /// and the multipliers `m_i = a_ik` (`m_k = 0`), row k becomes `a_kc d` (`a_kk = d`)
    /// and every other row `a_ic - m_i a_kc` (`a_ik = -m_i d`). The result is
    /// `(P M)^-1 = M^-1 P^T`, so the row swaps are undone as column swaps in reverse.
    /// Every update is one whole column (contiguous; up to 8 rows in a stack buffer of
    /// fixed stride 8), which is what makes it quick at the solver's sizes. With partial
    /// pivoting its residual is of the order of LU's inverse's (Higham, *Accuracy and
    /// Stability of Numerical Algorithms*, 2nd ed., sec. 14.4), and a matrix that passes
    /// the certificate has `cond_F < 1 / rank_tolerance`.
    pub(crate) fn compute(
        &mut self,
        m: &DMatrix<f64>,
        rank_tolerance: f64,
        out: &mut DMatrix<f64>,
    ) -> Option<f64> {
        let n = m.nrows();
        debug_assert_eq!(n, m.ncols(), "SquareInverse takes a square matrix");
        debug_assert!(is_finite(m), "the caller checks finiteness");
        if n == 0 {
            return None;
        }
        self.swaps.clear();
        let regular = if n <= SMALL {
            // Columns padded with zeros to the fixed stride SMALL: the column updates run
            // over SMALL entries of known count (unrolled, vectorised), the padding stays
            // zero (its multipliers are zero), and nothing is allocated.
            let mut a = [0.0; SMALL * SMALL];
            let mut mult = [0.0; SMALL];
            for (c, col) in m.as_slice().chunks_exact(n).enumerate() {
                a[c * SMALL..c * SMALL + n].copy_from_slice(col);
            }
            let regular = eliminate::<SMALL>(&mut a, n, &mut mult, &mut self.swaps);
            reshape(out, n, n);
            for (c, col) in out.as_mut_slice().chunks_exact_mut(n).enumerate() {
                col.copy_from_slice(&a[c * SMALL..c * SMALL + n]);
            }
            regular
        } else {
            crate::dense::copy_into(out, m);
            self.multipliers.clear();
            self.multipliers.resize(n, 0.0);
            eliminate::<0>(
                out.as_mut_slice(),
                n,
                &mut self.multipliers,
                &mut self.swaps,
            )
        };
        if !regular {
            return None;
        }
        let inverse_norm = norm(out);
        let bound = norm(m) * inverse_norm * rank_tolerance;
        // `is_finite` also rejects the overflow of a near-singular matrix.
        (bound.is_finite() && bound < 1.0).then(|| 1.0 / inverse_norm)
    }
}

/// Up to this many rows the elimination runs in a stack buffer of this column stride.
const SMALL: usize = 8;

/// Gauss-Jordan elimination with partial pivoting, in place, of the `n x n` matrix in
/// `a` stored by columns of stride `LD` (`LD = 0`: stride `n`), `mult` one column of
/// scratch (`LD` or `n` entries, zero beyond row n): `a` becomes its inverse. `false` for
/// an exactly zero pivot (`a` then unspecified).
fn eliminate<const LD: usize>(
    a: &mut [f64],
    n: usize,
    mult: &mut [f64],
    swaps: &mut Vec<usize>,
) -> bool {
    let ld = if LD == 0 { n } else { LD };
    debug_assert!(n <= ld && a.len() >= ld * n && mult.len() == ld);
    for k in 0..n {
        // The pivot: the largest |entry| of column k on and below the diagonal.
        let col = &a[k * ld..k * ld + n];
        let (mut p, mut best) = (k, col[k].abs());
        for (i, x) in col.iter().enumerate().skip(k + 1) {
            if x.abs() > best {
                (p, best) = (i, x.abs());
            }
        }
        if best == 0.0 {
            return false;
        }
        swaps.push(p);
        if p != k {
            for c in 0..n {
                a.swap(c * ld + k, c * ld + p);
            }
        }
        mult.copy_from_slice(&a[k * ld..k * ld + ld]);
        let d = 1.0 / mult[k];
        mult[k] = 0.0;
        for c in (0..n).filter(|&c| c != k) {
            let col = &mut a[c * ld..c * ld + ld];
            let t = col[k] * d;
            col[k] = t;
            if t != 0.0 {
                axpy(col, -t, mult);
            }
        }
        for (x, mi) in a[k * ld..k * ld + ld].iter_mut().zip(mult.iter()) {
            *x = -mi * d;
        }
        a[k * ld + k] = d;
    }
    for (k, &p) in swaps.iter().enumerate().rev() {
        if p != k {
            let (head, tail) = a.split_at_mut(p * ld);
            head[k * ld..(k + 1) * ld].swap_with_slice(&mut tail[..ld]);
        }
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;
    use testkit::SplitMix64;

    fn random(n: usize, rng: &mut SplitMix64) -> DMatrix<f64> {
        DMatrix::from_fn(n, n, |_, _| rng.uniform(-1.0, 1.0))
    }

    #[test]
    fn agrees_with_nalgebra() {
        // Random matrices of sizes 1 to 12 (conditions up to about 1e4 here): the inverse
        // agrees with nalgebra's LU inverse to cond * n * eps relative, and M M^-1 = I to
        // the same order. cond_F comes from nalgebra's inverse.
        let mut rng = SplitMix64::new(0x9e37);
        let mut s = SquareInverse::default();
        let mut out = DMatrix::zeros(0, 0);
        for n in 1..=12 {
            for _ in 0..20 {
                let m = random(n, &mut rng);
                let reference = m.clone().try_inverse().expect("a random matrix is regular");
                let cond = m.norm() * reference.norm();
                let sigma = s.compute(&m, 1e-9, &mut out).expect("certified");
                let bound = 16.0 * cond * n as f64 * f64::EPSILON;
                assert!((&out - &reference).norm() <= bound * reference.norm());
                assert!((&m * &out - DMatrix::identity(n, n)).norm() <= bound);
                // The certificate's sigma_min bound holds against the SVD.
                let sv = m.clone().svd(false, false).singular_values;
                assert!(sigma <= sv.min() * (1.0 + 1e-12));
            }
        }
    }

    #[test]
    fn pivots_where_elimination_without_pivoting_fails() {
        // A zero leading entry: only a row swap makes the first pivot nonzero.
        let m = DMatrix::from_row_slice(3, 3, &[0.0, 1.0, 2.0, 1.0, 0.0, 3.0, 4.0, -3.0, 8.0]);
        let mut out = DMatrix::zeros(0, 0);
        SquareInverse::default()
            .compute(&m, 1e-9, &mut out)
            .unwrap();
        let reference = m.clone().try_inverse().unwrap();
        approx::assert_relative_eq!(out, reference, epsilon = 1e-14);
    }

    #[test]
    fn refuses_what_the_tolerance_does_not_certify() {
        let mut s = SquareInverse::default();
        let mut out = DMatrix::zeros(0, 0);
        // Exactly singular (two equal rows): no pivot, refused.
        let m = DMatrix::from_row_slice(3, 3, &[1.0, 2.0, 3.0, 1.0, 2.0, 3.0, 0.0, 1.0, 5.0]);
        assert!(s.compute(&m, 1e-9, &mut out).is_none());
        // diag(1, d): cond_F = |M|_F |M^-1|_F = sqrt(1 + d^2) sqrt(1 + 1/d^2), refused
        // exactly when that times the tolerance reaches 1 (tolerance 1e-6: d about 1e-6).
        for d in [1e-3f64, 1e-5, 2e-6, 5e-7, 1e-7, 1e-12] {
            let m = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![1.0, d]));
            let cond = (1.0 + d * d).sqrt() * (1.0 + 1.0 / (d * d)).sqrt();
            assert_eq!(
                s.compute(&m, 1e-6, &mut out).is_some(),
                cond * 1e-6 < 1.0,
                "d = {d}"
            );
        }
        assert!(s.compute(&DMatrix::zeros(0, 0), 1e-9, &mut out).is_none());
    }
}
