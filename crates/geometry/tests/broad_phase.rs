//! The broad phase ([`geometry::BroadPhase`], the motion bounds [`LinkShape::reach`]): a
//! pair it calls apart is apart, on an arm with a box, a mesh hull, a capsule behind a
//! mimic joint and a sphere behind a prismatic joint.

mod common;

use common::*;
use geometry::{BroadPhase, Distances, Obstacle, ObstacleShape, Scene, distances};
use kinematics::{LoadOptions, Robot};
use nalgebra::Vector3;

/// base -> j1 (revolute z) -> l1 (box) -> j2 (revolute y) -> l2 (the finger mesh, scaled
/// 3, off its joint) -> j3 (revolute y, mimic of j2 x -2) -> l3 (capsule) -> j4
/// (prismatic x) -> l4 (sphere).
fn arm() -> Robot {
    let finger = repo().join("robots/meshes/finger.stl");
    let text = format!(
        r#"<robot name="broad">
          <link name="base_link"/>
          <link name="l1"><collision><origin xyz="0 0 0.15"/><geometry><box size="0.06 0.06 0.3"/></geometry></collision></link>
          <link name="l2"><collision><origin xyz="0.04 0 0.1" rpy="0.3 0 0"/><geometry><mesh filename="file://{}" scale="3 3 3"/></geometry></collision></link>
          <link name="l3"><collision><origin xyz="0 0 0.1"/><geometry><capsule radius="0.03" length="0.2"/></geometry></collision></link>
          <link name="l4"><collision><origin xyz="0.02 0 0"/><geometry><sphere radius="0.04"/></geometry></collision></link>
          <joint name="j1" type="revolute"><parent link="base_link"/><child link="l1"/><origin xyz="0 0 0.1"/>
            <axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
          <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/><origin xyz="0 0 0.3"/>
            <axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
          <joint name="j3" type="revolute"><parent link="l2"/><child link="l3"/><origin xyz="0 0 0.25"/>
            <axis xyz="0 1 0"/><limit lower="-6" upper="6" effort="1" velocity="1"/>
            <mimic joint="j2" multiplier="-2" offset="0.1"/></joint>
          <joint name="j4" type="prismatic"><parent link="l3"/><child link="l4"/><origin xyz="0 0 0.2"/>
            <axis xyz="1 0 0"/><limit lower="-0.2" upper="0.2" effort="1" velocity="1"/></joint>
        </robot>"#,
        finger.display()
    );
    Robot::from_urdf_str(&text, &LoadOptions::default()).unwrap()
}

fn obstacles() -> Vec<Obstacle> {
    vec![
        Obstacle::new("ball", ObstacleShape::Sphere { radius: 0.1 })
            .at(Vector3::new(0.3, 0.1, 0.5), Vector3::zeros()),
        Obstacle::new(
            "crate",
            ObstacleShape::Box {
                size: Vector3::new(0.2, 0.3, 0.4),
            },
        )
        .at(Vector3::new(-0.25, 0.2, 0.35), Vector3::new(0.2, 0.0, 0.4)),
    ]
}

/// The bounds exist where they should: every link but the one behind the prismatic
/// joint, the mesh hull's included; the mimic's multiplier scales its column.
#[test]
fn every_link_but_one_behind_a_prismatic_joint_has_a_bound() {
    let robot = arm();
    let chain = robot.chain("base_link", "l4").unwrap();
    let scene = Scene::new(&robot, &chain, &obstacles()).unwrap();
    let names: Vec<&str> = scene.links().iter().map(|l| l.name()).collect();
    assert_eq!(names, ["l1", "l2", "l3", "l4"]);
    let reach = |i: usize| scene.links()[i].reach();
    assert!(reach(3).is_none(), "l4 sits behind the prismatic j4");
    // l1 turns with j1 only, its frame on j1's axis: the bound is the box's offset plus
    // its half-diagonal, 0.15 + 0.5 |(0.06, 0.06, 0.3)|.
    let l1 = reach(0).unwrap();
    let expected = 0.15 + 0.5 * Vector3::new(0.06f64, 0.06, 0.3).norm();
    assert!((l1[0] - expected).abs() <= 1e-15, "{l1:?}");
    assert!(l1[1..].iter().all(|r| *r == 0.0), "{l1:?}");
    // l3 moves with j1, and with j2 directly and through the mimic's -2: its j2 column
    // includes 2 x its own arm (the chain has three variables: j1, j2, j4).
    assert_eq!(chain.nq(), 3);
    let l3 = reach(2).unwrap();
    let own_arm = 0.1 + 0.03 + 0.1; // capsule origin + half length + radius
    assert!(l3[1] >= 2.0 * own_arm, "{l3:?}");
    assert!(reach(1).unwrap()[0] > 0.0, "the mesh link has a bound");
}

