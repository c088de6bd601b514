//! Issue 9: distances to real link meshes were off by millimetres, always too far.
//!
//! Cause: the crate ran parry3d 0.31's f32 GJK for hull and box parts, and its
//! `VoronoiSimplex::add_point` refuses a new support point as a duplicate when a
//! squared length (m², and for a segment simplex a squared area, m⁴) is under
//! `10 * f32::EPSILON` = 1.2e-6, whatever the scale. At robot scale (parts of 5-20 cm) a
//! point 1 mm from the last one, or a few degrees off the current segment's line, is
//! "already there"; GJK then stops with its current upper bound, millimetres above the
//! distance (e.g. a Panda link hull against a rotated box: 0.0679 m reported, 0.0627 m
//! true).
//!
//! Fix: the crate's own f64 GJK (`src/gjk.rs`), which stops on a certified gap between
//! its upper bound (a real pair of points) and its lower bound (a separating plane), and
//! EPA for overlaps. These tests compare it with references that share no code with it:
//! for polytopes apart, the minimum over every vertex-triangle and edge-edge pair of the
//! two surfaces (brute force, exact for convex polytopes); for polytopes overlapping, the
//! separating-axis minimum over every face normal and edge-edge cross product (exact
//! penetration depth of convex polytopes).

mod common;

use common::*;
use geometry::{Distances, Obstacle, ObstacleShape, Scene, distances};
use nalgebra::{Point3, Rotation3, Vector3};
use proptest::prelude::*;

type P = Point3<f64>;

/// Closest distance between segments, by ternary search on the first segment's
/// parameter (the distance to the second segment is convex in it): independent of the
/// crate's closed form; 100 rounds shrink the interval by (2/3)^100 ~ 2e-18.
fn segment_segment(a0: &P, a1: &P, b0: &P, b1: &P) -> f64 {
    let to_b = |x: &P| {
        let d = b1 - b0;
        let t = ((x - b0).dot(&d) / d.norm_squared()).clamp(0.0, 1.0);
        (x - (b0 + d * t)).norm()
    };
    let at = |s: f64| to_b(&(a0 + (a1 - a0) * s));
    let (mut lo, mut hi) = (0.0, 1.0);
    for _ in 0..100 {
        let (m1, m2) = (lo + (hi - lo) / 3.0, hi - (hi - lo) / 3.0);
        if at(m1) <= at(m2) {
            hi = m2;
        } else {
            lo = m1;
        }
    }
    at(0.5 * (lo + hi)).min(at(0.0)).min(at(1.0))
}

/// Distance between two disjoint triangle surfaces (convex polytopes apart): the
/// minimum over vertex-triangle and edge-edge pairs.
fn surfaces_apart(a: &[[P; 3]], b: &[[P; 3]]) -> f64 {
    let mut best = f64::INFINITY;
    for (x, y) in [(a, b), (b, a)] {
        for t in x {
            for s in y {
                for p in s {
                    best = best.min((closest_on_triangle(p, &t[0], &t[1], &t[2]) - p).norm());
                }
            }
        }
    }
    for t in a {
        for s in b {
            for i in 0..3 {
                for j in 0..3 {
                    let d = segment_segment(&t[i], &t[(i + 1) % 3], &s[j], &s[(j + 1) % 3]);
                    best = best.min(d);
                }
            }
        }
    }
    best
}

/// Penetration depth of two overlapping convex polytopes by separating axes: the
/// smallest overlap of their projections over every face normal of either and every
/// cross product of an edge of one with an edge of the other.
fn sat_depth(a: &[[P; 3]], b: &[[P; 3]]) -> f64 {
    let normal = |t: &[P; 3]| (t[1] - t[0]).cross(&(t[2] - t[0])).normalize();
    let edges = |x: &[[P; 3]]| -> Vec<Vector3<f64>> {
        x.iter()
            .flat_map(|t| [t[1] - t[0], t[2] - t[1], t[0] - t[2]])
            .collect()
    };
    let mut axes: Vec<Vector3<f64>> = a.iter().chain(b).map(normal).collect();
    for ea in edges(a) {
        for eb in edges(b) {
            let c = ea.cross(&eb);
            if c.norm() > 1e-9 * ea.norm() * eb.norm() {
                axes.push(c.normalize());
            }
        }
    }
    let range = |x: &[[P; 3]], u: &Vector3<f64>| {
        x.iter()
            .flatten()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                (lo.min(u.dot(&p.coords)), hi.max(u.dot(&p.coords)))
            })
    };
    axes.iter()
        .map(|u| {
            let (a0, a1) = range(a, u);
            let (b0, b1) = range(b, u);
            (a1 - b0).min(b1 - a0)
        })
        .fold(f64::INFINITY, f64::min)
}

