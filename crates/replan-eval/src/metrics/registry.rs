//! The metric registry: every [`Metric`] defined once, in `DEFS` (its name, per-episode value,
//! how it is estimated, its results-table column and its paired display), and [`Summary`], the
//! flat record (`summary.csv`, `eval --json`) whose fields hold each metric's estimate.
//!
//! Everything else iterates the registry: `summarise` (one Wilson interval per rate, one bootstrap
//! pass over the same resamples for all means, in registry order), the seed aggregation, the
//! results tables, the paired tables. A metric computed from existing record fields is an edit of
//! this file alone: a variant of [`Metric`], its entry in `DEFS` (in the same position), and its
//! fields in [`Summary`] (its serialised columns).

use serde::{Deserialize, Serialize};

use crate::episode::{EpisodeRecord, Outcome};
use crate::metrics::group::GroupKey;
use crate::stats::Interval;

/// A per-episode quantity that can be averaged, compared or paired across strategies.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Metric {
    /// 1 on success, else 0 (its mean is SR as a fraction).
    Success,
    /// 1 if the collision flag is set, else 0 (its mean is CR as a fraction).
    Collision,
    /// The code's SGT.
    Sgt,
    /// The paper's alpha = 4, beta = 8 SGT.
    SgtPaper,
    /// SPL.
    Spl,
    /// Replans of the episode.
    Nr,
}

/// Every metric, in column order; entry `k` defines the variant with discriminant `k`.
pub(crate) const DEFS: &[MetricDef] = &[
    MetricDef {
        metric: Metric::Success,
        name: "success",
        value: |r| f64::from(u8::from(r.outcome == Outcome::Success)),
        kind: Kind::Rate {
            count: Count {
                get: |s| s.successes,
                set: |s, k| s.successes = k,
            },
        },
        column: MetricColumn {
            md: "SR [%] ↑",
            tex: r"SR [\%]$\uparrow$",
            key: "sr",
            higher_is_better: true,
            decimals: 1,
        },
        paired: MetricDisplay {
            md: "ΔSR [pp]",
            tex: r"$\Delta$SR [pp]",
            scale: 100.0,
            decimals: 1,
        },
        slot: Slot {
            get: |s| Estimate::new(s.sr, s.sr_lo, s.sr_hi),
            set: |s, e| (s.sr, s.sr_lo, s.sr_hi) = e.parts(),
        },
    },
    MetricDef {
        metric: Metric::Collision,
        name: "collision",
        value: |r| f64::from(u8::from(r.collided)),
        kind: Kind::Rate {
            count: Count {
                get: |s| s.collisions,
                set: |s, k| s.collisions = k,
            },
        },
        column: MetricColumn {
            md: "CR [%] ↓",
            tex: r"CR [\%]$\downarrow$",
            key: "cr",
            higher_is_better: false,
            decimals: 1,
        },
        paired: MetricDisplay {
            md: "ΔCR [pp]",
            tex: r"$\Delta$CR [pp]",
            scale: 100.0,
            decimals: 1,
        },
        slot: Slot {
            get: |s| Estimate::new(s.cr, s.cr_lo, s.cr_hi),
            set: |s, e| (s.cr, s.cr_lo, s.cr_hi) = e.parts(),
        },
    },
    MetricDef {
        metric: Metric::Sgt,
        name: "sgt",
        value: |r| r.sgt,
        kind: Kind::Mean { total: None },
        column: MetricColumn {
            md: "SGT ↑",
            tex: r"SGT$\uparrow$",
            key: "sgt",
            higher_is_better: true,
            decimals: 3,
        },
        paired: MetricDisplay {
            md: "ΔSGT",
            tex: r"$\Delta$SGT",
            scale: 1.0,
            decimals: 3,
        },
        slot: Slot {
            get: |s| Estimate::new(s.sgt, s.sgt_lo, s.sgt_hi),
            set: |s, e| (s.sgt, s.sgt_lo, s.sgt_hi) = e.parts(),
        },
    },
    MetricDef {
        metric: Metric::SgtPaper,
        name: "sgt_paper",
        value: |r| r.sgt_paper,
        kind: Kind::Mean { total: None },
        column: MetricColumn {
            md: "SGT α=4,β=8 ↑",
            tex: r"SGT$_{\alpha=4,\beta=8}\uparrow$",
            key: "sgt_paper",
            higher_is_better: true,
            decimals: 3,
        },
        paired: MetricDisplay {
            md: "ΔSGT α=4,β=8",
            tex: r"$\Delta$SGT$_{\alpha=4,\beta=8}$",
            scale: 1.0,
            decimals: 3,
        },
        slot: Slot {
            get: |s| Estimate::new(s.sgt_paper, s.sgt_paper_lo, s.sgt_paper_hi),
            set: |s, e| (s.sgt_paper, s.sgt_paper_lo, s.sgt_paper_hi) = e.parts(),
        },
    },
    MetricDef {
        metric: Metric::Spl,
        name: "spl",
        value: |r| r.spl,
        kind: Kind::Mean { total: None },
        column: MetricColumn {
            md: "SPL ↑",
            tex: r"SPL$\uparrow$",
            key: "spl",
            higher_is_better: true,
            decimals: 3,
        },
        paired: MetricDisplay {
            md: "ΔSPL",
            tex: r"$\Delta$SPL",
            scale: 1.0,
            decimals: 3,
        },
        slot: Slot {
            get: |s| Estimate::new(s.spl, s.spl_lo, s.spl_hi),
            set: |s, e| (s.spl, s.spl_lo, s.spl_hi) = e.parts(),
        },
    },
    MetricDef {
        metric: Metric::Nr,
        name: "nr",
        value: |r| r.nr as f64,
        // the results table shows NR as the total over the block's episodes
        kind: Kind::Mean {
            total: Some(Count {
                get: |s| s.nr_total,
                set: |s, k| s.nr_total = k,
            }),
        },
        column: MetricColumn {
            md: "NR ↓",
            tex: r"NR$\downarrow$",
            key: "nr",
            higher_is_better: false,
            decimals: 0,
        },
        paired: MetricDisplay {
            md: "ΔNR per episode",
            tex: r"$\Delta$NR/episode",
            scale: 1.0,
            decimals: 2,
        },
        slot: Slot {
            get: |s| Estimate::new(s.nr_per_episode, s.nr_per_episode_lo, s.nr_per_episode_hi),
            set: |s, e| (s.nr_per_episode, s.nr_per_episode_lo, s.nr_per_episode_hi) = e.parts(),
        },
    },
];

