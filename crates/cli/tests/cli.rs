//! The `multipoint` binary: its JSON keys (an interface users script against), its exit
//! codes and error messages, and the files `simulate` writes.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn run(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_multipoint"))
        .args(args)
        .current_dir(root())
        .output()
        .expect("the binary runs")
}

fn json(args: &[&str]) -> serde_json::Value {
    let out = run(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("valid JSON")
}

#[test]
fn kinematics_json_has_the_design_keys_and_the_right_numbers() {
    let v = json(&[
        "kinematics",
        "robots/planar3.urdf",
        "--base",
        "base_link",
        "--tip",
        "link3",
        "--q=0,0,0",
        "--point=0.2,0,0",
        "--json",
    ]);
    assert_eq!(
        v["joints"],
        serde_json::json!(["joint1", "joint2", "joint3"])
    );
    // Stretched out: the point is at the sum of the lengths 0.3 + 0.25 + 0.2.
    let x = v["pose"]["translation"][0].as_f64().unwrap();
    assert!((x - 0.75).abs() < 1e-12, "{x}");
    assert_eq!(v["pose"]["rotation"].as_array().unwrap().len(), 3);
    let j = v["jacobian"].as_array().unwrap();
    assert_eq!(j.len(), 6);
    assert!((j[1][0].as_f64().unwrap() - 0.75).abs() < 1e-12);
}

#[test]
fn solve_json_has_every_design_key() {
    let v = json(&["solve", "robots/scenarios/planar8_contact.toml", "--json"]);
    for key in [
        "method",
        "dof",
        "task_dim",
        "points",
        "joint_stiffness",
        "joint_compliance",
        "target_stiffness",
        "model_stiffness",
        "residual",
        "rank",
        "realizable",
        "true_compliance",
        "bounded",
        "stable",
        "compliance_error",
        "free_arm_stable",
    ] {
        assert!(v.get(key).is_some(), "missing key {key}");
    }
    assert_eq!(v["method"], "paper");
    assert_eq!(v["dof"], 8);
    assert_eq!(v["points"], serde_json::json!(["contact"]));
    let active = json(&[
        "solve",
        "robots/scenarios/planar8_two_point.toml",
        "--method",
        "active-stiffness",
        "--json",
    ]);
    assert_eq!(active["bounded"], false);
    assert!(active["true_compliance"].is_null() && active["compliance_error"].is_null());
}

#[test]
fn dynamics_json_has_the_design_keys() {
    let v = json(&[
        "dynamics",
        "robots/planar3.urdf",
        "--base",
        "base_link",
        "--tip",
        "link3",
        "--q=0.1,0.2,0.3",
        "--v=0,0,0",
        "--gravity=0,-9.81,0",
        "--json",
    ]);
    let m = v["mass_matrix"].as_array().unwrap();
    assert_eq!(m.len(), 3);
    assert!(
        (m[0][1].as_f64().unwrap() - m[1][0].as_f64().unwrap()).abs() < 1e-12,
        "symmetric"
    );
    assert_eq!(v["bias"].as_array().unwrap().len(), 3);
    // At rest with no torque the arm falls: joint 1 accelerates.
    assert!(v["acceleration"][0].as_f64().unwrap().abs() > 1e-3);
}

#[test]
fn errors_exit_nonzero_and_name_the_culprit() {
    let out = run(&[
        "kinematics",
        "robots/planar3.urdf",
        "--base",
        "base_link",
        "--tip",
        "link9",
        "--q=0,0,0",
    ]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("planar3.urdf") && err.contains("link9"),
        "{err}"
    );
    let out = run(&[
        "kinematics",
        "robots/planar3.urdf",
        "--base",
        "base_link",
        "--tip",
        "link3",
        "--q=0,0",
    ]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("expected size 3"));
    let out = run(&[
        "solve",
        "robots/scenarios/planar8_contact.toml",
        "--method",
        "magic",
    ]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("magic"));
    let out = run(&["solve", "robots/scenarios/nowhere.toml"]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("nowhere.toml"));
}

#[test]
fn inspect_prints_the_tree_chains_and_warnings() {
    let out = run(&["inspect", "robots/tree_mimic.urdf"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("mimics"), "{text}");
    assert!(text.contains("warnings: none"), "{text}");
    insta::assert_snapshot!("inspect_tree_mimic", text);
    // A loadable but suspicious URDF: its warnings are printed, naming the element.
    let dir = std::env::temp_dir().join(format!("multipoint-inspect-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let urdf = dir.join("odd.urdf");
    std::fs::write(
        &urdf,
        r#"<robot name="odd"><link name="a"/><link name="b"/>
           <joint name="j" type="revolute"><parent link="a"/><child link="b"/>
           <limit lower="1" upper="-1" effort="1" velocity="1"/></joint></robot>"#,
    )
    .unwrap();
    let out = run(&["inspect", urdf.to_str().unwrap()]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(
        text.contains("warning:")
            && text.contains("joint 'j'")
            && text.contains("lower 1 > upper -1"),
        "{text}"
    );
    assert!(
        text.contains("link 'b'") && text.contains("no mass"),
        "{text}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// A 100 000-link chain printed to depth 100 000: the indentation stops at 32 levels and
/// deeper lines carry their depth (the width used to grow with the depth and overflowed
/// the formatter: "Formatting argument out of range").
#[test]
fn inspect_prints_a_hundred_thousand_link_chain() {
    const N: usize = 100_000;
    const MAX_INDENT: usize = 32; // crates/cli/src/inspect.rs MAX_INDENT_DEPTH
    let mut text = String::from("<robot name=\"long\">\n<link name=\"l0\"/>\n");
    for i in 1..=N {
        text.push_str(&format!(
            "<link name=\"l{i}\"><inertial><mass value=\"1\"/><inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"1\"/></inertial></link>\n\
             <joint name=\"j{i}\" type=\"continuous\"><parent link=\"l{}\"/><child link=\"l{i}\"/><origin xyz=\"0.01 0 0\"/></joint>\n",
            i - 1
        ));
    }
    text.push_str("</robot>\n");
    let dir = std::env::temp_dir().join(format!("multipoint-inspect-deep-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let urdf = dir.join("long.urdf");
    std::fs::write(&urdf, text).unwrap();
    let out = run(&["inspect", urdf.to_str().unwrap()]);
    std::fs::remove_dir_all(&dir).ok();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    let stdout = String::from_utf8(out.stdout).unwrap();
    let tree: Vec<&str> = stdout
        .lines()
        .skip_while(|l| *l != "tree:")
        .skip(1)
        .take_while(|l| !l.is_empty())
        .collect();
    assert_eq!(tree.len(), N + 1, "one tree line per link");
    for (depth, line) in tree.iter().enumerate() {
        let indent = line.len() - line.trim_start().len();
        assert_eq!(indent, 2 * depth.min(MAX_INDENT) + 2, "{line}");
        let marker = format!("[depth {depth}] l{depth} ");
        let shown = line.trim_start();
        if depth > MAX_INDENT {
            assert!(shown.starts_with(&marker), "{line}");
        } else {
            assert!(shown.starts_with(&format!("l{depth}")), "{line}");
        }
    }
    assert!(
        stdout.contains(&format!("l0 -> l{N}: {N} joints")),
        "the one chain lists every joint"
    );
}

#[test]
fn simulate_writes_trace_summary_and_plots() {
    let dir = std::env::temp_dir().join(format!("multipoint-cli-test-{}", std::process::id()));
    let out = run(&[
        "simulate",
        "robots/scenarios/planar3_overdetermined.toml",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["points"].as_array().unwrap().len(), 2);
    assert_eq!(summary["points"][1]["name"], "contact");
    assert_eq!(
        summary["points"][1]["final_displacement"]
            .as_array()
            .unwrap()
            .len(),
        3
    );
    assert_eq!(summary["collided"], false);
    // Added in issue 10: whether the run settled, against which time constant.
    assert_eq!(summary["settled"], true);
    assert!(summary["time_constant"].as_f64().unwrap() > 0.0);
    assert_eq!(summary["duration"], 1.0);
    for key in [
        "settling",
        "peak_contact_force",
        "peak_penetration",
        "contact",
    ] {
        assert!(summary.get(key).is_some(), "missing key {key}");
    }
    assert!(
        String::from_utf8_lossy(&out.stdout).contains("settled: yes"),
        "the CLI says whether the run settled"
    );
    let csv = std::fs::read_to_string(dir.join("trace.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    assert!(header.starts_with("t,q_joint1"), "{header}");
    assert!(csv.lines().count() > 100);
    for svg in ["configuration.svg", "response.svg"] {
        let text = std::fs::read_to_string(dir.join(svg)).unwrap();
        assert!(
            text.starts_with("<svg") && text.contains("polyline"),
            "{svg}"
        );
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// `[simulation] object_removed` through `multipoint simulate`: planar8_contact with the
/// object away over [0.1, 0.2) s; `summary.json`'s `command.contact_changes` says the
/// controller (told the contact) saw it lost at the first sample of 0.1 s and made again
/// at the first of 0.2 s (samples every dt = 1e-4 s).
#[test]
fn simulate_reports_when_the_object_was_removed() {
    let shipped =
        std::fs::read_to_string(root().join("robots/scenarios/planar8_contact.toml")).unwrap();
    let urdf = root().join("robots/planar8.urdf");
    let text = shipped
        .replace(
            "urdf = \"../planar8.urdf\"",
            &format!("urdf = {:?}", urdf.to_str().unwrap()),
        )
        .replace("duration = 2.0", "duration = 0.3")
        .replace(
            "[simulation]\n",
            "[simulation]\nobject_removed = [{ from = 0.1, until = 0.2 }]\n",
        );
    assert!(
        text.contains("object_removed") && text.contains("duration = 0.3"),
        "test setup"
    );
    let dir = std::env::temp_dir().join(format!("multipoint-removed-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("planar8_removed.toml");
    std::fs::write(&path, text).unwrap();
    let out_dir = dir.join("out");
    let out = run(&[
        "simulate",
        path.to_str().unwrap(),
        "--out",
        out_dir.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out_dir.join("summary.json")).unwrap())
            .unwrap();
    let changes = summary["command"]["contact_changes"].as_array().unwrap();
    assert_eq!(changes.len(), 2, "{changes:?}");
    let (lost, made) = (&changes[0], &changes[1]);
    assert_eq!(lost["in_contact"], false);
    assert_eq!(made["in_contact"], true);
    let time = |c: &serde_json::Value| c["time"].as_f64().unwrap();
    assert!((0.1..0.1 + 1.5e-4).contains(&time(lost)), "{changes:?}");
    assert!((0.2..0.2 + 1.5e-4).contains(&time(made)), "{changes:?}");
    // 1000 samples without contact, to one sample.
    let free = summary["command"]["free"].as_u64().unwrap();
    assert!((999..=1001).contains(&free), "{free}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn step_json_is_eq_32_with_the_solved_stiffness() {
    // iiwa14_obstacle with B_j = 2 I (the shipped file's modal damping replaced by a
    // number, its URDF by an absolute path), no gravity compensation. At q = q_d eq. (32)
    // leaves only the damping term, -B_j qdot = -2 qdot; K_j is the stiffness `solve`
    // reports at the same configuration (the same solve, so to rounding).
    let shipped =
        std::fs::read_to_string(root().join("robots/scenarios/iiwa14_obstacle.toml")).unwrap();
    let urdf = root().join("robots/iiwa14.urdf");
    let text = shipped
        .replace(
            "urdf = \"../iiwa14.urdf\"",
            &format!("urdf = {:?}", urdf.to_str().unwrap()),
        )
        .replace("damping = \"modal\"", "damping = 2.0");
    assert!(
        text.contains("damping = 2.0") && !text.contains("../iiwa14"),
        "test setup"
    );
    let dir = std::env::temp_dir().join(format!("multipoint-step-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("iiwa14_obstacle.toml");
    std::fs::write(&path, text).unwrap();
    let scenario = path.to_str().unwrap();
    let qdot = [0.1, -0.2, 0.3, 0.0, 0.05, 0.0, -0.4];
    let qdot_arg = format!("--qdot={}", qdot.map(|v| v.to_string()).join(","));
    let v = json(&["step", scenario, &qdot_arg, "--json"]);
    let tau: Vec<f64> = serde_json::from_value(v["tau"].clone()).unwrap();
    for (t, w) in tau.iter().zip(qdot) {
        assert!((t + 2.0 * w).abs() < 1e-12, "{tau:?}");
    }
    let solve = json(&["solve", scenario, "--json"]);
    let k: Vec<Vec<f64>> = serde_json::from_value(v["joint_stiffness"].clone()).unwrap();
    let k_solve: Vec<Vec<f64>> = serde_json::from_value(solve["joint_stiffness"].clone()).unwrap();
    let scale = k_solve.iter().flatten().fold(0.0f64, |a, x| a.max(x.abs()));
    for (r, rs) in k.iter().zip(&k_solve) {
        for (x, y) in r.iter().zip(rs) {
            assert!((x - y).abs() <= 1e-12 * scale, "{x} vs {y}");
        }
    }
    assert_eq!(v["chosen_points"][0]["name"], "near_post");
    assert_eq!(
        v["chosen_points"][0]["link"],
        solve["chosen_points"][0]["link"]
    );
    assert!(v["evaluation"].is_null(), "no evaluation unless asked");

    // Off q_d, -K_j (q - q_d) adds to it; --evaluate reports the closed chain.
    let q_d = "--q-d=0,0.6,0,-1.3,0,0.9,0.01";
    let w = json(&["step", scenario, q_d, "--evaluate", "--json"]);
    let tau: Vec<f64> = serde_json::from_value(w["tau"].clone()).unwrap();
    for (i, t) in tau.iter().enumerate() {
        // q - q_d = -0.01 in joint 7 only: tau_i = 0.01 K_j[i][6].
        assert!((t - 0.01 * k[i][6]).abs() <= 1e-12 * scale, "{tau:?}");
    }
    assert_eq!(w["evaluation"]["bounded"], true);

    let bad = run(&["step", scenario, "--q=0,0", "--json"]);
    assert!(!bad.status.success());
    let err = String::from_utf8_lossy(&bad.stderr);
    assert!(
        err.contains("iiwa14_obstacle.toml") && err.contains("q"),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn statics_json_reports_the_equilibrium() {
    let v = json(&["statics", "robots/scenarios/planar8_contact.toml", "--json"]);
    for key in [
        "method",
        "gains",
        "converged",
        "joints",
        "q",
        "points",
        "iterations",
        "residual",
        "residual_tolerance",
        "conservative",
        "stable",
        "singular",
    ] {
        assert!(v.get(key).is_some(), "missing key {key}");
    }
    assert_eq!(v["converged"], true);
    assert_eq!(v["gains"], "resolved");
    // The paper's Fig. 4: one point, C* = C_o in x and y, so the object's linear spring
    // alone holds the contact and the equilibrium is exactly C* f = (+1, -5) cm.
    let d = &v["points"][0]["displacement"];
    assert!((d[0].as_f64().unwrap() - 0.01).abs() < 1e-9, "{d}");
    assert!((d[1].as_f64().unwrap() + 0.05).abs() < 1e-9, "{d}");
    // Five self-motions of the 8 joints without stiffness, along which the contact stays.
    let singular = v["singular"].as_array().unwrap();
    assert_eq!(singular.len(), 5);
    assert!(singular.iter().all(|s| s["points_determined"] == true));
}

#[test]
fn statics_without_an_equilibrium_says_so_and_exits_nonzero() {
    // exact on the two-point case: the 10 N straighten links 6-8, where exact's K_j(q)
    // jumps; no configuration balances the forces.
    let out = run(&[
        "statics",
        "robots/scenarios/planar8_two_point.toml",
        "--method",
        "exact",
    ]);
    assert!(!out.status.success());
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("NO EQUILIBRIUM FOUND"), "{stdout}");
    assert!(String::from_utf8_lossy(&out.stderr).contains("no equilibrium found"));
}

/// Paths in a scenario are relative to the file however the file was named: a scenario
/// named by a bare file name from its own directory, with a relative `package_paths` entry
/// and a URDF whose collision meshes are `package://` URIs, loads its meshes (the scene
/// needs them once there is an obstacle).
#[test]
fn a_scenario_named_relative_to_the_working_directory_finds_its_package_meshes() {
    let dir = std::env::temp_dir().join(format!("multipoint-relative-{}", std::process::id()));
    let pkg = dir.join("packages/my_robot");
    std::fs::create_dir_all(pkg.join("meshes")).unwrap();
    std::fs::copy(
        root().join("robots/meshes/finger.stl"),
        pkg.join("meshes/finger.stl"),
    )
    .unwrap();
    let urdf = std::fs::read_to_string(root().join("robots/tree_mimic.urdf"))
        .unwrap()
        .replace(
            "filename=\"meshes/finger.stl\"",
            "filename=\"package://my_robot/meshes/finger.stl\"",
        );
    assert!(urdf.contains("package://my_robot"), "test setup");
    std::fs::write(pkg.join("robot.urdf"), urdf).unwrap();
    std::fs::write(
        dir.join("case.toml"),
        "[robot]\nurdf = \"packages/my_robot/robot.urdf\"\nbase = \"base_link\"\n\
         tip = \"palm\"\npackage_paths = [\"packages\"]\n\n[task]\nspace = \"spatial\"\n\n\
         [contact]\ncompliance = [0.01, 0.01, 0.01, 0.1, 0.1, 0.1]\n\n\
         [[obstacle]]\nname = \"ball\"\nsphere = 0.05\nxyz = [0.5, 0.5, 0.5]\n",
    )
    .unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_multipoint"))
        .args(["solve", "case.toml", "--json"])
        .current_dir(&dir)
        .output()
        .expect("the binary runs");
    let _ = std::fs::remove_dir_all(&dir);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["points"], serde_json::json!(["contact"]));
}

/// A point on a link the chain carries beyond its tip (the joints in between locked) is
/// solved, and the report says which link and which joints.
#[test]
fn a_point_beyond_the_tip_is_named_in_the_warnings() {
    let text = std::fs::read_to_string(root().join("robots/scenarios/planar8_two_point.toml"))
        .unwrap()
        .replacen("tip = \"link8\"", "tip = \"link3\"", 1);
    let path = std::env::temp_dir().join(format!("multipoint-beyond-{}.toml", std::process::id()));
    // Paths in the file are relative to it: point the URDF at the shipped robot.
    let text = text.replacen(
        "urdf = \"../planar8.urdf\"",
        &format!("urdf = {:?}", root().join("robots/planar8.urdf")),
        1,
    );
    std::fs::write(&path, text).unwrap();
    let out = run(&["solve", path.to_str().unwrap(), "--json"]);
    let _ = std::fs::remove_file(&path);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let warnings: Vec<String> = v["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .map(|w| w.as_str().unwrap().to_owned())
        .collect();
    assert!(
        warnings
            .iter()
            .any(|w| w.contains("'link4_mid'") && w.contains("'link4'") && w.contains("'joint4'")),
        "{warnings:?}"
    );
}

#[test]
fn sweep_writes_samples_summary_and_heatmaps() {
    let out = std::env::temp_dir().join(format!("multipoint-sweep-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let o = run(&[
        "sweep",
        "robots/scenarios/iiwa14_obstacle.toml",
        "--grid",
        "iiwa_joint_1=-0.6:0.6:4 iiwa_joint_2=0.2:1.0:3 object_scale=1,2",
        "--threads",
        "2",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let csv = std::fs::read_to_string(out.join("samples.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    let header: Vec<&str> = lines[0].split(',').collect();
    assert_eq!(lines.len(), 1 + 24, "a header and 4 x 3 x 2 samples");
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["samples"], 24);
    assert_eq!(summary["columns"].as_array().unwrap().len(), header.len());
    // The summary counts what the CSV says.
    let count = |name: &str| {
        lines[1..]
            .iter()
            .filter(|l| l.split(',').nth(col(name)) == Some("true"))
            .count()
    };
    for key in ["realizable", "bounded", "stable"] {
        assert_eq!(summary[key].as_u64().unwrap() as usize, count(key), "{key}");
    }
    // Rows in index order, the last axis fastest: object_scale alternates.
    for (i, l) in lines[1..].iter().enumerate() {
        let cells: Vec<&str> = l.split(',').collect();
        assert_eq!(cells[col("index")], i.to_string());
        assert_eq!(
            cells[col("object_scale")],
            if i % 2 == 0 { "1" } else { "2" }
        );
    }
    for metric in ["realizable", "compliance_error", "min_eigenvalue"] {
        let svg = std::fs::read_to_string(out.join(format!("heatmap_{metric}.svg"))).unwrap();
        // 4 x 3 cells, and the colour bar's 64 steps.
        assert!(svg.matches("<rect").count() >= 12 + 64, "{metric}");
    }
    // The 3D page: one file, its scene holding the 24 samples (its drawing is checked by
    // crates/sweep/tests/page.rs and in a browser by crates/replay/run-browser-tests).
    let page = std::fs::read_to_string(out.join("sweep.html")).unwrap();
    assert!(
        page.contains("\"cloud\":{\"samples\":24,"),
        "sweep.html has the samples"
    );
    std::fs::remove_dir_all(&out).unwrap();

    // A page metric that is not one is refused before any work.
    let o = run(&[
        "sweep",
        "robots/scenarios/iiwa14_obstacle.toml",
        "--grid",
        "iiwa_joint_1=0:1:3",
        "--color",
        "rank",
        "--out",
        out.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    assert!(
        err.contains("--color: 'rank'") && err.contains("compliance_error"),
        "{err}"
    );
    assert!(!out.exists());

    // A bad grid item is named, with the joints there are.
    let o = run(&[
        "sweep",
        "robots/scenarios/iiwa14_obstacle.toml",
        "--grid",
        "iiwa_joint_9=0:1:3",
        "--out",
        out.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    assert!(
        err.contains("--grid: 'iiwa_joint_9=0:1:3'") && err.contains("iiwa_joint_1"),
        "{err}"
    );
}

#[test]
fn sweep_parquet_is_written_or_refused_by_the_feature() {
    let out = std::env::temp_dir().join(format!("multipoint-sweep-pq-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let o = run(&[
        "sweep",
        "robots/scenarios/iiwa14_obstacle.toml",
        "--grid",
        "iiwa_joint_1=-0.6:0.6:3",
        "--parquet",
        "--out",
        out.to_str().unwrap(),
    ]);
    if cfg!(feature = "parquet") {
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        // A Parquet file opens and closes with its magic number (its content is checked
        // by crates/sweep/tests/parquet.rs).
        let bytes = std::fs::read(out.join("samples.parquet")).unwrap();
        assert!(bytes.len() > 8 && bytes.starts_with(b"PAR1") && bytes.ends_with(b"PAR1"));
        std::fs::remove_dir_all(&out).unwrap();
    } else {
        // Refused before any work: no output directory, and the way to get the feature.
        assert!(!o.status.success());
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(
            err.contains("--parquet") && err.contains("--features parquet"),
            "{err}"
        );
        assert!(!out.exists());
    }
}
