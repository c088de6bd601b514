//! Jacobians against central finite differences of forward kinematics (STYLE.md recipe:
//! central h = 1e-6, rel. tol. 1e-6, perturbing q through `integrate`), and forward
//! kinematics against an independent evaluation of the URDF spec, on random trees that
//! are written as URDF text and loaded by the parser.

mod common;

use approx::assert_relative_eq;
use common::{FD_TOL, TreeSpec, fd_jacobian, planar_urdf, tree_spec};
use kinematics::{
    Data, Frame, LinkId, LinkPoint, LoadOptions, Robot, fk, fk_link, frame_jacobian_into, jacobian,
    jacobian_into,
};
use nalgebra::{Matrix6xX, Rotation3, Vector3};
use proptest::prelude::*;

/// FK agreement with the reference evaluation [m, -]: both are products of a few dozen
/// well-conditioned transforms, so only round-off separates them.
const FK_TOL: f64 = 1e-10;
/// Agreement of Jacobians that differ only by an exact change of basis or reference point [-].
const FRAME_TOL: f64 = 1e-12;

fn scale(j: &Matrix6xX<f64>) -> f64 {
    j.amax().max(1.0)
}

/// Applies `blockdiag(R^T, R^T)`.
fn rotate_rows(r: &Rotation3<f64>, j: &Matrix6xX<f64>) -> Matrix6xX<f64> {
    let mut out = j.clone();
    let rt = r.transpose();
    for c in 0..j.ncols() {
        let lin = rt * j.fixed_view::<3, 1>(0, c);
        let ang = rt * j.fixed_view::<3, 1>(3, c);
        out.fixed_view_mut::<3, 1>(0, c).copy_from(&lin);
        out.fixed_view_mut::<3, 1>(3, c).copy_from(&ang);
    }
    out
}

