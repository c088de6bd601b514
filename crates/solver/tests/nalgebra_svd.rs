//! Why `linalg.rs` has its own SVD (issue 8, item 4): nalgebra 0.35's `SVD::new` returns
//! factors that do not multiply back to the matrix on some rank-deficient input of the
//! kinds the solver meets, while `solver::pseudo_inverse` and
//! `solver::full_rank_factorization` are accurate on the same input.
//!
//! Every input is written out (exact `f64` literals), so the test does not depend on a
//! generator. They come from seeded random families (`tools/linalg-compare`, README): with
//! a relative error above 1e-6 counted as wrong, nalgebra fails on 5 % of random `U V^T`
//! products of 6..30 x 7..134, 0.4 % of `J_1`-shaped and 0.15 % of `J_0`-shaped matrices
//! and on 1 to 5 % of exactly rank-deficient or clustered spectra; ours on none. nalgebra's
//! *rank* was right on every input; its singular values and vectors are not.
//!
//! Bounds. A backward-stable SVD (ours: Householder QR, then one-sided Jacobi, both
//! backward stable) returns the exact SVD of `M + E` with `|E|_F <= c n eps |M|_F`, n the
//! larger dimension and c a small constant; for an exactly rank-deficient M the dropped
//! singular values are themselves `O(n eps |M|)`. So the recomposition error is
//! `<= c n eps |M|_F`, and the Penrose residuals of `P = M^+` are `<= c n eps |M| |P|` (times
//! one more `|P|` for `P M P - P`). We take c = 10 (observed: below 1). "Wrong" below means
//! a relative error above 1e-6, 10^7 times that bound: nalgebra's recomposition errors here
//! are 2e-2 to 4e-1 of `|M|`, its scaled Penrose residuals 3e-4 to 5e-1.
//!
//! If nalgebra is fixed, the `nalgebra_*` assertions fail: the reason for the hand-written
//! SVD is then gone, and the comparison in `tools/linalg-compare` should be rerun.

mod common;

use common::Rng;
use nalgebra::{DMatrix, DVector, SVD, SymmetricEigen};

/// The solver's default relative rank tolerance.
const TOL: f64 = 1e-9;

/// Constant of the backward-error bound `c n eps |M|` (see the module doc).
const C: f64 = 10.0;

/// A relative error above this is not rounding: it is a wrong answer.
const WRONG: f64 = 1e-6;

/// `c n eps`, n the larger dimension of m.
fn rounding(m: &DMatrix<f64>) -> f64 {
    C * m.nrows().max(m.ncols()) as f64 * f64::EPSILON
}

/// The four Moore-Penrose residuals of p as a pseudo-inverse of m, each divided by the
/// scale it has for a backward-stable p: `M P M - M` by `|M| |P| |M|`, `P M P - P` by
/// `|P| |M| |P|`, and the asymmetry of `M P` and `P M` by `|M| |P|`; so each is
/// `O(n eps)` for a correct p and `O(1)` for a wrong one.
fn penrose_residuals(m: &DMatrix<f64>, p: &DMatrix<f64>) -> [f64; 4] {
    let (mn, pn) = (m.norm(), p.norm());
    let mp = m * p;
    let pm = p * m;
    [
        (&mp * m - m).norm() / (mn * pn * mn),
        (&pm * p - p).norm() / (pn * mn * pn),
        (&mp - mp.transpose()).norm() / (mn * pn),
        (&pm - pm.transpose()).norm() / (mn * pn),
    ]
}

/// nalgebra's SVD as the solver used it before `linalg.rs` had its own: sorted singular
/// values, rank and pseudo-inverse with the relative tolerance `TOL * sigma_max`.
struct Nalgebra {
    recomposition: f64,
    rank: usize,
    sigma: DVector<f64>,
    pinv: DMatrix<f64>,
}

fn nalgebra(m: &DMatrix<f64>) -> Nalgebra {
    let svd = SVD::new(m.clone(), true, true);
    let threshold = TOL * svd.singular_values.max();
    let recomposition = (svd.clone().recompose().unwrap() - m).norm() / m.norm();
    Nalgebra {
        recomposition,
        rank: svd.rank(threshold),
        sigma: svd.singular_values.clone(),
        pinv: svd.pseudo_inverse(threshold).unwrap(),
    }
}

