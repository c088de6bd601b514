//! The controller against its parts computed independently (kinematics, virtual arms,
//! solver, dynamics), the builder's errors, and the controller driving a simulation to the
//! statics it promises.

use approx::assert_relative_eq;
use control::{
    ControlData, ControlModel, Controller, Error, Field, ObstaclePolicy, Part, RobotOptions,
    TargetSpec,
};
use geometry::{Obstacle, ObstacleShape, Scene};
use kinematics::{Chain, Frame, LinkPoint, LoadOptions, Robot, TaskSpace, fk, jacobian};
use nalgebra::{DMatrix, DVector, Isometry3, Rotation3, Vector3};
use solver::{Arms, Method};
use virtual_arm::{VirtualArms, compute_virtual_arms};

fn robot(name: &str) -> Robot {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../robots")
        .join(name);
    Robot::from_urdf_file(path, &LoadOptions::default()).expect("shipped robot")
}

fn diagonal(v: &[f64]) -> DMatrix<f64> {
    DMatrix::from_diagonal(&DVector::from_column_slice(v))
}

const IIWA_Q: [f64; 7] = [0.0, 0.6, 0.0, -1.3, 0.0, 0.9, 0.0];

/// The iiwa with the contact, an object and the elbow point (6 + 1 rows on 7 joints),
/// gravity compensated, and optionally the post obstacle of `iiwa14_obstacle.toml`.
fn iiwa_model(method: Method, post: bool) -> (Robot, ControlModel) {
    let robot = robot("iiwa14.urdf");
    let chain = robot.chain("iiwa_link_0", "iiwa_link_ee").unwrap();
    let mut builder = ControlModel::builder(chain.clone(), TaskSpace::Spatial)
        .contact(
            Vector3::new(0.0, 0.0, 0.02),
            Rotation3::from_euler_angles(0.1, -0.2, 0.3),
            TargetSpec::diagonal(&[0.002, 0.002, 0.001, 0.1, 0.1, 0.1]),
        )
        .object_compliance(diagonal(&[0.004, 0.004, 0.002, 0.2, 0.2, 0.2]))
        .method(method)
        .damping(DMatrix::identity(7, 7) * 2.0)
        .gravity_compensation(Vector3::new(0.0, 0.0, -9.81))
        // The bare law of eq. (32): these tests check it against its parts.
        .robot(RobotOptions::off());
    if post {
        let post = Obstacle::new("post", ObstacleShape::Sphere { radius: 0.05 })
            .at(Vector3::new(0.237, 0.17, 0.71), Vector3::zeros());
        let scene = Scene::new(&robot, &chain, &[post]).unwrap();
        builder = builder.obstacles(
            scene,
            ObstaclePolicy::new(0.1, TaskSpace::Spatial),
            TargetSpec::diagonal(&[0.0005]).rows(&[0]),
        );
    } else {
        builder = builder.point(
            "elbow",
            "iiwa_link_4",
            Vector3::new(0.0, 0.0, 0.0),
            Rotation3::from_euler_angles(0.0, 0.4, 0.0),
            TargetSpec::diagonal(&[0.0005]).rows(&[0]),
        );
    }
    (robot, builder.build().unwrap())
}

/// `step` is its parts: the virtual arms of the model's points (built here with
/// virtual-arm), the solver's `K_j` of the same problem, and eq. (32) with RNEA's `g(q)`.
#[test]
fn a_tick_is_the_virtual_arms_the_solver_and_eq_32() {
    for method in Method::ALL {
        let (_, model) = iiwa_model(method, false);
        let chain = model.chain();
        let mut data = ControlData::new(&model);
        let q: Vec<f64> = IIWA_Q.iter().map(|v| v + 0.05).collect();
        let qdot = [0.3, -0.2, 0.1, 0.4, -0.5, 0.2, 0.1];
        let command = control::step(&model, &mut data, &q, &qdot, &IIWA_Q).unwrap();

        let mut kd = kinematics::Data::new(chain);
        let poses = fk(chain, &mut kd, &q).unwrap();
        let frames = [model.points()[0].frame, model.contact().frame];
        let mut arms = VirtualArms::with_capacity(chain, TaskSpace::Spatial, 7);
        compute_virtual_arms(chain, poses, TaskSpace::Spatial, &frames, &mut arms).unwrap();
        let view = Arms {
            j0: &arms.j0,
            j1: &arms.j1,
            a: &arms.a,
            jm: &arms.jm,
        };
        let solution = solver::solve(model.problem(0), &view, method).unwrap();
        assert_eq!(
            command.joint_stiffness(),
            &solution.joint_stiffness,
            "{method}"
        );
        assert_eq!(command.realizable(), solution.realizable, "{method}");
        assert_eq!(command.bounded(), solution.evaluation.bounded, "{method}");
        assert!(
            command.evaluation().is_none(),
            "evaluation is off by default"
        );

        let dm = dynamics::Model::new(chain);
        let mut dd = dynamics::Data::new(&dm);
        let g = dynamics::gravity_torque(&dm, &mut dd, &q, &Vector3::new(0.0, 0.0, -9.81))
            .unwrap()
            .clone();
        let dq = DVector::from_iterator(7, q.iter().zip(&IIWA_Q).map(|(a, b)| a - b));
        let expected = -&solution.joint_stiffness * dq
            - model.damping() * DVector::from_column_slice(&qdot)
            + g;
        assert_relative_eq!(command.tau(), &expected, epsilon = 1e-9 * expected.amax());
    }
}

