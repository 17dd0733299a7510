//! `replan tune`: sweep a strategy's parameters over maps (a `replan sweep` of a generated
//! experiment, so folders, shards and resume are the sweep's), then print the comparison with
//! the Nav2 default and the time-based rule, the Pareto figure and the recommended value as a
//! Nav2 BT XML snippet. The job is `replan_run::TuneRequest`.

use std::path::PathBuf;

use anyhow::Result;
use clap::Args;
use replan_run::TuneRequest;

use super::Common;
use super::env_args::EnvArgs;
use super::sweep::SweepArgs;
use crate::failure::{bad_input, job_error};
use crate::output::print_text;

#[derive(Debug, Args)]
pub struct TuneArgs {
    /// The strategy to tune, e.g. nav2-path-expiring (other parameters may be fixed:
    /// nav2-consistent:hz=4).
    #[arg(long)]
    pub strategy: String,
    /// A parameter grid NAME=START:STOP:STEP (both ends included), NAME=A,B,C or NAME=V;
    /// repeat for a grid over several parameters.
    #[arg(long = "param", required = true)]
    pub params: Vec<String>,
    #[command(flatten)]
    pub env: EnvArgs,
    /// Evaluation episodes per (map, value) [default: 100].
    #[arg(long)]
    pub episodes: Option<u64>,
    /// First episode seed [default: 0].
    #[arg(long)]
    pub seed: Option<u64>,
    /// Output folder (a sweep folder; rerun to resume).
    #[arg(long)]
    pub out: PathBuf,
    /// Run only shard K of N of the sweep (1-based); merge by rerunning without it.
    #[arg(long)]
    pub shard: Option<String>,
}

pub fn run(a: TuneArgs, common: &Common) -> Result<()> {
    let (env, maps) = a.env.layer_and_maps()?;
    if env.scenario.is_some() || env.rng.is_some() {
        return Err(bad_input(
            "--scenario, --rng: not tuning settings (tune runs each map's own scenario)",
        ));
    }
    let plan = TuneRequest {
        strategy: a.strategy,
        params: a.params,
        maps,
        env,
        episodes: a.episodes,
        seed: a.seed,
        out: a.out.clone(),
        shard: a.shard.clone(),
    }
    .prepare()
    .map_err(job_error)?;
    super::sweep::run(
        SweepArgs {
            experiment: plan.file.clone(),
            out: Some(a.out),
            episodes: None,
            shard: a.shard,
            shared: None,
            train_timesteps: None,
            jobs: None,
            no_cache: false,
            cache_only: false,
            checkpoint_every: replan_run::SWEEP_CHECKPOINT_EVERY,
        },
        common,
    )?;
    let Some(report) = plan.finish().map_err(job_error)? else {
        return Ok(());
    };
    print_text(&report.text)?;
    let figures: Vec<String> = report
        .figures
        .iter()
        .map(|p| p.display().to_string())
        .collect();
    print_text(&format!(
        "figures: {}; report: {}",
        figures.join(", "),
        report.report_file.display()
    ))
}
