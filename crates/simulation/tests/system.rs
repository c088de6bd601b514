//! [`simulation::System`]: the closed chain described once. Its passive force and the
//! damping of its linearisation are two views of one description and must agree; a
//! tracked point's displacement is the pose error of its frame.

use dynamics::{ExternalForce, Model};
use kinematics::{Data, Frame, LinkPoint, LoadOptions, Robot, TaskSpace, fk, jacobian};
use nalgebra::{DMatrix, DVector, Rotation3, Vector3, dvector};
use simulation::{ForceScratch, Object, System, TrackedPoint};

fn robot(name: &str, edit: impl Fn(String) -> String) -> Robot {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../../robots/{name}.urdf"));
    let text = edit(std::fs::read_to_string(path).unwrap());
    Robot::from_urdf_str(&text, &LoadOptions::default()).unwrap()
}

/// At the rest pose the object spring is unstretched, so the passive force at velocity
/// `v` is the damping alone: `-(diag(d) + E^T D_o E) v`, which is what
/// `System::passive_damping` (the linearised chain's damping, for the decay) says. The
/// two are computed along different paths (the simulator's `LocalWorldAligned` Jacobian
/// through `∂e/∂q` with `log`'s Jacobian, the linearisation's task-frame Jacobian), so
/// this ties them to one description. Bound: the spring's residue at rest is `K_o`
/// times the round-off of `log(R R^T)` (~1e-16 rad) and the products round to
/// `~10 eps` of `|D| |J|^2 |v|`: 1e-12 of that scale leaves a wide margin while a
/// missing term (the joint damping, a row, the task rotation) is of order one.
#[test]
fn passive_force_at_rest_is_the_passive_damping() {
    // The iiwa with URDF joint damping on every joint.
    let robot = robot("iiwa14", |t| {
        t.replace(
            "<limit ",
            "<dynamics damping=\"0.7\" friction=\"0\"/><limit ",
        )
    });
    let chain = robot.chain("iiwa_link_0", "iiwa_link_ee").unwrap();
    let ee = LinkPoint::new(chain.tip(), Vector3::new(0.01, -0.02, 0.05));
    let task = Rotation3::from_euler_angles(0.3, -0.2, 1.0);
    let mut d = DMatrix::from_diagonal(&dvector![40.0, 30.0, 50.0, 2.0, 1.5, 3.0]);
    d[(0, 4)] = 1.0;
    d[(4, 0)] = 1.0;
    let object = Object::new(
        ee,
        task,
        TaskSpace::Spatial,
        DMatrix::from_diagonal(&dvector![800.0, 600.0, 1000.0, 30.0, 20.0, 25.0]),
    )
    .unwrap()
    .with_damping(d.clone())
    .unwrap();
    let mut system = System::new(Model::new(&chain), TaskSpace::Spatial)
        .with_object(object)
        .unwrap();
    assert!(system.model().damping().iter().all(|x| *x == 0.7));
    let q = [0.2, 0.7, -0.3, -1.1, 0.4, 0.8, -0.2];
    let v = DVector::from_column_slice(&[0.5, -0.3, 0.8, 0.2, -1.0, 0.6, 1.5]);
    let mut kin = Data::new(&chain);
    let poses = fk(&chain, &mut kin, &q).unwrap();
    system.set_rest(poses);

    let mut scratch = ForceScratch::new(&system);
    let mut tau = DVector::zeros(7);
    system
        .add_passive_force(&mut scratch, poses, 0.0, v.as_slice(), &mut tau)
        .unwrap();
    let expected = -system.passive_damping(poses).unwrap() * &v;
    let j = jacobian(&chain, poses, &ee, Frame::LocalWorldAligned).unwrap();
    let scale = d.amax() * j.amax() * j.amax() * v.amax();
    assert!(
        (&tau - &expected).amax() <= 1e-12 * scale,
        "passive force {tau} vs -B v {expected} (scale {scale})"
    );
    // The object's damper is most of it: dropping it would fail the bound.
    let joint_only = -&v * 0.7;
    assert!((&tau - &joint_only).amax() > 1e-3 * scale);
}

/// A wrench acts from its start time on, as `J^T w` with `w` its base-frame wrench; a
/// system without it is the unloaded chain. Bound: one dot product per joint, 1e-12 of
/// `|J| |w|`.
#[test]
fn wrenches_act_from_their_start() {
    let robot = robot("planar3", |t| t);
    let chain = robot.chain("base_link", "link3").unwrap();
    let tip = LinkPoint::new(chain.tip(), Vector3::new(0.2, 0.0, 0.0));
    let turned = Rotation3::from_axis_angle(&Vector3::z_axis(), 0.5);
    let force = ExternalForce {
        point: tip,
        rotation: turned,
        value: dvector![3.0, -4.0, 0.5],
        start: 0.25,
    };
    let system = System::new(Model::new(&chain), TaskSpace::Planar)
        .with_force(force.clone())
        .unwrap();
    let q = [0.3, -0.4, 0.9];
    let mut kin = Data::new(&chain);
    let poses = fk(&chain, &mut kin, &q).unwrap();
    let mut scratch = ForceScratch::new(&system);
    let v = [0.0; 3];
    let mut before = DVector::zeros(3);
    system
        .add_passive_force(&mut scratch, poses, 0.2, &v, &mut before)
        .unwrap();
    assert_eq!(before.amax(), 0.0, "a wrench before its start acts");
    let mut after = DVector::zeros(3);
    system
        .add_passive_force(&mut scratch, poses, 0.25, &v, &mut after)
        .unwrap();
    let j = jacobian(&chain, poses, &tip, Frame::LocalWorldAligned).unwrap();
    let w = force.base_wrench(TaskSpace::Planar);
    let expected = j.transpose() * w;
    assert!((&after - &expected).amax() <= 1e-12 * j.amax() * w.amax());
    assert!(expected.amax() > 0.1);
    let unloaded = system.without_forces();
    let mut none = DVector::zeros(3);
    unloaded
        .add_passive_force(&mut scratch, poses, 1.0, &v, &mut none)
        .unwrap();
    assert_eq!(none.amax(), 0.0);
}

