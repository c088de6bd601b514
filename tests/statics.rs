//! The nonlinear static equilibrium (`Scenario::statics`) against the closed-chain
//! simulation and the linear statics, on the shipped scenarios: agreement with every
//! settled run whose equilibrium fixes the points, under every method, with `K_j`
//! re-solved (the files' default) and held; the linear limit (first order equal to
//! `C_true f`, the deviation growing like the force: a second-order term); and an
//! equilibrium that does not depend on the damping.

use multipoint::solver::Method;
use multipoint::{Scenario, StaticsReport, Summary};
use nalgebra::DVector;

/// Agreement of a settled simulation with the equilibrium [-]: the 0.1 %, and
/// what `settled` guarantees (less than 0.1 % of the motion still to come).
const AGREEMENT: f64 = 1e-3;

const SHIPPED: [&str; 7] = [
    "planar8_contact.toml",
    "planar8_two_point.toml",
    "planar8_obstacle.toml",
    "planar8_free_end.toml",
    "planar3_overdetermined.toml",
    "iiwa14_elbow.toml",
    "iiwa14_obstacle.toml",
];

fn path(name: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("robots/scenarios")
        .join(name)
}

fn scenario(name: &str) -> Scenario {
    Scenario::load(path(name)).unwrap()
}

/// The shipped scenario with `K_j` held (`[simulation] resolve = false`).
fn held(name: &str) -> Scenario {
    let text = std::fs::read_to_string(path(name)).unwrap();
    let text = text.replace("[simulation]\n", "[simulation]\nresolve = false\n");
    Scenario::from_toml(&text, &path(name)).unwrap()
}

/// Every point's displacement stacked, from the equilibrium and from the run's end.
fn stacked(report: &StaticsReport, summary: &Summary) -> (DVector<f64>, DVector<f64>) {
    let a: Vec<f64> = report
        .points
        .iter()
        .flat_map(|p| p.displacement.clone())
        .collect();
    let b: Vec<f64> = summary
        .points
        .iter()
        .flat_map(|p| p.final_displacement.clone())
        .collect();
    (DVector::from_vec(a), DVector::from_vec(b))
}

/// Statics against simulate for every method of `s`; returns how many pairs were
/// compared (settled, converged, points determined) and asserts each to [`AGREEMENT`].
/// The others are printed with what the statics says of them.
fn compare(name: &str, s: &Scenario) -> usize {
    let mut compared = 0;
    for method in Method::ALL {
        let eq = s.statics(Some(method), 1.0, None).unwrap();
        let out = s.simulate(Some(method), |_| {}).unwrap();
        let (mut equilibrium, simulated) = stacked(&eq, &out.summary);
        let mut determined = eq.equilibrium.singular.iter().all(|d| d.points_determined);
        // A run cannot rest at an unstable equilibrium (a saddle Newton found near q):
        // it is held to the stable one the statics list beside it.
        if !eq.equilibrium.stable
            && let Some(stable) = eq.equilibrium.equilibria.iter().find(|e| e.stable)
        {
            equilibrium = DVector::from_iterator(
                equilibrium.len(),
                stable
                    .displacements
                    .iter()
                    .flat_map(|(_, d)| d.iter())
                    .copied(),
            );
            determined = stable.singular.iter().all(|d| d.points_determined);
        }
        let deviation = (&simulated - &equilibrium).norm() / equilibrium.norm();
        let comparable = out.summary.settled && eq.equilibrium.converged && determined;
        println!(
            "{name} {} [{}]: settled {}, equilibrium {} ({} iterations), determined {determined}: deviation {deviation:.2e}",
            method.name(),
            eq.gains,
            out.summary.settled,
            if eq.equilibrium.converged {
                "found"
            } else {
                "not found"
            },
            eq.equilibrium.iterations
        );
        println!(
            "  stable {}, negative {:?}, unique {}, equilibria {:?}",
            eq.equilibrium.stable,
            eq.equilibrium
                .negative
                .iter()
                .map(|d| d.stiffness)
                .collect::<Vec<_>>(),
            eq.equilibrium.unique,
            eq.equilibrium
                .equilibria
                .iter()
                .map(|e| (e.search.name(), e.stable, e.min_stiffness))
                .collect::<Vec<_>>()
        );
        if comparable {
            assert!(
                deviation <= AGREEMENT,
                "{name} {}: the settled run ends {deviation:.2e} away from the equilibrium",
                method.name()
            );
            compared += 1;
        }
    }
    compared
}

