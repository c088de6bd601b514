//! Why `linalg.rs` has its own SVD (issue 8, item 4): nalgebra 0.35's `SVD::new` returns
//! factors that do not multiply back to the matrix on some rank-deficient input of the
//! kinds the solver meets, while `solver::pseudo_inverse` and
//! `solver::full_rank_factorization` are accurate on the same input.
//!
//! Every input is written out (exact `f64` literals, in `testkit::pinned`, which
//! `tools/linalg-compare` shares), so the test does not depend on a generator. They come
//! from seeded random families (`tools/linalg-compare`, README): with
//! a relative error above 1e-6 counted as wrong, nalgebra fails on 5 % of random `U V^T`
//! products of 6..30 x 7..134, 0.4 % of `J_1`-shaped and 0.15 % of `J_0`-shaped matrices
//! and on 1 to 5 % of exactly rank-deficient or clustered spectra; ours on none. nalgebra's
//! *rank* was right on every input; its singular values and vectors are not.
//!
//! Bounds. A backward-stable SVD (ours: Householder QR, then one-sided Jacobi, both
//! backward stable) returns the exact SVD of `M + E` with `|E|_F <= c n eps |M|_F`, n the
//! larger dimension and c a small constant; for an exactly rank-deficient M the dropped
//! singular values are themselves `O(n eps |M|)`. So the recomposition error is
//! `<= c n eps |M|_F`, and the Penrose residuals of `P = M^+` are `<= c n eps |M| |P|` (times
//! one more `|P|` for `P M P - P`). We take c = 10 (observed: below 1). "Wrong" below means
//! a relative error above 1e-6, 10^7 times that bound: nalgebra's recomposition errors here
//! are 2e-2 to 4e-1 of `|M|`, its scaled Penrose residuals 3e-4 to 5e-1.
//!
//! If nalgebra is fixed, the `nalgebra_*` assertions fail: the reason for the hand-written
//! SVD is then gone, and the comparison in `tools/linalg-compare` should be rerun.

use testkit::arms::Rng;
use testkit::pinned;

use nalgebra::{DMatrix, DVector, SVD, SymmetricEigen};

/// The solver's default relative rank tolerance.
const TOL: f64 = 1e-9;

/// Constant of the backward-error bound `c n eps |M|` (see the module doc).
const C: f64 = 10.0;

/// A relative error above this is not rounding: it is a wrong answer.
const WRONG: f64 = 1e-6;

/// `c n eps`, n the larger dimension of m.
fn rounding(m: &DMatrix<f64>) -> f64 {
    C * m.nrows().max(m.ncols()) as f64 * f64::EPSILON
}

/// The four Moore-Penrose residuals of p as a pseudo-inverse of m, each divided by the
/// scale it has for a backward-stable p: `M P M - M` by `|M| |P| |M|`, `P M P - P` by
/// `|P| |M| |P|`, and the asymmetry of `M P` and `P M` by `|M| |P|`; so each is
/// `O(n eps)` for a correct p and `O(1)` for a wrong one.
fn penrose_residuals(m: &DMatrix<f64>, p: &DMatrix<f64>) -> [f64; 4] {
    let (mn, pn) = (m.norm(), p.norm());
    let mp = m * p;
    let pm = p * m;
    [
        (&mp * m - m).norm() / (mn * pn * mn),
        (&pm * p - p).norm() / (pn * mn * pn),
        (&mp - mp.transpose()).norm() / (mn * pn),
        (&pm - pm.transpose()).norm() / (mn * pn),
    ]
}

/// nalgebra's SVD as the solver used it before `linalg.rs` had its own: sorted singular
/// values, rank and pseudo-inverse with the relative tolerance `TOL * sigma_max`.
struct Nalgebra {
    recomposition: f64,
    rank: usize,
    sigma: DVector<f64>,
    pinv: DMatrix<f64>,
}

fn nalgebra(m: &DMatrix<f64>) -> Nalgebra {
    let svd = SVD::new(m.clone(), true, true);
    let threshold = TOL * svd.singular_values.max();
    let recomposition = (svd.clone().recompose().unwrap() - m).norm() / m.norm();
    Nalgebra {
        recomposition,
        rank: svd.rank(threshold),
        sigma: svd.singular_values.clone(),
        pinv: svd.pseudo_inverse(threshold).unwrap(),
    }
}

/// Asserts the two facts on one input of known rank: nalgebra wrong, ours right.
fn check(name: &str, m: &DMatrix<f64>, rank: usize) {
    let bound = rounding(m);

    // nalgebra: the rank is right, the factors are not.
    let na = nalgebra(m);
    assert_eq!(na.rank, rank, "{name}: nalgebra's rank");
    assert!(
        na.recomposition > WRONG,
        "{name}: nalgebra's U S V^T now recomposes M to {:e} (fixed?)",
        na.recomposition
    );
    let residual = penrose_residuals(m, &na.pinv)[0];
    assert!(
        residual > WRONG,
        "{name}: nalgebra's pseudo-inverse now has |M P M - M| = {residual:e} |M||P||M| (fixed?)"
    );

    // Ours: same rank, recomposition and Penrose conditions at rounding level.
    let (t, u) = solver::full_rank_factorization(m, TOL);
    assert_eq!((t.ncols(), u.nrows()), (rank, rank), "{name}: our rank");
    let recomposition = (&t * &u - m).norm() / m.norm();
    assert!(
        recomposition <= bound,
        "{name}: T U recomposes M to {recomposition:e} > {bound:e}"
    );
    let (p, got) = solver::pseudo_inverse(m, TOL);
    assert_eq!(got, rank, "{name}: our pseudo-inverse's rank");
    for (k, r) in penrose_residuals(m, &p).into_iter().enumerate() {
        assert!(
            r <= bound,
            "{name}: Penrose condition {} residual {r:e} > {bound:e}",
            k + 1
        );
    }
    // Our singular values (the column norms of T, whose columns are orthogonal) against
    // nalgebra's: this is where nalgebra's error is, not in the count.
    let ours: Vec<f64> = t.column_iter().map(|c| c.norm()).collect();
    let worst = ours
        .iter()
        .zip(na.sigma.iter())
        .map(|(a, b)| (a - b).abs() / ours[0])
        .fold(0.0, f64::max);
    assert!(
        worst > WRONG,
        "{name}: nalgebra's singular values now agree with ours to {worst:e}"
    );
}

