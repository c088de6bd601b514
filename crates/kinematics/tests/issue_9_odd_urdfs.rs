//! Issue 9: URDFs that Pinocchio (urdfdom) loads were refused. The cause: the crate read
//! URDF through urdf-rs's serde model, which fails on a whole file where urdfdom reads
//! the first of each element, ignores what it does not know, and drops with a message
//! what it cannot read. The fix: the crate reads the roxmltree document itself with
//! urdfdom's rules, dropping each odd part with a `Warning` that names it and its line.
//! One minimal case per file of the issue (the real files are checked by `corpus.rs`
//! against Pinocchio); the behaviour each follows is urdfdom 6.0's as observed through
//! Pinocchio 4.1's `buildModelFromUrdf`, and for mimic joints Pinocchio's default model
//! (which moves every joint on its own).

use kinematics::{JointKind, LoadOptions, Robot, Warning};

fn load(text: &str) -> Robot {
    Robot::from_urdf_str(text, &LoadOptions::default()).unwrap_or_else(|e| panic!("{e}"))
}

const LIMIT: &str = r#"<limit lower="-1" upper="1" effort="1" velocity="1"/>"#;
const INERTIAL: &str = r#"<inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial>"#;

/// The warnings of `robot` that mention `needle`.
fn warnings_with<'a>(robot: &'a Robot, needle: &str) -> Vec<&'a Warning> {
    robot
        .warnings
        .iter()
        .filter(|w| w.message.contains(needle))
        .collect()
}

/// TALOS: a `fixed` joint carrying a `<mimic>`. urdfdom keeps the mimic, Pinocchio ignores
/// it (a fixed joint does not move); here it is dropped with a warning at its line.
#[test]
fn mimic_on_a_fixed_joint_is_dropped() {
    let text = format!(
        "<robot name=\"r\">\n<link name=\"a\"/>\n<link name=\"b\">{INERTIAL}</link>\n<link name=\"c\"/>\n\
         <joint name=\"j\" type=\"revolute\"><parent link=\"a\"/><child link=\"b\"/>{LIMIT}</joint>\n\
         <joint name=\"f\" type=\"fixed\"><parent link=\"b\"/><child link=\"c\"/>\n\
         <mimic joint=\"j\" multiplier=\"-1\"/>\n</joint>\n</robot>\n"
    );
    let robot = load(&text);
    let f = &robot.joints[robot.joint_id("f").unwrap().0];
    assert_eq!(f.kind, JointKind::Fixed);
    assert!(f.mimic.is_none());
    let w = warnings_with(&robot, "<mimic>");
    assert_eq!(w.len(), 1, "{:?}", robot.warnings);
    assert_eq!(w[0].line, 7, "the line of <mimic>");
    assert_eq!(w[0].element, "joint 'f'");
    assert!(w[0].message.contains("'j' dropped") && w[0].message.contains("fixed"));
    assert_eq!(robot.warnings.len(), 1, "{:?}", robot.warnings);
}

/// alex_psyonic_hands: a mimic naming a joint that does not exist (and, alike, one whose
/// leader does not move). Pinocchio's default model moves the joint on its own: so does
/// the chain here, the joint becoming a variable of its own.
#[test]
fn mimic_of_a_missing_or_fixed_joint_is_dropped_and_the_joint_moves_on_its_own() {
    for (leader, why) in [("ghost", "no joint has that name"), ("f", "fixed joint")] {
        let text = format!(
            "<robot name=\"r\">\n<link name=\"a\"/>\n<link name=\"b\"/>\n<link name=\"c\">{INERTIAL}</link>\n\
             <joint name=\"f\" type=\"fixed\"><parent link=\"a\"/><child link=\"b\"/></joint>\n\
             <joint name=\"j\" type=\"revolute\"><parent link=\"b\"/><child link=\"c\"/>{LIMIT}\n\
             <mimic joint=\"{leader}\" multiplier=\"2\" offset=\"0.1\"/></joint>\n</robot>\n"
        );
        let robot = load(&text);
        assert!(robot.joints[1].mimic.is_none(), "{leader}");
        let w = warnings_with(&robot, "<mimic>");
        assert_eq!(w.len(), 1, "{:?}", robot.warnings);
        assert_eq!((w[0].line, w[0].element.as_str()), (7, "joint 'j'"));
        assert!(
            w[0].message.contains(why) && w[0].message.contains("moves on its own"),
            "{}",
            w[0]
        );
        let chain = robot.chain("a", "c").unwrap();
        assert_eq!(chain.joint_names(), ["j"]);
    }
}

