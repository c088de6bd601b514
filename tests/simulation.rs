//! The closed-chain simulation against the linear statics of the solver's evaluation, and
//! the paper's results (Figs. 4-7), on the shipped `planar8` scenarios.

use multipoint::solver::Method;
use multipoint::{Outcome, Scenario};
use nalgebra::DVector;

fn scenario(name: &str) -> Scenario {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("robots/scenarios")
        .join(name);
    Scenario::load(path).unwrap()
}

/// The simulated final displacement over the targeted rows of the run's points.
fn simulated(out: &Outcome) -> DVector<f64> {
    let last = out.trace.displacement.last().unwrap();
    let rows: Vec<f64> = out
        .points
        .iter()
        .enumerate()
        .flat_map(|(i, p)| p.frame.rows.iter().map(move |r| last[i][r]))
        .collect();
    DVector::from_vec(rows)
}

/// Relative deviation of the simulated steady state from `C_true f` with the scenario's
/// force scaled to `newtons` in magnitude.
fn deviation(s: &Scenario, method: Method, newtons: f64) -> f64 {
    let f = &s.file.simulation.as_ref().unwrap().forces[0].value;
    let scale = newtons / DVector::from_column_slice(f).norm();
    let out = s.simulate_scaled(Some(method), scale, |_| {}).unwrap();
    let predicted = out.statics().expect("bounded");
    let got = simulated(&out);
    (&got - &predicted).norm() / predicted.norm()
}

#[test]
fn one_newton_at_the_contact_matches_linear_statics() {
    let s = scenario("planar8_contact.toml");
    for method in [Method::Paper, Method::ActiveStiffness] {
        let e = deviation(&s, method, 1.0);
        assert!(e < 0.01, "{}: deviation {e}", method.name());
    }
}

/// With the link-4 point the arm's joints move about 7x more than the point (joints 5-8
/// hold the contact still while joints 1-4 move link 4), so the geometric second-order
/// terms reach ~10 % of the displacement at 1 N already. The deviation is that nonlinearity
/// and nothing else: it falls in proportion to the force (quadratic terms) and is below
/// 1 % at 0.1 N.
#[test]
fn link_point_force_matches_linear_statics_up_to_second_order() {
    let s = scenario("planar8_two_point.toml");
    for method in [Method::Paper, Method::Exact] {
        let small = deviation(&s, method, 0.1);
        let large = deviation(&s, method, 1.0);
        println!(
            "{}: deviation {small:.3e} at 0.1 N, {large:.3e} at 1 N",
            method.name()
        );
        assert!(
            small < 0.01,
            "{}: deviation {small} at 0.1 N",
            method.name()
        );
        let ratio = large / small;
        assert!(
            (6.0..16.0).contains(&ratio),
            "{}: deviation does not scale like a second-order term: ratio {ratio}",
            method.name()
        );
    }
}

/// Figs. 4 and 5: f = [10, -10, 0] N at the contact moves it (+1 cm, -5 cm) under the
/// method and half that under active stiffness control.
#[test]
fn paper_contact_point_results() {
    let s = scenario("planar8_contact.toml");
    let d = |m| {
        let out = s.simulate(Some(m), |_| {}).unwrap();
        out.summary
            .points
            .last()
            .unwrap()
            .final_displacement
            .clone()
    };
    let paper = d(Method::Paper);
    let active = d(Method::ActiveStiffness);
    // 10 N is past the linear range: the nonlinear deviation is a few per cent (the
    // `reproduce` table states it), so "holds" means within 5 %.
    let close = |got: f64, want: f64| (got - want).abs() <= 0.05 * want.abs();
    assert!(
        close(paper[0], 0.010) && close(paper[1], -0.050),
        "method: {paper:?}"
    );
    assert!(
        close(active[0], 0.005) && close(active[1], -0.025),
        "active stiffness: {active:?}"
    );
}

/// Figs. 6 and 7: f = [-10, -10, 0] N at the link-4 point (its frame; its -y points at the
/// obstacle) barely moves it toward the obstacle under the method, and far under active
/// stiffness control, which leaves the point unrestrained.
#[test]
fn paper_link_point_results() {
    let s = scenario("planar8_two_point.toml");
    let toward = |m| {
        let out = s.simulate(Some(m), |_| {}).unwrap();
        -out.summary.points[0].final_displacement[1]
    };
    let paper = toward(Method::Paper);
    let active = toward(Method::ActiveStiffness);
    println!("toward the obstacle: method {paper:.4} m, active stiffness {active:.4} m");
    assert!(paper > 0.0 && paper < 0.012, "method: {paper}");
    assert!(
        paper <= active / 5.0,
        "method {paper} vs active stiffness {active}"
    );
}

/// Every shipped scenario, run under its own method, reports `settled` with the slowest
/// time constant of its linearised chain, and settles: these are steady-state
/// experiments (2 s, or 1 s for the 3-link arm, against time constants of at most
/// 0.23 s with the modal damping or the contact case's 0.5 N m s/rad).
#[test]
fn every_shipped_scenario_settles_under_its_own_method() {
    for name in [
        "planar8_contact.toml",
        "planar8_two_point.toml",
        "planar8_obstacle.toml",
        "planar8_free_end.toml",
        "planar3_overdetermined.toml",
        "iiwa14_elbow.toml",
        "iiwa14_obstacle.toml",
    ] {
        let out = scenario(name).simulate(None, |_| {}).unwrap();
        let s = &out.summary;
        let tau = s.time_constant.expect("damped modes decay");
        println!(
            "{name}: settled {}, time constant {tau:.3} s of {} s",
            s.settled, s.duration
        );
        assert!(s.settled, "{name}: {:?}", s.settling);
        assert!(tau < s.duration / 4.0, "{name}: {tau} s");
    }
}

/// The creeping case: the two-point scenario under `exact` with `K_j` held and a
/// plain 0.5 N m s/rad, whose overdamped soft mode takes seconds (the issue measured
/// about 4 s; the chain linearised at the start, before the load softens it, says
/// 0.8 s): at 2 s the run is still moving, and says so.
#[test]
fn a_creeping_run_is_not_settled() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("robots/scenarios/planar8_two_point.toml");
    let text = std::fs::read_to_string(&path)
        .unwrap()
        .lines()
        .map(|l| {
            if l.starts_with("damping = ") {
                "damping = 0.5\nresolve = false\ncontact = false"
            } else {
                l
            }
        })
        .collect::<Vec<_>>()
        .join("\n");
    let s = Scenario::from_toml(&text, &path).unwrap();
    let out = s.simulate(Some(Method::Exact), |_| {}).unwrap();
    let summary = &out.summary;
    let tau = summary.time_constant.unwrap();
    println!("time constant {tau:.2} s, settling {:?}", summary.settling);
    assert!(!summary.settled);
    assert!(tau > 0.25 * summary.duration, "the slow mode: {tau} s");
    assert!(summary.settling.rates.joint_speed > summary.settling.rates.joint_speed_threshold);
    // And the equilibrium it creeps toward is the statics'.
    let eq = s.statics(Some(Method::Exact), 1.0, None).unwrap();
    assert!(eq.equilibrium.converged);
}
