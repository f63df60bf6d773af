//! Contact history as a fixed number of f64 words, so that checkpoints can store any law's
//! history exactly.

use crate::math::DVec3;

/// A per-contact history that converts to and from `WORDS` f64 values, bit for bit.
pub trait HistoryWords: Copy + Default + PartialEq {
    /// Number of f64 words.
    const WORDS: usize;
    /// Writes the words into `out` (`WORDS` long).
    fn write_words(&self, out: &mut [f64]);
    /// Reads a history back from `words` (`WORDS` long).
    fn read_words(words: &[f64]) -> Self;
    /// The history of the same contact seen from its other body (i and j swapped): what a
    /// pair's history becomes when the particles are renumbered and j comes before i.
    fn swapped(&self) -> Self;
}

impl HistoryWords for () {
    const WORDS: usize = 0;
    fn write_words(&self, _: &mut [f64]) {}
    fn read_words(_: &[f64]) -> Self {}
    fn swapped(&self) -> Self {}
}

impl HistoryWords for DVec3 {
    const WORDS: usize = 3;
    fn write_words(&self, out: &mut [f64]) {
        out.copy_from_slice(&self.to_array());
    }
    fn read_words(words: &[f64]) -> Self {
        DVec3::new(words[0], words[1], words[2])
    }
    /// Every vector history of the laws is i's relative to j (the tangential spring's
    /// displacement, the rolling spring's torque on i), so it changes sign.
    fn swapped(&self) -> Self {
        -*self
    }
}
