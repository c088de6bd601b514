//! Every validation error of `Problem::new`, and that the solvers re-check edited fields.

mod common;

use common::Rng;
use nalgebra::{DMatrix, DVector};
use solver::{Axis, Error, Method, Options, Problem};

/// A valid two-point planar problem to break one field at a time.
fn valid() -> Problem {
    let mut rng = Rng::new(1);
    let arms = common::random_planar(&mut rng, 6, 1, false);
    let targets = common::random_targets(&mut rng, &arms, true);
    common::problem(&arms, &targets)
}

fn rebuild(p: Problem) -> Result<Problem, Error> {
    Problem::new(
        p.j0,
        p.j1,
        p.a,
        p.jm,
        p.object_stiffness,
        p.target_compliance,
        p.weights,
        p.contact_rows,
        p.contact_task_rows,
        p.options,
    )
}

/// Breaks a valid problem with `edit` and checks both `Problem::new` and every solver
/// (which re-validate the public fields) report `expected`.
fn check(edit: impl Fn(&mut Problem), expected: Error) {
    let mut p = valid();
    edit(&mut p);
    for method in Method::ALL {
        assert_eq!(solver::solve(&p, method).unwrap_err(), expected, "{method}");
    }
    assert_eq!(
        solver::evaluate(&p, &DMatrix::identity(6, 6)).unwrap_err(),
        expected
    );
    assert_eq!(rebuild(p).unwrap_err(), expected);
}

#[test]
fn the_valid_problem_is_valid() {
    let p = valid();
    assert!(rebuild(p.clone()).is_ok());
    for method in Method::ALL {
        assert!(solver::solve(&p, method).is_ok());
    }
}

#[test]
fn dimensions() {
    let dim = |what, axis, expected, got| Error::Dimension {
        what,
        axis,
        expected,
        got,
    };
    check(
        |p| p.j0 = p.j0.clone().remove_row(0),
        dim("j0", Axis::Rows, 6, 5),
    );
    check(
        |p| p.j1 = p.j1.clone().remove_column(0),
        dim("j1", Axis::Columns, 9, 8),
    );
    check(
        |p| p.a = p.a.clone().remove_column(0),
        dim("a", Axis::Columns, 6, 5),
    );
    check(
        |p| p.a = p.a.clone().remove_row(0),
        dim("a", Axis::Rows, 6, 5),
    );
    check(
        |p| p.target_compliance = p.target_compliance.clone().remove_column(0),
        dim("target_compliance", Axis::Columns, 6, 5),
    );
    check(
        |p| p.object_stiffness = Some(DMatrix::identity(2, 2)),
        dim("object_stiffness", Axis::Rows, 3, 2),
    );
    check(
        |p| p.weights = DVector::from_element(5, 1.0),
        dim("weights", Axis::Entries, 6, 5),
    );
    check(
        |p| p.contact_task_rows = vec![0, 1],
        dim("contact_task_rows", Axis::Entries, 3, 2),
    );
}

#[test]
fn empty_sizes() {
    check(|p| p.jm = DMatrix::zeros(3, 0), Error::Empty { what: "jm" });
    check(|p| p.jm = DMatrix::zeros(0, 6), Error::Empty { what: "jm" });
    check(
        |p| p.target_compliance = DMatrix::zeros(0, 0),
        Error::Empty {
            what: "target_compliance",
        },
    );
}

#[test]
fn contact_rows() {
    check(
        |p| p.contact_rows = 3..5,
        Error::ContactRows {
            rows: 3..5,
            total: 6,
        },
    );
    check(
        |p| p.contact_rows = 6..6,
        Error::ContactRows {
            rows: 6..6,
            total: 6,
        },
    );
    check(
        |p| p.contact_task_rows = vec![0, 3, 1],
        Error::RowOutOfRange {
            what: "contact_task_rows",
            index: 3,
            len: 3,
        },
    );
    check(
        |p| p.contact_task_rows = vec![0, 1, 0],
        Error::DuplicateRow {
            what: "contact_task_rows",
            index: 0,
        },
    );
}

#[test]
fn non_finite_entries() {
    for (what, edit) in [
        (
            "j0",
            (|p: &mut Problem| p.j0[(1, 1)] = f64::NAN) as fn(&mut Problem),
        ),
        ("j1", |p| p.j1[(0, 7)] = f64::INFINITY),
        ("a", |p| p.a[(2, 0)] = f64::NAN),
        ("jm", |p| p.jm[(0, 0)] = f64::NEG_INFINITY),
        ("object_stiffness", |p| {
            p.object_stiffness.as_mut().unwrap()[(1, 1)] = f64::NAN
        }),
        ("target_compliance", |p| {
            p.target_compliance[(4, 4)] = f64::NAN
        }),
        ("weights", |p| p.weights[2] = f64::NAN),
    ] {
        check(edit, Error::NonFinite { what });
    }
}

#[test]
fn zero_weight_is_singular() {
    check(|p| p.weights[4] = 0.0, Error::SingularWeight { index: 4 });
    // A negative weight is fine: W only enters as W ... W^T.
    let mut p = valid();
    p.weights[4] = -1.0;
    assert!(rebuild(p).is_ok());
}