/// The 12 triangles of a box of full sides `size`, placed by `rotation` and `centre`.
fn box_triangles(
    size: &Vector3<f64>,
    rotation: &Rotation3<f64>,
    centre: &Vector3<f64>,
) -> Vec<[P; 3]> {
    let h = size * 0.5;
    let corner = |i: usize| {
        let s = |bit: usize| if i & bit == 0 { -1.0 } else { 1.0 };
        P::from(rotation * Vector3::new(s(1) * h.x, s(2) * h.y, s(4) * h.z) + centre)
    };
    let quads = [
        [0, 1, 3, 2],
        [4, 6, 7, 5],
        [0, 4, 5, 1],
        [2, 3, 7, 6],
        [0, 2, 6, 4],
        [1, 5, 7, 3],
    ];
    quads
        .iter()
        .flat_map(|q| {
            [
                [corner(q[0]), corner(q[1]), corner(q[2])],
                [corner(q[0]), corner(q[2]), corner(q[3])],
            ]
        })
        .collect()
}

/// The Panda link4 collision mesh (from the coal fixture, which copied it from the
/// pinned example-robot-data wheel): its vertices and triangles.
fn panda_link4() -> (Vec<P>, Vec<[u32; 3]>) {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/coal_distances.json");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let mesh = &json["meshes"]["panda_link4"];
    let vertices = mesh["vertices"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| {
            P::new(
                v[0].as_f64().unwrap(),
                v[1].as_f64().unwrap(),
                v[2].as_f64().unwrap(),
            )
        })
        .collect();
    let triangles = mesh["triangles"]
        .as_array()
        .unwrap()
        .iter()
        .map(|t| [0, 1, 2].map(|k| t[k].as_u64().unwrap() as u32))
        .collect();
    (vertices, triangles)
}

/// The issue's configuration: a Panda link hull (as a link part) a few centimetres from,
/// or into, a rotated box, at seeded poses (the link4 mesh is 0.46 mm from convex; the
/// part is its hull, which the reference builds on its own).
#[test]
fn panda_hull_against_rotated_boxes() {
    let (vertices, triangles) = panda_link4();
    let stl = write_binary_stl("issue9_link4.stl", &vertices, &triangles);
    let (robot, chain) = probe(&format!(
        r#"<collision><origin rpy="0.3 -0.5 1.1"/><geometry><mesh filename="{}"/></geometry></collision>"#,
        stl.display()
    ));
    let ht = hull_by_brute_force(&vertices);
    let hv = &vertices;
    let part_rotation = Rotation3::from_euler_angles(0.3, -0.5, 1.1);
    let size = Vector3::new(0.06, 0.12, 0.04);
    let mut rng = Lcg(99);
    let mut checked = 0;
    for _ in 0..16 {
        let rpy = Vector3::new(
            rng.uniform(-3.0, 3.0),
            rng.uniform(-1.5, 1.5),
            rng.uniform(-3.0, 3.0),
        );
        let centre = Vector3::new(
            rng.uniform(-0.2, 0.2),
            rng.uniform(-0.2, 0.2),
            rng.uniform(-0.2, 0.2),
        );
        let obstacle = Obstacle::new("box", ObstacleShape::Box { size }).at(centre, rpy);
        let scene = Scene::new(&robot, &chain, &[obstacle]).unwrap();
        let q = [0.0, 0.0, 0.0];
        let data = poses_at(&chain, &q);
        let mut out = Distances::new(&scene);
        let d = distances(&scene, data.poses(), &mut out)
            .unwrap()
            .pair(0, 0)
            .distance;
        let hull: Vec<[P; 3]> = ht
            .iter()
            .map(|t| t.map(|i| P::from(part_rotation * hv[i as usize].coords)))
            .collect();
        let boxed = box_triangles(
            &size,
            &Rotation3::from_euler_angles(rpy.x, rpy.y, rpy.z),
            &centre,
        );
        if d > 0.0 {
            let reference = surfaces_apart(&hull, &boxed);
            // Both f64: the brute force's ternary search and closed forms to ~1e-15 m,
            // the crate's GJK to its certified 1e-12 m.
            approx::assert_abs_diff_eq!(d, reference, epsilon = 1e-10);
        } else {
            approx::assert_abs_diff_eq!(-d, sat_depth(&hull, &boxed), epsilon = 1e-9);
        }
        checked += 1;
    }
    assert_eq!(checked, 16);
}

