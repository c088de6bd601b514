//! RNEA, bias and gravity torque against Pinocchio 4.1 (tests/fixtures/pinocchio).

mod common;

use approx::assert_relative_eq;
use common::{FIXTURE_ROBOTS, FIXTURE_TOL, chain, fixture};
use dynamics::{Data, Error, Model, bias, gravity_torque, rnea};
use nalgebra::{DVector, Vector3};

#[test]
fn rnea_matches_pinocchio() {
    for robot in FIXTURE_ROBOTS {
        let chain = chain(robot);
        let fx = fixture(robot);
        assert_eq!(chain.joint_names(), fx.joint_names, "{robot}: joint order");
        let model = Model::new(&chain);
        let mut data = Data::new(&model);
        for (k, s) in fx.samples.iter().enumerate() {
            let tau = rnea(&model, &mut data, &s.q, &s.v, &s.a, &fx.gravity).unwrap();
            assert_relative_eq!(
                *tau,
                s.rnea,
                epsilon = FIXTURE_TOL,
                max_relative = FIXTURE_TOL
            );
            let nle = bias(&model, &mut data, &s.q, &s.v, &fx.gravity).unwrap();
            assert_relative_eq!(
                *nle,
                s.nle,
                epsilon = FIXTURE_TOL,
                max_relative = FIXTURE_TOL
            );
            let g = gravity_torque(&model, &mut data, &s.q, &fx.gravity).unwrap();
            assert_relative_eq!(
                *g,
                s.gravity_torque,
                epsilon = FIXTURE_TOL,
                max_relative = FIXTURE_TOL
            );
            let _ = k;
        }
    }
}

#[test]
fn rnea_rejects_bad_inputs() {
    let model = Model::new(chain("planar3"));
    let mut data = Data::new(&model);
    let g = Vector3::new(0.0, -9.81, 0.0);
    let z = [0.0; 3];
    assert!(matches!(
        rnea(&model, &mut data, &[0.0; 2], &z, &z, &g),
        Err(Error::Input(numeric::InputError::Dimension {
            what: "q",
            expected: 3,
            got: 2
        }))
    ));
    assert!(matches!(
        rnea(&model, &mut data, &z, &z, &[0.0; 4], &g),
        Err(Error::Input(numeric::InputError::Dimension {
            what: "a",
            expected: 3,
            got: 4
        }))
    ));
    assert!(matches!(
        rnea(&model, &mut data, &z, &[0.0, f64::NAN, 0.0], &z, &g),
        Err(Error::Input(numeric::InputError::NonFinite {
            what: "v",
            index: 1
        }))
    ));
    assert!(matches!(
        gravity_torque(
            &model,
            &mut data,
            &z,
            &Vector3::new(0.0, f64::INFINITY, 0.0)
        ),
        Err(Error::Input(numeric::InputError::NonFinite {
            what: "gravity",
            index: 1
        }))
    ));
}

#[test]
fn gravity_torque_is_rnea_at_rest() {
    // g(q) = rnea(q, 0, 0) by definition; checked here on a robot without a fixture value
    // for it in a rotated gravity.
    let model = Model::new(chain("ur5"));
    let mut data = Data::new(&model);
    let g = Vector3::new(1.0, -2.0, -9.0);
    let q = [0.1, -0.4, 0.8, 0.3, -1.2, 0.5];
    let expected: DVector<f64> = rnea(&model, &mut data, &q, &[0.0; 6], &[0.0; 6], &g)
        .unwrap()
        .clone();
    let got = gravity_torque(&model, &mut data, &q, &g).unwrap();
    assert_relative_eq!(*got, expected, epsilon = 1e-12);
    assert!(
        expected.norm() > 1.0,
        "the check must not be trivially zero"
    );
}
