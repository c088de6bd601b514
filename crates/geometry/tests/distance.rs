//! Distances, witness points and normals against closed forms and a brute-force search.

mod common;

use approx::assert_abs_diff_eq;
use common::*;
use geometry::{Distances, Obstacle, ObstacleShape, PairDistance, Scene, distances};
use kinematics::{Chain, Robot};
use nalgebra::{Point3, Vector3};

/// f32 queries: distances and points agree with f64 closed forms to this [m] (parry's
/// f32 GJK, see `geometry::distances`).
const TOL: f64 = 2e-5;

/// Relative tolerance of f32 GJK distances [-]: parry stops GJK when its bounds agree to
/// sqrt(10 f32::EPSILON) ~ 1.1e-3 relative. Reached for nearly parallel faces: a planar8
/// box link 0.006 rad off parallel to the pillar box gave 0.365320 against the exact
/// 0.364982 (planar polygon distance); see `geometry::distances`.
const REL: f64 = 1.2e-3;

/// Witness points on curved surfaces (capsules, cylinders): a distance error e moves the
/// point by about sqrt(2 r e) along the surface, 2.5e-4 m for r = 0.03 m, e = 1e-6 m.
const CURVED_POINT_TOL: f64 = 5e-4;

fn one_pair(robot: &Robot, chain: &Chain, obstacle: Obstacle, q: &[f64]) -> PairDistance {
    let scene = Scene::new(robot, chain, &[obstacle]).unwrap();
    let data = poses_at(chain, q);
    let mut out = Distances::new(&scene);
    *distances(&scene, data.poses(), &mut out)
        .unwrap()
        .pair(0, 0)
}

fn unit_box(centre: [f64; 3], size: f64) -> Obstacle {
    Obstacle::new(
        "box",
        ObstacleShape::Box {
            size: Vector3::repeat(size),
        },
    )
    .at(Vector3::from(centre), Vector3::zeros())
}

/// Sphere link of radius r against an axis-aligned box: distance = |c - clamp(c)| - r,
/// witness on the sphere along that line, normal toward the box (closed form), for
/// face, edge and corner regions and for penetration (centre outside the box, sphere
/// overlapping: distance = gap - r < 0).
#[test]
fn sphere_link_box_obstacle() {
    let r = 0.05;
    let (robot, chain) = probe(&format!(
        r#"<collision><geometry><sphere radius="{r}"/></geometry></collision>"#
    ));
    let centre = Point3::new(0.4, -0.1, 0.2);
    let half = Vector3::repeat(0.1);
    for q in [
        [0.7, -0.1, 0.2],   // face region
        [0.65, 0.15, 0.2],  // edge region
        [0.6, 0.1, 0.45],   // corner region
        [0.53, -0.12, 0.2], // penetrating by 0.02
    ] {
        let pair = one_pair(&robot, &chain, unit_box([0.4, -0.1, 0.2], 0.2), &q);
        let c = Point3::from(q);
        let on_box = clamp_to_box(&c, &centre, &half);
        let gap = (on_box - c).norm();
        let n = (on_box - c) / gap;
        assert_abs_diff_eq!(pair.distance, gap - r, epsilon = TOL);
        assert_abs_diff_eq!(pair.normal, n, epsilon = 1e-4);
        assert_abs_diff_eq!(pair.point_obstacle, on_box, epsilon = TOL);
        // The link frame is the probe frame, translated by q: the witness is r along n.
        assert_abs_diff_eq!(pair.point_link.coords, n * r, epsilon = TOL);
    }
    let deep = one_pair(
        &robot,
        &chain,
        unit_box([0.4, -0.1, 0.2], 0.2),
        &[0.53, -0.12, 0.2],
    );
    assert!(deep.distance < 0.0);
}

