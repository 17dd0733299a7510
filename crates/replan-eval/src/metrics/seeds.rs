//! Training seeds as a table dimension: the per-seed rows of one training entry (`dqn-t0`,
//! `dqn-t1`, ...) become one row per (map, planner pair) with the mean over training seeds of the
//! per-seed means, a two-stage bootstrap interval ([`two_stage_bootstraps`]: seeds, then episodes
//! within each) and the seed spread (SD and min-max of the per-seed means).
//!
//! An aggregated row is a plain [`Summary`] (strategy = the base label) so every renderer keeps
//! working; its spread travels beside it ([`SeedRows`]), never inside `Summary`, which is
//! `summary.csv`'s flat record. The row describes a typical training seed: `episodes` is the
//! episodes per seed (equal in a sweep; the rounded mean otherwise) and every count (successes,
//! collisions, time-outs, failed plans) the rounded mean over seeds of the per-seed counts. NR is
//! shown as a total, so for an aggregated row it is the per-episode mean of the per-seed means
//! times the episodes per seed (= the mean over seeds of the per-seed totals), its interval and
//! spread scaled the same way.

use serde::{Deserialize, Serialize};

use crate::episode::{EpisodeRecord, Outcome};
use crate::metrics::registry::{DEFS, Estimate, Kind, Summary};
use crate::stats::{BootstrapConfig, SeedAggregate, two_stage_bootstraps};

/// The rows of one training entry with several seeds.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct SeedGroup {
    /// The entry's label without the per-seed suffix (the aggregated row's strategy).
    pub base: String,
    /// `(training seed, row label)` in the entry's seed order.
    pub members: Vec<(u64, String)>,
}

impl SeedGroup {
    /// The training seeds, in the entry's order.
    pub fn seeds(&self) -> Vec<u64> {
        self.members.iter().map(|(s, _)| *s).collect()
    }

    /// The row label of training seed `seed`.
    pub fn label_of(&self, seed: u64) -> Option<&str> {
        self.members
            .iter()
            .find(|(s, _)| *s == seed)
            .map(|(_, l)| l.as_str())
    }

    fn has(&self, label: &str) -> bool {
        self.members.iter().any(|(_, l)| l == label)
    }
}

/// The spread over training seeds of one metric's per-seed means, in the table's unit of its
/// column (percent for SR and CR, a total for NR).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MetricSpread {
    /// Sample standard deviation (n - 1); `None` for one seed.
    pub sd: Option<f64>,
    /// Smallest per-seed mean.
    pub min: f64,
    /// Largest per-seed mean.
    pub max: f64,
}

/// The seed spread of one aggregated row.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SeedSpread {
    /// Training seeds with episodes in this block.
    pub seeds: usize,
    /// One per [`Metric::ALL`](crate::Metric::ALL), in that order.
    pub metrics: Vec<MetricSpread>,
}

/// Table rows with the seed spread of the aggregated ones (`None` for every other row).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SeedRows {
    /// The rows in display order.
    pub summaries: Vec<Summary>,
    /// Parallel to `summaries`.
    pub spreads: Vec<Option<SeedSpread>>,
}

/// Replaces the per-seed rows of every group in `summaries` (in display order, from
/// `summarise_with`) by one aggregated row per block, at the position of the group's first
/// per-seed row; other rows pass through unchanged. The intervals use `cfg`, the bootstrap of the
/// summaries. A base label must not also be a row label (`Experiment` rejects such files).
pub fn aggregate_seeds(
    records: &[EpisodeRecord],
    summaries: &[Summary],
    groups: &[SeedGroup],
    cfg: &BootstrapConfig,
) -> SeedRows {
    let mut out = SeedRows::default();
    // (block, group index) already emitted
    let mut done: Vec<(&str, &str, &str, usize)> = Vec::new();
    for s in summaries {
        let Some(g) = groups.iter().position(|g| g.has(&s.strategy)) else {
            out.summaries.push(s.clone());
            out.spreads.push(None);
            continue;
        };
        let block = (s.map.as_str(), s.global.as_str(), s.local.as_str(), g);
        if done.contains(&block) {
            continue;
        }
        done.push(block);
        if let Some((row, spread)) = aggregate_row(records, s, &groups[g], cfg) {
            out.summaries.push(row);
            out.spreads.push(Some(spread));
        }
    }
    out
}

