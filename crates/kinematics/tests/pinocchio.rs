//! Forward kinematics and Jacobians against Pinocchio 4.1 reference values
//! (`tests/fixtures/pinocchio/<robot>.json`, written by `tools/pinocchio_reference.py`; see
//! that directory's README for the keys). Pinocchio's `LOCAL_WORLD_ALIGNED` is our
//! [`Frame::LocalWorldAligned`]; its base link frame is the world, as our chain's base.

mod common;

use approx::assert_relative_eq;
use kinematics::{Data, Frame, LinkPoint, LoadOptions, Robot, fk, jacobian};
use nalgebra::{Matrix3, Matrix6xX, Vector3};
use serde_json::Value;

/// Agreement with Pinocchio [m, -]: both evaluate the same products in double precision.
const PINOCCHIO_TOL: f64 = 1e-10;

fn vec3(v: &Value) -> Vector3<f64> {
    Vector3::from_iterator(floats(v))
}

fn floats(v: &Value) -> Vec<f64> {
    v.as_array()
        .expect("fixture array")
        .iter()
        .map(|x| x.as_f64().expect("fixture number"))
        .collect()
}

fn rows(v: &Value) -> Vec<Vec<f64>> {
    v.as_array()
        .expect("fixture matrix")
        .iter()
        .map(floats)
        .collect()
}

fn matrix6(v: &Value, nv: usize) -> Matrix6xX<f64> {
    let r = rows(v);
    assert_eq!(r.len(), 6);
    Matrix6xX::from_fn(nv, |i, j| r[i][j])
}

fn check_robot(name: &str) {
    let root = common::repo_root();
    let path = root.join(format!("tests/fixtures/pinocchio/{name}.json"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let fx: Value = serde_json::from_str(&text).unwrap();
    let robot = Robot::from_urdf_file(
        root.join(fx["urdf"].as_str().unwrap()),
        &LoadOptions::default(),
    )
    .unwrap();
    let links: Vec<&str> = fx["links"]
        .as_array()
        .unwrap()
        .iter()
        .map(|l| l.as_str().unwrap())
        .collect();
    let tip_name = fx["tip_link"].as_str().unwrap();
    let chain = robot.chain(links[0], tip_name).unwrap();
    let joint_names: Vec<&str> = fx["joint_names"]
        .as_array()
        .unwrap()
        .iter()
        .map(|j| j.as_str().unwrap())
        .collect();
    assert_eq!(chain.joint_names(), joint_names, "{name}: variable order");
    let nv = chain.nv();
    let tip = LinkPoint::new(chain.tip(), vec3(&fx["point"]));
    let mid = LinkPoint::new(
        chain
            .link_id(fx["mid_link"]["link"].as_str().unwrap())
            .unwrap(),
        vec3(&fx["mid_link"]["point"]),
    );
    let tip_origin = LinkPoint::new(chain.tip(), Vector3::zeros());
    let mut data = Data::new(&chain);
    let samples = fx["samples"].as_array().unwrap();
    assert!(!samples.is_empty());
    for sample in samples {
        let q = floats(&sample["q"]);
        let poses = fk(&chain, &mut data, &q).unwrap();
        for &link in &links {
            let want = &sample["link_poses"][link];
            let id = chain.link_id(link).unwrap();
            let got = poses.link(id);
            assert_relative_eq!(
                got.translation.vector,
                vec3(&want["translation"]),
                epsilon = PINOCCHIO_TOL
            );
            let r = rows(&want["rotation"]);
            let r = Matrix3::from_fn(|i, j| r[i][j]);
            assert_relative_eq!(
                got.rotation.to_rotation_matrix().into_inner(),
                r,
                epsilon = PINOCCHIO_TOL
            );
        }
        assert_relative_eq!(
            poses.point(&tip).coords,
            vec3(&sample["tip_point_position"]),
            epsilon = PINOCCHIO_TOL
        );
        assert_relative_eq!(
            poses.point(&mid).coords,
            vec3(&sample["mid_point_position"]),
            epsilon = PINOCCHIO_TOL
        );
        for (point, key) in [
            (&tip_origin, "jacobian_tip_origin"),
            (&tip, "jacobian_point"),
            (&mid, "jacobian_mid_link"),
        ] {
            let j = jacobian(&chain, poses, point, Frame::LocalWorldAligned).unwrap();
            assert_relative_eq!(j, matrix6(&sample[key], nv), epsilon = PINOCCHIO_TOL);
        }
    }
}

#[test]
fn planar8_matches_pinocchio() {
    check_robot("planar8");
}

#[test]
fn planar3_matches_pinocchio() {
    check_robot("planar3");
}

#[test]
fn iiwa14_matches_pinocchio() {
    check_robot("iiwa14");
}

#[test]
fn ur5_matches_pinocchio() {
    check_robot("ur5");
}

#[test]
fn chain8_matches_pinocchio() {
    check_robot("chain8");
}
