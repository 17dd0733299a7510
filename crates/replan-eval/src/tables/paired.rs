//! The paired-difference table of two strategies: per (map, planner pair) block, the mean
//! difference A - B of every [`Metric`] over their common seeds with a paired bootstrap interval,
//! rendered after the results table (`replan table --paired A,B`), with exact McNemar p-values for
//! SR and CR on the same pairs.
//!
//! With training seeds (`seed_paired.rs`: A or B, or both, trained with several seeds), the
//! episodes are paired within each training seed and the difference is the mean over seeds of the
//! per-seed mean differences with the two-stage bootstrap interval (seeds, then pairs). SR and CR
//! then carry two tests that answer different questions. The exact McNemar test pooled over the
//! pairs of all seeds conditions on the trained models: it counts only episode variance, so it
//! asks "do these particular models differ?". The exact sign test over training seeds (seeds
//! where A's per-seed difference is positive against negative, ties dropped; the same binomial
//! test) and the two-stage interval also count the variance between training runs, so they ask
//! "does the training recipe differ?"; with few seeds the sign test cannot be small (three seeds:
//! p >= 0.25).

use std::fmt::Write as _;

use super::table::TableFormat;
use crate::episode::EpisodeRecord;
use crate::metrics::{GroupKey, Metric, Summary, paired_metric_difference};
use crate::stats::{BootstrapConfig, PairedDifference};
use crate::stats::{McNemar, SignTest, mcnemar, paired_outcomes};

/// The paired differences of one block (map, planner pair), one per [`Metric::ALL`], scaled to
/// the shown unit.
#[derive(Debug, Clone, PartialEq)]
pub struct PairedRow {
    /// The block (its `strategy` is empty).
    pub key: GroupKey,
    /// One difference per metric of [`Metric::ALL`].
    pub diffs: Vec<PairedDifference>,
    /// Exact McNemar test of success (A, B) on the same pairs.
    pub sr_test: McNemar,
    /// Exact McNemar test of the collision flag (A, B) on the same pairs.
    pub cr_test: McNemar,
    /// Training seeds paired, when a side has several (`None`: no training seeds).
    pub seeds: Option<usize>,
    /// With training seeds: sign test over seeds of the per-seed SR differences.
    pub sr_sign: Option<SignTest>,
    /// With training seeds: sign test over seeds of the per-seed CR differences.
    pub cr_sign: Option<SignTest>,
}

/// The McNemar test of `metric` (a 0/1 per-episode value) of `a` against `b` on common seeds.
fn test_of(records: &[EpisodeRecord], a: &GroupKey, b: &GroupKey, metric: Metric) -> McNemar {
    let of = |k: &GroupKey| -> Vec<(u64, bool)> {
        records
            .iter()
            .filter(|r| GroupKey::of(r) == *k)
            .map(|r| (r.seed, metric.value(r) > 0.5))
            .collect()
    };
    mcnemar(&paired_outcomes(&of(a), &of(b)))
}

/// The (map, planner pair) blocks of `summaries` in their order (keys with an empty strategy).
pub(crate) fn blocks_of(summaries: &[Summary]) -> Vec<GroupKey> {
    let mut blocks: Vec<GroupKey> = Vec::new();
    for s in summaries {
        let k = GroupKey {
            strategy: String::new(),
            ..s.key()
        };
        if !blocks.contains(&k) {
            blocks.push(k);
        }
    }
    blocks
}

