//! `replan table`: merge the job results of a sweep folder (from any number of shards) and print
//! the paper's table, optionally with the paired difference of two strategies.

use std::fmt::Write as _;
use std::path::PathBuf;

use anyhow::Result;
use clap::Args;
use replan_eval::experiment::JobKind;
use replan_eval::sweep::{SweepDir, merge};
use replan_eval::{
    BootstrapConfig, EpisodeRecord, GroupKey, Metric, PairedDifference, SummaryOptions, Table,
    TableFormat, paired_metric_difference, summarise_with,
};

use crate::failure::bad_input;
use crate::output::print_text;

#[derive(Debug, Args)]
pub struct TableArgs {
    /// The sweep folder (`--out` of `replan sweep`), with the job folders of every shard in it.
    pub dir: PathBuf,
    /// Output format: md (default), tex or csv.
    #[arg(long, default_value = "md")]
    pub format: String,
    /// Add the paired difference A - B of two strategies over their common seeds, per block.
    #[arg(long, value_name = "A,B")]
    pub paired: Option<String>,
}

#[allow(clippy::print_stderr)] // a warning beside the table on stdout
pub fn run(a: TableArgs) -> Result<()> {
    let format = match a.format.as_str() {
        "md" => TableFormat::Markdown,
        "tex" => TableFormat::Latex,
        "csv" => TableFormat::Csv,
        other => {
            return Err(bad_input(format!(
                "--format {other}: expected md, tex or csv"
            )));
        }
    };
    let (dir, exp) = SweepDir::open(&a.dir).map_err(bad_input)?;
    let merged = merge(&dir, &exp).map_err(bad_input)?;
    let labels = merged.strategy_order.clone();
    let paired = match &a.paired {
        Some(p) => Some(parse_pair(p, &labels)?),
        None => None,
    };
    if merged.records.is_empty() {
        return Err(bad_input(format!(
            "{}: no finished evaluation job yet ({} missing)",
            a.dir.display(),
            merged.missing.len()
        )));
    }
    if !merged.missing.is_empty() {
        eprintln!(
            "replan: warning: {} of {} evaluation jobs not done yet (first: {}); the table shows the rest",
            merged.missing.len(),
            exp.jobs()
                .iter()
                .filter(|j| matches!(j.kind, JobKind::Eval(_)))
                .count(),
            merged.missing[0]
        );
    }
    let options = SummaryOptions {
        strategy_order: labels,
        ..SummaryOptions::default()
    };
    let summaries = summarise_with(&merged.records, &options);
    let mut text = Table::new(&summaries).to_string_in(format);
    if let Some((x, y)) = paired {
        let rows = paired_rows(&merged.records, &summaries, &x, &y, &options.bootstrap);
        if rows.is_empty() {
            return Err(bad_input(format!(
                "--paired {x},{y}: the two strategies share no block with common seeds"
            )));
        }
        render_paired(&mut text, format, &x, &y, &rows);
    }
    print_text(&text)
}

fn parse_pair(p: &str, labels: &[String]) -> Result<(String, String)> {
    let (x, y) = p
        .split_once(',')
        .map(|(x, y)| (x.trim().to_owned(), y.trim().to_owned()))
        .ok_or_else(|| bad_input(format!("--paired {p}: expected A,B (two strategy labels)")))?;
    for s in [&x, &y] {
        if !labels.contains(s) {
            return Err(bad_input(format!(
                "--paired {p}: no strategy {s:?} in this sweep (expected one of {})",
                labels.join(", ")
            )));
        }
    }
    if x == y {
        return Err(bad_input(format!(
            "--paired {p}: expected two different strategies"
        )));
    }
    Ok((x, y))
}

/// The paired differences of one block (map, planner pair).
struct PairedRow {
    key: GroupKey,
    /// SR, CR (percentage points), SGT, SGT(paper), SPL, NR per episode.
    diffs: Vec<PairedDifference>,
}

const PAIRED_METRICS: [(Metric, &str, &str, f64, usize); 6] = [
    (Metric::Success, "ΔSR [pp]", r"$\Delta$SR [pp]", 100.0, 1),
    (Metric::Collision, "ΔCR [pp]", r"$\Delta$CR [pp]", 100.0, 1),
    (Metric::Sgt, "ΔSGT", r"$\Delta$SGT", 1.0, 3),
    (
        Metric::SgtPaper,
        "ΔSGT α=4,β=8",
        r"$\Delta$SGT$_{\alpha=4,\beta=8}$",
        1.0,
        3,
    ),
    (Metric::Spl, "ΔSPL", r"$\Delta$SPL", 1.0, 3),
    (Metric::Nr, "ΔNR per episode", r"$\Delta$NR/episode", 1.0, 2),
];

