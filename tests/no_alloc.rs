//! The hot paths allocate nothing per call: forward kinematics and point Jacobians, the
//! virtual arms, RNEA / CRBA / ABA, link–obstacle distances against primitives, and a
//! whole control tick (`control::step`) with obstacles whose points come and go.
//! A counting global allocator (per thread, so parallel tests do not interfere) checks it
//! after one warm-up call.

use multipoint::control::{ControlData, step};
use multipoint::dynamics::{Data as DynData, Model, aba, crba, rnea};
use multipoint::kinematics::{Data, Frame, LinkPoint, LoadOptions, Robot, fk, jacobian_into};
use multipoint::virtual_arm::{VirtualArms, compute_virtual_arms};
use nalgebra::{Isometry3, Matrix6xX, Vector3};
use testkit::allocations;

#[global_allocator]
static GLOBAL: testkit::Counting = testkit::Counting;

fn iiwa() -> Robot {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("robots/iiwa14.urdf");
    Robot::from_urdf_file(path, &LoadOptions::default()).unwrap()
}

#[test]
fn kinematics_and_virtual_arms_do_not_allocate() {
    let robot = iiwa();
    let chain = robot.chain("iiwa_link_0", "iiwa_link_ee").unwrap();
    let mut data = Data::new(&chain);
    let mut j = Matrix6xX::zeros(chain.nq());
    let point = LinkPoint::new(chain.tip(), Vector3::new(0.0, 0.0, 0.05));
    let q = [0.1, 0.6, -0.2, -1.3, 0.3, 0.9, 0.1];
    let mut step = || {
        let poses = fk(&chain, &mut data, &q).unwrap();
        jacobian_into(&chain, poses, &point, Frame::LocalWorldAligned, &mut j).unwrap();
    };
    step();
    assert_eq!(allocations(&mut step), 0, "fk + jacobian_into");
    // The counter sees allocations: the allocating `jacobian` makes one.
    let poses = fk(&chain, &mut data, &q).unwrap();
    let counted = allocations(|| {
        std::hint::black_box(
            multipoint::kinematics::jacobian(&chain, poses, &point, Frame::LocalWorldAligned)
                .unwrap(),
        );
    });
    assert!(counted >= 1, "the counting allocator counts");

    let scenario = multipoint::Scenario::load(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("robots/scenarios/iiwa14_elbow.toml"),
    )
    .unwrap();
    let mut data = Data::new(&scenario.chain);
    let model = &scenario.model;
    let frames: Vec<_> = model
        .points()
        .iter()
        .chain([model.contact()])
        .map(|p| p.frame)
        .collect();
    let mut arms = VirtualArms::with_capacity(&scenario.chain, model.space(), model.max_rows());
    let mut arms_step = || {
        let poses = fk(&scenario.chain, &mut data, &scenario.q).unwrap();
        compute_virtual_arms(&scenario.chain, poses, model.space(), &frames, &mut arms).unwrap();
    };
    arms_step();
    assert_eq!(allocations(&mut arms_step), 0, "compute_virtual_arms");
}

#[test]
fn dynamics_does_not_allocate() {
    let robot = iiwa();
    let chain = robot.chain("iiwa_link_0", "iiwa_link_ee").unwrap();
    let model = Model::new(&chain);
    let mut data = DynData::new(&model);
    let (q, v, a) = ([0.1, 0.6, -0.2, -1.3, 0.3, 0.9, 0.1], [0.3; 7], [0.1; 7]);
    let g = Vector3::new(0.0, 0.0, -9.81);
    let mut step = || {
        rnea(&model, &mut data, &q, &v, &a, &g).unwrap();
        crba(&model, &mut data, &q).unwrap();
        aba(&model, &mut data, &q, &v, &a, &g).unwrap();
    };
    step();
    assert_eq!(allocations(&mut step), 0, "rnea + crba + aba");
}

#[test]
fn distances_to_primitives_do_not_allocate() {
    let scenario = multipoint::Scenario::load(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("robots/scenarios/iiwa14_obstacle.toml"),
    )
    .unwrap();
    let scene = scenario.scene.as_ref().unwrap();
    let mut distances = multipoint::geometry::Distances::new(scene);
    let mut data = Data::new(&scenario.chain);
    let mut step = || {
        let poses = fk(&scenario.chain, &mut data, &scenario.q).unwrap();
        multipoint::geometry::distances(scene, poses, &mut distances).unwrap();
    };
    step();
    assert_eq!(allocations(&mut step), 0, "distances (sphere obstacle)");
}

