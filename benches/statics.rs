//! criterion benchmark of the nonlinear static equilibrium through the facade
//! (`Scenario::statics`: setup, Newton or continuation, the report), on the shipped
//! scenarios whose simulations `benches/simulate.rs` times: the answer a settled 2 s
//! simulation gives, without time.

use criterion::{Criterion, criterion_group, criterion_main};
use multipoint::Scenario;
use multipoint::solver::Method;

fn scenario(name: &str) -> Scenario {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../robots/scenarios")
        .join(name);
    Scenario::load(path).expect("shipped scenario")
}

fn statics(c: &mut Criterion) {
    let mut group = c.benchmark_group("statics");
    group.sample_size(20);
    for (id, file, method) in [
        (
            "planar8_contact_paper",
            "planar8_contact.toml",
            Method::Paper,
        ),
        (
            "planar8_two_point_paper",
            "planar8_two_point.toml",
            Method::Paper,
        ),
        (
            "planar8_two_point_active_contact",
            "planar8_two_point.toml",
            Method::ActiveStiffness,
        ),
        ("iiwa14_elbow_paper", "iiwa14_elbow.toml", Method::Paper),
        (
            "iiwa14_obstacle_exact",
            "iiwa14_obstacle.toml",
            Method::Exact,
        ),
    ] {
        let s = scenario(file);
        group.bench_function(id, |b| {
            b.iter(|| s.statics(Some(method), 1.0, None).expect("runs"))
        });
    }
    group.finish();
}

criterion_group!(benches, statics);
criterion_main!(benches);
