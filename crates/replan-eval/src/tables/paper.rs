//! The paper's published numbers (Tables I, II, III of Honda et al., ICRA 2024) and a comparison of
//! our summaries against them.
//!
//! Transcribed by hand from the paper's LaTeX source (Honda et al., ICRA 2024); each row cites
//! its line there.
//! Units, as concluded from the paper's text and the original code (docs/original-behaviour.md
//! §11.3):
//! - SR and CR are percent over 100 trials (tablenotes, line 395), i.e. counts out of 100.
//! - SGT is in [0, 1]. The text says alpha = 4, beta = 8 (line 366), but that bounds SGT by 0.25
//!   and the tables print 0.418-0.600, so the published SGT is the code's (alpha = 1, beta = 4,
//!   time-outs scoring >= 0.25; docs/original-behaviour.md §13.1-2). We compare it with our `sgt`,
//!   not `sgt_paper`.
//! - SPL is in [0, 1] (the code's OL / max(OL, AL)).
//! - NR is "the number of replanning over 100 trials" (line 369): a total over 100 episodes
//!   (e.g. 3063 for time-based = about 31 replans per episode). "--" for no replan is `None`.
//!   We compare it per 100 episodes: 100 x our mean replans per episode, with its interval.

use std::fmt::Write as _;

use crate::metrics::{Estimate, Metric, Summary};

/// Which of the paper's tables a row is from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum PaperTable {
    /// Table I "Simulation Results": Dijkstra + DWA on 9, 16, 25 pillars.
    I,
    /// Table II "Comparison of performance by planners" (16 pillars).
    II,
    /// Table III "Comparison of results with RL algorithms" (Dijkstra + DWA, 16 pillars).
    III,
}

/// One published row.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PaperRow {
    /// The table.
    pub table: PaperTable,
    /// Pillars of the map (9, 16, 25).
    pub pillars: u32,
    /// Global planner, in our CLI spelling (`dijkstra`, `prm`, `rrt-star`).
    pub global: &'static str,
    /// Local planner, in our CLI spelling (`dwa`, `mpc`).
    pub local: &'static str,
    /// Strategy, in our CLI spelling (`no-replan`, ..., `dqn`).
    pub strategy: &'static str,
    /// DQN variant for Table III (`no-per`, `per-td-error`, `per-q-error`), else empty.
    pub variant: &'static str,
    /// The row's label in the paper.
    pub label: &'static str,
    /// Success rate, percent.
    pub sr: f64,
    /// Collision rate, percent.
    pub cr: f64,
    /// SGT (the code's definition, see the module doc).
    pub sgt: f64,
    /// SPL.
    pub spl: f64,
    /// Replans over 100 episodes; `None` where the paper prints "--".
    pub nr: Option<f64>,
    /// Line of the row in `when-to-replan-icra2024.tex`.
    pub tex_line: u32,
}