/// A tick along a trajectory on which the obstacle's point comes and goes (the post is
/// moved out of `within` and back by `set_obstacle_pose`, as perception would), with the
/// per-tick evaluation off and on: once warm, nothing is allocated, and the selection did
/// change (so the test covers the tick whose row count changes). Twice: with the default
/// command options, and with everything of issue 16 on (transition, tank, torque and
/// rate limits, position repulsion, self-motion stiffness) and the contact lost and made
/// again every few ticks (the free-arm stiffness).
#[test]
fn a_control_tick_does_not_allocate_when_obstacle_points_come_and_go() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("robots/scenarios");
    let everything = multipoint::control::RobotOptions {
        position_repulsion: Some(10.0),
        ..multipoint::control::RobotOptions::robot()
    };
    for (name, all_on) in [
        ("iiwa14_obstacle.toml", false),
        ("planar8_obstacle.toml", false),
        ("iiwa14_obstacle.toml", true),
        ("planar8_obstacle.toml", true),
    ] {
        let scenario = multipoint::Scenario::load(root.join(name)).unwrap();
        let model = &if all_on {
            scenario
                .model
                .clone()
                .with_robot(everything.clone())
                .unwrap()
        } else {
            scenario.model.clone()
        };
        let scene = &model.obstacles().unwrap().scene;
        let obstacle = scene.obstacle_name(0).to_owned();
        let home = scenario.scene.as_ref().unwrap();
        // The obstacle's pose in the file, and the same 1 m further out (beyond `within`).
        let mut probe = multipoint::geometry::Distances::new(home);
        let here = *probe.obstacle_pose(0);
        let away = Isometry3::translation(0.0, 0.0, 1.0) * here;
        probe.set_obstacle_pose(0, &away).unwrap();
        let m = model.dof();
        let q0 = scenario.q.clone();
        let qdot = vec![0.01; m];
        let mut data = ControlData::new(model);
        let mut counts = Vec::with_capacity(64);
        let mut q = q0.clone();
        let mut tick = |data: &mut ControlData, k: usize, counts: &mut Vec<usize>| {
            let pose = if (k / 3).is_multiple_of(2) {
                &here
            } else {
                &away
            };
            data.set_obstacle_pose(&obstacle, pose).unwrap();
            data.set_evaluation(k % 2 == 1);
            data.set_contact(k % 5 >= 2);
            for (j, (qj, q0j)) in q.iter_mut().zip(&q0).enumerate() {
                *qj = q0j + 1e-3 * ((k + j) as f64).sin();
            }
            let c = step(model, data, &q, &qdot, &q0).unwrap();
            counts.push(c.chosen_points().len());
        };
        // Warm: both selections and both evaluation settings once.
        for k in 0..8 {
            tick(&mut data, k, &mut counts);
        }
        counts.clear();
        let n = allocations(|| {
            for k in 8..40 {
                tick(&mut data, k, &mut counts);
            }
        });
        assert!(
            counts.contains(&0) && counts.contains(&1),
            "{name}: the selection must change during the test: {counts:?}"
        );
        assert_eq!(n, 0, "{name}: control::step allocated");
    }
}

/// Distances and `select_into` on the iiwa14 post scenario, the post moved every call
/// with `set_obstacle_pose` along a path that takes it out of `within` (and past
/// `within + margin`) and back in, so the selection empties and refills in place.
#[test]
fn distances_and_selection_with_a_moving_obstacle_do_not_allocate() {
    use multipoint::control::{ObstaclePolicy, Selection, select_into};
    use multipoint::geometry::distances;
    let scenario = multipoint::Scenario::load(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("robots/scenarios/iiwa14_obstacle.toml"),
    )
    .unwrap();
    let scene = scenario.scene.as_ref().unwrap();
    let mut out = multipoint::geometry::Distances::new(scene);
    let post = scene.obstacle_index("post").unwrap();
    let start = *out.obstacle_pose(post);
    let policy = ObstaclePolicy::new(0.1, multipoint::kinematics::TaskSpace::Spatial);
    let mut selection = Selection::new(scene);
    let mut data = Data::new(&scenario.chain);
    // The post slides away from the elbow along +y by up to 0.2 m and back, and 6 cm
    // the other way, into the arm (penetrating: EPA).
    let path: Vec<Isometry3<f64>> = (0..60)
        .map(|k| {
            let s = if k < 40 {
                0.2 * (std::f64::consts::PI * k as f64 / 20.0).sin().abs()
            } else {
                -0.003 * (k - 40) as f64
            };
            Isometry3::translation(0.0, s, 0.0) * start
        })
        .collect();
    let mut counts = Vec::new();
    let mut step = |pose: &Isometry3<f64>, counts: &mut Vec<usize>| {
        out.set_obstacle_pose(post, pose).unwrap();
        let poses = fk(&scenario.chain, &mut data, &scenario.q).unwrap();
        distances(scene, poses, &mut out).unwrap();
        select_into(scene, &out, &policy, &mut selection).unwrap();
        counts.push(selection.len());
    };
    counts.reserve(2 * path.len());
    step(&path[0], &mut counts);
    let made = allocations(|| {
        for pose in &path {
            step(pose, &mut counts);
        }
    });
    assert_eq!(made, 0, "distances + select_into, post moving");
    assert!(
        counts.contains(&0) && counts.contains(&1),
        "the selection changes along the path: {counts:?}"
    );
    assert!(
        out.min_distance().unwrap() < 0.0,
        "the post ends inside the arm"
    );
}

