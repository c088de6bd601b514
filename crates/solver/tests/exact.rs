//! The exact closed-chain variant (METHOD.md sec. 5).

use testkit::arms::{self, Rng};

use nalgebra::DMatrix;
use proptest::prelude::*;
use solver::{Options, Workspace};

/// Condition number of `A` (inf when rank deficient).
fn condition(a: &DMatrix<f64>) -> f64 {
    let sv = a.clone().svd(false, false).singular_values;
    sv.max() / sv.min()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn full_row_rank_a_gives_the_target_exactly(
        seed: u64, spatial: bool, extra in 0usize..=2, object: bool, subsets: bool,
    ) {
        let mut rng = Rng::new(seed);
        let n = if spatial { 6 * (extra + 1) + 1 } else { 3 * (extra + 1) + 2 };
        let arms = if spatial {
            arms::random_spatial(&mut rng, n, extra, subsets)
        } else {
            arms::random_planar(&mut rng, n, extra, subsets)
        };
        // Full row rank, not near-singular (the 1e-9 needs a sane conditioning).
        prop_assume!(arms.a.nrows() <= arms.m && condition(&arms.a.transpose()) < 1e3);
        let targets = arms::random_targets(&mut rng, &arms, object);
        let p = arms::problem(&arms, &targets);
        let s = solver::exact(&p, &arms.view(), &mut Workspace::new()).unwrap();
        prop_assert!(s.realizable);
        prop_assert_eq!(s.rank, arms.r());
        let e = &s.evaluation;
        prop_assert!(e.bounded && e.stable);
        prop_assert!(e.compliance_error.unwrap() <= 1e-9, "error {:?}", e.compliance_error);
        // K_theta is positive definite: the self-motion got a positive stiffness.
        let min_eig = e.closed_chain_stiffness.clone().symmetric_eigen().eigenvalues.min();
        prop_assert!(min_eig > 0.0);
    }

    #[test]
    fn null_space_gets_the_asked_stiffness(seed: u64, k_null in 1.0f64..1e4) {
        let mut rng = Rng::new(seed);
        let arms = arms::random_planar(&mut rng, 8, 1, false);
        let targets = arms::random_targets(&mut rng, &arms, true);
        let options = Options { null_space_stiffness: Some(k_null), ..Options::default() };
        let p = arms::problem_with(&arms, &targets, options);
        let s = solver::exact(&p, &arms.view(), &mut Workspace::new()).unwrap();
        let (a_pinv, _) = solver::pseudo_inverse(&arms.a, 1e-9);
        let null = DMatrix::identity(8, 8) - &a_pinv * &arms.a;
        let k_theta = &s.evaluation.closed_chain_stiffness;
        // P K_theta P = k_null P, and no coupling between null space and row space.
        let restricted = &null * k_theta * &null;
        prop_assert!((&restricted - &null * k_null).norm() <= 1e-8 * k_null * 8.0);
        let coupling = (DMatrix::identity(8, 8) - &null) * k_theta * &null;
        prop_assert!(coupling.norm() <= 1e-8 * k_theta.norm());
    }
}

#[test]
fn default_null_space_stiffness_is_mean_diag_of_a_t_k_star_a() {
    // DESIGN.md "Conventions": mean(diag(A^T K* A)) unless the option says otherwise.
    let mut rng = Rng::new(11);
    let arms = arms::random_planar(&mut rng, 8, 1, false);
    let targets = arms::random_targets(&mut rng, &arms, true);
    let p = arms::problem(&arms, &targets);
    let s = solver::exact(&p, &arms.view(), &mut Workspace::new()).unwrap();
    let k_null = (arms.a.transpose() * &s.target_stiffness * &arms.a).trace() / 8.0;
    let (a_pinv, _) = solver::pseudo_inverse(&arms.a, 1e-9);
    let null = DMatrix::identity(8, 8) - &a_pinv * &arms.a;
    let restricted = &null * &s.evaluation.closed_chain_stiffness * &null;
    approx::assert_relative_eq!(restricted, &null * k_null, epsilon = 1e-8 * k_null);
}