/// The paired rows of strategies `a` and `b` in every block of `summaries` where both have
/// common seeds (blocks in the summaries' order).
pub fn paired_rows(
    records: &[EpisodeRecord],
    summaries: &[Summary],
    a: &str,
    b: &str,
    cfg: &BootstrapConfig,
) -> Vec<PairedRow> {
    let blocks = blocks_of(summaries);
    let mut rows = Vec::new();
    for block in blocks {
        let key = |s: &str| GroupKey {
            strategy: s.to_owned(),
            ..block.clone()
        };
        let (ka, kb) = (key(a), key(b));
        let diffs: Option<Vec<PairedDifference>> = Metric::ALL
            .iter()
            .map(|&m| {
                let scale = m.display().scale;
                paired_metric_difference(records, &ka, &kb, m, cfg).map(|d| PairedDifference {
                    mean: d.mean * scale,
                    lo: d.lo * scale,
                    hi: d.hi * scale,
                    ..d
                })
            })
            .collect();
        if let Some(diffs) = diffs {
            rows.push(PairedRow {
                sr_test: test_of(records, &ka, &kb, Metric::Success),
                cr_test: test_of(records, &ka, &kb, Metric::Collision),
                key: block,
                diffs,
                seeds: None,
                sr_sign: None,
                cr_sign: None,
            });
        }
    }
    rows
}

fn cell(d: &PairedDifference, decimals: usize) -> String {
    // `+ 0.0` turns -0.0 into 0.0, so a zero difference always prints as "+0.0".
    let (m, lo, hi) = (d.mean + 0.0, d.lo + 0.0, d.hi + 0.0);
    format!("{m:+.decimals$} [{lo:+.decimals$}, {hi:+.decimals$}]")
}

/// A p-value with three significant digits, small ones in exponent form.
fn p_cell(t: &McNemar) -> String {
    if t.p_value >= 0.001 {
        format!("{:.3}", t.p_value)
    } else {
        format!("{:.1e}", t.p_value)
    }
}

fn cells(r: &PairedRow) -> Vec<String> {
    let mut v: Vec<String> = r
        .diffs
        .iter()
        .zip(Metric::ALL)
        .map(|(d, m)| cell(d, m.display().decimals))
        .collect();
    v.push(p_cell(&r.sr_test));
    v.push(p_cell(&r.cr_test));
    for t in [r.sr_sign, r.cr_sign].into_iter().flatten() {
        v.push(sign_cell(&t));
    }
    v
}

/// `A>B/A<B (p)` of a sign test over training seeds.
fn sign_cell(t: &SignTest) -> String {
    let p = McNemar {
        pairs: t.seeds,
        a_only: t.a_higher,
        b_only: t.b_higher,
        p_value: t.p_value,
    };
    format!("{}/{} ({})", t.a_higher, t.b_higher, p_cell(&p))
}

/// The leading count cells: `Pairs`, or `Seeds` and `Pairs` with training seeds.
fn counts(r: &PairedRow) -> String {
    match r.seeds {
        Some(n) => format!("{n} | {}", r.diffs[0].pairs),
        None => r.diffs[0].pairs.to_string(),
    }
}

/// Appends the paired table of `a` - `b` to `out` in `format`. Rows with training seeds add the
/// columns `Seeds` and, for SR and CR, the sign test over seeds.
pub fn render_paired(out: &mut String, format: TableFormat, a: &str, b: &str, rows: &[PairedRow]) {
    let seeded = rows.iter().any(|r| r.seeds.is_some());
    match format {
        TableFormat::Markdown => paired_markdown(out, a, b, rows, seeded),
        TableFormat::Latex => paired_latex(out, a, b, rows, seeded),
        TableFormat::Csv => paired_csv(out, a, b, rows),
    }
}

/// The Markdown paired table. Writing into a String cannot fail.
fn paired_markdown(out: &mut String, a: &str, b: &str, rows: &[PairedRow], seeded: bool) {
    if seeded {
        let _ = writeln!(
            out,
            "\n### Paired difference {a} − {b} over training seeds (pairs within each training seed on the same episode seeds; mean of the per-seed means [95 % two-stage bootstrap interval]; for SR and CR exact McNemar p pooled over all pairs and a sign test over seeds)\n"
        );
    } else {
        let _ = writeln!(
            out,
            "\n### Paired difference {a} − {b} (same seeds; mean [95 % bootstrap interval]; exact McNemar p for SR and CR)\n"
        );
    }
    let mut heads: Vec<&str> = Metric::ALL.iter().map(|m| m.display().md).collect();
    heads.extend(["SR p", "CR p"]);
    if seeded {
        heads.extend(["SR seeds A>B/A<B (p)", "CR seeds A>B/A<B (p)"]);
    }
    let (count_head, count_align) = if seeded {
        ("Seeds | Pairs", "---:|---:|")
    } else {
        ("Pairs", "---:|")
    };
    let _ = writeln!(
        out,
        "| Map | Planners | {count_head} | {} |",
        heads.join(" | ")
    );
    let _ = writeln!(out, "|---|---|{count_align}{}", "---:|".repeat(heads.len()));
    for r in rows {
        let _ = writeln!(
            out,
            "| {} | {} + {} | {} | {} |",
            r.key.map,
            r.key.global,
            r.key.local,
            counts(r),
            cells(r).join(" | ")
        );
    }
}

