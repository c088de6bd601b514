//! Issue 16 in the simulator: the energy tank in the worst case (points switching at a
//! high rate while the arm is displaced), contact lost and regained, the self-motion
//! stiffness against `C_true`, and the limits.

use std::sync::{Arc, Mutex};

use approx::assert_relative_eq;
use control::{
    ContactDetection, ControlData, ControlModel, Controller, ObstaclePolicy, RobotOptions,
    SelfMotion, Tank, TargetSpec, TorqueLimit,
};
use dynamics::Model;
use geometry::{Obstacle, ObstacleShape, Scene};
use kinematics::{Chain, Frame, LoadOptions, Poses, Robot, TaskSpace, jacobian};
use nalgebra::{DMatrix, DVector, Isometry3, Rotation3, Translation3, UnitQuaternion, Vector3};
use simulation::{ControlError, ControlLaw, JointForce, Object, Simulation};
use solver::Method;

fn robot(name: &str) -> Robot {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../robots")
        .join(name);
    Robot::from_urdf_file(path, &LoadOptions::default()).expect("shipped robot")
}

fn diagonal(v: &[f64]) -> DMatrix<f64> {
    DMatrix::from_diagonal(&DVector::from_column_slice(v))
}

#[allow(
    clippy::approx_constant,
    reason = "the paper's configuration, as typed in its scenarios"
)]
const PLANAR_Q: [f64; 8] = [
    1.0472, -0.3491, -0.3491, -0.3491, -0.3491, -0.3491, -0.3491, -0.3491,
];
const IIWA_Q: [f64; 7] = [0.0, 0.6, 0.0, -1.3, 0.0, 0.9, 0.0];

/// The pillar of `planar8_obstacle.toml` (a 0.1 x 0.1 x 0.3 m box, 5 cm below link 4).
fn pillar_pose() -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(0.541, 0.2493, 0.0),
        UnitQuaternion::from_euler_angles(0.0, 0.0, std::f64::consts::FRAC_PI_4),
    )
}

/// The planar 8-link arm, its contact at the tip (with or without an object), and
/// optionally the pillar choosing a point on link 4.
fn planar(object: bool, pillar: bool, b: f64) -> (Robot, Chain, control::ControlModelBuilder) {
    let robot = robot("planar8.urdf");
    let chain = robot.chain("base_link", "link8").unwrap();
    let mut builder = ControlModel::builder(chain.clone(), TaskSpace::Planar)
        .contact(
            Vector3::new(0.2, 0.0, 0.0),
            Rotation3::identity(),
            TargetSpec::diagonal(&[0.001, 0.005, 0.005]),
        )
        .damping(DMatrix::identity(8, 8) * b);
    if object {
        builder = builder.object_compliance(diagonal(&[0.001, 0.005, 0.006]));
    }
    if pillar {
        let o = Obstacle::new(
            "pillar",
            ObstacleShape::Box {
                size: Vector3::new(0.1, 0.1, 0.3),
            },
        )
        .at(
            Vector3::new(0.541, 0.2493, 0.0),
            Vector3::new(0.0, 0.0, std::f64::consts::FRAC_PI_4),
        );
        let scene = Scene::new(&robot, &chain, &[o]).unwrap();
        builder = builder.obstacles(
            scene,
            ObstaclePolicy::new(0.06, TaskSpace::Planar),
            TargetSpec::diagonal(&[0.001, 0.005, 0.001]),
        );
    }
    (robot, chain, builder)
}

/// One sample of a driven run: time, kinetic energy `1/2 v^T M v`, the controller's spring
/// energy `1/2 e^T K_a e`, the tank level, the displacement `|q - q_d|_inf`.
#[derive(Debug, Clone, Copy)]
struct Sample {
    t: f64,
    kinetic: f64,
    spring: f64,
    tank: Option<f64>,
    error: f64,
}

