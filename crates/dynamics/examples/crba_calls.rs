//! CRBA calls on any URDF, timed as `pinbench` (../shared/tools/pinocchio-bench) times
//! Pinocchio's, so the two can run side by side, or counted under callgrind:
//!
//!     cargo run --profile bench -p multipoint-dynamics --example crba_calls -- URDF BASE TIP [N]
//!
//! prints `{"nv": .., "crba_ns": ..}`: the median over 15 repeats of the mean time of `N`
//! (default 20 000) calls of `dynamics::crba` on 64 seeded random configurations, cycled
//! (pinbench's scheme). With `N` small it is the loop to count instructions in:
//! `valgrind --tool=callgrind --toggle-collect='*crba_unchecked*' ...`.

use std::hint::black_box;
use std::time::Instant;

use kinematics::{LoadOptions, Robot};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [urdf, base, tip] = [0, 1, 2].map(|i| {
        args.get(i).cloned().unwrap_or_else(|| {
            eprintln!("usage: crba_calls URDF BASE TIP [N]");
            std::process::exit(2)
        })
    });
    let n: usize = args
        .get(3)
        .map_or(20_000, |s| s.parse().expect("N: a count"));
    let robot = Robot::from_urdf_file(&urdf, &LoadOptions::default())
        .unwrap_or_else(|e| panic!("{urdf}: {e}"));
    let chain = robot.chain(&base, &tip).unwrap_or_else(|e| panic!("{e}"));
    let model = dynamics::Model::new(&chain);
    let mut data = dynamics::Data::new(&model);
    // 64 configurations uniform in ±π from a fixed seed.
    let mut rng = testkit::SplitMix64::new(0x5EED);
    let qs: Vec<Vec<f64>> = (0..64)
        .map(|_| {
            (0..model.nv())
                .map(|_| rng.uniform(-std::f64::consts::PI, std::f64::consts::PI))
                .collect()
        })
        .collect();
    let mut runs: Vec<f64> = (0..15)
        .map(|_| {
            let start = Instant::now();
            for i in 0..n {
                let m = dynamics::crba(&model, &mut data, &qs[i & 63]).expect("checked sizes");
                black_box(m[(0, 0)]);
            }
            start.elapsed().as_secs_f64() * 1e9 / n.max(1) as f64
        })
        .collect();
    runs.sort_by(f64::total_cmp);
    println!("{{\"nv\": {}, \"crba_ns\": {:.1}}}", model.nv(), runs[7]);
}
