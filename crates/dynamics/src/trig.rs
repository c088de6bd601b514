//! A branch-free `sin_cos` for joint angles.
//!
//! `f64::sin_cos` (glibc's `sincos`) picks its method by the size of the argument; with
//! joint angles spread over ±π those branches go either way from call to call. Here the
//! argument is reduced by the nearest multiple of π/2 (Cody and Waite's three-part π/2),
//! both kernels are evaluated on the remainder (fdlibm's `__kernel_sin` /
//! `__kernel_cos` minimax polynomials on [-π/4, π/4], errors below one ulp) and the
//! quadrant swaps and negates them by bit operations. No branch depends on the angle
//! except the one, always taken for joint angles, that sends |x| above [`REDUCED_MAX`]
//! (or NaN, infinity) to `f64::sin_cos`.

/// Above this |x| [rad] the three-part reduction is not exact enough (`k π/2` needs
/// `k < 2^20` for `k * PIO2_1` and `k * PIO2_2` to be exact: both have 33 significant bits).
const REDUCED_MAX: f64 = 1.0e5;

/// `2/π`.
const FRAC_2_PI: f64 = std::f64::consts::FRAC_2_PI;
/// π/2 in three parts (fdlibm `e_rem_pio2.c`: `pio2_1`, `pio2_2`, `pio2_2t`), the first
/// two of 33 bits.
const PIO2_1: f64 = 1.5707963267341256;
const PIO2_2: f64 = 6.077100506303966e-11;
const PIO2_2T: f64 = 2.0222662487959506e-21;
/// `1.5 * 2^52`: adding it rounds a |y| < 2^51 to the nearest integer, left in the low
/// bits of the sum.
const ROUNDER: f64 = 6_755_399_441_055_744.0;

/// fdlibm `k_sin.c`: `sin(r) = r + r^3 (S1 + r^2 (S2 + ...))` on [-π/4, π/4].
const S1: f64 = -0.16666666666666632;
const S2: f64 = 0.00833333333332249;
const S3: f64 = -0.0001984126982985795;
const S4: f64 = 2.7557313707070068e-06;
const S5: f64 = -2.5050760253406863e-08;
const S6: f64 = 1.58969099521155e-10;
/// fdlibm `k_cos.c`: `cos(r) = 1 - r^2/2 + r^4 (C1 + r^2 (C2 + ...))` on [-π/4, π/4].
const C1: f64 = 0.0416666666666666;
const C2: f64 = -0.001388888888887411;
const C3: f64 = 2.480158728947673e-05;
const C4: f64 = -2.7557314351390663e-07;
const C5: f64 = 2.087572321298175e-09;
const C6: f64 = -1.1359647557788195e-11;

const SIGN: u64 = 1 << 63;

/// `(sin x, cos x)`, within about one ulp of the exact values (the kernels' error plus
/// the reduction's, `|r| <= π/4` computed to about `k * 2^-118` absolute).
#[inline]
pub(crate) fn sin_cos(x: f64) -> (f64, f64) {
    if x.is_nan() || x.abs() > REDUCED_MAX {
        return x.sin_cos();
    }
    let t = x * FRAC_2_PI + ROUNDER;
    let k = t - ROUNDER;
    let quadrant = t.to_bits();
    let r = ((x - k * PIO2_1) - k * PIO2_2) - k * PIO2_2T;
    let z = r * r;
    let sin = r + r * z * (S1 + z * (S2 + z * (S3 + z * (S4 + z * (S5 + z * S6)))));
    // fdlibm's cos kernel: 1 - z/2 rounded as w, then the part of it w lost.
    let hz = 0.5 * z;
    let w = 1.0 - hz;
    let cos =
        w + (((1.0 - w) - hz) + z * z * (C1 + z * (C2 + z * (C3 + z * (C4 + z * (C5 + z * C6))))));
    // x = k π/2 + r: quadrant 1 gives (cos r, -sin r), 2 (-sin r, -cos r), 3 (-cos r, sin r).
    let swap = 0u64.wrapping_sub(quadrant & 1);
    let (sb, cb) = (sin.to_bits(), cos.to_bits());
    let s_out = (sb & !swap) | (cb & swap);
    let c_out = (cb & !swap) | (sb & swap);
    let s_sign = (quadrant & 2) << 62;
    let c_sign = (quadrant.wrapping_add(1) & 2) << 62;
    (
        f64::from_bits(s_out ^ (s_sign & SIGN)),
        f64::from_bits(c_out ^ (c_sign & SIGN)),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Distance in ulps of `got` from `expected` (of the larger magnitude's spacing).
    fn ulps(got: f64, expected: f64) -> f64 {
        let spacing = |v: f64| {
            let a = v.abs().max(f64::MIN_POSITIVE);
            f64::from_bits(a.to_bits() + 1) - a
        };
        (got - expected).abs() / spacing(expected.abs().max(got.abs()))
    }

    #[test]
    fn sin_cos_agrees_with_the_library() {
        // Both are within about one ulp of the exact value (fdlibm's kernels < 1 ulp,
        // glibc's sin and cos < 1 ulp): they may differ by up to 2 ulps of the result,
        // and where sin or cos is small (x near a multiple of π/2), by the reduction's
        // absolute error, far below 2^-60; bound: 2 ulps or 2^-60 absolute.
        let mut rng = testkit::SplitMix64::new(0x51C0);
        let check = |x: f64| {
            let (s, c) = sin_cos(x);
            let (es, ec) = x.sin_cos();
            for (got, want, what) in [(s, es, "sin"), (c, ec, "cos")] {
                let close = ulps(got, want) <= 2.0 || (got - want).abs() <= 2f64.powi(-60);
                assert!(close, "{what}({x:e}) = {got:e}, library {want:e}");
            }
        };
        for _ in 0..200_000 {
            check(rng.uniform(-7.0, 7.0));
        }
        for _ in 0..20_000 {
            check(rng.uniform(-REDUCED_MAX, REDUCED_MAX));
        }
        // Around the quadrant boundaries, where the rounding of x 2/π may go either way.
        for k in -8..=8 {
            let b = f64::from(k) * std::f64::consts::FRAC_PI_4;
            for d in [-1e-12, -1e-16, 0.0, 1e-16, 1e-12] {
                check(b + d);
            }
        }
        for x in [0.0, -0.0, 1e-300, REDUCED_MAX, -REDUCED_MAX, 1e6, 1e300] {
            check(x);
        }
        assert!(sin_cos(f64::NAN).0.is_nan() && sin_cos(f64::INFINITY).1.is_nan());
    }
}