/// What the test does to the controller at each sample.
#[derive(Debug)]
enum Drive {
    /// Worst case for the tank: the obstacle is put in its place (its point stiffens the
    /// arm) while the arm is near a turning point (kinetic below spring energy) and taken
    /// away while it passes `q_d`: parametric pumping.
    Pump,
    /// The contact is lost at `lose` and made again at `regain` (told by the caller), or
    /// decided from the object's force (`wrench`).
    Contact {
        lose: f64,
        regain: f64,
        wrench: bool,
    },
}

#[derive(Debug)]
struct Driven {
    controller: Controller,
    dynamics: (Model, dynamics::Data),
    drive: Drive,
    /// The object's force at the contact, written by [`Removable`] (for `wrench`).
    force: Arc<Mutex<f64>>,
    log: Arc<Mutex<Vec<Sample>>>,
}

impl ControlLaw for Driven {
    fn sample(&mut self, t: f64, q: &[f64], v: &[f64]) -> Result<(), ControlError> {
        let q_d = self.controller.desired().clone();
        let e = DVector::from_iterator(q.len(), q.iter().zip(q_d.iter()).map(|(a, b)| a - b));
        let vv = DVector::from_column_slice(v);
        let (dm, dd) = &mut self.dynamics;
        let kinetic = 0.5 * vv.dot(&(dynamics::crba(dm, dd, q).unwrap() * &vv));
        match self.drive {
            Drive::Pump => {
                let k = self.controller.data().command().joint_stiffness();
                let spring = 0.5 * e.dot(&(k * &e));
                let pose = if kinetic < spring {
                    pillar_pose()
                } else {
                    Isometry3::translation(5.0, 5.0, 0.0)
                };
                self.controller
                    .data_mut()
                    .set_obstacle_pose("pillar", &pose)?;
            }
            Drive::Contact {
                lose,
                regain,
                wrench,
            } => {
                if wrench {
                    let f = *self.force.lock().unwrap();
                    self.controller.data_mut().set_measured_force(&[f])?;
                } else {
                    let contact = !(lose..regain).contains(&t);
                    self.controller.data_mut().set_contact(contact);
                }
            }
        }
        self.controller.sample(t, q, v)?;
        let c = self.controller.data().command();
        self.log.lock().unwrap().push(Sample {
            t,
            kinetic,
            spring: 0.5 * e.dot(&(c.joint_stiffness() * &e)),
            tank: c.tank_level(),
            error: e.amax(),
        });
        Ok(())
    }

    fn torque(
        &mut self,
        t: f64,
        q: &[f64],
        v: &[f64],
        poses: &Poses,
        tau: &mut [f64],
    ) -> Result<(), ControlError> {
        self.controller.torque(t, q, v, poses, tau)
    }
}

/// The object as a spring that exists in `[0, lose)` and `[regain, inf)`: `tau += J^T f`
/// with `f = Object::force` at the contact (base axes, `LocalWorldAligned` rows).
#[derive(Debug)]
struct Removable {
    chain: Chain,
    object: Object,
    rest: Isometry3<f64>,
    lose: f64,
    regain: f64,
    force: Arc<Mutex<f64>>,
}

impl JointForce for Removable {
    fn add_torque(
        &mut self,
        t: f64,
        _q: &[f64],
        _v: &[f64],
        poses: &Poses,
        tau: &mut [f64],
    ) -> Result<(), ControlError> {
        if (self.lose..self.regain).contains(&t) {
            *self.force.lock().unwrap() = 0.0;
            return Ok(());
        }
        let p = &self.object.contact;
        let current = Isometry3::from_parts(
            Translation3::from(poses.point(p).coords),
            poses.link(p.link).rotation,
        );
        let f = self.object.force(&self.rest, &current);
        // The force's magnitude: its translational rows (fx, fy planar; fx, fy, fz spatial).
        let translational = match self.object.space {
            TaskSpace::Planar => 2,
            TaskSpace::Spatial => 3,
        };
        *self.force.lock().unwrap() = f.rows(0, translational).norm();
        let j = jacobian(&self.chain, poses, p, Frame::LocalWorldAligned).unwrap();
        let rows: Vec<usize> = match self.object.space {
            TaskSpace::Planar => vec![0, 1, 5],
            TaskSpace::Spatial => (0..6).collect(),
        };
        for (k, t) in tau.iter_mut().enumerate() {
            *t += rows
                .iter()
                .enumerate()
                .map(|(i, &r)| j[(r, k)] * f[i])
                .sum::<f64>();
        }
        Ok(())
    }
}

