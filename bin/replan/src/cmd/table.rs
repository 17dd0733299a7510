//! `replan table`: merge the job results of a sweep folder (from any number of shards), or read
//! one results folder of `replan eval`, and print the paper's table, optionally with the paired
//! difference of two strategies and the replanning metrics.

use std::path::PathBuf;

use anyhow::Result;
use clap::Args;
use replan_eval::experiment::JobKind;
use replan_eval::replan_metrics::{REPLANNING_FILE, read_replanning_csv, replanning_table};
use replan_eval::sweep::{EXPERIMENT_COPY_FILE, SweepDir, merge};
use replan_eval::{
    EPISODES_FILE, EpisodeRecord, SummaryConfig, Table, TableFormat, paired_rows,
    read_episodes_csv, render_paired, summarise_with,
};

use crate::failure::bad_input;
use crate::output::print_text;

#[derive(Debug, Args)]
pub struct TableArgs {
    /// The sweep folder (`--out` of `replan sweep`, with the job folders of every shard in it),
    /// or a results folder of `replan eval` (its episodes.csv).
    pub dir: PathBuf,
    /// Output format: md (default), tex or csv.
    #[arg(long, default_value = "md")]
    pub format: String,
    /// Add the paired difference A - B of two strategies over their common seeds, per block.
    #[arg(long, value_name = "A,B")]
    pub paired: Option<String>,
    /// Also print the replanning metrics of an eval folder run with --replan-metrics
    /// (replanning.csv; docs/metrics.md).
    #[arg(long)]
    pub replan_metrics: bool,
}

/// The records of `dir` in strategy order: an eval folder's episodes.csv (rows in order of first
/// appearance), else the merged jobs of a sweep folder (warning about unfinished jobs).
#[allow(clippy::print_stderr)] // a warning beside the table on stdout
fn records_of(dir: &std::path::Path) -> Result<(Vec<EpisodeRecord>, Vec<String>)> {
    let episodes = dir.join(EPISODES_FILE);
    if !dir.join(EXPERIMENT_COPY_FILE).exists() && episodes.is_file() {
        let records = read_episodes_csv(&episodes).map_err(bad_input)?;
        let mut labels: Vec<String> = Vec::new();
        for r in &records {
            if !labels.contains(&r.strategy) {
                labels.push(r.strategy.clone());
            }
        }
        if records.is_empty() {
            return Err(bad_input(format!("{}: no episodes", episodes.display())));
        }
        return Ok((records, labels));
    }
    let (sweep, exp) = SweepDir::open(dir).map_err(bad_input)?;
    let merged = merge(&sweep, &exp).map_err(bad_input)?;
    if merged.records.is_empty() {
        return Err(bad_input(format!(
            "{}: no finished evaluation job yet ({} missing)",
            dir.display(),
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
    Ok((merged.records, merged.strategy_order))
}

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
    let (records, labels) = records_of(&a.dir)?;
    let paired = match &a.paired {
        Some(p) => Some(parse_pair(p, &labels)?),
        None => None,
    };
    let replanning = if a.replan_metrics {
        let file = a.dir.join(REPLANNING_FILE);
        if !file.is_file() {
            return Err(bad_input(format!(
                "--replan-metrics: {} not found (run replan eval with --replan-metrics)",
                file.display()
            )));
        }
        Some(read_replanning_csv(&file).map_err(bad_input)?)
    } else {
        None
    };
    let options = SummaryConfig {
        strategy_order: labels,
        ..SummaryConfig::default()
    };
    let summaries = summarise_with(&records, &options);
    let mut text = Table::new(&summaries).to_string_in(format);
    if let Some((x, y)) = paired {
        let rows = paired_rows(&records, &summaries, &x, &y, &options.bootstrap);
        if rows.is_empty() {
            return Err(bad_input(format!(
                "--paired {x},{y}: the two strategies share no block with common seeds"
            )));
        }
        render_paired(&mut text, format, &x, &y, &rows);
    }
    if let Some(rows) = replanning {
        text.push('\n');
        text.push_str(&replanning_table(&rows));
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
                "--paired {p}: no strategy {s:?} in this folder (expected one of {})",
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
