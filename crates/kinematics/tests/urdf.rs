//! URDF spec defaults and conventions (sources: the URDF XML specification on wiki.ros.org
//! for `<joint>`, `<link>`, `<mesh>`), line numbers, and mesh URI resolution through
//! `LoadOptions::package_paths` and relative paths.

mod common;

use std::path::{Path, PathBuf};

use approx::assert_relative_eq;
use kinematics::{JointKind, LoadOptions, Robot, Shape};
use nalgebra::{Matrix3, Vector3};

fn load(text: &str) -> Robot {
    Robot::from_urdf_str(text, &LoadOptions::default()).unwrap()
}

#[test]
fn joint_defaults_axis_x_origin_identity_axis_normalised() {
    let robot = load(
        r#"<robot name="r">
  <link name="a"/><link name="b"/><link name="c"/>
  <joint name="bare" type="continuous"><parent link="a"/><child link="b"/></joint>
  <joint name="scaled" type="prismatic"><parent link="b"/><child link="c"/>
    <axis xyz="0 3 4"/><limit lower="0" upper="1" effort="1" velocity="1"/></joint>
</robot>"#,
    );
    let bare = &robot.joints[robot.joint_id("bare").unwrap().0];
    assert_eq!(bare.kind, JointKind::Continuous);
    // Spec: "If not specified, the axis defaults to (1,0,0)"; origin defaults to identity.
    assert_relative_eq!(bare.axis.into_inner(), Vector3::x(), epsilon = 0.0);
    assert_relative_eq!(
        bare.origin.to_homogeneous(),
        nalgebra::Matrix4::identity(),
        epsilon = 0.0
    );
    assert!(bare.limit.is_none() && bare.mimic.is_none());
    let scaled = &robot.joints[1];
    assert_relative_eq!(
        scaled.axis.into_inner(),
        Vector3::new(0.0, 0.6, 0.8),
        epsilon = 1e-15
    );
    // Lines of the elements, 1-based.
    assert_eq!(bare.line, 3);
    assert_eq!(scaled.line, 4);
    assert_eq!(robot.links[0].line, 2);
    assert_eq!(robot.root, robot.link_id("a").unwrap());
    assert_eq!(
        robot.links[1].child_joints,
        [robot.joint_id("scaled").unwrap()]
    );
}

#[test]
fn origin_rpy_is_fixed_axis_roll_pitch_yaw() {
    // Spec: rpy are roll, pitch, yaw about the fixed x, y, z axes: R = Rz(y) Ry(p) Rx(r).
    let robot = load(
        r#"<robot name="r"><link name="a"/><link name="b"/>
  <joint name="j" type="fixed"><parent link="a"/><child link="b"/>
    <origin xyz="1 2 3" rpy="1.5707963267948966 0 1.5707963267948966"/></joint></robot>"#,
    );
    let o = robot.joints[0].origin;
    assert_relative_eq!(
        o.translation.vector,
        Vector3::new(1.0, 2.0, 3.0),
        epsilon = 0.0
    );
    // Rx(pi/2) takes y to z, then Rz(pi/2) leaves z: y -> z. x -> x -> y. z -> -y -> x.
    let r = o.rotation.to_rotation_matrix();
    assert_relative_eq!(r * Vector3::y(), Vector3::z(), epsilon = 1e-15);
    assert_relative_eq!(r * Vector3::x(), Vector3::y(), epsilon = 1e-15);
    assert_relative_eq!(r * Vector3::z(), Vector3::x(), epsilon = 1e-15);
}

#[test]
fn inertial_origin_rotates_the_tensor() {
    // Spec: the inertia is given in the <inertial> origin's frame; in link axes it is
    // R I R^T. Rz(pi/2) swaps the x and y moments.
    let robot = load(
        r#"<robot name="r"><link name="a"><inertial><origin xyz="0.1 0.2 0.3" rpy="0 0 1.5707963267948966"/>
  <mass value="2.5"/><inertia ixx="1" ixy="0" ixz="0" iyy="2" iyz="0" izz="3"/></inertial></link></robot>"#,
    );
    let i = robot.links[0].inertial.unwrap();
    assert_relative_eq!(i.mass, 2.5, epsilon = 0.0);
    assert_relative_eq!(i.com, Vector3::new(0.1, 0.2, 0.3), epsilon = 0.0);
    assert_relative_eq!(
        i.inertia,
        Matrix3::from_diagonal(&Vector3::new(2.0, 1.0, 3.0)),
        epsilon = 1e-15
    );
    assert!(robot.warnings.is_empty(), "{:?}", robot.warnings);
    assert_relative_eq!(robot.total_mass(), 2.5, epsilon = 0.0);
}

#[test]
fn shapes_and_mesh_scale() {
    let robot = load(
        r#"<robot name="r"><link name="a">
  <collision name="c1"><origin xyz="0 0 0.5"/><geometry><box size="1 2 3"/></geometry></collision>
  <collision><geometry><cylinder radius="0.1" length="0.4"/></geometry></collision>
  <collision><geometry><sphere radius="0.2"/></geometry></collision>
  <visual><geometry><mesh filename="m.stl" scale="0.001"/></geometry></visual>
  <visual><geometry><mesh filename="m.stl" scale="1 2 3"/></geometry></visual>
  <visual><geometry><mesh filename="m.stl"/></geometry></visual>
</link></robot>"#,
    );
    let l = &robot.links[0];
    assert_eq!(l.collisions.len(), 3);
    assert_eq!(l.collisions[0].name.as_deref(), Some("c1"));
    assert_relative_eq!(
        l.collisions[0].origin.translation.vector,
        Vector3::new(0.0, 0.0, 0.5),
        epsilon = 0.0
    );
    assert!(
        matches!(l.collisions[0].shape, Shape::Box { size } if size == Vector3::new(1.0, 2.0, 3.0))
    );
    assert!(
        matches!(l.collisions[1].shape, Shape::Cylinder { radius, length } if radius == 0.1 && length == 0.4)
    );
    assert!(matches!(l.collisions[2].shape, Shape::Sphere { radius } if radius == 0.2));
    let scales: Vec<Vector3<f64>> = l
        .visuals
        .iter()
        .map(|v| match &v.shape {
            Shape::Mesh { scale, .. } => *scale,
            other => panic!("{other:?}"),
        })
        .collect();
    // Spec: a single scale value applies to all three axes; absent means 1.
    assert_eq!(
        scales,
        [
            Vector3::repeat(0.001),
            Vector3::new(1.0, 2.0, 3.0),
            Vector3::repeat(1.0)
        ]
    );
}

