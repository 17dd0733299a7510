//! `replan eval`: seeded episodes of (map x strategy) cells, the paper's table, a results folder.
//! Arguments become a `replan_run::EvalJob`; the library resolves, runs and writes it.

use std::path::PathBuf;

use anyhow::Result;
use clap::Args;
use replan_eval::TableFormat;
use replan_eval::replan_metrics::replanning_table;
use replan_pomdp::EnvLayer;
use replan_run::{EvalRequest, OutDir, Settings};
use serde::Serialize;

use super::Common;
use super::env_args::EnvArgs;
use super::threads::env_pool;
use crate::failure::job_error;
use crate::output::{Bars, print_json, print_text};

#[derive(Debug, Args)]
pub struct EvalArgs {
    #[command(flatten)]
    pub env: EnvArgs,
    /// Strategies: a name, a comma list, or `all` (no-replan, distance-based, stuck-based,
    /// time-based, time-with-patience). Also: random, dqn (needs --model), the Nav2 triggers
    /// (nav2-rate, nav2-distance, nav2-speed, nav2-path-expiring, nav2-path-invalid,
    /// nav2-consistent) and bt:FILE.xml. Parameters follow a colon: stuck-based:stuck_time=5,
    /// nav2-rate:hz=2. And the hindsight oracle `oracle[:continue=P][:horizon=H]`, a reference
    /// that sees the future, not a deployable strategy (docs/metrics.md) [default: all].
    #[arg(long)]
    pub strategy: Option<String>,
    /// Episodes per cell, 1 to 1000000; seeds run from --seed to --seed + episodes - 1
    /// [default: 100].
    #[arg(long)]
    pub episodes: Option<u64>,
    /// First episode seed [default: 0].
    #[arg(long)]
    pub seed: Option<u64>,
    /// A DQN model for `--strategy dqn`: our model.safetensors or an SB3 zip (told by content).
    #[arg(long)]
    pub model: Option<PathBuf>,
    /// Results folder [default: runs/eval-MAPS-GLOBAL-LOCAL-sSEED-nEPISODES].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Write into an existing results folder.
    #[arg(long)]
    pub force: bool,
    /// Print the summary as one JSON object instead of the table.
    #[arg(long)]
    pub json: bool,
    /// A scenario set (from `replan scenarios`): evaluate exactly its scenarios, on its map and
    /// seeds (so not with --map, --seed or --episodes).
    #[arg(long, conflicts_with_all = ["map", "seed", "episodes"])]
    pub scenario_set: Option<PathBuf>,
    /// Also measure the replanning itself (plan flips, Frechet change between plans, commitment,
    /// continuous clearance, jerk; docs/metrics.md) into replanning.csv and a second table; the
    /// paper's table is unchanged.
    #[arg(long)]
    pub replan_metrics: bool,
}

#[derive(Debug, Serialize)]
struct EvalJson<'a> {
    out: String,
    episodes_total: u64,
    results: &'a [replan_eval::Summary],
}

/// Flags over defaults (`eval` has no config file; the scenario file or the scenario set gives
/// the map, the set its seeds and its random source).
fn request(a: &EvalArgs) -> Result<EvalRequest> {
    let (env, maps) = a.env.layer_and_maps()?;
    Ok(EvalRequest {
        maps,
        env: EnvLayer {
            scenario_set: a.scenario_set.clone(),
            ..env
        },
        strategy: a.strategy.clone(),
        model: a.model.clone(),
        episodes: a.episodes,
        seed: a.seed,
        replan_metrics: a.replan_metrics,
    })
}

pub fn run(a: EvalArgs, common: &Common) -> Result<()> {
    let mut settings = Settings::default();
    let job = request(&a)?.job(&mut settings).map_err(job_error)?;
    job.validate().map_err(job_error)?;
    let out = match &a.out {
        Some(o) => o.clone(),
        None => job.default_out().map_err(job_error)?,
    };
    // The folder is not recorded: the same evaluation gives the same bytes wherever it is written.
    let pool = env_pool(common.threads)?;
    let report = job
        .run(
            &OutDir {
                path: out.clone(),
                force: a.force,
            },
            &settings,
            &pool,
            &Bars::new(common.quiet),
        )
        .map_err(job_error)?;
    if a.json {
        print_json(&EvalJson {
            out: out.display().to_string(),
            episodes_total: report.episodes,
            results: &report.summaries,
        })
    } else {
        let (total, wall, steps) = (report.episodes, report.wall_s, report.control_steps);
        let runs = report.episodes_line();
        print_text(&report.table().to_string_in(TableFormat::Markdown))?;
        if !report.replanning.is_empty() {
            print_text(&replanning_table(&report.replanning))?;
        }
        print_text(&format!(
            "\n{runs} in {wall:.1} s ({:.1} episodes/s, {:.1} us per control step over {steps} steps); results in {}",
            total as f64 / wall,
            wall * 1e6 / steps.max(1) as f64 * pool.current_num_threads() as f64,
            out.display()
        ))
    }
}