#[test]
fn options() {
    for bad in [-1e-9, 1.0, f64::NAN] {
        let mut p = valid();
        p.options.rank_tolerance = bad;
        assert!(matches!(
            rebuild(p),
            Err(Error::InvalidOption {
                what: "rank_tolerance",
                ..
            })
        ));
    }
    for bad in [-1.0, f64::INFINITY] {
        let mut p = valid();
        p.options = Options {
            null_space_stiffness: Some(bad),
            ..Options::default()
        };
        assert!(matches!(
            rebuild(p),
            Err(Error::InvalidOption {
                what: "null_space_stiffness",
                ..
            })
        ));
    }
}

#[test]
fn object_stiffness_must_be_symmetric_positive_semidefinite() {
    let expected = Error::NotSymmetricPositiveSemidefinite {
        what: "object_stiffness",
        rows: 0..3,
    };
    check(
        |p| p.object_stiffness.as_mut().unwrap()[(0, 1)] += 1.0,
        expected.clone(),
    );
    check(
        |p| p.object_stiffness = Some(-DMatrix::identity(3, 3)),
        expected,
    );
    // Semidefinite is fine (an object that does not resist rotation).
    let mut p = valid();
    p.object_stiffness = Some(DMatrix::from_diagonal(&DVector::from_row_slice(&[
        100.0, 100.0, 0.0,
    ])));
    assert!(rebuild(p).is_ok());
}

#[test]
fn target_compliance_must_be_symmetric_positive_definite_per_block() {
    let spd = |rows| Error::NotSymmetricPositiveDefinite {
        what: "target_compliance",
        rows,
    };
    // The first point's block (rows 0..3) made indefinite.
    check(|p| p.target_compliance[(1, 1)] = -0.01, spd(0..3));
    // The contact's block made singular.
    check(
        |p| {
            for j in 3..6 {
                p.target_compliance[(5, j)] = 0.0;
                p.target_compliance[(j, 5)] = 0.0;
            }
        },
        spd(5..6),
    );
    // Unsymmetric.
    check(|p| p.target_compliance[(0, 1)] += 1e-4, spd(0..3));
    // Coupling the contact with the first point.
    check(
        |p| {
            p.target_compliance[(0, 4)] = 1e-4;
            p.target_compliance[(4, 0)] = 1e-4;
        },
        Error::NotBlockDiagonal {
            what: "target_compliance",
            rows: 3..6,
        },
    );
}

#[test]
fn joint_stiffness_given_to_evaluate_is_checked() {
    let p = valid();
    assert_eq!(
        solver::evaluate(&p, &DMatrix::identity(5, 6)).unwrap_err(),
        Error::Dimension {
            what: "joint_stiffness",
            axis: Axis::Rows,
            expected: 6,
            got: 5
        }
    );
    let mut k = DMatrix::identity(6, 6);
    k[(0, 0)] = f64::NAN;
    assert_eq!(
        solver::evaluate(&p, &k).unwrap_err(),
        Error::NonFinite {
            what: "joint_stiffness"
        }
    );
}

#[test]
fn unknown_method_names_it() {
    let err = "salisbury".parse::<Method>().unwrap_err();
    assert_eq!(
        err,
        Error::UnknownMethod {
            name: "salisbury".into()
        }
    );
    assert!(err.to_string().contains("salisbury"));
}

mod no_panic {
    use super::{DMatrix, DVector, Method, Options, Problem};
    use proptest::prelude::{ProptestConfig, prop_assert, prop_assert_eq, proptest};

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(512))]

        #[test]
        fn arbitrary_matrices_give_a_result_or_an_error(seed: u64, scale in -300i32..300, m in 1usize..6, l in 1usize..4) {
            // Unstructured matrices of consistent shapes, entries spanning 1e-300..1e300:
            // every entry point returns (Ok or a typed Err) instead of panicking.
            let mut rng = super::Rng::new(seed);
            let r = l + rng.index(0, 3);
            let s = 10f64.powi(scale);
            let mut random = |rows, cols| DMatrix::from_fn(rows, cols, |_, _| rng.uniform(-1.0, 1.0) * s);
            let j0 = random(r, m + l);
            let j1 = random(r, m + l);
            let a = random(r, m);
            let jm = random(l, m);
            let k_o = random(l, l);
            let c = random(r, r);
            let mut c = &c * c.transpose() + DMatrix::identity(r, r) * s;
            // Block diagonal over (other points, contact), so most cases reach the solvers.
            for i in 0..r - l {
                for j in r - l..r {
                    c[(i, j)] = 0.0;
                    c[(j, i)] = 0.0;
                }
            }
            let p = Problem {
                j0, j1, a, jm,
                object_stiffness: Some(&k_o * k_o.transpose()),
                target_compliance: c,
                weights: DVector::from_element(r, 1.0),
                contact_rows: r - l..r,
                contact_task_rows: (0..l).collect(),
                options: Options::default(),
            };
            let validated = p.validate();
            if scale.abs() < 100 {
                // Moderate scales are valid problems.
                prop_assert!(validated.is_ok(), "{:?}", validated);
            }
            for method in Method::ALL {
                let result = solver::solve(&p, method);
                // Anything Problem::validate rejects, solve rejects the same way.
                if let Err(e) = &validated {
                    prop_assert_eq!(result.unwrap_err(), e.clone());
                }
            }
            let _ = solver::evaluate(&p, &DMatrix::identity(m, m));
        }
    }
}
