//! The selection rule: within, nearest moving link, ties by link order, hysteresis, rigid
//! links ignored, point frames.

mod common;

use approx::assert_abs_diff_eq;
use common::*;
use control::{Error, ObstaclePolicy, SelectedPoint, Selection, select, select_into};
use geometry::{Distances, Obstacle, ObstacleShape, Scene, distances};
use kinematics::{Chain, Robot, TaskSpace};
use nalgebra::Vector3;

fn ball(x: f64, y: f64) -> Obstacle {
    Obstacle::new("ball", ObstacleShape::Sphere { radius: 0.05 })
        .at(Vector3::new(x, y, 0.0), Vector3::zeros())
}

fn planar8() -> (Robot, Chain) {
    let robot = robot("planar8.urdf");
    let chain = robot.chain("base_link", "link8").unwrap();
    (robot, chain)
}

fn policy() -> ObstaclePolicy {
    ObstaclePolicy::new(0.15, TaskSpace::Planar)
}

/// The chosen points, in obstacle order.
fn pts(s: &Selection) -> Vec<SelectedPoint> {
    s.points().copied().collect()
}

fn run(
    robot: &Robot,
    chain: &Chain,
    obstacles: &[Obstacle],
    q: &[f64],
    previous: Option<&Selection>,
) -> Selection {
    let scene = Scene::new(robot, chain, obstacles).unwrap();
    let data = poses_at(chain, q);
    let mut out = Distances::new(&scene);
    distances(&scene, data.poses(), &mut out).unwrap();
    select(&scene, &out, &policy(), previous).unwrap()
}

/// A ball above the joint between link2 and link3 of the stretched arm is equally near
/// both (0.2 - 0.01 - 0.05 = 0.14): the tie goes to link2, listed first; given a previous
/// choice of link3, link3 keeps it.
#[test]
fn ties_go_to_link_order_unless_previous() {
    let (robot, chain) = planar8();
    let link2 = robot.link_id("link2").unwrap();
    let link3 = robot.link_id("link3").unwrap();
    let q = [0.0; 8];
    let s = run(&robot, &chain, &[ball(0.4, 0.2)], &q, None);
    assert_eq!(s.len(), 1);
    assert_eq!(pts(&s)[0].link, link2);
    assert_abs_diff_eq!(pts(&s)[0].distance, 0.14, epsilon = 2e-5);

    // A previous choice of link3 (the ball 1 mm toward it, where link3 is nearest).
    let previous = run(&robot, &chain, &[ball(0.401, 0.2)], &q, None);
    assert_eq!(pts(&previous)[0].link, link3);
    let s = run(&robot, &chain, &[ball(0.4, 0.2)], &q, Some(&previous));
    assert_eq!(pts(&s)[0].link, link3);
}

/// Hysteresis: with the ball moved toward link3 by 1 mm, link2 keeps the point (link3 is
/// nearer by micrometres, under the 5 mm margin); at 5 cm link3 is nearer by
/// sqrt(0.05^2 + 0.19^2) - 0.19 = 6.5 mm > margin, and takes it.
#[test]
fn hysteresis_keeps_the_previous_link() {
    let (robot, chain) = planar8();
    let link2 = robot.link_id("link2").unwrap();
    let link3 = robot.link_id("link3").unwrap();
    let q = [0.0; 8];
    let first = run(&robot, &chain, &[ball(0.4, 0.2)], &q, None);
    assert_eq!(pts(&first)[0].link, link2);
    let near = run(&robot, &chain, &[ball(0.401, 0.2)], &q, Some(&first));
    assert_eq!(pts(&near)[0].link, link2);
    // Without history the nearest link wins.
    assert_eq!(
        pts(&run(&robot, &chain, &[ball(0.401, 0.2)], &q, None))[0].link,
        link3
    );
    let far = run(&robot, &chain, &[ball(0.45, 0.2)], &q, Some(&first));
    assert_eq!(pts(&far)[0].link, link3);
}

