//! The virtual arms against their defining property (METHOD.md section 2): for every
//! point, `J_Vh0 dθ_o = J_Vh1 dθ_o` exactly when the closed chain stays closed
//! (`do = J_m dθ`), and the contact's arms are `[J_m | 0]`, `[0 | I]` (eqs. 9, 10).

use approx::assert_relative_eq;
use kinematics::{Chain, Data, LinkPoint, LoadOptions, Robot, TaskSpace, fk};
use nalgebra::{DVector, Rotation3, Vector3};
use proptest::prelude::*;
use virtual_arm::{PointFrame, Rows, VirtualArms, compute_virtual_arms, row_blocks};

fn robot(name: &str) -> Robot {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../robots")
        .join(name);
    Robot::from_urdf_file(path, &LoadOptions::default()).expect("shipped robot loads")
}

fn point(
    chain: &Chain,
    space: TaskSpace,
    link: &str,
    offset: [f64; 3],
    rot: Rotation3<f64>,
    rows: Vec<usize>,
) -> PointFrame {
    PointFrame {
        point: LinkPoint::new(
            chain.link_id(link).expect("link on chain"),
            Vector3::from(offset),
        ),
        rotation: rot,
        rows: Rows::new(&rows, space).expect("valid rows"),
    }
}

/// Checks closure consistency and the contact blocks for random dθ.
fn check(chain: &Chain, space: TaskSpace, points: &[PointFrame], q: &[f64], dtheta: &[f64]) {
    for p in points {
        p.validate(chain, space).unwrap();
    }
    let mut data = Data::new(chain);
    let poses = fk(chain, &mut data, q).unwrap();
    // Sized for one row only: the call reshapes it.
    let mut arms = VirtualArms::with_capacity(chain, space, 1);
    compute_virtual_arms(chain, poses, space, points, &mut arms).unwrap();
    let m = chain.nq();
    let l = space.dim();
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
    let blocks: Vec<_> = row_blocks(points).collect();
    let contact_block = blocks.last().unwrap();
    let contact = points.last().unwrap();
    // Exactly, not to rounding: eq. (10) is set, not computed (the solver relies on it).
    for (k, row) in contact_block.clone().enumerate() {
        for c in 0..m {
            assert_eq!(arms.j1[(row, c)], 0.0);
        }
        for c in 0..l {
            let expected = if c == contact.rows.get(k) { 1.0 } else { 0.0 };
            assert_eq!(arms.j1[(row, m + c)], expected);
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
        let space = TaskSpace::Planar;
        let contact = point(&chain, space, "link8", [0.2, 0.0, 0.0], Rotation3::from_euler_angles(0.0, 0.0, task_yaw), vec![0, 1, 2]);
        let mid = point(&chain, space, &format!("link{link}"), [0.1, 0.0, 0.0], Rotation3::from_euler_angles(0.0, 0.0, yaw), vec![0, 2]);
        check(&chain, space, &[mid, contact], &q, &dt);
    }

    #[test]
    fn iiwa_elbow_row_and_contact_close(q in prop::collection::vec(-2.0..2.0f64, 7),
                                        dt in prop::collection::vec(-1.0..1.0f64, 7),
                                        rpy in prop::array::uniform3(-3.0..3.0f64)) {
        let robot = robot("iiwa14.urdf");
        let chain = robot.chain("iiwa_link_0", "iiwa_link_ee").unwrap();
        let rot = Rotation3::from_euler_angles(rpy[0], rpy[1], rpy[2]);
        let space = TaskSpace::Spatial;
        let contact = point(&chain, space, "iiwa_link_ee", [0.0, 0.0, 0.05], rot, (0..6).collect());
        let elbow = point(&chain, space, "iiwa_link_4", [0.0, 0.05, 0.1], rot.inverse(), vec![0]);
        let wrist = point(&chain, space, "iiwa_link_6", [0.0, 0.0, 0.0], Rotation3::identity(), vec![1, 3, 5]);
        check(&chain, space, &[elbow, wrist, contact], &q, &dt);
    }
}

#[test]
fn bad_points_are_refused() {
    let robot = robot("planar8.urdf");
    let chain = robot.chain("base_link", "link8").unwrap();
    let planar = TaskSpace::Planar;
    let tilted = point(
        &chain,
        planar,
        "link3",
        [0.1, 0.0, 0.0],
        Rotation3::from_euler_angles(0.3, 0.0, 0.0),
        vec![0],
    );
    assert!(matches!(
        tilted.validate(&chain, planar).unwrap_err(),
        virtual_arm::Error::NotPlanarFrame
    ));
    // The same frame is fine in a spatial task space.
    tilted.validate(&chain, TaskSpace::Spatial).unwrap();
    assert!(matches!(
        Rows::new(&[0, 3], planar).unwrap_err(),
        virtual_arm::Error::Rows { .. }
    ));
    assert!(matches!(
        Rows::new(&[1, 1], planar).unwrap_err(),
        virtual_arm::Error::Rows { .. }
    ));
    assert!(matches!(
        Rows::new(&[], planar).unwrap_err(),
        virtual_arm::Error::NoRows
    ));
    assert_eq!(Rows::new(&[2, 0], planar).unwrap().to_vec(), [2, 0]);
    assert_eq!(Rows::all(TaskSpace::Spatial).to_vec(), [0, 1, 2, 3, 4, 5]);
    // A link of another robot (an id the chain does not carry).
    let ghost = PointFrame {
        point: LinkPoint::new(kinematics::LinkId(999), Vector3::zeros()),
        rotation: Rotation3::identity(),
        rows: Rows::all(planar),
    };
    assert!(matches!(
        ghost.validate(&chain, planar).unwrap_err(),
        virtual_arm::Error::Kinematics { .. }
    ));
    let mut data = Data::new(&chain);
    let poses = fk(&chain, &mut data, &[0.0; 8]).unwrap();
    let mut arms = VirtualArms::with_capacity(&chain, planar, 3);
    assert!(matches!(
        compute_virtual_arms(&chain, poses, planar, &[], &mut arms).unwrap_err(),
        virtual_arm::Error::NoPoints
    ));
}
