//! Prints the accuracy tables and heap-allocation counts of `README.md` (markdown).
//!
//! `cargo run --release --bin report`

use linalg_compare::{
    FaerEigen, FaerPinv, Rng, TOL, Thin, faer_eigen_alloc, faer_pinv_alloc, faer_qr_pinv_alloc,
    faer_svd, nalgebra_eigen, nalgebra_svd, penrose, pinned,
};
use nalgebra::{DMatrix, DVector};

/// Counts every allocation (`testkit::allocations`).
#[global_allocator]
static ALLOCATOR: testkit::Counting = testkit::Counting;

/// A relative error above this is a wrong answer, not rounding.
const WRONG: f64 = 1e-6;

/// One test matrix: the matrix, its rank under `TOL`, its singular values if known.
struct Case {
    m: DMatrix<f64>,
    rank: usize,
    sigma: Option<Vec<f64>>,
}

/// Worst errors of one method over one family.
#[derive(Default)]
struct Stats {
    cases: usize,
    recomposition: f64,
    penrose: f64,
    rank_errors: usize,
    sigma: f64,
    wrong: usize,
}

impl Stats {
    fn add(&mut self, case: &Case, rec: Option<f64>, pen: f64, rank: usize, sig: Option<&[f64]>) {
        self.cases += 1;
        let rec_v = rec.unwrap_or(0.0);
        self.recomposition = self.recomposition.max(rec_v);
        let pen = if pen.is_nan() { f64::INFINITY } else { pen };
        self.penrose = self.penrose.max(pen);
        let rank_wrong = rank != case.rank;
        self.rank_errors += usize::from(rank_wrong);
        let mut sig_err = 0.0;
        if let (Some(truth), Some(got)) = (&case.sigma, sig) {
            let smax = truth.iter().copied().fold(0.0, f64::max);
            // Compare the retained ones; a missing one counts as 0.
            for (i, t) in truth.iter().enumerate().filter(|(_, t)| **t > TOL * smax) {
                let g = got.get(i).copied().unwrap_or(0.0);
                sig_err = f64::max(sig_err, (g - t).abs() / smax);
            }
            self.sigma = self.sigma.max(sig_err);
        }
        if rank_wrong || rec_v > WRONG || pen > WRONG || sig_err > WRONG {
            self.wrong += 1;
        }
    }
}

fn e(x: f64) -> String {
    if x == 0.0 {
        "0".into()
    } else {
        format!("{x:.1e}")
    }
}

const METHODS: [&str; 4] = ["ours", "nalgebra SVD", "faer SVD", "faer QR, else SVD"];

fn thin_stats(st: &mut Stats, case: &Case, svd: Option<Thin>) {
    match svd {
        Some(svd) => {
            let (t, u) = svd.full_rank(TOL);
            let rec = (&t * &u - &case.m).norm() / case.m.norm();
            let p = svd.pseudo_inverse(TOL);
            let s: Vec<f64> = svd.s.iter().copied().collect();
            st.add(
                case,
                Some(rec),
                penrose(&case.m, &p),
                svd.rank(TOL),
                Some(&s),
            );
        }
        None => st.add(case, Some(f64::INFINITY), f64::INFINITY, 0, None),
    }
}

fn evaluate(cases: &[Case]) -> [Stats; 4] {
    let mut stats: [Stats; 4] = Default::default();
    for case in cases {
        let m = &case.m;
        // Ours: the pseudo-inverse as the solver takes it, the factorisation's recomposition
        // and singular values.
        let (p, rank) = solver::pseudo_inverse(m, TOL);
        let (t, u) = solver::full_rank_factorization(m, TOL);
        let rec = (&t * &u - m).norm() / m.norm();
        let s: Vec<f64> = t.column_iter().map(|c| c.norm()).collect();
        stats[0].add(case, Some(rec), penrose(m, &p), rank, Some(&s));
        thin_stats(&mut stats[1], case, Some(nalgebra_svd(m)));
        thin_stats(&mut stats[2], case, faer_svd(m));
        let (p, rank) = faer_qr_pinv_alloc(m, TOL);
        stats[3].add(case, None, penrose(m, &p), rank, None);
    }
    stats
}