const fn row(
    table: PaperTable,
    pillars: u32,
    (global, local): (&'static str, &'static str),
    (strategy, variant, label): (&'static str, &'static str, &'static str),
    [sr, cr, sgt, spl]: [f64; 4],
    nr: Option<f64>,
    tex_line: u32,
) -> PaperRow {
    PaperRow {
        table,
        pillars,
        global,
        local,
        strategy,
        variant,
        label,
        sr,
        cr,
        sgt,
        spl,
        nr,
        tex_line,
    }
}

use PaperTable::{I, II, III};
const DD: (&str, &str) = ("dijkstra", "dwa");
const NO: (&str, &str, &str) = ("no-replan", "", "No replan");
const DIST: (&str, &str, &str) = ("distance-based", "", "Distance-based");
const STUCK: (&str, &str, &str) = ("stuck-based", "", "Stuck-based");
const TIME: (&str, &str, &str) = ("time-based", "", "Time-based");
const PAT: (&str, &str, &str) = ("time-with-patience", "", "Time w/ patience");
const DRL: (&str, &str, &str) = ("dqn", "per-q-error", "DRL replanner (ours)");
const DRL2: (&str, &str, &str) = ("dqn", "per-q-error", "DRL");

/// Every published row. Table I lines 383-391 (one line holds the 9, 16 and 25 pillar values),
/// Table II lines 428-442, Table III lines 465-467.
pub const PAPER_ROWS: &[PaperRow] = &[
    // Table I, 9 pillars.
    row(I, 9, DD, NO, [33.0, 11.0, 0.461, 0.330], None, 383),
    row(
        I,
        9,
        DD,
        DIST,
        [66.0, 13.0, 0.529, 0.572],
        Some(2202.0),
        385,
    ),
    row(
        I,
        9,
        DD,
        STUCK,
        [67.0, 12.0, 0.511, 0.619],
        Some(914.0),
        386,
    ),
    row(
        I,
        9,
        DD,
        TIME,
        [64.0, 15.0, 0.527, 0.570],
        Some(3063.0),
        387,
    ),
    row(I, 9, DD, PAT, [64.0, 15.0, 0.529, 0.570], Some(2953.0), 388),
    row(I, 9, DD, DRL, [64.0, 10.0, 0.532, 0.567], Some(1361.0), 391),
    // Table I, 16 pillars.
    row(I, 16, DD, NO, [27.0, 10.0, 0.439, 0.270], None, 383),
    row(
        I,
        16,
        DD,
        DIST,
        [62.0, 12.0, 0.509, 0.547],
        Some(2186.0),
        385,
    ),
    row(
        I,
        16,
        DD,
        STUCK,
        [64.0, 13.0, 0.493, 0.605],
        Some(739.0),
        386,
    ),
    row(
        I,
        16,
        DD,
        TIME,
        [70.0, 10.0, 0.538, 0.615],
        Some(3076.0),
        387,
    ),
    row(
        I,
        16,
        DD,
        PAT,
        [70.0, 10.0, 0.540, 0.615],
        Some(2956.0),
        388,
    ),
    row(I, 16, DD, DRL, [77.0, 4.0, 0.563, 0.668], Some(2577.0), 391),
    // Table I, 25 pillars.
    row(I, 25, DD, NO, [24.0, 4.0, 0.418, 0.240], None, 383),
    row(
        I,
        25,
        DD,
        DIST,
        [82.0, 12.0, 0.561, 0.705],
        Some(1995.0),
        385,
    ),
    row(
        I,
        25,
        DD,
        STUCK,
        [71.0, 6.0, 0.482, 0.658],
        Some(818.0),
        386,
    ),
    row(
        I,
        25,
        DD,
        TIME,
        [79.0, 12.0, 0.562, 0.688],
        Some(2671.0),
        387,
    ),
    row(
        I,
        25,
        DD,
        PAT,
        [79.0, 12.0, 0.564, 0.688],
        Some(2558.0),
        388,
    ),
    row(I, 25, DD, DRL, [87.0, 6.0, 0.600, 0.751], Some(2066.0), 391),
    // Table II (16 pillars).
    row(
        II,
        16,
        DD,
        STUCK,
        [64.0, 13.0, 0.493, 0.605],
        Some(739.0),
        428,
    ),
    row(
        II,
        16,
        DD,
        TIME,
        [70.0, 10.0, 0.538, 0.615],
        Some(3076.0),
        429,
    ),
    row(
        II,
        16,
        DD,
        DRL2,
        [77.0, 4.0, 0.563, 0.668],
        Some(2577.0),
        430,
    ),
    row(
        II,
        16,
        ("dijkstra", "mpc"),
        STUCK,
        [70.0, 10.0, 0.434, 0.483],
        Some(298.0),
        432,
    ),
    row(
        II,
        16,
        ("dijkstra", "mpc"),
        TIME,
        [75.0, 8.0, 0.487, 0.560],
        Some(2181.0),
        433,
    ),
    row(
        II,
        16,
        ("dijkstra", "mpc"),
        DRL2,
        [82.0, 8.0, 0.502, 0.601],
        Some(1582.0),
        434,
    ),
    row(
        II,
        16,
        ("prm", "dwa"),
        STUCK,
        [66.0, 10.0, 0.537, 0.617],
        Some(808.0),
        436,
    ),
    row(
        II,
        16,
        ("prm", "dwa"),
        TIME,
        [72.0, 13.0, 0.542, 0.623],
        Some(2958.0),
        437,
    ),
    row(
        II,
        16,
        ("prm", "dwa"),
        DRL2,
        [74.0, 7.0, 0.570, 0.647],
        Some(2293.0),
        438,
    ),
    row(
        II,
        16,
        ("rrt-star", "dwa"),
        STUCK,
        [65.0, 10.0, 0.473, 0.537],
        Some(661.0),
        440,
    ),
    row(
        II,
        16,
        ("rrt-star", "dwa"),
        TIME,
        [57.0, 6.0, 0.446, 0.441],
        Some(3758.0),
        441,
    ),
    row(
        II,
        16,
        ("rrt-star", "dwa"),
        DRL2,
        [58.0, 5.0, 0.445, 0.443],
        Some(2801.0),
        442,
    ),
    // Table III (Dijkstra + DWA, 16 pillars).
    row(
        III,
        16,
        DD,
        ("dqn", "no-per", "w/o PER"),
        [69.0, 12.0, 0.514, 0.595],
        Some(2396.0),
        465,
    ),
    row(
        III,
        16,
        DD,
        ("dqn", "per-td-error", "w/ PER-TDerror"),
        [69.0, 9.0, 0.541, 0.608],
        Some(2414.0),
        466,
    ),
    row(
        III,
        16,
        DD,
        ("dqn", "per-q-error", "w/ PER-Qerror (ours)"),
        [77.0, 4.0, 0.563, 0.668],
        Some(2577.0),
        467,
    ),
];

/// The published row of `table` for (pillars, global, local, strategy[, variant]); for `dqn`
/// rows of Table III pass the variant, elsewhere pass `""` (matches any).
pub fn paper_row(
    table: PaperTable,
    pillars: u32,
    global: &str,
    local: &str,
    strategy: &str,
    variant: &str,
) -> Option<&'static PaperRow> {
    PAPER_ROWS.iter().find(|r| {
        r.table == table
            && r.pillars == pillars
            && r.global == global
            && r.local == local
            && r.strategy == strategy
            && (variant.is_empty() || r.variant == variant)
    })
}

