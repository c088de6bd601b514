//! Forward dynamics against Pinocchio 4.1 and against RNEA.

mod common;

use approx::assert_relative_eq;
use common::{FIXTURE_ROBOTS, FIXTURE_TOL, Rng, chain, fixture};
use dynamics::{Data, Error, Model, aba, rnea};
use kinematics::{LoadOptions, Robot};
use nalgebra::Vector3;

#[test]
fn aba_matches_pinocchio() {
    for robot in FIXTURE_ROBOTS {
        let model = Model::new(chain(robot));
        assert!(model.one_segment_per_variable());
        let mut data = Data::new(&model);
        let fx = fixture(robot);
        for s in &fx.samples {
            let a = aba(&model, &mut data, &s.q, &s.v, &s.tau, &fx.gravity).unwrap();
            // Accelerations are M^-1 (tau - nle): the conditioning of M scales the
            // rounding, so compare relative to the largest entry.
            let scale = s.aba.amax().max(1.0);
            assert_relative_eq!(
                *a,
                s.aba,
                epsilon = FIXTURE_TOL * scale,
                max_relative = FIXTURE_TOL
            );
        }
    }
}

fn round_trip(model: &Model, g: &Vector3<f64>, rng: &mut Rng) {
    let nv = model.nv();
    let mut data = Data::new(model);
    for _ in 0..5 {
        let q = rng.vector(nv, 2.0);
        let v = rng.vector(nv, 1.0);
        let tau = rng.vector(nv, 3.0);
        let a = aba(model, &mut data, &q, &v, &tau, g).unwrap().clone();
        let back = rnea(model, &mut data, &q, &v, a.as_slice(), g).unwrap();
        assert_relative_eq!(
            back.as_slice(),
            tau.as_slice(),
            epsilon = 1e-9,
            max_relative = 1e-9
        );
    }
}

#[test]
fn rnea_inverts_aba() {
    let mut rng = Rng::new(11);
    for robot in ["planar3", "planar8", "iiwa14", "ur5", "chain8"] {
        round_trip(
            &Model::new(chain(robot)),
            &Vector3::new(0.3, -1.0, -9.81),
            &mut rng,
        );
    }
}

/// ABA against the mass matrix: `M a + nle = tau` from CRBA and RNEA (separate code
/// paths), on chains of 8 to 128 joints whose links reach several metres from the base
/// origin (where ABA keeps its inertias). The residual of a backward-stable solve is a
/// few `n eps` of the terms' size, `|M| |a| + |nle| + |tau|`; 8 n eps allows for the
/// rounding of M and nle themselves. Measured (seed 5): 0.094, 0.044, 0.010 and 0.011 n eps
/// in the base frame, 0.082, 0.036, 0.010 and 0.017 with the local-frame ABA before it.
#[test]
fn aba_satisfies_the_mass_matrix_equation_on_long_chains() {
    let mut rng = Rng::new(5);
    let g = Vector3::new(0.3, -1.0, -9.81);
    for robot in ["chain8", "chain32", "chain64", "chain128"] {
        let model = Model::new(chain(robot));
        let nv = model.nv();
        let mut data = Data::new(&model);
        let mut worst = 0.0f64;
        for _ in 0..4 {
            let (q, v, tau) = (
                rng.vector(nv, 2.0),
                rng.vector(nv, 1.0),
                rng.vector(nv, 3.0),
            );
            let a = aba(&model, &mut data, &q, &v, &tau, &g).unwrap().clone();
            let nle = rnea(&model, &mut data, &q, &v, &vec![0.0; nv], &g)
                .unwrap()
                .clone();
            let m = dynamics::crba(&model, &mut data, &q).unwrap().clone();
            let residual = (&m * &a + &nle - nalgebra::DVector::from_vec(tau.clone())).amax();
            let size =
                m.amax() * a.amax() + nle.amax() + tau.iter().fold(0.0f64, |x, t| x.max(t.abs()));
            worst = worst.max(residual / (size * nv as f64 * f64::EPSILON));
        }
        eprintln!("{robot}: residual {worst:.3} n eps");
        assert!(worst <= 8.0, "{robot}: residual {worst} n eps");
    }
}

#[test]
fn mimic_chain_uses_cholesky_and_inverts_rnea() {
    let robot = Robot::from_urdf_file(
        common::root().join("robots/tree_mimic.urdf"),
        &LoadOptions::default(),
    )
    .unwrap();
    let model = Model::new(robot.chain("base_link", "finger_left").unwrap());
    assert!(!model.one_segment_per_variable());
    round_trip(&model, &Vector3::new(0.0, 0.0, -9.81), &mut Rng::new(3));
}

const MASSLESS: &str = r#"<robot name="massless">
  <link name="base"/>
  <link name="a"/>
  <link name="b"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="a"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="j2" type="prismatic"><parent link="a"/><child link="b"/><axis xyz="1 0 0"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>"#;

#[test]
fn massless_chain_is_a_singular_mass_matrix_error() {
    let robot = Robot::from_urdf_str(MASSLESS, &LoadOptions::default()).unwrap();
    let model = Model::new(robot.chain("base", "b").unwrap());
    let mut data = Data::new(&model);
    let err = aba(
        &model,
        &mut data,
        &[0.0; 2],
        &[0.0; 2],
        &[1.0, 0.0],
        &Vector3::zeros(),
    )
    .unwrap_err();
    assert!(matches!(err, Error::SingularMassMatrix { .. }), "{err}");
}

#[test]
fn aba_rejects_bad_tau() {
    let model = Model::new(chain("planar3"));
    let mut data = Data::new(&model);
    assert!(matches!(
        aba(
            &model,
            &mut data,
            &[0.0; 3],
            &[0.0; 3],
            &[0.0; 2],
            &Vector3::zeros()
        ),
        Err(Error::Input(numeric::InputError::Dimension {
            what: "tau",
            expected: 3,
            got: 2
        }))
    ));
}
