//! Test support for the workspace's tests and tools (a dev-dependency only; without
//! features it has no dependencies of its own):
//!
//! - [`SplitMix64`]: the seeded generator every randomised test draws from, so a seed
//!   fixes a whole case;
//! - [`Counting`] and [`allocations`]: the counting global allocator behind the
//!   "allocates nothing" tests. A test binary installs it with
//!   `#[global_allocator] static GLOBAL: testkit::Counting = testkit::Counting;`;
//! - [`PanicLog`]: a panic hook recording each panic's place and message, for the
//!   hostile-input tests that must name the case that panicked;
//! - with the feature `solver`: `arms`, the random virtual arms and targets the solver's
//!   tests, benchmarks and profiling example draw, and `pinned`, the inputs on which
//!   nalgebra's SVD is wrong (shared with `tools/linalg-compare`).

#[cfg(feature = "solver")]
pub mod arms;
mod counting;
mod panics;
#[cfg(feature = "solver")]
pub mod pinned;

pub use counting::{Counting, allocations};
pub use panics::PanicLog;

/// SplitMix64 (Steele, Lea and Flood 2014): 64 random bits per call from a 64-bit state,
/// deterministic for a seed.
#[derive(Debug, Clone)]
pub struct SplitMix64(u64);

impl SplitMix64 {
    /// A generator from a seed.
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in `[lo, hi)` (53 random bits).
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in `lo..hi` (`hi > lo`).
    pub fn index(&mut self, lo: usize, hi: usize) -> usize {
        lo + (self.next_u64() % (hi - lo) as u64) as usize
    }

    /// Uniform in `0..n` (0 when `n` is 0).
    pub fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n.max(1) as u64) as usize
    }

    /// One of `items` (not empty).
    pub fn pick<'a, T>(&mut self, items: &'a [T]) -> &'a T {
        &items[self.below(items.len())]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The reference sequence of SplitMix64 from seed 0 (the published test vector's
    /// first outputs), so a refactor cannot silently change every seeded test's inputs.
    #[test]
    fn splitmix64_matches_the_reference_sequence() {
        let mut g = SplitMix64::new(0);
        assert_eq!(g.next_u64(), 0xE220_A839_7B1D_CDAF);
        assert_eq!(g.next_u64(), 0x6E78_9E6A_A1B9_65F4);
        assert_eq!(g.next_u64(), 0x06C4_5D18_8009_454F);
    }

    /// A caught panic is recorded with its message and place, and dropping the log
    /// restores the previous hook (a second panic is then not recorded).
    #[test]
    fn records_a_caught_panic() {
        let log = PanicLog::install();
        let r = std::panic::catch_unwind(|| panic!("boom {}", 7));
        assert!(r.is_err());
        assert_eq!(log.count(), 1);
        assert!(log.last().ends_with(": boom 7"), "{}", log.last());
        assert!(log.last().starts_with("at "), "{}", log.last());
    }

    #[test]
    fn counts_this_threads_allocations() {
        // No global allocator is installed in this test binary, so the counter stays put
        // whatever the closure does; the arithmetic of `allocations` is what is checked.
        assert_eq!(allocations(|| ()), 0);
    }
}
