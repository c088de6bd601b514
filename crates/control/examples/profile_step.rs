//! Runs one tick many times, for instruction counts under callgrind:
//!
//! ```text
//! cargo build --release -p multipoint-control --example profile_step
//! valgrind --tool=callgrind target/release/examples/profile_step kj 2000
//! ```
//!
//! Arguments: `kj` ([`control::joint_stiffness`]), `step` ([`control::step`]) or `sphere`
//! (`step` with an obstacle), `sphere_off` (the same with the bare law of eq. 32,
//! `RobotOptions::off`) or `sphere_robot` (everything of issue 16 on:
//! `RobotOptions::robot` plus the position repulsion), or `fk_jacobian` (the benches'
//! yardstick: `kinematics::fk` and the tip's Jacobian), and the repetitions (default
//! 2000). `kj` and `step` run
//! `robots/scenarios/iiwa14_elbow.toml`'s model (the contact and the elbow point,
//! `paper`) built directly with the builder; `sphere` runs `iiwa14_obstacle.toml`'s (the
//! contact and a 5 cm sphere post whose nearest link point the policy picks, its row
//! toward the post targeted), as the benches' `step/iiwa14_sphere`. Each at 16
//! configurations near the scenario's `q`, cycled. Subtract a run with 0 repetitions to
//! remove the set-up.

use std::hint::black_box;

use control::{ControlData, ControlModel, ObstaclePolicy, TargetSpec};
use geometry::{Obstacle, ObstacleShape, Scene};
use kinematics::{LoadOptions, Robot, TaskSpace};
use nalgebra::{DMatrix, DVector, Rotation3, Vector3};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let what = args.get(1).map_or("kj", String::as_str).to_owned();
    let reps: usize = args
        .get(2)
        .map_or(2000, |s| s.parse().expect("repetitions"));
    let urdf = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/iiwa14.urdf");
    let robot = Robot::from_urdf_file(urdf, &LoadOptions::default()).expect("robot");
    let chain = robot.chain("iiwa_link_0", "iiwa_link_ee").expect("chain");
    let diag = |v: &[f64]| DMatrix::from_diagonal(&DVector::from_column_slice(v));
    let builder = ControlModel::builder(chain.clone(), TaskSpace::Spatial)
        .contact(
            Vector3::zeros(),
            Rotation3::identity(),
            TargetSpec::diagonal(&[0.002, 0.002, 0.001, 0.1, 0.1, 0.1]),
        )
        .object_compliance(diag(&[0.004, 0.004, 0.002, 0.2, 0.2, 0.2]))
        .damping(DMatrix::identity(7, 7) * 2.0);
    let builder = builder.robot(match what.as_str() {
        "sphere_off" => control::RobotOptions::off(),
        "sphere_robot" => control::RobotOptions {
            position_repulsion: Some(10.0),
            ..control::RobotOptions::robot()
        },
        _ => control::RobotOptions::default(),
    });
    let builder = if what.starts_with("sphere") {
        let post = Obstacle::new("post", ObstacleShape::Sphere { radius: 0.05 })
            .at(Vector3::new(0.237, 0.17, 0.71), Vector3::zeros());
        let scene = Scene::new(&robot, &chain, &[post]).expect("scene");
        builder.obstacles(
            scene,
            ObstaclePolicy::new(0.1, TaskSpace::Spatial),
            TargetSpec::diagonal(&[0.0005]).rows(&[0]),
        )
    } else {
        builder.point(
            "elbow",
            "iiwa_link_4",
            Vector3::new(0.0, 0.0, 0.0),
            Rotation3::identity(),
            TargetSpec::diagonal(&[0.0005]).rows(&[0]),
        )
    };
    let model = builder.build().expect("model");
    let q0 = [0.0, 0.6, 0.0, -1.3, 0.0, 0.9, 0.0];
    let qs: Vec<Vec<f64>> = (0..16)
        .map(|k| {
            q0.iter()
                .enumerate()
                .map(|(j, v)| v + 0.02 * ((3 * k + j) as f64).sin())
                .collect()
        })
        .collect();
    let mut data = ControlData::new(&model);
    let qdot = [0.0; 7];
    let mut sum = 0.0;
    if what == "fk_jacobian" {
        // The benches' yardstick `fk_jacobian/iiwa14`: the forward pass and the tip's
        // `LocalWorldAligned` Jacobian, at the same configurations.
        let mut kd = kinematics::Data::new(&chain);
        let mut j = nalgebra::Matrix6xX::zeros(chain.nq());
        let tip = kinematics::LinkPoint::new(chain.tip(), Vector3::zeros());
        for i in 0..reps {
            let poses = kinematics::fk(&chain, &mut kd, black_box(&qs[i % qs.len()])).expect("fk");
            kinematics::jacobian_into(
                &chain,
                poses,
                &tip,
                kinematics::Frame::LocalWorldAligned,
                &mut j,
            )
            .expect("jacobian");
            sum += j[(0, 0)];
        }
        println!("{sum}");
        return;
    }
    for i in 0..reps {
        let q = black_box(&qs[i % qs.len()]);
        sum += if what == "kj" {
            control::joint_stiffness(&model, &mut data, q).expect("solve")[(0, 0)]
        } else {
            control::step(&model, &mut data, q, &qdot, &q0)
                .expect("step")
                .tau()[0]
        };
    }
    println!("{sum}");
}