/// The input behind the claim in `linalg.rs` and the solver's README: a random 9 x 5 of
/// rank 3 (`a b`, a 9 x 3, b 3 x 5), the case proptest shrank to in
/// `linalg.proptest-regressions` (seed 2146480682164698885 of `tests/linalg.rs`'s
/// `low_rank`). nalgebra recomposes it with a 2 % error.
#[test]
fn nalgebra_fails_on_the_recorded_9x5_rank_3() {
    check("9x5 rank 3", &pinned::m9x5_rank3(), 3);
}

/// A rank-one 30 x 13 `x y^T` (the shape of a 30-row task against a 13-column virtual arm).
/// Its only nonzero singular value is `|x| |y|` exactly (to one rounding per entry);
/// nalgebra returns 7.373 for 6.786 (+8.6 %), and the recomposition is 42 % off.
#[test]
fn nalgebra_fails_on_a_rank_one_30x13() {
    let (x, y) = pinned::rank_one_factors();
    let m = pinned::rank_one_30x13();
    let sigma = x.norm() * y.norm();
    let na = nalgebra(&m).sigma[0];
    assert!(
        (na - sigma).abs() > 1e-2 * sigma,
        "nalgebra's sigma_1 {na} is now |x||y| = {sigma} (fixed?)"
    );
    let (t, _) = solver::full_rank_factorization(&m, TOL);
    let ours = t.column(0).norm();
    assert!(
        (ours - sigma).abs() <= rounding(&m) * sigma,
        "our sigma_1 {ours} vs {sigma}"
    );
    check("30x13 rank 1", &m, 1);
}

/// A `J_1`-shaped 12 x 18 (4 points of 3 rows on a 15-joint planar arm, one joint distal to
/// every point, then the 3 object columns): only columns 14..18 are nonzero, rank 4.
/// nalgebra recomposes it with a 23 % error.
#[test]
fn nalgebra_fails_on_a_j1_shaped_12x18() {
    check("J_1 12x18 rank 4", &pinned::j1_12x18(), 4);
}

/// A `J_0 = [A | 0]`-shaped 6 x 17: two points of 3 rows on a 14-joint planar arm, the
/// first on link 1 (only joint 0 proximal), the second moved by all 14 joints, then the 3
/// zero object columns; rank 1 + 3 = 4. nalgebra recomposes it with a 4.5 % error.
#[test]
fn nalgebra_fails_on_a_j0_shaped_6x17() {
    check("J_0 6x17 rank 4", &pinned::j0_6x17(), 4);
}

/// nalgebra's `SymmetricEigen`, which the solver keeps, on the symmetric matrices it
/// decomposes: `K = B D B^T` of rank k <= n (n = 2..30; D diagonal with either sign, as for
/// `K_j` and `K_theta`), including exactly singular ones. A backward-stable eigensolver
/// gives `|Q L Q^T - K| <= c n eps |K|` and `|Q^T Q - I| <= c n eps`, and no eigenvalue of
/// the n - k zero ones above the rank tolerance. (300 seeded cases here; 5000 in the
/// compare tool, worst 4.9e-15 and 1.1e-14.)
#[test]
fn nalgebra_symmetric_eigen_is_accurate_on_low_rank_input() {
    let mut rng = Rng::new(0x5e1f_ad01);
    for case in 0..300 {
        let n = rng.index(2, 31);
        let k = rng.index(1, n + 1);
        let b = DMatrix::from_fn(n, k, |_, _| rng.uniform(-1.0, 1.0));
        let d = DVector::from_fn(k, |_, _| {
            let s = if rng.uniform(0.0, 1.0) < 0.2 {
                -1.0
            } else {
                1.0
            };
            s * rng.uniform(0.1, 10.0)
        });
        let kk = &b * DMatrix::from_diagonal(&d) * b.transpose();
        let kk = (&kk + kk.transpose()) * 0.5;
        let eig =
            SymmetricEigen::try_new(kk.clone(), 5.0 * f64::EPSILON, 10_000).expect("converges");
        let q = &eig.eigenvectors;
        let bound = rounding(&kk);
        let recomposition =
            (q * DMatrix::from_diagonal(&eig.eigenvalues) * q.transpose() - &kk).norm() / kk.norm();
        let orthogonality = (q.transpose() * q - DMatrix::identity(n, n)).norm();
        assert!(
            recomposition <= bound,
            "case {case} (n {n}, k {k}): recomposition {recomposition:e}"
        );
        assert!(
            orthogonality <= bound,
            "case {case} (n {n}, k {k}): orthogonality {orthogonality:e}"
        );
        let lmax = eig.eigenvalues.amax();
        let rank = eig
            .eigenvalues
            .iter()
            .filter(|v| v.abs() > TOL * lmax)
            .count();
        assert_eq!(rank, k, "case {case} (n {n}): rank");
    }
}
