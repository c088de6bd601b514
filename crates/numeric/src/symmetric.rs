//! The one symmetry test.

use nalgebra::DMatrix;

/// Whether `m` is square and symmetric to `tolerance` relative to its largest entry:
/// `|m_ij - m_ji| <= tolerance · max_kl |m_kl|` for every `i, j` [-]. Allocates nothing;
/// a NaN entry makes it false.
pub fn is_symmetric(m: &DMatrix<f64>, tolerance: f64) -> bool {
    if !m.is_square() {
        return false;
    }
    let scale = m.amax();
    let n = m.nrows();
    (0..n).all(|i| (0..i).all(|j| (m[(i, j)] - m[(j, i)]).abs() <= tolerance * scale))
}
