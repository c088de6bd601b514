//! The free-end multi-point variant (`J_j = A^+`).

use testkit::arms::{self, Rng};

use proptest::prelude::*;
use solver::Workspace;

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn full_row_rank_a_gives_salisbury_over_all_points(seed: u64, spatial: bool, extra in 0usize..=1) {
        // A^+ = V S^-1 U^T of full column rank r, so K_j = (A^+)^{T+} K* (A^+)^+ = A^T K* A.
        let mut rng = Rng::new(seed);
        let n = if spatial { 6 * (extra + 1) + 1 } else { 3 * (extra + 1) + 2 };
        let arms = if spatial {
            arms::random_spatial(&mut rng, n, extra, true)
        } else {
            arms::random_planar(&mut rng, n, extra, true)
        };
        prop_assume!(solver::pseudo_inverse(&arms.a, 1e-6).1 == arms.r() && arms::well_conditioned(&arms));
        let targets = arms::random_targets(&mut rng, &arms, false);
        let p = arms::problem(&arms, &targets);
        let s = solver::free_end(&p, &arms.view(), &mut Workspace::new()).unwrap();
        prop_assert!(s.realizable);
        let expected = arms.a.transpose() * &s.target_stiffness * &arms.a;
        prop_assert!((&s.joint_stiffness - &expected).norm() <= 1e-7 * expected.norm());
        // Model K = A^{+T} K_j A^+ = K*.
        prop_assert!((&s.model_stiffness - &s.target_stiffness).norm() <= 1e-7 * s.target_stiffness.norm());
    }

    #[test]
    fn rank_is_that_of_a(seed: u64, extra in 0usize..=2) {
        let mut rng = Rng::new(seed);
        let n = rng.index(3, 10);
        let arms = arms::random_planar(&mut rng, n, extra, true);
        let targets = arms::random_targets(&mut rng, &arms, true);
        let p = arms::problem(&arms, &targets);
        let s = solver::free_end(&p, &arms.view(), &mut Workspace::new()).unwrap();
        prop_assert_eq!(s.rank, solver::pseudo_inverse(&arms.a, 1e-9).1);
        prop_assert_eq!(s.realizable, s.rank == arms.r());
        // The free end's own model, even with an object: K = A^{+T} K_j A^+, no object term.
        let a_pinv = solver::pseudo_inverse(&arms.a, 1e-9).0;
        let model = a_pinv.transpose() * &s.joint_stiffness * &a_pinv;
        // The solver forms the model from its own factors of A, this test from an SVD: two
        // roundings of the same product differ by up to ~eps |A^+|^2 |K_j| <= eps kappa^2 |K|,
        // kappa = sigma_max / sigma_min over the singular values kept at the rank (CI stop 20
        // found kappa = 6e4, a relative difference of 4.5e-9 against eps kappa^2 = 7.8e-7).
        let sv = arms.a.clone().svd(false, false).singular_values;
        let kappa = sv[0] / sv[s.rank.max(1) - 1];
        let bound = 64.0 * f64::EPSILON * kappa * kappa;
        prop_assert!((&s.model_stiffness - &model).norm() <= bound * model.norm().max(1.0));
    }
}
