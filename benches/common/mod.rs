//! What the criterion benches share: a seeded generator for their input sets.
#![allow(dead_code, reason = "each bench uses part of it")]

/// Knuth's MMIX linear congruential generator: small, seeded, no dependency; inputs
/// are pre-generated with it outside the timed closures.
pub struct Lcg(pub u64);

impl Lcg {
    /// Uniform in [0, 1).
    pub fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in [lo, hi).
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }

    /// Uniform in [-half, half).
    pub fn symmetric(&mut self, half: f64) -> f64 {
        self.uniform(-half, half)
    }
}