/// A capsule link (axis z, radius r, cylinder length L) tilted by pitch theta above the
/// top face of a large box: distance = h - (L/2) cos(theta) - r (its lower end sphere is
/// lowest), witness on the link at the lower end cap, normal -z (closed form).
#[test]
fn capsule_link_above_box() {
    let (r, l, theta) = (0.03, 0.2, 0.4_f64);
    let (robot, chain) = probe(&format!(
        r#"<collision><origin rpy="0 {theta} 0"/>
           <geometry><capsule radius="{r}" length="{l}"/></geometry></collision>"#
    ));
    // Box top face at z = 0, 2 m wide: the capsule's shadow lies well inside it.
    let floor = unit_box([0.0, 0.0, -1.0], 2.0);
    for h in [0.3, 0.15] {
        let pair = one_pair(&robot, &chain, floor.clone(), &[0.1, 0.05, h]);
        assert_abs_diff_eq!(pair.distance, h - 0.5 * l * theta.cos() - r, epsilon = TOL);
        assert_abs_diff_eq!(pair.normal, -Vector3::z(), epsilon = 1e-4);
        // Lower end: -(L/2) (sin theta, 0, cos theta) in the probe frame, then r down.
        let expected = Vector3::new(-0.5 * l * theta.sin(), 0.0, -0.5 * l * theta.cos() - r);
        assert_abs_diff_eq!(pair.point_link.coords, expected, epsilon = CURVED_POINT_TOL);
        assert_abs_diff_eq!(pair.point_obstacle.z, 0.0, epsilon = TOL);
    }
    // Lowered through the face: negative, with the same closed form.
    let pair = one_pair(&robot, &chain, floor, &[0.1, 0.05, 0.1]);
    assert_abs_diff_eq!(
        pair.distance,
        0.1 - 0.5 * l * theta.cos() - r,
        epsilon = TOL
    );
    assert!(pair.distance < 0.0);
}

/// Whether two convex quadrilaterals in the XY plane overlap: no edge normal of either
/// separates them (separating axis theorem).
fn polygons_overlap(a: &[Point3<f64>; 4], b: &[Point3<f64>; 4]) -> bool {
    let separated_by = |poly: &[Point3<f64>; 4]| {
        (0..4).any(|k| {
            let e = poly[(k + 1) % 4] - poly[k];
            let n = Vector3::new(-e.y, e.x, 0.0);
            let range = |p: &[Point3<f64>; 4]| {
                let d: Vec<f64> = p.iter().map(|v| n.dot(&v.coords)).collect();
                (
                    d.iter().copied().fold(f64::INFINITY, f64::min),
                    d.iter().copied().fold(f64::NEG_INFINITY, f64::max),
                )
            };
            let (a0, a1) = range(a);
            let (b0, b1) = range(b);
            a1 < b0 || b1 < a0
        })
    };
    !separated_by(a) && !separated_by(b)
}

/// 2-D distance between disjoint convex polygons (vertex-to-edge minimum both ways), for
/// box prisms that overlap in z so the 3-D distance is the planar one.
fn polygon_distance(a: &[Point3<f64>; 4], b: &[Point3<f64>; 4]) -> f64 {
    let seg = |p: &Point3<f64>, s0: &Point3<f64>, s1: &Point3<f64>| {
        let d = s1 - s0;
        let t = ((p - s0).dot(&d) / d.norm_squared()).clamp(0.0, 1.0);
        (p - (s0 + d * t)).norm()
    };
    let mut best = f64::INFINITY;
    for (p, poly) in a.iter().map(|p| (p, b)).chain(b.iter().map(|p| (p, a))) {
        for k in 0..4 {
            best = best.min(seg(p, &poly[k], &poly[(k + 1) % 4]));
        }
    }
    best
}