/// While the object is removed (`[from, until)`), neither its spring nor a wrench that
/// acts through it pushes the arm; a wrench elsewhere does, and the object comes back at
/// `until` with its rest pose. The object's torque at a displaced pose, alone, is what the
/// system with the object adds to the system without it (the same sums, 1e-12 of their
/// size); bad intervals are refused.
#[test]
fn a_removed_object_and_its_wrenches_exert_nothing() {
    let robot = robot("planar3", |t| t);
    let chain = robot.chain("base_link", "link3").unwrap();
    let tip = LinkPoint::new(chain.tip(), Vector3::new(0.2, 0.0, 0.0));
    let object = Object::new(
        tip,
        Rotation3::identity(),
        TaskSpace::Planar,
        DMatrix::from_diagonal(&dvector![1000.0, 200.0, 50.0]),
    )
    .unwrap();
    let push = |at: LinkPoint| ExternalForce {
        point: at,
        rotation: Rotation3::identity(),
        value: dvector![3.0, -4.0, 0.5],
        start: 0.0,
    };
    let elsewhere = LinkPoint::new(chain.link_id("link2").unwrap(), Vector3::zeros());
    let base = System::new(Model::new(&chain), TaskSpace::Planar);
    let mut system = base
        .clone()
        .with_object(object)
        .unwrap()
        .with_object_force(push(tip))
        .unwrap()
        .with_force(push(elsewhere))
        .unwrap()
        .with_object_removed(&[[1.0, 2.0], [3.0, f64::INFINITY]])
        .unwrap();
    let only_elsewhere = base.with_force(push(elsewhere)).unwrap();
    let mut kin = Data::new(&chain);
    system.set_rest(fk(&chain, &mut kin, &[0.3, -0.4, 0.9]).unwrap());
    let poses = fk(&chain, &mut kin, &[0.35, -0.45, 0.95]).unwrap();
    let v = [0.0; 3];
    let tau_at = |s: &System, t: f64| {
        let mut scratch = ForceScratch::new(s);
        let mut tau = DVector::zeros(3);
        s.add_passive_force(&mut scratch, poses, t, &v, &mut tau)
            .unwrap();
        tau
    };
    let free = tau_at(&only_elsewhere, 0.0);
    for t in [1.0, 1.5, 3.0, 100.0] {
        assert!(!system.object_present(t), "{t}");
        let away = tau_at(&system, t);
        assert!(
            (&away - &free).amax() <= 1e-12 * free.amax(),
            "{t}: {away} vs {free}"
        );
    }
    for t in [0.0, 0.999, 2.0, 2.5] {
        assert!(system.object_present(t), "{t}");
        let there = tau_at(&system, t);
        assert!(
            (&there - &free).amax() > 1.0,
            "{t}: the object and its push act"
        );
    }
    assert_eq!(system.object_removed(), &[[1.0, 2.0], [3.0, f64::INFINITY]]);
    for bad in [
        vec![[1.0, 1.0]],
        vec![[f64::NAN, 2.0]],
        vec![[1.0, 3.0], [2.0, 4.0]],
    ] {
        let e = system.clone().with_object_removed(&bad).unwrap_err();
        assert!(e.to_string().contains("object removal"), "{e}");
    }
    let no_object = System::new(Model::new(&chain), TaskSpace::Planar);
    assert!(no_object.with_object_removed(&[[1.0, 2.0]]).is_err());
}

/// Turning the planar arm's first joint (at the base origin, about z) by `a` carries a
/// tracked point rigidly: its displacement in its frame `R` is `R^T (Rz(a) - I) p_0` and
/// the rotation `a`. Bound: the forward pass's trigonometry, 1e-14 m and rad.
#[test]
fn displacement_of_a_turn_about_the_first_joint() {
    let robot = robot("planar3", |t| t);
    let chain = robot.chain("base_link", "link3").unwrap();
    let point = LinkPoint::new(chain.tip(), Vector3::new(0.2, 0.0, 0.0));
    let frame = Rotation3::from_axis_angle(&Vector3::z_axis(), -0.7);
    let mut system = System::new(Model::new(&chain), TaskSpace::Planar)
        .with_tracked(TrackedPoint {
            name: "tip".into(),
            point,
            rotation: frame,
        })
        .unwrap();
    let q0 = [0.3, -0.4, 0.9];
    let mut kin = Data::new(&chain);
    system.set_rest(fk(&chain, &mut kin, &q0).unwrap());
    let p0 = fk(&chain, &mut kin, &q0).unwrap().point(&point).coords;
    for a in [1e-3, 0.4, -1.2] {
        let poses = fk(&chain, &mut kin, &[q0[0] + a, q0[1], q0[2]]).unwrap();
        let d = system.displacement(poses, 0);
        let turn = Rotation3::from_axis_angle(&Vector3::z_axis(), a);
        let lin = frame.inverse() * (turn * p0 - p0);
        let expected = dvector![lin.x, lin.y, a];
        assert!(
            (&d - &expected).amax() <= 1e-14,
            "a = {a}: {d} vs {expected}"
        );
    }
}
