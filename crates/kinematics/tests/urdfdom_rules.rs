//! One test per row of the rule table in the crate's README ("How URDF is read"): each
//! reads the row's fixture in `tests/urdfdom_rules/` and checks what this reader makes
//! of it. What urdfdom 6 and Pinocchio 4.1 make of the same fixtures (load or refuse,
//! joints, tree, mimic, FK) is checked by the corpus test (`tools/corpus/run`), which
//! includes this folder; the expected outcomes below are those of urdfdom 6 (its logged
//! messages are quoted in the table), in our words.
//!
//! Fixture layout (see any `j*` file): `<robot>` on line 1, links `base` and `arm` on lines
//! 2 and 3, joint `j` (base -> arm) from line 4: parent 5, child 6, origin 7, axis 8,
//! limit 9, the row's extra element 10. The `l*` files put the body of link `arm` from
//! line 4.

use std::path::PathBuf;

use kinematics::{Error, JointKind, LoadOptions, Robot, Shape};
use nalgebra::{Matrix3, Vector3};

fn fixture(id: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/urdfdom_rules");
    let mut found: Vec<PathBuf> = std::fs::read_dir(&dir)
        .expect("the fixtures folder")
        .map(|e| e.expect("a fixture").path())
        .filter(|p| {
            p.file_name()
                .and_then(|n| n.to_str())
                .is_some_and(|n| n.starts_with(&format!("{id}_")))
        })
        .collect();
    assert_eq!(found.len(), 1, "one fixture per row id {id}");
    found.pop().expect("one fixture")
}

fn load(id: &str) -> Robot {
    let path = fixture(id);
    Robot::from_urdf_file(&path, &LoadOptions::default())
        .unwrap_or_else(|e| panic!("{id} must load: {e}"))
}

/// The error, and its message with the fixture's path cut to `FILE`.
fn refused(id: &str) -> (Error, String) {
    let path = fixture(id);
    let e = Robot::from_urdf_file(&path, &LoadOptions::default())
        .expect_err("this fixture must be refused");
    let msg = e.to_string().replace(&path.display().to_string(), "FILE");
    (e, msg)
}

/// Asserts a warning on `line` whose message contains every `needle`.
fn warned(robot: &Robot, line: u32, needles: &[&str]) {
    assert!(
        robot
            .warnings
            .iter()
            .any(|w| w.line == line && needles.iter().all(|n| w.message.contains(n))),
        "no warning on line {line} with {needles:?}: {:#?}",
        robot.warnings
    );
}

/// The warnings other than "moves ... but has no mass" (the fixtures' links are massless).
fn reader_warnings(robot: &Robot) -> Vec<&kinematics::Warning> {
    robot
        .warnings
        .iter()
        .filter(|w| !w.message.ends_with("but has no mass"))
        .collect()
}

fn arm(robot: &Robot) -> &kinematics::Link {
    robot
        .links
        .iter()
        .find(|l| l.name == "arm")
        .expect("link arm")
}

// ---- XML, as TinyXML2 reads it ----

#[test]
fn x01_undeclared_prefixes_are_plain_names() {
    let robot = load("x01");
    let limit = robot.joints[0].limit.expect("the limit is read");
    assert_eq!(
        (limit.lower, limit.upper, limit.effort, limit.velocity),
        (-1.0, 1.0, 10.0, 2.0)
    );
    assert!(reader_warnings(&robot).is_empty(), "{:?}", robot.warnings);
}

#[test]
fn x02_whitespace_then_bom_is_skipped() {
    let robot = load("x02");
    // A newline, then the BOM and <robot> on line 2: link base is on line 3.
    assert_eq!(robot.links[0].line, 3);
}

#[test]
fn x03_nul_ends_the_text() {
    let robot = load("x03");
    assert_eq!(robot.joints.len(), 1);
    warned(&robot, 13, &["NUL"]);
}

#[test]
fn x04_declaration_after_a_comment_is_refused() {
    let (e, msg) = refused("x04");
    assert!(
        matches!(
            e,
            Error::Xml {
                line: 2,
                column: 1,
                ..
            }
        ),
        "{e:?}"
    );
    assert!(msg.contains("XML declaration"), "{msg}");
}

#[test]
fn x05_entities_as_tinyxml2() {
    let robot = load("x05");
    // `&amp;` expands, `&copy;` and a lone `&` stay, `&#x;` (code point 0) ends the value.
    assert_eq!(robot.name, "r&d &copy; ");
    // `&#97;rm` is `arm`: the joint finds its child.
    assert_eq!(robot.link(robot.joints[0].child).name, "arm");
}

