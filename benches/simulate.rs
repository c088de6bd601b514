//! criterion benchmark of a whole closed-chain simulation through the facade: the paper's
//! planar 8-link arm for 2 s at dt = 1e-4 (RK4, 20 000 steps), K_j re-solved from the
//! current state at every control step (issue: "well under 1 s"); the two-point case
//! with the obstacle contact on (the default) and off, under the method (the arm stays
//! off the pillar: the broad phase skips the distances) and under active stiffness (the
//! arm rests on the pillar: every stage queries them), for the contact's cost per step.

use criterion::{Criterion, criterion_group, criterion_main};
use multipoint::Scenario;
use multipoint::solver::Method;

fn scenario(name: &str) -> Scenario {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../robots/scenarios")
        .join(name);
    Scenario::load(path).expect("shipped scenario")
}

fn simulate(c: &mut Criterion) {
    let mut group = c.benchmark_group("simulate");
    group.sample_size(10);
    for (id, file, method, contact) in [
        (
            "planar8_contact_resolve_2s",
            "planar8_contact.toml",
            Method::Paper,
            None,
        ),
        (
            "planar8_two_point_resolve_2s",
            "planar8_two_point.toml",
            Method::Paper,
            None,
        ),
        (
            "planar8_two_point_resolve_2s_no_contact",
            "planar8_two_point.toml",
            Method::Paper,
            Some(false),
        ),
        (
            "planar8_two_point_active_2s",
            "planar8_two_point.toml",
            Method::ActiveStiffness,
            None,
        ),
        (
            "planar8_two_point_active_2s_no_contact",
            "planar8_two_point.toml",
            Method::ActiveStiffness,
            Some(false),
        ),
    ] {
        let s = scenario(file);
        group.bench_function(id, |b| {
            b.iter(|| {
                s.simulate_with(Some(method), 1.0, contact, |_| {})
                    .expect("runs")
            })
        });
    }
    group.finish();
}

criterion_group!(benches, simulate);
criterion_main!(benches);
