//! Scene building: skipped links, warnings, and the typed errors.

mod common;

use std::path::PathBuf;

use common::*;
use geometry::{Error, Obstacle, ObstacleShape, Scene};
use kinematics::{LoadOptions, Robot};
use nalgebra::{Point3, Vector3};

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("geometry-test-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn mesh_obstacle(path: PathBuf) -> Obstacle {
    Obstacle::new(
        "wall",
        ObstacleShape::Mesh {
            path,
            scale: Vector3::repeat(1.0),
        },
    )
}

/// Missing and empty mesh files are errors naming the file; a NaN pose names the obstacle.
#[test]
fn obstacle_errors_name_the_culprit() {
    let robot = robot("planar8.urdf");
    let chain = robot.chain("base_link", "link8").unwrap();
    let missing = repo().join("robots/meshes/no_such_file.stl");
    match Scene::new(&robot, &chain, &[mesh_obstacle(missing.clone())]) {
        Err(e @ Error::MeshRead { .. }) => {
            let Error::MeshRead { path, element, .. } = &e else {
                unreachable!()
            };
            assert_eq!(path, &missing);
            assert_eq!(element, "obstacle 'wall'");
            assert!(e.to_string().contains("no_such_file.stl"));
        }
        other => panic!("expected MeshRead, got {other:?}"),
    }

    // A binary STL with a header and zero triangles.
    let empty = temp_dir("empty").join("empty.stl");
    let mut bytes = vec![b' '; 80];
    bytes.extend_from_slice(&0u32.to_le_bytes());
    std::fs::write(&empty, bytes).unwrap();
    match Scene::new(&robot, &chain, &[mesh_obstacle(empty.clone())]) {
        Err(Error::EmptyMesh { path, .. }) | Err(Error::MeshRead { path, .. }) => {
            assert_eq!(path, empty)
        }
        other => panic!("expected EmptyMesh, got {other:?}"),
    }

    let mut bad = Obstacle::new("floating ball", ObstacleShape::Sphere { radius: 0.1 });
    bad.rpy.y = f64::NAN;
    match Scene::new(&robot, &chain, &[bad]) {
        Err(Error::NonFinitePose { obstacle, what }) => {
            assert_eq!(obstacle, "floating ball");
            assert_eq!(what, "rpy");
        }
        other => panic!("expected NonFinitePose, got {other:?}"),
    }

    let flat = Obstacle::new(
        "flat",
        ObstacleShape::Box {
            size: Vector3::new(0.1, 0.0, 0.1),
        },
    );
    assert!(matches!(
        Scene::new(&robot, &chain, &[flat]),
        Err(Error::InvalidSize {
            what: "box size y",
            ..
        })
    ));
}

/// Degenerate triangles are dropped with a warning naming the obstacle; the rest loads.
#[test]
fn degenerate_triangles_warn() {
    let robot = robot("planar8.urdf");
    let chain = robot.chain("base_link", "link8").unwrap();
    let vertices = vec![
        Point3::new(0.0, 0.0, 0.0),
        Point3::new(1.0, 0.0, 0.0),
        Point3::new(0.0, 1.0, 0.0),
        Point3::new(2.0, 0.0, 0.0),
    ];
    let obstacle = Obstacle::new(
        "sheet",
        ObstacleShape::Triangles {
            vertices,
            triangles: vec![[0, 1, 2], [0, 1, 3], [2, 2, 1]],
        },
    );
    let scene = Scene::new(&robot, &chain, &[obstacle]).unwrap();
    assert_eq!(scene.obstacle_triangles(0), 1);
    assert_eq!(scene.warnings().len(), 1);
    assert_eq!(scene.warnings()[0].element, "obstacle 'sheet'");
    assert!(scene.warnings()[0].message.contains("dropped 2 degenerate"));
}

/// Links without collision geometry are skipped and listed (planar8's bare base); a link
/// mesh that does not resolve, or is missing, is an error naming the link or the file.
#[test]
fn link_geometry_errors() {
    let robot = robot("planar8.urdf");
    let chain = robot.chain("base_link", "link8").unwrap();
    let scene = Scene::new(&robot, &chain, &[]).unwrap();
    assert_eq!(scene.skipped_links(), [robot.link_id("base_link").unwrap()]);
    assert_eq!(scene.links().len(), 8);

    let urdf = |mesh: &str| {
        format!(
            r#"<robot name="r"><link name="a"/><link name="b">
               <collision><geometry><mesh filename="{mesh}"/></geometry></collision></link>
               <joint name="j" type="revolute"><parent link="a"/><child link="b"/>
               <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
               </robot>"#
        )
    };
    let robot =
        Robot::from_urdf_str(&urdf("package://nowhere/m.stl"), &LoadOptions::default()).unwrap();
    let chain = robot.chain("a", "b").unwrap();
    match Scene::new(&robot, &chain, &[]) {
        Err(Error::UnresolvedMesh { link, uri }) => {
            assert_eq!(link, "b");
            assert_eq!(uri, "package://nowhere/m.stl");
        }
        other => panic!("expected UnresolvedMesh, got {other:?}"),
    }
    let missing = temp_dir("link").join("gone.stl");
    let robot = Robot::from_urdf_str(
        &urdf(&missing.display().to_string()),
        &LoadOptions::default(),
    )
    .unwrap();
    let chain = robot.chain("a", "b").unwrap();
    match Scene::new(&robot, &chain, &[]) {
        Err(Error::MeshRead { path, element, .. }) => {
            assert_eq!(path, missing);
            assert_eq!(element, "link 'b'");
        }
        other => panic!("expected MeshRead, got {other:?}"),
    }
}

/// A distances buffer made for another scene is refused.
#[test]
fn buffer_for_another_scene() {
    let robot = robot("planar8.urdf");
    let chain = robot.chain("base_link", "link8").unwrap();
    let ball = Obstacle::new("ball", ObstacleShape::Sphere { radius: 0.1 });
    let one = Scene::new(&robot, &chain, std::slice::from_ref(&ball)).unwrap();
    let two = Scene::new(&robot, &chain, &[ball.clone(), ball]).unwrap();
    let data = poses_at(&chain, &[0.0; 8]);
    let mut out = geometry::Distances::new(&one);
    assert!(matches!(
        geometry::distances(&two, data.poses(), &mut out),
        Err(Error::Dimension {
            expected: 16,
            got: 8,
            ..
        })
    ));
}
