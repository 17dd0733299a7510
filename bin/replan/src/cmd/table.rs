//! `replan table`: merge the job results of a sweep folder (from any number of shards), or read
//! one results folder of `replan eval`, and print the paper's table, optionally with the paired
//! difference of two strategies and the replanning metrics. The rows of a DQN trained with several
//! seeds are aggregated into one row per cell unless `--per-seed` is given.

use std::path::PathBuf;

use anyhow::Result;
use clap::Args;
use replan_eval::replan_metrics::{REPLANNING_FILE, read_replanning_csv, replanning_table};
use replan_eval::{
    EPISODES_FILE, EpisodeRecord, PairSide, SeedGroup, SummaryConfig, Table, TableFormat,
    aggregate_seeds, paired_seed_rows, read_episodes_csv, render_paired, summarise_with,
};
use replan_run::experiment::JobKind;
use replan_run::sweep::{EXPERIMENT_COPY_FILE, SweepDir, merge};

use crate::failure::bad_input;
use crate::output::print_text;

#[derive(Debug, Args)]
pub struct TableArgs {
    /// The sweep folder (`--out` of `replan sweep`, with the job folders of every shard in it),
    /// or a results folder of `replan eval` (its episodes.csv).
    pub dir: PathBuf,
    /// Output format: md (default), tex, csv, or json (one object per row with every summary
    /// field and the seed spread; not with --paired or --replan-metrics).
    #[arg(long, default_value = "md")]
    pub format: String,
    /// Add the paired difference A - B of two strategies over their common seeds, per block.
    /// A DQN trained with several seeds is named by its label without `-t<seed>`: the episodes
    /// are paired within each training seed, and SR and CR add a sign test over seeds.
    #[arg(long, value_name = "A,B")]
    pub paired: Option<String>,
    /// One row per training seed (`dqn-t0`, `dqn-t1`, ...) instead of one row over the seeds of
    /// a DQN trained with `train = { seeds = [...] }`; `--paired` then takes those labels.
    #[arg(long)]
    pub per_seed: bool,
    /// Also print the replanning metrics of an eval folder run with --replan-metrics
    /// (replanning.csv; docs/metrics.md).
    #[arg(long)]
    pub replan_metrics: bool,
}

/// What `replan table` prints.
#[derive(Debug, Clone, Copy)]
enum Output {
    Table(TableFormat),
    Json,
}

/// The rows of one folder: its records, per-seed labels in row order and the seed groups.
struct Rows {
    records: Vec<EpisodeRecord>,
    labels: Vec<String>,
    groups: Vec<SeedGroup>,
}

/// The records of `dir` in strategy order: an eval folder's episodes.csv (rows in order of first
/// appearance, no seed groups), else the merged jobs of a sweep folder (warning about unfinished
/// jobs).
#[allow(clippy::print_stderr)] // a warning beside the table on stdout
fn records_of(dir: &std::path::Path) -> Result<Rows> {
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
        return Ok(Rows {
            records,
            labels,
            groups: Vec::new(),
        });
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
    Ok(Rows {
        records: merged.records,
        labels: merged.strategy_order,
        groups: merged.seed_groups,
    })
}

pub fn run(a: TableArgs) -> Result<()> {
    let output = match a.format.as_str() {
        "md" => Output::Table(TableFormat::Markdown),
        "tex" => Output::Table(TableFormat::Latex),
        "csv" => Output::Table(TableFormat::Csv),
        "json" => Output::Json,
        other => {
            return Err(bad_input(format!(
                "--format {other}: expected md, tex, csv or json"
            )));
        }
    };
    if matches!(output, Output::Json) && (a.paired.is_some() || a.replan_metrics) {
        return Err(bad_input(
            "--format json: prints the results rows only; drop --paired and --replan-metrics, or use md, tex or csv",
        ));
    }
    let Rows {
        records,
        labels,
        groups,
    } = records_of(&a.dir)?;
    let groups = if a.per_seed { Vec::new() } else { groups };
    let paired = match &a.paired {
        Some(p) => Some(parse_pair(p, &labels, &groups)?),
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
    let rows = aggregate_seeds(&records, &summaries, &groups, &options.bootstrap);
    let table = Table::with_spreads(&rows.summaries, &rows.spreads);
    let format = match output {
        Output::Json => return print_text(&table.to_json()),
        Output::Table(f) => f,
    };
    let mut text = table.to_string_in(format);
    if let Some((x, y)) = paired {
        let rows = paired_seed_rows(
            &records,
            &summaries,
            side(&groups, &x),
            side(&groups, &y),
            &options.bootstrap,
        )
        .map_err(|e| bad_input(format!("--paired {x},{y}: {e}")))?;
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

/// A `--paired` label: a seed group by its base label, else a plain row.
fn side<'a>(groups: &'a [SeedGroup], label: &'a str) -> PairSide<'a> {
    groups
        .iter()
        .find(|g| g.base == label)
        .map_or(PairSide::Label(label), PairSide::Seeds)
}

/// The labels `--paired` accepts: the rows as shown, i.e. a seed group's base label in place of
/// its per-seed labels.
fn shown_labels(labels: &[String], groups: &[SeedGroup]) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for l in labels {
        let shown = groups
            .iter()
            .find(|g| g.members.iter().any(|(_, m)| m == l))
            .map_or(l, |g| &g.base);
        if !out.contains(shown) {
            out.push(shown.clone());
        }
    }
    out
}

fn parse_pair(p: &str, labels: &[String], groups: &[SeedGroup]) -> Result<(String, String)> {
    let (x, y) = p
        .split_once(',')
        .map(|(x, y)| (x.trim().to_owned(), y.trim().to_owned()))
        .ok_or_else(|| bad_input(format!("--paired {p}: expected A,B (two strategy labels)")))?;
    let shown = shown_labels(labels, groups);
    for s in [&x, &y] {
        if let Some(g) = groups
            .iter()
            .find(|g| g.members.iter().any(|(_, m)| m == s))
        {
            return Err(bad_input(format!(
                "--paired {p}: {s:?} is one training seed of {:?}; pass {:?} (paired within each seed) or add --per-seed",
                g.base, g.base
            )));
        }
        if !shown.contains(s) {
            return Err(bad_input(format!(
                "--paired {p}: no strategy {s:?} in this folder (expected one of {})",
                shown.join(", ")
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
