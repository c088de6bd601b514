//! The statics' force balance against finite differences (STYLE.md recipe: central
//! h = 1e-6, rel. tol. 1e-6): the force is minus the gradient of the potential, S is the
//! Jacobian of minus the force (and, with a potential, symmetric: a Hessian), for every
//! term (controller spring, gravity less a partial compensation, the object's full
//! nonlinear spring, constant wrenches, obstacle contact), on the planar 8-link arm and
//! the spatial iiwa, away from the desired configuration so every term is loaded.

use approx::assert_relative_eq;
use control::{ControlModel, TargetSpec};
use dynamics::ExternalForce;
use geometry::{Obstacle, ObstacleShape, Scene};
use kinematics::{LinkPoint, LoadOptions, Robot, TaskSpace};
use nalgebra::{DMatrix, DVector, Rotation3, Vector3};
use simulation::Object;
use statics::{Gains, StaticsData, StaticsModel, evaluate};

const H: f64 = 1e-6;
const TOL: f64 = 1e-6;

fn robot(name: &str) -> Robot {
    let urdf = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../robots")
        .join(format!("{name}.urdf"));
    Robot::from_urdf_file(urdf, &LoadOptions::default()).unwrap()
}

fn diag(v: &[f64]) -> DMatrix<f64> {
    DMatrix::from_diagonal(&DVector::from_column_slice(v))
}

/// The planar 8-link two-point case (robots/scenarios/planar8_two_point.toml), with a
/// 5 N push at link 4, 10 N at the contact, and gravity half compensated.
#[allow(
    clippy::approx_constant,
    reason = "1.0472 is the scenario file's joint angle as written, not pi/3"
)]
fn planar8(method: solver::Method) -> (StaticsModel, Vec<f64>) {
    let robot = robot("planar8");
    let chain = robot.chain("base_link", "link8").unwrap();
    let q_d = vec![
        1.0472, -0.3491, -0.3491, -0.3491, -0.3491, -0.3491, -0.3491, -0.3491,
    ];
    let link4 = chain.link_id("link4").unwrap();
    let control = ControlModel::builder(chain.clone(), TaskSpace::Planar)
        .contact(
            Vector3::new(0.2, 0.0, 0.0),
            Rotation3::identity(),
            TargetSpec::diagonal(&[0.001, 0.005, 0.005]),
        )
        .point(
            "link4_mid",
            "link4",
            Vector3::new(0.1, 0.0, 0.0),
            Rotation3::identity(),
            TargetSpec::diagonal(&[0.005, 0.001, 0.001]),
        )
        .object_compliance(diag(&[0.001, 0.005, 0.006]))
        .gravity_compensation(Vector3::new(0.0, -5.0, 0.0))
        .method(method)
        .build()
        .unwrap();
    let k_o = control.object_stiffness().unwrap().clone();
    let contact = LinkPoint::new(chain.tip(), Vector3::new(0.2, 0.0, 0.0));
    let model = StaticsModel::new(control, &q_d)
        .unwrap()
        .with_object(Object::new(contact, Rotation3::identity(), TaskSpace::Planar, k_o).unwrap())
        .unwrap()
        .with_gravity(Vector3::new(0.0, -9.81, 0.0))
        .unwrap()
        .with_force(&ExternalForce {
            point: LinkPoint::new(link4, Vector3::new(0.1, 0.0, 0.0)),
            rotation: Rotation3::identity(),
            value: DVector::from_column_slice(&[-5.0, -5.0, 0.0]),
            start: 0.0,
        })
        .unwrap()
        .with_force(&ExternalForce {
            point: contact,
            rotation: Rotation3::from_axis_angle(&Vector3::z_axis(), 0.3),
            value: DVector::from_column_slice(&[10.0, -10.0, 0.0]),
            start: 0.0,
        })
        .unwrap();
    (model, q_d)
}

