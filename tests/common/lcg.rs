//! A small deterministic generator for test randomness (no dependency needed): Knuth's MMIX
//! linear congruential constants, the top 53 bits as a uniform `f64` on `[0, 1)`.
//!
//! A test binary uses it with `#[path = "common/lcg.rs"] mod lcg;`.

/// The generator's state.
pub struct Lcg(pub u64);

impl Lcg {
    /// The next uniform number on `[0, 1)`.
    pub fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}