/// Asserts the two facts on one input of known rank: nalgebra wrong, ours right.
fn check(name: &str, m: &DMatrix<f64>, rank: usize) {
    let bound = rounding(m);

    // nalgebra: the rank is right, the factors are not.
    let na = nalgebra(m);
    assert_eq!(na.rank, rank, "{name}: nalgebra's rank");
    assert!(
        na.recomposition > WRONG,
        "{name}: nalgebra's U S V^T now recomposes M to {:e} (fixed?)",
        na.recomposition
    );
    let residual = penrose_residuals(m, &na.pinv)[0];
    assert!(
        residual > WRONG,
        "{name}: nalgebra's pseudo-inverse now has |M P M - M| = {residual:e} |M||P||M| (fixed?)"
    );

    // Ours: same rank, recomposition and Penrose conditions at rounding level.
    let (t, u) = solver::full_rank_factorization(m, TOL);
    assert_eq!((t.ncols(), u.nrows()), (rank, rank), "{name}: our rank");
    let recomposition = (&t * &u - m).norm() / m.norm();
    assert!(
        recomposition <= bound,
        "{name}: T U recomposes M to {recomposition:e} > {bound:e}"
    );
    let (p, got) = solver::pseudo_inverse(m, TOL);
    assert_eq!(got, rank, "{name}: our pseudo-inverse's rank");
    for (k, r) in penrose_residuals(m, &p).into_iter().enumerate() {
        assert!(
            r <= bound,
            "{name}: Penrose condition {} residual {r:e} > {bound:e}",
            k + 1
        );
    }
    // Our singular values (the column norms of T, whose columns are orthogonal) against
    // nalgebra's: this is where nalgebra's error is, not in the count.
    let ours: Vec<f64> = t.column_iter().map(|c| c.norm()).collect();
    let worst = ours
        .iter()
        .zip(na.sigma.iter())
        .map(|(a, b)| (a - b).abs() / ours[0])
        .fold(0.0, f64::max);
    assert!(
        worst > WRONG,
        "{name}: nalgebra's singular values now agree with ours to {worst:e}"
    );
}

/// The input behind the claim in `linalg.rs` and the solver's README: a random 9 x 5 of
/// rank 3 (`a b`, a 9 x 3, b 3 x 5), the case proptest shrank to in
/// `linalg.proptest-regressions` (seed 2146480682164698885 of `tests/linalg.rs`'s
/// `low_rank`). nalgebra recomposes it with a 2 % error.
#[test]
fn nalgebra_fails_on_the_recorded_9x5_rank_3() {
    #[rustfmt::skip]
    let m = DMatrix::from_row_slice(9, 5, &[
        -0.1399107186249161, -0.12897965274739606, 0.3645707262940849, 0.7805917370861514, 0.08042892758905457,
        -0.1855542138512694, -0.6135996709560476, 0.8313879620979414, 0.5874949291007325, 0.1763920431342394,
        0.2724540222267709, -0.22010841509708243, -0.018447008960315203, -0.00665279082658482, 0.4424254205119385,
        0.33351118535217505, 0.3860995917680118, -0.4726658888375227, 1.0595084061841895, 0.5449250749576547,
        -0.05691057463032362, -1.0560984003077991, 1.0798936282368357, 0.18640707500738485, 0.42402823839313997,
        -0.3274896690090631, 0.5149110105463162, -0.0831521301540272, 0.8283459979665713, -0.42171252190821173,
        0.14431883975198367, -0.007402908040482449, -0.23286806943536598, -0.7440340043969949, -0.007241054895117949,
        0.36822203962197153, 0.8301382249150239, -0.8549961416783993, 1.4812575186043708, 0.5123987106809605,
        -0.5488962438129064, 1.0774350602607656, -0.6655018666969033, -0.6116109236040886, -1.325164286747651,
    ]);
    check("9x5 rank 3", &m, 3);
}

