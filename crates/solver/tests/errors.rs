//! Every validation error: `Target::new` and `spd_inverse` (a point's target, an object's
//! compliance), `Problem::new` (sizes, contact rows, object, options), `Arms::check` (the
//! per-call virtual arms) and a caller's `K_j`; and no panic on arbitrary input.

use testkit::arms::{self, Arms, Rng};

use nalgebra::{DMatrix, DVector};
use solver::{Axis, Error, Method, Options, Problem, Target};

/// A valid two-point planar problem (6 joints, rows 0..3 a point, 3..6 the contact) and
/// its arms.
fn valid() -> (Arms, Problem) {
    let mut rng = Rng::new(1);
    let arms = arms::random_planar(&mut rng, 6, 1, false);
    let targets = arms::random_targets(&mut rng, &arms, true);
    let p = arms::problem(&arms, &targets);
    (arms, p)
}

fn targets(p: &Problem) -> Vec<Target> {
    p.blocks()
        .iter()
        .map(|b| {
            Target::new(
                p.target_compliance()
                    .view((b.start, b.start), (b.len(), b.len()))
                    .into_owned(),
                p.weights().rows(b.start, b.len()).into_owned(),
            )
            .unwrap()
        })
        .collect()
}

/// Every entry point with these arms reports `expected`.
fn check_arms(edit: impl Fn(&mut Arms), expected: Error) {
    let (mut arms, p) = valid();
    edit(&mut arms);
    let view = arms.view();
    let mut ws = solver::Workspace::new();
    for method in Method::ALL {
        assert_eq!(
            solver::solve(&p, &view, method).unwrap_err(),
            expected,
            "{method}"
        );
        assert_eq!(
            solver::joint_stiffness_with(&p, &view, method, &mut ws).unwrap_err(),
            expected,
            "{method}"
        );
    }
    let k = DMatrix::identity(6, 6);
    assert_eq!(solver::evaluate(&p, &view, &k).unwrap_err(), expected);
    assert_eq!(
        solver::bounded_with(&p, &view, &k, &mut ws).unwrap_err(),
        expected
    );
}

#[test]
fn the_valid_problem_is_valid() {
    let (arms, p) = valid();
    assert_eq!(p.blocks(), [0..3, 3..6]);
    assert_eq!(p.contact_rows(), 3..6);
    for method in Method::ALL {
        assert!(solver::solve(&p, &arms.view(), method).is_ok());
    }
    // Rebuilding from its own targets gives the same problem.
    let again = Problem::new(
        6,
        3,
        &targets(&p),
        p.contact_task_rows(),
        p.object_stiffness(),
        Options::default(),
    )
    .unwrap();
    assert_eq!(again, p);
}

#[test]
fn arms_of_the_wrong_shape() {
    let dim = |what, axis, expected, got| Error::Dimension {
        what,
        axis,
        expected,
        got,
    };
    check_arms(
        |a| a.j0 = a.j0.clone().remove_row(0),
        dim("j0", Axis::Rows, 6, 5),
    );
    check_arms(
        |a| a.j1 = a.j1.clone().remove_column(0),
        dim("j1", Axis::Columns, 9, 8),
    );
    check_arms(
        |a| a.a = a.a.clone().remove_column(0),
        dim("a", Axis::Columns, 6, 5),
    );
    check_arms(
        |a| a.a = a.a.clone().remove_row(0),
        dim("a", Axis::Rows, 6, 5),
    );
    check_arms(
        |a| a.jm = a.jm.clone().remove_row(0),
        dim("jm", Axis::Rows, 3, 2),
    );
}

#[test]
fn non_finite_arms() {
    for (what, edit) in [
        (
            "j0",
            (|a: &mut Arms| a.j0[(1, 1)] = f64::NAN) as fn(&mut Arms),
        ),
        ("j1", |a| a.j1[(0, 7)] = f64::INFINITY),
        ("a", |a| a.a[(2, 0)] = f64::NAN),
        ("jm", |a| a.jm[(0, 0)] = f64::NEG_INFINITY),
    ] {
        check_arms(edit, Error::NonFinite { what });
    }
}

