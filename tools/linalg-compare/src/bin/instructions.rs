//! Runs one benchmark operation `iters` times, for instruction counts under callgrind
//! (load-independent, unlike times on a shared machine):
//!
//! `valgrind --tool=callgrind --callgrind-out-file=/dev/null target/release/instructions
//! <op> <rows> <cols> <full|deficient> <iters>`; the difference of the totals at two
//! `iters` over the difference of `iters` is the count of one call (README, `count.sh`).
//! For `eigen_*` ops, rows = n and cols = the rank k.

use std::hint::black_box;

use linalg_compare::{
    FaerEigen, FaerPinv, TOL, bench_inputs, bench_symmetric, nalgebra_eigen, nalgebra_svd,
};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let [_, op, rows, cols, kind, iters] = &args[..] else {
        panic!("usage: instructions <op> <rows> <cols> <full|deficient> <iters>")
    };
    let (rows, cols): (usize, usize) = (rows.parse().unwrap(), cols.parse().unwrap());
    let iters: usize = iters.parse().unwrap();
    if let Some(method) = op.strip_prefix("eigen_") {
        let kk = bench_symmetric(rows, cols);
        let mut ws = FaerEigen::new(rows);
        for _ in 0..iters {
            match method {
                "nalgebra" => drop(black_box(nalgebra_eigen(black_box(&kk)))),
                "faer_scratch" => assert!(black_box(ws.decompose(black_box(&kk))).is_some()),
                _ => panic!("unknown op {op}"),
            }
        }
        return;
    }
    let [(_, full), (_, deficient)] = bench_inputs(rows, cols);
    let m = if kind == "full" { full } else { deficient };
    let mut ws = FaerPinv::new(rows, cols);
    for _ in 0..iters {
        match op.as_str() {
            "pinv_ours" => drop(black_box(solver::pseudo_inverse(black_box(&m), TOL))),
            "pinv_nalgebra_svd" => drop(black_box(nalgebra_svd(black_box(&m)).pseudo_inverse(TOL))),
            "pinv_faer_svd_scratch" => assert!(black_box(ws.svd(black_box(&m), TOL)).is_some()),
            "pinv_faer_qr_scratch" => assert!(black_box(ws.qr(black_box(&m), TOL)).is_some()),
            "full_rank_ours" => drop(black_box(solver::full_rank_factorization(
                black_box(&m),
                TOL,
            ))),
            "full_rank_faer_svd_scratch" => {
                assert!(black_box(ws.full_rank(black_box(&m), TOL)).is_some())
            }
            _ => panic!("unknown op {op}"),
        }
    }
}
