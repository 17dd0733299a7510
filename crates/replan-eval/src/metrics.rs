//! The per-episode score formulas and the per-group summary (docs/original-behaviour.md §9.4, 9.5,
//! 11.3).
//!
//! Every score formula of the crate is in this file. A [`Summary`] aggregates the episodes of one
//! (map, global planner, local planner, strategy) group: SR and CR in percent with Wilson
//! intervals, SGT, SGT(paper), SPL and NR per episode as means with bootstrap intervals.

use serde::{Deserialize, Serialize};

use crate::intervals::{
    BootstrapConfig, Interval, PairedDifference, bootstrap_means, mean, paired_difference, wilson,
};
use crate::record::{EpisodeRecord, Outcome};

pub use replan_pomdp::reward::sgt_code;

/// The paper's SGT, equation (1) of the paper with its stated alpha = 4, beta = 8:
///
/// `sgt_paper = 1_suc * OT / clip(AT, alpha OT, beta OT) = 1_suc * OT / clip(AT, 4 OT, 8 OT)`,
///
/// where `1_suc` is "reaches the goal without collision" (goal flag and no collision flag).
/// Its range is {0} U [0.125, 0.25]; reported beside the code's SGT, never instead of it.
/// A non-positive or non-finite OT scores 0.
pub fn sgt_paper(reached_goal: bool, collided: bool, at_s: f64, ot_s: f64) -> f64 {
    const ALPHA: f64 = 4.0;
    const BETA: f64 = 8.0;
    if !reached_goal || collided || !positive(ot_s) {
        return 0.0;
    }
    ot_s / at_s.clamp(ALPHA * ot_s, BETA * ot_s)
}

/// SPL as the code computes it (docs/original-behaviour.md §9.5; the paper's AL/max(AL, OL) is a
/// typo, 13.3):
///
/// `spl = OL / max(OL, AL)` if the goal flag is set, else 0. Lengths in metres.
/// A non-positive or non-finite OL scores 0.
pub fn spl(reached_goal: bool, ol_m: f64, al_m: f64) -> f64 {
    if !reached_goal || !positive(ol_m) {
        return 0.0;
    }
    ol_m / ol_m.max(al_m)
}

/// A usable denominator: finite and strictly positive.
fn positive(x: f64) -> bool {
    x.is_finite() && x > 0.0
}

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

    /// Its column in the results tables (Markdown, LaTeX, CSV: `table.rs`).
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

/// The identity of a summary group.
#[derive(Debug, Clone, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub struct GroupKey {
    /// Map name.
    pub map: String,
    /// Global planner name.
    pub global: String,
    /// Local planner name.
    pub local: String,
    /// Strategy name.
    pub strategy: String,
}

impl GroupKey {
    /// The key of a record.
    pub fn of(r: &EpisodeRecord) -> GroupKey {
        GroupKey {
            map: r.map.clone(),
            global: r.global.clone(),
            local: r.local.clone(),
            strategy: r.strategy.clone(),
        }
    }

    fn matches(&self, r: &EpisodeRecord) -> bool {
        self.holds(r, &self.strategy)
    }

