//! Bit-exact replays of the NumPy random streams the original draws from (docs/fidelity.md,
//! deviation 1; the algorithms and the draw order are described in docs/numpy-streams.md).
//!
//! - [`SeedSequence`]: NumPy's seed hashing, as `default_rng(seed)` uses it.
//! - [`Pcg64`]: the PCG64 bit generator (rand_pcg's `Lcg128Xsl64`) with NumPy's seeding and its
//!   buffered 32-bit draws.
//! - [`Generator`]: the `Generator` methods the original calls (`uniform`, `integers`, `choice`).
//! - [`LegacyRandom`]: the legacy global stream (`np.random.seed`, `np.random.randint`).
//!
//! These are used only with `rng = "numpy"`; every other stream of the project stays ChaCha.

mod generator;
mod legacy_mt;
mod pcg64;
mod seed_sequence;

pub use generator::Generator;
pub use legacy_mt::{LEGACY_SEED_LIMIT, LegacyRandom};
pub use pcg64::Pcg64;
pub use seed_sequence::SeedSequence;
