//! `evaluate`: the true closed-chain compliance and the stability flags.

use testkit::arms::{self, Rng};

use approx::assert_relative_eq;
use nalgebra::{DMatrix, DVector};
use solver::{Options, Problem, Target};

/// One joint on one task axis, J_m = [1], optional object: the problem and its arms.
fn one_joint(object: Option<f64>) -> (Problem, arms::Arms) {
    let contact = Target::new(
        DMatrix::from_element(1, 1, 0.01),
        DVector::from_element(1, 1.0),
    )
    .unwrap();
    let k_o = object.map(|k| DMatrix::from_element(1, 1, k));
    let p = Problem::new(1, 1, &[contact], &[0], k_o.as_ref(), Options::default()).unwrap();
    let arms = arms::Arms {
        m: 1,
        l: 1,
        j0: DMatrix::from_row_slice(1, 2, &[1.0, 0.0]),
        j1: DMatrix::from_row_slice(1, 2, &[0.0, 1.0]),
        a: DMatrix::from_element(1, 1, 1.0),
        jm: DMatrix::from_element(1, 1, 1.0),
        point_rows: std::iter::once(0..1).collect(),
        contact_task_rows: vec![0],
    };
    (p, arms)
}

#[test]
fn object_can_hold_an_arm_that_alone_is_unstable() {
    // K_j = -50 with a 100 N/m object: K_theta = 50 (closed chain stable), K_j alone not.
    let (p, arms) = one_joint(Some(100.0));
    let e = solver::evaluate(&p, &arms.view(), &DMatrix::from_element(1, 1, -50.0)).unwrap();
    assert_relative_eq!(e.closed_chain_stiffness[(0, 0)], 50.0, epsilon = 1e-12);
    assert!(e.bounded && e.stable && !e.free_arm_stable);
    assert_relative_eq!(e.true_compliance.unwrap()[(0, 0)], 0.02, epsilon = 1e-15);
    assert_relative_eq!(e.compliance_error.unwrap(), 1.0, epsilon = 1e-12);
}

#[test]
fn zero_stiffness_without_object_is_unbounded() {
    let (p, arms) = one_joint(None);
    let e = solver::evaluate(&p, &arms.view(), &DMatrix::zeros(1, 1)).unwrap();
    assert!(!e.bounded && e.true_compliance.is_none() && e.compliance_error.is_none());
    // Zero is positive semidefinite.
    assert!(e.stable && e.free_arm_stable);
}

#[test]
fn negative_closed_chain_is_unstable() {
    let (p, arms) = one_joint(Some(100.0));
    let e = solver::evaluate(&p, &arms.view(), &DMatrix::from_element(1, 1, -150.0)).unwrap();
    assert!(e.bounded && !e.stable && !e.free_arm_stable);
}

#[test]
fn unsymmetric_stiffness_takes_the_general_path() {
    // C_true = A K_theta^-1 A^T for an invertible, unsymmetric K_theta.
    let mut rng = Rng::new(3);
    let arms = arms::random_planar(&mut rng, 6, 1, false);
    let targets = arms::random_targets(&mut rng, &arms, true);
    let p = arms::problem(&arms, &targets);
    let kj = DMatrix::from_fn(
        6,
        6,
        |i, j| if i == j { 50.0 } else { rng.uniform(-5.0, 5.0) },
    );
    let e = solver::evaluate(&p, &arms.view(), &kj).unwrap();
    let k_theta = &kj + arms.jm.transpose() * p.object_stiffness().unwrap() * &arms.jm;
    assert_relative_eq!(e.closed_chain_stiffness, k_theta, epsilon = 1e-9);
    let expected = &arms.a * k_theta.clone().try_inverse().unwrap() * arms.a.transpose();
    assert!(e.bounded);
    assert_relative_eq!(
        e.true_compliance.unwrap(),
        expected,
        epsilon = 1e-12,
        max_relative = 1e-9
    );
    let sym_min = ((&k_theta + k_theta.transpose()) * 0.5)
        .symmetric_eigen()
        .eigenvalues
        .min();
    assert_eq!(e.stable, sym_min >= 0.0);
}

