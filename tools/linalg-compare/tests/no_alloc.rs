//! faer's low-level routines over preallocated scratch make no heap allocation (what a
//! 1 kHz control tick needs), counted by a thread-local counting allocator.

use testkit::allocations;

use linalg_compare::{FaerEigen, FaerPinv, Rng, TOL};
use nalgebra::DMatrix;

#[global_allocator]
static ALLOCATOR: testkit::Counting = testkit::Counting;

#[test]
fn faer_with_scratch_does_not_allocate() {
    let mut rng = Rng::new(7);
    for (rows, cols) in [(7, 13), (13, 7), (9, 15), (30, 134), (6, 7)] {
        let k = rows.min(cols);
        for m in [rng.matrix(rows, cols), rng.low_rank(rows, cols, k - 2)] {
            let mut ws = FaerPinv::new(rows, cols);
            // Warm up once (any lazily initialised state), then count.
            ws.svd(&m, TOL).unwrap();
            ws.qr(&m, TOL).unwrap();
            ws.full_rank(&m, TOL).unwrap();
            assert_eq!(
                allocations(|| {
                    ws.svd(&m, TOL).unwrap();
                }),
                0,
                "svd {rows}x{cols}"
            );
            assert_eq!(
                allocations(|| {
                    ws.qr(&m, TOL).unwrap();
                }),
                0,
                "qr {rows}x{cols}"
            );
            assert_eq!(
                allocations(|| {
                    ws.full_rank(&m, TOL).unwrap();
                }),
                0,
                "full rank {rows}x{cols}"
            );
        }
    }
    for n in [7, 30] {
        let b = rng.matrix(n, n - 1);
        let kk = &b * b.transpose();
        let mut ws = FaerEigen::new(n);
        ws.decompose(&kk).unwrap();
        assert_eq!(
            allocations(|| {
                ws.decompose(&kk).unwrap();
            }),
            0,
            "eigen {n}"
        );
    }
    // The counter does count: the allocating paths are seen.
    let m = DMatrix::<f64>::identity(7, 13);
    assert!(
        allocations(|| {
            solver::pseudo_inverse(&m, TOL);
        }) > 0
    );
}