/// A rank-one 30 x 13 `x y^T` (the shape of a 30-row task against a 13-column virtual arm).
/// Its only nonzero singular value is `|x| |y|` exactly (to one rounding per entry);
/// nalgebra returns 7.373 for 6.786 (+8.6 %), and the recomposition is 42 % off.
#[test]
fn nalgebra_fails_on_a_rank_one_30x13() {
    #[rustfmt::skip]
    let x = DVector::from_row_slice(&[
        -0.8813861927625657, -0.20457261095280743, -0.13026471928833083, 0.5628822609767732,
        0.4749390618253695, 0.7623099869179415, 0.43046771819204754, 0.33857933066953927,
        0.7627064968740751, 0.279115316285371, 0.6176413991506264, 0.9775693561775982,
        0.5745503060365951, -0.6340076201673888, 0.11578623036103664, 0.8136904581689357,
        -0.8601631764650475, -0.8503487217153842, 0.8560924681157287, 0.7567805625348325,
        -0.34300650010938205, 0.1138486924584381, -0.28240927248320813, 0.998299537213432,
        0.7254432914300164, 0.11117046369912242, 0.8439913182826464, 0.1267645530574084,
        0.42200229251716115, -0.9855607337836578,
    ]);
    #[rustfmt::skip]
    let y = DVector::from_row_slice(&[
        -0.04409921487497703, -0.6960830066604289, 0.4038629966445373, 0.05215068050806093,
        0.5161462485512454, -0.08393577025314203, -0.8742439260603534, -0.31428393547130984,
        -0.8636826556087684, -0.5041790353410098, 0.5637092574288833, 0.8383498989306974,
        -0.10210457375101645,
    ]);
    let m = DMatrix::from_fn(30, 13, |i, j| x[i] * y[j]);
    let sigma = x.norm() * y.norm();
    let na = nalgebra(&m).sigma[0];
    assert!(
        (na - sigma).abs() > 1e-2 * sigma,
        "nalgebra's sigma_1 {na} is now |x||y| = {sigma} (fixed?)"
    );
    let (t, _) = solver::full_rank_factorization(&m, TOL);
    let ours = t.column(0).norm();
    assert!(
        (ours - sigma).abs() <= rounding(&m) * sigma,
        "our sigma_1 {ours} vs {sigma}"
    );
    check("30x13 rank 1", &m, 1);
}

/// A `J_1`-shaped 12 x 18 (4 points of 3 rows on a 15-joint planar arm, one joint distal to
/// every point, then the 3 object columns): only columns 14..18 are nonzero, rank 4.
/// nalgebra recomposes it with a 23 % error.
#[test]
fn nalgebra_fails_on_a_j1_shaped_12x18() {
    #[rustfmt::skip]
    let block = DMatrix::from_row_slice(12, 4, &[
        0.022514715338824765, -0.31195567386873213, 0.8750968212652102, -0.8274063392779885,
        -0.7590772211407155, 0.0851779956894323, -0.9510035441959439, -0.505160496182868,
        -0.12958052246491647, 0.8967094916258831, 0.6808573683737205, -0.7768686071931323,
        -0.4116441681864915, -0.5980221885804429, 0.19700170447250231, 0.3997157335194237,
        -0.20847342838695915, 0.7172856515038046, 0.5423097300377615, 0.2732329358988954,
        0.5725545205177303, -0.8431220008984261, -0.6016044221543644, 0.7934620339428027,
        0.35559251229747457, -0.584077981920458, 0.8169692054931228, -0.7576864635231608,
        0.22556744470049006, -0.24757868996254806, -0.47816743956985297, -0.7646561307229998,
        -0.644605909965932, -0.023639010527593207, -0.5646520727608899, -0.46062487575349187,
        0.855228020746789, -0.6462223994881695, -0.09655782808491042, -0.4768575627869278,
        -0.26575374148719266, 0.7295179335351456, -0.21425218374855337, -0.7381248869812185,
        0.1259564726407334, -0.41120677961773744, 0.8489787818176286, -0.7502834817756991,
    ]);
    let mut m = DMatrix::zeros(12, 18);
    m.columns_mut(14, 4).copy_from(&block);
    check("J_1 12x18 rank 4", &m, 4);
}

