//! `replan table` as a job: merge the job results of a sweep folder (from any number of shards),
//! or read one results folder of `replan eval`, and render the paper's table, optionally with the
//! paired difference of two strategies and the replanning metrics. The rows of a DQN trained with
//! several seeds are aggregated into one row per cell unless `per_seed` is set.

use std::path::{Path, PathBuf};

use replan_eval::replan_metrics::{REPLANNING_FILE, read_replanning_csv, replanning_table};
use replan_eval::{
    EPISODES_FILE, EpisodeRecord, PairSide, SeedGroup, SummaryConfig, Table, TableFormat,
    aggregate_seeds, paired_seed_rows, read_episodes_csv, render_paired, summarise_with,
};
use replan_pomdp::SettingError;

use crate::experiment::JobKind;
use crate::headroom_table::{headroom_rows, render_headroom};
use crate::job::JobError;
use crate::sweep::{EXPERIMENT_COPY_FILE, SweepDir, merge};

/// A table as the user asks for it.
#[derive(Debug, Clone)]
pub struct TableRequest {
    /// A sweep folder or a results folder of `replan eval`.
    pub dir: PathBuf,
    /// `md`, `tex`, `csv` or `json`.
    pub format: String,
    /// `A,B`: the paired difference A - B over common seeds, per block.
    pub paired: Option<String>,
    /// One row per training seed.
    pub per_seed: bool,
    /// Also the replanning metrics (`replanning.csv`).
    pub replan_metrics: bool,
    /// `RULE,ORACLE`: the headroom share of every other row (docs/metrics.md).
    pub headroom: Option<String>,
}

/// The rendered table and a warning for the user (unfinished jobs), if any.
#[derive(Debug, Clone)]
pub struct TableOutput {
    /// The table(s) in the asked format.
    pub text: String,
    /// A warning to show beside it.
    pub warning: Option<String>,
}

fn bad(e: impl std::fmt::Display) -> JobError {
    JobError::Input(e.to_string())
}

/// What `replan table` prints.
#[derive(Debug, Clone, Copy)]
enum Output {
    Table(TableFormat),
    Json,
}

/// The rows of one folder: its records, per-seed labels in row order and the seed groups.
pub(crate) struct Rows {
    pub(crate) records: Vec<EpisodeRecord>,
    pub(crate) labels: Vec<String>,
    pub(crate) groups: Vec<SeedGroup>,
}

/// The records of `dir` in strategy order: an eval folder's episodes.csv (rows in order of first
/// appearance, no seed groups), else the merged jobs of a sweep folder (warning about unfinished
/// jobs).
pub(crate) fn records_of(dir: &Path) -> Result<(Rows, Option<String>), JobError> {
    let episodes = dir.join(EPISODES_FILE);
    if !dir.join(EXPERIMENT_COPY_FILE).exists() && episodes.is_file() {
        let records = read_episodes_csv(&episodes).map_err(bad)?;
        let mut labels: Vec<String> = Vec::new();
        for r in &records {
            if !labels.contains(&r.strategy) {
                labels.push(r.strategy.clone());
            }
        }
        if records.is_empty() {
            return Err(bad(format!("{}: no episodes", episodes.display())));
        }
        return Ok((
            Rows {
                records,
                labels,
                groups: Vec::new(),
            },
            None,
        ));
    }
    let (sweep, exp) = SweepDir::open(dir).map_err(bad)?;
    let merged = merge(&sweep, &exp).map_err(bad)?;
    if merged.records.is_empty() {
        return Err(bad(format!(
            "{}: no finished evaluation job yet ({} missing)",
            dir.display(),
            merged.missing.len()
        )));
    }
    let warning = (!merged.missing.is_empty()).then(|| {
        format!(
            "{} of {} evaluation jobs not done yet (first: {}); the table shows the rest",
            merged.missing.len(),
            exp.jobs()
                .iter()
                .filter(|j| matches!(j.kind, JobKind::Eval(_)))
                .count(),
            merged.missing[0]
        )
    });
    Ok((
        Rows {
            records: merged.records,
            labels: merged.strategy_order,
            groups: merged.seed_groups,
        },
        warning,
    ))
}

/// The episodes of a results folder for `replan compare`: an eval folder's `episodes.csv`, or
/// every finished evaluation job of a sweep folder (with a warning about unfinished ones).
///
/// # Errors
/// [`JobError::Input`] naming the folder and the two kinds it may be, or its unreadable file.
pub fn folder_episodes(dir: &Path) -> Result<(Vec<EpisodeRecord>, Option<String>), JobError> {
    if !dir.join(EPISODES_FILE).is_file() && !dir.join(EXPERIMENT_COPY_FILE).is_file() {
        return Err(bad(format!(
            "{}: not a results folder: expected the ⟨out⟩ of `replan eval` (with \
             {EPISODES_FILE}) or of `replan sweep` (with {EXPERIMENT_COPY_FILE})",
            dir.display()
        )));
    }
    let (rows, warning) = records_of(dir)?;
    Ok((rows.records, warning))
}

