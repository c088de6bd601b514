//! The scenario spec is checked entirely at load: every kind of bad input (a bad word, a
//! wrong type, a number out of range, a size that does not fit, a reference to a missing
//! link or point, a key that needs another) is refused by `Scenario::from_toml` with an
//! error naming the file, the line of the field and the field; the new keys (capsule
//! obstacles, the policy's margin, rotation matrices) are read.

use multipoint::{Error, Scenario};

fn scenarios() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("robots/scenarios")
}

/// `file`'s text with `replace` replaced by `with` (appended when `replace` is empty).
fn variant(file: &str, replace: &str, with: &str) -> String {
    let base = std::fs::read_to_string(scenarios().join(file)).unwrap();
    if replace.is_empty() {
        return format!("{base}\n{with}\n");
    }
    assert!(
        base.contains(replace),
        "test setup: '{replace}' not in {file}"
    );
    base.replacen(replace, with, 1)
}

/// The 1-based line of the first occurrence of `marker` in `text` (after `after`, when
/// given, so a marker repeated in several sections is found in the right one).
fn line_of(text: &str, after: &str, marker: &str) -> usize {
    let from = text.find(after).expect("test setup: section present");
    let at = from
        + text[from..]
            .find(marker)
            .unwrap_or_else(|| panic!("test setup: '{marker}' after '{after}'"));
    1 + text[..at].matches('\n').count()
}

/// One bad scenario: the file it is made from, the edit, the field the error must name,
/// words its message must hold, and where the field is (`after`, `marker`: the line of
/// `marker` after `after`).
struct Case {
    file: &'static str,
    replace: &'static str,
    with: &'static str,
    field: &'static str,
    says: &'static str,
    after: &'static str,
    marker: &'static str,
}

const P8: &str = "planar8_two_point.toml";
const IIWA: &str = "iiwa14_obstacle.toml";

