//! criterion benchmarks of `geometry::distances` (every link–obstacle pair of one
//! control step) for the 7-joint arm `robots/iiwa14.urdf` (base `iiwa_link_0`, tip
//! `iiwa_link_ee`; 9 links with 12 primitive collision parts: cylinders and spheres)
//! against one obstacle: UV-sphere meshes of ~1k, 10k and 100k triangles generated here
//! (`ObstacleShape::uv_sphere`, radius 0.2 m) and, for reference, a box primitive.
//! Ids `distances/iiwa14_<obstacle>`, plus `select/iiwa14_mesh10k` for the selection rule.
//!
//! Scene building (mesh BVH), FK and the input set stay outside the timed closure; each
//! iteration takes the next of 8 configurations drawn from a fixed seed.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use geometry::{Distances, Obstacle, ObstaclePolicy, ObstacleShape, Scene, distances, select};
use kinematics::{Chain, Data, LoadOptions, Robot, TaskSpace, fk};
use nalgebra::Vector3;

/// Configurations per id, cycled.
const SET: usize = 8;

fn iiwa() -> (Robot, Chain) {
    let urdf = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("robots/iiwa14.urdf");
    let robot = Robot::from_urdf_file(urdf, &LoadOptions::default()).unwrap();
    let chain = robot.chain("iiwa_link_0", "iiwa_link_ee").unwrap();
    (robot, chain)
}

/// FK data at 8 seeded configurations (each joint uniform in ±0.8 rad).
fn states(chain: &Chain) -> Vec<Data> {
    let mut seed: u64 = 0x6E0_4E7;
    let mut uniform = || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64 * 1.6 - 0.8
    };
    (0..SET)
        .map(|_| {
            let q: Vec<f64> = (0..chain.nq()).map(|_| uniform()).collect();
            let mut data = Data::new(chain);
            fk(chain, &mut data, &q).unwrap();
            data
        })
        .collect()
}

/// Obstacles beside the arm: 0.6 m out along x, at shoulder-to-elbow height.
fn obstacle(name: &str, shape: ObstacleShape) -> Obstacle {
    Obstacle::new(name, shape).at(Vector3::new(0.6, 0.1, 0.7), Vector3::new(0.0, 0.0, 0.4))
}

fn cases() -> Vec<(&'static str, Obstacle)> {
    vec![
        (
            "box",
            obstacle(
                "box",
                ObstacleShape::Box {
                    size: Vector3::new(0.3, 0.3, 0.4),
                },
            ),
        ),
        // 2 slices (stacks - 1) triangles: 960, 9 800, 99 224.
        (
            "mesh1k",
            obstacle("mesh1k", ObstacleShape::uv_sphere(0.2, 16, 32)),
        ),
        (
            "mesh10k",
            obstacle("mesh10k", ObstacleShape::uv_sphere(0.2, 50, 100)),
        ),
        (
            "mesh100k",
            obstacle("mesh100k", ObstacleShape::uv_sphere(0.2, 158, 316)),
        ),
    ]
}

fn bench(c: &mut Criterion) {
    let (robot, chain) = iiwa();
    let set = states(&chain);
    for (name, obstacle) in cases() {
        let scene = Scene::new(&robot, &chain, &[obstacle]).unwrap();
        let mut out = Distances::new(&scene);
        let mut i = 0;
        c.bench_function(&format!("distances/iiwa14_{name}"), |b| {
            b.iter(|| {
                i = (i + 1) % SET;
                distances(&scene, black_box(set[i].poses()), &mut out).unwrap();
                black_box(out.min_distance())
            })
        });
        if name == "mesh10k" {
            let policy = ObstaclePolicy::new(0.3, vec![0.001; 6], TaskSpace::Spatial);
            let all: Vec<Distances> = set
                .iter()
                .map(|d| {
                    let mut out = Distances::new(&scene);
                    distances(&scene, d.poses(), &mut out).unwrap();
                    out
                })
                .collect();
            c.bench_function("select/iiwa14_mesh10k", |b| {
                b.iter(|| {
                    i = (i + 1) % SET;
                    black_box(select(&scene, black_box(&all[i]), &policy, None).unwrap())
                })
            });
        }
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default()
        .sample_size(30)
        .warm_up_time(std::time::Duration::from_secs(1))
        .measurement_time(std::time::Duration::from_secs(3));
    targets = bench
}
criterion_main!(benches);
