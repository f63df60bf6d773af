//! Seeded random numbers for reproducible set-ups (particle insertion, orientations, test
//! inputs): the same seed gives the same stream on every platform and every version. The time
//! step itself uses no random numbers.

use crate::math::DQuat;
use crate::math::portable::{cos, sin};

/// A small seeded pseudo-random generator (SplitMix64, Steele, Lea and Flood 2014): the same
/// seed gives the same stream on every platform and every version of dustsim.
#[derive(Debug, Clone)]
pub struct SplitMix64(u64);

impl SplitMix64 {
    /// A generator with the given seed.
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

    /// A uniform number in [0, 1).
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// A uniform number in [lo, hi).
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.uniform()
    }
}

/// A uniformly distributed random rotation (Shoemake 1992: a unit quaternion from three
/// uniform numbers).
pub fn random_orientation(rng: &mut SplitMix64) -> DQuat {
    let (u1, u2, u3) = (rng.uniform(), rng.uniform(), rng.uniform());
    let tau = 2.0 * std::f64::consts::PI;
    let (a, b) = ((1.0 - u1).sqrt(), u1.sqrt());
    DQuat::from_xyzw(
        a * sin(tau * u2),
        a * cos(tau * u2),
        b * sin(tau * u3),
        b * cos(tau * u3),
    )
}
