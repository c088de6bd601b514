//! The shared Cholesky, symmetry test and input checks, on seeded random inputs.

use nalgebra::{DMatrix, DVector};
use numeric::{
    InputError, check_finite, check_square, check_vector, cholesky_in_place,
    cholesky_solve_in_place, is_symmetric,
};
use testkit::{Counting, SplitMix64, allocations};

#[global_allocator]
static ALLOCATOR: Counting = Counting;

fn random(rng: &mut SplitMix64, rows: usize, cols: usize) -> DMatrix<f64> {
    DMatrix::from_fn(rows, cols, |_, _| rng.uniform(-1.0, 1.0))
}

/// `B B^T + shift I`: symmetric positive definite with smallest eigenvalue >= `shift`.
fn spd(rng: &mut SplitMix64, n: usize, shift: f64) -> DMatrix<f64> {
    let b = random(rng, n, n);
    &b * b.transpose() + DMatrix::identity(n, n) * shift
}

/// Backward-error bound of a Cholesky (Higham, Accuracy and Stability, thm. 10.3):
/// `|A - L L^T| <= γ_{n+1} |L| |L^T|` entrywise, `γ_k = k u / (1 - k u)`; with
/// `|L| |L^T|`'s entries at most `|A|_max · n` (each |l_ik| <= sqrt(a_ii)) the test uses
/// `(n+1)·n·eps·|A|_max`, rounded up by a factor 2.
fn factor_bound(a: &DMatrix<f64>) -> f64 {
    let n = a.nrows() as f64;
    2.0 * (n + 1.0) * n * f64::EPSILON * a.amax()
}

#[test]
fn the_factor_reproduces_the_matrix_and_its_upper_triangle_is_zero() {
    let mut rng = SplitMix64::new(14);
    for n in [1, 2, 3, 6, 7, 13, 30] {
        let a = spd(&mut rng, n, 0.1);
        let mut l = a.clone();
        cholesky_in_place(&mut l, 0.0).expect("B B^T + 0.1 I is positive definite");
        for j in 0..n {
            for i in 0..j {
                assert_eq!(l[(i, j)], 0.0, "upper triangle ({i}, {j}) at n = {n}");
            }
            assert!(l[(j, j)] > 0.0);
        }
        let err = (&l * l.transpose() - &a).amax();
        assert!(err <= factor_bound(&a), "n = {n}: |L L^T - A| = {err:e}");
    }
}

#[test]
fn the_solve_inverts_several_columns_and_one_vector() {
    let mut rng = SplitMix64::new(41);
    for n in [1, 4, 9, 21] {
        // Smallest eigenvalue >= 0.5 and largest <= n + 0.5 (|B|_2 <= n for entries in
        // [-1, 1]): cond(A) <= 2 n² + 1, so the forward error of the solve is at most
        // cond(A) times its backward error (a few n eps); 1e-10 leaves room at n = 21
        // (cond <= 883, 883 · 21 · 2.2e-16 = 4e-12).
        let a = spd(&mut rng, n, 0.5);
        let mut l = a.clone();
        cholesky_in_place(&mut l, 0.0).unwrap();
        let x = random(&mut rng, n, 3);
        let mut b = &a * &x;
        cholesky_solve_in_place(&l, b.as_mut_slice());
        assert!((&b - &x).amax() <= 1e-10, "n = {n}: {:e}", (&b - &x).amax());
        let v = DVector::from_fn(n, |_, _| rng.uniform(-1.0, 1.0));
        let mut w = &a * &v;
        cholesky_solve_in_place(&l, w.as_mut_slice());
        assert!((&w - &v).amax() <= 1e-10);
    }
}

#[test]
fn factor_and_solve_allocate_nothing() {
    let mut rng = SplitMix64::new(7);
    let a = spd(&mut rng, 12, 0.3);
    let mut l = a.clone();
    let mut b = random(&mut rng, 12, 2);
    let n = allocations(|| {
        cholesky_in_place(&mut l, 0.0).unwrap();
        cholesky_solve_in_place(&l, b.as_mut_slice());
    });
    assert_eq!(n, 0);
}

