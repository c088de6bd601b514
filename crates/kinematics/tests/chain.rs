//! Chain extraction: variable order, mimic joints on and off the path, locked joints
//! from a full named state (`chain_at`).

mod common;

use approx::assert_relative_eq;
use common::{FD_TOL, fd_jacobian};
use kinematics::{Data, Frame, LinkPoint, LoadOptions, Robot, fk, jacobian};
use nalgebra::Vector3;

const LIMIT: &str = r#"<limit lower="-2" upper="2" effort="1" velocity="1"/>"#;

/// a -j1-> b -j2-> c -j3-> t (the chain), and two branches: b -jd-> d -je-> e, and
/// c -jm-> m with jm mimicking j1; `extra` goes inside j2 (e.g. a mimic).
fn tree(j2_extra: &str) -> Robot {
    let link = |n: &str| {
        format!(
            r#"<link name="{n}"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>"#
        )
    };
    let joint = |n: &str, p: &str, c: &str, body: &str| {
        format!(
            r#"<joint name="{n}" type="revolute"><parent link="{p}"/><child link="{c}"/>{body}{LIMIT}</joint>"#
        )
    };
    let links: String = ["a", "b", "c", "t", "d", "e", "m"]
        .iter()
        .map(|n| link(n))
        .collect();
    let text = format!(
        "<robot name=\"tree\">{links}{}{}{}{}{}{}</robot>",
        joint(
            "j1",
            "a",
            "b",
            r#"<origin xyz="0 0 0.1"/><axis xyz="0 0 1"/>"#
        ),
        joint(
            "j2",
            "b",
            "c",
            &format!(r#"<origin xyz="0.3 0 0" rpy="0.2 0.1 0"/><axis xyz="0 1 0"/>{j2_extra}"#)
        ),
        joint(
            "j3",
            "c",
            "t",
            r#"<origin xyz="0.25 0.05 0"/><axis xyz="1 0 1"/>"#
        ),
        joint(
            "jd",
            "b",
            "d",
            r#"<origin xyz="0 0.2 0" rpy="0 0 0.7"/><axis xyz="1 0 0"/>"#
        ),
        joint(
            "je",
            "d",
            "e",
            r#"<origin xyz="0.1 0 0.1"/><axis xyz="0 1 0"/>"#
        ),
        joint(
            "jm",
            "c",
            "m",
            r#"<origin xyz="0 -0.1 0"/><axis xyz="0 0 1"/><mimic joint="j1" multiplier="0.5" offset="-0.2"/>"#
        ),
    );
    Robot::from_urdf_str(&text, &LoadOptions::default()).unwrap()
}

fn state(pairs: &[(&str, f64)]) -> Vec<(String, f64)> {
    pairs.iter().map(|(n, v)| ((*n).to_owned(), *v)).collect()
}

#[test]
fn chain_structure() {
    let robot = tree("");
    let chain = robot.chain("a", "t").unwrap();
    assert_eq!(chain.joint_names(), ["j1", "j2", "j3"]);
    assert_eq!(chain.nq(), 3);
    assert_eq!(chain.nv(), 3);
    // Segments: the three variables plus the off-path mimic jm (it moves with j1).
    let names: Vec<&str> = chain.segments().iter().map(|s| s.name.as_str()).collect();
    assert_eq!(names.len(), 4);
    for n in ["j1", "j2", "j3", "jm"] {
        assert!(names.contains(&n), "{names:?}");
    }
    for (i, s) in chain.segments().iter().enumerate() {
        assert!(
            s.parent.is_none_or(|p| p < i),
            "segment {i} before its parent"
        );
    }
    let path: Vec<&str> = chain.path().iter().map(|&l| chain.link_name(l)).collect();
    assert_eq!(path, ["a", "b", "c", "t"]);
    // Every link is carried (a is the root), parents before children.
    let carried = chain.carried_links();
    assert_eq!(carried.len(), 7);
    for &l in carried {
        if let Some(j) = robot.link(l).parent_joint {
            let parent = robot.joint(j).parent;
            let pos = |x| carried.iter().position(|&c| c == x).unwrap();
            assert!(pos(parent) < pos(l));
        }
    }
    let j2 = chain
        .segments()
        .iter()
        .position(|s| s.name == "j2")
        .unwrap();
    let j1 = chain
        .segments()
        .iter()
        .position(|s| s.name == "j1")
        .unwrap();
    let e = chain.link_id("e").unwrap();
    let t = chain.link_id("t").unwrap();
    assert!(chain.moves_link(j2, t).unwrap());
    assert!(
        !chain.moves_link(j2, e).unwrap(),
        "e hangs from b, above j2"
    );
    assert!(chain.moves_link(j1, e).unwrap());
    assert!(chain.segment_supports(j1, j2) && !chain.segment_supports(j2, j1));
    let v = &chain.variables()[1];
    assert_eq!(v.name, "j2");
    assert_relative_eq!(v.limit.unwrap().upper, 2.0, epsilon = 0.0);
    // A chain that starts mid-tree carries only what hangs below its base.
    let sub = robot.chain("c", "t").unwrap();
    assert_eq!(sub.joint_names(), ["j3"]);
    assert!(sub.link_id("b").is_err() && sub.link_id("m").is_ok());
}

/// The off-path mimic joint jm really moves with j1: its link's Jacobian has a j1
/// column carrying 1 × j1's twist + 0.5 × jm's, which finite differences confirm.
#[test]
fn off_path_mimic_moves_with_its_leader() {
    let robot = tree("");
    let chain = robot.chain("a", "t").unwrap();
    let q = [0.4, -0.6, 1.1];
    let mut data = Data::new(&chain);
    let poses = fk(&chain, &mut data, &q).unwrap();
    let jm = chain
        .segments()
        .iter()
        .position(|s| s.name == "jm")
        .unwrap();
    assert_relative_eq!(poses.segment_position(jm), 0.5 * 0.4 - 0.2, epsilon = 1e-15);
    let point = LinkPoint::new(chain.link_id("m").unwrap(), Vector3::new(0.1, 0.05, -0.02));
    let j = jacobian(&chain, poses, &point, Frame::LocalWorldAligned).unwrap();
    let fd = fd_jacobian(&chain, &q, &point);
    assert_relative_eq!(j, fd, epsilon = FD_TOL, max_relative = FD_TOL);
    // Angular velocity of m per unit q1: z (j1) + 0.5 × jm's z axis, which is not parallel
    // to the base z because j2 tilts it.
    assert!((j.fixed_view::<3, 1>(3, 0).into_owned() - Vector3::z()).norm() > 0.1);
    assert_relative_eq!(j.column(2).norm(), 0.0, epsilon = 0.0); // j3 does not move m
}

/// A mimic on the path whose leader is off the chain is locked at the relation's value
/// of the leader's locked position; chained mimics compose their affine maps.
#[test]
fn path_mimic_of_an_off_chain_leader_is_locked() {
    let mimicking = tree(r#"<mimic joint="jd" multiplier="-2" offset="0.1"/>"#);
    let plain = tree("");
    let (chain, q) = mimicking
        .chain_at("a", "t", &state(&[("j1", 0.3), ("j3", -0.4), ("jd", 0.25)]))
        .unwrap();
    assert_eq!(chain.joint_names(), ["j1", "j3"]);
    assert_eq!(q, [0.3, -0.4]);
    let (plain_chain, plain_q) = plain
        .chain_at(
            "a",
            "t",
            &state(&[
                ("j1", 0.3),
                ("j2", -2.0 * 0.25 + 0.1),
                ("j3", -0.4),
                ("jd", 0.25),
            ]),
        )
        .unwrap();
    let mut d1 = Data::new(&chain);
    let mut d2 = Data::new(&plain_chain);
    let p1 = fk(&chain, &mut d1, &q).unwrap();
    let p2 = fk(&plain_chain, &mut d2, &plain_q).unwrap();
    for name in ["b", "c", "t", "d", "e", "m"] {
        let a = p1.link(chain.link_id(name).unwrap());
        let b = p2.link(plain_chain.link_id(name).unwrap());
        assert_relative_eq!(a.to_homogeneous(), b.to_homogeneous(), epsilon = 1e-14);
    }
}

#[test]
fn mimic_of_a_mimic_composes() {
    // j3 mimics j2 (gain 3, offset 0.5), and j2 mimics j1 (gain -2, offset 0.1):
    // q3 = 3 (-2 q1 + 0.1) + 0.5.
    let robot = tree(r#"<mimic joint="j1" multiplier="-2" offset="0.1"/>"#);
    let text_robot = {
        let mut r = robot.clone();
        let j3 = r.joint_id("j3").unwrap();
        let j2 = r.joint_id("j2").unwrap();
        r.joints[j3.0].mimic = Some(kinematics::Mimic {
            leader: j2,
            multiplier: 3.0,
            offset: 0.5,
        });
        r
    };
    let chain = text_robot.chain("a", "t").unwrap();
    assert_eq!(chain.joint_names(), ["j1"]);
    let q = [0.7];
    let mut data = Data::new(&chain);
    let poses = fk(&chain, &mut data, &q).unwrap();
    let seg = |n: &str| chain.segments().iter().position(|s| s.name == n).unwrap();
    assert_relative_eq!(
        poses.segment_position(seg("j2")),
        -2.0 * 0.7 + 0.1,
        epsilon = 1e-15
    );
    assert_relative_eq!(
        poses.segment_position(seg("j3")),
        3.0 * (-2.0 * 0.7 + 0.1) + 0.5,
        epsilon = 1e-14
    );
    let point = LinkPoint::new(chain.tip(), Vector3::new(0.05, 0.0, 0.1));
    let j = jacobian(&chain, poses, &point, Frame::LocalWorldAligned).unwrap();
    assert_relative_eq!(
        j,
        fd_jacobian(&chain, &q, &point),
        epsilon = FD_TOL,
        max_relative = FD_TOL
    );
}

/// `chain_at` locks off-chain joints at the named values: the branch link e is where the
/// chain a -> e puts it at (jd, je), and a missing name means 0.
#[test]
fn chain_at_locks_off_chain_joints() {
    let robot = tree("");
    let values = state(&[
        ("j1", 0.3),
        ("j2", -0.5),
        ("j3", 0.9),
        ("jd", 0.8),
        ("je", -1.2),
    ]);
    let (chain, q) = robot.chain_at("a", "t", &values).unwrap();
    assert_eq!(q, [0.3, -0.5, 0.9]);
    let (branch, branch_q) = robot.chain_at("a", "e", &values).unwrap();
    assert_eq!(branch.joint_names(), ["j1", "jd", "je"]);
    assert_eq!(branch_q, [0.3, 0.8, -1.2]);
    let mut d1 = Data::new(&chain);
    let mut d2 = Data::new(&branch);
    let p1 = fk(&chain, &mut d1, &q).unwrap();
    let p2 = fk(&branch, &mut d2, &branch_q).unwrap();
    for name in ["e", "d", "b"] {
        let a = p1.link(chain.link_id(name).unwrap()).to_homogeneous();
        let b = p2.link(branch.link_id(name).unwrap()).to_homogeneous();
        assert_relative_eq!(a, b, epsilon = 1e-14);
    }
    // The locked branch does not move with the chain's later joints: no j2/j3 columns.
    let point = LinkPoint::new(chain.link_id("e").unwrap(), Vector3::new(0.1, 0.0, 0.0));
    let j = jacobian(&chain, p1, &point, Frame::LocalWorldAligned).unwrap();
    assert_relative_eq!(j.column(1).norm() + j.column(2).norm(), 0.0, epsilon = 0.0);
    assert_relative_eq!(
        j,
        fd_jacobian(&chain, &q, &point),
        epsilon = FD_TOL,
        max_relative = FD_TOL
    );
    // Missing names are 0.
    let (_, q0) = robot.chain_at("a", "t", &state(&[("j2", 0.4)])).unwrap();
    assert_eq!(q0, [0.0, 0.4, 0.0]);
}
