//! The mass matrix against Pinocchio 4.1 and against RNEA.

mod common;

use approx::assert_relative_eq;
use common::{FIXTURE_ROBOTS, FIXTURE_TOL, Rng, chain, fixture};
use dynamics::{Data, Model, crba, rnea};
use kinematics::{LoadOptions, Robot};
use nalgebra::{DVector, Vector3};

#[test]
fn crba_matches_pinocchio_and_is_symmetric_positive_definite() {
    for robot in FIXTURE_ROBOTS {
        let model = Model::new(chain(robot));
        let mut data = Data::new(&model);
        for s in &fixture(robot).samples {
            let m = crba(&model, &mut data, &s.q).unwrap();
            assert_relative_eq!(
                *m,
                s.mass_matrix,
                epsilon = FIXTURE_TOL,
                max_relative = FIXTURE_TOL
            );
            assert_relative_eq!(*m, m.transpose(), epsilon = 1e-15);
            let eig = m.clone().symmetric_eigen();
            assert!(
                eig.eigenvalues.min() > 0.0,
                "{robot}: M not positive definite"
            );
        }
    }
}

fn columns_match_rnea(model: &Model, q: &[f64]) {
    // Column k of M is the torque for a unit acceleration of variable k with no velocity
    // and no gravity: RNEA(q, 0, e_k) - RNEA(q, 0, 0) (the second term is zero here,
    // kept for the recipe's sake).
    let nv = model.nv();
    let mut data = Data::new(model);
    let zero = vec![0.0; nv];
    let g = Vector3::zeros();
    let m = crba(model, &mut data, q).unwrap().clone();
    let base: DVector<f64> = rnea(model, &mut data, q, &zero, &zero, &g).unwrap().clone();
    for k in 0..nv {
        let mut e = zero.clone();
        e[k] = 1.0;
        let col = rnea(model, &mut data, q, &zero, &e, &g).unwrap() - &base;
        assert_relative_eq!(
            col,
            m.column(k).into_owned(),
            epsilon = 1e-12,
            max_relative = 1e-10
        );
    }
}

#[test]
fn crba_columns_are_rnea_of_unit_accelerations() {
    let mut rng = Rng::new(7);
    // chain32: above the size where CRBA writes both triangles in its product loop, so
    // the lower triangle plus tiled mirror is covered too.
    for robot in ["planar3", "iiwa14", "ur5", "chain8", "chain32"] {
        let model = Model::new(chain(robot));
        let q = rng.vector(model.nv(), 2.0);
        columns_match_rnea(&model, &q);
    }
}

#[test]
fn crba_overwrites_every_entry_of_a_used_data() {
    // CRBA does not clear the matrix before writing it: every entry must be written on
    // every call. A data used at one configuration then gives, at another, the same bits
    // as a fresh data.
    let mut rng = Rng::new(11);
    for robot in ["iiwa14", "chain32"] {
        let model = Model::new(chain(robot));
        let (qa, qb) = (rng.vector(model.nv(), 2.0), rng.vector(model.nv(), 2.0));
        let mut used = Data::new(&model);
        crba(&model, &mut used, &qa).unwrap();
        let again = crba(&model, &mut used, &qb).unwrap().clone();
        let fresh = crba(&model, &mut Data::new(&model), &qb).unwrap().clone();
        assert_eq!(again, fresh, "{robot}");
    }
}

#[test]
fn crba_folds_mimic_joints_onto_their_leader() {
    // tree_mimic: finger_right mimics finger_left (multiplier -1, offset 0.01); with the
    // chain ending at finger_left the mimic is a second segment of the last variable.
    let robot = Robot::from_urdf_file(
        common::root().join("robots/tree_mimic.urdf"),
        &LoadOptions::default(),
    )
    .unwrap();
    let chain = robot.chain("base_link", "finger_left").unwrap();
    let model = Model::new(&chain);
    assert!(!model.one_segment_per_variable());
    assert!(model.segments().len() > model.nv());
    columns_match_rnea(&model, &[0.3, -0.6, 1.1, 0.004]);
}
