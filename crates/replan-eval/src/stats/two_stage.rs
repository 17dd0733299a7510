//! Means over training seeds with an interval that counts both sources of variance: a two-stage
//! percentile bootstrap (resample training seeds, then episodes within each drawn seed), plus the
//! seed spread (SD and min-max of the per-seed means) and paired differences `B - A` on common
//! episode seeds within each training seed.
//!
//! The point estimate weighs every training seed equally: the mean of the per-seed means.
//! One resample draws `S` seed indices with replacement (`rng::below(S)` each, in order), then for
//! each drawn seed, in draw order, `n_s` episode indices with replacement; its value is the mean of
//! the resampled seed means. With one training seed the seed draw is skipped, so the interval is
//! exactly [`crate::bootstrap_means`]'s over that seed's episodes (same stream, same draws).
//! Draws come from `stream_rng(cfg.seed, stream::BOOTSTRAP)`, so every result is a pure function of
//! the data and the seed.

use std::collections::BTreeMap;

use nav_world::rng::{below, stream, stream_rng};
use serde::{Deserialize, Serialize};

use super::intervals::{BootstrapConfig, Interval, quantile_sorted};

/// One metric aggregated over training seeds.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SeedAggregate {
    /// Number of training seeds.
    pub seeds: usize,
    /// Episodes over all seeds.
    pub episodes: usize,
    /// Mean of the per-seed means.
    pub mean: f64,
    /// Two-stage bootstrap interval of that mean.
    pub interval: Interval,
    /// Sample standard deviation (n - 1) of the per-seed means; `None` for one seed.
    pub seed_sd: Option<f64>,
    /// Smallest per-seed mean.
    pub seed_min: f64,
    /// Largest per-seed mean.
    pub seed_max: f64,
}

/// Two-stage bootstrap of one metric; `groups[s]` holds the episode values of training seed `s`.
/// `None` when there is no seed or a seed has no episode.
pub fn two_stage_bootstrap(groups: &[&[f64]], cfg: &BootstrapConfig) -> Option<SeedAggregate> {
    let seeds: Vec<Vec<&[f64]>> = groups.iter().map(|g| vec![*g]).collect();
    two_stage_bootstraps(&seeds, cfg).pop().flatten()
}

/// [`two_stage_bootstrap`] of several metrics of the same episodes at once: `seeds[s][c]` is
/// metric `c` of training seed `s`. Each resample draws its seed and episode indices once and
/// applies them to every metric, so each result equals a separate call's. All metrics of one seed
/// must have the same number of episodes and every seed the same number of metrics; otherwise
/// (and for no seed or an empty seed) every entry is `None`.
pub fn two_stage_bootstraps(
    seeds: &[Vec<&[f64]>],
    cfg: &BootstrapConfig,
) -> Vec<Option<SeedAggregate>> {
    let n_metrics = seeds.first().map_or(0, Vec::len);
    let lens: Vec<usize> = seeds
        .iter()
        .map(|cols| cols.first().map_or(0, |c| c.len()))
        .collect();
    let consistent = !seeds.is_empty()
        && seeds.iter().zip(&lens).all(|(cols, &n)| {
            n > 0 && cols.len() == n_metrics && cols.iter().all(|c| c.len() == n)
        });
    if !consistent {
        return vec![None; n_metrics];
    }
    let s_count = seeds.len();
    // per-seed means, [metric][seed]
    let seed_means: Vec<Vec<f64>> = (0..n_metrics)
        .map(|c| {
            seeds
                .iter()
                .map(|cols| cols[c].iter().sum::<f64>() / cols[c].len() as f64)
                .collect()
        })
        .collect();
    let mut boot: Vec<Vec<f64>> = vec![Vec::with_capacity(cfg.resamples); n_metrics];
    let mut rng = stream_rng(cfg.seed, stream::BOOTSTRAP);
    let mut drawn = vec![0usize; s_count];
    let mut idx: Vec<usize> = Vec::new();
    let mut sums = vec![0f64; n_metrics];
    for _ in 0..cfg.resamples {
        if s_count > 1 {
            for d in drawn.iter_mut() {
                *d = below(&mut rng, s_count as u64) as usize;
            }
        }
        sums.iter_mut().for_each(|x| *x = 0.0);
        for &s in &drawn {
            let n = lens[s];
            idx.clear();
            idx.extend((0..n).map(|_| below(&mut rng, n as u64) as usize));
            for (c, sum) in sums.iter_mut().enumerate() {
                let col = seeds[s][c];
                *sum += idx.iter().map(|&i| col[i]).sum::<f64>() / n as f64;
            }
        }
        for (c, sum) in sums.iter().enumerate() {
            boot[c].push(sum / s_count as f64);
        }
    }
    let alpha = (1.0 - cfg.confidence.clamp(0.0, 1.0)) / 2.0;
    let episodes = lens.iter().sum();
    seed_means
        .into_iter()
        .zip(boot)
        .map(|(means, mut b)| {
            let mean = means.iter().sum::<f64>() / s_count as f64;
            let interval = if b.is_empty() {
                Interval { lo: mean, hi: mean }
            } else {
                b.sort_by(f64::total_cmp);
                Interval {
                    lo: quantile_sorted(&b, alpha),
                    hi: quantile_sorted(&b, 1.0 - alpha),
                }
            };
            let seed_sd = (s_count > 1).then(|| {
                let ss: f64 = means.iter().map(|m| (m - mean) * (m - mean)).sum();
                (ss / (s_count - 1) as f64).sqrt()
            });
            Some(SeedAggregate {
                seeds: s_count,
                episodes,
                mean,
                interval,
                seed_sd,
                seed_min: means.iter().copied().fold(f64::INFINITY, f64::min),
                seed_max: means.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            })
        })
        .collect()
}

