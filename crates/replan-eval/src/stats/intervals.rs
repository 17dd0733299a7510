//! 95 % intervals: Wilson score intervals for rates, percentile bootstrap for means, and a paired
//! bootstrap for the difference of two strategies over common seeds (docs/design.md §6).
//!
//! The bootstrap draws from `nav_world::rng::stream_rng(seed, stream::BOOTSTRAP)` with the unbiased
//! `rng::below`, so every interval is a pure function of the sample and the seed.

use std::collections::BTreeMap;

use nav_world::rng::{below, stream, stream_rng};
use serde::{Deserialize, Serialize};

/// z for a two-sided 95 % interval.
pub const Z_95: f64 = 1.96;

/// A closed interval `[lo, hi]`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Interval {
    /// Lower bound.
    pub lo: f64,
    /// Upper bound.
    pub hi: f64,
}

impl Interval {
    /// True when `x` lies in `[lo, hi]`.
    pub fn contains(&self, x: f64) -> bool {
        self.lo <= x && x <= self.hi
    }

    /// Both bounds multiplied by `k` (k >= 0), e.g. a rate to percent.
    pub fn scaled(self, k: f64) -> Interval {
        Interval {
            lo: self.lo * k,
            hi: self.hi * k,
        }
    }
}

/// Wilson score interval (z = 1.96, no continuity correction) for `successes` out of `n`.
///
/// With p = k/n: centre = (p + z^2/2n) / (1 + z^2/n), half = z sqrt(p(1-p)/n + z^2/4n^2) / (1 + z^2/n).
/// The bounds are clamped to [0, 1] and are exactly 0 (k = 0) or 1 (k = n) at the edges.
/// `n = 0` carries no information and gives `[0, 1]`; `successes > n` is clamped to `n`.
pub fn wilson(successes: u64, n: u64) -> Interval {
    if n == 0 {
        return Interval { lo: 0.0, hi: 1.0 };
    }
    let k = successes.min(n);
    let nf = n as f64;
    let p = k as f64 / nf;
    let z2 = Z_95 * Z_95;
    let denom = 1.0 + z2 / nf;
    let centre = (p + z2 / (2.0 * nf)) / denom;
    let half = Z_95 * (p * (1.0 - p) / nf + z2 / (4.0 * nf * nf)).sqrt() / denom;
    let lo = if k == 0 {
        0.0
    } else {
        (centre - half).max(0.0)
    };
    let hi = if k == n {
        1.0
    } else {
        (centre + half).min(1.0)
    };
    Interval { lo, hi }
}

/// Settings of the percentile bootstrap.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct BootstrapConfig {
    /// Number of resamples (default: 2000).
    pub resamples: usize,
    /// Seed of the `BOOTSTRAP` stream (default: 0).
    pub seed: u64,
    /// Two-sided confidence level (default: 0.95).
    pub confidence: f64,
}

impl Default for BootstrapConfig {
    fn default() -> Self {
        BootstrapConfig {
            resamples: 2000,
            seed: 0,
            confidence: 0.95,
        }
    }
}

/// Arithmetic mean, summed left to right; `None` for an empty sample.
pub fn mean(sample: &[f64]) -> Option<f64> {
    if sample.is_empty() {
        None
    } else {
        Some(sample.iter().sum::<f64>() / sample.len() as f64)
    }
}

/// Percentile bootstrap interval of the mean: `resamples` resamples with replacement of the same
/// size, the mean of each, and the (1-c)/2 and (1+c)/2 quantiles of those means with linear
/// interpolation between order statistics (NumPy's default "linear" method).
/// `None` for an empty sample; a zero `resamples` degenerates to the sample mean.
pub fn bootstrap_mean(sample: &[f64], cfg: &BootstrapConfig) -> Option<Interval> {
    bootstrap_means(&[sample], cfg).pop().flatten()
}

/// [`bootstrap_mean`] of several columns of the same episodes at once: each resample draws its
/// indices once and applies them to every column, which gives exactly the intervals of separate
/// calls (same stream, same draws) at a fraction of the cost. Columns whose length differs from
/// the first are bootstrapped on their own.
pub fn bootstrap_means(columns: &[&[f64]], cfg: &BootstrapConfig) -> Vec<Option<Interval>> {
    let Some(first) = columns.first() else {
        return Vec::new();
    };
    let n = first.len();
    if columns.iter().any(|c| c.len() != n) {
        return columns
            .iter()
            .map(|c| bootstrap_means(&[c], cfg).pop().flatten())
            .collect();
    }
    let points: Vec<Option<f64>> = columns.iter().map(|c| mean(c)).collect();
    if n == 0 || cfg.resamples == 0 {
        return points
            .into_iter()
            .map(|m| m.map(|m| Interval { lo: m, hi: m }))
            .collect();
    }
    let mut rng = stream_rng(cfg.seed, stream::BOOTSTRAP);
    let mut idx = vec![0usize; n];
    let mut means: Vec<Vec<f64>> = vec![Vec::with_capacity(cfg.resamples); columns.len()];
    for _ in 0..cfg.resamples {
        for i in idx.iter_mut() {
            *i = below(&mut rng, n as u64) as usize;
        }
        for (c, col) in columns.iter().enumerate() {
            let s: f64 = idx.iter().map(|&i| col[i]).sum();
            means[c].push(s / n as f64);
        }
    }
    let alpha = (1.0 - cfg.confidence.clamp(0.0, 1.0)) / 2.0;
    means
        .into_iter()
        .map(|mut m| {
            m.sort_by(f64::total_cmp);
            Some(Interval {
                lo: quantile_sorted(&m, alpha),
                hi: quantile_sorted(&m, 1.0 - alpha),
            })
        })
        .collect()
}

