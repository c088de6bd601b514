//! The virtual arms against their defining property (METHOD.md section 2): for every
//! point, `J_Vh0 dθ_o = J_Vh1 dθ_o` exactly when the closed chain stays closed
//! (`do = J_m dθ`), and the contact's arms are `[J_m | 0]`, `[0 | I]` (eqs. 9, 10).

use approx::assert_relative_eq;
use kinematics::{Chain, Data, LoadOptions, Robot, TaskSpace, fk};
use nalgebra::{DVector, Rotation3, Vector3};
use proptest::prelude::*;
use virtual_arm::{Points, VirtualArms, VirtualPoint, compute_virtual_arms};

fn robot(name: &str) -> Robot {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../robots")
        .join(name);
    Robot::from_urdf_file(path, &LoadOptions::default()).expect("shipped robot loads")
}

fn point(
    chain: &Chain,
    name: &str,
    link: &str,
    offset: [f64; 3],
    rot: Rotation3<f64>,
    rows: Vec<usize>,
) -> VirtualPoint {
    let mut p = VirtualPoint::on_link(
        chain,
        name,
        link,
        Vector3::from(offset),
        rot,
        &vec![0.01; rows.len()],
    )
    .expect("link on chain");
    p.rows = rows;
    p
}

/// Checks closure consistency and the contact blocks for random dθ.
fn check(chain: &Chain, points: &Points, q: &[f64], dtheta: &[f64]) {
    points.validate(chain).unwrap();
    let mut data = Data::new(chain);
    let poses = fk(chain, &mut data, q).unwrap();
    let mut arms = VirtualArms::new(chain, points);
    compute_virtual_arms(chain, poses, points, &mut arms).unwrap();
    let m = chain.nq();
    let l = points.space.dim();
    let dt = DVector::from_column_slice(dtheta);
    let d_o = &arms.jm * &dt;
    let mut dto = DVector::zeros(m + l);
    dto.rows_mut(0, m).copy_from(&dt);
    dto.rows_mut(m, l).copy_from(&d_o);
    let lhs = &arms.j0 * &dto;
    let rhs = &arms.j1 * &dto;
    let scale = lhs.amax().max(1e-3);
    for i in 0..lhs.len() {
        assert!(
            (lhs[i] - rhs[i]).abs() <= 1e-12 * scale,
            "row {i}: {} vs {}",
            lhs[i],
            rhs[i]
        );
    }
    // A equals J_0's manipulator part; the contact's rows of J_1 are [0 | I] on its rows.
    assert_relative_eq!(arms.a, arms.j0.columns(0, m).into_owned(), epsilon = 0.0);
    let blocks = points.row_blocks();
    let contact_block = blocks.last().unwrap();
    for (k, row) in contact_block.clone().enumerate() {
        for c in 0..m {
            assert!(arms.j1[(row, c)].abs() < 1e-12);
        }
        for c in 0..l {
            let expected = if c == points.contact.rows[k] {
                1.0
            } else {
                0.0
            };
            assert_relative_eq!(arms.j1[(row, m + c)], expected, epsilon = 1e-12);
        }
    }
    // Perturbing do away from closure breaks the equality at the contact (so the test bites).
    let mut open = dto.clone();
    open[m] += 1e-3;
    let gap = &arms.j0 * &open - &arms.j1 * &open;
    assert!(gap.amax() > 1e-6);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn planar8_two_points_close(q in prop::collection::vec(-2.0..2.0f64, 8),
                                dt in prop::collection::vec(-1.0..1.0f64, 8),
                                yaw in -3.0..3.0f64, task_yaw in -3.0..3.0f64,
                                link in 1usize..=8) {
        let robot = robot("planar8.urdf");
        let chain = robot.chain("base_link", "link8").unwrap();
        let contact = point(&chain, "contact", "link8", [0.2, 0.0, 0.0], Rotation3::from_euler_angles(0.0, 0.0, task_yaw), vec![0, 1, 2]);
        let mid = point(&chain, "mid", &format!("link{link}"), [0.1, 0.0, 0.0], Rotation3::from_euler_angles(0.0, 0.0, yaw), vec![0, 2]);
        let points = Points { space: TaskSpace::Planar, virtual_points: vec![mid], contact };
        check(&chain, &points, &q, &dt);
    }

    #[test]
    fn iiwa_elbow_row_and_contact_close(q in prop::collection::vec(-2.0..2.0f64, 7),
                                        dt in prop::collection::vec(-1.0..1.0f64, 7),
                                        rpy in prop::array::uniform3(-3.0..3.0f64)) {
        let robot = robot("iiwa14.urdf");
        let chain = robot.chain("iiwa_link_0", "iiwa_link_ee").unwrap();
        let rot = Rotation3::from_euler_angles(rpy[0], rpy[1], rpy[2]);
        let contact = point(&chain, "contact", "iiwa_link_ee", [0.0, 0.0, 0.05], rot, (0..6).collect());
        let elbow = point(&chain, "elbow", "iiwa_link_4", [0.0, 0.05, 0.1], rot.inverse(), vec![0]);
        let wrist = point(&chain, "wrist", "iiwa_link_6", [0.0, 0.0, 0.0], Rotation3::identity(), vec![1, 3, 5]);
        let points = Points { space: TaskSpace::Spatial, virtual_points: vec![elbow, wrist], contact };
        check(&chain, &points, &q, &dt);
    }
}

#[test]
fn bad_points_are_named() {
    let robot = robot("planar8.urdf");
    let chain = robot.chain("base_link", "link8").unwrap();
    let contact = point(
        &chain,
        "contact",
        "link8",
        [0.2, 0.0, 0.0],
        Rotation3::identity(),
        vec![0, 1, 2],
    );
    let tilted = point(
        &chain,
        "tilted",
        "link3",
        [0.1, 0.0, 0.0],
        Rotation3::from_euler_angles(0.3, 0.0, 0.0),
        vec![0],
    );
    let points = Points {
        space: TaskSpace::Planar,
        virtual_points: vec![tilted],
        contact: contact.clone(),
    };
    let err = points.validate(&chain).unwrap_err();
    assert!(matches!(err, virtual_arm::Error::NotPlanarFrame { .. }));
    assert!(err.to_string().contains("tilted"));

    let bad_rows = point(
        &chain,
        "rows",
        "link3",
        [0.1, 0.0, 0.0],
        Rotation3::identity(),
        vec![0, 3],
    );
    let points = Points {
        space: TaskSpace::Planar,
        virtual_points: vec![bad_rows],
        contact: contact.clone(),
    };
    assert!(matches!(
        points.validate(&chain).unwrap_err(),
        virtual_arm::Error::Rows { .. }
    ));

    let err = VirtualPoint::on_link(
        &chain,
        "ghost",
        "no_such_link",
        Vector3::zeros(),
        Rotation3::identity(),
        &[0.1],
    )
    .unwrap_err();
    assert!(err.to_string().contains("ghost") && err.to_string().contains("no_such_link"));

    let mut dup = contact.clone();
    dup.rows = vec![0];
    dup.compliance = nalgebra::DMatrix::from_element(1, 1, 0.01);
    dup.weight = DVector::from_element(1, 1.0);
    let points = Points {
        space: TaskSpace::Planar,
        virtual_points: vec![dup],
        contact,
    };
    assert!(matches!(
        points.validate(&chain).unwrap_err(),
        virtual_arm::Error::DuplicateName { .. }
    ));
}
