//! `replan dataset`: a strategy's decisions as labelled examples for imitation learning (per
//! decision: observation, label; for the hindsight oracle also the continuation's own choice
//! and both branch values), as CSV or NumPy `.npz`. Arguments become a `replan_run::DatasetJob`.

use std::path::PathBuf;

use anyhow::Result;
use clap::Args;
use replan_run::{DatasetJob, Settings};

use super::Common;
use super::env_args::EnvArgs;
use super::threads::env_pool;
use crate::failure::{job_error, setting_error};
use crate::output::{Bars, print_text};

#[derive(Debug, Args)]
pub struct DatasetArgs {
    #[command(flatten)]
    pub env: EnvArgs,
    /// The labelling strategy: `oracle[:continue=P][:horizon=H]` (with branch values), or any
    /// other strategy, e.g. `lookahead:belief=tracked` (its actions, with a lookahead's own branch
    /// scores as the values; NaN for strategies that score nothing) [default:
    /// oracle, continued by time-based].
    #[arg(long, default_value = "oracle")]
    pub strategy: String,
    /// Episodes, 1 to 1000000; seeds run from --seed to --seed + episodes - 1 [default: 100].
    #[arg(long)]
    pub episodes: Option<u64>,
    /// First episode seed [default: 0].
    #[arg(long)]
    pub seed: Option<u64>,
    /// A DQN model when the oracle continues with dqn.
    #[arg(long)]
    pub model: Option<PathBuf>,
    /// Output file, .npz (NumPy arrays) or .csv, written atomically.
    #[arg(long)]
    pub out: PathBuf,
    /// Overwrite an existing file.
    #[arg(long)]
    pub force: bool,
    /// Also write the robot's own track summary at each decision (4 tracks x 8 values from the
    /// lidar tracker, nothing hidden; `tracks` in .npz, `trk_*` columns in .csv;
    /// docs/learnability.md).
    #[arg(long)]
    pub track_features: bool,
}

pub fn run(a: DatasetArgs, common: &Common) -> Result<()> {
    let mut settings = Settings::default();
    let env = replan_run::single_env(&a.env.layer()?, &mut settings).map_err(job_error)?;
    let job = DatasetJob {
        env,
        seed: settings.pick("seed", a.seed, None, 0),
        episodes: settings.pick("episodes", a.episodes, None, replan_run::DEFAULT_EPISODES),
        oracle: replan_run::one_strategy_row(&a.strategy, "strategy", a.model.as_deref())
            .map_err(setting_error)?,
        track_features: a.track_features,
    };
    let pool = env_pool(common.threads)?;
    let report = job
        .run(&a.out, a.force, &pool, &Bars::new(common.quiet))
        .map_err(job_error)?;
    print_text(&format!(
        "{} decisions from {} episodes ({} labelled replan) in {:.1} s, written to {}",
        report.decisions,
        job.episodes,
        report.replans,
        report.wall_s,
        a.out.display()
    ))
}