/// One metric of a comparison.
#[derive(Debug, Clone, PartialEq)]
pub struct MetricComparison {
    /// `SR [%]`, `CR [%]`, `SGT`, `SPL`, `NR / 100 ep`.
    pub metric: &'static str,
    /// The published value (`None` for the paper's "--").
    pub paper: Option<f64>,
    /// Our point estimate, in the paper's units.
    pub ours: f64,
    /// Our 95 % interval, lower bound.
    pub lo: f64,
    /// Our 95 % interval, upper bound.
    pub hi: f64,
    /// `Some(true)` when the paper's value lies in `[lo, hi]`; `None` when there is none.
    pub inside: Option<bool>,
}

/// A summary compared with a published row.
#[derive(Debug, Clone, PartialEq)]
pub struct Comparison {
    /// The published row.
    pub paper: PaperRow,
    /// Our episodes.
    pub episodes: u64,
    /// SR, CR, SGT, SPL, NR in that order.
    pub metrics: Vec<MetricComparison>,
}

/// Compares `summary` with `paper` metric by metric (units: see the module doc).
pub fn compare_with_paper(summary: &Summary, paper: &PaperRow) -> Comparison {
    let m = |metric, paper: Option<f64>, ours: Estimate| MetricComparison {
        metric,
        paper,
        ours: ours.point,
        lo: ours.lo,
        hi: ours.hi,
        inside: paper.map(|p| ours.lo <= p && p <= ours.hi),
    };
    let of = |metric| summary.estimate(metric);
    Comparison {
        paper: *paper,
        episodes: summary.episodes,
        metrics: vec![
            m("SR [%]", Some(paper.sr), of(Metric::Success)),
            m("CR [%]", Some(paper.cr), of(Metric::Collision)),
            m("SGT", Some(paper.sgt), of(Metric::Sgt)),
            m("SPL", Some(paper.spl), of(Metric::Spl)),
            // the paper's NR is per 100 episodes
            m("NR / 100 ep", paper.nr, of(Metric::Nr).scaled(100.0)),
        ],
    }
}

/// Table III variant of a strategy label (`dqn-per-td` -> `per-td-error` ...), `""` otherwise.
pub fn variant_of(label: &str) -> &'static str {
    if label.contains("per-td") {
        "per-td-error"
    } else if label.contains("uniform") || label.contains("no-per") {
        "no-per"
    } else if label.contains("per-q") {
        "per-q-error"
    } else {
        ""
    }
}