#[test]
fn problem_sizes_and_contact_rows() {
    let (_, p) = valid();
    let t = targets(&p);
    let k_o = p.object_stiffness().cloned();
    let build = |m, l, points: &[Target], rows: &[usize], k_o: Option<&DMatrix<f64>>| {
        Problem::new(m, l, points, rows, k_o, Options::default())
    };
    assert_eq!(
        build(0, 3, &t, &[0, 1, 2], k_o.as_ref()).unwrap_err(),
        Error::Empty { what: "joints" }
    );
    assert_eq!(
        build(6, 0, &t, &[0, 1, 2], k_o.as_ref()).unwrap_err(),
        Error::Empty { what: "task rows" }
    );
    assert_eq!(
        build(6, 3, &[], &[0, 1, 2], k_o.as_ref()).unwrap_err(),
        Error::Empty { what: "points" }
    );
    assert_eq!(
        build(6, 3, &t, &[0, 1], k_o.as_ref()).unwrap_err(),
        Error::Dimension {
            what: "contact_task_rows",
            axis: Axis::Entries,
            expected: 3,
            got: 2
        }
    );
    assert_eq!(
        build(6, 3, &t, &[0, 3, 1], k_o.as_ref()).unwrap_err(),
        Error::RowOutOfRange {
            what: "contact_task_rows",
            index: 3,
            len: 3,
        }
    );
    assert_eq!(
        build(6, 3, &t, &[0, 1, 0], k_o.as_ref()).unwrap_err(),
        Error::DuplicateRow {
            what: "contact_task_rows",
            index: 0,
        }
    );
    assert_eq!(
        build(6, 3, &t, &[0, 1, 2], Some(&DMatrix::identity(2, 2))).unwrap_err(),
        Error::Dimension {
            what: "object_stiffness",
            axis: Axis::Rows,
            expected: 3,
            got: 2
        }
    );
}

#[test]
fn object_stiffness_must_be_finite_symmetric_positive_semidefinite() {
    let (_, p) = valid();
    let t = targets(&p);
    let build =
        |k_o: DMatrix<f64>| Problem::new(6, 3, &t, &[0, 1, 2], Some(&k_o), Options::default());
    let k_o = p.object_stiffness().unwrap().clone();
    let expected = Error::NotSymmetricPositiveSemidefinite {
        what: "object_stiffness",
        rows: 0..3,
    };
    let mut unsymmetric = k_o.clone();
    unsymmetric[(0, 1)] += 1.0;
    assert_eq!(build(unsymmetric).unwrap_err(), expected);
    assert_eq!(build(-DMatrix::identity(3, 3)).unwrap_err(), expected);
    let mut nan = k_o.clone();
    nan[(1, 1)] = f64::NAN;
    assert_eq!(
        build(nan).unwrap_err(),
        Error::NonFinite {
            what: "object_stiffness"
        }
    );
    // Semidefinite is fine (an object that does not resist rotation).
    assert!(
        build(DMatrix::from_diagonal(&DVector::from_row_slice(&[
            100.0, 100.0, 0.0
        ])))
        .is_ok()
    );
}

#[test]
fn options() {
    let (_, p) = valid();
    let t = targets(&p);
    let build = |options| Problem::new(6, 3, &t, &[0, 1, 2], None, options);
    for bad in [-1e-9, 1.0, f64::NAN] {
        let options = Options {
            rank_tolerance: bad,
            ..Options::default()
        };
        assert!(matches!(
            build(options),
            Err(Error::InvalidOption {
                what: "rank_tolerance",
                ..
            })
        ));
    }
    for bad in [-1.0, f64::INFINITY] {
        let options = Options {
            null_space_stiffness: Some(bad),
            ..Options::default()
        };
        assert!(matches!(
            build(options),
            Err(Error::InvalidOption {
                what: "null_space_stiffness",
                ..
            })
        ));
    }
}

