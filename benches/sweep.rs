//! criterion benchmarks of `multipoint-sweep` on `robots/scenarios/iiwa14_obstacle.toml`
//! (the 7-joint arm, the flange on the object, the post beside the elbow), over the grid
//! `iiwa_joint_1=-1:1:16 iiwa_joint_2=-0.3:1.4:16` (256 samples, the other joints at the
//! scenario's `q`; the thread cases on the same ranges at 64 x 32, 2048 samples), ids
//! `<what>/iiwa14_obstacle`:
//!
//! - `solve/iiwa14_obstacle`: `control::solve` at one sample's configuration, one
//!   `ControlData` reused (the baseline: what a hand-written loop calls);
//! - `sample/iiwa14_obstacle`: `Sweep::run_one` of one sample on one `Worker`: the
//!   sample built from its index, every obstacle's pose set, the selection's hysteresis
//!   reset, the same `control::solve`, the smallest eigenvalue of `sym(K_theta)` and the
//!   chosen points named (the bound: within 1.2x of `solve/`);
//! - `worker/iiwa14_obstacle`: `Sweep::worker`, a worker's scratch (a `ControlData`), what
//!   the parallel loop builds per piece of work it splits off;
//! - `sweep/threads_1/iiwa14_obstacle`, `sweep/threads_2/iiwa14_obstacle`: all 2048
//!   samples through `Sweep::run` with `Options::threads` 1 and 2, as the CLI's
//!   `--threads` and Python's `threads=` run them (the bound: at least 1.8x on 2
//!   cores against 1). 2048 samples are about 30 ms on one thread, so a millisecond of a
//!   shared VM's scheduling noise moves the ratio by a few per cent, not the 25 % it
//!   could on 256 (4 ms).
//!
//! The two per-sample cases cycle through the same 256 samples in the same order.
//! Scenario, grid, workers and inputs are built outside the timed closures.

use std::hint::black_box;
use std::path::Path;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};

use multipoint::Scenario;
use multipoint::control::{self, ControlData};
use sweep::{Grid, Options, Space, Sweep};

const GRID: &str = "iiwa_joint_1=-1:1:16 iiwa_joint_2=-0.3:1.4:16";
const THREADS_GRID: &str = "iiwa_joint_1=-1:1:64 iiwa_joint_2=-0.3:1.4:32";

fn benches(c: &mut Criterion) {
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots/scenarios/iiwa14_obstacle.toml");
    let text = std::fs::read_to_string(&path).expect("the scenario file");
    let scenario = Scenario::from_toml(&text, &path).expect("the scenario loads");
    let sweep_on = |spec, threads| {
        let grid = Grid::parse(spec, &Space::of(&scenario)).expect("the grid parses");
        let options = Options {
            threads: Some(threads),
            ..Options::default()
        };
        Sweep::new(&scenario, &text, grid, options).expect("the sweep builds")
    };
    let one = sweep_on(GRID, 1);
    let n = one.len();
    let qs: Vec<Vec<f64>> = (0..n)
        .map(|i| one.grid().sample(i, one.space()).q)
        .collect();

    let model = scenario.model_for(None);
    let mut data = ControlData::new(&model);
    let mut k = 0;
    c.bench_function("solve/iiwa14_obstacle", |b| {
        b.iter(|| {
            k = (k + 1) % n;
            black_box(control::solve(&model, &mut data, black_box(&qs[k])).expect("solves"))
        });
    });
    c.bench_function("worker/iiwa14_obstacle", |b| {
        b.iter(|| black_box(one.worker()));
    });
    let mut worker = one.worker();
    let mut k = 0;
    c.bench_function("sample/iiwa14_obstacle", |b| {
        b.iter(|| {
            k = (k + 1) % n;
            black_box(one.run_one(black_box(k), &mut worker))
        });
    });

    let (one, two) = (sweep_on(THREADS_GRID, 1), sweep_on(THREADS_GRID, 2));
    let mut group = c.benchmark_group("sweep");
    group.sample_size(10);
    group.bench_function("threads_1/iiwa14_obstacle", |b| {
        b.iter(|| black_box(one.run(&|_| {})));
    });
    group.bench_function("threads_2/iiwa14_obstacle", |b| {
        b.iter(|| black_box(two.run(&|_| {})));
    });
    group.finish();
}

criterion_group! {
    name = group;
    config = Criterion::default()
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(3));
    targets = benches
}
criterion_main!(group);