/// Runs `controller` under `drive` from `q0` at rest for `duration` s (RK4, 0.1 ms).
#[allow(
    clippy::too_many_arguments,
    reason = "the parts of one run, each distinct"
)]
fn run(
    chain: &Chain,
    space: TaskSpace,
    controller: Controller,
    drive: Drive,
    object: Option<Removable>,
    gravity: bool,
    q0: &[f64],
    duration: f64,
) -> Vec<Sample> {
    let log = Arc::new(Mutex::new(Vec::new()));
    let force = object
        .as_ref()
        .map_or_else(|| Arc::new(Mutex::new(0.0)), |o| o.force.clone());
    let dm = Model::new(chain);
    let dd = dynamics::Data::new(&dm);
    let driven = Driven {
        controller,
        dynamics: (dm, dd),
        drive,
        force,
        log: log.clone(),
    };
    let mut sim = Simulation::new(Model::new(chain), space)
        .with_controller(Box::new(driven))
        .with_record_every(100);
    if gravity {
        sim = sim.with_gravity(Vector3::new(0.0, 0.0, -9.81)).unwrap();
    }
    if let Some(o) = object {
        sim = sim.with_joint_force(Box::new(o));
    }
    sim.run(q0, &vec![0.0; q0.len()], duration, 1e-4, |_| {})
        .unwrap();
    log.lock().unwrap().clone()
}

/// The worst case of issue 16 sec. 2: the obstacle point switches in at every turning
/// point and out at every pass through `q_d` (about 40 switches per second) while the arm
/// swings about `q_d`; no gravity, object or external force, so the work from outside is
/// zero. With the tank, `H = 1/2 v^T M v + 1/2 e^T K_a e` never exceeds `H(0) + T(0)`
/// (robot.rs: the tank pays every injection and the damping fills it with at most the
/// 90 % of what it dissipates); without it the same switching pumps `H` far above that.
#[test]
fn the_tank_keeps_switching_points_passive() {
    let tank = Tank {
        initial: 0.01,
        max: 0.05,
        min: 0.0,
        fill: 0.9,
    };
    let q0: Vec<f64> = PLANAR_Q.iter().map(|x| x + 0.02).collect();
    let runs = [Some(tank), None].map(|tank| {
        let (_, chain, builder) = planar(false, true, 0.05);
        // The tank alone (no transition): the switching is as abrupt as the solve makes it.
        let options = RobotOptions {
            transition: None,
            tank,
            ..RobotOptions::off()
        };
        let model = builder.robot(options).build().unwrap();
        let controller = Controller::new(model, &PLANAR_Q).unwrap();
        run(
            &chain,
            TaskSpace::Planar,
            controller,
            Drive::Pump,
            None,
            false,
            &q0,
            3.0,
        )
    });
    let energy = |s: &Sample| s.kinetic + s.spring;
    let with = &runs[0];
    let bound = energy(&with[0]) + with[0].tank.unwrap();
    // RK4 at 0.1 ms on a ~0.2 s swing conserves energy to ~1e-8 relative; the tank's fill
    // is 10 % short of the dissipation it measures. 1e-6 J is far above the first and
    // far below what pumping adds.
    let peak = with.iter().map(energy).fold(0.0, f64::max);
    assert!(
        peak <= bound + 1e-6,
        "with the tank: peak {peak} J > {bound} J"
    );
    assert!(
        with.windows(2)
            .any(|w| (w[1].spring - w[0].spring).abs() > 1e-4),
        "the points did switch"
    );
    let without = &runs[1];
    let bound = energy(&without[0]) + with[0].tank.unwrap();
    let peak = without.iter().map(energy).fold(0.0, f64::max);
    assert!(
        peak > 2.0 * bound,
        "without the tank the switching must gain energy: peak {peak} J, bound {bound} J"
    );
}