/// planar8's box links (0.2 x 0.02 x 0.02) beside a 0.1 m box obstacle: parallel at a
/// known offset (distance 0.2 - 0.01 - 0.05), and turned, where the planar polygon
/// distance is the closed form.
#[test]
fn box_link_beside_box_obstacle() {
    let robot = robot("planar8.urdf");
    let chain = robot.chain("base_link", "link8").unwrap();
    let obstacle = unit_box([0.1, 0.2, 0.0], 0.1);
    let pair = one_pair(&robot, &chain, obstacle.clone(), &[0.0; 8]);
    assert_abs_diff_eq!(pair.distance, 0.14, epsilon = TOL);
    assert_abs_diff_eq!(pair.normal, Vector3::y(), epsilon = 1e-4);
    assert_abs_diff_eq!(pair.point_link.y, 0.01, epsilon = TOL);
    assert_abs_diff_eq!(pair.point_obstacle.y, 0.15, epsilon = TOL);

    let mut rng = Lcg(7);
    for _ in 0..20 {
        let angle = rng.uniform(-1.2, 1.2);
        let mut q = [0.0; 8];
        q[0] = angle;
        let pair = one_pair(&robot, &chain, obstacle.clone(), &q);
        let (s, c) = angle.sin_cos();
        let corner = |x: f64, y: f64| Point3::new(c * x - s * y, s * x + c * y, 0.0);
        let link = [
            corner(0.0, -0.01),
            corner(0.2, -0.01),
            corner(0.2, 0.01),
            corner(0.0, 0.01),
        ];
        let o = |x: f64, y: f64| Point3::new(0.1 + x, 0.2 + y, 0.0);
        let obs = [
            o(-0.05, -0.05),
            o(0.05, -0.05),
            o(0.05, 0.05),
            o(-0.05, 0.05),
        ];
        if polygons_overlap(&link, &obs) {
            assert!(
                pair.distance < 0.0,
                "angle {angle}: overlapping, {}",
                pair.distance
            );
            continue;
        }
        let expected = polygon_distance(&link, &obs);
        if expected > 1e-3 {
            assert_abs_diff_eq!(pair.distance, expected, epsilon = TOL);
            // The witness points are `distance` apart along the normal.
            let data = poses_at(&chain, &q);
            let on_link = data.poses().link(pair.link) * pair.point_link;
            assert_abs_diff_eq!(
                on_link + pair.normal * pair.distance,
                pair.point_obstacle,
                epsilon = 1e-4
            );
        }
    }
}

/// Brute force: a sphere link's distance to a mesh is min over triangles of the
/// point-triangle distance from its centre, minus the radius; both meshes here (the
/// shipped pillar, convex, 432 triangles, and a UV sphere mesh) are closed and convex,
/// so they are solids: a centre inside (ray parity, independent of the crate's
/// pseudo-normals) gives minus (that distance plus the radius), the shortest
/// translation that takes the ball out of a convex solid. At seeded random centres,
/// inside, outside and crossing; f64 both sides, so to 1e-10 m (round-off of the
/// closed forms, ~1e-16 m, far below).
#[test]
fn mesh_obstacle_matches_brute_force() {
    let r = 0.02;
    let (robot, chain) = probe(&format!(
        r#"<collision><geometry><sphere radius="{r}"/></geometry></collision>"#
    ));
    let pillar_path = repo().join("robots/meshes/pillar.stl");
    let pillar_triangles = read_binary_stl(&pillar_path);
    assert_eq!(pillar_triangles.len(), 432);
    let pillar_xyz = Vector3::new(0.5, 0.6, 0.0);
    let pillar = Obstacle::new(
        "pillar",
        ObstacleShape::Mesh {
            path: pillar_path,
            scale: Vector3::repeat(1.0),
        },
    )
    .at(pillar_xyz, Vector3::zeros());

    let ObstacleShape::Triangles {
        vertices,
        triangles,
    } = ObstacleShape::uv_sphere(0.15, 12, 24)
    else {
        unreachable!("uv_sphere makes triangles")
    };
    let ball_xyz = Vector3::new(-0.3, 0.2, 0.1);
    let ball_triangles: Vec<[Point3<f64>; 3]> = triangles
        .iter()
        .map(|t| t.map(|i| vertices[i as usize] + ball_xyz))
        .collect();
    let ball = Obstacle::new(
        "ball mesh",
        ObstacleShape::Triangles {
            vertices,
            triangles,
        },
    )
    .at(ball_xyz, Vector3::zeros());

    let scene = Scene::new(&robot, &chain, &[pillar, ball]).unwrap();
    assert_eq!(scene.obstacle_triangles(0), 432);
    let mut out = Distances::new(&scene);
    let mut rng = Lcg(42);
    let mut insides = 0;
    for k in 0..60 {
        let (world, obstacle, around) = if k % 2 == 0 {
            (&pillar_triangles, 0, pillar_xyz)
        } else {
            (&ball_triangles, 1, ball_xyz)
        };
        let q = [
            around.x + rng.uniform(-0.3, 0.3),
            around.y + rng.uniform(-0.3, 0.3),
            around.z + rng.uniform(-0.3, 0.3),
        ];
        let data = poses_at(&chain, &q);
        let pair = *distances(&scene, data.poses(), &mut out)
            .unwrap()
            .pair(0, obstacle);
        let c = Point3::from(q);
        let shift = if obstacle == 0 {
            pillar_xyz
        } else {
            Vector3::zeros()
        };
        let shifted: Vec<[Point3<f64>; 3]> = world.iter().map(|t| t.map(|v| v + shift)).collect();
        let (best, on_mesh) = shifted
            .iter()
            .map(|t| {
                let p = closest_on_triangle(&c, &t[0], &t[1], &t[2]);
                ((p - c).norm(), p)
            })
            .min_by(|a, b| a.0.total_cmp(&b.0))
            .unwrap();
        let inside = inside_by_ray(&c, &shifted);
        insides += usize::from(inside);
        let expected = if inside { -best - r } else { best - r };
        assert_abs_diff_eq!(pair.distance, expected, epsilon = 1e-10);
        if !inside {
            assert_abs_diff_eq!(pair.point_obstacle, on_mesh, epsilon = 1e-9);
        }
    }
    assert!(insides > 5, "some centres are inside: {insides}");
}

