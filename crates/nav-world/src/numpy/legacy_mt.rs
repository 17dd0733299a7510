//! The legacy global stream: `np.random.seed(s)` (MT19937 init_genrand, rand_mt's `Mt`) and
//! `np.random.randint(n)` with its masked rejection on 32-bit words.

use rand_mt::Mt;

/// Seeds `np.random.seed` accepts: 0 to 2^32 - 1.
pub const LEGACY_SEED_LIMIT: u64 = 1 << 32;

/// NumPy's legacy `RandomState` as far as the original uses it.
#[derive(Clone, PartialEq, Eq)]
pub struct LegacyRandom {
    mt: Box<Mt>,
    words: u64,
}

impl std::fmt::Debug for LegacyRandom {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("LegacyRandom")
    }
}

impl LegacyRandom {
    /// `np.random.seed(seed)`; NumPy refuses seeds from 2^32 on, so they are reduced mod 2^32
    /// here and callers check [`LEGACY_SEED_LIMIT`] first.
    pub fn seed(seed: u64) -> Self {
        Self {
            mt: Box::new(Mt::new(seed as u32)),
            words: 0,
        }
    }

    /// One tempered MT19937 word.
    #[inline]
    pub fn next_u32(&mut self) -> u32 {
        self.words += 1;
        self.mt.next_u32()
    }

    /// Words drawn since seeding.
    pub fn words_drawn(&self) -> u64 {
        self.words
    }

    /// `randint(n)` (int64) for n >= 1: 32-bit words masked to the smallest 2^k - 1 >= n - 1,
    /// redrawn while above n - 1; n = 1 draws nothing.
    ///
    /// # Panics
    /// When `n` is 0 or above 2^32 (never in the original: n is a tie count of at most 8).
    pub fn randint(&mut self, n: u64) -> u64 {
        assert!((1..=LEGACY_SEED_LIMIT).contains(&n), "randint({n})");
        let rng = (n - 1) as u32;
        if rng == 0 {
            return 0;
        }
        let mask = u32::MAX >> rng.leading_zeros();
        loop {
            let v = self.next_u32() & mask;
            if v <= rng {
                return v as u64;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    // NumPy 1.23.5 RandomState(seed).
    #[test]
    fn words_and_randint_match_numpy() {
        let mut r = LegacyRandom::seed(0);
        assert_eq!(
            [r.next_u32(), r.next_u32(), r.next_u32()],
            [2357136044, 2546248239, 3071714933]
        );
        let mut r = LegacyRandom::seed(0);
        let v: Vec<u64> = (0..8).map(|_| r.randint(3)).collect();
        assert_eq!(v, [0, 1, 0, 1, 1, 2, 0, 2]);
        let mut r = LegacyRandom::seed(1);
        let v: Vec<u64> = (0..6).map(|_| r.randint(5)).collect();
        assert_eq!(v, [3, 4, 0, 1, 3, 0]);
        let mut r = LegacyRandom::seed(42);
        let n = [3, 2, 5, 2, 8, 3, 3, 5];
        let v: Vec<u64> = n.iter().map(|&n| r.randint(n)).collect();
        assert_eq!(v, [2, 1, 4, 0, 2, 0, 0, 1]);
        let mut r = LegacyRandom::seed(2);
        assert_eq!(r.randint(1), 0);
        assert_eq!(r.next_u32(), 1872583848, "randint(1) draws nothing");
        assert_eq!(r.words_drawn(), 1);
    }
}