/// The object is removed at t = 1 s (and, in the second half, put back at 2 s): the
/// stiffness moves to the free arm's, which holds `q_d` in every direction, and the arm
/// settles there with no growing oscillation; planar and spatial, with and without
/// obstacle points, contact told by the caller or decided from the measured force.
#[test]
fn the_arm_settles_at_q_d_when_the_object_is_removed() {
    type Case = (&'static str, bool, bool);
    let cases: [Case; 4] = [
        ("planar", false, false),
        ("planar, pillar point, measured force", true, true),
        ("spatial", false, false),
        ("spatial, post point, measured force", true, true),
    ];
    for (name, obstacle, wrench) in cases {
        let spatial = name.starts_with("spatial");
        let options = RobotOptions {
            tank: Some(Tank {
                initial: 1.0,
                max: 5.0,
                ..Tank::default()
            }),
            contact: if wrench {
                ContactDetection::Wrench {
                    make: 1.0,
                    lose: 0.3,
                }
            } else {
                ContactDetection::Given
            },
            ..RobotOptions::default()
        };
        let (chain, model, q_d, k_o): (Chain, ControlModel, Vec<f64>, DMatrix<f64>) = if spatial {
            let robot = robot("iiwa14.urdf");
            let chain = robot.chain("iiwa_link_0", "iiwa_link_ee").unwrap();
            let c_o = diagonal(&[0.004, 0.004, 0.002, 0.2, 0.2, 0.2]);
            let mut b = ControlModel::builder(chain.clone(), TaskSpace::Spatial)
                .contact(
                    Vector3::zeros(),
                    Rotation3::identity(),
                    TargetSpec::diagonal(&[0.002, 0.002, 0.001, 0.1, 0.1, 0.1]),
                )
                .object_compliance(c_o.clone())
                .damping(DMatrix::identity(7, 7) * 5.0)
                .gravity_compensation(Vector3::new(0.0, 0.0, -9.81));
            if obstacle {
                let post = Obstacle::new("post", ObstacleShape::Sphere { radius: 0.05 })
                    .at(Vector3::new(0.237, 0.17, 0.71), Vector3::zeros());
                let scene = Scene::new(&robot, &chain, &[post]).unwrap();
                b = b.obstacles(
                    scene,
                    ObstaclePolicy::new(0.1, TaskSpace::Spatial),
                    TargetSpec::diagonal(&[0.0005]).rows(&[0]),
                );
            }
            let k_o = c_o.try_inverse().unwrap();
            (
                chain,
                b.robot(options).build().unwrap(),
                IIWA_Q.to_vec(),
                k_o,
            )
        } else {
            let (_, chain, b) = planar(true, obstacle, 1.0);
            let k_o = diagonal(&[1000.0, 200.0, 1.0 / 0.006]);
            (
                chain,
                b.robot(options).build().unwrap(),
                PLANAR_Q.to_vec(),
                k_o,
            )
        };
        let space = model.space();
        let contact = model.contact().frame.point;
        // The object's rest pose 1 cm beyond the contact at q_d (along base -z or -y): it
        // pushes back with K_o 1 cm, the arm settles off q_d while in contact.
        let mut kd = kinematics::Data::new(&chain);
        let poses = kinematics::fk(&chain, &mut kd, &q_d).unwrap();
        let shift = if spatial {
            Vector3::new(0.0, 0.0, -0.01)
        } else {
            Vector3::new(0.0, -0.01, 0.0)
        };
        let rest = Isometry3::from_parts(
            Translation3::from(poses.point(&contact).coords + shift),
            poses.link(contact.link).rotation,
        );
        let (lose, regain) = (1.0, 2.0);
        let removable = Removable {
            chain: chain.clone(),
            object: Object::new(contact, Rotation3::identity(), space, k_o).unwrap(),
            rest,
            lose,
            regain,
            force: Arc::new(Mutex::new(0.0)),
        };
        let controller = Controller::new(model, &q_d).unwrap();
        let log = run(
            &chain,
            space,
            controller,
            Drive::Contact {
                lose,
                regain,
                wrench,
            },
            Some(removable),
            spatial,
            &q_d,
            3.0,
        );
        let max_error = |a: f64, b: f64| {
            log.iter()
                .filter(|s| s.t >= a && s.t < b)
                .map(|s| s.error)
                .fold(0.0, f64::max)
        };
        let pressed = max_error(0.9, 1.0);
        assert!(
            pressed > 1e-3,
            "{name}: the object displaces the arm ({pressed})"
        );
        // Free: decaying toward q_d (the error at least halves from [1.4, 1.6) s to
        // [1.7, 2) s: no growing oscillation) and down to a quarter of the pressed
        // displacement before the contact is back (the free arm's softest direction has
        // the floor's stiffness, a tenth of the mean, so it is the slowest to settle).
        let (late, later) = (max_error(1.4, 1.6), max_error(1.7, 2.0));
        assert!(
            later <= 0.5 * late + 1e-9 && later < 0.25 * pressed,
            "{name}: free arm error {late} then {later} (pressed {pressed})"
        );
        // In contact again: back near the pressed equilibrium, its distance from the
        // final state shrinking (no growing oscillation).
        let last = log.last().unwrap().error;
        let spread = |a: f64, b: f64| {
            log.iter()
                .filter(|s| s.t >= a && s.t < b)
                .map(|s| (s.error - last).abs())
                .fold(0.0, f64::max)
        };
        let (again, end) = (spread(2.4, 2.7), spread(2.7, 3.0));
        assert!(
            end <= again + 1e-9 && (last - pressed).abs() < 0.2 * pressed,
            "{name}: regained contact: spread {again} then {end}, error {last} (pressed {pressed})"
        );
    }
}

/// The self-motion stiffness (`P^T K_n P`) leaves every point's `C_true` unchanged to
/// 1e-9 and gives the 8-link two-point case (rank 6 of 8 joints under `paper`) a stiffness
/// in every direction.
#[test]
fn self_motion_stiffness_leaves_c_true_unchanged() {
    let (_, _, builder) = planar(true, false, 1.0);
    let builder = builder.point(
        "mid",
        "link4",
        Vector3::new(0.1, 0.0, 0.0),
        Rotation3::identity(),
        TargetSpec::diagonal(&[0.005, 0.001, 0.001]),
    );
    // (Active stiffness leaves this case unbounded along a direction that moves a point,
    // which the self-motion stiffness rightly does not touch.)
    for method in [Method::Paper, Method::FreeEnd] {
        let off = builder
            .clone()
            .method(method)
            .robot(RobotOptions::off())
            .build()
            .unwrap();
        let on = off
            .clone()
            .with_robot(RobotOptions {
                self_motion: SelfMotion::Stiffness(20.0),
                ..RobotOptions::off()
            })
            .unwrap();
        let c = |model: &ControlModel| {
            let mut data = ControlData::new(model);
            data.set_evaluation(true);
            control::step(model, &mut data, &PLANAR_Q, &[0.0; 8], &PLANAR_Q)
                .unwrap()
                .clone()
        };
        let (a, b) = (c(&off), c(&on));
        assert!(
            b.self_motion_directions() >= 1,
            "{method}: 6 rows on 8 joints"
        );
        let ca = a.evaluation().unwrap().true_compliance.clone();
        let cb = b.evaluation().unwrap().true_compliance.clone();
        let (Some(ca), Some(cb)) = (ca, cb) else {
            panic!("{method}: bounded off {} on {}", a.bounded(), b.bounded());
        };
        assert_relative_eq!(ca, cb, epsilon = 1e-9 * ca.amax());
        // K_theta = K_j + J_m^T K_o J_m: every eigenvalue now at least ~K_n's order.
        let kt = b.evaluation().unwrap().closed_chain_stiffness.clone();
        let min = kt.symmetric_eigenvalues().min();
        let ka = a.evaluation().unwrap().closed_chain_stiffness.clone();
        let min_off = ka.symmetric_eigenvalues().min();
        assert!(
            min_off.abs() < 1e-6 * ka.amax(),
            "{method}: off has a free direction ({min_off})"
        );
        assert!(min > 1e-3 * 20.0, "{method}: {min}");
    }
}

/// Torque limits saturate the command and say where; the torque-rate limit keeps each
/// tick within `rate dt` of the last; the URDF's effort is the default limit.
#[test]
fn limits_saturate_and_report() {
    let (_, chain, builder) = planar(true, false, 1.0);
    let limit = 3.0;
    let model = builder
        .robot(RobotOptions {
            torque_limit: TorqueLimit::Values(vec![limit; 8]),
            torque_rate_limit: Some(100.0),
            ..RobotOptions::off()
        })
        .build()
        .unwrap();
    let mut data = ControlData::new(&model);
    let q: Vec<f64> = PLANAR_Q.iter().map(|x| x + 0.2).collect();
    let c = control::step(&model, &mut data, &q, &[0.0; 8], &PLANAR_Q)
        .unwrap()
        .clone();
    assert!(c.saturated());
    for i in 0..8 {
        assert!(c.tau()[i].abs() <= limit + 1e-12);
        let law = c.tau()[i] + c.saturation()[i];
        // Unsaturated joints have zero saturation; saturated ones sit on the limit.
        if c.saturation()[i] != 0.0 {
            assert_relative_eq!(c.tau()[i].abs(), limit);
            assert!(law.abs() > limit);
        }
    }
    // Next tick far away: the rate limit holds the step to 100 N m/s * 1 ms.
    let q2: Vec<f64> = PLANAR_Q.iter().map(|x| x - 0.2).collect();
    let c2 = control::step(&model, &mut data, &q2, &[0.0; 8], &PLANAR_Q)
        .unwrap()
        .clone();
    assert!((c2.tau() - c.tau()).amax() <= 0.1 + 1e-12);
    // The URDF default: planar8's joints have <limit effort>.
    let urdf = ControlModel::builder(chain.clone(), TaskSpace::Planar)
        .contact(
            Vector3::new(0.2, 0.0, 0.0),
            Rotation3::identity(),
            TargetSpec::diagonal(&[0.001, 0.005, 0.005]),
        )
        .robot(RobotOptions {
            torque_limit: TorqueLimit::Urdf,
            ..RobotOptions::off()
        })
        .build()
        .unwrap();
    for (l, v) in urdf.torque_limits().iter().zip(chain.variables()) {
        let effort = v.limit.map_or(f64::INFINITY, |l| l.effort);
        assert_eq!(*l, if effort > 0.0 { effort } else { f64::INFINITY });
    }
    // A wrong count is an error naming the robot options.
    let bad = ControlModel::builder(chain, TaskSpace::Planar)
        .contact(
            Vector3::new(0.2, 0.0, 0.0),
            Rotation3::identity(),
            TargetSpec::diagonal(&[0.001, 0.005, 0.005]),
        )
        .robot(RobotOptions {
            torque_limit: TorqueLimit::Values(vec![1.0; 3]),
            ..RobotOptions::off()
        })
        .build();
    assert!(
        matches!(&bad, Err(control::Error::Field { field: control::Field::Robot, message }) if message.contains("3 values")),
        "{bad:?}"
    );
}