/// `within`: a gap of 0.151 m is not selected without history, but an obstacle selected
/// before stays until `within + margin` = 0.155 m; at 0.16 m it is dropped.
#[test]
fn within_threshold_with_hysteresis() {
    let (robot, chain) = planar8();
    let q = [0.0; 8];
    // Gap = y - 0.01 - 0.05.
    assert_eq!(run(&robot, &chain, &[ball(0.5, 0.209)], &q, None).len(), 1);
    assert!(run(&robot, &chain, &[ball(0.5, 0.211)], &q, None).is_empty());
    let before = run(&robot, &chain, &[ball(0.5, 0.2)], &q, None);
    assert_eq!(
        run(&robot, &chain, &[ball(0.5, 0.211)], &q, Some(&before)).len(),
        1
    );
    assert!(run(&robot, &chain, &[ball(0.5, 0.22)], &q, Some(&before)).is_empty());
}

/// One point per obstacle, in obstacle order; the frame's first axis points at each.
#[test]
fn one_point_per_obstacle_with_frames() {
    let (robot, chain) = planar8();
    let s = run(
        &robot,
        &chain,
        &[ball(0.5, 0.15), ball(1.1, -0.12)],
        &[0.0; 8],
        None,
    );
    assert_eq!(s.len(), 2);
    assert_eq!(pts(&s)[0].obstacle, 0);
    assert_eq!(pts(&s)[1].obstacle, 1);
    assert_eq!(pts(&s)[1].link, robot.link_id("link6").unwrap());
    assert_abs_diff_eq!(
        pts(&s)[0].rotation * Vector3::x(),
        Vector3::y(),
        epsilon = 1e-5
    );
    assert_abs_diff_eq!(
        pts(&s)[1].rotation * Vector3::x(),
        -Vector3::y(),
        epsilon = 1e-5
    );
    // Planar frames turn about z only.
    for p in s.points() {
        assert_abs_diff_eq!(p.rotation * Vector3::z(), Vector3::z(), epsilon = 1e-12);
    }
}

/// Links rigid with the base are never selected: iiwa's base cylinder (link_0, r 0.1,
/// 0.1575 high) is nearest to a ball at its foot, but link_1 gets the point.
#[test]
fn rigid_links_are_ignored() {
    let robot = robot("iiwa14.urdf");
    let chain = robot.chain("iiwa_link_0", "iiwa_link_ee").unwrap();
    let obstacle = Obstacle::new("ball", ObstacleShape::Sphere { radius: 0.02 })
        .at(Vector3::new(0.2, 0.0, 0.05), Vector3::zeros());
    let scene = Scene::new(&robot, &chain, &[obstacle]).unwrap();
    let base = robot.link_id("iiwa_link_0").unwrap();
    assert!(!scene.links()[0].moves());
    assert_eq!(scene.links()[0].link(), base);
    let data = poses_at(&chain, &[0.0; 7]);
    let mut out = Distances::new(&scene);
    distances(&scene, data.poses(), &mut out).unwrap();
    // The base is nearest (0.2 - 0.1 - 0.02 = 0.08) ...
    assert_abs_diff_eq!(out.pair(0, 0).distance, 0.08, epsilon = 2e-5);
    let nearest = out
        .for_obstacle(0)
        .min_by(|a, b| a.distance.total_cmp(&b.distance))
        .unwrap();
    assert_eq!(nearest.link, base);
    // ... but the point goes to a moving link.
    let s = select(&scene, &out, &policy(), None).unwrap();
    assert_eq!(pts(&s)[0].link, robot.link_id("iiwa_link_1").unwrap());
}

/// Spatial frames are proper rotations with the normal as first axis, also for normals
/// near the z axis.
#[test]
fn spatial_frames() {
    for n in [
        Vector3::new(1.0, 0.0, 0.0),
        Vector3::new(0.2, -0.5, 0.3),
        Vector3::new(0.01, 0.0, 1.0),
        Vector3::new(0.0, 0.0, -1.0),
    ] {
        let n = n.normalize();
        let r = control::point_frame(&n, TaskSpace::Spatial).unwrap();
        assert_abs_diff_eq!(r * Vector3::x(), n, epsilon = 1e-12);
        assert_abs_diff_eq!(r.matrix().determinant(), 1.0, epsilon = 1e-12);
        assert_abs_diff_eq!(
            r.matrix().transpose() * r.matrix(),
            nalgebra::Matrix3::identity(),
            epsilon = 1e-12
        );
    }
    // A normal along z has no planar direction.
    assert!(control::point_frame(&Vector3::z(), TaskSpace::Planar).is_none());
}

