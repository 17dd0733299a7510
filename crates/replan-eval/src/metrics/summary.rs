//! The per-group summary (docs/original-behaviour.md §9.4, 9.5, 11.3): [`summarise`] groups the
//! records by (map, global planner, local planner, strategy) and fills one [`Summary`] each: SR and
//! CR in percent with Wilson intervals, SGT, SGT(paper), SPL and NR per episode as means with
//! bootstrap intervals.

use crate::episode::{EpisodeRecord, Outcome};
use crate::metrics::group::GroupKey;
use crate::metrics::registry::{DEFS, Estimate, Kind, Metric, MetricDef, Summary};
use crate::stats::{
    BootstrapConfig, Interval, PairedDifference, bootstrap_means, mean, paired_difference, wilson,
};

/// Options of [`summarise_with`].
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SummaryConfig {
    /// Bootstrap settings for the means (default: 2000 resamples, seed 0, 95 %).
    pub bootstrap: BootstrapConfig,
    /// Strategy order within a (map, planner pair) block; strategies not listed follow in order
    /// of first appearance (default: empty = first appearance).
    pub strategy_order: Vec<String>,
}

/// [`summarise_with`] with the default options.
pub fn summarise(records: &[EpisodeRecord]) -> Vec<Summary> {
    summarise_with(records, &SummaryConfig::default())
}

/// One [`Summary`] per (map, global, local, strategy) group present in `records`, ordered by the
/// first appearance of the map, then of the planner pair, then of the strategy (or by
/// `options.strategy_order`). The order and values depend only on the records and the options.
pub fn summarise_with(records: &[EpisodeRecord], options: &SummaryConfig) -> Vec<Summary> {
    let maps = first_appearance(records.iter().map(|r| r.map.as_str()));
    let pairs = first_appearance(
        records
            .iter()
            .map(|r| (r.global.as_str(), r.local.as_str())),
    );
    let mut strategies: Vec<&str> = options
        .strategy_order
        .iter()
        .map(String::as_str)
        .filter(|s| records.iter().any(|r| r.strategy == *s))
        .collect();
    for s in first_appearance(records.iter().map(|r| r.strategy.as_str())) {
        if !strategies.contains(&s) {
            strategies.push(s);
        }
    }
    let mut groups: Vec<(GroupKey, Vec<&EpisodeRecord>)> = Vec::new();
    for r in records {
        match groups.iter_mut().find(|(k, _)| k.matches(r)) {
            Some((_, members)) => members.push(r),
            None => groups.push((GroupKey::of(r), vec![r])),
        }
    }
    let rank = |k: &GroupKey| {
        let pos = |v: &[&str], x: &str| v.iter().position(|y| *y == x).unwrap_or(usize::MAX);
        let pair = pairs
            .iter()
            .position(|(g, l)| *g == k.global && *l == k.local)
            .unwrap_or(usize::MAX);
        (pos(&maps, &k.map), pair, pos(&strategies, &k.strategy))
    };
    groups.sort_by_key(|(k, _)| rank(k));
    groups
        .into_iter()
        .map(|(key, members)| summarise_group(key, &members, &options.bootstrap))
        .collect()
}

fn first_appearance<T: PartialEq>(items: impl Iterator<Item = T>) -> Vec<T> {
    let mut seen = Vec::new();
    for x in items {
        if !seen.contains(&x) {
            seen.push(x);
        }
    }
    seen
}

