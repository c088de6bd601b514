//! Virtual end-points picked from obstacle distances (parry3d) on the shipped demos.

use multipoint::Scenario;
use multipoint::solver::Method;

fn scenario(name: &str) -> Scenario {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("robots/scenarios")
        .join(name);
    Scenario::load(path).unwrap()
}

/// Fig. 6/7 with the pillar mesh: the chosen point lands on link 4, at its middle, and the
/// solve reproduces the explicit-point scenario (same physical target, expressed in a frame
/// turned by -90 deg, the point on the link's face instead of its centre line).
#[test]
fn planar_pillar_picks_link4_and_reproduces_the_explicit_point() {
    let auto = scenario("planar8_obstacle.toml")
        .solve(Some(Method::Paper))
        .unwrap();
    let explicit = scenario("planar8_two_point.toml")
        .solve(Some(Method::Paper))
        .unwrap();
    let chosen = &auto.chosen_points[0];
    assert_eq!(chosen.link, "link4");
    assert!(
        (chosen.point[0] - 0.1).abs() < 2e-3,
        "middle of link 4: {:?}",
        chosen.point
    );
    assert!((chosen.distance - 0.04).abs() < 1e-3, "{}", chosen.distance);
    assert!(
        chosen.normal[1] < -0.999,
        "normal toward the pillar below: {:?}",
        chosen.normal
    );
    // The frame turned by -90 deg swaps the first two rows: C'[0][0] (toward the pillar)
    // is the explicit point's y row, C'[1][1] its x row.
    let (a, e) = (
        auto.solution.evaluation.true_compliance.clone().unwrap(),
        explicit
            .solution
            .evaluation
            .true_compliance
            .clone()
            .unwrap(),
    );
    let close = |x: f64, y: f64| (x - y).abs() <= 0.01 * y.abs();
    assert!(
        close(a[(0, 0)], e[(1, 1)]) && close(a[(1, 1)], e[(0, 0)]) && close(a[(2, 2)], e[(2, 2)])
    );
    for i in 3..6 {
        assert!(
            close(a[(i, i)], e[(i, i)]),
            "contact row {i}: {} vs {}",
            a[(i, i)],
            e[(i, i)]
        );
    }
    let error = |r: &multipoint::SolveReport| r.solution.evaluation.compliance_error.unwrap();
    assert!((error(&auto) - error(&explicit)).abs() < 1e-3);
}

/// A push on the point toward the pillar: far less motion toward it under the method
/// than under active stiffness, and no collision.
#[test]
fn planar_pillar_push_does_not_collide_under_the_method() {
    let s = scenario("planar8_obstacle.toml");
    let paper = s.simulate(Some(Method::Paper), |_| {}).unwrap().summary;
    let active = s
        .simulate(Some(Method::ActiveStiffness), |_| {})
        .unwrap()
        .summary;
    let toward = |sum: &multipoint::Summary| sum.points[0].final_displacement[0];
    assert!(!paper.collided);
    assert!(
        toward(&paper) > 0.0 && toward(&paper) * 5.0 <= toward(&active),
        "{} vs {}",
        toward(&paper),
        toward(&active)
    );
    assert!(paper.points[0].min_distance.unwrap() > 0.0);
}

/// The spatial demo: the point nearest the post targets one row; a push on it moves it
/// toward the post at least 5x less under the method than under active stiffness, and
/// the arm does not collide.
#[test]
fn spatial_post_push_moves_5x_less_and_does_not_collide() {
    let s = scenario("iiwa14_obstacle.toml");
    let solved = s.solve(Some(Method::Paper)).unwrap();
    assert!(solved.solution.realizable, "6 + 1 rows on 7 joints");
    assert_eq!(solved.rows[0], vec![0]);
    let paper = s.simulate(Some(Method::Paper), |_| {}).unwrap().summary;
    let active = s
        .simulate(Some(Method::ActiveStiffness), |_| {})
        .unwrap()
        .summary;
    let toward = |sum: &multipoint::Summary| sum.points[0].final_displacement[0];
    println!(
        "toward the post: method {:.4} m, active stiffness {:.4} m",
        toward(&paper),
        toward(&active)
    );
    assert!(!paper.collided);
    assert!(toward(&paper) * 5.0 <= toward(&active));
}

