//! Bad scenario input gets an error that names the file and the field; nothing panics.

use multipoint::{Error, Scenario};

/// The shipped two-point scenario with one line replaced (or appended).
fn variant(replace: &str, with: &str) -> String {
    let base = std::fs::read_to_string(scenario_path()).unwrap();
    assert!(
        replace.is_empty() || base.contains(replace),
        "test setup: '{replace}' not in the scenario"
    );
    if replace.is_empty() {
        format!("{base}\n{with}\n")
    } else {
        base.replacen(replace, with, 1)
    }
}

fn scenario_path() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("robots/scenarios/planar8_two_point.toml")
}

/// Loads the text as if it were the shipped file and returns the error message.
fn error(text: &str) -> (Error, String) {
    let e = Scenario::from_toml(text, &scenario_path()).expect_err("the scenario must be rejected");
    let msg = e.to_string();
    assert!(
        msg.contains("planar8_two_point.toml"),
        "message names the file: {msg}"
    );
    (e, msg)
}

#[test]
fn target_compliance_not_positive_definite() {
    let (e, msg) = error(&variant(
        "compliance = [0.005, 0.001, 0.001]",
        "compliance = [0.005, -0.001, 0.001]",
    ));
    assert!(matches!(e, Error::Field { .. }));
    assert!(
        msg.contains("[[point]] 'link4_mid' compliance") && msg.contains("positive definite"),
        "{msg}"
    );
}

#[test]
fn asymmetric_full_matrix() {
    let (_, msg) = error(&variant(
        "[contact]\ncompliance = [0.001, 0.005, 0.005]",
        "[contact]\ncompliance = [[0.001, 0.0001, 0.0], [0.0, 0.005, 0.0], [0.0, 0.0, 0.005]]",
    ));
    assert!(
        msg.contains("[contact] compliance") && msg.contains("symmetric"),
        "{msg}"
    );
}

#[test]
fn non_positive_object_compliance() {
    let (_, msg) = error(&variant(
        "compliance = [0.001, 0.005, 0.006]",
        "compliance = [0.001, 0.0, 0.006]",
    ));
    assert!(msg.contains("[object] compliance"), "{msg}");
}

#[test]
fn singular_weight() {
    let (_, msg) = error(&variant(
        "compliance = [0.005, 0.001, 0.001]",
        "compliance = [0.005, 0.001, 0.001]\nweight = [1.0, 0.0, 1.0]",
    ));
    assert!(
        msg.contains("[[point]] 'link4_mid' weight") && msg.contains("nonzero"),
        "{msg}"
    );
}

#[test]
fn compliance_of_the_wrong_size() {
    let (_, msg) = error(&variant(
        "compliance = [0.005, 0.001, 0.001]",
        "compliance = [0.005, 0.001]",
    ));
    assert!(
        msg.contains("[[point]] 'link4_mid' compliance") && msg.contains("expected 3"),
        "{msg}"
    );
}

#[test]
fn rows_out_of_range() {
    let (_, msg) = error(&variant(
        "compliance = [0.005, 0.001, 0.001]",
        "compliance = [0.005]\nrows = [3]",
    ));
    assert!(msg.contains("[[point]] 'link4_mid' rows"), "{msg}");
}

#[test]
fn point_on_an_unknown_link() {
    let (_, msg) = error(&variant("link = \"link4\"", "link = \"link44\""));
    assert!(
        msg.contains("[[point]] 'link4_mid' link") && msg.contains("link44"),
        "{msg}"
    );
}

#[test]
fn point_on_a_link_outside_the_chain() {
    // base_link is the chain's base, so link1 is on it; a chain link3 -> link8 does not
    // carry link2.
    let text = variant("base = \"base_link\"", "base = \"link3\"").replacen(
        "link = \"link4\"",
        "link = \"link2\"",
        1,
    );
    let (_, msg) = error(&text);
    assert!(
        msg.contains("'link4_mid'") && msg.contains("link2"),
        "{msg}"
    );
}

#[test]
fn unknown_method() {
    let (_, msg) = error(&variant("method = \"paper\"", "method = \"magic\""));
    assert!(
        msg.contains("[solver] method") && msg.contains("magic"),
        "{msg}"
    );
}

#[test]
fn unknown_joint_in_state() {
    let (e, msg) = error(&variant(
        "joint8 = -0.3491 }",
        "joint8 = -0.3491, joint9 = 0.1 }",
    ));
    assert!(matches!(e, Error::Kinematics { .. }));
    assert!(msg.contains("joint9"), "{msg}");
}

#[test]
fn nan_in_a_pose() {
    let (_, msg) = error(&variant(
        "offset = [0.1, 0.0, 0.0]",
        "offset = [0.1, nan, 0.0]",
    ));
    assert!(
        msg.contains("[[point]] 'link4_mid' offset") && msg.contains("non-finite"),
        "{msg}"
    );
}

#[test]
fn missing_task_space_and_typos_are_schema_errors() {
    let (e, msg) = error(&variant("space = \"planar\"\n", ""));
    assert!(
        matches!(e, Error::Toml { .. }) && msg.contains("space"),
        "{msg}"
    );
    let (_, msg) = error(&variant("space = \"planar\"", "space = \"planer\""));
    assert!(
        msg.contains("[task] space") && msg.contains("planer"),
        "{msg}"
    );
    let (_, msg) = error(&variant(
        "tip_point = [0.2, 0.0, 0.0]",
        "tip_pont = [0.2, 0.0, 0.0]",
    ));
    assert!(msg.contains("tip_pont") && msg.contains("line"), "{msg}");
}

#[test]
fn planar_frame_tilted_out_of_the_plane() {
    let (_, msg) = error(&variant(
        "rpy = [0.0, 0.0, 0.0]\ncompliance = [0.005",
        "rpy = [0.3, 0.0, 0.0]\ncompliance = [0.005",
    ));
    assert!(
        msg.contains("link4_mid") && msg.contains("about z"),
        "{msg}"
    );
}

#[test]
fn missing_urdf_names_the_path() {
    let (e, msg) = error(&variant(
        "urdf = \"../planar8.urdf\"",
        "urdf = \"../nowhere.urdf\"",
    ));
    assert!(
        matches!(e, Error::Kinematics { .. }) && msg.contains("nowhere.urdf"),
        "{msg}"
    );
}