/// parry3d-f64's GJK (the f64 build of the library whose f32 build caused issue 9: its
/// duplicate tolerance is `10 f64::EPSILON` m², and it stops when its bounds are within
/// `sqrt(10 f64::EPSILON)` = 4.7e-8 of the distance, relative) on the same hull and boxes
/// as `panda_hull_against_rotated_boxes`, against the same brute-force reference as ours.
/// What it pins, case by case where they are apart: ours within 1e-10 m (its certified gap
/// is 1e-12 m), parry's within its relative stop rule (so no longer millimetres off).
/// Overlapping, `parry3d_f64::query::distance` says 0 and gives no depth (ours: EPA).
/// Speed: `examples/gjk_vs_parry.rs`, figures in the crate's README.
#[test]
fn parry_f64_gjk_on_the_issue_9_cases() {
    use parry3d_f64::math::{Pose, Rotation, Vector as PVector};
    use parry3d_f64::shape::{ConvexPolyhedron, Cuboid};
    let (vertices, triangles) = panda_link4();
    let stl = write_binary_stl("issue9_parry_link4.stl", &vertices, &triangles);
    let (robot, chain) = probe(&format!(
        r#"<collision><origin rpy="0.3 -0.5 1.1"/><geometry><mesh filename="{}"/></geometry></collision>"#,
        stl.display()
    ));
    let part_rotation = Rotation3::from_euler_angles(0.3, -0.5, 1.1);
    let hull: Vec<[P; 3]> = hull_by_brute_force(&vertices)
        .iter()
        .map(|t| t.map(|i| P::from(part_rotation * vertices[i as usize].coords)))
        .collect();
    let rotated: Vec<PVector> = vertices
        .iter()
        .map(|v| {
            let r = part_rotation * v.coords;
            PVector::new(r.x, r.y, r.z)
        })
        .collect();
    let parry_hull = ConvexPolyhedron::from_convex_hull(&rotated).unwrap();
    let size = Vector3::new(0.06, 0.12, 0.04);
    let cuboid = Cuboid::new(PVector::new(size.x / 2.0, size.y / 2.0, size.z / 2.0));
    let mut rng = Lcg(99);
    let (mut apart, mut worst_ours, mut worst_parry) = (0, 0.0f64, 0.0f64);
    for _ in 0..64 {
        let rpy = Vector3::new(
            rng.uniform(-3.0, 3.0),
            rng.uniform(-1.5, 1.5),
            rng.uniform(-3.0, 3.0),
        );
        let centre = Vector3::new(
            rng.uniform(-0.2, 0.2),
            rng.uniform(-0.2, 0.2),
            rng.uniform(-0.2, 0.2),
        );
        let obstacle = Obstacle::new("box", ObstacleShape::Box { size }).at(centre, rpy);
        let scene = Scene::new(&robot, &chain, &[obstacle]).unwrap();
        let data = poses_at(&chain, &[0.0; 3]);
        let mut out = Distances::new(&scene);
        let ours = distances(&scene, data.poses(), &mut out)
            .unwrap()
            .pair(0, 0)
            .distance;
        let rotation = Rotation3::from_euler_angles(rpy.x, rpy.y, rpy.z);
        let q = nalgebra::UnitQuaternion::from_rotation_matrix(&rotation);
        let box_pose = Pose::from_parts(
            PVector::new(centre.x, centre.y, centre.z),
            Rotation::from_xyzw(q.i, q.j, q.k, q.w),
        );
        let parry = parry3d_f64::query::distance(&Pose::IDENTITY, &parry_hull, &box_pose, &cuboid)
            .unwrap()
            .distance;
        if ours <= 0.0 {
            assert_eq!(parry, 0.0, "overlapping: parry's distance is 0");
            continue;
        }
        let reference = surfaces_apart(&hull, &box_triangles(&size, &rotation, &centre));
        let (e_ours, e_parry) = ((ours - reference).abs(), (parry - reference).abs());
        assert!(e_ours <= 1e-10, "ours {ours} vs {reference}");
        // parry's stop rule, plus the reference's own 1e-15-level error.
        assert!(
            e_parry <= 4.7e-8 * reference + 1e-12,
            "parry {parry} vs {reference}"
        );
        worst_ours = worst_ours.max(e_ours);
        worst_parry = worst_parry.max(e_parry);
        apart += 1;
    }
    assert!(apart >= 16, "{apart} of 64 poses apart");
    eprintln!(
        "apart {apart}/64: worst error ours {worst_ours:.1e} m, parry3d-f64 {worst_parry:.1e} m"
    );
}