/// Along random motions, a pair's signed distance changes by at most the bound
/// `Σ_v reach[v] |Δq_v|` (a rigid motion moving every point of the link by at most δ
/// changes its signed distance to a fixed convex obstacle by at most δ), and so a pair
/// the broad phase calls apart after a query at q0 is apart at q1.
#[test]
fn a_pair_called_apart_is_apart() {
    let robot = arm();
    let chain = robot.chain("base_link", "l4").unwrap();
    let scene = Scene::new(&robot, &chain, &obstacles()).unwrap();
    let mut rng = Lcg(14);
    let mut d0 = Distances::new(&scene);
    let mut d1 = Distances::new(&scene);
    let (mut apart, mut tightest) = (0, 0.0f64);
    for _ in 0..300 {
        let q0: Vec<f64> = (0..3).map(|_| rng.uniform(-1.5, 1.5)).collect();
        let step = rng.uniform(0.0, 0.6);
        let q1: Vec<f64> = q0
            .iter()
            .map(|x| x + step * rng.uniform(-1.0, 1.0))
            .collect();
        let p0 = poses_at(&chain, &q0);
        let p1 = poses_at(&chain, &q1);
        distances(&scene, p0.poses(), &mut d0).unwrap();
        distances(&scene, p1.poses(), &mut d1).unwrap();
        let mut broad = BroadPhase::new(&scene);
        broad.mark(&scene, &q0);
        broad.record(&d0, &q0);
        broad.mark(&scene, &q1);
        let obstacles = scene.obstacle_count();
        for (i, (a, b)) in d0.pairs().iter().zip(d1.pairs()).enumerate() {
            let Some(reach) = scene.links()[i / obstacles].reach() else {
                assert!(
                    broad.wanted()[i],
                    "a link without a bound is always queried"
                );
                continue;
            };
            let bound: f64 = reach
                .iter()
                .zip(q0.iter().zip(&q1))
                .map(|(r, (x, y))| r * (x - y).abs())
                .sum();
            // 1e-9 m: the distances' own accuracy (geometry::TOUCH).
            let change = (b.distance - a.distance).abs();
            assert!(
                change <= bound + 1e-9,
                "pair {i}: |Δd| = {change} > bound {bound}"
            );
            if bound > 1e-3 {
                tightest = tightest.max(change / bound);
            }
            if !broad.wanted()[i] {
                apart += 1;
                assert!(
                    b.distance > 0.0,
                    "pair {i} called apart at distance {}",
                    b.distance
                );
            }
        }
    }
    assert!(apart > 100, "the broad phase proves pairs apart: {apart}");
    // The bound is a bound and not a wild one: some motion comes within a factor 3.
    assert!(tightest > 1.0 / 3.0, "tightest |Δd| / bound = {tightest}");
}

/// At the configuration of the last query the bound is zero: exactly the pairs at or
/// below zero distance are wanted; forgetting wants them all.
#[test]
fn at_the_same_configuration_only_touching_pairs_are_wanted() {
    let robot = arm();
    let chain = robot.chain("base_link", "l4").unwrap();
    let scene = Scene::new(&robot, &chain, &obstacles()).unwrap();
    let mut d = Distances::new(&scene);
    let mut rng = Lcg(3);
    let mut touching = 0;
    for _ in 0..100 {
        let q: Vec<f64> = (0..3).map(|_| rng.uniform(-2.0, 2.0)).collect();
        let p = poses_at(&chain, &q);
        distances(&scene, p.poses(), &mut d).unwrap();
        let mut broad = BroadPhase::new(&scene);
        assert_eq!(
            broad.mark(&scene, &q),
            d.pairs().len(),
            "no reference: all wanted"
        );
        broad.record(&d, &q);
        let wanted = broad.mark(&scene, &q);
        let obstacles = scene.obstacle_count();
        let expected: Vec<bool> = d
            .pairs()
            .iter()
            .enumerate()
            .map(|(i, p)| p.distance <= 0.0 || scene.links()[i / obstacles].reach().is_none())
            .collect();
        assert_eq!(broad.wanted(), expected.as_slice());
        assert_eq!(wanted, expected.iter().filter(|w| **w).count());
        touching += d.pairs().iter().filter(|p| p.distance <= 0.0).count();
        broad.forget();
        assert_eq!(broad.mark(&scene, &q), d.pairs().len());
    }
    println!("{touching} touching pairs over 100 configurations");
}