/// Where the simulation settled and the equilibrium fixes the points, they agree to
/// 0.1 % (the re-solved `K_j` of the files). Where the equilibrium does not fix them (a
/// direction without stiffness moves them: a family of equilibria, and the run rests on
/// one member) or no equilibrium exists (a `K_j(q)` that jumps, near a singular
/// configuration), the statics says so, and the run is not held to it.
#[test]
fn statics_agrees_with_every_settled_run_where_the_points_are_determined() {
    // Every shipped run simulated until settled: 17 s on one core at the test profile's
    // opt-level, so the files are shared out over two threads (the machines have two
    // cores), alternately, which balances the 8-link and the iiwa files.
    let compared: usize = std::thread::scope(|scope| {
        let halves: Vec<_> = (0..2)
            .map(|half| {
                scope.spawn(move || {
                    SHIPPED
                        .iter()
                        .skip(half)
                        .step_by(2)
                        .map(|n| compare(n, &scenario(n)))
                        .sum::<usize>()
                })
            })
            .collect();
        halves
            .into_iter()
            .map(|h| h.join().unwrap_or_else(|e| std::panic::resume_unwind(e)))
            .sum()
    });
    // Of the 28 pairs 13 are settled with their points determined: on the 8-link cases
    // with a link-4 point the re-solved paper and free-end K_j leave a direction without
    // stiffness that moves the points, active stiffness leaves the points unrestrained
    // (on the contact-only case too), exact's K_j jumps where the load straightens links
    // 6-8; active stiffness on the iiwa creeps along the post past 2 s.
    assert!(compared >= 13, "only {compared} pairs compared");
}

/// With `K_j` held (the same `K_j` in both), every method on the two-point and spatial
/// cases has a potential, and the settled runs sit at its minimum.
#[test]
fn statics_agrees_with_settled_runs_with_held_gains() {
    let mut compared = 0;
    for name in [
        "planar8_two_point.toml",
        "iiwa14_elbow.toml",
        "planar3_overdetermined.toml",
    ] {
        let s = held(name);
        let eq = s.statics(Some(Method::Exact), 1.0, None).unwrap();
        assert!(
            eq.equilibrium.conservative,
            "{name}: held K_j and pure forces have a potential"
        );
        compared += compare(name, &s);
    }
    assert!(compared >= 10, "only {compared} pairs compared");
}

/// As the force goes to zero the equilibrium approaches `C_true f` (first order), and
/// the relative deviation shrinks in proportion to the force (the absolute one like its
/// square: the second-order term). Doubling the force doubles the relative deviation,
/// to 10 % (the third-order term at these forces).
#[test]
fn statics_tends_to_the_linear_statics_with_a_second_order_term() {
    for (name, method, s) in [
        (
            "planar8_contact.toml",
            Method::ActiveStiffness,
            scenario("planar8_contact.toml"),
        ),
        (
            "planar8_two_point.toml",
            Method::Exact,
            held("planar8_two_point.toml"),
        ),
        (
            "iiwa14_elbow.toml",
            Method::Paper,
            scenario("iiwa14_elbow.toml"),
        ),
    ] {
        let deviation = |scale: f64| {
            let r = s.statics(Some(method), scale, None).unwrap();
            assert!(r.equilibrium.converged, "{name} at {scale}");
            let (mut num, mut den) = (0.0, 0.0);
            for p in &r.points {
                // The targeted rows: C_true f says nothing of the others.
                let linear = p.linear.as_ref().expect("bounded");
                for &row in &p.rows {
                    let (a, b) = (p.displacement[row], linear[row]);
                    num += (a - b) * (a - b);
                    den += b * b;
                }
            }
            (num / den).sqrt()
        };
        let (small, double) = (deviation(1e-3), deviation(2e-3));
        println!(
            "{name} {}: deviation {small:.3e} at 1e-3 of the force, {double:.3e} at 2e-3",
            method.name()
        );
        assert!(small < 1e-2, "{name}: first order off by {small}");
        let ratio = double / small;
        assert!(
            (1.8..2.2).contains(&ratio),
            "{name}: ratio {ratio}, not a second-order term"
        );
    }
}

