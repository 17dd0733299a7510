//! `replan compare`: our results beside the paper's published rows, each paper value marked
//! inside or outside our 95 % interval (the tables of docs/results.md).

use std::fmt::Write as _;
use std::path::PathBuf;

use anyhow::Result;
use clap::Args;
use replan_eval::{
    EpisodeRecord, PaperTable, ResultsDir, SummaryOptions, compare_with_paper, paper_row,
    summarise_with,
};

use super::Common;
use crate::failure::bad_input;
use crate::output::print_text;

#[derive(Debug, Args)]
pub struct CompareArgs {
    /// The paper's table: 1, 2 or 3.
    #[arg(long)]
    pub paper: u8,
    /// Results folders (of `replan eval`), merged in the order given.
    #[arg(required = true)]
    pub runs: Vec<PathBuf>,
    /// Relabel a strategy for the lookup, e.g. `dqn-orig=dqn` (repeatable).
    #[arg(long = "as")]
    pub relabel: Vec<String>,
}

/// Table III variant of a strategy label (`dqn-per-td` -> `per-td-error` ...).
fn variant_of(label: &str) -> &'static str {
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
        let d = ResultsDir::open(dir).map_err(bad_input)?;
        records.extend(d.read_episodes().map_err(bad_input)?);
    }
    let summaries = summarise_with(&records, &SummaryOptions::default());
    let mut out = String::new();
    writeln!(
        out,
        "| Map | Planners | Method | SR [%] | CR [%] | SGT | SPL | NR |"
    )?;
    writeln!(out, "|:--|:--|:--|--:|--:|--:|--:|--:|")?;
    let mut inside = (0usize, 0usize);
    for s in &summaries {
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
                let c = compare_with_paper(s, p);
                for m in &c.metrics {
                    let d = if m.metric.starts_with("SR") || m.metric.starts_with("CR") {
                        1
                    } else if m.metric.starts_with("NR") {
                        0
                    } else {
                        3
                    };
                    let mark = match m.inside {
                        Some(true) => {
                            inside.0 += 1;
                            inside.1 += 1;
                            "in"
                        }
                        Some(false) => {
                            inside.1 += 1;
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
        writeln!(
            out,
            "| {} | {} + {} | {} | {} |",
            s.map,
            s.global,
            s.local,
            s.strategy,
            cells.join(" | ")
        )?;
    }
    writeln!(
        out,
        "\nCells: ours [95 % interval] / paper, and whether the paper's value lies inside our interval \
         ({} of {} paper values inside). NR is the total over the episodes (the paper's 100).",
        inside.0, inside.1
    )?;
    print_text(&out)
}