/// A `J_0 = [A | 0]`-shaped 6 x 17: two points of 3 rows on a 14-joint planar arm, the
/// first on link 1 (only joint 0 proximal), the second moved by all 14 joints, then the 3
/// zero object columns; rank 1 + 3 = 4. nalgebra recomposes it with a 4.5 % error.
#[test]
fn nalgebra_fails_on_a_j0_shaped_6x17() {
    let mut m = DMatrix::zeros(6, 17);
    for (i, v) in [
        -0.9883029910299779,
        -0.7873973532371992,
        -0.07358267624850456,
    ]
    .into_iter()
    .enumerate()
    {
        m[(i, 0)] = v;
    }
    #[rustfmt::skip]
    let rows = DMatrix::from_row_slice(3, 14, &[
        -0.9377011367571231, 0.5973070932948672, 0.1706326207423603, 0.6751191938662979,
        0.32401964054600274, -0.27379481177782394, -0.6229354045424422, -0.938489627555001,
        -0.13135154772640756, -0.15061702835309543, 0.9833606334803244, -0.46993975640647534,
        0.2300965579213481, 0.9648209454008891,
        0.07236691440689813, -0.27795615073485624, -0.42721284871053844, -0.08594373324588633,
        0.1241402622730925, -0.9090012946523676, 0.917120058864179, -0.8440029765852546,
        0.26119319760819537, 0.5993471377316262, 0.5729513259053465, 0.918494927892701,
        0.5773138018943131, -0.8745068596791361,
        0.25672206917285356, -0.5743373589667429, -0.1642854649286143, 0.8451030470044627,
        0.9217538265689047, -0.4920213398416118, -0.3934884750763381, -0.1957107934039175,
        -0.8200840574798822, 0.39618765194517147, -0.1395812981352489, -0.6349032420879532,
        -0.770301480021427, -0.6783711996831183,
    ]);
    m.view_mut((3, 0), (3, 14)).copy_from(&rows);
    check("J_0 6x17 rank 4", &m, 4);
}

/// nalgebra's `SymmetricEigen`, which the solver keeps, on the symmetric matrices it
/// decomposes: `K = B D B^T` of rank k <= n (n = 2..30; D diagonal with either sign, as for
/// `K_j` and `K_theta`), including exactly singular ones. A backward-stable eigensolver
/// gives `|Q L Q^T - K| <= c n eps |K|` and `|Q^T Q - I| <= c n eps`, and no eigenvalue of
/// the n - k zero ones above the rank tolerance. (300 seeded cases here; 5000 in the
/// compare tool, worst 4.9e-15 and 1.1e-14.)
#[test]
fn nalgebra_symmetric_eigen_is_accurate_on_low_rank_input() {
    let mut rng = Rng::new(0x5e1f_ad01);
    for case in 0..300 {
        let n = rng.index(2, 31);
        let k = rng.index(1, n + 1);
        let b = DMatrix::from_fn(n, k, |_, _| rng.uniform(-1.0, 1.0));
        let d = DVector::from_fn(k, |_, _| {
            let s = if rng.uniform(0.0, 1.0) < 0.2 {
                -1.0
            } else {
                1.0
            };
            s * rng.uniform(0.1, 10.0)
        });
        let kk = &b * DMatrix::from_diagonal(&d) * b.transpose();
        let kk = (&kk + kk.transpose()) * 0.5;
        let eig =
            SymmetricEigen::try_new(kk.clone(), 5.0 * f64::EPSILON, 10_000).expect("converges");
        let q = &eig.eigenvectors;
        let bound = rounding(&kk);
        let recomposition =
            (q * DMatrix::from_diagonal(&eig.eigenvalues) * q.transpose() - &kk).norm() / kk.norm();
        let orthogonality = (q.transpose() * q - DMatrix::identity(n, n)).norm();
        assert!(
            recomposition <= bound,
            "case {case} (n {n}, k {k}): recomposition {recomposition:e}"
        );
        assert!(
            orthogonality <= bound,
            "case {case} (n {n}, k {k}): orthogonality {orthogonality:e}"
        );
        let lmax = eig.eigenvalues.amax();
        let rank = eig
            .eigenvalues
            .iter()
            .filter(|v| v.abs() > TOL * lmax)
            .count();
        assert_eq!(rank, k, "case {case} (n {n}): rank");
    }
}
