//! The URDF corpus check: every URDF of the pinned wheels (example-robot-data,
//! pybullet_data and five robot-description packages) and of the rule table's fixtures
//! (`tests/urdfdom_rules/`) against Pinocchio 4.1 (reference written by `tools/corpus/reference.py`; run it all
//! with `tools/corpus/run`). Per file: whether it loads (ours and Pinocchio's must agree),
//! the movable joints (names, count, and each one's parent movable joint, which fixes the
//! tree order whatever the sibling order), the mimic relations where Pinocchio builds its
//! mimic model, and the pose of every link at a few random configurations.
//!
//! The reference is not committed (the wheels are ~250 MB): the test reads it from
//! `MULTIPOINT_CORPUS_REFERENCE`, and is `#[ignore]`d so that a plain `cargo test`
//! reports it as not run, with the reason, instead of passing without checking anything.
//! The messages of the files we refuse are an insta snapshot, so that a change in any
//! message is reviewed.

use std::collections::{BTreeMap, HashMap};
use std::fmt::Write as _;

use kinematics::{Data, JointKind, LoadOptions, Robot, fk};
use nalgebra::{Isometry3, Matrix3, Rotation3, Translation3, UnitQuaternion};
use serde_json::Value;

/// Environment variable naming the reference JSON.
const REFERENCE_ENV: &str = "MULTIPOINT_CORPUS_REFERENCE";

/// Largest difference allowed between a link pose of ours and Pinocchio's, per translation
/// component [m] and per rotation-matrix entry [-]. Both compose the same f64 rigid
/// transforms from the same decimal text: a chain of n joints accumulates about n eps |p|
/// of rounding (under 1e-13 for the 100-link, few-metre robots here); modelling differences
/// (an axis, an origin or a sign) show at the file's printed precision, 1e-6 or coarser.
const POSE_TOL: f64 = 1e-9;

/// Largest relative difference between a mimic multiplier or offset of ours and
/// Pinocchio's [-]: both parse the same decimal text into the nearest f64, so they agree
/// to the last bit; this leaves one unit in the last place near 1.
const MIMIC_TOL: f64 = 1e-15;

/// Files Pinocchio loads and we refuse on purpose, with the reason: only the rule table's
/// fixture for it (no real file does this).
const DELIBERATE_REFUSALS: &[(&str, &str)] = &[(
    "urdfdom-rules/j24_zero_axis.urdf",
    "a zero axis gives a joint no direction to move in (Pinocchio builds one that cannot turn)",
)];

fn pose_of(v: &Value) -> Isometry3<f64> {
    let a: Vec<f64> = v
        .as_array()
        .expect("a pose is an array")
        .iter()
        .map(|x| x.as_f64().expect("pose entries are numbers"))
        .collect();
    assert_eq!(a.len(), 12, "a pose has 12 numbers");
    let r = Matrix3::new(a[3], a[4], a[5], a[6], a[7], a[8], a[9], a[10], a[11]);
    Isometry3::from_parts(
        Translation3::new(a[0], a[1], a[2]),
        UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(r)),
    )
}

/// Largest entry-wise difference of translation and rotation matrix [m or -].
fn pose_error(a: &Isometry3<f64>, b: &Isometry3<f64>) -> f64 {
    let dt = (a.translation.vector - b.translation.vector).amax();
    let dr = (a.rotation.to_rotation_matrix().matrix() - b.rotation.to_rotation_matrix().matrix())
        .amax();
    dt.max(dr)
}

/// Our movable joints: name → parent movable joint (nearest non-fixed joint above).
fn our_joints(robot: &Robot) -> BTreeMap<String, Option<String>> {
    let mut out = BTreeMap::new();
    for joint in robot.joints.iter().filter(|j| j.kind != JointKind::Fixed) {
        let mut link = joint.parent;
        let parent = loop {
            match robot.link(link).parent_joint {
                None => break None,
                Some(j) if robot.joint(j).kind != JointKind::Fixed => {
                    break Some(robot.joint(j).name.clone());
                }
                Some(j) => link = robot.joint(j).parent,
            }
        };
        out.insert(joint.name.clone(), parent);
    }
    out
}

