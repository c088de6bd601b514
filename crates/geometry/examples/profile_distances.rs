//! Runs `geometry::distances` many times on the benchmarks' cases, for instruction
//! counts under callgrind:
//!
//! ```text
//! cargo build --release -p multipoint-geometry --example profile_distances
//! valgrind --tool=callgrind target/release/examples/profile_distances track 2000
//! ```
//!
//! Arguments: the case and the calls (default 2000); subtract a run with 0 calls to
//! remove the set-up. Cases:
//! - `box`: `benches/geometry.rs`'s `distances/iiwa14_box` (the iiwa's 12 parts against
//!   a 0.3 x 0.3 x 0.4 m box, 8 seeded configurations, cycled: every call jumps);
//! - `mesh10k`: the same against the 9 800-triangle UV sphere (jumping);
//! - `track`: `distances/iiwa14_mesh10k_track` (the smooth 1 kHz trajectory, one
//!   `Distances` reused);
//! - `post_box`: `benches/control_step.rs`'s `step/iiwa14_box` geometry (a 0.1 m box
//!   at the post of `robots/scenarios/iiwa14_obstacle.toml`, 16 configurations within
//!   ±0.02 rad of its `q`);
//! - `pillar`: `step/planar8_pillar`'s geometry (`robots/scenarios/planar8_obstacle.toml`:
//!   the 8 box links against the 432-triangle pillar mesh, 16 configurations within
//!   ±0.02 rad of its `q`).

use std::hint::black_box;

use geometry::{Distances, Obstacle, ObstacleShape, Scene, distances};
use kinematics::{Data, LoadOptions, Robot, fk};
use nalgebra::Vector3;

/// Knuth's MMIX generator, as the benches' `Lcg`.
struct Lcg(u64);

impl Lcg {
    fn symmetric(&mut self, half: f64) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        half * (2.0 * ((self.0 >> 11) as f64 / (1u64 << 53) as f64) - 1.0)
    }
}

/// `robots/scenarios/planar8_obstacle.toml`'s `q` \[rad\], as written there.
#[allow(
    clippy::approx_constant,
    reason = "the scenario's rounded value, not pi / 3"
)]
const PILLAR_Q: [f64; 8] = [
    1.0472, -0.3491, -0.3491, -0.3491, -0.3491, -0.3491, -0.3491, -0.3491,
];

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let case = args.get(1).map_or("track", String::as_str).to_owned();
    let calls: usize = args.get(2).map_or(2000, |s| s.parse().expect("calls"));
    let robots = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots");
    let planar = case == "pillar";
    let (urdf, base, tip) = if planar {
        ("planar8.urdf", "base_link", "link8")
    } else {
        ("iiwa14.urdf", "iiwa_link_0", "iiwa_link_ee")
    };
    let robot = Robot::from_urdf_file(robots.join(urdf), &LoadOptions::default()).expect("robot");
    let chain = robot.chain(base, tip).expect("chain");
    let beside = |name: &str, shape| {
        Obstacle::new(name, shape).at(Vector3::new(0.6, 0.1, 0.7), Vector3::new(0.0, 0.0, 0.4))
    };
    let near = |q: &[f64]| {
        let mut rng = Lcg(0x6f62_7374_3134);
        (0..16)
            .map(|_| q.iter().map(|v| v + rng.symmetric(0.02)).collect())
            .collect::<Vec<Vec<f64>>>()
    };
    if case == "fk_jacobian" {
        let mut data = Data::new(&chain);
        let mut j = nalgebra::Matrix6xX::zeros(chain.nq());
        let tip = kinematics::LinkPoint::new(chain.tip(), Vector3::zeros());
        let qs = near(&[0.0, 0.6, 0.0, -1.3, 0.0, 0.9, 0.0]);
        for i in 0..calls {
            let poses = fk(&chain, &mut data, black_box(&qs[i % qs.len()])).expect("fk");
            kinematics::jacobian_into(
                &chain,
                poses,
                &tip,
                kinematics::Frame::LocalWorldAligned,
                &mut j,
            )
            .expect("jacobian");
            black_box(&j);
        }
        return;
    }
    let (obstacle, qs): (Obstacle, Vec<Vec<f64>>) = match case.as_str() {
        "box" | "mesh10k" => {
            let shape = if case == "box" {
                ObstacleShape::Box {
                    size: Vector3::new(0.3, 0.3, 0.4),
                }
            } else {
                ObstacleShape::uv_sphere(0.2, 50, 100)
            };
            let mut rng = Lcg(0x6E0_4E7);
            let qs = (0..8)
                .map(|_| (0..7).map(|_| rng.symmetric(0.8)).collect())
                .collect();
            (beside(&case, shape), qs)
        }
        "track" => {
            let centre = [0.6, 0.5, 0.3, -0.9, 0.2, 0.6, 0.0];
            let qs = (0..5000)
                .map(|k| {
                    let t = k as f64 * 1e-3;
                    (0..7)
                        .map(|j| {
                            centre[j] + 0.4 * (std::f64::consts::TAU * 0.2 * t + j as f64).sin()
                        })
                        .collect()
                })
                .collect();
            (
                beside("mesh10k", ObstacleShape::uv_sphere(0.2, 50, 100)),
                qs,
            )
        }
        "post_box" => (
            Obstacle::new(
                "post",
                ObstacleShape::Box {
                    size: Vector3::repeat(0.1),
                },
            )
            .at(Vector3::new(0.237, 0.17, 0.71), Vector3::zeros()),
            near(&[0.0, 0.6, 0.0, -1.3, 0.0, 0.9, 0.0]),
        ),
        "pillar" => (
            Obstacle::new(
                "pillar",
                ObstacleShape::Mesh {
                    path: robots.join("meshes/pillar.stl"),
                    scale: Vector3::repeat(1.0),
                },
            )
            .at(
                Vector3::new(0.541, 0.2493, 0.0),
                Vector3::new(0.0, 0.0, std::f64::consts::FRAC_PI_4),
            ),
            near(&PILLAR_Q),
        ),
        other => panic!("unknown case {other}: box, mesh10k, track, post_box, pillar"),
    };
    let scene = Scene::new(&robot, &chain, &[obstacle]).expect("scene");
    let states: Vec<Data> = qs
        .iter()
        .map(|q| {
            let mut data = Data::new(&chain);
            fk(&chain, &mut data, q).expect("fk");
            data
        })
        .collect();
    let mut out = Distances::new(&scene);
    let mut sum = 0.0;
    for i in 0..calls {
        let d = distances(
            &scene,
            black_box(states[i % states.len()].poses()),
            &mut out,
        )
        .expect("distances");
        sum += d.min_distance().unwrap_or(0.0);
    }
    println!(
        "{case}: {calls} calls, mean minimum distance {}",
        sum / calls.max(1) as f64
    );
}