fn summarise_group(key: GroupKey, members: &[&EpisodeRecord], cfg: &BootstrapConfig) -> Summary {
    let n = members.len() as u64;
    let steps: Vec<f64> = members.iter().map(|r| r.control_steps as f64).collect();
    let mut s = Summary {
        map: key.map,
        global: key.global,
        local: key.local,
        strategy: key.strategy,
        episodes: n,
        timeouts: members
            .iter()
            .filter(|r| r.outcome == Outcome::Timeout)
            .count() as u64,
        mean_control_steps: mean(&steps).unwrap_or(0.0),
        failed_plans_total: members.iter().map(|r| r.failed_plans).sum(),
        ..Summary::default()
    };
    let values = |def: &MetricDef| -> Vec<f64> { members.iter().map(|r| (def.value)(r)).collect() };
    let mut means: Vec<(&MetricDef, Vec<f64>)> = Vec::new();
    for def in DEFS {
        match def.kind {
            Kind::Rate { count } => {
                let k = values(def).iter().filter(|v| **v > 0.5).count() as u64;
                (count.set)(&mut s, k);
                (def.slot.set)(&mut s, rate_estimate(k, n));
            }
            Kind::Mean { .. } => means.push((def, values(def))),
        }
    }
    // One bootstrap pass for all means: the same resampled episodes for every metric.
    let slices: Vec<&[f64]> = means.iter().map(|(_, v)| v.as_slice()).collect();
    let cis = bootstrap_means(&slices, cfg);
    for ((def, v), ci) in means.iter().zip(cis) {
        // Groups are never empty, so mean and bootstrap are always Some; 0 is only a fallback.
        let point = mean(v).unwrap_or(0.0);
        let ci = ci.unwrap_or(Interval {
            lo: point,
            hi: point,
        });
        (def.slot.set)(&mut s, Estimate::new(point, ci.lo, ci.hi));
        if let Kind::Mean { total: Some(total) } = def.kind {
            (total.set)(&mut s, v.iter().sum::<f64>() as u64);
        }
    }
    s
}

/// A rate of `k` in `n` in percent with its Wilson interval.
fn rate_estimate(k: u64, n: u64) -> Estimate {
    let point = if n == 0 {
        0.0
    } else {
        100.0 * k as f64 / n as f64
    };
    let ci = wilson(k, n).scaled(100.0);
    Estimate::new(point, ci.lo, ci.hi)
}

