//! The contact on the simulated arm: energy with contact and no damping (conserved to
//! the integrator's order), the damper's one-sidedness, the broad phase (skips far pairs,
//! changes no force), and the stiffness against its flat-face closed form.

use contact::{Contact, ContactData, ContactModel};
use dynamics::Model;
use geometry::{Obstacle, ObstacleShape, Scene};
use kinematics::{Chain, Data, LoadOptions, Robot, TaskSpace, fk};
use nalgebra::Vector3;
use simulation::{Integrator, Simulation};

fn planar3() -> (Robot, Chain) {
    let urdf = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/planar3.urdf");
    let robot = Robot::from_urdf_file(urdf, &LoadOptions::default()).unwrap();
    let chain = robot.chain("base_link", "link3").unwrap();
    (robot, chain)
}

/// A wall 0.1 m above the stretched arm and a ball beside link 2: the arm, turning at
/// 2 rad/s about joint 1 with its other joints free, hits both.
fn scene(robot: &Robot, chain: &Chain) -> Scene {
    let wall = Obstacle::new(
        "wall",
        ObstacleShape::Box {
            size: Vector3::new(2.0, 0.1, 0.1),
        },
    )
    .at(Vector3::new(0.0, 0.2, 0.0), Vector3::new(0.0, 0.0, 0.05));
    let ball = Obstacle::new("ball", ObstacleShape::Sphere { radius: 0.03 })
        .at(Vector3::new(0.45, 0.09, 0.0), Vector3::zeros());
    Scene::new(robot, chain, &[wall, ball]).unwrap()
}

fn run(dt: f64, integrator: Integrator) -> (f64, f64, f64) {
    let (robot, chain) = planar3();
    let contact = ContactModel::new(&chain, scene(&robot, &chain), 1e5, 0.0).unwrap();
    let every = (1e-3 / dt).round() as usize;
    let mut sim = Simulation::new(Model::new(&chain), TaskSpace::Planar)
        .with_joint_force(Box::new(Contact::new(contact)))
        .with_integrator(integrator)
        .with_record_every(every);
    let (q0, v0) = ([0.0; 3], [2.0, 0.0, 0.0]);
    let trace = sim.run(&q0, &v0, 0.4, dt, |_| {}).unwrap();
    let e0 = sim.energy(&q0, &v0).unwrap().total();
    let (mut drift, mut stored) = (0.0f64, 0.0f64);
    for (q, v) in trace.q.iter().zip(&trace.v) {
        let e = sim.energy(q.as_slice(), v.as_slice()).unwrap();
        drift = drift.max((e.total() - e0).abs());
        stored = stored.max(e.joint_forces);
    }
    (drift, e0, stored)
}

/// RK4 with contact and no damping: the contact force is the gradient of `½ k p²`, so
/// the total energy is conserved up to the integrator's error. RK4 is of order 4 on
/// smooth forces; the contact force is continuous but its derivative jumps where a pair
/// starts to touch (`k max(0, p)`), and a step straddling that instant makes an error
/// of order `h²` (the solution's second derivative jumps there). So the drift, made at
/// a finite number of touch-downs, must fall at least 4-fold per halving of the step
/// (order 2; measured: 7-8, order 3; 3.2 allows for where the touch-downs fall within
/// their steps), and be small: at
/// 1e-5 s below 1e-6 of the energy.
#[test]
fn energy_is_conserved_with_contact_to_the_integrators_order() {
    let mut drifts = Vec::new();
    for dt in [4e-5, 2e-5, 1e-5] {
        let (drift, e0, stored) = run(dt, Integrator::Rk4);
        println!(
            "dt {dt:e}: drift {drift:.3e} J of {e0:.3e} J, contact spring up to {stored:.3e} J"
        );
        assert!(
            stored > 0.01 * e0,
            "the arm must press into the obstacles: {stored} J"
        );
        drifts.push((drift, e0));
    }
    for w in drifts.windows(2) {
        assert!(w[0].0 >= 3.2 * w[1].0, "order below 2: {:?}", drifts);
    }
    let (drift, e0) = drifts[2];
    assert!(drift <= 1e-6 * e0, "drift {drift} J of {e0} J");
}

/// The broad phase changes no force: along a swing into the obstacles, a contact that
/// skips queries gives the same generalised forces as one queried at every call (a new
/// `ContactData` each time), skips whole calls while the arm is far, and the far pairs
/// (links far from the obstacle one of them touches) while it touches.
#[test]
fn broad_phase_skips_far_calls_and_changes_no_force() {
    let (robot, chain) = planar3();
    let model = ContactModel::new(&chain, scene(&robot, &chain), 1e5, 50.0).unwrap();
    let mut kept = ContactData::new(&model);
    let mut kin = Data::new(&chain);
    let mut touched = 0;
    for i in 0..400 {
        // Joint 1 sweeps from -0.5 to 0.3 rad: far, then into the wall and the ball.
        let t = i as f64 / 399.0;
        let q = [-0.5 + 0.8 * t, 0.3 * (3.0 * t).sin(), -0.2 * t];
        let v = [0.8, 0.9 * (3.0 * t).cos(), -0.2];
        let poses = fk(&chain, &mut kin, &q).unwrap();
        let mut a = [0.0; 3];
        contact::compute(&model, &mut kept, poses, &q, Some(&v), Some(&mut a)).unwrap();
        let mut fresh = ContactData::new(&model);
        let mut b = [0.0; 3];
        contact::compute(&model, &mut fresh, poses, &q, Some(&v), Some(&mut b)).unwrap();
        touched += usize::from(a.iter().any(|x| x.abs() > 0.0));
        for (x, y) in a.iter().zip(&b) {
            // Both query the same distances when the broad phase does not skip, so the
            // forces are identical; when it skips, both are zero.
            assert_eq!(x.to_bits(), y.to_bits(), "step {i}: {a:?} vs {b:?}");
        }
    }
    let [made, skipped, pairs] = kept.query_counts();
    let all = 400 * kept.pairs().len() as u64;
    println!(
        "calls querying {made}, querying nothing {skipped}; pairs queried {pairs} of {all}; {touched} calls in contact"
    );
    assert!(touched > 10, "the sweep must reach the obstacles");
    assert!(
        skipped > 0,
        "far from the obstacles whole calls are skipped"
    );
    assert!(
        4 * pairs < all,
        "pairs far from the obstacles are skipped while others touch: {pairs} of {all}"
    );
}

