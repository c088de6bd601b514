//! Salisbury's active stiffness baseline.

use testkit::arms::{self, Rng, Targets};

use approx::assert_relative_eq;
use nalgebra::{DMatrix, DVector};
use proptest::prelude::*;
use solver::{Method, Workspace};

#[test]
fn paper_baseline_contact_is_stiffer() {
    // METHOD.md sec. 4 / the paper's Fig. 5: active stiffness gives (C*^-1 + C_o^-1)^-1 f
    // = +0.5 cm, -2.5 cm for f = [10, -10, 0] N.
    let arms = arms::paper_arm(&[]);
    let c_o = DVector::from_row_slice(&[0.001, 0.005, 0.006]);
    let targets = Targets {
        target_compliance: DMatrix::from_diagonal(&DVector::from_row_slice(&[0.001, 0.005, 0.005])),
        object_stiffness: Some(DMatrix::from_diagonal(&c_o.map(|c| 1.0 / c))),
        weights: DVector::from_element(3, 1.0),
    };
    let p = arms::problem(&arms, &targets);
    let s = solver::solve(&p, &arms.view(), Method::ActiveStiffness).unwrap();
    assert_eq!(s.method, Method::ActiveStiffness);
    assert!(s.realizable && s.rank == 3);
    let dx = s.evaluation.true_compliance.unwrap() * DVector::from_row_slice(&[10.0, -10.0, 0.0]);
    assert_relative_eq!(
        dx,
        DVector::from_row_slice(&[0.005, -0.025, 0.0]),
        epsilon = 1e-9
    );
    // The paper's model (25) at this K_j: K*_c + K_o, so G = ||K_o||_F.
    let k_o = p.object_stiffness().unwrap();
    assert_relative_eq!(
        s.model_stiffness,
        &s.target_stiffness + k_o,
        epsilon = 1e-6,
        max_relative = 1e-9
    );
    assert_relative_eq!(s.residual, k_o.norm(), max_relative = 1e-9);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn one_point_contact_compliance_is_parallel_springs(seed: u64, spatial: bool, subset: bool) {
        // Arm K*_c in parallel with the object K_o: C_true = (K*_c + K_o)^-1 on the
        // targeted rows (restricted to those rows of the task frame).
        let mut rng = Rng::new(seed);
        let n = rng.index(if spatial { 6 } else { 3 }, 10);
        let arms = if spatial {
            arms::random_spatial(&mut rng, n, 0, subset)
        } else {
            arms::random_planar(&mut rng, n, 0, subset)
        };
        prop_assume!(solver::pseudo_inverse(&arms.jm, 1e-6).1 == arms.l && arms::well_conditioned(&arms));
        let targets = arms::random_targets(&mut rng, &arms, true);
        let p = arms::problem(&arms, &targets);
        let s = solver::active_stiffness(&p, &arms.view(), &mut Workspace::new()).unwrap();
        prop_assert!(s.realizable);
        let rows = &arms.contact_task_rows;
        let k_o = p.object_stiffness().unwrap();
        // Full task-space stiffness: K*_c on the targeted rows (zero elsewhere) plus K_o;
        // the targeted rows of its inverse are what the contact shows.
        let mut k_full = k_o.clone();
        for (i, &ri) in rows.iter().enumerate() {
            for (j, &rj) in rows.iter().enumerate() {
                k_full[(ri, rj)] += s.target_stiffness[(i, j)];
            }
        }
        let c_full = k_full.try_inverse().unwrap();
        let expected = c_full.select_rows(rows.iter()).select_columns(rows.iter());
        let c_true = s.evaluation.true_compliance.unwrap();
        prop_assert!((&c_true - &expected).norm() <= 1e-7 * expected.norm(), "{} vs {}", c_true, expected);
    }
}
