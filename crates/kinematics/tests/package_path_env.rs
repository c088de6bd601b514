//! `MULTIPOINT_PACKAGE_PATH` resolution. Setting an environment variable in a test races
//! every other test of the process (and is `unsafe`, which the workspace forbids), so the
//! test re-runs its own binary as a child process with the variable set.

use std::path::PathBuf;
use std::process::Command;

use kinematics::{LoadOptions, PACKAGE_PATH_ENV, Robot, Shape};

const URDF: &str = r#"<robot name="r"><link name="a">
  <visual><geometry><mesh filename="package://env_pkg/m.stl"/></geometry></visual></link></robot>"#;

fn mesh_path(robot: &Robot) -> Option<PathBuf> {
    match &robot.links[0].visuals[0].shape {
        Shape::Mesh { source, .. } => source.path.clone(),
        other => panic!("{other:?}"),
    }
}

#[test]
fn package_path_environment_variable() {
    if let Ok(value) = std::env::var(PACKAGE_PATH_ENV) {
        // The child: the last entry of the variable holds env_pkg.
        let root = PathBuf::from(value.rsplit(':').next().unwrap());
        let with_env = LoadOptions {
            use_environment: true,
            ..LoadOptions::default()
        };
        let robot = Robot::from_urdf_str(URDF, &with_env).unwrap();
        assert_eq!(mesh_path(&robot), Some(root.join("env_pkg/m.stl")));
        assert!(robot.warnings.is_empty(), "{:?}", robot.warnings);
        // Options that do not ask for the environment ignore it.
        let robot = Robot::from_urdf_str(URDF, &LoadOptions::default()).unwrap();
        assert_eq!(mesh_path(&robot), None);
        assert_eq!(robot.warnings.len(), 1);
        return;
    }
    let root =
        std::env::temp_dir().join(format!("multipoint-kinematics-{}-env", std::process::id()));
    std::fs::create_dir_all(root.join("env_pkg")).unwrap();
    std::fs::write(root.join("env_pkg/m.stl"), b"solid x\nendsolid x\n").unwrap();
    let output = Command::new(std::env::current_exe().unwrap())
        .args([
            "--exact",
            "package_path_environment_variable",
            "--test-threads=1",
        ])
        .env(
            PACKAGE_PATH_ENV,
            format!("/nonexistent-multipoint:{}", root.display()),
        )
        .output()
        .unwrap();
    std::fs::remove_dir_all(&root).unwrap();
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(
        output.status.success() && stdout.contains("1 passed"),
        "child failed:\n{stdout}\n{}",
        String::from_utf8_lossy(&output.stderr)
    );
}