/// The damper pushes only: a link leaving an obstacle fast gets no pulling force, and
/// one entering it more than the spring alone.
#[test]
fn damper_never_pulls() {
    let (robot, chain) = planar3();
    // A ball reaching 1 mm into the top of link 1 (as in `compute`'s example).
    let ball = Obstacle::new("ball", ObstacleShape::Sphere { radius: 0.05 })
        .at(Vector3::new(0.15, 0.059, 0.0), Vector3::zeros());
    let scene = Scene::new(&robot, &chain, &[ball]).unwrap();
    let model = ContactModel::new(&chain, scene, 1e5, 100.0).unwrap();
    let mut data = ContactData::new(&model);
    let mut kin = Data::new(&chain);
    let q = [0.0; 3];
    let poses = fk(&chain, &mut kin, &q).unwrap();
    let force = |data: &mut ContactData, v: [f64; 3]| {
        let pairs = contact::compute(&model, data, poses, &q, Some(&v), None).unwrap();
        pairs.iter().map(|p| p.force).fold(0.0, f64::max)
    };
    // Spring alone: 1e5 N/m x 1 mm = 100 N. Turning up at 2 rad/s the witness (x = 0.15 m)
    // enters at 0.3 m/s: +30 N of damping. Turning down at 10 rad/s it leaves at 1.5 m/s:
    // the damper would pull 150 N against the spring's 100, so the force is 0, not -50.
    approx::assert_relative_eq!(force(&mut data, [0.0; 3]), 100.0, max_relative = 1e-6);
    approx::assert_relative_eq!(
        force(&mut data, [2.0, 0.0, 0.0]),
        130.0,
        max_relative = 1e-6
    );
    // Exactly 0: the force is clamped by `max(0, ...)`.
    assert_eq!(force(&mut data, [-10.0, 0.0, 0.0]), 0.0);
}

/// Where a link's edge rests on a flat face (witness fixed on the link, normal fixed),
/// `add_stiffness` (central differences of the exact force) equals the closed form
/// `k g g^T + k p [n · ∂J_w[:, c]/∂q_k]` with `g = J_w^T n`, to the differences'
/// accuracy (1e-6 relative, STYLE.md).
#[test]
fn stiffness_matches_the_flat_face_closed_form() {
    let (robot, chain) = planar3();
    // Link 2's lower far edge 2 mm into a box's top face (see the statics' potential test).
    let floor = Obstacle::new(
        "floor",
        ObstacleShape::Box {
            size: Vector3::new(0.2, 0.1, 0.1),
        },
    )
    .at(Vector3::new(0.6, -0.0574, 0.0), Vector3::zeros());
    let scene = Scene::new(&robot, &chain, &[floor]).unwrap();
    let model = ContactModel::new(&chain, scene, 1e4, 0.0).unwrap();
    let mut data = ContactData::new(&model);
    let q = [0.11, -0.24, 0.31];
    let mut fd = nalgebra::DMatrix::zeros(3, 3);
    contact::add_stiffness(&model, &mut data, &q, &mut fd).unwrap();
    let mut kin = Data::new(&chain);
    let poses = fk(&chain, &mut kin, &q).unwrap();
    let mut closed = nalgebra::DMatrix::zeros(3, 3);
    let mut touching = 0;
    for p in data.pairs().iter().filter(|p| p.penetration > 0.0) {
        touching += 1;
        let point = kinematics::LinkPoint::new(p.link, p.point_link.coords);
        let j = kinematics::jacobian(&chain, poses, &point, kinematics::Frame::LocalWorldAligned)
            .unwrap();
        let h = kinematics::hessian(&chain, poses, &point).unwrap();
        let g: Vec<f64> = (0..3)
            .map(|c| p.normal.dot(&j.fixed_view::<3, 1>(0, c)))
            .collect();
        for k in 0..3 {
            for c in 0..3 {
                closed[(c, k)] += 1e4 * g[c] * g[k]
                    + 1e4 * p.penetration * p.normal.dot(&h[k].fixed_view::<3, 1>(0, c));
            }
        }
    }
    assert_eq!(touching, 2, "links 2 and 3 rest on the face");
    approx::assert_relative_eq!(fd, closed, epsilon = 1e-6 * closed.amax());
}
