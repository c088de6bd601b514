//! Criterion: ours against nalgebra's SVD and faer at the solver's sizes.
//!
//! Ids: `pinv/<rows>x<cols>/<full|deficient>/<method>`,
//! `full_rank/<rows>x<cols>/<full|deficient>/<method>`, `eigen/<n>/<method>`. `full` is a
//! random full-rank matrix (our certified-QR fast path), `deficient` a random product of
//! rank min(rows, cols) - 2 (our complete orthogonal decomposition or Jacobi path).

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use linalg_compare::{
    FaerEigen, FaerPinv, SHAPES, TOL, bench_inputs, bench_symmetric, faer_eigen_alloc,
    faer_full_rank_alloc, faer_pinv_alloc, faer_qr_pinv_alloc, nalgebra_eigen, nalgebra_svd,
};

fn pinv(c: &mut Criterion) {
    for (rows, cols) in SHAPES {
        for (kind, m) in bench_inputs(rows, cols) {
            let mut g = c.benchmark_group(format!("pinv/{rows}x{cols}/{kind}"));
            g.bench_function("ours", |b| {
                b.iter(|| solver::pseudo_inverse(black_box(&m), TOL))
            });
            g.bench_function("nalgebra_svd", |b| {
                b.iter(|| nalgebra_svd(black_box(&m)).pseudo_inverse(TOL))
            });
            g.bench_function("faer_svd_alloc", |b| {
                b.iter(|| faer_pinv_alloc(black_box(&m), TOL))
            });
            let mut ws = FaerPinv::new(rows, cols);
            g.bench_function("faer_svd_scratch", |b| {
                b.iter(|| ws.svd(black_box(&m), TOL))
            });
            g.bench_function("faer_qr_alloc", |b| {
                b.iter(|| faer_qr_pinv_alloc(black_box(&m), TOL))
            });
            g.bench_function("faer_qr_scratch", |b| b.iter(|| ws.qr(black_box(&m), TOL)));
            g.finish();
        }
    }
}

fn full_rank(c: &mut Criterion) {
    for (rows, cols) in SHAPES {
        for (kind, m) in bench_inputs(rows, cols) {
            let mut g = c.benchmark_group(format!("full_rank/{rows}x{cols}/{kind}"));
            g.bench_function("ours", |b| {
                b.iter(|| solver::full_rank_factorization(black_box(&m), TOL))
            });
            g.bench_function("faer_svd_alloc", |b| {
                b.iter(|| faer_full_rank_alloc(black_box(&m), TOL))
            });
            let mut ws = FaerPinv::new(rows, cols);
            g.bench_function("faer_svd_scratch", |b| {
                b.iter(|| ws.full_rank(black_box(&m), TOL))
            });
            g.finish();
        }
    }
}

fn eigen(c: &mut Criterion) {
    // K = B D B^T as the solver's K_j: rank 6 of 7 (one 6-D point on the iiwa) and 24 of 30
    // (four 6-D points).
    for (n, k) in [(7, 6), (30, 24)] {
        let kk = bench_symmetric(n, k);
        let mut g = c.benchmark_group(format!("eigen/{n}"));
        g.bench_function("nalgebra", |bn| bn.iter(|| nalgebra_eigen(black_box(&kk))));
        g.bench_function("faer_alloc", |bn| {
            bn.iter(|| faer_eigen_alloc(black_box(&kk)))
        });
        let mut ws = FaerEigen::new(n);
        g.bench_function("faer_scratch", |bn| {
            bn.iter(|| ws.decompose(black_box(&kk)).is_some())
        });
        g.finish();
    }
}

fn config() -> Criterion {
    Criterion::default()
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(2))
        .sample_size(50)
}

criterion_group! {
    name = benches;
    config = config();
    targets = pinv, full_rank, eigen
}
criterion_main!(benches);
