//! The metric registry: every [`Metric`] with its per-episode value, name, results-table column
//! and paired display, and [`Summary`], the flat record that holds each metric's estimate.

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

/// How a metric is shown as a column of the results tables: headers, CSV key, which direction is
/// best (bold), decimals, and its point value and 95 % bounds in a [`Summary`].
#[derive(Debug, Clone, Copy)]
pub(crate) struct MetricColumn {
    pub(crate) md: &'static str,
    pub(crate) tex: &'static str,
    pub(crate) key: &'static str,
    pub(crate) higher_is_better: bool,
    pub(crate) decimals: usize,
    pub(crate) get: fn(&Summary) -> [f64; 3],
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

impl Metric {
    /// Every metric, in column order.
    pub const ALL: [Metric; 6] = [
        Metric::Success,
        Metric::Collision,
        Metric::Sgt,
        Metric::SgtPaper,
        Metric::Spl,
        Metric::Nr,
    ];

    /// Its column in paired-difference tables.
    pub fn display(self) -> MetricDisplay {
        let d = |md, tex, scale, decimals| MetricDisplay {
            md,
            tex,
            scale,
            decimals,
        };
        match self {
            Metric::Success => d("ΔSR [pp]", r"$\Delta$SR [pp]", 100.0, 1),
            Metric::Collision => d("ΔCR [pp]", r"$\Delta$CR [pp]", 100.0, 1),
            Metric::Sgt => d("ΔSGT", r"$\Delta$SGT", 1.0, 3),
            Metric::SgtPaper => d("ΔSGT α=4,β=8", r"$\Delta$SGT$_{\alpha=4,\beta=8}$", 1.0, 3),
            Metric::Spl => d("ΔSPL", r"$\Delta$SPL", 1.0, 3),
            Metric::Nr => d("ΔNR per episode", r"$\Delta$NR/episode", 1.0, 2),
        }
    }

    /// Its column in the results tables (Markdown, LaTeX, CSV: `tables/table.rs`).
    pub(crate) fn column(self) -> MetricColumn {
        match self {
            Metric::Success => MetricColumn {
                md: "SR [%] ↑",
                tex: r"SR [\%]$\uparrow$",
                key: "sr",
                higher_is_better: true,
                decimals: 1,
                get: |s: &Summary| [s.sr, s.sr_lo, s.sr_hi],
            },
            Metric::Collision => MetricColumn {
                md: "CR [%] ↓",
                tex: r"CR [\%]$\downarrow$",
                key: "cr",
                higher_is_better: false,
                decimals: 1,
                get: |s: &Summary| [s.cr, s.cr_lo, s.cr_hi],
            },
            Metric::Sgt => MetricColumn {
                md: "SGT ↑",
                tex: r"SGT$\uparrow$",
                key: "sgt",
                higher_is_better: true,
                decimals: 3,
                get: |s: &Summary| [s.sgt, s.sgt_lo, s.sgt_hi],
            },
            Metric::SgtPaper => MetricColumn {
                md: "SGT α=4,β=8 ↑",
                tex: r"SGT$_{\alpha=4,\beta=8}\uparrow$",
                key: "sgt_paper",
                higher_is_better: true,
                decimals: 3,
                get: |s: &Summary| [s.sgt_paper, s.sgt_paper_lo, s.sgt_paper_hi],
            },
            Metric::Spl => MetricColumn {
                md: "SPL ↑",
                tex: r"SPL$\uparrow$",
                key: "spl",
                higher_is_better: true,
                decimals: 3,
                get: |s: &Summary| [s.spl, s.spl_lo, s.spl_hi],
            },
            Metric::Nr => MetricColumn {
                md: "NR ↓",
                tex: r"NR$\downarrow$",
                key: "nr",
                higher_is_better: false,
                decimals: 0,
                get: |s: &Summary| {
                    let ci = s.nr_total_interval();
                    [s.nr_total as f64, ci.lo, ci.hi]
                },
            },
        }
    }

    /// The snake_case name (`success`, ..., `nr`), as serialised.
    pub fn name(self) -> &'static str {
        match self {
            Metric::Success => "success",
            Metric::Collision => "collision",
            Metric::Sgt => "sgt",
            Metric::SgtPaper => "sgt_paper",
            Metric::Spl => "spl",
            Metric::Nr => "nr",
        }
    }

    /// The metric's value for one episode.
    pub fn value(self, r: &EpisodeRecord) -> f64 {
        match self {
            Metric::Success => f64::from(u8::from(r.outcome == Outcome::Success)),
            Metric::Collision => f64::from(u8::from(r.collided)),
            Metric::Sgt => r.sgt,
            Metric::SgtPaper => r.sgt_paper,
            Metric::Spl => r.spl,
            Metric::Nr => r.nr as f64,
        }
    }
}

/// Aggregates of one (map, global, local, strategy) group. Serialised with these snake_case keys
/// (the `eval --json` entries, and the columns of `summary.csv`); counts are integers.
/// `Default` (all zero) only so that hand-made summaries in tests name just what they use.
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

    /// The interval of NR as a total over the episodes: `episodes` x the per-episode interval.
    pub fn nr_total_interval(&self) -> Interval {
        Interval {
            lo: self.nr_per_episode_lo,
            hi: self.nr_per_episode_hi,
        }
        .scaled(self.episodes as f64)
    }
}