/// Compares every link pose of `robot` at the sample's joint values with Pinocchio's,
/// through one chain per leaf (root → leaf; everything off the path is carried, locked at
/// the sample's values). Returns the largest error and the links compared.
fn compare_fk(robot: &Robot, sample: &Value, what: &str) -> Result<(f64, usize), String> {
    let state: Vec<(String, f64)> = sample["q"]
        .as_object()
        .expect("q is an object")
        .iter()
        .map(|(k, v)| (k.clone(), v.as_f64().expect("joint values are numbers")))
        .collect();
    let reference: HashMap<&str, Isometry3<f64>> = sample["poses"]
        .as_object()
        .expect("poses is an object")
        .iter()
        .map(|(k, v)| (k.as_str(), pose_of(v)))
        .collect();
    let root = &robot.link(robot.root).name;
    let mut worst = 0.0_f64;
    let mut compared = 0;
    for leaf in robot.links.iter().filter(|l| l.child_joints.is_empty()) {
        let (chain, q) = robot
            .chain_at(root, &leaf.name, &state)
            .map_err(|e| format!("{what}: chain {root} -> {}: {e}", leaf.name))?;
        let mut data = Data::new(&chain);
        let poses = fk(&chain, &mut data, &q).map_err(|e| format!("{what}: fk: {e}"))?;
        for &link in chain.carried_links() {
            let name = chain.link_name(link);
            let expected = reference
                .get(name)
                .ok_or_else(|| format!("{what}: Pinocchio has no link '{name}'"))?;
            let err = pose_error(poses.link(link), expected);
            if err > POSE_TOL {
                return Err(format!(
                    "{what}: link '{name}' (chain {root} -> {}) is off by {err:.3e}",
                    leaf.name
                ));
            }
            worst = worst.max(err);
            compared += 1;
        }
    }
    if robot.links.len() != reference.len() {
        return Err(format!(
            "{what}: {} links here, {} in Pinocchio",
            robot.links.len(),
            reference.len()
        ));
    }
    Ok((worst, compared))
}

/// Checks one file Pinocchio loads; returns the largest pose error.
fn check_loaded(robot: &Robot, entry: &Value) -> Result<f64, String> {
    let theirs: BTreeMap<String, Option<String>> = entry["joints"]
        .as_array()
        .expect("joints is an array")
        .iter()
        .map(|j| {
            (
                j["name"].as_str().expect("joint names").to_owned(),
                j["parent"].as_str().map(str::to_owned),
            )
        })
        .collect();
    let ours = our_joints(robot);
    if ours != theirs {
        return Err(format!(
            "movable joints differ: ours {ours:?}, Pinocchio's {theirs:?}"
        ));
    }
    // Pinocchio's default model moves every joint on its own: compare with our model with
    // the mimic relations taken out.
    let mut independent = robot.clone();
    for joint in &mut independent.joints {
        joint.mimic = None;
    }
    let mut worst = 0.0_f64;
    for (k, sample) in entry["samples"]
        .as_array()
        .expect("samples")
        .iter()
        .enumerate()
    {
        worst = worst.max(compare_fk(&independent, sample, &format!("sample {k}"))?.0);
    }
    let mimic = &entry["mimic"];
    if mimic["loads"].as_bool() == Some(true) {
        let theirs: Vec<(String, String, f64, f64)> = mimic["relations"]
            .as_array()
            .expect("relations")
            .iter()
            .map(|r| {
                (
                    r[0].as_str().expect("follower").to_owned(),
                    r[1].as_str().expect("leader").to_owned(),
                    r[2].as_f64().expect("multiplier"),
                    r[3].as_f64().expect("offset"),
                )
            })
            .collect();
        let mut ours: Vec<(String, String, f64, f64)> = robot
            .joints
            .iter()
            .filter_map(|j| {
                j.mimic.map(|m| {
                    let leader = robot.joint(m.leader).name.clone();
                    (j.name.clone(), leader, m.multiplier, m.offset)
                })
            })
            .collect();
        ours.sort_by(|a, b| a.0.cmp(&b.0));
        let close = |a: f64, b: f64| (a - b).abs() <= MIMIC_TOL * a.abs().max(b.abs()).max(1.0);
        let same = ours.len() == theirs.len()
            && ours
                .iter()
                .zip(&theirs)
                .all(|(a, b)| a.0 == b.0 && a.1 == b.1 && close(a.2, b.2) && close(a.3, b.3));
        if !same {
            return Err(format!(
                "mimic relations differ: ours {ours:?}, Pinocchio's {theirs:?}"
            ));
        }
        for (k, sample) in mimic["samples"]
            .as_array()
            .expect("samples")
            .iter()
            .enumerate()
        {
            worst = worst.max(compare_fk(robot, sample, &format!("mimic sample {k}"))?.0);
        }
    }
    Ok(worst)
}

