//! The boundedness test of a controller's tick from one pivoted Cholesky factor, instead
//! of the eigen-decomposition, when it can be certified.
//!
//! The test of [`Evaluation::bounded`](crate::Evaluation::bounded) needs the range of the
//! symmetric `K` (n x n) under the rank tolerance: `leak = ||(I - Q Q^T) A^T||_F` for `Q`
//! the eigenvectors with `|lambda| > tol max|lambda|`. A positive definite `K` that passes
//! the certificate of [`Symmetric`](crate::linalg::Symmetric) has a zero leak. A singular
//! one is the rule on a closed chain whose `K_j = P X P^T` has fewer columns than joints
//! (planar8_two_point's `K_theta` has rank 6 of 8 at every tick); when it is positive
//! semidefinite with a gap between the kept and the (numerically) zero eigenvalues, the
//! range is that of the Cholesky factor with diagonal pivoting stopped at rank r,
//! `K_P = L L^T + E` (L: n x r, P the pivoting), and the decision is certified from what
//! the factorisation gives:
//!
//! - `e >= ||E||_F` from the computed Schur complement and Higham's backward error of the
//!   Cholesky. By Weyl's inequality every eigenvalue of `K` lies within `e` of one of
//!   `L L^T`'s, so the n - r smallest lie in `[-e, e]`;
//! - `lo = 1 / ||L_11^-1||_F^2 <= sigma_min(L_11)^2 <= sigma_r(L)^2` (the top r x r block
//!   of L is the triangular `L_11`), so the r largest eigenvalues of `K` are `>= lo - e`;
//! - `max|lambda|` lies between a lower bound (the largest diagonal entry, `||K||_F /
//!   sqrt n`, one power step) and `||K||_F`, so with `e` below `tol` times the lower bound
//!   the smallest are dropped by the eigen-decomposition's rule, and with `lo - e` above
//!   `tol ||K||_F` the largest are kept (each with the eigen route's own rounding,
//!   `8 n eps ||K||_F`, to spare). Every eigenvalue is then `>= -e`: `K` is positive
//!   semidefinite in DESIGN.md's sense;
//! - the range of L is the eigenspace of `L L^T` for its nonzero eigenvalues, so by Davis
//!   and Kahan's sin-theta theorem it is within an angle of sine `e / (lo - e)` of `K`'s
//!   kept eigenspace, and the leak through it is within `e / (lo - e) ||A||_F` of the
//!   exact one. The leak through the range of L needs no orthonormal basis: the range is
//!   the graph of `W = L_21 L_11^-1`, and the distance from it takes an (n - r) x (n - r)
//!   Cholesky factor.
//!
//! The leak is returned only when it is farther from the threshold than that angle's
//! share plus the rounding of W and of the distances; otherwise, and whenever a condition
//! fails, the caller eigen-decomposes. Along planar8_two_point's 20 000 ticks the split
//! decides 18 111 and the eigen-decomposition the 1 889 where an eigenvalue of `K_theta`
//! passes through the rank threshold (one decays from 4e-5 to 5e-7 N m/rad against a
//! threshold of 7e-6). About 11 000 instructions a tick against 35 000 for the
//! warm-started Jacobi sweeps and the projection on their eigenvectors (benches/README
//! "Issue 14's speed goal (session 8)").

use nalgebra::DMatrix;

use crate::dense::{axpy, dot, grow, norm, reshape};
use crate::linalg::{certifies_definite, leading_lower_triangular_inverse_into};

/// The rounding constant `c` of the margins above (`c n eps` per normalised quantity):
/// the symmetric eigensolver's and the triangular solves' errors are a small multiple of
/// `n eps` (Higham, "Accuracy and Stability of Numerical Algorithms", Thm. 8.5 for the
/// triangular solves; Demmel and Veselic 1992 for Jacobi); 8 covers those multiples.
const ROUNDING: f64 = 8.0;