/// One metric's definition: everything the summary, the tables and the paired tables know of it.
#[derive(Debug, Clone, Copy)]
pub(crate) struct MetricDef {
    /// The metric (its discriminant is the entry's index in [`DEFS`]).
    pub(crate) metric: Metric,
    /// The snake_case name, as serialised (`success`, ..., `nr`).
    pub(crate) name: &'static str,
    /// Its value for one episode.
    pub(crate) value: fn(&EpisodeRecord) -> f64,
    /// How its estimate is made.
    pub(crate) kind: Kind,
    /// Its column in the results tables.
    pub(crate) column: MetricColumn,
    /// Its column in the paired-difference tables.
    pub(crate) paired: MetricDisplay,
    /// Where its estimate lives in a [`Summary`] (in the summary's unit: percent for a rate).
    pub(crate) slot: Slot,
}

/// How a metric's per-episode values become its estimate.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Kind {
    /// A 0/1 per episode (SR, CR): the count of ones (kept in `count`) and the rate in percent
    /// with a Wilson interval.
    Rate {
        /// The summary's count of episodes with value 1.
        count: Count,
    },
    /// A per-episode value: the mean with a percentile bootstrap interval (all means of a group
    /// share one pass over the same resamples, in registry order).
    Mean {
        /// `Some`: the sum over the episodes is kept as an integer, and the results table shows
        /// the metric as that total (its interval the per-episode one times the episodes).
        total: Option<Count>,
    },
}

/// An integer field of a [`Summary`].
#[derive(Debug, Clone, Copy)]
pub(crate) struct Count {
    pub(crate) get: fn(&Summary) -> u64,
    pub(crate) set: fn(&mut Summary, u64),
}

/// The three fields of a [`Summary`] that hold a metric's [`Estimate`].
#[derive(Debug, Clone, Copy)]
pub(crate) struct Slot {
    pub(crate) get: fn(&Summary) -> Estimate,
    pub(crate) set: fn(&mut Summary, Estimate),
}