#[test]
fn a_target_is_symmetric_positive_definite_with_nonzero_finite_weights() {
    let spd = Error::NotSymmetricPositiveDefinite {
        what: "target_compliance",
        rows: 0..3,
    };
    let c = DMatrix::from_row_slice(3, 3, &[0.01, 0.001, 0.0, 0.001, 0.02, 0.0, 0.0, 0.0, 0.005]);
    let w = DVector::from_element(3, 1.0);
    assert!(Target::new(c.clone(), w.clone()).is_ok());
    let mut indefinite = c.clone();
    indefinite[(1, 1)] = -0.01;
    assert_eq!(Target::new(indefinite, w.clone()).unwrap_err(), spd);
    let mut singular = c.clone();
    singular[(2, 2)] = 0.0;
    assert_eq!(Target::new(singular, w.clone()).unwrap_err(), spd);
    // Asymmetry above SYMMETRY_TOLERANCE (1e-10 of the largest entry) is a mistake, not
    // rounding; below it passes.
    let mut unsymmetric = c.clone();
    unsymmetric[(0, 1)] += 1e-4;
    assert_eq!(Target::new(unsymmetric, w.clone()).unwrap_err(), spd);
    let mut rounding = c.clone();
    rounding[(0, 1)] += 1e-14;
    assert!(Target::new(rounding, w.clone()).is_ok());
    let mut nan = c.clone();
    nan[(0, 0)] = f64::NAN;
    assert_eq!(
        Target::new(nan, w.clone()).unwrap_err(),
        Error::NonFinite {
            what: "target_compliance"
        }
    );
    assert_eq!(
        Target::new(DMatrix::zeros(0, 0), DVector::zeros(0)).unwrap_err(),
        Error::Empty {
            what: "target_compliance"
        }
    );
    assert_eq!(
        Target::new(c.clone(), DVector::from_element(2, 1.0)).unwrap_err(),
        Error::Dimension {
            what: "weights",
            axis: Axis::Entries,
            expected: 3,
            got: 2
        }
    );
    let mut zero = w.clone();
    zero[1] = 0.0;
    assert_eq!(
        Target::new(c.clone(), zero).unwrap_err(),
        Error::SingularWeight { index: 1 }
    );
    let mut nan_weight = w.clone();
    nan_weight[2] = f64::NAN;
    assert_eq!(
        Target::new(c.clone(), nan_weight).unwrap_err(),
        Error::NonFinite { what: "weights" }
    );
    // A negative weight is fine: W only enters as W ... W^T.
    assert!(Target::new(c, DVector::from_row_slice(&[1.0, -1.0, 2.0])).is_ok());
    // An object compliance passes the same test, under its own name.
    assert_eq!(
        solver::object_stiffness(&(-DMatrix::identity(3, 3))).unwrap_err(),
        Error::NotSymmetricPositiveDefinite {
            what: "object_compliance",
            rows: 0..3
        }
    );
}

#[test]
fn joint_stiffness_given_to_evaluate_is_checked() {
    let (arms, p) = valid();
    assert_eq!(
        solver::evaluate(&p, &arms.view(), &DMatrix::identity(5, 6)).unwrap_err(),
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
        solver::evaluate(&p, &arms.view(), &k).unwrap_err(),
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
    use super::{DMatrix, DVector, Method, Options, Problem, Target};
    use proptest::prelude::{ProptestConfig, prop_assert, proptest};

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(512))]

        #[test]
        fn arbitrary_matrices_give_a_result_or_an_error(seed: u64, scale in -300i32..300, m in 1usize..6, l in 1usize..4) {
            // Unstructured matrices of consistent shapes, entries spanning 1e-300..1e300:
            // every entry point returns (Ok or a typed Err) instead of panicking.
            let mut rng = super::Rng::new(seed);
            let extra = rng.index(0, 3);
            let r = l + extra;
            let s = 10f64.powi(scale);
            let mut random = |rows, cols| DMatrix::from_fn(rows, cols, |_, _| rng.uniform(-1.0, 1.0) * s);
            let (j0, j1, a, jm) = (random(r, m + l), random(r, m + l), random(r, m), random(l, m));
            let k_o = random(l, l);
            let spd = |c: DMatrix<f64>| {
                let n = c.nrows();
                &c * c.transpose() + DMatrix::identity(n, n) * s
            };
            let mut points = Vec::new();
            for k in [extra, l] {
                if k > 0 {
                    let c = spd(random(k, k));
                    points.push(Target::new(c, DVector::from_element(k, 1.0)));
                }
            }
            let points: Result<Vec<Target>, _> = points.into_iter().collect();
            let k_o = &k_o * k_o.transpose();
            let problem = points.and_then(|points| {
                Problem::new(m, l, &points, &(0..l).collect::<Vec<_>>(), Some(&k_o), Options::default())
            });
            if scale.abs() < 100 {
                // Moderate scales are valid problems.
                prop_assert!(problem.is_ok(), "{:?}", problem);
            }
            if let Ok(p) = problem {
                let arms = solver::Arms { j0: &j0, j1: &j1, a: &a, jm: &jm };
                let mut ws = solver::Workspace::new();
                for method in Method::ALL {
                    let _ = solver::solve(&p, &arms, method);
                    let _ = solver::joint_stiffness_with(&p, &arms, method, &mut ws);
                }
                let _ = solver::evaluate(&p, &arms, &DMatrix::identity(m, m));
            }
        }
    }
}