/// Our summaries beside the published rows of `table` as one Markdown table (the tables of
/// docs/results.md): a row per summary, each metric `ours [95 % interval] / paper` and whether
/// the paper's value lies inside (`in` / **out** / `-`). `relabel` maps a strategy label to the
/// strategy it is looked up as (e.g. `dqn-orig` -> `dqn`); labels starting with `dqn` are DQN
/// rows, their Table III variant read from the label.
pub fn render_comparison(
    summaries: &[Summary],
    table: PaperTable,
    relabel: &[(String, String)],
) -> String {
    let mut out = String::new();
    // Writing into a String cannot fail.
    let _ = writeln!(
        out,
        "| Map | Planners | Method | SR [%] | CR [%] | SGT | SPL | NR per 100 episodes |"
    );
    let _ = writeln!(out, "|:--|:--|:--|--:|--:|--:|--:|--:|");
    let (mut inside, mut total) = (0usize, 0usize);
    for s in summaries {
        let strategy = relabel
            .iter()
            .find(|(f, _)| *f == s.strategy)
            .map_or(s.strategy.as_str(), |(_, t)| t.as_str());
        // A rule with parameters (stuck-based:stuck_time=5) is compared with the rule's row.
        let base = if strategy.starts_with("dqn") {
            "dqn"
        } else {
            strategy.split(':').next().unwrap_or(strategy)
        };
        let pillars: u32 = s.map.parse().unwrap_or(0);
        let row = paper_row(
            table,
            pillars,
            &s.global,
            &s.local,
            base,
            variant_of(strategy),
        );
        let mut cells = Vec::new();
        match row {
            Some(p) => {
                for m in &compare_with_paper(s, p).metrics {
                    let d = match m.metric {
                        "SR [%]" | "CR [%]" => 1,
                        "SGT" | "SPL" => 3,
                        _ => 0,
                    };
                    let mark = match m.inside {
                        Some(true) => {
                            inside += 1;
                            total += 1;
                            "in"
                        }
                        Some(false) => {
                            total += 1;
                            "**out**"
                        }
                        None => "-",
                    };
                    let paper = m
                        .paper
                        .map_or_else(|| "--".to_owned(), |v| format!("{v:.d$}"));
                    cells.push(format!(
                        "{:.d$} [{:.d$}, {:.d$}] / {paper} {mark}",
                        m.ours, m.lo, m.hi
                    ));
                }
            }
            None => cells.push("(no paper row)".to_owned()),
        }
        let _ = writeln!(
            out,
            "| {} | {} + {} | {} | {} |",
            s.map,
            s.global,
            s.local,
            s.strategy,
            cells.join(" | ")
        );
    }
    let _ = writeln!(
        out,
        "\nCells: ours [95 % interval] / paper, and whether the paper's value lies inside our interval \
         ({inside} of {total} paper values inside). NR is per 100 episodes, 100 x our mean per episode, as the paper counts \
         it over its 100 trials (`replan eval` prints the total over its own episodes)."
    );
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn transcription_counts_and_spot_checks() {
        let count = |t| PAPER_ROWS.iter().filter(|r| r.table == t).count();
        assert_eq!((count(I), count(II), count(III)), (18, 12, 3));
        let r = paper_row(I, 25, "dijkstra", "dwa", "dqn", "").unwrap();
        assert_eq!(
            (r.sr, r.cr, r.sgt, r.spl, r.nr),
            (87.0, 6.0, 0.600, 0.751, Some(2066.0))
        );
        let r = paper_row(II, 16, "rrt-star", "dwa", "time-based", "").unwrap();
        assert_eq!((r.sr, r.nr, r.tex_line), (57.0, Some(3758.0), 441));
        assert_eq!(
            paper_row(III, 16, "dijkstra", "dwa", "dqn", "per-td-error")
                .unwrap()
                .cr,
            9.0
        );
        assert!(
            paper_row(I, 9, "dijkstra", "dwa", "no-replan", "")
                .unwrap()
                .nr
                .is_none()
        );
        assert!(paper_row(I, 32, "dijkstra", "dwa", "dqn", "").is_none());
    }

    #[test]
    fn duplicated_rows_agree_across_tables() {
        // Table II's Dijkstra + DWA block and Table III's Q-error row repeat Table I at 16 pillars.
        for s in ["stuck-based", "time-based", "dqn"] {
            let a = paper_row(I, 16, "dijkstra", "dwa", s, "").unwrap();
            let b = paper_row(II, 16, "dijkstra", "dwa", s, "").unwrap();
            assert_eq!(
                (a.sr, a.cr, a.sgt, a.spl, a.nr),
                (b.sr, b.cr, b.sgt, b.spl, b.nr)
            );
        }
        let q = paper_row(III, 16, "dijkstra", "dwa", "dqn", "per-q-error").unwrap();
        let a = paper_row(I, 16, "dijkstra", "dwa", "dqn", "").unwrap();
        assert_eq!(
            (a.sr, a.cr, a.sgt, a.spl, a.nr),
            (q.sr, q.cr, q.sgt, q.spl, q.nr)
        );
    }

    #[test]
    fn published_values_are_in_range() {
        for r in PAPER_ROWS {
            assert!(r.sr + r.cr <= 100.0, "{r:?}");
            // The published SGT exceeds the alpha=4 maximum of 0.25: it is the code's SGT.
            assert!(
                r.sgt > 0.25 && r.sgt <= 1.0 && r.spl > 0.0 && r.spl <= 1.0,
                "{r:?}"
            );
            assert_eq!(r.nr.is_none(), r.strategy == "no-replan");
        }
    }

    fn summary() -> Summary {
        Summary {
            map: "16".into(),
            global: "dijkstra".into(),
            local: "dwa".into(),
            strategy: "time-based".into(),
            episodes: 100,
            successes: 66,
            collisions: 12,
            timeouts: 22,
            sr: 66.0,
            sr_lo: 56.3,
            sr_hi: 74.5,
            cr: 12.0,
            cr_lo: 7.0,
            cr_hi: 19.8,
            sgt: 0.52,
            sgt_lo: 0.5,
            sgt_hi: 0.537,
            sgt_paper: 0.15,
            sgt_paper_lo: 0.14,
            sgt_paper_hi: 0.16,
            spl: 0.6,
            spl_lo: 0.55,
            spl_hi: 0.65,
            nr_total: 2900,
            nr_per_episode: 29.0,
            nr_per_episode_lo: 27.5,
            nr_per_episode_hi: 30.5,
            mean_control_steps: 310.0,
            // the rest (failed plans, any later metric) unused here
            ..Summary::default()
        }
    }

    #[test]
    fn comparison_flags_each_metric() {
        let p = paper_row(I, 16, "dijkstra", "dwa", "time-based", "").unwrap();
        let c = compare_with_paper(&summary(), p);
        let inside: Vec<Option<bool>> = c.metrics.iter().map(|m| m.inside).collect();
        // SR 70 in [56.3, 74.5]; CR 10 in [7, 19.8]; SGT 0.538 > 0.537; SPL 0.615 in; NR 3076 > 3050.
        assert_eq!(
            inside,
            [Some(true), Some(true), Some(false), Some(true), Some(false)]
        );
        assert_eq!(c.metrics[4].ours, 2900.0);
        let none = compare_with_paper(
            &summary(),
            paper_row(I, 16, "dijkstra", "dwa", "no-replan", "").unwrap(),
        );
        assert_eq!(none.metrics[4].inside, None);
    }

    #[test]
    fn comparison_table_snapshot() {
        let mut dqn = summary();
        dqn.strategy = "dqn-orig".into();
        let other = Summary {
            map: "office".into(),
            ..summary()
        };
        let relabel = [("dqn-orig".to_owned(), "dqn".to_owned())];
        let s = render_comparison(&[summary(), dqn, other], I, &relabel);
        let expected = "\
| Map | Planners | Method | SR [%] | CR [%] | SGT | SPL | NR per 100 episodes |
|:--|:--|:--|--:|--:|--:|--:|--:|
| 16 | dijkstra + dwa | time-based | 66.0 [56.3, 74.5] / 70.0 in | 12.0 [7.0, 19.8] / 10.0 in | 0.520 [0.500, 0.537] / 0.538 **out** | 0.600 [0.550, 0.650] / 0.615 in | 2900 [2750, 3050] / 3076 **out** |
| 16 | dijkstra + dwa | dqn-orig | 66.0 [56.3, 74.5] / 77.0 **out** | 12.0 [7.0, 19.8] / 4.0 **out** | 0.520 [0.500, 0.537] / 0.563 **out** | 0.600 [0.550, 0.650] / 0.668 **out** | 2900 [2750, 3050] / 2577 **out** |
| office | dijkstra + dwa | time-based | (no paper row) |

Cells: ours [95 % interval] / paper, and whether the paper's value lies inside our interval (3 of 10 paper values inside). NR is per 100 episodes, 100 x our mean per episode, as the paper counts it over its 100 trials (`replan eval` prints the total over its own episodes).
";
        assert_eq!(s, expected);
        assert_eq!(variant_of("dqn-per-td-t3"), "per-td-error");
        assert_eq!(variant_of("dqn"), "");
    }
}
