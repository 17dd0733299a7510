//! NumPy's PCG64 bit generator: rand_pcg's `Lcg128Xsl64` (the same LCG and XSL-RR output, proven
//! against NumPy's outputs in the tests) seeded as `default_rng(seed)` does, plus NumPy's
//! buffered 32-bit draw.

use rand::RngCore;
use rand_pcg::Lcg128Xsl64;

use super::SeedSequence;

/// PCG64 as NumPy holds it: the 128-bit LCG and the kept upper half of a 64-bit word.
#[derive(Clone, PartialEq, Eq)]
pub struct Pcg64 {
    lcg: Lcg128Xsl64,
    /// The high half of the last word split by [`Pcg64::next_u32`], if not yet used.
    kept: Option<u32>,
}

impl std::fmt::Debug for Pcg64 {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Pcg64").field("kept", &self.kept).finish()
    }
}

impl Pcg64 {
    /// The generator behind `numpy.random.default_rng(seed)`.
    pub fn default_rng(seed: u64) -> Self {
        Self::from_seed_sequence(&SeedSequence::new(seed))
    }

    /// Seeds from four 64-bit state words: initstate = w0 (high) w1, initseq = w2 (high) w3.
    pub fn from_seed_sequence(seq: &SeedSequence) -> Self {
        let w = seq.generate_state_u64(4);
        let initstate = (w[0] as u128) << 64 | w[1] as u128;
        let initseq = (w[2] as u128) << 64 | w[3] as u128;
        // NumPy: state = 0, step, += initstate, step. `Lcg128Xsl64::new` does the same:
        // inc = initseq << 1 | 1, state = (initstate + inc) stepped once.
        Self {
            lcg: Lcg128Xsl64::new(initstate, initseq),
            kept: None,
        }
    }

    /// One 64-bit output (never touches the 32-bit buffer).
    #[inline]
    pub fn next_u64(&mut self) -> u64 {
        self.lcg.next_u64()
    }

    /// NumPy's buffered 32-bit draw: the low half of a fresh word, then its kept high half.
    #[inline]
    pub fn next_u32(&mut self) -> u32 {
        if let Some(h) = self.kept.take() {
            return h;
        }
        let w = self.lcg.next_u64();
        self.kept = Some((w >> 32) as u32);
        w as u32
    }

    /// `random()`: the top 53 bits of one word, in [0, 1).
    #[inline]
    pub fn next_double(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / 9_007_199_254_740_992.0)
    }

    /// Whether a high half is kept for the next 32-bit draw.
    pub fn has_kept_u32(&self) -> bool {
        self.kept.is_some()
    }

    /// The kept high half, if any.
    pub fn kept_u32(&self) -> Option<u32> {
        self.kept
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    // NumPy 1.23.5: default_rng(0) and default_rng(2**32 + 5) raw outputs.
    #[test]
    fn raw_outputs_match_numpy() {
        let mut g = Pcg64::default_rng(0);
        assert_eq!(g.next_u64(), 0xa30febcfd9c2825f);
        assert_eq!(g.next_u64(), 0x4510bdf882d9d721);
        let mut g = Pcg64::default_rng((1 << 32) + 5);
        assert_eq!(g.next_u64(), 0xc6323ec321deb8d1);
        assert_eq!(g.next_u64(), 0x78814821c73a0583);
    }

    #[test]
    fn the_32_bit_buffer_survives_doubles() {
        let mut g = Pcg64::default_rng(0);
        assert_eq!(g.next_u32(), 0xd9c2825f);
        assert!(g.has_kept_u32());
        let _ = g.next_double();
        assert_eq!(g.next_u32(), 0xa30febcf);
        assert!(!g.has_kept_u32());
        let mut g = Pcg64::default_rng(0);
        assert_eq!(g.next_double(), 0.6369616873214543);
    }
}