fn check_tree(spec: &TreeSpec) -> Result<(), TestCaseError> {
    let text = spec.urdf();
    let robot = Robot::from_urdf_str(&text, &LoadOptions::default())
        .map_err(|e| TestCaseError::fail(format!("{e}\n{text}")))?;
    let chain = robot
        .chain(
            &TreeSpec::link_name(spec.base),
            &TreeSpec::link_name(spec.tip),
        )
        .map_err(|e| TestCaseError::fail(e.to_string()))?;
    let vars = spec.variables();
    prop_assert_eq!(chain.nq(), vars.len());
    let names: Vec<String> = vars.iter().map(|j| format!("joint{j}")).collect();
    prop_assert_eq!(chain.joint_names(), names);
    let q = &spec.q[..chain.nq()];

    let mut data = Data::new(&chain);
    let poses = fk(&chain, &mut data, q).map_err(|e| TestCaseError::fail(e.to_string()))?;
    let reference = spec.reference_poses(q);
    for (i, want) in reference.iter().enumerate() {
        let id = LinkId(i);
        if chain.link(id).is_err() {
            continue; // not below the base
        }
        let got = poses.link(id);
        assert_relative_eq!(
            got.translation.vector,
            want.translation.vector,
            epsilon = FK_TOL
        );
        assert_relative_eq!(
            got.rotation.to_rotation_matrix().into_inner(),
            want.rotation.to_rotation_matrix().into_inner(),
            epsilon = FK_TOL
        );
    }

    let oriented = Rotation3::from_euler_angles(0.3, -1.1, 2.0);
    for &(link, offset) in &spec.points {
        let id = LinkId(link);
        let point = LinkPoint::new(id, Vector3::from(offset));
        if chain.link(id).is_err() {
            prop_assert!(jacobian(&chain, poses, &point, Frame::LocalWorldAligned).is_err());
            continue;
        }
        let j = jacobian(&chain, poses, &point, Frame::LocalWorldAligned)
            .map_err(|e| TestCaseError::fail(e.to_string()))?;
        let fd = fd_jacobian(&chain, q, &point);
        let s = scale(&j);
        assert_relative_eq!(j, fd, epsilon = FD_TOL * s, max_relative = FD_TOL);

        // The other frames are exact changes of basis / reference point of the same twist.
        let r_link = poses.link(id).rotation.to_rotation_matrix();
        let local = jacobian(&chain, poses, &point, Frame::Local).unwrap();
        assert_relative_eq!(local, rotate_rows(&r_link, &j), epsilon = FRAME_TOL * s);
        let ori = jacobian(&chain, poses, &point, Frame::Oriented(oriented)).unwrap();
        assert_relative_eq!(ori, rotate_rows(&oriented, &j), epsilon = FRAME_TOL * s);
        // World: the velocity of the body point at the base origin, v_o = v_p + p × ω.
        let world = jacobian(&chain, poses, &point, Frame::World).unwrap();
        let p = poses.point(&point).coords;
        for c in 0..j.ncols() {
            let w = j.fixed_view::<3, 1>(3, c).into_owned();
            let v = j.fixed_view::<3, 1>(0, c) + p.cross(&w);
            assert_relative_eq!(
                world.fixed_view::<3, 1>(0, c).into_owned(),
                v,
                epsilon = FRAME_TOL * s * (1.0 + p.norm())
            );
            assert_relative_eq!(
                world.fixed_view::<3, 1>(3, c).into_owned(),
                w,
                epsilon = FRAME_TOL * s
            );
        }
        // jacobian_into overwrites whatever the buffer held.
        let mut out = Matrix6xX::from_element(chain.nq(), 7.0);
        jacobian_into(&chain, poses, &point, Frame::Local, &mut out).unwrap();
        assert_relative_eq!(out, local, epsilon = 0.0);
        // The forward pass on the point's support alone (fresh data: nothing else placed)
        // does the same arithmetic as the full one on what the point needs: equal bits.
        let mut support = Data::new(&chain);
        let pose = fk_link(&chain, &mut support, q, id).unwrap();
        prop_assert_eq!(pose, poses.link(id));
        for (frame, full) in [
            (Frame::LocalWorldAligned, &j),
            (Frame::Local, &local),
            (Frame::World, &world),
        ] {
            frame_jacobian_into(&chain, &mut support, q, &point, frame, &mut out).unwrap();
            prop_assert_eq!(&out, full);
        }
        // Data that stores the base-frame axes in the forward pass (Data::with_axes):
        // the Jacobians read them instead of rotating each axis, the same expression, so
        // the same bits, from the full pass and from the support's.
        let mut with_axes = Data::with_axes(&chain);
        let cached = fk(&chain, &mut with_axes, q).unwrap();
        let mut support_axes = Data::with_axes(&chain);
        for (frame, full) in [
            (Frame::LocalWorldAligned, &j),
            (Frame::Local, &local),
            (Frame::World, &world),
        ] {
            jacobian_into(&chain, cached, &point, frame, &mut out).unwrap();
            prop_assert_eq!(&out, full);
            frame_jacobian_into(&chain, &mut support_axes, q, &point, frame, &mut out).unwrap();
            prop_assert_eq!(&out, full);
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn random_trees_match_finite_differences_and_reference_fk(spec in tree_spec(40)) {
        check_tree(&spec)?;
    }
}

/// A mimic joint on the path between its leader and the tip: the leader's column must
/// hold the leader's own twist plus multiplier × the mimic joint's twist, which the
/// finite differences see because perturbing the leader moves both joints.
#[test]
fn mimic_joint_folds_into_leader_column() {
    let text = r#"<robot name="m">
      <link name="a"/><link name="b"/><link name="c"/><link name="d"/>
      <joint name="j1" type="revolute"><parent link="a"/><child link="b"/>
        <axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
      <joint name="j2" type="prismatic"><parent link="b"/><child link="c"/>
        <origin xyz="0.3 0 0" rpy="0.4 0 0"/><axis xyz="1 1 0"/>
        <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
      <joint name="jm" type="revolute"><parent link="c"/><child link="d"/>
        <origin xyz="0.2 0.1 0"/><axis xyz="0 1 0"/><mimic joint="j1" multiplier="-1.7" offset="0.3"/>
        <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
    </robot>"#;
    let robot = Robot::from_urdf_str(text, &LoadOptions::default()).unwrap();
    let chain = robot.chain("a", "d").unwrap();
    assert_eq!(chain.joint_names(), ["j1", "j2"]);
    let q = [0.7, 0.25];
    let mut data = Data::new(&chain);
    let poses = fk(&chain, &mut data, &q).unwrap();
    // The mimic joint's position follows the relation q_m = -1.7 q_1 + 0.3.
    let mimic_segment = chain
        .segments()
        .iter()
        .position(|s| s.name == "jm")
        .unwrap();
    assert_relative_eq!(
        poses.segment_position(mimic_segment),
        -1.7 * 0.7 + 0.3,
        epsilon = 1e-15
    );
    let tip = LinkPoint::new(chain.tip(), Vector3::new(0.1, 0.2, -0.05));
    let j = jacobian(&chain, poses, &tip, Frame::LocalWorldAligned).unwrap();
    let fd = fd_jacobian(&chain, &q, &tip);
    assert_relative_eq!(j, fd, epsilon = FD_TOL, max_relative = FD_TOL);
    // The angular row of j1's column: z of j1 plus -1.7 × jm's axis (base y rotated by
    // j1 and j2's rpy), so it is not the unit z a plain revolute column would be.
    let own = Vector3::z();
    let folded = j.fixed_view::<3, 1>(3, 0).into_owned();
    assert!(
        (folded - own).norm() > 1.0,
        "mimic twist missing from the leader column: {folded}"
    );
}

/// Planar n-link arm against its closed form: tip x = Σ L cos(θ_1 + … + θ_i),
/// y = Σ L sin(…), and the tip Jacobian's column k = Σ_{i≥k} L (−sin, cos) of the
/// partial sums (standard planar-arm kinematics).
#[test]
fn planar_arm_matches_closed_form() {
    let n = 8;
    let l = 0.2;
    let robot = Robot::from_urdf_str(&planar_urdf(n, l), &LoadOptions::default()).unwrap();
    let chain = robot.chain("base_link", &format!("link{n}")).unwrap();
    let q: Vec<f64> = (0..n).map(|i| 0.3 - 0.17 * i as f64).collect();
    let mut data = Data::new(&chain);
    let poses = fk(&chain, &mut data, &q).unwrap();
    let tip = LinkPoint::new(chain.tip(), Vector3::new(l, 0.0, 0.0));
    let angles: Vec<f64> = q
        .iter()
        .scan(0.0, |s, &t| {
            *s += t;
            Some(*s)
        })
        .collect();
    let x: f64 = angles.iter().map(|a| l * a.cos()).sum();
    let y: f64 = angles.iter().map(|a| l * a.sin()).sum();
    let p = poses.point(&tip);
    assert_relative_eq!(p.x, x, epsilon = 1e-14);
    assert_relative_eq!(p.y, y, epsilon = 1e-14);
    assert_relative_eq!(p.z, 0.0, epsilon = 1e-14);
    let j = jacobian(&chain, poses, &tip, Frame::LocalWorldAligned).unwrap();
    for k in 0..n {
        let jx: f64 = angles[k..].iter().map(|a| -l * a.sin()).sum();
        let jy: f64 = angles[k..].iter().map(|a| l * a.cos()).sum();
        assert_relative_eq!(j[(0, k)], jx, epsilon = 1e-14);
        assert_relative_eq!(j[(1, k)], jy, epsilon = 1e-14);
        assert_relative_eq!(j[(5, k)], 1.0, epsilon = 1e-15);
    }
}