/// Distances and `select_into` along a smooth iiwa14 trajectory beside a 9 800-triangle
/// UV-sphere mesh (the geometry bench's `step/iiwa14_mesh10k_track`), the mesh also
/// drifting by 5 mm: no allocation once warm (the candidate lists' storage is made once
/// by `Distances::new`): one 5 s period of the trajectory warms up, the next is counted.
#[test]
fn mesh_distances_along_a_trajectory_do_not_allocate() {
    use multipoint::control::{ObstaclePolicy, Selection, select_into};
    use multipoint::geometry::{Distances, Obstacle, ObstacleShape, Scene, distances};
    let robot = iiwa();
    let chain = robot.chain("iiwa_link_0", "iiwa_link_ee").unwrap();
    let mesh = Obstacle::new("mesh10k", ObstacleShape::uv_sphere(0.2, 50, 100))
        .at(Vector3::new(0.6, 0.1, 0.7), Vector3::new(0.0, 0.0, 0.4));
    let scene = Scene::new(&robot, &chain, &[mesh]).unwrap();
    let start = scene_pose(&scene);
    let mut out = Distances::new(&scene);
    let mut selection = Selection::new(&scene);
    let policy = ObstaclePolicy::new(0.3, multipoint::kinematics::TaskSpace::Spatial);
    let mut data = Data::new(&chain);
    let centre = [0.6, 0.5, 0.3, -0.9, 0.2, 0.6, 0.0];
    let mut q = [0.0; 7];
    let mut min = f64::INFINITY;
    let mut step = |k: usize, min: &mut f64| {
        let t = k as f64 * 1e-3;
        for (j, qj) in q.iter_mut().enumerate() {
            *qj = centre[j] + 0.4 * (std::f64::consts::TAU * 0.2 * t + j as f64).sin();
        }
        let drift = Isometry3::translation(0.0, 0.005 * (t * 0.5).sin(), 0.0);
        out.set_obstacle_pose(0, &(drift * start)).unwrap();
        let poses = fk(&chain, &mut data, &q).unwrap();
        distances(&scene, poses, &mut out).unwrap();
        select_into(&scene, &out, &policy, &mut selection).unwrap();
        *min = min.min(out.min_distance().unwrap());
    };
    for k in 0..5000 {
        step(k, &mut min);
    }
    let made = allocations(|| {
        for k in 5000..10000 {
            step(k, &mut min);
        }
    });
    assert_eq!(made, 0, "mesh distances + select_into along a trajectory");
    assert!(
        min > 0.0 && min < 0.05,
        "the trajectory passes near the mesh without touching it: {min}"
    );
    // Then the mesh (a closed convex UV sphere: a solid) pushed onto the nearest link
    // and on into it by up to 5 cm over 100 steps: penetration depths (EPA), no
    // allocation.
    let nearest = *out
        .pairs()
        .iter()
        .min_by(|a, b| a.distance.total_cmp(&b.distance))
        .unwrap();
    let toward = -nearest.normal;
    let mut deepest = f64::INFINITY;
    let made = allocations(|| {
        for k in 0..100 {
            let push = Isometry3::from_parts(
                nalgebra::Translation3::from(toward * (nearest.distance + 0.0005 * k as f64)),
                nalgebra::UnitQuaternion::identity(),
            );
            out.set_obstacle_pose(0, &(push * start)).unwrap();
            let poses = fk(&chain, &mut data, &q).unwrap();
            distances(&scene, poses, &mut out).unwrap();
            select_into(&scene, &out, &policy, &mut selection).unwrap();
            deepest = deepest.min(out.min_distance().unwrap());
        }
    });
    assert_eq!(made, 0, "mesh distances while penetrating");
    assert!(deepest < -0.01, "the mesh penetrates the arm: {deepest}");
}

/// The scene's pose of obstacle 0 (where a fresh `Distances` starts).
fn scene_pose(scene: &multipoint::geometry::Scene) -> Isometry3<f64> {
    *multipoint::geometry::Distances::new(scene).obstacle_pose(0)
}