/// Calls `check(what, m, solution, dense)` for every method on random planar and spatial
/// arms, with and without an object: `solution` from `solve()`, which decomposes `K_j` and
/// `K_theta` through their low-rank forms when m is large, and `dense`, `evaluate()` of its
/// `K_j` on the dense route. The sizes cover both routes.
fn each_solution(
    seed: u64,
    mut check: impl FnMut(&str, usize, &solver::Solution, &solver::Evaluation),
) {
    let mut rng = Rng::new(seed);
    for (spatial, m, extra) in [(true, 9, 1), (false, 20, 2), (true, 30, 1), (false, 6, 0)] {
        let arms = if spatial {
            arms::random_spatial(&mut rng, m, extra, true)
        } else {
            arms::random_planar(&mut rng, m, extra, true)
        };
        for object in [true, false] {
            let targets = arms::random_targets(&mut rng, &arms, object);
            let p = arms::problem(&arms, &targets);
            for method in solver::Method::ALL {
                let s = solver::solve(&p, &arms.view(), method).unwrap();
                let e = solver::evaluate(&p, &arms.view(), &s.joint_stiffness).unwrap();
                check(&format!("{method} m={m} object={object}"), m, &s, &e);
            }
        }
    }
}

#[test]
fn solve_evaluates_its_own_result() {
    // The low-rank and the dense routes must agree.
    each_solution(5, |what, _, s, e| {
        assert_eq!(e.bounded, s.evaluation.bounded, "{what}");
        assert_eq!(e.stable, s.evaluation.stable, "{what}");
        assert_eq!(e.free_arm_stable, s.evaluation.free_arm_stable, "{what}");
        assert_relative_eq!(
            e.closed_chain_stiffness,
            s.evaluation.closed_chain_stiffness,
            epsilon = 1e-9 * s.evaluation.closed_chain_stiffness.norm()
        );
        if let (Some(a), Some(b)) = (&e.true_compliance, &s.evaluation.true_compliance) {
            assert_relative_eq!(a, b, epsilon = 1e-7 * b.norm());
        }
        // C_j = K_j^+ (31): Penrose identities K C K = K, C K C = C.
        let k = &s.joint_stiffness;
        let c = &s.joint_compliance;
        assert_relative_eq!(k * c * k, k.clone(), epsilon = 1e-7 * k.norm());
        assert_relative_eq!(c * k * c, c.clone(), epsilon = 1e-7 * c.norm().max(1e-300));
    });
}

/// The smallest eigenvalue of `sym(k)` by nalgebra's symmetric QR (independent of the
/// solver's Jacobi sweeps).
fn nalgebra_min_eigenvalue(k: &DMatrix<f64>) -> f64 {
    ((k + k.transpose()) * 0.5)
        .symmetric_eigen()
        .eigenvalues
        .min()
}

#[test]
fn the_smallest_eigenvalue_is_reported_when_the_stability_test_computed_it() {
    // One joint: K_theta = -50 is not positive definite, so the test decomposed it.
    let (p, arms) = one_joint(Some(100.0));
    let e = solver::evaluate(&p, &arms.view(), &DMatrix::from_element(1, 1, -150.0)).unwrap();
    assert_relative_eq!(
        e.min_eigenvalue.unwrap(),
        -50.0,
        max_relative = 4.0 * f64::EPSILON
    );
    // K_theta = 50: certified positive definite by its Cholesky factor, no eigenvalue.
    let e = solver::evaluate(&p, &arms.view(), &DMatrix::from_element(1, 1, -50.0)).unwrap();
    assert_eq!(e.min_eigenvalue, None);

    // Random arms, every method; dense (evaluate) and low-rank (solve, large m) routes.
    let mut reported = 0;
    each_solution(11, |what, m, s, dense| {
        for (route, e) in [("solve", &s.evaluation), ("evaluate", dense)] {
            let what = format!("{what} {route}");
            let k = &e.closed_chain_stiffness;
            let Some(min) = e.min_eigenvalue else {
                // None only when K_theta was certified positive definite.
                let expected = nalgebra_min_eigenvalue(k);
                assert!(expected > 0.0, "{what}: none reported, yet {expected:e}");
                continue;
            };
            reported += 1;
            // Both eigensolvers are backward stable, each within about m eps ||K||_F of
            // the exact eigenvalue (Weyl). solve() decomposes K_theta from its factors
            // P X P^T + J^T K_o J, which agree with the assembled matrix to 1e-9 ||K||
            // (solve_evaluates_its_own_result), and eigenvalues move by at most as much as
            // the matrix does (Weyl).
            let route_error = if route == "solve" { 1e-9 } else { 0.0 };
            let bound = (8.0 * m as f64 * f64::EPSILON + route_error) * k.norm();
            let expected = nalgebra_min_eigenvalue(k);
            assert!(
                (min - expected).abs() <= bound,
                "{what}: {min:e} against nalgebra's {expected:e} (bound {bound:e})"
            );
            assert_eq!(e.stable, dense.stable, "{what}");
        }
    });
    // The case of interest (indefinite or singular K_theta) occurs among the random
    // targets: otherwise the comparison above tested nothing.
    assert!(
        reported > 4,
        "only {reported} evaluations reported an eigenvalue"
    );
}
