//! criterion benchmarks of `solver::solve` (solution + closed-chain evaluation) on
//! synthetic virtual arms of random planar and spatial chains (the solver's test helper,
//! METHOD.md sec. 2), ids `solve_<method>/<space>_m<joints>_p<points>`, and of the
//! control-loop entry `solver::joint_stiffness_with` (`K_j` only, no evaluation), ids
//! `joint_stiffness_<method>/<space>_m<joints>_p<points>`.
//!
//! Each id cycles through a few problems generated from a fixed seed; problem generation and
//! the `Workspace` stay outside the timed closure.

use testkit::arms::{self, Rng};

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use solver::{Method, Problem, Workspace};

/// Problems per id, cycled.
const SET: usize = 8;

/// `SET` virtual arms of random chains with `points - 1` virtual end-points on
/// intermediate links plus the contact, each with its own random targets; with
/// `fixed_targets` all share the first one's problem (a control loop: only the Jacobians
/// change between steps).
fn problems(
    spatial: bool,
    m: usize,
    points: usize,
    fixed_targets: bool,
) -> Vec<(arms::Arms, Problem)> {
    let mut rng = Rng::new(0x5EED ^ (m as u64) << 8 ^ points as u64 ^ (spatial as u64) << 20);
    let mut set: Vec<(arms::Arms, Problem)> = (0..SET)
        .map(|_| {
            let arms = if spatial {
                arms::random_spatial(&mut rng, m, points - 1, false)
            } else {
                arms::random_planar(&mut rng, m, points - 1, false)
            };
            let targets = arms::random_targets(&mut rng, &arms, true);
            let problem = arms::problem(&arms, &targets);
            (arms, problem)
        })
        .collect();
    if fixed_targets {
        let first = set[0].1.clone();
        for (_, p) in &mut set {
            *p = first.clone();
        }
    }
    set
}

fn bench_joint_stiffness(
    c: &mut Criterion,
    method: Method,
    spatial: bool,
    m: usize,
    points: usize,
    fixed_targets: bool,
) {
    let set = problems(spatial, m, points, fixed_targets);
    let suffix = if fixed_targets { "_fixed_targets" } else { "" };
    let l = if spatial { 6 } else { 3 };
    let mut ws = Workspace::with_capacity(m, l, l * points);
    let mut i = 0;
    let space = if spatial { "spatial" } else { "planar" };
    let id = format!(
        "joint_stiffness_{}/{space}_m{m}_p{points}{suffix}",
        method.name().replace('-', "_")
    );
    c.bench_function(&id, |b| {
        b.iter(|| {
            i = (i + 1) % SET;
            let (arms, problem) = black_box(&set[i]);
            black_box(
                solver::joint_stiffness_with(problem, &arms.view(), method, &mut ws)
                    .unwrap()
                    .joint_stiffness
                    .trace(),
            )
        })
    });
}

fn bench_case(c: &mut Criterion, method: Method, spatial: bool, m: usize, points: usize) {
    let set = problems(spatial, m, points, false);
    let mut ws = Workspace::new();
    let mut i = 0;
    let space = if spatial { "spatial" } else { "planar" };
    let id = format!(
        "solve_{}/{space}_m{m}_p{points}",
        method.name().replace('-', "_")
    );
    c.bench_function(&id, |b| {
        b.iter(|| {
            i = (i + 1) % SET;
            let (arms, problem) = black_box(&set[i]);
            black_box(solver::solve_with(problem, &arms.view(), method, &mut ws).unwrap())
        })
    });
}

fn solve(c: &mut Criterion) {
    // The 7-DoF arm case: contact + one virtual end-point, every method.
    for method in Method::ALL {
        bench_case(c, method, true, 7, 2);
    }
    // The control loop's per-step K_j.
    for method in Method::ALL {
        bench_joint_stiffness(c, method, true, 7, 2, false);
    }
    bench_joint_stiffness(c, Method::Paper, true, 7, 2, true);
    bench_case(c, Method::Paper, true, 7, 1);
    for spatial in [false, true] {
        for m in [8, 32, 128] {
            for points in [1, 2, 4] {
                bench_case(c, Method::Paper, spatial, m, points);
            }
        }
    }
}

criterion_group!(benches, solve);
criterion_main!(benches);
