//! `replan compare`: our results beside the paper's published rows, each paper value marked
//! inside or outside our 95 % interval (the tables of docs/results.md; rendered by
//! `replan_eval::render_comparison`).

use std::path::PathBuf;

use anyhow::Result;
use clap::Args;
use replan_eval::{EpisodeRecord, PaperTable, SummaryConfig, render_comparison, summarise_with};

use super::Common;
use crate::failure::{bad_input, job_error};
use crate::output::print_text;

#[derive(Debug, Args)]
pub struct CompareArgs {
    /// The paper's table: 1, 2 or 3.
    #[arg(long)]
    pub paper: u8,
    /// Results folders (of `replan eval`) or sweep folders (of `replan sweep`), merged in the
    /// order given.
    #[arg(required = true)]
    pub runs: Vec<PathBuf>,
    /// Relabel a strategy for the lookup, e.g. `dqn-orig=dqn` (repeatable).
    #[arg(long = "as")]
    pub relabel: Vec<String>,
}

#[allow(clippy::print_stderr)] // a warning beside the table on stdout
pub fn run(a: CompareArgs, _common: &Common) -> Result<()> {
    let table = match a.paper {
        1 => PaperTable::I,
        2 => PaperTable::II,
        3 => PaperTable::III,
        n => return Err(bad_input(format!("--paper {n}: expected 1, 2 or 3"))),
    };
    let mut relabel = Vec::new();
    for r in &a.relabel {
        let (from, to) = r.split_once('=').ok_or_else(|| {
            bad_input(format!(
                "--as {r}: expected LABEL=STRATEGY (e.g. dqn-orig=dqn)"
            ))
        })?;
        relabel.push((from.to_owned(), to.to_owned()));
    }
    let mut records: Vec<EpisodeRecord> = Vec::new();
    for dir in &a.runs {
        let (found, warning) = replan_run::folder_episodes(dir).map_err(job_error)?;
        if let Some(w) = warning {
            eprintln!("replan: warning: {}: {w}", dir.display());
        }
        records.extend(found);
    }
    let summaries = summarise_with(&records, &SummaryConfig::default());
    print_text(&render_comparison(&summaries, table, &relabel))
}
