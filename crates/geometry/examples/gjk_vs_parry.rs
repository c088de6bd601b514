//! The crate's GJK against parry3d-f64's on the issue-9 case (the Panda link4 hull against
//! a 0.06 x 0.12 x 0.04 m box at seeded poses where they are apart; accuracy in
//! `tests/issue_9_far_side_distances.rs`, `parry_f64_gjk_on_the_issue_9_cases`), timed in
//! one run:
//!
//!     cargo run --profile bench -p multipoint-geometry --example gjk_vs_parry
//!
//! prints the median over 15 repeats of the mean ns per query over the apart poses, for
//! `geometry::distances` (one link part, one obstacle: the pair's GJK plus the scene's
//! bookkeeping) and for `parry3d_f64::query::distance` (`ConvexPolyhedron` against
//! `Cuboid`: its GJK plus its shape dispatch).

use std::hint::black_box;
use std::time::Instant;

use geometry::{Distances, Obstacle, ObstacleShape, Scene, distances};
use kinematics::{Data, LoadOptions, Robot, fk};
use nalgebra::{Point3, Rotation3, UnitQuaternion, Vector3};
use parry3d_f64::math::{Pose, Rotation, Vector as PVector};
use parry3d_f64::shape::{ConvexPolyhedron, Cuboid};

fn main() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let json: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(root.join("tests/fixtures/coal_distances.json")).unwrap(),
    )
    .unwrap();
    let mesh = &json["meshes"]["panda_link4"];
    let number = |v: &serde_json::Value, k: usize| v[k].as_f64().unwrap();
    let vertices: Vec<Point3<f64>> = mesh["vertices"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| Point3::new(number(v, 0), number(v, 1), number(v, 2)))
        .collect();
    let triangles: Vec<[u32; 3]> = mesh["triangles"]
        .as_array()
        .unwrap()
        .iter()
        .map(|t| [0, 1, 2].map(|k| t[k].as_u64().unwrap() as u32))
        .collect();
    // The mesh as a binary STL (its vertices are f32 values), carried by a free link.
    let stl = std::env::temp_dir().join(format!("gjk_vs_parry_{}.stl", std::process::id()));
    let mut bytes = vec![0u8; 80];
    bytes.extend_from_slice(&(triangles.len() as u32).to_le_bytes());
    for t in &triangles {
        bytes.extend_from_slice(&[0u8; 12]);
        for &i in t {
            for x in vertices[i as usize].iter() {
                bytes.extend_from_slice(&(*x as f32).to_le_bytes());
            }
        }
        bytes.extend_from_slice(&[0u8; 2]);
    }
    std::fs::write(&stl, bytes).unwrap();
    let urdf = format!(
        r#"<robot name="probe"><link name="base_link"/><link name="probe"><collision>
          <origin rpy="0.3 -0.5 1.1"/><geometry><mesh filename="{}"/></geometry></collision></link>
          <joint name="j" type="prismatic"><parent link="base_link"/><child link="probe"/>
          <axis xyz="1 0 0"/><limit lower="-5" upper="5" effort="1" velocity="1"/></joint></robot>"#,
        stl.display()
    );
    let robot = Robot::from_urdf_str(&urdf, &LoadOptions::default()).unwrap();
    let chain = robot.chain("base_link", "probe").unwrap();
    let mut data = Data::new(&chain);
    fk(&chain, &mut data, &[0.0]).unwrap();

    let part_rotation = Rotation3::from_euler_angles(0.3, -0.5, 1.1);
    let rotated: Vec<PVector> = vertices
        .iter()
        .map(|v| {
            let r = part_rotation * v.coords;
            PVector::new(r.x, r.y, r.z)
        })
        .collect();
    let hull = ConvexPolyhedron::from_convex_hull(&rotated).unwrap();
    let size = Vector3::new(0.06, 0.12, 0.04);
    let cuboid = Cuboid::new(PVector::new(size.x / 2.0, size.y / 2.0, size.z / 2.0));

    // Seeded poses (Knuth's MMIX generator), the apart ones kept.
    let mut state = 99u64;
    let mut uniform = |lo: f64, hi: f64| {
        state = state
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        lo + (hi - lo) * ((state >> 11) as f64 / (1u64 << 53) as f64)
    };
    let mut cases = Vec::new();
    for _ in 0..64 {
        let rpy = Vector3::new(uniform(-3.0, 3.0), uniform(-1.5, 1.5), uniform(-3.0, 3.0));
        let centre = Vector3::new(uniform(-0.2, 0.2), uniform(-0.2, 0.2), uniform(-0.2, 0.2));
        let obstacle = Obstacle::new("box", ObstacleShape::Box { size }).at(centre, rpy);
        let scene = Scene::new(&robot, &chain, &[obstacle]).unwrap();
        let out = Distances::new(&scene);
        let q = UnitQuaternion::from_euler_angles(rpy.x, rpy.y, rpy.z);
        let pose = Pose::from_parts(
            PVector::new(centre.x, centre.y, centre.z),
            Rotation::from_xyzw(q.i, q.j, q.k, q.w),
        );
        cases.push((scene, out, pose));
    }
    cases.retain_mut(|(scene, out, _)| {
        distances(scene, data.poses(), out)
            .unwrap()
            .pair(0, 0)
            .distance
            > 0.0
    });
    let n = cases.len();
    let (mut ours, mut parry) = (Vec::new(), Vec::new());
    for _ in 0..15 {
        let start = Instant::now();
        for _ in 0..200 {
            for (scene, out, _) in cases.iter_mut() {
                black_box(
                    distances(scene, data.poses(), out)
                        .unwrap()
                        .pair(0, 0)
                        .distance,
                );
            }
        }
        ours.push(start.elapsed().as_secs_f64() * 1e9 / (200 * n) as f64);
        let start = Instant::now();
        for _ in 0..200 {
            for (_, _, pose) in &cases {
                let d = parry3d_f64::query::distance(&Pose::IDENTITY, &hull, pose, &cuboid);
                black_box(d.unwrap().distance);
            }
        }
        parry.push(start.elapsed().as_secs_f64() * 1e9 / (200 * n) as f64);
    }
    for v in [&mut ours, &mut parry] {
        v.sort_by(f64::total_cmp);
    }
    println!(
        "{n} apart poses: ours {:.0} ns, parry3d-f64 {:.0} ns per query (parry / ours {:.2})",
        ours[7],
        parry[7],
        parry[7] / ours[7]
    );
    let _ = std::fs::remove_file(stl);
}