/// The damping changes how a run gets to its equilibrium, not where it is: modal
/// damping at ratios 0.4, 0.7 and 1.5 (three different `B_j`) ends at the same
/// displacements, the statics' (which knows no damping).
#[test]
fn equilibrium_does_not_depend_on_the_damping() {
    let name = "iiwa14_elbow.toml";
    let text = std::fs::read_to_string(path(name)).unwrap();
    let eq = scenario(name)
        .statics(Some(Method::Exact), 1.0, None)
        .unwrap();
    let mut ends = Vec::new();
    let mut dampings = Vec::new();
    for ratio in [0.4, 0.7, 1.5] {
        let t = text.replace(
            "[simulation]\n",
            &format!("[simulation]\ndamping_ratio = {ratio}\n"),
        );
        let s = Scenario::from_toml(&t, &path(name)).unwrap();
        let out = s.simulate(Some(Method::Exact), |_| {}).unwrap();
        assert!(out.summary.settled, "ratio {ratio}: not settled");
        let (e, sim) = stacked(&eq, &out.summary);
        let d = (&sim - &e).norm() / e.norm();
        println!("ratio {ratio}: {d:.2e} from the equilibrium");
        assert!(d <= AGREEMENT, "ratio {ratio}: {d}");
        ends.push(sim);
        dampings.push(out.damping);
    }
    assert!(
        (&dampings[0] - &dampings[2]).norm() > 0.5 * dampings[1].norm(),
        "the three runs damp differently"
    );
    for end in &ends[1..] {
        assert!((end - &ends[0]).norm() <= AGREEMENT * ends[0].norm());
    }
}

/// The contact-only spatial case: the iiwa presses its flange on the object (6 task rows
/// on 7 joints, so the paper's `K_j` has rank 6 and the unloaded `K_theta` leaves the
/// elbow's self-motion without stiffness), `K_j` held, a 10 N pull off the object with
/// 1 N sideways at the flange: the load preloads `K_j`, and the self-motion's curvature
/// turns that preload into a negative stiffness.
fn contact_only(scale_note: &str) -> Scenario {
    let text = contact_only_text();
    assert!(
        text.contains("at = \"contact\""),
        "{scale_note}: the force is moved"
    );
    Scenario::from_toml(&text, &path("iiwa14_contact_only.toml")).unwrap()
}

/// The scenario text of [`contact_only`].
fn contact_only_text() -> String {
    let text = std::fs::read_to_string(path("iiwa14_elbow.toml")).unwrap();
    let cut = text.find("[[point]]").unwrap();
    let solver = text.find("[solver]").unwrap();
    format!(
        "{}{}",
        &text[..cut],
        &text[solver..].replace(
            "[[simulation.force]]\nat = \"elbow\"\nvalue = [10.0, 0.0, 0.0, 0.0, 0.0, 0.0]",
            "resolve = false\n[[simulation.force]]\nat = \"contact\"\nvalue = [0.0, 1.0, 10.0, 0.0, 0.0, 0.0]",
        )
    )
}