/// The reusable buffers of [`SemidefiniteSplit::leak`].
#[derive(Debug, Clone, Default)]
pub(crate) struct SemidefiniteSplit {
    /// The pivoted `K` factorised in place (n x n, column-major): L in columns `0..r`,
    /// the Schur complement below and right of `(r, r)`.
    work: DMatrix<f64>,
    /// `work`'s row `i` is `K`'s row `perm[i]`.
    perm: Vec<usize>,
    /// `L_11^-1` (r x r, lower triangular).
    l_inv: DMatrix<f64>,
    /// The range of L as a graph: `W^T = (L_21 L_11^-1)^T` (r x (n - r)), and the
    /// Cholesky factor of `G = I + W W^T`.
    graph: DMatrix<f64>,
    gram: DMatrix<f64>,
    /// A row of A in `perm`'s order (n), and `L_G^-1 (x_2 - W x_1)` for it (n - r).
    x: Vec<f64>,
    t: Vec<f64>,
}

/// What [`SemidefiniteSplit::leak`] certified.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Certified {
    /// K is positive definite under the rank tolerance: the leak is zero.
    Definite,
    /// K is singular and positive semidefinite, with this leak.
    Leak(f64),
}

impl Certified {
    /// The leak (zero when positive definite).
    pub fn leak(self) -> f64 {
        match self {
            Certified::Definite => 0.0,
            Certified::Leak(leak) => leak,
        }
    }
}

impl SemidefiniteSplit {
    /// Room for a d x d `K` (and an `A` of at most d rows) without allocating.
    pub fn reserve(&mut self, d: usize) {
        for m in [
            &mut self.work,
            &mut self.l_inv,
            &mut self.graph,
            &mut self.gram,
        ] {
            grow(m, d * d);
        }
        self.perm.reserve(d);
        self.x.reserve(d);
        self.t.reserve(d);
    }

    /// `||(I - Q Q^T) A^T||_F` for `Q` the kept eigenvectors of the symmetric, finite `k`
    /// (n x n) under `rank_tolerance`, when it is certified: [`Certified::Definite`] when
    /// `k` passes [`Symmetric`](crate::linalg::Symmetric)'s positive definite certificate
    /// ([`certifies_definite`], from the pivoted factor: the one factorisation serves
    /// both), else [`Certified::Leak`] when the split above certifies that the leak is on
    /// the same side of `threshold` as the exact one and that `k` is positive
    /// semidefinite; `None` when neither holds (the caller eigen-decomposes). `a` is k x n.
    pub fn leak(
        &mut self,
        k: &DMatrix<f64>,
        a: &DMatrix<f64>,
        rank_tolerance: f64,
        threshold: f64,
    ) -> Option<Certified> {
        let n = k.nrows();
        let frob = norm(k);
        // (A finite ||K||_F keeps NaN out of every bound below: the power step's overflow
        // gives infinity, which `max` and the comparisons handle.)
        if n == 0 || !frob.is_finite() {
            return None;
        }
        // The eigen route's own rounding: its eigenvalues are within about n eps ||K||_F
        // of the exact ones.
        let slack = ROUNDING * n as f64 * f64::EPSILON;
        // max |lambda| lies in [big, ||K||_F], so an eigenvalue of magnitude below
        // `dropped` is dropped by the rule `|lambda| > tol max|lambda|`, one above `kept`
        // is kept.
        let dropped = rank_tolerance * largest_eigenvalue_bound(k, frob);
        let kept = rank_tolerance * frob;
        // Stopped where the rest's trace, which bounds its norm if it is positive
        // semidefinite, leaves room below `dropped` for the rounding terms. (A positive
        // definite K that passes the certificate is factorised to the end: its smallest
        // eigenvalue, at most the rest's trace, exceeds `tol tr K >= dropped`.)
        let r = self.factorise(k, 0.9 * dropped - slack * frob);
        if r == n {
            let (trace_inverse, _) = self.inverse_of_l11(n);
            return certifies_definite(k.trace(), trace_inverse, rank_tolerance)
                .then_some(Certified::Definite);
        }
        // A tolerance at rounding level leaves the decision to rounding: no certificate.
        if r == 0 || dropped <= 0.0 || 100.0 * slack * frob > dropped {
            return None;
        }
        let e = self.residual_bound(r);
        if e + slack * frob > dropped {
            return None;
        }
        let (trace_inverse, l11_norm) = self.inverse_of_l11(r);
        let lo = 1.0 / trace_inverse;
        if lo - e <= kept + slack * frob {
            return None;
        }
        let (leak, w_norm) = self.leak_from_graph(a, n, r)?;
        // The angle's share, then the rounding of W (a triangular solve, backward stable:
        // relative error about n eps cond(L_11) <= n eps ||L_11||_F / sqrt(lo)) and of the
        // distances (n eps (1 + ||W||_F) ||A||_F).
        let rounding = slack * (1.0 + w_norm) * (1.0 + l11_norm / lo.sqrt());
        let margin = (e / (lo - e) + rounding) * norm(a);
        ((leak - threshold).abs() > margin).then_some(Certified::Leak(leak))
    }