/// iCub, Romeo: a `<mesh>` without `filename`. urdfdom 6 stops reading the link there:
/// its visuals (the good one before included) and its collisions are dropped, each
/// with a warning; the link and the file stay (checked against Pinocchio's geometry
/// model: no visual, no collision).
#[test]
fn mesh_without_filename_stops_the_links_shapes() {
    let text = "<robot name=\"r\">\n<link name=\"a\">\n\
                <visual><geometry><box size=\"1 1 1\"/></geometry></visual>\n\
                <visual>\n<geometry>\n<mesh scale=\"1 1 1\"/>\n</geometry>\n</visual>\n\
                <collision><geometry><sphere radius=\"0.5\"/></geometry></collision>\n\
                </link>\n</robot>\n";
    let robot = load(text);
    let link = &robot.links[0];
    assert!(link.visuals.is_empty() && link.collisions.is_empty());
    let messages: Vec<String> = robot.warnings.iter().map(ToString::to_string).collect();
    assert_eq!(
        messages,
        [
            "<string>:4: link 'a': <visual> dropped: <mesh> needs the attribute filename (line 6)",
            "<string>:4: link 'a': 1 other <visual> element(s) of the link dropped with it (1 before, 0 after), as urdfdom does",
            "<string>:9: link 'a': 1 <collision> element(s) dropped: urdfdom stops reading the link at its first defect",
        ]
    );
}

/// pybullet's `plane_implicit.urdf` and `toys/concave_box.urdf`: geometry types `plane`
/// and `cdf`, which urdfdom does not know: the collision is dropped.
#[test]
fn unknown_geometry_types_drop_their_collision() {
    for tag in ["plane normal=\"0 0 1\"", "cdf filename=\"concave_box.cdf\""] {
        let text = format!(
            "<robot name=\"r\">\n<link name=\"a\">\n<visual><geometry><sphere radius=\"1\"/></geometry></visual>\n\
             <collision>\n<geometry>\n<{tag}/>\n</geometry>\n</collision>\n</link>\n</robot>\n"
        );
        let robot = load(&text);
        assert!(robot.links[0].collisions.is_empty());
        assert_eq!(robot.links[0].visuals.len(), 1);
        let name = tag.split(' ').next().unwrap();
        assert_eq!(robot.warnings.len(), 1, "{:?}", robot.warnings);
        assert_eq!(robot.warnings[0].line, 4);
        assert_eq!(
            robot.warnings[0].message,
            format!("<collision> dropped: unknown geometry <{name}> (line 6)")
        );
    }
}

/// `quadruped/spirit40newer.urdf`: a joint with two `<axis>`. urdfdom reads the first.
#[test]
fn second_axis_is_ignored_and_the_first_used() {
    let text = format!(
        "<robot name=\"r\">\n<link name=\"a\"/>\n<link name=\"b\">{INERTIAL}</link>\n\
         <joint name=\"j\" type=\"revolute\">\n<axis xyz=\"0 1 0\"/>\n<parent link=\"a\"/><child link=\"b\"/>\n\
         <axis xyz=\"0 0 1\"/>\n{LIMIT}</joint>\n</robot>\n"
    );
    let robot = load(&text);
    assert_eq!(robot.joints[0].axis.into_inner(), nalgebra::Vector3::y());
    assert_eq!(robot.warnings.len(), 1, "{:?}", robot.warnings);
    let w = &robot.warnings[0];
    assert_eq!((w.line, w.element.as_str()), (7, "joint 'j'"));
    assert_eq!(
        w.message,
        "second <axis> ignored: the first one (line 5) is used"
    );
}

/// `differential/diff_ring.urdf` (whitespace first) and `biped/biped2d_pybullet.urdf`
/// (blank lines first): an XML declaration after whitespace, which XML forbids and
/// TinyXML2 accepts (it skips leading whitespace). After a comment TinyXML2 refuses it
/// (declarations must come before any other node), and so does this reader, naming the
/// declaration's line.
#[test]
fn xml_declaration_after_whitespace_loads_after_a_comment_is_refused() {
    for lead in [" \n", "\n\n", "\u{feff}\n"] {
        let text = format!(
            "{lead}<?xml version=\"1.0\" ?>\n<robot name=\"r\">\n<link name=\"a\"/>\n</robot>\n"
        );
        let robot = load(&text);
        let decl_line = 1 + lead.matches('\n').count() as u32;
        assert_eq!(robot.links[0].line, decl_line + 2, "{lead:?}");
        assert!(robot.warnings.is_empty(), "{:?}", robot.warnings);
    }
    let text = "<!-- generated -->\n<?xml version=\"1.0\" ?>\n<robot name=\"r\">\n<link name=\"a\"/>\n</robot>\n";
    let e = Robot::from_urdf_str(text, &LoadOptions::default()).unwrap_err();
    assert!(
        e.to_string()
            .starts_with("<string>:2:1: malformed XML: an XML declaration"),
        "{e}"
    );
}

