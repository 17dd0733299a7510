//! `replan table`: merge the job results of a sweep folder (from any number of shards) and print
//! the paper's table, optionally with the paired difference of two strategies.

use std::path::PathBuf;

use anyhow::Result;
use clap::Args;
use replan_eval::experiment::JobKind;
use replan_eval::sweep::{SweepDir, merge};
use replan_eval::{SummaryConfig, Table, TableFormat, paired_rows, render_paired, summarise_with};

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
    let options = SummaryConfig {
        strategy_order: labels,
        ..SummaryConfig::default()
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
