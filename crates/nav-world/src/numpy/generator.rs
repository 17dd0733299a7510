//! The `numpy.random.Generator` methods the original calls, with NumPy's exact mappings from
//! bits to values.

use super::Pcg64;

/// A NumPy `Generator` on PCG64.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Generator {
    bits: Pcg64,
}

impl Generator {
    /// `numpy.random.default_rng(seed)`.
    pub fn default_rng(seed: u64) -> Self {
        Self {
            bits: Pcg64::default_rng(seed),
        }
    }

    /// The bit generator.
    pub fn bits(&mut self) -> &mut Pcg64 {
        &mut self.bits
    }

    /// `random()`.
    pub fn random(&mut self) -> f64 {
        self.bits.next_double()
    }

    /// `uniform(low, high)` with scalar bounds: the range first, then one multiply and one add.
    pub fn uniform(&mut self, low: f64, high: f64) -> f64 {
        let range = high - low;
        low + range * self.bits.next_double()
    }

    /// `integers(low, high)` (int64, high exclusive) for ranges below 2^32: Lemire's method on
    /// buffered 32-bit words; an empty range (`high == low + 1`) draws nothing.
    ///
    /// # Panics
    /// When `high <= low` or the range needs NumPy's 64-bit variant (never in the original).
    pub fn integers(&mut self, low: i64, high: i64) -> i64 {
        assert!(high > low, "integers({low}, {high}): empty range");
        let rng = (high - low - 1) as u64;
        assert!(
            rng <= u32::MAX as u64,
            "integers: ranges above 2^32 are not replayed"
        );
        if rng == 0 {
            return low;
        }
        if rng == u32::MAX as u64 {
            return low + self.bits.next_u32() as i64;
        }
        low + self.bounded_u32(rng as u32 + 1) as i64
    }

    /// Lemire's nearly divisionless bounded draw in [0, e), as NumPy's `buffered_bounded_lemire_uint32`.
    fn bounded_u32(&mut self, e: u32) -> u32 {
        let mut m = self.bits.next_u32() as u64 * e as u64;
        let mut leftover = m as u32;
        if leftover < e {
            let threshold = e.wrapping_neg() % e;
            while leftover < threshold {
                m = self.bits.next_u32() as u64 * e as u64;
                leftover = m as u32;
            }
        }
        (m >> 32) as u32
    }

    /// The index `choice(seq)` picks from a sequence of `len` items (`integers(0, len)`).
    ///
    /// # Panics
    /// When `len` is 0.
    pub fn choice_index(&mut self, len: usize) -> usize {
        self.integers(0, len as i64) as usize
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    // NumPy 1.23.5, each list from a fresh default_rng(seed).
    #[test]
    fn methods_match_numpy() {
        let fresh = |s| Generator::default_rng(s);
        let mut g = fresh(0);
        let v: Vec<i64> = (0..5).map(|_| g.integers(0, 4)).collect();
        assert_eq!(v, [3, 2, 2, 1, 1]);
        let mut g = fresh(1);
        let v: Vec<usize> = (0..5).map(|_| g.choice_index(3)).collect();
        assert_eq!(v, [1, 1, 2, 2, 0]);
        let mut g = fresh(0);
        let v: Vec<i64> = (0..5).map(|_| g.integers(0, 1_000_003)).collect();
        assert_eq!(v, [850626, 636963, 511138, 269787, 307830]);
        let mut g = fresh(0);
        assert_eq!(g.uniform(1.0, 24.0), 15.650118808393449);
        #[allow(clippy::approx_constant)]
        let yaw = fresh(0).uniform(-3.14, 3.14);
        assert_eq!(yaw, 0.860119396378733);
        assert_eq!(fresh(1).uniform(-1.0, 1.0), 0.023643249400513433);
        let mut g = fresh(5);
        assert_eq!(g.integers(7, 8), 7);
        assert!(!g.bits().has_kept_u32(), "a one-item range draws nothing");
    }
}
