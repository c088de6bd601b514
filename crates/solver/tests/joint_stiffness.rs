//! `joint_stiffness_with` (the control-loop entry) and the `Workspace` it shares with
//! `solve_with`: the same `K_j` as the full solve, whatever the workspace held before.

mod common;

use common::Rng;
use nalgebra::DMatrix;
use proptest::prelude::*;
use solver::{Error, Method, Problem, Workspace};

fn random_problem(rng: &mut Rng, spatial: bool, n: usize, extra: usize, object: bool) -> Problem {
    let arms = if spatial {
        common::random_spatial(rng, n, extra, true)
    } else {
        common::random_planar(rng, n, extra, true)
    };
    let targets = common::random_targets(rng, &arms, object);
    common::problem(&arms, &targets)
}

/// Bitwise equality: both routes run the same arithmetic on the same inputs.
fn same_bits(a: &DMatrix<f64>, b: &DMatrix<f64>) -> bool {
    a.shape() == b.shape()
        && a.iter()
            .zip(b.iter())
            .all(|(x, y)| x.to_bits() == y.to_bits())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn equals_the_full_solve(seed: u64, spatial: bool, extra in 0usize..=2, object: bool) {
        let mut rng = Rng::new(seed);
        let n = rng.index(if spatial { 6 } else { 3 }, 12);
        let p = random_problem(&mut rng, spatial, n, extra, object);
        // One workspace for everything, reused across methods and routes.
        let mut ws = Workspace::new();
        for method in Method::ALL {
            let full = solver::solve(&p, method);
            let shared = solver::solve_with(&p, method, &mut ws);
            let kj = solver::joint_stiffness_with(&p, method, &mut ws).cloned();
            match (full, shared, kj) {
                (Ok(full), Ok(shared), Ok(kj)) => {
                    prop_assert!(same_bits(&kj, &full.joint_stiffness), "{method}: {kj} vs {}", full.joint_stiffness);
                    prop_assert!(same_bits(&shared.joint_stiffness, &full.joint_stiffness), "{method}");
                    prop_assert_eq!(&shared, &full);
                }
                // A decomposition that does not converge must fail on both routes alike.
                (Err(a), Err(b), Err(c)) => {
                    prop_assert_eq!(&a, &b);
                    prop_assert_eq!(&a, &c);
                }
                (a, b, c) => prop_assert!(false, "{method}: {a:?} / {b:?} / {c:?}"),
            }
        }
    }

    #[test]
    fn a_reused_workspace_does_not_leak_between_problems(seed: u64, spatial: bool) {
        // Same sizes, different targets and object: the cached K* must not be reused.
        let mut rng = Rng::new(seed);
        let n = rng.index(if spatial { 6 } else { 3 }, 10);
        let arms = if spatial {
            common::random_spatial(&mut rng, n, 1, true)
        } else {
            common::random_planar(&mut rng, n, 1, true)
        };
        let first = common::problem(&arms, &common::random_targets(&mut rng, &arms, true));
        let second = common::problem(&arms, &common::random_targets(&mut rng, &arms, true));
        let mut ws = Workspace::new();
        for p in [&first, &second, &first] {
            for method in Method::ALL {
                let fresh = solver::solve(p, method).unwrap();
                let kj = solver::joint_stiffness_with(p, method, &mut ws).unwrap();
                prop_assert!(same_bits(kj, &fresh.joint_stiffness), "{method}");
                let reused = solver::solve_with(p, method, &mut ws).unwrap();
                prop_assert_eq!(&reused, &fresh);
            }
        }
    }
}

#[test]
fn an_edit_after_a_cached_solve_is_still_caught() {
    let mut rng = Rng::new(3);
    let p = random_problem(&mut rng, false, 6, 1, true);
    let mut ws = Workspace::new();
    solver::joint_stiffness_with(&p, Method::Paper, &mut ws).unwrap();
    // C* no longer positive definite in the contact block, K_o no longer semidefinite,
    // a NaN in J_1, a zero weight: each caught by the same workspace, then the valid
    // problem still solves.
    let r = p.target_rows();
    let contact = p.contact_rows.clone();
    let mut bad_c = p.clone();
    bad_c.target_compliance[(r - 1, r - 1)] = -1.0;
    let mut bad_k = p.clone();
    let l = p.task_dim();
    bad_k.object_stiffness = Some(-DMatrix::identity(l, l));
    let mut bad_j = p.clone();
    bad_j.j1[(0, 0)] = f64::NAN;
    let mut bad_w = p.clone();
    bad_w.weights[0] = 0.0;
    for method in Method::ALL {
        let e = solver::joint_stiffness_with(&bad_c, method, &mut ws).unwrap_err();
        assert!(
            matches!(e, Error::NotSymmetricPositiveDefinite { what: "target_compliance", ref rows } if rows.end == contact.end),
            "{e:?}"
        );
        assert_eq!(
            solver::solve_with(&bad_k, method, &mut ws).unwrap_err(),
            Error::NotSymmetricPositiveSemidefinite {
                what: "object_stiffness",
                rows: 0..l
            }
        );
        assert_eq!(
            solver::joint_stiffness_with(&bad_j, method, &mut ws).unwrap_err(),
            Error::NonFinite { what: "j1" }
        );
        assert_eq!(
            solver::joint_stiffness_with(&bad_w, method, &mut ws).unwrap_err(),
            Error::SingularWeight { index: 0 }
        );
        let kj = solver::joint_stiffness_with(&p, method, &mut ws)
            .unwrap()
            .clone();
        assert!(same_bits(
            &kj,
            &solver::solve(&p, method).unwrap().joint_stiffness
        ));
    }
}
