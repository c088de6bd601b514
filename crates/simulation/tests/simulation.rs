//! Energy conservation of the unforced, undamped simulation, with and without the object
//! spring, and the simulation's bookkeeping (schedule calls, CSV columns, errors).

use dynamics::Model;
use kinematics::{Chain, Inertial, LinkPoint, LoadOptions, Robot, TaskSpace};
use nalgebra::{DMatrix, Matrix3, Rotation3, Vector3, dvector};
use simulation::{ControlError, ControlLaw, Error, Integrator, Object, Simulation, TrackedPoint};

/// The chain of a robot in `robots/` from its base to its tip link.
fn chain(robot: &str) -> Chain {
    let (base, tip) = match robot {
        "planar3" => ("base_link", "link3"),
        "iiwa14" => ("iiwa_link_0", "iiwa_link_ee"),
        other => panic!("no chain ends known for test robot {other}"),
    };
    let urdf =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../../robots/{robot}.urdf"));
    Robot::from_urdf_file(urdf, &LoadOptions::default())
        .unwrap_or_else(|e| panic!("loading {robot}: {e}"))
        .chain(base, tip)
        .unwrap()
}

/// The brief's bar: total energy within 1e-6 of the energy exchanged (the largest kinetic
/// energy seen), RK4 at dt = 1e-4 over 1 s.
const ENERGY_TOL: f64 = 1e-6;
const DT: f64 = 1e-4;

fn energy_drift(sim: Simulation, q0: &[f64], v0: &[f64]) -> (f64, f64) {
    let mut sim = sim.with_record_every(100);
    let trace = sim.run(q0, v0, 1.0, DT, |_| {}).unwrap();
    let e0 = sim.energy(q0, v0).unwrap().total();
    let (mut drift, mut scale) = (0.0f64, 0.0f64);
    for (q, v) in trace.q.iter().zip(&trace.v) {
        let e = sim.energy(q.as_slice(), v.as_slice()).unwrap();
        drift = drift.max((e.total() - e0).abs());
        scale = scale.max(e.kinetic);
    }
    (drift, scale)
}

#[test]
fn energy_is_conserved_under_gravity() {
    for (robot, g, q0, v0) in [
        (
            "planar3",
            Vector3::new(0.0, -9.81, 0.0),
            vec![0.3, -0.4, 0.9],
            vec![1.0, -0.5, 2.0],
        ),
        (
            "iiwa14",
            Vector3::new(0.0, 0.0, -9.81),
            vec![0.2, 0.7, -0.3, -1.1, 0.4, 0.8, -0.2],
            vec![0.5, -0.3, 0.8, 0.2, -1.0, 0.6, 1.5],
        ),
    ] {
        let model = Model::new(chain(robot));
        let sim = Simulation::new(model, TaskSpace::Spatial)
            .with_gravity(g)
            .unwrap();
        let (drift, scale) = energy_drift(sim, &q0, &v0);
        assert!(
            scale > 0.1,
            "{robot}: the motion must exchange energy ({scale} J)"
        );
        assert!(
            drift <= ENERGY_TOL * scale,
            "{robot}: drift {drift} J of {scale} J"
        );
    }
}