    /// Cholesky with diagonal pivoting of `k` into `work` and `perm`, stopped once the
    /// trace of the remaining Schur complement is `<= stop` (for a positive semidefinite
    /// complement that bounds its norm): the rank r it reached.
    fn factorise(&mut self, k: &DMatrix<f64>, stop: f64) -> usize {
        let n = k.nrows();
        reshape(&mut self.work, n, n);
        self.work.as_mut_slice().copy_from_slice(k.as_slice());
        self.perm.clear();
        self.perm.extend(0..n);
        let w = self.work.as_mut_slice();
        for j in 0..n {
            let (mut p, mut trace) = (j, 0.0);
            for i in j..n {
                let d = w[i * n + i];
                trace += d;
                if d > w[p * n + p] {
                    p = i;
                }
            }
            let d = w[p * n + p];
            if trace <= stop || d <= 0.0 {
                return j;
            }
            if p != j {
                // Symmetric swap of rows and columns j and p.
                for c in 0..n {
                    w.swap(c * n + j, c * n + p);
                }
                for i in 0..n {
                    w.swap(j * n + i, p * n + i);
                }
                self.perm.swap(j, p);
            }
            let l = d.sqrt();
            w[j * n + j] = l;
            for i in j + 1..n {
                w[j * n + i] /= l;
            }
            // Schur complement of the trailing block (both triangles, so that the next
            // pivot reads its diagonal and the swaps stay symmetric).
            let (head, tail) = w.split_at_mut((j + 1) * n);
            let col = &head[j * n..];
            for c in j + 1..n {
                let f = col[c];
                if f != 0.0 {
                    axpy(
                        &mut tail[(c - j - 1) * n + j + 1..(c - j) * n],
                        -f,
                        &col[j + 1..],
                    );
                }
            }
        }
        n
    }

    /// A bound `e >= ||K_P - L L^T||_F` for the factorisation's r columns, from its own
    /// output: the computed Schur complement `S` after them and Higham's backward error
    /// of the partial Cholesky (his Lemma 8.4 applied entry by entry, as in Thm. 10.3:
    /// `K_P + dK = L L^T + [0, 0; 0, S]` with `|dK| <= gamma_{r+1} (|L| |L|^T + |S|)`,
    /// `gamma_k = k u / (1 - k u)`, and `|| |L| |L|^T ||_F <= ||L||_F^2`), so
    /// `e = ||S||_F + gamma_{r+1} (||L||_F^2 + ||S||_F)`.
    fn residual_bound(&self, r: usize) -> f64 {
        let n = self.work.nrows();
        let w = self.work.as_slice();
        let mut s_frob2 = 0.0;
        for c in r..n {
            let col = &w[c * n + r..(c + 1) * n];
            s_frob2 += dot(col, col);
        }
        let s_frob = s_frob2.sqrt();
        let mut l_frob2 = 0.0;
        for c in 0..r {
            let col = &w[c * n + c..(c + 1) * n];
            l_frob2 += dot(col, col);
        }
        let ku = (r + 1) as f64 * 0.5 * f64::EPSILON;
        let gamma = ku / (1.0 - ku);
        // (1 + 2 n eps) for the rounding of the sums of squares and the square root.
        (s_frob + gamma * (l_frob2 + s_frob)) * (1.0 + 2.0 * n as f64 * f64::EPSILON)
    }