/// A point estimate with its 95 % interval.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Estimate {
    /// The point estimate.
    pub point: f64,
    /// Lower bound of the 95 % interval.
    pub lo: f64,
    /// Upper bound of the 95 % interval.
    pub hi: f64,
}

impl Estimate {
    /// `point [lo, hi]`.
    pub fn new(point: f64, lo: f64, hi: f64) -> Estimate {
        Estimate { point, lo, hi }
    }

    fn parts(self) -> (f64, f64, f64) {
        (self.point, self.lo, self.hi)
    }

    /// Every value times `k`.
    pub(crate) fn scaled(self, k: f64) -> Estimate {
        Estimate::new(self.point * k, self.lo * k, self.hi * k)
    }
}

/// How a metric is shown as a column of the results tables: headers, CSV and JSON key, which
/// direction is best (bold), decimals.
#[derive(Debug, Clone, Copy)]
pub(crate) struct MetricColumn {
    pub(crate) md: &'static str,
    pub(crate) tex: &'static str,
    pub(crate) key: &'static str,
    pub(crate) higher_is_better: bool,
    pub(crate) decimals: usize,
}

/// How a metric is shown in a paired-difference table.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MetricDisplay {
    /// Markdown header of its difference column.
    pub md: &'static str,
    /// LaTeX header of its difference column.
    pub tex: &'static str,
    /// Factor from the per-episode value to the shown unit (100 for percentage points).
    pub scale: f64,
    /// Decimals shown.
    pub decimals: usize,
}

impl MetricDef {
    /// Factor from a per-episode mean to the unit stored in a [`Summary`] (percent for a rate).
    pub(crate) fn summary_scale(&self) -> f64 {
        match self.kind {
            Kind::Rate { .. } => 100.0,
            Kind::Mean { .. } => 1.0,
        }
    }

    /// Factor from a per-episode mean to the unit of its results-table column for a row of
    /// `episodes` episodes (percent for a rate, a total for a metric shown as one).
    pub(crate) fn table_scale(&self, episodes: u64) -> f64 {
        match self.kind {
            Kind::Mean { total: Some(_) } => episodes as f64,
            _ => self.summary_scale(),
        }
    }

    /// Its estimate in `s`.
    pub(crate) fn estimate(&self, s: &Summary) -> Estimate {
        (self.slot.get)(s)
    }

    /// Its value `[point, lo, hi]` as its results-table column shows it.
    pub(crate) fn shown(&self, s: &Summary) -> [f64; 3] {
        let e = self.estimate(s);
        match self.kind {
            Kind::Mean { total: Some(total) } => {
                let ci = Interval { lo: e.lo, hi: e.hi }.scaled(s.episodes as f64);
                [(total.get)(s) as f64, ci.lo, ci.hi]
            }
            _ => [e.point, e.lo, e.hi],
        }
    }
}

// `Metric::def` indexes DEFS by discriminant.
const _: () = {
    let mut i = 0;
    while i < DEFS.len() {
        assert!(DEFS[i].metric as usize == i, "DEFS out of Metric order");
        i += 1;
    }
};

impl Metric {
    /// The number of metrics.
    pub const COUNT: usize = DEFS.len();

    /// Every metric, in column order.
    pub const ALL: [Metric; Metric::COUNT] = {
        let mut all = [Metric::Success; Metric::COUNT];
        let mut i = 0;
        while i < Metric::COUNT {
            all[i] = DEFS[i].metric;
            i += 1;
        }
        all
    };

    /// Its definition.
    pub(crate) fn def(self) -> &'static MetricDef {
        &DEFS[self as usize]
    }

    /// Its column in paired-difference tables.
    pub fn display(self) -> MetricDisplay {
        self.def().paired
    }

    /// The snake_case name (`success`, ..., `nr`), as serialised.
    pub fn name(self) -> &'static str {
        self.def().name
    }

    /// The metric's value for one episode.
    pub fn value(self, r: &EpisodeRecord) -> f64 {
        (self.def().value)(r)
    }

    /// Whether it is a 0/1 per episode shown as a percentage with a Wilson interval (SR, CR),
    /// rather than a mean with a bootstrap interval.
    pub fn is_rate(self) -> bool {
        matches!(self.def().kind, Kind::Rate { .. })
    }
}