impl TableRequest {
    /// Reads the folder and renders the table.
    ///
    /// # Errors
    /// A setting that is not allowed, a folder that is not a results or sweep folder.
    pub fn run(&self) -> Result<TableOutput, JobError> {
        let a = self;
        let output = match a.format.as_str() {
            "md" => Output::Table(TableFormat::Markdown),
            "tex" => Output::Table(TableFormat::Latex),
            "csv" => Output::Table(TableFormat::Csv),
            "json" => Output::Json,
            other => {
                return Err(
                    SettingError::new("format", other, "expected md, tex, csv or json").into(),
                );
            }
        };
        if matches!(output, Output::Json) && (a.paired.is_some() || a.replan_metrics) {
            return Err(SettingError::new(
                "format",
                "json",
                format!(
                    "prints the results rows only; drop {} and {}, or use md, tex or csv",
                    SettingError::refer("paired"),
                    SettingError::refer("replan_metrics")
                ),
            )
            .into());
        }
        let (
            Rows {
                records,
                labels,
                groups,
            },
            warning,
        ) = records_of(&a.dir)?;
        let groups = if a.per_seed { Vec::new() } else { groups };
        let paired = match &a.paired {
            Some(p) => Some(parse_pair("paired", p, &labels, &groups)?),
            None => None,
        };
        let headroom = match &a.headroom {
            Some(p) => Some(parse_pair("headroom", p, &labels, &[])?),
            None => None,
        };
        let replanning = if a.replan_metrics {
            let file = a.dir.join(REPLANNING_FILE);
            if !file.is_file() {
                return Err(SettingError::bare(
                    "replan_metrics",
                    format!(
                        "{} not found (run replan eval with {})",
                        file.display(),
                        SettingError::refer("replan_metrics")
                    ),
                )
                .into());
            }
            Some(read_replanning_csv(&file).map_err(bad)?)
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
        let headroom = match &headroom {
            Some((r, o)) => Some((
                (r.as_str(), o.as_str()),
                headroom_rows(
                    &records,
                    &rows.summaries,
                    &groups,
                    (r, o),
                    &options.bootstrap,
                )?,
            )),
            None => None,
        };
        let format = match output {
            Output::Json => {
                let text = match &headroom {
                    None => table.to_json(),
                    Some((_, rows)) => format!(
                        "{{\"rows\":{},\"headroom\":{}}}",
                        table.to_json().trim_end(),
                        serde_json::to_string(rows)
                            .map_err(|e| JobError::Failed(format!("headroom rows: {e}")))?
                    ),
                };
                return Ok(TableOutput { text, warning });
            }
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
            .map_err(|e| SettingError::new("paired", format!("{x},{y}"), e.to_string()))?;
            if rows.is_empty() {
                return Err(SettingError::new(
                    "paired",
                    format!("{x},{y}"),
                    "the two strategies share no block with common seeds",
                )
                .into());
            }
            render_paired(&mut text, format, &x, &y, &rows);
        }
        if let Some((pair, rows)) = &headroom {
            render_headroom(&mut text, format, *pair, rows);
        }
        if let Some(rows) = replanning {
            text.push('\n');
            text.push_str(&replanning_table(&rows));
        }
        Ok(TableOutput { text, warning })
    }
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

/// `A,B` of `setting` (`paired`, `headroom`): two different labels of the rows as shown.
fn parse_pair(
    setting: &'static str,
    p: &str,
    labels: &[String],
    groups: &[SeedGroup],
) -> Result<(String, String), SettingError> {
    let (x, y) = p
        .split_once(',')
        .map(|(x, y)| (x.trim().to_owned(), y.trim().to_owned()))
        .ok_or_else(|| SettingError::new(setting, p, "expected A,B (two strategy labels)"))?;
    let shown = shown_labels(labels, groups);
    for s in [&x, &y] {
        if let Some(g) = groups
            .iter()
            .find(|g| g.members.iter().any(|(_, m)| m == s))
        {
            return Err(SettingError::new(
                setting,
                p,
                format!(
                    "{s:?} is one training seed of {:?}; pass {:?} (paired within each seed) or add {}",
                    g.base,
                    g.base,
                    SettingError::refer("per_seed")
                ),
            ));
        }
        if !shown.contains(s) {
            return Err(SettingError::new(
                setting,
                p,
                format!(
                    "no strategy {s:?} in this folder (expected one of {})",
                    shown.join(", ")
                ),
            ));
        }
    }
    if x == y {
        return Err(SettingError::new(
            setting,
            p,
            "expected two different strategies",
        ));
    }
    Ok((x, y))
}