#[test]
fn x06_lt_in_a_value_and_dashes_in_a_comment() {
    let robot = load("x06");
    assert_eq!(robot.links[0].name, "base<1>");
    assert_eq!(robot.link(robot.joints[0].parent).name, "base<1>");
}

#[test]
fn x07_the_first_robot_element_is_read() {
    let robot = load("x07");
    assert_eq!((robot.name.as_str(), robot.links.len()), ("rules", 2));
}

#[test]
fn x08_text_after_the_last_element_is_refused() {
    let (e, msg) = refused("x08");
    assert!(matches!(e, Error::Xml { line: 13, .. }), "{e:?}");
    assert!(msg.contains("text that no element follows"), "{msg}");
}

#[test]
fn x09_a_repeated_attribute_is_refused() {
    let (e, msg) = refused("x09");
    assert!(matches!(e, Error::Xml { line: 8, .. }), "{e:?}");
    assert!(msg.contains("the attribute 'xyz' appears twice"), "{msg}");
}

#[test]
fn x10_tag_spacing_as_tinyxml2() {
    let robot = load("x10");
    assert_eq!(robot.joints[0].axis.into_inner(), Vector3::z());
}

#[test]
fn x11_a_mismatched_closing_tag_is_refused() {
    let (e, msg) = refused("x11");
    assert!(matches!(e, Error::Xml { line: 11, .. }), "{e:?}");
    assert!(
        msg.contains("</jiont> does not match the open <joint>"),
        "{msg}"
    );
}

#[test]
fn x12_doctype_entities_are_not_defined() {
    let (e, msg) = refused("x12");
    // DOCTYPE on lines 1-3, <robot> on 4, joint j on 7 naming the child `&arm;`.
    assert!(
        matches!(&e, Error::MissingLink { link, line: 7, .. } if link == "&arm;"),
        "{e:?}"
    );
    assert!(msg.starts_with("FILE:7: joint 'j'"), "{msg}");
}

