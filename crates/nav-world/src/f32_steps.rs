//! Repeated float32 accumulation `x <- fl(x + d)`, k times, in a few operations.
//!
//! The lidar steps its rays by adding float32 increments (docs/original-behaviour.md §5.2), so the
//! cells it visits
//! depend on every rounding. Inside one binade [2^e, 2^(e+1)) the grid spacing u is fixed and x
//! is a multiple of u, so fl(x + d) = x + q with q = d rounded to a multiple of u, unless d/u
//! ends in exactly one half (then ties-to-even makes the step depend on x's parity). The
//! sequence is therefore arithmetic until it leaves the binade; this module jumps along it
//! exactly and falls back to real additions at binade edges and at ties.

/// `k` repeated float32 additions of `d` to `x`, bit-identical to the loop.
pub(crate) fn advance(x: f32, d: f32, k: u32) -> f32 {
    if x < 0.0 {
        // Round-to-nearest-even is symmetric: fl(-a - b) = -fl(a + b).
        return -advance(-x, -d, k);
    }
    let (mut x, mut k) = (x, k);
    while k > 0 {
        if d == 0.0 {
            return x;
        }
        let be = (x.to_bits() >> 23) & 0xff; // biased exponent
        if be == 0 || be >= 127 + 100 {
            x += d; // zero, subnormal or huge: no shortcut needed
            k -= 1;
            continue;
        }
        if (d == 1.0 || d == -1.0) && x < 8_388_608.0 && k < (1 << 23) && (x as i32) as f32 == x {
            // Integers below 2^23 plus or minus fewer than 2^23 unit steps stay exact.
            return x + d * k as f32;
        }
        let e = be as i64 - 127;
        let lo = f64::from_bits(((e + 1023) as u64) << 52);
        let hi = 2.0 * lo;
        let u = f64::from_bits(((e - 23 + 1023) as u64) << 52);
        let r = d as f64 / u; // exact: division by a power of two
        let fl = floor(r);
        let frac = r - fl;
        if frac == 0.5 {
            x += d;
            k -= 1;
            continue;
        }
        let q = if frac > 0.5 { fl + 1.0 } else { fl } * u;
        let xf = x as f64;
        if q == 0.0 {
            if d < 0.0 && xf == lo {
                // Below lo the grid is finer: the sum rounds down into the lower binade.
                x += d;
                k -= 1;
                continue;
            }
            return x; // every addition rounds back to x
        }
        // Steps j whose result stays strictly inside the binade: x + j q < hi going up, and
        // x + j q >= lo + u going down (so the exact sum is still rounded on this grid).
        let inside = |j: u64| {
            let y = xf + j as f64 * q;
            if q > 0.0 { y < hi } else { y >= lo + u }
        };
        let guess = if q > 0.0 {
            (hi - xf) / q
        } else {
            (xf - lo - u) / -q
        };
        let mut j = (guess.max(0.0) as u64).min(k as u64);
        while j > 0 && !inside(j) {
            j -= 1;
        }
        while j < k as u64 && inside(j + 1) {
            j += 1;
        }
        if j == 0 {
            x += d;
            k -= 1;
        } else {
            x = (xf + j as f64 * q) as f32; // exact: a grid value of this binade
            k -= j as u32;
        }
    }
    x
}

/// floor without a libm call (the default x86-64 target has no SSE4.1 rounding instruction).
#[inline]
fn floor(r: f64) -> f64 {
    if r.abs() >= 4_503_599_627_370_496.0 {
        return r; // |r| >= 2^52: already an integer
    }
    let t = r as i64 as f64;
    if t > r { t - 1.0 } else { t }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn plain(mut x: f32, d: f32, k: u32) -> f32 {
        for _ in 0..k {
            x += d;
        }
        x
    }

    #[test]
    fn lidar_like_cases() {
        let l = crate::lidar::Lidar::default();
        for &(di, dj) in l.directions() {
            for o in [0u32, 1, 2, 3, 63, 64, 127, 128, 200, 249] {
                for k in [0u32, 1, 2, 5, 17, 64, 130, 249] {
                    for d in [di, dj] {
                        let x = o as f32;
                        assert_eq!(
                            advance(x, d, k).to_bits(),
                            plain(x, d, k).to_bits(),
                            "{o} {d} {k}"
                        );
                    }
                }
            }
        }
    }

    proptest! {
        #[test]
        fn equals_the_loop(x in -300.0f32..300.0, d in -1.5f32..1.5, k in 0u32..400) {
            prop_assert_eq!(advance(x, d, k).to_bits(), plain(x, d, k).to_bits());
        }

        #[test]
        fn equals_the_loop_from_integers(o in 0u32..1000, d in -1.0f32..1.0, k in 0u32..600) {
            let x = o as f32;
            prop_assert_eq!(advance(x, d, k).to_bits(), plain(x, d, k).to_bits());
        }

        #[test]
        fn equals_the_loop_from_binade_edges(e in -4i32..10, below: bool, d in -1.0f32..1.0, k in 0u32..300) {
            let mut x = 2f32.powi(e);
            if below {
                x = f32::from_bits(x.to_bits() - 1);
            }
            prop_assert_eq!(advance(x, d, k).to_bits(), plain(x, d, k).to_bits());
        }

        #[test]
        fn equals_the_loop_tiny_steps(x in 0.0f32..4.0, e in -30i32..0, m in 1u32..(1 << 24), neg: bool, k in 0u32..300) {
            // Steps with few mantissa bits hit the tie case often.
            let d = (m as f32) * 2f32.powi(e - 24) * if neg { -1.0 } else { 1.0 };
            prop_assert_eq!(advance(x, d, k).to_bits(), plain(x, d, k).to_bits());
        }
    }
}