/// A fresh directory under the system temp dir for this test.
fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!(
        "multipoint-kinematics-{}-{name}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn touch(path: &Path) {
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    std::fs::write(path, b"solid x\nendsolid x\n").unwrap();
}

fn mesh_paths(robot: &Robot) -> Vec<Option<PathBuf>> {
    robot.links[0]
        .visuals
        .iter()
        .map(|v| match &v.shape {
            Shape::Mesh { source, .. } => source.path.clone(),
            other => panic!("{other:?}"),
        })
        .collect()
}

fn mesh_urdf(uris: &[&str]) -> String {
    let visuals: String = uris
        .iter()
        .map(|u| format!(r#"<visual><geometry><mesh filename="{u}"/></geometry></visual>"#))
        .collect();
    format!(r#"<robot name="r"><link name="a">{visuals}</link></robot>"#)
}

#[test]
fn package_uris_resolve_through_package_paths() {
    let root = temp_dir("pkg");
    touch(&root.join("share/my_pkg/meshes/a.stl"));
    touch(&root.join("other/b.stl"));
    let text = mesh_urdf(&[
        "package://my_pkg/meshes/a.stl",
        "package://other/b.stl",
        "package://missing/c.stl",
    ]);
    // ROOT/NAME/... for `share`, and ROOT/... for a root that is itself named `other`.
    let options = LoadOptions {
        package_paths: vec![root.join("nowhere"), root.join("share"), root.join("other")],
        ..LoadOptions::default()
    };
    let robot = Robot::from_urdf_str(&text, &options).unwrap();
    assert_eq!(
        mesh_paths(&robot),
        [
            Some(root.join("share/my_pkg/meshes/a.stl")),
            Some(root.join("other/b.stl")),
            None
        ]
    );
    // The unresolved one warns, naming the link and the URI.
    assert_eq!(robot.warnings.len(), 1, "{:?}", robot.warnings);
    let w = robot.warnings[0].to_string();
    assert!(
        w.contains("link 'a'") && w.contains("package://missing/c.stl"),
        "{w}"
    );
    // Without package paths nothing resolves.
    let robot = Robot::from_urdf_str(&text, &LoadOptions::default()).unwrap();
    assert_eq!(mesh_paths(&robot), [None, None, None]);
    std::fs::remove_dir_all(&root).unwrap();
}

#[test]
fn relative_uris_and_package_paths_resolve_against_the_file() {
    let root = temp_dir("rel");
    touch(&root.join("robot/meshes/a.stl"));
    touch(&root.join("robot/pkgs/p/b.stl"));
    let text = mesh_urdf(&["meshes/a.stl", "package://p/b.stl"]);
    let file = root.join("robot/r.urdf");
    std::fs::write(&file, &text).unwrap();
    // A relative package path is taken relative to the URDF's directory.
    let options = LoadOptions {
        package_paths: vec![PathBuf::from("pkgs")],
        ..LoadOptions::default()
    };
    let robot = Robot::from_urdf_file(&file, &options).unwrap();
    assert_eq!(
        mesh_paths(&robot),
        [
            Some(root.join("robot/meshes/a.stl")),
            Some(root.join("robot/pkgs/p/b.stl"))
        ]
    );
    assert!(robot.warnings.is_empty(), "{:?}", robot.warnings);
    assert_eq!(robot.source, file.display().to_string());
    // From a string, `base_dir` plays the file's directory.
    let options = LoadOptions {
        base_dir: Some(root.join("robot")),
        ..options
    };
    let robot = Robot::from_urdf_str(&text, &options).unwrap();
    assert_eq!(mesh_paths(&robot)[0], Some(root.join("robot/meshes/a.stl")));
    assert_eq!(robot.source, "<string>");
    std::fs::remove_dir_all(&root).unwrap();
}

#[test]
fn sample_robots_load_cleanly() {
    let root = common::repo_root();
    for (file, base, tip, nq) in [
        ("planar8", "base_link", "link8", 8),
        ("planar3", "base_link", "link3", 3),
        ("iiwa14", "iiwa_link_0", "iiwa_link_ee", 7),
        ("ur5", "base_link", "tool0", 6),
    ] {
        let options = LoadOptions::with_package_paths(vec![root.join("robots")]);
        let robot =
            Robot::from_urdf_file(root.join(format!("robots/{file}.urdf")), &options).unwrap();
        assert!(robot.warnings.is_empty(), "{file}: {:?}", robot.warnings);
        let chain = robot.chain(base, tip).unwrap();
        assert_eq!(chain.nq(), nq, "{file}");
        assert_eq!(chain.path().first(), Some(&chain.base()));
        assert_eq!(chain.path().last(), Some(&chain.tip()));
    }
}
