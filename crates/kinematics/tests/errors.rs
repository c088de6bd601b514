//! Every error the crate returns, checked by kind and by what its message names, and the
//! load warnings. Nothing here may panic: a mutated-URDF property test makes sure.

mod common;

use kinematics::{
    Data, Error, Frame, LinkId, LinkPoint, LoadOptions, Robot, fk, jacobian, jacobian_into,
};
use nalgebra::{Matrix6xX, Vector3};
use proptest::prelude::*;

fn load(text: &str) -> Result<Robot, Error> {
    Robot::from_urdf_str(text, &LoadOptions::default())
}

fn load_err(text: &str) -> (Error, String) {
    let e = load(text).expect_err("this URDF must be rejected");
    let msg = e.to_string();
    (e, msg)
}

/// `lines` of joints and links, one element per line starting at line 2.
fn robot(body: &[&str]) -> String {
    format!("<robot name=\"r\">\n{}\n</robot>\n", body.join("\n"))
}

const LIMIT: &str = r#"<limit lower="-1" upper="1" effort="1" velocity="1"/>"#;

fn joint(name: &str, kind: &str, parent: &str, child: &str, extra: &str) -> String {
    format!(
        r#"<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>{extra}</joint>"#
    )
}

fn rev(name: &str, parent: &str, child: &str) -> String {
    joint(
        name,
        "revolute",
        parent,
        child,
        &format!(r#"<axis xyz="0 0 1"/>{LIMIT}"#),
    )
}

fn link(name: &str) -> String {
    format!(
        r#"<link name="{name}"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>"#
    )
}

#[test]
fn malformed_xml_names_line() {
    let text = "<robot name=\"r\">\n<link name=\"a\"/>\n<link name=\"b\">\n</robot>\n";
    let (e, msg) = load_err(text);
    assert!(matches!(e, Error::Xml { line: 4, .. }), "{e:?}");
    assert!(msg.starts_with("<string>:4:"), "{msg}");
}

#[test]
fn non_robot_root_and_no_links() {
    let (e, msg) = load_err("<model name=\"r\"/>");
    assert!(
        matches!(&e, Error::NotRobot { tag, line: 1, .. } if tag == "model"),
        "{e:?}"
    );
    assert!(msg.contains("<model>"), "{msg}");
    let (e, msg) = load_err("<robot name=\"r\">\n</robot>");
    assert!(matches!(e, Error::NoLinks { line: 1, .. }), "{e:?}");
    assert_eq!(msg, "<string>:1: robot: <robot> has no <link> element");
    // urdfdom refuses a robot without a name.
    let (e, msg) = load_err("<robot>\n<link name=\"a\"/></robot>");
    assert!(
        matches!(
            &e,
            Error::MissingAttribute {
                attribute: "name",
                line: 1,
                ..
            }
        ),
        "{e:?}"
    );
    assert!(msg.contains("needs the attribute name"), "{msg}");
}

#[test]
fn unknown_joint_type_names_the_joint_and_the_type() {
    let text = robot(&[&link("a"), &link("b"), &joint("j", "hinge", "a", "b", "")]);
    let (e, msg) = load_err(&text);
    assert!(
        matches!(&e, Error::UnknownJointType { joint, kind, line: 4, .. } if joint == "j" && kind == "hinge"),
        "{e:?}"
    );
    assert!(
        msg.starts_with("<string>:4: joint 'j': unknown type 'hinge'"),
        "{msg}"
    );
}

#[test]
fn missing_file_is_io() {
    let e = Robot::from_urdf_file("/nonexistent/robot.urdf", &LoadOptions::default()).unwrap_err();
    assert!(matches!(e, Error::Io { .. }), "{e:?}");
    assert!(e.to_string().contains("/nonexistent/robot.urdf"));
}

#[test]
fn joint_with_missing_parent_or_child() {
    let text = robot(&[&link("a"), &link("b"), &rev("j", "nope", "b")]);
    let (e, msg) = load_err(&text);
    assert!(
        matches!(&e, Error::MissingLink { role: "parent", link, joint, line: 4, .. } if link == "nope" && joint == "j"),
        "{e:?}"
    );
    assert!(
        msg.contains(":4:") && msg.contains("'j'") && msg.contains("'nope'"),
        "{msg}"
    );
    let text = robot(&[&link("a"), &link("b"), &rev("j", "a", "nope")]);
    let (e, msg) = load_err(&text);
    assert!(
        matches!(&e, Error::MissingLink { role: "child", link, .. } if link == "nope"),
        "{e:?}"
    );
    assert!(msg.contains("child link 'nope'"), "{msg}");
}

#[test]
fn link_with_two_parents() {
    let text = robot(&[
        &link("a"),
        &link("b"),
        &link("c"),
        &rev("j1", "a", "c"),
        &rev("j2", "b", "c"),
    ]);
    let (e, msg) = load_err(&text);
    assert!(
        matches!(&e, Error::MultipleParents { link, joint, other_joint, line: 6, .. }
        if link == "c" && joint == "j2" && other_joint == "j1"),
        "{e:?}"
    );
    assert!(msg.contains("'c'") && msg.contains(":6:"), "{msg}");
}

#[test]
fn cycle_beside_a_root() {
    // r is the root; a and b hang from each other and from nothing else.
    let text = robot(&[
        &link("r"),
        &link("a"),
        &link("b"),
        &rev("j1", "a", "b"),
        &rev("j2", "b", "a"),
    ]);
    let (e, msg) = load_err(&text);
    assert!(
        matches!(&e, Error::Cycle { link, .. } if link == "a" || link == "b"),
        "{e:?}"
    );
    assert!(msg.contains("cycle"), "{msg}");
}

#[test]
fn cycle_without_a_root_names_a_link_on_the_cycle() {
    // Every link has a parent: c (first in the file) hangs off the cycle a <-> b but is
    // not on it, so the error must not name c.
    let text = robot(&[
        &link("c"),
        &link("a"),
        &link("b"),
        &rev("j1", "a", "b"),
        &rev("j2", "b", "a"),
        &rev("j3", "a", "c"),
    ]);
    let (e, msg) = load_err(&text);
    match &e {
        Error::Cycle { link, line, .. } => {
            assert!(link == "a" || link == "b", "{msg}");
            let expected = if link == "a" { 3 } else { 4 };
            assert_eq!(*line, expected, "{msg}");
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn several_roots() {
    let text = robot(&[&link("a"), &link("b"), &link("c"), &rev("j", "a", "b")]);
    let (e, msg) = load_err(&text);
    assert!(
        matches!(&e, Error::MultipleRoots { roots, .. } if roots == &["a", "c"]),
        "{e:?}"
    );
    assert!(msg.contains("\"a\"") && msg.contains("\"c\""), "{msg}");
}

#[test]
fn duplicate_link_and_joint_names() {
    let text = robot(&[&link("a"), &link("b"), &link("a")]);
    let (e, msg) = load_err(&text);
    assert!(
        matches!(&e, Error::DuplicateName { element: "link", name, line: 4, first_line: 2, .. } if name == "a"),
        "{e:?}"
    );
    assert!(
        msg.contains("'a'") && msg.contains(":4:") && msg.contains("line 2"),
        "{msg}"
    );
    let text = robot(&[
        &link("a"),
        &link("b"),
        &link("c"),
        &rev("j", "a", "b"),
        &rev("j", "b", "c"),
    ]);
    let (e, msg) = load_err(&text);
    assert!(
        matches!(&e, Error::DuplicateName { element: "joint", name, line: 6, first_line: 5, .. } if name == "j"),
        "{e:?}"
    );
    assert!(msg.contains("joint name 'j'"), "{msg}");
}

#[test]
fn zero_axis() {
    let text = robot(&[
        &link("a"),
        &link("b"),
        &joint(
            "j",
            "prismatic",
            "a",
            "b",
            &format!(r#"<axis xyz="0 0 0"/>{LIMIT}"#),
        ),
    ]);
    let (e, msg) = load_err(&text);
    assert!(
        matches!(&e, Error::ZeroAxis { joint, line: 4, .. } if joint == "j"),
        "{e:?}"
    );
    assert!(msg.contains(":4:") && msg.contains("'j'"), "{msg}");
    // A fixed joint never uses its axis, so a zero one is harmless.
    let text = robot(&[
        &link("a"),
        &link("b"),
        &joint("j", "fixed", "a", "b", r#"<axis xyz="0 0 0"/>"#),
    ]);
    load(&text).unwrap();
}

/// NaN, infinity and out-of-range numbers, one per place a number appears: urdfdom's
/// number reader (a C++ stream) takes none of them, so they are malformed numbers. In a
/// joint that refuses the file, naming the element, attribute and line; in an
/// `<inertial>` the link keeps what was read before (urdfdom 6), in a shape the shape
/// is dropped; each with a warning naming the line.
#[test]
fn non_finite_numbers() {
    let joint_cases = [
        (r#"<origin xyz="0 nan 0"/>"#, "origin", "xyz"),
        (r#"<origin rpy="0 0 inf"/>"#, "origin", "rpy"),
        (r#"<axis xyz="NaN 0 1"/>"#, "axis", "xyz"),
        (r#"<axis xyz="0 -inf 1"/>"#, "axis", "xyz"),
        (
            r#"<limit lower="nan" upper="1" effort="1" velocity="1"/>"#,
            "limit",
            "lower",
        ),
        (
            r#"<limit lower="-1" upper="1" effort="inf" velocity="1"/>"#,
            "limit",
            "effort",
        ),
        (
            r#"<limit lower="-1" upper="1" effort="1" velocity="1e400"/>"#,
            "limit",
            "velocity",
        ),
        (r#"<dynamics damping="nan"/>"#, "dynamics", "damping"),
    ];
    for (extra, tag, attribute) in joint_cases {
        let extra = if extra.starts_with("<limit") {
            extra.to_owned()
        } else {
            format!("{extra}{LIMIT}")
        };
        let text = robot(&[
            &link("a"),
            &link("b"),
            &joint("j", "revolute", "a", "b", &extra),
        ]);
        let (e, msg) = load_err(&text);
        assert!(
            matches!(&e, Error::BadValue { element, tag: t, attribute: a, line: 4, .. }
                if element == "joint 'j'" && *t == tag && *a == attribute),
            "{extra}: {e:?}"
        );
        assert!(msg.starts_with("<string>:4: joint 'j': "), "{msg}");
    }
    let inertial = |mass: &str, ixx: &str, origin: &str| {
        format!(
            r#"<link name="b"><inertial>{origin}<mass value="{mass}"/><inertia ixx="{ixx}" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>"#
        )
    };
    // (link body, mass kept, what the warning names)
    let inertial_cases = [
        (inertial("1", "nan", ""), 1.0, "ixx=\"nan\""),
        (inertial("1", "-inf", ""), 1.0, "ixx=\"-inf\""),
        (inertial("inf", "1", ""), 0.0, "value=\"inf\""),
        (
            inertial("1", "1", r#"<origin xyz="nan 0 0"/>"#),
            0.0,
            "xyz=\"nan 0 0\"",
        ),
    ];
    for (body, mass, named) in inertial_cases {
        let text = robot(&[&link("a"), &body, &rev("j", "a", "b")]);
        let robot = load(&text).unwrap_or_else(|e| panic!("{body}: {e}"));
        let i = robot.links[1]
            .inertial
            .expect("urdfdom keeps the inertial it started");
        assert_eq!(i.mass, mass, "{body}");
        assert_eq!(i.inertia, nalgebra::Matrix3::zeros(), "{body}");
        let w = &robot.warnings[0];
        assert!(
            w.line == 3 && w.element == "link 'b'" && w.message.contains(named),
            "{body}: {w:?}"
        );
    }
    let shape_cases = [
        r#"<link name="b"><collision><origin xyz="0 0 inf"/><geometry><sphere radius="1"/></geometry></collision></link>"#,
        r#"<link name="b"><visual><geometry><box size="1 nan 1"/></geometry></visual></link>"#,
    ];
    for body in shape_cases {
        let text = robot(&[&link("a"), body, &rev("j", "a", "b")]);
        let robot = load(&text).unwrap_or_else(|e| panic!("{body}: {e}"));
        assert!(robot.links[1].collisions.is_empty() && robot.links[1].visuals.is_empty());
        let w = &robot.warnings[0];
        assert!(
            w.line == 3 && w.message.contains("dropped"),
            "{body}: {w:?}"
        );
    }
}

/// A mimic circle (two joints following each other, or a joint following itself)
/// cannot be folded into a chain: the first joint found on it loses its mimic with a
/// warning and moves on its own, as every joint does in Pinocchio's default model
/// (urdfdom does not check, and Pinocchio loads the file).
#[test]
fn mimic_circles_are_broken_with_a_warning() {
    let mimic = |leader: &str| format!(r#"<axis xyz="0 0 1"/>{LIMIT}<mimic joint="{leader}"/>"#);
    let text = robot(&[
        &link("a"),
        &link("b"),
        &link("c"),
        &joint("j1", "revolute", "a", "b", &mimic("j2")),
        &joint("j2", "revolute", "b", "c", &mimic("j1")),
    ]);
    let robot2 = load(&text).unwrap();
    assert!(robot2.joints[0].mimic.is_none());
    assert_eq!(robot2.joints[1].mimic.map(|m| m.leader.0), Some(0));
    let w = &robot2.warnings[0];
    assert!(
        w.line == 5 && w.element == "joint 'j1'" && w.message.contains("circle"),
        "{w:?}"
    );
    let text = robot(&[
        &link("a"),
        &link("b"),
        &joint("j", "revolute", "a", "b", &mimic("j")),
    ]);
    let robot1 = load(&text).unwrap();
    assert!(robot1.joints[0].mimic.is_none());
    assert!(robot1.warnings[0].message.contains("circle"));
    robot1.chain("a", "b").unwrap();
}

fn three_link_tree() -> Robot {
    // a -> b -> c, and a branch a -> d; f hangs below c on a floating joint.
    let text = robot(&[
        &link("a"),
        &link("b"),
        &link("c"),
        &link("d"),
        &link("f"),
        &rev("j1", "a", "b"),
        &rev("j2", "b", "c"),
        &rev("jd", "a", "d"),
        &joint("jf", "floating", "c", "f", ""),
    ]);
    load(&text).unwrap()
}

#[test]
fn chain_errors() {
    let robot = three_link_tree();
    let e = robot.chain("nope", "c").unwrap_err();
    assert!(
        matches!(&e, Error::UnknownLink { name, .. } if name == "nope"),
        "{e:?}"
    );
    assert!(e.to_string().contains("'nope'"));
    let e = robot.chain("a", "nope").unwrap_err();
    assert!(
        matches!(&e, Error::UnknownLink { name, .. } if name == "nope"),
        "{e:?}"
    );
    // d is on another branch; c is below a but not an ancestor of it.
    for (base, tip) in [("d", "c"), ("c", "b"), ("b", "d")] {
        let e = robot.chain(base, tip).unwrap_err();
        assert!(
            matches!(&e, Error::NotAncestor { base: b, tip: t, .. } if b == base && t == tip),
            "{e:?}"
        );
        let msg = e.to_string();
        assert!(
            msg.contains(&format!("'{base}'")) && msg.contains(&format!("'{tip}'")),
            "{msg}"
        );
    }
    let e = robot.chain("a", "f").unwrap_err();
    assert!(
        matches!(&e, Error::UnsupportedJoint { joint, kind: "floating", line: 10, .. } if joint == "jf"),
        "{e:?}"
    );
    assert!(e.to_string().contains(":10:") && e.to_string().contains("'jf'"));
    // The floating joint off the path is fine: it is carried, locked.
    robot.chain("a", "c").unwrap();

    let planar = robot_with_joint("planar");
    let e = planar.chain("a", "b").unwrap_err();
    assert!(
        matches!(&e, Error::UnsupportedJoint { kind: "planar", .. }),
        "{e:?}"
    );
    // urdfdom knows no spherical joint: the file is refused (Pinocchio refuses it too).
    let text = self::robot(&[
        &link("a"),
        &link("b"),
        &joint("j", "spherical", "a", "b", ""),
    ]);
    let e = load(&text).unwrap_err();
    assert!(
        matches!(&e, Error::UnknownJointType { kind, line: 4, .. } if kind == "spherical"),
        "{e:?}"
    );
}

fn robot_with_joint(kind: &str) -> Robot {
    load(&robot(&[
        &link("a"),
        &link("b"),
        &joint("j", kind, "a", "b", r#"<axis xyz="0 0 1"/>"#),
    ]))
    .unwrap_or_else(|e| panic!("{kind}: {e}"))
}

#[test]
fn chain_at_and_locked_errors() {
    let robot = three_link_tree();
    let e = robot
        .chain_at("a", "c", &[("j1".into(), 0.1), ("ghost".into(), 0.2)])
        .unwrap_err();
    assert!(
        matches!(&e, Error::UnknownJoint { name, .. } if name == "ghost"),
        "{e:?}"
    );
    assert!(e.to_string().contains("'ghost'"));
    let e = robot
        .chain_at("a", "c", &[("j1".into(), f64::NAN)])
        .unwrap_err();
    assert!(
        matches!(
            e,
            Error::Input(numeric::InputError::NonFinite { index: 0, .. })
        ),
        "{e:?}"
    );
    let e = robot
        .chain_with_locked("a", "c", &[("jd".into(), 0.0), ("x".into(), f64::INFINITY)])
        .unwrap_err();
    assert!(
        matches!(
            e,
            Error::Input(numeric::InputError::NonFinite { index: 1, .. })
        ),
        "{e:?}"
    );
}

/// A joint the chain cannot lock is refused, naming the joint, its line and why, rather
/// than reported as locked while it changes nothing (issue 14): the chain's own joints, a
/// mimic follower, joints without one value, a joint above the base, a repeated name. A
/// full named state (`chain_at`) names all of these and passes over them instead.
#[test]
fn joints_the_chain_cannot_lock_are_refused() {
    // Line 2 + k holds element k: a b c d e g f, then j1 (9) j2 (10) jd (11) jm (12)
    // jfix (13) jf (14).
    let mimic = r#"<axis xyz="0 0 1"/><mimic joint="jd" multiplier="2"/>"#;
    let robot = load(&robot(&[
        &link("a"),
        &link("b"),
        &link("c"),
        &link("d"),
        &link("e"),
        &link("g"),
        &link("f"),
        &rev("j1", "a", "b"),
        &rev("j2", "b", "c"),
        &rev("jd", "a", "d"),
        &joint("jm", "continuous", "d", "e", mimic),
        &joint("jfix", "fixed", "a", "g", ""),
        &joint("jf", "floating", "d", "f", ""),
    ]))
    .unwrap();
    let refused = |base: &str, locked: &[(&str, f64)]| {
        let locked: Vec<(String, f64)> = locked.iter().map(|(n, v)| ((*n).into(), *v)).collect();
        robot.chain_with_locked(base, "c", &locked).unwrap_err()
    };
    for (base, locked, joint_name, line, why) in [
        ("a", &[("j2", 0.1)][..], "j2", 10, "joint of the chain"),
        ("a", &[("jm", 0.1)][..], "jm", 12, "mimics 'jd'"),
        ("a", &[("jfix", 0.1)][..], "jfix", 13, "fixed joint"),
        ("a", &[("jf", 0.1)][..], "jf", 14, "floating joint"),
        ("b", &[("j1", 0.1)][..], "j1", 9, "not below the base"),
        (
            "a",
            &[("jd", 0.1), ("jd", 0.2)][..],
            "jd",
            11,
            "entries 0 and 1",
        ),
    ] {
        let e = refused(base, locked);
        assert!(
            matches!(&e, Error::CannotLock { joint, line: l, .. } if joint == joint_name && *l == line),
            "{joint_name}: {e:?}"
        );
        let msg = e.to_string();
        assert!(
            msg.starts_with(&format!(
                "<string>:{line}: joint '{joint_name}' cannot be locked"
            )),
            "{msg}"
        );
        assert!(msg.contains(why), "{msg}");
    }
    // What can be locked is, and moves what hangs below it: d turns by jd, e by 2 jd.
    let chain = robot
        .chain_with_locked("a", "c", &[("jd".into(), 0.5)])
        .unwrap();
    let free = robot.chain("a", "c").unwrap();
    let (mut data, mut free_data) = (Data::new(&chain), Data::new(&free));
    let e_pose = fk(&chain, &mut data, &[0.0, 0.0])
        .unwrap()
        .link(chain.link_id("e").unwrap());
    let e_free = fk(&free, &mut free_data, &[0.0, 0.0])
        .unwrap()
        .link(free.link_id("e").unwrap());
    let turned = e_free.rotation.rotation_to(&e_pose.rotation).angle();
    assert!((turned - 1.5).abs() < 1e-12, "{turned}");
    // A full state names every joint: chain_at takes q from the path and locks jd only.
    let state: Vec<(String, f64)> = [("j1", 0.1), ("j2", 0.2), ("jd", 0.5), ("jm", 9.0)]
        .iter()
        .chain(&[("jfix", 9.0), ("jf", 9.0)])
        .map(|(n, v)| ((*n).into(), *v))
        .collect();
    let (at, q) = robot.chain_at("a", "c", &state).unwrap();
    assert_eq!(q, [0.1, 0.2]);
    let mut at_data = Data::new(&at);
    let e_at = fk(&at, &mut at_data, &q)
        .unwrap()
        .link(at.link_id("e").unwrap());
    assert_eq!(e_at.rotation, e_pose.rotation);
}

#[test]
fn evaluation_errors() {
    let robot = three_link_tree();
    let chain = robot.chain("b", "c").unwrap();
    let mut data = Data::new(&chain);
    let e = fk(&chain, &mut data, &[0.1, 0.2]).unwrap_err();
    assert!(
        matches!(
            e,
            Error::Input(numeric::InputError::Dimension {
                what: "q",
                expected: 1,
                got: 2
            })
        ),
        "{e:?}"
    );
    assert!(e.to_string().contains("q: expected size 1, got 2"));
    let e = fk(&chain, &mut data, &[f64::NAN]).unwrap_err();
    assert!(
        matches!(
            e,
            Error::Input(numeric::InputError::NonFinite {
                what: "q",
                index: 0
            })
        ),
        "{e:?}"
    );
    assert!(e.to_string().contains("q[0]"));
    let e = fk(&chain, &mut data, &[f64::NEG_INFINITY]).unwrap_err();
    assert!(
        matches!(e, Error::Input(numeric::InputError::NonFinite { .. })),
        "{e:?}"
    );

    let poses = fk(&chain, &mut data, &[0.3]).unwrap();
    // a is above the base b, d on another branch: neither is carried.
    for name in ["a", "d"] {
        let id = robot.link_id(name).unwrap();
        let e = jacobian(
            &chain,
            poses,
            &LinkPoint::new(id, Vector3::zeros()),
            Frame::Local,
        )
        .unwrap_err();
        assert!(
            matches!(&e, Error::LinkNotOnChain { link, base, tip } if link == name && base == "b" && tip == "c"),
            "{e:?}"
        );
        assert!(e.to_string().contains(&format!("'{name}'")));
        let e = chain.link_id(name).unwrap_err();
        assert!(matches!(e, Error::LinkNotOnChain { .. }), "{e:?}");
    }
    // A link id from no robot at all.
    let e = jacobian(
        &chain,
        poses,
        &LinkPoint::new(LinkId(99), Vector3::zeros()),
        Frame::World,
    )
    .unwrap_err();
    assert!(
        matches!(&e, Error::LinkNotOnChain { link, .. } if link == "#99"),
        "{e:?}"
    );
    let mut out = Matrix6xX::zeros(3);
    let tip = LinkPoint::new(chain.tip(), Vector3::zeros());
    let e = jacobian_into(&chain, poses, &tip, Frame::World, &mut out).unwrap_err();
    assert!(
        matches!(
            e,
            Error::Input(numeric::InputError::Dimension {
                expected: 1,
                got: 3,
                ..
            })
        ),
        "{e:?}"
    );
}

/// Data (or poses) made for one chain and handed with another: an error, not a panic.
#[test]
fn data_from_another_chain() {
    let robot = three_link_tree();
    let short = robot.chain("a", "b").unwrap();
    let long = robot.chain("a", "c").unwrap();
    let mut data = Data::new(&short);
    let e = fk(&long, &mut data, &[0.1, 0.2]).unwrap_err();
    assert!(
        matches!(e, Error::Input(numeric::InputError::Dimension { .. })),
        "{e:?}"
    );
    let other = load(&common::planar_urdf(3, 0.2)).unwrap();
    let other_chain = other.chain("base_link", "link3").unwrap();
    let mut other_data = Data::new(&other_chain);
    let poses = fk(&other_chain, &mut other_data, &[0.0; 3]).unwrap();
    let tip = LinkPoint::new(long.tip(), Vector3::zeros());
    let e = jacobian(&long, poses, &tip, Frame::World).unwrap_err();
    assert!(
        matches!(e, Error::Input(numeric::InputError::Dimension { .. })),
        "{e:?}"
    );
}

fn warnings_of(text: &str) -> Vec<String> {
    load(text)
        .unwrap()
        .warnings
        .iter()
        .map(ToString::to_string)
        .collect()
}

#[test]
fn warnings_name_the_element() {
    // Principal moments 1, 1, 3: 1 + 1 < 3.
    let bad = r#"<link name="b"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="3"/></inertial></link>"#;
    let w = warnings_of(&robot(&[&link("a"), bad, &rev("j", "a", "b")]));
    assert_eq!(w.len(), 1, "{w:?}");
    assert!(
        w[0].starts_with("<string>:3: link 'b'") && w[0].contains("triangle inequality"),
        "{w:?}"
    );

    let massless = r#"<link name="b"><inertial><mass value="0"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>"#;
    let w = warnings_of(&robot(&[&link("a"), massless, &rev("j", "a", "b")]));
    assert_eq!(w.len(), 1, "{w:?}");
    assert!(
        w[0].starts_with("<string>:3: link 'b'")
            && w[0].contains("joint 'j'")
            && w[0].contains("no mass"),
        "{w:?}"
    );
    // No inertial at all on a moving link: also massless.
    let w = warnings_of(&robot(&[
        &link("a"),
        r#"<link name="b"/>"#,
        &rev("j", "a", "b"),
    ]));
    assert!(w.len() == 1 && w[0].contains("link 'b'"), "{w:?}");
    // But a link behind a fixed joint needs no mass.
    let w = warnings_of(&robot(&[
        &link("a"),
        r#"<link name="b"/>"#,
        &joint("j", "fixed", "a", "b", ""),
    ]));
    assert!(w.is_empty(), "{w:?}");

    let inverted = joint(
        "j",
        "revolute",
        "a",
        "b",
        r#"<axis xyz="0 0 1"/><limit lower="1" upper="-1" effort="1" velocity="1"/>"#,
    );
    let robot_ = load(&robot(&[&link("a"), &link("b"), &inverted])).unwrap();
    assert_eq!(robot_.warnings.len(), 1);
    let w = robot_.warnings[0].to_string();
    assert!(
        w.starts_with("<string>:4: joint 'j'") && w.contains("lower 1 > upper -1"),
        "{w}"
    );
    // The limit is still loaded as written.
    let limit = robot_.joints[0].limit.unwrap();
    assert!(limit.lower > limit.upper);
}

/// A valid URDF, then cut or corrupted at random places: loading returns Ok or Err, and
/// any chain between two of its links returns Ok or Err too, never a panic.
fn fuzz_source() -> String {
    let mut text = robot(&[
        &link("a"),
        &link("b"),
        &link("c"),
        &link("d"),
        &rev("j1", "a", "b"),
        &joint(
            "j2",
            "prismatic",
            "b",
            "c",
            &format!(
                r#"<origin xyz="0.1 0 0" rpy="0 1 0"/><axis xyz="1 0 0"/>{LIMIT}<mimic joint="j1" multiplier="2"/>"#
            ),
        ),
        &joint("j3", "continuous", "a", "d", r#"<axis xyz="0 1 0"/>"#),
    ]);
    text.push('\n');
    text
}

proptest! {
    #[test]
    fn corrupted_urdf_never_panics(cut in 0usize..1000, edits in prop::collection::vec((0usize..1000, prop::sample::select(vec![' ', '<', '>', '"', '/', '0', 'x', '-', 'e', 'n'])), 0..4)) {
        let mut bytes: Vec<char> = fuzz_source().chars().collect();
        for (at, c) in edits {
            let at = at % bytes.len();
            bytes[at] = c;
        }
        bytes.truncate(cut.max(1).min(bytes.len()));
        let text: String = bytes.into_iter().collect();
        if let Ok(robot) = load(&text) {
            for base in &robot.links {
                for tip in &robot.links {
                    if let Ok(chain) = robot.chain(&base.name, &tip.name) {
                        let mut data = Data::new(&chain);
                        let q = vec![0.3; chain.nq()];
                        let poses = fk(&chain, &mut data, &q).unwrap();
                        for l in 0..robot.links.len() {
                            let _ = jacobian(&chain, poses, &LinkPoint::new(LinkId(l), Vector3::x()), Frame::Local);
                        }
                    }
                }
            }
        }
    }
}

/// Each way a URDF can be malformed, with the message it must give: file, line, element,
/// in our words (issue 9: messages used to be urdf-rs/serde internals such as
/// `custom: missing field 'velocity'`).
#[test]
fn malformed_elements_name_file_line_and_element() {
    let two = |joint_body: &str| {
        format!(
            "<robot name=\"r\">\n<link name=\"a\"/>\n<link name=\"b\"/>\n<joint name=\"j\" type=\"revolute\">\
             <parent link=\"a\"/><child link=\"b\"/>\n{joint_body}\n</joint>\n</robot>\n"
        )
    };
    let cases: Vec<(String, &str)> = vec![
        (
            two(r#"<limit lower="-1" upper="1" effort="1"/>"#),
            "<string>:5: joint 'j': <limit> needs the attribute velocity",
        ),
        (
            two(""),
            "<string>:4: joint 'j': <joint> needs a <limit> element (revolute and prismatic joints need one)",
        ),
        (
            two(&format!(r#"<origin xyz="0.07, 0, -0.69"/>{LIMIT}"#)),
            "<string>:5: joint 'j': <origin> xyz=\"0.07, 0, -0.69\" is not 3 numbers",
        ),
        (
            two(r#"<limit lower="-1.57." upper="1" effort="1" velocity="1"/>"#),
            "<string>:5: joint 'j': <limit> lower=\"-1.57.\" is not a number",
        ),
        (
            two(r#"<limit lower="-1" upper="1" effort="-5" velocity="1"/>"#),
            "<string>:5: joint 'j': <limit> effort=\"-5\" is not a number >= 0",
        ),
        (
            two(&format!("{LIMIT}<mimic multiplier=\"2\"/>")),
            "<string>:5: joint 'j': <mimic> needs the attribute joint",
        ),
        (
            two(&format!("{LIMIT}<dynamics/>")),
            "<string>:5: joint 'j': <dynamics> needs the attribute damping or friction",
        ),
        (
            two(&format!("{LIMIT}<safety_controller k_position=\"1\"/>")),
            "<string>:5: joint 'j': <safety_controller> needs the attribute k_velocity",
        ),
        (
            "<robot name=\"r\">\n<link/>\n</robot>".into(),
            "<string>:2: link #1: <link> needs the attribute name",
        ),
        (
            "<robot name=\"r\">\n<link name=\"a\"/><link name=\"b\"/>\n<joint name=\"j\"><parent link=\"a\"/><child link=\"b\"/></joint>\n</robot>".into(),
            "<string>:3: joint 'j': <joint> needs the attribute type",
        ),
        (
            "<robot name=\"r\">\n<link name=\"a\"/><link name=\"b\"/>\n<joint name=\"j\" type=\"fixed\"><child link=\"b\"/></joint>\n</robot>".into(),
            "<string>:3: joint 'j': <joint> needs a <parent> element",
        ),
        (
            "<robot name=\"r\" version=\"2.0\">\n<link name=\"a\"/></robot>".into(),
            "<string>:1: robot: URDF version '2.0' is not supported (versions 1.0 to 1.2 are)",
        ),
        (
            "<robot name=\"r\">\n<material name=\"m\"/>\n<material name=\"m\"/>\n<link name=\"a\"/></robot>".into(),
            "<string>:3: duplicate material name 'm' (first at line 2)",
        ),
        (
            "<robot name=\"r\">\n<link name=\"a\">\n</robot>".into(),
            "<string>:3:1: malformed XML: closing tag </robot> does not match the open <link>",
        ),
        (
            "<robot name=\"r\">\n<link name=\"a\"/>\n".into(),
            "<string>:3:1: malformed XML: the text ends before <robot> is closed",
        ),
        (
            "<robot name=\"r\">\n<link name=\"a\"/>\0\n</robot>\n".into(),
            "<string>:2:17: malformed XML: the text ends before <robot> is closed (it stops at a NUL character: urdfdom reads up to the first one)",
        ),
    ];
    for (text, expected) in cases {
        let (_, msg) = load_err(&text);
        assert_eq!(msg, expected, "{text}");
    }
}

#[test]
fn urdf_versions_and_quaternion_origins() {
    // urdfdom reads versions 1.0 to 1.2; `quat_xyzw` (x, y, z, w) from 1.1 on.
    let text = |version: &str| {
        format!(
            "<robot name=\"r\" version=\"{version}\">\n<link name=\"a\"/><link name=\"b\"/>\n\
             <joint name=\"j\" type=\"fixed\"><parent link=\"a\"/><child link=\"b\"/>\n\
             <origin quat_xyzw=\"0 0 1 1\"/></joint>\n</robot>"
        )
    };
    let robot = load(&text("1.1")).unwrap();
    // (0, 0, 1, 1) normalised is a quarter turn about z: x goes to y.
    let r = robot.joints[0].origin.rotation * Vector3::x();
    approx::assert_relative_eq!(r, Vector3::y(), epsilon = 1e-15);
    assert!(robot.warnings.is_empty(), "{:?}", robot.warnings);
    let robot = load(&text("1.0")).unwrap();
    approx::assert_relative_eq!(robot.joints[0].origin.rotation.angle(), 0.0, epsilon = 0.0);
    assert!(
        robot.warnings.len() == 1 && robot.warnings[0].message.contains("needs URDF version 1.1"),
        "{:?}",
        robot.warnings
    );
    for bad in ["1", "1.3", "x.y"] {
        let (e, _) = load_err(&text(bad));
        assert!(
            matches!(e, Error::UnsupportedVersion { line: 1, .. }),
            "{e:?}"
        );
    }
}