/// Quantile `q` in [0, 1] of a sorted, non-empty slice, linear between order statistics.
pub(crate) fn quantile_sorted(sorted: &[f64], q: f64) -> f64 {
    let pos = q * (sorted.len() - 1) as f64;
    let i = pos.floor() as usize;
    let frac = pos - i as f64;
    match sorted.get(i + 1) {
        // An exact order statistic needs no interpolation (keeps constants bit-exact).
        Some(&next) if frac > 0.0 => sorted[i] + frac * (next - sorted[i]),
        _ => sorted[i],
    }
}

/// The paired difference `a - b` of one metric over the seeds two strategies share.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PairedDifference {
    /// Number of common seeds.
    pub pairs: usize,
    /// Mean of the per-seed differences `a - b`.
    pub mean: f64,
    /// Bootstrap interval of that mean (resampling whole pairs).
    pub lo: f64,
    /// Upper bound of the interval.
    pub hi: f64,
}

/// Paired bootstrap of `mean(a - b)` over the seeds present in both samples. Each sample is a
/// list of `(seed, value)`; a seed repeated within one sample keeps its first value. The pairs
/// are taken in ascending seed order, so the input order does not change the result.
/// `None` when the samples share no seed.
pub fn paired_difference(
    a: &[(u64, f64)],
    b: &[(u64, f64)],
    cfg: &BootstrapConfig,
) -> Option<PairedDifference> {
    let mut by_seed: BTreeMap<u64, f64> = BTreeMap::new();
    for &(seed, v) in b {
        by_seed.entry(seed).or_insert(v);
    }
    let mut first_a: BTreeMap<u64, f64> = BTreeMap::new();
    for &(seed, v) in a {
        first_a.entry(seed).or_insert(v);
    }
    let diffs: Vec<f64> = first_a
        .iter()
        .filter_map(|(seed, va)| by_seed.get(seed).map(|vb| va - vb))
        .collect();
    let m = mean(&diffs)?;
    let ci = bootstrap_mean(&diffs, cfg)?;
    Some(PairedDifference {
        pairs: diffs.len(),
        mean: m,
        lo: ci.lo,
        hi: ci.hi,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn r3(x: f64) -> f64 {
        (x * 1000.0).round() / 1000.0
    }

    #[test]
    fn wilson_golden_45_of_100() {
        let ci = wilson(45, 100);
        assert_eq!((r3(ci.lo), r3(ci.hi)), (0.356, 0.548));
    }

    #[test]
    fn wilson_edges() {
        let zero = wilson(0, 100);
        assert_eq!(zero.lo, 0.0);
        assert_eq!(r3(zero.hi), 0.037);
        let all = wilson(100, 100);
        assert_eq!(all.hi, 1.0);
        assert_eq!(r3(all.lo), 0.963);
        assert_eq!(wilson(0, 0), Interval { lo: 0.0, hi: 1.0 });
        assert_eq!(wilson(5, 3), wilson(3, 3));
        // Symmetry: k of n mirrors n-k of n.
        let a = wilson(30, 80);
        let b = wilson(50, 80);
        assert!((a.lo - (1.0 - b.hi)).abs() < 1e-12 && (a.hi - (1.0 - b.lo)).abs() < 1e-12);
    }

    #[test]
    fn bootstrap_of_a_constant_is_the_constant() {
        let sample = vec![0.1; 37];
        let ci = bootstrap_mean(&sample, &BootstrapConfig::default()).unwrap();
        let m = mean(&sample).unwrap();
        assert_eq!((ci.lo, ci.hi), (m, m));
        assert!((m - 0.1).abs() < 1e-15);
    }

    #[test]
    fn bootstrap_is_deterministic_and_seed_dependent() {
        let sample: Vec<f64> = (0..50).map(|i| ((i * 37) % 11) as f64 / 10.0).collect();
        let cfg = BootstrapConfig::default();
        let a = bootstrap_mean(&sample, &cfg).unwrap();
        let b = bootstrap_mean(&sample, &cfg).unwrap();
        assert_eq!(a, b);
        let other = bootstrap_mean(&sample, &BootstrapConfig { seed: 1, ..cfg }).unwrap();
        assert_ne!(a, other);
        let m = mean(&sample).unwrap();
        assert!(a.lo < m && m < a.hi, "{a:?} {m}");
        // Normal approximation: half width ~ 1.96 sd / sqrt(n); within 20 %.
        let sd = (sample.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / 50.0).sqrt();
        let expected = 1.96 * sd / 50f64.sqrt();
        let half = (a.hi - a.lo) / 2.0;
        assert!((half / expected - 1.0).abs() < 0.2, "{half} vs {expected}");
    }

    #[test]
    fn bootstrap_edge_cases() {
        let cfg = BootstrapConfig::default();
        assert_eq!(bootstrap_mean(&[], &cfg), None);
        assert_eq!(
            bootstrap_mean(&[2.5], &cfg),
            Some(Interval { lo: 2.5, hi: 2.5 })
        );
        let none = BootstrapConfig {
            resamples: 0,
            ..cfg
        };
        assert_eq!(
            bootstrap_mean(&[1.0, 3.0], &none),
            Some(Interval { lo: 2.0, hi: 2.0 })
        );
    }

    #[test]
    fn many_columns_equal_separate_calls() {
        let a: Vec<f64> = (0..30).map(|i| (i % 7) as f64).collect();
        let b: Vec<f64> = (0..30).map(|i| ((i * i) % 5) as f64 / 4.0).collect();
        let short = [1.0, 2.0, 4.0];
        let cfg = BootstrapConfig::default();
        let together = bootstrap_means(&[&a, &b], &cfg);
        assert_eq!(
            together,
            [bootstrap_mean(&a, &cfg), bootstrap_mean(&b, &cfg)]
        );
        // A column of another length falls back to its own bootstrap.
        let mixed = bootstrap_means(&[&a, &short], &cfg);
        assert_eq!(mixed[1], bootstrap_mean(&short, &cfg));
        assert!(bootstrap_means(&[], &cfg).is_empty());
        assert_eq!(bootstrap_means(&[&[]], &cfg), [None]);
    }

    #[test]
    fn quantile_interpolates_linearly() {
        let s = [0.0, 1.0, 2.0, 3.0, 4.0];
        assert_eq!(quantile_sorted(&s, 0.0), 0.0);
        assert_eq!(quantile_sorted(&s, 1.0), 4.0);
        assert_eq!(quantile_sorted(&s, 0.5), 2.0);
        assert!((quantile_sorted(&s, 0.1) - 0.4).abs() < 1e-12);
    }

    proptest::proptest! {
        #[test]
        fn wilson_contains_the_rate_and_stays_in_unit_range(n in 1u64..2000, k_frac in 0.0f64..=1.0) {
            let k = (k_frac * n as f64).round() as u64;
            let ci = wilson(k, n);
            let p = k as f64 / n as f64;
            proptest::prop_assert!(0.0 <= ci.lo && ci.lo <= p && p <= ci.hi && ci.hi <= 1.0, "{ci:?} {p}");
        }

        #[test]
        fn bootstrap_interval_lies_within_the_sample_range(
            sample in proptest::collection::vec(-5.0f64..5.0, 1..40),
            seed in 0u64..1000,
        ) {
            let cfg = BootstrapConfig { resamples: 200, seed, ..Default::default() };
            let ci = bootstrap_mean(&sample, &cfg).unwrap();
            let min = sample.iter().copied().fold(f64::INFINITY, f64::min);
            let max = sample.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            // A mean of equal values can round one ulp outside them.
            let eps = 1e-12;
            proptest::prop_assert!(min - eps <= ci.lo && ci.lo <= ci.hi && ci.hi <= max + eps, "{ci:?}");
        }
    }

    #[test]
    fn paired_difference_uses_common_seeds_only() {
        let cfg = BootstrapConfig::default();
        // b is a shifted by exactly 1 on the common seeds 1..=3; seed 0 and 9 are unmatched.
        let a = [(3, 4.0), (1, 2.0), (2, 3.0), (0, 100.0), (1, 50.0)];
        let b = [(1, 1.0), (2, 2.0), (3, 3.0), (9, -7.0)];
        let d = paired_difference(&a, &b, &cfg).unwrap();
        assert_eq!(d.pairs, 3);
        assert_eq!((d.mean, d.lo, d.hi), (1.0, 1.0, 1.0));
        assert_eq!(paired_difference(&a, &[(42, 0.0)], &cfg), None);
        // Order of the input does not matter.
        let a2 = [(1, 2.0), (2, 3.0), (3, 4.0)];
        let b2 = [(3, 0.0), (2, 2.5), (1, 1.0)];
        let b3 = [(1, 1.0), (2, 2.5), (3, 0.0)];
        assert_eq!(
            paired_difference(&a2, &b2, &cfg),
            paired_difference(&a2, &b3, &cfg)
        );
    }
}