/// `apply` holds the gains of the last step; `joint_stiffness` is the step's `K_j`.
/// `step_at` on the caller's forward pass is `step`: the same points, `K_j` (the same
/// arithmetic on the same poses: bit for bit) and torque (the gravity compensation reads
/// the pass's sines and cosines, made by double-angle formulas: equal to a few ulps of
/// the largest torque, bound 1e-12 N m on gravity torques of ~10 N m). And it reads those
/// poses, not a pass of its own: handed the poses of another configuration, it answers
/// for that one (the selection and `K_j` of `step` there). The simulator's sample
/// (`ControlLaw::sample_at`) is that tick.
#[test]
fn step_at_is_step_on_the_callers_forward_pass() {
    use simulation::ControlLaw;
    let (_, model) = iiwa_model(Method::Paper, true);
    let chain = model.chain().clone();
    let q = [0.1, 0.7, -0.1, -1.2, 0.1, 0.8, 0.1];
    let other_q = [0.0, 0.65, 0.0, -1.25, 0.0, 0.85, 0.0];
    let qdot = [0.1, -0.2, 0.3, 0.0, 0.1, -0.1, 0.2];
    let expect = |at: &[f64]| {
        let mut own = ControlData::new(&model);
        control::step(&model, &mut own, at, &qdot, &IIWA_Q)
            .unwrap()
            .clone()
    };
    let (expected, expected_other) = (expect(&q), expect(&other_q));
    assert_ne!(expected.joint_stiffness(), expected_other.joint_stiffness());
    let mut kin = kinematics::Data::new(&chain);
    let mut shared = ControlData::new(&model);
    let poses = fk(&chain, &mut kin, &q).unwrap();
    let got = control::step_at(&model, &mut shared, poses, &q, &qdot, &IIWA_Q).unwrap();
    assert_eq!(got.joint_stiffness(), expected.joint_stiffness());
    assert_eq!(got.chosen_points(), expected.chosen_points());
    assert!(!got.chosen_points().is_empty(), "the post is within 0.1 m");
    assert_relative_eq!(got.tau(), expected.tau(), epsilon = 1e-12);
    // The poses of `other_q` with `q` as the configuration: K_j and the points are
    // other_q's (only eq. 32's `q - q_d` reads `q`).
    let mut other_kin = kinematics::Data::new(&chain);
    let other = fk(&chain, &mut other_kin, &other_q).unwrap();
    let got = control::step_at(&model, &mut shared, other, &q, &qdot, &IIWA_Q).unwrap();
    assert_eq!(got.joint_stiffness(), expected_other.joint_stiffness());
    assert_eq!(got.chosen_points(), expected_other.chosen_points());
    // Poses of another chain are refused, naming them.
    let short = robot("iiwa14.urdf")
        .chain("iiwa_link_0", "iiwa_link_3")
        .unwrap();
    let mut short_kin = kinematics::Data::new(&short);
    let wrong = fk(&short, &mut short_kin, &[0.0; 3]).unwrap();
    assert!(matches!(
        control::step_at(&model, &mut shared, wrong, &q, &qdot, &IIWA_Q),
        Err(Error::Input(numeric::InputError::Dimension {
            what: "poses (segments)",
            ..
        }))
    ));
    // The controller's sample on the simulator's pass is that tick.
    let mut controller = Controller::new(model.clone(), &IIWA_Q).unwrap();
    controller.sample_at(0.0, &q, &qdot, other).unwrap();
    assert_eq!(
        controller.data().command().joint_stiffness(),
        expected_other.joint_stiffness()
    );
}