/// urdfdom's lines that name the cause (not the cascade "could not parse ..." lines).
fn urdfdom_cause(entry: &Value) -> String {
    let lines: Vec<&str> = entry["errors"]
        .as_array()
        .map(|a| a.iter().filter_map(Value::as_str).collect())
        .unwrap_or_default();
    let mut causes: Vec<String> = Vec::new();
    for line in lines {
        let line = line.trim_start_matches("Error:").trim();
        let cascade = line.starts_with("Could not parse")
            || line.starts_with("Malformed parent origin")
            || line == "joint xml is not initialized correctly";
        if !cascade && !causes.iter().any(|c| c == line) {
            causes.push(line.to_owned());
        }
    }
    causes.join(" / ")
}

#[test]
#[ignore = "needs the Pinocchio corpus reference: run tools/corpus/run (sets MULTIPOINT_CORPUS_REFERENCE)"]
fn corpus_matches_pinocchio() {
    let path = std::env::var(REFERENCE_ENV).unwrap_or_else(|_| {
        panic!(
            "the corpus check did not run: {REFERENCE_ENV} is not set (tools/corpus/run makes the reference and sets it)"
        )
    });
    let text = std::fs::read_to_string(&path)
        .unwrap_or_else(|e| panic!("cannot read {REFERENCE_ENV}={path}: {e}"));
    let reference: Value = serde_json::from_str(&text).expect("the reference is JSON");
    let roots: Vec<(String, String)> = reference["roots"]
        .as_object()
        .expect("roots")
        .iter()
        .map(|(k, v)| (k.clone(), v.as_str().expect("root paths").to_owned()))
        .collect();
    let files = reference["files"].as_array().expect("files");
    let (mut loaded, mut pin_loads, mut matched, mut worst) = (0, 0, 0, 0.0_f64);
    let mut mimic_checked = 0;
    let mut failures: Vec<String> = Vec::new();
    let mut refused = String::new();
    for entry in files {
        let name = entry["path"].as_str().expect("path");
        let (corpus, rest) = name.split_once('/').expect("corpus/relative path");
        let root = &roots
            .iter()
            .find(|(k, _)| k == corpus)
            .expect("known corpus")
            .1;
        let full = format!("{root}/{rest}");
        let theirs = entry["loads"].as_bool().expect("loads");
        pin_loads += usize::from(theirs);
        let ours = Robot::from_urdf_file(&full, &LoadOptions::default());
        loaded += usize::from(ours.is_ok());
        match (ours, theirs) {
            (Ok(robot), true) => match check_loaded(&robot, entry) {
                Ok(err) => {
                    matched += 1;
                    worst = worst.max(err);
                    let with_mimic = entry["mimic"]["relations"]
                        .as_array()
                        .is_some_and(|r| !r.is_empty());
                    mimic_checked += usize::from(with_mimic);
                }
                Err(e) => failures.push(format!("{name}: {e}")),
            },
            (Ok(robot), false) => failures.push(format!(
                "{name}: loads here ({} links) but not in Pinocchio: {}",
                robot.links.len(),
                urdfdom_cause(entry)
            )),
            (Err(e), theirs) => {
                let deliberate = DELIBERATE_REFUSALS.iter().find(|(f, _)| *f == name);
                if theirs && deliberate.is_none() {
                    failures.push(format!("{name}: Pinocchio loads it, we refuse: {e}"));
                }
                let message = e.to_string().replace(root.as_str(), &format!("<{corpus}>"));
                let _ = writeln!(refused, "{name}\n  ours:    {message}");
                match deliberate {
                    Some((_, why)) => {
                        let _ =
                            writeln!(refused, "  Pinocchio loads it; refused on purpose: {why}");
                    }
                    None => {
                        let _ = writeln!(refused, "  urdfdom: {}", urdfdom_cause(entry));
                    }
                }
            }
        }
    }
    println!(
        "corpus: {} files, {loaded} loaded (Pinocchio {pin_loads}), {matched} matched Pinocchio \
         (joints, tree, FK of every link to {POSE_TOL:e}; largest error {worst:.1e}; mimic \
         relations and coupled FK on {mimic_checked}), {} expected failures",
        files.len(),
        files.len() - loaded
    );
    assert!(
        failures.is_empty(),
        "{} files differ:\n{}",
        failures.len(),
        failures.join("\n")
    );
    insta::assert_snapshot!("expected_failures", refused);
}
