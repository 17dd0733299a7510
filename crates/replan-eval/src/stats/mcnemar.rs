//! Exact McNemar test for paired binary outcomes (SR, CR of two strategies on common episodes).
//!
//! Only the discordant pairs carry information: `b` = pairs where A succeeds and B fails, `c` =
//! pairs where A fails and B succeeds. Under the null hypothesis each discordant pair goes either
//! way with probability 1/2, so the two-sided exact p-value is
//! `min(1, 2 P(X <= min(b, c)))` with `X ~ Binomial(b + c, 1/2)` (and 1 without discordant pairs).
//! With training seeds, the pairs of all seeds are pooled; the test then treats them as
//! independent, which the two-stage interval (`two_stage.rs`) does not assume. The sign test
//! over training seeds ([`sign_test`]) is the same binomial test on the seeds instead of the
//! pairs, so it counts the seed variance.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

/// Result of an exact McNemar test.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct McNemar {
    /// Pairs compared.
    pub pairs: usize,
    /// Discordant pairs with A true and B false.
    pub a_only: u64,
    /// Discordant pairs with A false and B true.
    pub b_only: u64,
    /// Two-sided exact p-value.
    pub p_value: f64,
}

/// Two-sided exact p-value from the discordant counts `b` and `c`.
pub fn mcnemar_exact_p(b: u64, c: u64) -> f64 {
    let n = b + c;
    if n == 0 {
        return 1.0;
    }
    let k = b.min(c);
    // P(X <= k) summed in log space: C(n, 0) 2^-n underflows for n > 1074.
    let ln2 = std::f64::consts::LN_2;
    let mut log_term = -(n as f64) * ln2;
    let mut terms = Vec::with_capacity(k as usize + 1);
    terms.push(log_term);
    for i in 0..k {
        log_term += ((n - i) as f64).ln() - ((i + 1) as f64).ln();
        terms.push(log_term);
    }
    let top = terms.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let cdf = top.exp() * terms.iter().map(|t| (t - top).exp()).sum::<f64>();
    (2.0 * cdf).min(1.0)
}

/// McNemar test over pairs `(a, b)` of one episode's outcome under strategies A and B.
pub fn mcnemar(pairs: &[(bool, bool)]) -> McNemar {
    let a_only = pairs.iter().filter(|&&(a, b)| a && !b).count() as u64;
    let b_only = pairs.iter().filter(|&&(a, b)| !a && b).count() as u64;
    McNemar {
        pairs: pairs.len(),
        a_only,
        b_only,
        p_value: mcnemar_exact_p(a_only, b_only),
    }
}

/// Exact two-sided sign test over training seeds: how many seeds' mean difference A - B is
/// positive or negative (ties dropped), tested with the same binomial as McNemar's.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SignTest {
    /// Training seeds compared (ties included).
    pub seeds: usize,
    /// Seeds where A's value is higher.
    pub a_higher: u64,
    /// Seeds where B's value is higher.
    pub b_higher: u64,
    /// Two-sided exact p-value over the seeds without a tie.
    pub p_value: f64,
}

/// Sign test of per-seed differences A - B.
pub fn sign_test(diffs: &[f64]) -> SignTest {
    let a_higher = diffs.iter().filter(|&&d| d > 0.0).count() as u64;
    let b_higher = diffs.iter().filter(|&&d| d < 0.0).count() as u64;
    SignTest {
        seeds: diffs.len(),
        a_higher,
        b_higher,
        p_value: mcnemar_exact_p(a_higher, b_higher),
    }
}

/// Pairs of outcomes on the episode seeds common to `a` and `b` (each a list of
/// `(episode seed, outcome)`; a repeated seed keeps its first value), in ascending seed order.
pub fn paired_outcomes(a: &[(u64, bool)], b: &[(u64, bool)]) -> Vec<(bool, bool)> {
    let mut first_b: BTreeMap<u64, bool> = BTreeMap::new();
    for &(seed, v) in b {
        first_b.entry(seed).or_insert(v);
    }
    let mut first_a: BTreeMap<u64, bool> = BTreeMap::new();
    for &(seed, v) in a {
        first_a.entry(seed).or_insert(v);
    }
    first_a
        .iter()
        .filter_map(|(seed, &va)| first_b.get(seed).map(|&vb| (va, vb)))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn known_p_values() {
        // n = 6, k = 1: 2 (1 + 6) / 64
        assert!((mcnemar_exact_p(1, 5) - 14.0 / 64.0).abs() < 1e-15);
        assert!((mcnemar_exact_p(5, 1) - 0.21875).abs() < 1e-15);
        // n = 10, k = 0: 2 / 1024
        assert!((mcnemar_exact_p(0, 10) - 2.0 / 1024.0).abs() < 1e-15);
        // n = 15, k = 3: 2 (1 + 15 + 105 + 455) / 32768
        assert!((mcnemar_exact_p(3, 12) - 1152.0 / 32768.0).abs() < 1e-14);
        // n = 20, k = 5: 2 (1 + 20 + 190 + 1140 + 4845 + 15504) / 2^20
        assert!((mcnemar_exact_p(5, 15) - 2.0 * 21700.0 / 1_048_576.0).abs() < 1e-14);
        assert_eq!(mcnemar_exact_p(0, 0), 1.0);
        assert_eq!(mcnemar_exact_p(4, 4), 1.0);
        assert_eq!(mcnemar_exact_p(0, 1), 1.0);
    }

    #[test]
    fn large_counts_stay_finite_and_match_the_normal_approximation() {
        // n = 2000 underflows 2^-n in f64; z = (600 - 1000) / sqrt(500) = -17.9
        let p = mcnemar_exact_p(600, 1400);
        assert!(p > 0.0 && p < 1e-60, "{p}");
        // b = 960, c = 1040: z = -1.789 (continuity-corrected -1.766), two-sided ~0.077
        let p = mcnemar_exact_p(960, 1040);
        assert!((p - 0.0774).abs() < 0.002, "{p}");
        let sym = mcnemar_exact_p(1040, 960);
        assert!((p - sym).abs() < 1e-15);
    }

    #[test]
    fn sign_test_drops_ties() {
        let t = sign_test(&[0.25, 0.5, 0.0, 0.1, -0.0]);
        assert_eq!((t.seeds, t.a_higher, t.b_higher), (5, 3, 0));
        assert!((t.p_value - 0.25).abs() < 1e-15);
        let t = sign_test(&[-0.1, 0.2]);
        assert_eq!((t.a_higher, t.b_higher, t.p_value), (1, 1, 1.0));
    }

    #[test]
    fn pairs_count_discordance_on_common_seeds() {
        let a = [
            (0, true),
            (1, true),
            (2, false),
            (3, false),
            (4, true),
            (7, true),
        ];
        let b = [
            (4, true),
            (3, true),
            (2, true),
            (1, false),
            (0, true),
            (9, false),
        ];
        let pairs = paired_outcomes(&a, &b);
        assert_eq!(pairs.len(), 5);
        let m = mcnemar(&pairs);
        assert_eq!((m.pairs, m.a_only, m.b_only), (5, 1, 2));
        assert_eq!(m.p_value, 1.0);
        let m = mcnemar(&[(false, true); 8]);
        assert_eq!((m.a_only, m.b_only), (0, 8));
        assert!((m.p_value - 2.0 / 256.0).abs() < 1e-15);
    }
}