const CASES: &[Case] = &[
    // Words.
    Case {
        file: P8,
        replace: "space = \"planar\"",
        with: "space = \"planer\"",
        field: "[task] space",
        says: "must be \"planar\" or \"spatial\", got \"planer\"",
        after: "[task]",
        marker: "space",
    },
    Case {
        file: P8,
        replace: "method = \"paper\"",
        with: "method = \"magic\"",
        field: "[solver] method",
        says: "magic",
        after: "[solver]",
        marker: "method",
    },
    Case {
        file: P8,
        replace: "dt = 1e-4",
        with: "dt = 1e-4\nintegrator = \"euler\"",
        field: "[simulation] integrator",
        says: "must be \"rk4\" or \"symplectic\", got \"euler\"",
        after: "[simulation]",
        marker: "integrator",
    },
    Case {
        file: P8,
        replace: "damping = \"modal\"",
        with: "damping = \"critical\"",
        field: "[simulation] damping",
        says: "\"modal\", got \"critical\"",
        after: "[simulation]",
        marker: "damping",
    },
    Case {
        file: P8,
        replace: "",
        with: "[command]\npreset = \"fast\"",
        field: "[command] preset",
        says: "must be \"default\", \"robot\" or \"off\", got \"fast\"",
        after: "[command]",
        marker: "preset",
    },
    Case {
        file: P8,
        replace: "",
        with: "[command]\ncontact_detection = \"force\"",
        field: "[command] contact_detection",
        says: "must be \"given\" or \"wrench\"",
        after: "[command]",
        marker: "contact_detection",
    },
    Case {
        file: P8,
        replace: "",
        with: "[command]\ntorque_limit = \"max\"",
        field: "[command] torque_limit",
        says: "\"urdf\", \"none\" or one limit per joint",
        after: "[command]",
        marker: "torque_limit",
    },
    // Types.
    Case {
        file: P8,
        replace: "dt = 1e-4",
        with: "dt = \"fast\"",
        field: "[simulation] dt",
        says: "invalid type",
        after: "[simulation]",
        marker: "dt",
    },
    Case {
        file: P8,
        replace: "compliance = [0.005, 0.001, 0.001]",
        with: "compliance = \"soft\"",
        field: "[[point]] 'link4_mid' compliance",
        says: "a number, a list of numbers (a diagonal) or a list of rows",
        after: "[[point]]",
        marker: "compliance",
    },
    Case {
        file: P8,
        replace: "offset = [0.1, 0.0, 0.0]",
        with: "offset = [0.1, 0.0]",
        field: "[[point]] 'link4_mid' offset",
        says: "length",
        after: "[[point]]",
        marker: "offset",
    },
    Case {
        file: P8,
        replace: "q = { joint1 = 1.0472,",
        with: "q = { joint1 = \"up\",",
        field: "[state] q.joint1",
        says: "invalid type",
        after: "[state]",
        marker: "q =",
    },
    // Numbers out of range.
    Case {
        file: P8,
        replace: "dt = 1e-4",
        with: "dt = -1e-4",
        field: "[simulation] dt",
        says: "must be positive",
        after: "[simulation]",
        marker: "dt",
    },
    Case {
        file: P8,
        replace: "duration = 2.0",
        with: "duration = -2.0",
        field: "[simulation] duration",
        says: "must be non-negative",
        after: "[simulation]",
        marker: "duration",
    },
    Case {
        file: P8,
        replace: "dt = 1e-4",
        with: "dt = 1e-4\ncontact_stiffness = -1.0",
        field: "[simulation] contact_stiffness",
        says: "must be positive",
        after: "[simulation]",
        marker: "contact_stiffness",
    },
    Case {
        file: P8,
        replace: "dt = 1e-4",
        with: "dt = 1e-4\ncontact_damping = -1.0",
        field: "[simulation] contact_damping",
        says: "non-negative",
        after: "[simulation]",
        marker: "contact_damping",
    },
    Case {
        file: P8,
        replace: "dt = 1e-4",
        with: "dt = 1e-4\ngravity = [0.0, nan, 0.0]",
        field: "[simulation] gravity",
        says: "finite",
        after: "[simulation]",
        marker: "gravity",
    },
    Case {
        file: P8,
        replace: "start = 0.05",
        with: "start = nan",
        field: "[[simulation.force]] #1 (link4_mid) start",
        says: "must be finite",
        after: "[[simulation.force]]",
        marker: "start",
    },
    Case {
        file: P8,
        replace: "compliance = [0.001, 0.005, 0.006]",
        with: "compliance = [0.001, 0.0, 0.006]",
        field: "[object] compliance",
        says: "",
        after: "[object]",
        marker: "compliance",
    },
    Case {
        file: P8,
        replace: "compliance = [0.005, 0.001, 0.001]",
        with: "compliance = [0.005, -0.001, 0.001]",
        field: "[[point]] 'link4_mid' compliance",
        says: "positive definite",
        after: "[[point]]",
        marker: "compliance",
    },
    Case {
        file: P8,
        replace: "offset = [0.1, 0.0, 0.0]",
        with: "offset = [0.1, nan, 0.0]",
        field: "[[point]] 'link4_mid' offset",
        says: "non-finite",
        after: "[[point]]",
        marker: "offset",
    },
    Case {
        file: IIWA,
        replace: "within = 0.1",
        with: "within = -0.1",
        field: "[obstacle_policy] within",
        says: "must be finite and non-negative, got -0.1",
        after: "[obstacle_policy]",
        marker: "within",
    },
    Case {
        file: IIWA,
        replace: "within = 0.1",
        with: "within = 0.1\nmargin = -0.01",
        field: "[obstacle_policy] margin",
        says: "must be finite and non-negative, got -0.01",
        after: "[obstacle_policy]",
        marker: "margin",
    },
    Case {
        file: P8,
        replace: "rpy = [0.0, 0.0, 0.0]\ncompliance = [0.005",
        with: "rotation = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.1]]\ncompliance = [0.005",
        field: "[[point]] 'link4_mid' rotation",
        says: "is not a rotation",
        after: "[[point]]",
        marker: "rotation",
    },
    // Sizes.
    Case {
        file: P8,
        replace: "compliance = [0.005, 0.001, 0.001]",
        with: "compliance = [0.005, 0.001]",
        field: "[[point]] 'link4_mid' compliance",
        says: "has 2 values, expected 3",
        after: "[[point]]",
        marker: "compliance",
    },
    Case {
        file: P8,
        replace: "compliance = [0.005, 0.001, 0.001]",
        with: "compliance = [[0.005, 0.0], [0.0, 0.001]]",
        field: "[[point]] 'link4_mid' compliance",
        says: "must be 3 rows of 3 values",
        after: "[[point]]",
        marker: "compliance",
    },
    Case {
        file: P8,
        replace: "value = [-10.0, -10.0, 0.0]",
        with: "value = [-10.0, -10.0]",
        field: "[[simulation.force]] #1 (link4_mid) value",
        says: "must be 3 finite values",
        after: "[[simulation.force]]",
        marker: "value",
    },
    Case {
        file: P8,
        replace: "compliance = [0.005, 0.001, 0.001]",
        with: "compliance = [0.005]\nrows = [3]",
        field: "[[point]] 'link4_mid' rows",
        says: "",
        after: "[[point]]",
        marker: "rows",
    },
    Case {
        file: P8,
        replace: "compliance = [0.005, 0.001, 0.001]",
        with: "compliance = [0.005, 0.001, 0.001]\nweight = [1.0, 0.0, 1.0]",
        field: "[[point]] 'link4_mid' weight",
        says: "nonzero",
        after: "[[point]]",
        marker: "weight",
    },
    Case {
        file: P8,
        replace: "damping = \"modal\"",
        with: "damping = [1.0, 2.0]",
        field: "[simulation] damping",
        says: "has 2 values, expected 8",
        after: "[simulation]",
        marker: "damping",
    },
    Case {
        file: P8,
        replace: "compliance = [0.001, 0.005, 0.006]",
        with: "compliance = [0.001, 0.005, 0.006]\ndamping = [1.0]",
        field: "[object] damping",
        says: "has 1 values, expected 3",
        after: "[object]",
        marker: "damping",
    },
    // References.
    Case {
        file: P8,
        replace: "link = \"link4\"",
        with: "link = \"link44\"",
        field: "[[point]] 'link4_mid' link",
        says: "link44",
        after: "[[point]]",
        marker: "link =",
    },
    Case {
        file: P8,
        replace: "at = \"link4_mid\"",
        with: "at = \"link5_mid\"",
        field: "[[simulation.force]] #1 (link5_mid) at",
        says: "no point is named 'link5_mid'",
        after: "[[simulation.force]]",
        marker: "at =",
    },
    // Keys that need another, or exclude another.
    Case {
        file: P8,
        replace: "damping = \"modal\"",
        with: "damping = 0.5\ndamping_ratio = 0.7",
        field: "[simulation] damping_ratio",
        says: "applies only with damping = \"modal\"",
        after: "[simulation]",
        marker: "damping_ratio",
    },
    Case {
        file: P8,
        replace: "",
        with: "[command]\ntank_max = 3.0",
        field: "[command] tank_max",
        says: "applies only with tank = true",
        after: "[command]",
        marker: "tank_max",
    },
    Case {
        file: P8,
        replace: "rpy = [0.0, 0.0, 0.0]\n\n[object]",
        with: "rpy = [0.0, 0.0, 0.0]\nrotation = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]\n\n[object]",
        field: "[task] rotation",
        says: "give rpy or rotation, not both",
        after: "[task]",
        marker: "rotation",
    },
    Case {
        file: P8,
        replace: "cylinder = [0.02, 0.2]",
        with: "cylinder = [0.02, 0.2]\nsphere = 0.1",
        field: "[[obstacle]] 'pillar'",
        says: "needs exactly one of mesh, box, sphere, cylinder, capsule",
        after: "[[obstacle]]",
        marker: "[[obstacle]]",
    },
    Case {
        file: P8,
        replace: "cylinder = [0.02, 0.2]",
        with: "cylinder = [0.02, 0.2]\nscale = [2.0, 2.0, 2.0]",
        field: "[[obstacle]] 'pillar' scale",
        says: "applies only to a mesh",
        after: "[[obstacle]]",
        marker: "scale",
    },
];