/// The LaTeX paired table. Writing into a String cannot fail.
fn paired_latex(out: &mut String, a: &str, b: &str, rows: &[PairedRow], seeded: bool) {
    if seeded {
        let _ = writeln!(
            out,
            "\n% Paired difference {a} - {b} over training seeds (pairs within each seed): mean of the per-seed means [95 % two-stage bootstrap interval]; SR and CR: exact McNemar p pooled over all pairs, sign test over seeds"
        );
    } else {
        let _ = writeln!(
            out,
            "\n% Paired difference {a} - {b} over common seeds: mean [95 % bootstrap interval]; exact McNemar p for SR and CR"
        );
    }
    let extra = if seeded { 2 } else { 0 };
    let _ = writeln!(
        out,
        "\\begin{{tabular}}{{lllr{}{}}}",
        if seeded { "r" } else { "" },
        "c".repeat(Metric::ALL.len() + 2 + extra)
    );
    let _ = writeln!(out, "\\toprule");
    let mut heads: Vec<&str> = Metric::ALL.iter().map(|m| m.display().tex).collect();
    heads.extend(["SR $p$", "CR $p$"]);
    if seeded {
        heads.extend(["SR seeds $A>B$/$A<B$ ($p$)", "CR seeds $A>B$/$A<B$ ($p$)"]);
    }
    let _ = writeln!(
        out,
        "Map & Global & Local & {} & {} \\\\",
        if seeded { "Seeds & Pairs" } else { "Pairs" },
        heads.join(" & ")
    );
    let _ = writeln!(out, "\\midrule");
    for r in rows {
        let _ = writeln!(
            out,
            "{} & {} & {} & {} & {} \\\\",
            tex_escape(&r.key.map),
            tex_escape(&r.key.global),
            tex_escape(&r.key.local),
            counts(r).replace(" | ", " & "),
            cells(r).join(" & ")
        );
    }
    let _ = writeln!(out, "\\bottomrule\n\\end{{tabular}}");
}

/// The CSV paired tables: the differences, then the tests. Writing into a String cannot fail.
fn paired_csv(out: &mut String, a: &str, b: &str, rows: &[PairedRow]) {
    let _ = writeln!(out, "\nmap,global,local,a,b,pairs,metric,mean,lo,hi");
    for r in rows {
        for (d, m) in r.diffs.iter().zip(Metric::ALL) {
            let _ = writeln!(
                out,
                "{},{},{},{a},{b},{},{},{:.6},{:.6},{:.6}",
                r.key.map,
                r.key.global,
                r.key.local,
                d.pairs,
                m.name(),
                d.mean,
                d.lo,
                d.hi
            );
        }
    }
    let _ = writeln!(
        out,
        "\nmap,global,local,a,b,pairs,test,a_only,b_only,p_value"
    );
    for r in rows {
        for (name, t) in [("sr_mcnemar", &r.sr_test), ("cr_mcnemar", &r.cr_test)] {
            let _ = writeln!(
                out,
                "{},{},{},{a},{b},{},{name},{},{},{:.6e}",
                r.key.map, r.key.global, r.key.local, t.pairs, t.a_only, t.b_only, t.p_value
            );
        }
        // the sign tests over seeds: pairs = seeds, a_only / b_only = seeds A > B / A < B
        for (name, t) in [("sr_sign_seeds", r.sr_sign), ("cr_sign_seeds", r.cr_sign)] {
            if let Some(t) = t {
                let _ = writeln!(
                    out,
                    "{},{},{},{a},{b},{},{name},{},{},{:.6e}",
                    r.key.map,
                    r.key.global,
                    r.key.local,
                    t.seeds,
                    t.a_higher,
                    t.b_higher,
                    t.p_value
                );
            }
        }
    }
}