/// The faces of the convex hull of `points`, independent of the crate's hull (parry3d-
/// f64's quickhull): every triple of points whose plane has all points on one side
/// (coplanar quadruples give overlapping faces, harmless for distances and axes).
fn hull_by_brute_force(points: &[P]) -> Vec<[u32; 3]> {
    let n = points.len();
    let centroid = points.iter().map(|p| p.coords).sum::<Vector3<f64>>() / n as f64;
    let mut faces = Vec::new();
    for i in 0..n {
        for j in i + 1..n {
            for k in j + 1..n {
                let (a, b, c) = (points[i], points[j], points[k]);
                let normal = (b - a).cross(&(c - a));
                if normal.norm() < 1e-12 {
                    continue;
                }
                let side = |p: &P| normal.dot(&(p - a));
                let tol = 1e-12;
                let above = points.iter().filter(|p| side(p) > tol).count();
                let below = points.iter().filter(|p| side(p) < -tol).count();
                if above == 0 || below == 0 {
                    let outward = normal.dot(&(a.coords - centroid)) > 0.0;
                    faces.push(if outward { [i, j, k] } else { [i, k, j] }.map(|x| x as u32));
                }
            }
        }
    }
    faces
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    /// Box link part against box obstacle at random poses: apart, the brute-force
    /// surface distance; overlapping, the separating-axis depth.
    #[test]
    fn box_against_box_at_random_poses(
        part_rpy in prop::array::uniform3(-3.1f64..3.1),
        obstacle_rpy in prop::array::uniform3(-3.1f64..3.1),
        offset in prop::array::uniform3(-0.25f64..0.25),
    ) {
        let part_size = Vector3::new(0.1, 0.04, 0.07);
        let (robot, chain) = probe(&format!(
            r#"<collision><origin rpy="{} {} {}"/><geometry><box size="{} {} {}"/></geometry></collision>"#,
            part_rpy[0], part_rpy[1], part_rpy[2], part_size.x, part_size.y, part_size.z
        ));
        let size = Vector3::new(0.2, 0.05, 0.12);
        let centre = Vector3::from(offset);
        let rpy = Vector3::from(obstacle_rpy);
        let scene = Scene::new(&robot, &chain, &[Obstacle::new("b", ObstacleShape::Box { size }).at(centre, rpy)]).unwrap();
        let data = poses_at(&chain, &[0.0; 3]);
        let mut out = Distances::new(&scene);
        let d = distances(&scene, data.poses(), &mut out).unwrap().pair(0, 0).distance;
        let a = box_triangles(&part_size, &Rotation3::from_euler_angles(part_rpy[0], part_rpy[1], part_rpy[2]), &Vector3::zeros());
        let b = box_triangles(&size, &Rotation3::from_euler_angles(rpy.x, rpy.y, rpy.z), &centre);
        if d > 1e-9 {
            prop_assert!((d - surfaces_apart(&a, &b)).abs() < 1e-10);
        } else if d < -1e-9 {
            prop_assert!((-d - sat_depth(&a, &b)).abs() < 1e-9);
        }
    }
}
