//! Where Dijkstra's path descent takes its tie-breaks from: our ChaCha stream, or the original's
//! legacy NumPy stream (`np.random.randint` on MT19937) for `rng = "numpy"` (docs/fidelity.md,
//! deviation 1).

use nav_world::numpy::LegacyRandom;
use nav_world::rng::{self, SimRng, stream};

/// Picks one of `n` tied offsets.
pub trait TiePick {
    /// An index in `0..n`, `n >= 2`.
    fn pick(&mut self, n: usize) -> usize;
}

impl TiePick for SimRng {
    fn pick(&mut self, n: usize) -> usize {
        rng::below(self, n as u64) as usize
    }
}

impl TiePick for LegacyRandom {
    fn pick(&mut self, n: usize) -> usize {
        self.randint(n as u64) as usize
    }
}

/// The tie stream of one planner.
#[derive(Debug, Clone)]
// One per planner, built once per episode: boxing the default variant would only add a pointer hop.
#[allow(clippy::large_enum_variant)]
pub enum TieBreak {
    /// `(seed, stream::DIJKSTRA_TIES)` on ChaCha8.
    ChaCha(SimRng),
    /// The episode's legacy NumPy stream, `np.random.seed(seed)`.
    NumPy(LegacyRandom),
}

impl TieBreak {
    pub fn chacha(seed: u64) -> Self {
        Self::ChaCha(rng::stream_rng(seed, stream::DIJKSTRA_TIES))
    }

    pub fn numpy(seed: u64) -> Self {
        Self::NumPy(LegacyRandom::seed(seed))
    }

    /// 32-bit words drawn from the legacy stream so far (`None` on ChaCha).
    pub fn legacy_words(&self) -> Option<u64> {
        match self {
            Self::ChaCha(_) => None,
            Self::NumPy(r) => Some(r.words_drawn()),
        }
    }

    /// Skips `n` legacy words (ties of earlier searches this planner did not run).
    pub fn skip_legacy(&mut self, n: u64) {
        if let Self::NumPy(r) = self {
            for _ in 0..n {
                r.next_u32();
            }
        }
    }
}

impl TiePick for TieBreak {
    #[inline]
    fn pick(&mut self, n: usize) -> usize {
        match self {
            Self::ChaCha(r) => r.pick(n),
            Self::NumPy(r) => r.pick(n),
        }
    }
}