#[test]
fn every_kind_of_bad_input_is_refused_at_load_with_file_line_and_field() {
    let mut failures = Vec::new();
    for case in CASES {
        let text = variant(case.file, case.replace, case.with);
        let path = scenarios().join(case.file);
        let line = line_of(&text, case.after, case.marker);
        let Err(e) = Scenario::from_toml(&text, &path) else {
            failures.push(format!("{}: loaded", case.field));
            continue;
        };
        let msg = e.to_string();
        // `file:line: field: message`, the field's own line (not the section's, not 0).
        let head = format!("{}:{line}: {}: ", path.display(), case.field);
        if !(matches!(e, Error::Field { .. }) && msg.starts_with(&head) && msg.contains(case.says))
        {
            failures.push(format!("expected '{head}...{}', got '{msg}'", case.says));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn the_documents_shape_is_a_toml_error_with_the_line_and_key() {
    // An unknown key, a missing key: the TOML parser's message names the line and the key.
    for (replace, with, key) in [
        (
            "offset = [0.1, 0.0, 0.0]",
            "offst = [0.1, 0.0, 0.0]",
            "offst",
        ),
        ("tip = \"link8\"\n", "", "tip"),
        ("", "[simulation.extra]\nx = 1", "extra"),
    ] {
        let text = variant(P8, replace, with);
        let e = Scenario::from_toml(&text, &scenarios().join(P8)).expect_err("refused");
        let msg = e.to_string();
        assert!(
            matches!(e, Error::Toml { .. }) && msg.contains("line") && msg.contains(key),
            "{msg}"
        );
    }
}

#[test]
fn the_new_keys_are_read() {
    // A capsule obstacle, the policy's margin, and a rotation matrix equal to the rpy it
    // replaces give the same model as the shipped file up to rounding of the matrix.
    let text = variant(IIWA, "sphere = 0.05", "capsule = [0.05, 0.2]").replacen(
        "within = 0.1",
        "within = 0.1\nmargin = 0.02",
        1,
    );
    let s = Scenario::from_toml(&text, &scenarios().join(IIWA)).expect("loads");
    let o = s.model.obstacles().expect("obstacles");
    assert_eq!(o.policy.margin, 0.02);
    let list = s.obstacle_list().unwrap();
    assert!(matches!(
        list[0].shape,
        multipoint::geometry::ObstacleShape::Capsule { radius, length } if radius == 0.05 && length == 0.2
    ));
    // rpy (0, 0, pi/2) as rows of Rz(pi/2).
    let rpy = variant(
        P8,
        "rpy = [0.0, 0.0, 0.0]\ncompliance = [0.005",
        "rpy = [0.0, 0.0, 1.5707963267948966]\ncompliance = [0.005",
    );
    let rot = variant(
        P8,
        "rpy = [0.0, 0.0, 0.0]\ncompliance = [0.005",
        "rotation = [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]\ncompliance = [0.005",
    );
    let a = Scenario::from_toml(&rpy, &scenarios().join(P8)).unwrap();
    let b = Scenario::from_toml(&rot, &scenarios().join(P8)).unwrap();
    let (ra, rb) = (
        a.model.points()[0].frame.rotation,
        b.model.points()[0].frame.rotation,
    );
    // cos(pi/2) in f64 is 6.1e-17, the one difference between the two matrices.
    assert!((ra.matrix() - rb.matrix()).amax() < 1e-15, "{ra} vs {rb}");
}

#[test]
fn every_shipped_scenario_loads() {
    for entry in std::fs::read_dir(scenarios()).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "toml") {
            Scenario::load(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        }
    }
}

/// The robot's, the chain's and the obstacles' errors keep their kind (`Error::Kinematics`,
/// `Error::Geometry`: the message is the stage's own) and carry the line of the field
/// that named what failed: `file:LINE: <message>`, LINE computed from the edited text.
#[test]
fn kinematics_and_obstacle_errors_carry_the_line_of_their_field() {
    // (file, replace, with, after, marker, a geometry error?, words of the message)
    let cases: &[(&str, &str, &str, &str, &str, bool, &str)] = &[
        (
            P8,
            "urdf = \"../planar8.urdf\"",
            "urdf = \"../nowhere.urdf\"",
            "[robot]",
            "urdf",
            false,
            "nowhere.urdf",
        ),
        (
            P8,
            "base = \"base_link\"",
            "base = \"bse_link\"",
            "[robot]",
            "base",
            false,
            "unknown link 'bse_link'",
        ),
        (
            P8,
            "tip = \"link8\"",
            "tip = \"link88\"",
            "[robot]",
            "tip",
            false,
            "unknown link 'link88'",
        ),
        (
            P8,
            "base = \"base_link\"\ntip = \"link8\"",
            "base = \"link5\"\ntip = \"link3\"",
            "[robot]",
            "base",
            false,
            "not an ancestor",
        ),
        (
            IIWA,
            "iiwa_joint_7 = 0.0 }",
            "iiwa_joint_7 = 0.0, iiwa_joint_9 = 0.1 }",
            "[state]",
            "q",
            false,
            "unknown joint 'iiwa_joint_9'",
        ),
        (
            IIWA,
            "sphere = 0.05",
            "sphere = -0.05",
            "[[obstacle]]",
            "sphere",
            true,
            "must be finite and positive",
        ),
        (
            IIWA,
            "xyz = [0.237, 0.17, 0.71]",
            "xyz = [nan, 0.17, 0.71]",
            "[[obstacle]]",
            "xyz",
            true,
            "non-finite xyz",
        ),
        (
            IIWA,
            "sphere = 0.05",
            "mesh = \"nowhere.stl\"",
            "[[obstacle]]",
            "mesh",
            true,
            "nowhere.stl",
        ),
        (
            IIWA,
            "sphere = 0.05",
            "mesh = \"../meshes/pillar.stl\"\nscale = [1.0, 0.0, 1.0]",
            "[[obstacle]]",
            "scale",
            true,
            "mesh scale",
        ),
    ];
    let mut failures = Vec::new();
    for &(file, replace, with, after, marker, geometry, says) in cases {
        let text = variant(file, replace, with);
        let path = scenarios().join(file);
        let line = line_of(&text, after, marker);
        let Err(e) = Scenario::from_toml(&text, &path) else {
            failures.push(format!("{with}: loaded"));
            continue;
        };
        let msg = e.to_string();
        let head = format!("{}:{line}: ", path.display());
        let kind = if geometry {
            matches!(e, Error::Geometry { line: Some(_), .. })
        } else {
            matches!(e, Error::Kinematics { line: Some(_), .. })
        };
        if !(kind && msg.starts_with(&head) && msg.contains(says)) {
            failures.push(format!(
                "{with}: expected '{head}...{says}', got {e:?}: '{msg}'"
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
