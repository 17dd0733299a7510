//! `replan plot`: the training curves of a DQN run (success rate, episode reward mean = SGT,
//! loss, epsilon against transitions) from its progress.csv, or the curves of an imitation run
//! (held-out accuracy, agreement, driven SR / CR, train loss against the DAgger iteration)
//! from its iterations.csv, as PNG and SVG.

use std::path::PathBuf;

use anyhow::Result;
use clap::Args;
use replan_figures::{
    chart_font, read_iterations_csv, read_progress_csv, write_imitation_curves,
    write_training_curves,
};
use serde::Serialize;

use super::Common;
use crate::failure::bad_input;
use crate::output::{print_json, print_text};

#[derive(Debug, Args)]
pub struct PlotArgs {
    /// A training run folder (holding progress.csv), an imitation run folder (iterations.csv and
    /// imitate.json), or a progress.csv or iterations.csv file itself.
    pub run: PathBuf,
    /// Folder for training_curves.png and .svg, or imitation_curves.png and .svg (default: the
    /// run folder).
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
    } else if !a.run.join("progress.csv").is_file()
        && a.run.join(replan_imitate::CURVES_FILE).is_file()
        && a.run.join(replan_imitate::STATE_FILE).is_file()
    {
        (a.run.join(replan_imitate::CURVES_FILE), a.run.clone())
    } else {
        (a.run.join("progress.csv"), a.run.clone())
    };
    let out = a.out.unwrap_or(run_dir);
    if csv
        .file_name()
        .is_some_and(|n| n == replan_imitate::CURVES_FILE)
    {
        return imitation(&csv, &out, a.json);
    }
    let rows = read_progress_csv(&csv).map_err(bad_input)?;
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
        "{} rows of {} up to {} transitions -> {}{note}\nsuccess rate and reward are rolling means over the last stats_window finished episodes (the DQN config's, 100 by default)",
        report.rows,
        report.progress,
        report.last_total_timesteps,
        report.files.join(", ")
    ))
}

#[derive(Debug, Serialize)]
struct ImitationPlotReport {
    iterations_csv: String,
    iterations: usize,
    files: Vec<String>,
    text: bool,
}

/// The curves of an imitation run.
fn imitation(csv: &std::path::Path, out: &std::path::Path, json: bool) -> Result<()> {
    let rows = read_iterations_csv(csv).map_err(bad_input)?;
    let files = write_imitation_curves(&rows, out)?;
    let report = ImitationPlotReport {
        iterations_csv: csv.display().to_string(),
        iterations: rows.len(),
        files: files.iter().map(|f| f.display().to_string()).collect(),
        text: chart_font().is_some(),
    };
    if json {
        return print_json(&report);
    }
    let note = if report.text {
        ""
    } else {
        " (no system font found: curves without text)"
    };
    print_text(&format!(
        "{} iterations of {} -> {}{note}",
        report.iterations,
        report.iterations_csv,
        report.files.join(", ")
    ))
}