#[test]
fn x13_bytes_that_are_not_utf8_pass_through() {
    let robot = load("x13");
    warned(&robot, 1, &["not UTF-8", "Latin-1"]);
    // One character per byte: two names that differ only in a non-UTF-8 byte stay apart.
    let text = b"<robot name=\"r\"><link name=\"a\xe9\"/><link name=\"a\xe8\"/>\
                 <joint name=\"j\" type=\"fixed\"><parent link=\"a\xe9\"/><child link=\"a\xe8\"/></joint></robot>";
    let dir = std::env::temp_dir().join(format!("urdfdom-rules-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let path = dir.join("latin1.urdf");
    std::fs::write(&path, text).expect("write");
    let robot = Robot::from_urdf_file(&path, &LoadOptions::default()).expect("loads");
    assert_eq!(robot.links[0].name, "a\u{e9}");
    assert_eq!(robot.links[1].name, "a\u{e8}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn x14_utf16_is_refused() {
    let (e, msg) = refused("x14");
    assert!(matches!(e, Error::Xml { line: 1, .. }), "{e:?}");
    assert!(msg.contains("UTF-16"), "{msg}");
}

#[test]
fn x15_x16_nesting_limit_as_tinyxml2() {
    load("x15");
    let (e, msg) = refused("x16");
    assert!(matches!(e, Error::Xml { line: 12, .. }), "{e:?}");
    assert!(msg.contains("elements nested 499 deep"), "{msg}");
}

// ---- numbers, as urdfdom's strToDouble ----

#[test]
fn n01_number_forms_urdfdom_accepts() {
    let robot = load("n01");
    let origin = robot.joints[0].origin;
    assert_eq!(origin.translation.vector, Vector3::new(1.0, 0.5, 5.0));
    // rpy "\n0 0 3e-1": a leading line end is skipped like any leading whitespace.
    approx::assert_relative_eq!(origin.rotation.angle(), 0.3, epsilon = 1e-15);
}

#[test]
fn n02_trailing_whitespace_makes_a_number_malformed() {
    let (e, msg) = refused("n02");
    assert!(
        matches!(
            &e,
            Error::BadValue {
                tag: "limit",
                attribute: "lower",
                line: 9,
                ..
            }
        ),
        "{e:?}"
    );
    assert!(
        msg.starts_with("FILE:9: joint 'j': <limit> lower=\"-1 \""),
        "{msg}"
    );
}

#[test]
fn n03_inf_is_not_a_number() {
    let (e, _) = refused("n03");
    assert!(
        matches!(&e, Error::BadValue { tag: "limit", attribute: "lower", line: 9, value, .. } if &**value == "-inf"),
        "{e:?}"
    );
}

#[test]
fn n04_a_tab_does_not_separate_vector_components() {
    let (e, _) = refused("n04");
    assert!(
        matches!(
            &e,
            Error::BadValue {
                tag: "axis",
                attribute: "xyz",
                line: 8,
                ..
            }
        ),
        "{e:?}"
    );
}

#[test]
fn n05_a_bad_inertial_number_keeps_what_was_read() {
    let robot = load("n05");
    let inertial = arm(&robot).inertial.expect("the inertial stays");
    assert_eq!((inertial.mass, inertial.inertia), (0.0, Matrix3::zeros()));
    warned(&robot, 4, &["value=\"2.5kg\" is not a number", "mass 0 kg"]);
}

// ---- <robot>, <material> ----

#[test]
fn r01_a_robot_needs_a_name() {
    let (e, msg) = refused("r01");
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
    assert!(msg.starts_with("FILE:1: robot: "), "{msg}");
}

#[test]
fn r02_version_1_2_limits_default_to_infinity() {
    let robot = load("r02");
    let limit = robot.joints[0].limit.expect("a limit");
    assert_eq!(
        (limit.effort, limit.velocity),
        (f64::INFINITY, f64::INFINITY)
    );
}

#[test]
fn r03_r04_versions_outside_1_0_to_1_2_are_refused() {
    for id in ["r03", "r04"] {
        let (e, _) = refused(id);
        assert!(
            matches!(e, Error::UnsupportedVersion { line: 1, .. }),
            "{id}: {e:?}"
        );
    }
}

#[test]
fn r05_r06_no_robot_element_no_link() {
    let (e, _) = refused("r05");
    assert!(
        matches!(&e, Error::NotRobot { tag, line: 1, .. } if tag == "model"),
        "{e:?}"
    );
    let (e, _) = refused("r06");
    assert!(matches!(e, Error::NoLinks { line: 1, .. }), "{e:?}");
}

#[test]
fn r07_a_top_level_material_without_colour_loads() {
    let robot = load("r07");
    assert_eq!(robot.links.len(), 2);
}

#[test]
fn r08_two_materials_with_one_name_are_refused() {
    let (e, _) = refused("r08");
    assert!(
        matches!(
            &e,
            Error::DuplicateName {
                element: "material",
                line: 3,
                first_line: 2,
                ..
            }
        ),
        "{e:?}"
    );
}

// ---- <link>: <inertial>, <visual>, <collision> ----

#[test]
fn l01_mass_without_inertia_keeps_the_mass() {
    let robot = load("l01");
    let inertial = arm(&robot).inertial.expect("the inertial stays");
    assert_eq!(inertial.mass, 2.5);
    assert_eq!(inertial.com, Vector3::new(0.1, 0.0, 0.0));
    assert_eq!(inertial.inertia, Matrix3::zeros());
    warned(
        &robot,
        4,
        &["<inertial> needs a <inertia> element", "mass 2.5 kg"],
    );
    // urdfdom stops reading the link there: the visual after it is dropped.
    assert!(arm(&robot).visuals.is_empty());
    warned(&robot, 8, &["<visual>", "dropped"]);
}

#[test]
fn l02_inertia_without_mass_is_zero_mass() {
    let robot = load("l02");
    assert_eq!(arm(&robot).inertial.map(|i| i.mass), Some(0.0));
    warned(&robot, 4, &["<inertial> needs a <mass> element"]);
}

#[test]
fn l03_a_missing_moment_keeps_the_mass_only() {
    let robot = load("l03");
    let inertial = arm(&robot).inertial.expect("the inertial stays");
    assert_eq!((inertial.mass, inertial.inertia), (2.5, Matrix3::zeros()));
    warned(&robot, 4, &["<inertia> needs the attribute ixy"]);
}

#[test]
fn l04_a_bad_inertial_origin_is_zero_mass() {
    let robot = load("l04");
    assert_eq!(arm(&robot).inertial.map(|i| i.mass), Some(0.0));
    warned(&robot, 4, &["xyz=\"0.1 0\" is not 3 numbers"]);
}

#[test]
fn l05_a_bad_visual_stops_the_links_shapes() {
    let robot = load("l05");
    assert!(arm(&robot).visuals.is_empty() && arm(&robot).collisions.is_empty());
    warned(&robot, 5, &["<visual> dropped: unknown geometry <plane>"]);
    warned(
        &robot,
        5,
        &["1 other <visual> element(s) of the link dropped with it (1 before, 0 after)"],
    );
    warned(&robot, 6, &["1 <collision> element(s) dropped"]);
}

#[test]
fn l06_a_bad_collision_keeps_the_visuals() {
    let robot = load("l06");
    assert_eq!(arm(&robot).visuals.len(), 1);
    assert!(arm(&robot).collisions.is_empty());
    warned(
        &robot,
        4,
        &["<collision> dropped: <mesh> needs the attribute filename"],
    );
    warned(&robot, 4, &["(0 before, 1 after)"]);
}

#[test]
fn l07_a_visual_material_needs_a_name() {
    let robot = load("l07");
    assert!(arm(&robot).visuals.is_empty());
    warned(
        &robot,
        4,
        &["<visual> dropped: <material> needs the attribute name"],
    );
}

#[test]
fn l08_l09_capsules_in_every_version_on_purpose() {
    // urdfdom ignores a capsule in a 1.0 file (l08) and reads it from 1.1 (l09); both are
    // read here (the workspace's collision models use capsules in 1.0 files).
    for id in ["l08", "l09"] {
        let robot = load(id);
        assert!(
            matches!(
                arm(&robot).collisions[..],
                [kinematics::Geometry {
                    shape: Shape::Capsule {
                        radius: 0.1,
                        length: 0.5
                    },
                    ..
                }]
            ),
            "{id}"
        );
    }
}

#[test]
fn l10_sizes_must_be_positive_in_1_2() {
    let robot = load("l10");
    assert!(arm(&robot).collisions.is_empty());
    warned(&robot, 4, &["box size must be positive"]);
}

#[test]
fn l11_two_links_with_one_name_are_refused() {
    let (e, _) = refused("l11");
    assert!(
        matches!(
            &e,
            Error::DuplicateName {
                element: "link",
                line: 4,
                first_line: 3,
                ..
            }
        ),
        "{e:?}"
    );
}

#[test]
fn l12_a_link_without_inertial_has_none() {
    assert!(arm(&load("l12")).inertial.is_none());
}

// ---- <joint> ----

#[test]
fn j01_j02_unknown_or_missing_joint_types_are_refused() {
    let (e, _) = refused("j01");
    assert!(
        matches!(&e, Error::UnknownJointType { kind, line: 4, .. } if kind == "spherical"),
        "{e:?}"
    );
    let (e, _) = refused("j02");
    assert!(
        matches!(
            &e,
            Error::MissingAttribute {
                attribute: "type",
                line: 4,
                ..
            }
        ),
        "{e:?}"
    );
}

#[test]
fn j03_j04_parent_and_child_links() {
    let (e, _) = refused("j03");
    assert!(
        matches!(
            &e,
            Error::MissingElement {
                child: "parent",
                line: 4,
                ..
            }
        ),
        "{e:?}"
    );
    let (e, _) = refused("j04");
    assert!(
        matches!(&e, Error::MissingLink { link, role: "child", line: 4, .. } if link == "forearm"),
        "{e:?}"
    );
}

#[test]
fn j05_origin_and_axis_defaults() {
    let robot = load("j05");
    let j = &robot.joints[0];
    assert_eq!(j.origin, nalgebra::Isometry3::identity());
    assert_eq!(j.axis.into_inner(), Vector3::x());
}

#[test]
fn j06_j08_a_malformed_axis_or_origin_is_refused() {
    let (e, _) = refused("j06");
    assert!(
        matches!(
            &e,
            Error::BadValue {
                tag: "axis",
                attribute: "xyz",
                line: 8,
                ..
            }
        ),
        "{e:?}"
    );
    let (e, _) = refused("j08");
    assert!(
        matches!(
            &e,
            Error::BadValue {
                tag: "origin",
                attribute: "rpy",
                line: 7,
                ..
            }
        ),
        "{e:?}"
    );
}

#[test]
fn j07_a_fixed_joint_axis_is_not_read() {
    assert_eq!(load("j07").joints[0].kind, JointKind::Fixed);
}

#[test]
fn j09_revolute_needs_a_limit() {
    let (e, _) = refused("j09");
    assert!(
        matches!(
            &e,
            Error::MissingElement {
                child: "limit",
                line: 4,
                ..
            }
        ),
        "{e:?}"
    );
}

#[test]
fn j10_a_limit_needs_effort_before_1_2() {
    let (e, _) = refused("j10");
    assert!(
        matches!(
            &e,
            Error::MissingAttribute {
                attribute: "effort",
                line: 9,
                ..
            }
        ),
        "{e:?}"
    );
}

#[test]
fn j11_j12_lower_above_upper() {
    let robot = load("j11");
    warned(&robot, 9, &["limit lower 1 > upper -1"]);
    let (e, _) = refused("j12");
    assert!(
        matches!(
            &e,
            Error::BadValue {
                tag: "limit",
                attribute: "upper",
                line: 9,
                ..
            }
        ),
        "{e:?}"
    );
}

#[test]
fn j13_j14_acceleration_from_1_2() {
    load("j13");
    let (e, _) = refused("j14");
    assert!(
        matches!(
            &e,
            Error::BadValue {
                tag: "limit",
                attribute: "acceleration",
                line: 9,
                ..
            }
        ),
        "{e:?}"
    );
}

#[test]
fn j15_continuous_needs_no_limit() {
    let robot = load("j15");
    assert_eq!(
        (robot.joints[0].kind, robot.joints[0].limit),
        (JointKind::Continuous, None)
    );
}

#[test]
fn j16_a_fixed_joints_limit_is_read() {
    let (e, _) = refused("j16");
    assert!(
        matches!(
            &e,
            Error::BadValue {
                tag: "limit",
                attribute: "lower",
                line: 9,
                ..
            }
        ),
        "{e:?}"
    );
}

#[test]
fn j17_j18_j19_safety_calibration_dynamics() {
    let (e, _) = refused("j17");
    assert!(
        matches!(
            &e,
            Error::MissingAttribute {
                attribute: "k_velocity",
                line: 10,
                ..
            }
        ),
        "{e:?}"
    );
    let (e, _) = refused("j18");
    assert!(
        matches!(
            &e,
            Error::BadValue {
                tag: "calibration",
                attribute: "rising",
                line: 10,
                ..
            }
        ),
        "{e:?}"
    );
    let (e, _) = refused("j19");
    assert!(
        matches!(
            &e,
            Error::MissingAttribute {
                attribute: "damping or friction",
                line: 10,
                ..
            }
        ),
        "{e:?}"
    );
}

#[test]
fn j20_a_mimic_needs_a_joint_on_any_joint_type() {
    let (e, _) = refused("j20");
    assert!(
        matches!(
            &e,
            Error::MissingAttribute {
                attribute: "joint",
                line: 10,
                ..
            }
        ),
        "{e:?}"
    );
}

#[test]
fn j21_mimic_defaults() {
    let robot = load("j21");
    let mimic = robot.joints[1].mimic.expect("k mimics j");
    assert_eq!(
        (mimic.leader.0, mimic.multiplier, mimic.offset),
        (0, 1.0, 0.0)
    );
}

#[test]
fn j22_mimics_that_cannot_be_followed_are_dropped() {
    let robot = load("j22");
    assert!(robot.joints.iter().all(|j| j.mimic.is_none()));
    warned(&robot, 18, &["<mimic> of 'j' dropped", "fixed"]);
    warned(
        &robot,
        24,
        &["<mimic> of 'nobody' dropped", "no joint has that name"],
    );
}

#[test]
fn j23_a_mimic_circle_is_broken() {
    let robot = load("j23");
    assert!(robot.joints[0].mimic.is_none());
    warned(&robot, 10, &["circle"]);
}

#[test]
fn j24_a_zero_axis_is_refused_on_purpose() {
    let (e, _) = refused("j24");
    assert!(matches!(e, Error::ZeroAxis { line: 4, .. }), "{e:?}");
}

// ---- the tree, other elements ----

#[test]
fn t01_t02_one_root_no_cycle() {
    let (e, _) = refused("t01");
    assert!(matches!(e, Error::MultipleRoots { .. }), "{e:?}");
    let (e, _) = refused("t02");
    assert!(matches!(e, Error::Cycle { .. }), "{e:?}");
}

#[test]
fn t03_transmission_and_gazebo_are_ignored() {
    let robot = load("t03");
    assert_eq!((robot.links.len(), robot.joints.len()), (2, 1));
    assert!(reader_warnings(&robot).is_empty(), "{:?}", robot.warnings);
}

#[test]
fn u01_an_unread_attribute_without_prefix_warns() {
    let robot = load("u01");
    // `lowr` (a typo) is not read: lower stays the one written; prefixed ones pass.
    assert_eq!(robot.joints[0].limit.map(|l| l.lower), Some(-1.0));
    let warnings = reader_warnings(&robot);
    assert_eq!(warnings.len(), 1, "{warnings:?}");
    warned(&robot, 9, &["attribute 'lowr' of <limit> ignored"]);
    assert_eq!(warnings[0].element, "joint 'j'");
}
