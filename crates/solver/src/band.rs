//! The smooth rank decision (issue 16 sec. 1): where a hard rank cut would drop or keep a
//! direction as its relative singular (or eigen) value crosses `rank_tolerance`, and so
//! make `K_j(q)` jump, a weight goes continuously from 0 to 1 over the band
//! `rank_tolerance <= x <= RANK_BAND * rank_tolerance` instead.
//!
//! With `s = ln(x / tol) / ln(RANK_BAND)` clamped to `[0, 1]`, the weight is the cubic
//! smoothstep `w(x) = s^2 (3 - 2 s)`: `w = 0` at and below the tolerance (what the hard cut
//! dropped stays dropped), `w = 1` at and above the band's top (what it kept is kept, bit
//! for bit), C1 in between, and `|x w'(x)| <= 1.5 / ln(RANK_BAND) = 0.33`.
//!
//! So a pseudo-inverse term `w(x) / lambda` (`x = lambda / lambda_max`) is continuous, is
//! never larger than the hard cut's `1 / lambda`, and inside the band varies with `lambda`
//! at most `1 + 0.33 = 1.33` times as fast as `1 / lambda` itself does there
//! (`|d(w / lambda) / d lambda| <= 1.33 / lambda^2`). A stiffness `k (1 - w(x))` on a
//! direction that is "without stiffness" below the band varies by at most
//! `0.33 k |dx| / x`.

/// The band's width as a ratio of its top to its bottom (`rank_tolerance`): two decades
/// [-]. At the default tolerance 1e-9 the band is `1e-9 <= x <= 1e-7` of the largest
/// singular value.
pub const RANK_BAND: f64 = 100.0;

/// The weight of a direction whose singular (or eigen) value is `ratio` times the
/// largest, under `rank_tolerance` (see the module doc): 0 at or below the tolerance, 1 at
/// or above `RANK_BAND * rank_tolerance` (and at `ratio >= 1`), the smoothstep in
/// `ln ratio` between. A tolerance of 0 is the hard cut at 0 (no band).
#[must_use]
pub fn rank_weight(ratio: f64, rank_tolerance: f64) -> f64 {
    let top = (rank_tolerance * RANK_BAND).min(1.0);
    if ratio.is_nan() || ratio <= rank_tolerance {
        0.0
    } else if ratio >= top || rank_tolerance <= 0.0 {
        1.0
    } else {
        let s = ((ratio / rank_tolerance).ln() / (top / rank_tolerance).ln()).clamp(0.0, 1.0);
        s * s * (3.0 - 2.0 * s)
    }
}

/// The band's top, `min(RANK_BAND * rank_tolerance, 1)`: a decomposition that certifies
/// every relative singular value above it needs no weights (all are 1).
#[must_use]
pub fn band_top(rank_tolerance: f64) -> f64 {
    (rank_tolerance * RANK_BAND).min(1.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The weight is 0 below, 1 above, monotone and continuous across the band, and its
    /// log-slope stays within the stated 1.5 / ln(RANK_BAND).
    #[test]
    fn the_weight_is_continuous_and_monotone_across_the_band() {
        let tol = 1e-9;
        assert_eq!(rank_weight(tol, tol), 0.0);
        assert_eq!(rank_weight(0.5 * tol, tol), 0.0);
        assert_eq!(rank_weight(RANK_BAND * tol, tol), 1.0);
        assert_eq!(rank_weight(1.0, tol), 1.0);
        let n = 20_000;
        let h = RANK_BAND.ln() / f64::from(n);
        let bound = 1.5 / RANK_BAND.ln();
        let mut last = 0.0;
        for i in 1..=n + 10 {
            let x = tol * (h * f64::from(i)).exp();
            let w = rank_weight(x, tol);
            assert!(w >= last, "monotone at {x:e}");
            // d w / d ln x over one step of ln x, to the step's second-order error.
            assert!((w - last) / h <= bound * (1.0 + 1e-3), "slope at {x:e}");
            last = w;
        }
        assert_eq!(last, 1.0);
        // No band for a zero tolerance: the hard cut at 0.
        assert_eq!(rank_weight(1e-300, 0.0), 1.0);
        assert_eq!(rank_weight(0.0, 0.0), 0.0);
        // A large tolerance's band is cut at 1 (the largest value keeps its weight 1).
        assert_eq!(rank_weight(1.0, 0.5), 1.0);
        assert!(rank_weight(0.7, 0.5) > 0.0 && rank_weight(0.7, 0.5) < 1.0);
    }
}
