//! A reserved `Workspace` solves, bounds and evaluates without touching the heap, for every
//! method, at every row count up to its capacity and in any order of sizes (a control loop
//! whose obstacle points come and go). A counting global allocator (per thread, so
//! parallel tests do not interfere) checks it.

use testkit::arms::{self, Arms, Rng};

use solver::{Method, Problem, Workspace};
use testkit::allocations;

#[global_allocator]
static GLOBAL: testkit::Counting = testkit::Counting;

#[test]
fn a_reserved_workspace_never_allocates() {
    let mut rng = Rng::new(17);
    for (spatial, m) in [(true, 7), (false, 8), (true, 20)] {
        // 0..=3 extra points: r changes from case to case, as when obstacle points come and
        // go; with and without an object; point subsets exercise the rank-deficient routes.
        let cases: Vec<(Arms, Problem)> = (0..8)
            .map(|i| {
                let extra = [0, 2, 1, 3, 0, 1, 3, 2][i];
                let arms = if spatial {
                    arms::random_spatial(&mut rng, m, extra, i % 3 == 0)
                } else {
                    arms::random_planar(&mut rng, m, extra, i % 3 == 0)
                };
                let targets = arms::random_targets(&mut rng, &arms, i % 2 == 0);
                let p = arms::problem(&arms, &targets);
                (arms, p)
            })
            .collect();
        let l = if spatial { 6 } else { 3 };
        let rows = cases.iter().map(|(a, _)| a.r()).max().unwrap();
        let mut ws = Workspace::with_capacity(m, l, rows);
        for method in Method::ALL {
            let mut kj = nalgebra::DMatrix::zeros(m, m);
            let n = allocations(|| {
                for (arms, p) in &cases {
                    let view = arms.view();
                    let fit = solver::joint_stiffness_with(p, &view, method, &mut ws).unwrap();
                    kj.copy_from(fit.joint_stiffness);
                    solver::bounded_with(p, &view, &kj, &mut ws).unwrap();
                    solver::evaluate_with(p, &view, &kj, &mut ws).unwrap();
                }
            });
            assert_eq!(n, 0, "{method}, m = {m}");
        }
    }
}

#[test]
fn the_counter_counts() {
    let n = allocations(|| {
        std::hint::black_box(vec![1.0f64; 8]);
    });
    assert!(n >= 1);
}