    /// `r` belongs to this key's block (map, planner pair) with strategy `label`.
    pub(crate) fn holds(&self, r: &EpisodeRecord, label: &str) -> bool {
        self.map == r.map && self.global == r.global && self.local == r.local && r.strategy == label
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
    let count = |f: &dyn Fn(&EpisodeRecord) -> bool| members.iter().filter(|r| f(r)).count() as u64;
    let successes = count(&|r| r.outcome == Outcome::Success);
    let collisions = count(&|r| r.collided);
    let timeouts = count(&|r| r.outcome == Outcome::Timeout);
    // One bootstrap pass for the four means: the same resampled episodes for every metric.
    let metrics = [Metric::Sgt, Metric::SgtPaper, Metric::Spl, Metric::Nr];
    let columns: Vec<Vec<f64>> = metrics
        .iter()
        .map(|m| members.iter().map(|r| m.value(r)).collect())
        .collect();
    let slices: Vec<&[f64]> = columns.iter().map(Vec::as_slice).collect();
    let cis = bootstrap_means(&slices, cfg);
    // Groups are never empty, so mean and bootstrap are always Some; 0 is only a fallback.
    let point_and_ci = |k: usize| {
        let point = mean(&columns[k]).unwrap_or(0.0);
        let ci = cis[k].unwrap_or(Interval {
            lo: point,
            hi: point,
        });
        (point, ci)
    };
    let percent = |k: u64| {
        if n == 0 {
            0.0
        } else {
            100.0 * k as f64 / n as f64
        }
    };
    let sr_ci = wilson(successes, n).scaled(100.0);
    let cr_ci = wilson(collisions, n).scaled(100.0);
    let (sgt, sgt_ci) = point_and_ci(0);
    let (sgt_p, sgt_p_ci) = point_and_ci(1);
    let (spl_v, spl_ci) = point_and_ci(2);
    let (nr, nr_ci) = point_and_ci(3);
    let steps: Vec<f64> = members.iter().map(|r| r.control_steps as f64).collect();
    Summary {
        map: key.map,
        global: key.global,
        local: key.local,
        strategy: key.strategy,
        episodes: n,
        successes,
        collisions,
        timeouts,
        sr: percent(successes),
        sr_lo: sr_ci.lo,
        sr_hi: sr_ci.hi,
        cr: percent(collisions),
        cr_lo: cr_ci.lo,
        cr_hi: cr_ci.hi,
        sgt,
        sgt_lo: sgt_ci.lo,
        sgt_hi: sgt_ci.hi,
        sgt_paper: sgt_p,
        sgt_paper_lo: sgt_p_ci.lo,
        sgt_paper_hi: sgt_p_ci.hi,
        spl: spl_v,
        spl_lo: spl_ci.lo,
        spl_hi: spl_ci.hi,
        nr_total: members.iter().map(|r| r.nr).sum(),
        nr_per_episode: nr,
        nr_per_episode_lo: nr_ci.lo,
        nr_per_episode_hi: nr_ci.hi,
        mean_control_steps: mean(&steps).unwrap_or(0.0),
        failed_plans_total: members.iter().map(|r| r.failed_plans).sum(),
    }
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
    use crate::record::RawEpisode;
    use crate::record::tests::raw;

    #[test]
    fn sgt_code_clips_to_ot_and_4ot() {
        // Faster than optimal is clipped to OT -> 1.
        assert_eq!(sgt_code(false, 5.0, 10.0), 1.0);
        assert_eq!(sgt_code(false, 20.0, 10.0), 0.5);
        // Slower than 4 OT is clipped -> 0.25 (also for time-outs).
        assert_eq!(sgt_code(false, 50.9, 10.0), 0.25);
        assert_eq!(sgt_code(true, 20.0, 10.0), 0.0);
        assert_eq!(sgt_code(false, 20.0, 0.0), 0.0);
        assert_eq!(sgt_code(false, 20.0, f64::NAN), 0.0);
    }

    #[test]
    fn sgt_paper_clips_to_4ot_and_8ot_and_needs_success() {
        assert_eq!(sgt_paper(true, false, 20.0, 10.0), 0.25);
        assert_eq!(sgt_paper(true, false, 60.0, 10.0), 10.0 / 60.0);
        assert_eq!(sgt_paper(true, false, 100.0, 10.0), 0.125);
        assert_eq!(sgt_paper(false, false, 20.0, 10.0), 0.0);
        assert_eq!(sgt_paper(true, true, 20.0, 10.0), 0.0);
    }

    #[test]
    fn spl_is_ol_over_max() {
        assert_eq!(spl(true, 30.0, 40.0), 0.75);
        // Shorter than "optimal" (smoothing) is capped at 1.
        assert_eq!(spl(true, 30.0, 29.0), 1.0);
        assert_eq!(spl(false, 30.0, 30.0), 0.0);
        assert_eq!(spl(true, 0.0, 3.0), 0.0);
    }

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
