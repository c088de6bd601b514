//! criterion benchmarks of the dynamics: `rnea/<model>`, `crba/<model>`, `aba/<model>`
//! for the iiwa14 and the generated chains of 8 to 128 joints, and `simulate/planar8_2s`
//! (2 s of closed-chain simulation at dt = 1e-4 with RK4 and a fixed K_j).
//!
//! Models, Data and inputs are made outside the timed closures; inputs are 16 states from
//! a fixed seed, cycled.

mod common;

use std::hint::black_box;
use std::path::PathBuf;

use criterion::{Criterion, criterion_group, criterion_main};
use kinematics::{Chain, LoadOptions, Robot};
use nalgebra::Vector3;

use common::Lcg;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn load(path: &str, base: &str, tip: &str) -> Chain {
    let robot = Robot::from_urdf_file(root().join(path), &LoadOptions::default())
        .unwrap_or_else(|e| panic!("{path}: {e}"));
    robot.chain(base, tip).unwrap()
}

/// `count` states of `n` entries, each uniform in ±2.
fn states(rng: &mut Lcg, n: usize, count: usize) -> Vec<Vec<f64>> {
    (0..count)
        .map(|_| (0..n).map(|_| rng.symmetric(2.0)).collect())
        .collect()
}

fn models() -> Vec<(String, Chain)> {
    let mut out = vec![(
        "iiwa14".to_owned(),
        load("robots/iiwa14.urdf", "iiwa_link_0", "iiwa_link_ee"),
    )];
    for n in [8, 16, 32, 64, 128] {
        out.push((
            format!("chain{n}"),
            load(
                &format!("robots/generated/chain{n}.urdf"),
                "base_link",
                &format!("link{n}"),
            ),
        ));
    }
    out
}

fn algorithms(c: &mut Criterion) {
    let g = Vector3::new(0.0, 0.0, -9.81);
    for (name, chain) in models() {
        let model = dynamics::Model::new(&chain);
        let mut data = dynamics::Data::new(&model);
        let nv = model.nv();
        let mut rng = Lcg(2024);
        let qs = states(&mut rng, nv, 16);
        let vs = states(&mut rng, nv, 16);
        let xs = states(&mut rng, nv, 16);
        let mut k = 0usize;
        c.bench_function(&format!("rnea/{name}"), |b| {
            b.iter(|| {
                k = (k + 1) % 16;
                let tau = dynamics::rnea(&model, &mut data, &qs[k], &vs[k], &xs[k], &g).unwrap();
                black_box(tau[0]);
            })
        });
        c.bench_function(&format!("crba/{name}"), |b| {
            b.iter(|| {
                k = (k + 1) % 16;
                let m = dynamics::crba(&model, &mut data, &qs[k]).unwrap();
                black_box(m[(0, 0)]);
            })
        });
        c.bench_function(&format!("aba/{name}"), |b| {
            b.iter(|| {
                k = (k + 1) % 16;
                let a = dynamics::aba(&model, &mut data, &qs[k], &vs[k], &xs[k], &g).unwrap();
                black_box(a[0]);
            })
        });
    }
}

/// The paper's Section 4 setting on planar8: object `C_o = diag(0.001, 0.005, 0.006)` at
/// the tip, the active-stiffness `K_j = J^T K* J` with `C* = diag(0.001, 0.005, 0.005)`
/// (fixed), `B_j = 1 I` [N m s/rad], the force `[10, -10, 0]` N at the contact from t = 0, no
/// gravity (the arm lies in a horizontal plane); 2 s at dt = 1e-4 with RK4.
fn simulate(c: &mut Criterion) {
    use dynamics::{Controller, ExternalForce, Object, Simulation, TrackedPoint};
    use kinematics::{Frame, LinkPoint, TaskSpace, fk, jacobian};
    use nalgebra::{DMatrix, DVector, Rotation3, dvector};

    let chain = load("robots/planar8.urdf", "base_link", "link8");
    let q0 = [0.6, -0.3, -0.4, 0.5, 0.3, -0.5, -0.4, 0.6];
    let tip = LinkPoint::new(chain.tip(), Vector3::new(0.2, 0.0, 0.0));
    let mut kd = kinematics::Data::new(&chain);
    let poses = fk(&chain, &mut kd, &q0).unwrap();
    let j = TaskSpace::Planar
        .project(&jacobian(&chain, poses, &tip, Frame::LocalWorldAligned).unwrap());
    let k_target = DMatrix::from_diagonal(&dvector![1000.0, 200.0, 200.0]);
    let k_j = j.transpose() * k_target * &j;
    let k_o = DMatrix::from_diagonal(&dvector![1.0 / 0.001, 1.0 / 0.005, 1.0 / 0.006]);
    let make = || {
        let object =
            Object::new(tip, Rotation3::identity(), TaskSpace::Planar, k_o.clone()).unwrap();
        let controller = Controller::new(
            k_j.clone(),
            DMatrix::identity(8, 8) * 1.0,
            DVector::from_column_slice(&q0),
        );
        Simulation::new(dynamics::Model::new(&chain), TaskSpace::Planar)
            .with_object(object)
            .unwrap()
            .with_controller(controller)
            .unwrap()
            .with_force(ExternalForce {
                point: tip,
                rotation: Rotation3::identity(),
                value: dvector![10.0, -10.0, 0.0],
                start: 0.0,
            })
            .unwrap()
            .with_tracked(TrackedPoint {
                name: "contact".into(),
                point: tip,
                rotation: Rotation3::identity(),
            })
            .unwrap()
    };
    let mut sim = make();
    c.bench_function("simulate/planar8_2s", |b| {
        b.iter(|| {
            let trace = sim.run(&q0, &[0.0; 8], 2.0, 1e-4, |_| {}).unwrap();
            black_box(trace.len());
        })
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default()
        .warm_up_time(std::time::Duration::from_millis(500))
        .measurement_time(std::time::Duration::from_secs(2))
        .sample_size(50);
    targets = algorithms
}
criterion_group! {
    name = simulation;
    config = Criterion::default()
        .warm_up_time(std::time::Duration::from_millis(500))
        .measurement_time(std::time::Duration::from_secs(5))
        .sample_size(10);
    targets = simulate
}
criterion_main!(benches, simulation);
