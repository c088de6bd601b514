//! Kinematic Hessians against central finite differences of the analytic Jacobian
//! (STYLE.md recipe: central h = 1e-6, rel. tol. 1e-6), on random trees (revolute,
//! continuous, prismatic, fixed and mimic joints) and on a chain deeper than the
//! function's stack buffer; plus the symmetry of the linear rows.

mod common;

use common::{FD_STEP, FD_TOL, TreeSpec, integrate, long_chain_urdf, tree_spec};
use kinematics::{
    Chain, Data, Frame, LinkId, LinkPoint, LoadOptions, Robot, fk, hessian, jacobian,
};
use nalgebra::{Matrix6xX, Vector3};
use proptest::prelude::*;

/// Agreement of two evaluations of the same second derivative that differ only by the
/// order of the sums (round-off of a few dozen products) [-].
const SYMMETRY_TOL: f64 = 1e-12;

fn jacobian_at(chain: &Chain, q: &[f64], point: &LinkPoint) -> Matrix6xX<f64> {
    let mut data = Data::new(chain);
    let poses = fk(chain, &mut data, q).unwrap();
    jacobian(chain, poses, point, Frame::LocalWorldAligned).unwrap()
}

/// `(J(q + h e_k) - J(q - h e_k)) / 2h` for every k.
fn fd_hessian(chain: &Chain, q: &[f64], point: &LinkPoint) -> Vec<Matrix6xX<f64>> {
    let n = chain.nq();
    (0..n)
        .map(|k| {
            let mut dq = vec![0.0; n];
            dq[k] = FD_STEP;
            let plus = jacobian_at(chain, &integrate(q, &dq), point);
            dq[k] = -FD_STEP;
            let minus = jacobian_at(chain, &integrate(q, &dq), point);
            (plus - minus) / (2.0 * FD_STEP)
        })
        .collect()
}

fn check(chain: &Chain, q: &[f64], point: &LinkPoint) -> Result<(), TestCaseError> {
    let mut data = Data::new(chain);
    let poses = fk(chain, &mut data, q).unwrap();
    let h = hessian(chain, poses, point).map_err(|e| TestCaseError::fail(e.to_string()))?;
    let fd = fd_hessian(chain, q, point);
    let scale = h.iter().map(|m| m.amax()).fold(1.0, f64::max);
    for (k, (a, b)) in h.iter().zip(&fd).enumerate() {
        prop_assert!(
            (a - b).amax() <= FD_TOL * scale,
            "d J / d q_{}: analytic\n{}finite differences\n{}",
            k,
            a,
            b
        );
    }
    // Linear rows: second derivatives of the position, symmetric in (k, c).
    for k in 0..chain.nq() {
        for c in 0..chain.nq() {
            for r in 0..3 {
                prop_assert!(
                    (h[k][(r, c)] - h[c][(r, k)]).abs() <= SYMMETRY_TOL * scale,
                    "row {} not symmetric in ({}, {})",
                    r,
                    k,
                    c
                );
            }
        }
    }
    Ok(())
}

fn check_tree(spec: &TreeSpec) -> Result<(), TestCaseError> {
    let robot = Robot::from_urdf_str(&spec.urdf(), &LoadOptions::default())
        .map_err(|e| TestCaseError::fail(e.to_string()))?;
    let chain = robot
        .chain(
            &TreeSpec::link_name(spec.base),
            &TreeSpec::link_name(spec.tip),
        )
        .map_err(|e| TestCaseError::fail(e.to_string()))?;
    let q = &spec.q[..chain.nq()];
    for &(link, offset) in &spec.points {
        let point = LinkPoint::new(LinkId(link), Vector3::from(offset));
        if chain.link(point.link).is_err() {
            continue;
        }
        check(&chain, q, &point)?;
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 128, ..ProptestConfig::default() })]

    #[test]
    fn random_trees_match_finite_differences_of_the_jacobian(spec in tree_spec(20)) {
        check_tree(&spec)?;
    }
}

/// 80 segments: past the 64 kept on the stack, so the heap path runs too.
#[test]
fn deep_chain_matches_finite_differences() {
    let n = 80;
    let robot = Robot::from_urdf_str(&long_chain_urdf(n), &LoadOptions::default()).unwrap();
    let chain = robot.chain("l0", &format!("l{n}")).unwrap();
    let q: Vec<f64> = (0..n).map(|i| 0.05 * (i as f64).sin()).collect();
    let tip = LinkPoint::new(chain.tip(), Vector3::new(0.02, -0.01, 0.03));
    check(&chain, &q, &tip).unwrap();
}

#[test]
fn wrong_output_sizes_are_errors() {
    let robot =
        Robot::from_urdf_str(&common::planar_urdf(3, 0.2), &LoadOptions::default()).unwrap();
    let chain = robot.chain("base_link", "link3").unwrap();
    let mut data = Data::new(&chain);
    let poses = fk(&chain, &mut data, &[0.0; 3]).unwrap();
    let tip = LinkPoint::new(chain.tip(), Vector3::zeros());
    let mut few = vec![Matrix6xX::zeros(3); 2];
    assert!(kinematics::hessian_into(&chain, poses, &tip, &mut few).is_err());
    let mut narrow = vec![Matrix6xX::zeros(2); 3];
    assert!(kinematics::hessian_into(&chain, poses, &tip, &mut narrow).is_err());
}