/// Near `q_d` the force balance of [`contact_only`] is a saddle (the case): the
/// statics find it (Newton from `q_d`, residual at the tolerance) at every force scale,
/// call it unstable with its negative-stiffness direction, list the stable equilibrium the
/// relaxation goes down to, and say that the equilibrium is not unique.
#[test]
fn a_saddle_near_q_d_is_an_unstable_equilibrium_and_the_equilibrium_is_not_unique() {
    let s = contact_only("saddle");
    let mut negative = Vec::new();
    for scale in [1.0, 0.1, 0.01] {
        let (r, eq) = s.equilibrium(Some(Method::Paper), scale, None).unwrap();
        println!("{}", r.summary());
        assert!(
            r.equilibrium.converged && r.equilibrium.conservative,
            "scale {scale}: {:?}",
            r.equilibrium.failure
        );
        assert!(r.equilibrium.residual <= r.equilibrium.residual_tolerance);
        assert_eq!(
            r.equilibrium.search.name(),
            "newton",
            "scale {scale}: the branch from q_d"
        );
        assert!(
            !r.equilibrium.stable,
            "scale {scale}: a saddle is not stable"
        );
        let n = &r.equilibrium.negative[0];
        assert!(n.stiffness < 0.0 && r.equilibrium.min_stiffness == n.stiffness);
        // The direction without stiffness of the unloaded K_theta that the load acts on.
        assert!(
            !r.equilibrium.unique && r.equilibrium.uniqueness.is_some(),
            "scale {scale}"
        );
        assert_eq!(eq.loaded_free.len(), 1, "scale {scale}: one self-motion");
        let free = &eq.loaded_free[0];
        assert!(
            free.unloaded_stiffness.abs()
                <= r.equilibrium.without_stiffness * eq.joint_stiffness.amax()
        );
        // The saddle's buckling direction is that self-motion, turned by the load (by
        // O(load): at 0.01 of it, 0.2 % of the joint displacement, cos > 0.99).
        let cos = n.direction.dot(&free.direction).abs();
        println!("scale {scale}: cos(negative, unloaded free) = {cos:.5}");
        if scale <= 0.01 {
            assert!(cos >= 0.99, "scale {scale}: cos {cos}");
        }
        // The relaxation went downhill to a distinct, stable equilibrium.
        assert!(r.equilibrium.equilibria.len() >= 2, "scale {scale}");
        assert_eq!(r.equilibrium.equilibria[0].q, r.equilibrium.q);
        let other = &r.equilibrium.equilibria[1];
        assert!(other.stable && other.negative.is_empty(), "scale {scale}");
        assert!(other.residual <= r.equilibrium.residual_tolerance);
        negative.push(n.stiffness);
    }
    // The negative stiffness is the preload `K_j dq` (linear in the load) times the
    // self-motion's curvature: proportional to the load, up to a second-order term of the
    // relative size of the joint displacement (at most 1e-2 rad at 0.1 of the load, so
    // 10 % of the ratio is a bound a second-order term cannot reach, a first-order law
    // can).
    let ratio = negative[1] / negative[2];
    assert!(
        (ratio - 10.0).abs() <= 1.0,
        "negative stiffness at 0.1 / at 0.01 of the load: {ratio}"
    );
}

/// Where the 6 contact rows and the elbow row fix all 7 joints (the shipped spatial
/// case), the unloaded `K_theta` has full rank under the paper's and the exact method:
/// one equilibrium, stable, with no direction of negative stiffness, and unique.
#[test]
fn a_fully_restrained_chain_has_one_stable_equilibrium() {
    let s = held("iiwa14_elbow.toml");
    for method in [Method::Paper, Method::Exact] {
        let r = s.statics(Some(method), 1.0, None).unwrap();
        assert!(r.equilibrium.converged && r.equilibrium.stable, "{method}");
        assert!(
            r.equilibrium.negative.is_empty() && r.equilibrium.singular.is_empty(),
            "{method}"
        );
        assert!(
            r.equilibrium.unique && r.equilibrium.uniqueness.is_none(),
            "{method}: {:?}",
            r.equilibrium.uniqueness
        );
        assert_eq!(r.equilibrium.equilibria.len(), 1, "{method}");
    }
}

/// `s` with `[command] self_motion_stiffness = "default"` (the self-motion stiffness
/// `k_n N N^T` of issue 16, `k_n` the targets' mean joint stiffness) added to its text,
/// and its run lasting `duration` [s] instead of the shipped 2 s.
fn with_self_motion(text: &str, origin: &std::path::Path, duration: f64) -> Scenario {
    assert!(text.contains("duration = 2.0"), "{}", origin.display());
    let text = text.replace("duration = 2.0", &format!("duration = {duration:?}"));
    let text = format!("{text}\n[command]\nself_motion_stiffness = \"default\"\n");
    Scenario::from_toml(&text, origin).unwrap()
}