    /// `L_11^-1` into `l_inv` (L_11 the leading r x r block of the factor, lower
    /// triangular with a positive diagonal): `(||L_11^-1||_F^2, ||L_11||_F)`. The
    /// reciprocal of the first is a lower bound of `sigma_min(L_11)^2 <= sigma_r(L)^2`
    /// (L = [I; W] L_11 and `sigma_min([I; W]) >= 1`).
    fn inverse_of_l11(&mut self, r: usize) -> (f64, f64) {
        leading_lower_triangular_inverse_into(&self.work, r, &mut self.l_inv);
        let n = self.work.nrows();
        let w = self.work.as_slice();
        let l11: f64 = (0..r)
            .map(|j| dot(&w[j * n + j..j * n + r], &w[j * n + j..j * n + r]))
            .sum();
        let inv = self.l_inv.as_slice();
        (dot(inv, inv), l11.sqrt())
    }

    /// The leak through the range of L, written as the graph `{[u; W u]}` of
    /// `W = L_21 L_11^-1`: the distance of `x = [x_1; x_2]` from it is
    /// `||L_G^-1 t||` with `t = x_2 - W x_1` and `L_G L_G^T = G = I + W W^T` ((n - r) x
    /// (n - r), at least the identity, so its Cholesky factor never fails), summed over
    /// A's rows in `perm`'s order (the norm does not depend on the order).
    /// `(leak, ||W||_F)`; `None` if G is not finite.
    fn leak_from_graph(&mut self, a: &DMatrix<f64>, n: usize, r: usize) -> Option<(f64, f64)> {
        let (m, rows) = (n - r, a.nrows());
        let w = self.work.as_slice();
        // W^T (r x m): its column i (row i of W) solves L_11^T y = (row r + i of L)^T, by
        // back substitution along L_11's columns (contiguous).
        reshape(&mut self.graph, r, m);
        let g = self.graph.as_mut_slice();
        for i in 0..m {
            let y = &mut g[i * r..(i + 1) * r];
            for (k, v) in y.iter_mut().enumerate() {
                *v = w[k * n + r + i];
            }
            for c in (0..r).rev() {
                let below = dot(&w[c * n + c + 1..c * n + r], &y[c + 1..]);
                y[c] = (y[c] - below) / w[c * n + c];
            }
        }
        let w_norm = dot(g, g).sqrt();
        // G = I + W W^T.
        reshape(&mut self.gram, m, m);
        let gram = self.gram.as_mut_slice();
        for j in 0..m {
            for i in j..m {
                let x = dot(&g[i * r..(i + 1) * r], &g[j * r..(j + 1) * r]);
                gram[j * m + i] = x + if i == j { 1.0 } else { 0.0 };
                gram[i * m + j] = gram[j * m + i];
            }
        }
        numeric::cholesky_in_place(&mut self.gram, 0.0).ok()?;
        let lg = self.gram.as_slice();
        let (ad, perm) = (a.as_slice(), &self.perm);
        self.x.clear();
        self.x.resize(n, 0.0);
        self.t.clear();
        self.t.resize(m, 0.0);
        let (x, t) = (&mut self.x, &mut self.t);
        let mut leak2 = 0.0_f64;
        for row in 0..rows {
            for (i, v) in x.iter_mut().enumerate() {
                *v = ad[perm[i] * rows + row];
            }
            // z = L_G^-1 (x_2 - W x_1) by forward substitution (into t).
            for i in 0..m {
                let ti = x[r + i] - dot(&g[i * r..(i + 1) * r], &x[..r]);
                let mut zi = ti;
                for k in 0..i {
                    zi -= lg[k * m + i] * t[k];
                }
                t[i] = zi / lg[i * m + i];
                leak2 += t[i] * t[i];
            }
        }
        Some((leak2.sqrt(), w_norm))
    }
}