/// Per-episode differences `b - a` on the episode seeds present in both, in ascending seed order.
/// Each sample is a list of `(episode seed, value)`; a repeated seed keeps its first value.
pub fn paired_values(a: &[(u64, f64)], b: &[(u64, f64)]) -> Vec<f64> {
    let mut first_b: BTreeMap<u64, f64> = BTreeMap::new();
    for &(seed, v) in b {
        first_b.entry(seed).or_insert(v);
    }
    let mut first_a: BTreeMap<u64, f64> = BTreeMap::new();
    for &(seed, v) in a {
        first_a.entry(seed).or_insert(v);
    }
    first_a
        .iter()
        .filter_map(|(seed, va)| first_b.get(seed).map(|vb| vb - va))
        .collect()
}

/// Paired difference `B - A` over training seeds: within training seed `s`, the episodes common to
/// `a[s]` and `b[s]` are paired ([`paired_values`]), then the differences are aggregated with the
/// two-stage bootstrap. A strategy without training seeds (a rule) is passed as the same sample for
/// every `s`. `None` when the seed counts differ, there is no seed, or a seed has no common episode.
pub fn paired_seed_difference(
    a: &[&[(u64, f64)]],
    b: &[&[(u64, f64)]],
    cfg: &BootstrapConfig,
) -> Option<SeedAggregate> {
    if a.len() != b.len() {
        return None;
    }
    let diffs: Vec<Vec<f64>> = a.iter().zip(b).map(|(x, y)| paired_values(x, y)).collect();
    let groups: Vec<&[f64]> = diffs.iter().map(Vec::as_slice).collect();
    two_stage_bootstrap(&groups, cfg)
}

#[cfg(test)]
mod tests {
    use nav_world::rng::{normal, uniform01};

    use super::*;
    use crate::stats::{bootstrap_mean, paired_difference};

    /// A synthetic two-level model: seed effects N(0, tau^2) around `mu`, episodes N(0, sigma^2)
    /// around their seed's value.
    fn two_level(
        rng: &mut nav_world::rng::SimRng,
        seeds: usize,
        n: usize,
        mu: f64,
        tau: f64,
        sigma: f64,
    ) -> Vec<Vec<f64>> {
        (0..seeds)
            .map(|_| {
                let m = normal(rng, mu, tau);
                (0..n).map(|_| normal(rng, m, sigma)).collect()
            })
            .collect()
    }