#[test]
fn apply_holds_the_last_gains() {
    let (_, model) = iiwa_model(Method::Paper, false);
    let mut data = ControlData::new(&model);
    let q1 = IIWA_Q;
    let q2: Vec<f64> = IIWA_Q.iter().map(|v| v + 0.1).collect();
    let k1 = control::step(&model, &mut data, &q1, &[0.0; 7], &IIWA_Q)
        .unwrap()
        .joint_stiffness()
        .clone();
    let held = control::apply(&model, &mut data, &q2, &[0.0; 7], &IIWA_Q)
        .unwrap()
        .clone();
    assert_eq!(held.joint_stiffness(), &k1);
    let stepped = control::step(&model, &mut data, &q2, &[0.0; 7], &IIWA_Q)
        .unwrap()
        .clone();
    assert!(
        (stepped.joint_stiffness() - &k1).amax() > 1e-6 * k1.amax(),
        "K_j depends on q"
    );
    // The torque difference is the K_j difference acting on q - q_d (same g(q), same qdot).
    let dq = DVector::from_element(7, 0.1);
    let expected = -(stepped.joint_stiffness() - &k1) * dq;
    assert_relative_eq!(stepped.tau() - held.tau(), expected, epsilon = 1e-9);
    let k2 = control::joint_stiffness(&model, &mut data, &q2).unwrap();
    assert_eq!(k2, stepped.joint_stiffness());
}

/// The post chooses an elbow point while it is near and none once perception moves it
/// away; without the point the tick solves the contact alone.
#[test]
fn moving_the_obstacle_changes_the_points() {
    let (_, model) = iiwa_model(Method::Paper, true);
    let mut data = ControlData::new(&model);
    let near = control::step(&model, &mut data, &IIWA_Q, &[0.0; 7], &IIWA_Q)
        .unwrap()
        .clone();
    assert_eq!(near.chosen_points().len(), 1);
    let p = near.chosen_points()[0];
    assert!(p.distance > 0.0 && p.distance < 0.1, "{}", p.distance);
    assert_eq!(model.obstacle_point_name(p.obstacle), "near_post");
    // The point frame's first axis is the normal toward the post.
    assert_relative_eq!(p.rotation * Vector3::x(), p.normal, epsilon = 1e-12);

    data.set_obstacle_pose("post", &Isometry3::translation(2.0, 2.0, 2.0))
        .unwrap();
    let far = control::step(&model, &mut data, &IIWA_Q, &[0.0; 7], &IIWA_Q)
        .unwrap()
        .clone();
    assert!(far.chosen_points().is_empty());
    // Contact only: K_j = J_m^T (K*_c - K_o) J_m (METHOD.md sec. 3).
    let chain = model.chain();
    let mut kd = kinematics::Data::new(chain);
    let poses = fk(chain, &mut kd, &IIWA_Q).unwrap();
    let c = model.contact().frame;
    let jm = jacobian(chain, poses, &c.point, Frame::Oriented(c.rotation)).unwrap();
    let jm = DMatrix::from_fn(6, 7, |r, k| jm[(r, k)]);
    let k_star = diagonal(&[1.0 / 0.002, 1.0 / 0.002, 1.0 / 0.001, 10.0, 10.0, 10.0]);
    let expected = jm.transpose() * (k_star - model.object_stiffness().unwrap()) * &jm;
    assert_relative_eq!(
        far.joint_stiffness(),
        &expected,
        epsilon = 1e-9 * expected.amax()
    );
    assert!(matches!(
        data.set_obstacle_pose("pillar", &Isometry3::identity()),
        Err(Error::UnknownObstacle { .. })
    ));
    let nan = Isometry3::translation(f64::NAN, 0.0, 0.0);
    assert!(data.set_obstacle_pose("post", &nan).is_err());
}

/// With the evaluation on, the command carries the solver's evaluation of its `K_j`.
#[test]
fn the_evaluation_is_the_solvers() {
    for method in [Method::Paper, Method::Exact] {
        let (_, model) = iiwa_model(method, true);
        let mut data = ControlData::new(&model);
        data.set_evaluation(true);
        let command = control::step(&model, &mut data, &IIWA_Q, &[0.0; 7], &IIWA_Q)
            .unwrap()
            .clone();
        let e = command.evaluation().expect("asked for");
        let solution = control::solve(&model, &mut data, &IIWA_Q).unwrap();
        assert_eq!(e, &solution.evaluation, "{method}");
        assert!(e.bounded && e.stable, "{method}");
        if method == Method::Exact {
            // 6 + 1 rows on 7 joints, A of full row rank: the true compliance is the
            // target (METHOD.md sec. 5); the paper's model only approximates it.
            assert!(
                e.compliance_error.unwrap() < 1e-9,
                "{:?}",
                e.compliance_error
            );
        }
    }
}