/// The aggregated row of `group` in the block of `first` (one of its per-seed rows).
fn aggregate_row(
    records: &[EpisodeRecord],
    first: &Summary,
    group: &SeedGroup,
    cfg: &BootstrapConfig,
) -> Option<(Summary, SeedSpread)> {
    let block = first.key();
    let per_seed: Vec<Vec<&EpisodeRecord>> = group
        .members
        .iter()
        .map(|(_, label)| {
            records
                .iter()
                .filter(|r| block.holds(r, label))
                .collect::<Vec<_>>()
        })
        .filter(|v| !v.is_empty())
        .collect();
    if per_seed.is_empty() {
        return None;
    }
    // [seed][metric][episode]
    let values: Vec<Vec<Vec<f64>>> = per_seed
        .iter()
        .map(|rs| {
            DEFS.iter()
                .map(|d| rs.iter().map(|r| (d.value)(r)).collect())
                .collect()
        })
        .collect();
    let slices: Vec<Vec<&[f64]>> = values
        .iter()
        .map(|cols| cols.iter().map(Vec::as_slice).collect())
        .collect();
    let aggs: Option<Vec<SeedAggregate>> = two_stage_bootstraps(&slices, cfg).into_iter().collect();
    let aggs = aggs?;
    let seeds = per_seed.len() as f64;
    let mean_count = |f: &dyn Fn(&[&EpisodeRecord]) -> f64| -> u64 {
        (per_seed.iter().map(|rs| f(rs)).sum::<f64>() / seeds).round() as u64
    };
    let episodes = mean_count(&|rs: &[&EpisodeRecord]| rs.len() as f64);
    let mean_steps = per_seed
        .iter()
        .map(|rs| rs.iter().map(|r| r.control_steps as f64).sum::<f64>() / rs.len() as f64)
        .sum::<f64>()
        / seeds;
    let mut row = Summary {
        map: first.map.clone(),
        global: first.global.clone(),
        local: first.local.clone(),
        strategy: group.base.clone(),
        episodes,
        timeouts: mean_count(&|rs: &[&EpisodeRecord]| {
            rs.iter().filter(|r| r.outcome == Outcome::Timeout).count() as f64
        }),
        mean_control_steps: mean_steps,
        failed_plans_total: mean_count(&|rs: &[&EpisodeRecord]| {
            rs.iter().map(|r| r.failed_plans as f64).sum()
        }),
        ..Summary::default()
    };
    for (def, a) in DEFS.iter().zip(&aggs) {
        let e = Estimate::new(a.mean, a.interval.lo, a.interval.hi);
        (def.slot.set)(&mut row, e.scaled(def.summary_scale()));
        match def.kind {
            Kind::Rate { count } => (count.set)(
                &mut row,
                mean_count(&|rs: &[&EpisodeRecord]| {
                    rs.iter().filter(|r| (def.value)(r) > 0.5).count() as f64
                }),
            ),
            Kind::Mean { total: Some(total) } => {
                (total.set)(&mut row, (a.mean * episodes as f64).round() as u64);
            }
            Kind::Mean { total: None } => {}
        }
    }
    let spread = SeedSpread {
        seeds: per_seed.len(),
        metrics: DEFS
            .iter()
            .zip(&aggs)
            .map(|(def, a)| {
                let k = def.table_scale(episodes);
                MetricSpread {
                    sd: a.seed_sd.map(|sd| sd * k),
                    min: a.seed_min * k,
                    max: a.seed_max * k,
                }
            })
            .collect(),
    };
    Some((row, spread))
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::episode::RawEpisode;
    use crate::episode::record::tests::raw;
    use crate::metrics::Metric;
    use crate::metrics::summary::{SummaryConfig, summarise_with};
    use crate::stats::wilson;

    /// Three training seeds of `dqn` (4 episodes each, success counts 3, 1, 4 and replans
    /// 2, 4, 6 per episode) beside a rule with 4 episodes.
    pub(crate) fn three_seeds() -> (Vec<EpisodeRecord>, SeedGroup) {
        let mut records: Vec<EpisodeRecord> = (0..4)
            .map(|e| EpisodeRecord::from_outcome(raw("time-based", e)))
            .collect();
        let successes = [3u64, 1, 4];
        for (t, &k) in successes.iter().enumerate() {
            for e in 0..4u64 {
                records.push(EpisodeRecord::from_outcome(RawEpisode {
                    reached_goal: e < k,
                    collided: t == 1 && e == 3,
                    nr: 2 * (t as u64 + 1),
                    control_steps: 100 * (t as u64 + 1),
                    ..raw(&format!("dqn-t{t}"), e)
                }));
            }
        }
        let group = SeedGroup {
            base: "dqn".into(),
            members: (0..3).map(|t| (t, format!("dqn-t{t}"))).collect(),
        };
        (records, group)
    }

    pub(crate) fn rows(records: &[EpisodeRecord], group: &SeedGroup) -> (Vec<Summary>, SeedRows) {
        let summaries = summarise_with(records, &SummaryConfig::default());
        let cfg = BootstrapConfig::default();
        let agg = aggregate_seeds(records, &summaries, std::slice::from_ref(group), &cfg);
        (summaries, agg)
    }

    #[test]
    fn aggregated_row_equals_the_hand_computation() {
        let (records, group) = three_seeds();
        let (summaries, agg) = rows(&records, &group);
        assert_eq!(summaries.len(), 4);
        let labels: Vec<&str> = agg.summaries.iter().map(|s| s.strategy.as_str()).collect();
        assert_eq!(labels, ["time-based", "dqn"]);
        assert_eq!(agg.spreads[0], None);
        assert_eq!(agg.summaries[0], summaries[0]);
        let (row, spread) = (&agg.summaries[1], agg.spreads[1].as_ref().unwrap());
        assert_eq!(spread.seeds, 3);
        // SR: per-seed 75, 25, 100 percent
        assert!((row.sr - 200.0 / 3.0).abs() < 1e-12, "{}", row.sr);
        let sd = ((75.0f64 - 200.0 / 3.0).powi(2)
            + (25.0f64 - 200.0 / 3.0).powi(2)
            + (100.0f64 - 200.0 / 3.0).powi(2))
            / 2.0;
        let sr = spread.metrics[0];
        assert!((sr.sd.unwrap() - sd.sqrt()).abs() < 1e-9, "{sr:?}");
        assert_eq!((sr.min, sr.max), (25.0, 100.0));
        // CR: 0, 25, 0 percent
        assert!((row.cr - 25.0 / 3.0).abs() < 1e-12);
        assert_eq!((spread.metrics[1].min, spread.metrics[1].max), (0.0, 25.0));
        // NR: 2, 4, 6 per episode, 4 episodes per seed: totals 8, 16, 24, mean 16, SD 8
        assert_eq!((row.episodes, row.nr_total), (4, 16));
        assert_eq!(row.nr_per_episode, 4.0);
        let nr = spread.metrics[5];
        assert_eq!((nr.min, nr.max), (8.0, 24.0));
        assert!((nr.sd.unwrap() - 8.0).abs() < 1e-12);
        // counts: rounded means of 3, 1, 4 successes and 0, 1, 0 collisions
        assert_eq!((row.successes, row.collisions), (3, 0));
        assert_eq!(row.mean_control_steps, 200.0);
        // the intervals are one direct call of the two-stage bootstrap over the same values
        let per_seed: Vec<Vec<Vec<f64>>> = (0..3)
            .map(|t| {
                let label = format!("dqn-t{t}");
                Metric::ALL
                    .iter()
                    .map(|m| {
                        records
                            .iter()
                            .filter(|r| r.strategy == label)
                            .map(|r| m.value(r))
                            .collect()
                    })
                    .collect()
            })
            .collect();
        let slices: Vec<Vec<&[f64]>> = per_seed
            .iter()
            .map(|c| c.iter().map(Vec::as_slice).collect())
            .collect();
        let direct = two_stage_bootstraps(&slices, &BootstrapConfig::default());
        let d = |k: usize| direct[k].unwrap();
        assert_eq!(
            (row.sr_lo, row.sr_hi),
            (100.0 * d(0).interval.lo, 100.0 * d(0).interval.hi)
        );
        assert_eq!(
            (row.cr_lo, row.cr_hi),
            (100.0 * d(1).interval.lo, 100.0 * d(1).interval.hi)
        );
        assert_eq!(
            (row.sgt, row.sgt_lo, row.sgt_hi),
            (d(2).mean, d(2).interval.lo, d(2).interval.hi)
        );
        assert_eq!(
            (row.spl_lo, row.spl_hi),
            (d(4).interval.lo, d(4).interval.hi)
        );
        assert_eq!(row.nr_total_interval(), d(5).interval.scaled(4.0));
        // not the Wilson interval of the pooled episodes
        let pooled = wilson(8, 12).scaled(100.0);
        assert_ne!((row.sr_lo, row.sr_hi), (pooled.lo, pooled.hi));
    }

    #[test]
    fn missing_seeds_and_other_blocks() {
        let (mut records, group) = three_seeds();
        // map 9 has only seed 2 of the group (its other jobs not done)
        records.extend((0..4).map(|e| {
            EpisodeRecord::from_outcome(RawEpisode {
                map: "9".into(),
                ..raw("dqn-t2", e)
            })
        }));
        let (_, agg) = rows(&records, &group);
        let got: Vec<(String, String, Option<usize>)> = agg
            .summaries
            .iter()
            .zip(&agg.spreads)
            .map(|(s, p)| {
                (
                    s.map.clone(),
                    s.strategy.clone(),
                    p.as_ref().map(|p| p.seeds),
                )
            })
            .collect();
        assert_eq!(
            got,
            [
                ("16".into(), "time-based".into(), None),
                ("16".into(), "dqn".into(), Some(3)),
                ("9".into(), "dqn".into(), Some(1)),
            ]
        );
        assert_eq!(agg.spreads[2].as_ref().unwrap().metrics[0].sd, None);
        // without groups nothing changes
        let summaries = summarise_with(&records, &SummaryConfig::default());
        let plain = aggregate_seeds(&records, &summaries, &[], &BootstrapConfig::default());
        assert_eq!(plain.summaries, summaries);
        assert!(plain.spreads.iter().all(Option::is_none));
    }
}