#[test]
fn energy_is_conserved_with_the_object_spring() {
    // planar3: planar spring at the tip; iiwa14: a full spatial 6 x 6 spring (with
    // coupling terms), so the rotation log and its Jacobian are exercised off-axis.
    let planar = chain("planar3");
    let tip = LinkPoint::new(planar.tip(), Vector3::new(0.2, 0.0, 0.0));
    let k = DMatrix::from_diagonal(&dvector![1000.0, 200.0, 5.0]);
    let object = Object::new(
        tip,
        Rotation3::from_axis_angle(&Vector3::z_axis(), 0.4),
        TaskSpace::Planar,
        k,
    )
    .unwrap()
    // With a 0.2 kg body hanging 5 cm beyond the contact point.
    .with_mass(Inertial {
        mass: 0.2,
        com: Vector3::new(0.05, 0.0, 0.0),
        inertia: Matrix3::from_diagonal(&Vector3::new(1e-4, 2e-4, 2e-4)),
    });
    let sim = Simulation::new(Model::new(&planar), TaskSpace::Planar)
        .with_gravity(Vector3::new(0.0, -9.81, 0.0))
        .unwrap()
        .with_object(object)
        .unwrap();
    approx::assert_relative_eq!(sim.model().moving_mass(), 2.3 + 0.2, epsilon = 1e-12);
    let (drift, scale) = energy_drift(sim, &[0.3, -0.4, 0.9], &[1.0, -0.5, 2.0]);
    assert!(
        scale > 0.1 && drift <= ENERGY_TOL * scale,
        "planar3: drift {drift} J of {scale} J"
    );

    let iiwa = chain("iiwa14");
    let ee = LinkPoint::new(iiwa.tip(), Vector3::new(0.0, 0.0, 0.05));
    let mut k6 = DMatrix::from_diagonal(&dvector![800.0, 600.0, 1000.0, 30.0, 20.0, 25.0]);
    k6[(0, 4)] = 20.0;
    k6[(4, 0)] = 20.0;
    let object = Object::new(
        ee,
        Rotation3::from_euler_angles(0.3, -0.2, 1.0),
        TaskSpace::Spatial,
        k6,
    )
    .unwrap();
    let sim = Simulation::new(Model::new(&iiwa), TaskSpace::Spatial)
        .with_gravity(Vector3::new(0.0, 0.0, -9.81))
        .unwrap()
        .with_object(object)
        .unwrap();
    let (drift, scale) = energy_drift(
        sim,
        &[0.2, 0.7, -0.3, -1.1, 0.4, 0.8, -0.2],
        &[0.5, -0.3, 0.8, 0.2, -1.0, 0.6, 1.5],
    );
    assert!(
        scale > 0.1 && drift <= ENERGY_TOL * scale,
        "iiwa14: drift {drift} J of {scale} J"
    );
}

/// A controller that counts its samples and stages, applies a constant torque, and fails
/// after 50 samples.
#[derive(Debug, Default)]
struct Counting {
    samples: usize,
    stages: usize,
    last_q0: f64,
}

impl ControlLaw for Counting {
    fn sample(&mut self, _t: f64, q: &[f64], _v: &[f64]) -> Result<(), ControlError> {
        self.samples += 1;
        self.last_q0 = q[0];
        if self.samples > 50 {
            return Err("stop".into());
        }
        Ok(())
    }

    fn torque(
        &mut self,
        _t: f64,
        q: &[f64],
        _v: &[f64],
        poses: &kinematics::Poses,
        tau: &mut [f64],
    ) -> Result<(), ControlError> {
        self.stages += 1;
        // The poses handed over are the forward pass at this stage's q.
        assert_eq!(poses.segment_position(0), q[0]);
        tau[0] += 0.01;
        Ok(())
    }
}

#[test]
fn controller_is_sampled_once_per_step_and_its_error_stops_the_run() {
    let model = Model::new(chain("planar3"));
    let mut sim =
        Simulation::new(model, TaskSpace::Planar).with_controller(Box::new(Counting::default()));
    let trace = sim
        .run(&[0.1, 0.2, 0.3], &[0.0; 3], 0.004, 1e-4, |_| {})
        .unwrap();
    assert_eq!(trace.len(), 41);
    // 40 steps: one sample each (at the step's start state), four RK4 stages each.
    let counting = format!("{:?}", sim.controller().unwrap());
    assert!(
        counting.contains("samples: 40") && counting.contains("stages: 160"),
        "{counting}"
    );
    assert!(
        counting.contains(&format!("last_q0: {:?}", trace.q[39][0])),
        "{counting}"
    );
    // The constant torque moved joint 1.
    assert!(trace.q[40][0] > 0.1);
    let err = sim
        .run(&[0.1, 0.2, 0.3], &[0.0; 3], 0.01, 1e-4, |_| {})
        .unwrap_err();
    assert!(matches!(err, Error::Controller { .. }), "{err}");
}

/// A controller that checks the sample receives the state's own forward pass (the
/// poses' joint positions are `q`'s) and never asks for a pass of its own (`sample`).
#[derive(Debug, Default)]
struct SharedPoses;

impl ControlLaw for SharedPoses {
    fn sample(&mut self, _t: f64, _q: &[f64], _v: &[f64]) -> Result<(), ControlError> {
        Err("the simulator samples with the state's poses (sample_at)".into())
    }

    fn sample_at(
        &mut self,
        _t: f64,
        q: &[f64],
        _v: &[f64],
        poses: &kinematics::Poses,
    ) -> Result<(), ControlError> {
        for (k, qk) in q.iter().enumerate() {
            if poses.segment_position(k) != *qk {
                return Err(format!("poses of another state at joint {k}").into());
            }
        }
        Ok(())
    }