#[test]
fn obstacle_errors_name_the_field() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("robots/scenarios/planar8_obstacle.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    let bad = |t: String| {
        Scenario::from_toml(&t, &path)
            .and_then(|s| s.solve(None))
            .unwrap_err()
            .to_string()
    };
    let missing = bad(text.replace("../meshes/pillar.stl", "../meshes/nothing.stl"));
    assert!(missing.contains("nothing.stl"), "{missing}");
    let nan = bad(text.replace("xyz = [0.541, 0.2493, 0.0]", "xyz = [0.541, nan, 0.0]"));
    assert!(nan.contains("pillar"), "{nan}");
    let two = bad(text.replace(
        "mesh = \"../meshes/pillar.stl\"",
        "mesh = \"../meshes/pillar.stl\"\nsphere = 0.1",
    ));
    assert!(
        two.contains("[[obstacle]] 'pillar'") && two.contains("exactly one"),
        "{two}"
    );
    let within = bad(text.replace("within = 0.06", "within = -1.0"));
    assert!(within.contains("[obstacle_policy] within"), "{within}");
}

/// An obstacle already penetrating a link loads, and the report warns about it.
#[test]
fn penetrating_obstacle_is_a_warning() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("robots/scenarios/planar8_obstacle.toml");
    let text = std::fs::read_to_string(&path)
        .unwrap()
        .replace("xyz = [0.541, 0.2493, 0.0]", "xyz = [0.541, 0.33, 0.0]");
    let report = Scenario::from_toml(&text, &path)
        .unwrap()
        .solve(None)
        .unwrap();
    assert!(
        report
            .warnings
            .iter()
            .any(|w| w.contains("penetrates") && w.contains("pillar")),
        "{:?}",
        report.warnings
    );
    assert!(report.chosen_points[0].distance < 0.0);
}

/// Fig. 7 with contact: active stiffness leaves the link-4 point unrestrained and the
/// push takes it onto the pillar, which stops it: a contact force of the order of the
/// push, a penetration of the order of force over contact stiffness (20 N / 1e5 N/m =
/// 0.2 mm; under 1 mm), the point resting about the 4 cm gap below its start. Fig. 6:
/// the method keeps the arm off the pillar (no contact force at all).
#[test]
fn the_pillar_stops_active_stiffness_and_the_method_stays_off_it() {
    let s = scenario("planar8_two_point.toml");
    let active = s
        .simulate(Some(Method::ActiveStiffness), |_| {})
        .unwrap()
        .summary;
    let force = active.peak_contact_force.expect("contact is on by default");
    let pen = active.peak_penetration.unwrap();
    println!("active stiffness: {force:.2} N, {:.3} mm", 1e3 * pen);
    assert!(active.collided);
    assert!((5.0..100.0).contains(&force), "{force} N");
    assert!(pen > 0.0 && pen < 1e-3, "{pen} m");
    assert!(active.points[0].min_distance.unwrap() > -1e-3);
    let toward = -active.points[0].final_displacement[1];
    assert!(
        (0.03..0.06).contains(&toward),
        "stopped near the 4 cm gap: {toward} m"
    );
    let paper = s.simulate(Some(Method::Paper), |_| {}).unwrap().summary;
    assert!(!paper.collided);
    assert_eq!(paper.peak_contact_force, Some(0.0));
    // Switched off, the arm goes through the pillar as before.
    let through = s
        .simulate_with(Some(Method::ActiveStiffness), 1.0, Some(false), |_| {})
        .unwrap()
        .summary;
    assert!(through.peak_contact_force.is_none());
    assert!(through.points[0].min_distance.unwrap() < -1e-2);
}
