//! criterion benchmarks of `geometry::distances` (every link–obstacle pair of one
//! control step) for the 7-joint arm `robots/iiwa14.urdf` (base `iiwa_link_0`, tip
//! `iiwa_link_ee`; 9 links with 12 primitive collision parts: cylinders and spheres)
//! against one obstacle: UV-sphere meshes of ~1k, 10k and 100k triangles generated here
//! (`ObstacleShape::uv_sphere`, radius 0.2 m) and, for reference, a box primitive.
//! Ids `distances/iiwa14_<obstacle>`, plus `select/iiwa14_mesh10k` for the selection rule.
//! Each iteration takes the next of 8 configurations drawn from a fixed seed: every call
//! jumps far (the walks' temporal coherence cannot help), the worst case.
//!
//! `distances/iiwa14_<mesh>_track`: the same meshes along a control loop, a smooth
//! 1 kHz trajectory (each joint `c_j + 0.4 sin(2 pi 0.2 t + j)` rad, period 5 s, peak
//! joint speed 0.5 rad/s, passing 7 mm from the mesh, never touching), one
//! `Distances` reused as in a controller. `step/iiwa14_mesh10k_track`: the geometry
//! side of a whole control step on that trajectory: `fk`, `distances`, `select_into` (with
//! the previous selection, in place) and the Jacobian of each selected point (`jacobian_into`).
//!
//! Scene building (mesh BVH) and the input sets stay outside the timed closures (FK
//! too, except in `step/`).

mod common;

use std::hint::black_box;

use control::{ObstaclePolicy, Selection, select_into};
use criterion::{Criterion, criterion_group, criterion_main};
use geometry::{Distances, Obstacle, ObstacleShape, Scene, distances};
use kinematics::{Chain, Data, Frame, LoadOptions, Robot, TaskSpace, fk, jacobian_into};
use nalgebra::{Matrix6xX, Vector3};

use common::Lcg;

/// Configurations per id, cycled.
const SET: usize = 8;

fn iiwa() -> (Robot, Chain) {
    let urdf = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots/iiwa14.urdf");
    let robot = Robot::from_urdf_file(urdf, &LoadOptions::default()).unwrap();
    let chain = robot.chain("iiwa_link_0", "iiwa_link_ee").unwrap();
    (robot, chain)
}

/// FK data at 8 seeded configurations (each joint uniform in ±0.8 rad).
fn states(chain: &Chain) -> Vec<Data> {
    let mut rng = Lcg(0x6E0_4E7);
    let mut uniform = || rng.symmetric(0.8);
    (0..SET)
        .map(|_| {
            let q: Vec<f64> = (0..chain.nq()).map(|_| uniform()).collect();
            let mut data = Data::new(chain);
            fk(chain, &mut data, &q).unwrap();
            data
        })
        .collect()
}

/// Steps of the control-loop trajectory (one period at 1 kHz).
const TRACK: usize = 5000;

/// Joint positions along the control-loop trajectory, step `k` at `t = k` ms.
fn track_q(chain: &Chain, k: usize) -> Vec<f64> {
    let centre = [0.6, 0.5, 0.3, -0.9, 0.2, 0.6, 0.0];
    let t = k as f64 * 1e-3;
    (0..chain.nq())
        .map(|j| centre[j % 7] + 0.4 * (std::f64::consts::TAU * 0.2 * t + j as f64).sin())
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
        if name != "box" {
            let track: Vec<Data> = (0..TRACK)
                .map(|k| {
                    let mut data = Data::new(&chain);
                    fk(&chain, &mut data, &track_q(&chain, k)).unwrap();
                    data
                })
                .collect();
            let mut out = Distances::new(&scene);
            let mut k = 0;
            c.bench_function(&format!("distances/iiwa14_{name}_track"), |b| {
                b.iter(|| {
                    k = (k + 1) % TRACK;
                    distances(&scene, black_box(track[k].poses()), &mut out).unwrap();
                    black_box(out.min_distance())
                })
            });
        }
        if name == "mesh10k" {
            let qs: Vec<Vec<f64>> = (0..TRACK).map(|k| track_q(&chain, k)).collect();
            let policy = ObstaclePolicy::new(0.3, TaskSpace::Spatial);
            let mut data = Data::new(&chain);
            let mut out = Distances::new(&scene);
            let mut selection = Selection::new(&scene);
            let mut jacobians = vec![Matrix6xX::zeros(chain.nq()); scene.obstacle_count()];
            let mut k = 0;
            c.bench_function("step/iiwa14_mesh10k_track", |b| {
                b.iter(|| {
                    k = (k + 1) % TRACK;
                    let poses = fk(&chain, &mut data, black_box(&qs[k])).unwrap();
                    distances(&scene, poses, &mut out).unwrap();
                    select_into(&scene, &out, &policy, &mut selection).unwrap();
                    for (point, j) in selection.points().zip(&mut jacobians) {
                        let frame = Frame::Oriented(point.rotation);
                        jacobian_into(&chain, poses, &point.link_point(), frame, j).unwrap();
                    }
                    black_box(&jacobians);
                })
            });
        }
        if name == "mesh10k" {
            let policy = ObstaclePolicy::new(0.3, TaskSpace::Spatial);
            let mut selection = Selection::new(&scene);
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
                    selection.clear();
                    select_into(&scene, black_box(&all[i]), &policy, &mut selection).unwrap();
                    black_box(&selection);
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
