//! Issue 14's simulation-speed goals, measured as criterion multiples of
//! `fk_jacobian/iiwa14` in the same run (so a baseline checkout built beside this one
//! can be compared by ratio whatever the machine's load): the paper's planar 8-link arm
//! with two points (`planar8_two_point.toml`, 2 s at dt = 1e-4: 20 000 RK4 steps, `K_j`
//! re-solved every step) and the iiwa14 beside the post (`iiwa14_obstacle.toml`, 2 s,
//! contact on), each a whole `Scenario::simulate` through the facade.
//!
//!   cargo bench -p multipoint-benches --bench issue14_speed

use criterion::{Criterion, criterion_group, criterion_main};
use multipoint::Scenario;
use multipoint::kinematics::{Data, Frame, LinkPoint, LoadOptions, Robot, fk, jacobian_into};
use nalgebra::{Matrix6xX, Vector3};

fn robots() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots")
}

fn speed(c: &mut Criterion) {
    let mut group = c.benchmark_group("issue14");
    let robot = Robot::from_urdf_file(robots().join("iiwa14.urdf"), &LoadOptions::default())
        .expect("shipped robot");
    let chain = robot.chain("iiwa_link_0", "iiwa_link_ee").expect("chain");
    let mut data = Data::new(&chain);
    let mut jac = Matrix6xX::zeros(chain.nq());
    let tip = LinkPoint::new(chain.tip(), Vector3::zeros());
    let q = [0.3, 0.6, -0.2, -1.3, 0.4, 0.9, -0.1];
    group.bench_function("fk_jacobian/iiwa14", |b| {
        b.iter(|| {
            let poses = fk(&chain, &mut data, std::hint::black_box(&q)).expect("fk");
            jacobian_into(&chain, poses, &tip, Frame::LocalWorldAligned, &mut jac)
                .expect("jacobian");
        })
    });
    group.sample_size(10);
    for (id, file) in [
        ("simulate/planar8_two_point_2s", "planar8_two_point.toml"),
        ("simulate/iiwa14_obstacle_2s", "iiwa14_obstacle.toml"),
    ] {
        let s = Scenario::load(robots().join("scenarios").join(file)).expect("shipped scenario");
        group.bench_function(id, |b| {
            b.iter(|| s.simulate_with(None, 1.0, None, |_| {}).expect("runs"))
        });
    }
    group.finish();
}

criterion_group!(benches, speed);
criterion_main!(benches);
