//! The object spring: first-order force, and the rotation error near π.

use approx::assert_relative_eq;
use kinematics::{LinkId, LinkPoint, TaskSpace};
use nalgebra::{
    DMatrix, DVector, Isometry3, Rotation3, Translation3, UnitQuaternion, Vector3, Vector6,
};
use simulation::{Object, pose_error, rotation_log};
use std::f64::consts::PI;

fn stiffness6() -> DMatrix<f64> {
    // Symmetric positive definite with couplings, [N/m, N/rad, N m/rad].
    let mut k = DMatrix::from_diagonal(&DVector::from_vec(vec![
        900.0, 500.0, 700.0, 40.0, 30.0, 20.0,
    ]));
    k[(0, 5)] = 15.0;
    k[(5, 0)] = 15.0;
    k[(1, 3)] = -8.0;
    k[(3, 1)] = -8.0;
    k
}

#[test]
fn tiny_displacement_force_is_minus_k_times_displacement() {
    // Displace the contact frame by dp (base frame) and turn it by dphi (base frame);
    // in task axes the displacement is [R_t^T dp; R_t^T dphi], and the force must be
    // -K_o times it up to second order: |δ| = 1e-6, so a relative 1e-5 bar.
    let rest = Isometry3::from_parts(
        Translation3::new(0.4, -0.1, 0.7),
        UnitQuaternion::from_euler_angles(0.5, -1.2, 2.0),
    );
    let rt = Rotation3::from_euler_angles(-0.3, 0.8, 0.1);
    let dp = Vector3::new(0.7, -0.2, 0.4) * 1e-6;
    let dphi = Vector3::new(-0.3, 0.9, 0.5) * 1e-6;
    let current = Isometry3::from_parts(
        Translation3::from(rest.translation.vector + dp),
        UnitQuaternion::from_scaled_axis(dphi) * rest.rotation,
    );
    let lin = rt.inverse_transform_vector(&dp);
    let ang = rt.inverse_transform_vector(&dphi);
    let d = Vector6::new(lin.x, lin.y, lin.z, ang.x, ang.y, ang.z);
    let point = LinkPoint::new(LinkId(1), Vector3::zeros());

    let spatial = Object::new(point, rt, TaskSpace::Spatial, stiffness6()).unwrap();
    let expected = -(stiffness6() * DVector::from_column_slice(d.as_slice()));
    assert_relative_eq!(
        spatial.force(&rest, &current),
        expected,
        max_relative = 1e-5,
        epsilon = 1e-12
    );

    // Planar: rows (x, y, rot z) only, with a planar task frame and a move in the plane.
    let rz = Rotation3::from_axis_angle(&Vector3::z_axis(), 0.7);
    let k3 = DMatrix::from_row_slice(
        3,
        3,
        &[1000.0, 50.0, 0.0, 50.0, 200.0, 3.0, 0.0, 3.0, 166.7],
    );
    let planar = Object::new(point, rz, TaskSpace::Planar, k3.clone()).unwrap();
    let dp = Vector3::new(0.3, -0.8, 0.0) * 1e-6;
    let dz = 0.6e-6;
    let current = Isometry3::from_parts(
        Translation3::from(rest.translation.vector + dp),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), dz) * rest.rotation,
    );
    let l = rz.inverse_transform_vector(&dp);
    let expected = -(&k3 * DVector::from_vec(vec![l.x, l.y, dz]));
    assert_relative_eq!(
        planar.force(&rest, &current),
        expected,
        max_relative = 1e-5,
        epsilon = 1e-12
    );
}

#[test]
fn rotation_error_near_pi_keeps_its_sign_across_the_double_cover() {
    // Rz(π - ε) is a turn of π - ε about +z; Rz(π + ε) the same turn about -z. Both
    // quaternion signs of each must give the same error.
    let rest = Isometry3::identity();
    let eps = 1e-3;
    for (angle, expected_z) in [(PI - eps, PI - eps), (PI + eps, -(PI - eps))] {
        let q = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), angle);
        for quat in [q, UnitQuaternion::new_unchecked(-q.into_inner())] {
            let phi = rotation_log(&quat);
            assert_relative_eq!(phi, Vector3::new(0.0, 0.0, expected_z), epsilon = 1e-12);
            let e = pose_error(
                &rest,
                &Isometry3::from_parts(Translation3::identity(), quat),
                &Rotation3::identity(),
            );
            assert_relative_eq!(e[5], expected_z, epsilon = 1e-12);
        }
    }
    // Just below π the magnitude approaches π continuously.
    let q = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), PI - 1e-9);
    assert_relative_eq!(rotation_log(&q).norm(), PI - 1e-9, epsilon = 1e-12);
}

#[test]
fn potential_is_half_e_k_e() {
    let point = LinkPoint::new(LinkId(1), Vector3::zeros());
    let object = Object::new(
        point,
        Rotation3::identity(),
        TaskSpace::Spatial,
        stiffness6(),
    )
    .unwrap();
    let current = Isometry3::new(
        Vector3::new(0.01, 0.02, -0.03),
        Vector3::new(0.1, -0.2, 0.3),
    );
    let e = object.error(&Isometry3::identity(), &current);
    let f = object.force(&Isometry3::identity(), &current);
    assert_relative_eq!(
        object.potential(&Isometry3::identity(), &current),
        -0.5 * e.dot(&f),
        epsilon = 1e-15
    );
    assert!(e.norm() > 0.1);
}