    #[test]
    fn two_stage_covers_the_true_mean_where_pooling_does_not() {
        // 10 seeds of 40 episodes with a seed SD as large as the episode SD / 3: pooled episodes
        // ignore the seed variance and cover far less than 95 %; the two-stage interval does not.
        let cfg = BootstrapConfig {
            resamples: 400,
            ..Default::default()
        };
        let (reps, mu) = (400, 0.7);
        let mut rng = stream_rng(42, 1000);
        let (mut two, mut pooled) = (0, 0);
        for r in 0..reps {
            let data = two_level(&mut rng, 10, 40, mu, 0.1, 0.3);
            let groups: Vec<&[f64]> = data.iter().map(Vec::as_slice).collect();
            let c = BootstrapConfig { seed: r, ..cfg };
            let agg = two_stage_bootstrap(&groups, &c).unwrap();
            two += usize::from(agg.interval.contains(mu));
            let all: Vec<f64> = data.concat();
            pooled += usize::from(bootstrap_mean(&all, &c).unwrap().contains(mu));
        }
        let (two, pooled) = (two as f64 / reps as f64, pooled as f64 / reps as f64);
        // nominal 0.95; a percentile bootstrap over 10 seeds falls a little short of it (about
        // 0.91 in a separate simulation of this model), pooling far short (about 0.58)
        assert!((0.88..=0.99).contains(&two), "two-stage coverage {two}");
        assert!(pooled < 0.75, "pooled coverage {pooled}");
    }

    #[test]
    fn summary_fields_and_determinism() {
        let g0 = [1.0, 0.0, 1.0, 1.0];
        let g1 = [0.0, 0.0, 1.0, 0.0];
        let g2 = [1.0, 1.0, 1.0, 1.0];
        let groups: [&[f64]; 3] = [&g0, &g1, &g2];
        let cfg = BootstrapConfig::default();
        let a = two_stage_bootstrap(&groups, &cfg).unwrap();
        assert_eq!(a, two_stage_bootstrap(&groups, &cfg).unwrap());
        assert_eq!((a.seeds, a.episodes), (3, 12));
        assert!((a.mean - (0.75 + 0.25 + 1.0) / 3.0).abs() < 1e-15);
        assert_eq!((a.seed_min, a.seed_max), (0.25, 1.0));
        // SD of 0.75, 0.25, 1.0 with n - 1
        let sd = ((0.0833f64.powi(2) + 0.4167f64.powi(2) + 0.3333f64.powi(2)) / 2.0).sqrt();
        assert!((a.seed_sd.unwrap() - sd).abs() < 1e-3, "{:?}", a.seed_sd);
        assert!(a.interval.lo < a.mean && a.mean < a.interval.hi);
        assert!(a.interval.lo >= 0.0 && a.interval.hi <= 1.0);
        // another bootstrap seed moves the bounds of a continuous sample
        let h0: Vec<f64> = (0..30).map(|i| (0.37 * i as f64).sin()).collect();
        let h1: Vec<f64> = (0..25).map(|i| (0.91 * i as f64).cos()).collect();
        let c0 = two_stage_bootstrap(&[&h0, &h1], &cfg).unwrap();
        let c9 = two_stage_bootstrap(&[&h0, &h1], &BootstrapConfig { seed: 9, ..cfg }).unwrap();
        assert_eq!(c0.mean, c9.mean);
        assert_ne!(c0.interval, c9.interval);
    }

    #[test]
    fn one_seed_is_the_ordinary_bootstrap() {
        let g: Vec<f64> = (0..60).map(|i| ((i * 13) % 7) as f64).collect();
        let cfg = BootstrapConfig::default();
        let a = two_stage_bootstrap(&[&g], &cfg).unwrap();
        assert_eq!(a.interval, bootstrap_mean(&g, &cfg).unwrap());
        assert_eq!(a.seed_sd, None);
        assert_eq!(a.seed_min, a.seed_max);
    }

