//! Instruction counts of a sweep's sample against the `control::solve` it wraps, for
//! callgrind (benches/sweep.rs times the same two calls; this counts them):
//!
//!     cargo build --profile bench -p multipoint-sweep --example per_sample_calls
//!     valgrind --tool=callgrind --callgrind-out-file=/dev/null \
//!         target/release/examples/per_sample_calls solve|sample|run1|run2|run N
//!
//! runs the 256 samples of `iiwa_joint_1=-1:1:16 iiwa_joint_2=-0.3:1.4:16` on
//! `robots/scenarios/iiwa14_obstacle.toml` N times over: `solve` with one `ControlData`,
//! `sample` with one `Worker` throughout, `run1` and `run2` as `Sweep::run` with
//! `Options::threads` 1 and 2, `run` on rayon's global pool (`RAYON_NUM_THREADS`) (the
//! whole parallel loop: its blocks, a worker per block; callgrind runs the threads one at a time and counts them all, so `run2`
//! includes what rayon's idle threads spend waiting). The instructions per sample are
//! the difference between two counts (N and 0) over N x 256; the setup (loading, the
//! grid) cancels.

use std::hint::black_box;
use std::path::Path;

use multipoint::Scenario;
use multipoint::control::{self, ControlData};
use sweep::{Grid, Options, Space, Sweep};

fn main() {
    let mut args = std::env::args().skip(1);
    let what = args.next().unwrap_or_else(|| "sample".into());
    let rounds: usize = args.next().map_or(1, |n| n.parse().expect("N rounds"));
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/scenarios/iiwa14_obstacle.toml");
    let text = std::fs::read_to_string(&path).expect("the scenario file");
    let scenario = Scenario::from_toml(&text, &path).expect("the scenario loads");
    let grid = Grid::parse(
        "iiwa_joint_1=-1:1:16 iiwa_joint_2=-0.3:1.4:16",
        &Space::of(&scenario),
    )
    .expect("the grid parses");
    let threads = match what.as_str() {
        "run1" => Some(1),
        "run2" => Some(2),
        _ => None,
    };
    let global = what == "run";
    let options = Options {
        threads,
        ..Options::default()
    };
    let sweep = Sweep::new(&scenario, &text, grid, options).expect("the sweep");
    let n = sweep.len();
    let qs: Vec<Vec<f64>> = (0..n)
        .map(|i| sweep.grid().sample(i, sweep.space()).q)
        .collect();
    let model = scenario.model_for(None);
    let mut data = ControlData::new(&model);
    let mut worker = sweep.worker();
    for _ in 0..rounds {
        if threads.is_some() || global {
            black_box(sweep.run(&|_| {}));
            continue;
        }
        for (i, q) in qs.iter().enumerate() {
            match what.as_str() {
                "solve" => {
                    black_box(control::solve(&model, &mut data, black_box(q)).expect("solves"));
                }
                "sample" => {
                    black_box(sweep.run_one(black_box(i), &mut worker));
                }
                other => panic!("solve, sample, run1 or run2, not {other}"),
            }
        }
    }
}
