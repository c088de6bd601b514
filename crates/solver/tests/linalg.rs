//! `pseudo_inverse`, `full_rank_factorization` and the fits of eq. (27)-(30).

use testkit::arms::Rng;

use approx::assert_relative_eq;
use nalgebra::{DMatrix, DVector};
use proptest::prelude::*;

/// A random rows x cols matrix of rank `rank` (a product of two random factors).
fn low_rank(rng: &mut Rng, rows: usize, cols: usize, rank: usize) -> DMatrix<f64> {
    let a = DMatrix::from_fn(rows, rank, |_, _| rng.uniform(-1.0, 1.0));
    let b = DMatrix::from_fn(rank, cols, |_, _| rng.uniform(-1.0, 1.0));
    a * b
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn pseudo_inverse_meets_the_penrose_conditions(seed: u64, rows in 1usize..10, cols in 1usize..10, deficit in 0usize..3) {
        let mut rng = Rng::new(seed);
        let rank = rows.min(cols).saturating_sub(deficit).max(1);
        let m = low_rank(&mut rng, rows, cols, rank);
        let (p, got_rank) = solver::pseudo_inverse(&m, 1e-9);
        prop_assume!(got_rank == rank); // a random factor product is almost surely of that rank
        let tol = 1e-9 * (1.0 + m.norm() * p.norm()).powi(2);
        prop_assert!((&m * &p * &m - &m).norm() <= tol);
        prop_assert!((&p * &m * &p - &p).norm() <= tol);
        let mp = &m * &p;
        let pm = &p * &m;
        prop_assert!((&mp - mp.transpose()).norm() <= tol);
        prop_assert!((&pm - pm.transpose()).norm() <= tol);
    }

    #[test]
    fn full_rank_factorization_reproduces_the_matrix(seed: u64, rows in 1usize..10, cols in 1usize..10, deficit in 0usize..3) {
        let mut rng = Rng::new(seed);
        let rank = rows.min(cols).saturating_sub(deficit).max(1);
        let m = low_rank(&mut rng, rows, cols, rank);
        let (t, u) = solver::full_rank_factorization(&m, 1e-9);
        prop_assert_eq!(t.shape(), (rows, rank));
        prop_assert_eq!(u.shape(), (rank, cols));
        prop_assert!((&t * &u - &m).norm() <= 1e-10 * m.norm());
        // U has orthonormal rows, T full column rank.
        prop_assert!((&u * u.transpose() - DMatrix::identity(rank, rank)).norm() <= 1e-10);
        prop_assert_eq!(solver::pseudo_inverse(&t, 1e-9).1, rank);
    }
}

#[test]
fn tolerance_is_relative_to_the_largest_singular_value() {
    // Singular values 1e6 and 1e-2: ratio 1e-8, kept at 1e-9, dropped at 1e-7, whatever
    // the overall scale.
    let m = DMatrix::from_diagonal(&DVector::from_row_slice(&[1e6, 1e-2]));
    for scale in [1.0, 1e-8, 1e8] {
        assert_eq!(solver::pseudo_inverse(&(&m * scale), 1e-9).1, 2);
        assert_eq!(solver::pseudo_inverse(&(&m * scale), 1e-7).1, 1);
    }
}

#[test]
fn zero_and_empty_matrices_have_rank_zero() {
    let (p, rank) = solver::pseudo_inverse(&DMatrix::zeros(2, 3), 1e-9);
    assert_eq!((p.shape(), rank), ((3, 2), 0));
    assert_relative_eq!(p.norm(), 0.0, epsilon = 1e-300);
    let (p, rank) = solver::pseudo_inverse(&DMatrix::zeros(0, 3), 1e-9);
    assert_eq!((p.shape(), rank), ((3, 0), 0));
    let (t, u) = solver::full_rank_factorization(&DMatrix::zeros(2, 3), 1e-9);
    assert_eq!((t.shape(), u.shape()), ((2, 0), (0, 3)));
}

#[test]
fn non_finite_input_shows_as_nan() {
    let m = DMatrix::from_row_slice(1, 2, &[1.0, f64::NAN]);
    let (p, rank) = solver::pseudo_inverse(&m, 1e-9);
    assert_eq!(rank, 0);
    assert!(p.iter().all(|x| x.is_nan()));
}

#[test]
fn fit_factored_rejects_rank_deficient_factors() {
    let t = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 2.0, 4.0]);
    let u = DMatrix::identity(2, 2);
    let d = DMatrix::identity(2, 2);
    let w = DVector::from_element(2, 1.0);
    assert_eq!(
        solver::fit_factored(&t, &u, &w, &d, 1e-9),
        Err(solver::Error::NotFullRank {
            what: "t",
            expected: 2
        })
    );
    assert_eq!(
        solver::fit_factored(&u, &t, &w, &d, 1e-9),
        Err(solver::Error::NotFullRank {
            what: "u",
            expected: 2
        })
    );
    assert!(matches!(
        solver::fit_factored(&u, &u, &DVector::from_element(3, 1.0), &d, 1e-9),
        Err(solver::Error::Dimension {
            what: "weights",
            ..
        })
    ));
}

#[test]
fn weights_rank_the_points_when_unrealizable() {
    // J_j = [1, 1] cannot meet D = diag(4, 2): a heavy weight on row 0 pulls k toward 4.
    let (t, u) = (
        DMatrix::from_element(1, 1, 1.0),
        DMatrix::from_row_slice(1, 2, &[1.0, 1.0]),
    );
    let d = DMatrix::from_diagonal(&DVector::from_row_slice(&[4.0, 2.0]));
    let even =
        solver::fit_factored(&t, &u, &DVector::from_row_slice(&[1.0, 1.0]), &d, 1e-9).unwrap();
    let heavy =
        solver::fit_factored(&t, &u, &DVector::from_row_slice(&[10.0, 1.0]), &d, 1e-9).unwrap();
    // Closed form: minimise w0^4 (4-k)^2 + 2 w0^2 w1^2 k^2 + w1^4 (2-k)^2.
    let closed = |w0: f64, w1: f64| {
        let (a, b, c) = (w0.powi(4), 2.0 * w0 * w0 * w1 * w1, w1.powi(4));
        (4.0 * a + 2.0 * c) / (a + b + c)
    };
    assert_relative_eq!(even[(0, 0)], closed(1.0, 1.0), epsilon = 1e-12);
    assert_relative_eq!(heavy[(0, 0)], closed(10.0, 1.0), epsilon = 1e-12);
    assert!(heavy[(0, 0)] > 3.9);
}