/// The same pillar as a mesh and as a box primitive gives the same distances for the
/// planar8 box links (mesh path against the convex path), and a link pushed into it
/// gets a negative distance on both.
#[test]
fn pillar_mesh_agrees_with_box_primitive() {
    let robot = robot("planar8.urdf");
    let chain = robot.chain("base_link", "link8").unwrap();
    let xyz = Vector3::new(0.5, 0.35, 0.0);
    let mesh = Obstacle::new(
        "pillar",
        ObstacleShape::Mesh {
            path: repo().join("robots/meshes/pillar.stl"),
            scale: Vector3::repeat(1.0),
        },
    )
    .at(xyz, Vector3::new(0.0, 0.0, 0.3));
    let prim = Obstacle::new(
        "pillar box",
        ObstacleShape::Box {
            size: Vector3::new(0.1, 0.1, 0.3),
        },
    )
    .at(xyz, Vector3::new(0.0, 0.0, 0.3));
    let scene = Scene::new(&robot, &chain, &[mesh, prim]).unwrap();
    let mut out = Distances::new(&scene);
    let mut rng = Lcg(3);
    let mut penetrations = 0;
    for _ in 0..30 {
        let q: Vec<f64> = (0..8).map(|_| rng.uniform(-0.6, 0.6)).collect();
        let data = poses_at(&chain, &q);
        distances(&scene, data.poses(), &mut out).unwrap();
        for i in 0..scene.links().len() {
            let (a, b) = (out.pair(i, 0), out.pair(i, 1));
            if a.distance > 1e-3 {
                approx::assert_relative_eq!(
                    a.distance,
                    b.distance,
                    epsilon = TOL,
                    max_relative = REL
                );
            } else if b.distance < -1e-3 {
                assert!(a.distance < 0.0);
                penetrations += 1;
            }
        }
    }
    assert!(
        penetrations > 0,
        "the random poses should push some link into the pillar"
    );
}

/// A link mesh (tree_mimic's finger.stl box, scale 0.5: [-0.005, 0.005]^2 x [0, 0.04]
/// in the finger frame) becomes its convex hull: a sphere beside it sees the box.
#[test]
fn link_mesh_becomes_hull() {
    let robot = robot("tree_mimic.urdf");
    let chain = robot.chain("base_link", "finger_left").unwrap();
    let finger = robot.link_id("finger_left").unwrap();
    let data = poses_at(&chain, &vec![0.0; chain.nq()]);
    let pose = *data.poses().link(finger);
    // 0.1 m beyond the finger's +x face, at half its height, as a 0.01 m ball.
    let centre = pose * Point3::new(0.005 + 0.1 + 0.01, 0.0, 0.02);
    let ball = Obstacle::new("ball", ObstacleShape::Sphere { radius: 0.01 })
        .at(centre.coords, Vector3::zeros());
    let scene = Scene::new(&robot, &chain, &[ball]).unwrap();
    let index = scene
        .links()
        .iter()
        .position(|l| l.link() == finger)
        .unwrap();
    assert_eq!(
        scene.links()[index].part_kinds().collect::<Vec<_>>(),
        [geometry::PartKind::MeshHull]
    );
    let mut out = Distances::new(&scene);
    let pair = distances(&scene, data.poses(), &mut out)
        .unwrap()
        .pair(index, 0);
    assert_abs_diff_eq!(pair.distance, 0.1, epsilon = TOL);
    assert_abs_diff_eq!(pair.point_link.x, 0.005, epsilon = TOL);
}

