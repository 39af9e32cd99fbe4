//! A small deterministic random source for tests: reproducible scenes without a dependency.

/// Knuth's MMIX linear congruential generator; the seed is the state.
pub struct Lcg(pub u64);

impl Lcg {
    fn step(&mut self) -> u64 {
        self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        self.0
    }

    /// Uniform in [0, 1), from the state's high 24 bits.
    pub fn unit(&mut self) -> f32 {
        (self.step() >> 40) as f32 / (1u64 << 24) as f32
    }

    /// Uniform in [lo, hi).
    pub fn range(&mut self, lo: f32, hi: f32) -> f32 {
        lo + (hi - lo) * self.unit()
    }

    /// Uniform in 0..n (`n` > 0).
    pub fn below(&mut self, n: u32) -> u32 {
        ((self.step() >> 33) % u64::from(n)) as u32
    }
}