/// Bad policies are typed errors.
#[test]
fn policy_errors() {
    let (robot, chain) = planar8();
    let scene = Scene::new(&robot, &chain, &[ball(0.5, 0.2)]).unwrap();
    let out = Distances::new(&scene);
    let mut p = policy();
    p.within = f64::NAN;
    assert!(matches!(
        select(&scene, &out, &p, None),
        Err(Error::InvalidPolicy { what: "within", .. })
    ));
    let mut p = policy();
    p.margin = -1e-3;
    assert!(matches!(
        select(&scene, &out, &p, None),
        Err(Error::InvalidPolicy { what: "margin", .. })
    ));
    let other = Scene::new(&robot, &chain, &[ball(0.5, 0.2), ball(0.0, 0.5)]).unwrap();
    assert!(matches!(
        select(&other, &out, &policy(), None),
        Err(Error::Input(numeric::InputError::Dimension { .. }))
    ));
}

/// `select_into` overwrites one `Selection` in place with the same answers as the
/// allocating `select` given the previous selection, while an obstacle moved with
/// `Distances::set_obstacle_pose` goes out of `within` (gap 0.10, 0.153, 0.16 m: kept
/// at 0.153 < within + margin = 0.155 only thanks to the history, dropped at 0.16) and
/// comes back (0.151 m: not selected without history, then 0.14 m: selected).
#[test]
fn select_into_follows_a_moving_obstacle_in_place() {
    let (robot, chain) = planar8();
    let scene = Scene::new(&robot, &chain, &[ball(0.5, 0.2)]).unwrap();
    let data = poses_at(&chain, &[0.0; 8]);
    let mut out = Distances::new(&scene);
    let mut in_place = Selection::new(&scene);
    let mut previous: Option<Selection> = None;
    // Gap = y - 0.01 (half the link box) - 0.05 (radius).
    let mut chosen = Vec::new();
    for y in [0.16, 0.213, 0.22, 0.211, 0.2, 0.2] {
        let pose = nalgebra::Isometry3::translation(0.5, y, 0.0);
        out.set_obstacle_pose(0, &pose).unwrap();
        assert_eq!(out.obstacle_pose(0), &pose);
        distances(&scene, data.poses(), &mut out).unwrap();
        select_into(&scene, &out, &policy(), &mut in_place).unwrap();
        let allocated = select(&scene, &out, &policy(), previous.as_ref()).unwrap();
        assert_eq!(in_place, allocated, "gap {}", y - 0.06);
        chosen.push(in_place.len());
        previous = Some(allocated);
    }
    assert_eq!(chosen, [1, 1, 0, 0, 1, 1]);
    assert_abs_diff_eq!(
        in_place.for_obstacle(0).unwrap().distance,
        0.14,
        epsilon = 2e-5
    );
    in_place.clear();
    assert!(in_place.is_empty() && in_place.for_obstacle(0).is_none());

    // A selection made for another scene is refused and left as it was.
    let two = Scene::new(&robot, &chain, &[ball(0.5, 0.2), ball(0.0, 0.5)]).unwrap();
    let mut wrong = Selection::new(&two);
    let mut out2 = Distances::new(&two);
    distances(&two, data.poses(), &mut out2).unwrap();
    assert!(matches!(
        select_into(&scene, &out, &policy(), &mut wrong),
        Err(Error::Input(numeric::InputError::Dimension { .. }))
    ));
    assert!(wrong.is_empty());
    // Obstacle index and non-finite poses are typed errors naming the obstacle.
    assert!(matches!(
        out.set_obstacle_pose(1, &nalgebra::Isometry3::identity()),
        Err(geometry::Error::ObstacleIndex { index: 1, count: 1 })
    ));
    let bad = nalgebra::Isometry3::translation(f64::NAN, 0.0, 0.0);
    match out.set_obstacle_pose(0, &bad) {
        Err(geometry::Error::NonFinitePose { obstacle, what }) => {
            assert_eq!(obstacle, "ball");
            assert_eq!(what, "translation");
        }
        other => panic!("expected NonFinitePose, got {other:?}"),
    }
    assert_eq!(
        out.obstacle_pose(0),
        &nalgebra::Isometry3::translation(0.5, 0.2, 0.0)
    );
    assert_eq!(scene.obstacle_index("ball"), Some(0));
    assert_eq!(scene.obstacle_index("wall"), None);
}
