//! The paper's method, eq. (22)-(31), on random planar and spatial chains, and the paper's
//! own numbers (METHOD.md sec. 4).

use testkit::arms::{self, Arms, PlanarPoint, Rng, Targets};

use approx::assert_relative_eq;
use nalgebra::{DMatrix, DVector};
use proptest::prelude::*;
use solver::{Method, Problem, Workspace};

const TOL: f64 = 1e-9;

/// `(J_j, J_o)` of eq. (23)-(24), recomputed here from the public pseudo-inverse.
fn paper_jacobians(arms: &Arms) -> (DMatrix<f64>, DMatrix<f64>) {
    let j = solver::pseudo_inverse(&arms.j0, TOL).0 + solver::pseudo_inverse(&arms.j1, TOL).0;
    (
        j.rows(0, arms.m).into_owned(),
        j.rows(arms.m, arms.l).into_owned(),
    )
}

/// `D = K* - J_o^T K_o J_o`.
fn arm_target(p: &Problem, k_star: &DMatrix<f64>, jo: &DMatrix<f64>) -> DMatrix<f64> {
    k_star - jo.transpose() * p.object_stiffness().unwrap() * jo
}

/// Eq. (26) at an arbitrary `K_j`.
fn residual(
    p: &Problem,
    k_star: &DMatrix<f64>,
    jj: &DMatrix<f64>,
    jo: &DMatrix<f64>,
    kj: &DMatrix<f64>,
) -> f64 {
    let w = DMatrix::from_diagonal(p.weights());
    let k = jj.transpose() * kj * jj + jo.transpose() * p.object_stiffness().unwrap() * jo;
    (&w * (k_star - k) * &w).norm()
}

fn random_arms(rng: &mut Rng, spatial: bool, n: usize, extra: usize, subsets: bool) -> Arms {
    if spatial {
        arms::random_spatial(rng, n, extra, subsets)
    } else {
        arms::random_planar(rng, n, extra, subsets)
    }
}