/// A lower bound of `max |lambda|` of the symmetric `k`: the largest of `max K_ii`,
/// `||K||_F / sqrt n` and `||K x|| / ||x||` for `x` the column of the largest diagonal
/// entry (one power step, `<= max |lambda|` for any x), less that product's rounding
/// (`gamma_n ||K||_F ||x||`, Higham §3.5, and a relative `2 n u` for the norms).
fn largest_eigenvalue_bound(k: &DMatrix<f64>, frob: f64) -> f64 {
    let n = k.nrows();
    let ks = k.as_slice();
    let p = (0..n).fold(0, |p, i| if ks[i * n + i] > ks[p * n + p] { i } else { p });
    let x = &ks[p * n..(p + 1) * n];
    let mut y2 = 0.0;
    for i in 0..n {
        // (K x)_i = row i of K times x = column i of K (symmetric) times x.
        let yi = dot(&ks[i * n..(i + 1) * n], x);
        y2 += yi * yi;
    }
    let u = 0.5 * f64::EPSILON;
    let gamma = n as f64 * u / (1.0 - n as f64 * u);
    let power = (y2 / dot(x, x)).sqrt() * (1.0 - 2.0 * n as f64 * u) - gamma * frob;
    ks[p * n + p].max(frob / (n as f64).sqrt()).max(power)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linalg::Symmetric;

    /// testkit's SplitMix64, so the cases are the same on every run, with the draws here.
    struct Rng(testkit::SplitMix64);
    impl Rng {
        fn new(seed: u64) -> Self {
            Self(testkit::SplitMix64::new(seed))
        }
        fn next(&mut self) -> f64 {
            self.0.uniform(-1.0, 1.0)
        }
        fn matrix(&mut self, r: usize, c: usize) -> DMatrix<f64> {
            DMatrix::from_fn(r, c, |_, _| self.next())
        }
    }

    /// `Q diag(values) Q^T` for a random orthogonal Q.
    fn with_spectrum(rng: &mut Rng, values: &[f64]) -> DMatrix<f64> {
        let n = values.len();
        let q = rng.matrix(n, n).qr().q();
        let k = &q
            * DMatrix::from_diagonal(&nalgebra::DVector::from_column_slice(values))
            * q.transpose();
        (&k + k.transpose()) * 0.5
    }

    /// The eigen-decomposition's leak, as `evaluate_into` computes it without the split.
    fn eigen_leak(k: &DMatrix<f64>, a: &DMatrix<f64>, tol: f64) -> (f64, bool) {
        let (leak, psd) = eigen_leak_any(k, a, tol);
        (leak.expect("a singular matrix"), psd)
    }

    /// [`eigen_leak`], `None` for the leak of a certified positive definite `k` (zero).
    fn eigen_leak_any(k: &DMatrix<f64>, a: &DMatrix<f64>, tol: f64) -> (Option<f64>, bool) {
        let mut sym = Symmetric::default();
        sym.compute(k, tol, "k").unwrap();
        if sym.positive_definite {
            return (None, true);
        }
        sym.keep(tol);
        let mut rest = a.transpose();
        for &i in &sym.kept {
            let v = sym.vectors.column(i).into_owned();
            for mut c in rest.column_iter_mut() {
                let f = v.dot(&c);
                c.axpy(-f, &v, 1.0);
            }
        }
        (Some(rest.norm()), sym.is_positive_semidefinite(tol))
    }

    /// On positive semidefinite matrices of rank r < n with kept eigenvalues from 1e-4 to
    /// 1e3 and the rest exactly zero in exact arithmetic (rounding leaves ~1e-13 after
    /// the congruence), the split certifies, and its leak agrees with the eigen route's
    /// to within the margin it claims (both are within rounding of the exact leak: 1e-9
    /// relative covers the eigenvectors' accuracy, eps ||K|| / gap, at these spectra),
    /// with A inside the range (leak ~ 0) and outside it (leak O(||A||)).
    #[test]
    fn certifies_a_clean_split_and_agrees_with_the_eigen_decomposition() {
        let mut rng = Rng::new(7);
        let tol = crate::DEFAULT_RANK_TOLERANCE;
        let mut split = SemidefiniteSplit::default();
        let mut certified = 0;
        for case in 0..200 {
            let n = 3 + case % 10;
            let r = 1 + case % (n - 1);
            let mut values = vec![0.0; n];
            for v in values.iter_mut().take(r) {
                *v = 10f64.powf(-4.0 + 7.0 * (rng.next() * 0.5 + 0.5));
            }
            let k = with_spectrum(&mut rng, &values);
            // A's rows: inside the range (K times something) or anything.
            let inside = case % 2 == 0;
            let rows = 1 + case % 4;
            let a = if inside {
                (&k * rng.matrix(n, rows)).transpose()
            } else {
                rng.matrix(rows, n)
            };
            let threshold = crate::BOUNDED_TOLERANCE * a.norm();
            let (exact, psd) = eigen_leak(&k, &a, tol);
            assert!(psd);
            let leak = split.leak(&k, &a, tol, threshold).map(Certified::leak);
            let Some(leak) = leak else { continue };
            certified += 1;
            assert_eq!(
                leak <= threshold,
                exact <= threshold,
                "case {case}: {leak} vs {exact}"
            );
            assert!(
                (leak - exact).abs() <= 1e-9 * a.norm(),
                "case {case}: {leak} vs {exact}"
            );
        }
        // Every case has a gap of at least 1e-4 / 1e3 against eigenvalues at rounding
        // level: all should certify.
        assert_eq!(certified, 200);
    }

    /// Around the rank tolerance the certificate agrees with the eigen route or refuses.
    /// K has eigenvalues 0.5..3 on five vectors, `small` on a sixth and 0 on the seventh;
    /// A's rows lie in the span of the five plus a unit component along the sixth, so the
    /// test's decision is the rank decision on `small`: bounded if it is kept, not if it
    /// is dropped (rule `|lambda| > tol max|lambda|`, here `3 tol`). It must certify far
    /// from the threshold: below, `small <= tol / 10` (the bounds' slack is the factor
    /// ||K||_F / max(K_ii, ||K||_F / sqrt n) <= sqrt 7 between `kept` and `dropped`);
    /// above, `small >= max(1e-6, 40 tol)`: past `kept = tol ||K||_F = 3.84 tol` with
    /// `1 / ||L_11^-1||_F^2` within a factor 10 of `small`, and where the angle bound
    /// `e / (lo - e)` (e ~ 1e-13 from the rounding terms at ||K||_F = 3.8) is below a
    /// tenth of BOUNDED_TOLERANCE. At the threshold itself it refuses. Two tolerances:
    /// the default, where the angle bound decides above the threshold, and 1e-6, where the
    /// rank rule does.
    #[test]
    fn agrees_with_the_rank_decision_near_the_tolerance_or_refuses() {
        let mut rng = Rng::new(5);
        let mut split = SemidefiniteSplit::default();
        let n = 7;
        for tol in [crate::DEFAULT_RANK_TOLERANCE, 1e-6] {
            let at = 3.0 * tol;
            let certain = |small: f64| small <= tol / 10.0 || small >= (40.0 * tol).max(1e-6);
            // A sweep over six decades, then 400 random cases within a factor 2 of the
            // threshold, where a wrong bound would show.
            for step in 0..=640 {
                let small = if step <= 240 {
                    at * 10f64.powf(-2.0 + 0.025 * step as f64)
                } else {
                    at * 2f64.powf(rng.next())
                };
                let values = [1.0, 2.0, 3.0, 0.5, 0.7, small, 0.0];
                let q = rng.matrix(n, n).qr().q();
                let d = DMatrix::from_diagonal(&nalgebra::DVector::from_column_slice(&values));
                let k = &q * d * q.transpose();
                let k = (&k + k.transpose()) * 0.5;
                let mix = rng.matrix(5, 3);
                let a_t = q.columns(0, 5) * mix + q.column(5) * DMatrix::from_element(1, 3, 1.0);
                let a = a_t.transpose();
                let threshold = crate::BOUNDED_TOLERANCE * a.norm();
                let (exact, psd) = eigen_leak(&k, &a, tol);
                assert!(psd);
                if (small / at - 1.0).abs() > 1e-3 {
                    assert_eq!(exact <= threshold, small > at, "small {small:e}: {exact:e}");
                }
                match split.leak(&k, &a, tol, threshold).map(Certified::leak) {
                    Some(leak) => assert_eq!(
                        leak <= threshold,
                        exact <= threshold,
                        "tol {tol:e}, small {small:e}: {leak:e} vs {exact:e}"
                    ),
                    None => assert!(
                        !certain(small),
                        "refused far from the threshold: tol {tol:e}, small {small:e}"
                    ),
                }
                if step == 80 {
                    assert!(
                        split
                            .leak(&k, &a, tol, threshold)
                            .map(Certified::leak)
                            .is_none(),
                        "at the threshold"
                    );
                }
            }
        }
    }

    /// A positive definite matrix is certified with a zero leak; what the certificate must
    /// refuse: an indefinite one, a negative eigenvalue beyond the rank tolerance (the eigen route calls it not
    /// positive semidefinite), a zero matrix, and a leak within rounding of the threshold.
    #[test]
    fn refuses_what_it_cannot_certify() {
        let mut rng = Rng::new(11);
        let tol = crate::DEFAULT_RANK_TOLERANCE;
        let mut split = SemidefiniteSplit::default();
        let a = rng.matrix(2, 6);
        let threshold = crate::BOUNDED_TOLERANCE * a.norm();
        // Positive definite: the certificate of `Symmetric`, a zero leak.
        let k = with_spectrum(&mut rng, &[1.0, 2.0, 3.0, 0.5, 0.1, 4.0]);
        assert_eq!(eigen_leak_any(&k, &a, tol), (None, true));
        assert_eq!(
            split.leak(&k, &a, tol, threshold).map(Certified::leak),
            Some(0.0)
        );
        for values in [
            [1.0, 2.0, -3.0, 0.5, 0.0, 0.0],
            [1.0, 2.0, 3.0, 0.5, -1e-8, 0.0],
        ] {
            let k = with_spectrum(&mut rng, &values);
            let (_, psd) = eigen_leak_any(&k, &a, tol);
            assert_eq!(psd, values[4] >= 0.0 && values[2] >= 0.0);
            assert!(
                split
                    .leak(&k, &a, tol, threshold)
                    .map(Certified::leak)
                    .is_none(),
                "{values:?}"
            );
        }
        assert!(
            split
                .leak(&DMatrix::zeros(6, 6), &a, tol, threshold)
                .is_none()
        );
        // The same matrix certifies with the threshold away from the leak, and refuses
        // with the threshold at it.
        let k = with_spectrum(&mut rng, &[1.0, 2.0, 3.0, 0.5, 0.0, 0.0]);
        let leak = split
            .leak(&k, &a, tol, threshold)
            .map(Certified::leak)
            .expect("a clean split");
        assert!(leak > threshold);
        assert!(split.leak(&k, &a, tol, leak).map(Certified::leak).is_none());
    }
}
