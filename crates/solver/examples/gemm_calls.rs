//! The solver's product kernels (`src/dense.rs`, included as it is) against nalgebra's
//! `gemm` and `tr_mul_to` at the solver's shapes, timed in one run:
//!
//!     cargo run --profile bench -p multipoint-solver --example gemm_calls [-- KERNEL SHAPE N]
//!
//! Without arguments: a table of the median over 15 repeats of the mean ns of 20 000 calls
//! per kernel and shape, the two kernels of a row interleaved so that load hits both.
//! With `KERNEL` (`ours_mul`, `nalgebra_gemm`, `ours_tr_mul`, `nalgebra_tr_mul_to`),
//! `SHAPE` (`p,k,q`) and `N`: only that loop, to count under callgrind
//! (`--toggle-collect='*run_kernel*'`). `tests/dense_vs_nalgebra.rs` says why speed alone
//! does not decide it for `gemm`.

#[path = "../src/dense.rs"]
#[allow(
    dead_code,
    reason = "the file as the solver compiles it; only the products are used"
)]
mod dense;

use std::hint::black_box;
use std::time::Instant;

use nalgebra::DMatrix;
use testkit::SplitMix64;

const SHAPES: [(usize, usize, usize); 5] =
    [(6, 7, 7), (7, 6, 7), (12, 7, 12), (20, 20, 20), (30, 8, 30)];
const KERNELS: [&str; 4] = [
    "ours_mul",
    "nalgebra_gemm",
    "ours_tr_mul",
    "nalgebra_tr_mul_to",
];

/// `n` calls of `kernel` on `p x k` by `k x q` operands (`k x p` for the transposed ones).
#[inline(never)]
fn run_kernel(kernel: &str, (p, k, q): (usize, usize, usize), n: usize) -> f64 {
    let mut rng = SplitMix64::new(7);
    let mut random = |r, c| DMatrix::from_fn(r, c, |_, _| rng.uniform(-1.0, 1.0));
    let (a, at, b) = (random(p, k), random(k, p), random(k, q));
    let mut out = DMatrix::zeros(p, q);
    let start = Instant::now();
    for _ in 0..n {
        match kernel {
            "ours_mul" => dense::mul_into(&mut out, black_box(&a), &b),
            "nalgebra_gemm" => out.gemm(1.0, black_box(&a), &b, 0.0),
            "ours_tr_mul" => dense::tr_mul_into(&mut out, black_box(&at), &b),
            "nalgebra_tr_mul_to" => black_box(&at).tr_mul_to(&b, &mut out),
            other => panic!("unknown kernel {other}: one of {KERNELS:?}"),
        }
        black_box(&out);
    }
    start.elapsed().as_secs_f64() * 1e9 / n.max(1) as f64
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if let [kernel, shape, n] = &args[..] {
        let s: Vec<usize> = shape
            .split(',')
            .map(|x| x.parse().expect("SHAPE: p,k,q"))
            .collect();
        run_kernel(kernel, (s[0], s[1], s[2]), n.parse().expect("N: a count"));
        return;
    }
    println!(
        "| shape p x k x q | ours mul_into | nalgebra gemm | ratio | ours tr_mul_into | nalgebra tr_mul_to | ratio |"
    );
    println!("|---|---|---|---|---|---|---|");
    for shape in SHAPES {
        // 15 rounds, the kernels interleaved within each round (so load drifts hit all).
        let mut t = [[0.0; 15]; 4];
        for round in 0..15 {
            for (runs, kernel) in t.iter_mut().zip(KERNELS) {
                runs[round] = run_kernel(kernel, shape, 20_000);
            }
        }
        let m: Vec<f64> = t
            .iter_mut()
            .map(|runs| {
                runs.sort_by(f64::total_cmp);
                runs[7]
            })
            .collect();
        println!(
            "| {} x {} x {} | {:.0} ns | {:.0} ns | {:.2} | {:.0} ns | {:.0} ns | {:.2} |",
            shape.0,
            shape.1,
            shape.2,
            m[0],
            m[1],
            m[1] / m[0],
            m[2],
            m[3],
            m[3] / m[2]
        );
    }
}
