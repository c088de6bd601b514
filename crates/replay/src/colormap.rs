//! The colour map of every metric drawn in colour: the sweep page's point clouds here, and
//! the CLI's SVG heatmaps (`crates/cli/src/plot.rs`), so that a value has one colour
//! wherever it is shown.

/// Viridis sampled at nine stops (matplotlib's `viridis` at 0, 1/8, ..., 1), sRGB:
/// perceptually uniform and readable in grey.
pub const VIRIDIS: [[u8; 3]; 9] = [
    [68, 1, 84],
    [71, 44, 122],
    [59, 81, 139],
    [44, 113, 142],
    [33, 144, 141],
    [39, 173, 129],
    [92, 200, 99],
    [170, 220, 50],
    [253, 231, 37],
];

/// The colour of "no value" (a failed sample, an unbounded compliance error), sRGB.
pub const NO_VALUE: [u8; 3] = [200, 200, 200];

/// Viridis at `t` in `[0, 1]` (clamped; NaN gives [`NO_VALUE`]), linearly interpolated
/// between the [`VIRIDIS`] stops and rounded, sRGB.
pub fn viridis(t: f64) -> [u8; 3] {
    if t.is_nan() {
        return NO_VALUE;
    }
    let x = t.clamp(0.0, 1.0) * (VIRIDIS.len() - 1) as f64;
    let i = (x.floor() as usize).min(VIRIDIS.len() - 2);
    let f = x - i as f64;
    let (a, b) = (VIRIDIS[i], VIRIDIS[i + 1]);
    std::array::from_fn(|k| {
        (f64::from(a[k]) + (f64::from(b[k]) - f64::from(a[k])) * f).round() as u8
    })
}

/// Where `v` falls in `[lo, hi]`, as `viridis` takes it: `(v - lo) / (hi - lo)`, or 0.5
/// when the range is one value.
pub fn unit(v: f64, lo: f64, hi: f64) -> f64 {
    if hi > lo { (v - lo) / (hi - lo) } else { 0.5 }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The ends and the stops are the table's colours, a midpoint lies between its two
    /// stops (interpolation, rounded to the nearest of 256 levels), out-of-range values
    /// clamp, and NaN is the no-value grey.
    #[test]
    fn viridis_interpolates_its_stops() {
        assert_eq!(viridis(0.0), VIRIDIS[0]);
        assert_eq!(viridis(1.0), VIRIDIS[8]);
        assert_eq!(viridis(-3.0), VIRIDIS[0]);
        assert_eq!(viridis(7.0), VIRIDIS[8]);
        assert_eq!(viridis(f64::NAN), NO_VALUE);
        for (i, stop) in VIRIDIS.iter().enumerate() {
            assert_eq!(viridis(i as f64 / 8.0), *stop, "stop {i}");
        }
        for i in 0..8 {
            let mid = viridis((i as f64 + 0.5) / 8.0);
            for k in 0..3 {
                let (a, b) = (VIRIDIS[i][k], VIRIDIS[i + 1][k]);
                let exact = (f64::from(a) + f64::from(b)) / 2.0;
                assert!((f64::from(mid[k]) - exact).abs() <= 0.5, "{i} {k}");
            }
        }
        assert_eq!(unit(3.0, 1.0, 5.0), 0.5);
        assert_eq!(unit(2.0, 2.0, 2.0), 0.5);
    }
}