#[test]
fn the_first_pivot_at_or_below_the_tolerance_is_reported_with_its_value() {
    // diag(4, 1, -2, 9): the leading minors are positive up to column 1; column 2's pivot
    // is exactly -2 (nothing above it to subtract).
    let a = DMatrix::from_diagonal(&DVector::from_row_slice(&[4.0, 1.0, -2.0, 9.0]));
    let mut l = a.clone();
    assert_eq!(cholesky_in_place(&mut l, 0.0), Err(2));
    assert_eq!(l[(2, 2)], -2.0);
    assert_eq!(l[(0, 0)], 2.0);
    // A tolerance above a positive pivot refuses it: the pivot of column 1 is 1.
    let mut l = a.clone();
    assert_eq!(cholesky_in_place(&mut l, 1.0), Err(1));
    assert_eq!(l[(1, 1)], 1.0);
    // A rank-one 3 × 3 matrix v v^T: the second pivot is a rounding residue of
    // v_1² - (v_0 v_1)² / v_0², at most a few eps · v_1², so a tolerance of 1e-12 · |A|
    // refuses it and never the first pivot.
    let v = DVector::from_row_slice(&[0.3, -1.7, 2.2]);
    let a = &v * v.transpose();
    let mut l = a.clone();
    assert_eq!(cholesky_in_place(&mut l, 1e-12 * a.amax()), Err(1));
    // NaN and infinite pivots are refused too.
    for bad in [f64::NAN, f64::INFINITY] {
        let mut l = DMatrix::from_diagonal(&DVector::from_row_slice(&[1.0, bad]));
        assert_eq!(cholesky_in_place(&mut l, 0.0), Err(1));
    }
}

#[test]
fn symmetry_is_relative_to_the_largest_entry() {
    let mut rng = SplitMix64::new(3);
    let a = spd(&mut rng, 5, 0.0) * 1e6;
    // (A + A^T) / 2 is symmetric to the bit (a sum commutes exactly).
    let a = (&a + a.transpose()) * 0.5;
    assert!(is_symmetric(&a, 0.0));
    let mut b = a.clone();
    // A skew of 1e-10 · |A|_max passes a tolerance of 2e-10 and fails one of 5e-11.
    b[(3, 1)] += 1e-10 * a.amax();
    assert!(is_symmetric(&b, 2e-10));
    assert!(!is_symmetric(&b, 5e-11));
    assert!(!is_symmetric(&DMatrix::zeros(2, 3), 1.0), "not square");
    let mut nan = a.clone();
    nan[(0, 4)] = f64::NAN;
    assert!(!is_symmetric(&nan, 1.0));
    // On the diagonal too, although the test compares only the off-diagonal pairs.
    let mut nan = a.clone();
    nan[(2, 2)] = f64::NAN;
    assert!(!is_symmetric(&nan, 1.0));
}

#[test]
fn input_checks_name_the_input_and_the_first_bad_entry() {
    assert_eq!(check_vector("q", &[0.0, 1.0], 2), Ok(()));
    let e = check_vector("q", &[0.0; 6], 7).unwrap_err();
    assert_eq!(
        e,
        InputError::Dimension {
            what: "q",
            expected: 7,
            got: 6
        }
    );
    assert_eq!(e.to_string(), "q: expected size 7, got 6");
    let e = check_vector("tau", &[0.0, f64::NAN, f64::INFINITY], 3).unwrap_err();
    assert_eq!(
        e,
        InputError::NonFinite {
            what: "tau",
            index: 1
        }
    );
    assert_eq!(e.to_string(), "tau[1] is not finite");
    assert_eq!(
        check_finite("f", &[1.0, -f64::INFINITY]),
        Err(InputError::NonFinite {
            what: "f",
            index: 1
        })
    );
    let m = DMatrix::from_row_slice(2, 3, &[0.0; 6]);
    assert_eq!(
        check_square("k", &m, 2),
        Err(InputError::Dimension {
            what: "k",
            expected: 2,
            got: 3
        })
    );
    let mut k = DMatrix::<f64>::identity(2, 2);
    k[(0, 1)] = f64::NAN;
    // Column-major: (0, 1) is entry 2.
    assert_eq!(
        check_square("k", &k, 2),
        Err(InputError::NonFinite {
            what: "k",
            index: 2
        })
    );
}