#[test]
fn helper_arms_close_the_chain() {
    // METHOD.md sec. 2 consistency check: J_0 x = J_1 x for x = [dtheta; J_m dtheta].
    let mut rng = Rng::new(7);
    for spatial in [false, true] {
        for _ in 0..20 {
            let arms = random_arms(&mut rng, spatial, 7, 2, true);
            let dtheta = DVector::from_fn(arms.m, |_, _| rng.uniform(-1.0, 1.0));
            let x = DVector::from_iterator(
                arms.m + arms.l,
                dtheta
                    .iter()
                    .copied()
                    .chain((&arms.jm * &dtheta).iter().copied()),
            );
            assert_relative_eq!(&arms.j0 * &x, &arms.j1 * &x, epsilon = 1e-12);
            // ... and not for a displacement that opens the chain.
            let mut open = x.clone();
            open[arms.m] += 1.0;
            assert!((&arms.j0 * &open - &arms.j1 * &open).norm() > 1e-3);
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn realizable_fit_is_eq_30(seed: u64, spatial: bool, extra in 0usize..=1) {
        // l n <= m: 3 or 6 rows per point, enough joints.
        let mut rng = Rng::new(seed);
        let n = if spatial { 6 * (extra + 1) + 2 } else { 3 * (extra + 1) + 3 };
        let arms = random_arms(&mut rng, spatial, n, extra, false);
        prop_assume!(arms::well_conditioned(&arms));
        let targets = arms::random_targets(&mut rng, &arms, true);
        let p = arms::problem(&arms, &targets);
        let s = solver::paper(&p, &arms.view(), &mut Workspace::new()).unwrap();
        let (jj, jo) = paper_jacobians(&arms);
        // J_j itself can be ill-conditioned when A and J_1 are not (the fit then amplifies
        // rounding by cond(J_j)^2): compare routes only where that stays small.
        prop_assume!(arms::condition(&jj) < 1e4);
        prop_assume!(s.realizable);
        let d = arm_target(&p, &s.target_stiffness, &jo);
        let eq30 = solver::fit_realizable(&jj, &d, TOL);
        let scale = eq30.norm();
        prop_assert!((&s.joint_stiffness - &eq30).norm() <= 1e-7 * scale);
        // and the model reproduces K*, G = 0.
        let k_scale = s.target_stiffness.norm();
        prop_assert!((&s.model_stiffness - &s.target_stiffness).norm() <= 1e-7 * k_scale);
        prop_assert!(s.residual <= 1e-7 * k_scale * p.weights().amax().powi(2));
    }

    #[test]
    fn fit_does_not_depend_on_the_factorisation(seed: u64, spatial: bool, extra in 0usize..=2) {
        let mut rng = Rng::new(seed);
        let n = rng.index(if spatial { 6 } else { 3 }, 12);
        let arms = random_arms(&mut rng, spatial, n, extra, true);
        prop_assume!(arms::well_conditioned(&arms));
        let targets = arms::random_targets(&mut rng, &arms, true);
        let p = arms::problem(&arms, &targets);
        let s = solver::paper(&p, &arms.view(), &mut Workspace::new()).unwrap();
        let (jj, jo) = paper_jacobians(&arms);
        // J_j itself can be ill-conditioned when A and J_1 are not (the fit then amplifies
        // rounding by cond(J_j)^2): compare routes only where that stays small.
        prop_assume!(arms::condition(&jj) < 1e4);
        let d = arm_target(&p, &s.target_stiffness, &jo);
        let (t, u) = solver::full_rank_factorization(&jj, TOL);
        prop_assert_eq!(t.ncols(), s.rank);
        let k_tu = solver::fit_factored(&t, &u, p.weights(), &d, TOL).unwrap();
        // Another factorisation: (T S)(S^-1 U), S random, well conditioned.
        let rank = t.ncols();
        let sm = DMatrix::from_fn(rank, rank, |i, j| rng.uniform(-0.5, 0.5) + if i == j { 2.0 } else { 0.0 });
        let s_inv = sm.clone().try_inverse().unwrap();
        let k_other = solver::fit_factored(&(&t * &sm), &(s_inv * &u), p.weights(), &d, TOL).unwrap();
        let scale = k_tu.norm().max(1.0);
        prop_assert!((&k_tu - &k_other).norm() <= 1e-6 * scale, "{} vs {}", k_tu, k_other);
        prop_assert!((&k_tu - &s.joint_stiffness).norm() <= 1e-6 * scale);
    }

    #[test]
    fn no_symmetric_perturbation_lowers_the_residual(seed: u64, spatial: bool, extra in 1usize..=2) {
        let mut rng = Rng::new(seed);
        let n = rng.index(if spatial { 6 } else { 3 }, 10);
        let arms = random_arms(&mut rng, spatial, n, extra, true);
        prop_assume!(arms::well_conditioned(&arms));
        let targets = arms::random_targets(&mut rng, &arms, true);
        let p = arms::problem(&arms, &targets);
        let s = solver::paper(&p, &arms.view(), &mut Workspace::new()).unwrap();
        let (jj, jo) = paper_jacobians(&arms);
        // J_j itself can be ill-conditioned when A and J_1 are not (the fit then amplifies
        // rounding by cond(J_j)^2): compare routes only where that stays small.
        prop_assume!(arms::condition(&jj) < 1e4);
        let g = residual(&p, &s.target_stiffness, &jj, &jo, &s.joint_stiffness);
        // G is a difference of stiffnesses of the size of K* and of the object term
        // J_o^T K_o J_o (which can dwarf K*): rounding is relative to those.
        let w = DMatrix::from_diagonal(p.weights());
        let object_term = jo.transpose() * p.object_stiffness().unwrap() * &jo;
        // 1e-7: J_j comes from pseudo-inverses of matrices conditioned up to 1e4.
        let slack = 1e-7 * ((&w * &s.target_stiffness * &w).norm() + (&w * object_term * &w).norm() + g);
        prop_assert!((g - s.residual).abs() <= slack, "{} vs {}", g, s.residual);
        let scale = s.joint_stiffness.amax().max(1.0);
        for k in 0..12 {
            let e = DMatrix::from_fn(arms.m, arms.m, |_, _| rng.uniform(-1.0, 1.0));
            // Small steps catch a first-order (non-optimal) error, large ones a gross one;
            // both signs, since at a non-optimum one of them goes downhill.
            let step = scale * [1e-7, 1e-5, 1e-3, 1e-1][k % 4] * if k % 2 == 0 { 1.0 } else { -1.0 };
            let e = (&e + e.transpose()) * (0.5 * step);
            for dir in [e.clone(), -e] {
                let g_perturbed = residual(&p, &s.target_stiffness, &jj, &jo, &(&s.joint_stiffness + dir));
                prop_assert!(g_perturbed >= g - slack, "{} < {}", g_perturbed, g);
            }
        }
    }

    #[test]
    fn one_point_is_salisbury_of_the_difference(seed: u64, spatial: bool) {
        // METHOD.md sec. 3: with the contact only and J_m of full row rank,
        // K_j = J_m^T (K*_c - K_o) J_m.
        let mut rng = Rng::new(seed);
        let n = rng.index(if spatial { 6 } else { 3 }, 10);
        let arms = random_arms(&mut rng, spatial, n, 0, false);
        prop_assume!(solver::pseudo_inverse(&arms.jm, 1e-6).1 == arms.l && arms::well_conditioned(&arms));
        let targets = arms::random_targets(&mut rng, &arms, true);
        let p = arms::problem(&arms, &targets);
        let s = solver::paper(&p, &arms.view(), &mut Workspace::new()).unwrap();
        prop_assert!(s.realizable);
        let k_o = p.object_stiffness().unwrap();
        let expected = arms.jm.transpose() * (&s.target_stiffness - k_o) * &arms.jm;
        prop_assert!((&s.joint_stiffness - &expected).norm() <= 1e-7 * expected.norm());
        // The closed chain then shows C* exactly (METHOD.md sec. 5).
        prop_assert!(s.evaluation.compliance_error.unwrap() <= 1e-7);
    }

    #[test]
    fn without_an_object_paper_is_free_end(seed: u64, spatial: bool, extra in 0usize..=2) {
        let mut rng = Rng::new(seed);
        let n = rng.index(if spatial { 6 } else { 3 }, 10);
        let arms = random_arms(&mut rng, spatial, n, extra, true);
        let targets = arms::random_targets(&mut rng, &arms, false);
        let p = arms::problem(&arms, &targets);
        let paper = solver::solve(&p, &arms.view(), Method::Paper).unwrap();
        let free = solver::solve(&p, &arms.view(), Method::FreeEnd).unwrap();
        prop_assert_eq!(paper.method, Method::Paper);
        prop_assert_eq!(paper.rank, free.rank);
        prop_assert!((&paper.joint_stiffness - &free.joint_stiffness).norm() <= 1e-12 * free.joint_stiffness.norm());
    }
}

fn paper_targets(object: bool) -> Targets {
    // METHOD.md sec. 4: C_o = diag(0.001, 0.005, 0.006), C* = diag(0.001, 0.005, 0.005).
    let c_o = DVector::from_row_slice(&[0.001, 0.005, 0.006]);
    Targets {
        target_compliance: DMatrix::from_diagonal(&DVector::from_row_slice(&[0.001, 0.005, 0.005])),
        object_stiffness: object.then(|| DMatrix::from_diagonal(&c_o.map(|c| 1.0 / c))),
        weights: DVector::from_element(3, 1.0),
    }
}

#[test]
fn paper_contact_moves_by_c_star_f() {
    // METHOD.md sec. 4 / the paper's Fig. 4: f = [10, -10, 0] N moves the contact
    // +1 cm in x and -5 cm in y.
    let arms = arms::paper_arm(&[]);
    let p = arms::problem(&arms, &paper_targets(true));
    let s = solver::solve(&p, &arms.view(), Method::Paper).unwrap();
    assert!(s.realizable && s.evaluation.bounded && s.evaluation.stable);
    let f = DVector::from_row_slice(&[10.0, -10.0, 0.0]);
    let dx = s.evaluation.true_compliance.unwrap() * f;
    assert_relative_eq!(
        dx,
        DVector::from_row_slice(&[0.010, -0.050, 0.0]),
        epsilon = 1e-9
    );
}

#[test]
fn paper_multi_point_model_is_exact_but_the_chain_is_not() {
    // METHOD.md sec. 5: a point in the middle of link 4 (and the contact): 6 <= 8 rows, so
    // the model (25) equals K*, yet the true compliance deviates (~10 % in some entries).
    // The exact method fixes that.
    let mid4 = PlanarPoint {
        link: 3,
        fraction: 0.5,
        frame_angle: 0.0,
        rows: vec![0, 1, 2],
    };
    let arms = arms::paper_arm(&[mid4]);
    let mut targets = paper_targets(true);
    let mut c = DMatrix::zeros(6, 6);
    // Point: stiff toward the obstacle and in rotation (0.001), softer along the link.
    c.view_mut((0, 0), (3, 3))
        .copy_from(&DMatrix::from_diagonal(&DVector::from_row_slice(&[
            0.001, 0.005, 0.001,
        ])));
    c.view_mut((3, 3), (3, 3))
        .copy_from(&targets.target_compliance);
    targets.target_compliance = c;
    targets.weights = DVector::from_element(6, 1.0);
    let p = arms::problem(&arms, &targets);
    let paper = solver::solve(&p, &arms.view(), Method::Paper).unwrap();
    assert!(paper.realizable);
    assert_relative_eq!(
        paper.model_stiffness,
        paper.target_stiffness,
        epsilon = 1e-6,
        max_relative = 1e-9
    );
    let paper_error = paper.evaluation.compliance_error.unwrap();
    assert!(
        paper_error > 1e-3,
        "paper's true compliance error {paper_error}"
    );
    let exact = solver::solve(&p, &arms.view(), Method::Exact).unwrap();
    assert!(exact.realizable && exact.evaluation.stable);
    assert!(exact.evaluation.compliance_error.unwrap() < 1e-9);
}
