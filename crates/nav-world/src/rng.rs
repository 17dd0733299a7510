//! Named, portable random streams.
//!
//! Every random stream of the simulation is a ChaCha8 generator whose 32-byte key is derived from
//! `(seed, stream id)` through SplitMix64. Nothing depends on thread, shard or wall time, and the
//! samplers below are our own, so values stay fixed across `rand` releases.

use rand::{RngCore, SeedableRng};
pub use rand_chacha::ChaCha8Rng as SimRng;

/// Stream identifiers. The numbers are part of the results' identity: never renumber.
pub mod stream {
    pub const SCENARIO: u64 = 1;
    pub const PRM: u64 = 2;
    pub const RRT_STAR: u64 = 3;
    pub const MPC: u64 = 4;
    pub const DIJKSTRA_TIES: u64 = 5;
    pub const POLICY: u64 = 6;
    pub const EXPLORATION: u64 = 7;
    pub const REPLAY: u64 = 8;
    pub const WEIGHT_INIT: u64 = 9;
    pub const TRAIN_EPISODE: u64 = 10;
    pub const BOOTSTRAP: u64 = 11;
}

/// SplitMix64 finaliser (Steele, Lea, Flood 2014).
pub const fn splitmix64(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The fixed seed mixer: one `u64` from a seed and any number of integers (stream id, env index ...).
pub fn mix(seed: u64, parts: &[u64]) -> u64 {
    let mut h = splitmix64(seed);
    for &p in parts {
        h = splitmix64(h ^ splitmix64(p.wrapping_add(0x632B_E59B_D9B4_E019)));
    }
    h
}

/// A ChaCha8 stream keyed by `(seed, stream)`.
pub fn stream_rng(seed: u64, stream: u64) -> SimRng {
    rng_from_u64(mix(seed, &[stream]))
}

/// A ChaCha8 generator keyed by an already mixed value.
pub fn rng_from_u64(key: u64) -> SimRng {
    let mut bytes = [0u8; 32];
    let mut s = key;
    for chunk in bytes.chunks_mut(8) {
        s = splitmix64(s);
        chunk.copy_from_slice(&s.to_le_bytes());
    }
    SimRng::from_seed(bytes)
}

/// Uniform in [0, 1) from the top 53 bits.
pub fn uniform01(rng: &mut impl RngCore) -> f64 {
    (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// Uniform in [lo, hi).
pub fn uniform(rng: &mut impl RngCore, lo: f64, hi: f64) -> f64 {
    lo + (hi - lo) * uniform01(rng)
}

/// Uniform integer in [0, n), unbiased (Lemire's multiply with rejection). `n` must be > 0.
pub fn below(rng: &mut impl RngCore, n: u64) -> u64 {
    assert!(n > 0, "below(0)");
    let threshold = n.wrapping_neg() % n;
    loop {
        let m = (rng.next_u64() as u128) * (n as u128);
        if (m as u64) >= threshold {
            return (m >> 64) as u64;
        }
    }
}

/// Normal(mean, sd) by Box-Muller (one value per call; the partner is discarded for simplicity).
pub fn normal(rng: &mut impl RngCore, mean: f64, sd: f64) -> f64 {
    let u1 = 1.0 - uniform01(rng); // (0, 1]
    let u2 = uniform01(rng);
    mean + sd * libm::sqrt(-2.0 * libm::log(u1)) * libm::cos(2.0 * std::f64::consts::PI * u2)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn golden_values_are_stable() {
        // Pinned: a change here changes every result of the project.
        assert_eq!(splitmix64(0), 0xE220_A839_7B1D_CDAF);
        let mut r = stream_rng(0, stream::SCENARIO);
        let a = r.next_u64();
        let mut r2 = stream_rng(0, stream::SCENARIO);
        assert_eq!(a, r2.next_u64());
        assert_ne!(a, stream_rng(0, stream::PRM).next_u64());
        assert_ne!(a, stream_rng(1, stream::SCENARIO).next_u64());
    }

    #[test]
    fn samplers_have_the_right_moments() {
        let mut r = stream_rng(7, 99);
        let n = 200_000;
        let (mut s, mut s2) = (0.0, 0.0);
        for _ in 0..n {
            let x = normal(&mut r, 2.0, 0.5);
            s += x;
            s2 += x * x;
        }
        let mean = s / n as f64;
        let var = s2 / n as f64 - mean * mean;
        assert!((mean - 2.0).abs() < 0.01, "{mean}");
        assert!((var.sqrt() - 0.5).abs() < 0.01, "{var}");
        let mut counts = [0u32; 3];
        for _ in 0..30_000 {
            counts[below(&mut r, 3) as usize] += 1;
        }
        for c in counts {
            assert!((c as i64 - 10_000).abs() < 400, "{counts:?}");
        }
        for _ in 0..1000 {
            let u = uniform(&mut r, -1.0, 1.0);
            assert!((-1.0..1.0).contains(&u));
        }
    }
}
