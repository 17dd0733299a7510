//! `replan view`: the episodes of several strategies on one seed as one self-contained HTML page
//! (docs/viewer.md). The job is `replan_run::ViewRequest`.

use std::path::PathBuf;

use anyhow::Result;
use clap::Args;
use replan_eval::write_atomic;
use replan_run::{ViewEpisodeSummary, ViewRequest};
use serde::Serialize;

use super::env_args::EnvArgs;
use crate::failure::{bad_input, job_error};
use crate::output::{Bars, print_json, print_text};

#[derive(Debug, Args)]
pub struct ViewArgs {
    #[command(flatten)]
    pub env: EnvArgs,
    /// Episode seed.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// One to four strategies, comma separated, drawn side by side (e.g. time-based,oracle);
    /// the oracle and lookahead strategies show their branch values.
    #[arg(long, default_value = "time-based,oracle")]
    pub strategy: String,
    /// A DQN model for `dqn`.
    #[arg(long)]
    pub model: Option<PathBuf>,
    /// The page: an .html file.
    #[arg(long)]
    pub out: PathBuf,
    /// Print one JSON object (file, size, episodes; with --at-step the robot's positions).
    #[arg(long)]
    pub json: bool,
    /// With --json: the simulator's robot position at these control steps (comma list), per
    /// strategy (the last state where the episode ended before).
    #[arg(long, value_name = "K,..", value_delimiter = ',')]
    pub at_step: Vec<usize>,
}

#[derive(Debug, Serialize)]
struct ViewReport {
    out: String,
    bytes: usize,
    at_step: Vec<usize>,
    episodes: Vec<ViewEpisodeSummary>,
}

pub fn run(a: ViewArgs) -> Result<()> {
    let html_ext = a
        .out
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("html") || e.eq_ignore_ascii_case("htm"));
    if !html_ext {
        return Err(bad_input(format!(
            "--out {}: expected a file ending in .html",
            a.out.display()
        )));
    }
    let req = ViewRequest {
        env: a.env.layer()?.finish(),
        seed: a.seed,
        strategies: a.strategy.clone(),
        model: a.model.clone(),
    };
    let out = req.run(&Bars::new(true)).map_err(job_error)?;
    write_atomic(&a.out, out.html.as_bytes()).map_err(bad_input)?;
    let report = ViewReport {
        out: a.out.display().to_string(),
        bytes: out.html.len(),
        at_step: a.at_step.clone(),
        episodes: out.summaries(&a.at_step),
    };
    if a.json {
        return print_json(&report);
    }
    let parts: Vec<String> = report
        .episodes
        .iter()
        .map(|e| {
            format!(
                "{} {} after {} steps, NR {}",
                e.strategy, e.outcome, e.control_steps, e.nr
            )
        })
        .collect();
    print_text(&format!(
        "map {}, seed {}: {}; {} ({:.2} MB)",
        out.data.map.label,
        a.seed,
        parts.join("; "),
        report.out,
        report.bytes as f64 / 1e6
    ))
}