/// Distance from a point `local` (in the part's URDF frame) to a solid round part along
/// z: a cylinder (`flat`) or capsule of radius r and half length h, or a sphere (h = 0).
fn outside_round_part(local: &Point3<f64>, r: f64, h: f64, flat: bool) -> f64 {
    let radial = local.x.hypot(local.y);
    if flat {
        let out = Vector3::new((radial - r).max(0.0), (local.z.abs() - h).max(0.0), 0.0);
        out.norm()
    } else {
        let z = local.z.clamp(-h, h);
        (radial.hypot(local.z - z) - r).max(0.0)
    }
}

/// The round parts' mesh walk (closed forms, alternating projections at cylinder
/// rims) on a cylinder, a flat cylinder (a disc: mostly rims and caps), a capsule and a
/// sphere link, tilted, at seeded random places around a UV-sphere mesh and the
/// pillar mesh:
/// - the witnesses are real: the link point lies in the part, the obstacle point on a
///   triangle, and they are `distance` apart (so `distance` is at least the true one);
/// - it is no larger than the minimum over every triangle of parry's GJK distance for
///   the same shape (itself at least the true distance);
/// - on the pillar it is no larger than the distance to the pillar's box primitive
///   (parry's convex–convex query).
///
/// Parry's f32 queries are no exact reference here: for the cylinder against the box
/// `contact` gave 0.072048 where sampling the cylinder's surface gives 0.0717133 (this
/// walk: 0.0717131), per-triangle GJK was seen 5e-4 m too far, and for the capsule at
/// (-0.00154, -0.10802, 0.22071) `contact` with the box gave 0.00701 where sampling
/// the capsule's axis gives 0.0032361 (this walk: 0.0032361).
#[test]
fn round_parts_against_meshes() {
    use parry3d_f64::math::{Pose, Rotation, Vector};
    use parry3d_f64::shape::{Ball, Capsule, Cylinder, Shape, Triangle};
    let ObstacleShape::Triangles {
        vertices,
        triangles,
    } = ObstacleShape::uv_sphere(0.15, 10, 20)
    else {
        unreachable!("uv_sphere makes triangles")
    };
    let ball_triangles: Vec<[Point3<f64>; 3]> = triangles
        .iter()
        .map(|t| t.map(|i| vertices[i as usize]))
        .collect();
    let ball_mesh = Obstacle::new(
        "ball mesh",
        ObstacleShape::Triangles {
            vertices,
            triangles,
        },
    );
    let pillar_path = repo().join("robots/meshes/pillar.stl");
    let pillar_triangles = read_binary_stl(&pillar_path);
    let pillar = Obstacle::new(
        "pillar",
        ObstacleShape::Mesh {
            path: pillar_path,
            scale: Vector3::repeat(1.0),
        },
    );
    // The pillar mesh is the box [-0.05, 0.05]^2 x [-0.15, 0.15] (as in
    // `pillar_mesh_agrees_with_box_primitive`).
    let pillar_box = Obstacle::new(
        "pillar box",
        ObstacleShape::Box {
            size: Vector3::new(0.1, 0.1, 0.3),
        },
    );
    let f64v = |p: &Point3<f64>| Vector::new(p.x, p.y, p.z);
    let (roll, pitch) = (0.5_f64, -0.8_f64);
    let rotation = Rotation::from_euler(parry3d_f64::glamx::EulerRot::ZYX, 0.0, pitch, roll);
    // Parry cylinders run along y: turned onto the URDF's z.
    let y_to_z = Rotation::from_rotation_x(std::f64::consts::FRAC_PI_2);
    // (URDF geometry, radius, half length, flat ends, parry shape and its rotation)
    type Case = (&'static str, f64, f64, bool, Box<dyn Shape>, Rotation);
    let cases: Vec<Case> = vec![
        (
            r#"<cylinder radius="0.04" length="0.2"/>"#,
            0.04,
            0.1,
            true,
            Box::new(Cylinder::new(0.1, 0.04)),
            rotation * y_to_z,
        ),
        (
            r#"<cylinder radius="0.05" length="0.02"/>"#,
            0.05,
            0.01,
            true,
            Box::new(Cylinder::new(0.01, 0.05)),
            rotation * y_to_z,
        ),
        (
            r#"<capsule radius="0.03" length="0.15"/>"#,
            0.03,
            0.075,
            false,
            Box::new(Capsule::new_z(0.075, 0.03)),
            rotation,
        ),
        (
            r#"<sphere radius="0.03"/>"#,
            0.03,
            0.0,
            false,
            Box::new(Ball::new(0.03)),
            rotation,
        ),
    ];
    let part_rotation = nalgebra::Rotation3::from_euler_angles(roll, pitch, 0.0);
    let mut rng = Lcg(17);
    let mut checked = 0;
    for (geometry, r, h, flat, shape, parry_rotation) in &cases {
        let (robot, chain) = probe(&format!(
            r#"<collision><origin rpy="{roll} {pitch} 0"/><geometry>{geometry}</geometry></collision>"#
        ));
        let obstacles = [ball_mesh.clone(), pillar.clone(), pillar_box.clone()];
        let scene = Scene::new(&robot, &chain, &obstacles).unwrap();
        let mut out = Distances::new(&scene);
        for k in 0..60 {
            let (obstacle, world) = if k % 2 == 0 {
                (0, &ball_triangles)
            } else {
                (1, &pillar_triangles)
            };
            let q = [
                rng.uniform(-0.35, 0.35),
                rng.uniform(-0.35, 0.35),
                rng.uniform(-0.35, 0.35),
            ];
            let data = poses_at(&chain, &q);
            distances(&scene, data.poses(), &mut out).unwrap();
            let pair = *out.pair(0, obstacle);
            let pose = Pose::from_parts(Vector::new(q[0], q[1], q[2]), *parry_rotation);
            let gjk = world
                .iter()
                .map(|t| {
                    let tri = Triangle::new(f64v(&t[0]), f64v(&t[1]), f64v(&t[2]));
                    parry3d_f64::query::distance(&pose, shape.as_ref(), &Pose::IDENTITY, &tri)
                        .unwrap()
                        .distance
                })
                .fold(f64::INFINITY, f64::min);
            if gjk <= 1e-3 {
                if gjk <= 0.0 {
                    assert!(
                        pair.distance <= 1e-5,
                        "{geometry} at {q:?}: {}",
                        pair.distance
                    );
                }
                continue;
            }
            assert!(
                pair.distance <= gjk + TOL,
                "{geometry} at {q:?}: {} > {gjk}",
                pair.distance
            );
            let local = part_rotation.inverse() * pair.point_link;
            assert!(
                outside_round_part(&local, *r, *h, *flat) < 1e-6,
                "{geometry}: link witness {local} not in the part: q {q:?} obstacle {obstacle} dist {} gjk {gjk}",
                pair.distance
            );
            let on_mesh = world
                .iter()
                .map(|t| {
                    (closest_on_triangle(&pair.point_obstacle, &t[0], &t[1], &t[2])
                        - pair.point_obstacle)
                        .norm()
                })
                .fold(f64::INFINITY, f64::min);
            assert!(
                on_mesh < 1e-6,
                "{geometry}: obstacle witness {on_mesh} off the mesh"
            );
            let on_link = data.poses().link(pair.link) * pair.point_link;
            // 1e-6: the rare GJK fallback (a stalled rim solve) answers in f32.
            assert_abs_diff_eq!(
                (pair.point_obstacle - on_link).norm(),
                pair.distance,
                epsilon = 1e-6
            );
            assert_abs_diff_eq!(
                on_link + pair.normal * pair.distance,
                pair.point_obstacle,
                epsilon = 1e-6
            );
            if obstacle == 1 {
                let primitive = out.pair(0, 2).distance;
                assert!(pair.distance <= primitive + TOL, "{geometry} at {q:?}");
            }
            checked += 1;
        }
    }
    assert!(checked > 150, "most random places are separated: {checked}");
}

/// Temporal coherence changes no answer: along a smooth iiwa14 trajectory (1 kHz
/// steps, joint speeds up to 0.4 rad/s, plus a few jumps) beside a UV-sphere mesh, the
/// `Distances` reused from step to step (which keeps nearest triangles and candidate
/// lists) reports the same distances and witnesses as a fresh one at every step, also
/// when every tenth step it is lent to another scene of the same layout (a finer mesh
/// at the same place, whose triangles its lists do not index).
#[test]
fn reused_distances_match_fresh_ones_along_a_trajectory() {
    let robot = robot("iiwa14.urdf");
    let chain = robot.chain("iiwa_link_0", "iiwa_link_ee").unwrap();
    let mesh = Obstacle::new("ball mesh", ObstacleShape::uv_sphere(0.2, 24, 48))
        .at(Vector3::new(0.6, 0.1, 0.7), Vector3::new(0.0, 0.0, 0.4));
    let scene = Scene::new(&robot, &chain, &[mesh]).unwrap();
    let finer = Obstacle::new("ball mesh", ObstacleShape::uv_sphere(0.2, 30, 60))
        .at(Vector3::new(0.6, 0.1, 0.7), Vector3::new(0.0, 0.0, 0.4));
    let other = Scene::new(&robot, &chain, &[finer]).unwrap();
    let mut reused = Distances::new(&scene);
    let centre = [0.6, 0.5, 0.3, -0.9, 0.2, 0.6, 0.0];
    let mut near = f64::INFINITY;
    for k in 0..600 {
        // Jumps at steps 200 and 400 (the lists must notice the motion).
        let jump = if (200..400).contains(&k) { 0.3 } else { 0.0 };
        let t = k as f64 * 1e-3;
        let q: Vec<f64> = (0..7)
            .map(|j| centre[j] + jump + 0.4 * (std::f64::consts::TAU * t + j as f64).sin())
            .collect();
        let data = poses_at(&chain, &q);
        let scene = if k % 10 == 5 { &other } else { &scene };
        distances(scene, data.poses(), &mut reused).unwrap();
        let mut fresh = Distances::new(scene);
        distances(scene, data.poses(), &mut fresh).unwrap();
        for (a, b) in reused.pairs().iter().zip(fresh.pairs()) {
            assert_abs_diff_eq!(a.distance, b.distance, epsilon = 1e-12);
            // Ties between triangles may pick another witness at the same distance.
            if (a.point_obstacle - b.point_obstacle).norm() > 1e-9 {
                assert_abs_diff_eq!(a.distance, b.distance, epsilon = 1e-15);
            }
        }
        near = near.min(reused.min_distance().unwrap());
    }
    assert!(near < 0.1, "the trajectory passes near the mesh: {near}");
}

/// Obstacles that move between calls (poses set on the `Distances`, as perception does
/// every tick) keep the temporal coherence right: the walks' memory is in the mesh frame,
/// so the motion bound is the relative motion of link and obstacle. Along an iiwa14
/// trajectory, a UV-sphere mesh sliding and turning (under 0.5 mm and 0.002 rad per step, so
/// candidate lists are made and reused) and jumping every 100 steps gives, from one
/// reused `Distances`, the same distances as a fresh `Distances` at the same poses.
#[test]
fn moving_mesh_obstacle_matches_fresh_distances() {
    let robot = robot("iiwa14.urdf");
    let chain = robot.chain("iiwa_link_0", "iiwa_link_ee").unwrap();
    let mesh = Obstacle::new("ball mesh", ObstacleShape::uv_sphere(0.2, 24, 48))
        .at(Vector3::new(0.6, 0.1, 0.7), Vector3::new(0.0, 0.0, 0.4));
    let scene = Scene::new(&robot, &chain, &[mesh]).unwrap();
    let mut reused = Distances::new(&scene);
    let centre = [0.6, 0.5, 0.3, -0.9, 0.2, 0.6, 0.0];
    let mut near = f64::INFINITY;
    for k in 0..400 {
        let t = k as f64 * 1e-3;
        let q: Vec<f64> = (0..7)
            .map(|j| centre[j] + 0.4 * (std::f64::consts::TAU * t + j as f64).sin())
            .collect();
        let jump = if (k / 100) % 2 == 1 { 0.1 } else { 0.0 };
        let s = 0.001 * k as f64;
        let pose = nalgebra::Isometry3::new(
            Vector3::new(
                0.55 + 0.1 * (3.0 * s).sin(),
                0.1 + jump,
                0.7 - 0.05 * s.sin(),
            ),
            Vector3::new(0.0, 0.0, 0.4 + 2.0 * s),
        );
        reused.set_obstacle_pose(0, &pose).unwrap();
        let data = poses_at(&chain, &q);
        distances(&scene, data.poses(), &mut reused).unwrap();
        let mut fresh = Distances::new(&scene);
        fresh.set_obstacle_pose(0, &pose).unwrap();
        distances(&scene, data.poses(), &mut fresh).unwrap();
        for (a, b) in reused.pairs().iter().zip(fresh.pairs()) {
            assert_abs_diff_eq!(a.distance, b.distance, epsilon = 1e-12);
            if (a.point_obstacle - b.point_obstacle).norm() > 1e-9 {
                assert_abs_diff_eq!(a.distance, b.distance, epsilon = 1e-15);
            }
        }
        near = near.min(reused.min_distance().unwrap());
    }
    assert!(near < 0.1, "the obstacle passes near the arm: {near}");
}

/// The search on solids from the last call's nearest triangle and normal (descent by
/// faces, a vertex cap under the certificate's plane, `bvh.rs`) gives the walk's
/// answer: a reused `Distances` matches a fresh one (which walks the hierarchy) at
/// every step, for a box, a cylinder, a flat cylinder, a capsule, a sphere and a link
/// holding all of them, moving around the pillar mesh (coplanar triangles on its faces,
/// turned) and a UV-sphere mesh (curved, poles of 40 triangles) in small steps (the
/// memory holds) and jumps (it does not, and often holds a triangle on the far side:
/// the lowest vertex along a far face's normal is then not found by plain descent),
/// tilted. Same tolerances as
/// `reused_distances_match_fresh_ones_along_a_trajectory`.
#[test]
fn solid_search_from_memory_matches_fresh_walks() {
    let parts = [
        r#"<box size="0.06 0.03 0.1"/>"#,
        r#"<cylinder radius="0.04" length="0.12"/>"#,
        r#"<cylinder radius="0.05" length="0.01"/>"#,
        r#"<capsule radius="0.02" length="0.1"/>"#,
        r#"<sphere radius="0.03"/>"#,
    ];
    let (roll, pitch) = (0.4, -0.7);
    let one = |g: &str| {
        format!(
            r#"<collision><origin rpy="{roll} {pitch} 0.2"/><geometry>{g}</geometry></collision>"#
        )
    };
    let mut links: Vec<String> = parts.iter().map(|g| one(g)).collect();
    links.push(parts.iter().enumerate().map(|(k, g)| {
        let z = 0.05 * k as f64;
        format!(r#"<collision><origin xyz="0 0.02 {z}" rpy="{pitch} {roll} 0"/><geometry>{g}</geometry></collision>"#)
    }).collect());
    let pillar = Obstacle::new(
        "pillar",
        ObstacleShape::Mesh {
            path: repo().join("robots/meshes/pillar.stl"),
            scale: Vector3::repeat(1.0),
        },
    )
    .at(Vector3::new(0.3, 0.0, 0.0), Vector3::new(0.0, 0.0, 0.5));
    let ball = Obstacle::new("ball mesh", ObstacleShape::uv_sphere(0.15, 12, 20))
        .at(Vector3::new(-0.3, 0.0, 0.0), Vector3::new(0.3, 0.2, 0.0));
    let mut rng = Lcg(29);
    let mut compared = 0;
    for xml in &links {
        let (robot, chain) = probe(xml);
        let scene = Scene::new(&robot, &chain, &[pillar.clone(), ball.clone()]).unwrap();
        let mut reused = Distances::new(&scene);
        let mut q = [0.0, 0.25, 0.0];
        for k in 0..400 {
            // Small steps, a jump every tenth step, and from step 300 on a jump at
            // every step (the memory is always of another place, often the far side).
            if k % 10 == 0 || k >= 300 {
                q = [(); 3].map(|_| rng.uniform(-0.6, 0.6));
            } else {
                for x in &mut q {
                    *x = (*x + rng.uniform(-0.004, 0.004)).clamp(-0.6, 0.6);
                }
            }
            let data = poses_at(&chain, &q);
            distances(&scene, data.poses(), &mut reused).unwrap();
            let mut fresh = Distances::new(&scene);
            distances(&scene, data.poses(), &mut fresh).unwrap();
            for (a, b) in reused.pairs().iter().zip(fresh.pairs()) {
                assert_abs_diff_eq!(a.distance, b.distance, epsilon = 1e-12);
                if (a.point_obstacle - b.point_obstacle).norm() > 1e-9 {
                    assert_abs_diff_eq!(a.distance, b.distance, epsilon = 1e-15);
                }
                compared += usize::from(a.distance > 0.0);
            }
        }
    }
    assert!(compared > 3000, "most steps are apart: {compared}");
}
