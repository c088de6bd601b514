//! The one symmetry test.

use nalgebra::DMatrix;

/// Whether `m` is square and symmetric to `tolerance` relative to its largest entry:
/// `|m_ij - m_ji| <= tolerance · max_kl |m_kl|` for every `i, j` [-]. Allocates nothing;
/// a NaN entry makes it false.
pub fn is_symmetric(m: &DMatrix<f64>, tolerance: f64) -> bool {
    if !m.is_square() {
        return false;
    }
    let d = m.as_slice();
    // The largest magnitude, NaN once any entry is NaN (then every comparison fails).
    let scale = d.iter().fold(0.0_f64, |a, x| {
        if x.abs() > a || x.is_nan() {
            x.abs()
        } else {
            a
        }
    });
    let bound = tolerance * scale;
    let n = m.nrows();
    // Column j (contiguous) against row j, below the diagonal: `m_ij` is `d[j n + i]`.
    (0..n).all(|j| (j + 1..n).all(|i| (d[j * n + i] - d[i * n + j]).abs() <= bound))
}
