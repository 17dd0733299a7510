//! `replan train`: the DQN replanner on one map and planner pair. Periodic checkpoints; SIGINT
//! or SIGTERM checkpoint and stop (exit 130 / 143); `--resume` continues the run exactly.
//! The run itself (settings precedence, folder rules, resume checks) is
//! `replan_run::run_training`.

use std::path::PathBuf;

use anyhow::Result;
use clap::Args;
use replan_run::train_cache::TrainCache;
use replan_run::{TrainFlags, TrainOutcome, TrainRequest, TrainStart};

use super::Common;
use super::env_args::EnvArgs;
use crate::failure::{Stopped, bad_input, job_error};
use crate::output::{Bars, print_text};
use crate::signals::StopSignals;

/// Default `--checkpoint-every`: a kill loses at most 10 % of the paper's 100k-transition run.
pub const DEFAULT_CHECKPOINT_EVERY: u64 = 10_000;

/// Values not given come from `--config`, else from the built-in defaults shown.
#[derive(Debug, Args)]
pub struct TrainArgs {
    #[command(flatten)]
    pub env: EnvArgs,
    /// Environment transitions to collect (POMDP steps over all environments); the config
    /// file's total_timesteps [default: 100000].
    #[arg(long)]
    pub timesteps: Option<u64>,
    /// Run seed (weights, exploration, replay sampling, episode seeds); the config file's
    /// seed [default: 0].
    #[arg(long)]
    pub seed: Option<u64>,
    /// Parallel environments; the config file's n_envs [default: 20].
    #[arg(long)]
    pub envs: Option<usize>,
    /// Replay: per-q (the paper's), per-td or uniform; the config file's replay [default: per-q].
    #[arg(long)]
    pub replay: Option<String>,
    /// Replay capacity in transitions (the shipped models used 800000); the config file's
    /// buffer_size [default: 100000].
    #[arg(long)]
    pub buffer: Option<usize>,
    /// A DqnConfig TOML: its keys replace the defaults, the flags given replace its keys.
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Output folder: model.safetensors, checkpoint.json, progress.csv, train.resolved.toml.
    #[arg(long, required_unless_present = "resume")]
    pub out: Option<PathBuf>,
    /// Write into an existing output folder (the old run there is cleared first).
    #[arg(long)]
    pub force: bool,
    /// Continue the stopped or killed run in this folder from its last checkpoint; flags
    /// that are given must agree with the saved run.
    #[arg(long, conflicts_with_all = ["out", "force"])]
    pub resume: Option<PathBuf>,
    /// Write a resumable checkpoint every this many transitions (0: only when stopped).
    #[arg(long, default_value_t = DEFAULT_CHECKPOINT_EVERY)]
    pub checkpoint_every: u64,
    /// Train even if the same training is in the training cache (`REPLAN_CACHE`, else
    /// `~/.cache/replan`), and do not store this one.
    #[arg(long)]
    pub no_cache: bool,
    /// Use only the training cache: a training (or imitation) without a verified cache entry is
    /// refused with exit 2 naming the entry, instead of run.
    #[arg(long, conflicts_with = "no_cache")]
    pub cache_only: bool,
}

impl TrainArgs {
    fn flags(&self) -> Result<TrainFlags> {
        let env = self.env.layer()?;
        if env.rng.is_some() {
            return Err(bad_input(
                "--rng: not a training setting (training episodes draw from their own ChaCha seeds)",
            ));
        }
        Ok(TrainFlags {
            env,
            trainer: replan_run::DqnFlags {
                seed: self.seed,
                timesteps: self.timesteps,
                envs: self.envs,
                buffer: self.buffer,
                replay: self.replay.clone(),
            }
            .trainer_flags()
            .map_err(crate::failure::setting_error)?,
            config: self.config.clone(),
        })
    }
}

/// The training cache unless `--no-cache` (none either when no cache folder can be named).
pub fn train_cache(no_cache: bool, cache_only: bool) -> Result<Option<TrainCache>> {
    if no_cache {
        return Ok(None);
    }
    match TrainCache::default_root() {
        Some(root) => Ok(Some(TrainCache::at(root).cache_only(cache_only))),
        None if cache_only => Err(crate::failure::bad_input(
            "--cache-only: there is no training cache (REPLAN_CACHE is off, or neither it, \
             XDG_CACHE_HOME nor HOME is set)",
        )),
        None => Ok(None),
    }
}

pub fn run(a: TrainArgs, common: &Common) -> Result<()> {
    // first, so that a signal at any later point is seen as a stop request
    let signals = StopSignals::install()?;
    let start = match (&a.resume, &a.out) {
        (Some(dir), _) => TrainStart::Resume(dir.clone()),
        (None, Some(out)) => TrainStart::New {
            out: out.clone(),
            force: a.force,
        },
        (None, None) => return Err(bad_input("--out: required")),
    };
    let dir = match &start {
        TrainStart::Resume(d) | TrainStart::New { out: d, .. } => d.clone(),
    };
    let req = TrainRequest {
        flags: a.flags()?,
        start,
        stop: Some(signals.flag()),
        checkpoint_every: Some(a.checkpoint_every),
        cache: train_cache(a.no_cache, a.cache_only)?,
        threads: common.threads,
    };
    let reporter = Bars::new(common.quiet);
    let outcome = replan_run::run_training(&req, &reporter).map_err(job_error)?;
    let (report, model) = match outcome {
        TrainOutcome::AlreadyFinished { timesteps, model } => {
            return print_text(&format!(
                "training already finished: {timesteps} transitions; model in {}",
                model.display()
            ));
        }
        TrainOutcome::Trained { report, model } => (report, model),
        TrainOutcome::Reused {
            report,
            model,
            entry,
        } => {
            return print_text(&format!(
                "the same training is in the cache ({}): {} transitions, trained in {:.1} s; model copied to {} (--no-cache to train again)",
                entry.display(),
                report.timesteps,
                report.wall_s,
                model.display()
            ));
        }
    };
    let status = if report.finished {
        "finished"
    } else {
        "stopped (resume with --resume)"
    };
    print_text(&format!(
        "training {status}: {} transitions, {} episodes, {} updates in {:.1} s ({:.0} transitions/s); model in {}",
        report.timesteps,
        report.episodes,
        report.updates,
        report.wall_s,
        report.timesteps as f64 / report.wall_s.max(1e-9),
        model.display()
    ))?;
    if report.finished {
        return Ok(());
    }
    let (name, code) = signals.seen();
    Err(anyhow::Error::new(Stopped {
        code,
        message: format!(
            "training stopped by {name} at {} transitions, checkpoint saved; continue with: replan train --resume {}",
            report.timesteps,
            dir.display()
        ),
    }))
}