fn paired_rows(
    records: &[EpisodeRecord],
    summaries: &[replan_eval::Summary],
    x: &str,
    y: &str,
    cfg: &BootstrapConfig,
) -> Vec<PairedRow> {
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
    let mut rows = Vec::new();
    for block in blocks {
        let a = GroupKey {
            strategy: x.to_owned(),
            ..block.clone()
        };
        let b = GroupKey {
            strategy: y.to_owned(),
            ..block.clone()
        };
        let diffs: Option<Vec<PairedDifference>> = PAIRED_METRICS
            .iter()
            .map(|(m, _, _, scale, _)| {
                paired_metric_difference(records, &a, &b, *m, cfg).map(|d| PairedDifference {
                    mean: d.mean * scale,
                    lo: d.lo * scale,
                    hi: d.hi * scale,
                    ..d
                })
            })
            .collect();
        if let Some(diffs) = diffs {
            rows.push(PairedRow { key: block, diffs });
        }
    }
    rows
}

fn cell(d: &PairedDifference, decimals: usize) -> String {
    // `+ 0.0` turns -0.0 into 0.0, so a zero difference always prints as "+0.0".
    let (m, lo, hi) = (d.mean + 0.0, d.lo + 0.0, d.hi + 0.0);
    format!("{m:+.decimals$} [{lo:+.decimals$}, {hi:+.decimals$}]")
}

fn render_paired(out: &mut String, format: TableFormat, x: &str, y: &str, rows: &[PairedRow]) {
    // Writing into a String cannot fail.
    match format {
        TableFormat::Markdown => {
            let _ = writeln!(
                out,
                "\n### Paired difference {x} − {y} (same seeds; mean [95 % bootstrap interval])\n"
            );
            let heads: Vec<&str> = PAIRED_METRICS.iter().map(|m| m.1).collect();
            let _ = writeln!(out, "| Map | Planners | Pairs | {} |", heads.join(" | "));
            let _ = writeln!(out, "|---|---|---:|{}", "---:|".repeat(heads.len()));
            for r in rows {
                let cells: Vec<String> = r
                    .diffs
                    .iter()
                    .zip(PAIRED_METRICS)
                    .map(|(d, m)| cell(d, m.4))
                    .collect();
                let _ = writeln!(
                    out,
                    "| {} | {} + {} | {} | {} |",
                    r.key.map,
                    r.key.global,
                    r.key.local,
                    r.diffs[0].pairs,
                    cells.join(" | ")
                );
            }
        }
        TableFormat::Latex => {
            let _ = writeln!(
                out,
                "\n% Paired difference {x} - {y} over common seeds: mean [95 % bootstrap interval]"
            );
            let _ = writeln!(
                out,
                "\\begin{{tabular}}{{lllr{}}}",
                "c".repeat(PAIRED_METRICS.len())
            );
            let _ = writeln!(out, "\\toprule");
            let heads: Vec<&str> = PAIRED_METRICS.iter().map(|m| m.2).collect();
            let _ = writeln!(
                out,
                "Map & Global & Local & Pairs & {} \\\\",
                heads.join(" & ")
            );
            let _ = writeln!(out, "\\midrule");
            for r in rows {
                let cells: Vec<String> = r
                    .diffs
                    .iter()
                    .zip(PAIRED_METRICS)
                    .map(|(d, m)| cell(d, m.4))
                    .collect();
                let _ = writeln!(
                    out,
                    "{} & {} & {} & {} & {} \\\\",
                    tex_escape(&r.key.map),
                    tex_escape(&r.key.global),
                    tex_escape(&r.key.local),
                    r.diffs[0].pairs,
                    cells.join(" & ")
                );
            }
            let _ = writeln!(out, "\\bottomrule\n\\end{{tabular}}");
        }
        TableFormat::Csv => {
            let _ = writeln!(out, "\nmap,global,local,a,b,pairs,metric,mean,lo,hi");
            for r in rows {
                for (d, m) in r.diffs.iter().zip(PAIRED_METRICS) {
                    let key = serde_json::to_value(m.0).ok();
                    let name = key.as_ref().and_then(|v| v.as_str()).unwrap_or("?");
                    let _ = writeln!(
                        out,
                        "{},{},{},{x},{y},{},{name},{:.6},{:.6},{:.6}",
                        r.key.map, r.key.global, r.key.local, d.pairs, d.mean, d.lo, d.hi
                    );
                }
            }
        }
    }
}

fn tex_escape(s: &str) -> String {
    s.replace('_', r"\_")
        .replace('%', r"\%")
        .replace('&', r"\&")
}
