//! One narrow phase per state: a simulation with obstacles
//! ([`simulation::Simulation::with_obstacles`]) runs the distance query of each state a
//! step starts from once, and the controller's point selection and the contact read it;
//! the other RK4 stages query for the contact alone (its broad phase may skip them).
//! Counted with the buffers' own counters ([`geometry::Distances::queries`],
//! [`contact::ContactData::query_counts`]).

use std::sync::{Arc, Mutex};

use contact::{Contact, ContactModel};
use control::{ControlModel, Controller, ObstaclePolicy, TargetSpec};
use dynamics::Model;
use geometry::{Distances, Obstacle, ObstacleShape, Scene};
use kinematics::{LoadOptions, Poses, Robot, TaskSpace};
use nalgebra::{DMatrix, DVector, Rotation3, Vector3};
use simulation::{ControlError, ControlLaw, JointForce, Simulation, Trace};

#[allow(
    clippy::approx_constant,
    reason = "the paper's configuration, as typed in its scenarios"
)]
const Q: [f64; 8] = [
    1.0472, -0.3491, -0.3491, -0.3491, -0.3491, -0.3491, -0.3491, -0.3491,
];

/// Per run: the distance queries the controller and the contact made themselves.
#[derive(Debug, Default, Clone, Copy)]
struct Own {
    controller: u64,
    contact: u64,
}

/// The controller, reporting the queries its data made after each sample.
#[derive(Debug)]
struct CountedController {
    inner: Controller,
    own: Arc<Mutex<Own>>,
}

impl CountedController {
    fn report(&self) {
        let queries = self.inner.data().distances().map_or(0, Distances::queries);
        self.own.lock().unwrap().controller = queries;
    }
}

impl ControlLaw for CountedController {
    fn sample(&mut self, t: f64, q: &[f64], v: &[f64]) -> Result<(), ControlError> {
        self.inner.sample(t, q, v)?;
        self.report();
        Ok(())
    }

    fn sample_at(&mut self, t: f64, q: &[f64], v: &[f64], p: &Poses) -> Result<(), ControlError> {
        self.inner.sample_at(t, q, v, p)?;
        self.report();
        Ok(())
    }

    fn sample_near(
        &mut self,
        t: f64,
        q: &[f64],
        v: &[f64],
        p: &Poses,
        d: &Distances,
    ) -> Result<(), ControlError> {
        self.inner.sample_near(t, q, v, p, d)?;
        self.report();
        Ok(())
    }

    fn torque(
        &mut self,
        t: f64,
        q: &[f64],
        v: &[f64],
        p: &Poses,
        tau: &mut [f64],
    ) -> Result<(), ControlError> {
        self.inner.torque(t, q, v, p, tau)
    }
}

/// The contact, reporting the calls that queried some pair.
#[derive(Debug)]
struct CountedContact {
    inner: Contact,
    own: Arc<Mutex<Own>>,
}

impl CountedContact {
    fn report(&self) {
        self.own.lock().unwrap().contact = self.inner.data().query_counts()[0];
    }
}

impl JointForce for CountedContact {
    fn add_torque(
        &mut self,
        t: f64,
        q: &[f64],
        v: &[f64],
        p: &Poses,
        tau: &mut [f64],
    ) -> Result<(), ControlError> {
        self.inner.add_torque(t, q, v, p, tau)?;
        self.report();
        Ok(())
    }

    fn add_torque_near(
        &mut self,
        t: f64,
        q: &[f64],
        v: &[f64],
        p: &Poses,
        d: &Distances,
        tau: &mut [f64],
    ) -> Result<(), ControlError> {
        self.inner.add_torque_near(t, q, v, p, d, tau)?;
        self.report();
        Ok(())
    }

    fn channels(&self) -> Vec<String> {
        self.inner.channels()
    }

    fn record(
        &mut self,
        t: f64,
        q: &[f64],
        v: &[f64],
        p: &Poses,
        out: &mut [f64],
    ) -> Result<(), ControlError> {
        self.inner.record(t, q, v, p, out)?;
        self.report();
        Ok(())
    }

    fn record_near(
        &mut self,
        t: f64,
        q: &[f64],
        v: &[f64],
        p: &Poses,
        d: &Distances,
        out: &mut [f64],
    ) -> Result<(), ControlError> {
        self.inner.record_near(t, q, v, p, d, out)?;
        self.report();
        Ok(())
    }
}

