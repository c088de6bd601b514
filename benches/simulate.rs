//! criterion benchmark of a whole closed-chain simulation through the facade: the paper's
//! planar 8-link arm for 2 s at dt = 1e-4 (RK4, 20 000 steps), K_j re-solved from the
//! current state at every control step (issue: "well under 1 s").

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
    for (id, file) in [
        ("planar8_contact_resolve_2s", "planar8_contact.toml"),
        ("planar8_two_point_resolve_2s", "planar8_two_point.toml"),
    ] {
        let s = scenario(file);
        group.bench_function(id, |b| {
            b.iter(|| s.simulate(Some(Method::Paper), |_| {}).expect("runs"))
        });
    }
    group.finish();
}

criterion_group!(benches, simulate);
criterion_main!(benches);