/// Aggregates of one (map, global, local, strategy) group. Serialised with these snake_case keys
/// (the `eval --json` entries, and the columns of `summary.csv`); counts are integers.
/// `Default` (all zero) only so that hand-made summaries in tests name just what they use.
///
/// The fields of a metric are its registry entry's storage ([`Summary::estimate`] reads them
/// through the registry, `DEFS`); this crate fills them only through the registry.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Summary {
    /// Map name.
    pub map: String,
    /// Global planner name.
    pub global: String,
    /// Local planner name.
    pub local: String,
    /// Strategy name.
    pub strategy: String,
    /// Number of episodes.
    pub episodes: u64,
    /// Episodes with outcome `success`.
    pub successes: u64,
    /// Episodes with the collision flag (may include successes, docs/original-behaviour.md §11.3).
    pub collisions: u64,
    /// Episodes with outcome `timeout`.
    pub timeouts: u64,
    /// Success rate, percent.
    pub sr: f64,
    /// Wilson 95 % lower bound of SR, percent.
    pub sr_lo: f64,
    /// Wilson 95 % upper bound of SR, percent.
    pub sr_hi: f64,
    /// Collision rate, percent.
    pub cr: f64,
    /// Wilson 95 % lower bound of CR, percent.
    pub cr_lo: f64,
    /// Wilson 95 % upper bound of CR, percent.
    pub cr_hi: f64,
    /// Mean of the code's SGT.
    pub sgt: f64,
    /// Bootstrap 95 % lower bound of SGT.
    pub sgt_lo: f64,
    /// Bootstrap 95 % upper bound of SGT.
    pub sgt_hi: f64,
    /// Mean of the paper's alpha = 4, beta = 8 SGT.
    pub sgt_paper: f64,
    /// Bootstrap 95 % lower bound of SGT(paper).
    pub sgt_paper_lo: f64,
    /// Bootstrap 95 % upper bound of SGT(paper).
    pub sgt_paper_hi: f64,
    /// Mean SPL.
    pub spl: f64,
    /// Bootstrap 95 % lower bound of SPL.
    pub spl_lo: f64,
    /// Bootstrap 95 % upper bound of SPL.
    pub spl_hi: f64,
    /// Replans summed over the episodes (the paper's NR when episodes = 100).
    pub nr_total: u64,
    /// Mean replans per episode.
    pub nr_per_episode: f64,
    /// Bootstrap 95 % lower bound of replans per episode.
    pub nr_per_episode_lo: f64,
    /// Bootstrap 95 % upper bound of replans per episode.
    pub nr_per_episode_hi: f64,
    /// Mean control steps per episode.
    pub mean_control_steps: f64,
    /// Replans whose planner found no path, summed over the episodes.
    pub failed_plans_total: u64,
}

impl Summary {
    /// The group key of this summary.
    pub fn key(&self) -> GroupKey {
        GroupKey {
            map: self.map.clone(),
            global: self.global.clone(),
            local: self.local.clone(),
            strategy: self.strategy.clone(),
        }
    }

    /// The estimate of `metric`: SR and CR in percent, every other metric per episode.
    pub fn estimate(&self, metric: Metric) -> Estimate {
        metric.def().estimate(self)
    }

    /// The interval of NR as a total over the episodes: `episodes` x the per-episode interval.
    pub fn nr_total_interval(&self) -> Interval {
        let e = self.estimate(Metric::Nr);
        Interval { lo: e.lo, hi: e.hi }.scaled(self.episodes as f64)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_slot_reads_what_it_writes_and_nothing_else() {
        for (k, def) in DEFS.iter().enumerate() {
            assert_eq!(Metric::ALL[k], def.metric);
            let mut s = Summary::default();
            let e = Estimate::new(k as f64 + 0.5, k as f64, k as f64 + 1.0);
            (def.slot.set)(&mut s, e);
            assert_eq!(s.estimate(def.metric), e);
            let others = DEFS.iter().filter(|d| d.metric != def.metric);
            for d in others {
                assert_eq!(s.estimate(d.metric), Estimate::new(0.0, 0.0, 0.0));
            }
        }
    }
}
