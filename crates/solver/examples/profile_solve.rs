//! Runs one bench case many times, for instruction counts under callgrind:
//!
//! ```text
//! cargo build --release -p multipoint-solver --example profile_solve
//! valgrind --tool=callgrind target/release/examples/profile_solve paper 1000
//! ```
//!
//! Arguments: method (`paper`, `active-stiffness`, `free-end`, `exact`, or `kj-<method>` for
//! [`solver::joint_stiffness_with`]), repetitions (default 1000). The arms are the bench's
//! `spatial_m7_p2` set (7 joints, contact + one virtual end-point), all with the first
//! set's targets and object (a control loop: only the Jacobians change between steps).
//! Subtract a run with 0 repetitions to remove the set-up.

use testkit::arms::{self, Rng};

use std::hint::black_box;

use solver::{Method, Workspace};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let name = args.get(1).map_or("paper", String::as_str);
    let reps: usize = args
        .get(2)
        .map_or(1000, |s| s.parse().expect("repetitions"));
    let (k_only, method) = match name.strip_prefix("kj-") {
        Some(rest) => (true, rest.parse::<Method>().expect("method")),
        None => (false, name.parse::<Method>().expect("method")),
    };
    let (m, points) = (7, 2);
    let mut rng = Rng::new(0x5EED ^ (m as u64) << 8 ^ points as u64 ^ 1 << 20);
    let set: Vec<arms::Arms> = (0..8)
        .map(|_| arms::random_spatial(&mut rng, m, points - 1, false))
        .collect();
    let targets = arms::random_targets(&mut rng, &set[0], true);
    let problem = arms::problem(&set[0], &targets);
    let mut ws = Workspace::new();
    let mut sum = 0.0;
    for i in 0..reps {
        let arms = black_box(&set[i % set.len()]).view();
        if k_only {
            sum += solver::joint_stiffness_with(&problem, &arms, method, &mut ws)
                .unwrap()
                .joint_stiffness[(0, 0)];
        } else {
            sum += solver::solve_with(&problem, &arms, method, &mut ws)
                .unwrap()
                .joint_stiffness[(0, 0)];
        }
    }
    println!("{sum}");
}
