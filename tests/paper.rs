//! The paper's numbers (METHOD.md section 4) on the shipped `planar8` scenarios, and the
//! deviation of the paper's multi-point model from the true closed chain (section 5).

use approx::assert_abs_diff_eq;
use multipoint::Scenario;
use multipoint::solver::Method;
use nalgebra::{DMatrix, DVector};

fn scenario(name: &str) -> Scenario {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("robots/scenarios")
        .join(name);
    Scenario::load(path).unwrap()
}

/// Statics of the closed chain under f = [10, -10, 0] N at the contact (Figs. 4 and 5).
#[test]
fn contact_displacement_paper_and_active_stiffness() {
    let s = scenario("planar8_contact.toml");
    let f = DVector::from_column_slice(&[10.0, -10.0, 0.0]);
    let paper = s.solve(Some(Method::Paper)).unwrap();
    let dx = paper.solution.evaluation.true_compliance.clone().unwrap() * &f;
    // C* f with C* = diag(0.001, 0.005, 0.005): +1 cm, -5 cm (Fig. 4).
    assert_abs_diff_eq!(
        dx,
        DVector::from_column_slice(&[0.010, -0.050, 0.0]),
        epsilon = 1e-12
    );
    let active = s.solve(Some(Method::ActiveStiffness)).unwrap();
    let dx = active.solution.evaluation.true_compliance.clone().unwrap() * &f;
    // (C*^-1 + C_o^-1)^-1 f: +0.5 cm, -2.5 cm (Fig. 5).
    assert_abs_diff_eq!(
        dx,
        DVector::from_column_slice(&[0.005, -0.025, 0.0]),
        epsilon = 1e-12
    );
}

/// One point: eq. (30) reduces to Salisbury's mapping of K*_c - K_o (METHOD.md sec. 3).
#[test]
fn one_point_is_salisbury_of_the_difference() {
    let s = scenario("planar8_contact.toml");
    let report = s.solve(Some(Method::Paper)).unwrap();
    // J_m, the contact Jacobian in the task frame, computed here from kinematics alone.
    let mut data = multipoint::kinematics::Data::new(&s.chain);
    let poses = multipoint::kinematics::fk(&s.chain, &mut data, &s.q).unwrap();
    let contact = s.model.contact().frame;
    let j = multipoint::kinematics::jacobian(
        &s.chain,
        poses,
        &contact.point,
        multipoint::kinematics::Frame::Oriented(contact.rotation),
    )
    .unwrap();
    let jm = s.space().project(&j);
    let k_star = DMatrix::from_diagonal(&DVector::from_column_slice(&[1000.0, 200.0, 200.0]));
    let k_o = s.model.object_stiffness().unwrap().clone();
    let expected = jm.transpose() * (k_star - k_o) * &jm;
    assert_abs_diff_eq!(report.solution.joint_stiffness, expected, epsilon = 1e-9);
}

/// Two points: the paper's model K meets K* exactly, but the true closed chain deviates
/// (METHOD.md sec. 5); `exact` removes the deviation. The numbers printed here are the
/// ones the README quotes.
#[test]
fn two_point_model_vs_true_closed_chain() {
    let s = scenario("planar8_two_point.toml");
    let paper = s.solve(Some(Method::Paper)).unwrap();
    assert!(
        paper.solution.realizable
            && paper.solution.evaluation.bounded
            && paper.solution.evaluation.stable
    );
    let k = paper.solution.model_stiffness.clone();
    let k_star = paper.solution.target_stiffness.clone();
    assert!(
        (&k - &k_star).norm() <= 1e-9 * k_star.norm(),
        "model K equals K*"
    );
    let error = paper.solution.evaluation.compliance_error.unwrap();
    println!("paper: ||C_true - C*|| / ||C*|| = {error:.4}");
    let c_true = paper.solution.evaluation.true_compliance.clone().unwrap();
    let c_star = k_star.clone().try_inverse().unwrap();
    let worst = (0..6)
        .map(|i| ((c_true[(i, i)] - c_star[(i, i)]) / c_star[(i, i)]).abs())
        .fold(0.0, f64::max);
    println!("paper: largest relative diagonal deviation {worst:.4}");
    // The deviation is real and of the order METHOD.md reports (around 10 %).
    assert!(error > 0.02 && error < 0.5, "deviation {error}");
    let exact = s.solve(Some(Method::Exact)).unwrap();
    assert!(exact.solution.evaluation.compliance_error.unwrap() < 1e-9);
}