    fn torque(
        &mut self,
        _t: f64,
        _q: &[f64],
        _v: &[f64],
        _poses: &kinematics::Poses,
        _tau: &mut [f64],
    ) -> Result<(), ControlError> {
        Ok(())
    }
}

/// One forward pass per state the integrator evaluates: RK4 evaluates four per step (the
/// step's start, whose pass the controller's sample, the first stage and the recording
/// share, and three more stages), semi-implicit Euler one; a run adds one for the rest
/// poses and one for the initial state. Before this counter, the start state alone got
/// three passes (the sample's, the first stage's, the recording's).
#[test]
fn one_forward_pass_per_state_evaluated() {
    for (integrator, per_step) in [(Integrator::Rk4, 4), (Integrator::SemiImplicitEuler, 1)] {
        let mut sim = Simulation::new(Model::new(chain("planar3")), TaskSpace::Planar)
            .with_gravity(Vector3::new(0.0, -9.81, 0.0))
            .unwrap()
            .with_integrator(integrator)
            .with_record_every(7)
            .with_controller(Box::new(SharedPoses));
        let before = sim.forward_passes();
        let trace = sim
            .run(&[0.1, 0.2, 0.3], &[0.0; 3], 0.004, 1e-4, |_| {})
            .unwrap();
        // Steps 0, 7, ..., 35 and the last: the recording adds no pass.
        assert_eq!(trace.len(), 7);
        assert_eq!(
            sim.forward_passes() - before,
            2 + per_step * 40,
            "{integrator:?}"
        );
    }
}

#[test]
fn csv_has_the_documented_columns() {
    let c = chain("planar3");
    let tip = LinkPoint::new(c.tip(), Vector3::new(0.2, 0.0, 0.0));
    let object = Object::new(
        tip,
        Rotation3::identity(),
        TaskSpace::Planar,
        DMatrix::identity(3, 3) * 100.0,
    )
    .unwrap();
    let mut sim = Simulation::new(Model::new(&c), TaskSpace::Planar)
        .with_object(object)
        .unwrap()
        .with_tracked(TrackedPoint {
            name: "tip".into(),
            point: tip,
            rotation: Rotation3::identity(),
        })
        .unwrap()
        .with_integrator(Integrator::SemiImplicitEuler);
    let trace = sim
        .run(&[0.1, 0.2, 0.3], &[0.5, 0.0, 0.0], 0.01, 1e-3, |_| {})
        .unwrap();
    let mut out = Vec::new();
    trace.write_csv(&mut out).unwrap();
    let text = String::from_utf8(out).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next().unwrap(),
        "t,q_joint1,q_joint2,q_joint3,d_tip_x,d_tip_y,d_tip_rz,f_contact_x,f_contact_y,f_contact_rz"
    );
    assert_eq!(lines.count(), 11);
    // The tracked tip and the contact are the same frame: force = -K d.
    let last = trace.len() - 1;
    let d = &trace.displacement[last][0];
    assert!(d.norm() > 1e-4);
    approx::assert_relative_eq!(trace.contact_force[last], -d * 100.0, epsilon = 1e-12);
}

#[test]
fn bad_settings_are_errors() {
    let c = chain("planar3");
    let tip = LinkPoint::new(c.tip(), Vector3::zeros());
    let spatial = Object::new(
        tip,
        Rotation3::identity(),
        TaskSpace::Spatial,
        DMatrix::identity(6, 6),
    )
    .unwrap();
    let sim = Simulation::new(Model::new(&c), TaskSpace::Planar);
    assert!(matches!(
        sim.with_object(spatial),
        Err(Error::InvalidSetting { .. })
    ));
    let mut sim = Simulation::new(Model::new(&c), TaskSpace::Planar);
    assert!(matches!(
        sim.run(&[0.0; 3], &[0.0; 3], 1.0, 0.0, |_| {}),
        Err(Error::InvalidSetting { .. })
    ));
    assert!(matches!(
        sim.run(&[0.0; 2], &[0.0; 3], 1.0, 0.1, |_| {}),
        Err(Error::Dynamics(dynamics::Error::Input(
            numeric::InputError::Dimension { what: "q0", .. }
        )))
    ));
    assert!(matches!(
        Object::new(
            tip,
            Rotation3::identity(),
            TaskSpace::Planar,
            DMatrix::identity(2, 2)
        ),
        Err(Error::Dynamics(dynamics::Error::Input(
            numeric::InputError::Dimension {
                what: "object stiffness",
                expected: 3,
                got: 2
            }
        )))
    ));
}
