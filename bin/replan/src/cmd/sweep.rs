//! `replan sweep`: run an experiment's job list (or one shard of it) into `runs/NAME/jobs/`,
//! skipping jobs that are already done. The runner is `replan_run::run_sweep`; see
//! `replan_run::sweep` for the folder layout, the done markers and the shard rule.

use std::path::PathBuf;

use anyhow::Result;
use clap::Args;
use replan_eval::TableFormat;
use replan_run::sweep::Shard;
use replan_run::{SweepConfig, run_sweep};

use super::Common;
use super::threads::env_pool;
use crate::failure::{bad_input, job_error};
use crate::output::{Bars, print_text};

#[derive(Debug, Args)]
pub struct SweepArgs {
    /// The experiment TOML (maps, planner pairs, strategies, episodes, seeds).
    #[arg(long)]
    pub experiment: PathBuf,
    /// Output folder (default runs/NAME, the experiment's name); shards of one sweep share it.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Evaluation episodes per cell (1 to 1000000), overriding the experiment's `episodes`.
    #[arg(long)]
    pub episodes: Option<u64>,
    /// Run only shard K of N (1-based). Default: SLURM_ARRAY_TASK_ID / SLURM_ARRAY_TASK_COUNT
    /// when set, else everything.
    #[arg(long)]
    pub shard: Option<String>,
    /// The shared data folder that `${SHARED}` in model paths stands for (default: $REPLAN_SHARED).
    #[arg(long)]
    pub shared: Option<PathBuf>,
    /// Transitions of every training, overriding the experiment (for smoke tests).
    #[arg(long)]
    pub train_timesteps: Option<u64>,
    /// Jobs run side by side (default: one per thread of `--threads`); each gets its share of
    /// the threads. The results are the same bytes for any number.
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Train every training job even if the same training is in the training cache
    /// (`REPLAN_CACHE`, else `~/.cache/replan`), and do not store them.
    #[arg(long)]
    pub no_cache: bool,
    /// Use only the training cache: a training (or imitation) without a verified cache entry is
    /// refused with exit 2 naming the entry, instead of run.
    #[arg(long, conflicts_with = "no_cache")]
    pub cache_only: bool,
    /// Transitions between a training job's resumable checkpoints (0: none): a killed sweep run
    /// again continues its trainings from there, with the same results as one never stopped.
    #[arg(long, default_value_t = replan_run::SWEEP_CHECKPOINT_EVERY)]
    pub checkpoint_every: u64,
}

pub fn run(a: SweepArgs, common: &Common) -> Result<()> {
    let shard = match &a.shard {
        Some(s) => Shard::parse(s).map_err(|e| bad_input(format!("--shard: {e}")))?,
        None => {
            let var = |k: &str| std::env::var(k).ok();
            Shard::from_slurm(
                var("SLURM_ARRAY_TASK_ID").as_deref(),
                var("SLURM_ARRAY_TASK_COUNT").as_deref(),
                var("SLURM_ARRAY_TASK_MIN").as_deref(),
            )
            .map_err(bad_input)?
            .unwrap_or(Shard::ALL)
        }
    };
    let options = SweepConfig {
        out: a.out.clone(),
        episodes: a.episodes,
        train_timesteps: a.train_timesteps,
        shard,
        // Relative to where the user stands, not to the experiment's folder.
        shared: a
            .shared
            .clone()
            .or_else(|| std::env::var_os("REPLAN_SHARED").map(PathBuf::from))
            .map(|p| std::path::absolute(&p).unwrap_or(p)),
        jobs: match a.jobs {
            Some(0) => return Err(bad_input("--jobs 0: expected at least 1")),
            j => j,
        },
        cache: super::train::train_cache(a.no_cache, a.cache_only)?,
        checkpoint_every: a.checkpoint_every,
    };
    let pool = env_pool(common.threads)?;
    let bars = Bars::new(common.quiet);
    let r = run_sweep(&a.experiment, &options, &pool, &bars).map_err(job_error)?;
    match &r.table {
        Some(table) => {
            print_text(&table.to_string_in(TableFormat::Markdown))?;
            print_text(&format!(
                "all jobs done in {:.1} s; tables in {}",
                r.wall_s,
                r.out.display()
            ))
        }
        None => print_text(&format!(
            "shard {}/{} done in {:.1} s; {} evaluation jobs of other shards still missing; merge with `replan table {}`",
            r.shard.k,
            r.shard.n,
            r.wall_s,
            r.missing,
            r.out.display()
        )),
    }
}
