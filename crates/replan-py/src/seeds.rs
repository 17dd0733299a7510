//! Which episode a reset plays. `reset(seed=s)` plays episode `s` (the same episode as
//! `replan eval --seed s`); each later `reset()` without a seed plays the next episode of that
//! seed's sequence, `mix(s, [k])` for the k-th reset after it, so a training run never repeats
//! an episode by accident and is reproducible from the one seed. The derived seeds are below
//! 2^63 (NumPy's int64), and with `rng="numpy"` below 2^32 (NumPy's seed range).

use nav_world::numpy::LEGACY_SEED_LIMIT;
use nav_world::rng::mix;
use replan_pomdp::RngSource;

/// Derived seeds keep below 2^63, so that they fit NumPy's int64 (Gymnasium batches the vector
/// env's `episode_seed` infos into an int64 array).
const DERIVED_SEED_MASK: u64 = (1 << 63) - 1;

/// The episode-seed sequence of one environment.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct EpisodeSeeds {
    base: Option<u64>,
    resets: u64,
    numpy: bool,
}

impl EpisodeSeeds {
    /// The sequence for an environment drawing from `rng`.
    pub fn for_source(rng: RngSource) -> Self {
        Self {
            numpy: rng == RngSource::NumPy,
            ..Self::default()
        }
    }

    /// Whether a seed was ever given.
    pub fn is_seeded(&self) -> bool {
        self.base.is_some()
    }

    /// The episode seed of the next reset: `seed` when given (restarting the sequence), else the
    /// next one after the last given seed; `None` when no seed was ever given.
    pub fn next(&mut self, seed: Option<u64>) -> Option<u64> {
        match seed {
            Some(s) => {
                self.base = Some(s);
                self.resets = 0;
                Some(s)
            }
            None => {
                let base = self.base?;
                self.resets += 1;
                let s = mix(base, &[self.resets]);
                Some(if self.numpy {
                    s % LEGACY_SEED_LIMIT
                } else {
                    s & DERIVED_SEED_MASK
                })
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_given_seed_plays_itself_and_restarts_the_sequence() {
        let mut s = EpisodeSeeds::default();
        assert_eq!(s.next(None), None);
        assert_eq!(s.next(Some(7)), Some(7));
        let a = s.next(None).unwrap();
        let b = s.next(None).unwrap();
        assert!(a != 7 && b != a && a < 1 << 63 && b < 1 << 63);
        assert_eq!(s.next(Some(7)), Some(7));
        assert_eq!(s.next(None), Some(a));
        assert_eq!(s.next(None), Some(b));
        let mut n = EpisodeSeeds::for_source(RngSource::NumPy);
        n.next(Some(7));
        assert_eq!(n.next(None), Some(a % LEGACY_SEED_LIMIT));
    }
}
