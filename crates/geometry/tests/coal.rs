//! Every link part kind against every obstacle kind, against coal (an independent
//! implementation: `tools/coal_reference.py`, pinned versions, fixture
//! `tests/fixtures/coal_distances.json`): 150 seeded poses, 35 of them overlapping, with
//! the convex hull of a real Franka Panda collision mesh (link4, from the
//! example-robot-data wheel) as a link part and as an obstacle mesh.

mod common;

use common::*;
use geometry::{Distances, Obstacle, ObstacleShape, Scene, distances};
use nalgebra::{Point3, Vector3};
use serde_json::Value;

/// Agreement with coal \[m\]: coal stops GJK and EPA at 1e-12 (as the script sets it),
/// this crate at certified gaps of 1e-10 m (GJK, and EPA on flat shapes), plus the
/// fixture's 15 significant digits (1e-16 m here): 1e-9 leaves a factor 10.
const COAL_TOL: f64 = 1e-9;

/// Agreement when a cylinder penetrates or is penetrated \[m\]: this crate's EPA stops
/// when its faces on the curved side become slivers (round-off decides their normals),
/// with a certified gap that reached 1.1e-6 m on one fixture case (a 35 mm cylinder 16 mm
/// into a box) with an earlier GJK start; coal's EPA, at 1e-12, is the reference.
const CYLINDER_EPA_TOL: f64 = 2e-6;

fn v3(v: &Value) -> Vector3<f64> {
    Vector3::new(
        v[0].as_f64().unwrap(),
        v[1].as_f64().unwrap(),
        v[2].as_f64().unwrap(),
    )
}

struct Fixture {
    cases: Vec<Value>,
    panda_vertices: Vec<Point3<f64>>,
    panda_triangles: Vec<[u32; 3]>,
}

fn fixture() -> Fixture {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/coal_distances.json");
    let json: Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let mesh = &json["meshes"]["panda_link4"];
    let panda_vertices = mesh["vertices"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| Point3::from(v3(v)))
        .collect();
    let panda_triangles = mesh["triangles"]
        .as_array()
        .unwrap()
        .iter()
        .map(|t| {
            let t = t.as_array().unwrap();
            [0, 1, 2].map(|k| t[k].as_u64().unwrap() as u32)
        })
        .collect();
    Fixture {
        cases: json["cases"].as_array().unwrap().clone(),
        panda_vertices,
        panda_triangles,
    }
}

fn f(v: &Value, key: &str) -> f64 {
    v[key].as_f64().unwrap()
}

/// The URDF `<geometry>` of a part.
fn part_geometry(part: &Value, panda_stl: &std::path::Path) -> String {
    match part["kind"].as_str().unwrap() {
        "box" => {
            let s = v3(&part["size"]);
            format!(r#"<box size="{} {} {}"/>"#, s.x, s.y, s.z)
        }
        "sphere" => format!(r#"<sphere radius="{}"/>"#, f(part, "radius")),
        "cylinder" => format!(
            r#"<cylinder radius="{}" length="{}"/>"#,
            f(part, "radius"),
            f(part, "length")
        ),
        "capsule" => format!(
            r#"<capsule radius="{}" length="{}"/>"#,
            f(part, "radius"),
            f(part, "length")
        ),
        "mesh" => format!(r#"<mesh filename="{}"/>"#, panda_stl.display()),
        other => panic!("unknown part kind {other}"),
    }
}

fn obstacle_shape(o: &Value, fx: &Fixture) -> ObstacleShape {
    match o["kind"].as_str().unwrap() {
        "box" => ObstacleShape::Box {
            size: v3(&o["size"]),
        },
        "sphere" => ObstacleShape::Sphere {
            radius: f(o, "radius"),
        },
        "cylinder" => ObstacleShape::Cylinder {
            radius: f(o, "radius"),
            length: f(o, "length"),
        },
        "capsule" => ObstacleShape::Capsule {
            radius: f(o, "radius"),
            length: f(o, "length"),
        },
        "mesh" => match o["mesh"].as_str().unwrap() {
            "uv_sphere" => ObstacleShape::uv_sphere(0.08, 8, 16),
            "panda_link4" => ObstacleShape::Triangles {
                vertices: fx.panda_vertices.clone(),
                triangles: fx.panda_triangles.clone(),
            },
            other => panic!("unknown mesh {other}"),
        },
        other => panic!("unknown obstacle kind {other}"),
    }
}

/// Every case: the signed distance agrees with coal's to [`COAL_TOL`]; the witness
/// points are `distance` apart along the normal; overlapping cases are negative on
/// both sides.
#[test]
fn every_pair_agrees_with_coal() {
    let fx = fixture();
    let stl = write_binary_stl("panda_link4.stl", &fx.panda_vertices, &fx.panda_triangles);
    let mut worst: (f64, String) = (0.0, String::new());
    let mut worst_cylinder: (f64, String) = (0.0, String::new());
    let mut pairs = std::collections::BTreeSet::new();
    for case in &fx.cases {
        let part = &case["part"];
        let rpy = v3(&case["part_rpy"]);
        let (robot, chain) = probe(&format!(
            r#"<collision><origin rpy="{} {} {}"/><geometry>{}</geometry></collision>"#,
            rpy.x,
            rpy.y,
            rpy.z,
            part_geometry(part, &stl)
        ));
        let o = &case["obstacle"];
        let obstacle = Obstacle::new("o", obstacle_shape(o, &fx))
            .at(v3(&case["obstacle_xyz"]), v3(&case["obstacle_rpy"]));
        let scene = Scene::new(&robot, &chain, &[obstacle]).unwrap();
        let q = v3(&case["part_xyz"]);
        let data = poses_at(&chain, q.as_slice());
        let mut out = Distances::new(&scene);
        let pair = *distances(&scene, data.poses(), &mut out)
            .unwrap()
            .pair(0, 0);
        let expected = f(case, "distance");
        let what = format!("{} vs {} at {q:?}", part["kind"], o);
        pairs.insert((part["kind"].to_string(), o.to_string()));
        let diff = (pair.distance - expected).abs();
        let cylinder = part["kind"] == "cylinder" || o["kind"] == "cylinder";
        let tol = if cylinder && expected < 0.0 {
            CYLINDER_EPA_TOL
        } else {
            COAL_TOL
        };
        assert!(
            diff <= tol,
            "{what}: {} against coal's {expected}",
            pair.distance
        );
        let slot = if cylinder && expected < 0.0 {
            &mut worst_cylinder
        } else {
            &mut worst
        };
        if diff > slot.0 {
            *slot = (diff, what.clone());
        }
        let on_link = data.poses().link(pair.link) * pair.point_link;
        assert!(
            (on_link + pair.normal * pair.distance - pair.point_obstacle).norm() < 1e-9,
            "{what}: witnesses"
        );
    }
    assert_eq!(
        pairs.len(),
        5 * 6,
        "every part kind meets every obstacle kind"
    );
    println!(
        "largest difference from coal: {:e} m ({})",
        worst.0, worst.1
    );
    println!(
        "largest with a cylinder penetrating: {:e} m ({})",
        worst_cylinder.0, worst_cylinder.1
    );
}