/// The iiwa pressing on a full 6 x 6 object (robots/scenarios/iiwa14_elbow.toml, the
/// task frame turned so the spring couples rows), gravity uncompensated, a force at the
/// elbow.
fn iiwa(gains: Gains) -> (StaticsModel, Vec<f64>) {
    let robot = robot("iiwa14");
    let chain = robot.chain("iiwa_link_0", "iiwa_link_ee").unwrap();
    let q_d = vec![0.0, 0.6, 0.0, -1.3, 0.0, 0.9, 0.0];
    let task = Rotation3::from_euler_angles(0.2, -0.3, 0.5);
    let elbow = chain.link_id("iiwa_link_4").unwrap();
    let control = ControlModel::builder(chain.clone(), TaskSpace::Spatial)
        .contact(
            Vector3::zeros(),
            task,
            TargetSpec::diagonal(&[0.002, 0.002, 0.001, 0.1, 0.1, 0.1]),
        )
        .point(
            "elbow",
            "iiwa_link_4",
            Vector3::zeros(),
            Rotation3::from_euler_angles(0.0, 0.0, std::f64::consts::FRAC_PI_2),
            TargetSpec::diagonal(&[0.0005]).rows(&[0]),
        )
        .object_compliance(diag(&[0.004, 0.004, 0.002, 0.2, 0.2, 0.2]))
        .build()
        .unwrap();
    let k_o = control.object_stiffness().unwrap().clone();
    let tip = LinkPoint::new(chain.tip(), Vector3::zeros());
    let model = StaticsModel::new(control, &q_d)
        .unwrap()
        .with_gains(gains)
        .with_object(Object::new(tip, task, TaskSpace::Spatial, k_o).unwrap())
        .unwrap()
        .with_gravity(Vector3::new(0.0, 0.0, -9.81))
        .unwrap()
        .with_force(&ExternalForce {
            point: LinkPoint::new(elbow, Vector3::zeros()),
            rotation: Rotation3::identity(),
            value: DVector::from_column_slice(&[3.0, 10.0, -2.0, 0.0, 0.0, 0.0]),
            start: 0.0,
        })
        .unwrap();
    (model, q_d)
}

/// A configuration 0.05-0.2 rad away from `q_d` in every joint, so the object's rotation
/// error is far from zero and its Jacobian's derivative matters.
fn away(q_d: &[f64]) -> Vec<f64> {
    q_d.iter()
        .enumerate()
        .map(|(i, q)| q + 0.05 + 0.15 * ((i as f64) * 1.7).sin().abs())
        .collect()
}

fn force(model: &StaticsModel, data: &mut StaticsData, q: &[f64]) -> DVector<f64> {
    evaluate(model, data, q, false).unwrap().force.clone()
}

/// S against central differences of the force; and, with a potential, the force
/// against central differences of it and S's symmetry.
/// `symmetry`: the tolerance of S's symmetry relative to its largest entry (1e-12 where S
/// is analytic; the contact's stiffness is central differences, good to `TOL`).
fn check(model: &StaticsModel, q: &[f64], symmetry: f64) {
    let mut data = StaticsData::new(model);
    let e = evaluate(model, &mut data, q, true).unwrap().clone();
    let m = q.len();
    let mut fd_s = DMatrix::zeros(m, m);
    let mut fd_grad = DVector::zeros(m);
    for k in 0..m {
        let mut plus = q.to_vec();
        plus[k] += H;
        let mut minus = q.to_vec();
        minus[k] -= H;
        let (fp, fm) = (
            force(model, &mut data, &plus),
            force(model, &mut data, &minus),
        );
        fd_s.set_column(k, &(-(fp - fm) / (2.0 * H)));
        if e.potential.is_some() {
            let vp = evaluate(model, &mut data, &plus, false)
                .unwrap()
                .potential
                .unwrap();
            let vm = evaluate(model, &mut data, &minus, false)
                .unwrap()
                .potential
                .unwrap();
            fd_grad[k] = (vp - vm) / (2.0 * H);
        }
    }
    let s_scale = e.stiffness.amax();
    assert_relative_eq!(e.stiffness, fd_s, epsilon = TOL * s_scale);
    if e.potential.is_some() {
        assert_relative_eq!(-&e.force, fd_grad, epsilon = TOL * e.scale);
        assert_relative_eq!(
            e.stiffness,
            e.stiffness.transpose(),
            epsilon = symmetry * s_scale
        );
    }
}