fn print_family(name: &str, cases: &[Case]) {
    let stats = evaluate(cases);
    for (method, st) in METHODS.iter().zip(stats.iter()) {
        let rec = if *method == "faer QR, else SVD" {
            "-".to_string()
        } else {
            e(st.recomposition)
        };
        let sig = if cases[0].sigma.is_some() && *method != "faer QR, else SVD" {
            e(st.sigma)
        } else {
            "-".to_string()
        };
        println!(
            "| {name} | {} | {method} | {rec} | {} | {sig} | {} | {} |",
            st.cases,
            e(st.penrose),
            st.rank_errors,
            st.wrong
        );
    }
}

/// Random shape: rows 1..=30, cols 1..=40, or one of the solver's.
fn shape(rng: &mut Rng) -> (usize, usize) {
    const SOLVER: [(usize, usize); 5] = [(7, 13), (13, 7), (9, 15), (30, 134), (6, 7)];
    if rng.index(0, 4) == 0 {
        SOLVER[rng.index(0, SOLVER.len())]
    } else {
        (rng.index(1, 31), rng.index(1, 41))
    }
}

/// `U diag(s) V^T` with `s` from `spectrum(k, rng)` (descending), rank under `TOL`.
fn spectral(seed: u64, n: usize, spectrum: impl Fn(usize, &mut Rng) -> Vec<f64>) -> Vec<Case> {
    let mut rng = Rng::new(seed);
    (0..n)
        .map(|_| {
            let (rows, cols) = shape(&mut rng);
            let mut s = spectrum(rows.min(cols), &mut rng);
            s.sort_by(|a, b| b.total_cmp(a));
            let smax = s[0];
            let rank = s.iter().filter(|x| **x > TOL * smax).count();
            Case {
                m: rng.with_spectrum(rows, cols, &s),
                rank,
                sigma: Some(s),
            }
        })
        .collect()
}

