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
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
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

/// The paper's Section 4 setting on planar8 (the shipped `planar8_contact.toml`: object
/// `C_o = diag(0.001, 0.005, 0.006)` at the tip, target `C* = diag(0.001, 0.005, 0.005)`,
/// the force `[10, -10, 0]` N at the contact), simulated for 2 s at dt = 1e-4 with RK4 and
/// `K_j` held at the initial active-stiffness solve (`resolve = false` in effect): the
/// dynamics' cost with the controller of `multipoint-control` applying eq. (32) at every
/// stage. (`benches/simulate.rs` times the scenario with `K_j` re-solved every step.)
fn simulate(c: &mut Criterion) {
    use control::Controller;
    use dynamics::ExternalForce;
    use nalgebra::dvector;
    use simulation::{Object, Simulation, TrackedPoint};

    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../robots/scenarios/planar8_contact.toml");
    let scenario = multipoint::Scenario::load(&path).unwrap();
    let model = scenario.model_for(Some(solver::Method::ActiveStiffness));
    let contact = model.contact().frame;
    let k_o = model.object_stiffness().unwrap().clone();
    // The configuration the bench has always used (K_j is solved at the first sample).
    let q0 = vec![0.6, -0.3, -0.4, 0.5, 0.3, -0.5, -0.4, 0.6];
    let make = || {
        let object =
            Object::new(contact.point, contact.rotation, model.space(), k_o.clone()).unwrap();
        let controller = Controller::new(model.clone(), &q0)
            .unwrap()
            .with_held_gains(true);
        Simulation::new(dynamics::Model::new(model.chain()), model.space())
            .with_object(object)
            .unwrap()
            .with_controller(Box::new(controller))
            .with_force(ExternalForce {
                point: contact.point,
                rotation: contact.rotation,
                value: dvector![10.0, -10.0, 0.0],
                start: 0.0,
            })
            .unwrap()
            .with_tracked(TrackedPoint {
                name: "contact".into(),
                point: contact.point,
                rotation: contact.rotation,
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