#[test]
fn tick_inputs_are_checked() {
    let (_, model) = iiwa_model(Method::Paper, false);
    let mut data = ControlData::new(&model);
    assert!(matches!(
        control::step(&model, &mut data, &[0.0; 6], &[0.0; 7], &IIWA_Q),
        Err(Error::Input(numeric::InputError::Dimension {
            what: "q",
            expected: 7,
            got: 6
        }))
    ));
    let mut q = IIWA_Q;
    q[3] = f64::NAN;
    assert!(matches!(
        control::step(&model, &mut data, &q, &[0.0; 7], &IIWA_Q),
        Err(Error::Input(numeric::InputError::NonFinite {
            what: "q",
            index: 3
        }))
    ));
    assert!(matches!(
        control::apply(&model, &mut data, &IIWA_Q, &[0.0; 7], &[0.0; 8]),
        Err(Error::Input(numeric::InputError::Dimension {
            what: "q_d",
            ..
        }))
    ));
    assert!(Controller::new(model, &[f64::INFINITY; 7]).is_err());
}

fn planar8() -> Chain {
    robot("planar8.urdf").chain("base_link", "link8").unwrap()
}

/// A valid planar builder to break one input at a time.
fn planar_builder() -> control::ControlModelBuilder {
    ControlModel::builder(planar8(), TaskSpace::Planar)
        .contact(
            Vector3::new(0.2, 0.0, 0.0),
            Rotation3::identity(),
            TargetSpec::diagonal(&[0.001, 0.005, 0.005]),
        )
        .object_compliance(diagonal(&[0.001, 0.005, 0.006]))
        .point(
            "mid",
            "link4",
            Vector3::new(0.1, 0.0, 0.0),
            Rotation3::identity(),
            TargetSpec::diagonal(&[0.005, 0.001, 0.001]),
        )
}

fn field_of(r: control::Result<ControlModel>) -> (Field, String) {
    match r {
        Err(Error::Field { field, message }) => (field, message),
        other => panic!("expected a field error, got {other:?}"),
    }
}

#[test]
fn the_builder_names_the_input_at_fault() {
    assert!(planar_builder().build().is_ok());
    let point = |name: &str, part| Field::Point {
        name: name.into(),
        part,
    };
    let cases: Vec<(control::ControlModelBuilder, Field, &str)> = vec![
        (
            ControlModel::builder(planar8(), TaskSpace::Planar),
            Field::Contact(Part::Offset),
            "not given",
        ),
        (
            planar_builder().point(
                "ghost",
                "link44",
                Vector3::zeros(),
                Rotation3::identity(),
                TargetSpec::diagonal(&[0.01, 0.01, 0.01]),
            ),
            point("ghost", Part::Link),
            "link44",
        ),
        (
            planar_builder().point(
                "mid",
                "link3",
                Vector3::zeros(),
                Rotation3::identity(),
                TargetSpec::diagonal(&[0.01, 0.01, 0.01]),
            ),
            point("mid", Part::Name),
            "two points",
        ),
        (
            planar_builder().point(
                "contact",
                "link3",
                Vector3::zeros(),
                Rotation3::identity(),
                TargetSpec::diagonal(&[0.01, 0.01, 0.01]),
            ),
            point("contact", Part::Name),
            "reserved",
        ),
        (
            planar_builder().point(
                "nan",
                "link3",
                Vector3::new(0.0, f64::NAN, 0.0),
                Rotation3::identity(),
                TargetSpec::diagonal(&[0.01, 0.01, 0.01]),
            ),
            point("nan", Part::Offset),
            "non-finite",
        ),
        (
            planar_builder().point(
                "tilted",
                "link3",
                Vector3::zeros(),
                Rotation3::from_euler_angles(0.3, 0.0, 0.0),
                TargetSpec::diagonal(&[0.01, 0.01, 0.01]),
            ),
            point("tilted", Part::Rotation),
            "about z",
        ),
        (
            planar_builder().point(
                "rows",
                "link3",
                Vector3::zeros(),
                Rotation3::identity(),
                TargetSpec::diagonal(&[0.01, 0.01]).rows(&[0, 3]),
            ),
            point("rows", Part::Rows),
            "below the task dimension",
        ),
        (
            planar_builder().point(
                "size",
                "link3",
                Vector3::zeros(),
                Rotation3::identity(),
                TargetSpec::diagonal(&[0.01, 0.01]),
            ),
            point("size", Part::Compliance),
            "expected 3 x 3",
        ),
        (
            planar_builder().point(
                "indefinite",
                "link3",
                Vector3::zeros(),
                Rotation3::identity(),
                TargetSpec::diagonal(&[0.01, -0.01, 0.01]),
            ),
            point("indefinite", Part::Compliance),
            "positive definite",
        ),
        (
            planar_builder().point(
                "weight",
                "link3",
                Vector3::zeros(),
                Rotation3::identity(),
                TargetSpec::diagonal(&[0.01, 0.01, 0.01])
                    .weights(DVector::from_row_slice(&[1.0, 0.0, 1.0])),
            ),
            point("weight", Part::Weight),
            "nonzero",
        ),
        (
            planar_builder().object_compliance(diagonal(&[0.001, 0.005])),
            Field::Object,
            "expected 3 x 3",
        ),
        (
            planar_builder().object_compliance(diagonal(&[0.001, 0.0, 0.006])),
            Field::Object,
            "positive definite",
        ),
        (
            planar_builder().damping(DMatrix::identity(7, 7)),
            Field::Damping,
            "expected 8 x 8",
        ),
        (
            planar_builder().damping(DMatrix::from_element(8, 8, f64::NAN)),
            Field::Damping,
            "non-finite",
        ),
        (
            planar_builder().gravity_compensation(Vector3::new(0.0, f64::NAN, 0.0)),
            Field::Gravity,
            "non-finite",
        ),
        (
            planar_builder().options(solver::Options {
                rank_tolerance: 2.0,
                ..solver::Options::default()
            }),
            Field::Options,
            "rank_tolerance",
        ),
    ];
    for (builder, field, words) in cases {
        let (got, message) = field_of(builder.build());
        assert_eq!(got, field, "{message}");
        assert!(message.contains(words), "{field}: {message}");
    }
}