/// The paper's cases that have a direction without stiffness (the 8-link two-point case
/// under 10 N, whose re-solved `K_j` leaves one and whose force balance near `q_d` is a
/// saddle, with and without the pillar's obstacle point; the spatial contact-only case, where the load buckles the elbow's
/// self-motion) have none once the self-motion stiffness is on: the statics find one
/// equilibrium, stable (no negative-stiffness direction), unique, with every point
/// determined, and the simulation settles there (to [`AGREEMENT`], the bound the
/// shipped cases meet). Without it the same statics report what is missing, so the
/// option is what changes the answer.
///
/// Two things make this hold: the self-motion directions are decided smoothly
/// (`solver::rank_weight`: the planar case's equilibrium lies next to the stretched
/// configuration of links 5-7, where `A` loses a rank and a hard cut made `K_j(q)` jump
/// by `k_n`), and the modal damping is computed with the self-motion stiffness in
/// `K_theta` (`control::linearise`; without it the self-motion, stiff but seen as free,
/// was damped at the slowest mode's rate and the run still moved at 0.07 m/s at 6 s).
#[test]
fn the_self_motion_stiffness_gives_the_paper_cases_one_stable_equilibrium() {
    let two_point = path("planar8_two_point.toml");
    let contact = path("iiwa14_contact_only.toml");
    let cases = [
        // The shipped 2 s.
        (
            "planar8_two_point",
            std::fs::read_to_string(&two_point).unwrap(),
            two_point.clone(),
            2.0,
        ),
        // The same arm with the pillar's obstacle point (re-selected at every q).
        (
            "planar8_obstacle",
            std::fs::read_to_string(path("planar8_obstacle.toml")).unwrap(),
            path("planar8_obstacle.toml"),
            2.0,
        ),
        // Without the elbow point the iiwa's slowest modes are slower: at 2 s the run
        // is 5e-5 from the equilibrium and still moving more than the settling rule's
        // 0.1 %; by 6 s it is still.
        (
            "iiwa14_contact_only",
            contact_only_text(),
            contact.clone(),
            6.0,
        ),
    ];
    for (name, text, origin, duration) in &cases {
        let without = Scenario::from_toml(text, origin).unwrap();
        let before = without.statics(Some(Method::Paper), 1.0, None).unwrap();
        // The starting point: something is missing without the option.
        assert!(
            !before.equilibrium.unique
                || !before.equilibrium.stable
                || !before.equilibrium.singular.is_empty(),
            "{name}: without the self-motion stiffness the case is already determined"
        );
        let s = with_self_motion(text, origin, *duration);
        let r = s.statics(Some(Method::Paper), 1.0, None).unwrap();
        println!("{name}: {}", r.summary());
        assert!(
            r.equilibrium.converged,
            "{name}: {:?}",
            r.equilibrium.failure
        );
        // Converged: the residual within its tolerance, or (the statics' documented
        // alternative, `note`) Newton's next step moving the points by at most 1e-4 of
        // their displacement. The second is what the planar case meets: its equilibrium
        // lies 0.01 rad from the distal links' stretched (singular) configuration, where
        // the re-solved K_j(q) is steep.
        assert!(
            r.equilibrium.residual <= r.equilibrium.residual_tolerance
                || r.equilibrium.note.is_some(),
            "{name}: residual {:.3e} above {:.3e} without a note",
            r.equilibrium.residual,
            r.equilibrium.residual_tolerance
        );
        assert!(
            r.equilibrium.stable && r.equilibrium.negative.is_empty(),
            "{name}: negative stiffness {:?}",
            r.equilibrium
                .negative
                .iter()
                .map(|d| d.stiffness)
                .collect::<Vec<_>>()
        );
        // No direction without stiffness at all, so none that leaves a point undetermined.
        assert!(
            r.equilibrium.singular.is_empty(),
            "{name}: a direction without stiffness remains (points determined: {:?})",
            r.equilibrium
                .singular
                .iter()
                .map(|d| d.points_determined)
                .collect::<Vec<_>>()
        );
        assert!(
            r.equilibrium.unique,
            "{name}: {:?}",
            r.equilibrium.uniqueness
        );
        assert_eq!(r.equilibrium.equilibria.len(), 1, "{name}: one equilibrium");
        let out = s.simulate(Some(Method::Paper), |_| {}).unwrap();
        let (equilibrium, simulated) = stacked(&r, &out.summary);
        let deviation = (&simulated - &equilibrium).norm() / equilibrium.norm();
        println!(
            "{name}: settled {}, deviation {deviation:.2e}",
            out.summary.settled
        );
        assert!(out.summary.settled, "{name}: the run did not settle");
        assert!(
            deviation <= AGREEMENT,
            "{name}: the settled run ends {deviation:.2e} away from the equilibrium"
        );
    }
}
