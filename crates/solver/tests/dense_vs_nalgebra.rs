//! Why the solver multiplies with its own kernels (`src/dense.rs`, included here as it is)
//! rather than nalgebra's allocation-free-looking `gemm` / `mul_to`: at the solver's sizes
//! (6 to 30 rows and columns) nalgebra hands every product with all four dimensions above
//! 5 to `matrixmultiply`, which allocates its packing buffer on every call, and a control
//! tick must not allocate (`tests/no_alloc.rs`). `tr_mul_to` is a column-by-column dot
//! product that does not allocate; it and ours are compared for speed in
//! `examples/gemm_calls.rs` (figures in benches/README.md, "Dense products").
//!
//! If nalgebra ever stops allocating here, the first test fails and the kernels should be
//! measured again against it.

#[path = "../src/dense.rs"]
#[allow(
    dead_code,
    reason = "the file as the solver compiles it; only the products are used"
)]
mod dense;

use nalgebra::DMatrix;
use testkit::{SplitMix64, allocations};

#[global_allocator]
static GLOBAL: testkit::Counting = testkit::Counting;

/// `(p, k, q)`: `p x k` times `k x q`, the shapes of a solve (6 task rows, 7 to 20 joints,
/// 12 to 30 stacked point rows).
const SHAPES: [(usize, usize, usize); 5] =
    [(6, 7, 7), (7, 6, 7), (12, 7, 12), (20, 20, 20), (30, 8, 30)];

fn random(rng: &mut SplitMix64, r: usize, c: usize) -> DMatrix<f64> {
    DMatrix::from_fn(r, c, |_, _| rng.uniform(-1.0, 1.0))
}

/// |x - y| <= k eps sum_l |a_il| |b_lj| entry by entry: the classical bound on two ways of
/// summing the same k products in floating point (Higham, Accuracy and Stability, 3.5).
fn assert_same_product(
    x: &DMatrix<f64>,
    y: &DMatrix<f64>,
    abs_a: &DMatrix<f64>,
    abs_b: &DMatrix<f64>,
) {
    let k = abs_a.ncols() as f64;
    let bound = abs_a * abs_b * (2.0 * k * f64::EPSILON);
    for ((x, y), b) in x.iter().zip(y.iter()).zip(bound.iter()) {
        assert!((x - y).abs() <= *b, "{x} vs {y} (bound {b})");
    }
}

#[test]
fn nalgebra_gemm_allocates_at_the_solvers_sizes_and_ours_does_not() {
    let mut rng = SplitMix64::new(14);
    for (p, k, q) in SHAPES {
        let (a, b) = (random(&mut rng, p, k), random(&mut rng, k, q));
        let mut theirs = DMatrix::zeros(p, q);
        let mut ours = DMatrix::zeros(p, q);
        // One warm-up each (thread-locals, first-touch), then count.
        theirs.gemm(1.0, &a, &b, 0.0);
        dense::mul_into(&mut ours, &a, &b);
        let n_gemm = allocations(|| theirs.gemm(1.0, &a, &b, 0.0));
        let n_mul_to = allocations(|| a.mul_to(&b, &mut theirs));
        let n_ours = allocations(|| dense::mul_into(&mut ours, &a, &b));
        assert_eq!(n_ours, 0, "{p}x{k}x{q}: ours allocated");
        if p.min(k).min(q) > 5 {
            assert!(
                n_gemm >= 1 && n_mul_to >= 1,
                "{p}x{k}x{q}: gemm {n_gemm}, mul_to {n_mul_to}"
            );
        }
        assert_same_product(&ours, &theirs, &a.abs(), &b.abs());
    }
}

#[test]
fn transposed_products_agree_and_neither_allocates() {
    let mut rng = SplitMix64::new(15);
    for (p, k, q) in SHAPES {
        // a^T b with a: k x p; a b^T with b: q x k.
        let (a, b) = (random(&mut rng, k, p), random(&mut rng, k, q));
        let mut theirs = DMatrix::zeros(p, q);
        let mut ours = DMatrix::zeros(p, q);
        a.tr_mul_to(&b, &mut theirs);
        dense::tr_mul_into(&mut ours, &a, &b);
        let n_theirs = allocations(|| a.tr_mul_to(&b, &mut theirs));
        let n_ours = allocations(|| dense::tr_mul_into(&mut ours, &a, &b));
        assert_eq!((n_theirs, n_ours), (0, 0), "{p}x{k}x{q}");
        let abs_at = a.abs().transpose();
        assert_same_product(&ours, &theirs, &abs_at, &b.abs());

        let (c, d) = (random(&mut rng, p, k), random(&mut rng, q, k));
        dense::mul_tr_into(&mut ours, &c, &d);
        let n_ours = allocations(|| dense::mul_tr_into(&mut ours, &c, &d));
        assert_eq!(n_ours, 0, "{p}x{k}x{q}: mul_tr");
        assert_same_product(&ours, &(&c * d.transpose()), &c.abs(), &d.abs().transpose());
    }
}