/// The controller drives the simulator to the statics it promises: with the gains held
/// and no object, a small force at the tip settles at `C_true f` (METHOD.md sec. 5; with
/// active stiffness `K_j = J^T K* J` on this 3-joint arm, `C_true = C*`).
#[test]
fn a_small_force_settles_at_the_linear_prediction() {
    use dynamics::{ExternalForce, Model};
    use simulation::{Simulation, TrackedPoint};
    let chain = robot("planar3.urdf").chain("base_link", "link3").unwrap();
    let q0 = [0.4, 0.9, -0.6];
    let frame = Rotation3::from_axis_angle(&Vector3::z_axis(), 0.5);
    let model = ControlModel::builder(chain.clone(), TaskSpace::Planar)
        .contact(
            Vector3::new(0.2, 0.0, 0.0),
            frame,
            TargetSpec::diagonal(&[1.0 / 400.0, 1.0 / 200.0, 1.0 / 20.0]),
        )
        .method(Method::ActiveStiffness)
        .damping(DMatrix::identity(3, 3) * 2.0)
        .build()
        .unwrap();
    let tip = LinkPoint::new(chain.tip(), Vector3::new(0.2, 0.0, 0.0));
    let f = DVector::from_row_slice(&[0.2, -0.1, 0.01]);
    let mut data = ControlData::new(&model);
    let predicted = control::solve(&model, &mut data, &q0)
        .unwrap()
        .evaluation
        .true_compliance
        .unwrap()
        * &f;
    assert_relative_eq!(
        predicted,
        diagonal(&[1.0 / 400.0, 1.0 / 200.0, 1.0 / 20.0]) * &f,
        max_relative = 1e-9
    );
    let controller = Controller::new(model, &q0).unwrap().with_held_gains(true);
    let mut sim = Simulation::new(Model::new(&chain), TaskSpace::Planar)
        .with_controller(Box::new(controller))
        .with_force(ExternalForce {
            point: tip,
            rotation: frame,
            value: f.clone(),
            start: 0.0,
        })
        .unwrap()
        .with_tracked(TrackedPoint {
            name: "tip".into(),
            point: tip,
            rotation: frame,
        })
        .unwrap()
        .with_record_every(1000);
    let trace = sim.run(&q0, &[0.0; 3], 8.0, 1e-3, |_| {}).unwrap();
    let settled = &trace.displacement[trace.len() - 1][0];
    // The force is small (displacements of 0.5 mm and 0.5 mrad): the nonlinear terms are
    // of order |d|^2 / (link length |d|) ~ 1e-3 relative, well under the 1 % bound.
    for r in 0..3 {
        let err = (settled[r] - predicted[r]).abs() / predicted[r].abs();
        assert!(
            err < 0.01,
            "row {r}: settled {} vs predicted {}",
            settled[r],
            predicted[r]
        );
    }
    assert!(trace.v[trace.len() - 1].norm() < 1e-6, "it has settled");
}
