//! The headroom share of a strategy X: `(SR_X - SR_rule) / (SR_oracle - SR_rule)`, the share of
//! the gap between a reference rule and the oracle that X closes (1: all of it, 0: none,
//! negative: worse than the rule), paired on the episode seeds all three share.
//!
//! The point estimate weighs every training seed of X equally: the mean over seeds of the paired
//! gain `x - rule`, over the mean over seeds of the paired gap `oracle - rule` (the rule and the
//! oracle enter once per training seed, on that seed's common episodes). The interval is the
//! two-stage percentile bootstrap of `two_stage.rs` (training seeds, then episodes within each,
//! the same draws for the numerator and the denominator); a resample whose gap is zero has no
//! share and is left out. Draws come from `stream_rng(cfg.seed, stream::BOOTSTRAP)`.

use nav_world::rng::{below, stream, stream_rng};
use serde::{Deserialize, Serialize};

use super::intervals::{BootstrapConfig, Interval, quantile_sorted};

/// One strategy's headroom share and what it is made of (fractions, not percent).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct HeadroomShare {
    /// Training seeds of X (1 for a rule).
    pub seeds: usize,
    /// Paired episodes over all training seeds.
    pub episodes: usize,
    /// Mean paired gain `SR_X - SR_rule`.
    pub gain: f64,
    /// Mean paired gap `SR_oracle - SR_rule`.
    pub gap: f64,
    /// `gain / gap`; `None` when the gap is zero.
    pub share: Option<f64>,
    /// Percentile interval of the share; `None` when fewer than half the resamples have a gap.
    pub interval: Option<Interval>,
}

/// Gaps smaller than this (a fraction of episodes) count as zero.
const NO_GAP: f64 = 1e-12;

/// Means of `x - rule` and `oracle - rule` over the given episode indices of one seed.
fn paired_means(triples: &[[f64; 3]], idx: impl Iterator<Item = usize>) -> (f64, f64) {
    let (mut g, mut o, mut n) = (0.0, 0.0, 0usize);
    for i in idx {
        let [x, r, orc] = triples[i];
        g += x - r;
        o += orc - r;
        n += 1;
    }
    let n = n.max(1) as f64;
    (g / n, o / n)
}

/// The headroom share; `seeds[s]` holds, for training seed `s` of X, one `[x, rule, oracle]`
/// triple of 0/1 successes per episode seed the three share. `None` when there is no seed or a
/// seed has no common episode.
pub fn headroom_share(seeds: &[Vec<[f64; 3]>], cfg: &BootstrapConfig) -> Option<HeadroomShare> {
    if seeds.is_empty() || seeds.iter().any(Vec::is_empty) {
        return None;
    }
    let per_seed: Vec<(f64, f64)> = seeds.iter().map(|t| paired_means(t, 0..t.len())).collect();
    let s = seeds.len() as f64;
    let gain = per_seed.iter().map(|p| p.0).sum::<f64>() / s;
    let gap = per_seed.iter().map(|p| p.1).sum::<f64>() / s;
    let share = (gap.abs() > NO_GAP).then(|| gain / gap);
    let mut rng = stream_rng(cfg.seed, stream::BOOTSTRAP);
    let mut ratios = Vec::with_capacity(cfg.resamples);
    for _ in 0..cfg.resamples {
        let drawn: Vec<usize> = if seeds.len() == 1 {
            vec![0]
        } else {
            (0..seeds.len())
                .map(|_| below(&mut rng, seeds.len() as u64) as usize)
                .collect()
        };
        let (mut g, mut o) = (0.0, 0.0);
        for &k in &drawn {
            let t = &seeds[k];
            let idx: Vec<usize> = (0..t.len())
                .map(|_| below(&mut rng, t.len() as u64) as usize)
                .collect();
            let (gk, ok) = paired_means(t, idx.into_iter());
            g += gk;
            o += ok;
        }
        if o.abs() / drawn.len() as f64 > NO_GAP {
            ratios.push(g / o);
        }
    }
    let interval = (ratios.len() * 2 >= cfg.resamples.max(1)).then(|| {
        ratios.sort_by(f64::total_cmp);
        let alpha = (1.0 - cfg.confidence) / 2.0;
        Interval {
            lo: quantile_sorted(&ratios, alpha),
            hi: quantile_sorted(&ratios, 1.0 - alpha),
        }
    });
    Some(HeadroomShare {
        seeds: seeds.len(),
        episodes: seeds.iter().map(Vec::len).sum(),
        gain,
        gap,
        share,
        interval,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn triples(x: &[u8], r: &[u8], o: &[u8]) -> Vec<[f64; 3]> {
        (0..x.len())
            .map(|i| [f64::from(x[i]), f64::from(r[i]), f64::from(o[i])])
            .collect()
    }

    #[test]
    fn the_share_is_the_gain_over_the_gap() {
        let cfg = BootstrapConfig::default();
        // rule 2/8, oracle 6/8, X 4/8: half the gap
        let t = triples(
            &[1, 1, 1, 1, 0, 0, 0, 0],
            &[1, 1, 0, 0, 0, 0, 0, 0],
            &[1, 1, 1, 1, 1, 1, 0, 0],
        );
        let h = headroom_share(std::slice::from_ref(&t), &cfg).unwrap();
        assert_eq!((h.gain, h.gap, h.share), (0.25, 0.5, Some(0.5)));
        let ci = h.interval.unwrap();
        assert!(ci.lo <= 0.5 && 0.5 <= ci.hi, "{ci:?}");
        // X as the oracle closes all of it, X as the rule none of it
        let all = triples(
            &[1, 1, 1, 1, 1, 1, 0, 0],
            &[1, 1, 0, 0, 0, 0, 0, 0],
            &[1, 1, 1, 1, 1, 1, 0, 0],
        );
        assert_eq!(headroom_share(&[all], &cfg).unwrap().share, Some(1.0));
        let none = triples(
            &[1, 1, 0, 0, 0, 0, 0, 0],
            &[1, 1, 0, 0, 0, 0, 0, 0],
            &[1, 1, 1, 1, 1, 1, 0, 0],
        );
        assert_eq!(headroom_share(&[none], &cfg).unwrap().share, Some(0.0));
        // the same draws give the same interval
        assert_eq!(headroom_share(&[t], &cfg).unwrap().interval, Some(ci));
    }

    #[test]
    fn training_seeds_weigh_equally_and_no_gap_has_no_share() {
        let cfg = BootstrapConfig::default();
        let a = triples(&[1, 1, 0, 0], &[0, 0, 0, 0], &[1, 1, 1, 1]);
        let b = triples(&[0, 0], &[0, 0], &[1, 1]);
        let h = headroom_share(&[a, b], &cfg).unwrap();
        // gains 0.5 and 0, gaps 1 and 1
        assert_eq!((h.seeds, h.episodes, h.gain, h.gap), (2, 6, 0.25, 1.0));
        assert_eq!(h.share, Some(0.25));
        let flat = triples(&[1, 0], &[1, 0], &[1, 0]);
        let h = headroom_share(&[flat], &cfg).unwrap();
        assert_eq!((h.share, h.interval), (None, None));
        assert!(headroom_share(&[], &cfg).is_none());
        assert!(headroom_share(&[Vec::new()], &cfg).is_none());
    }
}
