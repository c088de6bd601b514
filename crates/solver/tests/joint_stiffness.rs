//! `joint_stiffness_with` (the control-loop entry) and the `Workspace` it shares with
//! `solve_with`: the same `K_j` as the full solve, whatever the workspace held before.

use testkit::arms::{self, Arms, Rng};

use nalgebra::DMatrix;
use proptest::prelude::*;
use solver::{Error, Method, Problem, Workspace};

fn random_problem(
    rng: &mut Rng,
    spatial: bool,
    n: usize,
    extra: usize,
    object: bool,
) -> (Arms, Problem) {
    let arms = if spatial {
        arms::random_spatial(rng, n, extra, true)
    } else {
        arms::random_planar(rng, n, extra, true)
    };
    let targets = arms::random_targets(rng, &arms, object);
    let p = arms::problem(&arms, &targets);
    (arms, p)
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
        let (arms, p) = random_problem(&mut rng, spatial, n, extra, object);
        let arms = arms.view();
        // One workspace for everything, reused across methods and routes.
        let mut ws = Workspace::new();
        for method in Method::ALL {
            let full = solver::solve(&p, &arms, method);
            let shared = solver::solve_with(&p, &arms, method, &mut ws);
            let fit = solver::joint_stiffness_with(&p, &arms, method, &mut ws)
                .map(|f| (f.joint_stiffness.clone(), f.rank, f.realizable));
            match (full, shared, fit) {
                (Ok(full), Ok(shared), Ok((kj, rank, realizable))) => {
                    prop_assert!(same_bits(&kj, &full.joint_stiffness), "{method}: {kj} vs {}", full.joint_stiffness);
                    prop_assert_eq!((rank, realizable), (full.rank, full.realizable));
                    prop_assert!(same_bits(&shared.joint_stiffness, &full.joint_stiffness), "{method}");
                    prop_assert_eq!(&shared, &full);
                    // The tick's boundedness test and the full evaluation after it agree
                    // with the solve's own evaluation.
                    let bounded = solver::bounded_with(&p, &arms, &kj, &mut ws).unwrap();
                    prop_assert_eq!(bounded, full.evaluation.bounded, "{}", method);
                    let e = solver::evaluate_with(&p, &arms, &kj, &mut ws).unwrap();
                    prop_assert_eq!(e, &full.evaluation, "{}", method);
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
        // Same sizes, different targets and object, then other sizes: nothing carries over.
        let mut rng = Rng::new(seed);
        let n = rng.index(if spatial { 6 } else { 3 }, 10);
        let arms = if spatial {
            arms::random_spatial(&mut rng, n, 1, true)
        } else {
            arms::random_planar(&mut rng, n, 1, true)
        };
        let first = arms::problem(&arms, &arms::random_targets(&mut rng, &arms, true));
        let second = arms::problem(&arms, &arms::random_targets(&mut rng, &arms, true));
        let (small_arms, small) = random_problem(&mut rng, spatial, n, 0, false);
        let mut ws = Workspace::new();
        for (a, p) in [(&arms, &first), (&arms, &second), (&small_arms, &small), (&arms, &first)] {
            for method in Method::ALL {
                let fresh = solver::solve(p, &a.view(), method).unwrap();
                let kj = solver::joint_stiffness_with(p, &a.view(), method, &mut ws).unwrap();
                prop_assert!(same_bits(kj.joint_stiffness, &fresh.joint_stiffness), "{method}");
                let reused = solver::solve_with(p, &a.view(), method, &mut ws).unwrap();
                prop_assert_eq!(&reused, &fresh);
            }
        }
    }
}

#[test]
fn bad_arms_after_a_solve_are_caught_and_leave_the_workspace_sound() {
    let mut rng = Rng::new(3);
    let (arms, p) = random_problem(&mut rng, false, 6, 1, true);
    let mut ws = Workspace::new();
    solver::joint_stiffness_with(&p, &arms.view(), Method::Paper, &mut ws).unwrap();
    let mut nan = arms.clone();
    nan.j1[(0, 0)] = f64::NAN;
    let mut short = arms.clone();
    short.a = short.a.clone().remove_row(0);
    for method in Method::ALL {
        assert_eq!(
            solver::joint_stiffness_with(&p, &nan.view(), method, &mut ws).unwrap_err(),
            Error::NonFinite { what: "j1" }
        );
        assert!(matches!(
            solver::solve_with(&p, &short.view(), method, &mut ws).unwrap_err(),
            Error::Dimension { what: "a", .. }
        ));
        let kj = solver::joint_stiffness_with(&p, &arms.view(), method, &mut ws)
            .unwrap()
            .joint_stiffness
            .clone();
        assert!(same_bits(
            &kj,
            &solver::solve(&p, &arms.view(), method)
                .unwrap()
                .joint_stiffness
        ));
    }
}

#[test]
fn a_reserved_workspace_keeps_its_storage() {
    // Workspace::with_capacity sizes every buffer for the largest problem: solving
    // problems of several sizes below it never moves K_j's storage (an allocation would).
    let mut rng = Rng::new(9);
    let cases: Vec<(Arms, Problem)> = (0..4)
        .map(|extra| random_problem(&mut rng, true, 9, extra % 3, extra % 2 == 0))
        .collect();
    let rows = cases.iter().map(|(a, _)| a.r()).max().unwrap();
    let mut ws = Workspace::with_capacity(9, 6, rows);
    let mut pointer = None;
    for (arms, p) in &cases {
        for method in Method::ALL {
            let fit = solver::joint_stiffness_with(p, &arms.view(), method, &mut ws).unwrap();
            let now = fit.joint_stiffness.as_ptr();
            assert_eq!(*pointer.get_or_insert(now), now, "{method}");
        }
    }
}
