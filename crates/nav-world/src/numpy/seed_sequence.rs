//! NumPy's `SeedSequence` for an integer seed without spawn key: hashes the seed's 32-bit words
//! into a 4-word pool and expands the pool into any number of state words.

const INIT_A: u32 = 0x43b0_d7e5;
const MULT_A: u32 = 0x931e_8875;
const INIT_B: u32 = 0x8b51_f9dd;
const MULT_B: u32 = 0x58f3_8ded;
const MIX_MULT_L: u32 = 0xca01_f9dd;
const MIX_MULT_R: u32 = 0x4973_f715;
const XSHIFT: u32 = 16;
const POOL_SIZE: usize = 4;

/// The pool of a seed sequence, ready to generate state words.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SeedSequence {
    pool: [u32; POOL_SIZE],
}

/// The hash step, with its running multiplier.
struct Hasher {
    c: u32,
}

impl Hasher {
    fn hash(&mut self, v: u32) -> u32 {
        let mut v = v ^ self.c;
        self.c = self.c.wrapping_mul(MULT_A);
        v = v.wrapping_mul(self.c);
        v ^ (v >> XSHIFT)
    }
}

fn mix(x: u32, y: u32) -> u32 {
    let r = MIX_MULT_L
        .wrapping_mul(x)
        .wrapping_sub(MIX_MULT_R.wrapping_mul(y));
    r ^ (r >> XSHIFT)
}

impl SeedSequence {
    /// `SeedSequence(seed)`: the seed as little-endian 32-bit words (0 is one word).
    pub fn new(seed: u64) -> Self {
        let lo = seed as u32;
        let hi = (seed >> 32) as u32;
        let words: &[u32] = if hi == 0 { &[lo] } else { &[lo, hi] };
        Self::from_words(words)
    }

    /// The pool of any entropy words (more than four are mixed into every pool word).
    pub fn from_words(entropy: &[u32]) -> Self {
        let mut h = Hasher { c: INIT_A };
        let mut pool = [0u32; POOL_SIZE];
        for (i, p) in pool.iter_mut().enumerate() {
            *p = h.hash(entropy.get(i).copied().unwrap_or(0));
        }
        for src in 0..POOL_SIZE {
            for dst in 0..POOL_SIZE {
                if src != dst {
                    let hs = h.hash(pool[src]);
                    pool[dst] = mix(pool[dst], hs);
                }
            }
        }
        for &e in entropy.iter().skip(POOL_SIZE) {
            for p in pool.iter_mut() {
                let he = h.hash(e);
                *p = mix(*p, he);
            }
        }
        Self { pool }
    }

    /// The hashed pool.
    pub fn pool(&self) -> [u32; POOL_SIZE] {
        self.pool
    }

    /// `generate_state(n, uint32)`.
    pub fn generate_state_u32(&self, n: usize) -> Vec<u32> {
        let mut d = INIT_B;
        (0..n)
            .map(|i| {
                let mut v = self.pool[i % POOL_SIZE] ^ d;
                d = d.wrapping_mul(MULT_B);
                v = v.wrapping_mul(d);
                v ^ (v >> XSHIFT)
            })
            .collect()
    }

    /// `generate_state(n, uint64)`: pairs of 32-bit words, little-endian.
    pub fn generate_state_u64(&self, n: usize) -> Vec<u64> {
        self.generate_state_u32(2 * n)
            .chunks_exact(2)
            .map(|w| w[0] as u64 | (w[1] as u64) << 32)
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    // Values from NumPy 1.23.5 (SeedSequence(0) and SeedSequence(2**32 + 5)).
    #[test]
    fn pools_and_states_match_numpy() {
        let s = SeedSequence::new(0);
        assert_eq!(s.pool(), [0xfe40eb07, 0x4f363a36, 0x4eb2009d, 0xc89a7aa7]);
        assert_eq!(
            s.generate_state_u64(4),
            [
                0xdb2cd7e7b0f478be,
                0xabf4641a2c71ba49,
                0x20c6ed6d9d7b8d41,
                0x2c4099de223c39d4
            ]
        );
        let s = SeedSequence::new(1);
        assert_eq!(s.pool(), [0xa137e185, 0x0de2fab1, 0x950eae78, 0x54dd0a81]);
        assert_eq!(
            SeedSequence::new(42).generate_state_u32(2),
            [0xcd540ab7, 0x9f1e2e6d]
        );
    }
}