/// The planar 8-link arm of `planar8_obstacle.toml` with its pillar (a point chosen on
/// link 4) pressed 2 mm into link 4 so the contact acts (1e4 N/m: 20 N) and no broad
/// phase can skip the pair,
/// the controller re-solving `K_j` at every sample, and the contact; `STEPS` RK4 steps of
/// 1e-4 s, every state recorded. Returns the trace, the simulation's own queries and the
/// controller's and contact's.
fn run(shared: bool, steps: usize) -> (Trace, u64, Own) {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/planar8.urdf");
    let robot = Robot::from_urdf_file(path, &LoadOptions::default()).unwrap();
    let chain = robot.chain("base_link", "link8").unwrap();
    // The pillar of the scenario 5 cm from link 4, then moved along the pair's normal
    // until it presses 2 mm into the link.
    let place = |at: Vector3<f64>| {
        Obstacle::new(
            "pillar",
            ObstacleShape::Box {
                size: Vector3::new(0.1, 0.1, 0.3),
            },
        )
        .at(at, Vector3::new(0.0, 0.0, std::f64::consts::FRAC_PI_4))
    };
    let apart = Vector3::new(0.541, 0.2493, 0.0);
    let probe = Scene::new(&robot, &chain, &[place(apart)]).unwrap();
    let mut kin = kinematics::Data::new(&chain);
    let mut d = Distances::new(&probe);
    geometry::distances(
        &probe,
        kinematics::fk(&chain, &mut kin, &Q).unwrap(),
        &mut d,
    )
    .unwrap();
    let near = d
        .pairs()
        .iter()
        .min_by(|a, b| a.distance.total_cmp(&b.distance))
        .unwrap();
    assert!(near.distance > 0.0, "the pillar starts apart from the arm");
    let at = apart - near.normal * (near.distance + 0.002);
    let scene = Arc::new(Scene::new(&robot, &chain, &[place(at)]).unwrap());
    let model = ControlModel::builder(chain.clone(), TaskSpace::Planar)
        .contact(
            Vector3::new(0.2, 0.0, 0.0),
            Rotation3::identity(),
            TargetSpec::diagonal(&[0.001, 0.005, 0.005]),
        )
        .damping(DMatrix::identity(8, 8) * 0.5)
        .obstacles(
            scene.clone(),
            ObstaclePolicy::new(0.06, TaskSpace::Planar),
            TargetSpec::diagonal(&[0.001, 0.005, 0.001]),
        )
        .build()
        .unwrap();
    let own = Arc::new(Mutex::new(Own::default()));
    let controller = CountedController {
        inner: Controller::new(model, &Q).unwrap(),
        own: own.clone(),
    };
    let contact = CountedContact {
        inner: Contact::new(ContactModel::new(&chain, scene.clone(), 1e4, 10.0).unwrap()),
        own: own.clone(),
    };
    let mut sim = Simulation::new(Model::new(&chain), TaskSpace::Planar)
        .with_controller(Box::new(controller))
        .with_joint_force(Box::new(contact));
    if shared {
        sim = sim.with_obstacles(scene).unwrap();
    }
    let dt = 1e-4;
    let trace = sim
        .run(&Q, &[0.0; 8], steps as f64 * dt, dt, |_| {})
        .unwrap();
    let own = *own.lock().unwrap();
    (trace, sim.distance_queries(), own)
}

#[test]
fn one_distance_query_per_state_evaluated() {
    const STEPS: usize = 40;
    let (trace, simulator, own) = run(true, STEPS);
    // The pillar presses into link 4: the contact acts, so no stage can be skipped.
    let pen = trace
        .channels
        .iter()
        .position(|c| c == "pen_pillar")
        .unwrap();
    assert!(trace.channel_values.iter().all(|v| v[pen] > 0.0));
    // One query at each state a step starts from, and at the last state.
    assert_eq!(simulator, STEPS as u64 + 1);
    // The controller's selection and the contact's first stage and recording read it.
    assert_eq!(own.controller, 0, "the controller queried itself");
    // The contact queries stages 2, 3 and 4 alone: 4 queries per RK4 step in all.
    assert_eq!(own.contact, 3 * STEPS as u64);
    assert_eq!(simulator + own.contact, 4 * STEPS as u64 + 1);

    // Without the shared query, the same run: the controller queries at every sample,
    // the contact at every stage and every record (today's 6 per step)...
    let (alone, none, counted) = run(false, STEPS);
    assert_eq!(none, 0);
    assert_eq!(counted.controller, STEPS as u64);
    assert_eq!(counted.contact, 4 * STEPS as u64 + STEPS as u64 + 1);
    // ...and exactly the same trajectory: the shared distances are the same numbers
    // (the pillar is convex: no mesh walk whose memory could differ between buffers).
    for (a, b) in trace.q.iter().zip(&alone.q) {
        assert_eq!(a, b);
    }
    let last = |t: &Trace| {
        t.channel_values
            .last()
            .cloned()
            .unwrap_or(DVector::zeros(0))
    };
    assert_eq!(last(&trace), last(&alone));
}