fn accuracy() {
    println!(
        "| family | cases | method | max recomposition | max Penrose | max sigma error | rank errors | wrong |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    let n = 2000;
    // Known spectra. Every retained singular value is >= 10 TOL sigma_max and every dropped
    // one <= TOL / 10 sigma_max, so the rank under TOL is unambiguous.
    print_family(
        "well conditioned, full rank",
        &spectral(1, n, |k, r| (0..k).map(|_| r.uniform(0.1, 1.0)).collect()),
    );
    print_family(
        "exactly rank deficient",
        &spectral(2, n, |k, r| {
            let rank = r.index(1, k.max(2)).min(k);
            (0..k)
                .map(|i| if i < rank { r.uniform(1e-3, 1.0) } else { 0.0 })
                .collect()
        }),
    );
    print_family(
        "clustered (1 + 1e-12 u), some exact zeros",
        &spectral(3, n, |k, r| {
            let rank = r.index(1, k + 1);
            (0..k)
                .map(|i| {
                    if i < rank {
                        1.0 + 1e-12 * r.uniform(0.0, 1.0)
                    } else {
                        0.0
                    }
                })
                .collect()
        }),
    );
    print_family(
        "graded 1..1e-8, tail below 1e-10",
        &spectral(4, n, |k, r| {
            let rank = r.index(1, k + 1);
            (0..k)
                .map(|i| match i {
                    0 => 1.0,
                    i if i < rank => 10f64.powf(-r.uniform(0.0, 8.0)),
                    _ => 10f64.powf(-r.uniform(10.0, 16.0)),
                })
                .collect()
        }),
    );
    // The solver's shapes, no known spectrum.
    let mut rng = Rng::new(5);
    let products: Vec<Case> = (0..n)
        .map(|_| {
            let (rows, cols) = (rng.index(6, 31), rng.index(7, 135));
            let rank = rng.index(1, rows.min(cols) + 1);
            Case {
                m: rng.low_rank(rows, cols, rank),
                rank,
                sigma: None,
            }
        })
        .collect();
    print_family("U V^T, 6..30 x 7..134", &products);
    let mut rng = Rng::new(6);
    let j0: Vec<Case> = (0..n)
        .map(|_| {
            // Points of l rows, each moved by its proximal joints only; l zero object columns.
            let l = if rng.index(0, 2) == 0 { 3 } else { 6 };
            let (points, joints) = (rng.index(1, 5), rng.index(3, 20));
            let mut m = DMatrix::zeros(l * points, joints + l);
            let mut rank_cols = 0;
            let mut prox_all = Vec::new();
            for h in 0..points {
                let prox = if h + 1 == points {
                    joints
                } else {
                    rng.index(1, joints + 1)
                };
                prox_all.push(prox);
                for i in 0..l {
                    for j in 0..prox {
                        m[(h * l + i, j)] = rng.uniform(-1.0, 1.0);
                    }
                }
                rank_cols = rank_cols.max(prox);
            }
            // Rank of a random block-lower staircase: greedy over points sorted by prox.
            prox_all.sort_unstable();
            let mut rank = 0;
            for p in prox_all {
                rank = (rank + l).min(p.max(rank));
            }
            Case {
                m,
                rank: rank.min(rank_cols),
                sigma: None,
            }
        })
        .collect();
    print_family("J_0 = [A 0] staircase", &j0);
    let mut rng = Rng::new(7);
    let j1: Vec<Case> = (0..n)
        .map(|_| {
            let l = if rng.index(0, 2) == 0 { 3 } else { 6 };
            let (points, joints) = (rng.index(1, 5), rng.index(3, 20));
            let distal = rng.index(1, 4).min(joints);
            let r = l * points;
            let mut m = DMatrix::zeros(r, joints + l);
            let block = rng.matrix(r, distal + l);
            m.columns_mut(joints - distal, distal + l).copy_from(&block);
            Case {
                m,
                rank: r.min(distal + l),
                sigma: None,
            }
        })
        .collect();
    print_family("J_1, few nonzero columns", &j1);
    let item1: Vec<Case> = pinned::inputs()
        .into_iter()
        .map(|(_, m, rank)| Case {
            m,
            rank,
            sigma: None,
        })
        .collect();
    print_family("the 4 inputs of tests/nalgebra_svd.rs", &item1);
    println!();
    println!("| input | nalgebra recomposition | ours | faer |");
    println!("|---|---|---|---|");
    for (name, m, rank) in pinned::inputs() {
        let rel = |t: &DMatrix<f64>, u: &DMatrix<f64>| e((t * u - &m).norm() / m.norm());
        let (nt, nu) = nalgebra_svd(&m).full_rank(TOL);
        let (ot, ou) = solver::full_rank_factorization(&m, TOL);
        let (ft, fu) = faer_svd(&m).expect("converges").full_rank(TOL);
        assert_eq!((ot.ncols(), ft.ncols()), (rank, rank));
        println!(
            "| {name} | {} | {} | {} |",
            rel(&nt, &nu),
            rel(&ot, &ou),
            rel(&ft, &fu)
        );
    }
}

/// Symmetric eigen: nalgebra's `SymmetricEigen` (the solver's) against faer's.
fn eigen() {
    println!(
        "| family | cases | method | max recomposition | max orthogonality | max eigenvalue error | rank errors |"
    );
    println!("|---|---|---|---|---|---|---|");
    type Gen = Box<dyn Fn(&mut Rng) -> (DMatrix<f64>, Option<Vec<f64>>, usize)>;
    let families: [(&str, Gen); 3] = [
        (
            "B D B^T, n 2..30, rank 1..n, D of either sign",
            Box::new(|rng: &mut Rng| {
                let n = rng.index(2, 31);
                let k = rng.index(1, n + 1);
                let b = rng.matrix(n, k);
                let d = DVector::from_fn(k, |_, _| {
                    let s = if rng.uniform(0.0, 1.0) < 0.2 {
                        -1.0
                    } else {
                        1.0
                    };
                    s * rng.uniform(0.1, 10.0)
                });
                let kk = &b * DMatrix::from_diagonal(&d) * b.transpose();
                ((&kk + kk.transpose()) * 0.5, None, k)
            }),
        ),
        (
            "Q diag(l) Q^T, clustered 1 + 1e-12 u, exact zeros",
            Box::new(|rng: &mut Rng| {
                let n = rng.index(2, 31);
                let k = rng.index(1, n + 1);
                let l: Vec<f64> = (0..n)
                    .map(|i| {
                        if i < k {
                            1.0 + 1e-12 * rng.uniform(0.0, 1.0)
                        } else {
                            0.0
                        }
                    })
                    .collect();
                let q = rng.orthogonal(n);
                let kk = &q * DMatrix::from_diagonal(&DVector::from_row_slice(&l)) * q.transpose();
                ((&kk + kk.transpose()) * 0.5, Some(l), k)
            }),
        ),
        (
            "Q diag(l) Q^T, graded 1..1e-8 of either sign, tail below 1e-10",
            Box::new(|rng: &mut Rng| {
                let n = rng.index(2, 31);
                let k = rng.index(1, n + 1);
                let l: Vec<f64> = (0..n)
                    .map(|i| {
                        let s = if i > 0 && rng.uniform(0.0, 1.0) < 0.3 {
                            -1.0
                        } else {
                            1.0
                        };
                        s * match i {
                            0 => 1.0,
                            i if i < k => 10f64.powf(-rng.uniform(0.0, 8.0)),
                            _ => 10f64.powf(-rng.uniform(10.0, 16.0)),
                        }
                    })
                    .collect();
                let q = rng.orthogonal(n);
                let kk = &q * DMatrix::from_diagonal(&DVector::from_row_slice(&l)) * q.transpose();
                ((&kk + kk.transpose()) * 0.5, Some(l), k)
            }),
        ),
    ];
    for (seed, (name, generate)) in families.iter().enumerate() {
        let mut rng = Rng::new(100 + seed as u64);
        let mut worst = [[0.0f64; 3]; 2];
        let mut rank_errors = [0usize; 2];
        let cases = 2000;
        for _ in 0..cases {
            let (kk, truth, rank) = generate(&mut rng);
            let n = kk.nrows();
            let results = [
                nalgebra_eigen(&kk),
                faer_eigen_alloc(&kk).expect("converges"),
            ];
            for (w, (values, vectors)) in results.iter().enumerate() {
                let rec = (vectors * DMatrix::from_diagonal(values) * vectors.transpose() - &kk)
                    .norm()
                    / kk.norm();
                let orth = (vectors.transpose() * vectors - DMatrix::identity(n, n)).norm();
                let lmax = values.amax();
                let got_rank = values.iter().filter(|v| v.abs() > TOL * lmax).count();
                rank_errors[w] += usize::from(got_rank != rank);
                let mut val_err = 0.0;
                if let Some(t) = &truth {
                    let mut a: Vec<f64> = values.iter().copied().collect();
                    let mut b = t.clone();
                    a.sort_by(f64::total_cmp);
                    b.sort_by(f64::total_cmp);
                    let tmax = b.iter().fold(0.0f64, |m, x| m.max(x.abs()));
                    val_err = a
                        .iter()
                        .zip(&b)
                        .map(|(x, y)| (x - y).abs() / tmax)
                        .fold(0.0, f64::max);
                }
                for (slot, v) in worst[w].iter_mut().zip([rec, orth, val_err]) {
                    *slot = slot.max(v);
                }
            }
        }
        for (w, method) in ["nalgebra SymmetricEigen", "faer self_adjoint_eigen"]
            .iter()
            .enumerate()
        {
            let val = if name.starts_with("Q") {
                e(worst[w][2])
            } else {
                "-".into()
            };
            println!(
                "| {name} | {cases} | {method} | {} | {} | {val} | {} |",
                e(worst[w][0]),
                e(worst[w][1]),
                rank_errors[w]
            );
        }
    }
}

/// Heap allocations of one call, after one warm-up call.
fn count(mut f: impl FnMut()) -> u64 {
    f();
    testkit::allocations(f)
}

fn allocations() {
    println!("| call | 7x13 full rank | 30x134 rank 28 | 30x30 eigen |");
    println!("|---|---|---|---|");
    let mut rng = Rng::new(9);
    let small = rng.matrix(7, 13);
    let big = rng.low_rank(30, 134, 28);
    let b = rng.matrix(30, 24);
    let sym = &b * b.transpose();
    let mut ws_small = FaerPinv::new(7, 13);
    let mut ws_big = FaerPinv::new(30, 134);
    let mut ws_eig = FaerEigen::new(30);
    let rows: [(&str, u64, u64, String); 7] = [
        (
            "ours `pseudo_inverse`",
            count(|| {
                let _ = solver::pseudo_inverse(&small, TOL);
            }),
            count(|| {
                let _ = solver::pseudo_inverse(&big, TOL);
            }),
            "-".into(),
        ),
        (
            "ours `full_rank_factorization`",
            count(|| {
                let _ = solver::full_rank_factorization(&small, TOL);
            }),
            count(|| {
                let _ = solver::full_rank_factorization(&big, TOL);
            }),
            "-".into(),
        ),
        (
            "nalgebra `SVD::new` + pinv / `SymmetricEigen`",
            count(|| {
                let _ = nalgebra_svd(&small).pseudo_inverse(TOL);
            }),
            count(|| {
                let _ = nalgebra_svd(&big).pseudo_inverse(TOL);
            }),
            count(|| {
                let _ = nalgebra_eigen(&sym);
            })
            .to_string(),
        ),
        (
            "faer allocating SVD pinv / `self_adjoint_eigen`",
            count(|| {
                let _ = faer_pinv_alloc(&small, TOL);
            }),
            count(|| {
                let _ = faer_pinv_alloc(&big, TOL);
            }),
            count(|| {
                let _ = faer_eigen_alloc(&sym);
            })
            .to_string(),
        ),
        (
            "faer allocating QR pinv",
            count(|| {
                let _ = faer_qr_pinv_alloc(&small, TOL);
            }),
            count(|| {
                let _ = faer_qr_pinv_alloc(&big, TOL);
            }),
            "-".into(),
        ),
        (
            "faer SVD pinv over scratch / eigen over scratch",
            count(|| {
                let _ = ws_small.svd(&small, TOL);
            }),
            count(|| {
                let _ = ws_big.svd(&big, TOL);
            }),
            count(|| {
                let _ = ws_eig.decompose(&sym).is_some();
            })
            .to_string(),
        ),
        (
            "faer QR pinv over scratch",
            count(|| {
                let _ = ws_small.qr(&small, TOL);
            }),
            count(|| {
                let _ = ws_big.qr(&big, TOL);
            }),
            "-".into(),
        ),
    ];
    for (name, a, b, c) in rows {
        println!("| {name} | {a} | {b} | {c} |");
    }
}

fn main() {
    println!("## Accuracy: pseudo-inverse and full-rank factorisation (tolerance {TOL:e})\n");
    accuracy();
    println!("\n## Accuracy: symmetric eigen-decomposition\n");
    eigen();
    println!("\n## Heap allocations per call (after one warm-up call)\n");
    allocations();
}
