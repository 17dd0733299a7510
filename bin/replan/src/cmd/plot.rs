//! `replan plot`: the training curves of a DQN run (success rate, episode reward mean = SGT,
//! loss, epsilon against transitions) from its progress.csv, as PNG and SVG.

use std::path::PathBuf;

use anyhow::Result;
use clap::Args;
use replan_figures::{chart_font, read_progress_csv, write_training_curves};
use serde::Serialize;

use super::Common;
use crate::failure::bad_input;
use crate::output::{print_json, print_text};

#[derive(Debug, Args)]
pub struct PlotArgs {
    /// A training run folder (holding progress.csv), or a progress.csv file itself.
    pub run: PathBuf,
    /// Folder for training_curves.png and training_curves.svg (default: the run folder).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print one JSON object instead of the summary line.
    #[arg(long)]
    pub json: bool,
}

#[derive(Debug, Serialize)]
struct PlotReport {
    progress: String,
    rows: usize,
    last_total_timesteps: u64,
    files: Vec<String>,
    text: bool,
}

pub fn run(a: PlotArgs, _common: &Common) -> Result<()> {
    // A .csv path is the file itself; anything else is a run folder (named in the error if
    // it has no progress.csv).
    let is_csv = a
        .run
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("csv"));
    let (csv, run_dir) = if is_csv && !a.run.is_dir() {
        (
            a.run.clone(),
            a.run.parent().map(PathBuf::from).unwrap_or_default(),
        )
    } else {
        (a.run.join("progress.csv"), a.run.clone())
    };
    let rows = read_progress_csv(&csv).map_err(bad_input)?;
    let out = a.out.unwrap_or(run_dir);
    let files = write_training_curves(&rows, &out)?;
    let report = PlotReport {
        progress: csv.display().to_string(),
        rows: rows.len(),
        last_total_timesteps: rows.last().map_or(0, |r| r.total_timesteps),
        files: files.iter().map(|f| f.display().to_string()).collect(),
        text: chart_font().is_some(),
    };
    if a.json {
        return print_json(&report);
    }
    let note = if report.text {
        ""
    } else {
        " (no system font found: curves without text)"
    };
    print_text(&format!(
        "{} rows of {} up to {} transitions -> {}{note}",
        report.rows,
        report.progress,
        report.last_total_timesteps,
        report.files.join(", ")
    ))
}
