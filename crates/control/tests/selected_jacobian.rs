//! The selected point's Jacobian row toward the obstacle predicts the change of distance:
//! d(q + dq) - d(q) = -J_0(q) dq + O(|dq|^2), with J_0 row 0 of the point's Jacobian in
//! its own frame (first axis toward the obstacle): moving the link point toward the
//! obstacle shrinks the gap, and the witness points' own motion does not enter to first
//! order (the distance is a minimum over point pairs).
//!
//! Central differences with h = 1e-3 along a seeded random unit direction of joint space.
//! h is far above the 1e-6 of the workspace's FD recipe because the distances are f32
//! (parry3d), with noise of about 1e-6 m: the difference quotient then has an error of
//! about 1e-6 / 1e-3 = 1e-3 relative to a rate near 1, plus the O(h^2) curvature term.

mod common;

use common::*;
use control::{ObstaclePolicy, select};
use geometry::{Distances, Obstacle, ObstacleShape, Scene, distances};
use kinematics::{Chain, Frame, Robot, TaskSpace, jacobian};
use nalgebra::{DVector, Vector3};

const H: f64 = 1e-3;

fn check(
    robot: &Robot,
    chain: &Chain,
    obstacle: Obstacle,
    space: TaskSpace,
    q0: &[f64],
    seed: u64,
) {
    let scene = Scene::new(robot, chain, &[obstacle]).unwrap();
    let mut out = Distances::new(&scene);
    let policy = ObstaclePolicy::new(0.3, space);
    let distance_of = |q: &[f64], link, out: &mut Distances| {
        let data = poses_at(chain, q);
        distances(&scene, data.poses(), out).unwrap();
        let i = scene.links().iter().position(|l| l.link() == link).unwrap();
        out.pair(i, 0).distance
    };
    let data = poses_at(chain, q0);
    distances(&scene, data.poses(), &mut out).unwrap();
    let selection = select(&scene, &out, &policy, None).unwrap();
    let point = selection.points().next().unwrap();
    assert!(
        point.distance > 0.01,
        "check a separated pair: {}",
        point.distance
    );
    let j = jacobian(
        chain,
        data.poses(),
        &point.link_point(),
        Frame::Oriented(point.rotation),
    )
    .unwrap();
    // In the planar case the frame's first axis is the normal's XY projection; the
    // normal is in the plane here (the pillar stands through it), so row 0 is n . v.
    // The steepest direction (along J_0^T, rate -|J_0|) and seeded random ones.
    let mut rng = testkit::SplitMix64::new(seed);
    let steepest = j.row(0).transpose().normalize();
    let random =
        DVector::from_iterator(q0.len(), (0..q0.len()).map(|_| rng.uniform(-1.0, 1.0))).normalize();
    for dir in [steepest, random] {
        let predicted_rate = -(j.row(0) * &dir)[(0, 0)];
        let plus: Vec<f64> = q0.iter().zip(dir.iter()).map(|(q, d)| q + H * d).collect();
        let minus: Vec<f64> = q0.iter().zip(dir.iter()).map(|(q, d)| q - H * d).collect();
        let fd_rate = (distance_of(&plus, point.link, &mut out)
            - distance_of(&minus, point.link, &mut out))
            / (2.0 * H);
        approx::assert_relative_eq!(fd_rate, predicted_rate, max_relative = 2e-2, epsilon = 2e-3);
    }
    assert!(
        j.row(0).norm() > 0.1,
        "the point moves: |J_0| = {}",
        j.row(0).norm()
    );
}

/// planar8 bent toward the shipped pillar (a mesh obstacle): several seeded directions.
#[test]
fn planar8_pillar_distance_rate() {
    let robot = robot("planar8.urdf");
    let chain = robot.chain("base_link", "link8").unwrap();
    let q0 = [0.3, 0.2, -0.15, 0.1, 0.25, -0.3, 0.2, 0.1];
    // Beside link5's middle, 0.12 m off its axis, turned 0.2 rad against it (so a pillar
    // edge faces the link: a unique nearest feature pair).
    let link5 = *poses_at(&chain, &q0)
        .poses()
        .link(robot.link_id("link5").unwrap());
    let centre = link5 * nalgebra::Point3::new(0.1, 0.12, 0.0);
    let yaw = link5.rotation.euler_angles().2 + 0.2;
    let pillar = Obstacle::new(
        "pillar",
        ObstacleShape::Mesh {
            path: repo().join("robots/meshes/pillar.stl"),
            scale: Vector3::repeat(1.0),
        },
    )
    .at(centre.coords, Vector3::new(0.0, 0.0, yaw));
    for seed in 1..6 {
        check(&robot, &chain, pillar.clone(), TaskSpace::Planar, &q0, seed);
    }
}

/// iiwa14 (cylinders and spheres) leaning toward a UV-sphere mesh: spatial frames.
#[test]
fn iiwa_sphere_mesh_distance_rate() {
    let robot = robot("iiwa14.urdf");
    let chain = robot.chain("iiwa_link_0", "iiwa_link_ee").unwrap();
    let q0 = [0.2, 0.5, -0.3, -0.8, 0.4, 0.6, 0.1];
    // 0.27 m off link4's axis (radius 0.065) at its middle: a 0.15 m ball 5.5 cm away.
    let link4 = *poses_at(&chain, &q0)
        .poses()
        .link(robot.link_id("iiwa_link_4").unwrap());
    let centre = link4 * nalgebra::Point3::new(0.27, 0.0, 0.09);
    let ball = Obstacle::new("ball", ObstacleShape::uv_sphere(0.15, 24, 48))
        .at(centre.coords, Vector3::zeros());
    for seed in 1..6 {
        check(&robot, &chain, ball.clone(), TaskSpace::Spatial, &q0, seed);
    }
}