/// `racecar/racecar.urdf`, `racecar_differential.urdf`: xacro left-overs (a `<material>`
/// inside a `<collision>`, an xacro namespace) and a mesh `scale` of four values in a
/// visual, which urdfdom cannot read and drops.
#[test]
fn xacro_leftovers_and_a_four_value_scale() {
    let text = "<robot name=\"racecar\" xmlns:xacro=\"http://www.ros.org/wiki/xacro\">\n\
                <xacro:property name=\"wheel\" value=\"0.05\"/>\n\
                <link name=\"chassis\">\n\
                <visual><geometry><mesh scale=\"1 1 1 1\" filename=\"chassis.STL\"/></geometry></visual>\n\
                <collision><geometry><box size=\"1 1 1\"/></geometry><material name=\"blue\"/></collision>\n\
                </link>\n</robot>\n";
    let robot = load(text);
    let link = &robot.links[0];
    // The bad visual ends urdfdom's reading of the link: the collision goes too.
    assert!(link.visuals.is_empty() && link.collisions.is_empty());
    let messages: Vec<String> = robot.warnings.iter().map(ToString::to_string).collect();
    assert_eq!(
        messages,
        [
            "<string>:2: robot: xacro element <xacro:property> ignored: the file has not been through xacro",
            "<string>:4: link 'chassis': <visual> dropped: <mesh> scale=\"1 1 1 1\" is not 1 or 3 numbers",
            "<string>:5: link 'chassis': 1 <collision> element(s) dropped: urdfdom stops reading the link at its first defect",
        ]
    );
}

/// What urdfdom refuses stays an error, in our words with the line: a joint origin of
/// four numbers (`microtaur.urdf`), an unexpanded xacro expression (`husky.urdf`).
#[test]
fn what_urdfdom_refuses_is_an_error_naming_the_line() {
    let joint = |origin: &str| {
        format!(
            "<robot name=\"r\">\n<link name=\"a\"/>\n<link name=\"b\"/>\n\
             <joint name=\"j\" type=\"fixed\"><parent link=\"a\"/><child link=\"b\"/>\n\
             <origin {origin}/></joint>\n</robot>\n"
        )
    };
    let e = Robot::from_urdf_str(&joint("rpy=\"0 0 0 0\""), &LoadOptions::default()).unwrap_err();
    assert_eq!(
        e.to_string(),
        "<string>:5: joint 'j': <origin> rpy=\"0 0 0 0\" is not 3 numbers"
    );
    let e = Robot::from_urdf_str(&joint("xyz=\"${x} 0 0\""), &LoadOptions::default()).unwrap_err();
    assert!(
        e.to_string().ends_with(
            "is not 3 numbers (an unexpanded xacro expression: run xacro on the file first)"
        ),
        "{e}"
    );
}

/// TinyXML2 skips a DOCTYPE (up to its first `>`) and defines none of its entities: a
/// reference to one is plain text, so here the robot has no link, as in urdfdom.
#[test]
fn doctype_is_ignored_and_its_entities_not_expanded() {
    let robot = load("<!DOCTYPE robot>\n<robot name=\"r\">\n<link name=\"a\"/>\n</robot>\n");
    assert_eq!(robot.links[0].line, 3);
    assert_eq!(robot.warnings.len(), 1, "{:?}", robot.warnings);
    assert_eq!(robot.warnings[0].line, 1);
    assert!(robot.warnings[0].message.starts_with("DOCTYPE ignored"));
    let text = "<!DOCTYPE robot [\n<!ENTITY l \"<link name='a'/>\">\n]>\n<robot name=\"r\">\n&l;\n</robot>\n";
    let e = Robot::from_urdf_str(text, &LoadOptions::default()).unwrap_err();
    assert_eq!(
        e.to_string(),
        "<string>:4: robot: <robot> has no <link> element"
    );
}