fn tex_escape(s: &str) -> String {
    s.replace('_', r"\_")
        .replace('%', r"\%")
        .replace('&', r"\&")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::episode::record::tests::raw;
    use crate::episode::{EpisodeRecord, RawEpisode};
    use crate::metrics::summarise;

    #[test]
    fn a_strategy_against_itself_differs_by_zero_and_rows_need_common_seeds() {
        let mut records = Vec::new();
        for seed in 0..4 {
            records.push(EpisodeRecord::from_outcome(raw("a", seed)));
            records.push(EpisodeRecord::from_outcome(RawEpisode {
                nr: 5,
                ..raw("b", seed)
            }));
        }
        records.push(EpisodeRecord::from_outcome(RawEpisode {
            map: "9".into(),
            ..raw("a", 0)
        }));
        let summaries = summarise(&records);
        let rows = paired_rows(&records, &summaries, "a", "b", &BootstrapConfig::default());
        assert_eq!(rows.len(), 1, "map 9 has no b");
        assert_eq!(rows[0].diffs.len(), Metric::ALL.len());
        assert_eq!(rows[0].diffs[0].pairs, 4);
        assert_eq!(rows[0].diffs[5].mean, 3.0 - 5.0);
        let mut md = String::new();
        render_paired(&mut md, TableFormat::Markdown, "a", "b", &rows);
        assert!(
            md.contains("| 16 | dijkstra + dwa | 4 | +0.0 [+0.0, +0.0] |"),
            "{md}"
        );
        assert!(
            md.contains("-2.00 [-2.00, -2.00] | 1.000 | 1.000 |"),
            "{md}"
        );
        assert_eq!((rows[0].sr_test.pairs, rows[0].sr_test.p_value), (4, 1.0));
        let mut csv = String::new();
        render_paired(&mut csv, TableFormat::Csv, "a", "b", &rows);
        assert!(
            csv.contains("16,dijkstra,dwa,a,b,4,sgt_paper,0.000000"),
            "{csv}"
        );
        assert!(
            csv.contains("16,dijkstra,dwa,a,b,4,sr_mcnemar,0,0,1.000000e0"),
            "{csv}"
        );
    }

    #[test]
    fn mcnemar_counts_the_discordant_seeds() {
        // Seeds 0..10: a succeeds on all; b fails (times out) on seeds 0..6 and also collides
        // on 0 and 1, so SR: a_only = 6, b_only = 0, p = 2 / 2^6; CR: b_only = 2, p = 0.5.
        let mut records = Vec::new();
        for seed in 0..10 {
            records.push(EpisodeRecord::from_outcome(raw("a", seed)));
            records.push(EpisodeRecord::from_outcome(RawEpisode {
                reached_goal: seed >= 6,
                collided: seed < 2,
                ..raw("b", seed)
            }));
        }
        let summaries = summarise(&records);
        let rows = paired_rows(&records, &summaries, "a", "b", &BootstrapConfig::default());
        let (sr, cr) = (rows[0].sr_test, rows[0].cr_test);
        assert_eq!((sr.pairs, sr.a_only, sr.b_only), (10, 6, 0));
        assert!((sr.p_value - 2.0 / 64.0).abs() < 1e-15);
        assert_eq!((cr.a_only, cr.b_only), (0, 2));
        assert!((cr.p_value - 0.5).abs() < 1e-15);
        let mut md = String::new();
        render_paired(&mut md, TableFormat::Markdown, "a", "b", &rows);
        assert!(md.contains("| 0.031 | 0.500 |"), "{md}");
    }
}
