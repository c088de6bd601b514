//! A statics check through the dynamics: with a fixed joint stiffness the arm settles
//! under a small external force at the linear prediction `dX = J K_theta^+ J^T f`
//! (METHOD.md sec. 5, here without an object: K_theta = K_j).

mod common;

use common::chain;
use dynamics::{Controller, ExternalForce, Model, Simulation, TrackedPoint};
use kinematics::{Data, Frame, LinkPoint, TaskSpace, fk, jacobian};
use nalgebra::{DMatrix, DVector, Rotation3, Vector3, dvector};

#[test]
fn small_force_settles_at_the_linear_prediction() {
    let c = chain("planar3");
    let q0 = [0.4, 0.9, -0.6];
    let tip = LinkPoint::new(c.tip(), Vector3::new(0.2, 0.0, 0.0));
    let frame = Rotation3::from_axis_angle(&Vector3::z_axis(), 0.5);
    // J: the tip's planar Jacobian in its own frame.
    let mut kd = Data::new(&c);
    let poses = fk(&c, &mut kd, &q0).unwrap();
    let j = TaskSpace::Planar.project(&jacobian(&c, poses, &tip, Frame::Oriented(frame)).unwrap());
    // Active stiffness K_j = J^T K J (Salisbury), joint damping B_j = 2 I.
    let k = DMatrix::from_diagonal(&dvector![400.0, 200.0, 20.0]);
    let k_j = j.transpose() * &k * &j;
    let controller = Controller::new(
        k_j.clone(),
        DMatrix::identity(3, 3) * 2.0,
        DVector::from_column_slice(&q0),
    );
    let f = dvector![0.2, -0.1, 0.01];
    let mut sim = Simulation::new(Model::new(&c), TaskSpace::Planar)
        .with_controller(controller)
        .unwrap()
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
    let predicted = &j * k_j.pseudo_inverse(1e-12).unwrap() * j.transpose() * &f;
    // Sanity: with K_j = J^T K J the prediction is K^-1 f.
    approx::assert_relative_eq!(
        predicted,
        k.try_inverse().unwrap() * &f,
        max_relative = 1e-9
    );
    for r in 0..3 {
        let err = (settled[r] - predicted[r]).abs() / predicted[r].abs();
        assert!(
            err < 0.01,
            "row {r}: settled {} vs predicted {}",
            settled[r],
            predicted[r]
        );
    }
    // And it has settled: the last velocities are negligible.
    assert!(trace.v[trace.len() - 1].norm() < 1e-6);
}
