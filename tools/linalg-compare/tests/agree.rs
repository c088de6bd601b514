//! The comparison's own wrappers are right: every faer path returns a Moore-Penrose
//! pseudo-inverse of the right rank, the scratch paths give what the allocating ones give,
//! and all agree with ours on well-separated input.

use linalg_compare::{
    FaerEigen, FaerPinv, Rng, TOL, faer_eigen_alloc, faer_full_rank_alloc, faer_pinv_alloc,
    faer_qr_pinv_alloc, penrose,
};

/// `c n eps` with c = 10, n the larger dimension: a backward-stable method's residual scale.
fn rounding(rows: usize, cols: usize) -> f64 {
    10.0 * rows.max(cols) as f64 * f64::EPSILON
}

#[test]
fn faer_paths_are_pseudo_inverses_of_the_right_rank() {
    let mut rng = Rng::new(11);
    for case in 0..200 {
        let rows = rng.index(1, 31);
        let cols = rng.index(1, 40);
        let k = rows.min(cols);
        let rank = rng.index(1, k + 1);
        let s: Vec<f64> = (0..rank).map(|_| rng.uniform(0.1, 1.0)).collect();
        let m = rng.with_spectrum(rows, cols, &s);
        let bound = rounding(rows, cols);
        let (ours, our_rank) = solver::pseudo_inverse(&m, TOL);
        assert_eq!(our_rank, rank, "case {case}");
        let mut ws = FaerPinv::new(rows, cols);
        let svd_rank = ws.svd(&m, TOL).unwrap();
        let svd_scratch = (ws.pinv().clone(), svd_rank);
        let qr_rank = ws.qr(&m, TOL).unwrap();
        let qr_scratch = (ws.pinv().clone(), qr_rank);
        for (name, (p, r)) in [
            ("svd alloc", faer_pinv_alloc(&m, TOL)),
            ("qr alloc", faer_qr_pinv_alloc(&m, TOL)),
            ("svd scratch", svd_scratch),
            ("qr scratch", qr_scratch),
        ] {
            assert_eq!(r, rank, "case {case} {name} {rows}x{cols}");
            let res = penrose(&m, &p);
            assert!(
                res <= bound,
                "case {case} {name} {rows}x{cols}: Penrose {res:e}"
            );
            // Singular values >= 0.1 of 1: the pseudo-inverse is determined to ~ 10 n eps.
            let diff = (&p - &ours).norm() / ours.norm();
            assert!(
                diff <= 10.0 * bound,
                "case {case} {name}: differs from ours by {diff:e}"
            );
        }
        let (t, u) = faer_full_rank_alloc(&m, TOL);
        assert_eq!(t.ncols(), rank);
        assert!((&t * &u - &m).norm() <= bound * m.norm());
        let r = ws.full_rank(&m, TOL).unwrap();
        let (us, _, v) = ws.factors();
        let rec = us.columns(0, r) * v.columns(0, r).transpose();
        assert!(
            (rec - &m).norm() <= bound * m.norm(),
            "case {case} scratch full rank"
        );
    }
}

#[test]
fn faer_eigen_paths_agree() {
    let mut rng = Rng::new(12);
    for n in [1, 2, 7, 13, 30] {
        let b = rng.matrix(n, n.div_ceil(2));
        let kk = &b * b.transpose();
        let (values, vectors) = faer_eigen_alloc(&kk).unwrap();
        let rec = &vectors * nalgebra::DMatrix::from_diagonal(&values) * vectors.transpose();
        assert!((rec - &kk).norm() <= rounding(n, n) * kk.norm(), "n {n}");
        let mut ws = FaerEigen::new(n);
        let (v2, q2) = ws.decompose(&kk).unwrap();
        assert!(
            (v2 - &values).norm() <= rounding(n, n) * values.norm(),
            "n {n}"
        );
        let rec = q2 * nalgebra::DMatrix::from_diagonal(v2) * q2.transpose();
        assert!((rec - &kk).norm() <= rounding(n, n) * kk.norm(), "n {n}");
    }
}