    #[test]
    fn many_metrics_equal_separate_calls_and_bad_shapes_are_none() {
        let x0 = [1.0, 2.0, 3.0];
        let y0 = [0.0, 1.0, 1.0];
        let x1 = [5.0, 4.0];
        let y1 = [1.0, 0.0];
        let cfg = BootstrapConfig::default();
        let both = two_stage_bootstraps(&[vec![&x0[..], &y0[..]], vec![&x1[..], &y1[..]]], &cfg);
        assert_eq!(both[0], two_stage_bootstrap(&[&x0, &x1], &cfg));
        assert_eq!(both[1], two_stage_bootstrap(&[&y0, &y1], &cfg));
        assert_eq!(two_stage_bootstrap(&[], &cfg), None);
        assert_eq!(two_stage_bootstrap(&[&x0, &[]], &cfg), None);
        assert_eq!(
            two_stage_bootstraps(&[vec![&x0[..], &x1[..]]], &cfg),
            [None, None]
        );
        let zero = BootstrapConfig {
            resamples: 0,
            ..cfg
        };
        let z = two_stage_bootstrap(&[&x0, &x1], &zero).unwrap();
        assert_eq!((z.interval.lo, z.interval.hi), (z.mean, z.mean));
    }

    #[test]
    fn paired_difference_properties() {
        let cfg = BootstrapConfig::default();
        let mut rng = stream_rng(7, 1001);
        // per training seed: A on episode seeds 0..50, B = A + 0.1 + noise on seeds 10..60
        let a: Vec<Vec<(u64, f64)>> = (0..5)
            .map(|_| (0..50).map(|e| (e, uniform01(&mut rng))).collect())
            .collect();
        let b: Vec<Vec<(u64, f64)>> = a
            .iter()
            .map(|s| {
                let mut v: Vec<(u64, f64)> = s[10..]
                    .iter()
                    .map(|&(e, x)| (e, x + 0.1 + 0.05 * (uniform01(&mut rng) - 0.5)))
                    .collect();
                v.extend((50..60).map(|e| (e, 9.0)));
                v.reverse(); // order must not matter
                v
            })
            .collect();
        let ar: Vec<&[(u64, f64)]> = a.iter().map(Vec::as_slice).collect();
        let br: Vec<&[(u64, f64)]> = b.iter().map(Vec::as_slice).collect();
        let d = paired_seed_difference(&ar, &br, &cfg).unwrap();
        assert_eq!(d.episodes, 5 * 40); // unmatched seeds ignored
        assert!((d.mean - 0.1).abs() < 0.01, "{d:?}");
        assert!(
            d.interval.contains(0.1) && d.interval.hi - d.interval.lo < 0.02,
            "{d:?}"
        );
        // pairing removes the between-episode spread: far narrower than the unpaired interval
        let unpaired_a =
            bootstrap_mean(&a[0].iter().map(|p| p.1).collect::<Vec<_>>(), &cfg).unwrap();
        assert!(d.interval.hi - d.interval.lo < 0.2 * (unpaired_a.hi - unpaired_a.lo));
        // swapping A and B mirrors the result
        let m = paired_seed_difference(&br, &ar, &cfg).unwrap();
        assert!((m.mean + d.mean).abs() < 1e-12);
        assert!((m.interval.lo + d.interval.hi).abs() < 1e-12);
        assert!((m.interval.hi + d.interval.lo).abs() < 1e-12);
        // a constant shift gives a degenerate interval at the shift
        let shifted: Vec<(u64, f64)> = a[0].iter().map(|&(e, x)| (e, x + 0.25)).collect();
        let c = paired_seed_difference(&[&a[0]], &[&shifted], &cfg).unwrap();
        assert!((c.interval.lo - 0.25).abs() < 1e-12 && (c.interval.hi - 0.25).abs() < 1e-12);
        // one training seed: the ordinary paired bootstrap of A - B, mirrored
        let one = paired_seed_difference(&ar[..1], &br[..1], &cfg).unwrap();
        let old = paired_difference(ar[0], br[0], &cfg).unwrap();
        assert!((one.mean + old.mean).abs() < 1e-12);
        assert!(
            (one.interval.lo + old.hi).abs() < 1e-12 && (one.interval.hi + old.lo).abs() < 1e-12
        );
        assert_eq!(paired_seed_difference(&ar[..2], &br[..1], &cfg), None);
        assert_eq!(
            paired_seed_difference(&[&a[0]], &[&[(99, 1.0)]], &cfg),
            None
        );
    }
}