#[test]
fn planar_force_is_minus_the_gradient_and_stiffness_its_hessian() {
    for method in [solver::Method::Paper, solver::Method::Exact] {
        let (model, q_d) = planar8(method);
        let q = away(&q_d);
        assert!(StaticsData::new(&model).evaluation().potential.is_none());
        let mut data = StaticsData::new(&model);
        assert!(
            evaluate(&model, &mut data, &q, false)
                .unwrap()
                .potential
                .is_some()
        );
        check(&model, &q, 1e-12);
    }
}

#[test]
fn spatial_force_is_minus_the_gradient_and_stiffness_its_hessian() {
    let (model, q_d) = iiwa(Gains::Held);
    check(&model, &away(&q_d), 1e-12);
}

/// With `K_j(q)` re-solved there is no potential; S (its `∂K_j/∂q` part itself by
/// central differences) is still the Jacobian of the force balance, not symmetric.
#[test]
fn resolved_gains_stiffness_is_the_jacobian_of_the_force_balance() {
    let (model, q_d) = iiwa(Gains::Resolved);
    let q = away(&q_d);
    let mut data = StaticsData::new(&model);
    let e = evaluate(&model, &mut data, &q, true).unwrap().clone();
    assert!(e.potential.is_none());
    let asymmetry = (&e.stiffness - e.stiffness.transpose()).amax() / e.stiffness.amax();
    assert!(
        asymmetry > 1e-6,
        "a re-solved K_j gives an unsymmetric S: {asymmetry}"
    );
    check(&model, &q, 1e-12);
}

/// planar3 with a box whose top face the edges of links 2 and 3 dip into (the contact
/// crate's tests check its stiffness against the closed form there).
fn planar3_contact() -> (StaticsModel, Vec<f64>) {
    let robot = robot("planar3");
    let chain = robot.chain("base_link", "link3").unwrap();
    let q_d = vec![0.1, -0.25, 0.3];
    let control = ControlModel::builder(chain.clone(), TaskSpace::Planar)
        .contact(
            Vector3::new(0.2, 0.0, 0.0),
            Rotation3::identity(),
            TargetSpec::diagonal(&[0.01, 0.01, 0.1]),
        )
        .method(solver::Method::ActiveStiffness)
        .build()
        .unwrap();
    // At q = q_d + 0.01 link 2 runs from (0.298, 0.033) down at -0.13 rad, its lower far
    // edge at (0.545, -0.0094), and link 3 turns up from (0.546, 0.0005), its lower near
    // edge at (0.548, -0.0093): the box's top face at y = -0.0074 cuts about 2 mm into
    // both edges (each along z, so every point of it has the same planar Jacobian).
    let floor = Obstacle::new(
        "floor",
        ObstacleShape::Box {
            size: Vector3::new(0.2, 0.1, 0.1),
        },
    )
    .at(Vector3::new(0.6, -0.0574, 0.0), Vector3::zeros());
    let scene = Scene::new(&robot, &chain, &[floor]).unwrap();
    let contact = contact::ContactModel::new(&chain, scene, 1e4, 0.0).unwrap();
    let model = StaticsModel::new(control, &q_d)
        .unwrap()
        .with_contact(contact);
    (model, q_d)
}

#[test]
fn contact_force_is_minus_the_gradient_of_its_potential() {
    let (model, q_d) = planar3_contact();
    let q: Vec<f64> = q_d.iter().map(|q| q + 0.01).collect();
    let mut data = StaticsData::new(&model);
    assert!(
        evaluate(&model, &mut data, &q, false)
            .unwrap()
            .potential
            .is_some()
    );
    let pen = data.contact().unwrap().max_penetration();
    assert!((1e-3..3e-3).contains(&pen), "penetration {pen} m");
    check(&model, &q, TOL);
}