/// Paired bootstrap of `metric(a) - metric(b)` over the seeds groups `a` and `b` share
/// (e.g. two strategies on the same map and planners). `None` when they share no seed.
pub fn paired_metric_difference(
    records: &[EpisodeRecord],
    a: &GroupKey,
    b: &GroupKey,
    metric: Metric,
    cfg: &BootstrapConfig,
) -> Option<PairedDifference> {
    let sample = |k: &GroupKey| {
        records
            .iter()
            .filter(|r| k.matches(r))
            .map(|r| (r.seed, metric.value(r)))
            .collect::<Vec<_>>()
    };
    paired_difference(&sample(a), &sample(b), cfg)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::episode::RawEpisode;
    use crate::episode::record::tests::raw;

    /// Four hand-made episodes of one group: success, success+collision, collision, time-out.
    fn four_episodes() -> Vec<EpisodeRecord> {
        let base = raw("time-based", 0);
        [
            RawEpisode {
                seed: 0,
                control_steps: 200,
                nr: 4,
                ..base.clone()
            },
            RawEpisode {
                seed: 1,
                collided: true,
                control_steps: 100,
                nr: 2,
                ..base.clone()
            },
            RawEpisode {
                seed: 2,
                reached_goal: false,
                collided: true,
                nr: 1,
                ..base.clone()
            },
            RawEpisode {
                seed: 3,
                reached_goal: false,
                control_steps: 500,
                nr: 9,
                failed_plans: 2,
                ..base
            },
        ]
        .into_iter()
        .map(EpisodeRecord::from_outcome)
        .collect()
    }

    #[test]
    fn summary_of_hand_made_episodes() {
        let s = summarise(&four_episodes());
        assert_eq!(s.len(), 1);
        let s = &s[0];
        assert_eq!(
            (s.episodes, s.successes, s.collisions, s.timeouts),
            (4, 2, 2, 1)
        );
        assert_eq!((s.sr, s.cr), (50.0, 50.0));
        let w = wilson(2, 4);
        assert_eq!((s.sr_lo, s.sr_hi), (w.lo * 100.0, w.hi * 100.0));
        // SGT: 15/20, 0 (collision flag), 0, 15/50 -> (0.75 + 0.3) / 4.
        assert!((s.sgt - 1.05 / 4.0).abs() < 1e-12, "{}", s.sgt);
        // Paper SGT: 15/60 on the clean success only.
        assert!((s.sgt_paper - 0.25 / 4.0).abs() < 1e-12);
        // SPL: 0.75 on both goal-flag episodes.
        assert!((s.spl - 1.5 / 4.0).abs() < 1e-12);
        assert_eq!(s.nr_total, 16);
        assert_eq!(s.nr_per_episode, 4.0);
        assert_eq!(s.mean_control_steps, (200.0 + 100.0 + 200.0 + 500.0) / 4.0);
        assert_eq!(s.failed_plans_total, 2);
        for (lo, v, hi) in [
            (s.sgt_lo, s.sgt, s.sgt_hi),
            (s.spl_lo, s.spl, s.spl_hi),
            (s.nr_per_episode_lo, s.nr_per_episode, s.nr_per_episode_hi),
            (s.sgt_paper_lo, s.sgt_paper, s.sgt_paper_hi),
        ] {
            assert!(lo <= v && v <= hi && lo < hi, "{lo} {v} {hi}");
        }
        let t = s.nr_total_interval();
        assert_eq!(
            (t.lo, t.hi),
            (4.0 * s.nr_per_episode_lo, 4.0 * s.nr_per_episode_hi)
        );
    }

    #[test]
    fn summary_json_keys_are_snake_case_and_counts_integers() {
        let s = &summarise(&four_episodes())[0];
        let v = serde_json::to_value(s).unwrap();
        for key in [
            "sr",
            "sr_lo",
            "sr_hi",
            "cr",
            "cr_lo",
            "cr_hi",
            "sgt",
            "sgt_lo",
            "sgt_hi",
            "sgt_paper",
            "sgt_paper_lo",
            "sgt_paper_hi",
            "spl",
            "spl_lo",
            "spl_hi",
            "nr_per_episode",
            "nr_per_episode_lo",
            "nr_per_episode_hi",
            "episodes",
            "nr_total",
        ] {
            assert!(v.get(key).is_some(), "missing {key}");
        }
        assert!(v["episodes"].is_u64() && v["nr_total"].is_u64());
        assert!(v["sr"].is_f64());
    }

    #[test]
    fn grouping_order_is_first_appearance_or_given() {
        let mk = |map: &str, global: &str, strategy: &str, seed| {
            EpisodeRecord::from_outcome(RawEpisode {
                map: map.into(),
                global: global.into(),
                ..raw(strategy, seed)
            })
        };
        let records = vec![
            mk("25", "prm", "stuck-based", 0),
            mk("9", "dijkstra", "time-based", 0),
            mk("25", "dijkstra", "time-based", 0),
            mk("25", "prm", "time-based", 1),
            mk("9", "dijkstra", "stuck-based", 0),
            mk("25", "dijkstra", "stuck-based", 1),
        ];
        let keys = |s: &[Summary]| {
            s.iter()
                .map(|s| format!("{}/{}/{}", s.map, s.global, s.strategy))
                .collect::<Vec<_>>()
        };
        assert_eq!(
            keys(&summarise(&records)),
            [
                "25/prm/stuck-based",
                "25/prm/time-based",
                "25/dijkstra/stuck-based",
                "25/dijkstra/time-based",
                "9/dijkstra/stuck-based",
                "9/dijkstra/time-based",
            ]
        );
        let opts = SummaryConfig {
            strategy_order: vec!["time-based".into(), "no-replan".into()],
            ..Default::default()
        };
        let got = keys(&summarise_with(&records, &opts));
        assert_eq!(got[0], "25/prm/time-based");
        assert_eq!(got[1], "25/prm/stuck-based");
        assert_eq!(summarise(&[]), Vec::<Summary>::new());
    }

    #[test]
    fn paired_difference_between_strategies() {
        let mut records = four_episodes();
        for r in four_episodes() {
            records.push(EpisodeRecord {
                strategy: "no-replan".into(),
                nr: 0,
                ..r
            });
        }
        let a = GroupKey::of(&records[0]);
        let b = GroupKey {
            strategy: "no-replan".into(),
            ..a.clone()
        };
        let cfg = BootstrapConfig::default();
        let d = paired_metric_difference(&records, &a, &b, Metric::Nr, &cfg).unwrap();
        assert_eq!((d.pairs, d.mean), (4, 4.0));
        assert!(d.lo >= 1.0 && d.hi <= 9.0 && d.lo < d.hi);
        let same = paired_metric_difference(&records, &a, &b, Metric::Sgt, &cfg).unwrap();
        assert_eq!((same.mean, same.lo, same.hi), (0.0, 0.0, 0.0));
    }
}
