//! The crate's random numbers: seeded, so that every suite and test is reproducible.
use super::directions::dir;
use glam::DVec3;

/// A deterministic generator (SplitMix64): the suite must be reproducible and seedable.
pub struct Rng(u64);
impl Rng {
    pub fn new(seed: u64) -> Rng {
        Rng(seed)
    }
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    pub fn sphere(&mut self) -> DVec3 {
        let z = 2.0 * self.uniform() - 1.0;
        dir(z, std::f64::consts::TAU * self.uniform())
    }
}
